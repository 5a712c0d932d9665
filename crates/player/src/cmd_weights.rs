//! `hypoface bench weights`: how fast the weight tracks of a performance are made — the ARKit-52 fit, the Oculus
//! visemes, the VRM presets (which fit ARKit again) and the Rhubarb cues — for a minute or so of speech, medians of
//! several runs.

use std::process::ExitCode;

use clap::Args;
use hypoface::{Face, Performance, SpeakSettings};
use serde::Serialize;

/// Arguments of `hypoface bench weights`.
#[derive(Args)]
pub struct BenchWeightsArgs {
    /// Speech to make tracks for, at least this many seconds (the long paragraph, cut or repeated).
    #[arg(long, default_value_t = 60.0)]
    seconds: f64,
    /// Frames per second.
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
    /// Runs; medians are reported.
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct Report {
    speech_s: f64,
    frames: usize,
    runs: usize,
    arkit_ms: f64,
    oculus_ms: f64,
    vrm_ms: f64,
    rhubarb_ms: f64,
    mean_residual_mm: f64,
    worst_residual_mm: f64,
}

/// Runs the benchmark.
pub fn bench_weights(a: &BenchWeightsArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.runs > 0 && a.seconds > 0.0, "--runs and --seconds must be > 0");
    let face = Face::default_head()?;
    let settings = SpeakSettings {
        fps: a.fps,
        ..Default::default()
    };
    // Sentences of the long paragraph (repeated if need be) until the speech is long enough: about 15 characters a
    // second at espeak-ng's 175 words a minute, then checked.
    let sentences = hypoface::sentences(crate::cmd_stream::LONG_TEXT);
    let mut text = String::new();
    let mut p = None;
    for want_chars in [15.0, 18.0, 22.0, 30.0].map(|c| (c * a.seconds) as usize) {
        text.clear();
        for s in sentences.iter().cycle().take(10_000) {
            if text.len() >= want_chars {
                break;
            }
            text.push_str(s);
        }
        let q = Performance::speak(&text, &settings, &face.geometry)?;
        let long_enough = q.duration_ms() >= a.seconds * 1000.0;
        p = Some(q);
        if long_enough {
            break;
        }
    }
    let p = p.ok_or_else(|| anyhow::anyhow!("no speech"))?;
    let time = |f: &mut dyn FnMut() -> anyhow::Result<()>| crate::median_ms_of(a.runs, f);
    let mut residual = Vec::new();
    let arkit_ms = time(&mut || {
        let t = p.arkit_weights(&face.geometry)?;
        residual = t.residual.unwrap_or_default();
        Ok(())
    })?;
    let oculus_ms = time(&mut || {
        std::hint::black_box(p.oculus_weights());
        Ok(())
    })?;
    let vrm_ms = time(&mut || {
        std::hint::black_box(p.vrm_weights(&face.geometry)?);
        Ok(())
    })?;
    let rhubarb_ms = time(&mut || {
        std::hint::black_box(p.rhubarb_cues());
        Ok(())
    })?;
    let r = Report {
        speech_s: p.duration_ms() / 1000.0,
        frames: p.stream.frames.len(),
        runs: a.runs,
        arkit_ms,
        oculus_ms,
        vrm_ms,
        rhubarb_ms,
        mean_residual_mm: residual.iter().map(|&x| f64::from(x)).sum::<f64>() / residual.len().max(1) as f64,
        worst_residual_mm: residual.iter().copied().fold(0.0f32, f32::max).into(),
    };
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!(
            "{:.1} s of speech, {} frames at {} fps; medians of {} runs: ARKit-52 fit {:.1} ms (residual mean {:.3} mm, worst {:.3} mm), Oculus-15 {:.2} ms, VRM {:.1} ms, Rhubarb cues {:.2} ms",
            r.speech_s,
            r.frames,
            a.fps,
            r.runs,
            r.arkit_ms,
            r.mean_residual_mm,
            r.worst_residual_mm,
            r.oculus_ms,
            r.vrm_ms,
            r.rhubarb_ms
        );
    }
    Ok(ExitCode::SUCCESS)
}
