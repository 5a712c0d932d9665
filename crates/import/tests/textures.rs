//! A textured avatar keeps its colours: the base-colour texture (PNG, JPEG or WebP, in the GLB) is sampled at each vertex's
//! texture coordinate, in linear RGB, times the material's base colour, and becomes the imported head's vertex
//! colours (saved in head.glb); a texture that cannot be drawn (KTX2) is reported and the base colour used.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use std::io::Cursor;

use glam::{Quat, Vec3};
use hypoface_import::test_heads::glb_bytes;
use hypoface_import::{ImportOptions, ImportedHead, MeshRole, Scene, import_head};
use support::{Variant, variant_head};

const TEXTURED: Variant = Variant {
    name: "x1-textured",
    settings: &["mouth_width=49"],
    cell_mm: 2.0,
    units: "m",
    turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
    offset: Vec3::new(0.0, 1.5, 0.0),
    eyes: true,
    body_vertices: 0,
};

/// sRGB 8-bit colours of the texture's upper and lower halves.
const UPPER: [u8; 3] = [60, 90, 200];
const LOWER: [u8; 3] = [200, 40, 50];
const FACTOR: [f32; 3] = [1.0, 0.5, 1.0];

fn linear(c: u8) -> f32 {
    let c = f32::from(c) / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A GLB of the scene with planar texture coordinates (u across, v down the file's y) on every mesh, each with one
/// material whose base-colour texture is `image` (`mime`), sampler clamped.
fn textured_glb(scene: &Scene, image: &[u8], mime: &str) -> Vec<u8> {
    let (lo, hi) = scene.meshes.iter().flat_map(|m| &m.positions).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let mut b = support::GlbBin::default();
    let (mut accessors, mut meshes, mut nodes) = (Vec::new(), Vec::new(), Vec::new());
    for m in &scene.meshes {
        let pos: Vec<u8> = m
            .positions
            .iter()
            .flat_map(|p| p.to_array())
            .flat_map(f32::to_le_bytes)
            .collect();
        let uv: Vec<u8> = m
            .positions
            .iter()
            .flat_map(|p| [(p.x - lo.x) / (hi.x - lo.x), (hi.y - p.y) / (hi.y - lo.y)])
            .flat_map(f32::to_le_bytes)
            .collect();
        let idx: Vec<u8> = m.triangles.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let (vp, vu, vi) = (b.view(&pos), b.view(&uv), b.view(&idx));
        let mn = m.positions.iter().fold(Vec3::splat(f32::INFINITY), |a, p| a.min(*p));
        let mx = m
            .positions
            .iter()
            .fold(Vec3::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
        accessors.push(
            serde_json::json!({"bufferView": vp, "componentType": 5126, "count": m.positions.len(),
            "type": "VEC3", "min": mn.to_array(), "max": mx.to_array()}),
        );
        accessors.push(
            serde_json::json!({"bufferView": vu, "componentType": 5126, "count": m.positions.len(), "type": "VEC2"}),
        );
        accessors.push(serde_json::json!({"bufferView": vi, "componentType": 5125, "count": m.triangles.len() * 3, "type": "SCALAR"}));
        let a = accessors.len();
        meshes.push(serde_json::json!({"name": m.name, "primitives": [{
            "attributes": {"POSITION": a - 3, "TEXCOORD_0": a - 2}, "indices": a - 1, "material": 0}]}));
        nodes.push(serde_json::json!({"name": m.name, "mesh": meshes.len() - 1}));
    }
    let vimg = b.view(image);
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "hypoface tests"},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [{"name": "skin", "pbrMetallicRoughness": {
            "baseColorFactor": [FACTOR[0], FACTOR[1], FACTOR[2], 1.0], "baseColorTexture": {"index": 0}}}],
        "textures": [if mime == "image/webp" {
            serde_json::json!({"sampler": 0, "extensions": {"EXT_texture_webp": {"source": 0}}})
        } else {
            serde_json::json!({"source": 0, "sampler": 0})
        }],
        // A viewer without WebP cannot draw the file: the extension is required, and the reader must take it.
        "extensionsUsed": if mime == "image/webp" { vec!["EXT_texture_webp"] } else { vec![] },
        "extensionsRequired": if mime == "image/webp" { vec!["EXT_texture_webp"] } else { vec![] },
        "samplers": [{"wrapS": 33071, "wrapT": 33071}],
        "images": [{"bufferView": vimg, "mimeType": mime}],
        "accessors": accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    glb_bytes(&serde_json::to_vec(&json).unwrap(), &b.bin)
}

fn halves(format: image::ImageFormat) -> Vec<u8> {
    let img = image::RgbImage::from_fn(64, 64, |_, y| image::Rgb(if y < 32 { UPPER } else { LOWER }));
    let mut bytes = Vec::new();
    img.write_to(&mut Cursor::new(&mut bytes), format).unwrap();
    bytes
}

/// The imported skin's colours above the brows (the texture's upper half) and below the lips (its lower half), times
/// `factor`: (vertices checked, largest difference from the expected linear colour).
fn check_colours(head: &ImportedHead, factor: [f32; 3], tolerance: f32) -> (usize, f32) {
    let upper = UPPER.map(linear);
    let lower = LOWER.map(linear);
    let mut worst = 0f32;
    let mut n = 0;
    for (i, p) in head.positions.iter().enumerate() {
        if head.meshes[head.mesh_of_vertex[i] as usize].role != MeshRole::Skin {
            continue;
        }
        // The file's height: the texture's v. Its halves meet at the file's middle height; stay clear of it.
        let want = if p.y > 40.0 {
            upper
        } else if p.y < -75.0 {
            lower
        } else {
            continue;
        };
        let c = head.colors[i];
        for k in 0..3 {
            worst = worst.max((c[k] - want[k] * factor[k]).abs());
        }
        n += 1;
    }
    assert!(n > 500, "{n} vertices checked");
    assert!(worst < tolerance, "worst colour difference {worst}");
    (n, worst)
}

#[test]
fn a_png_jpeg_or_webp_base_colour_texture_colours_the_vertices() {
    let head = variant_head(&TEXTURED);
    let scene = Scene::read(&head.file).unwrap();
    for (format, mime, tolerance) in [
        (image::ImageFormat::Png, "image/png", 1e-4),
        (image::ImageFormat::Jpeg, "image/jpeg", 0.03),
        // WebP (EXT_texture_webp), lossless as the image crate writes it.
        (image::ImageFormat::WebP, "image/webp", 1e-4),
    ] {
        let path = support::cache_dir().join(format!("x1-textured-{}.glb", mime.replace('/', "-")));
        std::fs::write(&path, textured_glb(&scene, &halves(format), mime)).unwrap();
        let imported = import_head(&path, &ImportOptions::default()).unwrap();
        let (n, worst) = check_colours(&imported, FACTOR, tolerance);
        println!("{mime}: {n} vertices checked, worst colour difference {worst:.4}");
        assert!(
            imported
                .textures
                .iter()
                .any(|t| t.contains("64×64") && t.contains("baked into the vertex colours")),
            "{:?}",
            imported.textures
        );
        // Saved and read back: the colours are in head.glb.
        let dir = support::cache_dir().join(format!("x1-textured-{}", mime.replace('/', "-")));
        imported.write_dir(&dir).unwrap();
        let back = ImportedHead::read_dir(&dir).unwrap();
        check_colours(&back, FACTOR, tolerance + 2e-3);
        assert_eq!(back.textures, imported.textures);
    }
}

#[test]
fn a_texture_that_cannot_be_drawn_is_reported_and_the_base_colour_used() {
    let head = variant_head(&TEXTURED);
    let scene = Scene::read(&head.file).unwrap();
    let ktx2 = [
        0xAB, b'K', b'T', b'X', b' ', b'2', b'0', 0xBB, b'\r', b'\n', 0x1A, b'\n', 0, 0, 0, 0,
    ];
    let path = support::cache_dir().join("x1-textured-ktx2.glb");
    std::fs::write(&path, textured_glb(&scene, &ktx2, "image/ktx2")).unwrap();
    let imported = import_head(&path, &ImportOptions::default()).unwrap();
    assert!(
        imported.textures.iter().any(|t| t.contains("not drawn: KTX2")),
        "{:?}",
        imported.textures
    );
    for (i, c) in imported.colors.iter().enumerate() {
        if imported.meshes[imported.mesh_of_vertex[i] as usize].role == MeshRole::Skin {
            assert_eq!(*c, FACTOR, "vertex {i}");
        }
    }
}

/// The same head as OBJ with `vt` per vertex, an MTL naming a PNG `map_Kd` (with an option before the file name, as
/// exporters write) beside it: the vertex colours are the texture's.
#[test]
fn an_obj_map_kd_texture_colours_the_vertices() {
    let head = variant_head(&TEXTURED);
    let scene = Scene::read(&head.file).unwrap();
    let dir = support::cache_dir().join("x1-textured-obj");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("skin texture.png"), halves(image::ImageFormat::Png)).unwrap();
    std::fs::write(
        dir.join("head.mtl"),
        "newmtl skin\nKd 0.8 0.8 0.8\nmap_Kd -s 1 1 1 skin texture.png\n",
    )
    .unwrap();
    let (lo, hi) = scene.meshes.iter().flat_map(|m| &m.positions).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let mut obj = String::from("mtllib head.mtl\n");
    let mut base = 1;
    for m in &scene.meshes {
        obj += &format!("o {}\nusemtl skin\n", m.name);
        for p in &m.positions {
            // OBJ's v runs up the image; a margin keeps the top and bottom vertices off the image's edge, where
            // MTL's default (repeating) wrap blends in the opposite row.
            obj += &format!(
                "v {} {} {}\nvt {} {}\n",
                p.x,
                p.y,
                p.z,
                0.05 + 0.9 * (p.x - lo.x) / (hi.x - lo.x),
                0.05 + 0.9 * (p.y - lo.y) / (hi.y - lo.y)
            );
        }
        for t in &m.triangles {
            let [a, b, c] = t.map(|v| v as usize + base);
            obj += &format!("f {a}/{a} {b}/{b} {c}/{c}\n");
        }
        base += m.positions.len();
    }
    let path = dir.join("head.obj");
    std::fs::write(&path, obj).unwrap();
    let imported = import_head(&path, &ImportOptions::default()).unwrap();
    assert!(
        imported
            .textures
            .iter()
            .any(|t| t.contains("64×64 PNG map_Kd texture (skin texture.png)")),
        "{:?}",
        imported.textures
    );
    // No factor on OBJ (Kd is not multiplied in): the plain halves.
    check_colours(&imported, [1.0; 3], 1e-4);
}
