//! Deformation (the paper's eq. 4): Vₖ = Hₜ(uₖ, vₖ) + ΔVₖ, in the direct form and the equivalent linear form.
//!
//! The flat buffers ([`BindingRecord`], [`WeightEntry`], the frame's segment coefficients) are `#[repr(C)]` and
//! bytemuck-`Pod` so that a GPU kernel reads the very same bytes. [`deform_vertices`] is the CPU twin of the WGSL
//! kernel of the same name.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use rayon::prelude::*;
use serde::Serialize;

use crate::{Binding, CoreError, Execution, FaceNet, ResidualFrame, SurfaceFrame};

/// `patch` of a vertex that no patch took.
pub const NO_PATCH: u32 = u32::MAX;

/// One vertex's binding. Mirrors the WGSL struct
/// `struct BindingRecord { residual: vec3<f32>, patch: u32, u: f32, v: f32, first_weight: u32, weight_count: u32 }`
/// (32 bytes, align 16).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable, Serialize)]
pub struct BindingRecord {
    /// ΔV (world axes, or surface frame), or the rest position of an unbound vertex.
    pub residual: [f32; 3],
    /// Patch index, or [`NO_PATCH`].
    pub patch: u32,
    /// Surface parameter u.
    pub u: f32,
    /// Surface parameter v.
    pub v: f32,
    /// First entry of this vertex's linear weights.
    pub first_weight: u32,
    /// Number of linear weights (0 for an unbound vertex).
    pub weight_count: u32,
}

impl BindingRecord {
    /// The record of an unbound vertex at rest position `p`: it stays where it is (rigid group 0).
    pub fn unbound(p: Vec3) -> Self {
        BindingRecord {
            residual: p.to_array(),
            patch: NO_PATCH,
            ..Default::default()
        }
    }

    /// For an unbound vertex, its rigid group: 0 stays at rest, g ≥ 1 follows rigid transform g − 1 (lower teeth and
    /// tongue with the jaw, eyeballs with the eye FAPs). Stored in `first_weight`, which unbound vertices do not use.
    pub fn rigid_group(&self) -> u32 {
        if self.patch == NO_PATCH { self.first_weight } else { 0 }
    }
}

/// A column-major 4×4 model-space transform for a rigid group (glam's `Mat4::to_cols_array`).
pub type RigidTransform = [f32; 16];

#[inline]
fn unbound_position(r: &BindingRecord, rigid: &[RigidTransform]) -> Vec3 {
    let rest = Vec3::from_array(r.residual);
    match r.first_weight.checked_sub(1).and_then(|g| rigid.get(g as usize)) {
        Some(m) => glam::Mat4::from_cols_array(m).transform_point3(rest),
        None => rest,
    }
}

/// One linear weight: the vertex gets `weight` × feature point `point`. Mirrors WGSL
/// `struct WeightEntry { point: u32, weight: f32 }`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable, Serialize)]
pub struct WeightEntry {
    /// Feature point index in the net.
    pub point: u32,
    /// Its weight.
    pub weight: f32,
}

/// Which evaluation deforms the vertices.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DeformForm {
    /// Evaluate each vertex's Coons patch from the frame's Hermite segments (eq. 1, 2, 4). Needed for residuals in
    /// the surface frame.
    Direct,
    /// Σⱼ wₖⱼ·Pⱼ + ΔVₖ with weights fixed at binding time (exact: the tangents are linear in the points). The
    /// default: measured 2–3.5× faster than the direct form on the CPU (`hypoface bench deform`).
    #[default]
    Linear,
}

/// The orthonormal frame (e1 along Hu, e2 = e3 × e1, e3 the normal) used for surface-frame residuals. Falls back to
/// Hv, then to world axes, where the patch is degenerate.
#[inline]
pub fn surface_frame_basis(hu: Vec3, hv: Vec3) -> [Vec3; 3] {
    let n = hu.cross(hv);
    let Some(e3) = n.try_normalize() else {
        return [Vec3::X, Vec3::Y, Vec3::Z];
    };
    let e1 = hu.try_normalize().or_else(|| hv.try_normalize()).unwrap_or(Vec3::X);
    let e1 = (e1 - e3 * e1.dot(e3)).try_normalize().unwrap_or(Vec3::X);
    [e1, e3.cross(e1), e3]
}

#[inline]
fn deform_one_direct(
    net: &FaceNet,
    frame: &SurfaceFrame<Vec3>,
    surface: bool,
    rigid: &[RigidTransform],
    r: &BindingRecord,
) -> Vec3 {
    let residual = Vec3::from_array(r.residual);
    if r.patch == NO_PATCH {
        return unbound_position(r, rigid);
    }
    let patch = r.patch as usize;
    if surface {
        let (h, hu, hv) = frame.eval_with_derivatives(net, patch, r.u, r.v);
        let [e1, e2, e3] = surface_frame_basis(hu, hv);
        h + e1 * residual.x + e2 * residual.y + e3 * residual.z
    } else {
        frame.eval(net, patch, r.u, r.v) + residual
    }
}

#[inline]
fn deform_one_linear(weights: &[WeightEntry], points: &[Vec3], rigid: &[RigidTransform], r: &BindingRecord) -> Vec3 {
    if r.patch == NO_PATCH {
        return unbound_position(r, rigid);
    }
    let mut acc = Vec3::from_array(r.residual);
    let first = r.first_weight as usize;
    let end = first + r.weight_count as usize;
    for w in weights.get(first..end).unwrap_or(&[]) {
        if let Some(p) = points.get(w.point as usize) {
            acc += *p * w.weight;
        }
    }
    acc
}

/// One vertex of `binding` in the linear form (world residuals), for callers that need a few vertices only (a renderer
/// that deforms on the GPU but reports the feature points). None for an index out of range.
pub fn deform_vertex(binding: &Binding, points: &[Vec3], rigid: &[RigidTransform], k: usize) -> Option<Vec3> {
    binding
        .records
        .get(k)
        .map(|r| deform_one_linear(&binding.weights, points, rigid, r))
}

/// `out[k] = f(records[k])`, in chunks, on rayon's pool when `execution` is parallel.
fn for_each_vertex(
    out: &mut [Vec3],
    records: &[BindingRecord],
    execution: Execution,
    f: impl Fn(&BindingRecord) -> Vec3 + Sync,
) {
    const CHUNK: usize = 4096;
    let run = |(o, r): (&mut [Vec3], &[BindingRecord])| {
        for (o, r) in o.iter_mut().zip(r) {
            *o = f(r);
        }
    };
    if execution == Execution::Parallel {
        out.par_chunks_mut(CHUNK).zip(records.par_chunks(CHUNK)).for_each(run);
    } else {
        out.chunks_mut(CHUNK).zip(records.chunks(CHUNK)).for_each(run);
    }
}

/// The CPU twin of the WGSL kernel `deform_vertices` (shaders/deform_vertices.wgsl): every vertex of `binding` from
/// moved feature `points` and the rigid groups' transforms, into `out` (one position per record). `execution` spreads
/// the work over rayon's pool.
#[allow(clippy::too_many_arguments, reason = "mirrors the kernel's bindings one to one")]
pub fn deform_vertices(
    net: &FaceNet,
    binding: &Binding,
    frame: &SurfaceFrame<Vec3>,
    points: &[Vec3],
    rigid: &[RigidTransform],
    form: DeformForm,
    execution: Execution,
    out: &mut [Vec3],
) -> Result<(), CoreError> {
    if out.len() != binding.records.len() {
        return Err(CoreError::OutputSize {
            expected: binding.records.len(),
            found: out.len(),
        });
    }
    net.check_count(points.len())?;
    if frame.corners.len() != net.patches.len() {
        return Err(CoreError::InvalidNet {
            what: "the surface frame was not made from this net".into(),
        });
    }
    let surface = binding.residual_frame == ResidualFrame::Surface;
    match form {
        DeformForm::Direct => for_each_vertex(out, &binding.records, execution, |r| {
            deform_one_direct(net, frame, surface, rigid, r)
        }),
        DeformForm::Linear => {
            if surface {
                return Err(CoreError::LinearNeedsWorldResiduals);
            }
            let w = &binding.weights;
            for_each_vertex(out, &binding.records, execution, |r| {
                deform_one_linear(w, points, rigid, r)
            });
        }
    }
    Ok(())
}

/// A net and a binding with a reusable surface frame: the convenient way to deform a mesh frame after frame.
#[derive(Clone, Debug)]
pub struct Deformer {
    net: FaceNet,
    binding: Binding,
    frame: SurfaceFrame<Vec3>,
}

impl Deformer {
    /// A deformer for `binding`, made against `net`.
    pub fn new(net: FaceNet, binding: Binding) -> Self {
        Deformer {
            net,
            binding,
            frame: SurfaceFrame::default(),
        }
    }

    /// The net.
    pub fn net(&self) -> &FaceNet {
        &self.net
    }

    /// The binding.
    pub fn binding(&self) -> &Binding {
        &self.binding
    }

    /// The surface frame of the last [`Deformer::deform`] call.
    pub fn frame(&self) -> &SurfaceFrame<Vec3> {
        &self.frame
    }

    /// Deforms the mesh to the moved feature `points` (checked: finite, right count) into `out`; rigid groups stay.
    pub fn deform(
        &mut self,
        points: &[Vec3],
        form: DeformForm,
        execution: Execution,
        out: &mut [Vec3],
    ) -> Result<(), CoreError> {
        self.deform_with_rigid(points, &[], form, execution, out)
    }

    /// [`Deformer::deform`] with the rigid groups' transforms (group g ≥ 1 uses `rigid[g − 1]`).
    pub fn deform_with_rigid(
        &mut self,
        points: &[Vec3],
        rigid: &[RigidTransform],
        form: DeformForm,
        execution: Execution,
        out: &mut [Vec3],
    ) -> Result<(), CoreError> {
        self.net.check_count(points.len())?;
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(CoreError::NonFinitePoint {
                point: self.net.points[i].to_string(),
            });
        }
        self.net.update_frame(points, &mut self.frame)?;
        deform_vertices(
            &self.net,
            &self.binding,
            &self.frame,
            points,
            rigid,
            form,
            execution,
            out,
        )
    }
}

/// The baseline users would otherwise pick: dense blend shapes, `out = base + Σₜ wₜ·Δₜ` over full-mesh targets.
#[derive(Clone, Debug)]
pub struct DenseBlendShapes {
    /// Rest positions.
    pub base: Vec<Vec3>,
    /// Targets, each a full-mesh displacement.
    pub targets: Vec<Vec<Vec3>>,
}

impl DenseBlendShapes {
    /// Evaluates with `weights` (one per target) into `out`; targets with weight 0 are still read, as a dense
    /// evaluator does. `Execution::Parallel` splits the mesh in chunks over rayon.
    pub fn eval(&self, weights: &[f32], execution: Execution, out: &mut [Vec3]) {
        const CHUNK: usize = 4096;
        let f = |(ci, o): (usize, &mut [Vec3])| {
            let start = ci * CHUNK;
            let end = start + o.len();
            if let Some(base) = self.base.get(start..end) {
                o.copy_from_slice(base);
            }
            for (t, &w) in self.targets.iter().zip(weights) {
                if let Some(d) = t.get(start..end) {
                    for (o, d) in o.iter_mut().zip(d) {
                        *o += *d * w;
                    }
                }
            }
        };
        if execution == Execution::Parallel {
            out.par_chunks_mut(CHUNK).enumerate().for_each(f);
        } else {
            out.chunks_mut(CHUNK).enumerate().for_each(f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::BindOptions;
    use crate::synthetic::{SyntheticHeadOptions, synthetic_head};

    fn bound(opts: &BindOptions) -> (crate::synthetic::SyntheticHead, Binding) {
        let head = synthetic_head(&SyntheticHeadOptions::default());
        let b = head.bind(opts).unwrap();
        (head, b)
    }

    fn head_size(points: &[Vec3]) -> f32 {
        let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
        for p in points {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (hi - lo).max_element()
    }

    #[test]
    fn neutral_points_return_every_vertex() {
        for rf in [ResidualFrame::World, ResidualFrame::Surface] {
            let (head, b) = bound(&BindOptions {
                residual_frame: rf,
                ..Default::default()
            });
            let size = head_size(&head.positions);
            let mut d = Deformer::new(head.net.clone(), b);
            let mut out = vec![Vec3::ZERO; head.positions.len()];
            let forms: &[DeformForm] = if rf == ResidualFrame::World {
                &[DeformForm::Direct, DeformForm::Linear]
            } else {
                &[DeformForm::Direct]
            };
            for &form in forms {
                d.deform(&head.neutral_points, form, Execution::Parallel, &mut out)
                    .unwrap();
                let err = out
                    .iter()
                    .zip(&head.positions)
                    .map(|(a, b)| (*a - *b).length())
                    .fold(0.0, f32::max);
                assert!(err < 1e-5 * size, "{rf:?} {form:?}: {err}");
            }
        }
    }

    #[test]
    fn direct_and_linear_forms_agree_on_moved_points() {
        let (head, b) = bound(&Default::default());
        let size = head_size(&head.positions);
        let moved: Vec<Vec3> = head
            .neutral_points
            .iter()
            .enumerate()
            .map(|(i, p)| *p + Vec3::new((i as f32 * 0.7).sin(), (i as f32 * 1.3).cos(), (i as f32 * 0.4).sin()) * 4.0)
            .collect();
        let mut d = Deformer::new(head.net.clone(), b);
        let mut a = vec![Vec3::ZERO; head.positions.len()];
        let mut l = a.clone();
        d.deform(&moved, DeformForm::Direct, Execution::Serial, &mut a).unwrap();
        d.deform(&moved, DeformForm::Linear, Execution::Parallel, &mut l)
            .unwrap();
        let err = a.iter().zip(&l).map(|(x, y)| (*x - *y).length()).fold(0.0, f32::max);
        assert!(err < 1e-5 * size, "{err}");
        // Something really moved.
        let moved_by = a
            .iter()
            .zip(&head.positions)
            .map(|(x, y)| (*x - *y).length())
            .fold(0.0, f32::max);
        assert!(moved_by > 1.0);
    }

    #[test]
    fn output_is_bit_identical_for_identical_input() {
        let (head, b) = bound(&Default::default());
        let mut d = Deformer::new(head.net.clone(), b.clone());
        let moved: Vec<Vec3> = head.neutral_points.iter().map(|p| *p * 1.01).collect();
        let mut a = vec![Vec3::ZERO; head.positions.len()];
        let mut c = a.clone();
        d.deform(&moved, DeformForm::Direct, Execution::Parallel, &mut a)
            .unwrap();
        d.deform(&moved, DeformForm::Direct, Execution::Serial, &mut c).unwrap();
        assert_eq!(
            bytemuck::cast_slice::<Vec3, u8>(&a),
            bytemuck::cast_slice::<Vec3, u8>(&c)
        );
        let b2 = head.bind(&Default::default()).unwrap();
        assert_eq!(
            bytemuck::cast_slice::<BindingRecord, u8>(&b.records),
            bytemuck::cast_slice::<BindingRecord, u8>(&b2.records)
        );
    }

    #[test]
    fn a_seam_shared_by_two_patches_evaluates_identically() {
        let head = synthetic_head(&SyntheticHeadOptions::default());
        let moved: Vec<Vec3> = head
            .neutral_points
            .iter()
            .enumerate()
            .map(|(i, p)| *p + Vec3::splat((i % 5) as f32))
            .collect();
        let f = head.net.frame(&moved).unwrap();
        // Find pairs of patches sharing a curve and compare both evaluations along it.
        let mut pairs = 0;
        for (a, pa) in head.net.patches.iter().enumerate() {
            for (b, pb) in head.net.patches.iter().enumerate().skip(a + 1) {
                for (sa, ra) in pa.sides.iter().enumerate() {
                    for (sb, rb) in pb.sides.iter().enumerate() {
                        if ra.curve != rb.curve {
                            continue;
                        }
                        pairs += 1;
                        for k in 0..=16 {
                            let s = k as f32 / 16.0;
                            let at = |side: usize, r: &crate::CurveRef, patch: usize| {
                                let t = if r.reversed { 1.0 - s } else { s };
                                let (u, v) = match side {
                                    0 => (t, 0.0),
                                    1 => (0.0, t),
                                    2 => (t, 1.0),
                                    _ => (1.0, t),
                                };
                                f.eval(&head.net, patch, u, v)
                            };
                            let x = at(sa, ra, a);
                            let y = at(sb, rb, b);
                            assert_eq!(x, y, "patches {a} and {b}, s = {s}");
                        }
                    }
                }
            }
        }
        assert!(pairs > 10);
    }

    #[test]
    fn surface_frame_residuals_follow_a_rigid_rotation_world_residuals_do_not() {
        let head = synthetic_head(&SyntheticHeadOptions::default());
        let rot = glam::Quat::from_rotation_x(0.35);
        let moved: Vec<Vec3> = head.neutral_points.iter().map(|p| rot * *p).collect();
        let mut errs = Vec::new();
        for rf in [ResidualFrame::World, ResidualFrame::Surface] {
            let b = head
                .bind(&BindOptions {
                    residual_frame: rf,
                    ..Default::default()
                })
                .unwrap();
            let mut d = Deformer::new(head.net.clone(), b);
            let mut out = vec![Vec3::ZERO; head.positions.len()];
            d.deform(&moved, DeformForm::Direct, Execution::Parallel, &mut out)
                .unwrap();
            let err = out
                .iter()
                .zip(&head.positions)
                .map(|(o, p)| (*o - rot * *p).length())
                .fold(0.0, f32::max);
            errs.push(err);
        }
        assert!(errs[1] < 1e-3, "surface frame: {}", errs[1]);
        assert!(errs[0] > 10.0 * errs[1], "world {} vs surface {}", errs[0], errs[1]);
    }

    #[test]
    fn wrong_sizes_and_bad_points_are_errors() {
        let (head, b) = bound(&Default::default());
        let mut d = Deformer::new(head.net.clone(), b);
        let mut out = vec![Vec3::ZERO; 3];
        assert!(matches!(
            d.deform(&head.neutral_points, DeformForm::Direct, Execution::Serial, &mut out),
            Err(CoreError::OutputSize { .. })
        ));
        let mut out = vec![Vec3::ZERO; head.positions.len()];
        let mut pts = head.neutral_points.clone();
        pts[2].y = f32::NAN;
        assert!(matches!(
            d.deform(&pts, DeformForm::Direct, Execution::Serial, &mut out),
            Err(CoreError::NonFinitePoint { .. })
        ));
        assert!(matches!(
            d.deform(&pts[1..], DeformForm::Direct, Execution::Serial, &mut out),
            Err(CoreError::PointCount { .. })
        ));
    }

    #[test]
    fn rigid_groups_follow_their_transform_in_both_forms() {
        let mut head = synthetic_head(&SyntheticHeadOptions::default());
        let tooth = Vec3::new(3.0, -40.0, 60.0);
        head.positions.push(tooth);
        head.parts.push(crate::PartLabel::LowerTeeth);
        let mut b = head.bind(&Default::default()).unwrap();
        let k = head.positions.len() - 1;
        b.set_rigid_group(k, 1).unwrap();
        assert!(
            b.set_rigid_group(0, 1).is_err(),
            "a bound vertex cannot join a rigid group"
        );
        let m = glam::Mat4::from_rotation_x(0.4) * glam::Mat4::from_translation(Vec3::new(0.0, -5.0, 0.0));
        let mut d = Deformer::new(head.net.clone(), b);
        let mut out = vec![Vec3::ZERO; head.positions.len()];
        for form in [DeformForm::Direct, DeformForm::Linear] {
            d.deform_with_rigid(
                &head.neutral_points,
                &[m.to_cols_array()],
                form,
                Execution::Serial,
                &mut out,
            )
            .unwrap();
            assert!((out[k] - m.transform_point3(tooth)).length() < 1e-4);
            // Without transforms it stays.
            d.deform(&head.neutral_points, form, Execution::Serial, &mut out)
                .unwrap();
            assert_eq!(out[k], tooth);
        }
        let tiled = d.binding().tiled(3, Vec3::X).unwrap();
        assert_eq!(tiled.records.len(), 3 * head.positions.len());
        assert_eq!(tiled.records[2 * head.positions.len() + k].rigid_group(), 1);
    }

    #[test]
    fn dense_blend_shapes_evaluate() {
        let base = vec![Vec3::ONE; 10_000];
        let targets = (0..3).map(|t| vec![Vec3::splat(t as f32); 10_000]).collect();
        let bs = DenseBlendShapes { base, targets };
        let mut out = vec![Vec3::ZERO; 10_000];
        bs.eval(&[1.0, 0.5, 0.25], Execution::Parallel, &mut out);
        assert!(out.iter().all(|p| *p == Vec3::splat(1.0 + 0.5 + 0.5)));
    }
}
