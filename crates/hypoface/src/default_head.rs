//! The procedural default head as a [`Face`].

use std::collections::BTreeMap;

use hypoface_head_gen::{Head, HeadParams, SUBDIVISION_LEVELS, generate, generate_with_levels};

use crate::{Error, Face, FaceMesh, FeaturePointId, Vec3};

impl Face {
    /// Generates and binds the default head (`hypoface-head-gen` with [`HeadParams::default`]).
    pub fn default_head() -> Result<Face, Error> {
        Face::from_head(&generate(&HeadParams::default())?)
    }

    /// The default head with one Catmull–Clark level less (about a quarter of the skin's triangles), bound to
    /// `full`'s net over `full`'s feature points ([`Face::lighter`]): it poses exactly as `full` does, for a
    /// renderer that cannot afford every triangle (a software rasterizer).
    pub fn default_head_light(full: &Face) -> Result<Face, Error> {
        let head = generate_with_levels(&HeadParams::default(), SUBDIVISION_LEVELS - 1)?;
        let (mesh, _, feature_vertices) = parts_of(&head);
        full.lighter(mesh, feature_vertices)
    }

    /// A generated head (the default one, or a variant of [`HeadParams`]) as a face.
    pub fn from_head(head: &Head) -> Result<Face, Error> {
        let (mesh, feature_points, feature_vertices) = parts_of(head);
        Face::with_net(mesh, feature_points, feature_vertices, head.net.clone())
    }
}

/// A generated head's mesh, its feature points and the vertices they sit on.
fn parts_of(head: &Head) -> (FaceMesh, BTreeMap<FeaturePointId, Vec3>, BTreeMap<FeaturePointId, u32>) {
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
    (mesh, feature_points, feature_vertices)
}
