//! A recorded voice instead of synthesized speech: with its transcript, espeak-ng speaks the transcript and the
//! recording's own timeline comes from aligning the two ([`hypoface_lipsync::align_recording`]); without one, the
//! rough mode reads the mouth from the sound alone ([`hypoface_lipsync::rough_timeline`]).

use fap_codec::FaceGeometry;
#[cfg(feature = "espeak")]
use hypoface_lipsync::{AlignSignal, align_signals, coarse_fit, pad_reference};
use hypoface_lipsync::{FEATURE_RATE, Recording, Timeline, resample_mono, rough_timeline};

use crate::{Error, Performance, SpeakSettings};

/// A recording's timeline from its transcript, and how it was found.
#[derive(Clone, Debug, PartialEq)]
pub struct RecordingTimeline {
    /// Phonemes, visemes and words at the recording's times (its sample rate the recording's).
    pub timeline: Timeline,
    /// 0–1; below [`hypoface_lipsync::LOW_CONFIDENCE`] the transcript probably does not match.
    pub confidence: f64,
    /// The espeak-ng voice whose rendition fitted best (`None` in the rough mode).
    pub voice: Option<String>,
    /// The speaking rate the transcript was rendered at to match the recording's tempo, words per minute.
    pub rate_wpm: Option<u32>,
    /// Each voice tried and how well it fitted (the confidence of a coarse alignment; 1 when only one was tried).
    pub tried: Vec<(String, f64)>,
    /// Warnings (a low confidence, the rough mode).
    pub warnings: Vec<String>,
    /// Whether this is the rough mode (no transcript: visemes from the sound, no phonemes or words).
    pub rough: bool,
}

/// The recording at the features' rate, and a check that it holds sound.
fn analysis_signal(recording: &Recording) -> Result<Vec<f32>, Error> {
    if recording.samples.is_empty() {
        return Err(Error::InvalidArgument("the recording is empty".into()));
    }
    let peak = recording.samples.iter().fold(0f32, |m, x| m.max(x.abs()));
    if peak < 1e-3 {
        return Err(Error::InvalidArgument(format!(
            "the recording is silent (its loudest sample is {:.1} dBFS)",
            20.0 * peak.max(1e-9).log10()
        )));
    }
    Ok(resample_mono(&recording.samples, recording.sample_rate, FEATURE_RATE)?)
}

#[cfg(feature = "espeak")]
/// The speech-active time of a signal at [`FEATURE_RATE`] (10 ms frames within 35 dB of its loud frames), ms.
fn active_ms(signal: &[f32]) -> f64 {
    let hop = (FEATURE_RATE / 100) as usize;
    let e: Vec<f32> = signal
        .chunks(hop)
        .map(|c| c.iter().map(|x| x * x).sum::<f32>() / c.len() as f32)
        .collect();
    let mut sorted = e.clone();
    sorted.sort_by(f32::total_cmp);
    let loud = sorted[((sorted.len() - 1) as f64 * 0.95) as usize];
    e.iter().filter(|&&x| x > loud * 10f32.powf(-3.5)).count() as f64 * 10.0
}

/// The variants tried when the voice is chosen: espeak-ng's default, a lower male and a female variant.
pub const VOICE_VARIANTS: [&str; 3] = ["", "+m3", "+f3"];

/// The timeline of `recording` from its transcript `text`: espeak-ng speaks `text` with the settings' voice
/// (at the recording's tempo), the two are aligned, and the phonemes, words and marks are carried onto the
/// recording. With `choose_voice`, the voice's variants in [`VOICE_VARIANTS`] are tried and the best fit kept.
#[cfg(feature = "espeak")]
pub fn align_transcript(
    recording: &Recording,
    text: &str,
    settings: &SpeakSettings,
    choose_voice: bool,
) -> Result<RecordingTimeline, Error> {
    use hypoface_espeak::{ESPEAK_SAMPLE_RATE, synthesize};
    let signal = analysis_signal(recording)?;
    let rec_active = active_ms(&signal);
    let base = settings.synth.voice.clone().unwrap_or_else(|| "en".into());
    let voices: Vec<String> = if choose_voice && !base.contains('+') {
        VOICE_VARIANTS.iter().map(|v| format!("{base}{v}")).collect()
    } else {
        vec![base.clone()]
    };
    let render = |voice: &str, rate_wpm: u32| -> Result<(Vec<f32>, Timeline), Error> {
        let synth = hypoface_espeak::SynthOptions {
            voice: Some(voice.to_string()),
            rate_wpm: Some(rate_wpm),
            ..settings.synth.clone()
        };
        let u = synthesize(text, &synth)?;
        let x: Vec<f32> = u.samples.iter().map(|&s| s as f32 / 32768.0).collect();
        let x = resample_mono(&x, ESPEAK_SAMPLE_RATE, FEATURE_RATE)?;
        Ok(pad_reference(&x, &u.timeline))
    };
    // The tempo from the first voice: speak the transcript at the recording's rate, so that the warping only has
    // to absorb local differences. The voice's variants keep its timing, so the rate serves them all. The
    // recording's features are made meanwhile on the other core.
    let asked_rate = settings.synth.rate_wpm.unwrap_or(175);
    let (first, recording_signal) = rayon::join(|| render(&voices[0], asked_rate), || AlignSignal::new(&signal));
    let first = first?;
    let ratio = active_ms(&first.0) / rec_active.max(1.0);
    let (rate, first) = if (0.9..=1.1).contains(&ratio) {
        (asked_rate, Some(first))
    } else {
        (((asked_rate as f64 * ratio).round() as u32).clamp(80, 450), None)
    };
    // Each voice speaks the transcript (espeak-ng is one process-wide engine, so the syntheses take turns, while
    // the features and the coarse fit of one run beside the next one's synthesis); a coarse alignment says which
    // fits best, and only that one is aligned in full.
    use rayon::prelude::*;
    let first = std::sync::Mutex::new(first);
    let candidates: Vec<(f64, AlignSignal, Vec<f32>, Timeline, String)> = voices
        .par_iter()
        .enumerate()
        .map(|(k, voice)| -> Result<_, Error> {
            let reused = if k == 0 {
                first.lock().ok().and_then(|mut f| f.take())
            } else {
                None
            };
            let (reference, timeline) = match reused {
                Some(f) => f,
                None => render(voice, rate)?,
            };
            // Only the coarse features here: the fine ones are made for the voice that wins.
            let reference_signal = AlignSignal::coarse(&reference);
            let fit = if choose_voice {
                coarse_fit(&reference_signal, &recording_signal)
            } else {
                1.0
            };
            Ok((fit, reference_signal, reference, timeline, voice.clone()))
        })
        .collect::<Result<_, _>>()?;
    let tried: Vec<(String, f64)> = candidates.iter().map(|c| (c.4.clone(), c.0)).collect();
    // The best fit; the first of equal ones.
    let best = candidates
        .into_iter()
        .reduce(|best, c| if c.0 > best.0 { c } else { best });
    let Some((_, reference_signal, reference, reference_timeline, voice)) = best else {
        return Err(Error::InvalidArgument("no voice to align with".into()));
    };
    let reference_signal = reference_signal.with_fine(&reference);
    let a = align_signals(&reference_signal, &reference_timeline, &recording_signal)?;
    let mut timeline = a.timeline;
    timeline.sample_rate = recording.sample_rate;
    Ok(RecordingTimeline {
        timeline,
        confidence: a.confidence,
        voice: Some(voice),
        rate_wpm: Some(rate),
        tried,
        warnings: a.warnings,
        rough: false,
    })
}

/// The rough mode: the recording's timeline from its sound alone (mouth opening from loudness, rounding and
/// sibilants from the spectrum, closures before bursts). No phonemes or words; the warning says so.
pub fn rough_recording_timeline(recording: &Recording) -> Result<RecordingTimeline, Error> {
    let signal = analysis_signal(recording)?;
    let mut timeline = rough_timeline(&signal)?;
    timeline.sample_rate = recording.sample_rate;
    timeline.duration_ms = recording.duration_ms();
    if let Some(last) = timeline.phonemes.last_mut() {
        last.end_ms = timeline.duration_ms;
    }
    Ok(RecordingTimeline {
        timeline,
        confidence: 0.0,
        voice: None,
        rate_wpm: None,
        tried: Vec::new(),
        warnings: vec![
            "rough mode: no transcript, so the mouth follows the sound alone (loudness, spectrum, bursts), without \
             phonemes or words; give the transcript for real lip sync"
                .into(),
        ],
        rough: true,
    })
}

impl Performance {
    /// A performance of a recording: its timeline (from [`align_transcript`] or [`rough_recording_timeline`])
    /// encoded as for text, with the recording as the audio. `text` (the transcript, or empty) plans the behaviour.
    pub fn from_recording(
        recording: &Recording,
        timeline: &RecordingTimeline,
        text: &str,
        settings: &SpeakSettings,
        face: &FaceGeometry,
    ) -> Result<Performance, Error> {
        let mut p = Performance::from_timeline(text, timeline.timeline.clone(), recording.to_i16(), settings, face)?;
        p.sample_rate = recording.sample_rate;
        p.notes.extend(timeline.warnings.iter().cloned());
        Ok(p)
    }
}
