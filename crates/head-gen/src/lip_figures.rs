//! The lip shapes of the paper's figures (Fig. 9's /w/, Fig. 10's stretched /h/) and their FAP frames on a rig.

use fap_codec::{FapFrame, LipEncoder, LipMapping, LipShape, MuscleModel};

use crate::{HeadError, HeadRig};

/// The paper's Fig. 9 (a): /w/.
pub const W_SHAPE: LipShape = LipShape {
    mouth_width: 0,
    mouth_height: 243,
    mouth_upturn: 153,
    jaw_open: 32,
    teeth_upper_visible: 0,
    teeth_lower_visible: 0,
    tongue_posn: 0,
    lip_tension: 48,
};

/// A stretched, open mouth as for /h/ before a spread vowel (Fig. 10).
pub const H_SHAPE: LipShape = LipShape {
    mouth_width: 230,
    mouth_height: 110,
    mouth_upturn: 150,
    jaw_open: 110,
    teeth_upper_visible: 120,
    teeth_lower_visible: 60,
    tongue_posn: 40,
    lip_tension: 40,
};

/// The FAP frame the encoder makes for `shape` on the rig's face with extrusion exponent `alpha`.
pub fn encode_frame(
    rig: &HeadRig,
    shape: &LipShape,
    alpha: f32,
) -> Result<(FapFrame, fap_codec::LipEncoding), HeadError> {
    let enc = LipEncoder::new(
        rig.face.clone(),
        LipMapping {
            alpha,
            ..LipMapping::default()
        },
        MuscleModel::default(),
    )?;
    let e = enc.encode(shape);
    let mut f = FapFrame::new();
    for x in &e.faps {
        f.set(x.id, x.value)?;
    }
    Ok((f, e))
}
