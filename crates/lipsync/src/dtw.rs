//! Dynamic time warping in bounded memory: multi-resolution (FastDTW, Salvador & Chan 2007). The sequences are
//! halved until they are short, aligned there within a wide band, and the path is projected onto each finer level
//! and refined within a radius around it. Memory and time grow with the length times the radius, not the product of
//! the lengths, so an hour of audio aligns in a few tens of MB.

use crate::features::FEATURE_DIM;

/// Sequences at most this long are aligned directly (in a Sakoe–Chiba band of [`BAND_FRACTION`]).
const DIRECT_MAX: usize = 1200;
/// The coarsest level's band: this fraction of the longer sequence around the diagonal.
const BAND_FRACTION: f64 = 0.3;
/// Radius (frames) around the projected path at each finer level.
const RADIUS: usize = 12;

type Row = [f32; FEATURE_DIM];

/// The warping path: pairs (i into `a`, j into `b`) from (0, 0) to the ends, each step moving i, j or both by one;
/// and its mean frame distance.
#[derive(Clone, Debug, PartialEq)]
pub struct WarpPath {
    /// The path's cells in order.
    pub cells: Vec<(u32, u32)>,
    /// Mean Euclidean distance between the frames the path pairs.
    pub mean_distance: f64,
}

/// Euclidean distance between two feature frames.
pub fn frame_distance(a: &Row, b: &Row) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f32>().sqrt()
}

fn halve(x: &[Row]) -> Vec<Row> {
    x.chunks(2)
        .map(|c| std::array::from_fn(|d| c.iter().map(|r| r[d]).sum::<f32>() / c.len() as f32))
        .collect()
}

/// Aligns `a` and `b` (each non-empty).
pub fn warp(a: &[Row], b: &[Row]) -> WarpPath {
    warp_with_row_cost(a, b, &vec![0.0; a.len()])
}

/// Aligns `a` and `b`, each cell of row `i` costing `row_cost[i]` on top of its frame distance: rows that should
/// not stretch (a sound) pay for every frame of `b` they take, rows that may (a pause) pay nothing. Where `b` is
/// silent and `a` holds both a pause and a sound's silent closure, the pause takes the silence. The path's mean
/// distance leaves the row costs out.
pub fn warp_with_row_cost(a: &[Row], b: &[Row], row_cost: &[f32]) -> WarpPath {
    let (n, m) = (a.len(), b.len());
    if n == 0 || m == 0 {
        return WarpPath {
            cells: Vec::new(),
            mean_distance: 0.0,
        };
    }
    let window = if n.max(m) <= DIRECT_MAX || n < 4 || m < 4 {
        // A band around the diagonal, wide enough for any tempo within it.
        let band = ((n.max(m) as f64 * BAND_FRACTION) as usize).max(RADIUS);
        (0..n)
            .map(|i| {
                let centre = i as f64 * (m - 1) as f64 / (n - 1).max(1) as f64;
                let lo = (centre - band as f64).max(0.0) as usize;
                let hi = ((centre + band as f64) as usize).min(m - 1);
                (lo, hi)
            })
            .collect::<Vec<_>>()
    } else {
        let coarse_cost: Vec<f32> = row_cost
            .chunks(2)
            .map(|c| c.iter().sum::<f32>() / c.len() as f32)
            .collect();
        let coarse = warp_with_row_cost(&halve(a), &halve(b), &coarse_cost);
        project(&coarse.cells, n, m)
    };
    dtw_in_window(a, b, &window, row_cost)
}

/// For each row of the finer level, the column range the coarse path covers, widened by [`RADIUS`].
fn project(coarse: &[(u32, u32)], n: usize, m: usize) -> Vec<(usize, usize)> {
    let mut lo = vec![usize::MAX; n];
    let mut hi = vec![0usize; n];
    for &(ci, cj) in coarse {
        for di in 0..2 {
            let i = ci as usize * 2 + di;
            if i >= n {
                continue;
            }
            let j0 = cj as usize * 2;
            let j1 = (j0 + 1).min(m - 1);
            lo[i] = lo[i].min(j0);
            hi[i] = hi[i].max(j1);
        }
    }
    // Fill rows the path skipped, then widen and make the window monotone (so a path exists).
    for i in 0..n {
        if lo[i] == usize::MAX {
            let (pl, ph) = if i > 0 { (lo[i - 1], hi[i - 1]) } else { (0, 0) };
            lo[i] = pl;
            hi[i] = ph;
        }
    }
    let mut w: Vec<(usize, usize)> = (0..n)
        .map(|i| (lo[i].saturating_sub(RADIUS), (hi[i] + RADIUS).min(m - 1)))
        .collect();
    for i in 1..n {
        w[i].0 = w[i].0.max(w[i - 1].0);
        w[i].1 = w[i].1.max(w[i - 1].1);
    }
    for i in (0..n - 1).rev() {
        w[i].1 = w[i].1.min(w[i + 1].1);
        w[i].0 = w[i].0.min(w[i + 1].0);
    }
    w[0].0 = 0;
    w[n - 1].1 = m - 1;
    // Consecutive rows must overlap or touch for a connected path.
    for i in 1..n {
        if w[i].0 > w[i - 1].1 + 1 {
            w[i].0 = w[i - 1].1 + 1;
        }
    }
    w
}

/// Standard symmetric DTW (steps (1,0), (0,1), (1,1), each adding the cell's distance) inside a window of column
/// ranges per row; memory is the window's cells (one byte each for the back-pointers) plus two rows of costs.
fn dtw_in_window(a: &[Row], b: &[Row], window: &[(usize, usize)], row_cost: &[f32]) -> WarpPath {
    let n = a.len();
    let mut offsets = Vec::with_capacity(n + 1);
    let mut total = 0usize;
    for &(lo, hi) in window {
        offsets.push(total);
        total += hi + 1 - lo;
    }
    offsets.push(total);
    // 0 diagonal, 1 from (i-1, j), 2 from (i, j-1).
    let mut back = vec![0u8; total];
    let inf = f64::INFINITY;
    let mut prev: Vec<f64> = Vec::new();
    let mut prev_lo = 0usize;
    for i in 0..n {
        let (lo, hi) = window[i];
        let mut cur = vec![inf; hi + 1 - lo];
        for j in lo..=hi {
            let d = (frame_distance(&a[i], &b[j]) + row_cost.get(i).copied().unwrap_or(0.0)) as f64;
            let up = |jj: usize| -> f64 {
                if i == 0 || jj < prev_lo || jj >= prev_lo + prev.len() {
                    inf
                } else {
                    prev[jj - prev_lo]
                }
            };
            let diag = if j > 0 { up(j - 1) } else { inf };
            let vert = up(j);
            let left = if j > lo { cur[j - 1 - lo] } else { inf };
            let (best, dir) = if i == 0 && j == 0 {
                (0.0, 0)
            } else if diag <= vert && diag <= left {
                (diag, 0)
            } else if vert <= left {
                (vert, 1)
            } else {
                (left, 2)
            };
            cur[j - lo] = best + d;
            back[offsets[i] + j - lo] = dir;
        }
        prev = cur;
        prev_lo = lo;
    }
    // Backtrack from the end.
    let m_last = window[n - 1].1;
    let mut cells = Vec::with_capacity(n + b.len());
    let (mut i, mut j) = (n - 1, m_last);
    let mut sum = 0f64;
    loop {
        cells.push((i as u32, j as u32));
        sum += frame_distance(&a[i], &b[j]) as f64;
        if i == 0 && j == 0 {
            break;
        }
        let (lo, _) = window[i];
        let dir = back[offsets[i] + j - lo];
        match dir {
            0 if i > 0 && j > 0 => {
                i -= 1;
                j -= 1;
            }
            1 if i > 0 => i -= 1,
            _ if j > 0 => j -= 1,
            _ => i -= 1,
        }
    }
    cells.reverse();
    let len = cells.len().max(1) as f64;
    WarpPath {
        cells,
        mean_distance: sum / len,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn seq(values: &[f32]) -> Vec<Row> {
        values
            .iter()
            .map(|&v| {
                let mut r = [0f32; FEATURE_DIM];
                r[0] = v;
                r[1] = (v * 0.7).sin();
                r
            })
            .collect()
    }

    #[test]
    fn identical_sequences_warp_on_the_diagonal() {
        let a = seq(&(0..50).map(|i| i as f32).collect::<Vec<_>>());
        let p = warp(&a, &a);
        assert!(p.cells.iter().all(|&(i, j)| i == j));
        assert_eq!(p.mean_distance, 0.0);
    }

    #[test]
    fn a_stretched_copy_maps_back() {
        // b is a at half speed: b[j] = a[j / 2].
        let av: Vec<f32> = (0..3000)
            .map(|i| (i as f32 * 0.05).sin() * 10.0 + i as f32 * 0.01)
            .collect();
        let bv: Vec<f32> = (0..6000).map(|j| av[j / 2]).collect();
        let p = warp(&seq(&av), &seq(&bv));
        assert_eq!(p.cells.first(), Some(&(0, 0)));
        assert_eq!(p.cells.last(), Some(&(2999, 5999)));
        for &(i, j) in &p.cells {
            assert!((j as i64 / 2 - i as i64).abs() <= 1, "({i}, {j})");
        }
        for w in p.cells.windows(2) {
            let (di, dj) = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            assert!(di <= 1 && dj <= 1 && di + dj >= 1);
        }
    }
}
