//! The non-rigid fit: the template's net points move so that the template's face, deformed by its own binding
//! (linear in the points: x = Σ wⱼ·Pⱼ + ΔV), lies on the imported mesh. Each round pairs every face sample with its
//! closest point on the mesh and solves the least-squares problem
//! Σₖ |Σⱼ wₖⱼ·Pⱼ + ΔVₖ − cₖ|² + λ Σ₍ᵢ,ⱼ₎∈net curves |(Pᵢ − Pⱼ) − (Qᵢ − Qⱼ)|² + μ Σⱼ |Pⱼ − Qⱼ|²
//! for the points P (Q: the template's own points), with λ lowered from stiff to supple.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use crate::orient::Placement;
use crate::spatial::TriangleGrid;
use crate::template::{Sample, Template, deformed};

/// Stiffness schedule (relative to the data term per point) and rounds per stage.
const STAGES: [f32; 5] = [8.0, 2.0, 0.6, 0.2, 0.06];
const ROUNDS_PER_STAGE: usize = 3;
/// The stages of the second fit, after the landmarks are found.
pub(crate) const LANDMARK_STAGES: [f32; 3] = [0.6, 0.2, 0.06];
/// A landmark's weight against one surface sample, per net point.
const LANDMARK_WEIGHT: f64 = 0.5;
/// The weight of a landmark the mesh shows itself (a loop's corner, a fold pit, a groove's end, a mask's chin edge,
/// full lips' fold at the cheek) or a person gave: four times that of one found less directly (the midline
/// profile's extrema and the points moved with them to keep the fitted shape, an eyeball's height, a filled eye's
/// creases and inner-corner pit), so that it is met where the template's shape disagrees (on MediaPipe's face the
/// fold pits were met only within 2–6 mm at the single weight, and its chin's edge within 2 mm; m18's lip folds,
/// 6–7 mm behind the lips' front, within 4 mm; its filled eyes' pits, held as firmly, pulled the inner eye corners
/// off: 0.020 → 0.053 ENS0).
const FIRM_LANDMARK_WEIGHT: f64 = 2.0;

/// A landmark's weight, by what placed it.
fn weight(cue: &str) -> f64 {
    match cue {
        "mouth slit" | "eye opening" | "fissure groove" | "fold pit" | "lip fold" | "chin edge" | "given" => {
            FIRM_LANDMARK_WEIGHT
        }
        _ => LANDMARK_WEIGHT,
    }
}

/// The fitted net points in the template frame (MPEG-4 axes, template millimetres).
pub(crate) fn fit_net(template: &Template, grid: &TriangleGrid, placement: &Placement) -> Vec<Vec3> {
    fit_net_from(template, grid, placement, &template.points, &STAGES, &[])
}

/// [`fit_net`] from `start`, over the stiffness stages given, with landmarks: template samples that must land on
/// given points (template frame), weighted [`LANDMARK_WEIGHT`] or [`FIRM_LANDMARK_WEIGHT`] times a surface sample.
pub(crate) fn fit_net_from(
    template: &Template,
    grid: &TriangleGrid,
    placement: &Placement,
    start: &[Vec3],
    stages: &[f32],
    landmarks: &[Landmark],
) -> Vec<Vec3> {
    let n = template.points.len();
    let to_file = placement.template_to_file;
    let to_template = to_file.inverse();
    let mut edges = Vec::new();
    for c in &template.net.curves {
        for w in c.points.windows(2) {
            edges.push((w[0] as usize, w[1] as usize));
        }
    }
    let q: Vec<DVec3> = template.points.iter().map(|p| p.as_dvec3()).collect();
    let mut points = start.to_vec();
    let samples: &[Sample] = &template.face;
    let per_point = samples.len() as f64 / n as f64;
    for &stiffness in stages {
        for _ in 0..ROUNDS_PER_STAGE {
            let pairs: Vec<(usize, Vec3, f32)> = samples
                .par_iter()
                .enumerate()
                .filter_map(|(k, s)| {
                    let x = deformed(s, &points);
                    let c = grid.closest(to_file.apply(x))?;
                    Some((k, to_template.apply(c.point), c.distance / to_file.scale))
                })
                .collect();
            if pairs.len() < n {
                return points;
            }
            let mut d: Vec<f32> = pairs.iter().map(|p| p.2).collect();
            d.sort_by(f32::total_cmp);
            let cut = (d[d.len() / 2] * 4.0).max(template.ens0_mm * 0.05);
            let lambda = stiffness as f64 * per_point;
            let mu = 0.02 * per_point;
            let mut m = vec![0f64; n * n];
            let mut rhs = vec![DVec3::ZERO; n];
            for (k, target, dist) in &pairs {
                if *dist > cut {
                    continue;
                }
                let s = &samples[*k];
                let goal = (*target - s.residual).as_dvec3();
                for &(i, wi) in &s.weights {
                    let (i, wi) = (i as usize, wi as f64);
                    rhs[i] += goal * wi;
                    for &(j, wj) in &s.weights {
                        m[i * n + j as usize] += wi * wj as f64;
                    }
                }
            }
            for &(i, j) in &edges {
                m[i * n + i] += lambda;
                m[j * n + j] += lambda;
                m[i * n + j] -= lambda;
                m[j * n + i] -= lambda;
                let d = (q[i] - q[j]) * lambda;
                rhs[i] += d;
                rhs[j] -= d;
            }
            for i in 0..n {
                m[i * n + i] += mu;
                rhs[i] += q[i] * mu;
            }
            // Landmarks may hold some axes only (a mouth corner's height and width, not its depth): then one system
            // per axis; when every landmark holds all three (or there are none), the three axes share one system.
            let uniform = landmarks.iter().all(|l| l.axes == Vec3::ONE);
            let systems: &[usize] = if uniform { &[0] } else { &[0, 1, 2] };
            let mut solved = vec![DVec3::ZERO; n];
            for &axis in systems {
                let mut ma = m.clone();
                let mut ra = rhs.clone();
                for l in landmarks {
                    let w = weight(l.cue) * per_point * l.axes.to_array()[axis] as f64;
                    if w == 0.0 {
                        continue;
                    }
                    let goal = (l.target - l.sample.residual).as_dvec3();
                    for &(i, wi) in &l.sample.weights {
                        let (i, wi) = (i as usize, wi as f64);
                        ra[i] += goal * wi * w;
                        for &(j, wj) in &l.sample.weights {
                            ma[i * n + j as usize] += wi * wj as f64 * w;
                        }
                    }
                }
                let Some(x) = solve_cholesky(&mut ma, n, &ra) else {
                    return points;
                };
                if uniform {
                    solved = x;
                    break;
                }
                for (o, v) in solved.iter_mut().zip(&x) {
                    match axis {
                        0 => o.x = v.x,
                        1 => o.y = v.y,
                        _ => o.z = v.z,
                    }
                }
            }
            points = solved.iter().map(|p| p.as_vec3()).collect();
        }
    }
    points
}

/// A template sample that should land on a point (template frame), on the axes whose weight is 1; `cue` names what
/// in the mesh placed it.
#[derive(Clone, Debug)]
pub(crate) struct Landmark {
    pub sample: Sample,
    pub target: Vec3,
    pub axes: Vec3,
    pub cue: &'static str,
}

/// Solves M·X = B for a symmetric positive definite M (n×n, row-major, overwritten) and three right-hand sides.
fn solve_cholesky(m: &mut [f64], n: usize, b: &[DVec3]) -> Option<Vec<DVec3>> {
    for j in 0..n {
        let mut d = m[j * n + j];
        for k in 0..j {
            d -= m[j * n + k] * m[j * n + k];
        }
        if d <= 0.0 || !d.is_finite() {
            return None;
        }
        let d = d.sqrt();
        m[j * n + j] = d;
        for i in j + 1..n {
            let mut s = m[i * n + j];
            for k in 0..j {
                s -= m[i * n + k] * m[j * n + k];
            }
            m[i * n + j] = s / d;
        }
    }
    let mut y = vec![DVec3::ZERO; n];
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= y[k] * m[i * n + k];
        }
        y[i] = s / m[i * n + i];
    }
    let mut x = vec![DVec3::ZERO; n];
    for i in (0..n).rev() {
        let mut s = y[i];
        for k in i + 1..n {
            s -= x[k] * m[k * n + i];
        }
        x[i] = s / m[i * n + i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
