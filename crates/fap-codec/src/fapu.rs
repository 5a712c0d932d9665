//! Facial animation parameter units, measured on a neutral face (ISO/IEC 14496-2, FAPU table).

use std::collections::HashMap;

use hypoface_core::{FeaturePointId, Vec3};
use serde::Serialize;

use crate::{FapError, FapuKind};

/// One angle unit: 10⁻⁵ rad.
pub const AU_RAD: f32 = 1e-5;

/// The five distance FAPU of a neutral face, as the distances themselves (model units, before the /1024).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[allow(non_snake_case, reason = "the standard's names")]
pub struct Fapu {
    /// IRISD0 = 3.1.y − 3.3.y: upper to lower eyelid of the left eye (= iris diameter on a neutral face).
    pub IRISD0: f32,
    /// ES0 = 3.5.x − 3.6.x: pupil to pupil.
    pub ES0: f32,
    /// ENS0 = 3.5.y − 9.15.y: eye to nose bottom.
    pub ENS0: f32,
    /// MNS0 = 9.15.y − 2.2.y: nose bottom to the inner upper lip.
    pub MNS0: f32,
    /// MW0 = 8.3.x − 8.4.x: outer lip corner to corner.
    pub MW0: f32,
}

/// A feature point named in this crate's own tables (always valid).
/// The feature point of a fixed name ("2.1", "8.10" …: the crate's own tables), read without the general parser's
/// checks (it runs for every FAP of every frame).
pub(crate) fn fp(s: &str) -> FeaturePointId {
    let (g, i) = s.split_once('.').unwrap_or((s, "0"));
    let num = |t: &str| {
        t.bytes()
            .fold(0u8, |a, b| a.wrapping_mul(10).wrapping_add(b.wrapping_sub(b'0')))
    };
    FeaturePointId {
        group: num(g),
        index: num(i),
    }
}

impl Fapu {
    /// Measures the FAPU on a neutral face aligned to the MPEG-4 axes, with the standard's single-axis differences.
    /// Needs 3.1, 3.3, 3.5, 3.6, 9.15, 2.2, 8.3 and 8.4.
    pub fn measure(points: &HashMap<FeaturePointId, Vec3>) -> Result<Fapu, FapError> {
        let get = |name: &str| {
            points
                .get(&fp(name))
                .copied()
                .ok_or_else(|| FapError::MissingFeaturePoint(name.into()))
        };
        let f = Fapu {
            IRISD0: get("3.1")?.y - get("3.3")?.y,
            ES0: get("3.5")?.x - get("3.6")?.x,
            ENS0: get("3.5")?.y - get("9.15")?.y,
            MNS0: get("9.15")?.y - get("2.2")?.y,
            MW0: get("8.3")?.x - get("8.4")?.x,
        };
        f.validate()?;
        Ok(f)
    }

    /// Checks that every distance is positive and finite.
    pub fn validate(&self) -> Result<(), FapError> {
        for (unit, value) in [
            ("IRISD0", self.IRISD0),
            ("ES0", self.ES0),
            ("ENS0", self.ENS0),
            ("MNS0", self.MNS0),
            ("MW0", self.MW0),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(FapError::BadFapu { unit, value });
            }
        }
        Ok(())
    }

    /// The size of one unit of `kind` in model units (distance/1024), or radians for AU; 0 for no unit.
    pub fn unit(&self, kind: FapuKind) -> f32 {
        match kind {
            FapuKind::Irisd => self.IRISD0 / 1024.0,
            FapuKind::Es => self.ES0 / 1024.0,
            FapuKind::Ens => self.ENS0 / 1024.0,
            FapuKind::Mns => self.MNS0 / 1024.0,
            FapuKind::Mw => self.MW0 / 1024.0,
            FapuKind::Au => AU_RAD,
            FapuKind::None => 0.0,
        }
    }
}
