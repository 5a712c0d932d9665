//! FAP 2, the six expressions of ISO/IEC 14496-2 (1 joy, 2 sadness, 3 anger, 4 fear, 5 disgust, 6 surprise), as
//! this face makes them, and how they blend with speech.
//!
//! The standard defines each expression by a sentence only (its expression table, paraphrased in the project's
//! reference tables, T3); the face decides the shape. Here each one is two things, both at full intensity (63):
//! - **the mouth** as a change of the eight lip-shape parameters ([`crate::LipShape`]), so that the lip encoder's
//!   muscles make it: MouthUpturn above neutral is the paper's zygomaticus major pulling the corner up and out into
//!   a smile, below it the depressor anguli oris pulling the corner down into sadness (§4.1). The mouth's opening
//!   (MouthHeight, JawOpen) is *gated*: it is taken only as far as the speech leaves the lips open, so a smiling or
//!   surprised sentence still closes every p, b and m.
//! - **the rest of the face** as low-level FAPs: brows (31–38), lids (19–22), cheeks (39–42), nose (61–64), head
//!   pitch; a few mouth FAPs that open the lips (the raised upper lip of disgust) are gated like the opening.
//!
//! A frame's face is expression1 × intensity1/63 + expression2 × intensity2/63 ([`ExpressionMix`]).
//!
//! Values are this project's own choices for its faces, in each FAP's unit, made to read as the standard's sentence
//! on the default head (see `docs/expressions.png`); they follow the facial-action descriptions those sentences
//! paraphrase (inner brows up for sadness and fear, down and together for anger, lower lids pushed up by the
//! cheeks in a smile).

use crate::{Expression, FaceGeometry, FapError, FapFrame, FapId, LipEncoder, LipMapping, LipShape, MuscleModel};

/// One of the six expressions of FAP 2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum ExpressionKind {
    /// 1: brows relaxed; mouth open, corners pulled back toward the ears.
    Joy,
    /// 2: inner brows bent upward; eyes slightly closed; mouth relaxed.
    Sadness,
    /// 3: inner brows pulled down and together; eyes wide open; lips pressed.
    Anger,
    /// 4: brows raised and pulled together, inner brows bent upward; eyes tense and alert.
    Fear,
    /// 5: brows and lids relaxed; upper lip raised and curled, asymmetrically.
    Disgust,
    /// 6: brows raised; upper lids wide open, lower lids relaxed; jaw open.
    Surprise,
}

impl ExpressionKind {
    /// All six, in FAP 2's order (select 1–6).
    pub const ALL: [ExpressionKind; 6] = [
        ExpressionKind::Joy,
        ExpressionKind::Sadness,
        ExpressionKind::Anger,
        ExpressionKind::Fear,
        ExpressionKind::Disgust,
        ExpressionKind::Surprise,
    ];

    /// FAP 2's `expression_select` value, 1–6.
    pub fn select(self) -> u8 {
        self as u8 + 1
    }

    /// The expression of `expression_select` (1–6; 0 and others are none).
    pub fn from_select(select: u8) -> Option<ExpressionKind> {
        Self::ALL.get(usize::from(select).checked_sub(1)?).copied()
    }

    /// The standard's name: `joy`, `sadness`, `anger`, `fear`, `disgust`, `surprise`.
    pub fn name(self) -> &'static str {
        crate::EXPRESSION_NAMES[usize::from(self.select())]
    }

    /// The expression named `name` (case-insensitive; also `happy`, `sad`, `angry`, `afraid`, `disgusted`,
    /// `surprised`).
    pub fn from_name(name: &str) -> Option<ExpressionKind> {
        let n = name.trim().to_ascii_lowercase();
        Self::ALL.into_iter().find(|k| k.name() == n).or(match n.as_str() {
            "happy" | "happiness" | "smile" => Some(ExpressionKind::Joy),
            "sad" => Some(ExpressionKind::Sadness),
            "angry" => Some(ExpressionKind::Anger),
            "afraid" | "scared" => Some(ExpressionKind::Fear),
            "disgusted" => Some(ExpressionKind::Disgust),
            "surprised" => Some(ExpressionKind::Surprise),
            _ => None,
        })
    }

    fn shape(self) -> &'static ExpressionShape {
        &SHAPES[self as usize]
    }
}

/// One expression at full intensity.
struct ExpressionShape {
    /// Change of the eight lip-shape parameters ([`LipShape::to_array`] order).
    lips: [f32; 8],
    /// FAPs taken whatever the speech does (brows, lids, cheeks, nose, head).
    faps: &'static [(u8, f32)],
    /// FAPs that open the lips: taken as far as the speech leaves them open.
    gated_faps: &'static [(u8, f32)],
}

/// Lip-shape indices of the opening (mouth_height, jaw_open): gated by the speech.
const GATED_LIPS: [usize; 2] = [0, 3];

// Lip-shape order: mouth_height, mouth_width, mouth_upturn, jaw_open, teeth_upper, teeth_lower, tongue, tension.
const SHAPES: [ExpressionShape; 6] = [
    // Joy: the zygomaticus pulls the corners up and back, the upper teeth show, the lips part a little; the cheeks
    // rise and push the lower lids up (the smile that reaches the eyes); brows stay relaxed.
    ExpressionShape {
        lips: [30.0, 70.0, 105.0, 20.0, 70.0, 0.0, 0.0, 0.0],
        faps: &[
            (41, 300.0),
            (42, 300.0),
            (21, 140.0),
            (22, 140.0),
            (19, 40.0),
            (20, 40.0),
            (61, 40.0),
            (62, 40.0),
        ],
        gated_faps: &[],
    },
    // Sadness: the depressor pulls the corners down, the inner brows go up and together, the outer ones down, the
    // upper lids drop, the head sinks a little.
    ExpressionShape {
        lips: [0.0, -15.0, -95.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        faps: &[
            (31, 230.0),
            (32, 230.0),
            (33, 60.0),
            (34, 60.0),
            (35, -90.0),
            (36, -90.0),
            (37, 70.0),
            (38, 70.0),
            (19, 300.0),
            (20, 300.0),
            (48, 3000.0),
        ],
        gated_faps: &[],
    },
    // Anger: lips pressed and narrowed, corners a little down; inner brows down and together, upper lids up (eyes
    // wide), lower lids tense, nostrils flared.
    ExpressionShape {
        lips: [0.0, -25.0, -40.0, 0.0, 0.0, 0.0, 0.0, 180.0],
        faps: &[
            (31, -200.0),
            (32, -200.0),
            (33, -130.0),
            (34, -130.0),
            (35, -40.0),
            (36, -40.0),
            (37, 150.0),
            (38, 150.0),
            (19, -160.0),
            (20, -160.0),
            (21, 80.0),
            (22, 80.0),
            (61, 120.0),
            (62, 120.0),
        ],
        gated_faps: &[],
    },
    // Fear: lips stretched sideways and tense, corners down, the mouth a little open; brows up and together with the
    // inner ends highest; upper lids wide, lower lids tense.
    ExpressionShape {
        lips: [30.0, 60.0, -40.0, 50.0, 0.0, 20.0, 0.0, 80.0],
        faps: &[
            (31, 330.0),
            (32, 330.0),
            (33, 220.0),
            (34, 220.0),
            (35, 130.0),
            (36, 130.0),
            (37, 160.0),
            (38, 160.0),
            (19, -260.0),
            (20, -260.0),
            (21, 90.0),
            (22, 90.0),
        ],
        gated_faps: &[],
    },
    // Disgust: the upper lip rises (more on the face's left), the corners drop, the nose wrinkles up and the cheeks
    // with it (left more), the lower lids rise; brows a little down.
    ExpressionShape {
        lips: [20.0, -10.0, -50.0, 0.0, 140.0, 0.0, 0.0, 40.0],
        faps: &[
            (63, 250.0),
            (41, 260.0),
            (42, 150.0),
            (21, 160.0),
            (22, 110.0),
            (31, -80.0),
            (32, -80.0),
            (33, -60.0),
            (34, -60.0),
            (37, 60.0),
            (38, 60.0),
        ],
        gated_faps: &[(8, -140.0), (55, -220.0)],
    },
    // Surprise: brows high, upper lids wide open, lower lids relaxed, the jaw dropped and the lips apart, a little
    // rounded.
    ExpressionShape {
        lips: [110.0, -30.0, 0.0, 150.0, 0.0, 30.0, 0.0, 0.0],
        faps: &[
            (31, 300.0),
            (32, 300.0),
            (33, 310.0),
            (34, 310.0),
            (35, 240.0),
            (36, 240.0),
            (19, -300.0),
            (20, -300.0),
            (21, -40.0),
            (22, -40.0),
        ],
        gated_faps: &[],
    },
];

/// How much of each expression a face shows: a weight in [0, 1] per expression. FAP 2 carries two at a time
/// ([`ExpressionMix::to_fap`]); a mix adds them, as the standard's expression1·intensity1/63 +
/// expression2·intensity2/63.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ExpressionMix {
    /// Weight of each expression, [`ExpressionKind::ALL`] order.
    pub weights: [f32; 6],
}

impl ExpressionMix {
    /// No expression.
    pub const NEUTRAL: ExpressionMix = ExpressionMix { weights: [0.0; 6] };

    /// One expression at `intensity` (clamped to [0, 1]).
    pub fn single(kind: ExpressionKind, intensity: f32) -> ExpressionMix {
        let mut m = ExpressionMix::NEUTRAL;
        m.weights[kind as usize] = clamp01(intensity);
        m
    }

    /// The mix FAP 2 describes.
    pub fn from_fap(e: &Expression) -> ExpressionMix {
        let mut m = ExpressionMix::NEUTRAL;
        for (select, intensity) in [(e.select1, e.intensity1), (e.select2, e.intensity2)] {
            if let Some(k) = ExpressionKind::from_select(select) {
                let w = &mut m.weights[k as usize];
                *w = clamp01(*w + f32::from(intensity.min(63)) / 63.0);
            }
        }
        m
    }

    /// FAP 2 for this mix: its two strongest expressions, intensities rounded to 0–63; `None` for a neutral mix.
    pub fn to_fap(&self) -> Option<Expression> {
        let mut order: Vec<(usize, f32)> = self.weights.iter().copied().enumerate().collect();
        order.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
        let level = |w: f32| (clamp01(w) * 63.0).round() as u8;
        let (first, second) = (order[0], order[1]);
        if level(first.1) == 0 {
            return None;
        }
        let (select2, intensity2) = if level(second.1) > 0 {
            (second.0 as u8 + 1, level(second.1))
        } else {
            (0, 0)
        };
        Some(Expression {
            select1: first.0 as u8 + 1,
            intensity1: level(first.1),
            select2,
            intensity2,
            init_face: false,
            def: false,
        })
    }

    /// Parses `joy:0.7`, `joy` (full intensity) or several joined by `,` or `+` (`joy:0.5+surprise:0.3`).
    pub fn parse(text: &str) -> Result<ExpressionMix, FapError> {
        let mut m = ExpressionMix::NEUTRAL;
        for part in text.split([',', '+']).map(str::trim).filter(|p| !p.is_empty()) {
            let (name, value) = part.split_once(':').unwrap_or((part, "1"));
            let kind = ExpressionKind::from_name(name).ok_or_else(|| FapError::InvalidArgument {
                what: format!("expression {name:?}: expected one of joy, sadness, anger, fear, disgust, surprise"),
            })?;
            let w: f32 = value.trim().parse().map_err(|_| FapError::InvalidArgument {
                what: format!("expression intensity {value:?}: expected a number in [0, 1]"),
            })?;
            if !(0.0..=1.0).contains(&w) {
                return Err(FapError::InvalidArgument {
                    what: format!("expression intensity {w}: expected a number in [0, 1]"),
                });
            }
            m.weights[kind as usize] = clamp01(m.weights[kind as usize] + w);
        }
        Ok(m)
    }

    /// True when every weight is 0.
    pub fn is_neutral(&self) -> bool {
        self.weights.iter().all(|&w| w <= 0.0)
    }

    /// The sum of two mixes (each weight clamped to 1).
    pub fn plus(&self, other: &ExpressionMix) -> ExpressionMix {
        let mut m = *self;
        for (a, b) in m.weights.iter_mut().zip(other.weights) {
            *a = clamp01(*a + b);
        }
        m
    }

    /// This mix scaled by `s` in [0, 1].
    pub fn scaled(&self, s: f32) -> ExpressionMix {
        let mut m = *self;
        for w in &mut m.weights {
            *w = clamp01(*w * s);
        }
        m
    }

    fn each(&self) -> impl Iterator<Item = (&'static ExpressionShape, f32)> + '_ {
        ExpressionKind::ALL
            .into_iter()
            .zip(self.weights)
            .filter(|(_, w)| *w > 0.0)
            .map(|(k, w)| (k.shape(), w))
    }

    /// The speech's lip shape `lips` with this mix's mouth on it. `opening_gate` (0–1) is how far the speech lets
    /// the lips open: 0 at a bilabial closure, 1 in a pause or an open sound ([`opening_gate`]). A widening is
    /// taken less on rounded sounds (MouthWidth under 128), so a smiling /u/ still rounds; the upper teeth are not
    /// shown so far that the lower lip would tuck under them (only f and v do that, `tuck_teeth_from`).
    pub fn apply_to_lips(&self, lips: LipShape, opening_gate: f32, tuck_teeth_from: u8) -> LipShape {
        if self.is_neutral() {
            return lips;
        }
        let base = lips.to_array();
        let gate = clamp01(opening_gate);
        let mut delta = [0.0f32; 8];
        for (shape, w) in self.each() {
            for (d, s) in delta.iter_mut().zip(shape.lips) {
                *d += s * w;
            }
        }
        for i in GATED_LIPS {
            delta[i] *= gate;
        }
        if delta[1] > 0.0 {
            delta[1] *= ((f32::from(base[1]) - 100.0) / 28.0).clamp(0.0, 1.0);
        }
        // An f or v (the upper teeth shown on nearly closed lips) keeps the speech's mouth, so the lower lip still
        // reaches the upper teeth: the expression's mouth gives way over the labiodental's core.
        let labiodental = ((f32::from(base[4]) - f32::from(tuck_teeth_from)) / 15.0).clamp(0.0, 1.0);
        if labiodental > 0.0 {
            for d in &mut delta {
                *d *= 1.0 - labiodental;
            }
        }
        let mut out = [0u8; 8];
        for i in 0..8 {
            out[i] = (f32::from(base[i]) + delta[i]).round().clamp(0.0, 255.0) as u8;
        }
        let cap = tuck_teeth_from.saturating_sub(1);
        if base[4] < tuck_teeth_from && out[4] > cap {
            out[4] = cap.max(base[4]);
        }
        LipShape::from_array(out)
    }

    /// This mix's FAPs beyond the mouth shape (brows, lids, cheeks, nose, head, and the gated lip FAPs times
    /// `opening_gate`), summed over the expressions; in FAP id order.
    pub fn faps(&self, opening_gate: f32) -> Vec<(FapId, f32)> {
        let gate = clamp01(opening_gate);
        let mut sum = [0.0f32; 69];
        for (shape, w) in self.each() {
            for &(n, v) in shape.faps {
                sum[usize::from(n)] += v * w;
            }
            for &(n, v) in shape.gated_faps {
                sum[usize::from(n)] += v * w * gate;
            }
        }
        sum.iter()
            .enumerate()
            .filter(|(_, v)| **v != 0.0)
            .filter_map(|(n, v)| FapId::new(n as u8).map(|id| (id, *v)))
            .collect()
    }
}

fn clamp01(w: f32) -> f32 {
    if w.is_nan() { 0.0 } else { w.clamp(0.0, 1.0) }
}

/// How far the speech lets an expression open the lips, per frame: 1 in pauses (`in_pause`) and on open sounds,
/// 0 where the lips are sealed half or more (`seal`, the lip encoder's [`crate::LipIntermediate::seal`]; a lip
/// nearly closed would open at once under a surprise's jaw), with linear ramps of
/// `ramp_frames` frames into and out of each closure so the jaw does not jump.
pub fn opening_gate(seal: &[f32], in_pause: &[bool], ramp_frames: f32) -> Vec<f32> {
    let raw: Vec<f32> = seal
        .iter()
        .zip(in_pause.iter().chain(std::iter::repeat(&false)))
        .map(|(&s, &p)| if p { 1.0 } else { clamp01(1.0 - 2.0 * s) })
        .collect();
    let r = ramp_frames.max(1.0);
    let reach = r.ceil() as usize;
    (0..raw.len())
        .map(|k| {
            let lo = k.saturating_sub(reach);
            let hi = (k + reach).min(raw.len() - 1);
            (lo..=hi)
                .map(|j| raw[j] + (k.abs_diff(j) as f32) / r)
                .fold(1.0f32, f32::min)
        })
        .collect()
}

/// A frame with FAP 2 expanded into the low-level FAPs it leaves unset (the standard: low-level FAPs in the same
/// frame take precedence), on the face `face`: the mouth through the lip encoder (a neutral mouth with the mix's
/// mouth, fully open-gated), the rest from the table. The result has no FAP 2. A frame without FAP 2 comes back
/// as it is.
pub fn expand_expression(frame: &FapFrame, face: &FaceGeometry) -> FapFrame {
    let Some(e) = frame.expression else {
        return frame.clone();
    };
    let mut out = frame.clone();
    out.expression = None;
    let mix = ExpressionMix::from_fap(&e);
    if mix.is_neutral() {
        return out;
    }
    let mut fill = |id: FapId, v: f32| {
        if !frame.is_set(id) && v.is_finite() {
            // Values come from the table and the encoder, in range; a refusal would only mean "leave it unset".
            let _ = out.set(id, v.round());
        }
    };
    // The mouth comes from the encoder; a frame that sets every FAP it would give (speech written by hypoface) needs
    // none, and this runs for every frame such a file plays.
    let mapping = LipMapping::default();
    let mouth_set = crate::ENCODED_FAPS
        .iter()
        .all(|&n| FapId::new(n).is_some_and(|id| frame.is_set(id)));
    if !mouth_set && let Ok(encoder) = LipEncoder::new(face.clone(), mapping, MuscleModel::default()) {
        let lips = mix.apply_to_lips(LipShape::NEUTRAL, 1.0, mapping.tuck_teeth_from);
        for x in encoder.encode(&lips).faps {
            if x.value != 0.0 {
                fill(x.id, x.value);
            }
        }
    }
    for (id, v) in mix.faps(1.0) {
        fill(id, v);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_selects_and_parsing() {
        for k in ExpressionKind::ALL {
            assert_eq!(ExpressionKind::from_select(k.select()), Some(k));
            assert_eq!(ExpressionKind::from_name(k.name()), Some(k));
        }
        assert_eq!(ExpressionKind::from_select(0), None);
        assert_eq!(ExpressionKind::from_select(7), None);
        assert_eq!(ExpressionKind::from_name("Happy"), Some(ExpressionKind::Joy));
        let m = ExpressionMix::parse("joy:0.7").unwrap();
        assert_eq!(m, ExpressionMix::single(ExpressionKind::Joy, 0.7));
        let two = ExpressionMix::parse("joy:0.5 + surprise").unwrap();
        assert_eq!(two.weights, [0.5, 0.0, 0.0, 0.0, 0.0, 1.0]);
        for bad in ["glee:0.5", "joy:1.5", "joy:x", "joy:-0.1"] {
            let e = ExpressionMix::parse(bad).unwrap_err().to_string();
            assert!(e.contains("expression"), "{bad}: {e}");
        }
    }

    #[test]
    fn fap_2_carries_the_two_strongest_expressions() {
        let m = ExpressionMix::parse("joy:0.5,surprise:0.25,anger:0.1").unwrap();
        let e = m.to_fap().unwrap();
        assert_eq!((e.select1, e.intensity1, e.select2, e.intensity2), (1, 32, 6, 16));
        let back = ExpressionMix::from_fap(&e);
        assert!((back.weights[0] - 32.0 / 63.0).abs() < 1e-6);
        assert!((back.weights[5] - 16.0 / 63.0).abs() < 1e-6);
        assert_eq!(ExpressionMix::NEUTRAL.to_fap(), None);
        let one = ExpressionMix::single(ExpressionKind::Fear, 1.0).to_fap().unwrap();
        assert_eq!(
            (one.select1, one.intensity1, one.select2, one.intensity2),
            (4, 63, 0, 0)
        );
    }

    #[test]
    fn a_smile_raises_and_widens_the_corners_but_never_opens_a_seal() {
        let joy = ExpressionMix::single(ExpressionKind::Joy, 1.0);
        let closed = joy.apply_to_lips(LipShape::NEUTRAL, 0.0, 185);
        assert_eq!(closed.mouth_height, 0, "a closure stays closed");
        assert_eq!(closed.jaw_open, 0);
        assert!(closed.mouth_upturn > 200 && closed.mouth_width > 180, "{closed:?}");
        let open = joy.apply_to_lips(LipShape::NEUTRAL, 1.0, 185);
        assert!(open.mouth_height > 0 && open.jaw_open > 0);
        // A rounded /u/ (narrow) is not widened.
        let u = LipShape {
            mouth_width: 90,
            mouth_height: 60,
            ..LipShape::NEUTRAL
        };
        assert_eq!(joy.apply_to_lips(u, 1.0, 185).mouth_width, 90);
        // An f keeps its mouth.
        let f = LipShape {
            teeth_upper_visible: 200,
            mouth_height: 10,
            ..LipShape::NEUTRAL
        };
        assert_eq!(joy.apply_to_lips(f, 1.0, 185), f);
        // Sadness pulls the corners down.
        let sad = ExpressionMix::single(ExpressionKind::Sadness, 1.0).apply_to_lips(LipShape::NEUTRAL, 1.0, 185);
        assert!(sad.mouth_upturn < 60);
        // Disgust shows the upper teeth but stops short of the labiodental tuck.
        let d = ExpressionMix::single(ExpressionKind::Disgust, 1.0).apply_to_lips(LipShape::NEUTRAL, 1.0, 185);
        assert_eq!(d.teeth_upper_visible, 140);
        let f = LipShape {
            teeth_upper_visible: 150,
            ..LipShape::NEUTRAL
        };
        let df = ExpressionMix::single(ExpressionKind::Disgust, 1.0).apply_to_lips(f, 1.0, 185);
        assert_eq!(df.teeth_upper_visible, 184);
    }

    #[test]
    fn the_gate_is_zero_at_closures_and_ramps_to_one() {
        let seal = [0.0, 0.0, 0.0, 1.0, 0.5, 0.0, 0.0, 0.0, 0.0, 1.0];
        let pause = [true, true, false, false, false, false, false, false, false, true];
        let g = opening_gate(&seal, &pause, 2.0);
        assert_eq!(g[3], 0.0);
        assert_eq!(g[4], 0.0);
        assert_eq!(g[2], 0.5);
        assert_eq!(g[1], 1.0);
        assert_eq!(g[5], 0.5);
        assert_eq!(g[7], 1.0);
        // A pause is open whatever its lips (the rest shape is closed, but not sealed by speech).
        assert_eq!(g[9], 1.0);
        assert!(opening_gate(&[], &[], 3.0).is_empty());
    }

    #[test]
    fn the_upper_face_moves_as_the_standard_describes() {
        let at = |k: ExpressionKind, n: u8| {
            ExpressionMix::single(k, 1.0)
                .faps(1.0)
                .iter()
                .find(|(id, _)| id.get() == n)
                .map_or(0.0, |x| x.1)
        };
        use ExpressionKind::*;
        // Inner brows: up in sadness and fear, down in anger; all brows up in surprise.
        assert!(at(Sadness, 31) > 0.0 && at(Fear, 31) > 0.0 && at(Anger, 31) < 0.0);
        assert!(at(Surprise, 33) > at(Fear, 33));
        // Brows pulled together in anger and fear.
        assert!(at(Anger, 37) > 0.0 && at(Fear, 37) > 0.0);
        // Eyes wide (upper lid up) in anger, fear and surprise; slightly closed in sadness.
        assert!(at(Anger, 19) < 0.0 && at(Fear, 19) < 0.0 && at(Surprise, 19) < 0.0 && at(Sadness, 19) > 0.0);
        // Cheeks up in joy; the nose wrinkles in disgust, and the left side more.
        assert!(at(Joy, 41) > 0.0 && at(Disgust, 63) > 0.0 && at(Disgust, 41) > at(Disgust, 42));
        // The raised upper lip of disgust is gated: none at a closure.
        let closed = ExpressionMix::single(Disgust, 1.0).faps(0.0);
        assert!(closed.iter().all(|(id, _)| id.get() != 55));
    }

    #[test]
    fn expanding_fap_2_fills_only_what_the_frame_leaves_unset() {
        let face = FaceGeometry::new(crate::reference_face_points()).unwrap();
        let mut f = FapFrame::new();
        f.expression = ExpressionMix::single(ExpressionKind::Surprise, 1.0).to_fap();
        f.set(FapId::RAISE_L_I_EYEBROW, 10.0).unwrap();
        let x = expand_expression(&f, &face);
        assert_eq!(x.expression, None);
        assert_eq!(
            x.get(FapId::RAISE_L_I_EYEBROW),
            Some(10.0),
            "a set FAP takes precedence"
        );
        assert_eq!(x.get(FapId::RAISE_R_I_EYEBROW), Some(300.0));
        assert!(x.get(FapId::OPEN_JAW).unwrap() > 100.0, "surprise drops the jaw");
        let none = FapFrame::new();
        assert_eq!(expand_expression(&none, &face), none);
        // The smile lifts the corners through the muscle model.
        let mut j = FapFrame::new();
        j.expression = ExpressionMix::single(ExpressionKind::Joy, 1.0).to_fap();
        let jx = expand_expression(&j, &face);
        assert!(jx.get(FapId::RAISE_L_CORNERLIP).unwrap() > 0.0);
        assert_eq!(jx.get(FapId::RAISE_L_CORNERLIP), jx.get(FapId::RAISE_R_CORNERLIP));
        assert!(jx.get(FapId::STRETCH_L_CORNERLIP).unwrap() > 0.0);
    }
}
