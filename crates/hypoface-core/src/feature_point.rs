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
    fn rejects_points_outside_the_standard() {
        for bad in ["1.1", "2.15", "7.2", "12.1", "2", "x.y", "", "2.0", "-2.1"] {
            assert!(bad.parse::<FeaturePointId>().is_err(), "{bad}");
        }
    }
}
