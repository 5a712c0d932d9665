//! `hypoface`: the text-driven MPEG-4 talking head. See `hypoface --help`.

mod app;
mod clock;
mod cmd_align;
mod cmd_core;
mod cmd_fap;
mod cmd_gltf;
mod cmd_gpu;
mod cmd_head;
mod cmd_lids;
mod cmd_lips;
mod cmd_say;
mod cmd_seal;
mod cmd_speech;
mod cmd_stream;
mod cmd_weights;
mod cmd_window;
mod gpu_view;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// A text-driven 3-D talking head built on MPEG-4 facial animation.
#[derive(Parser)]
#[command(name = "hypoface", version, about)]
struct Cli {
    /// Without a subcommand: the window (`play`).
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// The window: type a sentence and watch the head say it (the default).
    Play(app::PlayArgs),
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
    /// Speak text with the default head, headless: WAV, FAP, timeline, feature points and a video (or PNG frames).
    Say(cmd_say::SayArgs),
    /// A recording's own timeline from its transcript (espeak-ng speaks the transcript; MFCC + dynamic time
    /// warping carry its phonemes and words onto the recording); without a transcript, the rough mode.
    Align(cmd_align::AlignArgs),
    /// Encode eight SAPI-4 lip-shape parameters as MPEG-4 FAPs (the paper's section 4).
    LipsToFap(cmd_lips::LipsArgs),
    /// Deform a head on the GPU (lavapipe where no GPU exists) and against the CPU reference; exit 1 when they differ.
    GpuCheck(cmd_gpu::GpuCheckArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli
        .command
        .unwrap_or_else(|| Command::Play(app::PlayArgs::default_window()))
    {
        Command::Play(a) => app::play(&a),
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
        Command::Say(a) => cmd_say::say(&a),
        Command::Align(a) => cmd_align::align(&a),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("hypoface: {e:#}");
            ExitCode::FAILURE
        }
    }
}

/// The median of `v` (NaN when empty).
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}

/// Runs `f` `runs` times and returns the median of its wall times (ms).
fn median_ms_of(runs: usize, f: &mut dyn FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    let mut ms = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t = std::time::Instant::now();
        f()?;
        ms.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok(median(ms))
}

/// The `p`-th percentile of `v` (nearest rank; NaN when empty).
fn percentile(mut v: Vec<f64>, p: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return f64::NAN;
    }
    let rank = ((p / 100.0) * v.len() as f64).ceil() as usize;
    v[rank.clamp(1, v.len()) - 1]
}

/// The default sentence.
const DEMO_SENTENCE: &str = "Hello! I am hypoface, a talking head built on MPEG-4 facial animation.";

/// Speaks the default sentence with the default head: in the window where a display exists (and a window can be
/// opened), else headless into a video file (PNG frames and a WAV without ffmpeg).
fn demo() -> anyhow::Result<ExitCode> {
    if std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some() {
        let args = app::PlayArgs {
            say: Some(DEMO_SENTENCE.to_string()),
            ..app::PlayArgs::default_window()
        };
        match app::play(&args) {
            Ok(code) => return Ok(code),
            Err(e) => eprintln!("hypoface demo: the window failed ({e:#}); rendering headless instead."),
        }
    }
    let out = cmd_say::demo_out();
    let code = cmd_say::say_text(DEMO_SENTENCE, out)?;
    println!(
        "hypoface demo: open {} (speech.mp4, or the PNG frames and speech.wav)",
        out.display()
    );
    Ok(code)
}
