//! Vertex normals of a deformed mesh: the CPU twin of the WGSL kernel `vertex_normals`.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use rayon::prelude::*;

use crate::CoreError;

/// For every vertex, the (b, c) vertex pairs of the triangles (v, b, c) around it, counter-clockwise as the triangle
/// is wound: normal(v) = normalize(Σ (p_b − p_v) × (p_c − p_v)), the area-weighted average of the face normals.
/// CSR layout: vertex v's pairs are `pairs[offsets[v]..offsets[v + 1]]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexRings {
    /// n + 1 offsets into `pairs`.
    pub offsets: Vec<u32>,
    /// The pairs.
    pub pairs: Vec<[u32; 2]>,
}

/// One output vertex: position and unit normal. Mirrors WGSL `struct MeshVertex { position: array<f32, 3>,
/// normal: array<f32, 3> }` (24 bytes): the vertex buffer layout the renderer draws from.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct MeshVertex {
    /// Model-space position.
    pub position: [f32; 3],
    /// Unit normal (zero where no triangle touches the vertex).
    pub normal: [f32; 3],
}

impl VertexRings {
    /// Builds the rings of `vertex_count` vertices from triangles.
    pub fn from_triangles(vertex_count: usize, triangles: &[[u32; 3]]) -> Result<VertexRings, CoreError> {
        let mut counts = vec![0u32; vertex_count + 1];
        for (t, tri) in triangles.iter().enumerate() {
            for &v in tri {
                let slot = counts.get_mut(v as usize + 1).filter(|_| (v as usize) < vertex_count);
                let Some(c) = slot else {
                    return Err(CoreError::InvalidMesh {
                        what: format!("triangle {t} uses vertex {v}, the mesh has {vertex_count}"),
                    });
                };
                *c += 1;
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let offsets = counts;
        let mut fill = offsets.clone();
        let mut pairs = vec![[0u32; 2]; triangles.len() * 3];
        for &[a, b, c] in triangles {
            for (v, p, q) in [(a, b, c), (b, c, a), (c, a, b)] {
                let slot = &mut fill[v as usize];
                pairs[*slot as usize] = [p, q];
                *slot += 1;
            }
        }
        Ok(VertexRings { offsets, pairs })
    }
}

/// The CPU twin of the WGSL kernel `vertex_normals` (shaders/vertex_normals.wgsl): positions → interleaved
/// position + normal.
pub fn vertex_normals(positions: &[Vec3], rings: &VertexRings, out: &mut [MeshVertex]) -> Result<(), CoreError> {
    if out.len() != positions.len() || rings.offsets.len() != positions.len() + 1 {
        return Err(CoreError::OutputSize {
            expected: positions.len(),
            found: out.len(),
        });
    }
    out.par_iter_mut().enumerate().for_each(|(v, o)| {
        let p = positions[v];
        let (a, b) = (rings.offsets[v] as usize, rings.offsets[v + 1] as usize);
        let mut n = Vec3::ZERO;
        for &[i, j] in rings.pairs.get(a..b).unwrap_or(&[]) {
            let (pi, pj) = (
                positions.get(i as usize).copied().unwrap_or(p),
                positions.get(j as usize).copied().unwrap_or(p),
            );
            n += (pi - p).cross(pj - p);
        }
        *o = MeshVertex {
            position: p.to_array(),
            normal: n.normalize_or_zero().to_array(),
        };
    });
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_flat_grid_has_normals_along_z() {
        // 3×3 grid in the xy plane, counter-clockwise seen from +z.
        let pos: Vec<Vec3> = (0..9).map(|i| Vec3::new((i % 3) as f32, (i / 3) as f32, 0.0)).collect();
        let mut tris = Vec::new();
        for y in 0..2u32 {
            for x in 0..2u32 {
                let i = y * 3 + x;
                tris.push([i, i + 1, i + 4]);
                tris.push([i, i + 4, i + 3]);
            }
        }
        let rings = VertexRings::from_triangles(9, &tris).unwrap();
        let mut out = vec![MeshVertex::default(); 9];
        vertex_normals(&pos, &rings, &mut out).unwrap();
        for o in out {
            assert!((Vec3::from_array(o.normal) - Vec3::Z).length() < 1e-6);
        }
        assert!(VertexRings::from_triangles(3, &tris).is_err());
    }
}
