//! The head rigged for animation: its binding, its FAP geometry, and the step from a FAP frame to the net's feature
//! points and the rigid parts' transforms (jaw, eyes, skull), which the CPU and GPU deformers take.

use glam::Vec3;
use hypoface_core::{Binding, DeformForm, Deformer, RigidTransform};

use crate::{Head, HeadError, HeadParams, generate};

/// A head, bound and ready to animate.
#[derive(Clone, Debug)]
pub struct HeadRig {
    /// The head.
    pub head: Head,
    /// Its binding (rigid groups set).
    pub binding: Binding,
    /// FAP geometry: FAPU, pivots, jaw hinge.
    pub face: fap_codec::FaceGeometry,
}

impl HeadRig {
    /// Generates and binds the default head.
    pub fn default_head() -> Result<HeadRig, HeadError> {
        Self::new(generate(&HeadParams::default())?)
    }

    /// Binds `head`. Its FAP geometry measures the eyeball centres on the eyeballs, as every face does
    /// ([`hypoface_core::sphere_center`]).
    pub fn new(head: Head) -> Result<HeadRig, HeadError> {
        let binding = head.bind()?;
        let mut face = fap_codec::FaceGeometry::new(head.feature_point_positions())?;
        let (p, g) = (&head.mesh.positions, &head.mesh.rigid_groups);
        if let (Some(l), Some(r)) = (
            hypoface_core::sphere_center(p, g, hypoface_core::LEFT_EYE_GROUP),
            hypoface_core::sphere_center(p, g, hypoface_core::RIGHT_EYE_GROUP),
        ) {
            face = face.with_eye_centers(l, r);
        }
        Ok(HeadRig { head, binding, face })
    }

    /// The net's feature points and the rigid transforms (groups 1 jaw, 2 left eye, 3 right eye, 4 skull, as
    /// [`fap_codec::FacePose::rigid_transforms`] gives them) for one FAP frame.
    pub fn pose(&self, frame: &fap_codec::FapFrame) -> Result<(Vec<Vec3>, Vec<RigidTransform>), HeadError> {
        let pose = self.face.apply(frame);
        let points = self.head.net.positions_from_map(&pose.points)?;
        Ok((points, pose.rigid_transforms(&self.face).to_vec()))
    }

    /// Deforms the whole head for `frame` on the CPU.
    pub fn deform(&self, frame: &fap_codec::FapFrame) -> Result<Vec<Vec3>, HeadError> {
        let (points, rigid) = self.pose(frame)?;
        let mut d = Deformer::new(self.head.net.clone(), self.binding.clone());
        let mut out = vec![Vec3::ZERO; self.head.mesh.positions.len()];
        d.deform_with_rigid(
            &points,
            &rigid,
            DeformForm::Linear,
            hypoface_core::Execution::Parallel,
            &mut out,
        )?;
        Ok(out)
    }
}
