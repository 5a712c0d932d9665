//! A recording's own timeline from a reference rendition of its transcript: the reference (espeak-ng speaking the
//! transcript, whose phoneme events are exact) and the recording are turned into MFCC features, aligned by dynamic
//! time warping ([`crate::dtw`]), and every phoneme, word and mark of the reference timeline is carried through the
//! warping path onto the recording (aeneas's method). Each boundary is then refined locally where the reference has
//! a sharp change of energy (a stop's closure or burst, a fricative's onset, the start or end of a pause).

use crate::dtw::{WarpPath, frame_distance, warp, warp_with_row_cost};
use crate::features::{FEATURE_RATE, Features, features};
use crate::{LipsyncError, Timeline};

/// The alignment's frame hop, ms.
pub const ALIGN_HOP_MS: f64 = 10.0;
/// A confidence below this means the transcript probably does not match the recording.
pub const LOW_CONFIDENCE: f64 = 0.25;
/// How far a boundary may move in the local refinement, ms.
const REFINE_RADIUS_MS: f64 = 15.0;
/// Half the window of features compared around a boundary in the refinement, ms.
const REFINE_HALF_WINDOW_MS: f64 = 25.0;
/// The refinement's cost of moving a boundary, per ms, relative to the window's mean frame distance.
const REFINE_MOVE_COST: f64 = 0.004;
/// The fine hop of the refinement's energy track, ms.
pub const REFINE_HOP_MS: f64 = 5.0;

/// A recording's timeline and how sure the alignment is of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// The reference timeline carried onto the recording: its phonemes, words and marks at the recording's times,
    /// its duration the recording's.
    pub timeline: Timeline,
    /// 0–1: how much closer the aligned frames are than unrelated frames of the two signals are on average.
    /// Below [`LOW_CONFIDENCE`] the transcript probably does not match.
    pub confidence: f64,
    /// The path's mean frame distance over the reference's speech (not its pauses).
    pub mean_distance: f64,
    /// The mean distance of unrelated frame pairs (the confidence's yardstick).
    pub unrelated_distance: f64,
    /// What looked wrong (a low confidence, a very different length).
    pub warnings: Vec<String>,
}

/// A signal ready to align (mono at [`FEATURE_RATE`]): its features every [`ALIGN_HOP_MS`] and its fine energy
/// track for the boundaries' refinement. Made once per signal: a recording is compared with several renditions.
#[derive(Clone, Debug, PartialEq)]
pub struct AlignSignal {
    /// MFCCs and deltas.
    pub features: Features,
    /// Features every [`REFINE_HOP_MS`], for the boundaries' local refinement.
    pub fine_features: Features,
    /// The signal's duration, ms.
    pub duration_ms: f64,
}

impl AlignSignal {
    /// Analyses `samples` (mono at [`FEATURE_RATE`]).
    pub fn new(samples: &[f32]) -> AlignSignal {
        AlignSignal::coarse(samples).with_fine(samples)
    }

    /// The features every [`ALIGN_HOP_MS`] only, enough for [`coarse_fit`]; [`AlignSignal::with_fine`] adds the
    /// rest before a full alignment (without them the boundaries are not refined).
    pub fn coarse(samples: &[f32]) -> AlignSignal {
        AlignSignal {
            features: features(samples, ALIGN_HOP_MS),
            fine_features: Features {
                hop_ms: REFINE_HOP_MS,
                ..Default::default()
            },
            duration_ms: samples.len() as f64 * 1000.0 / FEATURE_RATE as f64,
        }
    }

    /// Adds the fine features of the same `samples`.
    pub fn with_fine(mut self, samples: &[f32]) -> AlignSignal {
        self.fine_features = features(samples, REFINE_HOP_MS);
        self
    }
}

/// How well a rendition fits a recording, quickly: the confidence of a coarse alignment (frames of 8 hops). For
/// choosing among renditions (voices) before the full alignment.
pub fn coarse_fit(reference: &AlignSignal, recording: &AlignSignal) -> f64 {
    let pool = |f: &Features| -> Features {
        let mut frames = Vec::with_capacity(f.len() / 8 + 1);
        let mut log_energy = Vec::with_capacity(f.len() / 8 + 1);
        for (c, e) in f.frames.chunks(8).zip(f.log_energy.chunks(8)) {
            frames.push(std::array::from_fn(|d| {
                c.iter().map(|r| r[d]).sum::<f32>() / c.len() as f32
            }));
            log_energy.push(e.iter().copied().fold(f32::MIN, f32::max));
        }
        Features {
            hop_ms: f.hop_ms * 8.0,
            frames,
            log_energy,
        }
    };
    let (a, b) = (pool(&reference.features), pool(&recording.features));
    if a.is_empty() || b.is_empty() {
        return 0.0;
    }
    speech_confidence(&a, &b, &warp(&a.frames, &b.frames)).0
}

/// What a reference frame inside a sound (not a pause) adds to each cell of the warping, in units of the
/// features' distance (a matched frame is about 2–3 away, an unrelated one about 5).
const SOUND_STRETCH_COST: f32 = 0.1;

/// Silence added before and after a rendition (ms), so that a recording's own leading and trailing silence has
/// a pause to align with (a rendition may start with its first sound at sample 0).
pub const REFERENCE_PAD_MS: f64 = 100.0;

/// A rendition with [`REFERENCE_PAD_MS`] of silence before and after it: its samples (mono at [`FEATURE_RATE`])
/// and its timeline, shifted, with a pause at each end (the rendition's own pauses there lengthened).
pub fn pad_reference(samples: &[f32], timeline: &Timeline) -> (Vec<f32>, Timeline) {
    let pad = (REFERENCE_PAD_MS * FEATURE_RATE as f64 / 1000.0) as usize;
    let pad_ms = pad as f64 * 1000.0 / FEATURE_RATE as f64;
    let mut x = vec![0f32; pad];
    x.extend_from_slice(samples);
    x.extend(std::iter::repeat_n(0f32, pad));
    let mut tl = timeline.clone();
    for p in &mut tl.phonemes {
        p.start_ms += pad_ms;
        p.end_ms += pad_ms;
    }
    for w in &mut tl.words {
        w.start_ms += pad_ms;
    }
    for m in &mut tl.marks {
        m.time_ms += pad_ms;
    }
    let pause = |start_ms: f64, end_ms: f64| crate::PhonemeSpan {
        symbol: "_".into(),
        ipa: None,
        start_ms,
        end_ms,
        viseme: 0,
        sapi_viseme: Some(0),
        oculus: crate::OCULUS_NAMES[0],
        word: None,
        lips: None,
    };
    match tl.phonemes.first_mut() {
        Some(first) if crate::is_pause(&first.symbol) => first.start_ms = 0.0,
        _ => tl.phonemes.insert(0, pause(0.0, pad_ms)),
    }
    let end = timeline.duration_ms + pad_ms;
    match tl.phonemes.last_mut() {
        Some(last) if crate::is_pause(&last.symbol) => last.end_ms = end + pad_ms,
        _ => tl.phonemes.push(pause(end, end + pad_ms)),
    }
    tl.duration_ms = end + pad_ms;
    (x, tl)
}

/// Aligns `reference_timeline` (whose audio is `reference`, mono at [`FEATURE_RATE`]) onto `recording` (mono at
/// [`FEATURE_RATE`]), the reference padded with silence first ([`pad_reference`]). Both must hold some sound.
pub fn align_recording(
    reference: &[f32],
    reference_timeline: &Timeline,
    recording: &[f32],
) -> Result<Alignment, LipsyncError> {
    if reference.is_empty() || recording.is_empty() {
        return Err(LipsyncError::InvalidArgument(
            "nothing to align: a signal is empty".into(),
        ));
    }
    let (padded, timeline) = pad_reference(reference, reference_timeline);
    align_signals(&AlignSignal::new(&padded), &timeline, &AlignSignal::new(recording))
}

/// The confidence of a path: how much closer its speech frames are than unrelated speech frames of the two
/// signals; with the path's mean distance and the unrelated one.
fn speech_confidence(reference: &Features, recording: &Features, path: &WarpPath) -> (f64, f64, f64) {
    // Speech only: pauses match pauses whatever was said, and a noisy or reverberant recording's pauses are far
    // from the reference's digital silence.
    let (ref_active, rec_active) = (
        active_frames(&reference.log_energy),
        active_frames(&recording.log_energy),
    );
    let speech_cells: Vec<f64> = path
        .cells
        .iter()
        .filter(|&&(i, _)| ref_active[i as usize])
        .map(|&(i, j)| frame_distance(&reference.frames[i as usize], &recording.frames[j as usize]) as f64)
        .collect();
    let path_distance = if speech_cells.is_empty() {
        path.mean_distance
    } else {
        speech_cells.iter().sum::<f64>() / speech_cells.len() as f64
    };
    let unrelated = unrelated_distance(reference, &ref_active, recording, &rec_active);
    let confidence = ((unrelated - path_distance) / unrelated.max(1e-9)).clamp(0.0, 1.0);
    (confidence, path_distance, unrelated)
}

/// Aligns a reference timeline (`reference_timeline`, whose audio `reference` is) onto a recording.
pub fn align_signals(
    reference_signal: &AlignSignal,
    reference_timeline: &Timeline,
    recording_signal: &AlignSignal,
) -> Result<Alignment, LipsyncError> {
    let (reference, recording) = (&reference_signal.features, &recording_signal.features);
    let recording_duration_ms = recording_signal.duration_ms;
    let fine = Some((&reference_signal.fine_features, &recording_signal.fine_features));
    if reference.is_empty() || recording.is_empty() {
        return Err(LipsyncError::InvalidArgument(
            "nothing to align: a signal is empty".into(),
        ));
    }
    if (reference.hop_ms - recording.hop_ms).abs() > 1e-9 {
        return Err(LipsyncError::InvalidArgument(
            "the two signals' features have different hops".into(),
        ));
    }
    // A sound pays a little for every recording frame it takes, a pause nothing (see `warp_with_row_cost`).
    let row_cost: Vec<f32> = (0..reference.len())
        .map(|i| match reference_timeline.span_at(i as f64 * reference.hop_ms) {
            Some(p) if !crate::is_pause(&p.symbol) => SOUND_STRETCH_COST,
            _ => 0.0,
        })
        .collect();
    let path = warp_with_row_cost(&reference.frames, &recording.frames, &row_cost);
    let map = BoundaryMap::new(&path, reference.len(), recording.len(), reference.hop_ms);
    let (confidence, path_distance, unrelated) = speech_confidence(reference, recording, &path);
    let to_rec = |t_ms: f64| map.map(t_ms).clamp(0.0, recording_duration_ms);
    let refine = |t_ms: f64, mapped: f64| -> f64 {
        let Some((fr, fx)) = fine else { return mapped };
        refine_boundary(fr, fx, t_ms, mapped).clamp(0.0, recording_duration_ms)
    };
    let mut tl = reference_timeline.clone();
    let n = tl.phonemes.len();
    let mut starts: Vec<f64> = tl
        .phonemes
        .iter()
        .map(|p| {
            let m = to_rec(p.start_ms);
            refine(p.start_ms, m)
        })
        .collect();
    if let Some(s) = starts.first_mut() {
        *s = 0.0;
    }
    for k in 1..n {
        starts[k] = starts[k].max(starts[k - 1]);
    }
    for (k, p) in tl.phonemes.iter_mut().enumerate() {
        p.start_ms = starts[k];
        p.end_ms = starts
            .get(k + 1)
            .copied()
            .unwrap_or(recording_duration_ms)
            .max(starts[k]);
    }
    // A word keeps its offset from its first phoneme (espeak-ng's word event comes a little before the phoneme).
    let first_phoneme = |tl: &Timeline, wi: usize| tl.phonemes.iter().position(|p| p.word == Some(wi));
    for wi in 0..tl.words.len() {
        let t_ref = reference_timeline.words[wi].start_ms;
        tl.words[wi].start_ms = match first_phoneme(reference_timeline, wi) {
            Some(k) => (tl.phonemes[k].start_ms + t_ref - reference_timeline.phonemes[k].start_ms).max(0.0),
            None => to_rec(t_ref),
        };
    }
    for m in &mut tl.marks {
        m.time_ms = to_rec(m.time_ms);
    }
    tl.duration_ms = recording_duration_ms;
    let mut warnings = Vec::new();
    if confidence < LOW_CONFIDENCE {
        warnings.push(format!(
            "low alignment confidence {confidence:.2} (below {LOW_CONFIDENCE}): the transcript may not match the recording"
        ));
    }
    let ratio = recording_duration_ms / reference_timeline.duration_ms.max(1.0);
    if !(0.33..=3.0).contains(&ratio) {
        warnings.push(format!(
            "the recording is {ratio:.1}× as long as the transcript spoken: the alignment is unreliable"
        ));
    }
    Ok(Alignment {
        timeline: tl,
        confidence,
        mean_distance: path_distance,
        unrelated_distance: unrelated,
        warnings,
    })
}

/// Reference frame boundaries → recording times, through the warping path.
struct BoundaryMap {
    /// For each reference frame boundary b (0 ..= n), the recording's time in ms.
    at: Vec<f64>,
    hop_ms: f64,
}

impl BoundaryMap {
    fn new(path: &WarpPath, n: usize, m: usize, hop_ms: f64) -> BoundaryMap {
        let mut lo = vec![u32::MAX; n];
        let mut hi = vec![0u32; n];
        for &(i, j) in &path.cells {
            lo[i as usize] = lo[i as usize].min(j);
            hi[i as usize] = hi[i as usize].max(j);
        }
        // Boundary b lies between reference frames b-1 and b; on the recording, between the last frame matched to
        // b-1 and the first matched to b. Frame k is centred on k·hop, so the boundary before frame J is at
        // (J - ½)·hop.
        let mut at = Vec::with_capacity(n + 1);
        at.push(0.0);
        for b in 1..n {
            let j = (hi[b - 1] as f64 + 1.0 + lo[b] as f64) * 0.5;
            at.push(((j - 0.5) * hop_ms).max(0.0));
        }
        at.push(m as f64 * hop_ms);
        BoundaryMap { at, hop_ms }
    }

    fn map(&self, t_ms: f64) -> f64 {
        let b = (t_ms / self.hop_ms + 0.5).clamp(0.0, (self.at.len() - 1) as f64);
        let k = (b.floor() as usize).min(self.at.len() - 2);
        let f = b - k as f64;
        self.at[k] * (1.0 - f) + self.at[k + 1] * f
    }
}

/// Frames of speech: log energy within 35 dB (8 natural-log units of power) of the loud frames (95th percentile).
fn active_frames(log_energy: &[f32]) -> Vec<bool> {
    let mut sorted = log_energy.to_vec();
    sorted.sort_by(f32::total_cmp);
    let loud = sorted
        .get(((sorted.len().max(1) - 1) as f64 * 0.95) as usize)
        .copied()
        .unwrap_or(0.0);
    log_energy.iter().map(|&e| e > loud - 8.0).collect()
}

/// The mean distance of speech frame pairs taken far from any alignment (a fixed stride through both signals).
fn unrelated_distance(a: &Features, a_active: &[bool], b: &Features, b_active: &[bool]) -> f64 {
    let ia: Vec<usize> = (0..a.len()).filter(|&i| a_active[i]).collect();
    let ib: Vec<usize> = (0..b.len()).filter(|&j| b_active[j]).collect();
    let (ia, ib) = if ia.is_empty() || ib.is_empty() {
        ((0..a.len()).collect(), (0..b.len()).collect())
    } else {
        (ia, ib)
    };
    let pairs = 4000usize;
    let mut sum = 0f64;
    for k in 0..pairs {
        let i = ia[(k * 7919) % ia.len()];
        let j = ib[(k * 104_729 + ib.len() / 2) % ib.len()];
        sum += frame_distance(&a.frames[i], &b.frames[j]) as f64;
    }
    sum / pairs as f64
}

/// Moves a boundary the path put at `mapped` (recording ms) to where the recording's features around it best
/// match the reference's features around `t_ref` (reference ms): the same ±[`REFINE_HALF_WINDOW_MS`] of spectral
/// change — a closure, a burst, a fricative's onset — compared at every [`REFINE_HOP_MS`] within
/// ±[`REFINE_RADIUS_MS`], with a small cost for moving.
fn refine_boundary(fr: &Features, fx: &Features, t_ref: f64, mapped: f64) -> f64 {
    let hop = fr.hop_ms;
    let half = (REFINE_HALF_WINDOW_MS / hop).round() as isize;
    let radius = (REFINE_RADIUS_MS / hop).round() as isize;
    let kr = (t_ref / hop).round() as isize;
    let kx = (mapped / hop).round() as isize;
    if kr - half < 0 || kr + half >= fr.len() as isize {
        return mapped;
    }
    let cost = |dk: isize| -> Option<f64> {
        let mut sum = 0f64;
        for w in -half..=half {
            let j = kx + dk + w;
            if j < 0 || j >= fx.len() as isize {
                return None;
            }
            sum += frame_distance(&fr.frames[(kr + w) as usize], &fx.frames[j as usize]) as f64;
        }
        Some(sum / (2 * half + 1) as f64)
    };
    let Some(here) = cost(0) else { return mapped };
    let mut best = (here, 0isize);
    for dk in -radius..=radius {
        if let Some(c) = cost(dk) {
            let c = c + here * REFINE_MOVE_COST * (dk.unsigned_abs() as f64 * hop);
            if c < best.0 {
                best = (c, dk);
            }
        }
    }
    // The path's estimate keeps its sub-hop part; the refinement moves it by whole hops.
    mapped + best.1 as f64 * hop
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{OCULUS_NAMES, PhonemeSpan};

    /// A signal of "phonemes": tones (two partials each) and silences, each `ms` long.
    fn signal(segments: &[(f32, f64)]) -> Vec<f32> {
        let rate = FEATURE_RATE as f64;
        let mut x = Vec::new();
        let mut seed = 12_345u32;
        for &(hz, ms) in segments {
            let n = (ms * rate / 1000.0) as usize;
            for i in 0..n {
                let t = i as f64 / rate;
                seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                let noise = (seed >> 9) as f32 / (1u32 << 23) as f32 - 0.5;
                x.push(if hz == 0.0 {
                    0.001 * noise
                } else {
                    (0.3 * (2.0 * std::f64::consts::PI * hz as f64 * t).sin()
                        + 0.15 * (2.0 * std::f64::consts::PI * 2.7 * hz as f64 * t).sin()) as f32
                        + 0.01 * noise
                });
            }
        }
        x
    }

    fn timeline(segments: &[(f32, f64)]) -> Timeline {
        let mut tl = Timeline {
            sample_rate: FEATURE_RATE,
            ..Default::default()
        };
        let mut t = 0.0;
        for (k, &(hz, ms)) in segments.iter().enumerate() {
            tl.phonemes.push(PhonemeSpan {
                symbol: if hz == 0.0 { "_".into() } else { format!("s{k}") },
                ipa: None,
                start_ms: t,
                end_ms: t + ms,
                viseme: 0,
                sapi_viseme: None,
                oculus: OCULUS_NAMES[0],
                word: None,
                lips: None,
            });
            t += ms;
        }
        tl.duration_ms = t;
        tl
    }

    #[test]
    fn boundaries_follow_a_recording_that_is_stretched_unevenly() {
        let tones = [0.0, 300.0, 1200.0, 500.0, 0.0, 2200.0, 700.0, 1600.0, 400.0, 0.0];
        let reference: Vec<(f32, f64)> = tones.iter().map(|&hz| (hz, 120.0)).collect();
        // The recording: each segment its own length (0.6 to 1.9 times), a longer leading silence.
        let factors = [3.0, 0.6, 1.5, 1.0, 1.9, 0.8, 1.2, 0.7, 1.4, 1.0];
        let recording: Vec<(f32, f64)> = tones.iter().zip(factors).map(|(&hz, f)| (hz, 120.0 * f)).collect();
        let a = align_recording(&signal(&reference), &timeline(&reference), &signal(&recording)).unwrap();
        let truth = timeline(&recording);
        assert_eq!(a.timeline.phonemes.len(), truth.phonemes.len());
        for (got, want) in a.timeline.phonemes.iter().zip(&truth.phonemes).skip(1) {
            assert!(
                (got.start_ms - want.start_ms).abs() <= 12.0,
                "{}: {} ms, truth {} ms",
                got.symbol,
                got.start_ms,
                want.start_ms
            );
        }
        assert!((a.timeline.duration_ms - truth.duration_ms).abs() < 1.0);
        assert!(a.confidence > 0.5, "{}", a.confidence);
        assert!(a.warnings.is_empty(), "{:?}", a.warnings);
        // Another "text" (the tones in another order) fits worse.
        let mut shuffled = reference.clone();
        shuffled.reverse();
        shuffled.swap(2, 5);
        let b = align_recording(&signal(&shuffled), &timeline(&shuffled), &signal(&recording)).unwrap();
        assert!(
            b.confidence < a.confidence - 0.2,
            "{} vs {}",
            b.confidence,
            a.confidence
        );
    }

    #[test]
    fn empty_signals_are_an_error() {
        let tl = timeline(&[(300.0, 100.0)]);
        assert!(align_recording(&[], &tl, &signal(&[(300.0, 100.0)])).is_err());
        assert!(align_recording(&signal(&[(300.0, 100.0)]), &tl, &[]).is_err());
    }
}
