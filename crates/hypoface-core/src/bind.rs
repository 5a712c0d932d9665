//! Binding mesh vertices to the hypothetical surfaces (the paper's eq. 3).

use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

use crate::deform::{BindingRecord, NO_PATCH, WeightEntry, surface_frame_basis};
use crate::{CoreError, Execution, FaceNet, PartLabel, SurfaceFrame};

/// How residuals ΔV are stored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ResidualFrame {
    /// In world axes, as the paper does: ΔV stays fixed while the surface moves.
    #[default]
    World,
    /// In the surface's local frame (Hu, normal × Hu, normal) at (u, v): ΔV turns with the skin (beyond the paper).
    Surface,
}

/// Binding options.
#[derive(Clone, Copy, Debug)]
pub struct BindOptions {
    /// A vertex farther than this from every patch it may bind to stays unbound (model units).
    pub max_distance: f32,
    /// Coarse samples per patch side for the projection seed.
    pub seed_samples: u32,
    /// Newton iterations at most.
    pub max_iterations: u32,
    /// Residual storage.
    pub residual_frame: ResidualFrame,
    /// Bind vertices on the calling thread or over rayon's pool (same result).
    pub execution: Execution,
}

impl Default for BindOptions {
    fn default() -> Self {
        BindOptions {
            max_distance: f32::INFINITY,
            seed_samples: 12,
            max_iterations: 32,
            residual_frame: ResidualFrame::World,
            execution: Execution::Parallel,
        }
    }
}

/// What binding found.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct BindReport {
    /// Vertices in the mesh.
    pub vertices: usize,
    /// Vertices bound to a patch.
    pub bound: usize,
    /// Vertices no patch may take (their label is accepted by no patch, or they lie beyond `max_distance`).
    pub unbound: usize,
    /// Patches in the net.
    pub patches: usize,
    /// The largest |ΔV| of a bound vertex: its distance from its surface.
    pub max_residual: f32,
    /// The vertex with the largest residual.
    pub worst_vertex: Option<u32>,
}

/// The result of binding: one record per mesh vertex, linear weights, and the report.
#[derive(Clone, Debug)]
pub struct Binding {
    /// One record per mesh vertex, in mesh order (unbound vertices carry [`NO_PATCH`] and their rest position).
    pub records: Vec<BindingRecord>,
    /// Linear-form weights, indexed by each record's `first_weight`/`weight_count`.
    pub weights: Vec<WeightEntry>,
    /// The indices of unbound vertices.
    pub unbound: Vec<u32>,
    /// How residuals are stored.
    pub residual_frame: ResidualFrame,
    /// Statistics.
    pub report: BindReport,
}

struct PatchSeed {
    min: Vec3,
    max: Vec3,
    samples: Vec<(Vec3, f32, f32)>,
}

fn aabb_distance_squared(p: Vec3, min: Vec3, max: Vec3) -> f32 {
    let d = (min - p).max(p - max).max(Vec3::ZERO);
    d.length_squared()
}

/// Closest point on patch `patch` to `target`, from the seed (u0, v0): Gauss–Newton on (H − V)·Hu = 0,
/// (H − V)·Hv = 0 with step halving, clamped to [0, 1]². Returns (u, v, distance²).
pub fn project_to_patch(
    net: &FaceNet,
    frame: &SurfaceFrame<Vec3>,
    patch: usize,
    target: Vec3,
    seed: (f32, f32),
    max_iterations: u32,
) -> (f32, f32, f32) {
    let (mut u, mut v) = seed;
    let (mut h, mut hu, mut hv) = frame.eval_with_derivatives(net, patch, u, v);
    let mut d2 = (h - target).length_squared();
    for _ in 0..max_iterations {
        let r = h - target;
        let g = [r.dot(hu), r.dot(hv)];
        // Gauss–Newton matrix, plus the curvature terms r·Huu, r·Huv, r·Hvv (central differences of the exact first
        // derivatives) where that keeps the Hessian positive definite: full Newton converges quadratically even for
        // vertices well off a strongly curved patch.
        let (mut a, mut b, mut c) = (hu.dot(hu), hu.dot(hv), hv.dot(hv));
        let step = 1e-3;
        let (u0, u1) = ((u - step).max(0.0), (u + step).min(1.0));
        let (v0, v1) = ((v - step).max(0.0), (v + step).min(1.0));
        let (_, hu_a, hv_a) = frame.eval_with_derivatives(net, patch, u0, v);
        let (_, hu_b, hv_b) = frame.eval_with_derivatives(net, patch, u1, v);
        let (_, hu_c, _) = frame.eval_with_derivatives(net, patch, u, v0);
        let (_, hu_d, hv_d) = frame.eval_with_derivatives(net, patch, u, v1);
        let (_, _, hv_c) = frame.eval_with_derivatives(net, patch, u, v0);
        let huu = (hu_b - hu_a) / (u1 - u0);
        let hvv = (hv_d - hv_c) / (v1 - v0);
        let huv = ((hv_b - hv_a) / (u1 - u0) + (hu_d - hu_c) / (v1 - v0)) * 0.5;
        let (na, nb, nc) = (a + r.dot(huu), b + r.dot(huv), c + r.dot(hvv));
        if na > 0.0 && nc > 0.0 && na * nc - nb * nb > 0.0 {
            (a, b, c) = (na, nb, nc);
        }
        // Levenberg damping keeps the 2×2 system solvable at degenerate corners.
        let damp = 1e-7 * (a + c) + 1e-30;
        let (a, c) = (a + damp, c + damp);
        let det = a * c - b * b;
        if !(det.is_finite() && det > 0.0) {
            break;
        }
        let mut du = -(c * g[0] - b * g[1]) / det;
        let mut dv = -(a * g[1] - b * g[0]) / det;
        // A coordinate pinned at its bound with the step pushing outwards drops out; solve for the other alone.
        let pinned_u = (u <= 0.0 && du < 0.0) || (u >= 1.0 && du > 0.0);
        let pinned_v = (v <= 0.0 && dv < 0.0) || (v >= 1.0 && dv > 0.0);
        if pinned_u && !pinned_v {
            du = 0.0;
            dv = -g[1] / c;
        } else if pinned_v && !pinned_u {
            dv = 0.0;
            du = -g[0] / a;
        } else if pinned_u && pinned_v {
            break;
        }
        let mut improved = false;
        for _ in 0..16 {
            let (nu, nv) = ((u + du).clamp(0.0, 1.0), (v + dv).clamp(0.0, 1.0));
            let (nh, nhu, nhv) = frame.eval_with_derivatives(net, patch, nu, nv);
            let nd2 = (nh - target).length_squared();
            if nd2 <= d2 {
                let moved = (nu - u).abs() + (nv - v).abs();
                (u, v, h, hu, hv, d2) = (nu, nv, nh, nhu, nhv, nd2);
                improved = moved > 1e-7;
                break;
            }
            du *= 0.5;
            dv *= 0.5;
        }
        if !improved {
            break;
        }
    }
    (u, v, d2)
}

impl Binding {
    /// Puts an unbound vertex into rigid group `group` (0 = static; g ≥ 1 follows rigid transform g − 1).
    pub fn set_rigid_group(&mut self, vertex: usize, group: u32) -> Result<(), CoreError> {
        match self.records.get_mut(vertex) {
            Some(r) if r.patch == NO_PATCH => {
                r.first_weight = group;
                Ok(())
            }
            Some(_) => Err(CoreError::InvalidMesh {
                what: format!("vertex {vertex} is bound to a patch; only unbound vertices join rigid groups"),
            }),
            None => Err(CoreError::InvalidMesh {
                what: format!("vertex {vertex} does not exist"),
            }),
        }
    }

    /// Takes over `sub`, a binding of the mesh vertices `vertices` alone (in that order; bound with other options,
    /// e.g. without a distance limit): their records and weights replace this binding's. Both must store residuals
    /// alike.
    pub fn adopt(&mut self, vertices: &[u32], sub: &Binding) -> Result<(), CoreError> {
        if sub.records.len() != vertices.len() || sub.residual_frame != self.residual_frame {
            return Err(CoreError::InvalidMesh {
                what: format!(
                    "a binding of {} vertices ({:?} residuals) cannot stand for {} vertices ({:?})",
                    sub.records.len(),
                    sub.residual_frame,
                    vertices.len(),
                    self.residual_frame
                ),
            });
        }
        if let Some(v) = vertices.iter().find(|v| **v as usize >= self.records.len()) {
            return Err(CoreError::InvalidMesh {
                what: format!("vertex {v} does not exist"),
            });
        }
        // The adopted records, by vertex; then every record's weights laid out again in vertex order (the GPU
        // deformer reads the weight spans as increasing with the vertex).
        let mut adopted: Vec<Option<&BindingRecord>> = vec![None; self.records.len()];
        for (&v, r) in vertices.iter().zip(&sub.records) {
            adopted[v as usize] = Some(r);
        }
        let mut weights = Vec::with_capacity(self.weights.len() + sub.weights.len());
        for (v, slot) in adopted.iter().enumerate() {
            let (mut r, source) = match slot {
                Some(r) => (**r, &sub.weights),
                None => (self.records[v], &self.weights),
            };
            if r.patch != NO_PATCH {
                let span = source
                    .get(r.first_weight as usize..(r.first_weight + r.weight_count) as usize)
                    .ok_or_else(|| CoreError::InvalidMesh {
                        what: format!("vertex {v}'s weights lie past the binding's"),
                    })?;
                r.first_weight = weights.len() as u32;
                weights.extend_from_slice(span);
            }
            self.records[v] = r;
        }
        self.weights = weights;
        self.unbound = (0..self.records.len() as u32)
            .filter(|&v| self.records[v as usize].patch == NO_PATCH)
            .collect();
        self.report.unbound = self.unbound.len();
        self.report.bound = self.records.len() - self.unbound.len();
        self.report.max_residual = self.report.max_residual.max(sub.report.max_residual);
        Ok(())
    }

    /// This binding repeated `copies` times, copy k shifted by k·`shift` (its residuals, or rest positions for
    /// unbound vertices): a large mesh bound to the same net at the cost of a small one, for benchmarks and
    /// GPU limit tests.
    pub fn tiled(&self, copies: usize, shift: Vec3) -> Result<Binding, CoreError> {
        if self.residual_frame == ResidualFrame::Surface {
            return Err(CoreError::LinearNeedsWorldResiduals);
        }
        let n = self
            .records
            .len()
            .checked_mul(copies)
            .filter(|&n| n <= u32::MAX as usize / 2);
        let w = self
            .weights
            .len()
            .checked_mul(copies)
            .filter(|&w| w <= u32::MAX as usize);
        let (Some(n), Some(_)) = (n, w) else {
            return Err(CoreError::InvalidMesh {
                what: "tiled binding too large".into(),
            });
        };
        let mut records = Vec::with_capacity(n);
        let mut weights = Vec::with_capacity(self.weights.len() * copies);
        for k in 0..copies {
            let base = weights.len() as u32;
            let d = shift * k as f32;
            records.extend(self.records.iter().map(|r| {
                let mut r = *r;
                if r.patch != NO_PATCH {
                    r.first_weight += base;
                }
                r.residual = (Vec3::from_array(r.residual) + d).to_array();
                r
            }));
            weights.extend_from_slice(&self.weights);
        }
        let mut report = self.report.clone();
        report.vertices *= copies;
        report.bound *= copies;
        report.unbound *= copies;
        Ok(Binding {
            records,
            weights,
            unbound: (0..copies)
                .flat_map(|k| self.unbound.iter().map(move |u| u + (k * self.records.len()) as u32))
                .collect(),
            residual_frame: self.residual_frame,
            report,
        })
    }

    /// Binds every vertex of a mesh (positions and part labels, same length) to the net at its neutral feature points.
    pub fn new(
        net: &FaceNet,
        neutral_points: &[Vec3],
        positions: &[Vec3],
        parts: &[PartLabel],
        options: &BindOptions,
    ) -> Result<Binding, CoreError> {
        if positions.is_empty() {
            return Err(CoreError::EmptyMesh);
        }
        if positions.len() != parts.len() {
            return Err(CoreError::InvalidMesh {
                what: format!("{} positions but {} part labels", positions.len(), parts.len()),
            });
        }
        if positions.len() > u32::MAX as usize / 2 {
            return Err(CoreError::InvalidMesh {
                what: "too many vertices".into(),
            });
        }
        if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
            return Err(CoreError::InvalidMesh {
                what: format!("vertex {i} is not finite"),
            });
        }
        net.check_positions(neutral_points)?;
        let frame = net.frame(neutral_points)?;
        let n = options.seed_samples.clamp(1, 256);
        let seeds: Vec<PatchSeed> = (0..net.patches.len())
            .map(|p| {
                let mut samples = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
                let (mut min, mut max) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
                for i in 0..=n {
                    for j in 0..=n {
                        let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
                        let pos = frame.eval(net, p, u, v);
                        min = min.min(pos);
                        max = max.max(pos);
                        samples.push((pos, u, v));
                    }
                }
                // A surface bulges past its samples by less than a sample spacing's worth.
                let pad = (max - min).max_element() / n as f32;
                PatchSeed {
                    min: min - pad,
                    max: max + pad,
                    samples,
                }
            })
            .collect();

        let bind_one = |(&pos, &part): (&Vec3, &PartLabel)| -> (usize, f32, f32, f32) {
            let mut candidates: Vec<(f32, usize)> = net
                .patches
                .iter()
                .enumerate()
                .filter(|(_, p)| p.parts.contains(part))
                .map(|(i, _)| (aabb_distance_squared(pos, seeds[i].min, seeds[i].max), i))
                .collect();
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut best = (NO_PATCH as usize, 0.0, 0.0, f32::INFINITY);
            for (lower_bound, p) in candidates {
                if lower_bound > best.3 {
                    break;
                }
                let mut seed = (0.0, 0.0, f32::INFINITY);
                for &(s, u, v) in &seeds[p].samples {
                    let d2 = (s - pos).length_squared();
                    if d2 < seed.2 {
                        seed = (u, v, d2);
                    }
                }
                let (u, v, d2) = project_to_patch(net, &frame, p, pos, (seed.0, seed.1), options.max_iterations);
                if d2 < best.3 {
                    best = (p, u, v, d2);
                }
            }
            best
        };
        let max_d2 = options.max_distance * options.max_distance;
        let found: Vec<(usize, f32, f32, f32)> = if options.execution == Execution::Parallel {
            positions.par_iter().zip(parts.par_iter()).map(bind_one).collect()
        } else {
            positions.iter().zip(parts.iter()).map(bind_one).collect()
        };

        // Linear weights come from impulse frames: the surface is linear in the feature points.
        let impulse_frames: Vec<SurfaceFrame<f32>> = (0..net.points.len())
            .map(|j| {
                let e: Vec<f32> = (0..net.points.len()).map(|i| if i == j { 1.0 } else { 0.0 }).collect();
                net.frame(&e)
            })
            .collect::<Result<_, _>>()?;

        let mut records = Vec::with_capacity(positions.len());
        let mut weights = Vec::new();
        let mut unbound = Vec::new();
        let mut report = BindReport {
            vertices: positions.len(),
            patches: net.patches.len(),
            ..Default::default()
        };
        for (k, (&(patch, u, v, d2), &pos)) in found.iter().zip(positions).enumerate() {
            if patch == NO_PATCH as usize || d2.partial_cmp(&max_d2) == Some(std::cmp::Ordering::Greater) || d2.is_nan()
            {
                unbound.push(k as u32);
                records.push(BindingRecord::unbound(pos));
                continue;
            }
            let (h, hu, hv) = frame.eval_with_derivatives(net, patch, u, v);
            let world = pos - h;
            let residual = match options.residual_frame {
                ResidualFrame::World => world,
                ResidualFrame::Surface => {
                    let [e1, e2, e3] = surface_frame_basis(hu, hv);
                    Vec3::new(world.dot(e1), world.dot(e2), world.dot(e3))
                }
            };
            let dist = world.length();
            if dist > report.max_residual || report.worst_vertex.is_none() {
                report.max_residual = dist;
                report.worst_vertex = Some(k as u32);
            }
            let first_weight = weights.len() as u32;
            for &j in &net.patches[patch].support {
                weights.push(WeightEntry {
                    point: j,
                    weight: impulse_frames[j as usize].eval(net, patch, u, v),
                });
            }
            records.push(BindingRecord {
                residual: residual.to_array(),
                patch: patch as u32,
                u,
                v,
                first_weight,
                weight_count: weights.len() as u32 - first_weight,
            });
        }
        report.unbound = unbound.len();
        report.bound = positions.len() - unbound.len();
        Ok(Binding {
            records,
            weights,
            unbound,
            residual_frame: options.residual_frame,
            report,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::{SyntheticHeadOptions, synthetic_head};

    #[test]
    fn projection_converges_on_a_strongly_curved_patch() {
        // A tight synthetic head: the patches bend through large angles.
        let head = synthetic_head(&SyntheticHeadOptions {
            radii: Vec3::new(30.0, 40.0, 35.0),
            ..Default::default()
        });
        let frame = head.net.frame(&head.neutral_points).unwrap();
        let targets = [
            Vec3::new(5.0, 3.0, 45.0),
            Vec3::new(-20.0, 10.0, 30.0),
            Vec3::new(25.0, -20.0, 10.0),
        ];
        for target in targets {
            for p in 0..head.net.patches.len() {
                // Brute force on a dense grid: Newton finds the same minimum or a better local one nearby.
                let mut best = f32::INFINITY;
                let mut best_uv = (0.0, 0.0);
                for i in 0..=200 {
                    for j in 0..=200 {
                        let (a, b) = (i as f32 / 200.0, j as f32 / 200.0);
                        let d = (frame.eval(&head.net, p, a, b) - target).length_squared();
                        if d < best {
                            best = d;
                            best_uv = (a, b);
                        }
                    }
                }
                // Seed from the brute-force minimum: converges to it.
                let (us, vs, d2s) = project_to_patch(&head.net, &frame, p, target, best_uv, 64);
                assert!(d2s.sqrt() <= best.sqrt() + 1e-3, "patch {p}");
                // Stationarity at the result (interior) or a clamped boundary.
                let (h, hu, hv) = frame.eval_with_derivatives(&head.net, p, us, vs);
                let r = h - target;
                let scale = r.length() * (hu.length() + hv.length()) + 1e-6;
                if us > 1e-4 && us < 1.0 - 1e-4 {
                    assert!(r.dot(hu).abs() / scale < 1e-3, "patch {p} du");
                }
                if vs > 1e-4 && vs < 1.0 - 1e-4 {
                    assert!(r.dot(hv).abs() / scale < 1e-3, "patch {p} dv");
                }
            }
        }
    }

    #[test]
    fn binding_reports_and_respects_labels() {
        let mut head = synthetic_head(&Default::default());
        // A tooth vertex: no patch takes it.
        head.positions.push(Vec3::new(0.0, -30.0, 70.0));
        head.parts.push(PartLabel::UpperTeeth);
        // A lower-lip vertex placed high on the face still binds only to a lower-lip patch.
        head.positions.push(Vec3::new(0.0, 60.0, 80.0));
        head.parts.push(PartLabel::LowerLip);
        let b = head.bind(&Default::default()).unwrap();
        let n = head.positions.len();
        assert_eq!(b.report.vertices, n);
        assert_eq!(b.unbound, vec![n as u32 - 2]);
        let lip = b.records[n - 1];
        assert!(head.net.patches[lip.patch as usize].parts.contains(PartLabel::LowerLip));
        assert_eq!(b.report.bound + b.report.unbound, n);
    }

    #[test]
    fn far_vertices_stay_unbound_with_a_distance_limit() {
        let mut head = synthetic_head(&Default::default());
        head.positions.push(Vec3::new(0.0, 0.0, 1000.0));
        head.parts.push(PartLabel::Skin);
        let opts = BindOptions {
            max_distance: 20.0,
            ..Default::default()
        };
        let b = head.bind(&opts).unwrap();
        assert_eq!(b.unbound, vec![head.positions.len() as u32 - 1]);
        assert!(b.report.max_residual <= 20.0);
    }

    #[test]
    fn adopting_a_binding_of_the_far_vertices_equals_binding_them_all_at_once() {
        let mut head = synthetic_head(&Default::default());
        // Three far vertices among the near ones.
        for (k, z) in [(3usize, 300.0), (10, 400.0), (20, 500.0)] {
            head.positions.insert(k, Vec3::new(1.0, 2.0, z));
            head.parts.insert(k, PartLabel::Skin);
        }
        let limited = BindOptions {
            max_distance: 20.0,
            ..Default::default()
        };
        let mut b = head.bind(&limited).unwrap();
        assert_eq!(b.unbound, vec![3, 10, 20]);
        let far: Vec<Vec3> = b.unbound.iter().map(|&v| head.positions[v as usize]).collect();
        let sub = Binding::new(
            &head.net,
            &head.neutral_points,
            &far,
            &[PartLabel::Skin; 3],
            &Default::default(),
        )
        .unwrap();
        b.adopt(&[3, 10, 20], &sub).unwrap();
        let all = head.bind(&Default::default()).unwrap();
        assert!(b.unbound.is_empty() && b.report.bound == head.positions.len());
        // Same records (weights laid out in vertex order, as one binding has them) and the same weights.
        assert_eq!(b.records, all.records);
        assert_eq!(b.weights, all.weights);
        assert!(b.adopt(&[3], &sub).is_err(), "three records for one vertex");
    }

    #[test]
    fn bad_meshes_are_typed_errors() {
        let head = synthetic_head(&Default::default());
        let o = BindOptions::default();
        assert!(matches!(
            Binding::new(&head.net, &head.neutral_points, &[], &[], &o),
            Err(CoreError::EmptyMesh)
        ));
        assert!(matches!(
            Binding::new(&head.net, &head.neutral_points, &head.positions, &head.parts[1..], &o),
            Err(CoreError::InvalidMesh { .. })
        ));
        let mut pos = head.positions.clone();
        pos[0].x = f32::INFINITY;
        assert!(matches!(
            Binding::new(&head.net, &head.neutral_points, &pos, &head.parts, &o),
            Err(CoreError::InvalidMesh { .. })
        ));
        let mut pts = head.neutral_points.clone();
        pts[0] = Vec3::NAN;
        assert!(matches!(
            Binding::new(&head.net, &pts, &head.positions, &head.parts, &o),
            Err(CoreError::NonFinitePoint { .. })
        ));
    }
}
