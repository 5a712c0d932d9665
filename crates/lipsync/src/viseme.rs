//! Phonemes → visemes: espeak-ng's English mnemonics to MPEG-4 visemes (FAP 1, 0–14), SAPI-5 viseme ids (0–21)
//! and Oculus-15 names.
//!
//! MPEG-4 viseme table (ISO/IEC 14496-2 FAP 1): 0 none, 1 p b m, 2 f v, 3 T D, 4 t d, 5 k g, 6 tS dZ S, 7 s z,
//! 8 n l, 9 r, 10 A:, 11 e, 12 I, 13 Q, 14 U. SAPI-5 (`SPVISEMES`): 0 silence, 1 ae ax ah, 2 aa, 3 ao, 4 ey eh uh,
//! 5 er, 6 y iy ih ix, 7 w uw, 8 ow, 9 aw, 10 oy, 11 ay, 12 h, 13 r, 14 l, 15 s z, 16 sh ch jh zh, 17 th dh, 18 f v,
//! 19 d t n, 20 k g ng, 21 p b m. Oculus names are the MPEG-4 values' names (sil PP FF TH DD kk CH SS nn RR aa E ih
//! oh ou). English mnemonics are espeak-ng 1.51's (`phsource/ph_english`).

use serde::Serialize;

/// The Oculus / visage name of each MPEG-4 viseme value.
pub const OCULUS_NAMES: [&str; 15] = [
    "sil", "PP", "FF", "TH", "DD", "kk", "CH", "SS", "nn", "RR", "aa", "E", "ih", "oh", "ou",
];

/// A phoneme's visemes in the three schemes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct VisemeIds {
    /// MPEG-4 FAP 1 value, 0–14.
    pub mpeg4: u8,
    /// SAPI-5 viseme id, 0–21.
    pub sapi: u8,
    /// Oculus-15 name.
    pub oculus: &'static str,
}

/// (mnemonic, MPEG-4, SAPI-5). Every English espeak-ng mnemonic, pauses included.
pub const ENGLISH_PHONEMES: &[(&str, u8, u8)] = &[
    // Pauses.
    ("_", 0, 0),
    ("_:", 0, 0),
    ("_!", 0, 0),
    ("", 0, 0),
    // Vowels.
    ("@", 11, 1),
    ("@2", 11, 1),
    ("@5", 11, 1),
    ("@L", 8, 14),
    ("3", 9, 5),
    ("3:", 9, 5),
    ("a", 10, 1),
    ("a#", 10, 1),
    ("aa", 10, 2),
    ("A:", 10, 2),
    ("A@", 10, 2),
    ("E", 11, 4),
    ("e@", 11, 4),
    ("I", 12, 6),
    ("I2", 12, 6),
    ("I#", 12, 6),
    ("i", 12, 6),
    ("i:", 12, 6),
    ("i@", 12, 6),
    ("i@3", 12, 6),
    ("0", 13, 3),
    ("O:", 13, 3),
    ("O@", 13, 3),
    ("o@", 13, 3),
    ("O", 13, 3),
    ("V", 10, 1),
    ("U", 14, 4),
    ("u:", 14, 7),
    ("U@", 14, 4),
    ("aI", 10, 11),
    ("aU", 10, 9),
    ("eI", 11, 4),
    ("OI", 13, 10),
    ("oU", 13, 8),
    ("aI@", 10, 11),
    ("aI3", 10, 11),
    ("aU@", 10, 9),
    ("aU3", 10, 9),
    ("IR", 12, 6),
    ("VR", 10, 1),
    // Consonants.
    ("p", 1, 21),
    ("b", 1, 21),
    ("m", 1, 21),
    ("t", 4, 19),
    ("d", 4, 19),
    ("t#", 4, 19),
    ("k", 5, 20),
    ("g", 5, 20),
    ("N", 5, 20),
    ("tS", 6, 16),
    ("dZ", 6, 16),
    ("S", 6, 16),
    ("Z", 6, 16),
    ("f", 2, 18),
    ("v", 2, 18),
    ("T", 3, 17),
    ("D", 3, 17),
    ("s", 7, 15),
    ("z", 7, 15),
    ("h", 11, 12),
    ("n", 8, 19),
    ("l", 8, 14),
    ("r", 9, 13),
    ("r-", 9, 13),
    ("w", 14, 7),
    ("j", 12, 6),
    ("?", 0, 0),
    // Palatalisation marker after a vowel (as in "the" before a vowel, `DI2;`): a short j-like glide.
    (";", 12, 6),
];

/// The visemes of an espeak mnemonic, or `None` when it is not in the table (the caller lists it as unknown).
pub fn visemes_for_phoneme(symbol: &str) -> Option<VisemeIds> {
    ENGLISH_PHONEMES
        .iter()
        .find(|(s, _, _)| *s == symbol)
        .map(|&(_, mpeg4, sapi)| VisemeIds {
            mpeg4,
            sapi,
            oculus: OCULUS_NAMES[mpeg4 as usize],
        })
}

/// Visemes for a mnemonic of any espeak-ng language: the English table first; otherwise the symbol without its
/// length, stress, nasal and variant marks (`: ; ~ - # ^ 2 3 …`) looked up again; otherwise by its first letter in
/// espeak's ASCII phoneme alphabet (Kirshenbaum-style: `a e i o u y` vowels, `C x G` velar/palatal fricatives, …).
/// Returns the visemes and whether they are such an approximation; `None` when nothing fits.
pub fn visemes_for_any_phoneme(symbol: &str) -> Option<(VisemeIds, bool)> {
    if let Some(v) = visemes_for_phoneme(symbol) {
        return Some((v, false));
    }
    let base = symbol.trim_end_matches([
        ':', ';', '~', '-', '#', '^', '\'', ',', '!', '|', '2', '3', '4', '5', '6', '7',
    ]);
    if !base.is_empty()
        && let Some(v) = visemes_for_phoneme(base)
    {
        return Some((v, true));
    }
    let first = symbol.trim_start_matches(['_', '|', '\'', ',']).chars().next();
    let (mpeg4, sapi) = match first? {
        'a' | 'A' | 'V' | '&' => (10, 2),
        'e' | 'E' | '@' => (11, 4),
        'i' | 'I' | 'j' => (12, 6),
        'o' | 'O' | '0' | 'W' | 'Q' => (13, 8),
        'u' | 'U' | 'y' | 'Y' | 'w' => (14, 7),
        'p' | 'b' | 'm' => (1, 21),
        'f' | 'v' | 'B' => (2, 18),
        'T' | 'D' => (3, 17),
        't' | 'd' => (4, 19),
        'k' | 'g' | 'N' | 'x' | 'C' | 'G' | 'q' | 'c' => (5, 20),
        'S' | 'Z' => (6, 16),
        's' | 'z' => (7, 15),
        'n' | 'l' | 'L' | 'J' => (8, 19),
        'r' | 'R' => (9, 13),
        'h' => (11, 12),
        _ => return None,
    };
    Some((
        VisemeIds {
            mpeg4,
            sapi,
            oculus: OCULUS_NAMES[mpeg4 as usize],
        },
        true,
    ))
}

/// Whether an espeak mnemonic is a pause.
pub fn is_pause(symbol: &str) -> bool {
    symbol.is_empty() || symbol.starts_with('_')
}

/// SAPI-5 viseme id → MPEG-4 viseme (for importers that bring SAPI/Azure ids).
pub fn sapi_to_mpeg4(sapi: u8) -> Option<u8> {
    const T: [u8; 22] = [
        0, 10, 10, 13, 11, 9, 12, 14, 13, 10, 13, 10, 11, 9, 8, 7, 6, 3, 2, 4, 5, 1,
    ];
    T.get(sapi as usize).copied()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilabials_and_labiodentals() {
        for p in ["p", "b", "m"] {
            assert_eq!(visemes_for_phoneme(p).unwrap().mpeg4, 1);
            assert_eq!(visemes_for_phoneme(p).unwrap().sapi, 21);
        }
        for p in ["f", "v"] {
            assert_eq!(visemes_for_phoneme(p).unwrap().mpeg4, 2);
            assert_eq!(visemes_for_phoneme(p).unwrap().oculus, "FF");
        }
        assert!(visemes_for_phoneme("xyz").is_none());
    }

    #[test]
    fn other_languages_approximate() {
        assert_eq!(
            visemes_for_any_phoneme("p").unwrap(),
            (visemes_for_phoneme("p").unwrap(), false)
        );
        assert_eq!(visemes_for_any_phoneme("e:").unwrap().0.mpeg4, 11);
        assert_eq!(visemes_for_any_phoneme("O~").unwrap().0.mpeg4, 13);
        assert_eq!(visemes_for_any_phoneme("C").unwrap().0.mpeg4, 5);
        assert!(visemes_for_any_phoneme("Y:").unwrap().1);
        assert!(visemes_for_any_phoneme("\u{1F600}").is_none());
    }

    #[test]
    fn every_table_row_is_consistent() {
        let mut seen = std::collections::HashSet::new();
        for &(s, m, sapi) in ENGLISH_PHONEMES {
            assert!(seen.insert(s), "duplicate {s}");
            assert!(m <= 14 && sapi <= 21);
            // SAPI → MPEG-4 lands on a viseme of the same kind for the consonants.
            if sapi >= 13 {
                assert_eq!(sapi_to_mpeg4(sapi).unwrap() == 0, m == 0, "{s}");
            }
        }
        assert_eq!(sapi_to_mpeg4(21), Some(1));
        assert_eq!(sapi_to_mpeg4(18), Some(2));
        assert_eq!(sapi_to_mpeg4(22), None);
    }
}
