//! The rough mode: a timeline from a recording alone, without a transcript. Every 10 ms the audio's loudness
//! decides how far the mouth opens, its spectrum whether it rounds (energy low, under 1 kHz: back rounded vowels)
//! or hisses (energy over 4 kHz: a sibilant), and a silence that ends in a sudden burst is drawn as a closure.
//! Visemes only, no phonemes: the symbols say so (`rough:aa` …), and the result goes through the same
//! coarticulation as any timeline.

use rustfft::{FftPlanner, num_complex::Complex};

use crate::features::FEATURE_RATE;
use crate::{LipsyncError, OCULUS_NAMES, PhonemeSpan, Timeline};

/// Every symbol of a rough timeline starts with this.
pub const ROUGH_PREFIX: &str = "rough:";

const HOP_MS: f64 = 10.0;
const WINDOW_MS: f64 = 20.0;
/// A silence this long (ms) or longer that ends in a burst is drawn as a closure over its last [`CLOSURE_MS`].
const CLOSURE_MIN_MS: f64 = 30.0;
const CLOSURE_MAX_MS: f64 = 250.0;
const CLOSURE_MS: f64 = 60.0;

/// The timeline of a recording (mono at [`FEATURE_RATE`]) from its sound alone.
pub fn rough_timeline(samples: &[f32]) -> Result<Timeline, LipsyncError> {
    if samples.is_empty() {
        return Err(LipsyncError::InvalidArgument("the recording is empty".into()));
    }
    let rate = FEATURE_RATE as f64;
    let hop = (HOP_MS * rate / 1000.0) as usize;
    let window = (WINDOW_MS * rate / 1000.0) as usize;
    let n_fft = window.next_power_of_two();
    let fft = FftPlanner::<f32>::new().plan_fft_forward(n_fft);
    let bin_hz = rate / n_fft as f64;
    let band = |lo: f64, hi: f64| ((lo / bin_hz) as usize, ((hi / bin_hz) as usize).min(n_fft / 2));
    let (low, mid, high) = (band(100.0, 1000.0), band(1000.0, 4000.0), band(4000.0, 8000.0));
    let n = samples.len().div_ceil(hop);
    // (log energy, share of the energy under 1 kHz, share over 4 kHz)
    let mut frames = Vec::with_capacity(n);
    let mut buf = vec![Complex::new(0f32, 0f32); n_fft];
    for k in 0..n {
        let start = k * hop;
        for (i, b) in buf.iter_mut().enumerate() {
            let x = if i < window {
                samples.get(start + i).copied().unwrap_or(0.0)
            } else {
                0.0
            };
            let w = 0.5 - 0.5 * (2.0 * std::f32::consts::PI * i as f32 / window as f32).cos();
            *b = Complex::new(x * if i < window { w } else { 0.0 }, 0.0);
        }
        fft.process(&mut buf);
        let e = |(lo, hi): (usize, usize)| -> f64 { buf[lo..hi].iter().map(|c| c.norm_sqr() as f64).sum() };
        let (el, em, eh) = (e(low), e(mid), e(high));
        let total = (el + em + eh).max(1e-12);
        frames.push(((total.ln()) as f32, (el / total) as f32, (eh / total) as f32));
    }
    let mut sorted: Vec<f32> = frames.iter().map(|f| f.0).collect();
    sorted.sort_by(f32::total_cmp);
    let pct = |p: f64| sorted[((sorted.len() - 1) as f64 * p) as usize];
    let (floor, peak) = (pct(0.1), pct(0.95));
    // Speech is at least 8 (natural-log units, ~35 dB) above nothing; a file of one level is all silence.
    let range = (peak - floor).max(1e-6);
    let silent_below = floor + (0.25 * range).max(1.0);
    let visemes: Vec<u8> = frames
        .iter()
        .map(|&(e, lo, hi)| {
            if e < silent_below || range < 2.0 {
                return 0;
            }
            let level = ((e - silent_below) / (peak - silent_below).max(1e-6)).clamp(0.0, 1.0);
            if hi > 0.45 {
                7
            } else if level > 0.7 {
                if lo > 0.8 { 13 } else { 10 }
            } else if level > 0.35 {
                if lo > 0.85 { 13 } else { 11 }
            } else if lo > 0.85 {
                14
            } else {
                12
            }
        })
        .collect();
    let mut visemes = visemes;
    // Closures: a silence of 30–250 ms that ends where the energy jumps.
    let mut k = 0;
    while k < n {
        if visemes[k] != 0 {
            k += 1;
            continue;
        }
        let s = k;
        while k < n && visemes[k] == 0 {
            k += 1;
        }
        let len_ms = (k - s) as f64 * HOP_MS;
        if k < n && (CLOSURE_MIN_MS..=CLOSURE_MAX_MS).contains(&len_ms) && frames[k].0 - frames[k - 1].0 > 2.0 {
            let c = ((CLOSURE_MS / HOP_MS) as usize).min(k - s);
            for v in &mut visemes[k - c..k] {
                *v = 1;
            }
        }
    }
    let duration_ms = samples.len() as f64 * 1000.0 / rate;
    let mut tl = Timeline {
        sample_rate: FEATURE_RATE,
        duration_ms,
        ..Default::default()
    };
    let mut k = 0;
    while k < n {
        let v = visemes[k];
        let s = k;
        while k < n && visemes[k] == v {
            k += 1;
        }
        let name = OCULUS_NAMES[v as usize];
        tl.phonemes.push(PhonemeSpan {
            symbol: if v == 0 {
                "_".into()
            } else {
                format!("{ROUGH_PREFIX}{name}")
            },
            ipa: None,
            start_ms: s as f64 * HOP_MS,
            end_ms: (k as f64 * HOP_MS).min(duration_ms),
            viseme: v,
            sapi_viseme: None,
            oculus: name,
            word: None,
            lips: None,
        });
    }
    Ok(tl)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loud_opens_silence_closes_and_a_burst_after_silence_is_a_closure() {
        let rate = FEATURE_RATE as usize;
        let tone = |ms: usize, amp: f32| -> Vec<f32> {
            (0..ms * rate / 1000)
                .map(|i| {
                    amp * (2.0 * std::f32::consts::PI * 600.0 * i as f32 / rate as f32).sin()
                        + 0.5 * amp * (2.0 * std::f32::consts::PI * 1700.0 * i as f32 / rate as f32).sin()
                })
                .collect()
        };
        let mut x = vec![0f32; rate / 5];
        x.extend(tone(300, 0.5));
        x.extend(vec![0f32; rate / 10]);
        x.extend(tone(300, 0.5));
        x.extend(vec![0f32; rate / 5]);
        let tl = rough_timeline(&x).unwrap();
        let at = |ms: f64| tl.span_at(ms).unwrap().viseme;
        assert_eq!(at(100.0), 0);
        assert_eq!(at(350.0), 10);
        assert_eq!(at(580.0), 1, "{:?}", tl.phonemes);
        assert_eq!(at(750.0), 10);
        assert!(
            tl.phonemes
                .iter()
                .all(|p| p.viseme == 0 || p.symbol.starts_with(ROUGH_PREFIX))
        );
        assert!((tl.duration_ms - 1100.0).abs() < 1e-9);
        // Silence alone is silence.
        assert!(
            rough_timeline(&vec![0f32; rate])
                .unwrap()
                .phonemes
                .iter()
                .all(|p| p.viseme == 0)
        );
        assert!(rough_timeline(&[]).is_err());
    }
}
