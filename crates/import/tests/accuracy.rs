//! Feature-point accuracy of the import on heads it was not made from: generated variants of the default head
//! re-meshed so that no vertex survives, and MediaPipe's canonical face. The variants are split before any tuning:
//! `TUNING` were looked at while the importer was tuned, `HELD_OUT` only measured.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use std::cell::RefCell;
use std::collections::BTreeMap;

use glam::{Quat, Vec3};
use hypoface_core::FeaturePointId;
use hypoface_import::{
    CALIBRATED_FIT_MM, CONFIDENCE_WITHIN_ENS0, ImportOptions, ImportedHead, confidence_is_measured, cues_key,
    fit_gap_class, import_head,
};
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
        body_vertices: 0,
    },
    Variant {
        name: "t2-wide-mouth-m-upside-down",
        settings: &["mouth_width=56", "nose_protrusion=24"],
        cell_mm: 2.0,
        units: "m",
        turn: Quat::from_xyzw(1.0, 0.0, 0.0, 0.0), // 180° about x: upside down and backwards
        offset: Vec3::new(0.0, 1.6, 0.0),
        eyes: false,
        body_vertices: 0,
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
        body_vertices: 0,
    },
    Variant {
        name: "h2-broad-dm-lying",
        settings: &[
            "pupil_distance=67",
            "eye_to_nose_base=52",
            "cheekbone_width=142",
            "upper_lip_height=10",
        ],
        cell_mm: 2.2,
        units: "dm",
        turn: Quat::from_xyzw(0.5, 0.5, 0.5, 0.5), // 120° about (1,1,1): axes permuted
        offset: Vec3::new(1.0, -2.0, 5.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "h3-small-nose-cm-yawed",
        settings: &[
            "nose_protrusion=16",
            "mouth_width=52",
            "lower_lip_height=11",
            "jaw_width=92",
        ],
        cell_mm: 1.5,
        units: "cm",
        turn: Quat::from_xyzw(0.0, -0.573_576, 0.0, 0.819_152), // −70° about y
        offset: Vec3::new(-4.0, 0.0, 20.0),
        eyes: false,
        body_vertices: 0,
    },
    // Added after h1–h3 had been run once (h1 was looked at while the chin's fit region was widened): never tuned on.
    Variant {
        name: "h4-long-nose-thin-lips-cm-tilted",
        settings: &[
            "nose_protrusion=25",
            "upper_lip_height=6.5",
            "lower_lip_height=8",
            "mouth_width=53",
        ],
        cell_mm: 1.9,
        units: "cm",
        turn: Quat::from_xyzw(0.216_439, 0.0, 0.0, 0.976_296), // 25° about x: looking down
        offset: Vec3::new(0.0, 170.0, 4.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "h5-wide-face-mm-rolled",
        settings: &[
            "head_breadth=160",
            "cheekbone_width=145",
            "jaw_width=110",
            "pupil_distance=60",
        ],
        cell_mm: 1.6,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.173_648, 0.984_808), // 20° about z: head tilted to a shoulder
        offset: Vec3::new(12.0, -30.0, 0.0),
        eyes: false,
        body_vertices: 0,
    },
    // Added in stop 27 before the fit learned to pair the mesh with the face (its mesh-to-face term), and only
    // measured: faces longer and shorter than the template's, the way MediaPipe's is longer.
    Variant {
        name: "h7-long-lower-face-cm",
        settings: &[
            "lips_to_chin=58",
            "nose_base_to_lips=25",
            "mouth_width=56",
            "eye_width=27",
        ],
        cell_mm: 1.7,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.130_526, 0.0, 0.991_445), // 15° about y
        offset: Vec3::new(2.0, -5.0, 1.0),
        eyes: false,
        body_vertices: 0,
    },
    Variant {
        name: "h8-short-face-mm",
        settings: &[
            "lips_to_chin=39",
            "eye_to_nose_base=43",
            "mouth_width=45",
            "eye_width=32",
        ],
        cell_mm: 1.6,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
        offset: Vec3::new(0.0, 0.0, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    // Added in stop 27 while the midline profile was being developed on h2 and h4 (re-meshed coarsely enough that
    // their lips are welded: no slit), before they were run: two more re-meshed coarsely to weld their lips (h9 kept
    // its slit after all), only measured.
    Variant {
        name: "h9-long-chin-welded-mm",
        settings: &["lips_to_chin=51", "upper_lip_height=9", "nose_protrusion=22"],
        cell_mm: 2.1,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
        offset: Vec3::new(0.0, 0.0, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "h10-full-lips-welded-cm",
        settings: &["mouth_width=48", "lower_lip_height=10.5", "eye_to_nose_base=50"],
        cell_mm: 2.3,
        units: "cm",
        turn: Quat::from_xyzw(0.0, -0.173_648, 0.0, 0.984_808), // −20° about y
        offset: Vec3::new(0.0, 16.0, 0.0),
        eyes: false,
        body_vertices: 0,
    },
    // Added in stop 28 after the welded fissure's groove was written (on h9, t1 and h8), before they were first
    // run, and only measured: eyes narrower and wider again, re-meshed so that their openings weld at the corners.
    Variant {
        name: "h11-narrow-eyes-cm",
        settings: &["eye_width=28", "pupil_distance=62", "nose_width=33"],
        cell_mm: 1.9,
        units: "cm",
        turn: Quat::from_xyzw(0.0, -0.104_528, 0.0, 0.994_522), // −12° about y
        offset: Vec3::new(-1.0, 3.0, 0.5),
        eyes: false,
        body_vertices: 0,
    },
    Variant {
        name: "h12-wide-eyes-mm",
        settings: &["eye_width=31.5", "eye_to_nose_base=50", "mouth_width=49"],
        cell_mm: 1.7,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.069_756, 0.997_564), // 8° about z
        offset: Vec3::new(5.0, -3.0, 2.0),
        eyes: true,
        body_vertices: 0,
    },
    // Added in stop 29 after the landmarks' firm weight was chosen (on every head above), before they were first
    // run, and only measured: a wide mouth with a low nose, and a head re-meshed coarsely with small eyes.
    Variant {
        name: "h13-wide-mouth-low-nose-cm",
        settings: &[
            "mouth_width=54",
            "nose_base_to_lips=19",
            "lips_to_chin=45",
            "nose_width=36",
        ],
        cell_mm: 1.6,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.199_368, 0.0, 0.979_925), // 23° about y
        offset: Vec3::new(2.0, -1.0, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "h14-small-eyes-coarse-mm",
        settings: &[
            "eye_width=27.5",
            "pupil_distance=60",
            "eye_to_nose_base=46",
            "lower_lip_height=8",
        ],
        cell_mm: 2.2,
        units: "mm",
        turn: Quat::from_xyzw(-0.061_049, 0.0, 0.0, 0.998_135), // −7° about x
        offset: Vec3::new(0.0, 40.0, -12.0),
        eyes: false,
        body_vertices: 0,
    },
    // A head on a simple body (torso, arms, legs): 100k vertices in all, in metres, standing.
    Variant {
        name: "h6-on-a-body-m",
        settings: &["mouth_width=51", "head_height=225"],
        cell_mm: 1.2,
        units: "m",
        turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
        offset: Vec3::new(0.0, 1.62, 0.0),
        eyes: true,
        body_vertices: 60_000,
    },
    // Added in stop 32 before any change of that stop; only measured.
    Variant {
        name: "h15-wide-nose-cm",
        settings: &["nose_width=38", "mouth_width=53", "upper_lip_height=9.5"],
        cell_mm: 1.7,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.130_526, 0.0, 0.991_445), // 15° about y
        offset: Vec3::new(-2.0, 160.0, 1.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "h16-long-face-m",
        settings: &["lips_to_chin=55", "eye_to_nose_base=50", "eye_width=30"],
        cell_mm: 2.0,
        units: "m",
        turn: Quat::from_xyzw(0.0, 0.0, -0.173_648, 0.984_808), // −20° about z
        offset: Vec3::new(0.0, 1.7, 0.0),
        eyes: false,
        body_vertices: 0,
    },
    // Added in stop 33 before any change to the welded fissure's groove (h5's and h14's outer eye corners), and
    // only measured: wide, narrow and small eyes, rolled and tilted, coarse and fine.
    Variant {
        name: "w1-narrow-eyes-rolled-mm",
        settings: &["pupil_distance=61", "eye_width=29"],
        cell_mm: 2.0,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.130_526, 0.991_445), // 15° about z
        offset: Vec3::new(-4.0, 10.0, 3.0),
        eyes: false,
        body_vertices: 0,
    },
    Variant {
        name: "w2-broad-wide-eyes-cm",
        settings: &["head_breadth=152", "cheekbone_width=140", "eye_width=31"],
        cell_mm: 1.8,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.173_648, 0.0, 0.984_808), // 20° about y
        offset: Vec3::new(1.0, 150.0, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "w3-small-eyes-coarse-dm",
        settings: &["eye_width=27", "pupil_distance=58"],
        cell_mm: 2.4,
        units: "dm",
        turn: Quat::from_xyzw(-0.087_156, 0.0, 0.0, 0.996_195), // −10° about x
        offset: Vec3::new(0.0, 15.0, 0.5),
        eyes: false,
        body_vertices: 0,
    },
    Variant {
        name: "w4-wide-set-eyes-rolled-m",
        settings: &["eye_to_nose_base=47", "eye_width=30.5", "pupil_distance=65"],
        cell_mm: 2.2,
        units: "m",
        turn: Quat::from_xyzw(0.0, 0.0, -0.216_440, 0.976_296), // −25° about z
        offset: Vec3::new(0.02, 1.6, -0.01),
        eyes: false,
        body_vertices: 0,
    },
    // Added in stop 34 before any change to the lips' side (m18's corners), and only measured: a closed mouth, wide
    // with full lips.
    Variant {
        name: "w9-wide-full-lips-cm",
        settings: &["mouth_width=58", "upper_lip_height=11", "lower_lip_height=12"],
        cell_mm: 1.8,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.087_156, 0.0, 0.996_195), // 10° about y
        offset: Vec3::new(0.0, 160.0, 2.0),
        eyes: true,
        body_vertices: 0,
    },
    // Added in stop 34 after the rule for the lips' fold was written (on m18, w5–w8, w10–w12 and w9); only
    // measured: closed mouths with full lips, wide and less wide.
    Variant {
        name: "w15-wide-full-lips-rolled-mm",
        settings: &[
            "mouth_width=59",
            "upper_lip_height=11.5",
            "lower_lip_height=11.5",
            "pupil_distance=64",
        ],
        cell_mm: 2.0,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.0, -0.139_173, 0.990_268), // −16° about z
        offset: Vec3::new(5.0, -8.0, 0.0),
        eyes: false,
        body_vertices: 0,
    },
    Variant {
        name: "w16-full-lips-m",
        settings: &["mouth_width=54", "upper_lip_height=11", "lower_lip_height=12.5"],
        cell_mm: 1.8,
        units: "m",
        turn: Quat::from_xyzw(0.052_336, 0.0, 0.0, 0.998_630), // 6° about x
        offset: Vec3::new(0.0, 1.65, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    // Added in stop 35 after the confidences' calibration tables were written, and only measured (even-numbered:
    // checked, not calibrated on).
    Variant {
        name: "h18-short-chin-wide-mouth-cm",
        settings: &[
            "mouth_width=55",
            "lips_to_chin=44",
            "upper_lip_height=9",
            "jaw_width=118",
        ],
        cell_mm: 1.9,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.173_648, 0.0, 0.984_808), // 20° about y
        offset: Vec3::new(-4.0, 155.0, 2.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "w18-narrow-face-small-nose-dm",
        settings: &[
            "head_breadth=138",
            "nose_width=30",
            "nose_protrusion=18",
            "pupil_distance=60",
        ],
        cell_mm: 2.1,
        units: "dm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.087_156, 0.996_195), // 10° about z
        offset: Vec3::new(0.5, 16.0, -1.0),
        eyes: false,
        body_vertices: 0,
    },
    // Added in stop 36 before the Cupid's bow's truth and template points were changed, and only measured.
    Variant {
        name: "h20-wide-mouth-full-upper-lip-dm",
        settings: &["mouth_width=56", "upper_lip_height=11.5", "nose_base_to_lips=19"],
        cell_mm: 1.7,
        units: "dm",
        turn: Quat::from_xyzw(0.130_526, 0.0, 0.0, 0.991_445), // 15° about x
        offset: Vec3::new(0.0, 15.0, 0.3),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "w20-small-mouth-thin-lips-cm",
        settings: &[
            "mouth_width=46",
            "upper_lip_height=7",
            "lower_lip_height=8.5",
            "head_length=196",
        ],
        cell_mm: 1.9,
        units: "cm",
        turn: Quat::from_xyzw(0.0, -0.104_528, 0.0, 0.994_522), // −12° about y
        offset: Vec3::new(2.0, -3.0, 0.0),
        eyes: false,
        body_vertices: 0,
    },
    // Chosen in stop 36 before the slit's border cue was written, and first run after it landed: only measured.
    Variant {
        name: "h22-full-upper-lip-long-lower-face-mm",
        settings: &[
            "upper_lip_height=10.5",
            "lower_lip_height=11.5",
            "nose_base_to_lips=23",
            "lips_to_chin=50",
        ],
        cell_mm: 1.8,
        units: "mm",
        turn: Quat::from_xyzw(0.0, 0.087_156, 0.0, 0.996_195), // 10° about y
        offset: Vec3::new(-3.0, 12.0, 4.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "w22-wide-mouth-wide-eyes-m",
        settings: &["mouth_width=58", "upper_lip_height=9.5", "pupil_distance=66"],
        cell_mm: 2.0,
        units: "m",
        turn: Quat::from_xyzw(-0.087_156, 0.0, 0.0, 0.996_195), // −10° about x
        offset: Vec3::new(0.1, 1.6, -0.05),
        eyes: false,
        body_vertices: 0,
    },
    // Chosen in stop 36 before a corner found in a fold on one side only was mirrored to the other, and only
    // measured.
    Variant {
        name: "w24-wide-mouth-full-lips-cm",
        settings: &["mouth_width=57", "upper_lip_height=10.5", "lower_lip_height=12"],
        cell_mm: 2.0,
        units: "cm",
        turn: Quat::from_xyzw(0.0, 0.069_756, 0.0, 0.997_564), // 8° about y
        offset: Vec3::new(3.0, 0.0, 0.0),
        eyes: false,
        body_vertices: 0,
    },
    Variant {
        name: "w26-wide-mouth-thin-upper-lip-dm",
        settings: &["mouth_width=59", "upper_lip_height=9", "lower_lip_height=11"],
        cell_mm: 2.1,
        units: "dm",
        turn: Quat::from_xyzw(0.0, 0.0, 0.104_528, 0.994_522), // 12° about z
        offset: Vec3::new(0.4, 0.0, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    // Chosen in stop 36 after w24 and w26 were looked at and before the joined lips' fold reach was widened, and
    // only measured.
    Variant {
        name: "w28-wide-mouth-full-lips-m",
        settings: &[
            "mouth_width=58.5",
            "upper_lip_height=10",
            "lower_lip_height=12.5",
            "jaw_width=104",
        ],
        cell_mm: 1.9,
        units: "m",
        turn: Quat::from_xyzw(0.0, -0.130_526, 0.0, 0.991_445), // −15° about y
        offset: Vec3::new(-0.02, 1.5, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "w30-wide-mouth-full-lower-lip-mm",
        settings: &[
            "mouth_width=57.5",
            "upper_lip_height=9.5",
            "lower_lip_height=13",
            "nose_width=38",
        ],
        cell_mm: 2.2,
        units: "mm",
        turn: Quat::from_xyzw(0.061_049, 0.0, 0.0, 0.998_135), // 7° about x
        offset: Vec3::new(7.0, -4.0, 2.0),
        eyes: false,
        body_vertices: 0,
    },
    // Chosen in stop 37 before the outer mouth corners round a slit were looked for on the surface (w28 and w30
    // missed there), and only measured.
    Variant {
        name: "h24-narrow-mouth-full-lips-cm",
        settings: &["mouth_width=50", "upper_lip_height=10", "lower_lip_height=12"],
        cell_mm: 1.8,
        units: "cm",
        turn: Quat::from_xyzw(0.078_459, 0.0, 0.0, 0.996_917), // 9° about x
        offset: Vec3::new(0.0, 2.0, -1.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "h26-wide-mouth-thin-lips-m",
        settings: &["mouth_width=57", "upper_lip_height=7.5", "lower_lip_height=9"],
        cell_mm: 2.1,
        units: "m",
        turn: Quat::from_xyzw(0.0, 0.0, -0.069_756, 0.997_564), // −8° about z
        offset: Vec3::new(0.03, -0.2, 0.1),
        eyes: false,
        body_vertices: 0,
    },
    Variant {
        name: "w32-wide-mouth-full-lips-dm",
        settings: &[
            "mouth_width=59.5",
            "upper_lip_height=10.5",
            "lower_lip_height=12.5",
            "cheekbone_width=128",
        ],
        cell_mm: 2.0,
        units: "dm",
        turn: Quat::from_xyzw(0.0, 0.121_869, 0.0, 0.992_546), // 14° about y
        offset: Vec3::new(0.5, 0.3, 0.0),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "w34-full-lower-lip-short-chin-mm",
        settings: &["mouth_width=56", "lower_lip_height=13.5", "lips_to_chin=42"],
        cell_mm: 1.9,
        units: "mm",
        turn: Quat::from_xyzw(-0.052_336, 0.0, 0.0, 0.998_630), // −6° about x
        offset: Vec3::new(-5.0, 0.0, 8.0),
        eyes: false,
        body_vertices: 0,
    },
    // Chosen in stop 37 before a slit's ends were taken where its edges' wedge closes (past a re-meshed slit's
    // last vertex), and only measured.
    Variant {
        name: "h28-mouth-54-lips-9-11-cm",
        settings: &[
            "mouth_width=54",
            "upper_lip_height=9",
            "lower_lip_height=11",
            "nose_width=36",
        ],
        cell_mm: 1.9,
        units: "cm",
        turn: Quat::from_xyzw(0.0, -0.078_459, 0.0, 0.996_917), // −9° about y
        offset: Vec3::new(1.0, -1.0, 0.5),
        eyes: true,
        body_vertices: 0,
    },
    Variant {
        name: "w36-mouth-52-long-lower-face-m",
        settings: &["mouth_width=52", "lips_to_chin=54", "upper_lip_height=8.5"],
        cell_mm: 2.2,
        units: "m",
        turn: Quat::from_xyzw(0.0, 0.0, 0.052_336, 0.998_630), // 6° about z
        offset: Vec3::new(-0.01, 0.02, 0.0),
        eyes: false,
        body_vertices: 0,
    },
];

/// Points the generated heads give no anatomical truth for: the generator snaps 2.1 (chin bottom) and 9.15
/// (subnasale) to fixed reference coordinates, so on a variant with another chin or nose they do not move with the
/// parameters (on lips_to_chin = 52 its 2.1 lies on the chin's front). MediaPipe's face measures them.
const NOT_TRUE_ON_VARIANTS: &[&str] = &["2.1", "9.15"];

fn measure(mut head: TestHead) -> (f32, f32) {
    let imported = import_head(&head.file, &ImportOptions::default()).unwrap_or_else(|e| panic!("{}: {e}", head.name));
    let found = imported.feature_points_in_file();
    let head = &mut head;
    record_placed(head, &imported, &found);
    let (median, max, worst, per) = errors(head, &found);
    println!(
        "{:32} units {:?} (truth {}), fit {:.2} mm, median {:.3} ENS0, max {:.3} ENS0 at {worst}, import {:.0} ms",
        head.name, imported.units, head.units, imported.fit_median_mm, median, max, imported.import_ms
    );
    println!(
        "    {}",
        per.iter()
            .map(|(k, e)| format!("{k}:{e:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    // HYPOFACE_ACCURACY_DETAIL=1: each point's offset from its truth (file axes, ENS0), to see which way it misses.
    if std::env::var_os("HYPOFACE_ACCURACY_DETAIL").is_some() {
        for (k, _) in per.iter() {
            let id: FeaturePointId = k.parse().unwrap();
            if let (Some(f), Some(t)) = (found.get(&id), head.truth.get(&id)) {
                let d = (*f - *t) / head.ens0;
                println!(
                    "      {k:5} off ({:+.3}, {:+.3}, {:+.3}) truth {t:.3} found {f:.3} confidence {:.2} cues {:?}",
                    d.x,
                    d.y,
                    d.z,
                    imported.confidence.get(&id).copied().unwrap_or(0.0),
                    imported.cues.get(&id).cloned().unwrap_or_default()
                );
            }
        }
    }
    // HYPOFACE_ACCURACY_DUMP=DIR: the truth and the found points (file coordinates) as DIR/NAME.json, to look at.
    if let Some(dir) = std::env::var_os("HYPOFACE_ACCURACY_DUMP") {
        let list = |m: &BTreeMap<FeaturePointId, Vec3>| {
            m.iter()
                .map(|(k, p)| format!("\"{k}\": [{}, {}, {}]", p.x, p.y, p.z))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let name: String = head.name.chars().filter(|c| c.is_alphanumeric() || *c == '-').collect();
        let confidence = imported
            .confidence
            .iter()
            .map(|(k, c)| format!("\"{k}\": {c}"))
            .collect::<Vec<_>>()
            .join(", ");
        let cues = imported
            .cues
            .iter()
            .map(|(k, c)| format!("\"{k}\": {}", serde_json::to_string(c).unwrap()))
            .collect::<Vec<_>>()
            .join(", ");
        let text = format!(
            "{{\"ens0\": {}, \"truth\": {{{}}}, \"found\": {{{}}}, \"mpeg4\": {{{}}}, \"confidence\": {{{confidence}}}, \"cues\": {{{cues}}}}}\n",
            head.ens0,
            list(&head.truth),
            list(&found),
            list(&imported.found_points)
        );
        std::fs::write(std::path::Path::new(&dir).join(format!("{name}.json")), text).unwrap();
    }
    assert_eq!(
        format!("{:?}", imported.units).to_lowercase(),
        head.units,
        "{}: units",
        head.name
    );
    (median, max)
}

/// One point as the import placed it, for the confidences' calibration: its head, FDP, the key of the cues that
/// placed it, whether it lay within `CONFIDENCE_WITHIN_ENS0` of its truth, and the confidence it was given.
struct Placed {
    head: String,
    id: FeaturePointId,
    cues: String,
    closeness: u8,
    within: bool,
    confidence: f32,
}

thread_local! {
    /// The points placed by this test's imports so far (each test runs on its own thread).
    static PLACED: RefCell<Vec<Placed>> = const { RefCell::new(Vec::new()) };
}

fn record_placed(head: &TestHead, imported: &ImportedHead, found: &BTreeMap<FeaturePointId, Vec3>) {
    let name = head.name.trim_start_matches("[held out] ");
    let name = name.split(' ').next().unwrap_or(name).to_string();
    // The heads the confidences are measured on are fitted within the bound that says a head is like them.
    if calibration_head(&name) {
        assert!(
            imported.confidence_calibrated(),
            "{name}: fit {} mm, over {CALIBRATED_FIT_MM}",
            imported.fit_median_mm
        );
    }
    PLACED.with_borrow_mut(|placed| {
        // A point with no mesh near it is listed as missing, with confidence 0: an estimate, not calibrated; one
        // the generated heads place by the default face's proportions has no truth on them.
        for (id, truth) in head
            .truth
            .iter()
            .filter(|(id, _)| !imported.missing.contains(id) && confidence_is_measured(**id))
        {
            let Some(f) = found.get(id) else { continue };
            placed.push(Placed {
                head: name.clone(),
                id: *id,
                cues: cues_key(imported.cues.get(id).map_or(&[][..], Vec::as_slice)),
                closeness: fit_gap_class(imported.fit_gap_ens0.get(id).copied().unwrap_or(f32::INFINITY)),
                within: (*f - *truth).length() <= CONFIDENCE_WITHIN_ENS0 * head.ens0,
                confidence: imported.confidence.get(id).copied().unwrap_or(0.0),
            });
        }
    });
}

/// The heads the confidences are calibrated on: the odd-numbered ones (t1, h1, h3 …, w1 …, m3 …, g1). The
/// even-numbered ones, MediaPipe's face and the default head's own file are kept out, to check them on.
fn calibration_head(name: &str) -> bool {
    let letters = name.chars().take_while(char::is_ascii_lowercase).count();
    let digits: String = name[letters..].chars().take_while(char::is_ascii_digit).collect();
    letters > 0 && digits.parse::<u32>().is_ok_and(|n| n % 2 == 1)
}

/// The end of a test of a family of heads. With `HYPOFACE_UPDATE_CONFIDENCE=1` it writes the family's calibration
/// counts (from its calibration heads) to `data/confidence/FAMILY.tsv`. Always it checks the confidences given on
/// the family's other heads against what happened there: the Brier score (mean squared difference between the
/// confidence and 1 for a point within the tolerance, 0 for one outside) well under the one of the best constant
/// (the heads' own rate, which no importer knows in advance), points within ranked above points outside (AUC), and
/// the mean confidence close to the rate. A family of one head (MediaPipe's face, the default head's file) only has
/// to beat a constant 0.5.
fn calibrate(family: Option<&str>) {
    let placed = PLACED.with_borrow_mut(std::mem::take);
    if let (Some(family), Some(_)) = (family, std::env::var_os("HYPOFACE_UPDATE_CONFIDENCE")) {
        let mut counts: BTreeMap<(FeaturePointId, &str, u8), (u32, u32)> = BTreeMap::new();
        let mut heads: Vec<&str> = Vec::new();
        for p in placed.iter().filter(|p| calibration_head(&p.head)) {
            let c = counts.entry((p.id, p.cues.as_str(), p.closeness)).or_default();
            c.0 += u32::from(p.within);
            c.1 += 1;
            if !heads.contains(&p.head.as_str()) {
                heads.push(&p.head);
            }
        }
        let mut text = format!(
            "# hypoface-import: calibration counts of the feature points' confidence (src/confidence.rs), family\n\
             # \"{family}\": of the points of each kind (FDP, the cues that placed it, - for the fit alone, how close the\n\
             # fitted template lay to the mesh: hypoface_import::fit_gap_class), how many lay\n\
             # within {CONFIDENCE_WITHIN_ENS0} ENS0 of their truth, on how many heads. Written by\n\
             # HYPOFACE_UPDATE_CONFIDENCE=1 cargo test --release -p hypoface-import --test accuracy\n\
             # from the heads {}.\n# fdp\tcues\tcloseness\twithin\theads\n",
            heads.join(", ")
        );
        for ((id, cues, closeness), (within, seen)) in &counts {
            text.push_str(&format!("{id}\t{cues}\t{closeness}\t{within}\t{seen}\n"));
        }
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("data/confidence/{family}.tsv"));
        std::fs::write(&path, text).unwrap();
        println!("wrote {}", path.display());
    }
    let checked: Vec<&Placed> = placed.iter().filter(|p| !calibration_head(&p.head)).collect();
    assert!(!checked.is_empty(), "no heads to check the confidences on");
    let n = checked.len() as f64;
    let outcome = |p: &Placed| if p.within { 1.0 } else { 0.0 };
    let rate = checked.iter().map(|p| outcome(p)).sum::<f64>() / n;
    let mean = checked.iter().map(|p| f64::from(p.confidence)).sum::<f64>() / n;
    let brier = checked
        .iter()
        .map(|p| (f64::from(p.confidence) - outcome(p)).powi(2))
        .sum::<f64>()
        / n;
    let constant = rate * (1.0 - rate);
    // AUC: the chance that a point within is given more confidence than a point outside (ties count half).
    let (inside, outside): (Vec<f32>, Vec<f32>) = (
        checked.iter().filter(|p| p.within).map(|p| p.confidence).collect(),
        checked.iter().filter(|p| !p.within).map(|p| p.confidence).collect(),
    );
    let auc = (!inside.is_empty() && !outside.is_empty()).then(|| {
        let wins: f64 = inside
            .iter()
            .map(|a| {
                outside
                    .iter()
                    .map(|b| {
                        if a > b {
                            1.0
                        } else if a == b {
                            0.5
                        } else {
                            0.0
                        }
                    })
                    .sum::<f64>()
            })
            .sum();
        wins / (inside.len() * outside.len()) as f64
    });
    let mut heads: Vec<&str> = checked.iter().map(|p| p.head.as_str()).collect();
    heads.dedup();
    println!(
        "confidence on {} checked heads ({} points): within {CONFIDENCE_WITHIN_ENS0} ENS0 {:.3}, mean confidence \
         {mean:.3}, Brier {brier:.3} (best constant {constant:.3}), AUC {}",
        heads.len(),
        checked.len(),
        rate,
        auc.map_or("-".into(), |a| format!("{a:.3}"))
    );
    if heads.len() > 1 {
        assert!(
            brier < 0.7 * constant,
            "Brier {brier:.3} against the constant's {constant:.3}"
        );
        assert!(auc.is_some_and(|a| a >= 0.85), "AUC {auc:?}");
        assert!((mean - rate).abs() <= 0.08, "mean confidence {mean:.3}, rate {rate:.3}");
    } else {
        assert!(brier < 0.25, "Brier {brier:.3} against a constant 0.5's 0.25");
    }
}

fn variant_truth(v: &Variant) -> TestHead {
    let mut head = variant_head(v);
    head.truth
        .retain(|k, _| !NOT_TRUE_ON_VARIANTS.contains(&k.to_string().as_str()));
    head
}

/// The target (median ≤ 0.03 ENS0, no point over 0.08) on every variant; the held-out ones that miss it are listed
/// with the bound measured on them at this version (so they can only get better), and reported as not met.
#[test]
fn feature_points_on_re_meshed_variants_of_the_default_head() {
    // (name, median bound, max bound). h7 and h8 (stop 27): their eye corners (narrower and wider eyes than the
    // template's, closed surfaces with no eye opening to hold them) and h7's lips (a longer lower face) miss; since
    // stop 28's welded fissure, h7's eye corners are within the target (0.088 → under 0.077), its median is not;
    // h8's eyes, 2 mm high, are put at its eyeballs' height (0.087 → 0.063). Since stop 29's firm landmarks h7
    // meets the target (0.038 → 0.027). h14 (held out, stop 29: small eyes, re-meshed coarsely, no eyeballs) does
    // not: its welded fissure's groove runs on past the outer corner (3.7, 3.6 mm out: 0.110). Since stop 33 the
    // import no longer depends on the file's vertex order (it reads the mesh in an order of its own): before, h5's
    // figures were one draw of an order-dependent spread — over ten orders of its vertices 0.011–0.022 / 0.067–0.090,
    // the file's own 0.012 / 0.072 — and its fixed figure now, 0.021 / 0.087 at its outer eye corner (3.12), lies in
    // that spread but over the target; h14 went 0.110 → 0.106. Both meet it since stop 33's groove ends where it
    // has faded to a quarter of its depth (h5 0.087 → 0.050, h14 0.106 → 0.057): their grooves ran on past the
    // corners into shallower creases.
    // Missed in stop 36: w28 and w30 (held out, chosen before the joined lips' fold reach was widened, only
    // measured): full lips on a wide mouth round a slit, their outer corners (8.3, 8.4) deep in the fold where the
    // lips meet the cheek, 7 mm behind the lips' front where the fit put them (0.159, 0.150). Since stop 37 a
    // slit's outer corners are put beside its ends on the surface (0.083, 0.110: the lips' side falls so steeply
    // there that the slit's end, 0.3–0.9 mm short of the truth's inner corner on their re-meshed surfaces, left
    // the outer one 2–5 mm in front of it) and its ends where its edges' wedge closes: both meet the target.
    const MISSED: &[(&str, f32, f32)] = &[];
    let mut failed = Vec::new();
    for (set, variants) in [("tuning", TUNING), ("held out", HELD_OUT)] {
        for v in variants {
            print!("[{set}] ");
            let (median, max) = measure(variant_truth(v));
            let (median_bound, max_bound) = MISSED
                .iter()
                .find(|m| m.0 == v.name)
                .map_or((0.03, 0.08), |m| (m.1, m.2));
            if !(median <= median_bound && max <= max_bound) {
                failed.push(format!("{}: median {median:.3}, max {max:.3} ENS0", v.name));
            }
        }
    }
    calibrate(Some("variants"));
    assert!(failed.is_empty(), "{failed:?}");
}

/// Masks (stop 28): re-meshed variants whose jaw is open at rest and whose mouth opening is filled flat, as a scan's
/// or a mask's is (MediaPipe's is the one real example; these were made before they were first run, and only
/// measured): the filled mouth's membrane gives the lower lip. Stop 29's masks have filled eyes too; the filled eye
/// cue (lid creases) was written on MediaPipe and only measured on them.
#[test]
fn feature_points_on_masks_with_filled_open_mouths() {
    const MASKS: &[(Variant, f32, bool)] = &[
        (
            Variant {
                name: "m2-mask-open-cm",
                settings: &["mouth_width=52", "lips_to_chin=47"],
                cell_mm: 1.8,
                units: "cm",
                turn: Quat::from_xyzw(0.0, 0.087_156, 0.0, 0.996_195), // 10° about y
                offset: Vec3::new(0.0, 2.0, 1.0),
                eyes: false,
                body_vertices: 0,
            },
            260.0,
            false,
        ),
        (
            Variant {
                name: "m3-mask-ajar-mm",
                settings: &["mouth_width=48", "upper_lip_height=9", "nose_protrusion=21"],
                cell_mm: 1.6,
                units: "mm",
                turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
                offset: Vec3::new(0.0, 0.0, 0.0),
                eyes: true,
                body_vertices: 0,
            },
            160.0,
            false,
        ),
        // Filled eyes too (stop 29), as MediaPipe's: a scan's eyes, the lids' rim fanned to the eyeball's front.
        (
            Variant {
                name: "m4-mask-filled-eyes-mm",
                settings: &["eye_width=29", "mouth_width=50", "nose_protrusion=19"],
                cell_mm: 1.7,
                units: "mm",
                turn: Quat::from_xyzw(0.0, -0.130_526, 0.0, 0.991_445), // -15° about y
                offset: Vec3::new(5.0, -3.0, 10.0),
                eyes: false,
                body_vertices: 0,
            },
            200.0,
            true,
        ),
        (
            Variant {
                name: "m5-mask-filled-eyes-cm",
                settings: &["eye_width=31", "lips_to_chin=44", "upper_lip_height=11"],
                cell_mm: 1.5,
                units: "cm",
                turn: Quat::from_xyzw(0.052_336, 0.0, 0.0, 0.998_630), // 6° about x
                offset: Vec3::new(0.0, 0.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            120.0,
            true,
        ),
        // Added in stop 29 after the firm weight was chosen, before it was first run, and only measured.
        (
            Variant {
                name: "m6-mask-filled-eyes-dm",
                settings: &[
                    "eye_width=30.5",
                    "mouth_width=53",
                    "lips_to_chin=49",
                    "nose_protrusion=23",
                ],
                cell_mm: 1.9,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.0, -0.043_619, 0.999_048), // −5° about z
                offset: Vec3::new(0.1, 0.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            180.0,
            true,
        ),
        // Added in stop 30 before the filled eyes' corner cue was first run, and only measured.
        (
            Variant {
                name: "m7-mask-narrow-eyes-m",
                settings: &["eye_width=27.5", "mouth_width=47", "lower_lip_height=12"],
                cell_mm: 1.6,
                units: "m",
                turn: Quat::from_xyzw(0.0, 0.104_528, 0.0, 0.994_522), // 12° about y
                offset: Vec3::new(0.02, 1.5, -0.01),
                eyes: false,
                body_vertices: 0,
            },
            220.0,
            true,
        ),
        (
            Variant {
                name: "m8-mask-wide-eyes-mm",
                settings: &[
                    "eye_width=32",
                    "pupil_distance=66",
                    "lips_to_chin=42",
                    "upper_lip_height=8",
                ],
                cell_mm: 2.0,
                units: "mm",
                turn: Quat::from_xyzw(-0.034_899, 0.0, 0.0, 0.999_391), // −4° about x
                offset: Vec3::new(-4.0, 12.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            140.0,
            true,
        ),
        // Added in stop 30 as held out (0.057 / 0.106 and 0.049 / 0.086 ENS0); the fill's upper edge (where it meets
        // the upper lip) was then written on them, and on m2.
        (
            Variant {
                name: "m9-mask-wide-open-cm",
                settings: &["mouth_width=55", "lower_lip_height=10", "lips_to_chin=50"],
                cell_mm: 1.7,
                units: "cm",
                turn: Quat::from_xyzw(0.0, -0.069_756, 0.0, 0.997_564), // −8° about y
                offset: Vec3::new(-1.0, 0.5, 2.0),
                eyes: false,
                body_vertices: 0,
            },
            280.0,
            false,
        ),
        (
            Variant {
                name: "m10-mask-small-mouth-mm",
                settings: &["mouth_width=45", "upper_lip_height=10", "nose_protrusion=20"],
                cell_mm: 1.5,
                units: "mm",
                turn: Quat::from_xyzw(0.0, 0.0, 0.034_899, 0.999_391), // 4° about z
                offset: Vec3::new(0.0, -20.0, 5.0),
                eyes: false,
                body_vertices: 0,
            },
            190.0,
            true,
        ),
        // Added in stop 30 before the fill's upper edge was first run, and only measured.
        (
            Variant {
                name: "m11-mask-thin-lips-dm",
                settings: &[
                    "mouth_width=50",
                    "upper_lip_height=7.5",
                    "lower_lip_height=9",
                    "lips_to_chin=46",
                ],
                cell_mm: 1.6,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.052_336, 0.0, 0.998_630), // 6° about y
                offset: Vec3::new(0.0, 0.0, 0.3),
                eyes: false,
                body_vertices: 0,
            },
            240.0,
            false,
        ),
        (
            Variant {
                name: "m12-mask-full-lips-mm",
                settings: &["mouth_width=53", "upper_lip_height=12", "lower_lip_height=13"],
                cell_mm: 1.8,
                units: "mm",
                turn: Quat::from_xyzw(-0.026_177, 0.0, 0.0, 0.999_657), // −3° about x
                offset: Vec3::new(3.0, 0.0, -4.0),
                eyes: false,
                body_vertices: 0,
            },
            160.0,
            true,
        ),
        // Added in stop 30 after the fill's upper edge was written, and only measured.
        (
            Variant {
                name: "m13-mask-open-narrow-mouth-cm",
                settings: &["mouth_width=47", "lips_to_chin=48", "nose_protrusion=22"],
                cell_mm: 1.7,
                units: "cm",
                turn: Quat::from_xyzw(0.0, 0.121_869, 0.0, 0.992_546), // 14° about y
                offset: Vec3::new(2.0, -1.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            250.0,
            false,
        ),
        (
            Variant {
                name: "m14-mask-open-wide-mouth-m",
                settings: &["mouth_width=56", "upper_lip_height=9", "eye_width=30"],
                cell_mm: 1.9,
                units: "m",
                turn: Quat::from_xyzw(0.0, 0.0, -0.026_177, 0.999_657), // −3° about z
                offset: Vec3::new(0.0, 1.6, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            230.0,
            true,
        ),
        // Added in stop 31 before the fill's rim (the corners where the upper lip's edge runs out) was written, and
        // only measured.
        (
            Variant {
                name: "m15-mask-open-wide-cm",
                settings: &["mouth_width=57", "lower_lip_height=11", "lips_to_chin=49"],
                cell_mm: 1.7,
                units: "cm",
                turn: Quat::from_xyzw(0.0, -0.104_528, 0.0, 0.994_522), // −12° about y
                offset: Vec3::new(1.0, 0.0, -2.0),
                eyes: false,
                body_vertices: 0,
            },
            270.0,
            false,
        ),
        (
            Variant {
                name: "m16-mask-open-narrow-full-lips-mm",
                settings: &["mouth_width=48", "upper_lip_height=11.5", "lower_lip_height=12"],
                cell_mm: 1.6,
                units: "mm",
                turn: Quat::from_xyzw(0.034_899, 0.0, 0.0, 0.999_391), // 4° about x
                offset: Vec3::new(-6.0, 10.0, 3.0),
                eyes: false,
                body_vertices: 0,
            },
            250.0,
            true,
        ),
        (
            Variant {
                name: "m17-mask-open-thin-lips-dm",
                settings: &["mouth_width=51", "upper_lip_height=8", "lower_lip_height=9.5"],
                cell_mm: 1.8,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.0, 0.043_619, 0.999_048), // 5° about z
                offset: Vec3::new(0.0, 0.2, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            240.0,
            true,
        ),
        // Added in stop 31 after the fill's rim was first run, before m15 (which it missed) was looked at; only
        // measured.
        (
            Variant {
                name: "m18-mask-open-wide-full-lips-mm",
                settings: &["mouth_width=58", "upper_lip_height=11", "lips_to_chin=50"],
                cell_mm: 1.7,
                units: "mm",
                turn: Quat::from_xyzw(0.0, 0.078_459, 0.0, 0.996_917), // 9° about y
                offset: Vec3::new(2.0, -5.0, 8.0),
                eyes: false,
                body_vertices: 0,
            },
            265.0,
            false,
        ),
        (
            Variant {
                name: "m19-mask-open-small-mouth-m",
                settings: &["mouth_width=46", "lower_lip_height=10.5", "nose_protrusion=21"],
                cell_mm: 1.5,
                units: "m",
                turn: Quat::from_xyzw(-0.043_619, 0.0, 0.0, 0.999_048), // −5° about x
                offset: Vec3::new(0.0, 1.7, 0.1),
                eyes: false,
                body_vertices: 0,
            },
            255.0,
            true,
        ),
        // Added in stop 31 after m18 (which the fill rim missed) was looked at, before the fold past the lips' side
        // was written; only measured.
        (
            Variant {
                name: "m20-mask-open-full-lips-cm",
                settings: &["mouth_width=54", "upper_lip_height=11.5", "lower_lip_height=12.5"],
                cell_mm: 1.6,
                units: "cm",
                turn: Quat::from_xyzw(0.0, -0.061_049, 0.0, 0.998_135), // −7° about y
                offset: Vec3::new(0.5, 1.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            250.0,
            false,
        ),
        (
            Variant {
                name: "m21-mask-open-wide-dm",
                settings: &["mouth_width=57", "upper_lip_height=10.5", "lower_lip_height=9.5"],
                cell_mm: 1.8,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.0, -0.052_336, 0.998_630), // −6° about z
                offset: Vec3::new(0.1, 0.0, -0.1),
                eyes: false,
                body_vertices: 0,
            },
            275.0,
            true,
        ),
        // Added in stop 31 after the upper lip's border was written, before m20 and m21 were looked at; only
        // measured.
        (
            Variant {
                name: "m22-mask-open-full-upper-lip-mm",
                settings: &[
                    "mouth_width=53",
                    "upper_lip_height=11",
                    "lower_lip_height=10",
                    "lips_to_chin=48",
                ],
                cell_mm: 1.7,
                units: "mm",
                turn: Quat::from_xyzw(0.0, 0.113_203, 0.0, 0.993_572), // 13° about y
                offset: Vec3::new(-3.0, 4.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            245.0,
            true,
        ),
        (
            Variant {
                name: "m23-mask-open-cm",
                settings: &["mouth_width=55", "upper_lip_height=10", "eye_width=29"],
                cell_mm: 1.9,
                units: "cm",
                turn: Quat::from_xyzw(0.030_538, 0.0, 0.0, 0.999_534), // 3.5° about x
                offset: Vec3::new(0.0, -1.5, 0.5),
                eyes: false,
                body_vertices: 0,
            },
            260.0,
            false,
        ),
        // Added in stop 31 before a short fill was told by its straight run below the cleft against the one above
        // it; only measured.
        (
            Variant {
                name: "m24-mask-ajar-full-lips-cm",
                settings: &["mouth_width=51", "upper_lip_height=12", "lower_lip_height=12.5"],
                cell_mm: 1.7,
                units: "cm",
                turn: Quat::from_xyzw(0.0, 0.095_846, 0.0, 0.995_396), // 11° about y
                offset: Vec3::new(0.0, 3.0, -1.0),
                eyes: false,
                body_vertices: 0,
            },
            160.0,
            false,
        ),
        (
            Variant {
                name: "m25-mask-ajar-dm",
                settings: &["mouth_width=50", "lower_lip_height=10", "lips_to_chin=46"],
                cell_mm: 1.6,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.0, 0.034_899, 0.999_391), // 4° about z
                offset: Vec3::new(0.0, 0.1, 0.05),
                eyes: false,
                body_vertices: 0,
            },
            180.0,
            true,
        ),
        // Added in stop 31 after the short fill's threshold was set (twice as long below the cleft as above it; m24
        // and m25, at 2.4 and 2.6, were looked at for it); only measured.
        (
            Variant {
                name: "m26-mask-ajar-wide-mm",
                settings: &["mouth_width=54", "upper_lip_height=9.5", "lips_to_chin=49"],
                cell_mm: 1.8,
                units: "mm",
                turn: Quat::from_xyzw(0.0, -0.087_156, 0.0, 0.996_195), // −10° about y
                offset: Vec3::new(4.0, 0.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            170.0,
            true,
        ),
        (
            Variant {
                name: "m27-mask-ajar-narrow-m",
                settings: &["mouth_width=47", "upper_lip_height=10.5", "lower_lip_height=11"],
                cell_mm: 1.7,
                units: "m",
                turn: Quat::from_xyzw(0.026_177, 0.0, 0.0, 0.999_657), // 3° about x
                offset: Vec3::new(0.0, 1.55, 0.02),
                eyes: false,
                body_vertices: 0,
            },
            150.0,
            false,
        ),
        // Added in stop 32 before any change of that stop; only measured.
        (
            Variant {
                name: "m28-mask-open-filled-eyes-mm",
                settings: &["mouth_width=52", "lower_lip_height=11"],
                cell_mm: 1.7,
                units: "mm",
                turn: Quat::from_xyzw(0.0, 0.052_336, 0.0, 0.998_630), // 6° about y
                offset: Vec3::new(1.0, -4.0, 2.0),
                eyes: false,
                body_vertices: 0,
            },
            230.0,
            true,
        ),
        (
            Variant {
                name: "m29-mask-open-wide-thin-lips-cm",
                settings: &["mouth_width=56", "upper_lip_height=8.5"],
                cell_mm: 1.8,
                units: "cm",
                turn: Quat::from_xyzw(-0.034_899, 0.0, 0.0, 0.999_391), // −4° about x
                offset: Vec3::new(0.0, 2.0, -0.5),
                eyes: false,
                body_vertices: 0,
            },
            260.0,
            false,
        ),
        (
            Variant {
                name: "m30-mask-ajar-dm",
                settings: &["mouth_width=49", "nose_protrusion=22"],
                cell_mm: 1.6,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.0, 0.069_756, 0.997_564), // 8° about z
                offset: Vec3::new(0.05, 0.1, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            170.0,
            false,
        ),
        // Added in stop 34 before any change to the lips' side past the fill rim (m18's corners), and only
        // measured: wide mouths with full lips, open, ajar and with a full lower lip.
        (
            Variant {
                name: "w5-mask-open-wide-full-lips-cm",
                settings: &["mouth_width=59", "upper_lip_height=11.5", "lower_lip_height=11"],
                cell_mm: 1.7,
                units: "cm",
                turn: Quat::from_xyzw(0.0, -0.104_528, 0.0, 0.994_522), // −12° about y
                offset: Vec3::new(1.0, -3.0, 2.0),
                eyes: false,
                body_vertices: 0,
            },
            270.0,
            false,
        ),
        (
            Variant {
                name: "w6-mask-open-wide-full-upper-lip-m",
                settings: &["mouth_width=57", "upper_lip_height=12", "lips_to_chin=48"],
                cell_mm: 1.6,
                units: "m",
                turn: Quat::from_xyzw(0.0, 0.0, 0.087_156, 0.996_195), // 10° about z
                offset: Vec3::new(0.0, 1.6, 0.05),
                eyes: false,
                body_vertices: 0,
            },
            260.0,
            false,
        ),
        (
            Variant {
                name: "w7-mask-ajar-wide-full-lips-mm",
                settings: &["mouth_width=58", "upper_lip_height=10.5", "lower_lip_height=12"],
                cell_mm: 1.8,
                units: "mm",
                turn: Quat::from_xyzw(0.052_336, 0.0, 0.0, 0.998_630), // 6° about x
                offset: Vec3::new(-3.0, 12.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            200.0,
            false,
        ),
        (
            Variant {
                name: "w8-mask-open-wide-full-lips-filled-eyes-dm",
                settings: &[
                    "mouth_width=60",
                    "upper_lip_height=11",
                    "lower_lip_height=11.5",
                    "lips_to_chin=49",
                ],
                cell_mm: 1.7,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.130_526, 0.0, 0.991_445), // 15° about y
                offset: Vec3::new(0.1, 0.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            275.0,
            true,
        ),
        // Added in stop 34 after w5–w8 were looked at, before the rule for the lips' side was written; only
        // measured.
        (
            Variant {
                name: "w10-mask-open-wide-full-lower-lip-mm",
                settings: &["mouth_width=57.5", "upper_lip_height=10", "lower_lip_height=13"],
                cell_mm: 1.6,
                units: "mm",
                turn: Quat::from_xyzw(0.0, 0.0, -0.087_156, 0.996_195), // −10° about z
                offset: Vec3::new(0.0, -20.0, 5.0),
                eyes: false,
                body_vertices: 0,
            },
            265.0,
            false,
        ),
        (
            Variant {
                name: "w11-mask-ajar-wide-full-lips-cm",
                settings: &[
                    "mouth_width=59.5",
                    "upper_lip_height=11",
                    "lower_lip_height=11",
                    "nose_protrusion=21",
                ],
                cell_mm: 1.8,
                units: "cm",
                turn: Quat::from_xyzw(-0.043_513, 0.069_690, 0.003_043, 0.996_615), // 8° about y after −5° about x
                offset: Vec3::new(-1.0, 2.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            210.0,
            false,
        ),
        (
            Variant {
                name: "w12-mask-open-full-lips-m",
                settings: &["mouth_width=55.5", "upper_lip_height=11.5", "lower_lip_height=12"],
                cell_mm: 1.7,
                units: "m",
                turn: Quat::from_xyzw(0.0, -0.078_459, 0.0, 0.996_917), // −9° about y
                offset: Vec3::new(0.03, 1.55, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            255.0,
            false,
        ),
        // Added in stop 34 after the rule for the lips' fold was written (on m18, w5–w8, w10–w12 and w9); only
        // measured.
        (
            Variant {
                name: "w13-mask-ajar-full-lips-dm",
                settings: &["mouth_width=56", "upper_lip_height=11", "lower_lip_height=12.5"],
                cell_mm: 1.7,
                units: "dm",
                turn: Quat::from_xyzw(0.0, 0.0, 0.104_528, 0.994_522), // 12° about z
                offset: Vec3::new(0.0, 0.2, 0.1),
                eyes: false,
                body_vertices: 0,
            },
            205.0,
            false,
        ),
        (
            Variant {
                name: "w14-mask-open-wide-full-lips-filled-eyes-cm",
                settings: &[
                    "mouth_width=58.5",
                    "upper_lip_height=12",
                    "lower_lip_height=11.5",
                    "lips_to_chin=47",
                ],
                cell_mm: 1.6,
                units: "cm",
                turn: Quat::from_xyzw(0.0, -0.139_173, 0.0, 0.990_268), // −16° about y
                offset: Vec3::new(-3.0, 150.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            270.0,
            true,
        ),
        // Added in stop 35 after the confidences' calibration tables were written, and only measured.
        (
            Variant {
                name: "m32-mask-open-broad-face-cm",
                settings: &["head_breadth=150", "cheekbone_width=140", "mouth_width=53"],
                cell_mm: 1.7,
                units: "cm",
                turn: Quat::from_xyzw(0.0, 0.104_528, 0.0, 0.994_522), // 12° about y
                offset: Vec3::new(1.0, 3.0, 0.0),
                eyes: false,
                body_vertices: 0,
            },
            250.0,
            false,
        ),
        (
            Variant {
                name: "m34-mask-ajar-long-nose-filled-eyes-mm",
                settings: &["nose_protrusion=23", "lips_to_chin=50", "eye_to_nose_base=50"],
                cell_mm: 2.0,
                units: "mm",
                turn: Quat::from_xyzw(-0.069_756, 0.0, 0.0, 0.997_564), // −8° about x
                offset: Vec3::new(0.0, -20.0, 5.0),
                eyes: false,
                body_vertices: 0,
            },
            150.0,
            true,
        ),
        // Added in stop 36 before the Cupid's bow's truth and template points were changed, and only measured.
        (
            Variant {
                name: "m36-mask-open-wide-mouth-full-lips-m",
                settings: &["mouth_width=57", "upper_lip_height=10.5", "lower_lip_height=12"],
                cell_mm: 1.8,
                units: "m",
                turn: Quat::from_xyzw(0.0, 0.0, -0.061_049, 0.998_135), // −7° about z
                offset: Vec3::new(0.0, 1.7, 0.02),
                eyes: false,
                body_vertices: 0,
            },
            240.0,
            false,
        ),
        // Chosen in stop 36 before the slit's border cue was written, and first run after it landed: only measured.
        (
            Variant {
                name: "m38-mask-ajar-full-upper-lip-cm",
                settings: &["upper_lip_height=11", "mouth_width=51"],
                cell_mm: 1.8,
                units: "cm",
                turn: Quat::from_xyzw(0.0, 0.0, 0.069_756, 0.997_564), // 8° about z
                offset: Vec3::new(-1.0, 4.0, 0.5),
                eyes: false,
                body_vertices: 0,
            },
            170.0,
            false,
        ),
    ];
    // Met since stop 34: m18 (held out, stop 31: a wide mouth with full lips) 0.030 / 0.163 at 8.4, and w5–w8,
    // w10–w12 made for it (0.026–0.031 / 0.127–0.170): their outer corners lie deep in the fold where the full
    // lips' steep side meets the cheek, 6–7 mm behind the lips' front rounding off, which was taken for them; the
    // fill rim now follows the side down into the fold ("lip fold", held firmly).
    // Met since stop 32: m20 (0.045 / 0.075), m21 (0.039 / 0.072) and m23 (0.034 / 0.077), with m29 (0.034 / 0.071,
    // made in stop 32 before any change): their contours' midpoints were kept at the template's share of the way
    // to the corners (0.43, its loop's vertex nearest the midpoint) and are now put halfway, as ISO/IEC 14496-2
    // defines them; the truth is the standard's point on the generated contour, not the generator's nearest vertex
    // (0.43 of the way on narrower mouths, 0.51 on mouths 54 mm wide and wider).
    // Met since stop 31: m2 0.085, m9 0.089 and m14 0.090 before the fill rim (the corners where the upper lip's
    // edge runs out, and the lips' side past it: their corners, which the generator leaves at the upper lip's
    // height, were put between the lips, and the wide mouths' width was the template's); m15 0.115 (its fill's
    // straight run stopped at the lower lip's foremost point, 0.0800 ENS0 long, a hair short of a fill: it now runs
    // on until the profile bends); m12 0.104 (its fill, fanned to a point, was not told from lips pressed together:
    // a short fill now is, where its straight run below the cleft is twice the one above it — m3, m6, m8 and m12
    // were looked at for that rule, m24 and m25 for its threshold, m26 and m27 made after it). m7 (0.152 at first:
    // a chin no farther forward than its fold gave the profile no landmarks at all) since stop 30.
    const MISSED: &[(&str, f32, f32)] = &[];
    let mut failed = Vec::new();
    for (v, open_jaw, filled_eyes) in MASKS {
        let mut head = support::variant_head_with(v, Some(*open_jaw), *filled_eyes);
        head.truth
            .retain(|k, _| !NOT_TRUE_ON_VARIANTS.contains(&k.to_string().as_str()));
        let id = |s: &str| s.parse::<FeaturePointId>().unwrap();
        let gap = (head.truth[&id("2.2")] - head.truth[&id("2.3")]).length() / head.ens0;
        head.name = format!("[held out] {} (lips {gap:.2} ENS0 apart)", head.name);
        let file = head.file.clone();
        let (median, max) = measure(head);
        let imported = import_head(&file, &ImportOptions::default()).unwrap();
        assert_eq!(imported.mouth, hypoface_import::Mouth::Cut, "{}", v.name);
        if *filled_eyes {
            for lid in ["3.1", "3.2", "3.3", "3.4"] {
                assert!(
                    imported
                        .cues
                        .get(&id(lid))
                        .is_some_and(|c| c.iter().any(|c| c == "filled eye margin")),
                    "{}: {lid} {:?}",
                    v.name,
                    imported.cues.get(&id(lid))
                );
            }
        }
        let (median_bound, max_bound) = MISSED
            .iter()
            .find(|m| m.0 == v.name)
            .map_or((0.03, 0.08), |m| (m.1, m.2));
        if !(median <= median_bound && max <= max_bound) {
            failed.push(format!("{}: median {median:.3}, max {max:.3} ENS0", v.name));
        }
    }
    calibrate(Some("masks"));
    assert!(failed.is_empty(), "{failed:?}");
}

/// MediaPipe's canonical face: a real third-party mask (filled mouth open by 5.5 mm at rest, mouth corners folded
/// 12 mm deep, filled eyes, the mesh ending at the chin). The targets (median ≤ 0.03, max ≤ 0.08 ENS0) are met on it
/// since stop 30's nose tip and chin edge (0.141 / 0.248 until stop 27's midline profile, 0.111 / 0.223 until stop
/// 28's membrane, corner pits and filled eyes' inner corners, 0.056 / 0.108 until stop 29's lid creases, lower lip
/// contour and firm landmarks, 0.032 / 0.071 until stop 30, 0.030 / 0.071 until stop 32's contour midpoints halfway to the corners: 0.025 /
/// 0.061).
#[test]
fn feature_points_on_mediapipes_canonical_face() {
    let head = mediapipe_face();
    let file = head.file.clone();
    let (median, max) = measure(head);
    calibrate(None);
    assert!(median <= 0.03 && max <= 0.08, "median {median:.3}, max {max:.3} ENS0");
    // Its filled mouth is cut open at the profile's cleft, its lip edges met on the lip line, and the mouth parts it
    // lacks are added; its eyes are filled (the surface runs between the lids), so no eyeballs are put behind them.
    let imported = import_head(&file, &ImportOptions::default()).unwrap();
    // Its fit (1.2 mm) is looser than any calibration head's: the import says its confidences are likely too high.
    assert!(!imported.confidence_calibrated());
    assert_eq!(imported.mouth, hypoface_import::Mouth::Cut);
    assert!(!imported.added.iter().any(|a| a == "eyes"), "{:?}", imported.added);
    // What placed its points: the fold's pits its mouth corners, the membrane's end (the midline profile) its lower
    // inner lip and its lower outer contour, its filled eyes' pits their inner corners and the creases where the
    // fill meets the lids their lids.
    for (point, cue) in [
        ("2.4", "fold pit"),
        ("2.5", "fold pit"),
        ("2.3", "midline profile"),
        ("8.2", "midline profile"),
        ("9.3", "midline profile"),
        ("2.1", "chin edge"),
        ("3.8", "filled eye pit"),
        ("3.11", "filled eye pit"),
        ("3.1", "filled eye margin"),
        ("3.2", "filled eye margin"),
        ("3.3", "filled eye margin"),
        ("3.4", "filled eye margin"),
    ] {
        let id: FeaturePointId = point.parse().unwrap();
        assert!(
            imported.cues.get(&id).is_some_and(|c| c.iter().any(|c| c == cue)),
            "{point}: {cue} in {:?}",
            imported.cues.get(&id)
        );
    }
    for want in ["teeth", "no eyes", "lip edges met at rest"] {
        assert!(
            imported.added.iter().any(|a| a.starts_with(want)),
            "{want} in {:?}",
            imported.added
        );
    }
}

/// The default head as hypoface itself exports it (`assets/head.glb`: glTF, metres, ten primitives — skin, lid tucks,
/// mouth bag, teeth, tongue, both eyes in one mesh): its own parts are recognised and its points found again against
/// `assets/head.json`.
#[test]
fn the_default_heads_own_glb_imports_with_its_parts() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root.join("assets/head.json")).unwrap()).unwrap();
    let truth: BTreeMap<FeaturePointId, Vec3> = json["feature_points"]
        .as_object()
        .unwrap()
        .iter()
        .map(|(k, v)| {
            let p = &v["position"];
            let f = |i: usize| p[i].as_f64().unwrap() as f32 / 1000.0;
            (k.parse().unwrap(), Vec3::new(f(0), f(1), f(2)))
        })
        .collect();
    // The lip contours' midpoints and the Cupid's bow's peaks where the standard has them on the generated loops,
    // as on the other generated heads (the head's own points are loop vertices).
    let generated = hypoface_head_gen::generate(&hypoface_head_gen::HeadParams::default()).unwrap();
    let mut truth = truth;
    for (id, p) in hypoface_import::test_heads::points_between_vertices(&generated, &generated.mesh.positions) {
        truth.insert(id, p / 1000.0);
    }
    let id = |s: &str| s.parse::<FeaturePointId>().unwrap();
    let ens0 = ((truth[&id("3.5")] + truth[&id("3.6")]) * 0.5 - truth[&id("9.15")])
        .y
        .abs();
    let imported = import_head(&root.join("assets/head.glb"), &ImportOptions::default()).unwrap();
    assert_eq!(format!("{:?}", imported.units), "M");
    // Nothing is added to it (its lip edges are only brought onto the lip line at rest).
    assert!(
        imported.added.iter().all(|a| a.starts_with("lip edges met at rest")),
        "{:?}",
        imported.added
    );
    let roles: Vec<String> = imported
        .meshes
        .iter()
        .map(|m| format!("{}:{:?}", m.name, m.role))
        .collect();
    for want in [
        "tongue:Mouth",
        "teeth.0:Mouth",
        "teeth.1:Mouth",
        "eyes.0:Eyes",
        "skin.2:Skin",
    ] {
        assert!(roles.contains(&want.to_string()), "{want} in {roles:?}");
    }
    let head = TestHead {
        name: "assets/head.glb".into(),
        file: root.join("assets/head.glb"),
        truth,
        ens0,
        units: "m",
    };
    // Its slit placed the mouth's corners and its eye openings the eye corners; the nose tip only the fit.
    for (point, cue) in [
        ("2.4", "mouth slit"),
        ("2.5", "mouth slit"),
        ("3.7", "eye opening"),
        ("3.8", "eye opening"),
    ] {
        let id: FeaturePointId = point.parse().unwrap();
        assert_eq!(imported.cues.get(&id), Some(&vec![cue.to_string()]), "{point}");
    }
    assert!(!imported.cues.contains_key(&id("9.3")));
    let found = imported.feature_points_in_file();
    let (median, max, worst, _) = errors(&head, &found);
    println!("assets/head.glb: median {median:.3} ENS0, max {max:.3} at {worst}");
    record_placed(&head, &imported, &found);
    calibrate(None);
    assert!(
        median <= 0.03 && max <= 0.08,
        "median {median:.3}, max {max:.3} at {worst}"
    );
}

/// Generated heads of other proportions exported as hypoface exports its own (`write_glb`: metres, the skin's eye
/// openings and mouth slit as boundary loops, lid tucks, bag, teeth and eyes as their own primitives), not re-meshed:
/// the openings' corners and lids are landmarks of the second fit. Added in stop 27 before the eye openings were
/// used, and only measured.
#[test]
fn feature_points_on_glb_heads_of_other_proportions() {
    let cases: &[(&str, &[&str])] = &[
        ("g1-narrow-eyes", &["eye_width=26", "pupil_distance=66"]),
        (
            "g2-wide-eyes-wide-mouth",
            &["eye_width=33", "mouth_width=56", "pupil_distance=61"],
        ),
    ];
    let dir = support::cache_dir().join("glb-variants");
    std::fs::create_dir_all(&dir).unwrap();
    let mut failed = Vec::new();
    for (name, settings) in cases {
        let settings: Vec<String> = settings.iter().map(|s| s.to_string()).collect();
        let params = hypoface_head_gen::HeadParams::default()
            .with_settings(&settings)
            .unwrap();
        let head = hypoface_head_gen::generate(&params).unwrap();
        let path = dir.join(format!("{name}.glb"));
        std::fs::write(&path, hypoface_head_gen::write_glb(&head, &head.normals().unwrap())).unwrap();
        // The lip contours' midpoints and the Cupid's bow's peaks where the standard has them (as on the other
        // generated heads; since stop 36, before it the loop vertices nearest them).
        let truth: BTreeMap<FeaturePointId, Vec3> = head
            .feature_points
            .iter()
            .map(|(k, v)| (*k, v.position))
            .chain(hypoface_import::test_heads::points_between_vertices(
                &head,
                &head.mesh.positions,
            ))
            .map(|(k, p)| (k, p * hypoface_head_gen::METRES_PER_MM))
            .collect();
        let id = |s: &str| s.parse::<FeaturePointId>().unwrap();
        let ens0 = ((truth[&id("3.5")] + truth[&id("3.6")]) * 0.5 - truth[&id("9.15")])
            .y
            .abs();
        let mut t = TestHead {
            name: name.to_string(),
            file: path,
            truth,
            ens0,
            units: "m",
        };
        t.truth
            .retain(|k, _| !NOT_TRUE_ON_VARIANTS.contains(&k.to_string().as_str()));
        print!("[held out] ");
        let (median, max) = measure(t);
        if !(median <= 0.03 && max <= 0.08) {
            failed.push(format!("{name}: median {median:.3}, max {max:.3} ENS0"));
        }
    }
    calibrate(Some("proportions"));
    assert!(failed.is_empty(), "{failed:?}");
}
