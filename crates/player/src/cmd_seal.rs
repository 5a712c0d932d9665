//! `hypoface bench seal`: do the lips seal at every p, b and m? Speaks each line of a text file at each frame rate,
//! poses the default head frame by frame, and measures the 3-D gap between the inner lips (2.2–2.3 at the middle,
//! 2.6–2.8 and 2.7–2.9 at the midpoints) in MNS0 on the frames that show each bilabial: those from the hold's start
//! (max(50 ms, one frame) before the segment) to its release (the segment's end).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Args;
use hypoface::espeak::SynthOptions;
use hypoface::{Face, FeaturePointId, Performance, SpeakSettings};
use serde::Serialize;

/// A bilabial counts as sealed when the middle gap is at most this (MNS0).
pub const SEAL_MNS0: f32 = 0.05;

/// Arguments of `hypoface bench seal`.
#[derive(Args)]
pub struct BenchSealArgs {
    /// A text file, one sentence a line.
    #[arg(long)]
    sentences: PathBuf,
    /// Frame rates, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "24,30,60")]
    fps: Vec<f64>,
    /// Words per minute (espeak's default 175).
    #[arg(long)]
    rate: Option<u32>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// List every bilabial that does not seal.
    #[arg(long)]
    verbose: bool,
}

#[derive(Serialize)]
struct RateReport {
    fps: f64,
    bilabials: usize,
    sealed: usize,
    sealed_share: f64,
    median_gap_mns0: f32,
    worst_gap_mns0: f32,
    median_midpoint_gap_mns0: f32,
    worst_midpoint_gap_mns0: f32,
}

fn median(mut v: Vec<f32>) -> f32 {
    v.sort_by(f32::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f32::NAN)
}

/// Runs the measurement.
pub fn bench_seal(a: &BenchSealArgs) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&a.sentences).with_context(|| a.sentences.display().to_string())?;
    let lines: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    anyhow::ensure!(!lines.is_empty(), "{}: no sentences", a.sentences.display());
    let face = Face::default_head()?;
    let mns0 = face.geometry.fapu.MNS0;
    let id = |n: &str| -> anyhow::Result<FeaturePointId> { Ok(n.parse()?) };
    let pairs = [
        (id("2.2")?, id("2.3")?),
        (id("2.6")?, id("2.8")?),
        (id("2.7")?, id("2.9")?),
    ];
    let mut reports = Vec::new();
    for &fps in &a.fps {
        let settings = SpeakSettings {
            synth: SynthOptions {
                rate_wpm: a.rate,
                ..Default::default()
            },
            fps,
            behaviour: true,
        };
        let (mut gaps, mut mids) = (Vec::new(), Vec::new());
        for line in &lines {
            let p = Performance::speak(line, &settings, &face.geometry)?;
            // Per frame: the middle gap and the worse midpoint gap, in MNS0.
            let per_frame: Vec<(f32, f32)> = p
                .stream
                .frames
                .iter()
                .map(|f| {
                    let pts = face.posed_feature_points(&face.pose(f)?)?;
                    let gap = |(u, l): (FeaturePointId, FeaturePointId)| {
                        pts.get(&u)
                            .zip(pts.get(&l))
                            .map_or(f32::INFINITY, |(u, l)| u.distance(*l) / mns0)
                    };
                    Ok((gap(pairs[0]), gap(pairs[1]).max(gap(pairs[2]))))
                })
                .collect::<anyhow::Result<_>>()?;
            let hold_ms = (1000.0 / fps).max(50.0);
            for s in p.timeline.phonemes.iter().filter(|s| s.viseme == 1) {
                let best = per_frame
                    .iter()
                    .enumerate()
                    .filter(|(k, _)| {
                        let t = *k as f64 * 1000.0 / fps;
                        t >= s.start_ms - hold_ms && t <= s.end_ms
                    })
                    .map(|(_, g)| *g)
                    .min_by(|x, y| x.0.total_cmp(&y.0))
                    .unwrap_or((f32::INFINITY, f32::INFINITY));
                if a.verbose && best.0 > SEAL_MNS0 {
                    let word = s
                        .word
                        .and_then(|w| p.timeline.words.get(w))
                        .map_or("", |w| w.text.as_str());
                    eprintln!(
                        "{fps} fps: /{}/ in {word:?} ({:.0} ms at {:.0} ms) of {line:?}: gap {:.3} MNS0",
                        s.symbol,
                        s.end_ms - s.start_ms,
                        s.start_ms,
                        best.0
                    );
                }
                gaps.push(best.0);
                mids.push(best.1);
            }
        }
        let sealed = gaps.iter().filter(|g| **g <= SEAL_MNS0).count();
        reports.push(RateReport {
            fps,
            bilabials: gaps.len(),
            sealed,
            sealed_share: sealed as f64 / gaps.len().max(1) as f64,
            median_gap_mns0: median(gaps.clone()),
            worst_gap_mns0: gaps.iter().copied().fold(0.0, f32::max),
            median_midpoint_gap_mns0: median(mids.clone()),
            worst_midpoint_gap_mns0: mids.iter().copied().fold(0.0, f32::max),
        });
    }
    if a.json {
        println!("{}", serde_json::to_string(&reports)?);
    } else {
        println!("{} sentences from {}", lines.len(), a.sentences.display());
        for r in &reports {
            println!(
                "{:>5} fps: {}/{} bilabials sealed (gap ≤ {SEAL_MNS0} MNS0); gap median {:.3}, worst {:.3}; midpoints median {:.3}, worst {:.3} MNS0",
                r.fps,
                r.sealed,
                r.bilabials,
                r.median_gap_mns0,
                r.worst_gap_mns0,
                r.median_midpoint_gap_mns0,
                r.worst_midpoint_gap_mns0
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
