//! The head rigged for animation: its binding, its FAP geometry, and the step from a FAP frame to the net's feature
//! points and the rigid parts' transforms (jaw, eyes, skull), which the CPU and GPU deformers take.

use glam::{Mat4, Vec3};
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

    /// Binds `head`.
    pub fn new(head: Head) -> Result<HeadRig, HeadError> {
        let binding = head.bind()?;
        let face = fap_codec::FaceGeometry::new(head.feature_point_positions())?;
        Ok(HeadRig { head, binding, face })
    }

    /// The net's feature points and the rigid transforms (groups 1 jaw, 2 left eye, 3 right eye, 4 skull) for one FAP
    /// frame.
    pub fn pose(&self, frame: &fap_codec::FapFrame) -> Result<(Vec<Vec3>, Vec<RigidTransform>), HeadError> {
        let pose = self.face.apply(frame);
        let points = self.head.net.positions_from_map(&pose.points)?;
        let about = |pivot: Vec3, m: Mat4| Mat4::from_translation(pivot) * m * Mat4::from_translation(-pivot);
        let head = about(self.face.head_pivot, Mat4::from_quat(pose.head_rotation));
        let jaw = about(self.face.jaw_hinge, Mat4::from_rotation_x(pose.jaw_rotation_rad));
        let eye = |c: Vec3, q: glam::Quat, o: Vec3| Mat4::from_translation(o) * about(c, Mat4::from_quat(q));
        let p = &self.head.params;
        let (lc, rc) = (p.left_eye_center(), p.left_eye_center() * Vec3::new(-1.0, 1.0, 1.0));
        Ok((
            points,
            vec![
                (head * jaw).to_cols_array(),
                (head * eye(lc, pose.left_eye_rotation, pose.left_eye_offset)).to_cols_array(),
                (head * eye(rc, pose.right_eye_rotation, pose.right_eye_offset)).to_cols_array(),
                head.to_cols_array(),
            ],
        ))
    }

    /// Every feature point's deformed position (model units) for a pose from [`HeadRig::pose`].
    pub fn feature_points(
        &self,
        points: &[Vec3],
        rigid: &[RigidTransform],
    ) -> std::collections::BTreeMap<hypoface_core::FeaturePointId, Vec3> {
        self.head
            .feature_points
            .iter()
            .map(|(id, fp)| {
                let p = match fp.vertex {
                    Some(v) => {
                        hypoface_core::deform_vertex(&self.binding, points, rigid, v as usize).unwrap_or(fp.position)
                    }
                    None => self
                        .head
                        .net
                        .point_index(*id)
                        .and_then(|i| points.get(i).copied())
                        .unwrap_or(fp.position),
                };
                (*id, p)
            })
            .collect()
    }

    /// Deforms the whole head for `frame` on the CPU.
    pub fn deform(&self, frame: &fap_codec::FapFrame) -> Result<Vec<Vec3>, HeadError> {
        let (points, rigid) = self.pose(frame)?;
        let mut d = Deformer::new(self.head.net.clone(), self.binding.clone());
        let mut out = vec![Vec3::ZERO; self.head.mesh.positions.len()];
        d.deform_with_rigid(&points, &rigid, DeformForm::Linear, true, &mut out)?;
        Ok(out)
    }
}
