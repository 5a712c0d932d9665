//! The hypothetical face of Su, Ko, Cheng and Chen (the paper's §3): MPEG-4 feature points joined into a net of
//! bilinearly blended Coons patches with piecewise cubic Hermite boundaries; a mesh bound to the surfaces by
//! shortest-distance projection (eq. 3) follows them when the feature points move (eq. 4).
//!
//! # Coordinates
//! The MPEG-4 neutral-face frame, used by every hypoface crate: right-handed, **x towards the face's own left, y up,
//! z out of the face** (the gaze is along +z). "Left" in a feature point or FAP name is the face's own left. Positions
//! are in model units (the default head uses millimetres).
//!
//! # Example
//! ```
//! use hypoface_core::{BindOptions, DeformForm, Deformer, Execution, synthetic_head, SyntheticHeadOptions};
//!
//! let head = synthetic_head(&SyntheticHeadOptions::default());
//! let binding = head.bind(&BindOptions::default())?;
//! assert_eq!(binding.report.unbound, 0);
//!
//! // Move every feature point 2 mm forward: the whole mesh follows.
//! let moved: Vec<_> = head.neutral_points.iter().map(|p| *p + glam::Vec3::Z * 2.0).collect();
//! let mut deformer = Deformer::new(head.net.clone(), binding);
//! let mut out = vec![glam::Vec3::ZERO; head.positions.len()];
//! deformer.deform(&moved, DeformForm::Direct, Execution::Parallel, &mut out)?;
//! assert!((out[0].z - head.positions[0].z - 2.0).abs() < 1e-3);
//! # Ok::<(), hypoface_core::CoreError>(())
//! ```
//!
//! # Modules
//! - curves: [`HermiteSegment`], [`BoundaryCurve`] (eq. 2), [`catmull_rom_tangents`];
//! - surfaces: [`CoonsPatch`] (eq. 1);
//! - the net: [`FaceNet`] loaded from a [`NetFile`], evaluated per frame through a [`SurfaceFrame`]; the standard
//!   layout every head shares ([`FaceNet::standard`], the paper's Fig. 2);
//! - binding: [`Binding`] (eq. 3);
//! - deformation: [`deform_vertices`], [`Deformer`] (eq. 4, direct and linear form), and the dense
//!   [`DenseBlendShapes`] baseline.

mod bind;
mod coons;
mod deform;
mod error;
mod execution;
mod feature_point;
mod hermite;
mod net;
mod normals;
mod part;
mod rigid_group;
mod standard_net;
mod synthetic;

use std::ops::{Add, Mul, Sub};

pub use bind::{BindOptions, BindReport, Binding, ResidualFrame, project_to_patch};
pub use coons::{CoonsPatch, Curve, Reversed, SurfacePoint};
pub use deform::{
    BindingRecord, DeformForm, Deformer, DenseBlendShapes, NO_PATCH, RigidTransform, WeightEntry, deform_vertex,
    deform_vertices, surface_frame_basis,
};
pub use error::CoreError;
pub use execution::Execution;
pub use feature_point::{FEATURE_POINT_GROUP_SIZES, FeaturePointId};
pub use glam::Vec3;
pub use hermite::{
    BoundaryCurve, HermiteSegment, catmull_rom_tangents, hermite_basis, hermite_basis_derivative, locate_segment,
};
pub use net::{
    CurveDef, CurveRef, FaceNet, NET_FORMAT, NetCurve, NetFile, NetPatch, PatchDef, RegionDef, SurfaceFrame,
};
pub use normals::{MeshVertex, VertexRings, vertex_normals};
pub use part::{PartLabel, PartMask};
pub use rigid_group::{
    JAW_GROUP, LEFT_EYE_GROUP, RIGHT_EYE_GROUP, RIGID_GROUP_COUNT, SKULL_GROUP, STATIC_GROUP, sphere_center,
};
pub use standard_net::{mirror_point, standard_net_file};
pub use synthetic::{HeadFile, SyntheticHead, SyntheticHeadOptions, synthetic_head, synthetic_net_file};

/// A value the surface equations are linear in: positions (`Vec3`) or scalar weights (`f32`).
/// Evaluating the same code on unit impulses gives the linear form's weights.
pub trait Lin: Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f32, Output = Self> {}
impl<T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f32, Output = T>> Lin for T {}
