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

/// `hypoface head import FILE --out OUT --json`: its JSON report.
fn import_json(file: &Path, out: &Path) -> serde_json::Value {
    let (code, stdout, err) = hypoface(&[
        "head",
        "import",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&stdout).unwrap()
}

/// `hypoface bench seal --pixels --json` at 30 fps on the held-out sentences with the head in `head`: its report.
fn seal_json(head: &Path) -> serde_json::Value {
    let (code, stdout, err) = hypoface(&[
        "bench",
        "seal",
        "--sentences",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/seal_heldout.txt"),
        "--fps",
        "30",
        "--pixels",
        "--head",
        head.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&stdout).unwrap()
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
        filled_mouth_open_jaw: None,
        filled_eyes: false,
    })
    .unwrap();
    let file = dir.join("avatar.obj");
    std::fs::write(&file, &head.obj).unwrap();
    let out = dir.join("head");
    let v = import_json(&file, &out);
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
    // What placed the points is reported: this head's mouth corners came from its slit.
    assert_eq!(v["cues"]["2.4"], serde_json::json!(["mouth slit"]), "{}", v["cues"]);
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
    assert!(out.join("head.json").exists() && out.join("head.glb").exists());
    let out_s = out.to_str().unwrap();

    // It talks: every bilabial of the held-out sentences seals, open vowels open.
    let s = seal_json(&out);
    assert_eq!(s[0]["sealed"], s[0]["bilabials"], "{s}");
    assert!(s[0]["worst_gap_mns0"].as_f64().unwrap() <= 0.05, "{s}");
    assert!(s[0]["median_open_gap_mns0"].as_f64().unwrap() > 0.3, "{s}");
    // Teeth stay behind the lips: nothing of the mouth's inside shows on the neutral face, nor between the lips of a
    // bilabial on its best frame (to a pixel or two until stop 31 put each lip's edge a hair past the line at rest);
    // the open vowels show it.
    assert_eq!(s[0]["neutral_inner_mouth_pixels"], 0, "{s}");
    assert_eq!(s[0]["pixel_sealed"], s[0]["bilabials"], "{s}");
    assert!(
        s[0]["median_open_vowel_inner_mouth_pixels"].as_f64().unwrap() > 1000.0,
        "{s}"
    );
    // The lids close on FAPs 19–22: every eyeball pixel seen at rest is covered at a blink.
    let (code, stdout, err) = hypoface(&["bench", "lids", "--head", out_s, "--json"]);
    assert_eq!(code, 0, "{err}");
    let lids: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    for eye in 0..2 {
        assert!(lids[0]["eyeball_pixels"][eye].as_u64().unwrap() > 300, "{lids}");
        assert!(
            lids[1]["share_of_rest"][eye].as_f64().unwrap() < 0.6,
            "half closed: {lids}"
        );
        assert_eq!(lids[3]["eyeball_pixels"][eye], 0, "a blink: {lids}");
    }

    let render = dir.join("render");
    let (code, _, err) = hypoface(&[
        "head",
        "render",
        "--head",
        out_s,
        "--overlay",
        "--zoom",
        "-69",
        "--out",
        render.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    for view in ["front", "three_quarter", "side"] {
        assert!(render.join(format!("{view}.png")).exists());
    }
    // The close-up is aimed at the imported head's mouth: its middle is the head, not the background.
    let zoom = image::open(render.join("zoom.png")).unwrap().to_rgba8();
    let (w, h) = zoom.dimensions();
    let background = *zoom.get_pixel(0, 0);
    let centre = (w / 4..3 * w / 4)
        .flat_map(|x| (h / 4..3 * h / 4).map(move |y| (x, y)))
        .filter(|&(x, y)| *zoom.get_pixel(x, y) != background)
        .count();
    assert!(
        centre * 10 > (w as usize / 2) * (h as usize / 2) * 9,
        "{centre} of the close-up's middle is the head"
    );
    let (code, stdout, err) = hypoface(&["bind", "--head", out_s, "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("\"head\":\"imported\""), "{stdout}");
    let (code, _, err) = hypoface(&["gpu-check", "--head", out_s, "--frames", "5"]);
    assert_eq!(code, 0, "{err}");
    let said = dir.join("said");
    let (code, _, err) = hypoface(&["say", "Bob met Pam.", "--head", out_s, "--out", said.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");

    the_window_edits_a_point_and_saves_it(&dir, &out);
}

/// `play --head DIR --edit-points` under Xvfb, scripted with real pointer and key events: the nose tip is dragged up
/// its bridge, slides on the surface, the head is bound again, it is dragged again and Ctrl+Z undoes that, Save is
/// clicked; head.json then holds the point moved by the first drag (and only it), on the mesh, marked as the user's.
fn the_window_edits_a_point_and_saves_it(dir: &Path, head: &Path) {
    let has_xvfb = Command::new("sh")
        .args(["-c", "command -v xvfb-run && command -v xauth"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_xvfb {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true and no xvfb-run/xauth: the editor test cannot run"
        );
        eprintln!("skipping the editor: xvfb-run or xauth missing (./run test installs them)");
        return;
    }
    let read = |p: &Path| -> serde_json::Value { serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap() };
    let before = read(&head.join("head.json"));
    let home = dir.join("home");
    std::fs::create_dir_all(&home).unwrap();
    std::fs::write(home.join(".asoundrc"), "pcm.!default { type null }\n").unwrap();
    let shots = dir.join("edit-shots");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_hypoface"))
        .args(["play", "--mute", "--edit-points", "--head"])
        .arg(head)
        .arg("--shots")
        .arg(&shots)
        .env("HOME", &home)
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("runs xvfb-run");
    assert!(
        out.status.success(),
        "the editor failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = read(&shots.join("report.json"));
    let edit = &report["edit"];
    assert_eq!(edit["point"], "9.3", "{report}");
    assert!(edit["rebinds"].as_u64().unwrap() >= 1, "{edit}");
    assert_eq!(edit["unsaved"], false, "{edit}");
    // Dragged a second time and undone with Ctrl+Z: the point is back where the first drag left it (what is saved),
    // and the second drag can be redone.
    let undo = &edit["undo"];
    let at = |k: &str| {
        let p = &undo[k];
        glam::Vec3::new(
            p[0].as_f64().unwrap() as f32,
            p[1].as_f64().unwrap() as f32,
            p[2].as_f64().unwrap() as f32,
        )
    };
    let (first, second, undone) = (at("after_first"), at("after_second"), at("after_undo"));
    assert!(
        (second - first).length() > 4.0,
        "the second drag moved it: {first} → {second}"
    );
    assert!(
        (undone - first).length() < 1e-4,
        "undone: {undone}, first drag: {first}"
    );
    assert_eq!(undo["can_redo"], true, "{undo}");
    let after = read(&head.join("head.json"));
    let point = |v: &serde_json::Value, id: &str| {
        let p = &v["feature_points_mpeg4"][id];
        glam::Vec3::new(
            p[0].as_f64().unwrap() as f32,
            p[1].as_f64().unwrap() as f32,
            p[2].as_f64().unwrap() as f32,
        )
    };
    let (was, now) = (point(&before, "9.3"), point(&after, "9.3"));
    // Dragged 8 mm up the screen: it went up the bridge, on the surface (so back into the face a little).
    assert!((now.y - was.y - 8.0).abs() < 1.0, "{was} → {now}");
    assert!(now.z < was.z && (now.x - was.x).abs() < 1.0, "{was} → {now}");
    assert_eq!(after["edited"], serde_json::json!(["9.3"]));
    assert_eq!(after["confidence"]["9.3"], 1.0);
    assert_eq!(after["cues"]["9.3"], serde_json::json!(["edited"]));
    for (id, _) in before["feature_points_mpeg4"].as_object().unwrap() {
        if id != "9.3" {
            assert_eq!(
                before["feature_points_mpeg4"][id], after["feature_points_mpeg4"][id],
                "{id} moved"
            );
        }
    }
    // On the mesh: within a hair of one of its triangles.
    let saved = hypoface::import::ImportedHead::read_dir(head).unwrap();
    let nearest = saved
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| saved.positions[i as usize]);
            point_triangle_distance(now, a, b, c)
        })
        .fold(f32::INFINITY, f32::min);
    assert!(nearest < 0.01, "the edited point is {nearest} mm off the mesh");
    // The saved head still binds and talks; the pictures differ where the point moved.
    let (code, stdout, err) = hypoface(&["bind", "--head", head.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("\"head\":\"imported\""), "{stdout}");
    let a = image::open(shots.join("neutral.png")).unwrap().to_rgba8();
    let b = image::open(shots.join("edited.png")).unwrap().to_rgba8();
    let differing = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
    assert!(differing > 20, "the edit changed {differing} pixels");
}

/// The distance from `p` to triangle `abc` (Ericson's closest point on a triangle).
fn point_triangle_distance(p: glam::Vec3, a: glam::Vec3, b: glam::Vec3, c: glam::Vec3) -> f32 {
    let (ab, ac, ap) = (b - a, c - a, p - a);
    let (d1, d2) = (ab.dot(ap), ac.dot(ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return ap.length();
    }
    let bp = p - b;
    let (d3, d4) = (ab.dot(bp), ac.dot(bp));
    if d3 >= 0.0 && d4 <= d3 {
        return bp.length();
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return (p - (a + ab * (d1 / (d1 - d3)))).length();
    }
    let cp = p - c;
    let (d5, d6) = (ab.dot(cp), ac.dot(cp));
    if d6 >= 0.0 && d5 <= d6 {
        return cp.length();
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return (p - (a + ac * (d2 / (d2 - d6)))).length();
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).length();
    }
    let denom = 1.0 / (va + vb + vc);
    (p - (a + ab * (vb * denom) + ac * (vc * denom))).length()
}

/// A mask open at rest (a scan's filled mouth, the jaw a little open): its corners are found where the fill's rim
/// runs out, the fill is cut open, the lips are closed at rest, and every bilabial seals to the pixel: no teeth,
/// gums, tongue or mouth cavity seen between the lips on its best frame, nor at rest (stop 31: with the corners at
/// the opening's tips and the lips closed through the net alone, a crescent of teeth showed between the tips and
/// the midpoints on every frame, 159-273 px; with the lips' edges meeting exactly on the line rather than a hair
/// past it, 3 of 253 bilabials still showed up to 3 px and the face at rest 28 px through the seam).
#[test]
fn a_mask_open_at_rest_is_cut_open_and_its_lips_seal_to_the_pixel() {
    let dir = scratch("open-mask");
    let head = variant_head(&VariantSpec {
        settings: vec!["mouth_width=55".into(), "upper_lip_height=10".into()],
        cell_mm: 1.8,
        units: Units::Mm,
        turn: glam::Quat::from_rotation_y(0.15),
        offset: glam::Vec3::new(0.0, -30.0, 4.0),
        eyes: false,
        body_vertices: 0,
        levels: 2,
        filled_mouth_open_jaw: Some(250.0),
        filled_eyes: false,
    })
    .unwrap();
    let file = dir.join("mask.obj");
    std::fs::write(&file, &head.obj).unwrap();
    let out = dir.join("head");
    let v = import_json(&file, &out);
    assert_eq!(v["mouth"], "cut", "{v}");
    for corner in ["2.4", "2.5"] {
        assert_eq!(v["cues"][corner], serde_json::json!(["fill rim"]), "{}", v["cues"]);
    }
    let s = seal_json(&out);
    assert_eq!(s[0]["sealed"], s[0]["bilabials"], "{s}");
    assert_eq!(s[0]["pixel_sealed"], s[0]["bilabials"], "{s}");
    assert_eq!(s[0]["neutral_inner_mouth_pixels"], 0, "{s}");
    assert!(
        s[0]["median_open_vowel_inner_mouth_pixels"].as_f64().unwrap() > 1000.0,
        "{s}"
    );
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
        cube.to_str().unwrap(),
        "--node",
        "Head",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("no node, mesh or group is named \"Head\""), "{err}");
    assert!(!out.exists());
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
