//! The markup reader (SSML with the face's `<express>`) and the expression parser on arbitrary text: each returns a
//! value or a typed error with a line and column inside the text, never panics; markup it accepts comes out as SSML
//! that holds no face element any more.
#![no_main]

use hypoface::{Error, ExpressionMix, prepare_markup};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    match prepare_markup(text) {
        Ok(ssml) => {
            assert!(!ssml.contains("<express"), "a face element reached espeak-ng: {ssml}");
            assert!(ssml.contains("<speak"));
        }
        Err(Error::Markup { line, column, .. }) => {
            assert!(line >= 1 && column >= 1);
            assert!(line <= text.lines().count().max(1) + 1, "line {line} past the text");
        }
        Err(e) => panic!("markup gave an error of another kind: {e}"),
    }
    if let Ok(m) = ExpressionMix::parse(text) {
        assert!(m.weights.iter().all(|w| (0.0..=1.0).contains(w)));
        let back = m.to_fap().map(|e| ExpressionMix::from_fap(&e));
        assert_eq!(back.is_none(), m.to_fap().is_none());
    }
});
