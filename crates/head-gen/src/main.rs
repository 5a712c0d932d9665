//! `hypoface-head-gen`: writes the default head's assets (`assets DIR`). `NAME=MM` arguments (e.g. `mouth_width=56`)
//! make a variant head. Renders of it are `hypoface head render` (crate `hypoface-render`).

use std::path::PathBuf;
use std::process::ExitCode;

use hypoface_head_gen::{HeadError, HeadParams, generate, write_assets};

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
        _ => {
            eprintln!("usage: hypoface-head-gen assets [DIR] [NAME=MM ...]");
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
