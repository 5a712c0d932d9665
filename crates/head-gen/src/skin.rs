//! The skin: a grid of rays (a polar cap on top, horizontal rays from the head's vertical axis below it) cast onto the
//! distance field, cut by three slits (the lip line and the two eye openings) whose two sides become separate upper
//! and lower lips and lids meeting only at the corners; lid margins tuck behind the eyeballs; a closed mouth cavity
//! joins the inner lips.

use glam::Vec3;
use hypoface_core::PartLabel;

use crate::sdf::HeadSdf;
use crate::{HeadMesh, HeadParams};

/// Columns around the head (even; denser at the front).
pub const COLUMNS: usize = 80;
/// Rows of the polar cap.
pub const CAP_ROWS: usize = 12;
/// Row spacing of the horizontal rows (mm).
pub const ROW_STEP: f32 = 3.0;
/// The cap's centre height (mm): chosen so that the eye row (y = 0) and the lip line are rows.
pub const CAP_Y: f32 = 54.0;
/// Lowest row (mm).
pub const BOTTOM_Y: f32 = -200.0;
/// Depth of the vertical axis the horizontal rays start from.
pub const AXIS_Z: f32 = -10.0;

/// Where the slits and special vertices ended up, for the feature points and part labels.
#[derive(Clone, Debug, Default)]
pub struct SkinLayout {
    /// Vertex index per (row, column); row 0 is the first cap ring.
    pub grid: Vec<Vec<u32>>,
    /// The top pole.
    pub pole: u32,
    /// Row heights of the horizontal rows (`None` for cap rows).
    pub row_y: Vec<Option<f32>>,
    /// The lip-line row.
    pub lip_row: usize,
    /// The eye row.
    pub eye_row: usize,
    /// Mouth slit: (first corner column, last corner column); interior columns lie between.
    pub mouth: (usize, usize),
    /// Left eye slit corners (columns at +x), and the right eye's.
    pub left_eye: (usize, usize),
    /// Right eye slit corners.
    pub right_eye: (usize, usize),
    /// Lower copies of the slit vertices, by (row, column).
    pub lower: std::collections::BTreeMap<(usize, usize), u32>,
    /// Strip rows of the mouth cavity per slit column (index 0 = upper lip line … last = lower lip line).
    pub cavity: Vec<Vec<u32>>,
}

/// The column angle: 0 at the front, positive towards the face's left (+x), ±π at the back.
pub fn column_angle(i: usize) -> f32 {
    // Exactly mirror-symmetric: column N − i is column i's angle negated, bit for bit.
    let half = COLUMNS / 2;
    let (k, sign) = if i >= half { (i - half, 1.0) } else { (half - i, -1.0) };
    let t = k as f32 / half as f32;
    sign * std::f32::consts::PI * (0.35 * t + 0.65 * t * t * t)
}

fn cast(sdf: &HeadSdf, origin: Vec3, dir: Vec3) -> Vec3 {
    // March in from outside to the first crossing, then bisect.
    let (mut t, step) = (200.0f32, 1.0f32);
    let mut prev = t;
    while t > 0.0 {
        if sdf.eval(origin + dir * t) < 0.0 {
            let (mut lo, mut hi) = (t, prev);
            for _ in 0..30 {
                let mid = 0.5 * (lo + hi);
                if sdf.eval(origin + dir * mid) < 0.0 {
                    lo = mid
                } else {
                    hi = mid
                }
            }
            return origin + dir * (0.5 * (lo + hi));
        }
        prev = t;
        t -= step;
    }
    origin
}

fn horizontal(sdf: &HeadSdf, y: f32, theta: f32) -> Vec3 {
    cast(sdf, Vec3::new(0.0, y, AXIS_Z), Vec3::new(theta.sin(), 0.0, theta.cos()))
}

/// Opening of an eye slit at |x| (the upper and lower lid's offset from the slit row), 0 at the corners.
fn lid_opening(p: &HeadParams, x: f32) -> f32 {
    let (cx, hw) = (p.pupil_distance * 0.5, p.eye_width * 0.5);
    let s = (x.abs() - cx) / hw;
    if s.abs() >= 1.0 {
        0.0
    } else {
        p.iris_diameter * 0.5 * (1.0 - s * s).powf(0.6)
    }
}

/// How far rows near the eye row are pushed to open the eye (above +, below −), for a row at height `y`.
fn lid_push(p: &HeadParams, x: f32, y: f32, upper: bool) -> f32 {
    let h = lid_opening(p, x);
    let reach = 12.0;
    if upper {
        h * (1.0 - y / reach).clamp(0.0, 1.0)
    } else {
        -h * (1.0 + y / reach).clamp(0.0, 1.0)
    }
}

/// Builds the skin into `mesh`.
pub fn build_skin(p: &HeadParams, mesh: &mut HeadMesh) -> SkinLayout {
    let sdf = HeadSdf::new(p);
    let mut lay = SkinLayout::default();
    let n_body = ((CAP_Y - BOTTOM_Y) / ROW_STEP).round() as usize;
    let rows = CAP_ROWS + n_body;
    let cap_c = Vec3::new(0.0, CAP_Y, AXIS_Z);
    lay.row_y = (0..rows)
        .map(|r| (r >= CAP_ROWS).then(|| CAP_Y - ROW_STEP * (r - CAP_ROWS + 1) as f32))
        .collect();
    let row_of = |y: f32| CAP_ROWS + ((CAP_Y - y) / ROW_STEP).round() as usize - 1;
    lay.lip_row = row_of(p.lip_y());
    lay.eye_row = row_of(0.0);
    let eye_band = |y: f32| y.abs() < 12.0;

    let pole_pos = cast(&sdf, cap_c, Vec3::Y);
    lay.pole = mesh.vertex(pole_pos, [0.5, 0.0], PartLabel::Skin, 0);
    // Every ray is independent: cast them on all cores, then add the vertices in order (same bytes as a serial run).
    let hits: Vec<Vec3> = {
        use rayon::prelude::*;
        let row_y = &lay.row_y;
        let eye_row = lay.eye_row;
        (0..rows * COLUMNS)
            .into_par_iter()
            .map(|k| {
                let (r, i) = (k / COLUMNS, k % COLUMNS);
                let th = column_angle(i);
                match row_y[r] {
                    None => {
                        let a = std::f32::consts::FRAC_PI_2 * (r + 1) as f32 / CAP_ROWS as f32;
                        cast(&sdf, cap_c, Vec3::new(a.sin() * th.sin(), a.cos(), a.sin() * th.cos()))
                    }
                    Some(y) => {
                        let first = horizontal(&sdf, y, th);
                        if eye_band(y) && r != eye_row && first.z > 30.0 {
                            let dy = lid_push(p, first.x, y, y > 0.0);
                            if dy != 0.0 { horizontal(&sdf, y + dy, th) } else { first }
                        } else {
                            first
                        }
                    }
                }
            })
            .collect()
    };
    for r in 0..rows {
        let mut row = Vec::with_capacity(COLUMNS);
        for i in 0..COLUMNS {
            let uv = [i as f32 / COLUMNS as f32, (r + 1) as f32 / (rows + 1) as f32];
            row.push(mesh.vertex(hits[r * COLUMNS + i], uv, PartLabel::Skin, 0));
        }
        lay.grid.push(row);
    }

    // Slit columns: front columns whose lip/eye-row vertex falls inside the opening.
    let front = |i: usize| column_angle(i).abs() < 1.2;
    let x_at = |mesh: &HeadMesh, r: usize, i: usize| mesh.positions[lay.grid[r][i] as usize].x;
    let nearest = |mesh: &HeadMesh, r: usize, x: f32| -> usize {
        (0..COLUMNS)
            .filter(|&i| front(i))
            .min_by(|&a, &b| (x_at(mesh, r, a) - x).abs().total_cmp(&(x_at(mesh, r, b) - x).abs()))
            .unwrap_or(COLUMNS / 2)
    };
    let inner_corner = p.mouth_width * 0.5 - 2.0;
    lay.mouth = (
        nearest(mesh, lay.lip_row, -inner_corner),
        nearest(mesh, lay.lip_row, inner_corner),
    );
    let (cx, hw) = (p.pupil_distance * 0.5, p.eye_width * 0.5);
    lay.left_eye = (nearest(mesh, lay.eye_row, cx - hw), nearest(mesh, lay.eye_row, cx + hw));
    lay.right_eye = (
        nearest(mesh, lay.eye_row, -cx - hw),
        nearest(mesh, lay.eye_row, -cx + hw),
    );

    // Open the eye slits: the grid vertex is the upper lid's margin, a copy the lower lid's.
    let r_e = lay.eye_row;
    for (a, b) in [lay.left_eye, lay.right_eye] {
        for i in a + 1..b {
            let th = column_angle(i);
            let x = x_at(mesh, r_e, i);
            let up = horizontal(&sdf, lid_opening(p, x), th);
            let lo = horizontal(&sdf, -lid_opening(p, x), th);
            let g = lay.grid[r_e][i] as usize;
            mesh.positions[g] = up;
            mesh.parts[g] = PartLabel::UpperEyelid;
            let uv = mesh.uvs[g];
            let l = mesh.vertex(lo, uv, PartLabel::LowerEyelid, 0);
            lay.lower.insert((r_e, i), l);
        }
    }
    // The lips touch at rest: the lower lip's copies start where the upper lip's vertices are.
    let r_m = lay.lip_row;
    for i in lay.mouth.0 + 1..lay.mouth.1 {
        let g = lay.grid[r_m][i] as usize;
        let (pos, uv) = (mesh.positions[g], mesh.uvs[g]);
        mesh.parts[g] = PartLabel::UpperLip;
        let l = mesh.vertex(pos, uv, PartLabel::LowerLip, 0);
        lay.lower.insert((r_m, i), l);
    }

    // Part labels of the lips and lids around the slits.

    for (r, row) in lay.grid.iter().enumerate() {
        let Some(y) = lay.row_y[r] else { continue };
        for &v in row {
            let q = mesh.positions[v as usize];
            if q.z < 40.0 {
                continue;
            }
            let (dy_lip, ax) = (y - p.lip_y(), q.x.abs());
            // Red lips: a lens over the lip line, as tall as each red lip at the middle, closing at the corners.
            let lens = (1.0 - (ax / (p.mouth_width * 0.5 + 1.0)).powi(2)).max(0.0).sqrt();
            if dy_lip > 0.0 && dy_lip <= p.upper_lip_height * lens + 0.5 {
                mesh.parts[v as usize] = PartLabel::UpperLip;
            } else if dy_lip < 0.0 && -dy_lip <= p.lower_lip_height * lens + 0.5 {
                mesh.parts[v as usize] = PartLabel::LowerLip;
            } else if eye_band(y) && (ax - cx).abs() < hw + 2.0 && r != r_e {
                mesh.parts[v as usize] = if y > 0.0 {
                    PartLabel::UpperEyelid
                } else {
                    PartLabel::LowerEyelid
                };
            }
        }
    }

    // Skin triangles.
    let tris = {
        let mut t = Vec::new();
        let wrap = |i: usize| (i + 1) % COLUMNS;
        for i in 0..COLUMNS {
            HeadMesh::tri(&mut t, lay.pole, lay.grid[0][i], lay.grid[0][wrap(i)]);
        }
        for r in 0..rows - 1 {
            for i in 0..COLUMNS {
                let j = wrap(i);
                let top = |c: usize| lay.lower.get(&(r, c)).copied().unwrap_or(lay.grid[r][c]);
                let (a, d) = (top(i), top(j));
                let (b, c) = (lay.grid[r + 1][i], lay.grid[r + 1][j]);
                HeadMesh::quad(&mut t, a, b, c, d);
            }
        }
        t
    };
    mesh.submesh("skin", "skin").extend(tris);

    // Lid margins tuck behind the eyeballs (inside them, so nothing shows through the opening's rim).
    for (a, b, sign) in [
        (lay.left_eye.0, lay.left_eye.1, 1.0f32),
        (lay.right_eye.0, lay.right_eye.1, -1.0),
    ] {
        let c = p.left_eye_center() * Vec3::new(sign, 1.0, 1.0);
        let r_in = p.eyeball_diameter * 0.5 - 1.0;
        let margin = |lay: &SkinLayout, i: usize, upper: bool| -> u32 {
            if upper || i == a || i == b {
                lay.grid[r_e][i]
            } else {
                lay.lower[&(r_e, i)]
            }
        };
        let mut inner = std::collections::BTreeMap::new();
        for upper in [true, false] {
            for i in a..=b {
                let m = margin(&lay, i, upper);
                let key = (i, upper && i != a && i != b);
                if inner.contains_key(&key) {
                    continue;
                }
                let q = mesh.positions[m as usize];
                let part = mesh.parts[m as usize];
                let v = mesh.vertex(c + (q - c).normalize_or_zero() * r_in, mesh.uvs[m as usize], part, 0);
                inner.insert(key, v);
            }
        }
        let list = mesh.submesh("skin", "skin");
        for upper in [true, false] {
            for i in a..b {
                let (m0, m1) = (margin(&lay, i, upper), margin(&lay, i + 1, upper));
                let k = |i: usize| (i, upper && i != a && i != b);
                let (n0, n1) = (inner[&k(i)], inner[&k(i + 1)]);
                if upper {
                    HeadMesh::quad(list, m0, n0, n1, m1);
                } else {
                    HeadMesh::quad(list, m0, m1, n1, n0);
                }
            }
        }
    }

    // The mouth cavity: a closed bag from the upper inner lip, back and up to the palate, down the back wall, and
    // forward along the floor to the lower inner lip. Corners pinch to a line.
    let (ma, mb) = lay.mouth;
    let (k_sheet, m_wall) = (8usize, 4usize);
    let depth = 32.0;
    let corner_x = inner_corner.max(1.0);
    let strip_rows = 2 * k_sheet + m_wall;
    for i in ma..=mb {
        let top = lay.grid[r_m][i];
        let bottom = if i == ma || i == mb { top } else { lay.lower[&(r_m, i)] };
        let lip = mesh.positions[top as usize];
        let w = (1.0 - (lip.x / (corner_x + 2.0)).powi(2)).max(0.0).sqrt();
        let mut col = Vec::with_capacity(strip_rows + 1);
        let point = |s: usize| -> (Vec3, PartLabel, u32) {
            // s = 0 upper lip line … strip_rows lower lip line.
            let (k, upper) = if s <= k_sheet {
                (s as f32 / k_sheet as f32, 1.0)
            } else if s >= k_sheet + m_wall {
                ((strip_rows - s) as f32 / k_sheet as f32, -1.0)
            } else {
                (1.0, 1.0 - 2.0 * (s - k_sheet) as f32 / m_wall as f32)
            };
            // Slightly inwards first (so the bag stays inside the cheeks at the corners), wider at the back.
            let spread = 1.0 - 0.25 * k + 0.45 * k * k;
            let lift = if upper > 0.0 { 10.0 } else { 14.0 };
            let dy = upper * lift * w * (std::f32::consts::FRAC_PI_2 * k).sin();
            let pos = Vec3::new(lip.x * spread, lip.y + dy, lip.z - depth * k);
            // The inside of the mouth follows the lips it hangs from: only the red lips' patches take it.
            let part = PartLabel::MouthCavity;
            let rigid = 0;
            (pos, part, rigid)
        };
        col.push(top);
        for s in 1..strip_rows {
            if (i == ma || i == mb) && s > strip_rows / 2 {
                // Corners: the bag's two sheets meet here.
                let mirror = col[strip_rows - s];
                col.push(mirror);
                continue;
            }
            let (pos, part, rigid) = point(s);
            let uv = mesh.uvs[top as usize];
            col.push(mesh.vertex(pos, uv, part, rigid));
        }
        col.push(bottom);
        lay.cavity.push(col);
    }
    let list = mesh.submesh("mouth", "mouth");
    for c in 0..lay.cavity.len() - 1 {
        for s in 0..strip_rows {
            let (a, b) = (lay.cavity[c][s], lay.cavity[c][s + 1]);
            let (d, e) = (lay.cavity[c + 1][s], lay.cavity[c + 1][s + 1]);
            HeadMesh::quad(list, a, d, e, b);
        }
    }
    lay
}
