//! glTF input (float and `KHR_mesh_quantization`, node transforms) and bad input: each refused with a typed error
//! that says what is wrong, and nothing written.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use glam::{Quat, Vec3};
use hypoface_import::{ImportError, ImportOptions, Scene, import_head};
use support::{Variant, errors, glb_bytes, quantized_glb, variant_head};

const QUANTIZED: Variant = Variant {
    name: "q1-quantized-m",
    settings: &["mouth_width=48", "nose_protrusion=22"],
    cell_mm: 1.7,
    units: "m",
    turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
    offset: Vec3::new(0.0, 1.55, 0.0),
    eyes: true,
    body_vertices: 0,
};

#[test]
fn a_quantized_gltf_under_turned_nodes_imports_with_its_points_in_scene_space() {
    let head = variant_head(&QUANTIZED);
    let path = support::cache_dir().join("q1-quantized.glb");
    // The parent node turns the whole avatar 90° about y: the file's scene space is the turned one.
    let turn = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    quantized_glb(&head, &path, turn);
    let scene = Scene::read(&path).unwrap();
    assert_eq!(scene.meshes.len(), 3);
    // Each mesh knows the nodes above it: `--node Armature` takes the whole avatar.
    assert!(
        scene
            .meshes
            .iter()
            .all(|m| m.path.first().map(String::as_str) == Some("Armature"))
    );
    assert_eq!(scene.meshes_named("Armature").len(), 3);
    assert_eq!(scene.meshes_named(&scene.meshes[1].name), vec![1]);
    let imported = import_head(&path, &ImportOptions::default()).unwrap();
    assert_eq!(format!("{:?}", imported.units), "M");
    // Truth in scene space: the variant's truth turned by the parent node.
    let mut turned = head;
    for p in turned.truth.values_mut() {
        *p = turn * *p;
    }
    let (median, max, worst, _) = errors(&turned, &imported.feature_points_in_file());
    println!("quantized glTF: median {median:.3} ENS0, max {max:.3} at {worst}");
    assert!(
        median <= 0.03 && max <= 0.08,
        "median {median:.3}, max {max:.3} at {worst}"
    );
}

fn refused(name: &str, bytes: &[u8]) -> ImportError {
    let dir = support::cache_dir().join("bad");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, bytes).unwrap();
    match import_head(&path, &ImportOptions::default()) {
        Ok(_) => panic!("{name} was imported"),
        Err(e) => e,
    }
}

fn cube_obj() -> String {
    let mut s = String::new();
    for i in 0..8 {
        s += &format!("v {} {} {}\n", i & 1, (i >> 1) & 1, (i >> 2) & 1);
    }
    for f in ["1 3 4 2", "5 6 8 7", "1 2 6 5", "3 7 8 4", "1 5 7 3", "2 4 8 6"] {
        s += &format!("f {f}\n");
    }
    s
}

fn sphere_obj(radius: f32) -> String {
    let (n, m) = (48, 96);
    let mut s = String::new();
    for i in 0..=n {
        for j in 0..m {
            let (t, p) = (
                std::f32::consts::PI * i as f32 / n as f32,
                std::f32::consts::TAU * j as f32 / m as f32,
            );
            s += &format!(
                "v {} {} {}\n",
                radius * t.sin() * p.cos(),
                radius * t.cos(),
                radius * t.sin() * p.sin()
            );
        }
    }
    for i in 0..n {
        for j in 0..m {
            let a = i * m + j + 1;
            let b = i * m + (j + 1) % m + 1;
            s += &format!("f {a} {b} {} {}\n", b + m, a + m);
        }
    }
    s
}

#[test]
fn shapes_that_are_no_head_are_refused_as_such() {
    for (name, text) in [("cube.obj", cube_obj()), ("sphere.obj", sphere_obj(0.09))] {
        let e = refused(name, text.as_bytes());
        assert!(matches!(e, ImportError::NotAHead { .. }), "{name}: {e}");
        assert!(e.to_string().contains("no face found"), "{name}: {e}");
    }
    let empty = glb_bytes(br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[]}],"scene":0}"#, &[]);
    let e = refused("empty.glb", &empty);
    assert!(e.to_string().contains("no triangles"), "{e}");
}

#[test]
fn malformed_files_name_where_and_what() {
    let e = refused("nan.obj", b"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n");
    assert!(e.to_string().contains("nan.obj: line 2"), "{e}");
    let e = refused("range.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    assert!(e.to_string().contains("line 4: vertex 9 does not exist"), "{e}");
    // A GLB cut short: the header's length is longer than the file.
    let head = variant_head(&QUANTIZED);
    let path = support::cache_dir().join("q1-for-truncation.glb");
    quantized_glb(&head, &path, Quat::IDENTITY);
    let bytes = std::fs::read(&path).unwrap();
    let e = refused("truncated.glb", &bytes[..bytes.len() / 2]);
    assert!(e.to_string().contains("truncated"), "{e}");
    // An accessor that claims more elements than the importer reads.
    let huge = glb_bytes(
        br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "accessors":[{"componentType":5126,"count":999999999,"type":"VEC3"}]}"#,
        &[],
    );
    let e = refused("huge.glb", &huge);
    assert!(matches!(e, ImportError::Limit { .. }), "{e}");
    // Index out of range in glTF.
    let mut bin = Vec::new();
    for f in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        bin.extend_from_slice(&f.to_le_bytes());
    }
    for i in [0u32, 1, 7] {
        bin.extend_from_slice(&i.to_le_bytes());
    }
    let json = br#"{"asset":{"version":"2.0"},"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"},
                     {"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR"}],
        "bufferViews":[{"buffer":0,"byteLength":36},{"buffer":0,"byteOffset":36,"byteLength":12}],
        "buffers":[{"byteLength":48}]}"#;
    let e = refused("index.glb", &glb_bytes(json, &bin));
    assert!(
        e.to_string()
            .contains("accessors[1]: index 7 is past the primitive's 3 vertices"),
        "{e}"
    );
}

#[test]
fn unsupported_required_extensions_are_named() {
    for ext in ["EXT_something_else", "KHR_texture_something_unknown"] {
        let json = format!(r#"{{"asset":{{"version":"2.0"}},"extensionsRequired":["{ext}"]}}"#);
        let e = refused(&format!("{ext}.glb"), &glb_bytes(json.as_bytes(), &[]));
        match &e {
            ImportError::UnsupportedExtension { extension, .. } => assert_eq!(extension, ext),
            other => panic!("{ext}: {other}"),
        }
    }
}

/// Cut, flipped and patched copies of real inputs: the reader returns a scene or an error, never panics (the
/// cargo-fuzz target `import_scene` does the same at scale).
#[test]
fn mangled_inputs_never_panic() {
    let head = variant_head(&QUANTIZED);
    let path = support::cache_dir().join("q1-for-mangling.glb");
    quantized_glb(&head, &path, Quat::IDENTITY);
    let glb = std::fs::read(&path).unwrap();
    let obj =
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\ng a\nf 1 2 3 4\nf -1 -2 -3\nusemtl x\nf 1/1/1 2/2/2 3/3/3\n".to_vec();
    let mut s = 0x2545_f491u32;
    let mut rnd = move |n: usize| {
        s ^= s << 13;
        s ^= s >> 17;
        s ^= s << 5;
        s as usize % n.max(1)
    };
    let textured = textured_triangle_glb();
    assert_eq!(
        Scene::from_bytes("textured.glb", &textured).unwrap().meshes[0]
            .vertex_colors
            .len(),
        3
    );
    for base in [&glb, &obj, &textured] {
        for _ in 0..300 {
            let mut b = base.clone();
            match rnd(3) {
                0 => b.truncate(rnd(b.len())),
                1 => {
                    for _ in 0..1 + rnd(8) {
                        let i = rnd(b.len());
                        b[i] = rnd(256) as u8;
                    }
                }
                _ => {
                    let i = rnd(b.len());
                    b.splice(i..i, std::iter::repeat_n(b'9', 1 + rnd(12)));
                }
            }
            let _ = Scene::from_bytes("mangled", &b);
        }
    }
}

/// One triangle with texture coordinates and a 4×4 PNG base-colour texture in the GLB's binary chunk: the image's
/// bytes lie in the file, so mangling it reaches the texture decoder.
fn textured_triangle_glb() -> Vec<u8> {
    let img = image::RgbImage::from_fn(4, 4, |x, y| image::Rgb([(x * 60) as u8, (y * 60) as u8, 128]));
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let mut bin: Vec<u8> = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    for v in [0.0f32, 0.0, 1.0, 0.0, 0.0, 1.0] {
        bin.extend_from_slice(&v.to_le_bytes());
    }
    let image_at = bin.len();
    bin.extend_from_slice(&png);
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0}],
        "images": [{"bufferView": 2, "mimeType": "image/png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}
        ],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24},
            {"buffer": 0, "byteOffset": image_at, "byteLength": png.len()}
        ],
        "buffers": [{"byteLength": bin.len()}]
    });
    glb_bytes(&serde_json::to_vec(&json).unwrap(), &bin)
}
