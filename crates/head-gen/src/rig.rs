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

    /// Binds `head`. Its FAP geometry takes the eyeball centres from the eyeballs it was built with.
    pub fn new(head: Head) -> Result<HeadRig, HeadError> {
        let binding = head.bind()?;
        let left = head.params.left_eye_center();
        let face = fap_codec::FaceGeometry::new(head.feature_point_positions())?
            .with_eye_centers(left, left * Vec3::new(-1.0, 1.0, 1.0));
        Ok(HeadRig { head, binding, face })
    }

    /// The net's feature points and the rigid transforms (groups 1 jaw, 2 left eye, 3 right eye, 4 skull, as
    /// [`fap_codec::FacePose::rigid_transforms`] gives them) for one FAP frame.
    pub fn pose(&self, frame: &fap_codec::FapFrame) -> Result<(Vec<Vec3>, Vec<RigidTransform>), HeadError> {
        let pose = self.face.apply(frame);
        let points = self.head.net.positions_from_map(&pose.points)?;
        Ok((points, pose.rigid_transforms(&self.face).to_vec()))
    }

    /// Every feature point's deformed position (model units) for a pose from [`HeadRig::pose`]: a point on a mesh
    /// vertex moves with it, a point of the net alone with the net. A point that is neither, or a pose that does not
    /// fit the head, is an error.
    pub fn feature_points(
        &self,
        points: &[Vec3],
        rigid: &[RigidTransform],
    ) -> Result<std::collections::BTreeMap<hypoface_core::FeaturePointId, Vec3>, HeadError> {
        self.head
            .feature_points
            .iter()
            .map(|(id, fp)| {
                let p = match fp.vertex {
                    Some(v) => hypoface_core::deform_vertex(&self.binding, points, rigid, v as usize),
                    None => self.head.net.point_index(*id).and_then(|i| points.get(i).copied()),
                };
                p.map(|p| (*id, p)).ok_or(HeadError::Pose { point: id.to_string() })
            })
            .collect()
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
