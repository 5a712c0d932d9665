//! `hypoface`: the text-driven MPEG-4 talking head. See `hypoface --help`.

mod cmd_core;
mod cmd_fap;
mod cmd_gpu;
mod cmd_head;
mod cmd_lips;
mod cmd_speech;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A text-driven 3-D talking head built on MPEG-4 facial animation.
#[derive(Parser)]
#[command(name = "hypoface", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Speak a default sentence with the default head (a window where a display exists, else a video file).
    Demo,
    /// Bind a head's mesh to its hypothetical-face net and report the binding.
    Bind(cmd_core::BindArgs),
    /// Benchmarks.
    #[command(subcommand)]
    Bench(cmd_core::BenchCommand),
    /// MPEG-4 FAP files.
    #[command(subcommand)]
    Fap(cmd_fap::FapCommand),
    /// Speak text and print its phoneme timeline (visemes, words; --tracks adds lip-shape tracks).
    Phonemes(cmd_speech::PhonemesArgs),
    /// List espeak-ng's voices.
    Voices,
    /// Speak text into a WAV file.
    Speak(cmd_speech::SpeakArgs),
    /// The default head.
    #[command(subcommand)]
    Head(cmd_head::HeadCommand),
    /// Encode eight SAPI-4 lip-shape parameters as MPEG-4 FAPs (the paper's section 4).
    LipsToFap(cmd_lips::LipsArgs),
    /// Deform a head on the GPU (lavapipe where no GPU exists) and against the CPU reference; exit 1 when they differ.
    GpuCheck(cmd_gpu::GpuCheckArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Demo => demo(),
        Command::Bind(a) => cmd_core::bind(&a),
        Command::Bench(b) => cmd_core::bench(&b),
        Command::Fap(f) => cmd_fap::run(&f),
        Command::Phonemes(a) => cmd_speech::phonemes(&a),
        Command::Voices => cmd_speech::list_voices(),
        Command::Speak(a) => cmd_speech::speak(&a),
        Command::GpuCheck(a) => cmd_gpu::gpu_check(&a),
        Command::LipsToFap(a) => cmd_lips::lips_to_fap(&a),
        Command::Head(h) => cmd_head::run(&h),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("hypoface: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// What the demo needs, and which of it exists in this build.
fn demo() -> anyhow::Result<ExitCode> {
    let pieces = [
        (
            "hypothetical-face surfaces, binding, CPU deformation (hypoface-core)",
            true,
        ),
        ("MPEG-4 FAP model and .fap files (fap-codec)", true),
        ("the default head (hypoface-head-gen, assets/)", true),
        ("lip shape -> FAP encoder (fap-codec, the paper's section 4)", true),
        ("speech: espeak-ng audio and phoneme timing (speech crate)", false),
        ("GPU deformer (hypoface-gpu, shaders/)", true),
        ("the window player and headless video renderer (player)", false),
    ];
    println!("hypoface demo: the demo cannot speak yet; this build has:");
    for (what, built) in pieces {
        println!("  [{}] {what}", if built { "x" } else { " " });
    }
    println!("Missing pieces are tracked as open issues; nothing was rendered or spoken.");
    Ok(ExitCode::from(2))
}
