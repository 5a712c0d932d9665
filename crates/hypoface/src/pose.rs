//! One frame's pose of a face.

use fap_codec::FacePose;
use glam::Vec3;
use hypoface_core::{RIGID_GROUP_COUNT, RigidTransform, SurfaceFrame};

/// What one FAP frame does to a face ([`crate::Face::pose`]): the net's feature points in net order, the rigid
/// groups' transforms (jaw, left eye, right eye, skull), and the net's surfaces evaluated on those points. The CPU
/// deformer, the GPU deformer and the renderers all take this.
#[derive(Clone, Debug)]
pub struct Pose {
    /// Every feature point by id, moved, with the rotations behind them.
    pub face: FacePose,
    /// The net's points in the net's order ([`hypoface_core::FaceNet::points`]).
    pub points: Vec<Vec3>,
    /// Group g ≥ 1 uses `rigid[g − 1]`.
    pub rigid: [RigidTransform; RIGID_GROUP_COUNT],
    pub(crate) surfaces: SurfaceFrame<Vec3>,
}

impl Pose {
    /// The net's surfaces on this pose's points.
    pub fn surfaces(&self) -> &SurfaceFrame<Vec3> {
        &self.surfaces
    }
}
