//! One performance: the audio, the phoneme timeline and the FAP stream a face plays. Made from text (espeak-ng →
//! coarticulated lip shapes → the lip encoder's FAPs, plus the behaviour around the speech), from a timeline of
//! another engine (Polly, Azure, Rhubarb …) with or without its audio, or read from a `.fap` file with an optional
//! `.wav`.

use std::path::Path;

use fap_codec::{
    ExpressionMix, FaceGeometry, FapFrame, FapId, FapStream, LipEncoder, LipMapping, LipShape, MuscleModel,
    ReadOptions, opening_gate,
};
use hypoface_lipsync::{CoarticulationParams, LipTable, Timeline, coarticulate, is_pause};

use crate::markup::{MarkupSpans, take_markup_spans};
use crate::{Behaviour, Error};

/// An expression eases in and out over this long, centred on its span's edges (ms).
const EXPRESSION_EASE_MS: f64 = 150.0;
/// A pause this close before a p, b or m is the bilabial's hold, not a pause (ms; the hold is 50 ms or a frame).
const BILABIAL_LEAD_MS: f64 = 120.0;
/// The opening an expression adds ramps into and out of a closure over this long (s).
const GATE_RAMP_S: f64 = 0.08;

/// Audio, timeline and FAPs of one thing the head says.
#[derive(Clone, Debug, PartialEq)]
pub struct Performance {
    /// What was said (or the file name).
    pub title: String,
    /// Mono 16-bit samples at `sample_rate` (empty for a silent `.fap` or an imported timeline without audio).
    pub samples: Vec<i16>,
    /// Sample rate of `samples`, Hz.
    pub sample_rate: u32,
    /// Phonemes, visemes and words (empty for a `.fap` file).
    pub timeline: Timeline,
    /// The FAP frames.
    pub stream: FapStream,
    /// Notes on what was read: repairs and warnings of a lenient `.fap` read, with their line.
    pub notes: Vec<String>,
    /// The speech's lip shape per frame, before any expression (empty for a `.fap` file).
    pub lips: Vec<LipShape>,
    /// Per frame, how far the speech lets an expression open the lips (0 at closures; [`opening_gate`]).
    pub opening_gate: Vec<f32>,
    /// Per frame, the expression shown (the settings' and the markup's; also in FAP 2 of each frame).
    pub expressions: Vec<ExpressionMix>,
    /// What the text's markup asked of the face (`<express>`, `<emphasis>` spans).
    pub markup: MarkupSpans,
}

/// How to make a performance.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeakSettings {
    /// espeak-ng's options (voice, rate).
    #[cfg(feature = "espeak")]
    pub synth: hypoface_espeak::SynthOptions,
    /// FAP frames per second.
    pub fps: f64,
    /// Add blinks, nods, brow raises, breathing and gaze.
    pub behaviour: bool,
    /// An expression over the whole performance (FAP 2), under any the markup adds.
    pub expression: ExpressionMix,
}

impl Default for SpeakSettings {
    fn default() -> Self {
        SpeakSettings {
            #[cfg(feature = "espeak")]
            synth: hypoface_espeak::SynthOptions::default(),
            fps: 30.0,
            behaviour: true,
            expression: ExpressionMix::NEUTRAL,
        }
    }
}

impl Performance {
    /// Speaks `text` with espeak-ng and encodes it as FAPs for a face of geometry `face`. Text that starts with
    /// `<` is markup: SSML with the face's `<express>` ([`crate::prepare_markup`]); bad markup is
    /// [`Error::Markup`] with its line and column.
    #[cfg(feature = "espeak")]
    pub fn speak(text: &str, settings: &SpeakSettings, face: &FaceGeometry) -> Result<Performance, Error> {
        check_fps(settings.fps)?;
        let (espeak_text, utterance) = synthesize_text(text, settings)?;
        let mut p = Self::from_timeline(&espeak_text, utterance.timeline, utterance.samples, settings, face)?;
        p.title = text.to_string();
        Ok(p)
    }

    /// Encodes a timeline of any source (espeak-ng, or imported from Polly, Azure, Rhubarb …) as FAPs for a face of
    /// geometry `face`, with `samples` (at the timeline's sample rate; may be empty) as its audio. `text` plans the
    /// behaviour (brows on questions) and titles the performance. Marks the markup left in the timeline
    /// ([`crate::take_markup_spans`]) become expressions and emphasis.
    pub fn from_timeline(
        text: &str,
        mut timeline: Timeline,
        samples: Vec<i16>,
        settings: &SpeakSettings,
        face: &FaceGeometry,
    ) -> Result<Performance, Error> {
        check_fps(settings.fps)?;
        let tracks = coarticulate(
            &timeline,
            &LipTable::builtin(),
            &CoarticulationParams::builtin(),
            settings.fps,
            None,
        )?;
        let markup = take_markup_spans(&mut timeline);
        let mapping = LipMapping::default();
        let encoder = LipEncoder::new(face.clone(), mapping, MuscleModel::default())?;
        let mut stream = FapStream::new("hypoface", settings.fps as f32)?;
        let behaviour = settings
            .behaviour
            .then(|| Behaviour::plan(text, &timeline).with_emphasis(&markup.emphasis_ms));
        let n_frames = ((timeline.duration_ms * settings.fps / 1000.0).round() as usize).max(1);
        let t_ms = |k: usize| k as f64 * 1000.0 / settings.fps;
        let lips: Vec<LipShape> = (0..n_frames)
            .map(|k| tracks.frames.get(k).copied().unwrap_or_default())
            .collect();
        let seal: Vec<f32> = lips.iter().map(|l| mapping.seal(l)).collect();
        // A pause lets an expression open the mouth, except where a p, b or m that follows borrows it for its hold.
        let bilabial_starts: Vec<f64> = timeline
            .phonemes
            .iter()
            .filter(|p| p.viseme == 1)
            .map(|p| p.start_ms)
            .collect();
        let pause: Vec<bool> = (0..n_frames)
            .map(|k| {
                let t = t_ms(k);
                let next = bilabial_starts.partition_point(|&s| s < t);
                let held = bilabial_starts.get(next).is_some_and(|&s| s - t <= BILABIAL_LEAD_MS);
                !held && timeline.span_at(t).is_none_or(|p| is_pause(&p.symbol))
            })
            .collect();
        let gate = opening_gate(&seal, &pause, (GATE_RAMP_S * settings.fps) as f32);
        let expressions: Vec<ExpressionMix> = (0..n_frames)
            .map(|k| settings.expression.plus(&markup.mix_at(t_ms(k), EXPRESSION_EASE_MS)))
            .collect();
        for k in 0..n_frames {
            let mix = &expressions[k];
            let shape = mix.apply_to_lips(lips[k], gate[k], mapping.tuck_teeth_from);
            let e = encoder.encode(&shape);
            let mut f = FapFrame::new();
            for x in &e.faps {
                f.set(x.id, x.value.round())?;
            }
            if let Some(b) = &behaviour {
                for (id, v) in b.faps(k as f64 / settings.fps) {
                    f.set(id, v.round())?;
                }
            }
            add_faps(&mut f, &mix.faps(gate[k]), 1.0)?;
            f.expression = mix.to_fap();
            stream.frames.push(f);
        }
        Ok(Performance {
            title: text.to_string(),
            sample_rate: timeline.sample_rate,
            samples,
            timeline,
            stream,
            notes: Vec::new(),
            lips,
            opening_gate: gate,
            expressions,
            markup,
        })
    }

    /// Frame `k` with `extra` expression on top of the performance's own, blended with the speech as the
    /// performance's own expressions are (closures stay closed): the mouth re-encoded by `encoder` from the
    /// speech's lip shape, the rest of the face moved by the difference. A performance without lip shapes (a
    /// `.fap` file) gets the expression's FAPs beyond the mouth only. `None` past the last frame.
    pub fn frame_with_expression(
        &self,
        k: usize,
        extra: &ExpressionMix,
        encoder: &LipEncoder,
    ) -> Result<Option<FapFrame>, Error> {
        let Some(frame) = self.stream.frames.get(k) else {
            return Ok(None);
        };
        let mut f = frame.clone();
        if extra.is_neutral() {
            return Ok(Some(f));
        }
        let own = self.expressions.get(k).copied().unwrap_or_default();
        let mix = own.plus(extra);
        let gate = self.opening_gate.get(k).copied().unwrap_or(1.0);
        if let Some(&lips) = self.lips.get(k) {
            let shape = mix.apply_to_lips(lips, gate, encoder.mapping().tuck_teeth_from);
            for x in encoder.encode(&shape).faps {
                f.set(x.id, x.value.round())?;
            }
        }
        add_faps(&mut f, &own.faps(gate), -1.0)?;
        add_faps(&mut f, &mix.faps(gate), 1.0)?;
        f.expression = mix.to_fap();
        Ok(Some(f))
    }

    /// Reads a `.fap` file (lenient: its repairs and warnings land in [`Performance::notes`]) and, when given, the
    /// `.wav` that goes with it.
    pub fn open(fap: &Path, wav: Option<&Path>) -> Result<Performance, Error> {
        let read = fap_codec::read_fap_file(fap, &ReadOptions::default())?;
        let notes = read
            .repairs
            .iter()
            .chain(&read.warnings)
            .map(|n| format!("{}:{}: {}", fap.display(), n.line, n.message))
            .collect();
        let (samples, sample_rate) = match wav {
            Some(w) => read_wav_mono(w)?,
            None => (Vec::new(), 0),
        };
        Ok(Performance {
            title: fap
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            samples,
            sample_rate,
            timeline: Timeline::default(),
            stream: read.stream,
            notes,
            lips: Vec::new(),
            opening_gate: Vec::new(),
            expressions: Vec::new(),
            markup: MarkupSpans::default(),
        })
    }

    /// Length in ms: the longer of the audio and the FAP stream.
    pub fn duration_ms(&self) -> f64 {
        let audio = if self.sample_rate > 0 {
            self.samples.len() as f64 * 1000.0 / self.sample_rate as f64
        } else {
            0.0
        };
        audio.max(self.stream.duration_ms()).max(self.timeline.duration_ms)
    }

    /// The audio as a 16-bit mono WAV file.
    pub fn write_wav(&self, path: &Path) -> Result<(), Error> {
        let spec = hound::WavSpec {
            channels: 1,
            sample_rate: self.sample_rate.max(1),
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let wav = |source| Error::Wav {
            path: path.display().to_string(),
            source,
        };
        let mut w = hound::WavWriter::create(path, spec).map_err(wav)?;
        for s in &self.samples {
            w.write_sample(*s).map_err(wav)?;
        }
        w.finalize().map_err(wav)?;
        Ok(())
    }
}

/// Reads a WAV file (any channel count, integer or float samples) as mono 16-bit samples (channels averaged) and its sample rate.
pub fn read_wav_mono(path: &Path) -> Result<(Vec<i16>, u32), Error> {
    let wav = |source| Error::Wav {
        path: path.display().to_string(),
        source,
    };
    let mut r = hound::WavReader::open(path).map_err(wav)?;
    let spec = r.spec();
    let ch = spec.channels.max(1) as usize;
    // Integer samples stay integers (a 16-bit file comes back exactly); wider or narrower ones are shifted to 16 bits.
    let raw: Vec<i32> = match spec.sample_format {
        hound::SampleFormat::Int => {
            let bits = spec.bits_per_sample.clamp(1, 32) as i32;
            r.samples::<i32>()
                .map(|s| s.map(|v| if bits >= 16 { v >> (bits - 16) } else { v << (16 - bits) }))
                .collect::<Result<_, _>>()
        }
        hound::SampleFormat::Float => r
            .samples::<f32>()
            .map(|s| s.map(|v| (v.clamp(-1.0, 1.0) * 32767.0).round() as i32))
            .collect::<Result<_, _>>(),
    }
    .map_err(wav)?;
    let mono = raw
        .chunks(ch)
        .map(|c| {
            let mean = c.iter().map(|&v| v as i64).sum::<i64>() as f64 / c.len() as f64;
            mean.round().clamp(i16::MIN as f64, i16::MAX as f64) as i16
        })
        .collect();
    Ok((mono, spec.sample_rate))
}

/// Adds `sign` × each value to the frame's FAP (0 where unset), rounded to whole FAPU.
fn add_faps(f: &mut FapFrame, faps: &[(FapId, f32)], sign: f32) -> Result<(), Error> {
    for &(id, v) in faps {
        f.set(id, (f.get(id).unwrap_or(0.0) + sign * v).round())?;
    }
    Ok(())
}

/// The text as espeak-ng reads it (markup checked and its face elements turned into marks), and its speech.
#[cfg(feature = "espeak")]
pub(crate) fn synthesize_text(
    text: &str,
    settings: &SpeakSettings,
) -> Result<(String, hypoface_espeak::Utterance), Error> {
    if crate::is_markup(text) {
        let ssml = crate::prepare_markup(text)?;
        let synth = hypoface_espeak::SynthOptions {
            ssml: true,
            ..settings.synth.clone()
        };
        let u = hypoface_espeak::synthesize(&ssml, &synth)?;
        Ok((ssml, u))
    } else {
        Ok((text.to_string(), hypoface_espeak::synthesize(text, &settings.synth)?))
    }
}

fn check_fps(fps: f64) -> Result<(), Error> {
    if fps > 0.0 && fps <= 240.0 {
        Ok(())
    } else {
        Err(Error::InvalidArgument(format!(
            "{fps} frames per second is not in (0, 240]"
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fap_file_and_its_wav_open_as_a_performance() {
        let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../fap-codec/tests/fixtures");
        let fap = fixtures.join("visemes_expressions.fap");
        let silent = Performance::open(&fap, None).unwrap();
        assert!(!silent.stream.frames.is_empty());
        assert!(silent.samples.is_empty());
        assert_eq!(silent.duration_ms(), silent.stream.duration_ms());
        // A WAV longer than the stream sets the duration; a stereo one is mixed down.
        let dir = std::env::temp_dir().join(format!("hypoface-perf-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let wav = dir.join("a.wav");
        let spec = hound::WavSpec {
            channels: 2,
            sample_rate: 8000,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut w = hound::WavWriter::create(&wav, spec).unwrap();
        let n = (silent.duration_ms() / 1000.0 * 8000.0) as usize + 8000;
        for k in 0..n {
            w.write_sample(1000i16).unwrap();
            w.write_sample(if k % 2 == 0 { 3000i16 } else { -1000 }).unwrap();
        }
        w.finalize().unwrap();
        let p = Performance::open(&fap, Some(&wav)).unwrap();
        assert_eq!(p.sample_rate, 8000);
        assert_eq!(p.samples.len(), n);
        assert!((p.duration_ms() - n as f64 / 8.0).abs() < 1e-9);
        assert_eq!(p.samples[0], 2000);
        assert_eq!(p.samples[1], 0);
        // The round trip through write_wav keeps the samples.
        let back = dir.join("b.wav");
        p.write_wav(&back).unwrap();
        let again = Performance::open(&fap, Some(&back)).unwrap();
        assert!(again.samples == p.samples, "the WAV round trip changed samples");
        // A missing file is an error naming it.
        let e = Performance::open(&dir.join("missing.fap"), None).unwrap_err();
        assert!(format!("{e:#}").contains("missing.fap"), "{e:#}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
