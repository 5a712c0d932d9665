//! The import end to end, through the real `hypoface` binary: `head import` on a re-meshed, turned variant of the
//! default head (written by `hypoface_import::test_heads`), then every command with `--head`; bad input refused with
//! nothing written.
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "test code: a failure is a failing test"
)]

use std::path::{Path, PathBuf};
use std::process::Command;

use hypoface::import::Units;
use hypoface::import::test_heads::{VariantSpec, variant_head};

fn hypoface(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_hypoface"))
        .args(args)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("runs hypoface");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("import-e2e").join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn an_imported_head_reports_its_points_in_file_coordinates_and_talks_with_every_command() {
    let dir = scratch("variant");
    let head = variant_head(&VariantSpec {
        settings: vec!["mouth_width=53".into(), "lips_to_chin=47".into()],
        cell_mm: 1.7,
        units: Units::Cm,
        turn: glam::Quat::from_rotation_y(-0.6),
        offset: glam::Vec3::new(2.0, 150.0, -3.0),
        eyes: true,
        body_vertices: 0,
        levels: 2,
    })
    .unwrap();
    let file = dir.join("avatar.obj");
    std::fs::write(&file, &head.obj).unwrap();
    let out = dir.join("head");
    let (code, stdout, err) = hypoface(&[
        "head",
        "import",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v["units"], "cm");
    assert_eq!(v["mouth"], "cut", "{v}");
    assert!(v["added"].as_array().unwrap().iter().any(|a| a == "teeth"), "{v}");
    assert_eq!(v["meshes"][0]["role"], "skin");
    let eyes: Vec<&str> = v["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["role"].as_str().unwrap())
        .collect();
    // The eye meshes are named from the viewer's side; roles come from the geometry.
    assert_eq!(&eyes[1..3], ["left_eye", "right_eye"], "{eyes:?}");
    assert!(v["bound"].as_u64().unwrap() > 10_000);
    assert!((v["fapu"]["MW0"].as_f64().unwrap() - 53.0).abs() < 4.0, "{}", v["fapu"]);
    for (id, truth) in &head.truth {
        if ["2.2", "2.3", "8.3", "8.4", "3.7", "3.12", "9.3"].contains(&id.to_string().as_str()) {
            let p = &v["feature_points"][id.to_string()];
            let p = glam::Vec3::new(
                p[0].as_f64().unwrap() as f32,
                p[1].as_f64().unwrap() as f32,
                p[2].as_f64().unwrap() as f32,
            );
            assert!((p - *truth).length() < 0.08 * head.ens0, "{id}: {p} vs {truth}");
        }
    }
    assert!(out.join("head.json").exists() && out.join("head.obj").exists());
    let out_s = out.to_str().unwrap();

    // It talks: every bilabial of the held-out sentences seals, open vowels open.
    let (code, stdout, err) = hypoface(&[
        "bench",
        "seal",
        "--sentences",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/seal_heldout.txt"),
        "--fps",
        "30",
        "--head",
        out_s,
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let s: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(s[0]["sealed"], s[0]["bilabials"], "{s}");
    assert!(s[0]["worst_gap_mns0"].as_f64().unwrap() <= 0.05, "{s}");
    assert!(s[0]["median_open_gap_mns0"].as_f64().unwrap() > 0.3, "{s}");

    let render = dir.join("render");
    let (code, _, err) = hypoface(&[
        "head",
        "render",
        "--head",
        out_s,
        "--overlay",
        "--out",
        render.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for view in ["front", "three_quarter", "side"] {
        assert!(render.join(format!("{view}.png")).exists());
    }
    let (code, stdout, err) = hypoface(&["bind", "--head", out_s, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("\"head\":\"imported\""), "{stdout}");
    let (code, _, err) = hypoface(&["gpu-check", "--head", out_s, "--frames", "5"]);
    assert_eq!(code, 0, "{err}");
    let said = dir.join("said");
    let (code, _, err) = hypoface(&["say", "Bob met Pam.", "--head", out_s, "--out", said.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn a_file_that_is_no_head_is_refused_and_nothing_is_written() {
    let dir = scratch("cube");
    let cube = dir.join("cube.obj");
    let mut text = String::new();
    for i in 0..8 {
        text += &format!("v {} {} {}\n", i & 1, (i >> 1) & 1, (i >> 2) & 1);
    }
    for f in ["1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"] {
        text += &format!("f {f}\n");
    }
    std::fs::write(&cube, text).unwrap();
    let out = dir.join("out");
    let (code, _, err) = hypoface(&["head", "import", cube.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(err.contains("no face found"), "{err}");
    assert!(!out.exists(), "a refused import wrote {}", out.display());
    let (code, _, err) = hypoface(&[
        "head",
        "import",
        dir.join("missing.glb").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("missing.glb"), "{err}");
}
