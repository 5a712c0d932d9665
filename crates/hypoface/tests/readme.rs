//! The README's "Embedding" section shows the code CI runs: the `speak_to_vertices` example, word for word.
#![allow(clippy::unwrap_used, clippy::panic, reason = "test code")]

#[test]
fn the_readme_shows_the_example_ci_runs() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");
    let readme = std::fs::read_to_string(format!("{root}/README.md")).unwrap();
    let example = std::fs::read_to_string(format!("{root}/crates/hypoface/examples/speak_to_vertices.rs")).unwrap();
    // The example from its first `use` on, as the README's rust block.
    let body = &example[example.find("use hypoface").unwrap()..];
    let block = format!("```rust\n{body}```");
    assert!(
        readme.contains(&block),
        "README.md's Embedding section is not crates/hypoface/examples/speak_to_vertices.rs: copy the example there"
    );
}
