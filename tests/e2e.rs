//! End-to-end tests: they run the real `hypoface` binary (this file is the player crate's `e2e` test target).
#![allow(
    clippy::expect_used,
    clippy::unwrap_used,
    clippy::panic,
    reason = "test code: a failure is a failing test"
)]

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
    let (code, out, err) = hypoface(&["bind", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["head"], "default");
    assert!(v["vertices"].as_u64().unwrap() > 20_000);
    assert_eq!(v["patches"], 50);
    // The rigid parts (teeth, gums, tongue, eyes) stay unbound; the skin binds.
    let unbound = v["unbound"].as_u64().unwrap();
    assert!(unbound > 0 && unbound < v["vertices"].as_u64().unwrap() / 10);
    let (code, out, _) = hypoface(&["bind", "--synthetic", "5000", "--json"]);
    assert_eq!(code, 0);
    let s: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(s["unbound"], 0);
    assert_eq!(s["bound"], s["vertices"]);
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
    for k in ["ours_vertices_per_s", "blendshape52_vertices_per_s", "ratio"] {
        assert!(v[k].as_f64().unwrap() > 0.0, "{k}");
    }
}

#[test]
fn a_missing_head_file_is_a_clear_error() {
    let (code, _, err) = hypoface(&["bind", "--head", "/nonexistent/head.json"]);
    assert_ne!(code, 0);
    assert!(err.contains("/nonexistent/head.json"), "{err}");
}

fn shared_fixture(name: &str) -> Option<std::path::PathBuf> {
    // The project's shared reference folder beside the checkout, or $HYPOFACE_SHARED (as the fap-codec tests read it).
    let shared = std::env::var_os("HYPOFACE_SHARED")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let p = shared.join("fixtures/fap/xface").join(name);
    if p.is_file() {
        return Some(p);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "{} missing under CI=true",
        p.display()
    );
    None
}

#[test]
fn fap_check_and_dump_read_a_real_xface_file() {
    let Some(p) = shared_fixture("joy.fap") else {
        return;
    };
    let p = p.to_str().unwrap();
    let (code, out, err) = hypoface(&["fap", "check", p, "--strict"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("ok"), "{out}");
    let (code, out, err) = hypoface(&["fap", "dump", p, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["version"], "2.1");
    assert_eq!(v["fps"], 25.0);
    let frames = v["frames"].as_array().unwrap();
    assert!(frames.len() > 100);
    assert!(frames[1]["faps"]["3"].is_number());
    assert!(frames[1]["viseme"].is_null());
}

#[test]
fn fap_check_reports_file_line_and_column() {
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.fap");
    let mask: Vec<&str> = (1..=68).map(|i| if i == 3 { "1" } else { "0" }).collect();
    std::fs::write(&bad, format!("2.1 bad 25 1\n{}\n0 twelve\n", mask.join(" "))).unwrap();
    let (code, _, err) = hypoface(&["fap", "check", bad.to_str().unwrap(), "--strict"]);
    assert_eq!(code, 1);
    assert!(err.starts_with(&format!("{}:3:3: ", bad.display())), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn phonemes_json_has_the_documented_shape() {
    let (code, out, err) = hypoface(&["phonemes", "Bob met Pam by the map.", "--tracks", "30", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["sample_rate"], 22050);
    let ph = v["phonemes"].as_array().unwrap();
    assert!(ph.len() > 10);
    assert_eq!(ph.last().unwrap()["end_ms"], v["duration_ms"]);
    let b = ph.iter().find(|p| p["symbol"] == "b").unwrap();
    assert_eq!(b["viseme"], 1);
    assert_eq!(b["word"], "Bob");
    assert!(v["unknown"].as_array().unwrap().is_empty());
    let frames = v["tracks"]["frames"].as_array().unwrap();
    let expect = (v["duration_ms"].as_f64().unwrap() * 30.0 / 1000.0).ceil() as usize + 1;
    assert_eq!(frames.len(), expect);
    assert_eq!(frames[0].as_array().unwrap().len(), 8);
}

#[test]
fn speak_writes_a_wav_and_voices_lists() {
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-wav-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let wav = dir.join("hello.wav");
    let (code, _, err) = hypoface(&["speak", "Hello there.", "--wav", wav.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let r = hound::WavReader::open(&wav).unwrap();
    assert_eq!(
        (r.spec().sample_rate, r.spec().channels, r.spec().bits_per_sample),
        (22050, 1, 16)
    );
    assert!(r.duration() > 22050 / 2);
    let _ = std::fs::remove_dir_all(&dir);
    let (code, out, _) = hypoface(&["voices"]);
    assert_eq!(code, 0);
    assert!(out.lines().count() > 50);
    let (code, _, err) = hypoface(&["phonemes", "Hi.", "--voice", "nope-nope"]);
    assert_ne!(code, 0);
    assert!(err.contains("available voices"), "{err}");
    let (code, _, err) = hypoface(&["phonemes", ""]);
    assert_ne!(code, 0);
    assert!(err.contains("empty"), "{err}");
}

#[test]
fn lips_to_fap_reproduces_figure_9_and_rejects_bad_parameters() {
    let (code, out, err) = hypoface(&[
        "lips-to-fap",
        "--mouth-width",
        "0",
        "--mouth-height",
        "243",
        "--mouth-upturn",
        "153",
        "--jaw-open",
        "32",
        "--teeth-upper",
        "0",
        "--teeth-lower",
        "0",
        "--tongue",
        "0",
        "--lip-tension",
        "48",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let depth = v["intermediate"]["lip_depth_mw"].as_f64().unwrap();
    assert!((depth - 75.66).abs() < 0.01, "{depth}");
    let fapu = &v["fapu"];
    let mw0 = fapu["MW0"].as_f64().unwrap();
    let mns0 = fapu["MNS0"].as_f64().unwrap();
    let push_t = v["faps"].as_array().unwrap().iter().find(|f| f["id"] == 17).unwrap();
    assert_eq!(push_t["name"], "push_t_lip");
    assert_eq!(push_t["unit"], "MNS");
    assert!((push_t["value"].as_f64().unwrap() - depth * mw0 / mns0).abs() < 0.05);
    let (code, _, err) = hypoface(&["lips-to-fap", "--jaw-open", "256"]);
    assert_ne!(code, 0);
    assert!(err.contains("--jaw-open 256"), "{err}");
}

#[test]
fn head_render_writes_the_views_and_figures() {
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-head-{}", std::process::id()));
    let (code, out, err) = hypoface(&["head", "render", "--out", dir.to_str().unwrap(), "--overlay"]);
    assert_eq!(code, 0, "{err}");
    for f in [
        "front.png",
        "three_quarter.png",
        "side.png",
        "fig10_front_stretch.png",
        "fig11_w_side.png",
    ] {
        assert!(dir.join(f).is_file(), "{f}: {out}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn gpu_check_on_the_default_head() {
    let (code, out, err) = hypoface(&["gpu-check", "--frames", "6", "--json"]);
    if code == 3 {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true and no GPU adapter: {err}"
        );
        eprintln!("skipping: no GPU adapter: {err}");
        return;
    }
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["head"], "default");
    assert!(v["max_rel_err"].as_f64().unwrap() <= 1e-5);
    assert!(v["vertices"].as_u64().unwrap() > 20_000);
}

#[test]
fn say_writes_every_output_in_sync_and_the_lips_close_on_bilabials() {
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-say-{}", std::process::id()));
    let d = dir.to_str().unwrap();
    let (code, out, err) = hypoface(&[
        "say",
        "Bob met Pam by the map.",
        "--out",
        d,
        "--size",
        "160x90",
        "--png",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("feature_points.json"), "{out}");
    let fps = 30.0;
    // Audio.
    let wav = hound::WavReader::open(dir.join("speech.wav")).unwrap();
    let audio_ms = wav.duration() as f64 * 1000.0 / wav.spec().sample_rate as f64;
    // Timeline.
    let tl: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("timeline.json")).unwrap()).unwrap();
    let tl_ms = tl["duration_ms"].as_f64().unwrap();
    // FAP file, read strictly by our own reader (as `hypoface fap check --strict` does).
    let (code, _, err) = hypoface(&["fap", "check", dir.join("speech.fap").to_str().unwrap(), "--strict"]);
    assert_eq!(code, 0, "{err}");
    let (_, dump, _) = hypoface(&["fap", "dump", dir.join("speech.fap").to_str().unwrap(), "--json"]);
    let fap: serde_json::Value = serde_json::from_str(&dump).unwrap();
    let fap_ms = fap["frames"].as_array().unwrap().len() as f64 * 1000.0 / fps;
    // Video frames.
    let pngs = std::fs::read_dir(&dir)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().ends_with(".png"))
        .count();
    let video_ms = pngs as f64 * 1000.0 / fps;
    let frame_ms = 1000.0 / fps;
    for (what, ms) in [("timeline", tl_ms), ("fap", fap_ms), ("video", video_ms)] {
        assert!(
            (ms - audio_ms).abs() <= frame_ms,
            "{what} {ms} ms vs audio {audio_ms} ms"
        );
    }
    // Feature points: lips closed at the centre of each p/b/m, open on the vowels.
    let fp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("feature_points.json")).unwrap()).unwrap();
    let frames = fp["frames"].as_array().unwrap();
    let gap = |t_ms: f64| {
        let k = ((t_ms / frame_ms).round() as usize).min(frames.len() - 1);
        let p = &frames[k]["points"];
        p["2.2"][1].as_f64().unwrap() - p["2.3"][1].as_f64().unwrap()
    };
    let mut closed = 0;
    for p in tl["phonemes"].as_array().unwrap() {
        let centre = (p["start_ms"].as_f64().unwrap() + p["end_ms"].as_f64().unwrap()) / 2.0;
        let len = p["end_ms"].as_f64().unwrap() - p["start_ms"].as_f64().unwrap();
        match p["viseme"].as_u64().unwrap() {
            1 if len >= 25.0 => {
                assert!(
                    gap(centre).abs() < 0.5,
                    "{} at {centre} ms: gap {}",
                    p["symbol"],
                    gap(centre)
                );
                closed += 1;
            }
            10..=14 if len >= 60.0 => assert!(gap(centre) > 2.0, "{} at {centre} ms: gap {}", p["symbol"], gap(centre)),
            _ => {}
        }
    }
    assert!(closed >= 5, "{closed}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_bilabial_of_sentences_set_aside_seals_at_24_30_and_60_fps() {
    // tests/data/seal_heldout.txt was written before the seal was tuned (on tests/data/seal_tuning.txt) and is not
    // tuned on; here at espeak's default rate and at 250 words a minute.
    let sentences = concat!(env!("CARGO_MANIFEST_DIR"), "/../../tests/data/seal_heldout.txt");
    // At 175 wpm the frames are rendered too (a label render of the mouth): no tooth, gum, tongue or mouth-cavity
    // pixel shows between the lips on a sealed frame, while the open vowels show thousands.
    for (rate, pixels) in [("175", true), ("250", false)] {
        let mut args = vec!["bench", "seal", "--sentences", sentences, "--rate", rate, "--json"];
        if pixels {
            args.push("--pixels");
        }
        let (code, out, err) = hypoface(&args);
        assert_eq!(code, 0, "{err}");
        let reports: serde_json::Value = serde_json::from_str(&out).unwrap();
        let reports = reports.as_array().unwrap();
        assert_eq!(reports.len(), 3);
        for r in reports {
            let (n, sealed) = (r["bilabials"].as_u64().unwrap(), r["sealed"].as_u64().unwrap());
            assert!(n > 200, "{r}");
            assert_eq!(sealed, n, "{rate} wpm: {r}");
            assert!(
                r["worst_midpoint_gap_mns0"].as_f64().unwrap() <= 0.05,
                "{rate} wpm: {r}"
            );
            // Every f and v touches the upper teeth at 175 wpm; at 250 wpm a short one may miss its frame at 24 fps.
            let (fv, touching) = (
                r["labiodentals"].as_u64().unwrap(),
                r["labiodentals_touching"].as_u64().unwrap(),
            );
            if pixels {
                assert_eq!(touching, fv, "{rate} wpm: {r}");
            } else {
                assert!(touching * 10 >= fv * 9, "{rate} wpm: {r}");
            }
            if pixels {
                assert_eq!(r["pixel_sealed"].as_u64(), Some(n), "{r}");
                assert_eq!(r["neutral_inner_mouth_pixels"].as_u64(), Some(0), "{r}");
                assert!(
                    r["median_open_vowel_inner_mouth_pixels"].as_f64().unwrap() > 1000.0,
                    "{r}"
                );
            }
        }
    }
}

#[test]
fn a_smiling_sentence_in_markup_smiles_and_seals_every_bilabial() {
    // The issue's own check: <express name='joy'> over a sentence full of b, m and p.
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-joy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ssml = "<speak><express name='joy'>Maybe Bob will bring the map.</express></speak>";
    let lines = dir.join("joy.txt");
    std::fs::write(&lines, format!("{ssml}\n")).unwrap();
    let (code, out, err) = hypoface(&["bench", "seal", "--sentences", lines.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let reports: serde_json::Value = serde_json::from_str(&out).unwrap();
    for r in reports.as_array().unwrap() {
        assert!(r["bilabials"].as_u64().unwrap() >= 5, "{r}");
        assert_eq!(r["sealed"], r["bilabials"], "{r}");
    }
    let (code, _, err) = hypoface(&["say", ssml, "--out", dir.to_str().unwrap(), "--size", "64x48", "--png"]);
    assert_eq!(code, 0, "{err}");
    let (_, dump, _) = hypoface(&["fap", "dump", dir.join("speech.fap").to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&dump).unwrap();
    let frames = v["frames"].as_array().unwrap();
    let joyful: Vec<&serde_json::Value> = frames
        .iter()
        .filter(|f| f["expression"]["select1"] == 1 && f["expression"]["intensity1"] == 63)
        .collect();
    assert!(
        joyful.len() * 2 > frames.len(),
        "{} of {} frames smile fully",
        joyful.len(),
        frames.len()
    );
    // The corners go up and out (the zygomaticus), the cheeks rise.
    for f in &joyful {
        assert!(f["faps"]["12"].as_f64().unwrap() > 100.0, "{f}");
        assert!(f["faps"]["41"].as_f64().unwrap() > 200.0, "{f}");
    }
    // Bad markup is an error with its line and column, and nothing is written.
    let bad = dir.join("bad");
    let (code, _, err) = hypoface(&[
        "say",
        "<speak>\n<express name='glee'>Hi</express></speak>",
        "--out",
        bad.to_str().unwrap(),
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("2:1") && err.contains("glee"), "{err}");
    assert!(!bad.join("speech.wav").exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn say_adds_blinks_nods_and_a_brow_raise_on_questions_unless_switched_off() {
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-behave-{}", std::process::id()));
    let faps_of = |extra: &[&str]| -> Vec<serde_json::Value> {
        let mut args = vec![
            "say",
            "Do you see what I mean?",
            "--out",
            dir.to_str().unwrap(),
            "--size",
            "64x48",
            "--png",
        ];
        args.extend_from_slice(extra);
        let (code, _, err) = hypoface(&args);
        assert_eq!(code, 0, "{err}");
        let (_, dump, _) = hypoface(&["fap", "dump", dir.join("speech.fap").to_str().unwrap(), "--json"]);
        let v: serde_json::Value = serde_json::from_str(&dump).unwrap();
        v["frames"].as_array().unwrap().clone()
    };
    let uses = |frames: &[serde_json::Value], fap: &str| {
        frames.iter().any(|f| f["faps"][fap].as_f64().is_some_and(|v| v != 0.0))
    };
    let on = faps_of(&[]);
    for fap in ["31", "33", "48", "23", "19"] {
        assert!(uses(&on, fap), "FAP {fap} never moves");
    }
    let off = faps_of(&["--no-behaviour"]);
    for fap in ["31", "48", "23", "19"] {
        assert!(!uses(&off, fap), "FAP {fap} moves with --no-behaviour");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Mean absolute difference of two RGBA images over a pixel rectangle [x0, y0, x1, y1].
fn region_diff(a: &image::RgbaImage, b: &image::RgbaImage, r: [f64; 4]) -> f64 {
    let (x0, y0) = (r[0].max(0.0) as u32, r[1].max(0.0) as u32);
    let (x1, y1) = ((r[2] as u32).min(a.width()), (r[3] as u32).min(a.height()));
    let (mut sum, mut n) = (0.0f64, 0.0f64);
    for y in y0..y1 {
        for x in x0..x1 {
            let (p, q) = (a.get_pixel(x, y).0, b.get_pixel(x, y).0);
            sum += (0..3).map(|c| (p[c] as f64 - q[c] as f64).abs()).sum::<f64>() / 3.0;
            n += 1.0;
        }
    }
    sum / n.max(1.0)
}

#[test]
fn the_window_speaks_under_xvfb_on_glow_with_the_head_on_its_own_device() {
    window_speaks("glow");
}

#[test]
fn the_window_speaks_under_xvfb_with_the_head_on_eframes_wgpu_device() {
    window_speaks("wgpu");
}

#[test]
fn the_window_plays_a_fap_file_with_its_wav_under_xvfb() {
    if !has_xvfb() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-window-fap-{}", std::process::id()));
    let said = dir.join("said");
    let (code, _, err) = hypoface(&[
        "say",
        "Bob met Pam by the map.",
        "--out",
        said.to_str().unwrap(),
        "--size",
        "64x36",
        "--png",
    ]);
    assert_eq!(code, 0, "{err}");
    let shots = dir.join("shots");
    let report = window_plays(&said.join("speech.fap"), &shots);
    // The WAV beside the .fap came with it; the FAP stream and the audio agree within a frame.
    let wav = hound::WavReader::open(said.join("speech.wav")).unwrap();
    let audio_ms = wav.duration() as f64 * 1000.0 / wav.spec().sample_rate as f64;
    assert!((report["audio_ms"].as_f64().expect("the .wav was loaded") - audio_ms).abs() < 1e-6);
    let duration = report["duration_ms"].as_f64().unwrap();
    assert!((duration - audio_ms).abs() <= 1000.0 / 30.0, "{duration} vs {audio_ms}");
    let first = image::open(shots.join("neutral.png")).unwrap().to_rgba8();
    let open = image::open(shots.join("speech.png")).unwrap().to_rgba8();
    let mouth = report["mouth_px"].as_array().unwrap();
    let r = [0, 1, 2, 3].map(|i| mouth[i].as_f64().unwrap());
    let d = region_diff(&first, &open, r);
    assert!(d > 6.0, "mouth region barely changed while the .fap played: {d:.2}");
    // The same speech as a recording with its transcript beside it: the window aligns it and plays it.
    std::fs::write(said.join("speech.txt"), "Bob met Pam by the map.").unwrap();
    let shots = dir.join("shots-recording");
    let report = window_plays(&said.join("speech.wav"), &shots);
    assert!((report["audio_ms"].as_f64().expect("the recording was loaded") - audio_ms).abs() < 1e-6);
    let first = image::open(shots.join("neutral.png")).unwrap().to_rgba8();
    let open = image::open(shots.join("speech.png")).unwrap().to_rgba8();
    let d = region_diff(&first, &open, r);
    assert!(
        d > 6.0,
        "mouth region barely changed while the recording played: {d:.2}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// Plays a `.fap` or a recording in the window under Xvfb (scripted: shots into `shots`) and returns its report.
fn window_plays(file: &std::path::Path, shots: &std::path::Path) -> serde_json::Value {
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_hypoface"))
        .args(["play", "--mute", "--fap"])
        .arg(file)
        .arg("--shots")
        .arg(shots)
        .output()
        .expect("runs xvfb-run");
    assert!(
        out.status.success(),
        "the window failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(&std::fs::read_to_string(shots.join("report.json")).expect("report.json")).unwrap()
}

fn has_xvfb() -> bool {
    let ok = Command::new("sh")
        .args(["-c", "command -v xvfb-run && command -v xauth"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var("CI").as_deref() != Ok("true"),
            "CI=true and no xvfb-run/xauth: the window test cannot run"
        );
        eprintln!("skipping: xvfb-run or xauth missing (./run test installs them)");
    }
    ok
}

fn window_speaks(renderer: &str) {
    if !has_xvfb() {
        return;
    }
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-window-{renderer}-{}", std::process::id()));
    let home = dir.join("home");
    std::fs::create_dir_all(&home).unwrap();
    // A null ALSA device (no sound card here): it opens like a sound card but keeps no time.
    std::fs::write(home.join(".asoundrc"), "pcm.!default { type null }\n").unwrap();
    let shots = dir.join("shots");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_hypoface"))
        .args([
            "play",
            "--renderer",
            renderer,
            "--say",
            "Bob met Pam by the map.",
            "--shots",
        ])
        .arg(&shots)
        .env("HOME", &home)
        .output()
        .expect("runs xvfb-run");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "the window failed: {err}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(shots.join("report.json")).expect("report.json")).unwrap();
    let neutral = image::open(shots.join("neutral.png")).unwrap().to_rgba8();
    let speech = image::open(shots.join("speech.png")).unwrap().to_rgba8();
    assert_eq!(neutral.dimensions(), speech.dimensions());
    let rect = |k: &str| -> [f64; 4] {
        let v = report[k].as_array().unwrap_or_else(|| panic!("{k} in {report}"));
        [0, 1, 2, 3].map(|i| v[i].as_f64().unwrap())
    };
    // The face is drawn: its rectangle is mostly not the viewport's background.
    let face = rect("face_px");
    let bg = neutral
        .get_pixel(rect("viewport_px")[0] as u32 + 4, rect("viewport_px")[3] as u32 - 4)
        .0;
    let (mut skin, mut n) = (0, 0);
    for y in face[1] as u32..face[3] as u32 {
        for x in face[0] as u32..face[2] as u32 {
            let p = neutral.get_pixel(x, y).0;
            n += 1;
            if (0..3).map(|c| (p[c] as i32 - bg[c] as i32).abs()).sum::<i32>() > 60 {
                skin += 1;
            }
        }
    }
    assert!(
        skin * 10 > n * 8,
        "face region mostly background: {skin}/{n} pixels drawn"
    );
    // Mid-speech the mouth differs from the neutral frame.
    let mouth = rect("mouth_px");
    let d_mouth = region_diff(&neutral, &speech, mouth);
    assert!(
        d_mouth > 6.0,
        "mouth region barely changed between neutral and mid-speech: {d_mouth:.2}"
    );
    // ALSA's null device takes samples as fast as they come: the player must notice and keep time itself.
    assert!(!report["audio_clock"].as_bool().unwrap(), "{report}");
    assert!(
        report["silent_reason"].as_str().unwrap_or("").contains("no clock"),
        "{report}"
    );
    let latency = report["latency_ms"].as_f64().expect("latency measured");
    assert!(latency > 0.0, "{report}");
    let adapter = report["adapter"].as_str().unwrap_or("");
    let expected = if renderer == "glow" {
        "own device"
    } else {
        "shared with egui"
    };
    assert!(adapter.contains(expected), "{adapter}");
    // On the software rasterizer the window draws the light head at 0.7 of the viewport's resolution.
    if renderer == "glow" && adapter.contains("llvmpipe") {
        assert!(report["triangles"].as_u64().unwrap() < 30_000, "{report}");
        assert_eq!(report["render_scale"].as_f64(), Some(0.7f32 as f64), "{report}");
    }
    eprintln!("window ({renderer}): mouth diff {d_mouth:.1}, Speak → first moving frame {latency:.1} ms, {report}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Writes `samples` (mono, at `rate`) as a 16-bit WAV of `channels` channels, at `out_rate` by linear
/// interpolation (the test's own stand-in for another recorder; the product resamples with rubato).
fn write_wav_as(path: &std::path::Path, samples: &[i16], rate: u32, out_rate: u32, channels: u16) {
    let spec = hound::WavSpec {
        channels,
        sample_rate: out_rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).unwrap();
    let n = (samples.len() as f64 * out_rate as f64 / rate as f64) as usize;
    for k in 0..n {
        let x = k as f64 * rate as f64 / out_rate as f64;
        let (i, f) = (x.floor() as usize, x.fract());
        let a = samples[i.min(samples.len() - 1)] as f64;
        let b = samples[(i + 1).min(samples.len() - 1)] as f64;
        for _ in 0..channels {
            w.write_sample((a + (b - a) * f) as i16).unwrap();
        }
    }
    w.finalize().unwrap();
}

#[test]
fn a_recording_aligns_to_its_transcript_and_the_head_follows_it() {
    let dir = std::env::temp_dir().join(format!("hypoface-e2e-rec-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = "Bob met Pam by the map, and the baby put maple syrup on the pancakes.";
    // The recording: another voice at another rate, as 44.1 kHz stereo FLAC (the flac encoder) and as Ogg Vorbis.
    let raw = dir.join("raw.wav");
    let (code, _, err) = hypoface(&[
        "speak",
        text,
        "--voice",
        "en-us+f2",
        "--rate",
        "150",
        "--wav",
        raw.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let (_, truth, _) = hypoface(&["phonemes", text, "--voice", "en-us+f2", "--rate", "150", "--json"]);
    let truth: serde_json::Value = serde_json::from_str(&truth).unwrap();
    // Each aligned word's start (less `offset_ms` of added lead) against the truth's, sorted.
    let word_errors_ms = |j: &serde_json::Value, offset_ms: f64| -> Vec<f64> {
        let mut e: Vec<f64> = j["words"]
            .as_array()
            .unwrap()
            .iter()
            .zip(truth["words"].as_array().unwrap())
            .map(|(a, t)| (a["start_ms"].as_f64().unwrap() - offset_ms - t["start_ms"].as_f64().unwrap()).abs())
            .collect();
        e.sort_by(f64::total_cmp);
        e
    };
    let mut r = hound::WavReader::open(&raw).unwrap();
    let rate = r.spec().sample_rate;
    let samples: Vec<i16> = r.samples::<i16>().map(Result::unwrap).collect();
    let wav44 = dir.join("rec44.wav");
    write_wav_as(&wav44, &samples, rate, 44_100, 2);
    let flac = dir.join("rec.flac");
    let ogg = dir.join("rec.ogg");
    let ok = |c: &mut Command| c.status().is_ok_and(|s| s.success());
    assert!(
        ok(Command::new("flac").args(["-s", "-f", "-o"]).arg(&flac).arg(&wav44)),
        "the flac encoder (Debian's flac; ./run test installs it)"
    );
    assert!(
        ok(Command::new("oggenc").args(["-Q", "-o"]).arg(&ogg).arg(&wav44)),
        "oggenc (Debian's vorbis-tools; ./run test installs it)"
    );
    let starts = |tl: &serde_json::Value| -> Vec<(String, f64)> {
        tl["phonemes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| {
                (
                    p["symbol"].as_str().unwrap().to_string(),
                    p["start_ms"].as_f64().unwrap(),
                )
            })
            .collect()
    };
    for rec in [&flac, &ogg] {
        let (code, out, err) = hypoface(&["align", rec.to_str().unwrap(), "--text", text, "--json"]);
        assert_eq!(code, 0, "{err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        let a = &j["alignment"];
        assert_eq!(a["mode"], "transcript");
        assert!(a["confidence"].as_f64().unwrap() > 0.25, "{a}");
        assert!(a["voice"].as_str().unwrap().starts_with("en"), "{a}");
        assert!((j["duration_ms"].as_f64().unwrap() - truth["duration_ms"].as_f64().unwrap()).abs() < 30.0);
        // The words are the transcript's; each starts near where the recording's own voice said it.
        let words: Vec<&str> = j["words"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["text"].as_str().unwrap())
            .collect();
        assert_eq!(words.len(), 14, "{words:?}");
        let errors = word_errors_ms(&j, 0.0);
        assert!(
            errors[errors.len() / 2] < 40.0,
            "{}: word errors {errors:?}",
            rec.display()
        );
        // Bilabials: the aligned p/b/m lie within 60 ms of the truth's.
        let (t, al) = (starts(&truth), starts(&j));
        let bil = |v: &[(String, f64)]| {
            v.iter()
                .filter(|p| ["p", "b", "m"].contains(&p.0.as_str()))
                .map(|p| p.1)
                .collect::<Vec<_>>()
        };
        let (tb, ab) = (bil(&t), bil(&al));
        assert_eq!(tb.len(), ab.len(), "{tb:?} vs {ab:?}");
        for (x, y) in tb.iter().zip(&ab) {
            assert!((x - y).abs() < 60.0, "bilabial at {x} ms aligned to {y} ms");
        }
    }
    // A transcript of something else, and one in another language spoken by that language's voice: a low
    // confidence and a warning, not a confident wrong answer.
    for extra in [
        &["--text", "Seven quiet engineers wrote their reports in the evening."][..],
        &[
            "--text",
            "Guten Morgen, ich möchte bitte einen Kaffee und ein Stück Kuchen.",
            "--voice",
            "de",
        ],
    ] {
        let mut args = vec!["align", flac.to_str().unwrap(), "--json"];
        args.extend_from_slice(extra);
        let (code, out, err) = hypoface(&args);
        assert_eq!(code, 0, "{err}");
        let j: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert!(
            j["alignment"]["confidence"].as_f64().unwrap() < 0.25,
            "{}",
            j["alignment"]
        );
        assert!(err.contains("low alignment confidence"), "{err}");
    }
    // Leading and trailing silence (1.2 s and 0.8 s, 48 kHz mono): the words move with the speech.
    let padded = dir.join("padded.wav");
    let mut with_silence = vec![0i16; rate as usize * 6 / 5];
    with_silence.extend_from_slice(&samples);
    with_silence.extend(vec![0i16; rate as usize * 4 / 5]);
    write_wav_as(&padded, &with_silence, rate, 48_000, 1);
    let (code, out, err) = hypoface(&["align", padded.to_str().unwrap(), "--text", text, "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    let errors = word_errors_ms(&j, 1200.0);
    assert!(errors[errors.len() / 2] < 40.0, "padded: word errors {errors:?}");

    // say --audio: every output follows the recording, and the lips seal on its bilabials.
    let out_dir = dir.join("say");
    let (code, out, err) = hypoface(&[
        "say",
        "--audio",
        flac.to_str().unwrap(),
        "--text",
        text,
        "--out",
        out_dir.to_str().unwrap(),
        "--size",
        "160x90",
        "--png",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("aligned to its transcript"), "{out}");
    let wav = hound::WavReader::open(out_dir.join("speech.wav")).unwrap();
    assert_eq!(wav.spec().sample_rate, 44_100);
    let audio_ms = wav.duration() as f64 * 1000.0 / 44_100.0;
    assert!((audio_ms - truth["duration_ms"].as_f64().unwrap()).abs() < 30.0);
    let tl: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("timeline.json")).unwrap()).unwrap();
    let fp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out_dir.join("feature_points.json")).unwrap()).unwrap();
    let frames = fp["frames"].as_array().unwrap();
    let frame_ms = 1000.0 / 30.0;
    assert!((frames.len() as f64 * frame_ms - audio_ms).abs() <= frame_ms);
    let mut sealed = 0;
    for p in tl["phonemes"].as_array().unwrap() {
        if p["viseme"] == 1 {
            let c = (p["start_ms"].as_f64().unwrap() + p["end_ms"].as_f64().unwrap()) / 2.0;
            let k = ((c / frame_ms).round() as usize).min(frames.len() - 1);
            let pts = &frames[k]["points"];
            let gap = pts["2.2"][1].as_f64().unwrap() - pts["2.3"][1].as_f64().unwrap();
            assert!(gap.abs() < 0.5, "{} at {c} ms: gap {gap}", p["symbol"]);
            sealed += 1;
        }
    }
    assert!(sealed >= 8, "{sealed}");

    // No transcript: the rough mode, said plainly.
    let rough_dir = dir.join("rough");
    let (code, out, err) = hypoface(&[
        "say",
        "--audio",
        wav44.to_str().unwrap(),
        "--out",
        rough_dir.to_str().unwrap(),
        "--size",
        "160x90",
        "--png",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("rough mode") && err.contains("rough mode"), "{out}\n{err}");

    // Bad input: a clear error naming the file, and no output folder.
    let empty = dir.join("empty.wav");
    std::fs::write(&empty, b"").unwrap();
    let silent = dir.join("silent.wav");
    write_wav_as(&silent, &vec![0i16; 22_050], 22_050, 22_050, 1);
    let garbage = dir.join("garbage.wav");
    std::fs::write(&garbage, b"RIFF0000WAVEjunkjunkjunk").unwrap();
    for (file, expect) in [(&empty, "empty"), (&silent, "silent"), (&garbage, "garbage.wav")] {
        let bad_dir = dir.join("bad");
        let (code, _, err) = hypoface(&[
            "say",
            "--audio",
            file.to_str().unwrap(),
            "--text",
            text,
            "--out",
            bad_dir.to_str().unwrap(),
        ]);
        assert_ne!(code, 0);
        assert!(err.contains(expect), "{}: {err}", file.display());
        assert!(!bad_dir.exists(), "{}: a half-written folder", file.display());
    }
    let _ = std::fs::remove_dir_all(&dir);
}
