//! Without `espeak`, the library and everything it pulls in is MIT OR Apache-2.0 (or as permissive); with it, the GPL
//! comes in through hypoface-espeak, and the check sees it (so the check can fail).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use std::process::Command;

/// (package, licence) of every package the `hypoface` crate builds with these feature arguments, from `cargo tree`
/// (which resolves features for this package alone, as a dependent's build would) and `cargo metadata`'s licences.
fn packages(features: &[&str]) -> Vec<(String, String)> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml");
    let out = Command::new(&cargo)
        .args([
            "tree",
            "--locked",
            "--offline",
            "-p",
            "hypoface",
            "--manifest-path",
            manifest,
        ])
        .args(["-e", "normal,build", "--prefix", "none", "--format", "{p}\t{l}"])
        .args(features)
        .output()
        .expect("cargo tree runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut rows: Vec<(String, String)> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| l.split_once('\t'))
        // `cargo tree` marks a package it has shown before with " (*)" at the end of the line.
        .map(|(p, l)| (p.to_string(), l.trim_end_matches(" (*)").trim().to_string()))
        .collect();
    rows.sort();
    rows.dedup();
    assert!(rows.len() > 20, "too few packages: {rows:?}");
    rows
}

/// Licences that are not permissive (copyleft of any strength), or none at all.
fn copyleft(rows: &[(String, String)]) -> Vec<&(String, String)> {
    rows.iter()
        .filter(|(_, l)| {
            let l = l.to_ascii_uppercase();
            l.is_empty() || l.contains("GPL") || l.contains("MPL") || l.contains("EUPL") || l.contains("CDDL")
        })
        .collect()
}

#[test]
fn without_espeak_everything_is_permissive() {
    let rows = packages(&["--no-default-features", "--features", "gpu,default-head,import"]);
    assert!(
        rows.iter().any(|(p, _)| p.starts_with("wgpu ")),
        "the gpu feature pulls in wgpu"
    );
    assert!(rows.iter().any(|(p, _)| p.starts_with("hypoface-head-gen ")));
    assert_eq!(copyleft(&rows), Vec::<&(String, String)>::new());
    for (p, l) in rows.iter().filter(|(p, _)| p.starts_with("hypoface")) {
        assert_eq!(l, "MIT OR Apache-2.0", "{p}");
    }
}

#[test]
fn with_espeak_the_gpl_is_seen() {
    let rows = packages(&[]);
    let gpl = copyleft(&rows);
    assert!(
        gpl.iter()
            .any(|(p, l)| p.starts_with("hypoface-espeak ") && l == "GPL-3.0-or-later"),
        "{gpl:?}"
    );
}
