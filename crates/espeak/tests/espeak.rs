//! Real espeak-ng: audio, sample-exact phoneme events, visemes, coarticulated tracks. Needs libespeak-ng1 and
//! espeak-ng-data (`./run test` installs them).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use hypoface_espeak::{EspeakError, SynthOptions, probe_espeak, synthesize, synthesize_chunks, voices};
use hypoface_lipsync::{CoarticulationParams, LipTable, Timeline, coarticulate};

/// Sentences that together use every English phoneme espeak-ng's `en` voice produces.
const COVERAGE: &[&str] = &[
    "The quick brown fox jumps over the lazy dog.",
    "She sells sea shells by the sea shore, and the thin author thought about the other path.",
    "Would you join me for a pleasure cruise in the azure hour? Her fear of the rare, poor tour was clear.",
    "Bob met Pam by the map. A tiny boy's noisy toy, hurt in the church, thinks about the singing ring.",
    "Father calls the hungry cat; the bird heard a word. Judge the measure of the vision, then the button and the bottle.",
    "Little red riding hood saw a wolf in the woods. Oh no, go slowly! How loud is the cow? Fire, higher, our hour, flower.",
];

fn check_contiguous(tl: &Timeline) {
    assert!(!tl.phonemes.is_empty());
    assert_eq!(tl.phonemes[0].start_ms, 0.0);
    for w in tl.phonemes.windows(2) {
        assert_eq!(w[0].end_ms, w[1].start_ms, "gap or overlap at {}", w[0].end_ms);
        assert!(w[0].start_ms <= w[0].end_ms);
    }
    assert!((tl.phonemes.last().unwrap().end_ms - tl.duration_ms).abs() < 1e-9);
}

#[test]
fn timeline_covers_the_whole_audio_in_order() {
    let u = synthesize("Hello world, this is a talking head.", &SynthOptions::default()).unwrap();
    assert_eq!(u.timeline.sample_rate, 22050);
    let audio_ms = u.samples.len() as f64 * 1000.0 / 22050.0;
    assert!((u.timeline.duration_ms - audio_ms).abs() < 1e-6);
    assert!(audio_ms > 1500.0 && audio_ms < 3000.0, "{audio_ms}");
    check_contiguous(&u.timeline);
    let words: Vec<&str> = u.timeline.words.iter().map(|w| w.text.as_str()).collect();
    assert_eq!(words, ["Hello", "world", "this", "is", "a", "talking", "head"]);
    // Some audio is not silence.
    assert!(u.samples.iter().any(|s| s.unsigned_abs() > 1000));
}

#[test]
fn every_english_phoneme_is_known() {
    let mut seen = std::collections::BTreeSet::new();
    for s in COVERAGE {
        let u = synthesize(s, &SynthOptions::default()).unwrap();
        assert!(u.timeline.unknown.is_empty(), "{s}: unknown {:?}", u.timeline.unknown);
        check_contiguous(&u.timeline);
        seen.extend(u.timeline.phonemes.iter().map(|p| p.symbol.clone()));
    }
    // The coverage text really exercises the inventory.
    assert!(seen.len() >= 40, "{} symbols: {seen:?}", seen.len());
    for p in [
        "p", "b", "m", "f", "v", "T", "D", "S", "Z", "tS", "dZ", "N", "aI", "aU", "OI", "oU", "eI",
    ] {
        assert!(seen.contains(p), "{p} not produced: {seen:?}");
    }
}

#[test]
fn bilabials_close_fully_in_the_coarticulated_track() {
    let u = synthesize("Bob met Pam by the map.", &SynthOptions::default()).unwrap();
    let fps = 100.0;
    let tr = coarticulate(
        &u.timeline,
        &LipTable::builtin(),
        &CoarticulationParams::builtin(),
        fps,
        Some(&u.samples),
    )
    .unwrap();
    let mut n = 0;
    for p in u.timeline.phonemes.iter().filter(|p| p.viseme == 1) {
        let centre_frame = (((p.start_ms + p.end_ms) * 0.5) * fps / 1000.0).round() as usize;
        assert_eq!(
            tr.frames[centre_frame].mouth_height, 0,
            "{} at {} ms",
            p.symbol, p.start_ms
        );
        n += 1;
    }
    assert!(n >= 6, "{n} bilabials");
    // Vowels open the mouth.
    assert!(tr.frames.iter().any(|f| f.mouth_height > 100));
}

#[test]
fn repeated_synthesis_agrees_within_tolerance() {
    let a = synthesize("Hi there.", &SynthOptions::default()).unwrap();
    let b = synthesize("Hi there.", &SynthOptions::default()).unwrap();
    let (la, lb) = (a.samples.len() as f64, b.samples.len() as f64);
    assert!((la - lb).abs() / la < 0.01, "{la} vs {lb}");
    assert_eq!(a.timeline.phonemes.len(), b.timeline.phonemes.len());
}

#[test]
fn bad_input_is_a_typed_error_or_handled() {
    assert!(matches!(
        synthesize("", &SynthOptions::default()),
        Err(EspeakError::InvalidText(_))
    ));
    assert!(matches!(
        synthesize(" \n\t ", &SynthOptions::default()),
        Err(EspeakError::InvalidText(_))
    ));
    // Emoji and control characters: spoken around, nothing lost or crashed.
    let u = synthesize("Hello \u{1F600} there\u{7}\u{1b}[0m friend.", &SynthOptions::default()).unwrap();
    check_contiguous(&u.timeline);
    assert!(u.timeline.words.iter().any(|w| w.text == "friend"));
    // NUL bytes are control characters too.
    assert!(synthesize("a\0b", &SynthOptions::default()).is_ok());
    let e = synthesize(
        "Hello.",
        &SynthOptions {
            voice: Some("no-such-voice-xx".into()),
            ..Default::default()
        },
    )
    .unwrap_err();
    match e {
        EspeakError::UnknownVoice { available, .. } => assert!(available.len() > 10),
        e => panic!("{e}"),
    }
    assert!(
        synthesize(
            "Hi.",
            &SynthOptions {
                rate_wpm: Some(5),
                ..Default::default()
            }
        )
        .is_err()
    );
    let e = probe_espeak("libespeak-ng-does-not-exist.so.9").unwrap_err();
    assert!(e.to_string().contains("apt-get install espeak-ng"), "{e}");
}

#[test]
fn long_text_is_spoken_sentence_by_sentence() {
    // 100 000 characters; only one piece's audio is held at a time.
    let sentence = "The hypothetical face follows the feature points. ";
    let text = sentence.repeat(100_000 / sentence.len() + 1);
    assert!(text.len() >= 100_000);
    let (mut pieces, mut total_ms, mut max_piece_samples) = (0, 0.0, 0);
    synthesize_chunks(
        &text,
        &SynthOptions {
            rate_wpm: Some(450),
            ..Default::default()
        },
        |u, _| {
            pieces += 1;
            total_ms += u.timeline.duration_ms;
            max_piece_samples = max_piece_samples.max(u.samples.len());
            assert!(u.timeline.unknown.is_empty());
            Ok(())
        },
    )
    .unwrap();
    assert!(pieces >= 50, "{pieces}");
    assert!(total_ms > 600_000.0, "{total_ms}");
    assert!(max_piece_samples < 22050 * 60, "{max_piece_samples}");
}

#[test]
fn english_needs_no_approximation_and_carries_no_second_pass() {
    let u = synthesize("Bob met Pam by the map.", &SynthOptions::default()).unwrap();
    assert!(u.timeline.approximated.is_empty(), "{:?}", u.timeline.approximated);
    assert!(u.timeline.phonemes.iter().all(|p| p.ipa.is_none()));
}

#[test]
fn voices_are_listed() {
    let v = voices().unwrap();
    assert!(v.len() > 50);
    assert!(v.iter().any(|v| v.languages.iter().any(|l| l.starts_with("en"))));
}
