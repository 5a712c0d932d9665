//! An approximate distance field: a voxel grid over the mesh where every voxel knows a surface sample near it
//! (multi-source breadth-first propagation of the nearest sample, 26 neighbours). A lookup costs one voxel read, so
//! the coarse searches (symmetry planes, pose seeds) test hundreds of thousands of points in milliseconds; the exact
//! closest points come from [`crate::spatial::TriangleGrid`].

use std::collections::VecDeque;

use glam::Vec3;

/// Voxels along the longest side.
const RESOLUTION: f32 = 80.0;

#[derive(Clone, Debug)]
pub(crate) struct DistanceField {
    min: Vec3,
    cell: f32,
    dims: [usize; 3],
    nearest: Vec<u32>,
    samples: Vec<Vec3>,
}

impl DistanceField {
    /// The field of a triangle mesh, sampled at its vertices and at points spread over each triangle at about a
    /// voxel's spacing; the grid reaches a quarter of the mesh's size beyond it on every side.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]]) -> DistanceField {
        let (lo, hi) = positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(a, b), p| (a.min(*p), b.max(*p)),
        );
        let (lo, hi) = if lo.is_finite() {
            (lo, hi)
        } else {
            (Vec3::ZERO, Vec3::ONE)
        };
        let size = (hi - lo).max_element().max(1e-6);
        let margin = size * 0.25;
        let min = lo - Vec3::splat(margin);
        let cell = (size + 2.0 * margin) / RESOLUTION;
        let extent = hi + Vec3::splat(margin) - min;
        let dims = [
            (extent.x / cell).ceil().max(1.0) as usize,
            (extent.y / cell).ceil().max(1.0) as usize,
            (extent.z / cell).ceil().max(1.0) as usize,
        ];
        let mut samples: Vec<Vec3> = positions.to_vec();
        for t in triangles {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            let longest = (b - a).length().max((c - b).length()).max((a - c).length());
            let n = ((longest / cell).ceil() as usize).clamp(1, 16);
            for i in 0..=n {
                for j in 0..=n - i {
                    let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                    if (i == 0 && j == 0) || i == n || j == n {
                        continue; // the corners are vertices already
                    }
                    samples.push(a + (b - a) * u + (c - a) * v);
                }
            }
        }
        let count = dims[0] * dims[1] * dims[2];
        let mut nearest = vec![u32::MAX; count];
        let mut dist = vec![f32::INFINITY; count];
        let mut queue = VecDeque::new();
        let field = |p: Vec3| -> Option<usize> {
            let c = (p - min) / cell;
            let (x, y, z) = (c.x as usize, c.y as usize, c.z as usize);
            (c.min_element() >= 0.0 && x < dims[0] && y < dims[1] && z < dims[2])
                .then(|| (z * dims[1] + y) * dims[0] + x)
        };
        let center = |i: usize| -> Vec3 {
            let x = i % dims[0];
            let y = (i / dims[0]) % dims[1];
            let z = i / (dims[0] * dims[1]);
            min + (Vec3::new(x as f32, y as f32, z as f32) + 0.5) * cell
        };
        for (s, p) in samples.iter().enumerate() {
            if let Some(i) = field(*p) {
                let d = (center(i) - *p).length();
                if d < dist[i] {
                    if nearest[i] == u32::MAX {
                        queue.push_back(i);
                    }
                    dist[i] = d;
                    nearest[i] = s as u32;
                }
            }
        }
        while let Some(i) = queue.pop_front() {
            let x = (i % dims[0]) as isize;
            let y = ((i / dims[0]) % dims[1]) as isize;
            let z = (i / (dims[0] * dims[1])) as isize;
            let s = nearest[i];
            let sp = samples[s as usize];
            for dz in -1..=1 {
                for dy in -1..=1 {
                    for dx in -1..=1 {
                        let (nx, ny, nz) = (x + dx, y + dy, z + dz);
                        if nx < 0
                            || ny < 0
                            || nz < 0
                            || nx >= dims[0] as isize
                            || ny >= dims[1] as isize
                            || nz >= dims[2] as isize
                        {
                            continue;
                        }
                        let j = (nz as usize * dims[1] + ny as usize) * dims[0] + nx as usize;
                        let d = (center(j) - sp).length();
                        if d < dist[j] - 1e-6 * cell {
                            if nearest[j] == u32::MAX {
                                queue.push_back(j);
                            }
                            dist[j] = d;
                            nearest[j] = s;
                        }
                    }
                }
            }
        }
        DistanceField {
            min,
            cell,
            dims,
            nearest,
            samples,
        }
    }

    /// A surface point near the closest to `p` (within about a voxel of it), for `p` anywhere.
    pub fn closest(&self, p: Vec3) -> Vec3 {
        let c = ((p - self.min) / self.cell).max(Vec3::ZERO);
        let x = (c.x as usize).min(self.dims[0] - 1);
        let y = (c.y as usize).min(self.dims[1] - 1);
        let z = (c.z as usize).min(self.dims[2] - 1);
        let s = self.nearest[(z * self.dims[1] + y) * self.dims[0] + x];
        self.samples.get(s as usize).copied().unwrap_or(p)
    }

    /// The voxel size.
    #[cfg(test)]
    pub fn cell(&self) -> f32 {
        self.cell
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_finds_a_point_within_a_voxel_or_two_of_the_truth() {
        // A unit square (two triangles) at z = 0.
        let positions = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let f = DistanceField::new(&positions, &[[0, 1, 2], [0, 2, 3]]);
        for p in [
            Vec3::new(0.3, 0.6, 0.2),
            Vec3::new(0.9, 0.1, -0.4),
            Vec3::new(1.2, 0.5, 0.0),
        ] {
            let truth = Vec3::new(p.x.clamp(0.0, 1.0), p.y.clamp(0.0, 1.0), 0.0);
            let found = f.closest(p);
            assert!((found - truth).length() < 2.0 * f.cell(), "{p}: {found} vs {truth}");
        }
    }
}
