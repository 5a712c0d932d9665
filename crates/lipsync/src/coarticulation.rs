//! Coarticulation beyond the paper: Cohen–Massaro dominance blending of the eight lip-shape parameters per
//! articulator (lips, jaw, tongue), then hard constraints for bilabials and labiodentals.
//!
//! F(t) = Σₛ Dₛ(t)·Tₛ / Σₛ Dₛ(t), Dₛ(τ) = α·exp(−θ·|τ|^c), τ = t − centreₛ in seconds, θ for anticipation before the
//! centre and carry-over after it (Cohen & Massaro 1993).

use serde::{Deserialize, Serialize};

use crate::{LipShape, LipTable, LipsyncError, Timeline};

/// Dominance parameters of one segment class for one articulator.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dominance {
    /// Magnitude α.
    pub alpha: f64,
    /// Rate before the centre (1/s).
    pub theta_anticipation: f64,
    /// Rate after the centre (1/s).
    pub theta_carryover: f64,
    /// Shape exponent c (1 = Laplacian).
    pub c: f64,
}

/// Per segment class.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArticulatorParams {
    /// Vowels (visemes 10–14).
    pub vowel: Dominance,
    /// Consonants.
    pub consonant: Dominance,
    /// Pauses (viseme 0).
    pub pause: Dominance,
    /// Rounded vowels (visemes 13 oh, 14 ou), where given: lip rounding is strong and spreads to its neighbours
    /// (anticipatory rounding), so the lips get more of a rounded vowel than of another. Without it, `vowel`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rounded_vowel: Option<Dominance>,
}

/// The three articulators.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Articulators {
    /// mouth_height, mouth_width, mouth_upturn, lip_tension.
    pub lips: ArticulatorParams,
    /// jaw_open, teeth_upper_visible, teeth_lower_visible.
    pub jaw: ArticulatorParams,
    /// tongue_posn.
    pub tongue: ArticulatorParams,
}

/// Coarticulation parameters (`data/coarticulation.json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoarticulationParams {
    /// Free text.
    #[serde(default)]
    pub about: String,
    /// Segments on each side that influence a frame.
    pub window_segments: usize,
    /// Dominance functions.
    pub articulators: Articulators,
    /// The middle fraction of a bilabial segment over which the lips are fully closed.
    pub bilabial_closure_fraction: f64,
    /// The shortest seal a bilabial is shown with, ms, ending at its release (the segment's end); at least one frame
    /// period too, so every p, b and m is sealed on at least one frame at any frame rate. The time is borrowed from
    /// the segment before, not taken from the audio.
    #[serde(default = "default_bilabial_min_hold_ms")]
    pub bilabial_min_hold_ms: f64,
    /// How long the lips take to close before the seal and to part after the release, ms (raised cosine).
    #[serde(default = "default_bilabial_ramp_ms")]
    pub bilabial_ramp_ms: f64,
    /// How far a sealed bilabial brings jaw_open to its own table value (0 = the blended jaw, 1 = the bilabial's),
    /// so the jaw's turn does not pull the lower lip back from the upper one. Sealed lips hide the teeth.
    #[serde(default = "default_bilabial_jaw_follow")]
    pub bilabial_jaw_follow: f64,
    /// Upper-teeth visibility forced at a labiodental's centre.
    pub labiodental_teeth_upper: u8,
    /// Mouth height at a labiodental's centre (lower lip at the upper teeth).
    pub labiodental_mouth_height: u8,
    /// Scale jaw_open by the synthesized audio's RMS envelope (0 = off).
    pub audio_jaw_gain: f64,
}

fn default_bilabial_min_hold_ms() -> f64 {
    50.0
}

fn default_bilabial_ramp_ms() -> f64 {
    40.0
}

fn default_bilabial_jaw_follow() -> f64 {
    0.9
}

impl CoarticulationParams {
    /// The parameters shipped in `data/coarticulation.json`.
    pub fn builtin() -> Self {
        match Self::from_json(include_str!("../data/coarticulation.json")) {
            Ok(p) => p,
            Err(e) => {
                unreachable!("built-in coarticulation parameters are checked by the tests: {e}")
            }
        }
    }

    /// Reads parameters from JSON.
    pub fn from_json(text: &str) -> Result<Self, LipsyncError> {
        serde_json::from_str(text).map_err(|e| LipsyncError::Data {
            what: "coarticulation parameters".into(),
            line: e.line(),
            message: e.to_string(),
        })
    }
}

/// Lip-shape tracks sampled at a fixed rate.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LipTracks {
    /// Frames per second.
    pub fps: f64,
    /// One shape per frame; frame k is at k/fps seconds.
    pub frames: Vec<LipShape>,
}

struct Segment {
    centre_s: f64,
    start_s: f64,
    end_s: f64,
    target: [f64; 8],
    class: usize,
    viseme: u8,
}

const LIPS: [usize; 4] = [0, 1, 2, 7];
const JAW: [usize; 3] = [3, 4, 5];
const TONGUE: [usize; 1] = [6];

fn dominance(d: &Dominance, tau_s: f64) -> f64 {
    let theta = if tau_s < 0.0 {
        d.theta_anticipation
    } else {
        d.theta_carryover
    };
    d.alpha * (-theta * tau_s.abs().powf(d.c)).exp()
}

fn class_params(a: &ArticulatorParams, class: usize) -> &Dominance {
    match class {
        3 => a.rounded_vowel.as_ref().unwrap_or(&a.vowel),
        0 => &a.pause,
        1 => &a.vowel,
        _ => &a.consonant,
    }
}

/// Samples coarticulated lip-shape tracks over `timeline` at `fps`. `audio` (samples at the timeline's sample
/// rate) feeds the optional RMS jaw scaling.
pub fn coarticulate(
    timeline: &Timeline,
    table: &LipTable,
    params: &CoarticulationParams,
    fps: f64,
    audio: Option<&[i16]>,
) -> Result<LipTracks, LipsyncError> {
    if !(fps.is_finite() && fps > 0.0 && fps <= 1000.0) {
        return Err(LipsyncError::InvalidArgument(format!("fps {fps} is not in (0, 1000]")));
    }
    let segs: Vec<Segment> = timeline
        .phonemes
        .iter()
        .map(|p| {
            let shape = p.lips.unwrap_or_else(|| table.shape(p.viseme));
            Segment {
                centre_s: (p.start_ms + p.end_ms) * 0.5e-3,
                start_s: p.start_ms * 1e-3,
                end_s: p.end_ms * 1e-3,
                target: shape.to_array().map(f64::from),
                class: match p.viseme {
                    0 => 0,
                    13 | 14 => 3,
                    10..=12 => 1,
                    _ => 2,
                },
                viseme: p.viseme,
            }
        })
        .collect();
    let n_frames = ((timeline.duration_ms * 1e-3 * fps).ceil() as usize).saturating_add(1);
    let mut frames = Vec::with_capacity(n_frames.min(10_000_000));
    let w = params.window_segments.max(1);
    let rms = audio
        .filter(|_| params.audio_jaw_gain > 0.0)
        .map(|a| rms_envelope(a, timeline.sample_rate, fps));
    let mean_rms = rms
        .as_ref()
        .map(|r| r.iter().sum::<f64>() / r.len().max(1) as f64)
        .unwrap_or(0.0);
    for k in 0..n_frames {
        let t = k as f64 / fps;
        if segs.is_empty() {
            frames.push(LipShape::NEUTRAL);
            continue;
        }
        let i = segs.partition_point(|s| s.end_s <= t).min(segs.len() - 1);
        let lo = i.saturating_sub(w);
        let hi = (i + w + 1).min(segs.len());
        let mut out = [0.0f64; 8];
        for (art, idx) in [
            (&params.articulators.lips, &LIPS[..]),
            (&params.articulators.jaw, &JAW[..]),
            (&params.articulators.tongue, &TONGUE[..]),
        ] {
            let (mut num, mut den) = ([0.0f64; 8], 0.0f64);
            for s in &segs[lo..hi] {
                let d = dominance(class_params(art, s.class), t - s.centre_s);
                den += d;
                for &j in idx {
                    num[j] += d * s.target[j];
                }
            }
            for &j in idx {
                out[j] = if den > 0.0 { num[j] / den } else { segs[i].target[j] };
            }
        }
        // Hard constraints. Labiodentals: 1 over the middle fraction of the segment (one frame period at least), a
        // raised-cosine ramp to its edges. Bilabials: sealed from the hold's start to the release, with raised-cosine
        // ramps either side.
        let hold_s = (params.bilabial_min_hold_ms * 1e-3).max(1.0001 / fps);
        let ramp_s = (params.bilabial_ramp_ms * 1e-3).max(1e-6);
        for (k_seg, s) in segs[lo..hi].iter().enumerate() {
            if s.viseme != 1 && s.viseme != 2 {
                continue;
            }
            let half = (s.end_s - s.start_s) * 0.5;
            if half <= 0.0 {
                continue;
            }
            let core = half * params.bilabial_closure_fraction.clamp(0.0, 1.0);
            let raised = |x: f64| 0.5 * (1.0 + (std::f64::consts::PI * x.clamp(0.0, 1.0)).cos());
            let wgt = if s.viseme == 1 {
                let seal_end = s.end_s;
                let mut seal_start = (s.centre_s - core).min(seal_end - hold_s);
                // A bilabial right after another (the m-p of "bumped") seals from where that one's seal ends.
                if let Some(prev) = (lo + k_seg).checked_sub(1).map(|j| &segs[j])
                    && prev.viseme == 1
                {
                    seal_start = seal_start.min(prev.end_s);
                }
                if t < seal_start {
                    raised((seal_start - t) / ramp_s)
                } else if t <= seal_end {
                    1.0
                } else {
                    raised((t - seal_end) / ramp_s)
                }
            } else {
                // At least one frame period of full contact about the centre, so a short f or v reaches the teeth
                // on a frame at any frame rate; the ramp takes at least half a bilabial ramp.
                let core = core.max(0.5001 / fps);
                let ramp = (half - core).max(0.5 * ramp_s);
                let d = (t - s.centre_s).abs();
                if d <= core { 1.0 } else { raised((d - core) / ramp) }
            };
            if wgt <= 0.0 {
                continue;
            }
            if s.viseme == 1 {
                out[0] *= 1.0 - wgt;
                let follow = wgt * params.bilabial_jaw_follow.clamp(0.0, 1.0);
                out[3] += (s.target[3] - out[3]) * follow;
                out[4] *= 1.0 - wgt;
                out[5] *= 1.0 - wgt;
            } else {
                let h = f64::from(params.labiodental_mouth_height);
                out[0] += (h - out[0]) * wgt;
                out[4] = out[4].max(f64::from(params.labiodental_teeth_upper) * wgt);
            }
        }
        if let Some(r) = &rms
            && mean_rms > 0.0
        {
            let e = r.get(k).copied().unwrap_or(0.0) / mean_rms;
            out[3] *= (1.0 + params.audio_jaw_gain * (e - 1.0)).clamp(0.25, 2.0);
        }
        frames.push(LipShape::from_array(out.map(|v| v.round().clamp(0.0, 255.0) as u8)));
    }
    Ok(LipTracks { fps, frames })
}

fn rms_envelope(audio: &[i16], sample_rate: u32, fps: f64) -> Vec<f64> {
    if sample_rate == 0 {
        return Vec::new();
    }
    let hop = (sample_rate as f64 / fps).max(1.0);
    let n = (audio.len() as f64 / hop).ceil() as usize + 1;
    (0..n)
        .map(|k| {
            let c = (k as f64 * hop) as usize;
            let a = c.saturating_sub(hop as usize);
            let b = (c + hop as usize).min(audio.len());
            let s = audio.get(a..b).unwrap_or(&[]);
            (s.iter().map(|&x| (x as f64).powi(2)).sum::<f64>() / s.len().max(1) as f64).sqrt()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::PhonemeSpan;

    fn span(symbol: &str, viseme: u8, a: f64, b: f64) -> PhonemeSpan {
        PhonemeSpan {
            ipa: None,
            symbol: symbol.into(),
            start_ms: a,
            end_ms: b,
            viseme,
            sapi_viseme: None,
            oculus: crate::OCULUS_NAMES[viseme as usize],
            word: None,
            lips: None,
        }
    }

    #[test]
    fn bilabials_close_fully_between_open_vowels() {
        let tl = Timeline {
            sample_rate: 22050,
            duration_ms: 400.0,
            phonemes: vec![
                span("A:", 10, 0.0, 150.0),
                span("m", 1, 150.0, 230.0),
                span("A:", 10, 230.0, 400.0),
            ],
            ..Default::default()
        };
        let tr = coarticulate(
            &tl,
            &LipTable::builtin(),
            &CoarticulationParams::builtin(),
            1000.0,
            None,
        )
        .unwrap();
        assert_eq!(tr.frames[190].mouth_height, 0);
        assert!(tr.frames[75].mouth_height > 150);
        // Sealed, the jaw is drawn towards the m's own (12) but not past it, and the teeth are hidden.
        let m = tr.frames[200];
        assert!((12..60).contains(&m.jaw_open), "{m:?}");
        assert_eq!(
            (m.mouth_height, m.teeth_upper_visible, m.teeth_lower_visible),
            (0, 0, 0)
        );
        // Sealed up to the release (230 ms), parting over the ramp after it.
        assert_eq!(tr.frames[230].mouth_height, 0);
        assert!(tr.frames[250].mouth_height > 0);
        assert!(tr.frames[300].mouth_height > 150);
        assert_eq!(tr.frames.len(), 401);
    }

    #[test]
    fn a_short_stop_is_sealed_on_a_frame_at_every_frame_rate() {
        // "bring": a 20 ms /b/ between a pause and an /r/, at 24 to 120 fps and at every phase of the frame grid.
        for fps in [24.0, 25.0, 30.0, 50.0, 60.0, 120.0] {
            for shift in 0..8 {
                let t0 = 300.0 + shift as f64 * 5.3;
                let tl = Timeline {
                    sample_rate: 22050,
                    duration_ms: t0 + 400.0,
                    phonemes: vec![
                        span("A:", 10, 0.0, t0),
                        span("b", 1, t0, t0 + 20.0),
                        span("r", 9, t0 + 20.0, t0 + 100.0),
                        span("I", 12, t0 + 100.0, t0 + 400.0),
                    ],
                    ..Default::default()
                };
                let p = CoarticulationParams::builtin();
                let tr = coarticulate(&tl, &LipTable::builtin(), &p, fps, None).unwrap();
                let hold = p.bilabial_min_hold_ms.max(1000.0 / fps);
                let sealed: Vec<f64> = (0..tr.frames.len())
                    .filter(|&k| tr.frames[k].mouth_height == 0)
                    .map(|k| k as f64 * 1000.0 / fps)
                    .filter(|&t| t > t0 - 200.0 && t < t0 + 200.0)
                    .collect();
                let release = t0 + 20.0;
                assert!(
                    sealed
                        .iter()
                        .any(|&t| t >= release - hold - 1e-6 && t <= release + 1e-6),
                    "{fps} fps, /b/ at {t0} ms: no sealed frame in the hold before the release: {sealed:?}"
                );
                // Not sealed after the release, but for the first instants of the ramp that round to closed.
                let rounding_ms = 0.05 * p.bilabial_ramp_ms;
                assert!(
                    sealed.iter().all(|&t| t <= release + rounding_ms),
                    "{fps} fps, /b/ at {t0} ms: {sealed:?}"
                );
            }
        }
    }

    #[test]
    fn params_load_and_bad_fps_is_an_error() {
        let p = CoarticulationParams::builtin();
        assert_eq!(p.window_segments, 3);
        let tl = Timeline::default();
        assert!(coarticulate(&tl, &LipTable::builtin(), &p, 0.0, None).is_err());
        assert!(coarticulate(&tl, &LipTable::builtin(), &p, f64::NAN, None).is_err());
        assert!(CoarticulationParams::from_json("{}").is_err());
    }
}
