//! A face: any mesh with its MPEG-4 feature points, bound to the standard hypothetical-face net, posed by FAP frames
//! and deformed on the CPU.

use std::collections::{BTreeMap, HashMap};

use fap_codec::{FaceGeometry, FapFrame};
use glam::Vec3;
use hypoface_core::{
    BindOptions, Binding, DeformForm, Execution, FaceNet, FeaturePointId, LEFT_EYE_GROUP, PartLabel, RIGHT_EYE_GROUP,
    STATIC_GROUP, deform_vertex, deform_vertices,
};

use crate::{Error, Pose};

/// A mesh as a face needs it. Positions are in the MPEG-4 frame (x the face's own left, y up, z out of the face) in
/// model units; every per-vertex array has one entry per position.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FaceMesh {
    /// Neutral vertex positions.
    pub positions: Vec<Vec3>,
    /// Triangles (indices into `positions`).
    pub triangles: Vec<[u32; 3]>,
    /// What each vertex is part of; binding keeps upper-lip vertices off lower-lip patches and leaves rigid parts
    /// (teeth, tongue, eyeballs) to their groups.
    pub parts: Vec<PartLabel>,
    /// Each vertex's rigid group ([`hypoface_core::JAW_GROUP`] …); 0 for vertices that follow the net.
    pub rigid_groups: Vec<u32>,
    /// Display material per vertex: linear RGB and, in alpha, gloss (0 matte … 1 wet).
    pub materials: Vec<[f32; 4]>,
    /// How many triangles at the start of `triangles` form a closed, outward-wound surface that may be drawn with
    /// back faces culled (0: draw every triangle two-sided).
    pub closed_triangles: usize,
}

impl FaceMesh {
    /// A mesh of skin only: every vertex [`PartLabel::Skin`], no rigid parts, a skin-coloured matte material.
    pub fn skin(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> FaceMesh {
        let n = positions.len();
        FaceMesh {
            positions,
            triangles,
            parts: vec![PartLabel::Skin; n],
            rigid_groups: vec![STATIC_GROUP; n],
            materials: vec![[0.80, 0.55, 0.42, 0.10]; n],
            closed_triangles: 0,
        }
    }

    fn check(&self) -> Result<(), Error> {
        let n = self.positions.len();
        if n == 0 {
            return Err(Error::InvalidFace("the mesh has no vertices".into()));
        }
        for (what, len) in [
            ("parts", self.parts.len()),
            ("rigid_groups", self.rigid_groups.len()),
            ("materials", self.materials.len()),
        ] {
            if len != n {
                return Err(Error::InvalidFace(format!("{what} has {len} entries for {n} vertices")));
            }
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(Error::InvalidFace(format!("vertex {i} is not finite")));
        }
        if let Some((t, tri)) = self
            .triangles
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&v| v as usize >= n))
        {
            return Err(Error::InvalidFace(format!(
                "triangle {t} {tri:?} indexes past the {n} vertices"
            )));
        }
        if let Some(g) = self
            .rigid_groups
            .iter()
            .find(|&&g| g as usize > hypoface_core::RIGID_GROUP_COUNT)
        {
            return Err(Error::InvalidFace(format!("rigid group {g} does not exist (0–4)")));
        }
        if self.closed_triangles > self.triangles.len() {
            return Err(Error::InvalidFace("closed_triangles is more than the triangles".into()));
        }
        Ok(())
    }
}

/// A bound face, ready to animate: the mesh, its feature points, FAP geometry (FAPU, jaw hinge, eye centres, head
/// pivot), the standard net and the binding. Immutable once made, so one face serves many threads.
#[derive(Clone, Debug)]
pub struct Face {
    /// The mesh.
    pub mesh: FaceMesh,
    /// Neutral feature-point positions (model units).
    pub feature_points: BTreeMap<FeaturePointId, Vec3>,
    /// The vertex each feature point sits on, where it sits on one (the lips, lids, pupils …); the others are
    /// posed through the net alone.
    pub feature_vertices: BTreeMap<FeaturePointId, u32>,
    /// FAP geometry: FAPU and the pivots, measured on the feature points (eye centres on the eyeballs).
    pub geometry: FaceGeometry,
    /// The hypothetical-face net.
    pub net: FaceNet,
    /// The mesh bound to the net; vertices no patch takes follow their rigid group.
    pub binding: Binding,
}

impl Face {
    /// Binds `mesh` to the standard net ([`FaceNet::standard`]) over `feature_points`, which must hold every point
    /// the net uses. `feature_vertices` names the vertex a point sits on, where it does (may be empty).
    pub fn new(
        mesh: FaceMesh,
        feature_points: BTreeMap<FeaturePointId, Vec3>,
        feature_vertices: BTreeMap<FeaturePointId, u32>,
    ) -> Result<Face, Error> {
        Self::with_net(mesh, feature_points, feature_vertices, FaceNet::standard()?)
    }

    /// [`Face::new`] with a net of the caller's.
    pub fn with_net(
        mesh: FaceMesh,
        feature_points: BTreeMap<FeaturePointId, Vec3>,
        feature_vertices: BTreeMap<FeaturePointId, u32>,
        net: FaceNet,
    ) -> Result<Face, Error> {
        mesh.check()?;
        if let Some((id, v)) = feature_vertices
            .iter()
            .find(|(_, v)| **v as usize >= mesh.positions.len())
        {
            return Err(Error::InvalidFace(format!(
                "feature point {id} sits on vertex {v}, past the mesh"
            )));
        }
        if let Some((id, _)) = feature_points.iter().find(|(_, p)| !p.is_finite()) {
            return Err(Error::InvalidFace(format!("feature point {id} is not finite")));
        }
        let map: HashMap<FeaturePointId, Vec3> = feature_points.iter().map(|(k, v)| (*k, *v)).collect();
        let neutral = net.positions_from_map(&map)?;
        let mut geometry = FaceGeometry::new(map)?;
        if let (Some(l), Some(r)) = (eye_center(&mesh, LEFT_EYE_GROUP), eye_center(&mesh, RIGHT_EYE_GROUP)) {
            geometry = geometry.with_eye_centers(l, r);
        }
        let mut binding = Binding::new(&net, &neutral, &mesh.positions, &mesh.parts, &BindOptions::default())?;
        for v in binding.unbound.clone() {
            binding.set_rigid_group(v as usize, mesh.rigid_groups[v as usize])?;
        }
        Ok(Face {
            mesh,
            feature_points,
            feature_vertices,
            geometry,
            net,
            binding,
        })
    }

    /// The feature points and rigid transforms for one FAP frame: the one step from FAPs to what every deformer
    /// (CPU, GPU) and renderer takes. The jaw turns about [`FaceGeometry::jaw_hinge`], the eyes about their centres,
    /// everything with the head about [`FaceGeometry::head_pivot`].
    pub fn pose(&self, frame: &FapFrame) -> Result<Pose, Error> {
        let face = self.geometry.apply(frame);
        let points = self.net.positions_from_map(&face.points)?;
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(Error::InvalidPose(format!(
                "feature point {} is not finite after the frame's FAPs",
                self.net.points[i]
            )));
        }
        let surfaces = self.net.frame(&points)?;
        Ok(Pose {
            rigid: face.rigid_transforms(&self.geometry),
            face,
            points,
            surfaces,
        })
    }

    /// The neutral pose (every FAP 0).
    pub fn neutral_pose(&self) -> Result<Pose, Error> {
        self.pose(&FapFrame::new())
    }

    /// Deforms the whole mesh to `pose` on the CPU (over rayon's pool) into `out`, one position per vertex.
    pub fn deform(&self, pose: &Pose, out: &mut [Vec3]) -> Result<(), Error> {
        self.deform_with(pose, Execution::Parallel, out)
    }

    /// [`Face::deform`] on the calling thread or over rayon's pool.
    pub fn deform_with(&self, pose: &Pose, execution: Execution, out: &mut [Vec3]) -> Result<(), Error> {
        deform_vertices(
            &self.net,
            &self.binding,
            &pose.surfaces,
            &pose.points,
            &pose.rigid,
            DeformForm::Linear,
            execution,
            out,
        )?;
        Ok(())
    }

    /// Every feature point where `pose` puts it: a point on a vertex moves with that vertex, a point of the net
    /// with the net. A point that is neither is an error, not a silent neutral position.
    pub fn posed_feature_points(&self, pose: &Pose) -> Result<BTreeMap<FeaturePointId, Vec3>, Error> {
        self.feature_points
            .keys()
            .map(|id| {
                let p = match self.feature_vertices.get(id) {
                    Some(&v) => deform_vertex(&self.binding, &pose.points, &pose.rigid, v as usize),
                    None => self.net.point_index(*id).and_then(|i| pose.points.get(i).copied()),
                };
                p.map(|p| (*id, p)).ok_or_else(|| {
                    Error::InvalidPose(format!("feature point {id} is on no bound vertex and not in the net"))
                })
            })
            .collect()
    }

    /// Smooth per-vertex normals of `positions` (area-weighted), e.g. of a deformed frame.
    pub fn normals(&self, positions: &[Vec3]) -> Result<Vec<Vec3>, Error> {
        let rings = hypoface_core::VertexRings::from_triangles(positions.len(), &self.mesh.triangles)?;
        let mut out = vec![hypoface_core::MeshVertex::default(); positions.len()];
        hypoface_core::vertex_normals(positions, &rings, &mut out)?;
        Ok(out.iter().map(|v| Vec3::from_array(v.normal)).collect())
    }
}

/// The centre of the sphere that best fits a rigid group's vertices (least squares, algebraic form), if the group has
/// enough of them to fit one.
fn eye_center(mesh: &FaceMesh, group: u32) -> Option<Vec3> {
    let pts: Vec<Vec3> = mesh
        .positions
        .iter()
        .zip(&mesh.rigid_groups)
        .filter(|(_, g)| **g == group)
        .map(|(p, _)| *p)
        .collect();
    if pts.len() < 8 {
        return None;
    }
    // |p|² = 2c·p + k, solved in f64 through the normal equations of [2p 1]·[c k] = |p|², relative to the mean.
    let mean = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
    let mut a = [[0f64; 4]; 4];
    let mut b = [0f64; 4];
    for p in &pts {
        let q = *p - mean;
        let row = [2.0 * q.x as f64, 2.0 * q.y as f64, 2.0 * q.z as f64, 1.0];
        let rhs = q.length_squared() as f64;
        for i in 0..4 {
            b[i] += row[i] * rhs;
            for j in 0..4 {
                a[i][j] += row[i] * row[j];
            }
        }
    }
    let x = solve4(a, b)?;
    let c = mean + Vec3::new(x[0] as f32, x[1] as f32, x[2] as f32);
    c.is_finite().then_some(c)
}

/// Gaussian elimination with partial pivoting; None for a singular system.
fn solve4(mut a: [[f64; 4]; 4], mut b: [f64; 4]) -> Option<[f64; 4]> {
    for col in 0..4 {
        let piv = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[piv][col].abs() < 1e-9 {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let pivot = a[col];
        for r in col + 1..4 {
            let f = a[r][col] / pivot[col];
            for (x, p) in a[r][col..].iter_mut().zip(&pivot[col..]) {
                *x -= f * p;
            }
            b[r] -= f * b[col];
        }
    }
    let mut x = [0f64; 4];
    for r in (0..4).rev() {
        let s: f64 = (r + 1..4).map(|c| a[r][c] * x[c]).sum();
        x[r] = (b[r] - s) / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_eye_centre_is_the_fitted_sphere_centre() {
        let c = Vec3::new(32.0, 1.0, 60.0);
        let mut mesh = FaceMesh::skin(Vec::new(), Vec::new());
        for i in 0..12 {
            for j in 1..8 {
                let (th, ph) = (i as f32 * 0.52, j as f32 * 0.39);
                mesh.positions
                    .push(c + 12.0 * Vec3::new(ph.sin() * th.cos(), ph.cos(), ph.sin() * th.sin()));
                mesh.rigid_groups.push(LEFT_EYE_GROUP);
            }
        }
        let got = eye_center(&mesh, LEFT_EYE_GROUP).unwrap_or(Vec3::NAN);
        assert!((got - c).length() < 1e-3, "{got}");
        assert_eq!(eye_center(&mesh, RIGHT_EYE_GROUP), None);
    }

    #[test]
    fn a_bad_mesh_is_refused_with_what_is_wrong() {
        let mut m = FaceMesh::skin(vec![Vec3::ZERO, Vec3::X, Vec3::Y], vec![[0, 1, 3]]);
        let e = m.check().map_err(|e| e.to_string());
        assert!(matches!(&e, Err(s) if s.contains("triangle 0")), "{e:?}");
        m.triangles = vec![[0, 1, 2]];
        m.positions[1] = Vec3::NAN;
        assert!(matches!(m.check(), Err(Error::InvalidFace(s)) if s.contains("vertex 1")));
        m.positions[1] = Vec3::X;
        m.parts.pop();
        assert!(matches!(m.check(), Err(Error::InvalidFace(s)) if s.contains("parts")));
    }
}
