//! How far a located feature point can be trusted: a confidence measured, not guessed.
//!
//! A point's confidence is the share of points of its kind — the same FDP, placed by the same cues (or by the
//! template's fit alone), whose place on the fitted template lay as close to the mesh ([`fit_gap_class`]) — that
//! lay within [`CONFIDENCE_WITHIN_ENS0`] of their true place on the project's calibration heads:
//! generated heads re-meshed so that no vertex survives, whose every point is known (the odd-numbered ones of
//! `crates/import/tests/accuracy.rs`; the even-numbered ones, MediaPipe's canonical face and the default head's own
//! file are kept out, to measure it on). The counts are in `data/confidence/`, one file per family of heads,
//! written by that test with `HYPOFACE_UPDATE_CONFIDENCE=1`.
//!
//! Some points have no true place on a generated head of other proportions than the default's (brows, cheeks,
//! the jaw line, ears, forehead: [`confidence_is_measured`]); theirs is [`UNMEASURED_CONFIDENCE`], not a measure.
//!
//! Kinds seen on few heads borrow from broader ones: the same FDP by any cue (or none), then the FDP's group (its
//! major number) with or without a cue, then every point with or without a cue, each at the same closeness and each
//! weighing as [`PRIOR_WEIGHT`] heads (a Beta prior; the broadest level starts from one head in and one out).

use std::collections::BTreeMap;
use std::sync::OnceLock;

use hypoface_core::FeaturePointId;

/// The tolerance a confidence is the chance of: 0.05 ENS0, about 2.5 mm on an adult face.
pub const CONFIDENCE_WITHIN_ENS0: f32 = 0.05;
/// The loosest template fit (median distance of the fitted face from the mesh, template millimetres) of the heads
/// the confidences were measured on: theirs lay within 0.36 mm (the accuracy test checks each under this bound). A
/// head fitted less closely is unlike them, and its confidences are likely too high (MediaPipe's real mask: fit
/// 1.22 mm; 0.93 said, 0.78 right). [`ImportedHead::confidence_calibrated`](crate::ImportedHead::confidence_calibrated).
pub const CALIBRATED_FIT_MM: f32 = 0.5;
/// Found points under this confidence are worth checking by hand ([`ImportedHead::points_to_check`](crate::ImportedHead::points_to_check)).
pub const CHECK_BELOW_CONFIDENCE: f32 = 0.5;
/// The confidence of a point no calibration head gives a true place for ([`confidence_is_measured`]): as likely
/// right as wrong, for all anyone has measured.
pub const UNMEASURED_CONFIDENCE: f32 = 0.5;
/// The FDPs the generated heads place by the default face's proportions (the skin vertex nearest a reference
/// position that does not move with the head's other proportions: chin and jaw line, brows, cheeks, the nose's
/// sides and base, ears, forehead and skull), so that they are no truth on a head of other proportions. The others
/// lie on the generated head's edge loops (lips, lids), its nose's core and wings, or its parts (pupils, teeth,
/// tongue), and are true by construction on every head.
const BY_PROPORTION: &[(u8, &[u8])] = &[
    (2, &[1, 10, 11, 12, 13, 14]),
    (4, &[1, 2, 3, 4, 5, 6]),
    (5, &[1, 2, 3, 4]),
    (7, &[1]),
    (9, &[4, 5, 6, 7, 12, 13, 14, 15]),
    (10, &[1, 2, 3, 4, 5, 6, 7, 8, 9, 10]),
    (11, &[1, 2, 3, 5, 6]),
];
/// How many heads' worth a broader kind's rate weighs against a narrower kind's own counts.
const PRIOR_WEIGHT: f32 = 4.0;
/// The closeness classes' bounds: how far the fitted template's point lay from the mesh (ENS0).
const FIT_GAP_BOUNDS_ENS0: [f32; 2] = [0.006, 0.018];

/// The closeness class of a point whose place on the fitted template lay `fit_gap_ens0` from the mesh: 0 (under
/// 0.006 ENS0, about 0.3 mm), 1 (under 0.018 ENS0) or 2.
pub fn fit_gap_class(fit_gap_ens0: f32) -> u8 {
    FIT_GAP_BOUNDS_ENS0.iter().filter(|b| fit_gap_ens0 >= **b).count() as u8
}

/// The calibration counts, one file per family of heads (tab-separated lines: FDP, cues, closeness class, within,
/// heads; `#` starts a comment; cues joined by `+`, sorted, `-` for the fit alone).
const TABLES: &[&str] = &[
    include_str!("../data/confidence/variants.tsv"),
    include_str!("../data/confidence/masks.tsv"),
    include_str!("../data/confidence/proportions.tsv"),
];

/// Within and seen, for one kind.
#[derive(Clone, Copy, Default)]
struct Count {
    within: f32,
    seen: f32,
}

impl Count {
    fn rate(self, prior: f32) -> f32 {
        (self.within + PRIOR_WEIGHT * prior) / (self.seen + PRIOR_WEIGHT)
    }
}

#[derive(Default)]
struct Table {
    /// By (FDP, cues key, closeness).
    exact: BTreeMap<(FeaturePointId, String, u8), Count>,
    /// By (FDP, placed by a cue, closeness).
    point: BTreeMap<(FeaturePointId, bool, u8), Count>,
    /// By (FDP group, placed by a cue, closeness).
    group: BTreeMap<(u8, bool, u8), Count>,
    /// By (placed by a cue, closeness).
    all: BTreeMap<(bool, u8), Count>,
}

impl Table {
    /// Sums the tables' counts; a line that does not read is left out (the tables are the crate's own, checked by a
    /// unit test).
    fn parse(texts: &[&str]) -> Self {
        let mut t = Table::default();
        for text in texts {
            for line in text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#')) {
                let fields: Vec<&str> = line.split('\t').collect();
                let [id, cues, class, within, seen] = fields[..] else {
                    continue;
                };
                let (Ok(id), Ok(class), Ok(within), Ok(seen)) = (
                    id.parse::<FeaturePointId>(),
                    class.parse::<u8>(),
                    within.parse::<f32>(),
                    seen.parse::<f32>(),
                ) else {
                    continue;
                };
                let cued = cues != "-";
                for c in [
                    t.exact.entry((id, cues.to_string(), class)).or_default(),
                    t.point.entry((id, cued, class)).or_default(),
                    t.group.entry((id.group, cued, class)).or_default(),
                    t.all.entry((cued, class)).or_default(),
                ] {
                    c.within += within;
                    c.seen += seen;
                }
            }
        }
        t
    }

    fn confidence(&self, id: FeaturePointId, cues: &str, class: u8) -> f32 {
        let cued = cues != "-";
        let get = |c: Option<&Count>| c.copied().unwrap_or_default();
        let all = get(self.all.get(&(cued, class)));
        let all_rate = (all.within + 1.0) / (all.seen + 2.0);
        let group_rate = get(self.group.get(&(id.group, cued, class))).rate(all_rate);
        let point_rate = get(self.point.get(&(id, cued, class))).rate(group_rate);
        get(self.exact.get(&(id, cues.to_string(), class))).rate(point_rate)
    }
}

fn table() -> &'static Table {
    static TABLE: OnceLock<Table> = OnceLock::new();
    TABLE.get_or_init(|| Table::parse(TABLES))
}

/// The key of a list of cues in the tables: sorted, joined by `+`; `-` for none (the fit alone).
pub fn cues_key(cues: &[String]) -> String {
    if cues.is_empty() {
        return "-".into();
    }
    let mut sorted: Vec<&str> = cues.iter().map(String::as_str).collect();
    sorted.sort_unstable();
    sorted.dedup();
    sorted.join("+")
}

/// Whether the calibration heads give `id` a true place, so that its confidence is measured; the others get
/// [`UNMEASURED_CONFIDENCE`].
pub fn confidence_is_measured(id: FeaturePointId) -> bool {
    !BY_PROPORTION
        .iter()
        .any(|(group, indices)| *group == id.group && indices.contains(&id.index))
}

/// The confidence of a point placed by `cues` (none: by the fit alone) whose place on the fitted template lay
/// `fit_gap_ens0` from the mesh, 0 to 1: see the module's docs.
pub(crate) fn measured_confidence(id: FeaturePointId, cues: &[String], fit_gap_ens0: f32) -> f32 {
    if confidence_is_measured(id) {
        table().confidence(id, &cues_key(cues), fit_gap_class(fit_gap_ens0))
    } else {
        UNMEASURED_CONFIDENCE
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    #[test]
    fn every_line_of_the_crates_tables_reads() {
        for text in TABLES {
            let lines: Vec<&str> = text
                .lines()
                .filter(|l| !l.trim().is_empty() && !l.starts_with('#'))
                .collect();
            assert!(!lines.is_empty());
            for line in lines {
                let fields: Vec<&str> = line.split('\t').collect();
                assert_eq!(fields.len(), 5, "{line:?}");
                assert!(
                    confidence_is_measured(fields[0].parse::<FeaturePointId>().unwrap()),
                    "{line:?}"
                );
                assert!(!fields[1].is_empty(), "{line:?}");
                assert!(fields[2].parse::<u8>().unwrap() <= 2, "{line:?}");
                let (within, seen) = (fields[3].parse::<u32>().unwrap(), fields[4].parse::<u32>().unwrap());
                assert!(within <= seen && seen > 0, "{line:?}");
            }
        }
    }

    #[test]
    fn counts_pull_a_kind_from_its_broader_kinds_rate_by_the_prior_weight() {
        let t = Table::parse(&[
            "2.2\tmouth slit\t0\t10\t10\n2.2\t-\t0\t0\t10\n2.3\tmouth slit\t0\t5\t10\n3.1\t-\t1\t3\t4\n",
        ]);
        let id = |s: &str| s.parse::<FeaturePointId>().unwrap();
        // Every point with a cue, closeness 0: 15 of 20 → a = 16 / 22; group 2 the same, (15 + 4 a) / 24; 2.2
        // with a cue: (10 + 4 g) / 14; exact: (10 + 4 p) / 14.
        let a = 16.0 / 22.0;
        let g = (15.0 + 4.0 * a) / 24.0;
        let p = (10.0 + 4.0 * g) / 14.0;
        let exact = (10.0 + 4.0 * p) / 14.0;
        assert!((t.confidence(id("2.2"), "mouth slit", 0) - exact).abs() < 1e-6);
        // Unseen cues on a seen point: the point's rate with a cue.
        assert!((t.confidence(id("2.2"), "lip fold", 0) - p).abs() < 1e-6);
        // By the fit alone: 0 of 10, pulled up by its broader kinds (all without a cue, closeness 0: 1 / 12).
        let a0 = 1.0 / 12.0;
        let g0 = (4.0 * a0) / 14.0;
        let p0 = (4.0 * g0) / 14.0;
        assert!((t.confidence(id("2.2"), "-", 0) - (4.0 * p0) / 14.0).abs() < 1e-6);
        // A point never seen: its group's rate; a closeness never seen: a half.
        assert!((t.confidence(id("2.7"), "mouth slit", 0) - g).abs() < 1e-6);
        assert!((t.confidence(id("2.2"), "mouth slit", 2) - 0.5).abs() < 1e-6);
        // 3.7 unseen, its group at closeness 1 by the fit alone: 3.1's 3 of 4, pulled to every such point's.
        let a1 = 4.0 / 6.0;
        let g1 = (3.0 + 4.0 * a1) / 8.0;
        assert!((t.confidence(id("3.7"), "-", 1) - g1).abs() < 1e-6);
    }

    #[test]
    fn closeness_classes_split_at_their_bounds() {
        assert_eq!(fit_gap_class(0.0), 0);
        assert_eq!(fit_gap_class(0.005_9), 0);
        assert_eq!(fit_gap_class(0.006), 1);
        assert_eq!(fit_gap_class(0.017), 1);
        assert_eq!(fit_gap_class(0.05), 2);
    }

    #[test]
    fn points_placed_by_proportion_are_not_measured_and_say_so() {
        let id = |s: &str| s.parse::<FeaturePointId>().unwrap();
        for n in ["4.5", "2.13", "10.9", "11.1", "9.15", "2.1"] {
            assert!(!confidence_is_measured(id(n)), "{n}");
            assert_eq!(measured_confidence(id(n), &[], 0.0), UNMEASURED_CONFIDENCE);
        }
        for n in ["2.2", "8.9", "3.7", "3.13", "9.3", "9.1", "3.5", "9.8", "6.1", "11.4"] {
            assert!(confidence_is_measured(id(n)), "{n}");
        }
        // Every FDP of the standard is one or the other, and the list names only FDPs.
        for (group, indices) in BY_PROPORTION {
            for i in *indices {
                FeaturePointId::new(*group, *i).unwrap();
            }
        }
    }

    #[test]
    fn cue_keys_are_sorted_and_the_fit_alone_is_a_dash() {
        assert_eq!(cues_key(&[]), "-");
        assert_eq!(
            cues_key(&["midline profile".into(), "fill rim".into()]),
            "fill rim+midline profile"
        );
    }
}
