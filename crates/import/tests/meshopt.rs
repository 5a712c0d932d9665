//! `EXT_meshopt_compression` as a real encoder writes it: a test head packed by gltfpack (meshoptimizer's own tool)
//! with its attribute and triangle codecs, integer, normalized and floating-point (exponential filter) positions,
//! decodes to the same mesh and imports as well as the uncompressed file.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use glam::{Quat, Vec3};
use hypoface_import::{ImportOptions, Scene, import_head};
use support::{Variant, errors, gltfpack, variant_head};

// Held out: built for this test, after the importer's tuning.
const PACKED: Variant = Variant {
    name: "p1-packed",
    settings: &["mouth_width=49", "lips_to_chin=46"],
    cell_mm: 1.8,
    units: "cm",
    turn: Quat::from_xyzw(0.0, 0.0998, 0.0, 0.995),
    offset: Vec3::new(3.0, 158.0, -2.0),
    eyes: true,
    body_vertices: 0,
};

fn bounds(scene: &Scene) -> (Vec3, Vec3, Vec3, usize) {
    let all: Vec<Vec3> = scene.meshes.iter().flat_map(|m| m.positions.iter().copied()).collect();
    let lo = all.iter().fold(Vec3::INFINITY, |a, p| a.min(*p));
    let hi = all.iter().fold(Vec3::NEG_INFINITY, |a, p| a.max(*p));
    let mean = all.iter().sum::<Vec3>() / all.len() as f32;
    (lo, hi, mean, scene.triangle_count())
}

#[test]
fn gltfpack_output_decodes_to_the_same_head() {
    let head = variant_head(&PACKED);
    let source = Scene::read(&head.file).unwrap();
    let (lo, hi, mean, triangles) = bounds(&source);
    let plain = import_head(&head.file, &ImportOptions::default()).unwrap();
    let (median0, max0, _, _) = errors(&head, &plain.feature_points_in_file());
    println!("uncompressed OBJ: median {median0:.3} ENS0, max {max0:.3}");
    for (name, args) in [
        ("c", &["-c"][..]),
        ("cc", &["-cc"][..]),
        ("cc-normalized", &["-cc", "-vpn"][..]),
        ("cc-float-exponential", &["-cc", "-vpf"][..]),
        ("cc-unquantized", &["-cc", "-noq"][..]),
    ] {
        let packed = support::cache_dir().join(format!("p1-{name}.glb"));
        gltfpack(&head.file, &packed, args);
        let bytes = std::fs::read(&packed).unwrap();
        assert!(
            String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]).contains("EXT_meshopt_compression"),
            "{name}: gltfpack did not compress"
        );
        let scene = Scene::read(&packed).unwrap();
        let (lo2, hi2, mean2, triangles2) = bounds(&scene);
        // gltfpack keeps every triangle and quantizes positions to 14 bits (about 0.02 mm on this head): in the
        // head's extent for integers, in the coordinates' magnitude for floats (14-bit mantissas).
        let step = if name.contains("float") {
            lo.abs().max(hi.abs()).max_element() / 8192.0
        } else {
            (hi - lo).max_element() / 16383.0 * 2.0
        };
        assert_eq!(triangles2, triangles, "{name}");
        assert!(
            (lo2 - lo).abs().max_element() <= step && (hi2 - hi).abs().max_element() <= step,
            "{name}: bounds {lo2}–{hi2} against {lo}–{hi}"
        );
        assert!(
            (mean2 - mean).abs().max_element() <= step,
            "{name}: mean {mean2} against {mean}"
        );
        let imported = import_head(&packed, &ImportOptions::default()).unwrap();
        let (median, max, worst, _) = errors(&head, &imported.feature_points_in_file());
        println!("gltfpack {args:?}: median {median:.3} ENS0, max {max:.3} at {worst}");
        assert!(
            median <= 0.03 && max <= 0.08,
            "{name}: median {median:.3}, max {max:.3} at {worst}"
        );
    }
}

#[test]
fn a_damaged_meshopt_stream_is_an_error_not_a_panic() {
    let head = variant_head(&PACKED);
    for (name, args) in [("ext", &["-cc"][..]), ("khr", &["-cc", "-ce", "khr"][..])] {
        let packed = support::cache_dir().join(format!("p1-damaged-source-{name}.glb"));
        gltfpack(&head.file, &packed, args);
        let refused = support::refused_when_damaged(&std::fs::read(&packed).unwrap());
        println!("{name}: {refused} of 200 damaged files refused");
        assert!(refused > 50, "{name}: {refused}");
    }
}

/// `KHR_meshopt_compression` as gltfpack writes it (`-ce khr`: attribute streams in version 1, with their control
/// modes, 1-bit deltas and 2-byte and XOR channel deltas): the same head decodes to exactly what the same options
/// give through `EXT_meshopt_compression` (version 0), every position and triangle, and imports as well.
#[test]
fn khr_meshopt_output_decodes_to_exactly_what_ext_gives() {
    let head = variant_head(&PACKED);
    for (name, args) in [
        ("c", &["-c"][..]),
        ("cc", &["-cc"][..]),
        ("cc-normalized", &["-cc", "-vpn"][..]),
        ("cc-float-exponential", &["-cc", "-vpf"][..]),
    ] {
        let ext = support::cache_dir().join(format!("p1-{name}.glb"));
        gltfpack(&head.file, &ext, args);
        let khr = support::cache_dir().join(format!("p1-{name}-khr.glb"));
        gltfpack(&head.file, &khr, &[args, &["-ce", "khr"]].concat());
        let bytes = std::fs::read(&khr).unwrap();
        let text = String::from_utf8_lossy(&bytes[..bytes.len().min(4096)]).to_string();
        assert!(
            text.contains("\"KHR_meshopt_compression\"") && !text.contains("EXT_meshopt_compression"),
            "{name}: gltfpack did not write the KHR extension"
        );
        let (a, b) = (Scene::read(&ext).unwrap(), Scene::read(&khr).unwrap());
        assert_eq!(a.meshes.len(), b.meshes.len(), "{name}");
        for (m, n) in a.meshes.iter().zip(&b.meshes) {
            assert_eq!(m.triangles, n.triangles, "{name}: {}", m.name);
            assert!(
                m.positions
                    .iter()
                    .zip(&n.positions)
                    .all(|(p, q)| p.to_array().map(f32::to_bits) == q.to_array().map(f32::to_bits)),
                "{name}: {}: positions differ",
                m.name
            );
            assert_eq!(m.positions.len(), n.positions.len(), "{name}");
        }
        let imported = import_head(&khr, &ImportOptions::default()).unwrap();
        let (median, max, worst, _) = errors(&head, &imported.feature_points_in_file());
        println!(
            "gltfpack {args:?} -ce khr: {} bytes (EXT {}), median {median:.3} ENS0, max {max:.3} at {worst}",
            bytes.len(),
            std::fs::metadata(&ext).unwrap().len()
        );
        assert!(
            median <= 0.03 && max <= 0.08,
            "{name}: median {median:.3}, max {max:.3} at {worst}"
        );
    }
}
