//! Every espeak-ng language of the 30 most spoken that it has: each phoneme maps through its IPA, nothing is unknown,
//! only sounds without a mouth shape of their own are approximated, and the bilabials close. Sentences in
//! `tests/data/languages.tsv` (the IPA table was checked on them) and `tests/data/languages_heldout.tsv` (not looked
//! at while the table was written).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use hypoface_espeak::{SynthOptions, synthesize};
use hypoface_lipsync::{CoarticulationParams, LipTable, coarticulate, visemes_for_ipa};

/// IPA letters that have no mouth shape of their own (pharyngeals, epiglottals, clicks, the bilabial and
/// labiodental approximants and fricatives drawn as their neighbours).
const STAND_INS: &str = "ħʕʜʢʡʘǀǃǂǁɸβʙʋⱱɰ";

fn rows(file: &str) -> Vec<(String, String, String)> {
    let path = format!("{}/../../tests/data/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split('\t').collect();
            assert_eq!(f.len(), 3, "{path}: {l}");
            (f[0].to_string(), f[1].to_string(), f[2].to_string())
        })
        .collect()
}

fn check(file: &str) {
    let rows = rows(file);
    assert_eq!(rows.len(), 30, "{file}");
    let mut failures = Vec::new();
    for (voice, name, text) in &rows {
        let u = synthesize(
            text,
            &SynthOptions {
                voice: Some(voice.clone()),
                ..Default::default()
            },
        )
        .unwrap();
        let tl = &u.timeline;
        if !tl.unknown.is_empty() {
            failures.push(format!("{voice} ({name}): unknown {:?}", tl.unknown));
        }
        for a in &tl.approximated {
            if !a.chars().any(|c| STAND_INS.contains(c)) {
                failures.push(format!(
                    "{voice} ({name}): approximated {a:?}, which has a shape of its own"
                ));
            }
        }
        if tl.phonemes.iter().any(|p| p.ipa.is_none()) {
            failures.push(format!("{voice} ({name}): a phoneme without IPA"));
        }
        // Bilabials (by their IPA) close: viseme 1, and the coarticulated mouth shuts at their middle.
        let fps = 100.0;
        let tracks = coarticulate(
            tl,
            &LipTable::builtin(),
            &CoarticulationParams::builtin(),
            fps,
            Some(&u.samples),
        )
        .unwrap();
        let bilabials: Vec<_> = tl
            .phonemes
            .iter()
            .filter(|p| {
                p.ipa
                    .as_deref()
                    .is_some_and(|i| i.trim_start_matches(['ˈ', 'ˌ']).starts_with(['p', 'b', 'm']))
            })
            .collect();
        if bilabials.is_empty() {
            failures.push(format!("{voice} ({name}): no bilabial in {text:?}"));
        }
        for p in bilabials {
            let (v, _) = visemes_for_ipa(p.ipa.as_deref().unwrap()).unwrap();
            let centre = (((p.start_ms + p.end_ms) * 0.5) * fps / 1000.0).round() as usize;
            let height = tracks
                .frames
                .get(centre)
                .map(|f| i32::from(f.mouth_height))
                .unwrap_or(-1);
            if v.mpeg4 != 1 || p.viseme != 1 || height != 0 {
                failures.push(format!(
                    "{voice} ({name}): {} /{}/ at {:.0} ms: viseme {}, mouth height {height}",
                    p.symbol,
                    p.ipa.as_deref().unwrap_or(""),
                    p.start_ms,
                    p.viseme
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{file}:\n{}", failures.join("\n"));
}

#[test]
fn thirty_languages_map_through_ipa() {
    check("languages.tsv");
}

#[test]
fn thirty_languages_held_out() {
    check("languages_heldout.tsv");
}
