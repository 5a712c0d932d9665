//! IPA → visemes, for every language: a phoneme maps through what it is — its place and manner of articulation, or
//! its vowel's height, backness and rounding — not through a language's spelling of it. espeak-ng reports each
//! phoneme's IPA (`espeakINITIALIZE_PHONEME_IPA`), so one table serves all of its voices.
//!
//! Places and manners are the IPA chart's (International Phonetic Association, *Handbook of the IPA*, 1999; the
//! 2020 chart). The viseme a place gets is the one the English table gives the same sound: bilabials `p b m` →
//! MPEG-4 1, labiodentals → 2, dentals → 3, alveolar stops → 4, velars and uvulars → 5, postalveolars → 6,
//! sibilants → 7, nasals and laterals → 8, rhotic approximants → 9; open vowels → 10, mid unrounded → 11, close
//! unrounded → 12, mid rounded → 13, close rounded → 14.

use crate::{OCULUS_NAMES, VisemeIds};

/// How a sound maps: its MPEG-4 viseme, SAPI-5 viseme, and whether that viseme is only a stand-in (the sound has no
/// mouth shape of its own: pharyngeals, clicks, a bilabial fricative drawn as the closure …).
#[derive(Clone, Copy)]
struct Class {
    mpeg4: u8,
    sapi: u8,
    approximated: bool,
}

const fn c(mpeg4: u8, sapi: u8) -> Option<Class> {
    Some(Class {
        mpeg4,
        sapi,
        approximated: false,
    })
}

const fn approx(mpeg4: u8, sapi: u8) -> Option<Class> {
    Some(Class {
        mpeg4,
        sapi,
        approximated: true,
    })
}

/// A vowel letter written precomposed with a diacritic (`ũ` as one code point, U+0169) → its base letter; the
/// diacritic (nasal, central, tone) changes no mouth shape here. `ç` and `ø` are IPA letters of their own.
fn base_letter(ch: char) -> char {
    match ch {
        'à' | 'á' | 'â' | 'ã' | 'ā' | 'ă' | 'ą' | 'ǎ' | 'ạ' | 'ả' | 'ấ' | 'ầ' | 'ẫ' | 'ậ' => 'a',
        'è' | 'é' | 'ê' | 'ë' | 'ẽ' | 'ē' | 'ĕ' | 'ę' | 'ě' | 'ẹ' | 'ế' | 'ề' | 'ễ' | 'ệ' => 'e',
        'ì' | 'í' | 'î' | 'ï' | 'ĩ' | 'ī' | 'ĭ' | 'į' | 'ǐ' | 'ị' => 'i',
        'ò' | 'ó' | 'ô' | 'õ' | 'ö' | 'ō' | 'ŏ' | 'ő' | 'ǒ' | 'ọ' | 'ố' | 'ồ' | 'ỗ' | 'ộ' => 'o',
        'ù' | 'ú' | 'û' | 'ü' | 'ũ' | 'ū' | 'ŭ' | 'ů' | 'ű' | 'ų' | 'ǔ' | 'ụ' => 'u',
        'ý' | 'ÿ' | 'ỹ' | 'ŷ' | 'ȳ' => 'y',
        'ñ' => 'ɲ',
        other => other,
    }
}

/// One IPA base letter (no diacritics).
fn letter(ch: char) -> Option<Class> {
    match base_letter(ch) {
        // Bilabial stops and nasal.
        'p' | 'b' | 'm' | 'ɓ' => c(1, 21),
        // Bilabial fricatives, trill and click: drawn as the closure they almost are.
        'ɸ' | 'β' | 'ʙ' | 'ʘ' => approx(1, 21),
        // Labiodentals.
        'f' | 'v' | 'ɱ' => c(2, 18),
        'ʋ' | 'ⱱ' => approx(2, 18),
        // Dentals.
        'θ' | 'ð' => c(3, 17),
        // Alveolar and retroflex stops, taps.
        't' | 'd' | 'ʈ' | 'ɖ' | 'ɗ' | 'ɾ' | 'ɽ' => c(4, 19),
        // Dental, alveolar and lateral clicks: the tongue's release, as a t.
        'ǀ' | 'ǃ' | 'ǂ' | 'ǁ' => approx(4, 19),
        // Palatal, velar, uvular stops, nasals and fricatives.
        'c' | 'ɟ' | 'k' | 'g' | 'ɡ' | 'q' | 'ɢ' | 'ŋ' | 'ɴ' | 'x' | 'ɣ' | 'χ' | 'ʁ' | 'ç' | 'ʝ' | 'ʀ' | 'ɠ' | 'ʛ'
        | 'ʄ' => c(5, 20),
        'ɰ' => approx(5, 20),
        // Postalveolar, alveolo-palatal and retroflex sibilants.
        'ʃ' | 'ʒ' | 'ɕ' | 'ʑ' | 'ʂ' | 'ʐ' | 'ɧ' => c(6, 16),
        // Alveolar sibilants.
        's' | 'z' => c(7, 15),
        // Nasals and laterals.
        'n' | 'ɳ' | 'ɲ' => c(8, 19),
        'l' | 'ɭ' | 'ʎ' | 'ʟ' | 'ɫ' | 'ɬ' | 'ɮ' | 'ɺ' => c(8, 14),
        // Rhotics.
        'r' | 'ɹ' | 'ɻ' => c(9, 13),
        // Glottals: the open mouth of the neighbouring vowel, as English h.
        'h' | 'ɦ' => c(11, 12),
        // Pharyngeals and epiglottals have no shape of their own: as h.
        'ħ' | 'ʕ' | 'ʜ' | 'ʢ' | 'ʡ' => approx(11, 12),
        // The glottal stop: a break, as English `?`.
        'ʔ' => c(0, 0),
        // Glides.
        'j' => c(12, 6),
        'w' | 'ʍ' | 'ɥ' => c(14, 7),
        // Close unrounded vowels.
        'i' | 'ɪ' | 'ɨ' | 'ɯ' => c(12, 6),
        // Close rounded vowels.
        'y' | 'ʏ' | 'ʉ' | 'u' | 'ʊ' => c(14, 7),
        // Mid unrounded vowels.
        'e' | 'ɛ' | 'ə' | 'ɘ' | 'ɜ' | 'ɤ' => c(11, 4),
        // Mid rounded vowels.
        'ø' | 'œ' | 'ɵ' | 'ɞ' | 'o' | 'ɔ' => c(13, 8),
        // Open vowels.
        'a' | 'æ' | 'ɐ' | 'ɑ' | 'ɒ' | 'ʌ' | 'ɶ' | 'ä' => c(10, 2),
        // R-coloured vowels.
        'ɚ' | 'ɝ' => c(9, 5),
        _ => None,
    }
}

/// Marks that change nothing a face shows: stress, length, tone letters (all in the spacing modifiers) and numbers, syllable breaks, tie bars,
/// combining diacritics (nasal, voiceless, syllabic …) and the superscript secondary articulations.
fn is_mark(ch: char) -> bool {
    matches!(ch,
        '.' | '‿' | '|' | '‖' | '-' | '\'' | ','
        | '\u{A700}'..='\u{A71F}' // modifier tone letters
        | '0'..='9'
        | '\u{0300}'..='\u{036F}' // combining diacritics, the tie bars ͡ ͜ among them
        | '\u{1AB0}'..='\u{1AFF}'
        | '\u{1DC0}'..='\u{1DFF}'
        | '\u{02B0}'..='\u{02FF}' // spacing modifier letters: ʰ ʲ ʷ ˠ ˤ ˡ ʼ ˞ …
        | '\u{1D2C}'..='\u{1D6A}' // modifier letters of the phonetic extensions: ᵝ (compressed) …
        | '\u{2070}'..='\u{209F}' // superscripts and subscripts: ⁿ …
    )
}

/// The visemes of one phoneme written in IPA (as espeak-ng reports it: `p`, `tʃ`, `aɪ`, `ɑ̃`, `i˧˥` …), and whether
/// they are a stand-in for a sound without a mouth shape of its own. An affricate shows its release (`tʃ` → 6,
/// `ts` → 7), a diphthong its first vowel (with SAPI-5's own ids for `aɪ aʊ ɔɪ`), a syllabic or nasal sound its
/// base. `None` when a letter is not IPA; the empty string (espeak-ng's pauses) is silence.
pub fn visemes_for_ipa(ipa: &str) -> Option<(VisemeIds, bool)> {
    let letters: Vec<char> = ipa.chars().filter(|&ch| !is_mark(ch)).collect();
    let ids = |mpeg4: u8, sapi: u8| VisemeIds {
        mpeg4,
        sapi,
        oculus: OCULUS_NAMES[mpeg4 as usize],
    };
    let Some(&first) = letters.first() else {
        // A pause, or only marks: silence. Anything that is not even a mark is unknown.
        return ipa.chars().all(is_mark).then_some((ids(0, 0), false));
    };
    // Every letter must be IPA, or the symbol is unknown (never guessed from a stray letter).
    let classes: Vec<Class> = letters.iter().map(|&ch| letter(ch)).collect::<Option<_>>()?;
    let head = classes[0];
    let second = letters.get(1).copied();
    let (mpeg4, sapi, approximated) = match (first, second) {
        // Affricates show their release; `pf` its closure.
        ('t' | 'd' | 'ʈ' | 'ɖ' | 'c' | 'ɟ', Some('ʃ' | 'ʒ' | 'ɕ' | 'ʑ' | 'ʂ' | 'ʐ')) => (6, 16, false),
        ('t' | 'd', Some('s' | 'z')) => (7, 15, false),
        ('t' | 'd', Some('θ' | 'ð')) => (3, 17, false),
        // Diphthongs with SAPI-5 ids of their own.
        ('a' | 'ɑ' | 'ä', Some('ɪ' | 'i' | 'e' | 'j')) => (10, 11, false),
        ('a' | 'ɑ' | 'ä', Some('ʊ' | 'u' | 'o' | 'w')) => (10, 9, false),
        ('ɔ' | 'o', Some('ɪ' | 'i' | 'y' | 'j')) => (13, 10, false),
        _ => (head.mpeg4, head.sapi, head.approximated),
    };
    Some((ids(mpeg4, sapi), approximated))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(ipa: &str) -> u8 {
        visemes_for_ipa(ipa).map(|x| x.0.mpeg4).unwrap_or(99)
    }

    #[test]
    fn places_of_articulation() {
        for p in ["p", "b", "m", "pʰ", "bʱ", "mː", "ˈm", "p̚", "b̥", "m̩"] {
            assert_eq!(v(p), 1, "{p}");
        }
        for p in ["f", "v", "ɱ"] {
            assert_eq!(v(p), 2, "{p}");
        }
        assert_eq!(v("θ"), 3);
        assert_eq!(v("tʃ"), 6);
        assert_eq!(v("t͡ʃ"), 6);
        assert_eq!(v("dʒ"), 6);
        assert_eq!(v("tɕʰ"), 6);
        assert_eq!(v("ʈʂ"), 6);
        assert_eq!(v("ts"), 7);
        assert_eq!(v("tsʰ"), 7);
        assert_eq!(v("t"), 4);
        assert_eq!(v("ɾ"), 4);
        assert_eq!(v("ʁ"), 5);
        assert_eq!(v("x"), 5);
        assert_eq!(v("ŋ"), 5);
        assert_eq!(v("ʃ"), 6);
        assert_eq!(v("s"), 7);
        assert_eq!(v("ɲ"), 8);
        assert_eq!(v("l"), 8);
        assert_eq!(v("ɹ"), 9);
        assert_eq!(v("w"), 14);
        assert_eq!(v("j"), 12);
    }

    #[test]
    fn vowels_by_height_and_rounding() {
        assert_eq!(v("a"), 10);
        assert_eq!(v("ɑ̃"), 10);
        assert_eq!(v("aː"), 10);
        assert_eq!(v("e"), 11);
        assert_eq!(v("ə"), 11);
        assert_eq!(v("i"), 12);
        assert_eq!(v("iː"), 12);
        assert_eq!(v("o"), 13);
        assert_eq!(v("ø"), 13);
        assert_eq!(v("u"), 14);
        assert_eq!(v("y"), 14);
        assert_eq!(v("ɯ"), 12);
        assert_eq!(v("i˧˥"), 12);
        assert_eq!(v("a55"), 10);
        assert_eq!(v("ɯᵝ"), 12);
        assert_eq!(v("ũ"), 14);
        assert_eq!(v("u\u{303}"), 14);
        assert_eq!(v("õ"), 13);
        assert_eq!(v("ç"), 5);
        assert_eq!(v("tɕh"), 6);
        // Diphthongs: the first vowel, and SAPI's own ids.
        assert_eq!(visemes_for_ipa("aɪ").unwrap().0.sapi, 11);
        assert_eq!(visemes_for_ipa("aʊ").unwrap().0.sapi, 9);
        assert_eq!(visemes_for_ipa("ɔɪ").unwrap().0.sapi, 10);
        assert_eq!(v("əʊ"), 11);
        assert_eq!(v("oʊ"), 13);
    }

    #[test]
    fn stand_ins_and_unknowns() {
        assert!(visemes_for_ipa("ħ").unwrap().1);
        assert!(visemes_for_ipa("ʕ").unwrap().1);
        assert!(visemes_for_ipa("β").unwrap().1);
        assert!(!visemes_for_ipa("p").unwrap().1);
        assert_eq!(visemes_for_ipa("").unwrap().0.mpeg4, 0);
        assert_eq!(v("ʔ"), 0);
        assert!(visemes_for_ipa("Q").is_none());
        assert!(visemes_for_ipa("p\u{1F600}").is_none());
        assert!(visemes_for_ipa("@").is_none());
    }

    #[test]
    fn english_ipa_agrees_with_the_english_table() {
        // espeak-ng's English phonemes and the IPA it reports for them (`espeak-ng -v en --ipa`).
        for (mnemonic, ipa) in [
            ("p", "p"),
            ("b", "b"),
            ("m", "m"),
            ("f", "f"),
            ("T", "θ"),
            ("D", "ð"),
            ("tS", "tʃ"),
            ("dZ", "dʒ"),
            ("S", "ʃ"),
            ("s", "s"),
            ("k", "k"),
            ("N", "ŋ"),
            ("n", "n"),
            ("l", "l"),
            ("r", "ɹ"),
            ("w", "w"),
            ("i:", "iː"),
            ("I", "ɪ"),
            ("E", "ɛ"),
            ("u:", "uː"),
            ("O:", "ɔː"),
            ("A:", "ɑː"),
            ("aI", "aɪ"),
            ("aU", "aʊ"),
            ("OI", "ɔɪ"),
            ("3:", "ɜː"),
        ] {
            let english = crate::visemes_for_phoneme(mnemonic).unwrap();
            let from_ipa = visemes_for_ipa(ipa).unwrap().0;
            // 3: is r-coloured in the English table (9); IPA ɜ is a plain mid vowel (11).
            if mnemonic != "3:" {
                assert_eq!(english.mpeg4, from_ipa.mpeg4, "{mnemonic} / {ipa}");
            }
        }
    }
}
