//! A glTF 2.0 binary (`.glb`) writer for the head: one node and mesh per part, a primitive per material, positions,
//! smooth normals, UVs and u32 indices. Deterministic bytes. glTF's unit is the metre: the head's millimetres are
//! written as metres ([`METRES_PER_MM`]); the axes need no change (MPEG-4's x = the face's left, y up, z out of the
//! face is glTF's +x, +y up, front along +z).

use std::collections::BTreeMap;

use glam::Vec3;
use serde_json::{Value, json};

use crate::Head;

/// glTF is in metres, the head in millimetres.
pub const METRES_PER_MM: f32 = 0.001;

fn material_color(name: &str) -> [f32; 4] {
    match name {
        "skin" => [0.80, 0.55, 0.42, 1.0],
        "lips" => [0.62, 0.27, 0.26, 1.0],
        "eye_white" => [0.92, 0.92, 0.90, 1.0],
        "iris" => [0.22, 0.32, 0.45, 1.0],
        "pupil" => [0.02, 0.02, 0.02, 1.0],
        "teeth" => [0.92, 0.90, 0.82, 1.0],
        "gums" => [0.75, 0.30, 0.32, 1.0],
        "tongue" => [0.72, 0.30, 0.30, 1.0],
        "conjunctiva" => [0.78, 0.42, 0.40, 1.0],
        _ => [0.35, 0.08, 0.08, 1.0],
    }
}

struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
}

impl Builder {
    fn push(&mut self, bytes: &[u8], target: u32) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let offset = self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views
            .push(json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}));
        self.views.len() - 1
    }

    fn accessor(
        &mut self,
        view: usize,
        component: u32,
        count: usize,
        ty: &str,
        minmax: Option<(Vec<f32>, Vec<f32>)>,
    ) -> usize {
        let mut a = json!({"bufferView": view, "componentType": component, "count": count, "type": ty});
        if let Some((mn, mx)) = minmax {
            a["min"] = json!(mn);
            a["max"] = json!(mx);
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }
}

/// The `.glb` bytes of `head` with `normals`.
pub fn write_glb(head: &Head, normals: &[Vec3]) -> Vec<u8> {
    let m = &head.mesh;
    let mut b = Builder {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
    };
    let mut materials: Vec<String> = Vec::new();
    let mut meshes = Vec::new();
    let mut nodes = Vec::new();
    // Mesh name → (material → triangles), in a fixed order.
    let mut groups: BTreeMap<&str, BTreeMap<&str, Vec<[u32; 3]>>> = BTreeMap::new();
    for s in &m.submeshes {
        for t in &s.triangles() {
            let lip = t.iter().all(|&v| {
                matches!(
                    m.parts[v as usize],
                    hypoface_core::PartLabel::UpperLip | hypoface_core::PartLabel::LowerLip
                )
            });
            let material = if s.material == "skin" && lip {
                "lips"
            } else {
                s.material
            };
            let mesh = match s.name {
                "eye_white" | "iris" | "pupil" => "eyes",
                "teeth" | "gums" => "teeth",
                "lid_tuck" => "skin",
                n => n,
            };
            groups.entry(mesh).or_default().entry(material).or_default().push(*t);
        }
    }
    for (mesh_name, mats) in &groups {
        let mut prims = Vec::new();
        for (mat, tris) in mats {
            let mut local: BTreeMap<u32, u32> = BTreeMap::new();
            let mut order = Vec::new();
            for t in tris {
                for &v in t {
                    if let std::collections::btree_map::Entry::Vacant(e) = local.entry(v) {
                        e.insert(order.len() as u32);
                        order.push(v);
                    }
                }
            }
            let pos: Vec<[f32; 3]> = order
                .iter()
                .map(|&v| (m.positions[v as usize] * METRES_PER_MM).to_array())
                .collect();
            let nor: Vec<[f32; 3]> = order.iter().map(|&v| normals[v as usize].to_array()).collect();
            let uv: Vec<[f32; 2]> = order.iter().map(|&v| m.uvs[v as usize]).collect();
            let idx: Vec<u32> = tris.iter().flat_map(|t| t.map(|v| local[&v])).collect();
            let (mut mn, mut mx) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
            for p in &pos {
                mn = mn.min(Vec3::from_array(*p));
                mx = mx.max(Vec3::from_array(*p));
            }
            let flat = |v: &[[f32; 3]]| v.iter().flatten().flat_map(|f| f.to_le_bytes()).collect::<Vec<u8>>();
            let vp = b.push(&flat(&pos), 34962);
            let ap = b.accessor(
                vp,
                5126,
                pos.len(),
                "VEC3",
                Some((mn.to_array().to_vec(), mx.to_array().to_vec())),
            );
            let vn = b.push(&flat(&nor), 34962);
            let an = b.accessor(vn, 5126, nor.len(), "VEC3", None);
            let uvb: Vec<u8> = uv.iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
            let vu = b.push(&uvb, 34962);
            let au = b.accessor(vu, 5126, uv.len(), "VEC2", None);
            let ib: Vec<u8> = idx.iter().flat_map(|i| i.to_le_bytes()).collect();
            let vi = b.push(&ib, 34963);
            let ai = b.accessor(vi, 5125, idx.len(), "SCALAR", None);
            let mi = match materials.iter().position(|x| x == mat) {
                Some(i) => i,
                None => {
                    materials.push(mat.to_string());
                    materials.len() - 1
                }
            };
            prims.push(
                json!({"attributes": {"POSITION": ap, "NORMAL": an, "TEXCOORD_0": au}, "indices": ai, "material": mi}),
            );
        }
        meshes.push(json!({"name": mesh_name, "primitives": prims}));
        nodes.push(json!({"name": mesh_name, "mesh": meshes.len() - 1}));
    }
    let mats: Vec<Value> = materials
        .iter()
        .map(|n| json!({"name": n, "pbrMetallicRoughness": {"baseColorFactor": material_color(n), "metallicFactor": 0.0, "roughnessFactor": 0.6}}))
        .collect();
    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    let doc = json!({
        "asset": {"version": "2.0", "generator": "hypoface-head-gen"},
        "scene": 0,
        "scenes": [{"name": "hypoface default head", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": mats,
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    let mut js = serde_json::to_vec(&doc).unwrap_or_default();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let total = 12 + 8 + js.len() + 8 + b.bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(b.bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&b.bin);
    out
}
