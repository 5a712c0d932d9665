//! End-to-end tests: they run the real `hypoface` binary (this file is the player crate's `e2e` test target).

use std::process::Command;

fn hypoface(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hypoface"))
        .args(args)
        .output()
        .expect("runs hypoface");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn bind_reports_json_and_the_neutral_face_returns() {
    let (code, out, err) = hypoface(&["bind", "--vertices", "5000", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["unbound"], 0);
    assert_eq!(v["bound"], v["vertices"]);
    assert!(v["vertices"].as_u64().unwrap() > 4000);
    assert!(v["max_neutral_error"].as_f64().unwrap() < 1e-5 * 200.0);
    assert!(v["bind_ms"].as_f64().unwrap() > 0.0);
}

#[test]
fn bench_deform_reports_both_throughputs() {
    let (code, out, err) = hypoface(&[
        "bench",
        "deform",
        "--vertices",
        "3000",
        "--frames",
        "3",
        "--threads",
        "1",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for k in [
        "ours_vertices_per_s",
        "blendshape52_vertices_per_s",
        "ratio",
    ] {
        assert!(v[k].as_f64().unwrap() > 0.0, "{k}");
    }
}

#[test]
fn a_missing_head_file_is_a_clear_error() {
    let (code, _, err) = hypoface(&["bind", "--head", "/nonexistent/head.json"]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent/head.json"), "{err}");
}

#[test]
fn the_demo_says_what_is_missing_instead_of_faking_output() {
    let (code, out, _) = hypoface(&["demo"]);
    assert_eq!(code, 2);
    assert!(out.contains("[ ]"), "{out}");
}
