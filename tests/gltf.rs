//! glTF out, checked by real clients: the Khronos glTF validator, three.js in node and three.js in headless
//! Chromium (WebGL on SwiftShader). `./run test` installs them (npm packages pinned in `tests/js/package.json`, into
//! an ignored cache linked as `tests/js/node_modules`; Debian's `chromium`).
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "test code: a failure is a failing test"
)]

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

fn js_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/js")
}

/// Whether node and the pinned packages are there; under CI=true their absence fails the test.
fn has_node_clients() -> bool {
    let ok = js_dir().join("node_modules/three/package.json").exists()
        && js_dir().join("node_modules/gltf-validator/package.json").exists()
        && Command::new("node")
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true and no node or no tests/js/node_modules: ./run test installs them"
        );
        eprintln!("skipping: node or tests/js/node_modules missing (./run test installs them)");
    }
    ok
}

fn has_chromium() -> bool {
    let ok = Command::new("chromium")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true and no chromium: ./run test installs it"
        );
        eprintln!("skipping: chromium missing (./run test installs it)");
    }
    ok
}

fn hypoface(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_hypoface"))
        .args(args)
        .output()
        .expect("runs hypoface");
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "hypoface {args:?} failed: {stdout}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

/// Runs a script of tests/js with node and parses the JSON it prints (its last line).
fn node(script: &str, args: &[&str]) -> (bool, Value) {
    let out = Command::new("node")
        .arg(js_dir().join(script))
        .args(args)
        .output()
        .expect("runs node");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().unwrap_or_default();
    let v = serde_json::from_str(last).unwrap_or_else(|e| {
        panic!(
            "node {script}: no JSON ({e}): {stdout}{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    (out.status.success(), v)
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hypoface-gltf-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const ARKIT_SAMPLE: [&str; 8] = [
    "eyeBlinkLeft",
    "eyeLookOutRight",
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthSmileLeft",
    "browInnerUp",
    "tongueOut",
];

/// The default head's neutral feature point `id` (mm), from the committed sidecar.
fn neutral_point(id: &str) -> [f64; 3] {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/head.json");
    let v: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    let p = v["feature_points"][id]["position"].as_array().unwrap();
    [0, 1, 2].map(|i| p[i].as_f64().unwrap())
}

fn validate(glb: &Path) -> Value {
    let (ok, v) = node("validate.mjs", &[glb.to_str().unwrap()]);
    assert!(ok, "the Khronos validator reports errors or warnings: {v}");
    assert_eq!(v["errors"], 0, "{v}");
    assert_eq!(v["warnings"], 0, "{v}");
    v
}

#[test]
fn head_blendshapes_writes_a_valid_arkit_avatar_in_metres_that_three_js_reads() {
    if !has_node_clients() {
        return;
    }
    let dir = temp_dir("avatar");
    let glb = dir.join("avatar.glb");
    let summary: Value = serde_json::from_str(&hypoface(&[
        "head",
        "blendshapes",
        "--out",
        glb.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    assert_eq!(summary["shapes"], 67);
    validate(&glb);
    let (ok, v) = node("three_node.mjs", &[glb.to_str().unwrap()]);
    assert!(ok, "{v}");
    let meshes = v["meshes"].as_array().unwrap();
    // Every mesh carries the 67 targets (a drop-in avatar: jawOpen opens the lower teeth, eyeLook turns the eyes).
    for m in meshes {
        let names: Vec<&str> = m["names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        assert_eq!(names.len(), 67, "{}: {names:?}", m["name"]);
        for n in ARKIT_SAMPLE
            .iter()
            .chain(&["viseme_sil", "viseme_PP", "viseme_aa", "viseme_U"])
        {
            assert!(names.contains(n), "{}: {n} missing", m["name"]);
        }
    }
    let mut mesh_names: Vec<&str> = meshes.iter().map(|m| m["name"].as_str().unwrap()).collect();
    mesh_names.sort_unstable();
    assert_eq!(mesh_names, ["eye_left", "eye_right", "head", "jaw"]);
    // Metres: an adult head with its neck, well under half a metre (not 281 units).
    let size = v["size_m"].as_array().unwrap();
    let height = size[1].as_f64().unwrap();
    assert!((0.2..0.45).contains(&height), "height {height} m");
    assert!(v["clips"].as_array().unwrap().is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

/// The times (s) of the middle of each phoneme with viseme `v` in a `say` timeline.json, longer than 40 ms.
fn middles(timeline: &Value, visemes: &[u64]) -> Vec<f64> {
    timeline["phonemes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|p| visemes.contains(&p["viseme"].as_u64().unwrap()))
        .map(|p| (p["start_ms"].as_f64().unwrap(), p["end_ms"].as_f64().unwrap()))
        .filter(|(s, e)| e - s > 40.0)
        .map(|(s, e)| (s + e) / 2000.0)
        .collect()
}

/// The frames at the middles of a performance's bilabials and open vowels (A:, e, Q; snapped to frame times), and
/// three.js playing the clip in `glb` at those frames with the head's vertices nearest `upper` and `lower` (metres,
/// at rest) followed: (bilabial frames, vowel frames, all frames in that order, three_node.mjs's report).
fn play_at_bilabials_and_vowels(
    glb: &Path,
    timeline: &Value,
    fps: f64,
    upper: [f64; 3],
    lower: [f64; 3],
) -> (Vec<usize>, Vec<usize>, Vec<usize>, Value) {
    let frame_at = |t: f64| (t * fps).round() as usize;
    let bilabials: Vec<usize> = middles(timeline, &[1]).into_iter().map(frame_at).collect();
    let vowels: Vec<usize> = middles(timeline, &[10, 11, 13]).into_iter().map(frame_at).collect();
    assert!(bilabials.len() >= 5 && vowels.len() >= 3, "{bilabials:?} {vowels:?}");
    let frames: Vec<usize> = bilabials.iter().chain(&vowels).copied().collect();
    let times: Vec<String> = frames.iter().map(|&k| format!("{}", k as f64 / fps)).collect();
    let arg = |p: [f64; 3]| format!("{},{},{}", p[0], p[1], p[2]);
    let (ok, three) = node(
        "three_node.mjs",
        &[
            glb.to_str().unwrap(),
            "--points",
            &format!("{};{}", arg(upper), arg(lower)),
            "--times",
            &times.join(","),
        ],
    );
    assert!(ok, "{three}");
    (bilabials, vowels, frames, three)
}

#[test]
fn say_gltf_is_valid_and_plays_in_three_js_as_hypoface_moves_the_face() {
    if !has_node_clients() {
        return;
    }
    let dir = temp_dir("say");
    let glb = dir.join("speech.glb");
    let out = hypoface(&[
        "say",
        "Bob met Pam by the map.",
        "--out",
        dir.to_str().unwrap(),
        "--gltf",
        glb.to_str().unwrap(),
        "--png",
        "--size",
        "64x64",
        "--cpu",
    ]);
    assert!(out.contains("glTF clip of"), "{out}");
    let v = validate(&glb);
    assert_eq!(v["animations"], 1, "{v}");
    // The WAV beside the clip, as long as it.
    let wav = hound::WavReader::open(dir.join("speech.wav")).unwrap();
    let audio_s = f64::from(wav.duration()) / f64::from(wav.spec().sample_rate);
    let timeline: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("timeline.json")).unwrap()).unwrap();
    let points: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("feature_points.json")).unwrap()).unwrap();
    let fps = points["fps"].as_f64().unwrap();
    // The outer lip midpoints (8.1 upper, 8.2 lower), at rest, in metres.
    let mm = |id: &str| neutral_point(id).map(|x| x * 1e-3);
    let arg = |p: [f64; 3]| format!("{},{},{}", p[0], p[1], p[2]);
    let (bilabials, vowels, frames, three) = play_at_bilabials_and_vowels(&glb, &timeline, fps, mm("8.1"), mm("8.2"));
    let clip = &three["clips"][0];
    let clip_s = clip["duration_s"].as_f64().unwrap();
    assert!((clip_s - audio_s).abs() < 1e-3, "clip {clip_s} s, audio {audio_s} s");
    let tracks: Vec<&str> = clip["tracks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|t| t.as_str().unwrap())
        .collect();
    for t in [
        "head.morphTargetInfluences",
        "head.quaternion",
        "jaw.quaternion",
        "eye_left.quaternion",
    ] {
        assert!(tracks.contains(&t), "{t} missing from {tracks:?}");
    }
    for n in &three["nearest"].as_array().unwrap()[..2] {
        assert!(n["distance_m"].as_f64().unwrap() < 1e-5, "{n}");
    }
    // three.js puts the lip midpoints where hypoface's own deformation has them (feature_points.json, mm, the
    // head's rotation included), and the lips meet at bilabials and part at open vowels.
    let rest_gap = (0..3)
        .map(|i| (mm("8.1")[i] - mm("8.2")[i]).powi(2))
        .sum::<f64>()
        .sqrt();
    let mut worst_mm = 0.0f64;
    for (s, &k) in three["samples"].as_array().unwrap().iter().zip(&frames) {
        let ours = &points["frames"][k]["points"];
        for (i, id) in ["8.1", "8.2"].iter().enumerate() {
            let p = s["points"][i].as_array().unwrap();
            let d = (0..3)
                .map(|c| (p[c].as_f64().unwrap() * 1e3 - ours[*id][c].as_f64().unwrap()).powi(2))
                .sum::<f64>()
                .sqrt();
            worst_mm = worst_mm.max(d);
        }
        let gap_mm = (s["gap_m"].as_f64().unwrap() - rest_gap) * 1e3;
        if bilabials.contains(&k) {
            assert!(
                gap_mm < 1.5,
                "frame {k} (bilabial): the lips are {gap_mm:.2} mm further apart than at rest"
            );
            assert!(s["mouthClose"].as_f64().unwrap() > 0.0, "frame {k}: {s}");
        } else {
            assert!(
                gap_mm > 4.0,
                "frame {k} (open vowel): the lips part only {gap_mm:.2} mm"
            );
        }
    }
    eprintln!("three.js against hypoface's own lip midpoints: worst {worst_mm:.2} mm");
    assert!(
        worst_mm < 2.5,
        "three.js puts a lip midpoint {worst_mm:.2} mm from hypoface's"
    );

    // The same clip in headless Chromium: rest, an open vowel, a bilabial, rendered by three.js in WebGL.
    if has_chromium() {
        let t_vowel = vowels[0] as f64 / fps;
        let t_bilabial = bilabials[bilabials.len() / 2] as f64 / fps;
        let mouth = neutral_point("2.2").map(|x| x * 1e-3);
        let url = format!(
            "file://{}?glb=file://{}&mouth={}&times={t_vowel},{t_bilabial}",
            js_dir().join("page.html").canonicalize().unwrap().display(),
            glb.display(),
            arg(mouth)
        );
        let chromium = |what: &str| {
            Command::new("chromium")
                .args([
                    "--headless",
                    "--no-sandbox",
                    "--use-angle=swiftshader",
                    "--enable-unsafe-swiftshader",
                    "--allow-file-access-from-files",
                    "--virtual-time-budget=30000",
                    "--window-size=960,320",
                    what,
                    &url,
                ])
                .current_dir(&dir)
                .output()
                .expect("runs chromium")
        };
        let dom = String::from_utf8_lossy(&chromium("--dump-dom").stdout).into_owned();
        let json = dom
            .split("<pre id=\"result\">")
            .nth(1)
            .and_then(|s| s.split("</pre>").next())
            .unwrap_or_default()
            .replace("&quot;", "\"")
            .replace("&amp;", "&");
        let r: Value = serde_json::from_str(&json).unwrap_or_else(|e| panic!("no result from the page ({e}): {dom}"));
        assert_eq!(r["ok"], true, "{r}");
        assert_eq!(r["morph_targets"], 67, "{r}");
        let stat = |i: usize, k: &str| r["stats"][i][k].as_f64().unwrap();
        let (vowel_diff, bilabial_diff) = (stat(1, "mean_abs_diff"), stat(2, "mean_abs_diff"));
        let (rest_dark, vowel_dark, bilabial_dark) =
            (stat(0, "dark_pixels"), stat(1, "dark_pixels"), stat(2, "dark_pixels"));
        eprintln!(
            "chromium: mouth region differs from rest by {vowel_diff:.1} (vowel) and {bilabial_diff:.1} (bilabial); dark pixels {rest_dark} / {vowel_dark} / {bilabial_dark}"
        );
        assert!(vowel_diff > 6.0, "{r}");
        assert!(bilabial_diff < vowel_diff / 3.0, "{r}");
        assert!(
            vowel_dark > rest_dark + 300.0,
            "the open vowel shows no mouth opening: {r}"
        );
        assert!(
            (bilabial_dark - rest_dark).abs() < 100.0,
            "the bilabial shows an opening: {r}"
        );
        let shot = dir.join("three.png");
        chromium(&format!("--screenshot={}", shot.display()));
        assert!(std::fs::metadata(&shot).is_ok_and(|m| m.len() > 1000), "no screenshot");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_gltf_path_that_cannot_be_written_is_a_clear_error_and_leaves_nothing() {
    let dir = temp_dir("bad");
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_hypoface"))
            .args(args)
            .output()
            .unwrap();
        (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
    };
    let txt = dir.join("speech.txt");
    let (ok, err) = run(&[
        "say",
        "Hi.",
        "--out",
        dir.to_str().unwrap(),
        "--gltf",
        txt.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("written as .glb"), "{err}");
    assert!(!dir.join("speech.wav").exists(), "refused before anything was written");
    let missing = dir.join("no/such/folder/speech.glb");
    let (ok, err) = run(&["head", "blendshapes", "--out", "/proc/version/x.glb"]);
    assert!(!ok && err.contains("/proc/version"), "{err}");
    let (ok, err) = run(&[
        "say",
        "Hi.",
        "--out",
        dir.to_str().unwrap(),
        "--gltf",
        missing.to_str().unwrap(),
        "--png",
        "--size",
        "32x32",
        "--cpu",
    ]);
    assert!(!ok && err.contains("no/such/folder"), "{err}");
    assert!(!missing.exists());
    let (ok, err) = run(&["bench", "gltf", "--fps", "0"]);
    assert!(!ok && err.contains("--fps"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// A re-meshed variant of the default head written as a glTF avatar with two blend shapes of its own (mouthWide,
/// browLift), imported into `dir/head`; checks the import's summary names them.
fn import_variant_with_shapes(dir: &Path) -> PathBuf {
    use hypoface::import::test_heads::{VariantSpec, scene_glb, variant_head};
    let built = variant_head(&VariantSpec {
        settings: vec!["mouth_width=51".into()],
        cell_mm: 2.2,
        units: hypoface::import::Units::Cm,
        turn: glam::Quat::from_rotation_y(0.4),
        offset: glam::Vec3::new(0.0, 160.0, 0.0),
        eyes: true,
        body_vertices: 0,
        levels: 2,
        filled_mouth_open_jaw: None,
        filled_eyes: false,
    })
    .unwrap();
    let scene = hypoface::import::Scene::from_bytes("variant.obj", built.obj.as_bytes()).unwrap();
    let widen = |p: glam::Vec3| glam::Vec3::new(0.05 * p.x.signum(), 0.0, 0.0);
    let lift = |p: glam::Vec3| glam::Vec3::new(0.0, 0.02 * (p.y * 0.2).sin(), 0.0);
    let source = dir.join("avatar.glb");
    std::fs::write(
        &source,
        scene_glb(&scene, &[("mouthWide", &widen), ("browLift", &lift)]),
    )
    .unwrap();
    let out = dir.join("head");
    let summary: Value = serde_json::from_str(&hypoface(&[
        "head",
        "import",
        source.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    assert_eq!(summary["morph_targets"], serde_json::json!(["mouthWide", "browLift"]));
    out
}

/// An imported head's saved mesh (`head import` → DIR/head.glb): valid for the Khronos validator, in metres, and
/// three.js finds the file's own blend shapes on it again; `head blendshapes --head DIR` exports it as an avatar
/// with the 67 generated shapes and the file's own.
#[test]
fn an_imported_heads_glb_is_valid_and_keeps_the_files_blend_shapes() {
    if !has_node_clients() {
        return;
    }
    let dir = temp_dir("imported");
    let out = import_variant_with_shapes(&dir);
    let glb = out.join("head.glb");
    validate(&glb);
    let (ok, v) = node("three_node.mjs", &[glb.to_str().unwrap()]);
    assert!(ok, "{v}");
    for m in v["meshes"].as_array().unwrap() {
        assert_eq!(
            m["names"],
            serde_json::json!(["mouthWide", "browLift"]),
            "{}",
            m["name"]
        );
    }
    let height = v["size_m"][1].as_f64().unwrap();
    assert!((0.15..0.45).contains(&height), "height {height} m");

    // Exported again as a blend-shape avatar: the 67 generated shapes and the file's own two, valid, read by three.js.
    let avatar = dir.join("avatar-out.glb");
    let summary: Value = serde_json::from_str(&hypoface(&[
        "head",
        "blendshapes",
        "--head",
        out.to_str().unwrap(),
        "--out",
        avatar.to_str().unwrap(),
        "--json",
    ]))
    .unwrap();
    assert_eq!(summary["shapes"], 69, "{summary}");
    assert_eq!(summary["kept_from_file"], serde_json::json!(["mouthWide", "browLift"]));
    validate(&avatar);
    let (ok, v) = node("three_node.mjs", &[avatar.to_str().unwrap()]);
    assert!(ok, "{v}");
    for m in v["meshes"].as_array().unwrap() {
        let names: Vec<&str> = m["names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        assert_eq!(names.len(), 69, "{}", m["name"]);
        for n in ["jawOpen", "viseme_PP", "mouthWide", "browLift"] {
            assert!(names.contains(&n), "{}: {n} missing", m["name"]);
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// `say --head DIR --gltf`: an imported head's performance as a clip, with the 67 generated shapes and the file's own
/// two (kept at weight 0: neither has an ARKit name), valid, and three.js plays it as hypoface does: the lips (the
/// head's vertices nearest its own 8.1 and 8.2) meet at bilabials and part at open vowels.
#[test]
fn say_gltf_with_an_imported_head_keeps_its_blend_shapes_and_plays_in_three_js() {
    if !has_node_clients() {
        return;
    }
    let dir = temp_dir("say-imported");
    let head = import_variant_with_shapes(&dir);
    let glb = dir.join("speech.glb");
    let say = dir.join("say");
    let printed = hypoface(&[
        "say",
        "Bob met Pam by the map.",
        "--head",
        head.to_str().unwrap(),
        "--out",
        say.to_str().unwrap(),
        "--gltf",
        glb.to_str().unwrap(),
        "--png",
        "--size",
        "64x64",
        "--cpu",
    ]);
    assert!(
        printed.contains("69 morph targets, the file's own kept: mouthWide browLift"),
        "{printed}"
    );
    let v = validate(&glb);
    assert_eq!(v["animations"], 1, "{v}");
    let saved: Value = serde_json::from_str(&std::fs::read_to_string(head.join("head.json")).unwrap()).unwrap();
    let rest = |id: &str| -> [f64; 3] {
        let p = &saved["feature_points_mpeg4"][id];
        [0, 1, 2].map(|i| p[i].as_f64().unwrap() * 1e-3)
    };
    let timeline: Value = serde_json::from_str(&std::fs::read_to_string(say.join("timeline.json")).unwrap()).unwrap();
    let (bilabials, _, frames, three) = play_at_bilabials_and_vowels(&glb, &timeline, 30.0, rest("8.1"), rest("8.2"));
    // The face's mesh carries the shapes (the jaw, teeth and eyes are rigid parts on nodes of their own).
    for m in three["meshes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["name"] == "head")
    {
        let names: Vec<&str> = m["names"]
            .as_array()
            .unwrap()
            .iter()
            .map(|n| n.as_str().unwrap())
            .collect();
        assert_eq!(names.len(), 69, "{}", m["name"]);
        for n in ["jawOpen", "mouthClose", "mouthWide", "browLift"] {
            assert!(names.contains(&n), "{}: {n} missing", m["name"]);
        }
    }
    let tracks = three["clips"][0]["tracks"].to_string();
    for t in ["head.morphTargetInfluences", "jaw.quaternion"] {
        assert!(tracks.contains(t), "{t} missing from {tracks}");
    }
    // The lip points lie on the imported mesh: their nearest vertices are within a triangle's size.
    let nearest = three["nearest"].as_array().unwrap();
    for n in &nearest[..2] {
        assert!(n["distance_m"].as_f64().unwrap() < 3e-3, "{n}");
    }
    let samples = three["samples"].as_array().unwrap();
    let gap = |s: &Value| s["gap_m"].as_f64().unwrap() * 1e3;
    let rest_gap = {
        let (a, b) = (rest("8.1"), rest("8.2"));
        ((0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>()).sqrt() * 1e3
    };
    let mut report = Vec::new();
    for (s, &k) in samples.iter().zip(&frames) {
        let g = gap(s);
        report.push(format!("{k}:{g:.1}"));
        if bilabials.contains(&k) {
            assert!(
                g < rest_gap + 2.5,
                "frame {k} (bilabial): the lips {g:.2} mm apart (rest {rest_gap:.2})"
            );
            assert!(s["mouthClose"].as_f64().unwrap() > 0.0, "frame {k}: {s}");
        } else {
            assert!(
                g > rest_gap + 4.0,
                "frame {k} (open vowel): the lips {g:.2} mm apart (rest {rest_gap:.2})"
            );
        }
    }
    eprintln!(
        "imported head in three.js: lip gap at rest {rest_gap:.1} mm; per frame (mm) {}",
        report.join(" ")
    );
    std::fs::remove_dir_all(&dir).ok();
}
