//! The mesh being built: one vertex array for the whole head, triangles grouped by named part.

use glam::Vec3;
use hypoface_core::PartLabel;

/// A named group of triangles with one material (a glTF mesh of its own).
#[derive(Clone, Debug, PartialEq)]
pub struct Submesh {
    /// Mesh name in the glTF file.
    pub name: &'static str,
    /// Material name.
    pub material: &'static str,
    /// Triangles into [`HeadMesh::positions`], counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

/// The head's geometry.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HeadMesh {
    /// Positions (mm).
    pub positions: Vec<Vec3>,
    /// Texture coordinates.
    pub uvs: Vec<[f32; 2]>,
    /// Part label per vertex.
    pub parts: Vec<PartLabel>,
    /// Rigid group per vertex for the parts no patch takes: 0 static, 1 jaw, 2 left eye, 3 right eye, 4 skull.
    pub rigid_groups: Vec<u32>,
    /// Triangle groups.
    pub submeshes: Vec<Submesh>,
}

impl HeadMesh {
    /// Adds a vertex and returns its index.
    pub fn vertex(&mut self, p: Vec3, uv: [f32; 2], part: PartLabel, rigid: u32) -> u32 {
        self.positions.push(p);
        self.uvs.push(uv);
        self.parts.push(part);
        self.rigid_groups.push(rigid);
        self.positions.len() as u32 - 1
    }

    /// The triangle list of submesh `name`, created with `material` if new.
    pub fn submesh(&mut self, name: &'static str, material: &'static str) -> &mut Vec<[u32; 3]> {
        let i = match self.submeshes.iter().position(|s| s.name == name) {
            Some(i) => i,
            None => {
                self.submeshes.push(Submesh {
                    name,
                    material,
                    triangles: Vec::new(),
                });
                self.submeshes.len() - 1
            }
        };
        &mut self.submeshes[i].triangles
    }

    /// Adds triangle (a, b, c) unless it repeats a vertex.
    pub fn tri(list: &mut Vec<[u32; 3]>, a: u32, b: u32, c: u32) {
        if a != b && b != c && a != c {
            list.push([a, b, c]);
        }
    }

    /// Every triangle of every submesh.
    pub fn all_triangles(&self) -> Vec<[u32; 3]> {
        self.submeshes
            .iter()
            .flat_map(|s| s.triangles.iter().copied())
            .collect()
    }
}
