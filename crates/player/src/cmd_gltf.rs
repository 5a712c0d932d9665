//! glTF out: `hypoface head blendshapes` (the default head with ARKit's 52 and the 15 visemes as morph targets),
//! `say --gltf` (a performance as a glTF clip) and `bench gltf` (how fast, and how far the shapes driven by the ARKit
//! weights land from hypoface's own deformation).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use hypoface::{
    ArkitSolver, ArkitTable, BlendShapes, Face, GltfAnimation, GltfOptions, Performance, SpeakSettings, WeightTrack,
};
use serde::Serialize;

/// Arguments of `hypoface head blendshapes`.
#[derive(Args)]
pub struct BlendShapesArgs {
    /// Output `.glb`.
    #[arg(long)]
    out: PathBuf,
    /// An imported head (a folder `hypoface head import` wrote) instead of the default one: its mesh gets the 67
    /// shapes, and keeps the file's own morph targets (a generated shape of the same name gives way to the file's).
    #[arg(long, value_name = "DIR")]
    head: Option<PathBuf>,
    /// Print a JSON summary.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct ShapesSummary {
    file: String,
    shapes: usize,
    names: Vec<String>,
    vertices: usize,
    moved_vertices: Vec<usize>,
    /// The file's own morph targets kept (an imported head's).
    kept_from_file: Vec<String>,
    bytes: usize,
    generate_ms: f64,
    write_ms: f64,
}

/// The 67 shapes of `face` (ARKit's fit table, mouthClose measured on it).
pub(crate) fn shapes_of(face: &Face) -> anyhow::Result<BlendShapes> {
    let solver = ArkitSolver::new(&face.geometry, &ArkitTable::builtin())?;
    Ok(face.blend_shapes(&solver)?)
}

/// Writes the default head as a drop-in blend-shape avatar.
pub fn blendshapes(a: &BlendShapesArgs) -> anyhow::Result<ExitCode> {
    check_glb_path(&a.out)?;
    let (face, own) = match &a.head {
        Some(dir) => {
            let head = hypoface::import::ImportedHead::read_dir(dir).with_context(|| dir.display().to_string())?;
            (Face::from_imported(&head)?, head.morph_targets)
        }
        None => (Face::default_head()?, Vec::new()),
    };
    let t = Instant::now();
    let mut shapes = shapes_of(&face)?;
    let kept_from_file = add_file_shapes(&mut shapes, own);
    let generate_ms = t.elapsed().as_secs_f64() * 1e3;
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| dir.display().to_string())?;
    }
    let t = Instant::now();
    hypoface::write_glb_file(&a.out, &face, &shapes, None, &GltfOptions::default())?;
    let write_ms = t.elapsed().as_secs_f64() * 1e3;
    let bytes = std::fs::metadata(&a.out).map(|m| m.len() as usize).unwrap_or(0);
    let s = ShapesSummary {
        file: a.out.display().to_string(),
        shapes: shapes.len(),
        names: shapes.names.clone(),
        vertices: face.mesh.positions.len(),
        moved_vertices: shapes.deltas.iter().map(Vec::len).collect(),
        kept_from_file,
        bytes,
        generate_ms,
        write_ms,
    };
    if a.json {
        println!("{}", serde_json::to_string(&s)?);
    } else {
        println!(
            "{}: {} morph targets (ARKit-52 and 15 visemes) on {} vertices, {:.1} MB; generated in {:.0} ms, written in {:.0} ms",
            s.file,
            s.shapes,
            s.vertices,
            s.bytes as f64 / 1e6,
            s.generate_ms,
            s.write_ms
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Adds an imported file's own morph targets (MPEG-4 frame offsets per vertex) to `shapes`; a generated shape of
/// the same name gives way (so a file's own ARKit-named shape is the one a performance drives). Returns their names.
pub(crate) fn add_file_shapes(shapes: &mut BlendShapes, own: Vec<(String, Vec<hypoface::Vec3>)>) -> Vec<String> {
    let mut kept = Vec::new();
    for (name, offsets) in own {
        if let Some(k) = shapes.names.iter().position(|n| *n == name) {
            shapes.names.remove(k);
            shapes.deltas.remove(k);
            shapes.normal_deltas.remove(k);
            shapes.frames.remove(k);
        }
        let deltas: Vec<(u32, hypoface::Vec3)> = offsets
            .iter()
            .enumerate()
            .filter(|(_, d)| d.length() > 1e-6)
            .map(|(i, d)| (i as u32, *d))
            .collect();
        shapes.names.push(name.clone());
        shapes.deltas.push(deltas);
        shapes.normal_deltas.push(Vec::new());
        shapes.frames.push(hypoface::FapFrame::new());
        kept.push(name);
    }
    kept
}

pub(crate) fn check_glb_path(path: &Path) -> anyhow::Result<()> {
    anyhow::ensure!(
        path.extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
            == Some("glb"),
        "{}: a glTF file is written as .glb",
        path.display()
    );
    Ok(())
}

/// `say --gltf FILE.glb`: the performance as a clip on the head (weights for the face, rotations for the head, jaw
/// and eyes) and the speech as `FILE.wav` beside it. `arkit` is the performance's ARKit fit; `own` an imported
/// head's own morph targets, kept (those with an ARKit name driven by the clip, the others at 0).
pub(crate) fn write_performance_glb(
    path: &Path,
    face: &Face,
    own: Vec<(String, Vec<hypoface::Vec3>)>,
    performance: &Performance,
    arkit: &WeightTrack,
) -> anyhow::Result<GltfSummary> {
    check_glb_path(path)?;
    let t = Instant::now();
    let mut shapes = shapes_of(face)?;
    let kept_from_file = add_file_shapes(&mut shapes, own);
    let animation = GltfAnimation::from_performance(face, performance, &shapes, arkit);
    let options = GltfOptions {
        rigid_parts_by_nodes: true,
        ..GltfOptions::default()
    };
    hypoface::write_glb_file(path, face, &shapes, Some(&animation), &options)?;
    let wav = path.with_extension("wav");
    performance.write_wav(&wav)?;
    Ok(GltfSummary {
        shapes: shapes.len(),
        kept_from_file,
        clip_s: animation.duration_s(),
        keys: animation.times_s.len(),
        export_ms: t.elapsed().as_secs_f64() * 1e3,
        wav,
    })
}

/// What `say --gltf` wrote.
pub(crate) struct GltfSummary {
    pub shapes: usize,
    pub kept_from_file: Vec<String>,
    pub clip_s: f32,
    pub keys: usize,
    pub export_ms: f64,
    pub wav: PathBuf,
}

/// Arguments of `hypoface bench gltf`.
#[derive(Args)]
pub struct BenchGltfArgs {
    /// Sentences to measure the shapes' error on, one per line (besides the demo sentence).
    #[arg(long)]
    sentences: Option<PathBuf>,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Runs of the timed steps; medians are reported.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct ErrorReport {
    text: String,
    frames: usize,
    /// Per frame means over all vertices: median and largest (mm).
    mean_all_median_mm: f32,
    mean_all_max_mm: f32,
    /// Per frame means over the vertices the frame moves: median and largest (mm).
    mean_moved_median_mm: f32,
    mean_moved_max_mm: f32,
    /// Per frame maxima: median and largest (mm).
    max_median_mm: f32,
    max_max_mm: f32,
    /// Frames whose largest error is over 2 mm.
    frames_over_2mm: usize,
}

#[derive(Serialize)]
struct BenchGltfReport {
    runs: usize,
    generate_ms: f64,
    demo_export_ms: f64,
    demo_glb_bytes: usize,
    errors: Vec<ErrorReport>,
    sentences_total: Option<ErrorReport>,
}

fn summarize(text: &str, e: &hypoface::ShapeError) -> ErrorReport {
    let med = |v: &[f32]| crate::median(v.iter().map(|&x| f64::from(x)).collect()) as f32;
    let top = |v: &[f32]| v.iter().copied().fold(0.0f32, f32::max);
    ErrorReport {
        text: text.to_string(),
        frames: e.max.len(),
        mean_all_median_mm: med(&e.mean_all),
        mean_all_max_mm: top(&e.mean_all),
        mean_moved_median_mm: med(&e.mean_moved),
        mean_moved_max_mm: top(&e.mean_moved),
        max_median_mm: med(&e.max),
        max_max_mm: top(&e.max),
        frames_over_2mm: e.max.iter().filter(|&&x| x > 2.0).count(),
    }
}

/// Runs the benchmark.
pub fn bench_gltf(a: &BenchGltfArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.runs > 0, "--runs must be > 0");
    anyhow::ensure!(a.fps > 0.0 && a.fps <= 240.0, "--fps must be in (0, 240]");
    let face = Face::default_head()?;
    let time = |f: &mut dyn FnMut() -> anyhow::Result<()>| crate::median_ms_of(a.runs, f);
    let mut shapes = None;
    let generate_ms = time(&mut || {
        shapes = Some(shapes_of(&face)?);
        Ok(())
    })?;
    let shapes = shapes.context("no shapes")?;
    let settings = SpeakSettings {
        fps: a.fps,
        ..Default::default()
    };
    let mut texts = vec![crate::DEMO_SENTENCE.to_string()];
    if let Some(path) = &a.sentences {
        let t = std::fs::read_to_string(path).with_context(|| path.display().to_string())?;
        texts.extend(
            t.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty() && !l.starts_with('#'))
                .map(String::from),
        );
    }
    let demo = Performance::speak(&texts[0], &settings, &face.geometry)?;
    // The export of the demo sentence: the ARKit fit, the shapes, the clip and the file's bytes.
    let options = GltfOptions {
        rigid_parts_by_nodes: true,
        ..GltfOptions::default()
    };
    let mut demo_glb_bytes = 0;
    let demo_export_ms = time(&mut || {
        let track = demo.arkit_weights(&face.geometry)?;
        let s = shapes_of(&face)?;
        let anim = GltfAnimation::from_performance(&face, &demo, &s, &track);
        demo_glb_bytes = hypoface::write_glb(&face, &s, Some(&anim), &options)?.len();
        Ok(())
    })?;
    let mut errors = Vec::new();
    // Every sentence but the demo's, frames together.
    let mut rest = hypoface::ShapeError::default();
    for (i, text) in texts.iter().enumerate() {
        let p = if i == 0 {
            demo.clone()
        } else {
            Performance::speak(text, &settings, &face.geometry)?
        };
        let track = p.arkit_weights(&face.geometry)?;
        let e = face.shape_error(&shapes, &p, &track, true)?;
        errors.push(summarize(text, &e));
        if i > 0 {
            rest.mean_all.extend(&e.mean_all);
            rest.mean_moved.extend(&e.mean_moved);
            rest.max.extend(&e.max);
        }
    }
    let sentences_total = (texts.len() > 1).then(|| summarize(&format!("all {} sentences", texts.len() - 1), &rest));
    let r = BenchGltfReport {
        runs: a.runs,
        generate_ms,
        demo_export_ms,
        demo_glb_bytes,
        errors,
        sentences_total,
    };
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "medians of {} runs: 67 blend shapes generated in {:.0} ms; the demo sentence exported as glTF in {:.0} ms ({:.1} MB)",
        r.runs,
        r.generate_ms,
        r.demo_export_ms,
        r.demo_glb_bytes as f64 / 1e6
    );
    println!(
        "shapes driven by the ARKit weights against hypoface's deformation (mm; per frame: mean over all vertices, over moved vertices, max):"
    );
    for e in r.errors.iter().chain(&r.sentences_total) {
        println!(
            "  {:>4} frames  mean {:.3} (worst frame {:.3})  moved {:.3} ({:.3})  max {:.2} ({:.2})  frames > 2 mm: {}  {}",
            e.frames,
            e.mean_all_median_mm,
            e.mean_all_max_mm,
            e.mean_moved_median_mm,
            e.mean_moved_max_mm,
            e.max_median_mm,
            e.max_max_mm,
            e.frames_over_2mm,
            e.text.chars().take(50).collect::<String>()
        );
    }
    Ok(ExitCode::SUCCESS)
}
