//! `hypoface gpu-check`: the headless GPU harness.

use std::process::ExitCode;

use clap::Args;
use hypoface_gpu::{HeadlessGpu, compare, scene};
use serde::Serialize;

/// Arguments of `hypoface gpu-check`.
#[derive(Args)]
pub struct GpuCheckArgs {
    /// Deform a large mesh of at least this many vertices (the head's binding tiled) instead of the head alone.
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
    let mut s = scene(20_000, a.vertices.unwrap_or(0))?;
    let r = compare(&mut s, &gpu, a.frames)?;
    let j = Json {
        adapter: r.adapter,
        backend: r.backend,
        device_type: r.device_type,
        head: "synthetic",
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
