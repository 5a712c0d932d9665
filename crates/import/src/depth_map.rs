//! A depth map of the mesh in the template frame: the front-most surface (largest z: the face looks along +z) on a
//! regular grid of (x, y) over a window, by rasterising the triangles; and the pits in it (local minima in depth
//! along its rows), where the mesh folds in, as a mouth's corners do.

use glam::Vec3;

use crate::similarity::Similarity;

/// The most cells a depth map takes.
const MAX_CELLS: f32 = 250_000.0;

/// Front-most depth at each cell centre of a window (rows from the top, columns from the left).
pub(crate) struct DepthMap {
    x0: f32,
    y_top: f32,
    step: f32,
    columns: usize,
    rows: usize,
    depth: Vec<Option<f32>>,
}

impl DepthMap {
    /// The window from (x_lo, y_lo) to (x_hi, y_hi) at `step`; empty where the window is not finite or too fine.
    pub fn new(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        to_template: &Similarity,
        (x_lo, y_lo): (f32, f32),
        (x_hi, y_hi): (f32, f32),
        step: f32,
    ) -> DepthMap {
        let columns = ((x_hi - x_lo) / step.max(1e-6)).floor() + 1.0;
        let rows = ((y_hi - y_lo) / step.max(1e-6)).floor() + 1.0;
        let empty = DepthMap {
            x0: x_lo,
            y_top: y_hi,
            step,
            columns: 0,
            rows: 0,
            depth: Vec::new(),
        };
        if !(columns.is_finite() && rows.is_finite() && columns >= 1.0 && rows >= 1.0) || columns * rows > MAX_CELLS {
            return empty;
        }
        let (columns, rows) = (columns as usize, rows as usize);
        let mut depth = vec![None::<f32>; columns * rows];
        for t in triangles {
            let Some([a, b, c]) = t
                .iter()
                .map(|&v| positions.get(v as usize).map(|p| to_template.apply(*p)))
                .collect::<Option<Vec<Vec3>>>()
                .and_then(|v| <[Vec3; 3]>::try_from(v).ok())
            else {
                continue;
            };
            let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
            if hi.x < x_lo || lo.x > x_hi || hi.y < y_lo || lo.y > y_hi {
                continue;
            }
            let det = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
            if det.abs() < 1e-12 || !det.is_finite() {
                continue;
            }
            let j0 = ((lo.x - x_lo) / step).ceil().max(0.0) as usize;
            let j1 = (((hi.x - x_lo) / step).floor().max(-1.0) as isize).min(columns as isize - 1);
            let i0 = ((y_hi - hi.y) / step).ceil().max(0.0) as usize;
            let i1 = (((y_hi - lo.y) / step).floor().max(-1.0) as isize).min(rows as isize - 1);
            for i in i0..=i1.max(0) as usize {
                if i as isize > i1 {
                    break;
                }
                let y = y_hi - i as f32 * step;
                for j in j0..=j1.max(0) as usize {
                    if j as isize > j1 {
                        break;
                    }
                    let x = x_lo + j as f32 * step;
                    let l1 = ((b.y - c.y) * (x - c.x) + (c.x - b.x) * (y - c.y)) / det;
                    let l2 = ((c.y - a.y) * (x - c.x) + (a.x - c.x) * (y - c.y)) / det;
                    let l3 = 1.0 - l1 - l2;
                    // A little past the edges, so that a cell centre on an edge shared by two triangles is not
                    // missed by both through rounding.
                    if l1 < -1e-4 || l2 < -1e-4 || l3 < -1e-4 {
                        continue;
                    }
                    let z = l1 * a.z + l2 * b.z + l3 * c.z;
                    let cell = &mut depth[i * columns + j];
                    if cell.is_none_or(|d| z > d) {
                        *cell = Some(z);
                    }
                }
            }
        }
        DepthMap {
            depth,
            columns,
            rows,
            ..empty
        }
    }

    /// The cells' spacing (template millimetres).
    pub fn step(&self) -> f32 {
        self.step
    }

    fn at(&self, i: usize, j: usize) -> Option<f32> {
        self.depth.get(i * self.columns + j).copied().flatten()
    }

    /// The depth at the cell nearest (x, y); None outside the window or where there is no surface.
    pub fn depth_at(&self, x: f32, y: f32) -> Option<f32> {
        let j = ((x - self.x0) / self.step).round();
        let i = ((self.y_top - y) / self.step).round();
        if !(0.0..self.columns as f32).contains(&j) || !(0.0..self.rows as f32).contains(&i) {
            return None;
        }
        self.at(i as usize, j as usize)
    }

    /// The bottom of a groove running across the column nearest `x`: the deepest cell within `half_height` of
    /// `y`, and the groove's prominence there: how far the surface comes forward from it within `reach`, the
    /// lesser of its rises above and below.
    pub fn groove_at(&self, x: f32, y: f32, half_height: f32, reach: f32) -> Option<(Vec3, f32)> {
        let j = ((x - self.x0) / self.step).round();
        if !(0.0..self.columns as f32).contains(&j) {
            return None;
        }
        let j = j as usize;
        let row = |y: f32| {
            ((self.y_top - y) / self.step)
                .round()
                .clamp(0.0, self.rows as f32 - 1.0) as usize
        };
        let (top, bottom) = (row(y + half_height), row(y - half_height));
        let (i, z) = (top..=bottom)
            .filter_map(|i| self.at(i, j).map(|z| (i, z)))
            .min_by(|a, b| a.1.total_cmp(&b.1))?;
        let span = (reach / self.step).ceil().max(1.0) as usize;
        let rise = |rows: &mut dyn Iterator<Item = usize>| {
            rows.map_while(|k| self.at(k, j)).fold(f32::NEG_INFINITY, f32::max) - z
        };
        let above = rise(&mut (i.saturating_sub(span)..i).rev());
        let below = rise(&mut (i + 1..(i + 1 + span).min(self.rows)));
        Some((
            Vec3::new(self.x0 + j as f32 * self.step, self.y_top - i as f32 * self.step, z),
            above.min(below),
        ))
    }

    /// Whether every cell has surface, none of it deeper than `min_z`.
    pub fn covered_within(&self, min_z: f32) -> bool {
        !self.depth.is_empty() && self.depth.iter().all(|d| d.is_some_and(|z| z >= min_z))
    }

    /// The pits: cells deeper than their row neighbours from which the surface comes forward by at least
    /// `prominence` on both sides within `reach` (along the row, before any gap), as template-frame points.
    pub fn row_pits(&self, prominence: f32, reach: f32) -> Vec<Vec3> {
        let span = (reach / self.step).ceil().max(1.0) as usize;
        let mut out = Vec::new();
        for i in 0..self.rows {
            for j in 1..self.columns.saturating_sub(1) {
                let Some(z) = self.at(i, j) else { continue };
                let (Some(l), Some(r)) = (self.at(i, j - 1), self.at(i, j + 1)) else {
                    continue;
                };
                if !(z <= l && z < r) {
                    continue;
                }
                let rise = |cells: &mut dyn Iterator<Item = usize>| {
                    cells.map_while(|k| self.at(i, k)).fold(f32::NEG_INFINITY, f32::max) - z
                };
                let left = rise(&mut (j.saturating_sub(span)..j).rev());
                let right = rise(&mut (j + 1..(j + 1 + span).min(self.columns)));
                if left >= prominence && right >= prominence {
                    out.push(Vec3::new(
                        self.x0 + j as f32 * self.step,
                        self.y_top - i as f32 * self.step,
                        z,
                    ));
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    /// A sheet z = 0.5·d² − d with d = |x − 2|, over x in [0, 4] and y in [−1, 1]: folds in along x = 1 and x = 3
    /// (depth −0.5) between its front at x = 0, 2 and 4 (depth 0).
    fn folded_sheet() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        let n = 81;
        for y in [-1.0f32, 1.0] {
            for k in 0..n {
                let x = 4.0 * k as f32 / (n - 1) as f32;
                let d = (x - 2.0).abs();
                positions.push(Vec3::new(x, y, 0.5 * d * d - d));
            }
        }
        for k in 0..n as u32 - 1 {
            let (a, b, c, d) = (k, k + 1, k + n as u32, k + 1 + n as u32);
            triangles.push([a, b, c]);
            triangles.push([b, d, c]);
        }
        (positions, triangles)
    }

    #[test]
    fn a_fold_gives_pits_along_its_line_and_a_depth_map_matches_the_surface() {
        let (positions, triangles) = folded_sheet();
        let identity = Similarity::IDENTITY;
        let map = DepthMap::new(&positions, &triangles, &identity, (0.0, -0.9), (4.0, 0.9), 0.05);
        // Depth at x = 1 (a fold's bottom): −0.5, interpolated within the facets' sag.
        let j = (1.0f32 / 0.05).round() as usize;
        assert!((map.at(3, j).unwrap() + 0.5).abs() < 2e-3);
        assert_eq!(map.depth_at(1.01, 0.76), map.at(3, j));
        assert!(map.depth_at(-1.0, 0.0).is_none() && map.depth_at(1.0, 5.0).is_none());
        // The folds rise by 0.5 both ways (to the front at x = 0 or 4 and at the middle); the middle is no pit.
        let pits = map.row_pits(0.3, 1.5);
        assert!(!pits.is_empty());
        for p in &pits {
            assert!((p.x - 1.0).abs() < 0.06 || (p.x - 3.0).abs() < 0.06, "{p}");
        }
        // Within a reach too short to see the surface come back, or with a prominence too high, there is none.
        assert!(map.row_pits(0.3, 0.2).is_empty());
        assert!(map.row_pits(0.6, 1.5).is_empty());
        assert!(map.covered_within(-0.51) && !map.covered_within(-0.4));
        // The sheet turned a quarter about z: its folds run across the columns, at y = 1 and y = 3.
        let quarter = Similarity {
            scale: 1.0,
            rotation: glam::Quat::from_rotation_z(std::f32::consts::FRAC_PI_2),
            translation: Vec3::ZERO,
        };
        let turned = DepthMap::new(&positions, &triangles, &quarter, (-0.9, 0.0), (0.9, 4.0), 0.05);
        let (groove, rise) = turned.groove_at(0.3, 1.2, 0.5, 1.5).unwrap();
        assert!(
            (groove.y - 1.0).abs() < 0.06 && (groove.z + 0.5).abs() < 2e-3,
            "{groove}"
        );
        assert!((rise - 0.5).abs() < 0.02, "the fold rises by 0.5 both ways: {rise}");
        // The middle (y = 2), a crest between the folds, is no groove: the surface does not come forward from it.
        let middle = turned.groove_at(0.3, 2.0, 0.1, 1.5).map(|g| g.1);
        assert!(middle.is_some_and(|r| r < 0.1), "the middle is no groove: {middle:?}");
        assert!(turned.groove_at(5.0, 1.0, 0.5, 1.5).is_none(), "outside the window");
        // A window reaching past the sheet has cells with no surface.
        let wider = DepthMap::new(&positions, &triangles, &identity, (0.0, -0.9), (4.5, 0.9), 0.05);
        assert!(!wider.covered_within(-1.0));
        // An absurd window gives an empty map, not a huge one.
        let none = DepthMap::new(
            &positions,
            &triangles,
            &identity,
            (0.0, 0.0),
            (f32::INFINITY, 1.0),
            0.05,
        );
        assert!(none.row_pits(0.0, 1.0).is_empty() && !none.covered_within(f32::NEG_INFINITY));
    }
}
