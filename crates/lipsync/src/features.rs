//! Speech features for alignment: MFCCs (mel-frequency cepstral coefficients) with their deltas, per frame of a
//! fixed hop, normalised per recording (cepstral mean and variance normalisation), plus each frame's log energy.
//!
//! The recipe is the usual one (Davis & Mermelstein 1980; HTK's defaults): pre-emphasis 0.97, a 25 ms Hamming
//! window, a 26-band mel filter bank from 100 Hz to 7.6 kHz on the power spectrum, log, DCT-II to 13 coefficients,
//! c0 replaced by log energy, deltas over ±2 frames.

use realfft::RealFftPlanner;

/// The rate features are computed at (Hz); audio of any other rate is resampled first ([`crate::resample_mono`]).
pub const FEATURE_RATE: u32 = 16_000;
/// Cepstral coefficients per frame (c0 … c12, c0 being log energy).
pub const N_CEPSTRA: usize = 13;
/// Values per frame: the cepstra and their deltas.
pub const FEATURE_DIM: usize = 2 * N_CEPSTRA;

const N_MEL: usize = 26;
const WINDOW_MS: f64 = 25.0;
const F_MIN_HZ: f64 = 100.0;
const F_MAX_HZ: f64 = 7600.0;
const PRE_EMPHASIS: f32 = 0.97;

/// Features of one signal at a fixed hop.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Features {
    /// Hop between frames, ms. Frame `k` is centred on `k * hop_ms`.
    pub hop_ms: f64,
    /// Normalised cepstra and deltas, one row per frame.
    pub frames: Vec<[f32; FEATURE_DIM]>,
    /// Each frame's log energy (natural log of the mean squared sample, floored), before normalisation.
    pub log_energy: Vec<f32>,
}

impl Features {
    /// Number of frames.
    pub fn len(&self) -> usize {
        self.frames.len()
    }

    /// Whether there are no frames.
    pub fn is_empty(&self) -> bool {
        self.frames.is_empty()
    }
}

fn mel(hz: f64) -> f64 {
    1127.0 * (1.0 + hz / 700.0).ln()
}

fn mel_to_hz(m: f64) -> f64 {
    700.0 * ((m / 1127.0).exp() - 1.0)
}

/// Computes the features of `samples` (mono, at [`FEATURE_RATE`], full scale ±1) with frames every `hop_ms`.
pub fn features(samples: &[f32], hop_ms: f64) -> Features {
    let rate = FEATURE_RATE as f64;
    let hop = (hop_ms * rate / 1000.0).round().max(1.0) as usize;
    let window = (WINDOW_MS * rate / 1000.0).round() as usize;
    let n_fft = window.next_power_of_two();
    let n_frames = samples.len().div_ceil(hop);
    let hamming: Vec<f32> = (0..window)
        .map(|i| (0.54 - 0.46 * (2.0 * std::f64::consts::PI * i as f64 / (window - 1) as f64).cos()) as f32)
        .collect();
    // Triangular mel filters over the FFT bins.
    let bins = n_fft / 2 + 1;
    let (m0, m1) = (mel(F_MIN_HZ), mel(F_MAX_HZ));
    let edges: Vec<f64> = (0..N_MEL + 2)
        .map(|k| mel_to_hz(m0 + (m1 - m0) * k as f64 / (N_MEL + 1) as f64) * n_fft as f64 / rate)
        .collect();
    let filters: Vec<Vec<(usize, f32)>> = (0..N_MEL)
        .map(|m| {
            let (lo, mid, hi) = (edges[m], edges[m + 1], edges[m + 2]);
            (lo.floor() as usize..=(hi.ceil() as usize).min(bins - 1))
                .filter_map(|b| {
                    let f = b as f64;
                    let w = if f < mid {
                        (f - lo) / (mid - lo)
                    } else {
                        (hi - f) / (hi - mid)
                    };
                    (w > 0.0).then_some((b, w as f32))
                })
                .collect()
        })
        .collect();
    let dct: Vec<[f32; N_MEL]> = (0..N_CEPSTRA)
        .map(|k| {
            let mut row = [0f32; N_MEL];
            for (m, r) in row.iter_mut().enumerate() {
                *r = ((std::f64::consts::PI * k as f64 * (m as f64 + 0.5) / N_MEL as f64).cos()
                    * (2.0 / N_MEL as f64).sqrt()) as f32;
            }
            row
        })
        .collect();
    let fft = RealFftPlanner::<f32>::new().plan_fft_forward(n_fft);
    let mut input = fft.make_input_vec();
    let mut spectrum = fft.make_output_vec();
    let mut scratch = fft.make_scratch_vec();
    let mut cepstra = Vec::with_capacity(n_frames);
    let mut log_energy = Vec::with_capacity(n_frames);
    // The signal with half a window of zeros before and a window after, and its pre-emphasised copy: frame k is
    // the window starting at k·hop in these.
    let lead = window / 2;
    let mut padded = vec![0f32; lead + samples.len() + window];
    padded[lead..lead + samples.len()].copy_from_slice(samples);
    let emphasised: Vec<f32> = (0..padded.len())
        .map(|i| padded[i] - if i > 0 { PRE_EMPHASIS * padded[i - 1] } else { 0.0 })
        .collect();
    for k in 0..n_frames {
        let start = k * hop;
        let raw = &padded[start..start + window];
        let energy: f64 = raw.iter().map(|&x| (x as f64) * (x as f64)).sum();
        for ((slot, &x), &w) in input.iter_mut().zip(&emphasised[start..start + window]).zip(&hamming) {
            *slot = x * w;
        }
        input[window..].fill(0.0);
        // The lengths come from the plan itself, so the transform cannot fail.
        if fft
            .process_with_scratch(&mut input, &mut spectrum, &mut scratch)
            .is_err()
        {
            spectrum.fill(Default::default());
        }
        let buf = &spectrum;
        let mut log_mel = [0f32; N_MEL];
        for (m, f) in filters.iter().enumerate() {
            let e: f32 = f.iter().map(|&(b, w)| w * buf[b].norm_sqr()).sum();
            log_mel[m] = e.max(1e-10).ln();
        }
        let mut c = [0f32; N_CEPSTRA];
        for (ck, row) in c.iter_mut().zip(&dct) {
            *ck = row.iter().zip(&log_mel).map(|(a, b)| a * b).sum();
        }
        let le = ((energy / window as f64).max(1e-10)).ln() as f32;
        c[0] = le;
        cepstra.push(c);
        log_energy.push(le);
    }
    // Cepstral mean and variance normalisation over the whole signal.
    let n = cepstra.len().max(1) as f32;
    let mut mean = [0f32; N_CEPSTRA];
    let mut var = [0f32; N_CEPSTRA];
    for c in &cepstra {
        for d in 0..N_CEPSTRA {
            mean[d] += c[d] / n;
        }
    }
    for c in &cepstra {
        for d in 0..N_CEPSTRA {
            var[d] += (c[d] - mean[d]).powi(2) / n;
        }
    }
    let sd: Vec<f32> = var.iter().map(|v| v.sqrt().max(1e-3)).collect();
    let norm: Vec<[f32; N_CEPSTRA]> = cepstra
        .iter()
        .map(|c| std::array::from_fn(|d| (c[d] - mean[d]) / sd[d]))
        .collect();
    // Deltas over ±2 frames (the regression formula).
    let frames = (0..norm.len())
        .map(|k| {
            let mut row = [0f32; FEATURE_DIM];
            row[..N_CEPSTRA].copy_from_slice(&norm[k]);
            let get = |i: isize| &norm[i.clamp(0, norm.len() as isize - 1) as usize];
            for d in 0..N_CEPSTRA {
                let mut num = 0f32;
                for t in 1..=2isize {
                    num += t as f32 * (get(k as isize + t)[d] - get(k as isize - t)[d]);
                }
                row[N_CEPSTRA + d] = num / 10.0;
            }
            row
        })
        .collect();
    Features {
        hop_ms: hop as f64 * 1000.0 / rate,
        frames,
        log_energy,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tone(hz: f64, ms: f64) -> Vec<f32> {
        let n = (ms * FEATURE_RATE as f64 / 1000.0) as usize;
        (0..n)
            .map(|i| (0.3 * (2.0 * std::f64::consts::PI * hz * i as f64 / FEATURE_RATE as f64).sin()) as f32)
            .collect()
    }

    #[test]
    fn frames_every_hop_and_normalised() {
        let mut x = tone(300.0, 500.0);
        x.extend(tone(2500.0, 500.0));
        let f = features(&x, 10.0);
        assert_eq!(f.hop_ms, 10.0);
        assert_eq!(f.len(), 100);
        // Normalised: each cepstrum has mean 0 over the signal.
        for d in 0..N_CEPSTRA {
            let m: f32 = f.frames.iter().map(|r| r[d]).sum::<f32>() / f.len() as f32;
            assert!(m.abs() < 1e-3, "c{d} mean {m}");
        }
        // The two tones differ, frames within one tone agree.
        let dist = |a: &[f32; FEATURE_DIM], b: &[f32; FEATURE_DIM]| -> f32 {
            a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f32>().sqrt()
        };
        assert!(dist(&f.frames[20], &f.frames[30]) < 0.5 * dist(&f.frames[20], &f.frames[80]));
    }

    #[test]
    fn energy_follows_loudness() {
        let mut x = vec![0f32; 1600];
        x.extend(tone(440.0, 100.0));
        let f = features(&x, 10.0);
        assert!(f.log_energy[15] > f.log_energy[3] + 10.0);
        assert!(features(&[], 10.0).is_empty());
    }
}
