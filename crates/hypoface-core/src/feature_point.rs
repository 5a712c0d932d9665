//! MPEG-4 feature-point identifiers ("2.1", "8.3", …).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::CoreError;

/// Number of feature points in each MPEG-4 FDP group 2–11 (ISO/IEC 14496-2 Annex C, FDP feature point set;
/// group sizes 14, 14, 6, 4, 4, 1, 10, 15, 10, 6 = 84 points).
pub const FEATURE_POINT_GROUP_SIZES: [(u8, u8); 10] = [
    (2, 14),
    (3, 14),
    (4, 6),
    (5, 4),
    (6, 4),
    (7, 1),
    (8, 10),
    (9, 15),
    (10, 10),
    (11, 6),
];

/// One MPEG-4 feature point, `group.index`, for example `2.1` (bottom of the chin).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FeaturePointId {
    /// FDP group, 2–11.
    pub group: u8,
    /// Index within the group, from 1.
    pub index: u8,
}

impl FeaturePointId {
    /// A feature point id, checked against the 84 points of the standard.
    pub fn new(group: u8, index: u8) -> Result<Self, CoreError> {
        let size = FEATURE_POINT_GROUP_SIZES
            .iter()
            .find(|(g, _)| *g == group)
            .map(|(_, n)| *n);
        match size {
            Some(n) if (1..=n).contains(&index) => Ok(Self { group, index }),
            _ => Err(CoreError::UnknownFeaturePoint {
                name: format!("{group}.{index}"),
            }),
        }
    }

    /// The partner of this point on the other side of the face (itself on the midline). Right-hand points normally
    /// carry the even number; the exceptions follow the FDP table (3.7/3.12, 3.11/3.8, 8.10/8.9, 9.5/9.4, 9.7/9.6,
    /// 11.3/11.2 and group 2's lip and jaw points).
    pub fn mirrored(self) -> FeaturePointId {
        const MIDLINE: [(u8, u8); 20] = [
            (2, 1),
            (2, 2),
            (2, 3),
            (2, 10),
            (6, 1),
            (6, 2),
            (7, 1),
            (8, 1),
            (8, 2),
            (9, 3),
            (9, 8),
            (9, 9),
            (9, 10),
            (9, 11),
            (9, 12),
            (9, 15),
            (11, 1),
            (11, 4),
            (11, 5),
            (11, 6),
        ];
        const PAIRS: [((u8, u8), (u8, u8)); 11] = [
            ((2, 4), (2, 5)),
            ((2, 6), (2, 7)),
            ((2, 8), (2, 9)),
            ((2, 11), (2, 12)),
            ((2, 13), (2, 14)),
            ((3, 7), (3, 12)),
            ((3, 11), (3, 8)),
            ((8, 10), (8, 9)),
            ((9, 5), (9, 4)),
            ((9, 7), (9, 6)),
            ((11, 3), (11, 2)),
        ];
        let me = (self.group, self.index);
        if MIDLINE.contains(&me) {
            return self;
        }
        let other = PAIRS
            .iter()
            .find_map(|&(l, r)| {
                if me == l {
                    Some(r)
                } else if me == r {
                    Some(l)
                } else {
                    None
                }
            })
            .unwrap_or(if self.index % 2 == 1 {
                (self.group, self.index + 1)
            } else {
                (self.group, self.index - 1)
            });
        FeaturePointId {
            group: other.0,
            index: other.1,
        }
    }

    /// All 84 feature points in standard order (2.1 … 11.6).
    pub fn all() -> impl Iterator<Item = FeaturePointId> {
        FEATURE_POINT_GROUP_SIZES
            .iter()
            .flat_map(|&(group, n)| (1..=n).map(move |index| FeaturePointId { group, index }))
    }
}

impl fmt::Display for FeaturePointId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}.{}", self.group, self.index)
    }
}

impl FromStr for FeaturePointId {
    type Err = CoreError;
    fn from_str(s: &str) -> Result<Self, CoreError> {
        let bad = || CoreError::UnknownFeaturePoint { name: s.to_owned() };
        let (g, i) = s.trim().split_once('.').ok_or_else(bad)?;
        let group = g.parse::<u8>().map_err(|_| bad())?;
        let index = i.parse::<u8>().map_err(|_| bad())?;
        Self::new(group, index).map_err(|_| bad())
    }
}

impl Serialize for FeaturePointId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for FeaturePointId {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn there_are_84_points_and_they_round_trip() {
        let all: Vec<_> = FeaturePointId::all().collect();
        assert_eq!(all.len(), 84);
        for p in all {
            assert_eq!(p.to_string().parse::<FeaturePointId>().unwrap(), p);
        }
    }

    #[test]
    fn mirroring_pairs_every_point_within_the_standard() {
        for p in FeaturePointId::all() {
            let m = p.mirrored();
            assert!(FeaturePointId::new(m.group, m.index).is_ok(), "{p} -> {m}");
            assert_eq!(m.mirrored(), p, "{p}");
        }
        assert_eq!("3.5".parse::<FeaturePointId>().unwrap().mirrored().to_string(), "3.6");
        assert_eq!("3.11".parse::<FeaturePointId>().unwrap().mirrored().to_string(), "3.8");
        assert_eq!("2.1".parse::<FeaturePointId>().unwrap().mirrored().to_string(), "2.1");
    }

    #[test]
    fn rejects_points_outside_the_standard() {
        for bad in ["1.1", "2.15", "7.2", "12.1", "2", "x.y", "", "2.0", "-2.1"] {
            assert!(bad.parse::<FeaturePointId>().is_err(), "{bad}");
        }
    }
}
