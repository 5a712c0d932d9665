//! The procedural default head as a [`Face`].

use hypoface_head_gen::{Head, HeadParams, generate};

use crate::{Error, Face, FaceMesh};

impl Face {
    /// Generates and binds the default head (`hypoface-head-gen` with [`HeadParams::default`]).
    pub fn default_head() -> Result<Face, Error> {
        Face::from_head(&generate(&HeadParams::default())?)
    }

    /// A generated head (the default one, or a variant of [`HeadParams`]) as a face.
    pub fn from_head(head: &Head) -> Result<Face, Error> {
        let mesh = FaceMesh {
            positions: head.mesh.positions.clone(),
            triangles: head.mesh.all_triangles(),
            parts: head.mesh.parts.clone(),
            rigid_groups: head.mesh.rigid_groups.clone(),
            materials: head.materials(),
            closed_triangles: head.skin_triangles(),
        };
        let feature_points = head.feature_points.iter().map(|(k, v)| (*k, v.position)).collect();
        let feature_vertices = head
            .feature_points
            .iter()
            .filter_map(|(k, v)| v.vertex.map(|i| (*k, i)))
            .collect();
        Face::with_net(mesh, feature_points, feature_vertices, head.net.clone())
    }
}
