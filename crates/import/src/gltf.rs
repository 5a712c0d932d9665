//! glTF 2.0 (`.gltf` with its buffers, `.glb`): the default scene's node tree with its transforms, every triangle
//! primitive's positions and indices (float or `KHR_mesh_quantization`'s normalized and integer positions, sparse
//! accessors), base colours, vertex colours (`COLOR_0`, base-colour textures sampled at `TEXCOORD_n`), morph
//! targets' positions, and skins: a skinned primitive is posed by its joints at the file's pose (linear blend of
//! joint world × inverse bind matrices by `JOINTS_0`/`WEIGHTS_0`), as a viewer shows it.
//!
//! Reference: the glTF 2.0 specification (Khronos), sections 3.6 (binary data), 3.7 (geometry), 4.4 (GLB).

use std::path::Path;

use glam::{Mat4, Quat, Vec3};
use serde_json::Value;

use crate::ImportError;
use crate::scene::{MAX_TRIANGLES, MAX_VERTICES, Scene, SceneMesh, unique_names};

/// Extensions a file may require that the importer reads (or may ignore without changing the geometry).
const UNDERSTOOD: &[&str] = &[
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_draco_mesh_compression",
    "KHR_materials_unlit",
    "KHR_materials_emissive_strength",
    "KHR_materials_ior",
    "KHR_materials_specular",
    "KHR_materials_transmission",
    "KHR_materials_volume",
    "KHR_materials_clearcoat",
    "KHR_materials_sheen",
    "KHR_texture_transform",
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "EXT_texture_avif",
];

struct Reader<'a> {
    file: &'a str,
    /// Where external buffers and images are looked for.
    dir: Option<&'a Path>,
    json: Value,
    buffers: Vec<Vec<u8>>,
    /// bufferViews decoded from `EXT_meshopt_compression` (by view index), with their element stride.
    decoded: Vec<Option<(Vec<u8>, usize)>>,
    /// Accessors decoded from `KHR_draco_mesh_compression` streams.
    draco: crate::draco::DracoAccessors,
    /// Images decoded so far (by image index), or why one cannot be drawn: each is decoded once however many
    /// primitives' materials use it.
    images: std::cell::RefCell<std::collections::HashMap<usize, Result<std::rc::Rc<crate::texture::Image>, String>>>,
}

/// The two meshopt extensions: the vendor one and Khronos' (the same JSON; its attribute streams may also be
/// version 1, and it adds the COLOR filter).
const MESHOPT: [&str; 2] = ["EXT_meshopt_compression", "KHR_meshopt_compression"];

/// A bufferView's meshopt extension object, and which of the two it is.
fn meshopt_extension(def: &Value) -> Option<(&'static str, &Value)> {
    MESHOPT
        .iter()
        .find_map(|name| def.pointer(&format!("/extensions/{name}")).map(|e| (*name, e)))
}

/// The most bytes all meshopt-compressed bufferViews of a file may decode to.
const MAX_DECODED_BYTES: usize = 1 << 31;

fn err(file: &str, at: impl Into<String>, message: impl Into<String>) -> ImportError {
    ImportError::Parse {
        file: file.into(),
        at: at.into(),
        message: message.into(),
    }
}

/// Reads a glTF or GLB file's bytes; `dir` is where external buffers are looked for.
pub(crate) fn read_gltf(file: &str, bytes: &[u8], dir: Option<&Path>) -> Result<Scene, ImportError> {
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") {
        split_glb(file, bytes)?
    } else {
        (bytes, None)
    };
    let json: Value = serde_json::from_slice(json_bytes).map_err(|e| {
        err(
            file,
            format!("JSON line {} column {}", e.line(), e.column()),
            format!("{e} (a glTF 2.0 JSON document was expected)"),
        )
    })?;
    let version = json.pointer("/asset/version").and_then(Value::as_str).unwrap_or("");
    if !version.starts_with('2') {
        return Err(err(
            file,
            "asset.version",
            format!("version {version:?}; glTF 2.0 was expected"),
        ));
    }
    for ext in json
        .get("extensionsRequired")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .filter_map(Value::as_str)
    {
        if UNDERSTOOD.contains(&ext) {
            continue;
        }
        let hint = "re-export the file without it";
        return Err(ImportError::UnsupportedExtension {
            file: file.into(),
            extension: ext.into(),
            hint: hint.into(),
        });
    }
    let mut reader = Reader {
        file,
        dir,
        json,
        buffers: Vec::new(),
        decoded: Vec::new(),
        draco: Default::default(),
        images: Default::default(),
    };
    reader.load_buffers(bin)?;
    reader.decode_meshopt()?;
    reader.decode_draco()?;
    reader.scene()
}

/// What `head.glb` (written by [`crate::ImportedHead::write_dir`]) holds: one mesh whose primitives share one vertex
/// list (in the import's order), one primitive per source mesh (`extras.mesh`), colours and morph targets.
pub(crate) struct HeadGlb {
    /// Positions, metres.
    pub positions: Vec<Vec3>,
    /// `COLOR_0`, linear RGB.
    pub colors: Vec<[f32; 3]>,
    /// Each primitive's source mesh index and triangles.
    pub primitives: Vec<(usize, Vec<[u32; 3]>)>,
    /// Morph targets (name, offsets in metres).
    pub targets: Vec<(String, Vec<Vec3>)>,
}

/// Reads `head.glb` as written: the shared vertex list is kept as it is (not split per primitive).
pub(crate) fn read_head_glb(file: &str, bytes: &[u8]) -> Result<HeadGlb, ImportError> {
    let (json_bytes, bin) = split_glb(file, bytes)?;
    let json: Value = serde_json::from_slice(json_bytes).map_err(|e| {
        err(
            file,
            format!("JSON line {} column {}", e.line(), e.column()),
            e.to_string(),
        )
    })?;
    let mut reader = Reader {
        file,
        dir: None,
        json,
        buffers: Vec::new(),
        decoded: Vec::new(),
        draco: Default::default(),
        images: Default::default(),
    };
    reader.load_buffers(bin)?;
    let prims = reader
        .json
        .pointer("/meshes/0/primitives")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let accessors = reader.array("accessors").len();
    let first = prims.first().ok_or_else(|| err(file, "meshes[0]", "no primitives"))?;
    let position = reader
        .index(
            first.pointer("/attributes/POSITION"),
            "meshes[0].primitives[0]",
            "accessors",
            accessors,
        )?
        .ok_or_else(|| err(file, "meshes[0].primitives[0]", "no POSITION"))?;
    let vec3 = |v: Vec<f32>| -> Vec<Vec3> { v.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect() };
    let positions = vec3(reader.read_floats(position, 3)?);
    let colors = match reader.index(
        first.pointer("/attributes/COLOR_0"),
        "meshes[0].primitives[0]",
        "accessors",
        accessors,
    )? {
        Some(c) => reader
            .read_floats(c, 3)?
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect(),
        None => vec![[0.80, 0.55, 0.42]; positions.len()],
    };
    if colors.len() != positions.len() {
        return Err(err(
            file,
            "meshes[0].primitives[0]",
            "COLOR_0 and POSITION differ in count",
        ));
    }
    let mut primitives = Vec::new();
    for (p, prim) in prims.iter().enumerate() {
        let at = format!("meshes[0].primitives[{p}]");
        if prim.pointer("/attributes/POSITION") != first.pointer("/attributes/POSITION") {
            return Err(err(
                file,
                &at,
                "every primitive of head.glb shares the first one's POSITION",
            ));
        }
        let mesh = prim.pointer("/extras/mesh").and_then(Value::as_u64).unwrap_or(0) as usize;
        let ia = reader
            .index(prim.get("indices"), &at, "accessors", accessors)?
            .ok_or_else(|| err(file, &at, "no indices"))?;
        let indices = reader.read_indices(ia, positions.len())?;
        primitives.push((mesh, indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()));
    }
    let names = reader.json.pointer("/meshes/0").map(target_names).unwrap_or_default();
    let mut targets = Vec::new();
    for (t, target) in first
        .get("targets")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
    {
        let at = format!("meshes[0].primitives[0].targets[{t}]");
        let ta = reader
            .index(target.get("POSITION"), &at, "accessors", accessors)?
            .ok_or_else(|| err(file, &at, "no POSITION"))?;
        let d = vec3(reader.read_floats(ta, 3)?);
        if d.len() != positions.len() {
            return Err(err(file, &at, "not one offset per vertex"));
        }
        targets.push((names.get(t).cloned().unwrap_or_else(|| format!("target{t}")), d));
    }
    Ok(HeadGlb {
        positions,
        colors,
        primitives,
        targets,
    })
}

/// A glTF mesh's morph target names (`extras.targetNames`, the convention Blender and three.js share).
fn target_names(mesh: &Value) -> Vec<String> {
    mesh.pointer("/extras/targetNames")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .map(|v| v.as_str().unwrap_or("").to_string())
        .collect()
}

/// A GLB container (glTF 2.0 binary) around a JSON chunk and a binary chunk, each padded to 4 bytes.
pub(crate) fn glb_container(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let mut j = json.to_vec();
    while !j.len().is_multiple_of(4) {
        j.push(b' ');
    }
    let mut b = bin.to_vec();
    while !b.len().is_multiple_of(4) {
        b.push(0);
    }
    let total = 12 + 8 + j.len() + if b.is_empty() { 0 } else { 8 + b.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(j.len() as u32).to_le_bytes());
    out.extend_from_slice(&0x4E4F_534Au32.to_le_bytes());
    out.extend_from_slice(&j);
    if !b.is_empty() {
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(&0x004E_4942u32.to_le_bytes());
        out.extend_from_slice(&b);
    }
    out
}

fn split_glb<'a>(file: &str, bytes: &'a [u8]) -> Result<(&'a [u8], Option<&'a [u8]>), ImportError> {
    let u32_at = |o: usize| -> Option<u32> {
        bytes
            .get(o..o + 4)
            .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    };
    let version = u32_at(4).ok_or_else(|| err(file, "byte 4", "the GLB header is truncated"))?;
    if version != 2 {
        return Err(err(
            file,
            "byte 4",
            format!("GLB version {version}; version 2 was expected"),
        ));
    }
    let length = u32_at(8).ok_or_else(|| err(file, "byte 8", "the GLB header is truncated"))? as usize;
    if length > bytes.len() {
        return Err(err(
            file,
            "byte 8",
            format!(
                "the header says {length} bytes but the file has {} (truncated?)",
                bytes.len()
            ),
        ));
    }
    let mut offset = 12;
    let mut json = None;
    let mut bin = None;
    while offset + 8 <= length {
        let chunk_len = u32_at(offset).unwrap_or(0) as usize;
        let kind = u32_at(offset + 4).unwrap_or(0);
        let start = offset + 8;
        let end = start.checked_add(chunk_len).filter(|&e| e <= length).ok_or_else(|| {
            err(
                file,
                format!("byte {offset}"),
                "a chunk runs past the end of the file (truncated?)",
            )
        })?;
        match kind {
            0x4E4F_534A if json.is_none() => json = Some(&bytes[start..end]),
            0x004E_4942 if bin.is_none() => bin = Some(&bytes[start..end]),
            _ => {}
        }
        offset = (end + 3) & !3;
    }
    let json = json.ok_or_else(|| err(file, "byte 12", "the GLB has no JSON chunk"))?;
    Ok((json, bin))
}

fn decode_base64(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes() {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' | b'\n' | b'\r' | b' ' => continue,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
        }
    }
    Some(out)
}

impl Reader<'_> {
    fn array(&self, key: &str) -> &[Value] {
        self.json.get(key).and_then(Value::as_array).map_or(&[], Vec::as_slice)
    }

    fn index(&self, v: Option<&Value>, at: &str, what: &str, len: usize) -> Result<Option<usize>, ImportError> {
        match v {
            None => Ok(None),
            Some(v) => match v.as_u64() {
                Some(i) if (i as usize) < len => Ok(Some(i as usize)),
                _ => Err(err(self.file, at, format!("{v} is not an index into the {len} {what}"))),
            },
        }
    }

    fn load_buffers(&mut self, bin: Option<&[u8]>) -> Result<(), ImportError> {
        let defs = self.array("buffers").to_vec();
        for (i, b) in defs.iter().enumerate() {
            let at = format!("buffers[{i}]");
            let declared = b.get("byteLength").and_then(Value::as_u64).unwrap_or(0) as usize;
            // A meshopt fallback buffer (no data; its views are decoded from compressed ones) reads as empty.
            let fallback = MESHOPT.iter().any(|ext| {
                b.pointer(&format!("/extensions/{ext}/fallback"))
                    .and_then(Value::as_bool)
                    == Some(true)
                    || (b.get("uri").is_none() && i > 0 && self.uses(ext))
            });
            if fallback && b.get("uri").is_none() {
                self.buffers.push(Vec::new());
                continue;
            }
            let data = match b.get("uri").and_then(Value::as_str) {
                None if i == 0 => bin
                    .ok_or_else(|| err(self.file, &at, "no uri and no GLB binary chunk"))?
                    .to_vec(),
                None => return Err(err(self.file, &at, "a buffer without uri that is not the GLB's first")),
                Some(uri) => match resolve_uri(uri, self.dir).map_err(|m| err(self.file, &at, m))? {
                    UriTarget::Data(bytes) => bytes,
                    UriTarget::File(path) => std::fs::read(&path).map_err(|source| ImportError::Io {
                        path: path.display().to_string(),
                        source,
                    })?,
                },
            };
            if data.len() < declared {
                return Err(err(
                    self.file,
                    &at,
                    format!("byteLength {declared} but {} bytes are there (truncated?)", data.len()),
                ));
            }
            self.buffers.push(data);
        }
        Ok(())
    }

    fn uses(&self, ext: &str) -> bool {
        self.array("extensionsUsed").iter().any(|e| e.as_str() == Some(ext))
    }

    /// Decodes every bufferView that `EXT_meshopt_compression` or `KHR_meshopt_compression` compresses
    /// (attributes, triangles, index sequences; with their filters).
    fn decode_meshopt(&mut self) -> Result<(), ImportError> {
        let views = self.array("bufferViews").to_vec();
        self.decoded = vec![None; views.len()];
        let mut total = 0usize;
        for (v, def) in views.iter().enumerate() {
            let Some((name, ext)) = meshopt_extension(def) else {
                continue;
            };
            let at = format!("bufferViews[{v}].extensions.{name}");
            let num = |k: &str| ext.get(k).and_then(Value::as_u64).map(|n| n as usize);
            let buffer = self
                .index(ext.get("buffer"), &at, "buffers", self.buffers.len())?
                .ok_or_else(|| err(self.file, &at, "no buffer"))?;
            let (offset, length) = (num("byteOffset").unwrap_or(0), num("byteLength").unwrap_or(0));
            let (stride, count) = (
                num("byteStride").ok_or_else(|| err(self.file, &at, "no byteStride"))?,
                num("count").ok_or_else(|| err(self.file, &at, "no count"))?,
            );
            let size = stride
                .checked_mul(count)
                .filter(|n| total.saturating_add(*n) <= MAX_DECODED_BYTES)
                .ok_or_else(|| ImportError::Limit {
                    file: self.file.into(),
                    message: format!("{at}: {count} elements of {stride} bytes; meshopt views decode to at most {MAX_DECODED_BYTES} bytes in all"),
                })?;
            total += size;
            if def
                .get("byteLength")
                .and_then(Value::as_u64)
                .is_some_and(|l| l as usize != size)
            {
                return Err(err(
                    self.file,
                    &at,
                    "the bufferView's byteLength is not byteStride × count",
                ));
            }
            let data = offset
                .checked_add(length)
                .and_then(|end| self.buffers[buffer].get(offset..end))
                .ok_or_else(|| err(self.file, &at, "the compressed data runs past the end of its buffer"))?;
            let mode = ext.get("mode").and_then(Value::as_str).unwrap_or("");
            let bad = |m: String| err(self.file, &at, format!("{mode}: {m}"));
            let bytes = match mode {
                "ATTRIBUTES" => {
                    let mut out =
                        crate::meshopt::decode_attributes(data, count, stride, name == "KHR_meshopt_compression")
                            .map_err(bad)?;
                    let filter = ext.get("filter").and_then(Value::as_str).unwrap_or("NONE");
                    crate::meshopt::unfilter(filter, &mut out, stride).map_err(bad)?;
                    out
                }
                "TRIANGLES" | "INDICES" => {
                    if stride != 2 && stride != 4 {
                        return Err(bad(format!("byteStride {stride}; 2 or 4 was expected")));
                    }
                    let indices = if mode == "TRIANGLES" {
                        crate::meshopt::decode_triangles(data, count)
                    } else {
                        crate::meshopt::decode_indices(data, count)
                    }
                    .map_err(bad)?;
                    let mut out = Vec::with_capacity(size);
                    for i in indices {
                        if stride == 2 {
                            out.extend_from_slice(&(i as u16).to_le_bytes());
                        } else {
                            out.extend_from_slice(&i.to_le_bytes());
                        }
                    }
                    out
                }
                m => {
                    return Err(err(
                        self.file,
                        &at,
                        format!("mode {m:?}; ATTRIBUTES, TRIANGLES or INDICES was expected"),
                    ));
                }
            };
            self.decoded[v] = Some((bytes, stride));
        }
        Ok(())
    }

    /// Decodes every primitive's `KHR_draco_mesh_compression` stream into the accessors it replaces.
    fn decode_draco(&mut self) -> Result<(), ImportError> {
        let mut out = crate::draco::DracoAccessors::default();
        let accessors = self.array("accessors");
        let mut budget = MAX_DECODED_BYTES;
        for (m, mesh) in self.array("meshes").iter().enumerate() {
            for (p, prim) in mesh
                .get("primitives")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
                .enumerate()
            {
                let Some(ext) = prim.pointer("/extensions/KHR_draco_mesh_compression") else {
                    continue;
                };
                let at = format!("meshes[{m}].primitives[{p}].extensions.KHR_draco_mesh_compression");
                let view = self
                    .index(
                        ext.get("bufferView"),
                        &at,
                        "bufferViews",
                        self.array("bufferViews").len(),
                    )?
                    .ok_or_else(|| err(self.file, &at, "no bufferView"))?;
                let mut wanted = Vec::new();
                let mut position = None;
                for (semantic, id) in ext.get("attributes").and_then(Value::as_object).into_iter().flatten() {
                    let id = id.as_u64().and_then(|i| u32::try_from(i).ok()).ok_or_else(|| {
                        err(
                            self.file,
                            &at,
                            format!("attributes.{semantic}: {id} is not a unique id"),
                        )
                    })?;
                    let a = self
                        .index(
                            prim.pointer(&format!("/attributes/{semantic}")),
                            &at,
                            "accessors",
                            accessors.len(),
                        )?
                        .ok_or_else(|| {
                            err(
                                self.file,
                                &at,
                                format!("attributes.{semantic} is compressed but the primitive has no such attribute"),
                            )
                        })?;
                    let width = match accessors[a].get("type").and_then(Value::as_str) {
                        Some("SCALAR") => 1,
                        Some("VEC2") => 2,
                        Some("VEC3") => 3,
                        Some("VEC4") => 4,
                        t => {
                            return Err(err(
                                self.file,
                                &at,
                                format!("attributes.{semantic}: accessor type {t:?}"),
                            ));
                        }
                    };
                    if semantic == "POSITION" {
                        position = Some(wanted.len());
                    }
                    wanted.push((a, width, id));
                }
                let (stream, _) = self.view(view)?;
                let decoded =
                    crate::draco::decode_primitive(stream, &wanted, position, MAX_VERTICES, MAX_TRIANGLES, budget)
                        .map_err(|why| err(self.file, &at, why))?;
                let bytes: usize =
                    decoded.attributes.iter().map(|a| a.2.len() * 4).sum::<usize>() + decoded.indices.len() * 4;
                budget = budget.checked_sub(bytes).ok_or_else(|| ImportError::Limit {
                    file: self.file.into(),
                    message: format!("Draco streams decode to more than {MAX_DECODED_BYTES} bytes in all"),
                })?;
                for (a, width, values) in decoded.attributes {
                    let count = accessors[a].get("count").and_then(Value::as_u64).unwrap_or(0) as usize;
                    if count != decoded.vertices {
                        return Err(err(
                            self.file,
                            format!("accessors[{a}]"),
                            format!(
                                "count {count}, but its Draco stream ({at}) holds {} vertices",
                                decoded.vertices
                            ),
                        ));
                    }
                    out.floats.insert(a, (width, values));
                }
                match self.index(prim.get("indices"), &at, "accessors", accessors.len())? {
                    Some(a) => {
                        out.indices.insert(a, decoded.indices);
                    }
                    None => {
                        out.unindexed.insert((m, p), decoded.indices);
                    }
                }
            }
        }
        self.draco = out;
        Ok(())
    }

    /// A primitive's vertex colours (linear RGB, one per vertex: `COLOR_0` times the base-colour texture at the
    /// vertex's texture coordinate times the base colour), empty when it has neither; and what became of its
    /// texture. A texture that cannot be drawn (KTX2, WebP, damaged, missing) is reported, not an error: the
    /// geometry is what the import needs.
    fn vertex_colors(
        &self,
        prim: &Value,
        material: Option<usize>,
        factor: Option<[f32; 3]>,
        count: usize,
        at: &str,
    ) -> Result<(Vec<[f32; 3]>, Option<String>), ImportError> {
        let accessors = self.array("accessors").len();
        let mut colors: Vec<[f32; 3]> = Vec::new();
        if let Some(ca) = self.index(prim.pointer("/attributes/COLOR_0"), at, "accessors", accessors)? {
            let width = match self.array("accessors")[ca].get("type").and_then(Value::as_str) {
                Some("VEC4") => 4,
                _ => 3,
            };
            let c = self.read_floats(ca, width)?;
            if c.len() == count * width {
                colors = c.chunks_exact(width).map(|c| [c[0], c[1], c[2]]).collect();
            }
        }
        let info = material.and_then(|i| self.array("materials")[i].pointer("/pbrMetallicRoughness/baseColorTexture"));
        let mut note = None;
        if let Some(info) = info {
            match self.texture(info, at)? {
                Ok((texture, set)) => {
                    let uv_at = format!("{at}.attributes.TEXCOORD_{set}");
                    let uv = match self.index(
                        prim.pointer(&format!("/attributes/TEXCOORD_{set}")),
                        &uv_at,
                        "accessors",
                        accessors,
                    )? {
                        Some(ua) => Some(self.read_floats(ua, 2)?),
                        None => None,
                    };
                    match uv {
                        Some(uv) if uv.len() == count * 2 => {
                            let sampled: Vec<[f32; 3]> = uv
                                .chunks_exact(2)
                                .map(|t| texture.sample(glam::Vec2::new(t[0], t[1])))
                                .collect();
                            colors = if colors.is_empty() {
                                sampled
                            } else {
                                colors
                                    .iter()
                                    .zip(&sampled)
                                    .map(|(c, t)| [c[0] * t[0], c[1] * t[1], c[2] * t[2]])
                                    .collect()
                            };
                            note = Some(format!(
                                "{}×{} {} base-colour texture, baked into the vertex colours",
                                texture.image.width, texture.image.height, texture.image.format
                            ));
                        }
                        _ => note = Some(format!("base-colour texture not drawn: no TEXCOORD_{set}")),
                    }
                }
                Err(why) => note = Some(format!("base-colour texture not drawn: {why}")),
            }
        }
        if let (false, Some(f)) = (colors.is_empty(), factor) {
            for c in &mut colors {
                *c = [c[0] * f[0], c[1] * f[1], c[2] * f[2]];
            }
        }
        Ok((colors, note))
    }

    /// The texture a textureInfo names, decoded, with its texture-coordinate set; `Ok(Err(why))` when it cannot be
    /// drawn.
    #[allow(
        clippy::type_complexity,
        reason = "Result<Result<…>, …>: a file error, or a texture that is only not drawn"
    )]
    fn texture(&self, info: &Value, at: &str) -> Result<Result<(crate::texture::Texture, u64), String>, ImportError> {
        let at = format!("{at}.material.baseColorTexture");
        let textures = self.array("textures");
        let Some(t) = self.index(info.get("index"), &at, "textures", textures.len())? else {
            return Ok(Err("the textureInfo names no texture".into()));
        };
        let tex = &textures[t];
        let ext = |name: &str| tex.pointer(&format!("/extensions/{name}/source"));
        let source = tex
            .get("source")
            .or_else(|| ext("KHR_texture_basisu"))
            .or_else(|| ext("EXT_texture_webp"))
            .or_else(|| ext("EXT_texture_avif"));
        let images = self.array("images");
        let Some(i) = self.index(source, &format!("textures[{t}]"), "images", images.len())? else {
            return Ok(Err(format!("textures[{t}] has no image this reader knows")));
        };
        let image = match self.image(i)? {
            Ok(image) => image,
            Err(why) => return Ok(Err(why)),
        };
        let mut texture = crate::texture::Texture::new(image);
        let samplers = self.array("samplers");
        if let Some(s) = self.index(
            tex.get("sampler"),
            &format!("textures[{t}]"),
            "samplers",
            samplers.len(),
        )? {
            texture.wrap_s = crate::texture::Wrap::from_gltf(samplers[s].get("wrapS").and_then(Value::as_u64));
            texture.wrap_t = crate::texture::Wrap::from_gltf(samplers[s].get("wrapT").and_then(Value::as_u64));
        }
        let mut set = info.get("texCoord").and_then(Value::as_u64).unwrap_or(0);
        if let Some(tt) = info.pointer("/extensions/KHR_texture_transform") {
            let pair = |k: &str, d: f32| -> glam::Vec2 {
                let v: Vec<f32> = tt
                    .get(k)
                    .and_then(Value::as_array)
                    .map(|a| a.iter().filter_map(Value::as_f64).map(|x| x as f32).collect())
                    .unwrap_or_default();
                if v.len() == 2 && v.iter().all(|x| x.is_finite()) {
                    glam::Vec2::new(v[0], v[1])
                } else {
                    glam::Vec2::splat(d)
                }
            };
            let rotation = tt.get("rotation").and_then(Value::as_f64).unwrap_or(0.0) as f32;
            texture.transform = crate::texture::texture_transform(pair("offset", 0.0), rotation, pair("scale", 1.0));
            set = tt.get("texCoord").and_then(Value::as_u64).unwrap_or(set);
        }
        Ok(Ok((texture, set.min(7))))
    }

    /// Image `i` decoded (once; later calls share it), or why it cannot be drawn.
    fn image(&self, i: usize) -> Result<Result<std::rc::Rc<crate::texture::Image>, String>, ImportError> {
        if let Some(done) = self.images.borrow().get(&i) {
            return Ok(done.clone());
        }
        let image = &self.array("images")[i];
        let bytes: Result<Vec<u8>, String> = if let Some(v) = self.index(
            image.get("bufferView"),
            &format!("images[{i}]"),
            "bufferViews",
            self.array("bufferViews").len(),
        )? {
            Ok(self.view(v)?.0.to_vec())
        } else {
            match image.get("uri").and_then(Value::as_str) {
                Some(uri) => match resolve_uri(uri, self.dir) {
                    Ok(UriTarget::Data(bytes)) => Ok(bytes),
                    Ok(UriTarget::File(path)) => std::fs::read(&path).map_err(|e| format!("{}: {e}", path.display())),
                    Err(why) => Err(why),
                },
                None => Err("it has neither bufferView nor uri".into()),
            }
        };
        let decoded = bytes
            .map_err(|why| format!("images[{i}]: {why}"))
            .and_then(|b| crate::texture::Image::decode(&b))
            .map(std::rc::Rc::new);
        self.images.borrow_mut().insert(i, decoded.clone());
        Ok(decoded)
    }

    /// The bytes of bufferView `v`, and its stride (0: tightly packed).
    fn view(&self, v: usize) -> Result<(&[u8], usize), ImportError> {
        let at = format!("bufferViews[{v}]");
        let def = &self.array("bufferViews")[v];
        if let Some(Some((bytes, stride))) = self.decoded.get(v) {
            let declared = def.get("byteStride").and_then(Value::as_u64).unwrap_or(0) as usize;
            let is_attributes = meshopt_extension(def)
                .and_then(|(_, e)| e.get("mode"))
                .and_then(Value::as_str)
                == Some("ATTRIBUTES");
            return Ok((
                bytes,
                if declared == 0 && is_attributes {
                    *stride
                } else {
                    declared
                },
            ));
        }
        let buffer = self
            .index(def.get("buffer"), &at, "buffers", self.buffers.len())?
            .ok_or_else(|| err(self.file, &at, "no buffer"))?;
        let offset = def.get("byteOffset").and_then(Value::as_u64).unwrap_or(0) as usize;
        let length = def.get("byteLength").and_then(Value::as_u64).unwrap_or(0) as usize;
        let stride = def.get("byteStride").and_then(Value::as_u64).unwrap_or(0) as usize;
        let data = offset
            .checked_add(length)
            .and_then(|end| self.buffers[buffer].get(offset..end))
            .ok_or_else(|| err(self.file, &at, "runs past the end of its buffer"))?;
        Ok((data, stride))
    }

    /// Accessor `a` as f32 values, `width` per element (normalized integers mapped as the spec says).
    fn read_floats(&self, a: usize, width: usize) -> Result<Vec<f32>, ImportError> {
        let at = format!("accessors[{a}]");
        if let Some((w, values)) = self.draco.floats.get(&a) {
            if *w != width {
                return Err(err(
                    self.file,
                    &at,
                    format!("{w} components (Draco-compressed); {width} were expected"),
                ));
            }
            return Ok(values.clone());
        }
        let def = &self.array("accessors")[a];
        let count = def.get("count").and_then(Value::as_u64).unwrap_or(0) as usize;
        if count > MAX_VERTICES {
            return Err(ImportError::Limit {
                file: self.file.into(),
                message: format!("{at} has {count} elements; at most {MAX_VERTICES} are read"),
            });
        }
        let kind = def.get("type").and_then(Value::as_str).unwrap_or("");
        let expected = match width {
            1 => "SCALAR",
            2 => "VEC2",
            3 => "VEC3",
            16 => "MAT4",
            _ => "VEC4",
        };
        if kind != expected {
            return Err(err(self.file, &at, format!("type {kind:?}; {expected} was expected")));
        }
        let component = def.get("componentType").and_then(Value::as_u64).unwrap_or(0);
        let normalized = def.get("normalized").and_then(Value::as_bool).unwrap_or(false);
        let size = match component {
            5120 | 5121 => 1,
            5122 | 5123 => 2,
            5125 | 5126 => 4,
            c => {
                return Err(err(
                    self.file,
                    &at,
                    format!("componentType {c} is not a glTF component type"),
                ));
            }
        };
        let decode = |b: &[u8]| -> f32 {
            match (component, normalized) {
                (5126, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                (5120, true) => (b[0] as i8 as f32 / 127.0).max(-1.0),
                (5120, false) => b[0] as i8 as f32,
                (5121, true) => b[0] as f32 / 255.0,
                (5121, false) => b[0] as f32,
                (5122, true) => (i16::from_le_bytes([b[0], b[1]]) as f32 / 32767.0).max(-1.0),
                (5122, false) => i16::from_le_bytes([b[0], b[1]]) as f32,
                (5123, true) => u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0,
                (5123, false) => u16::from_le_bytes([b[0], b[1]]) as f32,
                (_, true) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32 / u32::MAX as f32,
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
            }
        };
        let mut out = vec![0f32; count * width];
        if let Some(v) = self.index(
            def.get("bufferView"),
            &at,
            "bufferViews",
            self.array("bufferViews").len(),
        )? {
            let (data, stride) = self.view(v)?;
            let offset = def.get("byteOffset").and_then(Value::as_u64).unwrap_or(0) as usize;
            let element = size * width;
            let stride = if stride == 0 { element } else { stride };
            if count > 0 {
                let needed = offset
                    .checked_add(stride.saturating_mul(count - 1))
                    .and_then(|n| n.checked_add(element));
                if needed.is_none_or(|n| n > data.len()) {
                    return Err(err(self.file, &at, "runs past the end of its bufferView (truncated?)"));
                }
            }
            for (i, o) in out.chunks_exact_mut(width).enumerate() {
                let base = offset + i * stride;
                for (c, o) in o.iter_mut().enumerate() {
                    *o = decode(&data[base + c * size..base + (c + 1) * size]);
                }
            }
        }
        if let Some(sparse) = def.get("sparse") {
            let n = sparse.get("count").and_then(Value::as_u64).unwrap_or(0) as usize;
            let views = self.array("bufferViews").len();
            let iv = self
                .index(sparse.pointer("/indices/bufferView"), &at, "bufferViews", views)?
                .ok_or_else(|| err(self.file, &at, "sparse indices without a bufferView"))?;
            let vv = self
                .index(sparse.pointer("/values/bufferView"), &at, "bufferViews", views)?
                .ok_or_else(|| err(self.file, &at, "sparse values without a bufferView"))?;
            let ic = sparse
                .pointer("/indices/componentType")
                .and_then(Value::as_u64)
                .unwrap_or(0);
            let isize = match ic {
                5121 => 1,
                5123 => 2,
                5125 => 4,
                c => return Err(err(self.file, &at, format!("sparse index componentType {c}"))),
            };
            let (idata, _) = self.view(iv)?;
            let (vdata, _) = self.view(vv)?;
            let ioff = sparse
                .pointer("/indices/byteOffset")
                .and_then(Value::as_u64)
                .unwrap_or(0) as usize;
            let voff = sparse
                .pointer("/values/byteOffset")
                .and_then(Value::as_u64)
                .unwrap_or(0) as usize;
            for s in 0..n {
                let ib = idata
                    .get(ioff + s * isize..ioff + (s + 1) * isize)
                    .ok_or_else(|| err(self.file, &at, "sparse indices run past their bufferView"))?;
                let target = match isize {
                    1 => ib[0] as usize,
                    2 => u16::from_le_bytes([ib[0], ib[1]]) as usize,
                    _ => u32::from_le_bytes([ib[0], ib[1], ib[2], ib[3]]) as usize,
                };
                if target >= count {
                    return Err(err(
                        self.file,
                        &at,
                        format!("sparse index {target} past the {count} elements"),
                    ));
                }
                for c in 0..width {
                    let o = voff + (s * width + c) * size;
                    let b = vdata
                        .get(o..o + size)
                        .ok_or_else(|| err(self.file, &at, "sparse values run past their bufferView"))?;
                    out[target * width + c] = decode(b);
                }
            }
        }
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            return Err(err(
                self.file,
                &at,
                format!("element {} is not a finite number", i / width),
            ));
        }
        Ok(out)
    }

    fn read_indices(&self, a: usize, vertices: usize) -> Result<Vec<u32>, ImportError> {
        let at = format!("accessors[{a}]");
        if let Some(indices) = self.draco.indices.get(&a) {
            return match indices.iter().find(|&&i| i as usize >= vertices) {
                Some(i) => Err(err(
                    self.file,
                    &at,
                    format!("index {i} (Draco-compressed) is past the primitive's {vertices} vertices"),
                )),
                None => Ok(indices.clone()),
            };
        }
        let def = &self.array("accessors")[a];
        let count = def.get("count").and_then(Value::as_u64).unwrap_or(0) as usize;
        if count > MAX_TRIANGLES * 3 {
            return Err(ImportError::Limit {
                file: self.file.into(),
                message: format!("{at} has {count} indices"),
            });
        }
        let component = def.get("componentType").and_then(Value::as_u64).unwrap_or(0);
        let size = match component {
            5121 => 1,
            5123 => 2,
            5125 => 4,
            c => {
                return Err(err(
                    self.file,
                    &at,
                    format!("componentType {c}; indices are 5121, 5123 or 5125"),
                ));
            }
        };
        let v = self
            .index(
                def.get("bufferView"),
                &at,
                "bufferViews",
                self.array("bufferViews").len(),
            )?
            .ok_or_else(|| err(self.file, &at, "indices without a bufferView"))?;
        let (data, _) = self.view(v)?;
        let offset = def.get("byteOffset").and_then(Value::as_u64).unwrap_or(0) as usize;
        let bytes = offset
            .checked_add(count * size)
            .and_then(|end| data.get(offset..end))
            .ok_or_else(|| err(self.file, &at, "runs past the end of its bufferView (truncated?)"))?;
        let out: Vec<u32> = bytes
            .chunks_exact(size)
            .map(|b| match size {
                1 => b[0] as u32,
                2 => u16::from_le_bytes([b[0], b[1]]) as u32,
                _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
            })
            .collect();
        if let Some(i) = out.iter().find(|&&i| i as usize >= vertices) {
            return Err(err(
                self.file,
                &at,
                format!("index {i} is past the primitive's {vertices} vertices"),
            ));
        }
        Ok(out)
    }

    fn scene(&self) -> Result<Scene, ImportError> {
        let nodes = self.array("nodes");
        let roots: Vec<usize> = match self
            .json
            .get("scene")
            .and_then(Value::as_u64)
            .or(Some(0))
            .and_then(|s| self.array("scenes").get(s as usize))
        {
            Some(s) => {
                let list = s.get("nodes").and_then(Value::as_array).map_or(&[][..], Vec::as_slice);
                let mut out = Vec::new();
                for (k, n) in list.iter().enumerate() {
                    if let Some(i) = self.index(Some(n), &format!("scenes.nodes[{k}]"), "nodes", nodes.len())? {
                        out.push(i);
                    }
                }
                out
            }
            None => {
                let mut child = vec![false; nodes.len()];
                for n in nodes {
                    for c in n.get("children").and_then(Value::as_array).into_iter().flatten() {
                        if let Some(c) = c.as_u64().filter(|&c| (c as usize) < nodes.len()) {
                            child[c as usize] = true;
                        }
                    }
                }
                (0..nodes.len()).filter(|&i| !child[i]).collect()
            }
        };
        let mut meshes = Vec::new();
        // Each skin's joint matrices, once however many meshes it drives.
        let mut skins: std::collections::HashMap<usize, Vec<Mat4>> = std::collections::HashMap::new();
        // Each node with its world transform, depth and the names of its ancestors and itself (root first).
        let mut stack: Vec<(usize, Mat4, usize, Vec<String>)> =
            roots.into_iter().map(|r| (r, Mat4::IDENTITY, 0, Vec::new())).collect();
        let mut visits = 0usize;
        while let Some((n, parent, depth, mut path)) = stack.pop() {
            visits += 1;
            if depth > 256 || visits > 1_000_000 {
                return Err(err(
                    self.file,
                    format!("nodes[{n}]"),
                    "the node tree has a cycle or is too deep",
                ));
            }
            let at = format!("nodes[{n}]");
            let node = &nodes[n];
            let world = parent * self.local_transform(node, &at)?;
            if let Some(name) = node.get("name").and_then(Value::as_str) {
                path.push(name.to_string());
            }
            if let Some(m) = self.index(node.get("mesh"), &at, "meshes", self.array("meshes").len())? {
                let mesh_name = self.array("meshes")[m].get("name").and_then(Value::as_str);
                let name = node.get("name").and_then(Value::as_str).or(mesh_name).unwrap_or("mesh");
                let first = meshes.len();
                let skin = match self.index(node.get("skin"), &at, "skins", self.array("skins").len())? {
                    Some(k) => {
                        if let std::collections::hash_map::Entry::Vacant(e) = skins.entry(k) {
                            e.insert(self.joint_matrices(k)?);
                        }
                        skins.get(&k).map(Vec::as_slice)
                    }
                    None => None,
                };
                self.mesh(m, name, world, skin, &mut meshes)?;
                let mut full = path.clone();
                full.extend(mesh_name.map(String::from));
                for added in &mut meshes[first..] {
                    added.path = full.clone();
                }
            }
            for c in node.get("children").and_then(Value::as_array).into_iter().flatten() {
                if let Some(c) = self.index(Some(c), &at, "nodes", nodes.len())? {
                    stack.push((c, world, depth + 1, path.clone()));
                }
            }
        }
        unique_names(&mut meshes);
        Ok(Scene {
            file: self.file.into(),
            meshes,
        })
    }

    fn local_transform(&self, node: &Value, at: &str) -> Result<Mat4, ImportError> {
        let floats = |key: &str, n: usize| -> Result<Option<Vec<f32>>, ImportError> {
            match node.get(key).and_then(Value::as_array) {
                None => Ok(None),
                Some(a) => {
                    let v: Vec<f32> = a.iter().filter_map(Value::as_f64).map(|f| f as f32).collect();
                    if v.len() != n || v.iter().any(|f| !f.is_finite()) {
                        return Err(err(
                            self.file,
                            format!("{at}.{key}"),
                            format!("{n} finite numbers were expected"),
                        ));
                    }
                    Ok(Some(v))
                }
            }
        };
        if let Some(m) = floats("matrix", 16)? {
            let mut a = [0f32; 16];
            a.copy_from_slice(&m);
            return Ok(Mat4::from_cols_array(&a));
        }
        let t = floats("translation", 3)?.map_or(Vec3::ZERO, |v| Vec3::new(v[0], v[1], v[2]));
        let r = floats("rotation", 4)?.map_or(Quat::IDENTITY, |v| Quat::from_xyzw(v[0], v[1], v[2], v[3]).normalize());
        let s = floats("scale", 3)?.map_or(Vec3::ONE, |v| Vec3::new(v[0], v[1], v[2]));
        Ok(Mat4::from_scale_rotation_translation(
            s,
            if r.is_finite() { r } else { Quat::IDENTITY },
            t,
        ))
    }

    /// Node `n`'s world transform, found through its parents (`parent`: each node's, `usize::MAX` for roots; the
    /// node tree read as a whole, so that a skin's joints outside the default scene are placed too).
    fn node_world(&self, n: usize, parent: &[usize]) -> Result<Mat4, ImportError> {
        let nodes = self.array("nodes");
        let mut world = Mat4::IDENTITY;
        let mut at = n;
        for _ in 0..=256 {
            world = self.local_transform(&nodes[at], &format!("nodes[{at}]"))? * world;
            at = parent[at];
            if at == usize::MAX {
                return Ok(world);
            }
        }
        Err(err(
            self.file,
            format!("nodes[{n}]"),
            "the node tree has a cycle or is too deep",
        ))
    }

    /// Skin `k`'s joint matrices at the file's pose: each joint's world transform times its inverse bind matrix.
    fn joint_matrices(&self, k: usize) -> Result<Vec<Mat4>, ImportError> {
        let at = format!("skins[{k}]");
        let skin = &self.array("skins")[k];
        let nodes = self.array("nodes").len();
        let joints: Vec<usize> = skin
            .get("joints")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .enumerate()
            .map(|(i, j)| {
                self.index(Some(j), &format!("{at}.joints[{i}]"), "nodes", nodes)?
                    .ok_or_else(|| err(self.file, &at, "a joint that is no node"))
            })
            .collect::<Result<_, _>>()?;
        if joints.len() > 1 << 16 {
            return Err(err(
                self.file,
                &at,
                format!("{} joints; at most 65536 are read", joints.len()),
            ));
        }
        let inverse_bind = match self.index(
            skin.get("inverseBindMatrices"),
            &at,
            "accessors",
            self.array("accessors").len(),
        )? {
            Some(a) => {
                let m = self.read_floats(a, 16)?;
                if m.len() != joints.len() * 16 {
                    return Err(err(self.file, &at, "not one inverse bind matrix per joint"));
                }
                m.chunks_exact(16)
                    .map(|c| {
                        let mut a = [0f32; 16];
                        a.copy_from_slice(c);
                        Mat4::from_cols_array(&a)
                    })
                    .collect()
            }
            None => vec![Mat4::IDENTITY; joints.len()],
        };
        let all = self.array("nodes");
        let mut parent = vec![usize::MAX; all.len()];
        for (i, node) in all.iter().enumerate() {
            for c in node.get("children").and_then(Value::as_array).into_iter().flatten() {
                if let Some(c) = c.as_u64().filter(|&c| (c as usize) < all.len()) {
                    parent[c as usize] = i;
                }
            }
        }
        joints
            .iter()
            .zip(&inverse_bind)
            .map(|(&j, ibm)| Ok(self.node_world(j, &parent)? * *ibm))
            .collect()
    }

    /// Each vertex's skinning matrix: Σ weight · joint matrix over its four joints (weights renormalised; a vertex
    /// without weight keeps `fallback`, its node's transform).
    fn skinning(
        &self,
        prim: &Value,
        joints: &[Mat4],
        count: usize,
        fallback: Mat4,
        at: &str,
    ) -> Result<Option<Vec<Mat4>>, ImportError> {
        let accessors = self.array("accessors").len();
        let (Some(ja), Some(wa)) = (
            self.index(prim.pointer("/attributes/JOINTS_0"), at, "accessors", accessors)?,
            self.index(prim.pointer("/attributes/WEIGHTS_0"), at, "accessors", accessors)?,
        ) else {
            return Ok(None);
        };
        let (j, w) = (self.read_floats(ja, 4)?, self.read_floats(wa, 4)?);
        if j.len() != count * 4 || w.len() != count * 4 {
            return Err(err(self.file, at, "JOINTS_0 and WEIGHTS_0 need one entry per vertex"));
        }
        let mut out = Vec::with_capacity(count);
        for (v, (jv, wv)) in j.chunks_exact(4).zip(w.chunks_exact(4)).enumerate() {
            let total: f32 = wv.iter().filter(|x| x.is_finite() && **x > 0.0).sum();
            if total <= 0.0 {
                out.push(fallback);
                continue;
            }
            let mut m = Mat4::ZERO;
            for (&ji, &wi) in jv.iter().zip(wv) {
                if !(wi.is_finite() && wi > 0.0) {
                    continue;
                }
                let joint = joints.get(ji as usize).ok_or_else(|| {
                    err(
                        self.file,
                        format!("{at}.attributes.JOINTS_0"),
                        format!("vertex {v} names joint {ji}; the skin has {}", joints.len()),
                    )
                })?;
                m += *joint * (wi / total);
            }
            out.push(m);
        }
        Ok(Some(out))
    }

    fn mesh(
        &self,
        m: usize,
        name: &str,
        world: Mat4,
        skin: Option<&[Mat4]>,
        out: &mut Vec<SceneMesh>,
    ) -> Result<(), ImportError> {
        let skinned = skin.is_some();
        let mesh = &self.array("meshes")[m];
        let target_names = target_names(mesh);
        let accessors = self.array("accessors").len();
        for (p, prim) in mesh
            .get("primitives")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
            .enumerate()
        {
            let at = format!("meshes[{m}].primitives[{p}]");
            let mode = prim.get("mode").and_then(Value::as_u64).unwrap_or(4);
            if !(4..=6).contains(&mode) {
                continue; // points and lines carry no surface
            }
            let Some(pa) = self.index(prim.pointer("/attributes/POSITION"), &at, "accessors", accessors)? else {
                continue;
            };
            let raw = self.read_floats(pa, 3)?;
            // A skinned primitive is placed by its joints at the file's pose (its node's transform does not apply,
            // as the glTF specification says); others by their node.
            let per_vertex = match skin {
                Some(joints) => self.skinning(prim, joints, raw.len() / 3, world, &at)?,
                None => None,
            };
            let transform = |v: usize| per_vertex.as_ref().and_then(|m| m.get(v).copied()).unwrap_or(world);
            let positions: Vec<Vec3> = raw
                .chunks_exact(3)
                .enumerate()
                .map(|(v, c)| transform(v).transform_point3(Vec3::new(c[0], c[1], c[2])))
                .collect();
            if let Some(i) = positions.iter().position(|p| !p.is_finite()) {
                return Err(err(
                    self.file,
                    &at,
                    format!("vertex {i} is not finite after the node transforms"),
                ));
            }
            let indices = match self.index(prim.get("indices"), &at, "accessors", accessors)? {
                Some(ia) => self.read_indices(ia, positions.len())?,
                None => match self.draco.unindexed.get(&(m, p)) {
                    Some(indices) => indices.clone(),
                    None => (0..positions.len() as u32).collect(),
                },
            };
            let triangles: Vec<[u32; 3]> = match mode {
                4 => indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
                5 => (2..indices.len())
                    .map(|i| {
                        if i % 2 == 0 {
                            [indices[i - 2], indices[i - 1], indices[i]]
                        } else {
                            [indices[i - 1], indices[i - 2], indices[i]]
                        }
                    })
                    .collect(),
                _ => (2..indices.len())
                    .map(|i| [indices[0], indices[i - 1], indices[i]])
                    .collect(),
            };
            let triangles: Vec<[u32; 3]> = triangles
                .into_iter()
                .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
                .collect();
            // A mirroring node transform turns the winding.
            let triangles = if transform(0).determinant() < 0.0 {
                triangles.into_iter().map(|[a, b, c]| [a, c, b]).collect()
            } else {
                triangles
            };
            let mut morph_targets = Vec::new();
            for (t, target) in prim
                .get("targets")
                .and_then(Value::as_array)
                .into_iter()
                .flatten()
                .enumerate()
            {
                if let Some(ta) = self.index(
                    target.get("POSITION"),
                    &format!("{at}.targets[{t}]"),
                    "accessors",
                    accessors,
                )? {
                    let d = self.read_floats(ta, 3)?;
                    if d.len() != raw.len() {
                        return Err(err(
                            self.file,
                            format!("{at}.targets[{t}]"),
                            "not one offset per vertex",
                        ));
                    }
                    let offsets = d
                        .chunks_exact(3)
                        .enumerate()
                        .map(|(v, c)| transform(v).transform_vector3(Vec3::new(c[0], c[1], c[2])))
                        .collect();
                    let name = target_names.get(t).cloned().unwrap_or_else(|| format!("target{t}"));
                    morph_targets.push((name, offsets));
                }
            }
            let materials = self.array("materials");
            let material = self.index(prim.get("material"), &at, "materials", materials.len())?;
            let color = material
                .and_then(|i| materials[i].pointer("/pbrMetallicRoughness/baseColorFactor"))
                .and_then(Value::as_array)
                .and_then(|c| {
                    let v: Vec<f32> = c.iter().filter_map(Value::as_f64).map(|f| f as f32).collect();
                    (v.len() == 4 && v.iter().all(|f| f.is_finite())).then(|| [v[0], v[1], v[2]])
                });
            let (vertex_colors, texture) = self.vertex_colors(prim, material, color, positions.len(), &at)?;
            // Only the vertices the triangles use (primitives that share one POSITION accessor each take theirs).
            let Vertices {
                positions,
                triangles,
                targets: morph_targets,
                colors: vertex_colors,
            } = compact(Vertices {
                positions,
                triangles,
                targets: morph_targets,
                colors: vertex_colors,
            });
            let primitives = mesh.get("primitives").and_then(Value::as_array).map_or(0, Vec::len);
            out.push(SceneMesh {
                path: Vec::new(),
                name: if primitives > 1 {
                    format!("{name}.{p}")
                } else {
                    name.to_string()
                },
                material: material.and_then(|i| materials[i].get("name").and_then(Value::as_str).map(String::from)),
                color,
                vertex_colors,
                texture,
                positions,
                triangles,
                morph_targets,
                skinned,
            });
            let total: usize = out.iter().map(|m| m.positions.len()).sum();
            if total > MAX_VERTICES {
                return Err(ImportError::Limit {
                    file: self.file.into(),
                    message: format!("more than {MAX_VERTICES} vertices"),
                });
            }
        }
        Ok(())
    }
}

/// The morph targets of a mesh: (name, one offset per position).
type Targets = Vec<(String, Vec<Vec3>)>;

/// A primitive's vertices with what each carries, and its triangles.
struct Vertices {
    positions: Vec<Vec3>,
    triangles: Vec<[u32; 3]>,
    targets: Targets,
    colors: Vec<[f32; 3]>,
}

/// Keeps the vertices the triangles use, renumbered in order of first use by index (their file order), with their
/// morph offsets and colours.
fn compact(v: Vertices) -> Vertices {
    let mut used = vec![false; v.positions.len()];
    for t in &v.triangles {
        for &i in t {
            used[i as usize] = true;
        }
    }
    if used.iter().all(|u| *u) {
        return v;
    }
    let mut new_index = vec![u32::MAX; v.positions.len()];
    let mut kept = 0u32;
    for (i, u) in used.iter().enumerate() {
        if *u {
            new_index[i] = kept;
            kept += 1;
        }
    }
    fn keep<T: Copy>(v: &[T], used: &[bool]) -> Vec<T> {
        v.iter().zip(used).filter(|(_, u)| **u).map(|(p, _)| *p).collect()
    }
    Vertices {
        positions: keep(&v.positions, &used),
        triangles: v.triangles.iter().map(|t| t.map(|i| new_index[i as usize])).collect(),
        targets: v.targets.into_iter().map(|(n, d)| (n, keep(&d, &used))).collect(),
        colors: if v.colors.is_empty() {
            v.colors
        } else {
            keep(&v.colors, &used)
        },
    }
}

/// Where a glTF `uri` points: its bytes (a base64 `data:` URI, decoded) or a file in the glTF's folder.
enum UriTarget {
    Data(Vec<u8>),
    File(std::path::PathBuf),
}

fn resolve_uri(uri: &str, dir: Option<&Path>) -> Result<UriTarget, String> {
    if uri.starts_with("data:") {
        let payload = uri
            .split_once(";base64,")
            .map(|(_, p)| p)
            .ok_or("a data: URI that is not base64")?;
        return decode_base64(payload)
            .map(UriTarget::Data)
            .ok_or_else(|| "the data: URI is not valid base64".into());
    }
    let dir = dir.ok_or_else(|| format!("refers to the external file {uri:?}, which cannot be read here"))?;
    Ok(UriTarget::File(dir.join(percent_decode(uri))))
}

fn percent_decode(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%'
            && let Some(h) = b.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok())
            && let Ok(v) = u8::from_str_radix(h, 16)
        {
            out.push(v);
            i += 3;
            continue;
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}
