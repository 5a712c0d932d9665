//! Recordings in: WAV (hound), FLAC (claxon) and Ogg Vorbis (lewton) of any rate and channel count, mixed down to
//! mono, and resampled with rubato's FFT resampler.

use std::path::Path;

use rubato::{FftFixedIn, Resampler};

use crate::LipsyncError;

/// The longest recording read (s): an hour and five minutes. Longer files are refused before they are decoded, so
/// memory stays bounded (an hour of 48 kHz stereo is 1.4 GB as floats).
pub const MAX_RECORDING_S: f64 = 3900.0;

/// A recording, mixed down to mono.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// Mono samples, full scale ±1.
    pub samples: Vec<f32>,
    /// Their rate, Hz.
    pub sample_rate: u32,
    /// Channels in the file.
    pub channels: u16,
}

impl Recording {
    /// Duration, ms.
    pub fn duration_ms(&self) -> f64 {
        self.samples.len() as f64 * 1000.0 / self.sample_rate.max(1) as f64
    }

    /// The samples as 16-bit PCM.
    pub fn to_i16(&self) -> Vec<i16> {
        self.samples
            .iter()
            .map(|&x| (x.clamp(-1.0, 1.0) * 32767.0).round() as i16)
            .collect()
    }
}

fn bad(path: &Path, message: impl Into<String>) -> LipsyncError {
    LipsyncError::Audio {
        path: path.display().to_string(),
        message: message.into(),
    }
}

fn check_length(path: &Path, frames: u64, rate: u32) -> Result<(), LipsyncError> {
    if rate == 0 {
        return Err(bad(path, "the sample rate is 0"));
    }
    let s = frames as f64 / rate as f64;
    if s > MAX_RECORDING_S {
        return Err(bad(
            path,
            format!(
                "{:.0} min long: recordings up to {:.0} min are read",
                s / 60.0,
                MAX_RECORDING_S / 60.0
            ),
        ));
    }
    Ok(())
}

fn mix(interleaved: &[f32], channels: usize) -> Vec<f32> {
    if channels <= 1 {
        return interleaved.to_vec();
    }
    interleaved
        .chunks_exact(channels)
        .map(|c| c.iter().sum::<f32>() / channels as f32)
        .collect()
}

/// Reads a WAV, FLAC or Ogg Vorbis file (by its first bytes, not its name) into mono. The file is read as it is
/// decoded, and one longer than [`MAX_RECORDING_S`] is refused from its header (WAV, FLAC) or as soon as the
/// decoded length passes it (a FLAC or Ogg stream that does not say its length), so memory stays bounded.
pub fn read_recording(path: &Path) -> Result<Recording, LipsyncError> {
    let io = |source| LipsyncError::Io {
        path: path.display().to_string(),
        source,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    read_recording_from(std::io::BufReader::new(file), path)
}

/// As [`read_recording`], from the file's bytes (`path` only names it in errors).
pub fn read_recording_bytes(bytes: &[u8], path: &Path) -> Result<Recording, LipsyncError> {
    read_recording_from(std::io::Cursor::new(bytes), path)
}

fn read_recording_from<R: std::io::Read + std::io::Seek>(mut r: R, path: &Path) -> Result<Recording, LipsyncError> {
    let mut magic = [0u8; 4];
    let mut got = 0;
    while got < 4 {
        match r.read(&mut magic[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) => return Err(bad(path, e.to_string())),
        }
    }
    r.seek(std::io::SeekFrom::Start(0))
        .map_err(|e| bad(path, e.to_string()))?;
    let rec = match &magic[..got] {
        b"RIFF" | b"RF64" => read_wav(r, path)?,
        b"fLaC" => read_flac(r, path)?,
        b"OggS" => read_ogg(r, path)?,
        m if m.len() == 4 => {
            return Err(bad(
                path,
                "not a WAV, FLAC or Ogg Vorbis file (its first bytes say neither)",
            ));
        }
        _ => return Err(bad(path, "the file is empty or shorter than a header")),
    };
    if rec.samples.is_empty() {
        return Err(bad(path, "the file holds no samples"));
    }
    if rec.samples.iter().any(|x| !x.is_finite()) {
        return Err(bad(path, "the file holds samples that are not numbers"));
    }
    Ok(rec)
}

fn read_wav<R: std::io::Read>(input: R, path: &Path) -> Result<Recording, LipsyncError> {
    let mut r = hound::WavReader::new(input).map_err(|e| bad(path, format!("WAV: {e}")))?;
    let spec = r.spec();
    check_length(path, r.duration() as u64, spec.sample_rate)?;
    let channels = spec.channels.max(1) as usize;
    let interleaved: Vec<f32> = match spec.sample_format {
        hound::SampleFormat::Float => r
            .samples::<f32>()
            .collect::<Result<_, _>>()
            .map_err(|e| bad(path, format!("WAV: {e}")))?,
        hound::SampleFormat::Int => {
            let scale = 1.0 / (1u64 << (spec.bits_per_sample.clamp(1, 32) - 1)) as f32;
            r.samples::<i32>()
                .map(|s| s.map(|v| v as f32 * scale))
                .collect::<Result<_, _>>()
                .map_err(|e| bad(path, format!("WAV: {e}")))?
        }
    };
    Ok(Recording {
        samples: mix(&interleaved, channels),
        sample_rate: spec.sample_rate,
        channels: spec.channels,
    })
}

fn read_flac<R: std::io::Read>(input: R, path: &Path) -> Result<Recording, LipsyncError> {
    let mut r = claxon::FlacReader::new(input).map_err(|e| bad(path, format!("FLAC: {e}")))?;
    let info = r.streaminfo();
    check_length(path, info.samples.unwrap_or(0), info.sample_rate)?;
    let scale = 1.0 / (1u64 << (info.bits_per_sample.clamp(1, 32) - 1)) as f32;
    // A stream that does not say its length is checked as it is decoded.
    let max_values = (MAX_RECORDING_S * info.sample_rate as f64) as u64 * info.channels.max(1) as u64;
    let mut interleaved: Vec<f32> = Vec::new();
    for v in r.samples() {
        interleaved.push(v.map_err(|e| bad(path, format!("FLAC: {e}")))? as f32 * scale);
        if interleaved.len() as u64 > max_values {
            check_length(
                path,
                interleaved.len() as u64 / info.channels.max(1) as u64,
                info.sample_rate,
            )?;
        }
    }
    Ok(Recording {
        samples: mix(&interleaved, info.channels.max(1) as usize),
        sample_rate: info.sample_rate,
        channels: info.channels as u16,
    })
}

fn read_ogg<R: std::io::Read + std::io::Seek>(input: R, path: &Path) -> Result<Recording, LipsyncError> {
    let mut r = lewton::inside_ogg::OggStreamReader::new(input).map_err(|e| bad(path, format!("Ogg Vorbis: {e}")))?;
    let rate = r.ident_hdr.audio_sample_rate;
    let channels = r.ident_hdr.audio_channels.max(1) as usize;
    let max_frames = (MAX_RECORDING_S * rate as f64) as usize;
    let mut mono = Vec::new();
    while let Some(packet) = r
        .read_dec_packet_itl()
        .map_err(|e| bad(path, format!("Ogg Vorbis: {e}")))?
    {
        let f: Vec<f32> = packet.iter().map(|&s| s as f32 / 32768.0).collect();
        mono.extend(mix(&f, channels));
        if mono.len() > max_frames {
            check_length(path, mono.len() as u64, rate)?;
        }
    }
    Ok(Recording {
        samples: mono,
        sample_rate: rate,
        channels: channels as u16,
    })
}

/// Resamples mono `samples` from `from_hz` to `to_hz` (rubato's synchronous FFT resampler; the output is trimmed
/// of the resampler's delay, so time 0 stays time 0).
pub fn resample_mono(samples: &[f32], from_hz: u32, to_hz: u32) -> Result<Vec<f32>, LipsyncError> {
    if from_hz == to_hz {
        return Ok(samples.to_vec());
    }
    if from_hz == 0 || to_hz == 0 {
        return Err(LipsyncError::InvalidArgument("a sample rate of 0".into()));
    }
    let err = |e: &dyn std::fmt::Display| LipsyncError::InvalidArgument(format!("resampling: {e}"));
    let chunk = 1024;
    let mut r = FftFixedIn::<f32>::new(from_hz as usize, to_hz as usize, chunk, 2, 1).map_err(|e| err(&e))?;
    let delay = r.output_delay();
    let expected = (samples.len() as f64 * to_hz as f64 / from_hz as f64).round() as usize;
    let mut out = Vec::with_capacity(expected + delay + chunk);
    let mut pos = 0;
    while pos + r.input_frames_next() <= samples.len() {
        let n = r.input_frames_next();
        let o = r.process(&[&samples[pos..pos + n]], None).map_err(|e| err(&e))?;
        out.extend_from_slice(&o[0]);
        pos += n;
    }
    if pos < samples.len() {
        let o = r.process_partial(Some(&[&samples[pos..]]), None).map_err(|e| err(&e))?;
        out.extend_from_slice(&o[0]);
    }
    // Flush the delay line.
    while out.len() < expected + delay {
        let o = r.process_partial::<&[f32]>(None, None).map_err(|e| err(&e))?;
        if o[0].is_empty() {
            break;
        }
        out.extend_from_slice(&o[0]);
    }
    let mut out: Vec<f32> = out.into_iter().skip(delay).collect();
    out.resize(expected, 0.0);
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A WAV file's bytes: integer PCM, `interleaved` samples.
    fn wav_bytes(channels: u16, sample_rate: u32, bits_per_sample: u16, interleaved: &[i32]) -> Vec<u8> {
        let mut buf = std::io::Cursor::new(Vec::new());
        let spec = hound::WavSpec {
            channels,
            sample_rate,
            bits_per_sample,
            sample_format: hound::SampleFormat::Int,
        };
        let mut w = hound::WavWriter::new(&mut buf, spec).unwrap();
        for &v in interleaved {
            w.write_sample(v).unwrap();
        }
        w.finalize().unwrap();
        buf.into_inner()
    }

    #[test]
    fn resampling_keeps_time_and_pitch() {
        // A 1 kHz tone with a click at 0.5 s, 44.1 kHz → 16 kHz.
        let n = 44_100;
        let mut x: Vec<f32> = (0..n)
            .map(|i| 0.2 * (2.0 * std::f32::consts::PI * 1000.0 * i as f32 / 44_100.0).sin())
            .collect();
        x[22_050] = 1.0;
        let y = resample_mono(&x, 44_100, 16_000).unwrap();
        // A length that is a whole number of the resampler's chunks.
        assert_eq!(resample_mono(&vec![0.1; 2048], 22_050, 16_000).unwrap().len(), 1486);
        assert_eq!(y.len(), 16_000);
        let peak = y
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
            .unwrap()
            .0;
        assert!((peak as i64 - 8000).abs() <= 2, "click at {peak}");
        // Upward zero crossings of the tone over 0.9875 s: one per period.
        let crossings = y[100..15_900].windows(2).filter(|w| w[0] < 0.0 && w[1] >= 0.0).count();
        assert!((crossings as i64 - 987).abs() <= 3, "{crossings}");
    }

    #[test]
    fn bad_files_are_named_errors() {
        let p = Path::new("x.wav");
        for bytes in [
            &b""[..],
            b"RIF",
            b"hello world",
            b"RIFF\0\0\0\0WAVEfmt ",
            b"fLaC\0\0",
            b"OggS\0",
        ] {
            let e = read_recording_bytes(bytes, p).unwrap_err();
            assert!(e.to_string().contains("x.wav"), "{e}");
        }
    }

    #[test]
    fn a_two_hour_file_is_refused_from_its_header() {
        // A WAV header for 2 h of 8 kHz mono 16-bit (115.2 MB of data), followed by only a few samples: the
        // reader refuses it before decoding anything.
        let data_len: u32 = 2 * 3600 * 8000 * 2;
        let mut h = Vec::new();
        h.extend_from_slice(b"RIFF");
        h.extend_from_slice(&(36 + data_len).to_le_bytes());
        h.extend_from_slice(b"WAVEfmt ");
        h.extend_from_slice(&16u32.to_le_bytes());
        h.extend_from_slice(&1u16.to_le_bytes()); // PCM
        h.extend_from_slice(&1u16.to_le_bytes()); // mono
        h.extend_from_slice(&8000u32.to_le_bytes());
        h.extend_from_slice(&16_000u32.to_le_bytes());
        h.extend_from_slice(&2u16.to_le_bytes());
        h.extend_from_slice(&16u16.to_le_bytes());
        h.extend_from_slice(b"data");
        h.extend_from_slice(&data_len.to_le_bytes());
        h.extend_from_slice(&[0u8; 64]);
        let e = read_recording_bytes(&h, Path::new("long.wav")).unwrap_err().to_string();
        assert!(e.contains("long.wav") && e.contains("120 min long"), "{e}");
    }

    #[test]
    fn truncated_and_damaged_files_are_errors_not_panics() {
        let samples: Vec<i32> = (0..400).map(|i| i * 37 % 2000).collect();
        let good = wav_bytes(1, 8000, 16, &samples);
        for n in 0..good.len() {
            let _ = read_recording_bytes(&good[..n], Path::new("t.wav"));
        }
        // Flipped bytes in the header and data (a deterministic walk), and the other formats' magic on WAV bytes.
        let mut x = 0x2545_f491_u32;
        for _ in 0..2000 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let mut bad = good.clone();
            let at = x as usize % bad.len();
            bad[at] ^= (x >> 24) as u8 | 1;
            if let Ok(r) = read_recording_bytes(&bad, Path::new("t.wav")) {
                assert!(r.samples.iter().all(|v| v.is_finite()));
            }
        }
        for magic in [b"fLaC", b"OggS"] {
            let mut bad = good.clone();
            bad[..4].copy_from_slice(magic);
            assert!(read_recording_bytes(&bad, Path::new("t.wav")).is_err());
        }
    }

    #[test]
    fn wav_any_rate_and_channels_mixes_to_mono() {
        let samples: Vec<i32> = (0..4800)
            .flat_map(|i| [if i % 2 == 0 { 4_194_304 } else { 0 }, 4_194_304])
            .collect();
        let bytes = wav_bytes(2, 48_000, 24, &samples);
        let r = read_recording_bytes(&bytes, Path::new("a.wav")).unwrap();
        assert_eq!((r.sample_rate, r.channels, r.samples.len()), (48_000, 2, 4800));
        assert!((r.samples[0] - 0.5).abs() < 1e-6 && (r.samples[1] - 0.25).abs() < 1e-6);
        assert!((r.duration_ms() - 100.0).abs() < 1e-9);
    }
}
