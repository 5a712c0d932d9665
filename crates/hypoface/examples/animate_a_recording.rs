//! A recorded voice and its transcript → the head's performance to that recording. The "recording" here is
//! espeak-ng speaking with another voice at another rate, written to a 48 kHz WAV and read back, as an app would
//! read its user's file; `hypoface::align_transcript` finds when each phoneme and word was said in it.
//!
//! `cargo run --release -p hypoface --example animate_a_recording`
use hypoface::espeak::{SynthOptions, synthesize};
use hypoface::lipsync::{read_recording, resample_mono};
use hypoface::{Face, Performance, SpeakSettings, align_transcript};

fn main() -> Result<(), hypoface::Error> {
    let text = "Bob met Pam by the map.";
    // Stands for the user's recording: another voice, slower, at another sample rate.
    let voice = SynthOptions {
        voice: Some("en-us+f2".into()),
        rate_wpm: Some(140),
        ..Default::default()
    };
    let u = synthesize(text, &voice)?;
    let x: Vec<f32> = u.samples.iter().map(|&s| s as f32 / 32768.0).collect();
    let x = resample_mono(&x, u.timeline.sample_rate, 48_000)?;
    let path = std::env::temp_dir().join(format!("hypoface-example-{}.wav", std::process::id()));
    write_wav(&path, &x, 48_000)?;

    let recording = read_recording(&path)?;
    let face = Face::default_head()?;
    let settings = SpeakSettings::default();
    let timeline = align_transcript(&recording, text, &settings, true)?;
    let performance = Performance::from_recording(&recording, &timeline, text, &settings, &face.geometry)?;
    // How far the aligned words are from where the recording's own voice said them.
    let worst_ms = timeline
        .timeline
        .words
        .iter()
        .zip(&u.timeline.words)
        .map(|(a, t)| (a.start_ms - t.start_ms).abs())
        .fold(0.0, f64::max);
    println!(
        "{} frames for a {:.2} s recording at {} Hz; voice {}, confidence {:.2}; words within {worst_ms:.0} ms of the truth",
        performance.stream.frames.len(),
        recording.duration_ms() / 1000.0,
        performance.sample_rate,
        timeline.voice.as_deref().unwrap_or("-"),
        timeline.confidence
    );
    std::fs::remove_file(&path).ok();
    Ok(())
}

fn write_wav(path: &std::path::Path, x: &[f32], rate: u32) -> Result<(), hypoface::Error> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: rate,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let err = |e: hound::Error| hypoface::Error::InvalidArgument(format!("{}: {e}", path.display()));
    let mut w = hound::WavWriter::create(path, spec).map_err(err)?;
    for &v in x {
        w.write_sample((v.clamp(-1.0, 1.0) * 32767.0) as i16).map_err(err)?;
    }
    w.finalize().map_err(err)
}
