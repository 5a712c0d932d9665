//! `hypoface fap check` and `hypoface fap dump`.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};
use hypoface::fap::{Expression, FapError, ReadOptions, Viseme, read_fap_file};
use serde::Serialize;

/// `hypoface fap …`.
#[derive(Subcommand)]
pub enum FapCommand {
    /// Check a .fap file: exit 0, or print FILE:LINE:COL: message and exit 1.
    Check(CheckArgs),
    /// Print a .fap file's frames.
    Dump(DumpArgs),
}

/// Arguments of `hypoface fap check`.
#[derive(Args)]
pub struct CheckArgs {
    /// The file.
    file: PathBuf,
    /// The standard grammar only (otherwise: read what real tools write and list the repairs).
    #[arg(long)]
    strict: bool,
}

/// Arguments of `hypoface fap dump`.
#[derive(Args)]
pub struct DumpArgs {
    /// The file.
    file: PathBuf,
    /// Read in strict mode.
    #[arg(long)]
    strict: bool,
    /// Print JSON (the only format).
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct FrameJson {
    frame: usize,
    faps: BTreeMap<u8, f32>,
    viseme: Option<Viseme>,
    expression: Option<Expression>,
}

#[derive(Serialize)]
struct DumpJson {
    version: String,
    name: String,
    fps: f32,
    frames: Vec<FrameJson>,
}

fn located(file: &std::path::Path, e: &FapError) -> String {
    match e {
        FapError::Parse { .. } | FapError::Limit { .. } => format!("{}:{e}", file.display()),
        _ => e.to_string(),
    }
}

fn options(strict: bool) -> ReadOptions {
    if strict {
        ReadOptions::strict()
    } else {
        ReadOptions::default()
    }
}

/// Runs a `fap` subcommand.
pub fn run(cmd: &FapCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        FapCommand::Check(a) => match read_fap_file(&a.file, &options(a.strict)) {
            Ok(r) => {
                for n in r.repairs.iter().chain(&r.warnings) {
                    eprintln!("{}:{}: {}", a.file.display(), n.line, n.message);
                }
                println!(
                    "{}: ok: version {}, {} frames at {} fps, {} repairs, {} warnings",
                    a.file.display(),
                    r.stream.version,
                    r.stream.frames.len(),
                    r.stream.fps,
                    r.repairs.len(),
                    r.warnings.len()
                );
                Ok(ExitCode::SUCCESS)
            }
            Err(e) => {
                eprintln!("{}", located(&a.file, &e));
                Ok(ExitCode::FAILURE)
            }
        },
        FapCommand::Dump(a) => {
            let r = read_fap_file(&a.file, &options(a.strict)).map_err(|e| anyhow::anyhow!(located(&a.file, &e)))?;
            let s = r.stream;
            let j = DumpJson {
                version: s.version,
                name: s.name,
                fps: s.fps,
                frames: s
                    .frames
                    .iter()
                    .enumerate()
                    .map(|(i, f)| FrameJson {
                        frame: i,
                        faps: f.iter().map(|(id, v)| (id.get(), v)).collect(),
                        viseme: f.viseme,
                        expression: f.expression,
                    })
                    .collect(),
            };
            let _ = a.json;
            println!("{}", serde_json::to_string(&j)?);
            Ok(ExitCode::SUCCESS)
        }
    }
}
