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
    /// Polygons (quads and triangles) into [`HeadMesh::positions`], counter-clockwise seen from outside.
    pub faces: Vec<Vec<u32>>,
}

impl Submesh {
    /// The faces as triangles (quads split along their first diagonal).
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        let mut out = Vec::with_capacity(self.faces.len() * 2);
        for f in &self.faces {
            for k in 1..f.len().saturating_sub(1) {
                out.push([f[0], f[k], f[k + 1]]);
            }
        }
        out
    }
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

    /// The face list of submesh `name`, created with `material` if new.
    pub fn submesh(&mut self, name: &'static str, material: &'static str) -> &mut Vec<Vec<u32>> {
        let i = match self.submeshes.iter().position(|s| s.name == name) {
            Some(i) => i,
            None => {
                self.submeshes.push(Submesh {
                    name,
                    material,
                    faces: Vec::new(),
                });
                self.submeshes.len() - 1
            }
        };
        &mut self.submeshes[i].faces
    }

    /// Adds triangle (a, b, c) unless it repeats a vertex.
    pub fn tri(list: &mut Vec<Vec<u32>>, a: u32, b: u32, c: u32) {
        if a != b && b != c && a != c {
            list.push(vec![a, b, c]);
        }
    }

    /// Adds quad (a, b, c, d); a quad with a repeated vertex becomes a triangle, a fully degenerate one is dropped.
    pub fn quad(list: &mut Vec<Vec<u32>>, a: u32, b: u32, c: u32, d: u32) {
        let mut f: Vec<u32> = Vec::with_capacity(4);
        for v in [a, b, c, d] {
            if f.last() != Some(&v) {
                f.push(v);
            }
        }
        if f.len() > 1 && f.first() == f.last() {
            f.pop();
        }
        if f.len() >= 3 {
            list.push(f);
        }
    }

    /// Every triangle of every submesh.
    pub fn all_triangles(&self) -> Vec<[u32; 3]> {
        self.submeshes.iter().flat_map(|s| s.triangles()).collect()
    }
}
