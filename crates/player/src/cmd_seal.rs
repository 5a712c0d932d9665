//! `hypoface bench seal`: do the lips seal at every p, b and m? Speaks each line of a text file at each frame rate,
//! poses the default head frame by frame, and measures the 3-D gap between the inner lips (2.2–2.3 at the middle,
//! 2.6–2.8 and 2.7–2.9 at the midpoints) in MNS0 on the frames that show each bilabial: those from the hold's start
//! (max(50 ms, one frame) before the segment) to its release (the segment's end). Beside it, the labiodentals (f, v:
//! the lower lip's middle 2.3 against the upper teeth's edge 9.10, in mm, on the best frame of the segment) and the
//! rounded vowels (oh, ou: the mouth's width 8.3–8.4 in MW0 and the upper lip's push 8.1 forward, at their
//! narrowest frame), the open mouth's left–right symmetry (the lip points against their partners' mirror images, in
//! the head's own frame, on each open vowel's widest frame), and with `--pixels` what a render shows between the lips.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context as _;
use clap::Args;
use hypoface::core::PartLabel;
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
    /// Also render each bilabial's frames (a label render of the mouth, front and from 30°) and count the teeth,
    /// gum, tongue and mouth-cavity pixels seen between the lips: a sealed bilabial shows none on some frame.
    #[arg(long)]
    pixels: bool,
    /// Measure this head instead of the default one: a folder `hypoface head import` wrote, or a glTF/OBJ file.
    #[arg(long, value_name = "DIR|FILE")]
    head: Option<PathBuf>,
    /// Speak every sentence with this expression (NAME[:INTENSITY], e.g. joy:0.8), to check it keeps the seals.
    #[arg(long, value_name = "NAME:INTENSITY")]
    express: Option<String>,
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
    labiodentals: usize,
    labiodentals_touching: usize,
    median_lip_to_teeth_mm: f32,
    rounded_vowels: usize,
    rounded_narrowed: usize,
    median_rounded_width_mw0: f32,
    rounded_pushed_forward: usize,
    /// Open vowels measured for symmetry (their widest frame), and the lips' left-right asymmetry there in the
    /// head's own frame (mm).
    open_vowels: usize,
    /// The inner lips' middle gap on each open vowel's widest frame (MNS0): the mouth opens.
    median_open_gap_mns0: f32,
    median_open_asymmetry_mm: f32,
    worst_open_asymmetry_mm: f32,
    /// With `--pixels`: bilabials with a frame that shows no inner-mouth pixel between the lips, in either view.
    #[serde(skip_serializing_if = "Option::is_none")]
    pixel_sealed: Option<usize>,
    /// With `--pixels`: the most inner-mouth pixels a bilabial's best frame shows.
    #[serde(skip_serializing_if = "Option::is_none")]
    worst_inner_mouth_pixels: Option<usize>,
    /// With `--pixels`: inner-mouth pixels on the neutral face (closed: 0) and the median on the open vowels'
    /// widest frames (what the count sees when the lips are apart).
    #[serde(skip_serializing_if = "Option::is_none")]
    neutral_inner_mouth_pixels: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    median_open_vowel_inner_mouth_pixels: Option<f64>,
}

/// Parts that show through lips that are apart.
const INNER_MOUTH: [PartLabel; 6] = [
    PartLabel::UpperTeeth,
    PartLabel::LowerTeeth,
    PartLabel::UpperGums,
    PartLabel::LowerGums,
    PartLabel::Tongue,
    PartLabel::MouthCavity,
];

/// Counts the inner-mouth pixels between the lips of `frame`: label renders of the mouth, front and from 30°, each
/// counted inside the box of the lips' outer contour (8.1–8.4 as posed) on its image.
fn inner_mouth_pixels(
    face: &Face,
    frame: &hypoface::FapFrame,
    positions: &mut [hypoface::Vec3],
) -> anyhow::Result<usize> {
    let pose = face.pose(frame)?;
    face.deform(&pose, positions)?;
    let points = face.posed_feature_points(&pose)?;
    let lips: Vec<hypoface::Vec3> = ["8.1", "8.2", "8.3", "8.4"]
        .iter()
        .filter_map(|n| n.parse::<FeaturePointId>().ok().and_then(|id| points.get(&id).copied()))
        .collect();
    anyhow::ensure!(lips.len() == 4, "the head has no lip contour 8.1-8.4");
    let labels: Vec<u8> = face.mesh.parts.iter().map(|p| *p as u8).collect();
    let inner: Vec<u8> = INNER_MOUTH.iter().map(|p| *p as u8).collect();
    let centre = lips.iter().copied().sum::<hypoface::Vec3>() / 4.0;
    let mut count = 0;
    for yaw in [0.0f32, 30.0] {
        let view = hypoface_render::View {
            target: centre,
            distance: 180.0,
            ..hypoface_render::View::head(yaw, (320, 224))
        };
        let ids = hypoface_render::render_labels(&view, positions, &face.mesh.triangles, &labels);
        let projected: Vec<(f32, f32)> = lips
            .iter()
            .filter_map(|p| view.project(*p))
            .map(|(x, y, _)| (x, y))
            .collect();
        let (x0, x1) = projected
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.0), b.max(p.0)));
        let (y0, y1) = projected
            .iter()
            .fold((f32::MAX, f32::MIN), |(a, b), p| (a.min(p.1), b.max(p.1)));
        let (w, h) = view.size;
        for y in (y0.floor().max(0.0) as u32)..=(y1.ceil().min(h as f32 - 1.0) as u32) {
            for x in (x0.floor().max(0.0) as u32)..=(x1.ceil().min(w as f32 - 1.0) as u32) {
                count += usize::from(inner.contains(&ids[(y * w + x) as usize]));
            }
        }
    }
    Ok(count)
}

/// The player's median over f32 values.
fn median(v: &[f32]) -> f32 {
    crate::median(v.iter().map(|&x| f64::from(x)).collect()) as f32
}

/// Runs the measurement.
pub fn bench_seal(a: &BenchSealArgs) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&a.sentences).with_context(|| a.sentences.display().to_string())?;
    let lines: Vec<&str> = text.lines().map(str::trim).filter(|l| !l.is_empty()).collect();
    anyhow::ensure!(!lines.is_empty(), "{}: no sentences", a.sentences.display());
    let face = match &a.head {
        Some(path) => Face::import(path).with_context(|| format!("--head {}", path.display()))?,
        None => Face::default_head()?,
    };
    let mns0 = face.geometry.fapu.MNS0;
    let id = |n: &str| -> anyhow::Result<FeaturePointId> { Ok(n.parse()?) };
    let pairs = [
        (id("2.2")?, id("2.3")?),
        (id("2.6")?, id("2.8")?),
        (id("2.7")?, id("2.9")?),
    ];
    let (lower_lip, upper_teeth, upper_outer) = (id("2.3")?, id("9.10")?, id("8.1")?);
    let corners = (id("8.3")?, id("8.4")?);
    let mirrored = [
        (id("2.4")?, id("2.5")?),
        (id("2.6")?, id("2.7")?),
        (id("2.8")?, id("2.9")?),
        (id("8.3")?, id("8.4")?),
        (id("8.5")?, id("8.6")?),
        (id("8.7")?, id("8.8")?),
    ];
    let mw0 = face.geometry.fapu.MW0;
    let neutral_upper_outer_z = face.feature_points.get(&upper_outer).map_or(0.0, |p| p.z);
    let mut reports = Vec::new();
    let mut positions = face.mesh.positions.clone();
    let neutral_pixels = if a.pixels {
        Some(inner_mouth_pixels(&face, &hypoface::FapFrame::new(), &mut positions)?)
    } else {
        None
    };
    for &fps in &a.fps {
        let settings = SpeakSettings {
            synth: SynthOptions {
                rate_wpm: a.rate,
                ..Default::default()
            },
            fps,
            behaviour: true,
            expression: match &a.express {
                Some(e) => hypoface::ExpressionMix::parse(e).context("--express")?,
                None => hypoface::ExpressionMix::NEUTRAL,
            },
        };
        let (mut gaps, mut mids) = (Vec::new(), Vec::new());
        let (mut teeth_mm, mut widths, mut pushed) = (Vec::new(), Vec::new(), 0usize);
        let (mut bilabial_pixels, mut open_pixels) = (Vec::new(), Vec::new());
        let mut asymmetry_mm = Vec::new();
        let mut open_gap = Vec::new();
        for line in &lines {
            let p = Performance::speak(line, &settings, &face.geometry)?;
            // Per frame: the middle gap and the worse midpoint gap (MNS0), the lower lip to the upper teeth (mm), the
            // mouth's width (MW0), the upper lip's push forward (mm), and the lips' left-right asymmetry in the head's
            // own frame (mm: the farthest a lip point is from its partner's mirror image).
            let per_frame: Vec<(f32, f32, f32, f32, f32, f32)> = p
                .stream
                .frames
                .iter()
                .map(|f| {
                    let pose = face.pose(f)?;
                    let pts = face.posed_feature_points(&pose)?;
                    let unturn = pose.face.head_rotation.inverse();
                    let pivot = face.geometry.head_pivot;
                    let in_head = |p: hypoface::Vec3| pivot + unturn * (p - pivot);
                    let at = |n: FeaturePointId| pts.get(&n).copied().unwrap_or(hypoface::Vec3::NAN);
                    let gap = |(u, l): (FeaturePointId, FeaturePointId)| at(u).distance(at(l)) / mns0;
                    Ok((
                        gap(pairs[0]),
                        gap(pairs[1]).max(gap(pairs[2])),
                        at(lower_lip).distance(at(upper_teeth)),
                        at(corners.0).distance(at(corners.1)) / mw0,
                        at(upper_outer).z - neutral_upper_outer_z,
                        mirrored
                            .iter()
                            .map(|&(l, r)| {
                                let (l, r) = (in_head(at(l)), in_head(at(r)));
                                hypoface::Vec3::new(-l.x, l.y, l.z).distance(r)
                            })
                            .fold(0.0, f32::max),
                    ))
                })
                .collect::<anyhow::Result<_>>()?;
            // The word a segment is in.
            // The indices of the frames from `from_ms` to `to_ms`, and those frames' measures.
            let frame_range = |from_ms: f64, to_ms: f64| {
                let first = (from_ms * fps / 1000.0).ceil().max(0.0) as usize;
                let last = ((to_ms * fps / 1000.0).floor().max(0.0) as usize).min(per_frame.len().saturating_sub(1));
                first..=last
            };
            let frames_between =
                |from_ms: f64, to_ms: f64| per_frame.get(frame_range(from_ms, to_ms)).unwrap_or(&[]).iter();
            let word_of = |s: &hypoface::lipsync::PhonemeSpan| {
                s.word
                    .and_then(|w| p.timeline.words.get(w))
                    .map_or(String::new(), |w| w.text.clone())
            };
            for s in p.timeline.phonemes.iter().filter(|s| s.viseme == 2) {
                let d = frames_between(s.start_ms, s.end_ms)
                    .map(|g| g.2)
                    .fold(f32::INFINITY, f32::min);
                if a.verbose && d > 1.0 {
                    eprintln!(
                        "{fps} fps: /{}/ in {:?} ({:.0} ms): the lower lip {d:.1} mm from the upper teeth",
                        s.symbol,
                        word_of(s),
                        s.end_ms - s.start_ms
                    );
                }
                teeth_mm.push(d);
            }
            // The open vowels' widest frame: how symmetric the open mouth is.
            for s in p.timeline.phonemes.iter().filter(|s| s.viseme == 10) {
                if let Some(g) = frames_between(s.start_ms, s.end_ms).max_by(|a, b| a.0.total_cmp(&b.0)) {
                    asymmetry_mm.push(g.5);
                    open_gap.push(g.0);
                }
            }
            for s in p.timeline.phonemes.iter().filter(|s| matches!(s.viseme, 13 | 14)) {
                if let Some(g) = frames_between(s.start_ms, s.end_ms).min_by(|a, b| a.3.total_cmp(&b.3)) {
                    widths.push(g.3);
                    pushed += usize::from(g.4 > 0.0);
                }
            }
            let hold_ms = (1000.0 / fps).max(50.0);
            if a.pixels {
                for s in p.timeline.phonemes.iter().filter(|s| s.viseme == 1) {
                    let mut best = usize::MAX;
                    for k in frame_range(s.start_ms - hold_ms, s.end_ms) {
                        best = best.min(inner_mouth_pixels(&face, &p.stream.frames[k], &mut positions)?);
                        if best == 0 {
                            break;
                        }
                    }
                    if a.verbose && best > 0 {
                        eprintln!(
                            "{fps} fps: /{}/ in {:?} of {line:?}: {best} inner-mouth pixels between the lips",
                            s.symbol,
                            word_of(s)
                        );
                    }
                    bilabial_pixels.push(best);
                }
                // The open vowels' widest frame (the largest 2.2–2.3 gap), where the count must see the inside.
                for s in p.timeline.phonemes.iter().filter(|s| s.viseme == 10) {
                    let widest = frame_range(s.start_ms, s.end_ms)
                        .filter(|&k| k < per_frame.len())
                        .max_by(|&x, &y| per_frame[x].0.total_cmp(&per_frame[y].0));
                    if let Some(k) = widest {
                        open_pixels.push(inner_mouth_pixels(&face, &p.stream.frames[k], &mut positions)? as f64);
                    }
                }
            }
            for s in p.timeline.phonemes.iter().filter(|s| s.viseme == 1) {
                let best = frames_between(s.start_ms - hold_ms, s.end_ms)
                    .map(|g| (g.0, g.1))
                    .min_by(|x, y| x.0.total_cmp(&y.0))
                    .unwrap_or((f32::INFINITY, f32::INFINITY));
                if a.verbose && best.0 > SEAL_MNS0 {
                    eprintln!(
                        "{fps} fps: /{}/ in {:?} ({:.0} ms at {:.0} ms) of {line:?}: gap {:.3} MNS0",
                        s.symbol,
                        word_of(s),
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
            median_gap_mns0: median(&gaps),
            worst_gap_mns0: gaps.iter().copied().fold(0.0, f32::max),
            median_midpoint_gap_mns0: median(&mids),
            worst_midpoint_gap_mns0: mids.iter().copied().fold(0.0, f32::max),
            labiodentals: teeth_mm.len(),
            labiodentals_touching: teeth_mm.iter().filter(|d| **d <= 1.0).count(),
            median_lip_to_teeth_mm: median(&teeth_mm),
            rounded_vowels: widths.len(),
            rounded_narrowed: widths.iter().filter(|w| **w <= 0.9).count(),
            median_rounded_width_mw0: median(&widths),
            rounded_pushed_forward: pushed,
            open_vowels: asymmetry_mm.len(),
            median_open_gap_mns0: median(&open_gap),
            median_open_asymmetry_mm: median(&asymmetry_mm),
            worst_open_asymmetry_mm: asymmetry_mm.iter().copied().fold(0.0, f32::max),
            pixel_sealed: a.pixels.then(|| bilabial_pixels.iter().filter(|n| **n == 0).count()),
            worst_inner_mouth_pixels: a.pixels.then(|| bilabial_pixels.iter().copied().max().unwrap_or(0)),
            neutral_inner_mouth_pixels: neutral_pixels,
            median_open_vowel_inner_mouth_pixels: a.pixels.then(|| crate::median(open_pixels.clone())),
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
            println!(
                "           {}/{} f/v with the lower lip within 1 mm of the upper teeth (median {:.1} mm); {}/{} rounded vowels at ≤ 0.9 MW0 (median {:.2}), {} pushed forward",
                r.labiodentals_touching,
                r.labiodentals,
                r.median_lip_to_teeth_mm,
                r.rounded_narrowed,
                r.rounded_vowels,
                r.median_rounded_width_mw0,
                r.rounded_pushed_forward
            );
            println!(
                "           {} open vowels: open {:.2} MNS0 (median); the lips' left-right asymmetry median {:.3} mm, worst {:.3} mm (head frame)",
                r.open_vowels, r.median_open_gap_mns0, r.median_open_asymmetry_mm, r.worst_open_asymmetry_mm
            );
            if let (Some(sealed), Some(worst), Some(neutral), Some(open)) = (
                r.pixel_sealed,
                r.worst_inner_mouth_pixels,
                r.neutral_inner_mouth_pixels,
                r.median_open_vowel_inner_mouth_pixels,
            ) {
                println!(
                    "           pixels: {sealed}/{} bilabials show no teeth, gums, tongue or mouth cavity between the lips (worst {worst} px); neutral face {neutral} px, open vowels median {open:.0} px",
                    r.bilabials
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
