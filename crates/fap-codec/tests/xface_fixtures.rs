//! Round trips on real `.fap` files written by another MPEG-4 tool (Xface 1.0 sample animations). The files are not
//! in this repository: they are read from the project's shared reference folder beside the checkout
//! (`../shared/fixtures/fap/xface`, or `$HYPOFACE_SHARED/fixtures/fap/xface`). Under `CI=true` a missing folder fails.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use std::path::PathBuf;

use fap_codec::{FapId, ReadOptions, read_fap_file, read_fap_str, write_fap};

fn fixture_dir() -> Option<PathBuf> {
    let shared = std::env::var_os("HYPOFACE_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"));
    let dir = shared.join("fixtures/fap/xface");
    if dir.is_dir() {
        return Some(dir);
    }
    assert!(
        std::env::var("CI").as_deref() != Ok("true"),
        "fixture folder {} is missing under CI=true",
        dir.display()
    );
    eprintln!("skipping: fixture folder {} not found", dir.display());
    None
}

fn files() -> Vec<PathBuf> {
    let Some(dir) = fixture_dir() else {
        return Vec::new();
    };
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "fap"))
        .collect();
    v.sort();
    assert_eq!(v.len(), 9, "the nine Xface samples");
    v
}

#[test]
fn every_xface_file_reads_strictly_and_round_trips() {
    for path in files() {
        let read = read_fap_file(&path, &ReadOptions::strict()).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let s = &read.stream;
        assert_eq!(s.version, "2.1");
        assert_eq!(s.fps, 25.0);
        assert!(s.name.contains("exml2fap"), "{}", s.name);
        assert!(s.frames.len() >= 43);
        let text = write_fap(s);
        let back = read_fap_str(&text, &ReadOptions::strict()).unwrap();
        assert_eq!(back.stream.frames, s.frames, "{}", path.display());
        assert_eq!(back.stream.fps, s.fps);
        // And the writer's bytes are stable.
        assert_eq!(write_fap(&back.stream), text);
    }
}

#[test]
fn test_fap_has_the_values_on_its_first_lines() {
    let Some(dir) = fixture_dir() else { return };
    let read = read_fap_file(&dir.join("test.fap"), &ReadOptions::strict()).unwrap();
    assert_eq!(read.stream.frames.len(), 43);
    let f1 = &read.stream.frames[1];
    // Frame 1: "1 0 8 10 1 1 8 8 ..." → open_jaw 0, lower_t_midlip 8, raise_b_midlip 10.
    assert_eq!(f1.get(FapId::new(3).unwrap()), Some(0.0));
    assert_eq!(f1.get(FapId::new(4).unwrap()), Some(8.0));
    assert_eq!(f1.get(FapId::new(5).unwrap()), Some(10.0));
    assert!(!f1.is_set(FapId::new(21).unwrap()));
}

fn own(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures")
        .join(name)
}

#[test]
fn own_fixture_visemes_and_expressions() {
    let r = read_fap_file(&own("visemes_expressions.fap"), &ReadOptions::strict()).unwrap();
    let s = &r.stream;
    assert_eq!(
        (s.name.as_str(), s.fps, s.frames.len()),
        ("visemes and expressions", 30.0, 3)
    );
    let v = s.frames[1].viseme.unwrap();
    assert_eq!((v.select1, v.select2, v.blend, v.def), (1, 10, 20, false));
    let e = s.frames[1].expression.unwrap();
    assert_eq!((e.select1, e.intensity1), (1, 32));
    assert_eq!(s.frames[1].get(FapId::new(5).unwrap()), Some(-60.0));
    let e2 = s.frames[2].expression.unwrap();
    assert!(e2.init_face && e2.def);
    assert!(s.frames[2].viseme.is_none());
    let back = read_fap_str(&write_fap(s), &ReadOptions::strict()).unwrap();
    assert_eq!(back.stream.frames, s.frames);
}

#[test]
fn own_fixture_greta_69_flags_is_lenient_only() {
    let p = own("greta_69_flags.fap");
    assert!(read_fap_file(&p, &ReadOptions::strict()).is_err());
    let r = read_fap_file(&p, &ReadOptions::default()).unwrap();
    assert_eq!(r.stream.name, "AU Interpolation_1111.fap");
    assert_eq!(r.repairs.len(), 1);
    assert_eq!(
        r.stream.frames[0].get(FapId::from_name("raise_r_m_eyebrow").unwrap()),
        Some(80.0)
    );
}

#[test]
fn own_fixture_crlf_one_based_floats() {
    let r = read_fap_file(&own("crlf_1based_floats.fap"), &ReadOptions::strict()).unwrap();
    let s = &r.stream;
    assert_eq!((s.version.as_str(), s.fps, s.frames.len()), ("2.0", 10.0, 3));
    assert_eq!(s.frames[0].get(FapId::new(20).unwrap()), Some(512.4));
    assert_eq!(s.frames[0].get(FapId::new(48).unwrap()), Some(-1500.0));
    assert_eq!(s.frames[1].get(FapId::new(19).unwrap()), Some(1024.0));
    // Written back: 2.1 header, 0-based frames, integers.
    let text = write_fap(s);
    assert!(text.starts_with("2.1 crlf_quirks 10 3\n"));
    let back = read_fap_str(&text, &ReadOptions::strict()).unwrap();
    assert_eq!(back.stream.frames[0].get(FapId::new(20).unwrap()), Some(512.0));
}
