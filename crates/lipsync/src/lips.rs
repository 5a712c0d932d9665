//! The eight SAPI-4 lip-shape parameters and the viseme → lip-shape table.

use serde::Deserialize;

use crate::LipsyncError;

pub use fap_codec::{LIP_PARAMETER_NAMES, LipShape};

#[derive(Deserialize)]
struct Row {
    viseme: u8,
    #[allow(dead_code, reason = "documentation in the data file")]
    name: String,
    #[serde(flatten)]
    shape: LipShape,
}

#[derive(Deserialize)]
struct TableFile {
    #[allow(dead_code, reason = "documentation in the data file")]
    about: String,
    visemes: Vec<Row>,
}

/// Viseme (MPEG-4, 0–14) → lip shape.
#[derive(Clone, Debug, PartialEq)]
pub struct LipTable {
    shapes: [LipShape; 15],
}

impl LipTable {
    /// The table shipped in `data/viseme_lips.json`.
    pub fn builtin() -> LipTable {
        match Self::from_json(include_str!("../data/viseme_lips.json")) {
            Ok(t) => t,
            Err(e) => unreachable!("the built-in lip table is checked by the tests: {e}"),
        }
    }

    /// Reads a table (same format as the built-in one); every viseme 0–14 exactly once.
    pub fn from_json(text: &str) -> Result<LipTable, LipsyncError> {
        let f: TableFile = serde_json::from_str(text).map_err(|e| LipsyncError::Data {
            what: "viseme lip table".into(),
            line: e.line(),
            message: e.to_string(),
        })?;
        let mut shapes = [None; 15];
        for r in f.visemes {
            let slot = shapes.get_mut(r.viseme as usize).ok_or_else(|| LipsyncError::Data {
                what: "viseme lip table".into(),
                line: 0,
                message: format!("viseme {} is outside 0-14", r.viseme),
            })?;
            if slot.replace(r.shape).is_some() {
                return Err(LipsyncError::Data {
                    what: "viseme lip table".into(),
                    line: 0,
                    message: format!("viseme {} appears twice", r.viseme),
                });
            }
        }
        let mut out = [LipShape::NEUTRAL; 15];
        for (i, s) in shapes.iter().enumerate() {
            out[i] = s.ok_or_else(|| LipsyncError::Data {
                what: "viseme lip table".into(),
                line: 0,
                message: format!("viseme {i} is missing"),
            })?;
        }
        Ok(LipTable { shapes: out })
    }

    /// The shape of viseme `v` (neutral outside 0–14).
    pub fn shape(&self, v: u8) -> LipShape {
        self.shapes.get(v as usize).copied().unwrap_or(LipShape::NEUTRAL)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_table_loads_and_has_the_papers_w_row() {
        let t = LipTable::builtin();
        assert_eq!(t.shape(14).to_array(), [243, 0, 153, 32, 0, 0, 0, 48]);
        assert_eq!(t.shape(1).mouth_height, 0);
        assert_eq!(t.shape(0), LipShape::NEUTRAL);
    }

    #[test]
    fn bad_tables_are_typed_errors() {
        assert!(LipTable::from_json("{").is_err());
        assert!(LipTable::from_json(r#"{"about":"","visemes":[]}"#).is_err());
        let dup = include_str!("../data/viseme_lips.json").replace("\"viseme\": 13", "\"viseme\": 12");
        assert!(LipTable::from_json(&dup).is_err());
    }
}
