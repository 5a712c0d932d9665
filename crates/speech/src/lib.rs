//! Speech for hypoface, the TTS unit of the paper's Fig. 1: text → espeak-ng audio (22050 Hz mono) with
//! sample-exact phoneme events → a [`Timeline`] of phonemes with MPEG-4, SAPI-5 and Oculus visemes → SAPI-4 lip
//! shapes ([`LipTable`]) → coarticulated lip-shape tracks at any frame rate ([`coarticulate`]). Importers read timing
//! from other engines into the same [`Timeline`].
//!
//! **Licence:** this crate loads and calls libespeak-ng (GPL-3.0-or-later), so it is GPL-3.0-or-later, and so is any
//! binary built with it.
//!
//! # Example
//! ```no_run
//! use hypoface_speech::{synthesize, coarticulate, LipTable, CoarticulationParams, SynthOptions};
//!
//! let u = synthesize("Bob met Pam by the map.", &SynthOptions::default())?;
//! assert!(u.timeline.unknown.is_empty());
//! let tracks = coarticulate(&u.timeline, &LipTable::builtin(), &CoarticulationParams::builtin(), 60.0, Some(&u.samples))?;
//! println!("{} ms, {} frames", u.timeline.duration_ms, tracks.frames.len());
//! # Ok::<(), hypoface_speech::SpeechError>(())
//! ```

mod coarticulation;
mod engine;
mod error;
mod ffi;
mod import;
mod lips;
mod timeline;
mod viseme;

pub use coarticulation::{ArticulatorParams, Articulators, CoarticulationParams, Dominance, LipTracks, coarticulate};
pub use engine::{
    ESPEAK_LIBRARY, ESPEAK_SAMPLE_RATE, MAX_CHUNK_BYTES, SynthOptions, Utterance, probe_espeak, synthesize,
    synthesize_chunks, voices,
};
pub use error::SpeechError;
pub use ffi::VoiceInfo;
pub use import::{import_azure, import_lip_csv, import_mbrola, import_polly, import_rhubarb_json, import_rhubarb_tsv};
pub use lips::{LIP_PARAMETER_NAMES, LipShape, LipTable};
pub use timeline::{Mark, PhonemeSpan, Timeline, WordSpan};
pub use viseme::{
    ENGLISH_PHONEMES, OCULUS_NAMES, VisemeIds, is_pause, sapi_to_mpeg4, visemes_for_any_phoneme, visemes_for_phoneme,
};
