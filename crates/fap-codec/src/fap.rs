//! The 68 MPEG-4 facial animation parameters (ISO/IEC 14496-2, Annex C, FAP table).
//!
//! Every row's unit, direction, group, feature point, quantisation step and default I/P ranges follow the standard's
//! table as implemented and cross-checked by independent MPEG-4 tools (visage|SDK FBA codec tables, Xface 1.0,
//! Greta, CANDIDE-3), collected in the project's reference notes (mpeg4-fba-tables, T1).

use std::fmt;

use serde::{Serialize, Serializer};

/// The facial animation parameter unit a FAP is measured in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "UPPERCASE")]
pub enum FapuKind {
    /// Iris diameter IRISD0/1024.
    Irisd,
    /// Eye separation ES0/1024.
    Es,
    /// Eye–nose separation ENS0/1024.
    Ens,
    /// Mouth–nose separation MNS0/1024.
    Mns,
    /// Mouth width MW0/1024.
    Mw,
    /// Angle unit, 10⁻⁵ rad.
    Au,
    /// No unit (FAP 1 viseme and FAP 2 expression).
    None,
}

impl FapuKind {
    /// The unit's name as the standard writes it.
    pub fn name(self) -> &'static str {
        match self {
            FapuKind::Irisd => "IRISD",
            FapuKind::Es => "ES",
            FapuKind::Ens => "ENS",
            FapuKind::Mns => "MNS",
            FapuKind::Mw => "MW",
            FapuKind::Au => "AU",
            FapuKind::None => "-",
        }
    }
}

/// The direction a positive value moves, in face terms ("left" is the face's own left).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum PositiveDirection {
    /// −y.
    Down,
    /// +y.
    Up,
    /// +x (the face's left).
    Left,
    /// −x.
    Right,
    /// +z.
    Forward,
    /// Pupil dilation.
    Growing,
    /// Tongue roll.
    ConcaveUpward,
    /// FAP 1 and 2.
    None,
}

impl PositiveDirection {
    /// The model-space unit vector of a translation (x = face's left, y up, z out of the face); rotations and the
    /// non-spatial FAPs give the axis of the rotation's visible motion.
    pub fn vector(self) -> [f32; 3] {
        match self {
            PositiveDirection::Down => [0.0, -1.0, 0.0],
            PositiveDirection::Up => [0.0, 1.0, 0.0],
            PositiveDirection::Left => [1.0, 0.0, 0.0],
            PositiveDirection::Right => [-1.0, 0.0, 0.0],
            PositiveDirection::Forward => [0.0, 0.0, 1.0],
            PositiveDirection::Growing | PositiveDirection::ConcaveUpward | PositiveDirection::None => [0.0, 0.0, 0.0],
        }
    }
}

/// A FAP number, 1–68.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct FapId(u8);

/// Every FAP by its standard name (`FapId::OPEN_JAW` is FAP 3), so code names the parameter it moves.
impl FapId {
    /// FAP 1, `viseme`.
    pub const VISEME: FapId = FapId(1);
    /// FAP 2, `expression`.
    pub const EXPRESSION: FapId = FapId(2);
    /// FAP 3, `open_jaw`.
    pub const OPEN_JAW: FapId = FapId(3);
    /// FAP 4, `lower_t_midlip`.
    pub const LOWER_T_MIDLIP: FapId = FapId(4);
    /// FAP 5, `raise_b_midlip`.
    pub const RAISE_B_MIDLIP: FapId = FapId(5);
    /// FAP 6, `stretch_l_cornerlip`.
    pub const STRETCH_L_CORNERLIP: FapId = FapId(6);
    /// FAP 7, `stretch_r_cornerlip`.
    pub const STRETCH_R_CORNERLIP: FapId = FapId(7);
    /// FAP 8, `lower_t_lip_lm`.
    pub const LOWER_T_LIP_LM: FapId = FapId(8);
    /// FAP 9, `lower_t_lip_rm`.
    pub const LOWER_T_LIP_RM: FapId = FapId(9);
    /// FAP 10, `raise_b_lip_lm`.
    pub const RAISE_B_LIP_LM: FapId = FapId(10);
    /// FAP 11, `raise_b_lip_rm`.
    pub const RAISE_B_LIP_RM: FapId = FapId(11);
    /// FAP 12, `raise_l_cornerlip`.
    pub const RAISE_L_CORNERLIP: FapId = FapId(12);
    /// FAP 13, `raise_r_cornerlip`.
    pub const RAISE_R_CORNERLIP: FapId = FapId(13);
    /// FAP 14, `thrust_jaw`.
    pub const THRUST_JAW: FapId = FapId(14);
    /// FAP 15, `shift_jaw`.
    pub const SHIFT_JAW: FapId = FapId(15);
    /// FAP 16, `push_b_lip`.
    pub const PUSH_B_LIP: FapId = FapId(16);
    /// FAP 17, `push_t_lip`.
    pub const PUSH_T_LIP: FapId = FapId(17);
    /// FAP 18, `depress_chin`.
    pub const DEPRESS_CHIN: FapId = FapId(18);
    /// FAP 19, `close_t_l_eyelid`.
    pub const CLOSE_T_L_EYELID: FapId = FapId(19);
    /// FAP 20, `close_t_r_eyelid`.
    pub const CLOSE_T_R_EYELID: FapId = FapId(20);
    /// FAP 21, `close_b_l_eyelid`.
    pub const CLOSE_B_L_EYELID: FapId = FapId(21);
    /// FAP 22, `close_b_r_eyelid`.
    pub const CLOSE_B_R_EYELID: FapId = FapId(22);
    /// FAP 23, `yaw_l_eyeball`.
    pub const YAW_L_EYEBALL: FapId = FapId(23);
    /// FAP 24, `yaw_r_eyeball`.
    pub const YAW_R_EYEBALL: FapId = FapId(24);
    /// FAP 25, `pitch_l_eyeball`.
    pub const PITCH_L_EYEBALL: FapId = FapId(25);
    /// FAP 26, `pitch_r_eyeball`.
    pub const PITCH_R_EYEBALL: FapId = FapId(26);
    /// FAP 27, `thrust_l_eyeball`.
    pub const THRUST_L_EYEBALL: FapId = FapId(27);
    /// FAP 28, `thrust_r_eyeball`.
    pub const THRUST_R_EYEBALL: FapId = FapId(28);
    /// FAP 29, `dilate_l_pupil`.
    pub const DILATE_L_PUPIL: FapId = FapId(29);
    /// FAP 30, `dilate_r_pupil`.
    pub const DILATE_R_PUPIL: FapId = FapId(30);
    /// FAP 31, `raise_l_i_eyebrow`.
    pub const RAISE_L_I_EYEBROW: FapId = FapId(31);
    /// FAP 32, `raise_r_i_eyebrow`.
    pub const RAISE_R_I_EYEBROW: FapId = FapId(32);
    /// FAP 33, `raise_l_m_eyebrow`.
    pub const RAISE_L_M_EYEBROW: FapId = FapId(33);
    /// FAP 34, `raise_r_m_eyebrow`.
    pub const RAISE_R_M_EYEBROW: FapId = FapId(34);
    /// FAP 35, `raise_l_o_eyebrow`.
    pub const RAISE_L_O_EYEBROW: FapId = FapId(35);
    /// FAP 36, `raise_r_o_eyebrow`.
    pub const RAISE_R_O_EYEBROW: FapId = FapId(36);
    /// FAP 37, `squeeze_l_eyebrow`.
    pub const SQUEEZE_L_EYEBROW: FapId = FapId(37);
    /// FAP 38, `squeeze_r_eyebrow`.
    pub const SQUEEZE_R_EYEBROW: FapId = FapId(38);
    /// FAP 39, `puff_l_cheek`.
    pub const PUFF_L_CHEEK: FapId = FapId(39);
    /// FAP 40, `puff_r_cheek`.
    pub const PUFF_R_CHEEK: FapId = FapId(40);
    /// FAP 41, `lift_l_cheek`.
    pub const LIFT_L_CHEEK: FapId = FapId(41);
    /// FAP 42, `lift_r_cheek`.
    pub const LIFT_R_CHEEK: FapId = FapId(42);
    /// FAP 43, `shift_tongue_tip`.
    pub const SHIFT_TONGUE_TIP: FapId = FapId(43);
    /// FAP 44, `raise_tongue_tip`.
    pub const RAISE_TONGUE_TIP: FapId = FapId(44);
    /// FAP 45, `thrust_tongue_tip`.
    pub const THRUST_TONGUE_TIP: FapId = FapId(45);
    /// FAP 46, `raise_tongue`.
    pub const RAISE_TONGUE: FapId = FapId(46);
    /// FAP 47, `tongue_roll`.
    pub const TONGUE_ROLL: FapId = FapId(47);
    /// FAP 48, `head_pitch`.
    pub const HEAD_PITCH: FapId = FapId(48);
    /// FAP 49, `head_yaw`.
    pub const HEAD_YAW: FapId = FapId(49);
    /// FAP 50, `head_roll`.
    pub const HEAD_ROLL: FapId = FapId(50);
    /// FAP 51, `lower_t_midlip_o`.
    pub const LOWER_T_MIDLIP_O: FapId = FapId(51);
    /// FAP 52, `raise_b_midlip_o`.
    pub const RAISE_B_MIDLIP_O: FapId = FapId(52);
    /// FAP 53, `stretch_l_cornerlip_o`.
    pub const STRETCH_L_CORNERLIP_O: FapId = FapId(53);
    /// FAP 54, `stretch_r_cornerlip_o`.
    pub const STRETCH_R_CORNERLIP_O: FapId = FapId(54);
    /// FAP 55, `lower_t_lip_lm_o`.
    pub const LOWER_T_LIP_LM_O: FapId = FapId(55);
    /// FAP 56, `lower_t_lip_rm_o`.
    pub const LOWER_T_LIP_RM_O: FapId = FapId(56);
    /// FAP 57, `raise_b_lip_lm_o`.
    pub const RAISE_B_LIP_LM_O: FapId = FapId(57);
    /// FAP 58, `raise_b_lip_rm_o`.
    pub const RAISE_B_LIP_RM_O: FapId = FapId(58);
    /// FAP 59, `raise_l_cornerlip_o`.
    pub const RAISE_L_CORNERLIP_O: FapId = FapId(59);
    /// FAP 60, `raise_r_cornerlip_o`.
    pub const RAISE_R_CORNERLIP_O: FapId = FapId(60);
    /// FAP 61, `stretch_l_nose`.
    pub const STRETCH_L_NOSE: FapId = FapId(61);
    /// FAP 62, `stretch_r_nose`.
    pub const STRETCH_R_NOSE: FapId = FapId(62);
    /// FAP 63, `raise_nose`.
    pub const RAISE_NOSE: FapId = FapId(63);
    /// FAP 64, `bend_nose`.
    pub const BEND_NOSE: FapId = FapId(64);
    /// FAP 65, `raise_l_ear`.
    pub const RAISE_L_EAR: FapId = FapId(65);
    /// FAP 66, `raise_r_ear`.
    pub const RAISE_R_EAR: FapId = FapId(66);
    /// FAP 67, `pull_l_ear`.
    pub const PULL_L_EAR: FapId = FapId(67);
    /// FAP 68, `pull_r_ear`.
    pub const PULL_R_EAR: FapId = FapId(68);
}

impl FapId {
    /// `n` if it is 1–68.
    pub const fn new(n: u8) -> Option<FapId> {
        if n >= 1 && n as usize <= FAP_COUNT {
            Some(FapId(n))
        } else {
            None
        }
    }

    /// The number.
    pub const fn get(self) -> u8 {
        self.0
    }

    /// The table row.
    pub fn info(self) -> &'static FapInfo {
        &FAPS[self.0 as usize - 1]
    }

    /// All 68, in order.
    pub fn all() -> impl Iterator<Item = FapId> {
        (1..=FAP_COUNT as u8).map(FapId)
    }

    /// Looks a FAP up by its standard name or a known alias (other tools' spellings).
    pub fn from_name(name: &str) -> Option<FapId> {
        let n = name.trim();
        FAPS.iter()
            .find(|f| f.name == n || f.aliases.contains(&n))
            .and_then(|f| FapId::new(f.id))
    }
}

impl fmt::Display for FapId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

impl Serialize for FapId {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(self.0)
    }
}

/// Number of FAPs.
pub const FAP_COUNT: usize = 68;

/// One row of the FAP table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FapInfo {
    /// FAP number.
    pub id: u8,
    /// Standard name.
    pub name: &'static str,
    /// Other spellings seen in tools (GPAC, visage, typos in public tables).
    pub aliases: &'static [&'static str],
    /// Unit.
    pub unit: FapuKind,
    /// Unidirectional (values ≥ 0 only) or bidirectional.
    pub unidirectional: bool,
    /// Positive direction.
    pub direction: PositiveDirection,
    /// FAP group 1–10.
    pub group: u8,
    /// The feature point it moves, where the standard names one ("2.1"); eyeball and head rotations name none.
    pub feature_point: Option<&'static str>,
    /// Quantisation step QP.
    pub quant_step: u16,
    /// Default I-frame range (± quantised units).
    pub i_max: u16,
    /// Default P-frame range.
    pub p_max: u16,
}

impl FapInfo {
    /// The largest magnitude the default I range allows, in FAPU: I max × QP.
    pub fn default_range(&self) -> f32 {
        self.i_max as f32 * self.quant_step as f32
    }
}

macro_rules! faps {
    ($( $id:literal $name:literal [$($alias:literal),*] $unit:ident $ub:ident $dir:ident $grp:literal $fp:expr, $qp:literal $imax:literal $pmax:literal; )*) => {
        /// The 68 FAPs, in order (index = FAP number − 1).
        pub static FAPS: [FapInfo; FAP_COUNT] = [$(
            FapInfo {
                id: $id,
                name: $name,
                aliases: &[$($alias),*],
                unit: FapuKind::$unit,
                unidirectional: faps!(@ub $ub),
                direction: PositiveDirection::$dir,
                group: $grp,
                feature_point: $fp,
                quant_step: $qp,
                i_max: $imax,
                p_max: $pmax,
            },
        )*];
    };
    (@ub U) => { true };
    (@ub B) => { false };
    (@ub X) => { false };
}

faps! {
    1 "viseme" [] None X None 1 None, 1 14 14;
    2 "expression" [] None X None 1 None, 1 63 63;
    3 "open_jaw" [] Mns U Down 2 Some("2.1"), 4 1080 360;
    4 "lower_t_midlip" [] Mns B Down 2 Some("2.2"), 2 600 180;
    5 "raise_b_midlip" [] Mns B Up 2 Some("2.3"), 2 1860 600;
    6 "stretch_l_cornerlip" ["stretch_l_corner"] Mw B Left 2 Some("2.4"), 2 600 180;
    7 "stretch_r_cornerlip" ["stretch_r_corner"] Mw B Right 2 Some("2.5"), 2 600 180;
    8 "lower_t_lip_lm" [] Mns B Down 2 Some("2.6"), 2 600 180;
    9 "lower_t_lip_rm" [] Mns B Down 2 Some("2.7"), 2 600 180;
    10 "raise_b_lip_lm" ["lower_b_lip_lm"] Mns B Up 2 Some("2.8"), 2 1860 600;
    11 "raise_b_lip_rm" ["lower_b_lip_rm"] Mns B Up 2 Some("2.9"), 2 1860 600;
    12 "raise_l_cornerlip" [] Mns B Up 2 Some("2.4"), 2 600 180;
    13 "raise_r_cornerlip" [] Mns B Up 2 Some("2.5"), 2 600 180;
    14 "thrust_jaw" [] Mns U Forward 2 Some("2.1"), 1 600 180;
    15 "shift_jaw" [] Mw B Right 2 Some("2.1"), 1 1080 360;
    16 "push_b_lip" [] Mns B Forward 2 Some("2.3"), 1 1080 360;
    17 "push_t_lip" [] Mns B Forward 2 Some("2.2"), 1 1080 360;
    18 "depress_chin" [] Mns B Up 2 Some("2.10"), 1 420 180;
    19 "close_t_l_eyelid" [] Irisd B Down 3 Some("3.1"), 1 1080 600;
    20 "close_t_r_eyelid" [] Irisd B Down 3 Some("3.2"), 1 1080 600;
    21 "close_b_l_eyelid" [] Irisd B Up 3 Some("3.3"), 1 600 240;
    22 "close_b_r_eyelid" [] Irisd B Up 3 Some("3.4"), 1 600 240;
    23 "yaw_l_eyeball" [] Au B Left 3 None, 128 1200 420;
    24 "yaw_r_eyeball" [] Au B Left 3 None, 128 1200 420;
    25 "pitch_l_eyeball" [] Au B Down 3 None, 128 900 300;
    26 "pitch_r_eyeball" [] Au B Down 3 None, 128 900 300;
    27 "thrust_l_eyeball" [] Es B Forward 3 None, 1 600 180;
    28 "thrust_r_eyeball" ["thrust_r_eyebal"] Es B Forward 3 None, 1 600 180;
    29 "dilate_l_pupil" [] Irisd B Growing 3 Some("3.5"), 1 420 120;
    30 "dilate_r_pupil" [] Irisd B Growing 3 Some("3.6"), 1 420 120;
    31 "raise_l_i_eyebrow" [] Ens B Up 4 Some("4.1"), 2 900 360;
    32 "raise_r_i_eyebrow" [] Ens B Up 4 Some("4.2"), 2 900 360;
    33 "raise_l_m_eyebrow" [] Ens B Up 4 Some("4.3"), 2 900 360;
    34 "raise_r_m_eyebrow" [] Ens B Up 4 Some("4.4"), 2 900 360;
    35 "raise_l_o_eyebrow" [] Ens B Up 4 Some("4.5"), 2 900 360;
    36 "raise_r_o_eyebrow" [] Ens B Up 4 Some("4.6"), 2 900 360;
    37 "squeeze_l_eyebrow" [] Es B Right 4 Some("4.1"), 1 900 300;
    38 "squeeze_r_eyebrow" [] Es B Left 4 Some("4.2"), 1 900 300;
    39 "puff_l_cheek" [] Es B Left 5 Some("5.1"), 2 900 300;
    40 "puff_r_cheek" [] Es B Right 5 Some("5.2"), 2 900 300;
    41 "lift_l_cheek" [] Ens U Up 5 Some("5.3"), 2 600 180;
    42 "lift_r_cheek" [] Ens U Up 5 Some("5.4"), 2 600 180;
    43 "shift_tongue_tip" [] Mw B Right 6 Some("6.1"), 1 1080 420;
    44 "raise_tongue_tip" [] Mns B Up 6 Some("6.1"), 1 1080 420;
    45 "thrust_tongue_tip" [] Mw B Forward 6 Some("6.1"), 1 1080 420;
    46 "raise_tongue" [] Mns B Up 6 Some("6.2"), 1 1080 420;
    47 "tongue_roll" [] Au U ConcaveUpward 6 Some("6.3"), 512 1080 420;
    48 "head_pitch" [] Au B Down 7 None, 170 1860 600;
    49 "head_yaw" [] Au B Left 7 None, 170 1860 600;
    50 "head_roll" [] Au B Right 7 None, 170 1860 600;
    51 "lower_t_midlip_o" ["lower_t_midlip _o"] Mns B Down 8 Some("8.1"), 2 600 180;
    52 "raise_b_midlip_o" [] Mns B Up 8 Some("8.2"), 2 1860 600;
    53 "stretch_l_cornerlip_o" [] Mw B Left 8 Some("8.3"), 2 600 180;
    54 "stretch_r_cornerlip_o" [] Mw B Right 8 Some("8.4"), 2 600 180;
    55 "lower_t_lip_lm_o" [] Mns B Down 8 Some("8.5"), 2 600 180;
    56 "lower_t_lip_rm_o" [] Mns B Down 8 Some("8.6"), 2 600 180;
    57 "raise_b_lip_lm_o" [] Mns B Up 8 Some("8.7"), 2 1860 600;
    58 "raise_b_lip_rm_o" [] Mns B Up 8 Some("8.8"), 2 1860 600;
    59 "raise_l_cornerlip_o" [] Mns B Up 8 Some("8.3"), 2 600 180;
    60 "raise_r_cornerlip_o" ["raise_r_cornerlip _o"] Mns B Up 8 Some("8.4"), 2 600 180;
    61 "stretch_l_nose" [] Ens B Left 9 Some("9.1"), 1 540 120;
    62 "stretch_r_nose" [] Ens B Right 9 Some("9.2"), 1 540 120;
    63 "raise_nose" [] Ens B Up 9 Some("9.3"), 1 680 180;
    64 "bend_nose" [] Ens B Right 9 Some("9.3"), 1 900 180;
    65 "raise_l_ear" [] Ens B Up 10 Some("10.1"), 1 900 240;
    66 "raise_r_ear" [] Ens B Up 10 Some("10.2"), 1 900 240;
    67 "pull_l_ear" [] Ens B Left 10 Some("10.3"), 1 900 300;
    68 "pull_r_ear" [] Ens B Right 10 Some("10.4"), 1 900 300;
}

/// The first FAP of each group 1–10 and one past the last (visage|SDK `mask_index`).
pub const FAP_GROUP_STARTS: [u8; 11] = [1, 3, 19, 31, 39, 43, 48, 51, 61, 65, 69];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_complete_and_ordered() {
        for (i, f) in FAPS.iter().enumerate() {
            assert_eq!(f.id as usize, i + 1);
            // The group boundaries agree with the bitstream's mask index.
            let g = FAP_GROUP_STARTS.iter().rposition(|&s| s <= f.id).unwrap() as u8 + 1;
            assert_eq!(f.group, g, "FAP {}", f.id);
        }
        let uni: Vec<u8> = FAPS.iter().filter(|f| f.unidirectional).map(|f| f.id).collect();
        assert_eq!(uni, vec![3, 14, 41, 42, 47]);
    }

    #[test]
    fn names_and_aliases_resolve() {
        assert_eq!(FapId::from_name("push_t_lip").unwrap().get(), 17);
        assert_eq!(FapId::from_name("stretch_l_corner").unwrap().get(), 6);
        assert_eq!(FapId::from_name("puff_r_cheek").unwrap().get(), 40);
        assert!(FapId::from_name("pull_r_cheek").is_none());
        assert!(FapId::new(0).is_none() && FapId::new(69).is_none());
    }

    #[test]
    fn left_right_pairs_mirror() {
        // Symmetric pairs: the same unit, mirrored x, same y and z.
        for (l, r) in [(6, 7), (53, 54), (39, 40), (61, 62), (67, 68), (37, 38)] {
            let (a, b) = (FapId::new(l).unwrap().info(), FapId::new(r).unwrap().info());
            assert_eq!(a.unit, b.unit);
            let (va, vb) = (a.direction.vector(), b.direction.vector());
            assert_eq!(va[0], -vb[0], "{l}/{r}");
        }
    }
}
