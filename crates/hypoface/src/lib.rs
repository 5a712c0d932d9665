//! **hypoface** as a library: a text-driven 3-D talking head built on MPEG-4 facial animation. Text (or a timing
//! file from another engine) becomes audio, a phoneme timeline and a stream of MPEG-4 FAPs with blinks, nods and gaze
//! ([`Performance`]); each FAP frame poses a [`Face`] — any mesh with its MPEG-4 feature points, bound to the
//! hypothetical face of Coons patches over them — and the face deforms on the CPU ([`Face::deform`]) or on the
//! caller's wgpu device ([`Face::gpu_deformer`]).
//!
//! Coordinates everywhere are MPEG-4's: x towards the face's own left, y up, z out of the face (see
//! [`core`]).
//!
//! # Example: speak, and get the deformed vertices of every frame
//! ```
//! use hypoface::{Face, Performance, SpeakSettings};
//!
//! let face = Face::default_head()?; // or Face::new(your mesh, its feature points, …)
//! let performance = Performance::speak("Bob met Pam by the map.", &SpeakSettings::default(), &face.geometry)?;
//! let mut vertices = face.mesh.positions.clone();
//! for frame in &performance.stream.frames {
//!     face.deform(&face.pose(frame)?, &mut vertices)?;
//!     // … draw `vertices`, play `performance.samples` at `performance.sample_rate`
//! }
//! # Ok::<(), hypoface::Error>(())
//! ```
//!
//! A recorded voice instead of synthesized speech: [`align_transcript`] (with the `espeak` feature) finds a
//! recording's timeline from its transcript, [`rough_recording_timeline`] from its sound alone, and
//! [`Performance::from_recording`] encodes either with the recording as the audio.
//!
//! # Cargo features
//!
//! | feature | default | what it adds | licence it brings in |
//! |---|---|---|---|
//! | `espeak` | yes | [`Performance::speak`], [`Performance::stream`]: text to speech with espeak-ng ([`espeak`]); [`align_transcript`] | **GPL-3.0-or-later** (libespeak-ng, loaded at run time): a binary built with it is GPL-3.0-or-later |
//! | `gpu` | yes | [`Face::gpu_deformer`], [`Face::gpu_renderer`] on the caller's `wgpu::Device` ([`gpu`], [`wgpu`]) | MIT OR Apache-2.0 (wgpu: MIT OR Apache-2.0) |
//! | `default-head` | yes | [`Face::default_head`], [`Face::from_head`]: the procedural default head ([`head_gen`]) | MIT OR Apache-2.0 |
//! | `import` | yes | [`Face::import`], [`Face::load_imported`]: glTF/OBJ heads with their feature points found ([`import`]; implies `default-head`) | MIT OR Apache-2.0 (its Draco decoder, draco-core: Apache-2.0) |
//!
//! Without `espeak` (`default-features = false, features = ["gpu", "default-head"]`) the crate and everything it
//! pulls in is MIT OR Apache-2.0 (or more permissive); a test checks that with `cargo metadata`. Speech then comes
//! from a timing file: [`lipsync`]'s importers read Amazon Polly, Azure, Rhubarb, MBROLA and CSV timing, and
//! [`Performance::from_timeline`] encodes it.
//!
//! # The crates under it
//! One dependency is enough: each lower crate is re-exported under a short name — [`core`] (surfaces, binding,
//! deformation), [`fap`] (FAPs, FAPU, `.fap` files, the lip encoder), [`lipsync`] (timelines, visemes, lip shapes,
//! coarticulation, importers), and with their features [`espeak`], [`gpu`] and [`head_gen`].

mod behaviour;
mod blend_shapes;
#[cfg(feature = "default-head")]
mod default_head;
mod error;
mod face;
mod gltf_export;
#[cfg(feature = "gpu")]
mod gpu_face;
#[cfg(feature = "import")]
mod imported;
mod markup;
mod performance;
mod pose;
mod recording;
mod stream;
mod weights;

pub use behaviour::Behaviour;
pub use blend_shapes::{BlendShapes, ShapeError, VISEME_MORPH_NAMES};
pub use error::Error;
pub use face::{Face, FaceMesh};
pub use gltf_export::{GltfAnimation, GltfOptions, write_glb, write_glb_file};
pub use markup::{ExpressionSpan, MarkupSpans, is_markup, prepare_markup, take_markup_spans};
pub use performance::{Performance, SpeakSettings, read_wav_mono};
pub use pose::Pose;
#[cfg(feature = "espeak")]
pub use recording::align_transcript;
pub use recording::{RecordingTimeline, VOICE_VARIANTS, rough_recording_timeline};
pub use stream::{PerformanceStream, Segment, StreamPacer, sentences};
pub use weights::{ARKIT_NAMES, ArkitSolver, ArkitTable, VRM_NAMES, WeightTrack};

pub use fap_codec as fap;
pub use fap_codec::{ExpressionKind, ExpressionMix, FapFrame, FapId, FapStream};
pub use hypoface_core as core;
pub use hypoface_core::{Execution, FeaturePointId, Vec3};
#[cfg(feature = "espeak")]
pub use hypoface_espeak as espeak;
#[cfg(feature = "gpu")]
pub use hypoface_gpu as gpu;
#[cfg(feature = "default-head")]
pub use hypoface_head_gen as head_gen;
#[cfg(feature = "import")]
pub use hypoface_import as import;
pub use hypoface_lipsync as lipsync;
#[cfg(feature = "gpu")]
pub use wgpu;
