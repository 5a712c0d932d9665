//! A face as a glTF 2.0 binary (`.glb`): its mesh with blend shapes as morph targets, and optionally a performance as
//! an animation (morph-target weights for the face, node rotations for the head, the jaw and the eyes).
//!
//! glTF's conventions: metres, +y up, the front along +z. MPEG-4's frame (x the face's own left, y up, z out of the
//! face) is already glTF's, so only the unit changes ([`GltfOptions::metres_per_unit`]).
//!
//! The node tree: `head` (at the head's pivot, [`fap_codec::FaceGeometry::head_pivot`]; the skin, the upper teeth,
//! the mouth cavity) with children `jaw` (at the jaw hinge: lower teeth, tongue), `eye_left` and `eye_right` (at the
//! eyeball centres). Each node's mesh is stored relative to the node, so a node's rotation turns its part about the
//! pivot the FAP model turns it about. Every mesh has one primitive with vertex colours (`COLOR_0`, linear RGB of
//! the face's materials) and, where it has shapes, every shape as a morph target (sparse where the shape moves few
//! of the mesh's vertices), named in `mesh.extras.targetNames`.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{Quat, Vec3};
use hypoface_core::{JAW_GROUP, LEFT_EYE_GROUP, RIGHT_EYE_GROUP};
use serde_json::{Value, json};

use crate::{BlendShapes, Error, Face, Performance, WeightTrack};

/// How a glTF file is written.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfOptions {
    /// Metres per model unit (0.001 for a head in millimetres, as the default head is).
    pub metres_per_unit: f32,
    /// The jaw's and the eyes' motion: `true` by their nodes' rotations (their meshes then carry no morph targets;
    /// an animation turns the nodes), `false` inside the morph targets as well (a drop-in blend-shape avatar: a rig
    /// that sets `jawOpen` opens the teeth too).
    pub rigid_parts_by_nodes: bool,
    /// The scene's name.
    pub name: String,
}

impl Default for GltfOptions {
    fn default() -> Self {
        GltfOptions {
            metres_per_unit: 0.001,
            rigid_parts_by_nodes: false,
            name: "hypoface".into(),
        }
    }
}

/// A performance as glTF keyframes: one key per FAP frame and a last one at the end of the audio, so the clip lasts
/// as long as the sound.
#[derive(Clone, Debug, PartialEq)]
pub struct GltfAnimation {
    /// The clip's name.
    pub name: String,
    /// Key times (seconds, increasing).
    pub times_s: Vec<f32>,
    /// Per key, one weight per shape (the [`BlendShapes`] order).
    pub weights: Vec<Vec<f32>>,
    /// Per key, the head's rotation (FAPs 48–50).
    pub head: Vec<Quat>,
    /// Per key, the jaw's rotation about its hinge (FAP 3).
    pub jaw: Vec<Quat>,
    /// Per key, the left eyeball's rotation in head space (FAPs 23, 25).
    pub eye_left: Vec<Quat>,
    /// Per key, the right eyeball's rotation (FAPs 24, 26).
    pub eye_right: Vec<Quat>,
}

impl GltfAnimation {
    /// The keys of `performance` on `face`: the shapes' weights from `track` (matched by name; shapes the track does
    /// not name stay 0), the rotations from each frame's FAPs.
    pub fn from_performance(
        face: &Face,
        performance: &Performance,
        shapes: &BlendShapes,
        track: &WeightTrack,
    ) -> GltfAnimation {
        let fps = f64::from(performance.stream.fps);
        let columns: Vec<Option<usize>> = shapes
            .names
            .iter()
            .map(|n| track.names.iter().position(|m| m == n))
            .collect();
        let mut a = GltfAnimation {
            name: performance.title.chars().take(64).collect(),
            times_s: Vec::new(),
            weights: Vec::new(),
            head: Vec::new(),
            jaw: Vec::new(),
            eye_left: Vec::new(),
            eye_right: Vec::new(),
        };
        for (k, frame) in performance.stream.frames.iter().enumerate() {
            let pose = face.geometry.apply(frame);
            a.times_s.push((k as f64 / fps) as f32);
            a.weights.push(
                columns
                    .iter()
                    .map(|c| {
                        c.and_then(|c| track.frames.get(k)?.get(c).copied())
                            .unwrap_or(0.0)
                            .clamp(0.0, 1.0)
                    })
                    .collect(),
            );
            a.head.push(pose.head_rotation.normalize());
            a.jaw.push(Quat::from_rotation_x(pose.jaw_rotation_rad));
            a.eye_left.push(pose.left_eye_rotation.normalize());
            a.eye_right.push(pose.right_eye_rotation.normalize());
        }
        let frames_s = performance.stream.frames.len() as f64 / fps;
        let audio_s = if performance.samples.is_empty() || performance.sample_rate == 0 {
            frames_s
        } else {
            performance.samples.len() as f64 / f64::from(performance.sample_rate)
        };
        // The last key holds the last frame to the end of the sound.
        let end = audio_s as f32;
        if a.times_s.last().is_some_and(|&t| end > t) {
            a.times_s.push(end);
            for v in [&mut a.head, &mut a.jaw, &mut a.eye_left, &mut a.eye_right] {
                let last = v[v.len() - 1];
                v.push(last);
            }
            let last = a.weights[a.weights.len() - 1].clone();
            a.weights.push(last);
        }
        a
    }

    /// The clip's length (seconds).
    pub fn duration_s(&self) -> f32 {
        self.times_s.last().copied().unwrap_or(0.0)
    }
}

struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    /// A buffer view of zeros (its view index and length in bytes): the base of every sparse or empty morph target
    /// (the spec lets such an accessor go without one, but readers such as the `gltf` crate, and so Bevy, need it).
    zeros: Option<(usize, usize)>,
}

impl Builder {
    fn view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }

    /// A view of at least `bytes` zero bytes.
    fn zero_view(&mut self, bytes: usize) -> usize {
        match self.zeros {
            Some((view, len)) if len >= bytes => view,
            _ => {
                // Shared by many accessors, so it states its stride (the validator requires it) and its target.
                let view = self.view(&vec![0u8; bytes], Some(34962));
                self.views[view]["byteStride"] = json!(12);
                self.zeros = Some((view, bytes));
                view
            }
        }
    }

    fn accessor(&mut self, a: Value) -> usize {
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    /// A float VEC3/VEC2/VEC4/SCALAR accessor over `data` (`width` floats per element), with min/max when asked.
    fn floats(&mut self, data: &[f32], width: usize, target: Option<u32>, minmax: bool) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = self.view(&bytes, target);
        let mut a =
            json!({"bufferView": view, "componentType": 5126, "count": data.len() / width, "type": kind(width)});
        if minmax {
            let (mn, mx) = bounds(data, width);
            a["min"] = json!(mn);
            a["max"] = json!(mx);
        }
        self.accessor(a)
    }
}

fn kind(width: usize) -> &'static str {
    match width {
        1 => "SCALAR",
        2 => "VEC2",
        3 => "VEC3",
        _ => "VEC4",
    }
}

fn bounds(data: &[f32], width: usize) -> (Vec<f32>, Vec<f32>) {
    let mut mn = vec![f32::MAX; width];
    let mut mx = vec![f32::MIN; width];
    for e in data.chunks_exact(width) {
        for (i, &x) in e.iter().enumerate() {
            mn[i] = mn[i].min(x);
            mx[i] = mx[i].max(x);
        }
    }
    if data.is_empty() {
        (vec![0.0; width], vec![0.0; width])
    } else {
        (mn, mx)
    }
}

/// The parts the file splits a face into: (node name, which rigid groups it holds, its pivot).
fn part_of(group: u32) -> usize {
    match group {
        JAW_GROUP => 1,
        LEFT_EYE_GROUP => 2,
        RIGHT_EYE_GROUP => 3,
        _ => 0,
    }
}

const PART_NAMES: [&str; 4] = ["head", "jaw", "eye_left", "eye_right"];

/// The `.glb` bytes of `face` with `shapes` as morph targets and, when given, `animation` as its clip.
pub fn write_glb(
    face: &Face,
    shapes: &BlendShapes,
    animation: Option<&GltfAnimation>,
    options: &GltfOptions,
) -> Result<Vec<u8>, Error> {
    let m = options.metres_per_unit;
    if !(m.is_finite() && m > 0.0) {
        return Err(Error::InvalidArgument(format!(
            "metres per unit must be positive, not {m}"
        )));
    }
    if let Some(a) = animation {
        let n = a.times_s.len();
        let ok = n > 0
            && [
                a.head.len(),
                a.jaw.len(),
                a.eye_left.len(),
                a.eye_right.len(),
                a.weights.len(),
            ]
            .iter()
            .all(|&l| l == n)
            && a.weights.iter().all(|w| w.len() == shapes.len())
            && a.times_s.windows(2).all(|t| t[1] > t[0])
            && a.times_s.iter().all(|t| t.is_finite() && *t >= 0.0);
        if !ok {
            return Err(Error::InvalidArgument(
                "the animation needs one increasing time, weight row (one weight per shape) and rotation per key"
                    .into(),
            ));
        }
    }
    let mesh = &face.mesh;
    let g = &face.geometry;
    let pivots = [g.head_pivot, g.jaw_hinge, g.left_eye_center, g.right_eye_center];
    let neutral = face.neutral_positions()?;
    let normals = face.normals(&neutral)?;
    let colors = mesh.vertex_colors();
    // Triangles to parts: a triangle whose three vertices share a rigid part goes to it, any other to the head.
    let mut tris: [Vec<[u32; 3]>; 4] = Default::default();
    for t in &mesh.triangles {
        let p = t.map(|v| part_of(mesh.rigid_groups[v as usize]));
        let part = if p[0] == p[1] && p[1] == p[2] { p[0] } else { 0 };
        tris[part].push(*t);
    }
    let mut b = Builder {
        bin: Vec::new(),
        views: Vec::new(),
        accessors: Vec::new(),
        zeros: None,
    };
    // One view of zeros as long as the largest part's positions, made before any sparse target needs it.
    let largest = tris
        .iter()
        .map(|t| t.iter().flatten().collect::<std::collections::BTreeSet<_>>().len())
        .max()
        .unwrap_or(0);
    if !shapes.is_empty() && largest > 0 {
        b.zero_view(largest * 12);
    }
    let mut meshes = Vec::new();
    let mut nodes: Vec<Value> = Vec::new();
    let mut node_of_part: [Option<usize>; 4] = [None; 4];
    let mut morphed_nodes = Vec::new();
    for part in 0..4 {
        if tris[part].is_empty() {
            continue;
        }
        // The part's vertices in increasing global order (so sparse indices increase with the global ones).
        let mut local: BTreeMap<u32, u32> = BTreeMap::new();
        for t in &tris[part] {
            for &v in t {
                local.insert(v, 0);
            }
        }
        for (i, x) in local.values_mut().enumerate() {
            *x = i as u32;
        }
        let order: Vec<u32> = local.keys().copied().collect();
        let pivot = pivots[part];
        let pos: Vec<f32> = order
            .iter()
            .flat_map(|&v| ((neutral[v as usize] - pivot) * m).to_array())
            .collect();
        // A vertex whose triangles all have no area (an imported mesh's sealed lip edge) has no normal: glTF wants a
        // unit one, so it faces out of the face.
        let nor: Vec<f32> = order
            .iter()
            .flat_map(|&v| {
                let n = normals[v as usize];
                if n.is_finite() && n.length_squared() > 0.0 {
                    n
                } else {
                    Vec3::Z
                }
                .to_array()
            })
            .collect();
        let col: Vec<f32> = order.iter().flat_map(|&v| colors[v as usize].to_array()).collect();
        let idx: Vec<u8> = tris[part]
            .iter()
            .flat_map(|t| t.map(|v| local[&v]))
            .flat_map(u32::to_le_bytes)
            .collect();
        let ap = b.floats(&pos, 3, Some(34962), true);
        let an = b.floats(&nor, 3, Some(34962), false);
        let ac = b.floats(&col, 3, Some(34962), false);
        let iv = b.view(&idx, Some(34963));
        let ai = b.accessor(json!({"bufferView": iv, "componentType": 5125, "count": idx.len() / 4, "type": "SCALAR"}));
        let mut prim = json!({
            "attributes": {"POSITION": ap, "NORMAL": an, "COLOR_0": ac},
            "indices": ai,
            "material": 0,
        });
        let with_targets = !shapes.is_empty() && (part == 0 || !options.rigid_parts_by_nodes);
        let mut mesh_json = json!({"name": PART_NAMES[part], "primitives": []});
        if with_targets {
            let targets: Vec<Value> = shapes
                .deltas
                .iter()
                .enumerate()
                .map(|(i, d)| {
                    let position = morph_accessor(&mut b, d, &local, m, true);
                    let normals = shapes.normal_deltas.get(i).map_or(&[][..], Vec::as_slice);
                    let normal = morph_accessor(&mut b, normals, &local, 1.0, false);
                    json!({"POSITION": position, "NORMAL": normal})
                })
                .collect();
            prim["targets"] = json!(targets);
            mesh_json["extras"] = json!({"targetNames": shapes.names});
            mesh_json["weights"] = json!(vec![0.0f32; shapes.len()]);
        }
        mesh_json["primitives"] = json!([prim]);
        meshes.push(mesh_json);
        let translation = if part == 0 { pivot } else { pivot - g.head_pivot } * m;
        nodes.push(json!({"name": PART_NAMES[part], "mesh": meshes.len() - 1, "translation": translation.to_array()}));
        node_of_part[part] = Some(nodes.len() - 1);
        if with_targets {
            morphed_nodes.push(nodes.len() - 1);
        }
    }
    let Some(root) = node_of_part[0] else {
        return Err(Error::InvalidFace(
            "the face has no triangles outside its rigid parts".into(),
        ));
    };
    let children: Vec<usize> = node_of_part[1..].iter().flatten().copied().collect();
    if !children.is_empty() {
        nodes[root]["children"] = json!(children);
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": "hypoface", "extras": {"units": "metres", "axes": "+y up, the face looking along +z"}},
        "scene": 0,
        "scenes": [{"name": options.name, "nodes": [root]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": [{"name": "face", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 1.0, 1.0, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}, "doubleSided": true}],
    });
    if let Some(a) = animation {
        let input = b.floats(&a.times_s, 1, None, true);
        let mut samplers = Vec::new();
        let mut channels = Vec::new();
        if !shapes.is_empty() && !morphed_nodes.is_empty() {
            let flat: Vec<f32> = a.weights.iter().flatten().copied().collect();
            let output = b.floats(&flat, 1, None, false);
            samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
            for &n in &morphed_nodes {
                channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": n, "path": "weights"}}));
            }
        }
        let mut rotate = |part: usize, q: &[Quat], samplers: &mut Vec<Value>, b: &mut Builder| {
            if let Some(n) = node_of_part[part] {
                let flat: Vec<f32> = q.iter().flat_map(|q| q.to_array()).collect();
                let output = b.floats(&flat, 4, None, false);
                samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
                channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": n, "path": "rotation"}}));
            }
        };
        rotate(0, &a.head, &mut samplers, &mut b);
        if options.rigid_parts_by_nodes {
            rotate(1, &a.jaw, &mut samplers, &mut b);
            rotate(2, &a.eye_left, &mut samplers, &mut b);
            rotate(3, &a.eye_right, &mut samplers, &mut b);
        }
        doc["animations"] = json!([{"name": a.name, "samplers": samplers, "channels": channels}]);
    }
    while !b.bin.len().is_multiple_of(4) {
        b.bin.push(0);
    }
    doc["accessors"] = json!(b.accessors);
    doc["bufferViews"] = json!(b.views);
    doc["buffers"] = json!([{"byteLength": b.bin.len()}]);
    let mut js = serde_json::to_vec(&doc)
        .map_err(|e| Error::InvalidArgument(format!("the glTF document could not be written: {e}")))?;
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
    Ok(out)
}

/// One shape's POSITION (`minmax`, scaled by `m`) or NORMAL target over a part's vertices (`local`: global → local
/// index): sparse where it changes fewer than three quarters of them (over the view of zeros), dense otherwise, the
/// view of zeros where it changes none. POSITION's min/max hold over every element, the zeros included, as the
/// validator checks.
fn morph_accessor(b: &mut Builder, deltas: &[(u32, Vec3)], local: &BTreeMap<u32, u32>, m: f32, minmax: bool) -> usize {
    let n = local.len();
    let moved: Vec<(u32, [f32; 3])> = deltas
        .iter()
        .filter_map(|(v, d)| local.get(v).map(|&l| (l, (*d * m).to_array())))
        .collect();
    let with_bounds = |mut a: Value, mn: &[f32], mx: &[f32]| {
        if minmax {
            a["min"] = json!(mn);
            a["max"] = json!(mx);
        }
        a
    };
    if moved.is_empty() {
        let zeros = b.zero_view(n * 12);
        let a = json!({"bufferView": zeros, "componentType": 5126, "count": n, "type": "VEC3"});
        return b.accessor(with_bounds(a, &[0.0; 3], &[0.0; 3]));
    }
    let values: Vec<f32> = moved.iter().flat_map(|x| x.1).collect();
    let (mut mn, mut mx) = bounds(&values, 3);
    if moved.len() < n {
        for i in 0..3 {
            mn[i] = mn[i].min(0.0);
            mx[i] = mx[i].max(0.0);
        }
    }
    if moved.len() * 4 < n * 3 {
        let idx: Vec<u8> = moved.iter().flat_map(|x| x.0.to_le_bytes()).collect();
        let vals: Vec<u8> = values.iter().flat_map(|f| f.to_le_bytes()).collect();
        let zeros = b.zero_view(n * 12);
        let iv = b.view(&idx, None);
        let vv = b.view(&vals, None);
        let a = json!({
            "bufferView": zeros, "componentType": 5126, "count": n, "type": "VEC3",
            "sparse": {"count": moved.len(), "indices": {"bufferView": iv, "componentType": 5125}, "values": {"bufferView": vv}},
        });
        b.accessor(with_bounds(a, &mn, &mx))
    } else {
        let mut dense = vec![0.0f32; n * 3];
        for (l, d) in &moved {
            dense[*l as usize * 3..*l as usize * 3 + 3].copy_from_slice(d);
        }
        let bytes: Vec<u8> = dense.iter().flat_map(|f| f.to_le_bytes()).collect();
        let view = b.view(&bytes, Some(34962));
        let a = json!({"bufferView": view, "componentType": 5126, "count": n, "type": "VEC3"});
        b.accessor(with_bounds(a, &mn, &mx))
    }
}

/// [`write_glb`] into `path`, whole or not at all (a temporary file beside it is renamed into place).
pub fn write_glb_file(
    path: &Path,
    face: &Face,
    shapes: &BlendShapes,
    animation: Option<&GltfAnimation>,
    options: &GltfOptions,
) -> Result<(), Error> {
    let bytes = write_glb(face, shapes, animation, options)?;
    crate::weights::write_whole(path, &bytes)
}
