//! The playback clock. With an audio device the sound card's progress through the samples (rodio's position, which
//! advances as the output stream pulls samples) is the clock the animation follows; without one the player plays
//! silently on a wall clock and says so.

use std::num::NonZero;
use std::time::{Duration, Instant};

/// Where playback time comes from.
pub enum ClockSource {
    /// The audio output stream.
    Audio {
        /// The open output stream; dropping it stops the sound.
        _sink: rodio::MixerDeviceSink,
        /// The queue playing the current performance.
        player: rodio::Player,
    },
    /// No audio device: a monotonic wall clock.
    Wall {
        /// Why there is no audio.
        reason: String,
    },
}

/// How far the audio position may run ahead of the wall clock before the output counts as clockless, ms. Real
/// devices run ahead by their buffer (tens of ms).
const CLOCKLESS_LEAD_MS: f64 = 200.0;

/// Plays 200 ms of silence and looks after 80 ms: a device that has already taken all of it keeps no time.
fn has_clock(player: &rodio::Player) -> bool {
    let (Some(ch), Some(rate)) = (NonZero::new(1u16), NonZero::new(22050u32)) else {
        return false;
    };
    player.append(rodio::buffer::SamplesBuffer::new(ch, rate, vec![0.0f32; 4410]));
    std::thread::sleep(Duration::from_millis(80));
    let ok = !player.empty();
    player.clear();
    ok
}

/// Play, pause and seek over one performance of `duration_ms`.
pub struct PlaybackClock {
    source: ClockSource,
    duration_ms: f64,
    has_audio: bool,
    playing: bool,
    /// Wall clock: position at `since`, and when that was.
    wall_ms: f64,
    since: Instant,
    /// The durations (ms) of the sources queued in the audio player, in order: a streamed performance appends one
    /// per sentence, and the player's position counts from the start of the source it is on.
    sources_ms: Vec<f64>,
}

impl PlaybackClock {
    /// Opens the default audio output; falls back to the wall clock (never fails).
    pub fn open(muted: bool) -> PlaybackClock {
        let source = if muted {
            ClockSource::Wall {
                reason: "audio off (--mute)".into(),
            }
        } else {
            match rodio::DeviceSinkBuilder::open_default_sink() {
                Ok(mut sink) => {
                    sink.log_on_drop(false);
                    let player = rodio::Player::connect_new(sink.mixer());
                    if has_clock(&player) {
                        ClockSource::Audio { _sink: sink, player }
                    } else {
                        ClockSource::Wall {
                            reason: "the audio device has no clock (a null device?)".into(),
                        }
                    }
                }
                Err(e) => ClockSource::Wall {
                    reason: format!("no audio device ({e})"),
                },
            }
        };
        PlaybackClock {
            source,
            duration_ms: 0.0,
            has_audio: false,
            playing: false,
            wall_ms: 0.0,
            since: Instant::now(),
            sources_ms: Vec::new(),
        }
    }

    /// `None` when sound plays; otherwise why the player is silent.
    pub fn silent_reason(&self) -> Option<&str> {
        match &self.source {
            ClockSource::Audio { .. } => None,
            ClockSource::Wall { reason } => Some(reason),
        }
    }

    /// Whether the audio device drives the clock for what is loaded.
    pub fn audio_driven(&self) -> bool {
        self.has_audio && matches!(self.source, ClockSource::Audio { .. })
    }

    /// Loads mono samples (may be empty) for a performance of `duration_ms` and starts playing from 0.
    pub fn load(&mut self, samples: &[i16], sample_rate: u32, duration_ms: f64) {
        self.duration_ms = duration_ms.max(0.0);
        self.has_audio = false;
        self.sources_ms.clear();
        if let ClockSource::Audio { player, .. } = &self.source {
            player.clear();
            if let (Some(ch), Some(rate)) = (NonZero::new(1u16), NonZero::new(sample_rate))
                && !samples.is_empty()
            {
                let data: Vec<f32> = samples.iter().map(|&s| s as f32 / 32768.0).collect();
                player.append(rodio::buffer::SamplesBuffer::new(ch, rate, data));
                self.sources_ms
                    .push(samples.len() as f64 * 1000.0 / f64::from(sample_rate));
                self.has_audio = true;
            }
            player.play();
        }
        self.wall_ms = 0.0;
        self.since = Instant::now();
        self.playing = true;
    }

    /// Extends what is loaded by `samples` (the next sentence of a streamed performance), now `duration_ms` long in
    /// all: the audio queues them after what it plays, the clock runs on into them.
    pub fn extend(&mut self, samples: &[i16], sample_rate: u32, duration_ms: f64) {
        self.duration_ms = duration_ms.max(self.duration_ms);
        if let ClockSource::Audio { player, .. } = &self.source
            && self.has_audio
            && let (Some(ch), Some(rate)) = (NonZero::new(1u16), NonZero::new(sample_rate))
            && !samples.is_empty()
        {
            let data: Vec<f32> = samples.iter().map(|&s| s as f32 / 32768.0).collect();
            player.append(rodio::buffer::SamplesBuffer::new(ch, rate, data));
            self.sources_ms
                .push(samples.len() as f64 * 1000.0 / f64::from(sample_rate));
        }
    }

    /// Whether it is playing (not paused, not at the end).
    pub fn is_playing(&self) -> bool {
        self.playing && self.position_ms() < self.duration_ms
    }

    /// Current position, ms, in [0, duration].
    pub fn position_ms(&self) -> f64 {
        let t = match &self.source {
            ClockSource::Audio { player, .. } if self.has_audio => {
                if player.empty() {
                    self.duration_ms
                } else {
                    // The sources before the one playing are done.
                    let done = self.sources_ms.len().saturating_sub(player.len());
                    self.sources_ms[..done].iter().sum::<f64>() + player.get_pos().as_secs_f64() * 1000.0
                }
            }
            _ => self.wall_position_ms(),
        };
        t.clamp(0.0, self.duration_ms)
    }

    /// Where the wall clock says playback is.
    fn wall_position_ms(&self) -> f64 {
        if self.playing {
            self.wall_ms + self.since.elapsed().as_secs_f64() * 1000.0
        } else {
            self.wall_ms
        }
    }

    /// Checks the audio clock against the wall clock once a frame. An output that takes samples much faster than
    /// real time has no clock of its own (ALSA's `null` device, for one): the player then closes it and goes on
    /// silently on the wall clock from where playback should be.
    pub fn check(&mut self) {
        if !self.audio_driven() || !self.playing {
            return;
        }
        let wall = self.wall_position_ms();
        let audio = self.position_ms();
        if audio - wall > CLOCKLESS_LEAD_MS {
            self.wall_ms = wall.min(self.duration_ms);
            self.since = Instant::now();
            self.source = ClockSource::Wall {
                reason: format!(
                    "the audio device took {audio:.0} ms of sound in {wall:.0} ms: it has no clock (a null device?)"
                ),
            };
        }
    }

    /// Pauses.
    pub fn pause(&mut self) {
        self.wall_ms = self.position_ms();
        self.since = Instant::now();
        self.playing = false;
        if let ClockSource::Audio { player, .. } = &self.source {
            player.pause();
        }
    }

    /// Resumes (from the start when at the end).
    pub fn play(&mut self) {
        if self.position_ms() >= self.duration_ms {
            self.seek(0.0);
        }
        self.since = Instant::now();
        self.playing = true;
        if let ClockSource::Audio { player, .. } = &self.source {
            player.play();
        }
    }

    /// Jumps to `t_ms`.
    pub fn seek(&mut self, t_ms: f64) {
        let t = t_ms.clamp(0.0, self.duration_ms);
        self.wall_ms = t;
        self.since = Instant::now();
        if let ClockSource::Audio { player, .. } = &self.source
            && self.has_audio
        {
            if player.empty() {
                // Played to the end: the source is gone. Reloading is the caller's job (it has the samples).
                return;
            }
            if let Err(e) = player.try_seek(Duration::from_secs_f64(t / 1000.0)) {
                eprintln!("hypoface: seeking the audio: {e}");
            }
        }
    }

    /// Whether a seek needs the samples loaded again: the audio played to its end, or it is queued in several
    /// sources (a streamed performance), which a seek cannot cross.
    pub fn needs_reload(&self) -> bool {
        match &self.source {
            ClockSource::Audio { player, .. } => self.has_audio && (player.empty() || self.sources_ms.len() > 1),
            ClockSource::Wall { .. } => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_wall_clock_plays_pauses_seeks_and_stops_at_the_end() {
        let mut c = PlaybackClock::open(true);
        assert!(c.silent_reason().is_some_and(|r| r.contains("--mute")));
        c.load(&[], 22050, 200.0);
        assert!(c.is_playing());
        std::thread::sleep(Duration::from_millis(30));
        let t = c.position_ms();
        assert!(t >= 25.0, "{t}");
        c.pause();
        let held = c.position_ms();
        std::thread::sleep(Duration::from_millis(20));
        assert_eq!(c.position_ms(), held);
        assert!(!c.is_playing());
        c.seek(150.0);
        assert_eq!(c.position_ms(), 150.0);
        c.seek(1e9);
        assert_eq!(c.position_ms(), 200.0);
        c.play();
        // Play at the end starts over.
        assert!(c.position_ms() < 50.0);
        std::thread::sleep(Duration::from_millis(260));
        assert_eq!(c.position_ms(), 200.0);
        assert!(!c.is_playing());
    }

    #[test]
    fn a_streamed_performance_extends_the_clock_and_a_seek_stops_where_the_synthesis_is() {
        let mut c = PlaybackClock::open(true);
        c.load(&[0; 2205], 22050, 100.0);
        c.pause();
        c.seek(1e9);
        assert_eq!(c.position_ms(), 100.0, "the first sentence is all there is yet");
        c.extend(&[0; 4410], 22050, 300.0);
        assert_eq!(c.position_ms(), 100.0);
        c.seek(250.0);
        assert_eq!(c.position_ms(), 250.0);
        assert!(!c.needs_reload(), "the wall clock has no sources to reload");
        c.play();
        std::thread::sleep(Duration::from_millis(80));
        assert_eq!(c.position_ms(), 300.0);
    }
}
