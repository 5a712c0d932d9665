//! A face: any mesh with its MPEG-4 feature points, bound to the standard hypothetical-face net, posed by FAP frames
//! and deformed on the CPU.

use std::collections::{BTreeMap, HashMap};

use fap_codec::{FaceGeometry, FapFrame};
use glam::Vec3;
use hypoface_core::{
    BindOptions, Binding, DeformForm, Execution, FaceNet, FeaturePointId, LEFT_EYE_GROUP, PartLabel, RIGHT_EYE_GROUP,
    STATIC_GROUP, deform_vertex, deform_vertices, sphere_center,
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
    /// Each vertex's display colour (the linear RGB of its material).
    pub fn vertex_colors(&self) -> Vec<Vec3> {
        self.materials.iter().map(|m| Vec3::new(m[0], m[1], m[2])).collect()
    }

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
        Self::with_bind_options(mesh, feature_points, feature_vertices, net, &BindOptions::default())
    }

    /// [`Face::with_net`] with binding options of the caller's: `max_distance` keeps what lies far from the net (a
    /// body under an imported head) unbound, so it stays where it is.
    pub fn with_bind_options(
        mesh: FaceMesh,
        feature_points: BTreeMap<FeaturePointId, Vec3>,
        feature_vertices: BTreeMap<FeaturePointId, u32>,
        net: FaceNet,
        options: &BindOptions,
    ) -> Result<Face, Error> {
        check_feature_vertices(&mesh, &feature_vertices)?;
        if let Some((id, _)) = feature_points.iter().find(|(_, p)| !p.is_finite()) {
            return Err(Error::InvalidFace(format!("feature point {id} is not finite")));
        }
        let map: HashMap<FeaturePointId, Vec3> = feature_points.iter().map(|(k, v)| (*k, *v)).collect();
        let neutral = net.positions_from_map(&map)?;
        let mut geometry = FaceGeometry::new(map)?;
        if let (Some(l), Some(r)) = (
            sphere_center(&mesh.positions, &mesh.rigid_groups, LEFT_EYE_GROUP),
            sphere_center(&mesh.positions, &mesh.rigid_groups, RIGHT_EYE_GROUP),
        ) {
            geometry = geometry.with_eye_centers(l, r);
        }
        let mut binding = Binding::new(&net, &neutral, &mesh.positions, &mesh.parts, options)?;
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

    /// Another mesh of the same head (a level of detail) bound to this face's net over this face's feature points:
    /// the FAP geometry, the net and so every pose are this face's, only the vertices differ. `feature_vertices`
    /// names the vertex of `mesh` each point sits on, where it does; each such vertex is moved onto this face's
    /// point (a coarser mesh's vertex lies a little off the finer surface), so the two meshes deform alike there.
    pub fn lighter(&self, mut mesh: FaceMesh, feature_vertices: BTreeMap<FeaturePointId, u32>) -> Result<Face, Error> {
        check_feature_vertices(&mesh, &feature_vertices)?;
        for (id, &v) in &feature_vertices {
            if let (Some(p), Some(q)) = (self.feature_points.get(id), mesh.positions.get_mut(v as usize)) {
                *q = *p;
            }
        }
        let face = Face::with_net(mesh, self.feature_points.clone(), feature_vertices, self.net.clone())?;
        // The FAP geometry is this face's (the pivots, the eye centres): every pose is this face's pose.
        Ok(Face {
            geometry: self.geometry.clone(),
            ..face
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

    /// Every feature point where `pose` puts it: a point on a vertex moves with that vertex (so the lips' points
    /// are where the drawn lips are), a point of the net with the net, any other point (7.1, the top of the spine)
    /// as the FAPs move it ([`fap_codec::FacePose::points`]). A point that is none of these is an error, never a
    /// silent neutral position.
    pub fn posed_feature_points(&self, pose: &Pose) -> Result<BTreeMap<FeaturePointId, Vec3>, Error> {
        self.feature_points
            .keys()
            .map(|id| {
                let p = match self.feature_vertices.get(id) {
                    Some(&v) => deform_vertex(&self.binding, &pose.points, &pose.rigid, v as usize),
                    None => match self.net.point_index(*id) {
                        Some(i) => pose.points.get(i).copied(),
                        None => pose.face.points.get(id).copied(),
                    },
                };
                p.map(|p| (*id, p)).ok_or_else(|| {
                    Error::InvalidPose(format!(
                        "feature point {id} is neither on a bound vertex, nor in the net, nor moved by the FAPs"
                    ))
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

/// The mesh is well formed and every feature vertex is one of its vertices.
fn check_feature_vertices(mesh: &FaceMesh, feature_vertices: &BTreeMap<FeaturePointId, u32>) -> Result<(), Error> {
    mesh.check()?;
    if let Some((id, v)) = feature_vertices
        .iter()
        .find(|(_, v)| **v as usize >= mesh.positions.len())
    {
        return Err(Error::InvalidFace(format!(
            "feature point {id} sits on vertex {v}, past the mesh"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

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
