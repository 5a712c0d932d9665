//! Closest points on a triangle mesh: a uniform grid over the triangles' bounding boxes, searched in growing shells.

use glam::Vec3;

/// A triangle mesh indexed for closest-point queries.
#[derive(Clone, Debug)]
pub(crate) struct TriangleGrid {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    min: Vec3,
    cell: f32,
    dims: [usize; 3],
    /// Per cell, the triangles whose bounding box overlaps it (CSR: `starts[c]..starts[c + 1]` into `items`).
    starts: Vec<u32>,
    items: Vec<u32>,
    /// Per triangle, a sphere round it (centre, radius): a triangle whose sphere lies farther than the best point
    /// found so far is passed over.
    spheres: Vec<(Vec3, f32)>,
    /// Rounding's reach at the mesh's coordinates: a cell or sphere is passed over only when it lies farther than
    /// the best point by more than this.
    slack: f32,
}

/// The closest point found, the triangle it lies on and its distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Closest {
    pub point: Vec3,
    pub triangle: u32,
    pub distance: f32,
}

impl TriangleGrid {
    /// Indexes `triangles` over `positions` (indices must be in range; the importer checks them first).
    pub fn new(positions: Vec<Vec3>, triangles: Vec<[u32; 3]>) -> TriangleGrid {
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        for t in &triangles {
            for &v in t {
                min = min.min(positions[v as usize]);
                max = max.max(positions[v as usize]);
            }
        }
        if !min.is_finite() {
            min = Vec3::ZERO;
            max = Vec3::ONE;
        }
        let size = (max - min).max(Vec3::splat(1e-6));
        // About two triangles per cell on a surface, and at most about four million cells.
        let area_cells = (triangles.len().max(1) as f32 / 2.0).max(1.0);
        let surface = 2.0 * (size.x * size.y + size.y * size.z + size.z * size.x);
        let volume_cell = (size.x * size.y * size.z / 4.0e6).cbrt();
        let cell = (surface / area_cells)
            .sqrt()
            .max(volume_cell)
            .max(size.max_element() / 1024.0)
            .max(1e-6);
        let dims = [
            ((size.x / cell) as usize + 1).min(1025),
            ((size.y / cell) as usize + 1).min(1025),
            ((size.z / cell) as usize + 1).min(1025),
        ];
        let count = dims[0] * dims[1] * dims[2];
        let cell_of = |p: Vec3| -> [usize; 3] {
            let c = (p - min) / cell;
            [
                (c.x.max(0.0) as usize).min(dims[0] - 1),
                (c.y.max(0.0) as usize).min(dims[1] - 1),
                (c.z.max(0.0) as usize).min(dims[2] - 1),
            ]
        };
        let mut counts = vec![0u32; count + 1];
        let ranges: Vec<([usize; 3], [usize; 3])> = triangles
            .iter()
            .map(|t| {
                let a = positions[t[0] as usize];
                let b = positions[t[1] as usize];
                let c = positions[t[2] as usize];
                (cell_of(a.min(b).min(c)), cell_of(a.max(b).max(c)))
            })
            .collect();
        let index = |x: usize, y: usize, z: usize| (z * dims[1] + y) * dims[0] + x;
        for (lo, hi) in &ranges {
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        counts[index(x, y, z) + 1] += 1;
                    }
                }
            }
        }
        for i in 1..counts.len() {
            counts[i] += counts[i - 1];
        }
        let mut fill = counts.clone();
        let mut items = vec![0u32; counts[count] as usize];
        for (t, (lo, hi)) in ranges.iter().enumerate() {
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        let c = index(x, y, z);
                        items[fill[c] as usize] = t as u32;
                        fill[c] += 1;
                    }
                }
            }
        }
        let spheres = triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| positions[v as usize]);
                let centre = (a + b + c) / 3.0;
                let radius = (a - centre)
                    .length()
                    .max((b - centre).length())
                    .max((c - centre).length());
                (centre, radius)
            })
            .collect();
        TriangleGrid {
            positions,
            triangles,
            min,
            cell,
            dims,
            starts: counts,
            items,
            spheres,
            slack: (min.abs().max(max.abs()).max_element() + size.max_element()) * 1e-6,
        }
    }

    /// Points indexed for nearest-point queries (each a degenerate triangle).
    pub fn points(positions: Vec<Vec3>) -> TriangleGrid {
        let triangles = (0..positions.len() as u32).map(|i| [i, i, i]).collect();
        TriangleGrid::new(positions, triangles)
    }

    /// The length of the grid's bounding box's diagonal.
    pub fn diagonal(&self) -> f32 {
        (Vec3::new(self.dims[0] as f32, self.dims[1] as f32, self.dims[2] as f32) * self.cell).length()
    }

    /// The indexed positions.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The indexed triangles.
    pub fn triangles(&self) -> &[[u32; 3]] {
        &self.triangles
    }

    /// The closest point of the mesh to `p` (None for a mesh without triangles).
    pub fn closest(&self, p: Vec3) -> Option<Closest> {
        self.closest_within(p, f32::INFINITY)
    }

    /// The closest point of the mesh to `p` if one lies within `max_distance`.
    pub fn closest_within(&self, p: Vec3, max_distance: f32) -> Option<Closest> {
        if self.triangles.is_empty() || !p.is_finite() {
            return None;
        }
        let c = (p - self.min) / self.cell;
        let home = [
            (c.x.max(0.0) as usize).min(self.dims[0] - 1) as isize,
            (c.y.max(0.0) as usize).min(self.dims[1] - 1) as isize,
            (c.z.max(0.0) as usize).min(self.dims[2] - 1) as isize,
        ];
        let mut best: Option<Closest> = None;
        let max_ring = *self.dims.iter().max().unwrap_or(&1) as isize;
        // How far `p` lies inside its home cell from the cell's nearest face, less rounding's reach (0 where it
        // lies outside the grid).
        let home_lo = self.min + Vec3::new(home[0] as f32, home[1] as f32, home[2] as f32) * self.cell;
        let inside = ((p - home_lo).min(home_lo + Vec3::splat(self.cell) - p).min_element() - self.slack).max(0.0);
        // A cell is passed over when even its nearest corner lies farther than the best found so far (with a
        // margin over rounding, so that the same triangle wins as when every cell is searched).
        let farther = |d: f32, best: &Option<Closest>| best.is_some_and(|b| d > b.distance * (1.0 + 1e-5) + self.slack);
        for ring in 0..=max_ring {
            // Cells of ring r ≥ 1 lie at least r − 1 cells and the home cell's nearest face away.
            let bound = if ring == 0 {
                0.0
            } else {
                (ring as f32 - 1.0) * self.cell + inside
            };
            if best.is_some_and(|b| b.distance <= bound) || bound > max_distance {
                break;
            }
            let mut visit = |dx: isize, dy: isize, dz: isize| {
                let (x, y, z) = (home[0] + dx, home[1] + dy, home[2] + dz);
                if x < 0
                    || y < 0
                    || z < 0
                    || x >= self.dims[0] as isize
                    || y >= self.dims[1] as isize
                    || z >= self.dims[2] as isize
                {
                    return;
                }
                if best.is_some() {
                    let lo = self.min + Vec3::new(x as f32, y as f32, z as f32) * self.cell;
                    let gap = (lo - p).max(p - (lo + Vec3::splat(self.cell))).max(Vec3::ZERO);
                    if farther(gap.length(), &best) {
                        return;
                    }
                }
                let cell = ((z as usize * self.dims[1]) + y as usize) * self.dims[0] + x as usize;
                let (s, e) = (self.starts[cell] as usize, self.starts[cell + 1] as usize);
                for &t in &self.items[s..e] {
                    let (centre, radius) = self.spheres[t as usize];
                    if farther((centre - p).length() - radius, &best) {
                        continue;
                    }
                    let [a, b, c] = self.triangles[t as usize];
                    let q = closest_on_triangle(
                        p,
                        self.positions[a as usize],
                        self.positions[b as usize],
                        self.positions[c as usize],
                    );
                    let d = (q - p).length();
                    if best.is_none_or(|b| d < b.distance) {
                        best = Some(Closest {
                            point: q,
                            triangle: t,
                            distance: d,
                        });
                    }
                }
            };
            // Only the shell of Chebyshev radius `ring`: its two square faces in z, then the rims between them.
            for dz in [-ring, ring] {
                for dy in -ring..=ring {
                    for dx in -ring..=ring {
                        visit(dx, dy, dz);
                    }
                }
                if ring == 0 {
                    break;
                }
            }
            for dz in -ring + 1..ring {
                for dx in -ring..=ring {
                    visit(dx, -ring, dz);
                    visit(dx, ring, dz);
                }
                for dy in -ring + 1..ring {
                    visit(-ring, dy, dz);
                    visit(ring, dy, dz);
                }
            }
        }
        best.filter(|b| b.distance <= max_distance)
    }
}

/// The point of triangle abc closest to p (Ericson, Real-Time Collision Detection, 5.1.5).
pub(crate) fn closest_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return a;
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return b;
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return a + ab * (d1 / (d1 - d3));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return c;
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return a + ac * (d2 / (d2 - d6));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    }
    let denom = va + vb + vc;
    if denom.abs() < f32::MIN_POSITIVE {
        return a;
    }
    let v = vb / denom;
    let w = vc / denom;
    a + ab * v + ac * w
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute force over every triangle: the truth the grid must match.
    fn brute(g: &TriangleGrid, p: Vec3) -> f32 {
        g.triangles()
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| g.positions()[v as usize]);
                (closest_on_triangle(p, a, b, c) - p).length()
            })
            .fold(f32::INFINITY, f32::min)
    }

    #[test]
    fn the_grid_finds_the_same_closest_distance_as_brute_force() {
        // A bumpy sheet and query points on, near and far from it.
        let n = 30;
        let mut positions = Vec::new();
        for j in 0..n {
            for i in 0..n {
                let (x, y) = (i as f32, j as f32);
                positions.push(Vec3::new(x, y, (x * 0.7).sin() * 2.0 + (y * 0.3).cos()));
            }
        }
        let mut triangles = Vec::new();
        for j in 0..n - 1 {
            for i in 0..n - 1 {
                let a = (j * n + i) as u32;
                triangles.push([a, a + 1, a + n as u32]);
                triangles.push([a + 1, a + n as u32 + 1, a + n as u32]);
            }
        }
        let g = TriangleGrid::new(positions, triangles);
        let mut s = 1u32;
        let mut rnd = move || {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (s >> 8) as f32 / (1 << 24) as f32
        };
        for _ in 0..300 {
            let p = Vec3::new(rnd() * 50.0 - 10.0, rnd() * 50.0 - 10.0, rnd() * 30.0 - 15.0);
            let found = g.closest(p).unwrap().distance;
            assert!((found - brute(&g, p)).abs() < 1e-4, "{p}: {found} vs {}", brute(&g, p));
        }
        // Just off the sheet, where the search stops inside the home cell or its neighbours.
        for _ in 0..300 {
            let (x, y) = (rnd() * 29.0, rnd() * 29.0);
            let p = Vec3::new(x, y, (x * 0.7).sin() * 2.0 + (y * 0.3).cos() + rnd() * 0.6 - 0.3);
            let found = g.closest(p).unwrap().distance;
            assert!((found - brute(&g, p)).abs() < 1e-4, "{p}: {found} vs {}", brute(&g, p));
        }
    }

    #[test]
    fn closest_on_triangle_matches_the_regions() {
        let (a, b, c) = (Vec3::ZERO, Vec3::X, Vec3::Y);
        let near = |p: Vec3, q: Vec3| assert!((closest_on_triangle(p, a, b, c) - q).length() < 1e-6, "{p} -> {q}");
        near(Vec3::new(0.2, 0.2, 5.0), Vec3::new(0.2, 0.2, 0.0)); // over the face
        near(Vec3::new(-1.0, -1.0, 0.0), a); // past a vertex
        near(Vec3::new(0.5, -1.0, 0.0), Vec3::new(0.5, 0.0, 0.0)); // past an edge
        near(Vec3::new(1.0, 1.0, 0.0), Vec3::new(0.5, 0.5, 0.0)); // past the long edge
    }
}
