//! The timeline type every timing source produces: phoneme spans with visemes, words and marks.

use serde::Serialize;

use crate::LipShape;

/// One phoneme (or pause) and the span of audio it covers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhonemeSpan {
    /// The source's symbol (espeak mnemonic, Polly viseme, Rhubarb shape, SAMPA…).
    pub symbol: String,
    /// The phoneme in IPA, where the source reports it (espeak-ng for its non-English voices; empty for a pause).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ipa: Option<String>,
    /// Start, milliseconds from the start of the audio.
    pub start_ms: f64,
    /// End (the next span's start).
    pub end_ms: f64,
    /// MPEG-4 viseme (FAP 1 value, 0–14).
    pub viseme: u8,
    /// SAPI-5 viseme id (0–21), where known.
    pub sapi_viseme: Option<u8>,
    /// Oculus-15 name.
    pub oculus: &'static str,
    /// Index into [`Timeline::words`], for phonemes inside a word.
    pub word: Option<usize>,
    /// Explicit lip shape, for sources that give one (the CSV importer).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lips: Option<LipShape>,
}

/// A word of the input text.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WordSpan {
    /// The word as written.
    pub text: String,
    /// Start in ms.
    pub start_ms: f64,
    /// 1-based character position in the input text.
    pub text_position: usize,
}

/// An SSML `<mark>` reached during synthesis.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Mark {
    /// The mark's name.
    pub name: String,
    /// When, in ms.
    pub time_ms: f64,
}

/// Phonemes, words and marks over an utterance.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Timeline {
    /// Audio sample rate (22050 for espeak-ng); 0 for imported timelines without audio.
    pub sample_rate: u32,
    /// Total duration in ms (the last span's end).
    pub duration_ms: f64,
    /// Spans in order, without gaps or overlaps.
    pub phonemes: Vec<PhonemeSpan>,
    /// Words.
    pub words: Vec<WordSpan>,
    /// Marks.
    pub marks: Vec<Mark>,
    /// Symbols the viseme table does not know (mapped to viseme 0, never dropped silently).
    pub unknown: Vec<String>,
    /// Symbols of other languages mapped by approximation ([`crate::visemes_for_any_phoneme`]).
    pub approximated: Vec<String>,
}

impl Timeline {
    /// The span at time `t_ms` (the last one at or after the end).
    pub fn span_at(&self, t_ms: f64) -> Option<&PhonemeSpan> {
        let i = self.phonemes.partition_point(|p| p.end_ms <= t_ms);
        self.phonemes.get(i.min(self.phonemes.len().saturating_sub(1)))
    }

    /// Appends `other`, shifted to start at this timeline's end.
    pub fn append(&mut self, mut other: Timeline, text_offset_chars: usize) {
        let dt = self.duration_ms;
        let w0 = self.words.len();
        for p in &mut other.phonemes {
            p.start_ms += dt;
            p.end_ms += dt;
            p.word = p.word.map(|w| w + w0);
        }
        for w in &mut other.words {
            w.start_ms += dt;
            w.text_position += text_offset_chars;
        }
        for m in &mut other.marks {
            m.time_ms += dt;
        }
        for u in other.unknown {
            if !self.unknown.contains(&u) {
                self.unknown.push(u);
            }
        }
        for u in other.approximated {
            if !self.approximated.contains(&u) {
                self.approximated.push(u);
            }
        }
        self.phonemes.extend(other.phonemes);
        self.words.extend(other.words);
        self.marks.extend(other.marks);
        self.duration_ms = dt + other.duration_ms;
        if self.sample_rate == 0 {
            self.sample_rate = other.sample_rate;
        }
    }
}
