//! How far a located feature point can be trusted: a confidence measured, not guessed.
//!
//! A point's confidence is the share of points of its kind — the same FDP, placed by the same cues (or by the
//! template's fit alone) — that lay within [`CONFIDENCE_WITHIN_ENS0`] of their true place on the project's calibration heads:
//! generated heads re-meshed so that no vertex survives, whose every point is known (the odd-numbered ones of
//! `crates/import/tests/accuracy.rs`; the even-numbered ones, MediaPipe's canonical face and the default head's own
//! file are kept out, to measure it on). The counts are in `data/confidence/`, one file per family of heads,
//! written by that test with `HYPOFACE_UPDATE_CONFIDENCE=1`.
//!
//! Kinds seen on few heads borrow from broader ones: the same FDP by any cue (or none), then the FDP's group (its
//! major number) with or without a cue, each weighing as [`PRIOR_WEIGHT`] heads (a Beta prior; the broadest level
//! starts from one head in and one out).

use std::collections::BTreeMap;
use std::sync::OnceLock;

use hypoface_core::FeaturePointId;

/// The tolerance a confidence is the chance of: 0.05 ENS0, about 2.5 mm on an adult face.
pub const CONFIDENCE_WITHIN_ENS0: f32 = 0.05;
/// How many heads' worth a broader kind's rate weighs against a narrower kind's own counts.
const PRIOR_WEIGHT: f32 = 4.0;

/// The calibration counts, one file per family of heads (tab-separated lines: FDP, cues, within, heads; `#` starts a
/// comment; cues joined by `+`, sorted, `-` for the fit alone).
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
    /// By (FDP, cues key).
    exact: BTreeMap<(FeaturePointId, String), Count>,
    /// By (FDP, placed by a cue).
    point: BTreeMap<(FeaturePointId, bool), Count>,
    /// By (FDP group, placed by a cue).
    group: BTreeMap<(u8, bool), Count>,
}

impl Table {
    /// Sums the tables' counts; a line that does not read is left out (the tables are the crate's own, checked by a
    /// unit test).
    fn parse(texts: &[&str]) -> Self {
        let mut t = Table::default();
        for text in texts {
            for line in text.lines().filter(|l| !l.trim().is_empty() && !l.starts_with('#')) {
                let fields: Vec<&str> = line.split('\t').collect();
                let [id, cues, within, seen] = fields[..] else { continue };
                let (Ok(id), Ok(within), Ok(seen)) =
                    (id.parse::<FeaturePointId>(), within.parse::<f32>(), seen.parse::<f32>())
                else {
                    continue;
                };
                let cued = cues != "-";
                for c in [
                    t.exact.entry((id, cues.to_string())).or_default(),
                    t.point.entry((id, cued)).or_default(),
                    t.group.entry((id.group, cued)).or_default(),
                ] {
                    c.within += within;
                    c.seen += seen;
                }
            }
        }
        t
    }

    fn confidence(&self, id: FeaturePointId, cues: &str) -> f32 {
        let cued = cues != "-";
        let get = |c: Option<&Count>| c.copied().unwrap_or_default();
        let group = get(self.group.get(&(id.group, cued)));
        let group_rate = (group.within + 1.0) / (group.seen + 2.0);
        let point_rate = get(self.point.get(&(id, cued))).rate(group_rate);
        get(self.exact.get(&(id, cues.to_string()))).rate(point_rate)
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

/// The confidence of a point placed by `cues` (none: by the fit alone), 0 to 1: see the module's docs.
pub(crate) fn measured_confidence(id: FeaturePointId, cues: &[String]) -> f32 {
    table().confidence(id, &cues_key(cues))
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
                assert_eq!(fields.len(), 4, "{line:?}");
                fields[0].parse::<FeaturePointId>().unwrap();
                assert!(!fields[1].is_empty(), "{line:?}");
                let (within, seen) = (fields[2].parse::<u32>().unwrap(), fields[3].parse::<u32>().unwrap());
                assert!(within <= seen && seen > 0, "{line:?}");
            }
        }
    }

    #[test]
    fn counts_pull_a_kind_from_its_broader_kinds_rate_by_the_prior_weight() {
        let t = Table::parse(&["2.2\tmouth slit\t10\t10\n2.2\t-\t0\t10\n2.3\tmouth slit\t5\t10\n"]);
        let id = |s: &str| s.parse::<FeaturePointId>().unwrap();
        // Group 2 with a cue: 15 of 20 → (15 + 1) / 22; 2.2 with a cue: (10 + 4 g) / 14; exact: (10 + 4 p) / 14.
        let g = 16.0 / 22.0;
        let p = (10.0 + 4.0 * g) / 14.0;
        let exact = (10.0 + 4.0 * p) / 14.0;
        assert!((t.confidence(id("2.2"), "mouth slit") - exact).abs() < 1e-6);
        // Unseen cues on a seen point: the point's rate with a cue.
        assert!((t.confidence(id("2.2"), "lip fold") - (4.0 * p) / 4.0).abs() < 1e-6);
        // By the fit alone: 0 of 10, pulled up by its group (1 / 12).
        let g0 = 1.0 / 12.0;
        let p0 = (4.0 * g0) / 14.0;
        assert!((t.confidence(id("2.2"), "-") - (4.0 * p0) / 14.0).abs() < 1e-6);
        // A point never seen: its group's rate.
        assert!((t.confidence(id("2.7"), "mouth slit") - g).abs() < 1e-6);
        assert!((t.confidence(id("4.1"), "-") - 0.5).abs() < 1e-6);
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
