//! Behaviour around the speech (the paper's §1): blinks (every 2–10 s, and at phrase pauses), small head nods on the
//! long stressed-looking vowels of words, an eyebrow raise on questions, and idle breathing and gaze micro-motion —
//! all as FAPs (19–22, 31–36, 23–26, 48–50), so they land in the `.fap` file too. Deterministic for a given text.

use hypoface_speech::Timeline;

/// Raised-cosine bump: 1 at `centre`, 0 beyond ±`half_width` (seconds).
fn bump(t: f64, centre: f64, half_width: f64) -> f64 {
    let d = ((t - centre) / half_width).abs();
    if d >= 1.0 {
        0.0
    } else {
        0.5 * (1.0 + (std::f64::consts::PI * d).cos())
    }
}

/// A tiny deterministic generator (SplitMix64), seeded from the text.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Planned behaviour events for one utterance.
pub struct Behaviour {
    blinks_s: Vec<f64>,
    nods_s: Vec<f64>,
    questions_s: Vec<(f64, f64)>,
    saccades: Vec<(f64, f64, f64)>,
}

impl Behaviour {
    /// Plans blinks, nods, brow raises and gaze shifts over `timeline` for `text`.
    pub fn plan(text: &str, timeline: &Timeline) -> Behaviour {
        let seed = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
            (h ^ b as u64).wrapping_mul(0x100_0000_01b3)
        });
        let mut rng = Rng(seed);
        let dur = timeline.duration_ms / 1000.0;
        let mut blinks_s = Vec::new();
        let mut t = 0.3 + rng.next() * 0.9;
        while t < dur {
            blinks_s.push(t);
            t += 2.0 + rng.next() * 8.0;
        }
        // Blink at phrase pauses as well.
        for p in &timeline.phonemes {
            if p.symbol == "_:" && p.end_ms - p.start_ms >= 100.0 {
                blinks_s.push(p.start_ms / 1000.0 + 0.05);
            }
        }
        blinks_s.sort_by(f64::total_cmp);
        // A nod on the longest vowel of each longer word.
        let mut nods_s = Vec::new();
        for w in 0..timeline.words.len() {
            let best = timeline
                .phonemes
                .iter()
                .filter(|p| p.word == Some(w) && (10..=14).contains(&p.viseme))
                .max_by(|a, b| (a.end_ms - a.start_ms).total_cmp(&(b.end_ms - b.start_ms)));
            if let Some(p) = best
                && p.end_ms - p.start_ms >= 110.0
            {
                nods_s.push((p.start_ms + p.end_ms) / 2000.0);
            }
        }
        // Brows up over the words of a question (from the last sentence end before the '?' to the '?').
        let chars: Vec<char> = text.chars().collect();
        let mut questions_s = Vec::new();
        let mut sentence_start = 0usize;
        for (i, c) in chars.iter().enumerate() {
            if matches!(c, '.' | '!' | '?') {
                if *c == '?' {
                    let ws: Vec<&hypoface_speech::WordSpan> = timeline
                        .words
                        .iter()
                        .filter(|w| w.text_position > sentence_start && w.text_position <= i + 1)
                        .collect();
                    if let (Some(first), Some(last)) = (ws.first(), ws.last()) {
                        questions_s.push((first.start_ms / 1000.0, last.start_ms / 1000.0 + 0.4));
                    }
                }
                sentence_start = i + 1;
            }
        }
        let mut saccades = Vec::new();
        let mut t = 0.0;
        while t < dur {
            saccades.push((t, (rng.next() - 0.5) * 2.0, (rng.next() - 0.5) * 2.0));
            t += 0.8 + rng.next() * 1.6;
        }
        Behaviour {
            blinks_s,
            nods_s,
            questions_s,
            saccades,
        }
    }

    /// The behaviour FAPs at time `t` seconds: (FAP number, value).
    pub fn faps(&self, t: f64) -> Vec<(u8, f32)> {
        let mut out = Vec::new();
        let blink = self
            .blinks_s
            .iter()
            .map(|&c| bump(t, c + 0.075, 0.075))
            .fold(0.0, f64::max);
        if blink > 0.0 {
            let v = (blink * 1024.0) as f32;
            out.extend([(19, v), (20, v), (21, v * 0.2), (22, v * 0.2)]);
        }
        // Breathing: a slow pitch; nods: a small dip down and back.
        let nod: f64 = self.nods_s.iter().map(|&c| bump(t, c, 0.18)).sum();
        let pitch = 600.0 * (std::f64::consts::TAU * 0.25 * t).sin() + 3500.0 * nod;
        out.push((48, pitch as f32));
        out.push((49, (900.0 * (std::f64::consts::TAU * 0.11 * t).sin()) as f32));
        // Brows: up over a question, easing in and out over 0.15 s.
        let brows = self
            .questions_s
            .iter()
            .map(|&(a, b)| {
                if t < a {
                    bump(t, a, 0.15)
                } else if t > b {
                    bump(t, b, 0.15)
                } else {
                    1.0
                }
            })
            .fold(0.0, f64::max);
        if brows > 0.0 {
            let v = (brows * 120.0) as f32;
            out.extend([
                (31, v),
                (32, v),
                (33, v * 1.2),
                (34, v * 1.2),
                (35, v * 0.8),
                (36, v * 0.8),
            ]);
        }
        // Gaze: hold each fixation, with a fast move between them.
        if let Some(&(_, yaw, pitch)) = self.saccades.iter().rev().find(|s| s.0 <= t) {
            let (y, p) = ((yaw * 2500.0) as f32, (pitch * 1500.0) as f32);
            out.extend([(23, y), (24, y), (25, p), (26, p)]);
        }
        out
    }
}
