//! A recording's own timeline from a reference rendition of its transcript: the reference (espeak-ng speaking the
//! transcript, whose phoneme events are exact) and the recording are turned into MFCC features, aligned by dynamic
//! time warping ([`crate::dtw`]), and every phoneme, word and mark of the reference timeline is carried through the
//! warping path onto the recording (aeneas's method). Each boundary is then refined locally where the reference has
//! a sharp change of energy (a stop's closure or burst, a fricative's onset, the start or end of a pause).

use crate::dtw::{WarpPath, frame_distance, warp};
use crate::features::{FEATURE_RATE, Features, features};
use crate::{LipsyncError, Timeline};

/// The alignment's frame hop, ms.
pub const ALIGN_HOP_MS: f64 = 10.0;
/// A confidence below this means the transcript probably does not match the recording.
pub const LOW_CONFIDENCE: f64 = 0.35;
/// How far a boundary may move in the local refinement, ms.
const REFINE_RADIUS_MS: f64 = 20.0;
/// The fine hop of the refinement's energy track, ms.
const REFINE_HOP_MS: f64 = 2.5;
/// A reference boundary is refined when its log energy changes by at least this across it.
const REFINE_MIN_STEP: f32 = 1.5;

/// A recording's timeline and how sure the alignment is of it.
#[derive(Clone, Debug, PartialEq)]
pub struct Alignment {
    /// The reference timeline carried onto the recording: its phonemes, words and marks at the recording's times,
    /// its duration the recording's.
    pub timeline: Timeline,
    /// 0–1: how much closer the aligned frames are than unrelated frames of the two signals are on average.
    /// Below [`LOW_CONFIDENCE`] the transcript probably does not match.
    pub confidence: f64,
    /// The path's mean frame distance.
    pub mean_distance: f64,
    /// The mean distance of unrelated frame pairs (the confidence's yardstick).
    pub unrelated_distance: f64,
    /// What looked wrong (a low confidence, a very different length).
    pub warnings: Vec<String>,
}

/// Aligns `reference_timeline` (whose audio is `reference`, mono at [`FEATURE_RATE`]) onto `recording` (mono at
/// [`FEATURE_RATE`]). Both must hold some sound.
pub fn align_recording(
    reference: &[f32],
    reference_timeline: &Timeline,
    recording: &[f32],
) -> Result<Alignment, LipsyncError> {
    let fr = features(reference, ALIGN_HOP_MS);
    let fx = features(recording, ALIGN_HOP_MS);
    let fine_ref = energy_track(reference, REFINE_HOP_MS);
    let fine_rec = energy_track(recording, REFINE_HOP_MS);
    let duration_ms = recording.len() as f64 * 1000.0 / FEATURE_RATE as f64;
    align_features(&fr, reference_timeline, &fx, duration_ms, Some((&fine_ref, &fine_rec)))
}

/// Aligns by features already computed (`reference` of the reference timeline's audio, `recording` of a recording
/// `recording_duration_ms` long). `fine`, when given, holds both signals' log energy every [`REFINE_HOP_MS`] for
/// the local refinement of the boundaries.
pub fn align_features(
    reference: &Features,
    reference_timeline: &Timeline,
    recording: &Features,
    recording_duration_ms: f64,
    fine: Option<(&[f32], &[f32])>,
) -> Result<Alignment, LipsyncError> {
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
    let path = warp(&reference.frames, &recording.frames);
    let map = BoundaryMap::new(&path, reference.len(), recording.len(), reference.hop_ms);
    let unrelated = unrelated_distance(reference, recording);
    let confidence = ((unrelated - path.mean_distance) / unrelated.max(1e-9)).clamp(0.0, 1.0);
    let to_rec = |t_ms: f64| map.map(t_ms).clamp(0.0, recording_duration_ms);
    let refine = |t_ms: f64, mapped: f64| -> f64 {
        let Some((er, ex)) = fine else { return mapped };
        refine_boundary(er, ex, t_ms, mapped).clamp(0.0, recording_duration_ms)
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
    for w in &mut tl.words {
        // A word starts with its first phoneme.
        w.start_ms = to_rec(w.start_ms);
    }
    let word_starts: Vec<Option<f64>> = (0..tl.words.len())
        .map(|wi| tl.phonemes.iter().find(|p| p.word == Some(wi)).map(|p| p.start_ms))
        .collect();
    for (w, s) in tl.words.iter_mut().zip(word_starts) {
        if let Some(s) = s {
            w.start_ms = s;
        }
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
        mean_distance: path.mean_distance,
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

/// The mean distance of frame pairs taken far from any alignment (a fixed stride through both signals).
fn unrelated_distance(a: &Features, b: &Features) -> f64 {
    let pairs = 4000usize;
    let mut sum = 0f64;
    for k in 0..pairs {
        let i = (k * 7919) % a.len();
        let j = (k * 104_729 + b.len() / 2) % b.len();
        sum += frame_distance(&a.frames[i], &b.frames[j]) as f64;
    }
    sum / pairs as f64
}

/// Log energy every `hop_ms` over a 5 ms window (for the refinement: fine enough to find a burst).
pub fn energy_track(samples: &[f32], hop_ms: f64) -> Vec<f32> {
    let hop = ((hop_ms * FEATURE_RATE as f64 / 1000.0).round() as usize).max(1);
    let half = (0.0025 * FEATURE_RATE as f64) as isize;
    (0..samples.len().div_ceil(hop))
        .map(|k| {
            let c = (k * hop) as isize;
            let lo = (c - half).max(0) as usize;
            let hi = ((c + half) as usize).min(samples.len());
            let n = (hi - lo).max(1) as f64;
            let e: f64 = samples[lo..hi].iter().map(|&x| (x as f64).powi(2)).sum::<f64>() / n;
            (e.max(1e-10)).ln() as f32
        })
        .collect()
}

/// Moves a boundary the path put at `mapped` (recording ms) to the recording's sharpest energy change of the same
/// sign within [`REFINE_RADIUS_MS`], when the reference changes sharply at `t_ref` (reference ms).
fn refine_boundary(er: &[f32], ex: &[f32], t_ref: f64, mapped: f64) -> f64 {
    let step = |e: &[f32], t: f64| -> Option<f32> {
        let k = (t / REFINE_HOP_MS).round() as isize;
        let d = (5.0 / REFINE_HOP_MS) as isize;
        let get = |i: isize| e.get(i.max(0) as usize).copied();
        Some(get(k + d)? - get(k - d)?)
    };
    let Some(ref_step) = step(er, t_ref) else { return mapped };
    if ref_step.abs() < REFINE_MIN_STEP {
        return mapped;
    }
    let r = (REFINE_RADIUS_MS / REFINE_HOP_MS) as isize;
    let centre = (mapped / REFINE_HOP_MS).round() as isize;
    let mut best = (0f32, mapped);
    for dk in -r..=r {
        let t = (centre + dk) as f64 * REFINE_HOP_MS;
        let Some(s) = step(ex, t) else { continue };
        // Same direction as the reference's change; nearer the path's estimate wins ties.
        let score = s * ref_step.signum() - 0.01 * dk.unsigned_abs() as f32;
        if score > best.0 {
            best = (score, t);
        }
    }
    best.1
}
