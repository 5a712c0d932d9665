//! `hypoface-head-gen`: writes the default head's assets (`assets DIR`) or renders views of it (`render DIR
//! [--overlay]`). `NAME=MM` arguments (e.g. `mouth_width=56`) make a variant head.

use std::path::PathBuf;
use std::process::ExitCode;

use hypoface_head_gen::{HeadError, HeadParams, generate, render::render_views, write_assets};

fn main() -> ExitCode {
    let all: Vec<String> = std::env::args().skip(1).collect();
    // Parameter settings (`NAME=MM`) go anywhere after the command.
    let (settings, args): (Vec<String>, Vec<String>) = all.into_iter().partition(|a| a.contains('='));
    let params = match HeadParams::default().with_settings(&settings) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("hypoface-head-gen: {e}");
            return ExitCode::from(64);
        }
    };
    let result = match args.first().map(String::as_str) {
        Some("assets") => run_assets(
            &PathBuf::from(args.get(1).map(String::as_str).unwrap_or("assets")),
            &params,
        ),
        Some("zoom") => run_zoom(
            &PathBuf::from(args.get(1).map(String::as_str).unwrap_or("out/zoom.png")),
            args.get(2).and_then(|y| y.parse().ok()).unwrap_or(-69.0),
            &params,
        ),
        Some("render") => run_render(
            &PathBuf::from(args.get(1).map(String::as_str).unwrap_or("out/head")),
            args.iter().any(|a| a == "--overlay"),
            &params,
        ),
        _ => {
            eprintln!(
                "usage: hypoface-head-gen assets [DIR] | render [DIR] [--overlay] | zoom [PNG] [Y_MM], each with [NAME=MM ...]"
            );
            return ExitCode::from(64);
        }
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hypoface-head-gen: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run_assets(dir: &std::path::Path, params: &HeadParams) -> Result<(), HeadError> {
    let head = generate(params)?;
    write_assets(&head, dir)?;
    let b = head.bind()?;
    println!(
        "{}: {} vertices, {} feature points, {} patches in {} regions; {} bound, {} unbound (rigid parts)",
        dir.display(),
        head.mesh.positions.len(),
        head.feature_points.len(),
        head.net.patches.len(),
        head.net.regions.len(),
        b.report.bound,
        b.report.unbound
    );
    Ok(())
}

fn run_render(dir: &std::path::Path, overlay: bool, params: &HeadParams) -> Result<(), HeadError> {
    let head = generate(params)?;
    for p in render_views(&head, dir, overlay)? {
        println!("{}", p.display());
    }
    let rig = hypoface_head_gen::HeadRig::new(head)?;
    for p in hypoface_head_gen::render_lip_figures(&rig, dir)? {
        println!("{}", p.display());
    }
    Ok(())
}

fn run_zoom(path: &std::path::Path, y_mm: f32, params: &HeadParams) -> Result<(), HeadError> {
    let head = generate(params)?;
    let view = hypoface_head_gen::render::View {
        target: glam::Vec3::new(0.0, y_mm, 80.0),
        distance: 160.0,
        ..hypoface_head_gen::render::View::head(20.0, (640, 480))
    };
    let (img, _) = hypoface_head_gen::render::render(
        &view,
        &head.mesh.positions,
        &head.normals()?,
        &head.colors(),
        &head.mesh.all_triangles(),
    );
    img.save(path).map_err(|e| HeadError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
