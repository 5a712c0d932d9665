//! MPEG-4 facial animation parameters: the 68 FAPs (ISO/IEC 14496-2, Annex C), FAP units measured on a neutral face,
//! frames and streams, FAP values → feature-point motion, ASCII `.fap` files that other MPEG-4 tools read, and the
//! paper's §4 encoder from eight SAPI-4 lip-shape parameters to FAPs ([`LipEncoder`]).
//!
//! Coordinates are the MPEG-4 neutral face's: x towards the face's own left, y up, z out of the face.
//!
//! # Example
//! ```
//! use fap_codec::{read_fap_str, write_fap, FapId, ReadOptions};
//!
//! let mask: Vec<&str> = (1..=68).map(|i| if i == 3 { "1" } else { "0" }).collect();
//! let text = format!("2.1 demo 25 1\n{}\n0 200\n", mask.join(" "));
//! let read = read_fap_str(&text, &ReadOptions::strict())?;
//! let open_jaw = FapId::from_name("open_jaw").unwrap();
//! assert_eq!(read.stream.frames[0].get(open_jaw), Some(200.0));
//! assert_eq!(write_fap(&read.stream), text.replace("2.1 demo", "2.1 demo"));
//! # Ok::<(), fap_codec::FapError>(())
//! ```

mod displace;
mod error;
mod expression;
mod fap;
mod fapu;
mod file;
mod frame;
mod lip_encoder;
mod lip_shape;
mod reference_face;

pub use displace::{FaceGeometry, FacePose, JAW_POINTS, fap_value_for_displacement, jaw_angle_for_drop};
pub use error::FapError;
pub use expression::{ExpressionKind, ExpressionMix, expand_expression, opening_gate};
pub use fap::{FAP_COUNT, FAP_GROUP_STARTS, FAPS, FapId, FapInfo, FapuKind, PositiveDirection};
pub use fapu::{AU_RAD, Fapu};
pub use file::{FapRead, ReadMode, ReadNote, ReadOptions, read_fap_bytes, read_fap_file, read_fap_str, write_fap};
pub use frame::{EXPRESSION_NAMES, Expression, FapFrame, FapStream, VISEME_NAMES, Viseme};
pub use lip_encoder::{
    ENCODED_FAPS, EncodedFap, LipEncoder, LipEncoding, LipIntermediate, LipMapping, MuscleModel, extrusion_depth_ratio,
    solve_muscles,
};
pub use lip_shape::{LIP_PARAMETER_NAMES, LipShape};
pub use reference_face::reference_face_points;
