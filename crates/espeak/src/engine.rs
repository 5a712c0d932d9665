//! The espeak-ng owner: one process-wide, mutex-serialized instance, initialised once; synthesis into audio and a
//! [`Timeline`] with sample-exact phoneme spans.

use std::sync::{Mutex, OnceLock};

use crate::EspeakError;
use crate::ffi::{self, Espeak, RawEvent, VoiceInfo, event_type};
use hypoface_lipsync::{Mark, PhonemeSpan, Timeline, WordSpan, is_pause, visemes_for_any_phoneme, visemes_for_ipa};

/// The shared library loaded at run time.
pub const ESPEAK_LIBRARY: &str = "libespeak-ng.so.1";

/// espeak-ng's sample rate.
pub const ESPEAK_SAMPLE_RATE: u32 = 22050;

/// Longest piece of text handed to espeak in one call; longer text is split at sentence ends, so memory stays bounded
/// by the chunk, not the whole text.
pub const MAX_CHUNK_BYTES: usize = 2000;

static ENGINE: OnceLock<Result<Mutex<Espeak>, String>> = OnceLock::new();

fn engine() -> Result<&'static Mutex<Espeak>, EspeakError> {
    let e = ENGINE.get_or_init(|| Espeak::load(ESPEAK_LIBRARY).map(Mutex::new).map_err(|e| e.to_string()));
    e.as_ref().map_err(|why| EspeakError::EspeakMissing {
        library: ESPEAK_LIBRARY.into(),
        why: why.clone(),
    })
}

fn lock() -> Result<std::sync::MutexGuard<'static, Espeak>, EspeakError> {
    // A panic while holding the lock leaves espeak usable: take the guard anyway.
    Ok(engine()?.lock().unwrap_or_else(|p| p.into_inner()))
}

/// Checks that a library can be loaded as espeak-ng (without initialising it): the error says how to install it.
pub fn probe_espeak(library: &str) -> Result<(), EspeakError> {
    ffi::probe(library)
}

/// How to speak.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SynthOptions {
    /// Voice name, identifier (`gmw/en-US`) or language (`en`); default `en`.
    pub voice: Option<String>,
    /// Words per minute, 80–450 (espeak's default 175).
    pub rate_wpm: Option<u32>,
    /// Pitch 0–100 (default 50).
    pub pitch: Option<u32>,
    /// Treat the text as SSML (`<mark name="…"/>` gives marks). SSML text is not split into chunks.
    pub ssml: bool,
}

/// Audio and its timeline.
#[derive(Clone, Debug, PartialEq)]
pub struct Utterance {
    /// Mono 16-bit samples at [`Timeline::sample_rate`].
    pub samples: Vec<i16>,
    /// What was said when.
    pub timeline: Timeline,
}

/// Every installed voice.
pub fn voices() -> Result<Vec<VoiceInfo>, EspeakError> {
    Ok(lock()?.voices())
}

/// Replaces control characters (other than newline and tab) with spaces.
fn sanitize(text: &str) -> String {
    text.chars()
        .map(|c| {
            if c.is_control() && c != '\n' && c != '\t' {
                ' '
            } else {
                c
            }
        })
        .collect()
}

/// Katakana as hiragana, for Japanese voices: espeak-ng 1.51 reads hiragana as Japanese but each katakana as the
/// English words "Japanese letter". The two syllabaries map one to one (Unicode's katakana block is the hiragana
/// block plus 0x60), so character positions are kept. Kanji it reads as "Chinese letter"; there is no such fix.
fn katakana_as_hiragana(text: &str) -> String {
    text.chars()
        .map(|c| match c {
            '\u{30A1}'..='\u{30F6}' | '\u{30FD}' | '\u{30FE}' => char::from_u32(c as u32 - 0x60).unwrap_or(c),
            _ => c,
        })
        .collect()
}

/// Whether a voice speaks Japanese.
fn speaks_japanese(voice: &str) -> bool {
    speaks(voice, "ja", "japanese")
}

/// A voice's base name without its `+variant` and folder (`gmw/en-US+f3` → `en-us`), lowercase.
fn voice_base(voice: &str) -> String {
    let v = voice.split('+').next().unwrap_or("").to_ascii_lowercase();
    v.rsplit('/').next().unwrap_or("").to_string()
}

/// Whether a voice speaks the language with code `code` (`en`, `en-…`) or name `name` (`english…`).
fn speaks(voice: &str, code: &str, name: &str) -> bool {
    let base = voice_base(voice);
    base == code || base.strip_prefix(code).is_some_and(|rest| rest.starts_with('-')) || base.starts_with(name)
}

/// Splits text at sentence ends into pieces of at most `max` bytes (at whitespace when a sentence is longer).
fn chunks(text: &str, max: usize) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = text;
    while rest.len() > max {
        let window = &rest[..floor_char_boundary(rest, max)];
        let cut = window
            .rfind(['.', '!', '?', ';', '\n'])
            .map(|i| i + 1)
            .or_else(|| window.rfind(char::is_whitespace).map(|i| i + 1))
            .filter(|&i| i > 0)
            .unwrap_or(window.len().max(1));
        let cut = floor_char_boundary(rest, cut).max(rest.chars().next().map(char::len_utf8).unwrap_or(1));
        out.push(&rest[..cut]);
        rest = &rest[cut..];
    }
    if !rest.is_empty() {
        out.push(rest);
    }
    out
}

fn floor_char_boundary(s: &str, i: usize) -> usize {
    let mut i = i.min(s.len());
    while i > 0 && !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

fn select(e: &Espeak, opts: &SynthOptions) -> Result<(), EspeakError> {
    let asked = opts.voice.as_deref().unwrap_or("en");
    let (base, variant) = asked.split_once('+').map_or((asked, None), |(b, v)| (b, Some(v)));
    let aliased = VOICE_ALIASES
        .iter()
        .find(|(from, _)| from.eq_ignore_ascii_case(base))
        .map(|(_, to)| match variant {
            Some(v) => format!("{to}+{v}"),
            None => to.to_string(),
        });
    let voice = aliased.as_deref().unwrap_or(asked);
    if !e.set_voice(voice) {
        let mut available: Vec<String> = e.voices().into_iter().map(|v| v.identifier).collect();
        available.sort();
        return Err(EspeakError::UnknownVoice {
            voice: voice.into(),
            available,
        });
    }
    let rate = opts.rate_wpm.unwrap_or(175);
    if !(80..=450).contains(&rate) {
        return Err(EspeakError::InvalidArgument(format!(
            "rate {rate} wpm is outside 80-450"
        )));
    }
    let pitch = opts.pitch.unwrap_or(50);
    if pitch > 100 {
        return Err(EspeakError::InvalidArgument(format!("pitch {pitch} is outside 0-100")));
    }
    e.set_rate_pitch(rate as i32, pitch as i32);
    Ok(())
}

/// A phoneme shorter than this (ms) has no time of its own in espeak-ng's events ...
const NO_TIME_MS: f64 = 5.0;
/// ... and borrows up to this much (ms, at most half) from the one before it (see `timeline_from_events`).
const BORROWED_MS: f64 = 40.0;

/// Whether a phoneme event's name is espeak-ng's marker of a language switch, `(en)`.
fn is_language_switch(name: &str) -> bool {
    name.len() > 2 && name.starts_with('(') && name.ends_with(')')
}

/// Voices whose espeak-ng 1.51 data reads Chinese characters wrongly, and the voice that reads them right:
/// Debian's `cmn` reads each character's pinyin with its tone digit spoken as an English number ("们" → "men five");
/// `cmn-latn-pinyin` reads the same characters as Mandarin.
const VOICE_ALIASES: &[(&str, &str)] = &[
    ("cmn", "cmn-latn-pinyin"),
    ("zh", "cmn-latn-pinyin"),
    ("zh-cmn", "cmn-latn-pinyin"),
    ("sit/cmn", "cmn-latn-pinyin"),
];

/// Whether a voice (name, identifier or language, with or without a `+variant`) speaks English: its phonemes map
/// through hypoface's table of espeak-ng's English mnemonics; every other voice's map through their IPA.
pub fn speaks_english(voice: &str) -> bool {
    speaks(voice, "en", "english")
}

/// Builds a timeline from one espeak call's events: a phoneme starts at its event's sample index and ends at the
/// next phoneme's (the last at the end of the audio); a leading stretch before the first phoneme is a pause.
/// `ipa`, when given, names each phoneme event in IPA (in the same order); the visemes then come from it.
fn timeline_from_events(
    text: &str,
    events: &[RawEvent],
    ipa: Option<&[String]>,
    n_samples: usize,
    rate: u32,
) -> Timeline {
    let ms = |s: i64| s as f64 * 1000.0 / rate as f64;
    let total = n_samples as i64;
    let chars: Vec<char> = text.chars().collect();
    let mut tl = Timeline {
        sample_rate: rate,
        duration_ms: ms(total),
        ..Default::default()
    };
    let mut current_word: Option<(usize, i64)> = None;
    let mut starts: Vec<(i64, String, Option<usize>, Option<String>)> = Vec::new();
    let mut ipa_names = ipa.map(|names| names.iter());
    for e in events {
        let s = e.sample.clamp(0, total);
        match e.kind {
            event_type::WORD => {
                let from = (e.text_position.max(1) - 1) as usize;
                let len = e.length.max(0) as usize;
                let word: String = chars.iter().skip(from).take(len).collect();
                if word.trim().is_empty() {
                    continue;
                }
                tl.words.push(WordSpan {
                    text: word,
                    start_ms: ms(s),
                    text_position: from + 1,
                });
                current_word = Some((tl.words.len() - 1, s));
            }
            // espeak-ng marks a switch of language inside the text (`(en)`, `(cmn)`): not a sound.
            event_type::PHONEME if is_language_switch(&e.name) => {}
            event_type::PHONEME => {
                let pause = is_pause(&e.name);
                let word = if pause { None } else { current_word.map(|w| w.0) };
                let s = s.max(starts.last().map(|x| x.0).unwrap_or(0));
                let ipa = ipa_names.as_mut().and_then(|names| names.next()).cloned();
                starts.push((s, e.name.clone(), word, ipa));
            }
            event_type::MARK => tl.marks.push(Mark {
                name: e.name.clone(),
                time_ms: ms(s),
            }),
            event_type::SENTENCE | event_type::END | event_type::MSG_TERMINATED => {
                if matches!(e.kind, event_type::END | event_type::MSG_TERMINATED) {
                    current_word = None;
                }
            }
            _ => {}
        }
    }
    // espeak-ng reports some consonants at their release with no time of their own (a geminate's closure inside
    // the vowel before it, an unreleased final stop): give such a consonant the end of the sound before it.
    let no_time = (NO_TIME_MS * rate as f64 / 1000.0) as i64;
    let borrow = (BORROWED_MS * rate as f64 / 1000.0) as i64;
    for k in 1..starts.len() {
        let end = starts.get(k + 1).map(|n| n.0).unwrap_or(total);
        let (prev_s, prev_pause) = (starts[k - 1].0, is_pause(&starts[k - 1].1));
        let s = starts[k].0;
        if end - s < no_time && !is_pause(&starts[k].1) && !prev_pause {
            let borrowed = ((s - prev_s) / 2).min(borrow);
            starts[k].0 = s - borrowed;
        }
    }
    if starts.first().is_none_or(|f| f.0 > 0) && total > 0 {
        starts.insert(0, (0, "_".into(), None, ipa.map(|_| String::new())));
    }
    for (k, (s, symbol, word, ipa)) in starts.iter().enumerate() {
        let end = starts.get(k + 1).map(|n| n.0).unwrap_or(total);
        // A pause is silence whatever its IPA (espeak names pauses with an empty string there).
        let (found, listed) = match ipa {
            Some(_) if is_pause(symbol) => (visemes_for_any_phoneme("_"), symbol),
            Some(ipa) => (visemes_for_ipa(ipa), ipa),
            None => (visemes_for_any_phoneme(symbol), symbol),
        };
        match found {
            None if !tl.unknown.contains(listed) => tl.unknown.push(listed.clone()),
            Some((_, true)) if !tl.approximated.contains(listed) => tl.approximated.push(listed.clone()),
            _ => {}
        }
        let v = found.map(|f| f.0).unwrap_or(hypoface_lipsync::VisemeIds {
            mpeg4: 0,
            sapi: 0,
            oculus: "sil",
        });
        tl.phonemes.push(PhonemeSpan {
            symbol: symbol.clone(),
            ipa: ipa.clone(),
            start_ms: ms(*s),
            end_ms: ms(end),
            viseme: v.mpeg4,
            sapi_viseme: Some(v.sapi),
            oculus: v.oculus,
            word: *word,
            lips: None,
        });
    }
    tl
}

/// Speaks `text` piece by piece (sentence ends, at most [`MAX_CHUNK_BYTES`] each), handing each piece's audio and
/// timeline to `sink` as soon as it is made; memory stays bounded by one piece. Timelines start at 0 in each piece.
pub fn synthesize_chunks(
    text: &str,
    opts: &SynthOptions,
    mut sink: impl FnMut(Utterance, usize) -> Result<(), EspeakError>,
) -> Result<(), EspeakError> {
    let mut clean = sanitize(text);
    if speaks_japanese(opts.voice.as_deref().unwrap_or("en")) {
        clean = katakana_as_hiragana(&clean);
    }
    if clean.trim().is_empty() {
        return Err(EspeakError::InvalidText("the text is empty".into()));
    }
    let pieces = if opts.ssml {
        vec![clean.as_str()]
    } else {
        chunks(&clean, MAX_CHUNK_BYTES)
    };
    let flags = if opts.ssml { ffi::SSML } else { 0 };
    let english = speaks_english(opts.voice.as_deref().unwrap_or("en"));
    let mut char_offset = 0;
    for piece in pieces {
        let n_chars = piece.chars().count();
        if piece.trim().is_empty() {
            char_offset += n_chars;
            continue;
        }
        let (samples, events, ipa, rate) = {
            let mut e = lock()?;
            e.set_ipa_events(false)?;
            select(&e, opts)?;
            let (s, ev) = e.synth(piece, flags)?;
            // Other languages: the same text again with IPA phoneme names (espeak reports one kind per
            // initialisation), zipped with the mnemonics when both passes have the same phonemes.
            let ipa = if english {
                None
            } else {
                e.set_ipa_events(true)?;
                select(&e, opts)?;
                let (_, ipa_events) = e.synth(piece, flags)?;
                e.set_ipa_events(false)?;
                let is_sound = |x: &RawEvent| x.kind == event_type::PHONEME && !is_language_switch(&x.name);
                let names: Vec<String> = ipa_events.into_iter().filter(is_sound).map(|x| x.name).collect();
                let n_phonemes = ev.iter().filter(|x| is_sound(x)).count();
                (names.len() == n_phonemes).then_some(names)
            };
            (s, ev, ipa, e.sample_rate())
        };
        let timeline = timeline_from_events(piece, &events, ipa.as_deref(), samples.len(), rate);
        sink(Utterance { samples, timeline }, char_offset)?;
        char_offset += n_chars;
    }
    Ok(())
}

/// Speaks `text` into one utterance (all pieces joined).
pub fn synthesize(text: &str, opts: &SynthOptions) -> Result<Utterance, EspeakError> {
    let mut all = Utterance {
        samples: Vec::new(),
        timeline: Timeline {
            sample_rate: ESPEAK_SAMPLE_RATE,
            ..Default::default()
        },
    };
    synthesize_chunks(text, opts, |u, offset| {
        all.timeline.sample_rate = u.timeline.sample_rate;
        all.samples.extend_from_slice(&u.samples);
        all.timeline.append(u.timeline, offset);
        Ok(())
    })?;
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_split_at_sentences_and_char_boundaries() {
        let text = "Hello there. ".repeat(400);
        let c = chunks(&text, 100);
        assert!(c.iter().all(|p| p.len() <= 100 && p.trim().ends_with('.')));
        assert_eq!(c.concat(), text);
        let emoji = "😀".repeat(100);
        let c = chunks(&emoji, 10);
        assert_eq!(c.concat(), emoji);
        assert!(c.iter().all(|p| p.len() <= 10));
        assert_eq!(sanitize("a\u{7}b\nc"), "a b\nc");
        assert_eq!(katakana_as_hiragana("パンとコーヒー"), "ぱんとこーひー");
        assert!(speaks_japanese("jpx/ja") && speaks_japanese("ja+f3") && !speaks_japanese("jam"));
    }
}
