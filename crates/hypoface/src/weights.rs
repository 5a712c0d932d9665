//! Weight tracks for the rigs people already use, from a performance: ARKit's 52 blend shapes (fitted to the
//! feature points' motion), the 15 Oculus/Meta visemes, VRM 1.0's presets, and Rhubarb's mouth cues.
//!
//! **ARKit-52 is a solver, not a lookup.** What each shape moves is written down once, as FAPs
//! (`data/arkit52.tsv`, with where each row comes from). On a face, each shape becomes the motion of the feature
//! points it causes ([`FaceGeometry::apply`]); each frame's weights are then the bounded least-squares fit
//! (0 ≤ w ≤ 1) of that frame's feature-point motion (head rotation aside: that is the head node's, not a shape's),
//! by projected coordinate descent on the normal equations, warm-started from the frame before. The constraints rigs
//! rely on hold: `mouthClose` ≤ `jawOpen` (with the two equal the lips are sealed however far the jaw is open: the
//! table computes `mouthClose` on each face as the lower lip raised by what `jawOpen` drops it), blinks reach 1 (a
//! blink's FAPs are the `eyeBlink` rows), and left and right are separate shapes. Each frame reports its fit residual
//! (the RMS over the feature points of what the 52 shapes cannot reproduce, in the face's units).
//!
//! Where ARKit cannot express a FAP, the fit gives the nearest combination and the residual says how far it is:
//! the corner's depth (`mouthDimple*` has no FAP and always fits 0), tongue FAPs other than the tip's thrust and rise,
//! pupil dilation, ear FAPs, and head pitch, yaw and roll (left out of the fit: a rig turns its head node).

use std::collections::BTreeMap;
use std::path::Path;

use fap_codec::{FaceGeometry, FapFrame, FapId, FapuKind};
use hypoface_core::{FeaturePointId, Vec3};
use hypoface_lipsync::{OCULUS_NAMES, Timeline};

use crate::{Error, Performance};

/// ARKit's 52 blend-shape names, in Apple's order (Left/Right are the subject's own sides).
pub const ARKIT_NAMES: [&str; 52] = [
    "eyeBlinkLeft",
    "eyeLookDownLeft",
    "eyeLookInLeft",
    "eyeLookOutLeft",
    "eyeLookUpLeft",
    "eyeSquintLeft",
    "eyeWideLeft",
    "eyeBlinkRight",
    "eyeLookDownRight",
    "eyeLookInRight",
    "eyeLookOutRight",
    "eyeLookUpRight",
    "eyeSquintRight",
    "eyeWideRight",
    "jawForward",
    "jawLeft",
    "jawRight",
    "jawOpen",
    "mouthClose",
    "mouthFunnel",
    "mouthPucker",
    "mouthLeft",
    "mouthRight",
    "mouthSmileLeft",
    "mouthSmileRight",
    "mouthFrownLeft",
    "mouthFrownRight",
    "mouthDimpleLeft",
    "mouthDimpleRight",
    "mouthStretchLeft",
    "mouthStretchRight",
    "mouthRollLower",
    "mouthRollUpper",
    "mouthShrugLower",
    "mouthShrugUpper",
    "mouthPressLeft",
    "mouthPressRight",
    "mouthLowerDownLeft",
    "mouthLowerDownRight",
    "mouthUpperUpLeft",
    "mouthUpperUpRight",
    "browDownLeft",
    "browDownRight",
    "browInnerUp",
    "browOuterUpLeft",
    "browOuterUpRight",
    "cheekPuff",
    "cheekSquintLeft",
    "cheekSquintRight",
    "noseSneerLeft",
    "noseSneerRight",
    "tongueOut",
];

/// VRM 1.0's preset expressions this crate writes: the mouth, blinks, look-at, and the emotions FAP 2 has.
pub const VRM_NAMES: [&str; 17] = [
    "aa",
    "ih",
    "ou",
    "ee",
    "oh",
    "blink",
    "blinkLeft",
    "blinkRight",
    "lookUp",
    "lookDown",
    "lookLeft",
    "lookRight",
    "happy",
    "angry",
    "sad",
    "relaxed",
    "surprised",
];

const JAW_OPEN: usize = 17;
const MOUTH_CLOSE: usize = 18;

/// Weights per frame for a set of named shapes.
#[derive(Clone, Debug, PartialEq)]
pub struct WeightTrack {
    /// Frames per second; frame k is at k/fps seconds.
    pub fps: f64,
    /// The shapes' names.
    pub names: Vec<String>,
    /// One row of weights (in `names` order, each in [0, 1]) per frame.
    pub frames: Vec<Vec<f32>>,
    /// Per frame, the fit residual where the weights are a fit (ARKit): RMS over the feature points, model units.
    pub residual: Option<Vec<f32>>,
}

impl WeightTrack {
    /// The weight of `name` in frame `k` (0 for an unknown name or frame).
    pub fn weight(&self, k: usize, name: &str) -> f32 {
        let Some(i) = self.names.iter().position(|n| n == name) else {
            return 0.0;
        };
        self.frames.get(k).and_then(|f| f.get(i)).copied().unwrap_or(0.0)
    }

    /// CSV: a header `t_ms,<name>,<name>,…` and one row per frame (weights to 4 decimals).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("t_ms");
        for n in &self.names {
            s.push(',');
            s.push_str(n);
        }
        s.push('\n');
        for (k, f) in self.frames.iter().enumerate() {
            s.push_str(&format_ms(k, self.fps));
            for w in f {
                s.push_str(&format!(",{w:.4}"));
            }
            s.push('\n');
        }
        s
    }

    /// JSON: `{"fps", "names":[…], "frames":[{"t_ms", "weights":{name: w}}]}` (with `"residual"` per frame for a
    /// fit).
    pub fn to_json(&self) -> String {
        let frames: Vec<serde_json::Value> = self
            .frames
            .iter()
            .enumerate()
            .map(|(k, f)| {
                let weights: serde_json::Map<String, serde_json::Value> = self
                    .names
                    .iter()
                    .zip(f)
                    .map(|(n, w)| (n.clone(), serde_json::json!(round4(*w))))
                    .collect();
                let mut o = serde_json::json!({ "t_ms": k as f64 * 1000.0 / self.fps, "weights": weights });
                if let Some(r) = self.residual.as_ref().and_then(|r| r.get(k)) {
                    o["residual"] = serde_json::json!(round4(*r));
                }
                o
            })
            .collect();
        serde_json::json!({ "fps": self.fps, "names": self.names, "frames": frames }).to_string()
    }

    /// Writes the track as `.json` or `.csv` (by the file's extension), whole or not at all: it goes to a
    /// temporary file beside `path` first, renamed into place.
    pub fn write(&self, path: &Path) -> Result<(), Error> {
        let text = match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("json") => self.to_json(),
            Some("csv") => self.to_csv(),
            _ => {
                return Err(Error::InvalidArgument(format!(
                    "{}: a weight track is written as .json or .csv",
                    path.display()
                )));
            }
        };
        write_whole(path, text.as_bytes())
    }
}

/// Writes `bytes` to `path` through a temporary file beside it, so a failed write leaves nothing half-done.
pub(crate) fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), Error> {
    let io = |source| Error::Io {
        path: path.display().to_string(),
        source,
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.partial"));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

fn format_ms(k: usize, fps: f64) -> String {
    let t = k as f64 * 1000.0 / fps;
    let s = format!("{t:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

fn round4(w: f32) -> f64 {
    (f64::from(w) * 1e4).round() / 1e4
}

/// What each ARKit shape moves, as FAPs at weight 1 (one list per shape, [`ARKIT_NAMES`] order).
#[derive(Clone, Debug, PartialEq)]
pub struct ArkitTable {
    rows: Vec<Vec<(FapId, f32)>>,
}

impl ArkitTable {
    /// The table this crate ships (`data/arkit52.tsv`).
    pub fn builtin() -> ArkitTable {
        // The shipped table is tested to parse; an empty table (every weight 0) would be the only other outcome.
        Self::parse(include_str!("../data/arkit52.tsv")).unwrap_or(ArkitTable {
            rows: vec![Vec::new(); 52],
        })
    }

    /// Reads a table: lines `shape<TAB>fap<TAB>value[<TAB>comment]`, `#` comments. An unknown shape, a FAP outside
    /// 3–68, or a value that is not a finite number is [`Error::Table`] with its line and field.
    pub fn parse(text: &str) -> Result<ArkitTable, Error> {
        let mut rows = vec![Vec::new(); 52];
        for (i, line) in text.lines().enumerate() {
            let line_no = i + 1;
            if line.trim().is_empty() || line.trim_start().starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split('\t').collect();
            let bad = |field: usize, message: String| Error::Table {
                line: line_no,
                field,
                message,
            };
            if fields.len() < 3 {
                return Err(bad(
                    fields.len() + 1,
                    "expected shape, FAP and value, separated by tabs".into(),
                ));
            }
            let shape = ARKIT_NAMES
                .iter()
                .position(|n| *n == fields[0].trim())
                .ok_or_else(|| bad(1, format!("{:?} is not one of ARKit's 52 shapes", fields[0].trim())))?;
            let fap = fields[1]
                .trim()
                .parse::<u8>()
                .ok()
                .filter(|n| (3..=68).contains(n))
                .and_then(FapId::new)
                .ok_or_else(|| bad(2, format!("{:?} is not a low-level FAP (3-68)", fields[1].trim())))?;
            let value = fields[2]
                .trim()
                .parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(3, format!("{:?} is not a finite number", fields[2].trim())))?;
            rows[shape].push((fap, value));
        }
        Ok(ArkitTable { rows })
    }

    /// The FAPs of shape `index` ([`ARKIT_NAMES`] order) at weight 1.
    pub fn row(&self, index: usize) -> &[(FapId, f32)] {
        self.rows.get(index).map_or(&[], Vec::as_slice)
    }
}

/// The ARKit fit for one face.
#[derive(Clone, Debug)]
pub struct ArkitSolver {
    face: FaceGeometry,
    points: Vec<FeaturePointId>,
    neutral: Vec<Vec3>,
    /// Per shape, its FAPs at weight 1 (mouthClose computed on the face).
    rows: Vec<Vec<(FapId, f32)>>,
    /// Per shape, the feature points' motion at weight 1, flattened (x, y, z per point).
    basis: Vec<Vec<f32>>,
    /// Indices (into `points`) of the points the jaw carries.
    jaw_points: Vec<usize>,
    /// The same, only its non-zero coordinates (index, value): a shape moves few points.
    sparse: Vec<Vec<(usize, f32)>>,
    /// The normal equations' matrix (52 × 52, row-major), with a small ridge.
    gram: Vec<f32>,
    /// Groups of shapes that move no feature point in common (eyes, brows, mouth …): each is fitted on its own, with
    /// its own block of `gram`.
    blocks: Vec<(Vec<usize>, Vec<f32>)>,
}

impl ArkitSolver {
    /// The fit for `face`, from `table`.
    pub fn new(face: &FaceGeometry, table: &ArkitTable) -> Result<ArkitSolver, Error> {
        let points: Vec<FeaturePointId> = {
            let mut p: Vec<FeaturePointId> = face.points.keys().copied().collect();
            p.sort();
            p
        };
        let neutral: Vec<Vec3> = points.iter().map(|id| face.points[id]).collect();
        let mut rows: Vec<Vec<(FapId, f32)>> = (0..52).map(|i| table.row(i).to_vec()).collect();
        rows[MOUTH_CLOSE] = mouth_close_row(face, &rows[JAW_OPEN])?;
        let mut solver = ArkitSolver {
            face: face.clone(),
            points,
            neutral,
            rows,
            basis: Vec::new(),
            sparse: Vec::new(),
            jaw_points: Vec::new(),
            gram: Vec::new(),
            blocks: Vec::new(),
        };
        solver.basis = solver
            .rows
            .iter()
            .map(|row| {
                // Linearised about half weight, where speech spends its time (the jaw's turn is not linear).
                let mut f = FapFrame::new();
                for &(id, v) in row {
                    f.set(id, v * 0.5)?;
                }
                Ok(solver.motion(&f).into_iter().map(|x| x * 2.0).collect())
            })
            .collect::<Result<_, Error>>()?;
        solver.jaw_points = fap_codec::JAW_POINTS
            .iter()
            .filter_map(|n| n.parse::<FeaturePointId>().ok())
            .filter_map(|id| solver.points.iter().position(|p| *p == id))
            .collect();
        solver.sparse = solver
            .basis
            .iter()
            .map(|b| b.iter().copied().enumerate().filter(|(_, x)| *x != 0.0).collect())
            .collect();
        let n = 52;
        let mut gram = vec![0.0f32; n * n];
        for i in 0..n {
            for j in 0..n {
                gram[i * n + j] = dot(&solver.basis[i], &solver.basis[j]);
            }
        }
        let trace: f32 = (0..n).map(|i| gram[i * n + i]).sum();
        let ridge = 1e-3 * trace / n as f32;
        for i in 0..n {
            gram[i * n + i] += ridge;
        }
        // Connected groups of shapes (their motions overlap), by union-find.
        let mut parent: Vec<usize> = (0..n).collect();
        fn root(p: &mut [usize], i: usize) -> usize {
            let mut r = i;
            while p[r] != r {
                r = p[r];
            }
            p[i] = r;
            r
        }
        for i in 0..n {
            for j in 0..i {
                let scale = (gram[i * n + i] * gram[j * n + j]).sqrt();
                if gram[i * n + j].abs() > 1e-6 * scale {
                    let (a, b) = (root(&mut parent, i), root(&mut parent, j));
                    parent[a] = b;
                }
            }
        }
        let mut groups: BTreeMap<usize, Vec<usize>> = BTreeMap::new();
        for i in 0..n {
            let r = root(&mut parent, i);
            groups.entry(r).or_default().push(i);
        }
        solver.blocks = groups
            .into_values()
            .map(|idx| {
                let sub = idx
                    .iter()
                    .flat_map(|&i| idx.iter().map(move |&j| (i, j)))
                    .map(|(i, j)| gram[i * n + j])
                    .collect();
                (idx, sub)
            })
            .collect();
        solver.gram = gram;
        Ok(solver)
    }

    /// The FAPs of shape `index` at weight 1 on this face.
    pub fn row(&self, index: usize) -> &[(FapId, f32)] {
        self.rows.get(index).map_or(&[], Vec::as_slice)
    }

    /// The feature points' motion of `frame` (head rotation left out), flattened.
    fn motion(&self, frame: &FapFrame) -> Vec<f32> {
        let mut f = frame.clone();
        for id in [FapId::HEAD_PITCH, FapId::HEAD_YAW, FapId::HEAD_ROLL] {
            f.clear(id);
        }
        let posed = self.face.apply(&f);
        let mut out = Vec::with_capacity(self.points.len() * 3);
        for (id, n) in self.points.iter().zip(&self.neutral) {
            let d = posed.points.get(id).map_or(Vec3::ZERO, |p| *p - *n);
            out.extend([d.x, d.y, d.z]);
        }
        out
    }

    /// The weights (52, [`ARKIT_NAMES`] order) that best reproduce `frame`'s feature-point motion, starting from
    /// `warm` (the frame before), and the fit's residual (RMS over the feature points, model units).
    pub fn solve(&self, frame: &FapFrame, warm: Option<&[f32]>) -> (Vec<f32>, f32) {
        let n = 52;
        // The jaw is rigid and turns (not linear in the points): jawOpen is read from open_jaw against its row, its
        // exact motion taken out, and the other 51 shapes fitted to what is left.
        let jaw_row = self.rows[JAW_OPEN]
            .iter()
            .find(|(id, _)| *id == FapId::OPEN_JAW)
            .map_or(0.0, |x| x.1);
        let jaw = if jaw_row > 0.0 {
            (frame.get(FapId::OPEN_JAW).unwrap_or(0.0) / jaw_row).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut d = self.motion(frame);
        if jaw > 0.0 {
            // The jaw's turn alone, as FaceGeometry::apply turns it: the jaw points about the hinge.
            let angle = self.face.jaw_rotation(jaw * jaw_row);
            let q = glam::Quat::from_rotation_x(angle);
            let hinge = self.face.jaw_hinge;
            for &k in &self.jaw_points {
                let p = self.neutral[k];
                let m = hinge + q * (p - hinge) - p;
                d[3 * k] -= m.x;
                d[3 * k + 1] -= m.y;
                d[3 * k + 2] -= m.z;
            }
        }
        let c: Vec<f32> = self
            .sparse
            .iter()
            .map(|b| b.iter().map(|&(k, x)| x * d[k]).sum())
            .collect();
        let mut w: Vec<f32> = warm
            .filter(|w| w.len() == n)
            .map_or_else(|| vec![0.0; n], <[f32]>::to_vec);
        let mut lo = vec![0.0f32; n];
        let mut hi = vec![1.0f32; n];
        lo[JAW_OPEN] = jaw;
        hi[JAW_OPEN] = jaw;
        hi[MOUTH_CLOSE] = jaw;
        // The jaw's column is fixed: its share of the right-hand side is taken out (d no longer holds its motion).
        let c: Vec<f32> = (0..n)
            .map(|i| {
                c[i] + if i == JAW_OPEN {
                    0.0
                } else {
                    self.gram[i * n + JAW_OPEN] * jaw
                }
            })
            .collect();
        for (idx, sub) in &self.blocks {
            // A group at rest that nothing pulls on stays at rest (the optimum is w = 0: every gradient points out).
            if idx.iter().all(|&i| w[i] == 0.0 && lo[i] == 0.0 && c[i] <= 0.0) {
                continue;
            }
            let pick = |v: &[f32]| idx.iter().map(|&i| v[i]).collect::<Vec<f32>>();
            let mut wb = pick(&w);
            box_least_squares(sub, &pick(&c), &pick(&lo), &pick(&hi), &mut wb);
            for (k, &i) in idx.iter().enumerate() {
                w[i] = wb[k];
            }
        }
        let mut fit = vec![0.0f32; d.len()];
        for (i, (b, wi)) in self.sparse.iter().zip(&w).enumerate() {
            if *wi != 0.0 && i != JAW_OPEN {
                for &(k, x) in b {
                    fit[k] += wi * x;
                }
            }
        }
        let sq: f32 = fit.iter().zip(&d).map(|(a, b)| (a - b) * (a - b)).sum();
        (w, (sq / self.points.len().max(1) as f32).sqrt())
    }

    /// The FAPs the weights `w` stand for (the sum of the shapes' rows): what a rig driven by them shows, in FAPs.
    pub fn faps(&self, w: &[f32]) -> Result<FapFrame, Error> {
        let mut sum: BTreeMap<FapId, f32> = BTreeMap::new();
        for (row, wi) in self.rows.iter().zip(w) {
            for &(id, v) in row {
                *sum.entry(id).or_insert(0.0) += v * wi;
            }
        }
        let mut f = FapFrame::new();
        for (id, v) in sum {
            f.set(id, v)?;
        }
        Ok(f)
    }
}

/// mouthClose on this face: the lower lip raised (and brought forward) by what `jaw_open`'s row drops it (measured
/// at half weight and doubled, as the basis is linearised).
fn mouth_close_row(face: &FaceGeometry, jaw_open: &[(FapId, f32)]) -> Result<Vec<(FapId, f32)>, Error> {
    let mut f = FapFrame::new();
    for &(id, v) in jaw_open {
        f.set(id, v * 0.5)?;
    }
    let posed = face.apply(&f);
    let mns = face.fapu.unit(FapuKind::Mns);
    let mut row = Vec::new();
    let point = |n: &str| n.parse::<FeaturePointId>().ok();
    for (fap, name) in [
        (FapId::RAISE_B_MIDLIP, "2.3"),
        (FapId::RAISE_B_LIP_LM, "2.8"),
        (FapId::RAISE_B_LIP_RM, "2.9"),
        (FapId::RAISE_B_MIDLIP_O, "8.2"),
        (FapId::RAISE_B_LIP_LM_O, "8.7"),
        (FapId::RAISE_B_LIP_RM_O, "8.8"),
    ] {
        if let Some(id) = point(name)
            && let (Some(n), Some(p)) = (face.points.get(&id), posed.points.get(&id))
        {
            row.push((fap, 2.0 * (n.y - p.y) / mns));
            if fap == FapId::RAISE_B_MIDLIP {
                row.push((FapId::PUSH_B_LIP, 2.0 * (n.z - p.z) / mns));
            }
        }
    }
    Ok(row)
}

/// Minimises ½ wᵀGw − cᵀw over lo ≤ w ≤ hi (G symmetric positive definite, n × n row-major) by an active-set
/// method: solve exactly (Cholesky) over the variables off their bounds, step back to the first bound crossed, free
/// a bound variable whose gradient points inside; starts from `w` (clamped) and leaves the answer there.
fn box_least_squares(g: &[f32], c: &[f32], lo: &[f32], hi: &[f32], w: &mut [f32]) {
    let n = c.len();
    for i in 0..n {
        w[i] = w[i].clamp(lo[i], hi[i].max(lo[i]));
    }
    let fixed = |i: usize| hi[i] <= lo[i];
    let grad = |w: &[f32], i: usize| -> f64 {
        (0..n).map(|j| f64::from(g[i * n + j]) * f64::from(w[j])).sum::<f64>() - f64::from(c[i])
    };
    // Free: off its bounds, or on one with the gradient pointing inside.
    let mut free: Vec<bool> = (0..n).map(|i| !fixed(i) && w[i] > lo[i] && w[i] < hi[i]).collect();
    for _ in 0..4 * n {
        let idx: Vec<usize> = (0..n).filter(|&i| free[i]).collect();
        let z = solve_free(g, c, w, &idx, &free);
        let Some(z) = z else { return };
        // Step towards z as far as the bounds allow.
        let mut alpha = 1.0f64;
        let mut blocking = None;
        for (k, &i) in idx.iter().enumerate() {
            let (wi, zi) = (f64::from(w[i]), z[k]);
            let a = if zi < f64::from(lo[i]) {
                (wi - f64::from(lo[i])) / (wi - zi)
            } else if zi > f64::from(hi[i]) {
                (f64::from(hi[i]) - wi) / (zi - wi)
            } else {
                continue;
            };
            if a < alpha {
                alpha = a.max(0.0);
                blocking = Some(i);
            }
        }
        for (k, &i) in idx.iter().enumerate() {
            let v = f64::from(w[i]) + alpha * (z[k] - f64::from(w[i]));
            w[i] = (v as f32).clamp(lo[i], hi[i]);
        }
        if let Some(b) = blocking {
            w[b] = if z[idx.iter().position(|&i| i == b).unwrap_or(0)] < f64::from(lo[b]) {
                lo[b]
            } else {
                hi[b]
            };
            free[b] = false;
            continue;
        }
        // Free every bound variable whose gradient points inside (all at once: few rounds per frame).
        let mut released = false;
        for i in 0..n {
            if free[i] || fixed(i) {
                continue;
            }
            let gi = grad(w, i);
            let wants = if w[i] <= lo[i] { -gi } else { gi };
            if wants > 1e-7 {
                free[i] = true;
                released = true;
            }
        }
        if !released {
            return;
        }
    }
}

/// The unconstrained optimum over the variables `idx` with the others held at `w`: G_FF z = c_F − G_FA w_A, by
/// Cholesky (f64). None when the system is not positive definite.
fn solve_free(g: &[f32], c: &[f32], w: &[f32], idx: &[usize], free: &[bool]) -> Option<Vec<f64>> {
    let n = c.len();
    let m = idx.len();
    let mut a = vec![0.0f64; m * m];
    let mut b = vec![0.0f64; m];
    for (r, &i) in idx.iter().enumerate() {
        for (s, &j) in idx.iter().enumerate() {
            a[r * m + s] = f64::from(g[i * n + j]);
        }
        b[r] = f64::from(c[i])
            - (0..n)
                .filter(|&j| !free[j] && w[j] != 0.0)
                .map(|j| f64::from(g[i * n + j]) * f64::from(w[j]))
                .sum::<f64>();
    }
    // Cholesky: a = L Lᵀ, in place (lower triangle), row slices so the inner products need no index checks.
    for j in 0..m {
        let (head, tail) = a.split_at_mut((j + 1) * m);
        let row_j = &mut head[j * m..];
        let d2 = row_j[j] - row_j[..j].iter().map(|x| x * x).sum::<f64>();
        if d2 <= 1e-12 {
            return None;
        }
        let d = d2.sqrt();
        row_j[j] = d;
        let lj = &row_j[..j];
        for row_i in tail.chunks_mut(m) {
            let v = row_i[j] - row_i[..j].iter().zip(lj).map(|(x, y)| x * y).sum::<f64>();
            row_i[j] = v / d;
        }
    }
    for i in 0..m {
        let row_i = &a[i * m..(i + 1) * m];
        b[i] = (b[i] - row_i[..i].iter().zip(&b[..i]).map(|(x, y)| x * y).sum::<f64>()) / row_i[i];
    }
    for i in (0..m).rev() {
        let mut v = b[i];
        for k in i + 1..m {
            v -= a[k * m + i] * b[k];
        }
        b[i] = v / a[i * m + i];
    }
    Some(b)
}

fn dot(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

impl Performance {
    /// ARKit-52 weights for every frame, fitted on `face` ([`ArkitSolver`]), with each frame's residual.
    pub fn arkit_weights(&self, face: &FaceGeometry) -> Result<WeightTrack, Error> {
        use rayon::prelude::*;
        let solver = ArkitSolver::new(face, &ArkitTable::builtin())?;
        // The fit is strictly convex, so a warm start changes only how fast it gets there: fixed runs of frames,
        // each warm-started from the frame before it, go over rayon's pool (the same bytes on any thread count).
        let fitted: Vec<(Vec<f32>, f32)> = self
            .stream
            .frames
            .par_chunks(64)
            .flat_map_iter(|run| {
                // A frame that moves the face as the one before (a held pause: only the head breathes) has its
                // weights.
                let mut last: Option<(FapFrame, Vec<f32>, f32)> = None;
                run.iter()
                    .map(|f| {
                        let mut key = f.clone();
                        for id in [FapId::HEAD_PITCH, FapId::HEAD_YAW, FapId::HEAD_ROLL] {
                            key.clear(id);
                        }
                        if let Some((k, w, r)) = &last
                            && *k == key
                        {
                            return (w.clone(), *r);
                        }
                        let (w, r) = solver.solve(f, last.as_ref().map(|l| l.1.as_slice()));
                        last = Some((key, w.clone(), r));
                        (w, r)
                    })
                    .collect::<Vec<_>>()
            })
            .collect();
        let (frames, residual): (Vec<Vec<f32>>, Vec<f32>) = fitted.into_iter().unzip();
        Ok(WeightTrack {
            fps: f64::from(self.stream.fps),
            names: ARKIT_NAMES.iter().map(|s| s.to_string()).collect(),
            frames,
            residual: Some(residual),
        })
    }

    /// The 15 Oculus/Meta visemes per frame (`sil PP FF TH DD kk CH SS nn RR aa E ih oh ou`), from the timeline: each
    /// phoneme's viseme is full over its span and ramps in and out over 60 ms beside it; overlapping ramps share, so
    /// the weights of a frame sum to at most 1. An empty timeline (a `.fap` file) gives all frames `sil`.
    pub fn oculus_weights(&self) -> WeightTrack {
        let fps = f64::from(self.stream.fps);
        WeightTrack {
            fps,
            names: OCULUS_NAMES.iter().map(|s| s.to_string()).collect(),
            frames: oculus_frames(&self.timeline, fps, self.stream.frames.len()),
            residual: None,
        }
    }

    /// VRM 1.0 presets per frame: the mouth (`aa ih ou ee oh`) from the Oculus visemes by the common mapping (aa→aa,
    /// E→ee, ih→ih, oh→oh, ou→ou, the tongue and teeth consonants DD kk CH SS nn RR half `ih`, FF TH a fifth `aa`; PP
    /// and sil are VRM's closed neutral mouth), blinks and look-at from the ARKit fit on `face`, and the emotions
    /// FAP 2 has (`happy` joy, `angry` anger, `sad` sadness, `surprised` surprise; `relaxed` has no FAP 2
    /// counterpart and stays 0, fear and disgust have no VRM preset).
    pub fn vrm_weights(&self, face: &FaceGeometry) -> Result<WeightTrack, Error> {
        Ok(self.vrm_weights_from(&self.arkit_weights(face)?))
    }

    /// [`Performance::vrm_weights`] from this performance's ARKit track, already fitted.
    pub fn vrm_weights_from(&self, arkit: &WeightTrack) -> WeightTrack {
        let oculus = self.oculus_weights();
        let frames = (0..self.stream.frames.len())
            .map(|k| {
                let o = |n: &str| oculus.weight(k, n);
                let a = |n: &str| arkit.weight(k, n);
                let consonants: f32 = ["DD", "kk", "CH", "SS", "nn", "RR"].iter().map(|n| o(n)).sum();
                let (bl, br) = (a("eyeBlinkLeft"), a("eyeBlinkRight"));
                let blink = bl.min(br);
                let e = self.expressions.get(k).copied().unwrap_or_default().weights;
                vec![
                    (o("aa") + 0.2 * (o("FF") + o("TH"))).min(1.0),
                    (o("ih") + 0.5 * consonants).min(1.0),
                    o("ou"),
                    o("E"),
                    o("oh"),
                    blink,
                    bl - blink,
                    br - blink,
                    0.5 * (a("eyeLookUpLeft") + a("eyeLookUpRight")),
                    0.5 * (a("eyeLookDownLeft") + a("eyeLookDownRight")),
                    0.5 * (a("eyeLookOutLeft") + a("eyeLookInRight")),
                    0.5 * (a("eyeLookInLeft") + a("eyeLookOutRight")),
                    e[0],
                    e[2],
                    e[1],
                    0.0,
                    e[5],
                ]
            })
            .collect();
        WeightTrack {
            fps: arkit.fps,
            names: VRM_NAMES.iter().map(|s| s.to_string()).collect(),
            frames,
            residual: None,
        }
    }

    /// Rhubarb Lip Sync's mouth cues as TSV (`seconds<TAB>cue`, a line where the cue changes), from the strongest
    /// Oculus viseme of each frame: A closed (PP), B slightly open (most consonants, ih), C open (E), D wide (aa),
    /// E rounded (oh), F puckered (ou), G f/v (FF), H l/n (nn), X rest (sil).
    pub fn rhubarb_cues(&self) -> String {
        let oculus = self.oculus_weights();
        let mut out = String::new();
        let mut last = None;
        for (k, f) in oculus.frames.iter().enumerate() {
            let best = f
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(0, |(i, _)| i);
            let cue = [
                'X', 'A', 'G', 'B', 'B', 'B', 'B', 'B', 'H', 'B', 'D', 'C', 'B', 'E', 'F',
            ][best.min(14)];
            if last != Some(cue) {
                out.push_str(&format!("{:.2}\t{cue}\n", k as f64 / oculus.fps));
                last = Some(cue);
            }
        }
        out
    }
}

fn oculus_frames(timeline: &Timeline, fps: f64, n_frames: usize) -> Vec<Vec<f32>> {
    const RAMP_MS: f64 = 60.0;
    (0..n_frames)
        .map(|k| {
            let t = k as f64 * 1000.0 / fps;
            let mut w = vec![0.0f32; 15];
            let first = timeline.phonemes.partition_point(|p| p.end_ms + RAMP_MS < t);
            for p in timeline.phonemes[first..]
                .iter()
                .take_while(|p| p.start_ms - RAMP_MS <= t)
            {
                let a = if t < p.start_ms {
                    1.0 - (p.start_ms - t) / RAMP_MS
                } else if t > p.end_ms {
                    1.0 - (t - p.end_ms) / RAMP_MS
                } else {
                    1.0
                };
                w[usize::from(p.viseme.min(14))] += a.max(0.0) as f32;
            }
            let total: f32 = w.iter().sum();
            if total <= 0.0 {
                w[0] = 1.0;
            } else if total > 1.0 {
                for x in &mut w {
                    *x /= total;
                }
            }
            w
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn face() -> FaceGeometry {
        FaceGeometry::new(fap_codec::reference_face_points()).unwrap()
    }

    #[test]
    fn the_table_has_every_shape_but_the_dimples_and_bad_tables_say_where() {
        let t = ArkitTable::builtin();
        for (i, name) in ARKIT_NAMES.iter().enumerate() {
            let empty = t.row(i).is_empty();
            assert_eq!(
                empty,
                matches!(*name, "mouthDimpleLeft" | "mouthDimpleRight" | "mouthClose"),
                "{name}"
            );
        }
        let e = ArkitTable::parse("# c\njawOpen\t3\t1024\nmouthSmile\t12\t300\n").unwrap_err();
        assert!(matches!(e, Error::Table { line: 3, field: 1, .. }), "{e}");
        let e = ArkitTable::parse("jawOpen\t2\t1024\n").unwrap_err();
        assert!(matches!(e, Error::Table { line: 1, field: 2, .. }), "{e}");
        let e = ArkitTable::parse("jawOpen\t3\tlots\n").unwrap_err();
        assert!(
            matches!(e, Error::Table { line: 1, field: 3, .. }) && e.to_string().contains("lots"),
            "{e}"
        );
        let e = ArkitTable::parse("jawOpen 3 1024\n").unwrap_err();
        assert!(matches!(e, Error::Table { line: 1, .. }), "{e}");
    }

    #[test]
    fn known_weights_come_back_from_their_faps() {
        let s = ArkitSolver::new(&face(), &ArkitTable::builtin()).unwrap();
        let mut truth = vec![0.0f32; 52];
        for (name, w) in [
            ("jawOpen", 0.6),
            ("mouthSmileLeft", 0.5),
            ("eyeBlinkLeft", 1.0),
            ("browInnerUp", 0.3),
        ] {
            truth[ARKIT_NAMES.iter().position(|n| *n == name).unwrap()] = w;
        }
        let (w, residual) = s.solve(&s.faps(&truth).unwrap(), None);
        for (i, name) in ARKIT_NAMES.iter().enumerate() {
            assert!((w[i] - truth[i]).abs() < 0.02, "{name}: {} for {}", w[i], truth[i]);
        }
        assert!(residual < 0.05, "{residual}");
        // Left and right stay apart: the right eye did not blink, the right corner did not smile.
        assert!(w[7] < 0.02 && w[24] < 0.02);
    }

    #[test]
    fn closed_lips_on_an_open_jaw_fit_mouth_close_equal_to_jaw_open() {
        let f = face();
        let s = ArkitSolver::new(&f, &ArkitTable::builtin()).unwrap();
        // The jaw open and the lower lip brought back up to the upper one: a sealed bilabial on an open jaw.
        let mut truth = vec![0.0f32; 52];
        truth[JAW_OPEN] = 0.4;
        truth[MOUTH_CLOSE] = 0.4;
        let frame = s.faps(&truth).unwrap();
        let posed = f.apply(&frame);
        let id = |n: &str| n.parse::<FeaturePointId>().unwrap();
        let gap = posed.points[&id("2.2")].distance(posed.points[&id("2.3")]);
        assert!(gap < 0.05 * f.fapu.MNS0, "the lips are {gap} apart");
        let (w, _) = s.solve(&frame, None);
        assert!(
            (w[JAW_OPEN] - 0.4).abs() < 0.03 && (w[MOUTH_CLOSE] - 0.4).abs() < 0.03,
            "{:?}",
            &w[17..19]
        );
        assert!(w[MOUTH_CLOSE] <= w[JAW_OPEN]);
    }

    #[test]
    fn tracks_write_as_csv_or_json_and_nothing_half_done() {
        let t = WeightTrack {
            fps: 30.0,
            names: vec!["a".into(), "b".into()],
            frames: vec![vec![0.0, 1.0], vec![0.25, 0.5]],
            residual: None,
        };
        assert_eq!(t.to_csv(), "t_ms,a,b\n0,0.0000,1.0000\n33.333,0.2500,0.5000\n");
        let j: serde_json::Value = serde_json::from_str(&t.to_json()).unwrap();
        assert_eq!(j["names"][1], "b");
        assert_eq!(j["frames"][1]["weights"]["a"], 0.25);
        let dir = std::env::temp_dir().join(format!("hypoface-weights-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        t.write(&dir.join("w.csv")).unwrap();
        assert!(
            std::fs::read_to_string(dir.join("w.csv"))
                .unwrap()
                .starts_with("t_ms,a,b")
        );
        assert!(matches!(t.write(&dir.join("w.txt")), Err(Error::InvalidArgument(_))));
        let missing = dir.join("no/such/dir/w.json");
        assert!(matches!(t.write(&missing), Err(Error::Io { .. })));
        assert!(!missing.exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn oculus_weights_sum_to_at_most_one_and_hold_each_viseme_inside_its_span() {
        let mut t = Timeline::default();
        for (v, a, b) in [
            (0u8, 0.0, 100.0),
            (1, 100.0, 200.0),
            (10, 200.0, 400.0),
            (0, 400.0, 600.0),
        ] {
            t.phonemes.push(hypoface_lipsync::PhonemeSpan {
                ipa: None,
                symbol: "x".into(),
                start_ms: a,
                end_ms: b,
                viseme: v,
                sapi_viseme: None,
                oculus: OCULUS_NAMES[v as usize],
                word: None,
                lips: None,
            });
        }
        t.duration_ms = 600.0;
        let frames = oculus_frames(&t, 100.0, 60);
        for f in &frames {
            assert!(f.iter().sum::<f32>() <= 1.0 + 1e-5);
            assert!(f.iter().all(|w| (0.0..=1.0).contains(w)));
        }
        // The middle of the PP span (150 ms) is mostly PP; the middle of aa (300 ms) all aa.
        assert!(frames[15][1] > 0.5, "{:?}", frames[15]);
        assert_eq!(frames[30][10], 1.0);
    }
}
