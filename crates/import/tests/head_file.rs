//! `head.json` + `head.obj`: what `hypoface head import` saves reads back the same, and a damaged save is an error.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use glam::{Quat, Vec3};
use hypoface_import::{ImportOptions, ImportedHead, import_head};
use support::{Variant, variant_head};

#[test]
fn a_saved_head_reads_back_the_same_and_a_damaged_one_is_refused() {
    let head = variant_head(&Variant {
        name: "saved",
        settings: &[],
        cell_mm: 2.5,
        units: "cm",
        turn: Quat::IDENTITY,
        offset: Vec3::ZERO,
        eyes: true,
        body_vertices: 0,
    });
    let imported = import_head(&head.file, &ImportOptions::default()).unwrap();
    let dir = support::cache_dir().join("saved-head");
    let _ = std::fs::remove_dir_all(&dir);
    imported.write_dir(&dir).unwrap();
    let back = ImportedHead::read_dir(&dir).unwrap();
    assert_eq!(back.positions.len(), imported.positions.len());
    assert_eq!(back.triangles, imported.triangles);
    assert_eq!(back.parts, imported.parts);
    assert_eq!(back.rigid_groups, imported.rigid_groups);
    assert_eq!(back.mesh_of_vertex, imported.mesh_of_vertex);
    assert_eq!(back.units, imported.units);
    assert_eq!(back.mouth, imported.mouth);
    for (k, p) in &imported.feature_points {
        assert!((back.feature_points[k] - *p).length() < 1e-3, "{k}");
    }
    for (a, b) in back.positions.iter().zip(&imported.positions) {
        assert!((*a - *b).length() < 1e-3);
    }
    // A face that points past the vertices.
    let obj = dir.join("head.obj");
    let text = std::fs::read_to_string(&obj).unwrap();
    std::fs::write(&obj, format!("{text}f 1 2 99999999\n")).unwrap();
    let e = ImportedHead::read_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("head.obj: line"), "{e}");
    // A part label that does not exist.
    std::fs::write(&obj, text).unwrap();
    let json = dir.join("head.json");
    let j = std::fs::read_to_string(&json).unwrap();
    std::fs::write(&json, j.replacen("\"parts\": [\n    0", "\"parts\": [\n    77", 1)).unwrap();
    let e = ImportedHead::read_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("77 is not a part label"), "{e}");
}
