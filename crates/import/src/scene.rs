//! What a file holds once read: meshes as triangles in the file's own coordinates (glTF scene space after the node
//! transforms, OBJ as written), with the names and colours the file gives them.

use std::path::Path;

use glam::Vec3;

use crate::ImportError;

/// The most vertices (all meshes together) the importer reads; larger files are refused with [`ImportError::Limit`].
pub const MAX_VERTICES: usize = 4_000_000;
/// The most triangles (all meshes together) the importer reads.
pub const MAX_TRIANGLES: usize = 8_000_000;
/// The largest file the importer opens (bytes).
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// One mesh of a scene: a glTF primitive under its node, or an OBJ object/group/material run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SceneMesh {
    /// The node's, mesh's or group's name (`mesh` when the file gives none), made unique within the scene.
    pub name: String,
    /// Where it sits in the file: the names of its glTF node and the node's ancestors (root first) and of the glTF
    /// mesh, or the OBJ object (`o`) and group (`g`) it was written under. `--node NAME` matches any of them.
    pub path: Vec<String>,
    /// The material's name, where the file gives one.
    pub material: Option<String>,
    /// The material's base colour (linear RGB), where the file gives one.
    pub color: Option<[f32; 3]>,
    /// One colour per position (linear RGB) where the file colours its vertices: glTF's `COLOR_0` and the
    /// material's base-colour texture sampled at each vertex's texture coordinate, times the base colour (empty
    /// otherwise).
    pub vertex_colors: Vec<[f32; 3]>,
    /// What became of the material's base-colour texture, where it has one ("1024×1024 PNG, baked into the vertex
    /// colours", or why it is not drawn).
    pub texture: Option<String>,
    /// Positions in the file's coordinates (after node transforms).
    pub positions: Vec<Vec3>,
    /// Triangles, indices into `positions`.
    pub triangles: Vec<[u32; 3]>,
    /// Morph targets' position displacements (name, one offset per position), as the file gives them.
    pub morph_targets: Vec<(String, Vec<Vec3>)>,
    /// Whether a skin (joints and weights) drives this mesh in the file.
    pub skinned: bool,
}

/// Every mesh a file holds.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scene {
    /// The file it was read from (as given).
    pub file: String,
    /// The meshes, in file order.
    pub meshes: Vec<SceneMesh>,
}

impl Scene {
    /// Reads an OBJ (`.obj`) or glTF (`.gltf`, `.glb`) file, chosen by extension (by content when it has none).
    pub fn read(path: &Path) -> Result<Scene, ImportError> {
        let file = path.display().to_string();
        let io = |source| ImportError::Io {
            path: file.clone(),
            source,
        };
        let len = std::fs::metadata(path).map_err(io)?.len();
        if len > MAX_FILE_BYTES {
            return Err(ImportError::Limit {
                file,
                message: format!("{len} bytes; the importer reads files up to {MAX_FILE_BYTES} bytes"),
            });
        }
        let bytes = std::fs::read(path).map_err(io)?;
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let scene = match ext.as_str() {
            "obj" => crate::obj::read_obj(&file, &bytes, path.parent())?,
            "glb" | "gltf" => crate::gltf::read_gltf(&file, &bytes, path.parent())?,
            _ if bytes.starts_with(b"glTF") || bytes.trim_ascii_start().starts_with(b"{") => {
                crate::gltf::read_gltf(&file, &bytes, path.parent())?
            }
            _ => crate::obj::read_obj(&file, &bytes, path.parent())?,
        };
        scene.check()?;
        Ok(scene)
    }

    /// Reads a scene from bytes, as [`Scene::read`] does from a file; `name` stands for the file in errors and
    /// external resources (OBJ's MTL, glTF's buffers) are not looked for.
    pub fn from_bytes(name: &str, bytes: &[u8]) -> Result<Scene, ImportError> {
        let scene = if bytes.starts_with(b"glTF") || bytes.trim_ascii_start().starts_with(b"{") {
            crate::gltf::read_gltf(name, bytes, None)?
        } else {
            crate::obj::read_obj(name, bytes, None)?
        };
        scene.check()?;
        Ok(scene)
    }

    /// The meshes that `name` picks: those whose own name is `name` or that sit under a node, object or group of
    /// that name (glTF: every mesh of the node's subtree). Empty when none does.
    pub fn meshes_named(&self, name: &str) -> Vec<usize> {
        (0..self.meshes.len())
            .filter(|&i| self.meshes[i].name == name || self.meshes[i].path.iter().any(|p| p == name))
            .collect()
    }

    /// Every name `--node` can take in this scene, sorted, each once.
    pub fn node_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self
            .meshes
            .iter()
            .flat_map(|m| m.path.iter().chain(std::iter::once(&m.name)).cloned())
            .collect();
        names.sort();
        names.dedup();
        names
    }

    /// The scene with only the meshes `keep` (indices into `meshes`).
    pub fn subset(&self, keep: &[usize]) -> Scene {
        Scene {
            file: self.file.clone(),
            meshes: keep.iter().filter_map(|&i| self.meshes.get(i).cloned()).collect(),
        }
    }

    /// Vertices over all meshes.
    pub fn vertex_count(&self) -> usize {
        self.meshes.iter().map(|m| m.positions.len()).sum()
    }

    /// Triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.triangles.len()).sum()
    }

    fn check(&self) -> Result<(), ImportError> {
        if self.triangle_count() == 0 {
            return Err(ImportError::NotAHead {
                file: self.file.clone(),
                message: "the file holds no triangles".into(),
            });
        }
        for m in &self.meshes {
            if let Some(i) = m.positions.iter().position(|p| !p.is_finite()) {
                return Err(ImportError::Parse {
                    file: self.file.clone(),
                    at: format!("mesh {:?}, vertex {i}", m.name),
                    message: "the position is not a finite number".into(),
                });
            }
            let n = m.positions.len();
            if let Some(t) = m.triangles.iter().find(|t| t.iter().any(|&v| v as usize >= n)) {
                return Err(ImportError::Parse {
                    file: self.file.clone(),
                    at: format!("mesh {:?}", m.name),
                    message: format!("triangle {t:?} indexes past the mesh's {n} vertices"),
                });
            }
        }
        Ok(())
    }
}

/// Names made unique: a second `Eye` becomes `Eye.1`.
pub(crate) fn unique_names(meshes: &mut [SceneMesh]) {
    let mut seen = std::collections::HashMap::<String, usize>::new();
    for m in meshes {
        if m.name.is_empty() {
            m.name = "mesh".into();
        }
        let count = seen.entry(m.name.clone()).or_insert(0);
        if *count > 0 {
            m.name = format!("{}.{}", m.name, count);
        }
        *count += 1;
    }
}
