//! The eight SAPI-4 lip-shape parameters (the paper's TTS output, SAPI 4 `TTSMOUTH`).

use serde::{Deserialize, Serialize};

/// SAPI-4 `TTSMOUTH`: eight parameters, each 0–255 (semantics in `data/viseme_lips.json`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct LipShape {
    /// Inner-lip opening, relative to the mouth width.
    pub mouth_height: u8,
    /// 128 = neutral width, 0 = 3/5, 255 = 7/5.
    pub mouth_width: u8,
    /// 128 = neutral; above raises the corners.
    pub mouth_upturn: u8,
    /// Jaw opening.
    pub jaw_open: u8,
    /// Upper teeth shown.
    pub teeth_upper_visible: u8,
    /// Lower teeth shown.
    pub teeth_lower_visible: u8,
    /// Tongue tip position, 0 rest .. 255 at the upper teeth ridge.
    pub tongue_posn: u8,
    /// Lip tension.
    pub lip_tension: u8,
}

/// Parameter names in [`LipShape::to_array`] order.
pub const LIP_PARAMETER_NAMES: [&str; 8] = [
    "mouth_height",
    "mouth_width",
    "mouth_upturn",
    "jaw_open",
    "teeth_upper_visible",
    "teeth_lower_visible",
    "tongue_posn",
    "lip_tension",
];

impl LipShape {
    /// The neutral (closed, relaxed) mouth.
    pub const NEUTRAL: LipShape = LipShape {
        mouth_height: 0,
        mouth_width: 128,
        mouth_upturn: 128,
        jaw_open: 0,
        teeth_upper_visible: 0,
        teeth_lower_visible: 0,
        tongue_posn: 0,
        lip_tension: 0,
    };

    /// The parameters in SAPI-4 order.
    pub fn to_array(self) -> [u8; 8] {
        [
            self.mouth_height,
            self.mouth_width,
            self.mouth_upturn,
            self.jaw_open,
            self.teeth_upper_visible,
            self.teeth_lower_visible,
            self.tongue_posn,
            self.lip_tension,
        ]
    }

    /// From parameters in SAPI-4 order.
    pub fn from_array(a: [u8; 8]) -> Self {
        LipShape {
            mouth_height: a[0],
            mouth_width: a[1],
            mouth_upturn: a[2],
            jaw_open: a[3],
            teeth_upper_visible: a[4],
            teeth_lower_visible: a[5],
            tongue_posn: a[6],
            lip_tension: a[7],
        }
    }
}
