//! Lip sync for hypoface without a speech engine: a phoneme [`Timeline`] (from espeak-ng through `hypoface-espeak`, or
//! imported from Amazon Polly, Azure, Rhubarb, MBROLA or a CSV of lip shapes) → MPEG-4, SAPI-5 and Oculus visemes →
//! SAPI-4 lip shapes ([`LipTable`]) → coarticulated lip-shape tracks at any frame rate ([`coarticulate`]).
//!
//! Phonemes of any language map to visemes through their IPA ([`visemes_for_ipa`]). A recording (WAV, FLAC, Ogg
//! Vorbis: [`read_recording`], [`resample_mono`]) gets its own timeline from a rendition of its transcript: MFCC
//! features ([`features`]), multi-resolution dynamic time warping ([`warp`]) and the boundaries carried across
//! ([`align_recording`]); without a transcript, [`rough_timeline`] reads the mouth from the sound alone.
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

mod align;
mod audio;
mod coarticulation;
mod dtw;
mod error;
mod features;
mod import;
mod ipa;
mod lips;
mod rough;
mod timeline;
mod viseme;

pub use align::{
    ALIGN_HOP_MS, AlignSignal, Alignment, LOW_CONFIDENCE, REFERENCE_PAD_MS, REFINE_HOP_MS, align_recording,
    align_signals, coarse_fit, pad_reference,
};
pub use audio::{MAX_RECORDING_S, Recording, read_recording, read_recording_bytes, resample_mono};
pub use coarticulation::{ArticulatorParams, Articulators, CoarticulationParams, Dominance, LipTracks, coarticulate};
pub use dtw::{WarpPath, frame_distance, warp, warp_with_row_cost};
pub use error::LipsyncError;
pub use features::{FEATURE_DIM, FEATURE_RATE, Features, N_CEPSTRA, features};
pub use import::{import_azure, import_lip_csv, import_mbrola, import_polly, import_rhubarb_json, import_rhubarb_tsv};
pub use ipa::visemes_for_ipa;
pub use lips::{LIP_PARAMETER_NAMES, LipShape, LipTable};
pub use rough::{ROUGH_PREFIX, rough_timeline};
pub use timeline::{Mark, PhonemeSpan, Timeline, WordSpan};
pub use viseme::{
    ENGLISH_PHONEMES, OCULUS_NAMES, VisemeIds, is_pause, sapi_to_mpeg4, visemes_for_any_phoneme, visemes_for_phoneme,
};
