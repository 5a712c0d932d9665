//! The skin's control cage, authored along the face's edge loops and refined later by two Catmull–Clark levels.
//!
//! - **The skull, face and neck** are a grid of rays (a polar cap on top, horizontal rays from the head's vertical
//!   axis below it) cast onto the distance field; rows are denser on the face and placed at the eye row and the lip
//!   line.
//! - **The mouth, each eye and the nose** replace a rectangular hole of that grid with concentric edge loops. Every loop
//!   has the hole rim's vertex count, so they join the grid with quads only.
//!   - The mouth has four loops inside the rim: the lip line (a slit whose upper and lower sides are separate
//!     vertices that meet only at the corners), the vermilion border, and two loops around the lips.
//!   - Each eye has three: the lid margins (a slit held open, tangent to the iris), the lid fold and one loop around
//!     the lids.
//!   - The nose has two, round a core grid over the tip and the wings (the first loop is the core's rim).
//! - Inner loops follow the feature's own curve (lip outline with Cupid's bow, lid arcs with a canthal tilt); outer
//!   loops divide the way to the rim evenly. They are cast onto the field from the front.
//! - The lid margins tuck behind the eyeballs, and a closed mouth cavity joins the inner lips.
//! - Semi-sharp creases run along the lip line, the vermilion border, the lid margins and the alar groove.
//!
//! Loop vertex `k` of a loop with `m` vertices: `k = 0` is the corner at the lower x, `k` grows over the upper side to
//! the other corner at `m / 2` and comes back along the lower side. Upper side `1..m/2`, lower side `m/2+1..m`.

use std::collections::BTreeMap;

use glam::{Vec2, Vec3};
use hypoface_core::PartLabel;

use crate::sdf::HeadSdf;
use crate::{HeadMesh, HeadParams};

/// Columns around the head (even; denser at the front).
pub const COLUMNS: usize = 36;
/// Rows of the polar cap.
pub const CAP_ROWS: usize = 8;
/// The cap's centre height (mm); the horizontal rows start one step below it.
pub const CAP_Y: f32 = 42.0;
/// Lowest row (mm): the neck's rim.
pub const BOTTOM_Y: f32 = -165.0;
/// Depth of the vertical axis the horizontal rays start from.
pub const AXIS_Z: f32 = -10.0;
/// Row spacing above the eyes (mm).
const BROW_STEP: f32 = 6.0;
/// Grid rows between the eye row and the lip line, and between the lip line and the chin.
const EYE_TO_LIP_ROWS: usize = 12;
const LIP_TO_CHIN_ROWS: usize = 8;
/// Half the height of the mouth's and the eyes' holes, in rows.
const HOLE_HALF_ROWS: usize = 3;

/// Crease sharpness of the lid margins, the lip line and the vermilion border (levels of sharp subdivision).
const LID_MARGIN_SHARPNESS: f32 = 2.0;
const LIP_LINE_SHARPNESS: f32 = 1.0;
const VERMILION_SHARPNESS: f32 = 1.0;
const ALAR_SHARPNESS: f32 = 1.0;

/// Concentric edge loops of the mouth or an eye: `rings[0]` is the opening (the slit), the last is the hole's rim in
/// the grid.
#[derive(Clone, Debug, Default)]
pub struct EdgeLoops {
    /// Loop vertices, innermost first.
    pub rings: Vec<Vec<u32>>,
}

impl EdgeLoops {
    /// Vertices per loop.
    pub fn len(&self) -> usize {
        self.rings.first().map_or(0, Vec::len)
    }

    /// Whether there are no loops.
    pub fn is_empty(&self) -> bool {
        self.rings.is_empty()
    }

    /// The upper side of loop `j` from the lower-x corner to the other corner (both corners included).
    pub fn upper(&self, j: usize) -> Vec<u32> {
        let m = self.len();
        self.rings[j][..=m / 2].to_vec()
    }

    /// The lower side of loop `j` from the lower-x corner to the other corner (both corners included).
    pub fn lower(&self, j: usize) -> Vec<u32> {
        let m = self.len();
        (0..=m / 2).map(|k| self.rings[j][(m - k) % m]).collect()
    }
}

/// Where the cage's loops and special vertices are, for the feature points, the part labels and the subdivision.
#[derive(Clone, Debug, Default)]
pub struct SkinLayout {
    /// Grid vertex per (row, column); `None` inside the mouth's and eyes' holes. Row 0 is the first cap ring.
    pub grid: Vec<Vec<Option<u32>>>,
    /// The top pole.
    pub pole: u32,
    /// Row heights of the horizontal rows (`None` for cap rows).
    pub row_y: Vec<Option<f32>>,
    /// The lip-line row and the eye row.
    pub lip_row: usize,
    /// The eye row.
    pub eye_row: usize,
    /// The mouth's loops.
    pub mouth: EdgeLoops,
    /// The left eye's loops (+x).
    pub left_eye: EdgeLoops,
    /// The right eye's loops.
    pub right_eye: EdgeLoops,
    /// The nose's loops; `rings[0]` is the rim of its core, a small grid over the tip and wings (`nose_core`).
    pub nose: EdgeLoops,
    /// The nose's core grid, (row, column), rows from the top; its rim is `nose.rings[0]`.
    pub nose_core: Vec<Vec<u32>>,
    /// Strip rows of the mouth cavity per upper-lip-line vertex (index 0 = upper lip line … last = lower lip line).
    pub cavity: Vec<Vec<u32>>,
    /// Semi-sharp creases of the cage: edge (lower index first) → sharpness.
    pub creases: BTreeMap<(u32, u32), f32>,
    /// Every vertex of the cage (skin and mouth cavity).
    pub cage_vertices: Vec<u32>,
}

/// Every column's angle ([`column_angle`]), computed once per head.
fn column_angles() -> [f32; COLUMNS] {
    std::array::from_fn(column_angle)
}

/// The column angle: 0 at the front, positive towards the face's left (+x), ±π at the back. Columns are spaced by a
/// density that is highest over the face, has a second peak over the ears and is lowest at the back of the skull.
pub fn column_angle(i: usize) -> f32 {
    use std::f32::consts::PI;
    // Exactly mirror-symmetric: column N − i is column i's angle negated, bit for bit.
    let half = COLUMNS / 2;
    let (k, sign) = if i >= half { (i - half, 1.0) } else { (half - i, -1.0) };
    let density = |th: f32| 0.35 + 2.4 * (-(th / 0.75).powi(2)).exp() + 0.9 * (-((th - 1.55) / 0.3).powi(2)).exp();
    // Invert the density's running integral at k / half of its total (midpoint rule, fixed steps: deterministic).
    const STEPS: usize = 4096;
    let dth = PI / STEPS as f32;
    let total: f32 = (0..STEPS).map(|j| density((j as f32 + 0.5) * dth) * dth).sum();
    let goal = total * k as f32 / half as f32;
    if k == half {
        return sign * PI;
    }
    let mut acc = 0.0f32;
    for j in 0..STEPS {
        let step = density((j as f32 + 0.5) * dth) * dth;
        if acc + step >= goal {
            let th = (j as f32 + (goal - acc) / step) * dth;
            return sign * th;
        }
        acc += step;
    }
    sign * PI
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

/// The skin seen from the front at (x, y).
fn frontal(sdf: &HeadSdf, xy: Vec2) -> Vec3 {
    cast(sdf, Vec3::new(xy.x, xy.y, 0.0), Vec3::Z)
}

/// The heights of the horizontal rows, top to bottom, with the eye row's and the lip line's indices among them.
fn row_heights(p: &HeadParams) -> (Vec<f32>, usize, usize) {
    let mut ys: Vec<f32> = Vec::new();
    let mut y = CAP_Y - BROW_STEP;
    while y > 0.5 * BROW_STEP {
        ys.push(y);
        y -= BROW_STEP;
    }
    let eye = ys.len();
    ys.push(0.0);
    let (lip, chin) = (p.lip_y(), p.chin_y());
    ys.extend((1..=EYE_TO_LIP_ROWS).map(|k| lip * k as f32 / EYE_TO_LIP_ROWS as f32));
    let lip_row = ys.len() - 1;
    ys.extend((1..=LIP_TO_CHIN_ROWS).map(|k| lip + (chin - lip) * k as f32 / LIP_TO_CHIN_ROWS as f32));
    // The neck: steps growing from the chin's spacing down to the rim.
    let mut step = (lip - chin) / LIP_TO_CHIN_ROWS as f32 * 1.2;
    let mut y = chin - step;
    while y > BOTTOM_Y + 0.5 * step {
        ys.push(y);
        step *= 1.2;
        y -= step;
    }
    ys.push(BOTTOM_Y);
    (ys, eye, lip_row)
}

/// A rectangular hole of the grid: columns `c0..=c1`, rows `r0..=r1` (its rim included).
#[derive(Clone, Copy, Debug)]
struct Hole {
    c0: usize,
    c1: usize,
    r0: usize,
    r1: usize,
}

impl Hole {
    fn contains_vertex(&self, r: usize, i: usize) -> bool {
        r > self.r0 && r < self.r1 && i > self.c0 && i < self.c1
    }

    fn contains_cell(&self, r: usize, i: usize) -> bool {
        r >= self.r0 && r < self.r1 && i >= self.c0 && i < self.c1
    }

    /// The rim's (row, column) in loop order: from the lower-x side's middle row up, across the top towards +x, down
    /// the other side and back along the bottom.
    fn rim(&self) -> Vec<(usize, usize)> {
        let rm = (self.r0 + self.r1) / 2;
        let mut out = Vec::new();
        out.extend((self.r0 + 1..=rm).rev().map(|r| (r, self.c0)));
        out.extend((self.c0..self.c1).map(|c| (self.r0, c)));
        out.extend((self.r0..self.r1).map(|r| (r, self.c1)));
        out.extend((self.c0 + 1..=self.c1).rev().map(|c| (self.r1, c)));
        out.extend((rm + 1..=self.r1).rev().map(|r| (r, self.c0)));
        out
    }
}

/// Where loop vertex `k` of `m` sits along the loop's width: −1 at the lower-x corner, 1 at the other, the same for
/// the upper and the lower side; denser towards the corners.
fn loop_s(k: usize, m: usize) -> (f32, bool) {
    let half = m / 2;
    let (i, upper) = if k <= half { (k, true) } else { (m - k, false) };
    let t = i as f32 / half as f32;
    let phi = std::f32::consts::PI * t;
    (-(0.6 * phi.cos() + 0.4 * (1.0 - 2.0 * t)), upper)
}

/// One inner loop: its curve (x = centre + half width · s; y from the side and s) and its blend towards the rim.
struct LoopCurve {
    half_width: f32,
    y: Box<dyn Fn(f32, bool) -> f32 + Send + Sync>,
    to_rim: f32,
}

fn smooth_arc(s: f32, power: f32) -> f32 {
    (1.0 - s * s).max(0.0).powf(power)
}

/// The mouth's inner loops (lip line, vermilion border, two loops around the lips), centred at x = 0. The loops
/// around the lips divide the way from the vermilion border to the hole's rim evenly.
fn mouth_curves(p: &HeadParams) -> Vec<LoopCurve> {
    let (lip, up, lo, half) = (p.lip_y(), p.upper_lip_height, p.lower_lip_height, p.mouth_width * 0.5);
    let bow = move |s: f32| {
        // Cupid's bow: peaks over the philtral columns, a dip at the middle.
        let a = s.abs();
        smooth_arc(s, 0.45) * (1.0 + 0.10 * (-((a - 0.22) / 0.1).powi(2)).exp() - 0.10 * (-(a / 0.09).powi(2)).exp())
    };
    let border = move |s: f32, upper: bool| {
        if upper {
            lip + up * bow(s)
        } else {
            lip - lo * smooth_arc(s, 0.55)
        }
    };
    let mut curves = vec![LoopCurve {
        half_width: half - 1.5,
        y: Box::new(move |_, _| lip),
        to_rim: 0.0,
    }];
    for to_rim in [0.0, 1.0 / 3.0, 2.0 / 3.0] {
        curves.push(LoopCurve {
            half_width: half,
            y: Box::new(border),
            to_rim,
        });
    }
    curves
}

/// An eye's inner loops (lid margins, lid fold, one loop halfway from the fold to the rim) for the eye whose outward
/// direction is `outward` (+1 the left eye, −1 the right); y = 0 at the pupil.
fn eye_curves(p: &HeadParams, outward: f32) -> Vec<LoopCurve> {
    let (r_iris, half) = (p.iris_diameter * 0.5, p.eye_width * 0.5);
    // The outer corner sits a little higher than the inner one (canthal tilt).
    let tilt = move |s: f32| 1.0 * s * outward;
    let lid = move |s: f32, upper: bool, up: f32, lo: f32, power: f32| {
        let h = if upper { r_iris + up } else { -(r_iris + lo) };
        h * smooth_arc(s, power) + tilt(s)
    };
    // The lid margins are the net's own boundary curves: the Hermite curve with Catmull–Rom tangents (hypoface-core's,
    // tension 1) through corner, centre and corner, so that lids closing by their FAPs meet along their whole length,
    // not only over the pupil.
    let margin = move |s: f32, upper: bool| {
        let (y0, y1, y2) = (tilt(-1.0), if upper { r_iris } else { -r_iris }, tilt(1.0));
        let basis = |t: f32| {
            let (t2, t3) = (t * t, t * t * t);
            (
                2.0 * t3 - 3.0 * t2 + 1.0,
                t3 - 2.0 * t2 + t,
                -2.0 * t3 + 3.0 * t2,
                t3 - t2,
            )
        };
        let centre_tangent = (y2 - y0) * 0.5;
        if s <= 0.0 {
            let (h00, h10, h01, h11) = basis(s + 1.0);
            h00 * y0 + h10 * (y1 - y0) + h01 * y1 + h11 * centre_tangent
        } else {
            let (h00, h10, h01, h11) = basis(s);
            h00 * y1 + h10 * centre_tangent + h01 * y2 + h11 * (y2 - y1)
        }
    };
    vec![
        LoopCurve {
            half_width: half,
            y: Box::new(margin),
            to_rim: 0.0,
        },
        LoopCurve {
            half_width: half + 3.0,
            y: Box::new(move |s, upper| lid(s, upper, 4.5, 3.0, 0.5)),
            to_rim: 0.0,
        },
        LoopCurve {
            half_width: half + 3.0,
            y: Box::new(move |s, upper| lid(s, upper, 4.5, 3.0, 0.5)),
            to_rim: 0.5,
        },
    ]
}

/// The nose's loops, centred at x = 0: round the tip and the wings (the alar groove and the nose base below them,
/// the dorsum above), and one halfway from it to the rim. The first is the rim of the nose's core grid.
fn nose_curves(p: &HeadParams) -> Vec<LoopCurve> {
    let (base, half) = (-p.eye_to_nose_base, p.nose_width * 0.5);
    let wings_y = base + 7.0;
    let around = move |s: f32, upper: bool| {
        if upper {
            wings_y + 14.0 * smooth_arc(s, 0.5)
        } else {
            wings_y - 6.5 * smooth_arc(s, 0.5)
        }
    };
    [0.0, 0.5]
        .into_iter()
        .map(|to_rim| LoopCurve {
            half_width: half,
            y: Box::new(around),
            to_rim,
        })
        .collect()
}

/// Fills the loop `rim` (a loop of a hole `w` columns by `h` rows) with a `w × h` grid: interior vertices by
/// transfinite (Coons) interpolation of the loop in the front view, cast onto the field from the front.
fn fill_loop(sdf: &HeadSdf, mesh: &mut HeadMesh, rim: &[u32], w: usize, h: usize) -> Vec<Vec<u32>> {
    let walk = Hole {
        c0: 0,
        c1: w,
        r0: 0,
        r1: h,
    }
    .rim();
    let mut grid = vec![vec![u32::MAX; w + 1]; h + 1];
    for (k, &(r, c)) in walk.iter().enumerate() {
        grid[r][c] = rim[k];
    }
    let xy = |v: u32| mesh.positions[v as usize].truncate();
    let at = |grid: &[Vec<u32>], r: usize, c: usize| xy(grid[r][c]);
    let mut points = Vec::new();
    for r in 1..h {
        for c in 1..w {
            let (u, v) = (c as f32 / w as f32, r as f32 / h as f32);
            let (top, bottom) = (at(&grid, 0, c), at(&grid, h, c));
            let (left, right) = (at(&grid, r, 0), at(&grid, r, w));
            let corners = at(&grid, 0, 0) * ((1.0 - u) * (1.0 - v))
                + at(&grid, 0, w) * (u * (1.0 - v))
                + at(&grid, h, 0) * ((1.0 - u) * v)
                + at(&grid, h, w) * (u * v);
            let q = top * (1.0 - v) + bottom * v + left * (1.0 - u) + right * u - corners;
            points.push((r, c, q));
        }
    }
    let hits: Vec<Vec3> = {
        use rayon::prelude::*;
        points.par_iter().map(|&(_, _, q)| frontal(sdf, q)).collect()
    };
    for (&(r, c, _), q) in points.iter().zip(hits) {
        grid[r][c] = mesh.vertex(q, [0.0, 0.0], PartLabel::Skin, 0);
    }
    grid
}

/// Part labels of a hole's loops: the first `rings` loops carry `upper` on their upper side, `lower` on their lower
/// side and `corner` at the two corners; the loops outside them are skin.
#[derive(Clone, Copy)]
struct LoopLabels {
    upper: PartLabel,
    lower: PartLabel,
    corner: PartLabel,
    rings: usize,
}

impl LoopLabels {
    /// Plain skin everywhere.
    const SKIN: LoopLabels = LoopLabels {
        upper: PartLabel::Skin,
        lower: PartLabel::Skin,
        corner: PartLabel::Skin,
        rings: 0,
    };

    fn of(&self, j: usize, k: usize, m: usize) -> PartLabel {
        if j >= self.rings {
            PartLabel::Skin
        } else if k == 0 || k == m / 2 {
            self.corner
        } else if k < m / 2 {
            self.upper
        } else {
            self.lower
        }
    }
}

/// Builds the loops of one hole: the rim from the grid, the inner loops cast from the front.
#[allow(clippy::too_many_arguments, reason = "one geometric step with its inputs")]
fn build_loops(
    sdf: &HeadSdf,
    mesh: &mut HeadMesh,
    grid: &[Vec<Option<u32>>],
    hole: &Hole,
    center_x: f32,
    curves: &[LoopCurve],
    labels: LoopLabels,
) -> EdgeLoops {
    let rim: Vec<u32> = hole.rim().iter().filter_map(|&(r, c)| grid[r][c]).collect();
    let m = rim.len();
    let rim_xy: Vec<Vec2> = rim.iter().map(|&v| mesh.positions[v as usize].truncate()).collect();
    // Cast every inner loop vertex (in parallel; same bytes as a serial run).
    let hits: Vec<Vec3> = {
        use rayon::prelude::*;
        (0..curves.len() * m)
            .into_par_iter()
            .map(|n| {
                let (j, k) = (n / m, n % m);
                let c = &curves[j];
                let (s, upper) = loop_s(k, m);
                let ideal = Vec2::new(center_x + c.half_width * s, (c.y)(s, upper));
                frontal(sdf, ideal.lerp(rim_xy[k], c.to_rim))
            })
            .collect()
    };
    let mut rings = Vec::with_capacity(curves.len() + 1);
    for j in 0..curves.len() {
        let ring = (0..m)
            .map(|k| {
                let label = labels.of(j, k, m);
                mesh.vertex(hits[j * m + k], [0.0, 0.0], label, 0)
            })
            .collect();
        rings.push(ring);
    }
    rings.push(rim);
    EdgeLoops { rings }
}

/// Moves the vertices of a closed loop that is a crease of sharpness ≥ 2 so that, after two subdivision levels, they
/// land where they are now. Along such a crease both levels apply the crease rules (vertex: (6v + a + b)/8 with its
/// two loop neighbours; edge: the midpoint), which depend on the loop alone, so the loop can be fitted on its own.
fn fit_crease_loop(mesh: &mut HeadMesh, ring: &[u32]) {
    let n = ring.len();
    let target: Vec<Vec3> = ring.iter().map(|&v| mesh.positions[v as usize]).collect();
    let mut cage = target.clone();
    let crease_twice = |c: &[Vec3]| -> Vec<Vec3> {
        (0..n)
            .map(|k| {
                let (a, v, b) = (c[(k + n - 1) % n], c[k], c[(k + 1) % n]);
                let once = (v * 6.0 + a + b) / 8.0;
                (once * 6.0 + (a + v) * 0.5 + (v + b) * 0.5) / 8.0
            })
            .collect()
    };
    for _ in 0..30 {
        let after = crease_twice(&cage);
        for k in 0..n {
            cage[k] += target[k] - after[k];
        }
    }
    for (k, &v) in ring.iter().enumerate() {
        mesh.positions[v as usize] = cage[k];
    }
}

/// Creases the edges along the open path `path`.
fn crease_path(creases: &mut BTreeMap<(u32, u32), f32>, path: &[u32], sharpness: f32) {
    for w in path.windows(2) {
        creases.insert((w[0].min(w[1]), w[0].max(w[1])), sharpness);
    }
}

/// Creases the edges of the closed loop `ring`.
fn crease(creases: &mut BTreeMap<(u32, u32), f32>, ring: &[u32], sharpness: f32) {
    let closed: Vec<u32> = ring.iter().chain(ring.first()).copied().collect();
    crease_path(creases, &closed, sharpness);
}

/// Cylindrical texture coordinates of a skin point.
fn skin_uv(p: &HeadParams, q: Vec3) -> [f32; 2] {
    let u = 0.5 + q.x.atan2(q.z) / std::f32::consts::TAU;
    let v = (p.vertex_y() - q.y) / (p.vertex_y() - BOTTOM_Y);
    [u, v.clamp(0.0, 1.0)]
}

/// The eyes' labels: lids on the margin and fold loops, skin at the corners.
const EYE_LABELS: LoopLabels = LoopLabels {
    upper: PartLabel::UpperEyelid,
    lower: PartLabel::LowerEyelid,
    corner: PartLabel::Skin,
    rings: 2,
};

/// Builds the skin's cage into `mesh`.
pub fn build_skin(p: &HeadParams, mesh: &mut HeadMesh) -> SkinLayout {
    let sdf = HeadSdf::new(p);
    let mut lay = SkinLayout::default();
    let (ys, eye_body, lip_body) = row_heights(p);
    let rows = CAP_ROWS + ys.len();
    let cap_c = Vec3::new(0.0, CAP_Y, AXIS_Z);
    lay.row_y = (0..rows).map(|r| (r >= CAP_ROWS).then(|| ys[r - CAP_ROWS])).collect();
    lay.eye_row = CAP_ROWS + eye_body;
    lay.lip_row = CAP_ROWS + lip_body;

    let pole_pos = cast(&sdf, cap_c, Vec3::Y);
    lay.pole = mesh.vertex(pole_pos, skin_uv(p, pole_pos), PartLabel::Skin, 0);
    let angles = column_angles();
    // Every ray is independent: cast them on all cores, then add the vertices in order (same bytes as a serial run).
    let hits: Vec<Vec3> = {
        use rayon::prelude::*;
        let row_y = &lay.row_y;
        (0..rows * COLUMNS)
            .into_par_iter()
            .map(|k| {
                let (r, i) = (k / COLUMNS, k % COLUMNS);
                let th = angles[i];
                match row_y[r] {
                    None => {
                        let a = std::f32::consts::FRAC_PI_2 * (r + 1) as f32 / CAP_ROWS as f32;
                        cast(&sdf, cap_c, Vec3::new(a.sin() * th.sin(), a.cos(), a.sin() * th.cos()))
                    }
                    Some(y) => horizontal(&sdf, y, th),
                }
            })
            .collect()
    };

    // The holes: columns nearest the wanted x on their middle row, mirrored exactly.
    let x_at = |r: usize, i: usize| hits[r * COLUMNS + i].x;
    let column_at = |r: usize, x: f32| -> usize {
        (COLUMNS / 2..COLUMNS)
            .filter(|&i| angles[i] < std::f32::consts::FRAC_PI_2)
            .min_by(|&a, &b| (x_at(r, a) - x).abs().total_cmp(&(x_at(r, b) - x).abs()))
            .unwrap_or(COLUMNS / 2)
    };
    let (rl, re) = (lay.lip_row, lay.eye_row);
    let mouth_c1 = column_at(rl, p.mouth_width * 0.5 + 11.0);
    let mouth = Hole {
        c0: COLUMNS - mouth_c1,
        c1: mouth_c1,
        r0: rl - HOLE_HALF_ROWS,
        r1: rl + HOLE_HALF_ROWS,
    };
    let (cx, hw) = (p.pupil_distance * 0.5, p.eye_width * 0.5);
    let eye_c0 = column_at(re, cx - hw - 6.0).max(COLUMNS / 2 + 1);
    let mut eye_c1 = column_at(re, cx + hw + 6.0).max(eye_c0 + 2);
    if (eye_c1 - eye_c0) % 2 == 1 {
        // An even width puts a loop vertex right over the pupil.
        eye_c1 += 1;
    }
    let left_eye = Hole {
        c0: eye_c0,
        c1: eye_c1,
        r0: re - HOLE_HALF_ROWS,
        r1: re + HOLE_HALF_ROWS,
    };
    let right_eye = Hole {
        c0: COLUMNS - eye_c1,
        c1: COLUMNS - eye_c0,
        ..left_eye
    };
    // The nose: from the eyes' lower rim row to the mouth's upper one, wider than the wings.
    let nose_c1 = column_at(re + 2 * HOLE_HALF_ROWS, p.nose_width * 0.5 + 7.0).clamp(COLUMNS / 2 + 2, mouth_c1 - 1);
    let nose = Hole {
        c0: COLUMNS - nose_c1,
        c1: nose_c1,
        r0: re + HOLE_HALF_ROWS,
        r1: rl - HOLE_HALF_ROWS,
    };
    let holes = [mouth, left_eye, right_eye, nose];

    for r in 0..rows {
        let mut row = Vec::with_capacity(COLUMNS);
        for i in 0..COLUMNS {
            if holes.iter().any(|h| h.contains_vertex(r, i)) {
                row.push(None);
                continue;
            }
            let q = hits[r * COLUMNS + i];
            row.push(Some(mesh.vertex(q, skin_uv(p, q), PartLabel::Skin, 0)));
        }
        lay.grid.push(row);
    }

    lay.mouth = build_loops(
        &sdf,
        mesh,
        &lay.grid,
        &mouth,
        0.0,
        &mouth_curves(p),
        // The mouth's corners belong to the upper lip.
        LoopLabels {
            upper: PartLabel::UpperLip,
            lower: PartLabel::LowerLip,
            corner: PartLabel::UpperLip,
            rings: 2,
        },
    );
    lay.left_eye = build_loops(&sdf, mesh, &lay.grid, &left_eye, cx, &eye_curves(p, 1.0), EYE_LABELS);
    lay.right_eye = build_loops(&sdf, mesh, &lay.grid, &right_eye, -cx, &eye_curves(p, -1.0), EYE_LABELS);
    lay.nose = build_loops(&sdf, mesh, &lay.grid, &nose, 0.0, &nose_curves(p), LoopLabels::SKIN);
    lay.nose_core = fill_loop(&sdf, mesh, &lay.nose.rings[0], nose.c1 - nose.c0, nose.r1 - nose.r0);
    for &v in lay.nose_core.iter().flatten() {
        mesh.uvs[v as usize] = skin_uv(p, mesh.positions[v as usize]);
    }
    for loops in [&lay.mouth, &lay.left_eye, &lay.right_eye, &lay.nose] {
        for &v in loops.rings.iter().flatten() {
            mesh.uvs[v as usize] = skin_uv(p, mesh.positions[v as usize]);
        }
    }

    // Skin faces: the grid outside the holes, then the loops.
    let mut faces = Vec::new();
    let g = |r: usize, i: usize| lay.grid[r][i % COLUMNS].unwrap_or(u32::MAX);
    for i in 0..COLUMNS {
        HeadMesh::tri(&mut faces, lay.pole, g(0, i), g(0, i + 1));
    }
    for r in 0..rows - 1 {
        for i in 0..COLUMNS {
            if holes.iter().any(|h| h.contains_cell(r, i)) {
                continue;
            }
            HeadMesh::quad(&mut faces, g(r, i), g(r + 1, i), g(r + 1, i + 1), g(r, i + 1));
        }
    }
    for r in 0..lay.nose_core.len() - 1 {
        let (a, b) = (&lay.nose_core[r], &lay.nose_core[r + 1]);
        for c in 0..a.len() - 1 {
            HeadMesh::quad(&mut faces, a[c], b[c], b[c + 1], a[c + 1]);
        }
    }
    for loops in [&lay.mouth, &lay.left_eye, &lay.right_eye, &lay.nose] {
        let m = loops.len();
        for pair in loops.rings.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            for k in 0..m {
                let n = (k + 1) % m;
                HeadMesh::quad(&mut faces, a[k], a[n], b[n], b[k]);
            }
        }
    }
    mesh.submesh("skin", "skin").extend(faces);

    // Lid margins tuck behind the eyeballs (inside them, so nothing shows through the opening's rim). The margins are
    // fitted first, so that the smooth lids pass through the cast margin (tangent to the iris).
    for loops in [&lay.left_eye, &lay.right_eye] {
        fit_crease_loop(mesh, &loops.rings[0]);
    }
    for (loops, sign) in [(&lay.left_eye, 1.0f32), (&lay.right_eye, -1.0)] {
        let c = p.left_eye_center() * Vec3::new(sign, 1.0, 1.0);
        let r_in = p.eyeball_diameter * 0.5 - 1.0;
        let margin = &loops.rings[0];
        let inner: Vec<u32> = margin
            .iter()
            .map(|&v| {
                let (q, part, uv) = (mesh.positions[v as usize], mesh.parts[v as usize], mesh.uvs[v as usize]);
                mesh.vertex(c + (q - c).normalize_or_zero() * r_in, uv, part, 0)
            })
            .collect();
        let m = margin.len();
        // Its own submesh: the pink of the conjunctiva, seen in the eyes' corners.
        let list = mesh.submesh("lid_tuck", "conjunctiva");
        for k in 0..m {
            let n = (k + 1) % m;
            HeadMesh::quad(list, inner[k], inner[n], margin[n], margin[k]);
        }
        crease(&mut lay.creases, margin, LID_MARGIN_SHARPNESS);
    }
    crease(&mut lay.creases, &lay.mouth.rings[0], LIP_LINE_SHARPNESS);
    // The alar groove and the nose base: the lower half of the loop round the wings, fading out at its corners.
    let lower_wings = lay.nose.lower(0);
    crease_path(&mut lay.creases, &lower_wings, ALAR_SHARPNESS);
    crease(&mut lay.creases, &lay.mouth.rings[1], VERMILION_SHARPNESS);

    // The mouth cavity: a closed bag from the upper inner lip, back and up to the palate, down the back wall, and
    // forward along the floor to the lower inner lip. Corners pinch to a line.
    let (upper, lower) = (lay.mouth.upper(0), lay.mouth.lower(0));
    let (k_sheet, m_wall) = (3usize, 2usize);
    let depth = 32.0;
    let corner_x = (p.mouth_width * 0.5 - 1.5).max(1.0);
    let strip_rows = 2 * k_sheet + m_wall;
    let last = upper.len() - 1;
    for (i, (&top, &bottom)) in upper.iter().zip(&lower).enumerate() {
        let lip = mesh.positions[top as usize];
        let w = (1.0 - (lip.x / (corner_x + 2.0)).powi(2)).max(0.0).sqrt();
        let mut col = Vec::with_capacity(strip_rows + 1);
        let point = |s: usize| -> Vec3 {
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
            Vec3::new(lip.x * spread, lip.y + dy, lip.z - depth * k)
        };
        col.push(top);
        for s in 1..strip_rows {
            if (i == 0 || i == last) && s > strip_rows / 2 {
                // Corners: the bag's two sheets meet here.
                let mirror = col[strip_rows - s];
                col.push(mirror);
                continue;
            }
            let uv = mesh.uvs[top as usize];
            // The inside of the mouth follows the lips it hangs from: only the red lips' patches take it.
            col.push(mesh.vertex(point(s), uv, PartLabel::MouthCavity, 0));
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
    lay.cage_vertices = (0..mesh.positions.len() as u32).collect();
    lay
}
