//! `hypoface gpu-check`: the headless GPU harness.

use std::process::ExitCode;

use clap::Args;
use hypoface::core::{Deformer, Vec3, VertexRings};
use hypoface::fap::{FapFrame, FapId};
use hypoface::gpu::{GpuError, HeadlessGpu, Scene, compare_with};
use serde::Serialize;

/// Arguments of `hypoface gpu-check`.
#[derive(Args)]
pub struct GpuCheckArgs {
    /// Check this head instead of the default one: a folder `hypoface head import` wrote, or a glTF/OBJ file.
    #[arg(long, value_name = "DIR|FILE")]
    head: Option<std::path::PathBuf>,
    /// Deform a large mesh of at least this many vertices (the default head's binding tiled) instead of the head.
    #[arg(long)]
    vertices: Option<usize>,
    /// Frames compared and timed.
    #[arg(long, default_value_t = 30)]
    frames: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Json {
    adapter: String,
    backend: String,
    device_type: String,
    head: &'static str,
    vertices: usize,
    frames: usize,
    chunks: usize,
    max_abs_err: f32,
    max_rel_err: f32,
    max_normal_err: f32,
    gpu_ms_per_frame: f64,
    readback_ms_per_frame: f64,
    cpu_ms_per_frame: f64,
}

/// Frame `f` of the check's FAP stream: the jaw opens and closes, the lips push and stretch, the corners smile, the
/// eyes blink every 12 frames, the head nods and turns.
pub fn fap_stream_frame(f: usize) -> FapFrame {
    let t = f as f32 * 0.2;
    let mut fr = FapFrame::new();
    let mut set = |n: u8, v: f32| {
        if let Some(id) = FapId::new(n) {
            let _ = fr.set(id, v);
        }
    };
    set(3, 400.0 * t.sin().abs());
    set(16, 120.0 * (0.7 * t).sin());
    set(17, 120.0 * (0.7 * t).sin());
    for n in [6, 7, 53, 54] {
        set(n, 150.0 * (0.5 * t).sin());
    }
    for n in [12, 13, 59, 60] {
        set(n, 120.0 * (0.5 * t).sin().max(0.0));
    }
    let blink = if f % 12 < 3 { 1024.0 } else { 0.0 };
    for n in [19, 20] {
        set(n, blink);
    }
    for n in [21, 22] {
        set(n, blink * 0.2);
    }
    set(48, 8000.0 * (0.3 * t).sin());
    set(49, 15000.0 * (0.2 * t).sin());
    set(50, 3000.0 * (0.25 * t).cos());
    fr
}

/// Relative error above which the check fails.
const MAX_REL_ERR: f32 = 1e-5;

/// `hypoface gpu-check`.
pub fn gpu_check(a: &GpuCheckArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.frames > 0, "frames must be > 0");
    let gpu = match HeadlessGpu::new() {
        Ok(g) => g,
        Err(e) => {
            eprintln!("hypoface gpu-check: {e}");
            return Ok(ExitCode::from(3));
        }
    };
    let (face, head_kind) = match &a.head {
        Some(path) => (
            hypoface::Face::import(path).map_err(|e| anyhow::anyhow!("--head {}: {e}", path.display()))?,
            "imported",
        ),
        None => (hypoface::Face::default_head()?, "default"),
    };
    let n = face.mesh.positions.len();
    let copies = a.vertices.unwrap_or(0).div_ceil(n).max(1);
    let binding = if copies > 1 {
        face.binding.tiled(copies, Vec3::new(0.0, 0.0, 0.01))?
    } else {
        face.binding.clone()
    };
    let tris = &face.mesh.triangles;
    let all: Vec<[u32; 3]> = (0..copies as u32)
        .flat_map(|k| tris.iter().map(move |t| t.map(|v| v + k * n as u32)))
        .collect();
    let rings = VertexRings::from_triangles(binding.records.len(), &all)?;
    let neutral = face.neutral_pose()?.points;
    let (lo, hi) = face
        .mesh
        .positions
        .iter()
        .fold((Vec3::MAX, Vec3::MIN), |(l, h), p| (l.min(*p), h.max(*p)));
    let mut s = Scene {
        deformer: Deformer::new(face.net.clone(), binding),
        rings,
        points: neutral,
        size: (hi - lo).max_element(),
    };
    let r = compare_with(&mut s, &gpu, a.frames, |f| {
        face.pose(&fap_stream_frame(f))
            .map(|p| (p.points, p.rigid.to_vec()))
            .map_err(|e| GpuError::TooLarge(e.to_string()))
    })?;
    let j = Json {
        adapter: r.adapter,
        backend: r.backend,
        device_type: r.device_type,
        head: head_kind,
        vertices: r.vertices,
        frames: r.frames,
        chunks: r.chunks,
        max_abs_err: r.max_abs_err,
        max_rel_err: r.max_rel_err,
        max_normal_err: r.max_normal_err,
        gpu_ms_per_frame: r.gpu_ms_per_frame,
        readback_ms_per_frame: r.readback_ms_per_frame,
        cpu_ms_per_frame: r.cpu_ms_per_frame,
    };
    if a.json {
        println!("{}", serde_json::to_string(&j)?);
    } else {
        println!(
            "{} ({}, {}): {} vertices in {} chunk(s), {} frames: max error {:.3e} ({:.3e} of head size); GPU {:.2} ms/frame, readback {:.2} ms, CPU {:.2} ms",
            j.adapter,
            j.backend,
            j.device_type,
            j.vertices,
            j.chunks,
            j.frames,
            j.max_abs_err,
            j.max_rel_err,
            j.gpu_ms_per_frame,
            j.readback_ms_per_frame,
            j.cpu_ms_per_frame
        );
    }
    if j.max_rel_err > MAX_REL_ERR {
        eprintln!(
            "hypoface gpu-check: GPU and CPU differ by {:.3e} of the head size (> {MAX_REL_ERR:e})",
            j.max_rel_err
        );
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
