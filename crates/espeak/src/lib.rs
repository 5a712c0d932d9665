//! espeak-ng for hypoface, the TTS unit of the paper's Fig. 1: text → audio (22050 Hz mono) with sample-exact
//! phoneme events → a [`hypoface_lipsync::Timeline`] of phonemes, visemes and words, which `hypoface-lipsync` turns
//! into lip-shape tracks.
//!
//! **Licence:** this crate loads and calls libespeak-ng (GPL-3.0-or-later) at run time, so it is GPL-3.0-or-later,
//! and so is any binary built with it. Apps that must stay MIT/Apache take their timing from elsewhere through
//! `hypoface-lipsync`'s importers.
//!
//! # Example
//! ```
//! use hypoface_espeak::{SynthOptions, synthesize};
//! use hypoface_lipsync::{CoarticulationParams, LipTable, coarticulate};
//!
//! let u = synthesize("Bob met Pam by the map.", &SynthOptions::default())?;
//! assert!(u.timeline.unknown.is_empty());
//! let tracks = coarticulate(&u.timeline, &LipTable::builtin(), &CoarticulationParams::builtin(), 60.0, Some(&u.samples))?;
//! println!("{} ms, {} frames", u.timeline.duration_ms, tracks.frames.len());
//! # Ok::<(), hypoface_espeak::EspeakError>(())
//! ```

mod engine;
mod error;
mod ffi;

pub use engine::{
    ESPEAK_LIBRARY, ESPEAK_SAMPLE_RATE, MAX_CHUNK_BYTES, SynthOptions, Utterance, probe_espeak, speaks_english,
    synthesize, synthesize_chunks, voices,
};
pub use error::EspeakError;
pub use ffi::VoiceInfo;
