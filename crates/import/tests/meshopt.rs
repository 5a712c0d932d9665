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

/// `KHR_meshopt_compression`'s COLOR filter (YCoCg, appendix B of the extension) as gltfpack writes it (`-cc -ce
/// khr`, vertex colours at 8 and at 12 bits: 4- and 8-byte elements): the colours decode to what the same options
/// give through `EXT_meshopt_compression` (plain quantized colours, no filter) within the filter's rounding, every
/// position and triangle the same, and the head imports as well.
#[test]
fn khr_meshopt_colour_filter_decodes_to_the_colours_ext_gives() {
    let head = variant_head(&PACKED);
    // The head with vertex colours: smooth bands of every hue across each part.
    let mut scene = Scene::read(&head.file).unwrap();
    for m in &mut scene.meshes {
        let lo = m.positions.iter().fold(Vec3::INFINITY, |a, p| a.min(*p));
        let hi = m.positions.iter().fold(Vec3::NEG_INFINITY, |a, p| a.max(*p));
        m.vertex_colors = m
            .positions
            .iter()
            .map(|p| {
                let s = (*p - lo) / (hi - lo).max(Vec3::splat(1e-6));
                [
                    0.5 + 0.5 * (9.0 * s.x).sin(),
                    0.5 + 0.5 * (7.0 * s.y + 1.0).sin(),
                    0.5 + 0.5 * (11.0 * (s.x + s.z)).cos(),
                ]
            })
            .collect();
    }
    let source = support::cache_dir().join("p1-coloured.glb");
    std::fs::write(&source, hypoface_import::test_heads::scene_glb(&scene, &[])).unwrap();
    let colours: usize = Scene::read(&source)
        .unwrap()
        .meshes
        .iter()
        .map(|m| m.vertex_colors.len())
        .sum();
    assert!(colours > 10_000, "the source has its vertex colours ({colours})");
    for bits in ["8", "12"] {
        let ext = support::cache_dir().join(format!("p1-coloured-{bits}.glb"));
        gltfpack(&source, &ext, &["-cc", "-vc", bits]);
        let khr = support::cache_dir().join(format!("p1-coloured-{bits}-khr.glb"));
        gltfpack(&source, &khr, &["-cc", "-vc", bits, "-ce", "khr"]);
        let bytes = std::fs::read(&khr).unwrap();
        let text = String::from_utf8_lossy(&bytes[..bytes.len().min(8192)]).to_string();
        assert!(
            text.contains("\"filter\":\"COLOR\"") && text.contains("\"KHR_meshopt_compression\""),
            "{bits} bits: gltfpack did not write the COLOR filter"
        );
        let (a, b) = (Scene::read(&ext).unwrap(), Scene::read(&khr).unwrap());
        assert_eq!(a.meshes.len(), b.meshes.len(), "{bits} bits");
        let mut worst = 0.0f32;
        let mut count = 0;
        for (m, n) in a.meshes.iter().zip(&b.meshes) {
            assert_eq!(m.triangles, n.triangles, "{bits} bits: {}", m.name);
            assert_eq!(m.positions, n.positions, "{bits} bits: {}", m.name);
            assert_eq!(m.vertex_colors.len(), m.positions.len(), "{bits} bits: {}", m.name);
            assert_eq!(n.vertex_colors.len(), n.positions.len(), "{bits} bits: {}", m.name);
            for (c, d) in m.vertex_colors.iter().zip(&n.vertex_colors) {
                for k in 0..3 {
                    worst = worst.max((c[k] - d[k]).abs());
                }
                count += 1;
            }
        }
        println!("gltfpack -cc -vc {bits} -ce khr: {count} colours, worst channel difference {worst:.4} from EXT's");
        // YCoCg at the colour's bits rounds each of Y, Co and Cg once: back in RGB a few steps of the channel's
        // quantization at most (measured: 1 step at 8 bits, 2.4 at 12).
        let step = 1.0 / ((1u32 << bits.parse::<u32>().unwrap()) - 1) as f32;
        assert!(
            worst <= 4.0 * step,
            "{bits} bits: colours differ by {worst} (a step is {step})"
        );
        let imported = import_head(&khr, &ImportOptions::default()).unwrap();
        let (median, max, at, _) = errors(&head, &imported.feature_points_in_file());
        assert!(
            median <= 0.03 && max <= 0.08,
            "{bits} bits: median {median:.3}, max {max:.3} at {at}"
        );
    }
}

/// Version 1's attribute codec as meshoptimizer's own encoder writes it at its highest level
/// (`tests/js/meshopt_encode.mjs`, npm `meshoptimizer` 1.3.0): the head's float positions with a float colour per
/// vertex in one 24-byte stream, the colours noisy 11-bit fractions (their mantissas' low bits zero), so that the
/// encoder picks XOR deltas rotated by 3 bits for their channels and byte or 2-byte deltas for the positions'
/// (measured on this input: channel modes [1, 0, 1, 0x32, 0x32, 0x32]; full-width noise gives XOR unrotated, and
/// gltfpack, given heads alone, never picks XOR). Read back through `KHR_meshopt_compression`, every position and
/// colour is the same to the bit.
#[test]
fn the_reference_encoders_xor_channels_decode_to_the_bit() {
    let js = support::js_dir();
    assert!(
        js.join("node_modules/meshoptimizer").exists(),
        "tests/js/node_modules has no meshoptimizer: ./run installs the tests' npm packages"
    );
    let head = variant_head(&PACKED);
    let scene = Scene::read(&head.file).unwrap();
    let mesh = scene.meshes.iter().max_by_key(|m| m.positions.len()).unwrap();
    // A fixed hash per vertex: colours k / 2048 in [0, 1) whose bits carry no pattern a delta could use.
    let noise = |i: usize, k: u32| {
        let mut h = (i as u32).wrapping_mul(0x9e37_79b9) ^ k.wrapping_mul(0x85eb_ca6b);
        h ^= h >> 15;
        h = h.wrapping_mul(0x2c1b_3c6d);
        h ^= h >> 12;
        (h >> 21) as f32 / 2048.0
    };
    let colours: Vec<[f32; 3]> = (0..mesh.positions.len())
        .map(|i| [noise(i, 1), noise(i, 2), noise(i, 3)])
        .collect();
    let mut raw = Vec::new();
    for (p, c) in mesh.positions.iter().zip(&colours) {
        for f in p.to_array().into_iter().chain(*c) {
            raw.extend_from_slice(&f.to_le_bytes());
        }
    }
    let dir = support::cache_dir();
    let (raw_path, stream_path) = (dir.join("p1-xor-raw.bin"), dir.join("p1-xor-stream.bin"));
    std::fs::write(&raw_path, &raw).unwrap();
    let out = std::process::Command::new("node")
        .arg(js.join("meshopt_encode.mjs"))
        .arg(&raw_path)
        .arg("24")
        .arg(&stream_path)
        .output()
        .expect("run node");
    assert!(
        out.status.success(),
        "meshopt_encode.mjs failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stream = std::fs::read(&stream_path).unwrap();
    assert_eq!(stream[0], 0xa1, "a version-1 attribute stream");
    let n = mesh.positions.len();
    let mut bin = stream.clone();
    bin.resize(bin.len().next_multiple_of(4), 0);
    let indices_at = bin.len();
    bin.extend(mesh.triangles.iter().flatten().flat_map(|v| v.to_le_bytes()));
    let lo = mesh.positions.iter().fold(Vec3::INFINITY, |a, p| a.min(*p));
    let hi = mesh.positions.iter().fold(Vec3::NEG_INFINITY, |a, p| a.max(*p));
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "hypoface tests"},
        "extensionsUsed": ["KHR_meshopt_compression"],
        "extensionsRequired": ["KHR_meshopt_compression"],
        "buffers": [
            {"byteLength": bin.len()},
            {"byteLength": raw.len(), "extensions": {"KHR_meshopt_compression": {"fallback": true}}}
        ],
        "bufferViews": [
            {"buffer": 1, "byteOffset": 0, "byteLength": raw.len(), "byteStride": 24, "extensions": {
                "KHR_meshopt_compression": {"buffer": 0, "byteOffset": 0, "byteLength": stream.len(),
                    "byteStride": 24, "count": n, "mode": "ATTRIBUTES"}}},
            {"buffer": 0, "byteOffset": indices_at, "byteLength": bin.len() - indices_at}
        ],
        "accessors": [
            {"bufferView": 0, "byteOffset": 0, "componentType": 5126, "count": n, "type": "VEC3",
                "min": lo.to_array(), "max": hi.to_array()},
            {"bufferView": 0, "byteOffset": 12, "componentType": 5126, "count": n, "type": "VEC3"},
            {"bufferView": 1, "componentType": 5125, "count": mesh.triangles.len() * 3, "type": "SCALAR"}
        ],
        "meshes": [{"name": "skin", "primitives": [{"attributes": {"POSITION": 0, "COLOR_0": 1}, "indices": 2}]}],
        "nodes": [{"name": "skin", "mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0
    });
    let path = dir.join("p1-xor.glb");
    std::fs::write(&path, support::glb_bytes(&serde_json::to_vec(&json).unwrap(), &bin)).unwrap();
    let back = Scene::read(&path).unwrap();
    let m = &back.meshes[0];
    assert_eq!(m.triangles, mesh.triangles);
    let bits = |v: &[f32]| v.iter().map(|f| f.to_bits()).collect::<Vec<_>>();
    assert_eq!(
        bits(&m.positions.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()),
        bits(&mesh.positions.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>()),
        "positions"
    );
    assert_eq!(
        bits(&m.vertex_colors.concat()),
        bits(&colours.concat()),
        "colours (the XOR channels)"
    );
}
