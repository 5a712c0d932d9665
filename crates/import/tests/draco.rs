//! `KHR_draco_mesh_compression` as real encoders write it: a test head compressed by Google's Draco encoder
//! (draco3dgltf through glTF Transform, the production pipeline) with EdgeBreaker and sequential connectivity and
//! two position quantizations decodes to the triangles Google's own decoder gives, and imports as the uncompressed
//! file does; hypoface's own glb keeps its parts and its mouth slit through it; damaged streams are errors.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use std::path::Path;
use std::process::Command;

use glam::{Quat, Vec3};
use hypoface_import::{ImportError, ImportOptions, Mouth, Scene, import_head};
use support::{Variant, errors, gltfpack, js_dir, variant_head};

// Held out: built for this test (stop 32), before the decoder was run on anything.
const COMPRESSED: Variant = Variant {
    name: "d1-draco",
    settings: &["mouth_width=52", "eye_width=30", "nose_protrusion=22"],
    cell_mm: 1.7,
    units: "cm",
    turn: Quat::from_xyzw(0.0, -0.173_648, 0.0, 0.984_808), // −20° about y
    offset: Vec3::new(-4.0, 152.0, 3.0),
    eyes: true,
    body_vertices: 0,
};

/// Runs `tests/js/draco.mjs` (Google's Draco coder through glTF Transform, installed by `./run`).
fn draco(input: &Path, output: &Path, method: &str, bits: &str) {
    assert!(
        js_dir().join("node_modules/draco3dgltf").exists(),
        "tests/js/node_modules has no draco3dgltf: ./run installs the tests' npm packages"
    );
    let out = Command::new("node")
        .arg(js_dir().join("draco.mjs"))
        .arg(input)
        .arg(output)
        .args([method, bits])
        .output()
        .expect("run node (Node.js is installed by ./run)");
    assert!(
        out.status.success(),
        "draco.mjs {method} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Every triangle's three corners, in the file's order.
fn corners(scene: &Scene) -> Vec<[Vec3; 3]> {
    scene
        .meshes
        .iter()
        .flat_map(|m| m.triangles.iter().map(|t| t.map(|i| m.positions[i as usize])))
        .collect()
}

fn extent(scene: &Scene) -> (Vec3, Vec3) {
    scene
        .meshes
        .iter()
        .flat_map(|m| m.positions.iter())
        .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(*p), hi.max(*p))
        })
}

fn required_extensions(path: &Path) -> String {
    let bytes = std::fs::read(path).unwrap();
    let json_len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
    let json: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    json["extensionsRequired"].to_string()
}

#[test]
fn draco_files_decode_as_googles_decoder_does_and_import_as_the_uncompressed_head() {
    let mut head = variant_head(&COMPRESSED);
    // The generator gives no anatomical truth for the chin's bottom and the subnasale (see accuracy.rs).
    head.truth
        .retain(|k, _| !["2.1", "9.15"].contains(&k.to_string().as_str()));
    let dir = support::cache_dir();
    let plain_glb = dir.join("d1-plain.glb");
    gltfpack(&head.file, &plain_glb, &["-noq"]);
    let plain = Scene::read(&plain_glb).unwrap();
    let (lo, hi) = extent(&plain);
    let imported_plain = import_head(&plain_glb, &ImportOptions::default()).unwrap();
    let (median0, max0, worst0, _) = errors(&head, &imported_plain.feature_points_in_file());
    println!(
        "uncompressed glb: {} vertices, median {median0:.3} ENS0, max {max0:.3} at {worst0}, {:.0} ms",
        plain.vertex_count(),
        imported_plain.import_ms
    );
    for (method, bits) in [("edgebreaker", "14"), ("sequential", "14"), ("edgebreaker", "11")] {
        let name = format!("{method}-{bits}");
        let packed = dir.join(format!("d1-{name}.glb"));
        draco(&plain_glb, &packed, method, bits);
        assert!(
            required_extensions(&packed).contains("KHR_draco_mesh_compression"),
            "{name}: not compressed"
        );
        let scene = Scene::read(&packed).unwrap();
        // Google's decoder on the same file, written back as plain accessors: the same triangles, corner for corner.
        let google = dir.join(format!("d1-{name}-google.glb"));
        draco(&packed, &google, "decode", "");
        let theirs = corners(&Scene::read(&google).unwrap());
        let ours = corners(&scene);
        assert_eq!(ours.len(), theirs.len(), "{name}: triangles");
        let size = (hi - lo).max_element();
        let worst = ours
            .iter()
            .zip(&theirs)
            .flat_map(|(a, b)| a.iter().zip(b).map(|(p, q)| (*p - *q).abs().max_element()))
            .fold(0f32, f32::max);
        assert!(worst <= size * 1e-6, "{name}: a corner {worst} off Google's decode");
        // Against the uncompressed file: every triangle kept, the bounds within the quantization's step.
        assert_eq!(scene.triangle_count(), plain.triangle_count(), "{name}");
        let step = size / ((1u32 << bits.parse::<u32>().unwrap()) - 1) as f32;
        let (lo2, hi2) = extent(&scene);
        assert!(
            (lo2 - lo).abs().max_element() <= step && (hi2 - hi).abs().max_element() <= step,
            "{name}: bounds {lo2}–{hi2} against {lo}–{hi}, step {step}"
        );
        // EdgeBreaker's copies of non-manifold vertices are joined again: the import sees the file's mesh.
        let imported = import_head(&packed, &ImportOptions::default()).unwrap();
        let (median, max, worst, _) = errors(&head, &imported.feature_points_in_file());
        let vertices: usize = imported
            .meshes
            .iter()
            .filter(|m| m.role != hypoface_import::MeshRole::Added)
            .map(|m| m.vertices)
            .sum();
        let plain_vertices: usize = imported_plain
            .meshes
            .iter()
            .filter(|m| m.role != hypoface_import::MeshRole::Added)
            .map(|m| m.vertices)
            .sum();
        println!(
            "draco {name}: {} bytes ({} uncompressed), {vertices} vertices used ({plain_vertices}), median {median:.3} \
             ENS0, max {max:.3} at {worst}, {:.0} ms",
            std::fs::metadata(&packed).unwrap().len(),
            std::fs::metadata(&plain_glb).unwrap().len(),
            imported.import_ms
        );
        assert_eq!(vertices, plain_vertices, "{name}: vertices");
        // The same cues; at 11 bits (a step of about 0.1 mm on this head) the midline profile's landmarks, which the
        // uncompressed file's joined mouth only just lacks, may be found too: the cues the mesh's topology gives
        // (slits, openings, eyeballs) must still agree.
        let topological = |h: &hypoface_import::ImportedHead| -> Vec<(String, Vec<String>)> {
            h.cues
                .iter()
                .map(|(id, c)| {
                    (
                        id.to_string(),
                        c.iter().filter(|c| *c != "midline profile").cloned().collect(),
                    )
                })
                .filter(|(_, c): &(String, Vec<String>)| !c.is_empty())
                .collect()
        };
        if bits == "11" {
            assert_eq!(topological(&imported), topological(&imported_plain), "{name}: cues");
        } else {
            assert_eq!(imported.cues, imported_plain.cues, "{name}: cues");
        }
        assert!(
            median <= 0.03 && max <= 0.08,
            "{name}: median {median:.3}, max {max:.3} at {worst}"
        );
        assert!(
            (median - median0).abs() <= 0.005 && (max - max0).abs() <= 0.01,
            "{name}: median {median:.3}, max {max:.3} against {median0:.3}, {max0:.3} uncompressed"
        );
    }
}

#[test]
fn the_default_heads_glb_keeps_its_parts_and_its_slit_through_draco() {
    let source = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/head.glb");
    let packed = support::cache_dir().join("default-head-draco.glb");
    draco(&source, &packed, "edgebreaker", "14");
    let plain = import_head(&source, &ImportOptions::default()).unwrap();
    let imported = import_head(&packed, &ImportOptions::default()).unwrap();
    // The lips' two rows of vertices at one place (a closed slit) stay two: the mouth is open, found by its slit.
    assert_eq!(imported.mouth, Mouth::Open);
    assert_eq!(imported.cues, plain.cues);
    let roles =
        |h: &hypoface_import::ImportedHead| h.meshes.iter().map(|m| (m.name.clone(), m.role)).collect::<Vec<_>>();
    assert_eq!(roles(&imported), roles(&plain));
    let worst = plain
        .feature_points
        .iter()
        .map(|(id, p)| (imported.feature_points[id] - *p).length())
        .fold(0f32, f32::max);
    // Positions quantized to 14 bits (a 0.015 mm step here) move the fit by a few hundredths of a millimetre
    // (0.07 mm, 0.0014 ENS0, since stop 33 reads both meshes in their own order).
    println!("default head through Draco: points within {worst:.4} mm of the uncompressed import");
    assert!(worst <= 0.1, "{worst} mm");
}

#[test]
fn a_damaged_draco_stream_is_an_error_not_a_panic() {
    let head = variant_head(&COMPRESSED);
    let dir = support::cache_dir();
    let plain_glb = dir.join("d1-plain-for-damage.glb");
    gltfpack(&head.file, &plain_glb, &["-noq"]);
    let packed = dir.join("d1-damaged-source.glb");
    draco(&plain_glb, &packed, "edgebreaker", "14");
    let bytes = std::fs::read(&packed).unwrap();
    let refused = support::refused_when_damaged(&bytes);
    println!("{refused} of 200 damaged Draco files refused");
    assert!(refused > 50, "{refused}");
    // The stream zeroed past its header (the file whole): a typed error naming the primitive's extension.
    let json_len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
    let bin = 20 + json_len + 8;
    let mut zeroed = bytes.clone();
    for b in &mut zeroed[bin + 16..] {
        *b = 0;
    }
    let e = Scene::from_bytes("zeroed.glb", &zeroed).unwrap_err();
    println!("{e}");
    assert!(
        matches!(&e, ImportError::Parse { at, message, .. }
            if at.contains("KHR_draco_mesh_compression") && message.contains("does not decode")),
        "{e}"
    );
}

/// A head's blend shapes through Draco: glTF Transform compresses the positions and reorders the vertices, and
/// keeps each morph target as a plain accessor in the decoded order. Every decoded vertex still carries its own
/// offset (a smooth wave over the head, in the file's centimetres), with both connectivity methods.
#[test]
fn morph_targets_stay_with_their_vertices_through_draco() {
    let head = variant_head(&COMPRESSED);
    let scene = Scene::read(&head.file).unwrap();
    let wave = |p: Vec3| {
        Vec3::new(
            0.2 * (p.x * 0.4).sin(),
            0.3 * (p.z * 0.3).cos(),
            0.1 * (p.y * 0.2).sin(),
        )
    };
    let source = support::cache_dir().join("d1-morphed.glb");
    std::fs::write(
        &source,
        hypoface_import::test_heads::scene_glb(&scene, &[("wave", &wave)]),
    )
    .unwrap();
    for method in ["edgebreaker", "sequential"] {
        let packed = support::cache_dir().join(format!("d1-morphed-{method}.glb"));
        draco(&source, &packed, method, "14");
        assert!(
            required_extensions(&packed).contains("KHR_draco_mesh_compression"),
            "{method}"
        );
        let back = Scene::read(&packed).unwrap();
        let (mut checked, mut worst) = (0, 0.0f32);
        for m in &back.meshes {
            assert_eq!(m.morph_targets.len(), 1, "{method}: {}", m.name);
            let (name, offsets) = &m.morph_targets[0];
            assert_eq!(name, "wave");
            assert_eq!(offsets.len(), m.positions.len(), "{method}: {}", m.name);
            for (p, o) in m.positions.iter().zip(offsets) {
                worst = worst.max((*o - wave(*p)).length());
                checked += 1;
            }
        }
        println!("{method}: {checked} vertices, worst offset {worst:.6} cm from the wave at its decoded place");
        // 14-bit positions move a vertex by at most 0.002 cm here, the wave by under a tenth of that.
        assert!(checked >= scene.vertex_count() / 2, "{method}: {checked} vertices");
        assert!(worst < 1e-3, "{method}: an offset is {worst} cm from its vertex's");
    }
}
