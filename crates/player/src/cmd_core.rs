//! `hypoface bind` and `hypoface bench deform`.

use crate::median;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::{Args, Subcommand};
use hypoface::core::{
    BindOptions, DeformForm, Deformer, DenseBlendShapes, HeadFile, SyntheticHead, SyntheticHeadOptions, Vec3,
    synthetic_head,
};
use serde::Serialize;

/// Arguments of `hypoface bind`.
#[derive(Args)]
pub struct BindArgs {
    /// A head: a folder `hypoface head import` wrote, a glTF/OBJ file (imported), or a head file (JSON: net, feature
    /// points, vertices, parts). Default: the default head.
    #[arg(long)]
    head: Option<PathBuf>,
    /// Bind the synthetic test head (a patch grid over an ellipsoid) with this many vertices instead.
    #[arg(long)]
    synthetic: Option<usize>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// `hypoface bench …`.
#[derive(Subcommand)]
pub enum BenchCommand {
    /// Deformation throughput against dense 52-target blend shapes on the same vertex count.
    Deform(BenchDeformArgs),
    /// Text -> audio + timeline + 60 fps lip tracks for a ten-second paragraph, against openfacefx.
    Speech(crate::cmd_speech::BenchSpeechArgs),
    /// How soon a long text starts playing: the library's sentence-by-sentence stream against the whole text at once.
    Stream(crate::cmd_stream::BenchStreamArgs),
    /// Whether the lips seal at every p, b and m: the 3-D inner-lip gap on the frames that show each bilabial.
    Seal(crate::cmd_seal::BenchSealArgs),
    /// Whether the lids close: eyeball pixels seen with FAPs 19–22 closing the lids, against the eye at rest.
    Lids(crate::cmd_lids::BenchLidsArgs),
    /// Weight tracks (ARKit-52 fit, Oculus visemes, VRM presets, Rhubarb cues) for a minute of speech.
    Weights(crate::cmd_weights::BenchWeightsArgs),
    /// glTF out: blend-shape generation and the demo's export time, and how far the 52 shapes driven by the ARKit
    /// weights land from hypoface's own deformation (per frame).
    Gltf(crate::cmd_gltf::BenchGltfArgs),
    /// The window as a user sees it (needs a display; xvfb-run where there is none): frame times and Speak → first
    /// moving frame, percentiles over several scripted sessions, for a short and a long text.
    Window(crate::cmd_window::BenchWindowArgs),
    /// Aligning recordings with their transcripts: phoneme and word boundary errors against known truth (espeak-ng
    /// renditions with another voice, rate, pitch, noise, reverberation), confidence on mismatched transcripts,
    /// and speed on 60 s of speech.
    Align(crate::cmd_align::BenchAlignArgs),
    /// Importing heads: read, place, fit, locate the feature points, cut the mouth and bind, per head (medians);
    /// without files, a 50k-vertex re-meshed variant of the default head and a 100k-vertex head on a body.
    Import(crate::cmd_head::BenchImportArgs),
}

/// Arguments of `hypoface bench deform`.
#[derive(Args)]
pub struct BenchDeformArgs {
    /// Vertices of the synthetic head.
    #[arg(long, default_value_t = 100_000)]
    vertices: usize,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Frames timed (the median is reported).
    #[arg(long, default_value_t = 60)]
    frames: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

fn load_head(path: Option<&PathBuf>, synthetic: Option<usize>) -> anyhow::Result<(SyntheticHead, &'static str)> {
    Ok(match (path, synthetic) {
        (Some(p), _) if p.is_dir() || is_mesh_file(p) => {
            let head = hypoface::import::ImportedHead::open(p)?;
            let net = hypoface::core::FaceNet::standard()?;
            let map: std::collections::HashMap<_, _> = head.feature_points.iter().map(|(k, v)| (*k, *v)).collect();
            (
                SyntheticHead {
                    neutral_points: net.positions_from_map(&map)?,
                    positions: head.positions.clone(),
                    parts: head.parts.clone(),
                    triangles: head.triangles.clone(),
                    net,
                },
                "imported",
            )
        }
        (Some(p), _) => (HeadFile::load(p)?, "file"),
        (None, Some(vertices)) => (
            synthetic_head(&SyntheticHeadOptions {
                vertices,
                ..Default::default()
            }),
            "synthetic",
        ),
        (None, None) => (default_head()?, "default"),
    })
}

/// Whether a path names a mesh the importer reads.
fn is_mesh_file(p: &std::path::Path) -> bool {
    p.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| ["obj", "glb", "gltf"].contains(&e.to_ascii_lowercase().as_str()))
}

/// The default head as a bindable head.
pub fn default_head() -> anyhow::Result<SyntheticHead> {
    let head = hypoface::head_gen::generate(&hypoface::head_gen::HeadParams::default())?;
    Ok(SyntheticHead {
        neutral_points: head.neutral_points()?,
        positions: head.mesh.positions.clone(),
        parts: head.mesh.parts.clone(),
        triangles: head.mesh.all_triangles(),
        net: head.net,
    })
}

#[derive(Serialize)]
struct BindJson {
    head: &'static str,
    vertices: usize,
    bound: usize,
    unbound: usize,
    patches: usize,
    max_residual: f32,
    max_neutral_error: f32,
    bind_ms: f64,
}

/// `hypoface bind`.
pub fn bind(args: &BindArgs) -> anyhow::Result<ExitCode> {
    let (head, kind) = load_head(args.head.as_ref(), args.synthetic)?;
    let t0 = Instant::now();
    let binding = head.bind(&BindOptions::default())?;
    let bind_ms = t0.elapsed().as_secs_f64() * 1e3;
    let report = binding.report.clone();
    let mut d = Deformer::new(head.net.clone(), binding);
    let mut out = vec![Vec3::ZERO; head.positions.len()];
    d.deform(
        &head.neutral_points,
        DeformForm::default(),
        hypoface::core::Execution::Parallel,
        &mut out,
    )?;
    let max_neutral_error = out
        .iter()
        .zip(&head.positions)
        .zip(&d.binding().records)
        .filter(|(_, r)| r.patch != hypoface::core::NO_PATCH)
        .map(|((a, b), _)| (*a - *b).length())
        .fold(0.0, f32::max);
    let j = BindJson {
        head: kind,
        vertices: report.vertices,
        bound: report.bound,
        unbound: report.unbound,
        patches: report.patches,
        max_residual: report.max_residual,
        max_neutral_error,
        bind_ms,
    };
    if args.json {
        println!("{}", serde_json::to_string(&j)?);
    } else {
        println!(
            "{} head: {} vertices, {} bound, {} unbound, {} patches; max residual {:.4}, max neutral error {:.3e}; bound in {:.1} ms",
            j.head, j.vertices, j.bound, j.unbound, j.patches, j.max_residual, j.max_neutral_error, j.bind_ms
        );
    }
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize)]
struct BenchJson {
    vertices: usize,
    threads: usize,
    frames: usize,
    form: DeformForm,
    ours_vertices_per_s: f64,
    direct_vertices_per_s: f64,
    linear_vertices_per_s: f64,
    blendshape52_vertices_per_s: f64,
    ratio: f64,
    ours_ms_per_frame: f64,
    blendshape52_ms_per_frame: f64,
}

/// `hypoface bench …`.
pub fn bench(cmd: &BenchCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        BenchCommand::Deform(a) => bench_deform(a),
        BenchCommand::Speech(a) => crate::cmd_speech::bench_speech(a),
        BenchCommand::Stream(a) => crate::cmd_stream::bench_stream(a),
        BenchCommand::Seal(a) => crate::cmd_seal::bench_seal(a),
        BenchCommand::Lids(a) => crate::cmd_lids::bench_lids(a),
        BenchCommand::Weights(a) => crate::cmd_weights::bench_weights(a),
        BenchCommand::Gltf(a) => crate::cmd_gltf::bench_gltf(a),
        BenchCommand::Window(a) => crate::cmd_window::bench_window(a),
        BenchCommand::Align(a) => crate::cmd_align::bench_align(a),
        BenchCommand::Import(a) => crate::cmd_head::bench_import(a),
    }
}

fn bench_deform(a: &BenchDeformArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(
        a.frames > 0 && a.threads > 0 && a.vertices > 0,
        "vertices, threads and frames must be > 0"
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads)
        .build()
        .context("thread pool")?;
    let (head, _) = load_head(None, Some(a.vertices))?;
    let n = head.positions.len();
    let binding = head.bind(&BindOptions::default())?;
    let mut d = Deformer::new(head.net.clone(), binding);
    let mut out = vec![Vec3::ZERO; n];
    let execution = hypoface::core::Execution::for_threads(a.threads);
    let frame_points = |f: usize| -> Vec<Vec3> {
        head.neutral_points
            .iter()
            .enumerate()
            .map(|(i, p)| *p + Vec3::new((i as f32 + f as f32 * 0.1).sin(), (i as f32 * 0.7).cos(), 0.3) * 2.0)
            .collect()
    };
    let mut time_form = |form: DeformForm| -> anyhow::Result<f64> {
        let mut times = Vec::with_capacity(a.frames);
        for f in 0..a.frames + 3 {
            let pts = frame_points(f);
            let t0 = Instant::now();
            pool.install(|| d.deform(&pts, form, execution, &mut out))?;
            if f >= 3 {
                times.push(t0.elapsed().as_secs_f64());
            }
        }
        Ok(median(times))
    };
    let direct_s = time_form(DeformForm::Direct)?;
    let linear_s = time_form(DeformForm::Linear)?;

    // The dense baseline: 52 full-mesh targets (ARKit's count), all weights non-zero.
    let targets: Vec<Vec<Vec3>> = (0..52)
        .map(|t| {
            (0..n)
                .map(|i| Vec3::new(((i * 7 + t) % 13) as f32, ((i + t * 3) % 11) as f32, (t % 5) as f32) * 1e-2)
                .collect()
        })
        .collect();
    let bs = DenseBlendShapes {
        base: head.positions.clone(),
        targets,
    };
    let mut bs_times = Vec::with_capacity(a.frames);
    for f in 0..a.frames + 3 {
        let w: Vec<f32> = (0..52).map(|t| 0.01 + ((t + f) % 52) as f32 / 52.0).collect();
        let t0 = Instant::now();
        pool.install(|| bs.eval(&w, execution, &mut out));
        if f >= 3 {
            bs_times.push(t0.elapsed().as_secs_f64());
        }
    }
    let bs_s = median(bs_times);
    let form = DeformForm::default();
    let ours_s = match form {
        DeformForm::Direct => direct_s,
        DeformForm::Linear => linear_s,
    };
    let j = BenchJson {
        vertices: n,
        threads: a.threads,
        frames: a.frames,
        form,
        ours_vertices_per_s: n as f64 / ours_s,
        direct_vertices_per_s: n as f64 / direct_s,
        linear_vertices_per_s: n as f64 / linear_s,
        blendshape52_vertices_per_s: n as f64 / bs_s,
        ratio: bs_s / ours_s,
        ours_ms_per_frame: ours_s * 1e3,
        blendshape52_ms_per_frame: bs_s * 1e3,
    };
    if a.json {
        println!("{}", serde_json::to_string(&j)?);
    } else {
        println!(
            "{n} vertices, {} threads, median of {} frames: direct {:.1} M vert/s, linear {:.1} M vert/s, dense 52 blend shapes {:.1} M vert/s; ratio (default form {:?} / dense) {:.2}; {:.3} ms per frame",
            a.threads,
            a.frames,
            j.direct_vertices_per_s / 1e6,
            j.linear_vertices_per_s / 1e6,
            j.blendshape52_vertices_per_s / 1e6,
            form,
            j.ratio,
            ours_s * 1e3
        );
    }
    Ok(ExitCode::SUCCESS)
}
