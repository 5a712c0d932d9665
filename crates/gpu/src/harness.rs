//! The headless harness behind `hypoface gpu-check`: a bound head (the synthetic head until the default head exists,
//! tiled to any vertex count) with a rigid part, a motion that exercises a jaw opening, lip and corner motion and a
//! head turn, deformed on the GPU and by the CPU twins, compared per vertex and timed.

use std::time::Instant;

use glam::{Mat4, Quat, Vec3};
use hypoface_core::{
    BindOptions, DeformForm, Deformer, MeshVertex, PartLabel, RigidTransform, SyntheticHeadOptions, VertexRings,
    synthetic_head, vertex_normals,
};

use crate::{GpuDeformer, GpuError, HeadlessGpu};

/// What `hypoface gpu-check` prints.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GpuCheckReport {
    /// Adapter name.
    pub adapter: String,
    /// Backend (Vulkan, …).
    pub backend: String,
    /// Device type (Cpu for lavapipe).
    pub device_type: String,
    /// Vertices deformed.
    pub vertices: usize,
    /// Frames compared.
    pub frames: usize,
    /// Dispatch chunks per pass.
    pub chunks: usize,
    /// Largest |GPU − CPU| position difference (model units).
    pub max_abs_err: f32,
    /// `max_abs_err` / head size.
    pub max_rel_err: f32,
    /// Largest normal difference.
    pub max_normal_err: f32,
    /// Median upload + dispatch + wait per frame (no readback), ms.
    pub gpu_ms_per_frame: f64,
    /// Median readback per frame, ms.
    pub readback_ms_per_frame: f64,
    /// Median CPU reference per frame (linear form + normals, all cores), ms.
    pub cpu_ms_per_frame: f64,
}

/// A bound scene: the deformer (CPU side), its vertex rings, neutral points and the head's size.
pub struct Scene {
    /// The CPU reference.
    pub deformer: Deformer,
    /// Mesh connectivity for normals.
    pub rings: VertexRings,
    /// Neutral feature points.
    pub points: Vec<Vec3>,
    /// The head's extent (model units), the scale for relative errors.
    pub size: f32,
}

/// The synthetic head with a rigid "lower teeth" arch (group 1), bound, tiled to at least `total` vertices.
pub fn scene(vertices: usize, total: usize) -> Result<Scene, GpuError> {
    let mut head = synthetic_head(&SyntheticHeadOptions {
        vertices,
        ..Default::default()
    });
    let base = head.positions.len();
    let mut tris = head.triangles.clone();
    for k in 0..64u32 {
        let a = k as f32 / 64.0 * std::f32::consts::PI;
        head.positions
            .push(Vec3::new(20.0 * a.cos(), -40.0, 60.0 + 5.0 * a.sin()));
        head.parts.push(PartLabel::LowerTeeth);
        if k < 63 {
            tris.push([base as u32 + k, base as u32 + k + 1, base as u32 + (k + 2) % 64]);
        }
    }
    let mut b = head.bind(&BindOptions::default())?;
    for v in base..head.positions.len() {
        b.set_rigid_group(v, 1)?;
    }
    let n = head.positions.len();
    let copies = total.div_ceil(n).max(1);
    let b = if copies > 1 {
        b.tiled(copies, Vec3::new(0.0, 0.0, 0.01))?
    } else {
        b
    };
    let all: Vec<[u32; 3]> = (0..copies as u32)
        .flat_map(|k| tris.iter().map(move |t| t.map(|v| v + k * n as u32)))
        .collect();
    let rings = VertexRings::from_triangles(b.records.len(), &all)?;
    let (lo, hi) = head
        .positions
        .iter()
        .fold((Vec3::MAX, Vec3::MIN), |(l, h), p| (l.min(*p), h.max(*p)));
    Ok(Scene {
        deformer: Deformer::new(head.net.clone(), b),
        rings,
        points: head.neutral_points.clone(),
        size: (hi - lo).max_element(),
    })
}

/// Frame `f` of the test motion: the lowest three grid lines of feature points (the jaw) swing open about a hinge,
/// every point wobbles (lips, corners, lids), the head turns; the rigid part follows jaw and head.
pub fn motion(points: &[Vec3], f: usize) -> (Vec<Vec3>, Vec<RigidTransform>) {
    let t = f as f32 * 0.1;
    let hinge = Vec3::new(0.0, -20.0, -10.0);
    let jaw =
        Mat4::from_translation(hinge) * Mat4::from_rotation_x(0.3 * t.sin().abs()) * Mat4::from_translation(-hinge);
    let head = Quat::from_rotation_y(0.2 * (0.7 * t).sin()) * Quat::from_rotation_x(0.05 * t.cos());
    let moved = points
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let jawed = if i / 9 <= 2 { jaw.transform_point3(*p) } else { *p };
            head * (jawed + Vec3::new((i as f32 + t).sin(), (i as f32 * 0.3 + t).cos(), 0.5 * t.sin()) * 3.0)
        })
        .collect();
    (moved, vec![(Mat4::from_quat(head) * jaw).to_cols_array()])
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Deforms `scene` over `frames` frames of [`motion`] on `gpu` and with the CPU twins; compares and times.
pub fn compare(scene: &mut Scene, gpu: &HeadlessGpu, frames: usize) -> Result<GpuCheckReport, GpuError> {
    let points = scene.points.clone();
    compare_with(scene, gpu, frames, |f| Ok(motion(&points, f)))
}

/// [`compare`] with the caller's motion: frame f → (feature points, rigid transforms).
pub fn compare_with(
    scene: &mut Scene,
    gpu: &HeadlessGpu,
    frames: usize,
    mut frame_pose: impl FnMut(usize) -> Result<(Vec<Vec3>, Vec<RigidTransform>), GpuError>,
) -> Result<GpuCheckReport, GpuError> {
    // One rigid transform per group the binding uses.
    let rigid_groups = scene
        .deformer
        .binding()
        .records
        .iter()
        .map(|r| r.rigid_group())
        .max()
        .unwrap_or(0) as usize;
    let d = GpuDeformer::new(
        &gpu.device,
        scene.deformer.binding(),
        &scene.rings,
        scene.points.len(),
        rigid_groups.max(1),
    )?;
    let n = scene.deformer.binding().records.len();
    let (mut cpu, mut cpu_v) = (vec![Vec3::ZERO; n], vec![MeshVertex::default(); n]);
    let mut r = GpuCheckReport {
        adapter: gpu.info.name.clone(),
        backend: format!("{:?}", gpu.info.backend),
        device_type: format!("{:?}", gpu.info.device_type),
        vertices: n,
        frames,
        chunks: d.chunk_count(),
        ..Default::default()
    };
    let (mut gpu_t, mut read_t, mut cpu_t) = (Vec::new(), Vec::new(), Vec::new());
    // One warm-up frame compiles the kernels (llvmpipe JITs on first dispatch).
    d.run_frame(&gpu.device, &gpu.queue, &scene.points, &[])?;
    for f in 0..frames {
        let (pts, rigid) = frame_pose(f)?;
        let t0 = Instant::now();
        scene.deformer.deform_with_rigid(
            &pts,
            &rigid,
            DeformForm::Linear,
            hypoface_core::Execution::Parallel,
            &mut cpu,
        )?;
        vertex_normals(&cpu, &scene.rings, &mut cpu_v)?;
        cpu_t.push(t0.elapsed().as_secs_f64() * 1e3);
        let t0 = Instant::now();
        d.run_frame(&gpu.device, &gpu.queue, &pts, &rigid)?;
        gpu_t.push(t0.elapsed().as_secs_f64() * 1e3);
        let t0 = Instant::now();
        let g = d.read_vertices(&gpu.device, &gpu.queue)?;
        read_t.push(t0.elapsed().as_secs_f64() * 1e3);
        for (a, b) in g.iter().zip(&cpu_v) {
            r.max_abs_err = r
                .max_abs_err
                .max((Vec3::from_array(a.position) - Vec3::from_array(b.position)).length());
            r.max_normal_err = r
                .max_normal_err
                .max((Vec3::from_array(a.normal) - Vec3::from_array(b.normal)).length());
        }
    }
    r.max_rel_err = r.max_abs_err / scene.size;
    r.gpu_ms_per_frame = median(gpu_t);
    r.readback_ms_per_frame = median(read_t);
    r.cpu_ms_per_frame = median(cpu_t);
    Ok(r)
}
