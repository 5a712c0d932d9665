//! Lip sync for hypoface without a speech engine: a phoneme [`Timeline`] (from espeak-ng through `hypoface-espeak`, or
//! imported from Amazon Polly, Azure, Rhubarb, MBROLA or a CSV of lip shapes) → MPEG-4, SAPI-5 and Oculus visemes →
//! SAPI-4 lip shapes ([`LipTable`]) → coarticulated lip-shape tracks at any frame rate ([`coarticulate`]).
//!
//! **Licence:** MIT OR Apache-2.0. Nothing here links or loads espeak-ng, so an app that takes its timing from a cloud
//! TTS or from Rhubarb stays free of the GPL.
//!
//! # Example
//! ```
//! use hypoface_lipsync::{CoarticulationParams, LipTable, coarticulate, import_rhubarb_tsv};
//!
//! // Rhubarb's mouth cues: "Bob" — closed (A), open (D), closed (A), rest (X).
//! let timeline = import_rhubarb_tsv("0.00\tX\n0.10\tA\n0.22\tD\n0.40\tA\n0.52\tX\n0.70\tX\n")?;
//! let tracks = coarticulate(&timeline, &LipTable::builtin(), &CoarticulationParams::builtin(), 30.0, None)?;
//! assert!(tracks.frames.len() >= (timeline.duration_ms * 30.0 / 1000.0) as usize);
//! // Closed at 133 ms (A), open at 300 ms (D).
//! assert!(tracks.frames[9].mouth_height > tracks.frames[4].mouth_height + 50);
//! # Ok::<(), hypoface_lipsync::LipsyncError>(())
//! ```

mod coarticulation;
mod error;
mod import;
mod lips;
mod timeline;
mod viseme;

pub use coarticulation::{ArticulatorParams, Articulators, CoarticulationParams, Dominance, LipTracks, coarticulate};
pub use error::LipsyncError;
pub use import::{import_azure, import_lip_csv, import_mbrola, import_polly, import_rhubarb_json, import_rhubarb_tsv};
pub use lips::{LIP_PARAMETER_NAMES, LipShape, LipTable};
pub use timeline::{Mark, PhonemeSpan, Timeline, WordSpan};
pub use viseme::{
    ENGLISH_PHONEMES, OCULUS_NAMES, VisemeIds, is_pause, sapi_to_mpeg4, visemes_for_any_phoneme, visemes_for_phoneme,
};
