//! The §4 encoder on the reference face: the paper's Fig. 9 check, neutrality, symmetry, monotonicity, and the
//! round trip through the FAP decoder.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use fap_codec::{
    FaceGeometry, FapFrame, FapId, LipEncoder, LipMapping, LipShape, MuscleModel, extrusion_depth_ratio,
    reference_face_points, solve_muscles,
};
use glam::Vec3;

fn encoder() -> LipEncoder {
    LipEncoder::new(
        FaceGeometry::new(reference_face_points()).unwrap(),
        LipMapping::default(),
        MuscleModel::default(),
    )
    .unwrap()
}

/// Fig. 9 (a): /w/.
const W: LipShape = LipShape {
    mouth_width: 0,
    mouth_height: 243,
    mouth_upturn: 153,
    jaw_open: 32,
    teeth_upper_visible: 0,
    teeth_lower_visible: 0,
    tongue_posn: 0,
    lip_tension: 48,
};

#[test]
fn figure_9_depth_term_and_push_t_lip() {
    let e = encoder().encode(&W);
    assert!(
        (e.intermediate.lip_depth_mw - 75.66).abs() < 0.01,
        "{}",
        e.intermediate.lip_depth_mw
    );
    assert_eq!(e.intermediate.lip_depth_mw.trunc(), 75.0);
    // FAP 17 is the same depth in the face's MNS units.
    let expect = e.intermediate.lip_depth_mw * e.fapu.MW0 / e.fapu.MNS0;
    assert!((e.fap(17) - expect).abs() < 1e-2, "{} vs {expect}", e.fap(17));
    assert!((e.fap(16) - expect).abs() < 1e-2);
    // The standard's directions: thrust_jaw is unidirectional, a back-swinging jaw encodes 0.
    assert!(e.fap(14) >= 0.0);
    assert!(e.fap(3) > 0.0 && e.intermediate.jaw_theta_rad > 0.0);
    // /w/ narrows the mouth: both corners move inwards, equally.
    assert!(e.fap(53) < 0.0 && (e.fap(53) - e.fap(54)).abs() < 1e-3);
}

#[test]
fn neutral_parameters_give_zero_faps() {
    let e = encoder().encode(&LipShape::NEUTRAL);
    for f in &e.faps {
        assert_eq!(f.value, 0.0, "FAP {} = {}", f.id, f.value);
    }
    assert_eq!(e.intermediate.lip_depth_mw, 0.0);
}

#[test]
fn left_and_right_mirror() {
    let smile = LipShape {
        mouth_width: 210,
        mouth_upturn: 230,
        mouth_height: 60,
        jaw_open: 40,
        ..LipShape::NEUTRAL
    };
    for shape in [W, smile] {
        let e = encoder().encode(&shape);
        for (l, r) in [
            (6, 7),
            (8, 9),
            (10, 11),
            (12, 13),
            (39, 40),
            (41, 42),
            (53, 54),
            (55, 56),
            (57, 58),
            (59, 60),
        ] {
            assert!(
                (e.fap(l) - e.fap(r)).abs() < 1e-3,
                "FAP {l} = {} vs FAP {r} = {}",
                e.fap(l),
                e.fap(r)
            );
        }
        assert_eq!(e.fap(15), 0.0);
    }
    let e = encoder().encode(&smile);
    // A smile: the zygomaticus pulls, the corners rise and widen, the cheeks push out.
    assert!(e.intermediate.f1 > 0.0);
    assert!(e.fap(12) > 0.0 && e.fap(6) > 0.0 && e.fap(39) > 0.0, "{:?}", e.faps);
}

#[test]
fn more_mouth_height_opens_more() {
    let enc = encoder();
    let face = enc.face().clone();
    let gap = |h: u8| {
        let e = enc.encode(&LipShape {
            mouth_height: h,
            jaw_open: 60,
            ..LipShape::NEUTRAL
        });
        let up = face.points[&"2.2".parse().unwrap()] + e.displacements[&"2.2".parse().unwrap()];
        let lo = face.points[&"2.3".parse().unwrap()] + e.displacements[&"2.3".parse().unwrap()];
        up.y - lo.y
    };
    let mut last = f32::NEG_INFINITY;
    for h in (0..=255).step_by(15) {
        let g = gap(h as u8);
        assert!(g > last, "height {h}: gap {g} after {last}");
        last = g;
    }
}

#[test]
fn encoded_faps_reproduce_the_displacements_within_one_fapu_step() {
    let enc = encoder();
    let face = enc.face().clone();
    for shape in [
        W,
        LipShape {
            mouth_width: 200,
            mouth_upturn: 220,
            mouth_height: 120,
            jaw_open: 150,
            tongue_posn: 200,
            ..LipShape::NEUTRAL
        },
        LipShape {
            mouth_width: 90,
            mouth_upturn: 40,
            mouth_height: 200,
            jaw_open: 255,
            lip_tension: 200,
            ..LipShape::NEUTRAL
        },
    ] {
        let e = enc.encode(&shape);
        let mut frame = FapFrame::new();
        for f in &e.faps {
            frame.set(f.id, f.value).unwrap();
        }
        let pose = face.apply(&frame);
        for f in &e.faps {
            let info = f.id.info();
            let Some(name) = info.feature_point else { continue };
            let id = name.parse().unwrap();
            let Some(want) = e.displacements.get(&id) else { continue };
            let got = pose.points[&id] - face.points[&id];
            let axis = Vec3::from_array(info.direction.vector());
            let step = e.fapu_unit(f.id);
            let (g, w) = (got.dot(axis), want.dot(axis));
            assert!(
                (g - w).abs() <= step,
                "FAP {} ({name}): decoded {g}, encoder {w}, step {step}",
                f.id
            );
        }
    }
}

#[test]
fn extrusion_and_muscles_against_analytic_cases() {
    assert_eq!(extrusion_depth_ratio(1.0, 0.075), 0.0);
    assert_eq!(extrusion_depth_ratio(0.7, 0.0), 0.0);
    // α = 1: Δz = ½·√(l² − lp²).
    let r: f32 = 0.6;
    assert!((extrusion_depth_ratio(r, 1.0) - 0.5 * (1.0 - r * r).sqrt()).abs() < 1e-6);
    // Two perpendicular muscles: the forces are the components.
    let (f1, f2, deg) = solve_muscles(Vec3::X, Vec3::Y, 2.0, -3.0);
    assert!((f1 - 2.0).abs() < 1e-6 && (f2 + 3.0).abs() < 1e-6 && !deg);
    // Parallel muscles: least squares, flagged.
    let (f1, f2, deg) = solve_muscles(Vec3::X, Vec3::X, 2.0, 0.0);
    assert!(deg && ((f1 + f2) - 2.0).abs() < 1e-2);
    assert_eq!(solve_muscles(Vec3::X, Vec3::Y, 0.0, 0.0), (0.0, 0.0, false));
    let _ = FapId::new(17).unwrap();
}

#[test]
fn a_face_without_lip_points_is_an_error() {
    let mut pts = reference_face_points();
    pts.remove(&"8.5".parse().unwrap());
    let face = FaceGeometry::new(pts).unwrap();
    assert!(LipEncoder::new(face, LipMapping::default(), MuscleModel::default()).is_err());
}

#[test]
fn closed_lips_seal_in_three_dimensions_whatever_the_jaw_does() {
    let enc = encoder();
    let face = enc.face().clone();
    let p = |pose: &fap_codec::FacePose, n: &str| pose.points[&n.parse().unwrap()];
    let posed = |shape: &LipShape| {
        let e = enc.encode(shape);
        let mut f = FapFrame::new();
        for x in &e.faps {
            f.set(x.id, x.value).unwrap();
        }
        (face.apply(&f), e.intermediate.seal)
    };
    let mns0 = face.fapu.MNS0;
    for jaw_open in [0u8, 60, 120, 200] {
        let closed = LipShape {
            mouth_height: 0,
            jaw_open,
            lip_tension: 170,
            ..LipShape::NEUTRAL
        };
        let (pose, seal) = posed(&closed);
        assert_eq!(seal, 1.0);
        // The lips stay as they are on the neutral face (closed, by MPEG-4's definition): the middles in height and
        // depth, even with the jaw turned (which swings the lower lip back), the midpoints in height (their FAPs
        // move them only vertically).
        let apart = |u: &str, l: &str| {
            (p(&pose, u) - p(&pose, l)) - (face.points[&u.parse().unwrap()] - face.points[&l.parse().unwrap()])
        };
        // Apart by no more than the press (the lower lip up to 0.015 MNS0 above the upper, never below it).
        let d = apart("2.2", "2.3");
        assert!(d.length() < 0.016 * mns0, "jaw {jaw_open}: middle gap {d}");
        assert!(
            d.y < 1e-4,
            "jaw {jaw_open}: the lower lip is below the upper by {}",
            d.y
        );
        for (u, l) in [("2.6", "2.8"), ("2.7", "2.9")] {
            let dy = apart(u, l).y;
            assert!(
                dy.abs() < 0.016 * mns0 && dy < 1e-4,
                "jaw {jaw_open}: {u}/{l} apart by {dy} in height"
            );
        }
    }
    // An open mouth is not pulled shut: the seal has faded out.
    let (open, seal) = posed(&LipShape {
        mouth_height: 200,
        jaw_open: 150,
        ..LipShape::NEUTRAL
    });
    assert_eq!(seal, 0.0);
    assert!(p(&open, "2.2").distance(p(&open, "2.3")) > 0.3 * mns0);
}

#[test]
fn a_labiodental_tucks_the_lower_lip_against_the_upper_teeth() {
    let enc = encoder();
    let face = enc.face().clone();
    let ff = LipShape {
        mouth_height: 25,
        mouth_width: 126,
        mouth_upturn: 130,
        jaw_open: 28,
        teeth_upper_visible: 200,
        teeth_lower_visible: 0,
        tongue_posn: 0,
        lip_tension: 110,
    };
    let e = enc.encode(&ff);
    assert_eq!(e.intermediate.tuck, 1.0);
    let mut f = FapFrame::new();
    for x in &e.faps {
        f.set(x.id, x.value).unwrap();
    }
    let pose = face.apply(&f);
    let p = |n: &str| pose.points[&n.parse().unwrap()];
    let d = p("2.3").distance(p("9.10"));
    assert!(
        d < 0.02 * face.fapu.MNS0,
        "the lower lip is {d} from the upper teeth's edge"
    );
    // An /s/ shows the teeth too, but less, and keeps its lower lip where it is.
    let s = LipShape {
        teeth_upper_visible: 180,
        mouth_height: 40,
        ..ff
    };
    assert_eq!(enc.encode(&s).intermediate.tuck, 0.0);
}
