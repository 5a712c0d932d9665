//! The paper's §4: eight 2-D lip-shape parameters → a virtual 2-D lip object → 3-D feature-point displacements (lip
//! corners and cheeks by two linear muscles, lip extrusion depth, jaw rotation) → FAPs in each FAP's standard FAPU.
//!
//! Conventions (MPEG-4 model space: x = the face's left, y up, z out of the face):
//! - open_jaw (FAP 3) is the chin's drop; the jaw turns about its hinge and carries the lower lip, lower teeth and
//!   tongue ([`crate::JAW_POINTS`]). Lower-lip FAPs are the lip's motion *relative to the jaw*, as
//!   [`FaceGeometry::apply`] decodes them.
//! - Where the paper's Fig. 9 contradicts the standard, the standard wins: push_t_lip/push_b_lip (16, 17) are in MNS
//!   (eq. 8's figure in MW/1024 is exposed as `lip_depth_mw`); FAPs 39/40 are puff_l/puff_r_cheek with mirrored
//!   positive directions (left, right), so a symmetric motion has equal signs; thrust_jaw (14) is unidirectional,
//!   so a jaw that swings back encodes 0 (the paper prints −145).
//! - The corner's depth change and the outer lips' depth have no FAP in MPEG-4: they are in
//!   [`LipEncoding::displacements`] but not in the FAPs.

use std::collections::BTreeMap;

use glam::{Quat, Vec3};
use hypoface_core::FeaturePointId;
use serde::{Deserialize, Serialize};

use crate::fapu::fp;
use crate::{FaceGeometry, FapError, FapId, Fapu, LipShape, fap_value_for_displacement};

/// How each lip-shape parameter drives the virtual lip object: the one table of the mapping (all lengths relative to
/// the face's FAPU distances, so it fits any face).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct LipMapping {
    /// MouthWidth 0 gives this fraction of the neutral width (the paper: 3/5).
    pub width_min_ratio: f32,
    /// MouthWidth 255 gives this fraction (the paper: 7/5); 128 is neutral.
    pub width_max_ratio: f32,
    /// Inner-lip opening at MouthHeight 255, as a fraction of the current mouth width.
    pub opening_per_width: f32,
    /// Share of the lips' own opening (beyond the jaw's) taken by the upper lip.
    pub upper_lip_share: f32,
    /// Corner lift at MouthUpturn 255 (down at 0, none at 128), in MNS0.
    pub upturn_mns: f32,
    /// Teeth gap at JawOpen 255, in MNS0 (the paper's h2).
    pub teeth_gap_mns: f32,
    /// Extra lift of the outer upper lip at TeethUpperVisible 255 (and drop of the outer lower lip at
    /// TeethLowerVisible 255), in MNS0.
    pub teeth_show_mns: f32,
    /// Tongue-tip rise at TonguePosn 255, in MNS0.
    pub tongue_raise_mns: f32,
    /// Tongue-tip advance at TonguePosn 255, in MW0.
    pub tongue_thrust_mw: f32,
    /// Thinning of the red lips at LipTension 255 (outer contour towards the inner), in MNS0.
    pub tension_thin_mns: f32,
    /// The outer contour follows the inner one by this factor.
    pub outer_follow: f32,
    /// Lip midpoints (2.6–2.9, 8.5–8.8) open by this fraction of the middle's opening.
    pub midpoint_opening: f32,
    /// The paper's α of eq. 7 (0.075).
    pub alpha: f32,
    /// Cheek point gain of the muscle model (the cheek moves this fraction of what the muscles give the corner).
    pub cheek_gain: f32,
    /// Lips closed (mouth_height 0) seal: the lower lip's inner points (2.3, 2.8, 2.9, and the outer ones with them)
    /// go where the upper lip's partners (2.2, 2.6, 2.7) are, in height and depth, so the jaw's turn does not leave
    /// the lower lip behind. The seal fades out as mouth_height rises to this value (0–255).
    pub seal_fade_height: u8,
    /// Sealed lips press into each other: the lower lip's inner points go up to this far (MNS0) above their upper
    /// partners, so the two lip surfaces overlap along the whole slit and no sliver of the mouth shows between them
    /// (fully once the lower lip had 0.02 MNS0 or more to come; not at all on the neutral face).
    pub seal_press_mns: f32,
    /// Labiodentals (f, v): upper teeth shown this much or more (0–255) with the lips nearly closed (mouth_height
    /// at most [`LipMapping::tuck_max_height`]) tuck the lower lip's middle up and back against the upper teeth's
    /// edge (9.10), fully at 200. Only the FF viseme's shape shows the upper teeth so far with the lips so close.
    pub tuck_teeth_from: u8,
    /// The largest mouth_height that still tucks the lower lip (the tuck fades out towards it).
    pub tuck_max_height: u8,
}

impl LipMapping {
    /// How far `lips` press the lips together: 1 with the mouth closed (mouth_height 0), fading to 0 at
    /// [`LipMapping::seal_fade_height`].
    pub fn seal(&self, lips: &LipShape) -> f32 {
        1.0 - (lips.mouth_height as f32 / f32::from(self.seal_fade_height.max(1))).min(1.0)
    }
}

impl Default for LipMapping {
    fn default() -> Self {
        LipMapping {
            width_min_ratio: 0.6,
            width_max_ratio: 1.4,
            opening_per_width: 0.35,
            upper_lip_share: 0.5,
            upturn_mns: 0.3,
            teeth_gap_mns: 1.2,
            teeth_show_mns: 0.1,
            tongue_raise_mns: 0.8,
            tongue_thrust_mw: 0.1,
            tension_thin_mns: 0.08,
            outer_follow: 0.85,
            midpoint_opening: 0.8,
            alpha: 0.075,
            cheek_gain: 0.5,
            seal_fade_height: 24,
            seal_press_mns: 0.015,
            tuck_teeth_from: 185,
            tuck_max_height: 60,
        }
    }
}

/// Where the two linear muscles of §4.1 are fixed, relative to the lip corner (8.3; mirrored for 8.4), in FAPU
/// distances: `[x in MW0, y in MNS0, z in MW0]`, x towards the corner's own side.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MuscleModel {
    /// Zygomaticus major: from the cheekbone, up and out; pulls the corner into a smile.
    pub zygomaticus_end: [f32; 3],
    /// Depressor anguli oris: from the jaw below the corner; pulls it down.
    pub depressor_end: [f32; 3],
}

impl Default for MuscleModel {
    fn default() -> Self {
        MuscleModel {
            zygomaticus_end: [0.55, 2.2, -0.6],
            depressor_end: [0.25, -1.4, -0.25],
        }
    }
}

/// Intermediate figures of the encoding, for checks and plots.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct LipIntermediate {
    /// Eq. 8's push_t_lip figure: the extrusion depth in MW/1024 units, with eq. 8's lp/l.
    pub lip_depth_mw: f32,
    /// Eq. 8's lp/l = 1 + (2/5)(MouthWidth − 128)/255.
    pub eq8_width_ratio: f32,
    /// The virtual lip object's width ratio (the text's 3/5 … 7/5).
    pub width_ratio: f32,
    /// Jaw rotation θ (radians) of §4.3.
    pub jaw_theta_rad: f32,
    /// Teeth gap h2 (model units).
    pub teeth_gap: f32,
    /// Zygomaticus force f1 (left corner; model units of pull).
    pub f1: f32,
    /// Depressor force f2.
    pub f2: f32,
    /// The muscle system was near-singular and solved by least squares.
    pub muscles_degenerate: bool,
    /// How far the lips were pressed together (1 closed … 0 open; [`LipMapping::seal_fade_height`]).
    pub seal: f32,
    /// How far the lower lip was tucked against the upper teeth (1 … 0; [`LipMapping::tuck_teeth_from`]).
    pub tuck: f32,
}

/// One encoded FAP.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EncodedFap {
    /// The FAP.
    pub id: FapId,
    /// Its value in its FAPU.
    pub value: f32,
}

/// The result: FAPs, the 3-D displacements they came from, and the intermediate figures.
#[derive(Clone, Debug, PartialEq)]
pub struct LipEncoding {
    /// The face's FAPU.
    pub fapu: Fapu,
    /// FAPs in id order.
    pub faps: Vec<EncodedFap>,
    /// Total 3-D displacement of every feature point the lips, jaw, cheeks and tongue move.
    pub displacements: BTreeMap<FeaturePointId, Vec3>,
    /// Intermediates.
    pub intermediate: LipIntermediate,
}

impl LipEncoding {
    /// The size of one unit of FAP `id` on this face (model units, or radians).
    pub fn fapu_unit(&self, id: FapId) -> f32 {
        self.fapu.unit(id.info().unit)
    }

    /// The value of FAP `n`, 0 when not encoded.
    pub fn fap(&self, n: u8) -> f32 {
        self.faps
            .iter()
            .find(|f| f.id.get() == n)
            .map(|f| f.value)
            .unwrap_or(0.0)
    }
}

/// Eq. 7: Δz ≈ ½·lp·√((l/lp)^(2α) − 1), as a fraction of l, for lp/l = `ratio`.
pub fn extrusion_depth_ratio(ratio: f32, alpha: f32) -> f32 {
    if ratio.is_nan() || ratio <= 0.0 || ratio >= 1.0 {
        return 0.0;
    }
    0.5 * ratio * ((1.0 / ratio).powf(2.0 * alpha) - 1.0).max(0.0).sqrt()
}

/// Solves ΔP1 (x, y) = f1·d1 + f2·d2 for the two muscle forces (eq. 6-1's x and y rows). Near-parallel directions
/// (|det| small) fall back to the damped least-squares solution; a zero displacement gives zero forces.
pub fn solve_muscles(d1: Vec3, d2: Vec3, dx: f32, dy: f32) -> (f32, f32, bool) {
    if dx == 0.0 && dy == 0.0 {
        return (0.0, 0.0, false);
    }
    let det = d1.x * d2.y - d2.x * d1.y;
    if det.abs() > 1e-3 {
        return ((dx * d2.y - d2.x * dy) / det, (d1.x * dy - dx * d1.y) / det, false);
    }
    // (AᵀA + λI) f = Aᵀ b.
    let (a11, a12, a22) = (
        d1.x * d1.x + d1.y * d1.y,
        d1.x * d2.x + d1.y * d2.y,
        d2.x * d2.x + d2.y * d2.y,
    );
    let lambda = 1e-3;
    let (b1, b2) = (d1.x * dx + d1.y * dy, d2.x * dx + d2.y * dy);
    let det = (a11 + lambda) * (a22 + lambda) - a12 * a12;
    if det.abs() < 1e-12 {
        return (0.0, 0.0, true);
    }
    (
        ((a22 + lambda) * b1 - a12 * b2) / det,
        ((a11 + lambda) * b2 - a12 * b1) / det,
        true,
    )
}

/// The seal's press is full once the lower lip has this far to come to its upper partner (MNS0).
const PRESS_FULL_AT_MNS: f32 = 0.02;

/// Every FAP [`LipEncoder::encode`] sets (open_jaw first), in id order.
pub const ENCODED_FAPS: [u8; 32] = [
    3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 39, 40, 41, 42, 44, 45, 46, 51, 52, 53, 54, 55, 56, 57, 58,
    59, 60,
];

/// The encoder for one face.
#[derive(Clone, Debug)]
pub struct LipEncoder {
    face: FaceGeometry,
    mapping: LipMapping,
    muscles: MuscleModel,
}

const NEEDED: [&str; 20] = [
    "2.1", "2.2", "2.3", "2.4", "2.5", "2.6", "2.7", "2.8", "2.9", "8.1", "8.2", "8.3", "8.4", "8.5", "8.6", "8.7",
    "8.8", "5.1", "5.2", "9.15",
];

impl LipEncoder {
    /// An encoder for `face` (it needs the lip points 2.1–2.9 and 8.1–8.8, the cheeks 5.1/5.2 and 9.15).
    pub fn new(face: FaceGeometry, mapping: LipMapping, muscles: MuscleModel) -> Result<LipEncoder, FapError> {
        for n in NEEDED {
            if !face.points.contains_key(&fp(n)) {
                return Err(FapError::MissingFeaturePoint(n.into()));
            }
        }
        if !(mapping.alpha.is_finite() && (0.0..=1.0).contains(&mapping.alpha)) {
            return Err(FapError::NonFinite {
                what: format!("alpha {} (must be in [0, 1])", mapping.alpha),
            });
        }
        Ok(LipEncoder { face, mapping, muscles })
    }

    /// The mapping it encodes with.
    pub fn mapping(&self) -> &LipMapping {
        &self.mapping
    }

    /// The face.
    pub fn face(&self) -> &FaceGeometry {
        &self.face
    }

    fn p(&self, n: &str) -> Vec3 {
        self.face.points.get(&fp(n)).copied().unwrap_or(Vec3::ZERO)
    }

    /// Encodes one lip shape.
    pub fn encode(&self, lips: &LipShape) -> LipEncoding {
        let m = &self.mapping;
        let f = self.face.fapu;
        let s = |v: u8| v as f32 / 255.0;
        let mut disp: BTreeMap<FeaturePointId, Vec3> = BTreeMap::new();
        let mut add = |n: &str, d: Vec3| *disp.entry(fp(n)).or_insert(Vec3::ZERO) += d;

        // Step 1, the virtual lip object. Width: the text's 3/5 … 7/5 (128 = neutral).
        let w = lips.mouth_width as f32;
        let width_ratio = if w >= 128.0 {
            1.0 + (m.width_max_ratio - 1.0) * (w - 128.0) / 127.0
        } else {
            1.0 - (1.0 - m.width_min_ratio) * (128.0 - w) / 128.0
        };
        let corner_dx = (width_ratio - 1.0) * f.MW0 * 0.5;
        let corner_dy = (lips.mouth_upturn as f32 - 128.0) / 127.0 * m.upturn_mns * f.MNS0;
        let opening = s(lips.mouth_height) * m.opening_per_width * width_ratio * f.MW0;

        // Step 2a, the jaw (§4.3): θ = atan((h1 + h2)/r) − atan(h1/r), h1 and r from the hinge to the upper teeth edge.
        let teeth = self.face.points.get(&fp("9.10")).copied().unwrap_or(self.p("2.2"));
        let hinge = self.face.jaw_hinge;
        let h1 = hinge.y - teeth.y;
        let r = (teeth.z - hinge.z).max(1e-3);
        let h2 = s(lips.jaw_open) * m.teeth_gap_mns * f.MNS0;
        let theta = ((h1 + h2) / r).atan() - (h1 / r).atan();
        let jaw = Quat::from_rotation_x(theta);
        let jaw_disp = |p: Vec3| hinge + jaw * (p - hinge) - p;
        for n in crate::JAW_POINTS {
            if let Some(p) = self.face.points.get(&fp(n)) {
                add(n, jaw_disp(*p));
            }
        }
        // The lips' own opening beyond the jaw's separation at the middle.
        let jaw_gap = -jaw_disp(self.p("2.3")).y;
        let rest = opening - jaw_gap;
        let upper_up = rest * m.upper_lip_share;
        let lower_down = rest * (1.0 - m.upper_lip_share);

        // Step 2b, extrusion (§4.2, eq. 7) with eq. 8's lp/l, so that Fig. 9 reproduces.
        let eq8_ratio = 1.0 + 0.4 * (w - 128.0) / 255.0;
        let depth_ratio = extrusion_depth_ratio(eq8_ratio, m.alpha);
        let depth = depth_ratio * f.MW0;

        // Middles and midpoints, inner and outer contours.
        let tension = s(lips.lip_tension) * m.tension_thin_mns * f.MNS0;
        let show_up = s(lips.teeth_upper_visible) * m.teeth_show_mns * f.MNS0;
        let show_lo = s(lips.teeth_lower_visible) * m.teeth_show_mns * f.MNS0;
        add("2.2", Vec3::new(0.0, upper_up, depth));
        add("2.3", Vec3::new(0.0, -lower_down, depth));
        add(
            "8.1",
            Vec3::new(0.0, upper_up * m.outer_follow + show_up - tension, depth),
        );
        add(
            "8.2",
            Vec3::new(0.0, -lower_down * m.outer_follow - show_lo + tension, depth),
        );
        let mid = m.midpoint_opening;
        for (side, sx) in [(0usize, 1.0f32), (1, -1.0)] {
            let names = [["2.6", "2.8", "8.5", "8.7"], ["2.7", "2.9", "8.6", "8.8"]][side];
            let half_dx = corner_dx * 0.5 * sx;
            add(
                names[0],
                Vec3::new(half_dx, upper_up * mid + corner_dy * 0.5, depth * 0.7),
            );
            add(
                names[1],
                Vec3::new(half_dx, -lower_down * mid + corner_dy * 0.5, depth * 0.7),
            );
            add(
                names[2],
                Vec3::new(
                    half_dx,
                    (upper_up * m.outer_follow + show_up - tension) * mid + corner_dy * 0.5,
                    depth * 0.7,
                ),
            );
            add(
                names[3],
                Vec3::new(
                    half_dx,
                    (-lower_down * m.outer_follow - show_lo + tension) * mid + corner_dy * 0.5,
                    depth * 0.7,
                ),
            );
        }

        // Step 2c, corners and cheeks (§4.1, eqs. 5, 6-1, 6-2), per side; right mirrors left.
        let mut inter = LipIntermediate {
            lip_depth_mw: depth_ratio * 1024.0,
            eq8_width_ratio: eq8_ratio,
            width_ratio,
            jaw_theta_rad: theta,
            teeth_gap: h2,
            ..Default::default()
        };
        for (corner, inner, cheek, sx) in [("8.3", "2.4", "5.1", 1.0f32), ("8.4", "2.5", "5.2", -1.0)] {
            let p1 = self.p(corner);
            let p2 = self.p(cheek);
            let end = |o: [f32; 3]| p1 + Vec3::new(sx * o[0] * f.MW0, o[1] * f.MNS0, o[2] * f.MW0);
            let (m1, m2) = (end(self.muscles.zygomaticus_end), end(self.muscles.depressor_end));
            let (d1, d2) = ((m1 - p1).normalize_or_zero(), (m2 - p1).normalize_or_zero());
            let (dx, dy) = (corner_dx * sx, corner_dy);
            let (f1, f2, degenerate) = solve_muscles(d1, d2, dx, dy);
            let dz = f1 * d1.z + f2 * d2.z;
            let corner_d = Vec3::new(dx, dy, dz);
            add(corner, corner_d);
            add(inner, corner_d);
            let (e1, e2) = ((m1 - p2).normalize_or_zero(), (m2 - p2).normalize_or_zero());
            add(cheek, (e1 * f1 + e2 * f2) * m.cheek_gain);
            if sx > 0.0 {
                inter.f1 = f1;
                inter.f2 = f2;
                inter.muscles_degenerate = degenerate;
            }
        }

        // Tongue.
        let raise = s(lips.tongue_posn) * m.tongue_raise_mns * f.MNS0;
        let thrust = s(lips.tongue_posn) * m.tongue_thrust_mw * f.MW0;
        if self.face.points.contains_key(&fp("6.1")) {
            add("6.1", Vec3::new(0.0, raise, thrust));
        }
        if self.face.points.contains_key(&fp("6.2")) {
            add("6.2", Vec3::new(0.0, 0.4 * raise, 0.0));
        }

        // Lips that seal: closed lips press together, whatever the jaw does. Each lower inner point moves as its
        // upper partner moves (on the neutral face, closed by definition, they touch; the outer lower point moves
        // with it, keeping the lip's thickness), fading out as the mouth opens.
        let seal = m.seal(lips);
        if seal > 0.0 {
            for (upper, lower, outer) in [("2.2", "2.3", "8.2"), ("2.6", "2.8", "8.7"), ("2.7", "2.9", "8.8")] {
                let moved = |n: &str| disp.get(&fp(n)).copied().unwrap_or(Vec3::ZERO);
                // The press grows with how far the lower lip had to come (none on the neutral face, which is
                // closed as it is).
                let raw = moved(upper) - moved(lower);
                let reach = (raw.length() / (PRESS_FULL_AT_MNS * f.MNS0)).min(1.0);
                let press = Vec3::Y * m.seal_press_mns * f.MNS0 * reach;
                let pull = (raw + press) * seal;
                for n in [lower, outer] {
                    *disp.entry(fp(n)).or_insert(Vec3::ZERO) += pull;
                }
            }
        }
        inter.seal = seal;

        // Labiodentals: the lower lip's middle goes up and back to the upper teeth's edge (just below and in front of
        // it), its midpoints and outer contour part of the way with it.
        let teeth_from = f32::from(m.tuck_teeth_from.min(199));
        let by_teeth = ((lips.teeth_upper_visible as f32 - teeth_from) / (200.0 - teeth_from)).clamp(0.0, 1.0);
        let by_height = (1.0 - lips.mouth_height as f32 / f32::from(m.tuck_max_height.max(1))).clamp(0.0, 1.0);
        let tuck = by_teeth * (by_height * 2.0).min(1.0);
        if tuck > 0.0
            && let Some(edge) = self.face.points.get(&fp("9.10")).copied()
        {
            let target = edge + Vec3::new(0.0, -0.005, 0.005) * f.MNS0;
            let at = |n: &str| self.p(n) + disp.get(&fp(n)).copied().unwrap_or(Vec3::ZERO);
            let pull = (target - at("2.3")) * tuck;
            for (n, share) in [
                ("2.3", 1.0),
                ("8.2", 1.0),
                ("2.8", 0.6),
                ("2.9", 0.6),
                ("8.7", 0.6),
                ("8.8", 0.6),
            ] {
                *disp.entry(fp(n)).or_insert(Vec3::ZERO) += pull * share;
            }
        }
        inter.tuck = tuck;

        // Step 3, encoding (§4.4): each displacement along its FAP's axis in the FAP's FAPU. Lower-lip and tongue FAPs
        // are relative to the jaw; open_jaw is the chin's drop.
        let jaw_rel = |n: &str, d: Vec3| -> Vec3 {
            if crate::JAW_POINTS.contains(&n) {
                d - self.face.points.get(&fp(n)).map(|p| jaw_disp(*p)).unwrap_or(Vec3::ZERO)
            } else {
                d
            }
        };
        let mut faps = Vec::new();
        let mut push = |n: u8, v: f32| {
            if let Some(id) = FapId::new(n) {
                let v = if id.info().unidirectional { v.max(0.0) } else { v };
                faps.push(EncodedFap { id, value: v });
            }
        };
        let d = |n: &str| disp.get(&fp(n)).copied().unwrap_or(Vec3::ZERO);
        push(3, -jaw_disp(self.p("2.1")).y / f.unit(crate::FapuKind::Mns));
        for &n in &ENCODED_FAPS[1..] {
            let Some(id) = FapId::new(n) else { continue };
            let Some(name) = id.info().feature_point else { continue };
            push(n, fap_value_for_displacement(id, jaw_rel(name, d(name)), &f));
        }
        faps.sort_by_key(|x| x.id);
        // Silence the rounding noise of a neutral shape: a value under 1e-4 FAPU is 0.
        for x in &mut faps {
            if x.value.abs() < 1e-4 {
                x.value = 0.0;
            }
        }
        LipEncoding {
            fapu: f,
            faps,
            displacements: disp,
            intermediate: inter,
        }
    }
}
