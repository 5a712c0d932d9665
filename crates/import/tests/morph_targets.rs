//! A head's own blend shapes survive the import: read from glTF, carried through the mouth cut (split vertices keep
//! their offsets; added parts get none), turned into the MPEG-4 frame, saved in head.glb and read back.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use glam::{Quat, Vec3};
use hypoface_import::test_heads::scene_glb;
use hypoface_import::{ImportOptions, ImportedHead, MeshRole, Scene, import_head};
use support::{Variant, variant_head};

const MORPHED: Variant = Variant {
    name: "m1-morphed",
    settings: &["mouth_width=52"],
    cell_mm: 2.0,
    units: "m",
    turn: Quat::from_xyzw(0.0, 0.2588, 0.0, 0.9659),
    offset: Vec3::new(0.1, 1.6, 0.0),
    eyes: true,
    body_vertices: 0,
};

/// "smile": every vertex up and out by an amount that varies smoothly over the head (file units, metres);
/// "puff": forward along the file's own z. Neither depends on the height (the file's y, the head's up): the lips'
/// edges, brought onto the lip line at rest, move in height only.
fn smile(p: Vec3) -> Vec3 {
    Vec3::new(0.002 * (p.x * 40.0).sin(), 0.003 * (p.z * 30.0).cos(), 0.0)
}
fn puff(p: Vec3) -> Vec3 {
    Vec3::new(0.0, 0.0, 0.004 * (p.x * 25.0).sin())
}

#[test]
fn morph_targets_are_kept_turned_and_saved() {
    let head = variant_head(&MORPHED);
    let scene = Scene::read(&head.file).unwrap();
    let glb = scene_glb(&scene, &[("smile", &smile), ("puff", &puff)]);
    let path = support::cache_dir().join("m1-morphed.glb");
    std::fs::write(&path, glb).unwrap();
    let imported = import_head(&path, &ImportOptions::default()).unwrap();
    let names: Vec<&str> = imported.morph_targets.iter().map(|t| t.0.as_str()).collect();
    assert_eq!(names, ["smile", "puff"]);
    let back = imported.to_mpeg4.inverse();
    let source: usize = scene.vertex_count();
    let mut checked = 0;
    for (t, f) in [(0, smile as fn(Vec3) -> Vec3), (1, puff)] {
        let offsets = &imported.morph_targets[t].1;
        assert_eq!(offsets.len(), imported.positions.len());
        for (i, p) in imported.positions.iter().enumerate() {
            let role = imported.meshes[imported.mesh_of_vertex[i] as usize].role;
            if role == MeshRole::Added {
                assert_eq!(offsets[i], Vec3::ZERO, "an added part moved by {}", names[t]);
                continue;
            }
            // The file's vertex (the cut keeps positions; the lips' edges met at rest moved in height only) and
            // its offset in the MPEG-4 frame (millimetres).
            let expected = imported.to_mpeg4.transform_vector3(f(back.transform_point3(*p)));
            assert!(
                (offsets[i] - expected).length() < 1e-3 * expected.length().max(1.0),
                "{} at vertex {i}: {} against {expected}",
                names[t],
                offsets[i]
            );
            checked += 1;
        }
    }
    // Every vertex of the file, and the copies the cut made, carry their offsets.
    assert!(checked >= 2 * source, "{checked} offsets checked for {source} vertices");
    let dir = support::cache_dir().join("m1-morphed-head");
    let _ = std::fs::remove_dir_all(&dir);
    imported.write_dir(&dir).unwrap();
    let again = ImportedHead::read_dir(&dir).unwrap();
    assert_eq!(again.morph_targets.len(), 2);
    for ((n, a), (m, b)) in again.morph_targets.iter().zip(&imported.morph_targets) {
        assert_eq!(n, m);
        for (x, y) in a.iter().zip(b) {
            assert!((*x - *y).length() < 1e-3, "{n}: {x} against {y}");
        }
    }
    let summary = imported.summary_json();
    assert_eq!(summary["morph_targets"], serde_json::json!(["smile", "puff"]));
}
