//! `hypoface align` (a recording's own timeline from its transcript) and `hypoface bench align` (accuracy against
//! known truth, and speed).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use hypoface::espeak::{ESPEAK_SAMPLE_RATE, SynthOptions, synthesize};
use hypoface::lipsync::{Recording, Timeline, is_pause, read_recording};
use hypoface::{RecordingTimeline, SpeakSettings, align_transcript, rough_recording_timeline};
use serde::Serialize;

use crate::{median, percentile};

/// Arguments of `hypoface align`.
#[derive(Args)]
pub struct AlignArgs {
    /// The recording: WAV, FLAC or Ogg Vorbis, any rate and channel count.
    recording: PathBuf,
    /// Its transcript.
    #[arg(long)]
    text: Option<String>,
    /// Its transcript, from a UTF-8 file (a `.txt` beside the recording with the same name is read when neither
    /// is given).
    #[arg(long, value_name = "FILE")]
    text_file: Option<PathBuf>,
    /// The espeak-ng voice (language) of the transcript; its variants are tried and the best fit kept unless it
    /// names a variant itself (`en+f3`) or `--keep-voice` is given.
    #[arg(long)]
    voice: Option<String>,
    /// Use the voice as given, without trying its variants.
    #[arg(long)]
    keep_voice: bool,
    /// Print the timeline as JSON (the `phonemes --json` shape, with an `alignment` object).
    #[arg(long)]
    json: bool,
}

/// The transcript: `--text`, `--text-file`, or the recording's `.txt` sibling; `None` when there is none.
pub fn transcript(
    recording: &Path,
    text: &Option<String>,
    text_file: &Option<PathBuf>,
) -> anyhow::Result<Option<String>> {
    if let Some(t) = text {
        return Ok(Some(t.clone()));
    }
    if let Some(f) = text_file {
        return Ok(Some(
            std::fs::read_to_string(f).with_context(|| f.display().to_string())?,
        ));
    }
    let sibling = recording.with_extension("txt");
    Ok(sibling
        .is_file()
        .then(|| std::fs::read_to_string(&sibling))
        .transpose()?)
}

/// Reads a recording and finds its timeline: aligned to the transcript, or the rough mode without one.
pub fn recording_timeline(
    path: &Path,
    text: Option<&str>,
    settings: &SpeakSettings,
    choose_voice: bool,
) -> anyhow::Result<(Recording, RecordingTimeline)> {
    let rec = read_recording(path)?;
    let tl = match text {
        Some(t) if !t.trim().is_empty() => align_transcript(&rec, t, settings, choose_voice)
            .with_context(|| format!("aligning {} with its transcript", path.display()))?,
        Some(_) => anyhow::bail!("the transcript is empty"),
        None => rough_recording_timeline(&rec).with_context(|| path.display().to_string())?,
    };
    Ok((rec, tl))
}

#[derive(Serialize)]
struct AlignmentJson<'a> {
    mode: &'static str,
    confidence: f64,
    voice: Option<&'a str>,
    rate_wpm: Option<u32>,
    tried: Vec<(&'a str, f64)>,
    warnings: &'a [String],
    recording_ms: f64,
    align_ms: f64,
}

/// `hypoface align`.
pub fn align(a: &AlignArgs) -> anyhow::Result<ExitCode> {
    let text = transcript(&a.recording, &a.text, &a.text_file)?;
    let settings = SpeakSettings {
        synth: SynthOptions {
            voice: a.voice.clone(),
            ..Default::default()
        },
        ..Default::default()
    };
    let t0 = Instant::now();
    let (rec, tl) = recording_timeline(&a.recording, text.as_deref(), &settings, !a.keep_voice)?;
    let align_ms = t0.elapsed().as_secs_f64() * 1000.0;
    for w in &tl.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        let mut j: serde_json::Value = serde_json::from_str(&crate::cmd_speech::timeline_json(&tl.timeline, None)?)?;
        let info = AlignmentJson {
            mode: if tl.rough { "rough" } else { "transcript" },
            confidence: tl.confidence,
            voice: tl.voice.as_deref(),
            rate_wpm: tl.rate_wpm,
            tried: tl.tried.iter().map(|(v, c)| (v.as_str(), *c)).collect(),
            warnings: &tl.warnings,
            recording_ms: rec.duration_ms(),
            align_ms,
        };
        j["alignment"] = serde_json::to_value(info)?;
        println!("{j}");
    } else {
        for p in &tl.timeline.phonemes {
            println!(
                "{:9.1} {:9.1}  {:6}  viseme {:2} {}",
                p.start_ms, p.end_ms, p.symbol, p.viseme, p.oculus
            );
        }
        match &tl.voice {
            Some(v) => println!(
                "{:.1} s aligned in {align_ms:.0} ms; voice {v} at {} wpm; confidence {:.2}",
                rec.duration_ms() / 1000.0,
                tl.rate_wpm.unwrap_or(175),
                tl.confidence
            ),
            None => println!("{:.1} s, rough mode (no transcript)", rec.duration_ms() / 1000.0),
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Arguments of `hypoface bench align`.
#[derive(Args)]
pub struct BenchAlignArgs {
    /// Sentences, one per line: each is rendered by espeak-ng under every condition (the truth is that rendition's
    /// own phoneme events) and aligned against the default voice.
    #[arg(long, default_value = "tests/data/seal_heldout.txt")]
    sentences: PathBuf,
    /// Only the first N sentences.
    #[arg(long)]
    limit: Option<usize>,
    /// Runs of the speed measurement (60 s of speech; the median is reported).
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// One condition's rendition of the transcript.
struct Condition {
    name: &'static str,
    voice: &'static str,
    rate_wpm: u32,
    pitch: u32,
    noise_snr_db: Option<f64>,
    reverb_rt60_s: Option<f64>,
}

const CONDITIONS: &[Condition] = &[
    Condition {
        name: "another voice (en-us+f2)",
        voice: "en-us+f2",
        rate_wpm: 175,
        pitch: 50,
        noise_snr_db: None,
        reverb_rt60_s: None,
    },
    Condition {
        name: "another voice (en-gb-x-rp+m7)",
        voice: "en-gb-x-rp+m7",
        rate_wpm: 175,
        pitch: 50,
        noise_snr_db: None,
        reverb_rt60_s: None,
    },
    Condition {
        name: "rate 130 wpm",
        voice: "en",
        rate_wpm: 130,
        pitch: 50,
        noise_snr_db: None,
        reverb_rt60_s: None,
    },
    Condition {
        name: "rate 220 wpm",
        voice: "en",
        rate_wpm: 220,
        pitch: 50,
        noise_snr_db: None,
        reverb_rt60_s: None,
    },
    Condition {
        name: "pitch +20 % (60)",
        voice: "en",
        rate_wpm: 175,
        pitch: 60,
        noise_snr_db: None,
        reverb_rt60_s: None,
    },
    Condition {
        name: "pitch -20 % (40)",
        voice: "en",
        rate_wpm: 175,
        pitch: 40,
        noise_snr_db: None,
        reverb_rt60_s: None,
    },
    Condition {
        name: "noise 20 dB SNR",
        voice: "en",
        rate_wpm: 175,
        pitch: 50,
        noise_snr_db: Some(20.0),
        reverb_rt60_s: None,
    },
    Condition {
        name: "reverberation RT60 0.4 s",
        voice: "en",
        rate_wpm: 175,
        pitch: 50,
        noise_snr_db: None,
        reverb_rt60_s: Some(0.4),
    },
    Condition {
        name: "all: en-us+f2, 200 wpm, noise 20 dB, RT60 0.3 s",
        voice: "en-us+f2",
        rate_wpm: 200,
        pitch: 55,
        noise_snr_db: Some(20.0),
        reverb_rt60_s: Some(0.3),
    },
];

/// A deterministic noise source (xorshift), uniform in ±1.
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 23) as f32 - 1.0
    }
}

/// White noise at `snr_db` below the signal's power.
fn add_noise(x: &mut [f32], snr_db: f64, seed: u64) {
    let power = x.iter().map(|v| (*v as f64).powi(2)).sum::<f64>() / x.len().max(1) as f64;
    // Uniform noise in ±a has power a²/3.
    let a = (3.0 * power / 10f64.powf(snr_db / 10.0)).sqrt() as f32;
    let mut n = Noise(seed | 1);
    for v in x.iter_mut() {
        *v += a * n.next();
    }
}

/// A room: convolution with an impulse response of the direct sound plus exponentially decaying noise (the
/// late reverberation, −60 dB after `rt60_s`), at a direct-to-reverberant ratio of 0 dB (the speaker about as far
/// from the microphone as the room's critical distance, 1–2 m in a living room); scaled back to the input's peak.
fn add_reverb(x: &[f32], rate: u32, rt60_s: f64, seed: u64) -> Vec<f32> {
    let len = (rt60_s * rate as f64) as usize;
    let mut n = Noise(seed | 1);
    let decay = (-6.9 / (rt60_s * rate as f64)).exp() as f32; // amplitude: −60 dB over rt60
    // The tail's energy: g0² · E[u²] · Σ decay^2k = g0² / 3 / (1 − decay²); 0 dB DRR makes it 1 (the direct sound's).
    let g0 = (3.0 * (1.0 - decay * decay)).sqrt();
    let mut ir = Vec::with_capacity(len);
    let mut g = g0;
    for k in 0..len {
        ir.push(if k == 0 { 1.0 } else { g * n.next() });
        g *= decay;
    }
    // Sparse-enough direct convolution in blocks (the IR is short next to the signal).
    let mut y = vec![0f32; x.len()];
    for (i, &xi) in x.iter().enumerate() {
        if xi == 0.0 {
            continue;
        }
        let end = (i + len).min(x.len());
        for (yk, hk) in y[i..end].iter_mut().zip(&ir) {
            *yk += xi * hk;
        }
    }
    let peak_in = x.iter().fold(0f32, |m, v| m.max(v.abs()));
    let peak_out = y.iter().fold(0f32, |m, v| m.max(v.abs())).max(1e-9);
    y.iter_mut().for_each(|v| *v *= peak_in / peak_out);
    y
}

/// Renders `text` under `c`: the recording and its true timeline.
fn render(text: &str, c: &Condition, seed: u64) -> anyhow::Result<(Recording, Timeline)> {
    let u = synthesize(
        text,
        &SynthOptions {
            voice: Some(c.voice.into()),
            rate_wpm: Some(c.rate_wpm),
            pitch: Some(c.pitch),
            ssml: false,
        },
    )?;
    let mut x: Vec<f32> = u.samples.iter().map(|&s| s as f32 / 32768.0).collect();
    if let Some(rt) = c.reverb_rt60_s {
        x = add_reverb(&x, ESPEAK_SAMPLE_RATE, rt, seed ^ 0x9e37);
    }
    if let Some(snr) = c.noise_snr_db {
        add_noise(&mut x, snr, seed);
    }
    Ok((
        Recording {
            samples: x,
            sample_rate: ESPEAK_SAMPLE_RATE,
            channels: 1,
        },
        u.timeline,
    ))
}

/// Pairs truth and aligned phonemes by symbol (an edit-distance alignment; voices of other accents say some
/// phonemes differently) and returns the start-time errors (aligned − truth) of the paired non-initial phonemes, ms.
fn boundary_errors(truth: &Timeline, aligned: &Timeline) -> Vec<f64> {
    let a: Vec<&str> = truth.phonemes.iter().map(|p| p.symbol.as_str()).collect();
    let b: Vec<&str> = aligned.phonemes.iter().map(|p| p.symbol.as_str()).collect();
    let (n, m) = (a.len(), b.len());
    let mut d = vec![vec![0u32; m + 1]; n + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i as u32;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j as u32;
    }
    for i in 1..=n {
        for j in 1..=m {
            let sub = d[i - 1][j - 1] + u32::from(a[i - 1] != b[j - 1]);
            d[i][j] = sub.min(d[i - 1][j] + 1).min(d[i][j - 1] + 1);
        }
    }
    let (mut i, mut j) = (n, m);
    let mut errors = Vec::new();
    while i > 0 && j > 0 {
        if d[i][j] == d[i - 1][j - 1] + u32::from(a[i - 1] != b[j - 1]) {
            let (tp, ap) = (&truth.phonemes[i - 1], &aligned.phonemes[j - 1]);
            // Pairs of the same phoneme, not the leading pause at 0 nor a pause after a pause.
            if a[i - 1] == b[j - 1] && i > 1 && !(is_pause(a[i - 1]) && is_pause(a[i - 2])) {
                errors.push(ap.start_ms - tp.start_ms);
            }
            i -= 1;
            j -= 1;
        } else if d[i][j] == d[i - 1][j] + 1 {
            i -= 1;
        } else {
            j -= 1;
        }
    }
    errors
}

fn word_errors(truth: &Timeline, aligned: &Timeline) -> Vec<f64> {
    if truth.words.len() != aligned.words.len() {
        return Vec::new();
    }
    truth
        .words
        .iter()
        .zip(&aligned.words)
        .map(|(t, a)| (a.start_ms - t.start_ms).abs())
        .collect()
}

#[derive(Serialize)]
struct ConditionJson {
    condition: &'static str,
    sentences: usize,
    phoneme_boundaries: usize,
    phoneme_bias_ms: f64,
    phoneme_median_ms: f64,
    phoneme_p95_ms: f64,
    word_boundaries: usize,
    word_median_ms: f64,
    word_p95_ms: f64,
    confidence_median: f64,
    confidence_min: f64,
    voices_chosen: Vec<String>,
}

#[derive(Serialize)]
struct BenchAlignJson {
    sentences_file: String,
    conditions: Vec<ConditionJson>,
    mismatched_transcript_confidence_median: f64,
    mismatched_transcript_confidence_max: f64,
    matched_confidence_min: f64,
    speed_audio_s: f64,
    speed_align_ms_median: f64,
    speed_times_real_time: f64,
    speed_one_voice_align_ms_median: f64,
    speed_one_voice_times_real_time: f64,
}

/// `hypoface bench align`.
pub fn bench_align(a: &BenchAlignArgs) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&a.sentences).with_context(|| a.sentences.display().to_string())?;
    let mut sentences: Vec<&str> = text
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with('#'))
        .collect();
    if let Some(n) = a.limit {
        sentences.truncate(n);
    }
    anyhow::ensure!(!sentences.is_empty(), "{}: no sentences", a.sentences.display());
    let settings = SpeakSettings::default();
    let mut out = BenchAlignJson {
        sentences_file: a.sentences.display().to_string(),
        conditions: Vec::new(),
        mismatched_transcript_confidence_median: 0.0,
        mismatched_transcript_confidence_max: 0.0,
        matched_confidence_min: f64::INFINITY,
        speed_audio_s: 0.0,
        speed_align_ms_median: 0.0,
        speed_times_real_time: 0.0,
        speed_one_voice_align_ms_median: 0.0,
        speed_one_voice_times_real_time: 0.0,
    };
    for (ci, c) in CONDITIONS.iter().enumerate() {
        let (mut pe, mut we, mut conf, mut voices) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        let mut bias = Vec::new();
        for (si, s) in sentences.iter().enumerate() {
            let (rec, truth) = render(s, c, (ci * 1000 + si) as u64 + 1)?;
            let tl = align_transcript(&rec, s, &settings, true)?;
            let signed = boundary_errors(&truth, &tl.timeline);
            bias.extend(signed.iter().copied());
            pe.extend(signed.iter().map(|e| e.abs()));
            we.extend(word_errors(&truth, &tl.timeline));
            conf.push(tl.confidence);
            out.matched_confidence_min = out.matched_confidence_min.min(tl.confidence);
            voices.push(tl.voice.unwrap_or_default());
        }
        voices.sort();
        voices.dedup();
        let row = ConditionJson {
            condition: c.name,
            sentences: sentences.len(),
            phoneme_boundaries: pe.len(),
            phoneme_bias_ms: median(bias),
            phoneme_median_ms: median(pe.clone()),
            phoneme_p95_ms: percentile(pe, 95.0),
            word_boundaries: we.len(),
            word_median_ms: median(we.clone()),
            word_p95_ms: percentile(we, 95.0),
            confidence_min: conf.iter().copied().fold(1.0, f64::min),
            confidence_median: median(conf),
            voices_chosen: voices,
        };
        if !a.json {
            println!(
                "{:44} bias {:+5.1} ms; phonemes median {:5.1} ms p95 {:5.1} ms ({} boundaries); words median {:5.1} p95 {:5.1} ms; confidence {:.2} (min {:.2}); voices {:?}",
                row.condition,
                row.phoneme_bias_ms,
                row.phoneme_median_ms,
                row.phoneme_p95_ms,
                row.phoneme_boundaries,
                row.word_median_ms,
                row.word_p95_ms,
                row.confidence_median,
                row.confidence_min,
                row.voices_chosen
            );
        }
        out.conditions.push(row);
    }
    // A transcript that does not match: each sentence's rendition aligned with the next sentence's text.
    let mut mism = Vec::new();
    for (si, s) in sentences.iter().enumerate() {
        let other = sentences[(si + sentences.len() / 2 + 1) % sentences.len()];
        if other == *s {
            continue;
        }
        let (rec, _) = render(s, &CONDITIONS[0], si as u64 + 7)?;
        mism.push(align_transcript(&rec, other, &settings, true)?.confidence);
    }
    out.mismatched_transcript_confidence_max = mism.iter().copied().fold(0.0, f64::max);
    out.mismatched_transcript_confidence_median = median(mism);
    // Speed: about 60 s of speech (sentences repeated), another voice, aligned with and without the voice choice.
    let mut long = String::new();
    let mut k = 0;
    while long.split_whitespace().count() < 190 {
        long.push_str(sentences[k % sentences.len()]);
        long.push(' ');
        k += 1;
    }
    let (rec, _) = render(&long, &CONDITIONS[0], 99)?;
    out.speed_audio_s = rec.duration_ms() / 1000.0;
    let time = |choose: bool| -> anyhow::Result<f64> {
        crate::median_ms_of(a.runs.max(1), &mut || {
            align_transcript(&rec, &long, &settings, choose)?;
            Ok(())
        })
    };
    out.speed_align_ms_median = time(true)?;
    out.speed_one_voice_align_ms_median = time(false)?;
    out.speed_times_real_time = out.speed_audio_s * 1000.0 / out.speed_align_ms_median;
    out.speed_one_voice_times_real_time = out.speed_audio_s * 1000.0 / out.speed_one_voice_align_ms_median;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "mismatched transcript: confidence median {:.2}, max {:.2} (matched: min {:.2})",
            out.mismatched_transcript_confidence_median,
            out.mismatched_transcript_confidence_max,
            out.matched_confidence_min
        );
        println!(
            "speed: {:.1} s of audio aligned in {:.0} ms with the voice choice ({:.0}× real time), {:.0} ms with one voice ({:.0}×)",
            out.speed_audio_s,
            out.speed_align_ms_median,
            out.speed_times_real_time,
            out.speed_one_voice_align_ms_median,
            out.speed_one_voice_times_real_time
        );
    }
    Ok(ExitCode::SUCCESS)
}
