//! `hypoface phonemes`, `hypoface voices`, `hypoface speak`, `hypoface bench speech`.

use crate::median;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use anyhow::Context as _;
use clap::Args;
use hypoface::espeak::{SynthOptions, synthesize, synthesize_chunks, voices};
use hypoface::lipsync::{CoarticulationParams, LIP_PARAMETER_NAMES, LipTable, Timeline, coarticulate};
use serde::Serialize;

/// Voice options shared by the speech commands.
#[derive(Args, Clone)]
pub struct VoiceArgs {
    /// Voice name, identifier or language (`hypoface voices` lists them).
    #[arg(long)]
    voice: Option<String>,
    /// Speaking rate, words per minute (80-450).
    #[arg(long)]
    rate: Option<u32>,
    /// Pitch, 0-100.
    #[arg(long)]
    pitch: Option<u32>,
    /// Treat the text as SSML (`<mark name="x"/>` gives marks).
    #[arg(long)]
    ssml: bool,
}

impl VoiceArgs {
    fn options(&self) -> SynthOptions {
        SynthOptions {
            voice: self.voice.clone(),
            rate_wpm: self.rate,
            pitch: self.pitch,
            ssml: self.ssml,
        }
    }
}

/// Arguments of `hypoface phonemes`.
#[derive(Args)]
pub struct PhonemesArgs {
    /// The text to speak.
    text: String,
    #[command(flatten)]
    voice: VoiceArgs,
    /// Add coarticulated lip-shape tracks sampled at this many frames per second.
    #[arg(long)]
    tracks: Option<f64>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Arguments of `hypoface speak`.
#[derive(Args)]
pub struct SpeakArgs {
    /// The text to speak.
    text: String,
    #[command(flatten)]
    voice: VoiceArgs,
    /// Write the audio here (16-bit mono WAV).
    #[arg(long)]
    wav: PathBuf,
}

/// Arguments of `hypoface bench speech`.
#[derive(Args)]
pub struct BenchSpeechArgs {
    /// Timed runs (medians are reported).
    #[arg(long, default_value_t = 5)]
    runs: usize,
    /// The peer to compare with (openfacefx 0.24 from PyPI: `pip install openfacefx==0.24`).
    #[arg(long, default_value = "openfacefx")]
    peer: String,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Serialize)]
struct PhonemeJson<'a> {
    symbol: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    ipa: Option<&'a str>,
    start_ms: f64,
    end_ms: f64,
    viseme: u8,
    sapi_viseme: Option<u8>,
    oculus: &'a str,
    word: Option<&'a str>,
}

#[derive(Serialize)]
struct TracksJson {
    fps: f64,
    parameters: [&'static str; 8],
    frames: Vec<[u8; 8]>,
}

#[derive(Serialize)]
struct TimelineJson<'a> {
    sample_rate: u32,
    duration_ms: f64,
    phonemes: Vec<PhonemeJson<'a>>,
    words: &'a [hypoface::lipsync::WordSpan],
    marks: &'a [hypoface::lipsync::Mark],
    unknown: &'a [String],
    approximated: &'a [String],
    #[serde(skip_serializing_if = "Option::is_none")]
    tracks: Option<TracksJson>,
}

/// The `hypoface phonemes --json` shape (also `timeline.json` of `hypoface say`).
pub fn timeline_json(tl: &Timeline, tracks: Option<&hypoface::lipsync::LipTracks>) -> anyhow::Result<String> {
    let j = TimelineJson {
        sample_rate: tl.sample_rate,
        duration_ms: tl.duration_ms,
        phonemes: tl
            .phonemes
            .iter()
            .map(|p| PhonemeJson {
                symbol: &p.symbol,
                ipa: p.ipa.as_deref(),
                start_ms: p.start_ms,
                end_ms: p.end_ms,
                viseme: p.viseme,
                sapi_viseme: p.sapi_viseme,
                oculus: p.oculus,
                word: p.word.and_then(|w| tl.words.get(w)).map(|w| w.text.as_str()),
            })
            .collect(),
        words: &tl.words,
        marks: &tl.marks,
        unknown: &tl.unknown,
        approximated: &tl.approximated,
        tracks: tracks.map(|t| TracksJson {
            fps: t.fps,
            parameters: LIP_PARAMETER_NAMES,
            frames: t.frames.iter().map(|f| f.to_array()).collect(),
        }),
    };
    Ok(serde_json::to_string(&j)?)
}

/// `hypoface phonemes`.
pub fn phonemes(a: &PhonemesArgs) -> anyhow::Result<ExitCode> {
    let u = synthesize(&a.text, &a.voice.options())?;
    let tracks = match a.tracks {
        Some(fps) => Some(coarticulate(
            &u.timeline,
            &LipTable::builtin(),
            &CoarticulationParams::builtin(),
            fps,
            Some(&u.samples),
        )?),
        None => None,
    };
    if a.json {
        println!("{}", timeline_json(&u.timeline, tracks.as_ref())?);
    } else {
        use std::io::Write as _;
        let mut o = std::io::stdout().lock();
        for p in &u.timeline.phonemes {
            writeln!(
                o,
                "{:9.1} {:9.1}  {:4}  {:5}  viseme {:2} {}",
                p.start_ms,
                p.end_ms,
                p.symbol,
                p.ipa.as_deref().map(|i| format!("/{i}/")).unwrap_or_default(),
                p.viseme,
                p.oculus
            )?;
        }
        writeln!(o, "{:.1} ms; unknown: {:?}", u.timeline.duration_ms, u.timeline.unknown)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// `hypoface voices`.
pub fn list_voices() -> anyhow::Result<ExitCode> {
    for v in voices()? {
        println!("{:24} {:28} {}", v.identifier, v.name, v.languages.join(","));
    }
    Ok(ExitCode::SUCCESS)
}

/// Writes text's speech to a WAV file piece by piece.
pub fn write_wav(text: &str, opts: &SynthOptions, path: &Path) -> anyhow::Result<Timeline> {
    let spec = hound::WavSpec {
        channels: 1,
        sample_rate: hypoface::espeak::ESPEAK_SAMPLE_RATE,
        bits_per_sample: 16,
        sample_format: hound::SampleFormat::Int,
    };
    let mut w = hound::WavWriter::create(path, spec).with_context(|| format!("{}", path.display()))?;
    let mut tl = Timeline::default();
    let mut err = None;
    synthesize_chunks(text, opts, |u, offset| {
        for s in &u.samples {
            if let Err(e) = w.write_sample(*s) {
                err = Some(e);
                break;
            }
        }
        tl.append(u.timeline, offset);
        Ok(())
    })?;
    if let Some(e) = err {
        return Err(e).with_context(|| format!("{}", path.display()));
    }
    w.finalize().with_context(|| format!("{}", path.display()))?;
    Ok(tl)
}

/// `hypoface speak`.
pub fn speak(a: &SpeakArgs) -> anyhow::Result<ExitCode> {
    let tl = write_wav(&a.text, &a.voice.options(), &a.wav)?;
    println!(
        "{}: {:.1} ms of speech, {} phonemes",
        a.wav.display(),
        tl.duration_ms,
        tl.phonemes.len()
    );
    Ok(ExitCode::SUCCESS)
}

/// A paragraph of about ten seconds of speech.
pub const BENCH_PARAGRAPH: &str = "The talking head reads this paragraph aloud. Every phoneme becomes a viseme, every \
viseme a mouth shape, and every mouth shape a set of facial animation parameters that move the feature points of \
the face.";

#[derive(Serialize)]
struct BenchSpeechJson {
    text_chars: usize,
    audio_ms: f64,
    runs: usize,
    ours_in_process_ms: f64,
    ours_process_ms: f64,
    peer: String,
    peer_process_ms: Option<f64>,
    ratio_process: Option<f64>,
}

/// `hypoface bench speech`.
pub fn bench_speech(a: &BenchSpeechArgs) -> anyhow::Result<ExitCode> {
    anyhow::ensure!(a.runs > 0, "runs must be > 0");
    let opts = SynthOptions::default();
    let (table, params) = (LipTable::builtin(), CoarticulationParams::builtin());
    let mut in_process = Vec::new();
    let mut audio_ms = 0.0;
    for _ in 0..a.runs + 1 {
        let t0 = Instant::now();
        let u = synthesize(BENCH_PARAGRAPH, &opts)?;
        let tr = coarticulate(&u.timeline, &table, &params, 60.0, Some(&u.samples))?;
        in_process.push(t0.elapsed().as_secs_f64() * 1e3);
        audio_ms = u.timeline.duration_ms;
        anyhow::ensure!(!tr.frames.is_empty() && !u.samples.is_empty(), "no output");
    }
    in_process.remove(0);
    let tmp = std::env::temp_dir().join(format!("hypoface-bench-{}", std::process::id()));
    std::fs::create_dir_all(&tmp)?;
    let me = std::env::current_exe()?;
    let mut ours_proc = Vec::new();
    for _ in 0..a.runs {
        let t0 = Instant::now();
        let out = Command::new(&me)
            .args(["phonemes", BENCH_PARAGRAPH, "--tracks", "60", "--json"])
            .output()?;
        ours_proc.push(t0.elapsed().as_secs_f64() * 1e3);
        anyhow::ensure!(out.status.success(), "hypoface phonemes failed");
        std::fs::write(tmp.join("ours.json"), &out.stdout)?;
    }
    let duration_s = format!("{:.3}", audio_ms / 1000.0);
    let mut peer_times = Vec::new();
    for _ in 0..a.runs {
        let t0 = Instant::now();
        let r = Command::new(&a.peer)
            .args([
                "naive",
                "--text",
                BENCH_PARAGRAPH,
                "--duration",
                &duration_s,
                "--fps",
                "60",
                "-o",
            ])
            .arg(tmp.join("peer.json"))
            .output();
        match r {
            Ok(o) if o.status.success() => peer_times.push(t0.elapsed().as_secs_f64() * 1e3),
            Ok(o) => {
                eprintln!("peer {} failed: {}", a.peer, String::from_utf8_lossy(&o.stderr));
                break;
            }
            Err(e) => {
                eprintln!(
                    "peer {} not run: {e} (install it with `pip install openfacefx==0.24`)",
                    a.peer
                );
                break;
            }
        }
    }
    let _ = std::fs::remove_dir_all(&tmp);
    let peer_ms = (!peer_times.is_empty()).then(|| median(peer_times));
    let ours_ms = median(ours_proc);
    let j = BenchSpeechJson {
        text_chars: BENCH_PARAGRAPH.len(),
        audio_ms,
        runs: a.runs,
        ours_in_process_ms: median(in_process),
        ours_process_ms: ours_ms,
        peer: a.peer.clone(),
        peer_process_ms: peer_ms,
        ratio_process: peer_ms.map(|p| p / ours_ms),
    };
    if a.json {
        println!("{}", serde_json::to_string(&j)?);
    } else {
        println!(
            "{:.1} s of speech: ours {:.1} ms in process, {:.1} ms as a process (audio + timeline + 60 fps tracks); {} {} ms (curves only); ratio {}",
            audio_ms / 1000.0,
            j.ours_in_process_ms,
            ours_ms,
            a.peer,
            peer_ms.map(|p| format!("{p:.1}")).unwrap_or_else(|| "n/a".into()),
            j.ratio_process
                .map(|r| format!("{r:.1}x"))
                .unwrap_or_else(|| "n/a".into())
        );
    }
    Ok(ExitCode::SUCCESS)
}
