//! Part labels: what each mesh vertex belongs to.

use serde::{Deserialize, Serialize};

/// What a mesh vertex is part of. Binding only lets a patch take the vertices whose label it accepts, so a lower-lip
/// vertex never binds to an upper-lip patch; rigid parts (teeth, tongue, eyeballs) are accepted by no patch and are
/// moved by the jaw, tongue and eye FAPs instead.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[repr(u8)]
pub enum PartLabel {
    /// Facial skin, scalp and neck.
    Skin = 0,
    /// The upper lip (above the lip line).
    UpperLip = 1,
    /// The lower lip (below the lip line).
    LowerLip = 2,
    /// Upper teeth (rigid, fixed to the skull).
    UpperTeeth = 3,
    /// Lower teeth (rigid, follow the jaw).
    LowerTeeth = 4,
    /// Upper gums.
    UpperGums = 5,
    /// Lower gums (follow the jaw).
    LowerGums = 6,
    /// The tongue.
    Tongue = 7,
    /// The left eyeball (face's own left, +x).
    LeftEye = 8,
    /// The right eyeball.
    RightEye = 9,
    /// The upper eyelids.
    UpperEyelid = 10,
    /// The lower eyelids.
    LowerEyelid = 11,
    /// The inside of the mouth.
    MouthCavity = 12,
}

impl PartLabel {
    /// Every label, in discriminant order.
    pub const ALL: [PartLabel; 13] = [
        PartLabel::Skin,
        PartLabel::UpperLip,
        PartLabel::LowerLip,
        PartLabel::UpperTeeth,
        PartLabel::LowerTeeth,
        PartLabel::UpperGums,
        PartLabel::LowerGums,
        PartLabel::Tongue,
        PartLabel::LeftEye,
        PartLabel::RightEye,
        PartLabel::UpperEyelid,
        PartLabel::LowerEyelid,
        PartLabel::MouthCavity,
    ];

    /// This label's bit in a [`PartMask`].
    pub const fn bit(self) -> PartMask {
        PartMask(1 << self as u8)
    }
}

/// A set of [`PartLabel`]s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct PartMask(pub u32);

impl PartMask {
    /// Whether `label` is in the set.
    pub const fn contains(self, label: PartLabel) -> bool {
        self.0 & label.bit().0 != 0
    }

    /// The set of `labels`.
    pub fn from_labels(labels: &[PartLabel]) -> Self {
        PartMask(labels.iter().fold(0, |m, l| m | l.bit().0))
    }
}
