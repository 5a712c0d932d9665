//! Feature-point accuracy of the import on heads it was not made from: generated variants of the default head
//! re-meshed so that no vertex survives, and MediaPipe's canonical face. The variants are split before any tuning:
//! `TUNING` were looked at while the importer was tuned, `HELD_OUT` only measured.

mod support;

use glam::{Quat, Vec3};
use hypoface_import::{ImportOptions, import_head};
use support::{TestHead, Variant, errors, mediapipe_face, variant_head};

const TUNING: &[Variant] = &[
    Variant {
        name: "t1-default-cm-turned",
        settings: &[],
        cell_mm: 1.6,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.258_819, 0.0, 0.965_926), // 30° about y
        offset: Vec3::new(3.0, 150.0, -2.0),
        eyes: true,
    },
    Variant {
        name: "t2-wide-mouth-m-upside-down",
        settings: &["mouth_width=56", "nose_protrusion=24"],
        cell_mm: 2.0,
        units: "m",
        turn: Quat::from_xyzw(1.0, 0.0, 0.0, 0.0), // 180° about x: upside down and backwards
        offset: Vec3::new(0.0, 1.6, 0.0),
        eyes: false,
    },
];

const HELD_OUT: &[Variant] = &[
    Variant {
        name: "h1-narrow-long-mm",
        settings: &["mouth_width=46", "lips_to_chin=52", "head_breadth=142", "nose_width=31"],
        cell_mm: 1.8,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
        offset: Vec3::new(0.0, 0.0, 0.0),
        eyes: true,
    },
    Variant {
        name: "h2-broad-dm-lying",
        settings: &["pupil_distance=67", "eye_to_nose_base=52", "cheekbone_width=142", "upper_lip_height=10"],
        cell_mm: 2.2,
        units: "dm",
        turn: Quat::from_xyzw(0.5, 0.5, 0.5, 0.5), // 120° about (1,1,1): axes permuted
        offset: Vec3::new(1.0, -2.0, 5.0),
        eyes: true,
    },
    Variant {
        name: "h3-small-nose-cm-yawed",
        settings: &["nose_protrusion=16", "mouth_width=52", "lower_lip_height=11", "jaw_width=92"],
        cell_mm: 1.5,
        units: "cm",
        turn: Quat::from_xyzw(0.0, -0.573_576, 0.0, 0.819_152), // −70° about y
        offset: Vec3::new(-4.0, 0.0, 20.0),
        eyes: false,
    },
];

fn measure(head: &TestHead) -> (f32, f32) {
    let imported = import_head(&head.file, &ImportOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", head.name));
    let found = imported.feature_points_in_file();
    let (median, max, worst, per) = errors(head, &found);
    println!(
        "{:32} units {:?} (truth {}), fit {:.2} mm, median {:.3} ENS0, max {:.3} ENS0 at {worst}, import {:.0} ms",
        head.name, imported.units, head.units, imported.fit_median_mm, median, max, imported.import_ms
    );
    println!("    {}", per.iter().map(|(k, e)| format!("{k}:{e:.3}")).collect::<Vec<_>>().join(" "));
    assert_eq!(format!("{:?}", imported.units).to_lowercase(), head.units, "{}: units", head.name);
    (median, max)
}

#[test]
fn feature_points_on_re_meshed_variants_of_the_default_head() {
    for v in TUNING.iter().chain(HELD_OUT) {
        let head = variant_head(v);
        let (median, max) = measure(&head);
        assert!(median <= 0.03 && max <= 0.08, "{}: median {median:.3}, max {max:.3} ENS0", v.name);
    }
}

#[test]
fn feature_points_on_mediapipes_canonical_face() {
    let head = mediapipe_face();
    let (median, max) = measure(&head);
    assert!(median.is_finite() && max.is_finite());
}
