//! Test heads: MediaPipe's canonical face fetched from npm into an ignored cache (../shared spec: test-heads), and
//! variants of the default head re-meshed by vertex clustering, turned, rescaled and moved, each with its truth.

#![allow(dead_code, reason = "each test file uses part of the support module")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::{Quat, Vec3};
use hypoface_core::FeaturePointId;

/// A test head: an OBJ file and the true feature points in the file's coordinates.
pub struct TestHead {
    pub name: String,
    pub file: PathBuf,
    pub truth: BTreeMap<FeaturePointId, Vec3>,
    /// ENS0 in file units (for errors in ENS0).
    pub ens0: f32,
    pub units: &'static str,
}

/// The points the accuracy target is measured over: lip contours and corners, lids and eye corners, nose tip,
/// subnasale, chin.
pub const MEASURED: &[&str] = &[
    "2.2", "2.3", "2.4", "2.5", "2.6", "2.7", "2.8", "2.9", "8.1", "8.2", "8.3", "8.4", "8.5", "8.6", "8.7", "8.8",
    "8.9", "8.10", "3.1", "3.2", "3.3", "3.4", "3.7", "3.8", "3.11", "3.12", "9.3", "9.15", "2.1",
];

/// The tests' JavaScript clients and encoders (`tests/js`; `./run` installs their npm packages there).
pub fn js_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/js")
}

pub fn cache_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../target/test-heads");
    std::fs::create_dir_all(&dir).expect("create target/test-heads");
    dir
}

fn id(s: &str) -> FeaturePointId {
    s.parse().expect("feature point id")
}

/// MediaPipe's canonical face (npm @mediapipe/face_mesh 0.4.1657299874, Apache-2.0), as OBJ in centimetres.
pub fn mediapipe_face() -> TestHead {
    let dir = cache_dir();
    let obj = dir.join("canonical_face.obj");
    let pb = dir.join("canonical_face.binarypb");
    if !pb.exists() {
        let tgz = dir.join("mediapipe-face_mesh-0.4.1657299874.tgz");
        if !tgz.exists() {
            let ok = Command::new("npm")
                .args(["pack", "@mediapipe/face_mesh@0.4.1657299874", "--pack-destination"])
                .arg(&dir)
                .status()
                .expect("run npm (Node.js is installed by ./run)");
            assert!(ok.success(), "npm pack @mediapipe/face_mesh failed");
        }
        let ok = Command::new("tar")
            .arg("-xzf")
            .arg(&tgz)
            .arg("-C")
            .arg(&dir)
            .arg("package/face_mesh_solution_packed_assets.data")
            .status()
            .expect("run tar");
        assert!(ok.success());
        let data = std::fs::read(dir.join("package/face_mesh_solution_packed_assets.data")).expect("packed assets");
        // The byte range the package's loader names geometry_pipeline_metadata_landmarks.binarypb.
        let bytes = &data[3_737_848..3_737_848 + 19_376];
        std::fs::write(&pb, bytes).expect("write binarypb");
    }
    let bytes = std::fs::read(&pb).expect("read binarypb");
    let sum = Command::new("sha256sum").arg(&pb).output().expect("sha256sum");
    assert!(
        String::from_utf8_lossy(&sum.stdout)
            .starts_with("bdbcda96dfcb7da883da124aaa2c55dee49770d934f0fcc71747f8c21bdc75b4"),
        "canonical_face.binarypb has another checksum than the pinned one"
    );
    let (vertices, indices) = decode_canonical_mesh(&bytes);
    assert_eq!(vertices.len(), 468);
    assert_eq!(indices.len(), 898 * 3);
    let mut text = String::from("# MediaPipe canonical face (Apache-2.0), converted by the hypoface tests\no face\n");
    for v in &vertices {
        text += &format!("v {} {} {}\n", v.x, v.y, v.z);
    }
    for t in indices.chunks(3) {
        text += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    std::fs::write(&obj, text).expect("write obj");
    // FDP → vertex (../shared spec test-heads.md, from MediaPipe's landmark sets).
    let table = [
        ("2.1", 152),
        ("2.2", 13),
        ("2.3", 14),
        ("2.4", 308),
        ("2.5", 78),
        ("2.6", 311),
        ("2.7", 81),
        ("2.8", 402),
        ("2.9", 178),
        ("2.10", 199),
        ("8.1", 0),
        ("8.2", 17),
        ("8.3", 291),
        ("8.4", 61),
        ("8.5", 269),
        ("8.6", 39),
        ("8.7", 405),
        ("8.8", 181),
        ("8.10", 267),
        ("8.9", 37),
        ("9.3", 4),
        ("9.15", 2),
        ("3.1", 386),
        ("3.2", 159),
        ("3.3", 374),
        ("3.4", 145),
        ("3.7", 263),
        ("3.12", 33),
        ("3.11", 362),
        ("3.8", 133),
        ("4.1", 336),
        ("4.2", 107),
        ("4.3", 334),
        ("4.4", 105),
        ("4.5", 300),
        ("4.6", 70),
    ];
    let truth: BTreeMap<FeaturePointId, Vec3> = table.iter().map(|(k, v)| (id(k), vertices[*v])).collect();
    // ENS0 from the eye centres (mid eye corners; the mask has no pupils) to the subnasale.
    let eye_mid = (vertices[263] + vertices[362] + vertices[33] + vertices[133]) * 0.25;
    let ens0 = (eye_mid.y - vertices[2].y).abs();
    TestHead {
        name: "mediapipe canonical face".into(),
        file: obj,
        truth,
        ens0,
        units: "cm",
    }
}

fn varint(b: &[u8], i: &mut usize) -> u64 {
    let mut v = 0u64;
    let mut shift = 0;
    while *i < b.len() {
        let c = b[*i];
        *i += 1;
        v |= ((c & 0x7f) as u64) << shift;
        if c & 0x80 == 0 {
            break;
        }
        shift += 7;
    }
    v
}

/// Field 1 (the mesh): field 3 packed fixed32 floats (x y z u v), field 4 varint indices.
fn decode_canonical_mesh(b: &[u8]) -> (Vec<Vec3>, Vec<u32>) {
    let mut i = 0;
    let mut mesh: &[u8] = &[];
    while i < b.len() {
        let key = varint(b, &mut i);
        let (field, wire) = (key >> 3, key & 7);
        match wire {
            0 => {
                varint(b, &mut i);
            }
            1 => i += 8,
            5 => i += 4,
            2 => {
                let len = varint(b, &mut i) as usize;
                if field == 1 {
                    mesh = &b[i..i + len];
                }
                i += len;
            }
            _ => panic!("wire type {wire}"),
        }
    }
    let (mut floats, mut indices) = (Vec::new(), Vec::new());
    let mut i = 0;
    while i < mesh.len() {
        let key = varint(mesh, &mut i);
        let (field, wire) = (key >> 3, key & 7);
        match (field, wire) {
            (3, 2) => {
                let len = varint(mesh, &mut i) as usize;
                for c in mesh[i..i + len].chunks_exact(4) {
                    floats.push(f32::from_le_bytes([c[0], c[1], c[2], c[3]]));
                }
                i += len;
            }
            (3, 5) => {
                let c = &mesh[i..i + 4];
                floats.push(f32::from_le_bytes([c[0], c[1], c[2], c[3]]));
                i += 4;
            }
            (4, 2) => {
                let len = varint(mesh, &mut i) as usize;
                let end = i + len;
                while i < end {
                    indices.push(varint(mesh, &mut i) as u32);
                }
            }
            (4, 0) => indices.push(varint(mesh, &mut i) as u32),
            (_, 0) => {
                varint(mesh, &mut i);
            }
            (_, 1) => i += 8,
            (_, 5) => i += 4,
            (_, 2) => {
                let len = varint(mesh, &mut i) as usize;
                i += len;
            }
            _ => panic!("wire type {wire}"),
        }
    }
    let vertices = floats.chunks_exact(5).map(|c| Vec3::new(c[0], c[1], c[2])).collect();
    (vertices, indices)
}

/// A variant of the default head: other parameters, the skin (and, if `parts`, the eyes) re-meshed by vertex
/// clustering at `cell_mm` (no loop, index or vertex of the generated mesh survives), then scaled to `units`, turned
/// by `turn` and moved by `offset` (file units), written as OBJ with its parts as groups.
pub struct Variant {
    pub name: &'static str,
    pub settings: &'static [&'static str],
    pub cell_mm: f32,
    pub units: &'static str,
    pub turn: Quat,
    pub offset: Vec3,
    pub eyes: bool,
    /// Vertices of a simple body under the head (0: none).
    pub body_vertices: usize,
}

pub fn variant_head(v: &Variant) -> TestHead {
    variant_head_with(v, None, false)
}

/// [`variant_head`] as a mask whose mouth is open by `filled_mouth_open_jaw` (FAP 3) and filled flat, and whose
/// eyes are filled as a scanner sees them (`filled_eyes`).
pub fn variant_head_with(v: &Variant, filled_mouth_open_jaw: Option<f32>, filled_eyes: bool) -> TestHead {
    let units = match v.units {
        "m" => hypoface_import::Units::M,
        "dm" => hypoface_import::Units::Dm,
        "cm" => hypoface_import::Units::Cm,
        _ => hypoface_import::Units::Mm,
    };
    let built = hypoface_import::test_heads::variant_head(&hypoface_import::test_heads::VariantSpec {
        settings: v.settings.iter().map(|s| s.to_string()).collect(),
        cell_mm: v.cell_mm,
        units,
        turn: v.turn,
        offset: v.offset,
        eyes: v.eyes,
        body_vertices: v.body_vertices,
        levels: 2,
        filled_mouth_open_jaw,
        filled_eyes,
    })
    .expect("variant head");
    let file = cache_dir().join(format!("variant-{}.obj", v.name));
    // Tests running at once build the same variant: each writes its own copy and renames it into place, so that no
    // test reads another's half-written file.
    let own = file.with_extension(format!("obj.{}.{:?}", std::process::id(), std::thread::current().id()));
    std::fs::write(&own, built.obj).expect("write variant");
    std::fs::rename(&own, &file).expect("rename variant");
    TestHead {
        name: v.name.into(),
        file,
        truth: built.truth,
        ens0: built.ens0,
        units: v.units,
    }
}

/// Errors in ENS0 over [`MEASURED`] (the points the truth has): (median, max, worst point).
pub fn errors(head: &TestHead, found: &BTreeMap<FeaturePointId, Vec3>) -> (f32, f32, String, Vec<(String, f32)>) {
    let mut per: Vec<(String, f32)> = MEASURED
        .iter()
        .filter_map(|n| {
            let t = head.truth.get(&id(n))?;
            let f = found.get(&id(n))?;
            Some((n.to_string(), (*f - *t).length() / head.ens0))
        })
        .collect();
    let mut e: Vec<f32> = per.iter().map(|p| p.1).collect();
    e.sort_by(f32::total_cmp);
    let median = e[e.len() / 2];
    per.sort_by(|a, b| b.1.total_cmp(&a.1));
    (median, per[0].1, per[0].0.clone(), per)
}

/// A head as a glTF binary with `KHR_mesh_quantization`: positions as normalized u16 in the unit cube, put back to
/// size by the node's scale and translation under a parent node turned by `turn` (file units: metres).
pub fn quantized_glb(head: &TestHead, path: &Path, turn: Quat) {
    let scene = hypoface_import::Scene::read(&head.file).expect("read variant");
    let mut json_nodes = vec![serde_json::json!({
        "name": "Armature",
        "rotation": [turn.x, turn.y, turn.z, turn.w],
        "children": (1..=scene.meshes.len()).collect::<Vec<_>>()
    })];
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut meshes) = (Vec::new(), Vec::new(), Vec::new());
    for (i, m) in scene.meshes.iter().enumerate() {
        let lo = m.positions.iter().fold(Vec3::splat(f32::INFINITY), |a, p| a.min(*p));
        let hi = m
            .positions
            .iter()
            .fold(Vec3::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
        let size = (hi - lo).max(Vec3::splat(1e-6));
        let start = bin.len();
        for p in &m.positions {
            let q = (*p - lo) / size;
            for c in [q.x, q.y, q.z] {
                bin.extend_from_slice(&((c.clamp(0.0, 1.0) * 65535.0).round() as u16).to_le_bytes());
            }
            bin.extend_from_slice(&[0, 0]); // 4-byte aligned elements
        }
        views.push(
            serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start, "byteStride": 8}),
        );
        accessors.push(serde_json::json!({
            "bufferView": views.len() - 1, "componentType": 5123, "normalized": true, "count": m.positions.len(),
            "type": "VEC3", "min": [0.0, 0.0, 0.0], "max": [1.0, 1.0, 1.0]
        }));
        let start = bin.len();
        for t in &m.triangles {
            for v in t {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
        views.push(serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start}));
        accessors.push(serde_json::json!({
            "bufferView": views.len() - 1, "componentType": 5125, "count": m.triangles.len() * 3, "type": "SCALAR"
        }));
        meshes.push(serde_json::json!({"name": m.name, "primitives": [{
            "attributes": {"POSITION": accessors.len() - 2}, "indices": accessors.len() - 1
        }]}));
        json_nodes.push(serde_json::json!({
            "name": m.name, "mesh": i, "scale": [size.x, size.y, size.z], "translation": [lo.x, lo.y, lo.z]
        }));
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "hypoface tests"},
        "extensionsUsed": ["KHR_mesh_quantization"],
        "extensionsRequired": ["KHR_mesh_quantization"],
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": json_nodes,
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    std::fs::write(path, glb_bytes(&serde_json::to_vec(&json).expect("json"), &bin)).expect("write glb");
}

pub use hypoface_import::test_heads::glb_bytes;

/// Runs gltfpack (meshoptimizer's glTF packer, npm `gltfpack` 1.3.0, MIT; fetched into the ignored cache, checksum
/// checked) on `input` with `args`, writing `output`.
pub fn gltfpack(input: &Path, output: &Path, args: &[&str]) {
    let dir = cache_dir();
    let tgz = dir.join("gltfpack-1.3.0.tgz");
    if !tgz.exists() {
        let ok = Command::new("npm")
            .args(["pack", "gltfpack@1.3.0", "--loglevel=error", "--pack-destination"])
            .arg(&dir)
            .status()
            .expect("run npm (Node.js is installed by ./run)");
        assert!(ok.success(), "npm pack gltfpack failed");
    }
    let sum = Command::new("sha256sum").arg(&tgz).output().expect("sha256sum");
    assert!(
        String::from_utf8_lossy(&sum.stdout)
            .starts_with("56e6e7c435e347b32980767826ab425fdff2339ba3250c6e900f612460ae9839"),
        "gltfpack-1.3.0.tgz has another checksum than the pinned one"
    );
    let unpacked = dir.join("gltfpack-1.3.0");
    if !unpacked.join("package/cli.js").exists() {
        std::fs::create_dir_all(&unpacked).expect("create the gltfpack folder");
        let ok = Command::new("tar")
            .arg("-xzf")
            .arg(&tgz)
            .arg("-C")
            .arg(&unpacked)
            .status()
            .expect("run tar");
        assert!(ok.success());
    }
    let out = Command::new("node")
        .arg(unpacked.join("package/cli.js"))
        .arg("-i")
        .arg(input)
        .arg("-o")
        .arg(output)
        .args(args)
        .output()
        .expect("run node");
    assert!(
        out.status.success(),
        "gltfpack {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A GLB's binary chunk being built: each `view` appends bytes (4-byte aligned) and its bufferView.
#[derive(Default)]
pub struct GlbBin {
    pub bin: Vec<u8>,
    pub views: Vec<serde_json::Value>,
}

impl GlbBin {
    /// Appends `bytes` as a bufferView; returns its index.
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let start = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views
            .push(serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": bytes.len()}));
        self.views.len() - 1
    }
}

/// How many of 200 damaged copies of a glTF binary the reader refuses: each with a byte of its binary chunk (the
/// compressed streams) flipped, every third also cut short. None may panic; a flipped byte in an entropy-coded or
/// delta stream may still decode (to other numbers), so not every one is refused.
pub fn refused_when_damaged(bytes: &[u8]) -> usize {
    let json_len = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
    let bin = 20 + json_len + 8;
    (0..200usize)
        .filter(|k| {
            let mut b = bytes.to_vec();
            let at = bin + (k * 7919) % (b.len() - bin);
            b[at] ^= 0x5a;
            if k % 3 == 0 {
                b.truncate(bin + (k * 104_729) % (b.len() - bin));
            }
            hypoface_import::Scene::from_bytes("damaged.glb", &b).is_err()
        })
        .count()
}
