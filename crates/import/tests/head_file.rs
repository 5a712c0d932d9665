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
    assert!(!imported.cues.is_empty(), "the mesh's own cues placed some points");
    assert_eq!(back.cues, imported.cues);
    for (k, p) in &imported.feature_points {
        assert!((back.feature_points[k] - *p).length() < 1e-3, "{k}");
    }
    for (a, b) in back.positions.iter().zip(&imported.positions) {
        assert!((*a - *b).length() < 1e-3);
    }
    assert!(back.edited.is_empty());

    // A point corrected by hand: a ray from in front of the nose tip finds the surface; the point moved there is the
    // user's (confidence 1, listed as edited) and survives the save.
    let mut edited = back.clone();
    let tip: hypoface_core::FeaturePointId = "9.3".parse().unwrap();
    let above = edited.feature_points[&tip] + Vec3::new(0.0, 5.0, 0.0);
    let hit = edited.ray_hit(above + Vec3::Z * 200.0, Vec3::NEG_Z).unwrap();
    assert!((hit.x - above.x).abs() < 1e-3 && (hit.y - above.y).abs() < 1e-3);
    assert!(
        hit.z < edited.feature_points[&tip].z + 1.0,
        "the bridge above the tip is not in front of it: {hit}"
    );
    assert!(
        edited.ray_hit(above + Vec3::Z * 200.0, Vec3::Z).is_none(),
        "looking away from the head"
    );
    let before = edited.points();
    edited.set_point(tip, hit).unwrap();
    // Undone: the points, their confidence, cues and edited list as they were, and the edit kept for a redo.
    let mut undone = edited.clone();
    let redo = undone.restore_points(before.clone());
    assert_eq!(undone.points(), before);
    assert_eq!(undone.feature_points, back.feature_points);
    assert_eq!(
        (undone.confidence.clone(), undone.cues.clone()),
        (back.confidence.clone(), back.cues.clone())
    );
    assert!(undone.edited.is_empty());
    undone.restore_points(redo);
    assert_eq!(undone.points(), edited.points());
    assert!(edited.set_point(tip, Vec3::NAN).is_err());
    let absent = (2..=11u8)
        .flat_map(|g| (1..=15u8).filter_map(move |i| hypoface_core::FeaturePointId::new(g, i).ok()))
        .find(|id| !edited.feature_points.contains_key(id))
        .unwrap();
    assert!(
        edited.set_point(absent, hit).is_err(),
        "{absent}: a point the head does not have"
    );
    edited.write_dir(&dir).unwrap();
    let again = ImportedHead::read_dir(&dir).unwrap();
    assert_eq!(again.edited, vec![tip]);
    assert_eq!(again.confidence[&tip], 1.0);
    assert_eq!(again.cues[&tip], vec!["edited".to_string()]);
    assert!((again.feature_points[&tip] - hit).length() < 1e-3);
    assert!((again.found_points[&tip] - hit).length() < 1e-2);
    imported.write_dir(&dir).unwrap();
    assert!(dir.join("head.glb").exists() && !dir.join("head.obj").exists());
    for (a, b) in back.colors.iter().zip(&imported.colors) {
        assert_eq!(a, b);
    }
    // A truncated head.glb.
    let glb = dir.join("head.glb");
    let bytes = std::fs::read(&glb).unwrap();
    std::fs::write(&glb, &bytes[..bytes.len() / 2]).unwrap();
    let e = ImportedHead::read_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("head.glb") && e.contains("truncated"), "{e}");
    std::fs::write(&glb, &bytes).unwrap();

    // A head saved before head.glb (head.obj, millimetres, a group per mesh) still reads.
    let mut text = String::new();
    for p in &imported.positions {
        text += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    let mut current = u32::MAX;
    for t in &imported.triangles {
        let m = imported.mesh_of_vertex[t[0] as usize];
        if m != current {
            current = m;
            text += &format!("g {}\n", imported.meshes[m as usize].name);
        }
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    let obj = dir.join("head.obj");
    std::fs::write(&obj, &text).unwrap();
    let json = dir.join("head.json");
    let j = std::fs::read_to_string(&json).unwrap();
    std::fs::write(&json, j.replace("\"mesh\": \"head.glb\"", "\"mesh\": \"head.obj\"")).unwrap();
    let old = ImportedHead::read_dir(&dir).unwrap();
    assert_eq!(old.triangles, imported.triangles);
    assert_eq!(old.positions.len(), imported.positions.len());
    // A face that points past the vertices.
    std::fs::write(&obj, format!("{text}f 1 2 99999999\n")).unwrap();
    let e = ImportedHead::read_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("head.obj: line"), "{e}");
    std::fs::write(&obj, text).unwrap();
    // A part label that does not exist.
    let j = std::fs::read_to_string(&json).unwrap();
    std::fs::write(&json, j.replacen("\"parts\": [\n    0", "\"parts\": [\n    77", 1)).unwrap();
    let e = ImportedHead::read_dir(&dir).unwrap_err().to_string();
    assert!(e.contains("77 is not a part label"), "{e}");
}
