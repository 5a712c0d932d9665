//! Behaviour around the speech (the paper's §1): blinks (every 2–10 s, and at phrase pauses), small head nods on the
//! long stressed-looking vowels of words, an eyebrow raise on questions, a small brow raise and nod on emphasized
//! words (SSML `<emphasis>`), and idle breathing and gaze micro-motion —
//! all as FAPs (19–22, 31–36, 23–26, 48–50), so they land in the `.fap` file too. Deterministic for a given text.

use fap_codec::FapId;
use hypoface_lipsync::{Timeline, WordSpan};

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
#[derive(Clone, Debug, PartialEq)]
pub struct Behaviour {
    blinks_s: Vec<f64>,
    nods_s: Vec<f64>,
    questions_s: Vec<(f64, f64)>,
    emphasis_s: Vec<(f64, f64)>,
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
                    let ws: Vec<&WordSpan> = timeline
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
            emphasis_s: Vec::new(),
            saccades,
        }
    }

    /// Adds emphasis over the spans `emphasis_ms` (ms): the brows rise a little over each, and the head nods at its
    /// middle, as people do on a stressed word.
    pub fn with_emphasis(mut self, emphasis_ms: &[(f64, f64)]) -> Behaviour {
        for &(a, b) in emphasis_ms {
            let (a, b) = (a / 1000.0, b.max(a) / 1000.0);
            self.emphasis_s.push((a, b));
            self.nods_s.push((a + b) * 0.5);
        }
        self.nods_s.sort_by(f64::total_cmp);
        self
    }

    /// The behaviour FAPs at time `t` seconds: (FAP, value).
    pub fn faps(&self, t: f64) -> Vec<(FapId, f32)> {
        let mut out = Vec::new();
        let blink = self
            .blinks_s
            .iter()
            .map(|&c| bump(t, c + 0.075, 0.075))
            .fold(0.0, f64::max);
        if blink > 0.0 {
            let v = (blink * 1024.0) as f32;
            out.extend([
                (FapId::CLOSE_T_L_EYELID, v),
                (FapId::CLOSE_T_R_EYELID, v),
                (FapId::CLOSE_B_L_EYELID, v * 0.2),
                (FapId::CLOSE_B_R_EYELID, v * 0.2),
            ]);
        }
        // Breathing: a slow pitch; nods: a small dip down and back.
        let nod: f64 = self.nods_s.iter().map(|&c| bump(t, c, 0.18)).sum();
        let pitch = 600.0 * (std::f64::consts::TAU * 0.25 * t).sin() + 3500.0 * nod;
        out.push((FapId::HEAD_PITCH, pitch as f32));
        out.push((
            FapId::HEAD_YAW,
            (900.0 * (std::f64::consts::TAU * 0.11 * t).sin()) as f32,
        ));
        // Brows: up over a question, half as far over an emphasized word, easing in and out over 0.15 s.
        let over = |&(a, b): &(f64, f64)| {
            if t < a {
                bump(t, a, 0.15)
            } else if t > b {
                bump(t, b, 0.15)
            } else {
                1.0
            }
        };
        let brows = self
            .questions_s
            .iter()
            .map(over)
            .chain(self.emphasis_s.iter().map(|s| 0.5 * over(s)))
            .fold(0.0, f64::max);
        if brows > 0.0 {
            let v = (brows * 120.0) as f32;
            out.extend([
                (FapId::RAISE_L_I_EYEBROW, v),
                (FapId::RAISE_R_I_EYEBROW, v),
                (FapId::RAISE_L_M_EYEBROW, v * 1.2),
                (FapId::RAISE_R_M_EYEBROW, v * 1.2),
                (FapId::RAISE_L_O_EYEBROW, v * 0.8),
                (FapId::RAISE_R_O_EYEBROW, v * 0.8),
            ]);
        }
        // Gaze: hold each fixation, with a fast move between them.
        if let Some(&(_, yaw, pitch)) = self.saccades.iter().rev().find(|s| s.0 <= t) {
            let (y, p) = ((yaw * 2500.0) as f32, (pitch * 1500.0) as f32);
            out.extend([
                (FapId::YAW_L_EYEBALL, y),
                (FapId::YAW_R_EYEBALL, y),
                (FapId::PITCH_L_EYEBALL, p),
                (FapId::PITCH_R_EYEBALL, p),
            ]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use hypoface_lipsync::PhonemeSpan;

    fn span(symbol: &str, start_ms: f64, end_ms: f64, viseme: u8, word: Option<usize>) -> PhonemeSpan {
        PhonemeSpan {
            ipa: None,
            symbol: symbol.into(),
            start_ms,
            end_ms,
            viseme,
            sapi_viseme: None,
            oculus: "sil",
            word,
            lips: None,
        }
    }

    /// "Is it far?" then a pause, then "Yes." over `seconds`: a long vowel (viseme 10) in "far".
    fn timeline(seconds: f64) -> Timeline {
        let mut t = Timeline {
            sample_rate: 22050,
            duration_ms: seconds * 1000.0,
            ..Timeline::default()
        };
        t.phonemes = vec![
            span("_", 0.0, 100.0, 0, None),
            span("I", 100.0, 180.0, 12, Some(0)),
            span("z", 180.0, 240.0, 7, Some(0)),
            span("I", 240.0, 300.0, 12, Some(1)),
            span("t", 300.0, 350.0, 4, Some(1)),
            span("f", 350.0, 420.0, 2, Some(2)),
            span("A:", 420.0, 600.0, 10, Some(2)),
            span("_:", 600.0, 900.0, 0, None),
            span("j", 900.0, 960.0, 12, Some(3)),
            span("E", 960.0, 1040.0, 11, Some(3)),
            span("s", 1040.0, 1100.0, 7, Some(3)),
            span("_", 1100.0, seconds * 1000.0, 0, None),
        ];
        for (i, (w, at, pos)) in [
            ("Is", 100.0, 1),
            ("it", 240.0, 4),
            ("far", 350.0, 7),
            ("Yes", 900.0, 13),
        ]
        .into_iter()
        .enumerate()
        {
            let _ = i;
            t.words.push(WordSpan {
                text: w.into(),
                start_ms: at,
                text_position: pos,
            });
        }
        t
    }

    fn value(b: &Behaviour, t: f64, id: FapId) -> f32 {
        b.faps(t).iter().find(|(i, _)| *i == id).map_or(0.0, |(_, v)| *v)
    }

    #[test]
    fn blinks_come_every_two_to_ten_seconds_and_at_phrase_pauses() {
        let tl = timeline(60.0);
        let b = Behaviour::plan("Is it far? Yes.", &tl);
        // The pause of 300 ms at 600 ms gets a blink 50 ms in.
        assert!(b.blinks_s.iter().any(|&s| (s - 0.65).abs() < 1e-9), "{:?}", b.blinks_s);
        let timed: Vec<f64> = b
            .blinks_s
            .iter()
            .copied()
            .filter(|&s| (s - 0.65).abs() > 1e-9)
            .collect();
        assert!((0.3..=1.2).contains(&timed[0]));
        for w in timed.windows(2) {
            assert!((2.0..=10.0).contains(&(w[1] - w[0])), "{timed:?}");
        }
        // A blink closes both upper lids fully at its middle (75 ms in) and is gone 150 ms after it starts.
        let c = b.blinks_s[0];
        assert!((value(&b, c + 0.075, FapId::CLOSE_T_L_EYELID) - 1024.0).abs() < 1.0);
        assert_eq!(
            value(&b, c + 0.075, FapId::CLOSE_T_L_EYELID),
            value(&b, c + 0.075, FapId::CLOSE_T_R_EYELID)
        );
        let clear = b.blinks_s.iter().all(|&s| (c + 0.16 - s).abs() > 0.16);
        if clear {
            assert_eq!(value(&b, c + 0.16, FapId::CLOSE_T_L_EYELID), 0.0);
        }
    }

    #[test]
    fn the_head_nods_on_the_long_vowel_of_a_word_only() {
        let b = Behaviour::plan("Is it far? Yes.", &timeline(2.0));
        // "far"'s A: lasts 180 ms (≥ 110): one nod at its middle; the short vowels of "Is", "it", "Yes" get none.
        assert_eq!(b.nods_s, vec![0.51]);
        // The nod pitches the head down on top of the breathing.
        let breathing = 600.0 * (std::f64::consts::TAU * 0.25 * 0.51).sin();
        assert!(value(&b, 0.51, FapId::HEAD_PITCH) as f64 > breathing + 3000.0);
    }

    #[test]
    fn brows_rise_over_a_question_and_not_over_a_statement() {
        let b = Behaviour::plan("Is it far? Yes.", &timeline(2.0));
        assert_eq!(b.questions_s, vec![(0.1, 0.35 + 0.4)]);
        assert!(value(&b, 0.4, FapId::RAISE_L_I_EYEBROW) > 100.0);
        assert_eq!(value(&b, 1.0, FapId::RAISE_L_I_EYEBROW), 0.0);
        let statement = Behaviour::plan("Is it far. Yes.", &timeline(2.0));
        assert!(statement.questions_s.is_empty());
    }

    #[test]
    fn emphasis_raises_the_brows_a_little_and_nods() {
        let plain = Behaviour::plan("Is it far. Yes.", &timeline(2.0));
        let b = plain.clone().with_emphasis(&[(900.0, 1100.0)]);
        assert!(b.nods_s.contains(&1.0), "{:?}", b.nods_s);
        let brow = value(&b, 1.0, FapId::RAISE_L_I_EYEBROW);
        assert!(brow > 40.0 && brow < 100.0, "{brow}");
        assert_eq!(value(&plain, 1.0, FapId::RAISE_L_I_EYEBROW), 0.0);
        assert!(value(&b, 1.0, FapId::HEAD_PITCH) > value(&plain, 1.0, FapId::HEAD_PITCH) + 3000.0);
    }

    #[test]
    fn the_same_text_plans_the_same_behaviour_and_another_text_another() {
        let tl = timeline(30.0);
        let a = Behaviour::plan("Is it far? Yes.", &tl);
        assert_eq!(a, Behaviour::plan("Is it far? Yes.", &tl));
        let other = Behaviour::plan("Is it near? Yes.", &tl);
        assert_ne!(a.saccades, other.saccades);
        // Gaze holds between saccades: both eyes turn the same way.
        let t = a.saccades[1].0 + 0.1;
        assert_eq!(value(&a, t, FapId::YAW_L_EYEBALL), value(&a, t, FapId::YAW_R_EYEBALL));
    }
}
