//! The mesh in an order of its own: vertices along a Morton curve through their bounding box, triangles sorted by
//! their corners. A file's vertex and triangle order is the exporter's (a re-meshed, decimated or re-exported head
//! lists the same surface in any order), so every step that finds the head's pose, fits the template and reads
//! the mesh's cues works on this order: ties between equally near points, samples spread over the vertices and
//! boundary walks that must choose at a vertex then choose the same whichever order the file had.

use glam::Vec3;
use rayon::prelude::*;

/// The mesh renumbered: `positions[i]` is the file's vertex `file_vertex[i]`; each triangle keeps its winding,
/// starting at its lowest new index.
pub(crate) struct CanonicalMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub file_vertex: Vec<u32>,
}

/// Cells per axis of the Morton curve's grid (2²¹: three axes fill 63 bits).
const MORTON_CELLS: f32 = 2_097_152.0;

/// The 21 low bits of `cell` spread to every third bit of 63.
fn spread_bits(cell: f32) -> u64 {
    let mut x = (cell.clamp(0.0, MORTON_CELLS - 1.0) as u64) & 0x1f_ffff;
    x = (x | (x << 32)) & 0x1f_0000_0000_ffff;
    x = (x | (x << 16)) & 0x1f_0000_ff00_00ff;
    x = (x | (x << 8)) & 0x100f_00f0_0f00_f00f;
    x = (x | (x << 4)) & 0x10c3_0c30_c30c_30c3;
    (x | (x << 2)) & 0x1249_2492_4924_9249
}

/// Renumbers `positions` and `triangles` (indices in range) into the canonical order. Vertices at one position
/// keep the file's order among themselves (they are one point to every geometric step).
pub(crate) fn canonical_mesh(positions: &[Vec3], triangles: &[[u32; 3]]) -> CanonicalMesh {
    let (lo, hi) = positions.iter().filter(|p| p.is_finite()).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let size = (hi - lo).max(Vec3::splat(f32::MIN_POSITIVE));
    let key = |p: Vec3| -> (u64, [u32; 3]) {
        let c = (p - lo) / size * MORTON_CELLS;
        let morton = if c.is_finite() {
            spread_bits(c.x) | (spread_bits(c.y) << 1) | (spread_bits(c.z) << 2)
        } else {
            u64::MAX
        };
        // Ties (one cell) by the coordinates' order, negative values below positive ones.
        let bits = |v: f32| {
            let b = v.to_bits();
            if b >> 31 == 1 { !b } else { b | 0x8000_0000 }
        };
        (morton, [bits(p.x), bits(p.y), bits(p.z)])
    };
    let mut file_vertex: Vec<u32> = (0..positions.len() as u32).collect();
    let keys: Vec<(u64, [u32; 3])> = positions.par_iter().map(|p| key(*p)).collect();
    // Stable: coincident vertices keep the file's order.
    file_vertex.par_sort_by_key(|&v| keys[v as usize]);
    let mut new_of_file = vec![0u32; positions.len()];
    for (new, &old) in file_vertex.iter().enumerate() {
        new_of_file[old as usize] = new as u32;
    }
    let mut triangles: Vec<[u32; 3]> = triangles
        .par_iter()
        .map(|t| {
            let t = t.map(|v| new_of_file[v as usize]);
            // The same winding, from the lowest corner.
            let first = (0..3).min_by_key(|&k| t[k]).unwrap_or(0);
            [t[first], t[(first + 1) % 3], t[(first + 2) % 3]]
        })
        .collect();
    triangles.par_sort_unstable();
    CanonicalMesh {
        positions: file_vertex.iter().map(|&v| positions[v as usize]).collect(),
        triangles,
        file_vertex,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small mesh: a fan of six triangles round a centre, with a seventh on one rim edge.
    fn mesh() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = vec![Vec3::ZERO];
        for k in 0..6 {
            let a = k as f32 * std::f32::consts::TAU / 6.0;
            positions.push(Vec3::new(a.cos(), a.sin(), 0.1 * k as f32));
        }
        positions.push(Vec3::new(1.5, 0.9, -0.2));
        let mut triangles: Vec<[u32; 3]> = (0..6).map(|k| [0, 1 + k, 1 + (k + 1) % 6]).collect();
        triangles.push([2, 1, 7]);
        (positions, triangles)
    }

    #[test]
    fn any_order_of_the_same_mesh_gives_the_same_canonical_mesh() {
        let (positions, triangles) = mesh();
        let a = canonical_mesh(&positions, &triangles);
        // The file's vertices reversed, its triangles reversed and each started at another corner.
        let n = positions.len() as u32;
        let reversed: Vec<Vec3> = positions.iter().rev().copied().collect();
        let retold: Vec<[u32; 3]> = triangles
            .iter()
            .rev()
            .map(|t| {
                let t = t.map(|v| n - 1 - v);
                [t[1], t[2], t[0]]
            })
            .collect();
        let b = canonical_mesh(&reversed, &retold);
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.triangles, b.triangles);
        // Each canonical vertex is the file vertex it says it is.
        for (i, &v) in b.file_vertex.iter().enumerate() {
            assert_eq!(b.positions[i], reversed[v as usize]);
        }
    }

    #[test]
    fn triangles_keep_their_winding() {
        let (positions, triangles) = mesh();
        let c = canonical_mesh(&positions, &triangles);
        let normal =
            |p: &[Vec3], t: [u32; 3]| (p[t[1] as usize] - p[t[0] as usize]).cross(p[t[2] as usize] - p[t[0] as usize]);
        let mut file: Vec<Vec3> = triangles.iter().map(|t| normal(&positions, *t)).collect();
        let mut canonical: Vec<Vec3> = c.triangles.iter().map(|t| normal(&c.positions, *t)).collect();
        let order = |a: &Vec3, b: &Vec3| {
            a.to_array()
                .partial_cmp(&b.to_array())
                .unwrap_or(std::cmp::Ordering::Equal)
        };
        file.sort_by(order);
        canonical.sort_by(order);
        for (f, k) in file.iter().zip(&canonical) {
            assert!((*f - *k).length() < 1e-6, "{f} {k}");
        }
    }

    #[test]
    fn non_finite_positions_sort_last_and_nothing_panics() {
        let positions = vec![Vec3::new(f32::NAN, 0.0, 0.0), Vec3::ONE, Vec3::ZERO];
        let c = canonical_mesh(&positions, &[[0, 1, 2]]);
        assert_eq!(c.file_vertex, vec![2, 1, 0]);
        assert_eq!(c.triangles, vec![[0, 2, 1]]);
        let empty = canonical_mesh(&[], &[]);
        assert!(empty.positions.is_empty() && empty.triangles.is_empty());
    }
}
