//! `DIR/head.json` and `DIR/head.glb`: an imported head saved for the other commands. head.json holds the feature
//! points (MPEG-4 frame, and the input file's own coordinates), their confidences, what is missing, the file → MPEG-4
//! transform, the meshes and their roles, and each vertex's part label and rigid group; head.glb the merged mesh in
//! the MPEG-4 frame (glTF's metres; MPEG-4's axes are glTF's: y up, the face looking along +z), one primitive per
//! source mesh, vertex colours and the file's morph targets. Heads saved as `head.obj` (millimetres) still read.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{Mat4, Vec3};
use hypoface_core::{FeaturePointId, PartLabel};
use serde::{Deserialize, Serialize};

use crate::{ImportError, ImportedHead, MeshInfo, MeshRole, Mouth, Units};

/// The file name of the head description.
pub const HEAD_JSON: &str = "head.json";
/// The file name of the mesh beside it: glTF binary, MPEG-4 frame in metres (glTF's unit), one primitive per source
/// mesh over one shared vertex list, vertex colours, the file's morph targets.
pub const HEAD_GLB: &str = "head.glb";
/// The mesh of heads saved before `head.glb` (still read).
pub const HEAD_OBJ: &str = "head.obj";

#[derive(Serialize, Deserialize)]
struct HeadJson {
    format: String,
    file: String,
    units: String,
    to_mpeg4: [f32; 16],
    meshes: Vec<MeshJson>,
    feature_points: BTreeMap<String, [f32; 3]>,
    feature_points_mpeg4: BTreeMap<String, [f32; 3]>,
    confidence: BTreeMap<String, f32>,
    /// What in the mesh placed each point; absent in heads saved before it was recorded.
    #[serde(default)]
    cues: BTreeMap<String, Vec<String>>,
    missing: Vec<String>,
    /// Points placed by hand (`--points`, the editor); absent in heads saved before the editor existed.
    #[serde(default)]
    edited: Vec<String>,
    /// Meshes of the file beside the head, not imported.
    #[serde(default)]
    left_out: Vec<String>,
    /// What became of the file's textures; absent in heads saved before textures were read.
    #[serde(default)]
    textures: Vec<String>,
    fit_median_mm: f32,
    import_ms: f64,
    mouth: String,
    added: Vec<String>,
    mesh: String,
    parts: Vec<u8>,
    rigid_groups: Vec<u32>,
}

#[derive(Serialize, Deserialize)]
struct MeshJson {
    name: String,
    vertices: usize,
    triangles: usize,
    role: String,
}

const FORMAT: &str = "hypoface-head-1";

fn mouth_name(m: Mouth) -> &'static str {
    match m {
        Mouth::Open => "open",
        Mouth::Cut => "cut",
    }
}

fn role_name(r: MeshRole) -> &'static str {
    match r {
        MeshRole::Skin => "skin",
        MeshRole::LeftEye => "left_eye",
        MeshRole::RightEye => "right_eye",
        MeshRole::Other => "other",
        MeshRole::Mouth => "mouth",
        MeshRole::Eyes => "eyes",
        MeshRole::Added => "added",
    }
}

impl ImportedHead {
    /// The JSON summary `hypoface head import --json` prints (feature points in the input file's coordinates).
    pub fn summary_json(&self) -> serde_json::Value {
        let file_points: BTreeMap<String, [f32; 3]> = self
            .feature_points_in_file()
            .iter()
            .map(|(k, p)| (k.to_string(), p.to_array()))
            .collect();
        serde_json::json!({
            "file": self.file,
            "meshes": self.meshes.iter().map(|m| serde_json::json!({
                "name": m.name, "vertices": m.vertices, "triangles": m.triangles, "role": role_name(m.role)
            })).collect::<Vec<_>>(),
            "units": format!("{:?}", self.units).to_lowercase(),
            "to_mpeg4": self.to_mpeg4.to_cols_array(),
            "feature_points": file_points,
            "confidence": self.confidence.iter().map(|(k, c)| (k.to_string(), *c)).collect::<BTreeMap<_, _>>(),
            "cues": self.cues.iter().map(|(k, c)| (k.to_string(), c)).collect::<BTreeMap<_, _>>(),
            "missing": self.missing.iter().map(|k| k.to_string()).collect::<Vec<_>>(),
            "edited": self.edited.iter().map(|k| k.to_string()).collect::<Vec<_>>(),
            "left_out": self.left_out,
            "textures": self.textures,
            "morph_targets": self.morph_targets.iter().map(|t| &t.0).collect::<Vec<_>>(),
            "mouth": mouth_name(self.mouth),
            "added": self.added,
            "fit_median_mm": self.fit_median_mm,
            "confidence_calibrated": self.confidence_calibrated(),
            "import_ms": self.import_ms,
        })
    }

    /// Writes `dir/head.json` and `dir/head.obj` (the folder is made if needed). Both are written to temporary
    /// names first and renamed, so a failed write leaves no half-done head.
    pub fn write_dir(&self, dir: &Path) -> Result<(), ImportError> {
        let io = |path: &Path| {
            let path = path.display().to_string();
            move |source| ImportError::Io { path, source }
        };
        std::fs::create_dir_all(dir).map_err(io(dir))?;
        let json = HeadJson {
            format: FORMAT.into(),
            file: self.file.clone(),
            units: format!("{:?}", self.units).to_lowercase(),
            to_mpeg4: self.to_mpeg4.to_cols_array(),
            meshes: self
                .meshes
                .iter()
                .map(|m| MeshJson {
                    name: m.name.clone(),
                    vertices: m.vertices,
                    triangles: m.triangles,
                    role: role_name(m.role).into(),
                })
                .collect(),
            feature_points: self
                .feature_points_in_file()
                .iter()
                .map(|(k, p)| (k.to_string(), p.to_array()))
                .collect(),
            feature_points_mpeg4: self
                .feature_points
                .iter()
                .map(|(k, p)| (k.to_string(), p.to_array()))
                .collect(),
            confidence: self.confidence.iter().map(|(k, c)| (k.to_string(), *c)).collect(),
            cues: self.cues.iter().map(|(k, c)| (k.to_string(), c.clone())).collect(),
            missing: self.missing.iter().map(|k| k.to_string()).collect(),
            edited: self.edited.iter().map(|k| k.to_string()).collect(),
            left_out: self.left_out.clone(),
            textures: self.textures.clone(),
            fit_median_mm: self.fit_median_mm,
            import_ms: self.import_ms,
            mouth: mouth_name(self.mouth).into(),
            added: self.added.clone(),
            mesh: HEAD_GLB.into(),
            parts: self.parts.iter().map(|p| *p as u8).collect(),
            rigid_groups: self.rigid_groups.clone(),
        };
        let glb = self.head_glb();
        let text = serde_json::to_string_pretty(&json).map_err(|e| ImportError::Parse {
            file: HEAD_JSON.into(),
            at: "writing".into(),
            message: e.to_string(),
        })?;
        for (name, data) in [(HEAD_GLB, glb.as_slice()), (HEAD_JSON, text.as_bytes())] {
            let tmp = dir.join(format!(".{name}.part"));
            std::fs::write(&tmp, data).map_err(io(&tmp))?;
            std::fs::rename(&tmp, dir.join(name)).map_err(io(&dir.join(name)))?;
        }
        // A head.obj of an earlier save would now be stale.
        let _ = std::fs::remove_file(dir.join(HEAD_OBJ));
        Ok(())
    }

    /// `head.glb`'s bytes.
    fn head_glb(&self) -> Vec<u8> {
        let mut bin: Vec<u8> = Vec::new();
        let (mut views, mut accessors) = (Vec::new(), Vec::new());
        let metres = |p: &Vec3| *p * 0.001;
        let mut vec3_accessor = |bin: &mut Vec<u8>, data: &[Vec3], target: u64| {
            let start = bin.len();
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for p in data {
                lo = lo.min(*p);
                hi = hi.max(*p);
                for c in p.to_array() {
                    bin.extend_from_slice(&c.to_le_bytes());
                }
            }
            if data.is_empty() {
                (lo, hi) = (Vec3::ZERO, Vec3::ZERO);
            }
            views.push(serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start, "target": target}));
            accessors.push(serde_json::json!({
                "bufferView": views.len() - 1, "componentType": 5126, "count": data.len(), "type": "VEC3",
                "min": lo.to_array(), "max": hi.to_array()
            }));
            accessors.len() - 1
        };
        let positions: Vec<Vec3> = self.positions.iter().map(metres).collect();
        let position = vec3_accessor(&mut bin, &positions, 34962);
        let colors: Vec<Vec3> = self.colors.iter().map(|c| Vec3::from_array(*c)).collect();
        let color = vec3_accessor(&mut bin, &colors, 34962);
        let targets: Vec<usize> = self
            .morph_targets
            .iter()
            .map(|(_, d)| {
                let d: Vec<Vec3> = d.iter().map(metres).collect();
                vec3_accessor(&mut bin, &d, 34962)
            })
            .collect();
        // One primitive per source mesh, its triangles in file order (a triangle belongs to its first corner's mesh).
        let mut by_mesh: Vec<Vec<[u32; 3]>> = vec![Vec::new(); self.meshes.len().max(1)];
        for t in &self.triangles {
            let m = self.mesh_of_vertex.get(t[0] as usize).copied().unwrap_or(0) as usize;
            let last = by_mesh.len() - 1;
            by_mesh[m.min(last)].push(*t);
        }
        let mut primitives = Vec::new();
        for (m, tris) in by_mesh.iter().enumerate().filter(|(_, t)| !t.is_empty()) {
            let start = bin.len();
            for t in tris {
                for v in t {
                    bin.extend_from_slice(&v.to_le_bytes());
                }
            }
            views.push(
                serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start, "target": 34963}),
            );
            accessors.push(serde_json::json!({
                "bufferView": views.len() - 1, "componentType": 5125, "count": tris.len() * 3, "type": "SCALAR"
            }));
            let mut prim = serde_json::json!({
                "attributes": {"POSITION": position, "COLOR_0": color},
                "indices": accessors.len() - 1,
                "extras": {"mesh": m, "name": self.meshes.get(m).map_or("mesh", |i| i.name.as_str())},
            });
            if !targets.is_empty() {
                prim["targets"] = targets.iter().map(|t| serde_json::json!({"POSITION": t})).collect();
            }
            primitives.push(prim);
        }
        let mut mesh = serde_json::json!({"name": "head", "primitives": primitives});
        if !targets.is_empty() {
            mesh["weights"] = vec![0.0; targets.len()].into();
            mesh["extras"] =
                serde_json::json!({"targetNames": self.morph_targets.iter().map(|t| &t.0).collect::<Vec<_>>()});
        }
        let json = serde_json::json!({
            "asset": {"version": "2.0", "generator": "hypoface head import"},
            "scene": 0,
            "scenes": [{"nodes": [0]}],
            "nodes": [{"name": "head", "mesh": 0}],
            "meshes": [mesh],
            "accessors": accessors,
            "bufferViews": views,
            "buffers": [{"byteLength": bin.len()}],
        });
        crate::gltf::glb_container(&serde_json::to_vec(&json).unwrap_or_default(), &bin)
    }

    /// A head given as a folder [`ImportedHead::write_dir`] wrote (read back) or as a glTF/OBJ file (imported with
    /// the default options): what every `--head DIR|FILE` takes.
    pub fn open(path: &Path) -> Result<ImportedHead, ImportError> {
        if path.is_dir() {
            ImportedHead::read_dir(path)
        } else {
            crate::import_head(path, &crate::ImportOptions::default())
        }
    }

    /// Reads a head written by [`ImportedHead::write_dir`].
    pub fn read_dir(dir: &Path) -> Result<ImportedHead, ImportError> {
        let path = dir.join(HEAD_JSON);
        let file = path.display().to_string();
        let text = std::fs::read_to_string(&path).map_err(|source| ImportError::Io {
            path: file.clone(),
            source,
        })?;
        let bad = |at: String, message: String| ImportError::Parse {
            file: file.clone(),
            at,
            message,
        };
        let json: HeadJson = serde_json::from_str(&text)
            .map_err(|e| bad(format!("line {} column {}", e.line(), e.column()), e.to_string()))?;
        if json.format != FORMAT {
            return Err(bad(
                "format".into(),
                format!("{:?}; {FORMAT:?} was expected", json.format),
            ));
        }
        let mesh_path = dir.join(&json.mesh);
        let (positions, triangles, mut mesh_of_vertex, colors, morph_targets) = if json.mesh.ends_with(".glb") {
            let bytes = std::fs::read(&mesh_path).map_err(|source| ImportError::Io {
                path: mesh_path.display().to_string(),
                source,
            })?;
            let g = crate::gltf::read_head_glb(&mesh_path.display().to_string(), &bytes)?;
            let mut mesh_of_vertex = vec![0u32; g.positions.len()];
            let mut triangles = Vec::new();
            for (m, tris) in g.primitives {
                for t in tris {
                    for &i in &t {
                        mesh_of_vertex[i as usize] = m as u32;
                    }
                    triangles.push(t);
                }
            }
            let mm = |v: Vec<Vec3>| -> Vec<Vec3> { v.into_iter().map(|p| p * 1000.0).collect() };
            let targets = g.targets.into_iter().map(|(n, d)| (n, mm(d))).collect();
            (mm(g.positions), triangles, mesh_of_vertex, g.colors, targets)
        } else {
            let (p, t, m) = read_head_obj(dir, &json)?;
            let n = p.len();
            (p, t, m, vec![[0.80, 0.55, 0.42]; n], Vec::new())
        };
        mesh_of_vertex.resize(positions.len(), 0);
        let n = positions.len();
        if json.parts.len() != n || json.rigid_groups.len() != n {
            return Err(bad(
                "parts".into(),
                format!(
                    "{} part labels and {} rigid groups for {n} vertices",
                    json.parts.len(),
                    json.rigid_groups.len()
                ),
            ));
        }
        let parts = json
            .parts
            .iter()
            .enumerate()
            .map(|(i, p)| {
                PartLabel::ALL
                    .get(*p as usize)
                    .copied()
                    .ok_or_else(|| bad(format!("parts[{i}]"), format!("{p} is not a part label (0–12)")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let id = |k: &String| -> Result<FeaturePointId, ImportError> {
            k.parse().map_err(|_| {
                bad(
                    "feature_points_mpeg4".into(),
                    format!("{k:?} is not a feature point id"),
                )
            })
        };
        let units = match json.units.as_str() {
            "m" => Units::M,
            "dm" => Units::Dm,
            "cm" => Units::Cm,
            "mm" => Units::Mm,
            u => return Err(bad("units".into(), format!("{u:?}; m, dm, cm or mm was expected"))),
        };
        let role = |r: &str| match r {
            "skin" => MeshRole::Skin,
            "left_eye" => MeshRole::LeftEye,
            "right_eye" => MeshRole::RightEye,
            "added" => MeshRole::Added,
            "mouth" => MeshRole::Mouth,
            "eyes" => MeshRole::Eyes,
            _ => MeshRole::Other,
        };
        let to_mpeg4 = Mat4::from_cols_array(&json.to_mpeg4);
        Ok(ImportedHead {
            file: json.file.clone(),
            meshes: json
                .meshes
                .iter()
                .map(|m| MeshInfo {
                    name: m.name.clone(),
                    vertices: m.vertices,
                    triangles: m.triangles,
                    role: role(&m.role),
                })
                .collect(),
            units,
            to_mpeg4,
            feature_points: json
                .feature_points_mpeg4
                .iter()
                .map(|(k, p)| Ok((id(k)?, Vec3::from_array(*p))))
                .collect::<Result<_, ImportError>>()?,
            found_points: json
                .feature_points
                .iter()
                .map(|(k, p)| Ok((id(k)?, to_mpeg4.transform_point3(Vec3::from_array(*p)))))
                .collect::<Result<_, ImportError>>()?,
            confidence: json
                .confidence
                .iter()
                .map(|(k, c)| Ok((id(k)?, *c)))
                .collect::<Result<_, ImportError>>()?,
            cues: json
                .cues
                .iter()
                .map(|(k, c)| Ok((id(k)?, c.clone())))
                .collect::<Result<_, ImportError>>()?,
            fit_gap_ens0: BTreeMap::new(),
            missing: json.missing.iter().map(id).collect::<Result<_, _>>()?,
            edited: json.edited.iter().map(id).collect::<Result<_, _>>()?,
            left_out: json.left_out.clone(),
            textures: json.textures.clone(),
            positions,
            triangles,
            mesh_of_vertex,
            parts,
            rigid_groups: json.rigid_groups.clone(),
            colors,
            morph_targets,
            mouth: if json.mouth == "cut" { Mouth::Cut } else { Mouth::Open },
            added: json.added.clone(),
            fit_median_mm: json.fit_median_mm,
            import_ms: json.import_ms,
        })
    }
}

/// Reads the `head.obj` of a head saved before `head.glb`: positions (mm), triangles and each vertex's mesh.
/// A mesh as read back: positions, triangles, each vertex's mesh.
type MeshArrays = (Vec<Vec3>, Vec<[u32; 3]>, Vec<u32>);

fn read_head_obj(dir: &Path, json: &HeadJson) -> Result<MeshArrays, ImportError> {
    let mut positions = Vec::new();
    let mut triangles = Vec::new();
    let mut mesh_of_vertex = vec![0u32; 0];
    // head.obj lists every vertex once, in order, before the faces: read it back as one numbering.
    let obj = std::fs::read_to_string(dir.join(&json.mesh)).map_err(|source| ImportError::Io {
        path: dir.join(&json.mesh).display().to_string(),
        source,
    })?;
    let mut group = 0u32;
    let names: Vec<&str> = json.meshes.iter().map(|m| m.name.as_str()).collect();
    for (line_no, line) in obj.lines().enumerate() {
        let mut w = line.split_ascii_whitespace();
        match w.next() {
            Some("v") => {
                let c: Vec<f32> = w.filter_map(|x| x.parse().ok()).collect();
                if c.len() == 3 {
                    positions.push(Vec3::new(c[0], c[1], c[2]));
                }
            }
            Some("g") => {
                let name = w.collect::<Vec<_>>().join(" ");
                group = names.iter().position(|n| *n == name).unwrap_or(0) as u32;
            }
            Some("f") => {
                let c: Vec<u32> = w.filter_map(|x| x.parse::<u32>().ok()).collect();
                // head.obj lists its vertices before its faces; a face past them is a damaged file.
                if c.len() != 3 || c.iter().any(|&i| i == 0 || i as usize > positions.len()) {
                    return Err(ImportError::Parse {
                        file: dir.join(&json.mesh).display().to_string(),
                        at: format!("line {}", line_no + 1),
                        message: format!(
                            "a triangle of three of the {} vertices above it was expected",
                            positions.len()
                        ),
                    });
                }
                let t = [c[0] - 1, c[1] - 1, c[2] - 1];
                if mesh_of_vertex.len() < positions.len() {
                    mesh_of_vertex.resize(positions.len(), 0);
                }
                for &i in &t {
                    mesh_of_vertex[i as usize] = group;
                }
                triangles.push(t);
            }
            _ => {}
        }
    }
    mesh_of_vertex.resize(positions.len(), 0);
    Ok((positions, triangles, mesh_of_vertex))
}
