//! Faces from imported heads: a glTF or OBJ file, or a folder `hypoface head import` wrote.

use std::collections::BTreeMap;
use std::path::Path;

use hypoface_import::ImportedHead;

use hypoface_core::{BindOptions, Binding, FaceNet, FeaturePointId, PartLabel, Vec3};

use crate::{Error, Face, FaceMesh};

impl Face {
    /// Imports a glTF (`.glb`/`.gltf`) or OBJ head, finds its feature points ([`hypoface_import::import_head`]) and
    /// binds it; or, given a folder, loads the head `hypoface head import` saved there.
    pub fn import(path: &Path) -> Result<Face, Error> {
        Face::from_imported(&ImportedHead::open(path)?)
    }

    /// Loads the head saved in a folder by `hypoface head import` (`head.json` and `head.glb`).
    pub fn load_imported(dir: &Path) -> Result<Face, Error> {
        Face::from_imported(&ImportedHead::read_dir(dir)?)
    }

    /// Binds an imported head (MPEG-4 frame, millimetres) to the standard net over its feature points.
    pub fn from_imported(head: &ImportedHead) -> Result<Face, Error> {
        let mesh = FaceMesh {
            positions: head.positions.clone(),
            triangles: head.triangles.clone(),
            parts: head.parts.clone(),
            rigid_groups: head.rigid_groups.clone(),
            materials: head.colors.iter().map(|c| [c[0], c[1], c[2], 0.1]).collect(),
            closed_triangles: 0,
        };
        // What lies farther from every patch than half the eye–nose separation (a body, a hat's brim) stays put.
        let ens0 = match (
            head.feature_points.get(&FeaturePointId::new(3, 5)?),
            head.feature_points.get(&FeaturePointId::new(3, 6)?),
            head.feature_points.get(&FeaturePointId::new(9, 15)?),
        ) {
            (Some(l), Some(r), Some(n)) => ((*l + *r) * 0.5 - *n).y.abs(),
            _ => 50.0,
        };
        let options = BindOptions {
            max_distance: 0.5 * ens0.max(1.0),
            ..BindOptions::default()
        };
        let mut face = Face::with_bind_options(
            mesh,
            head.feature_points.clone(),
            BTreeMap::new(),
            FaceNet::standard()?,
            &options,
        )?;
        // The inside of the mouth hangs from the lips, however deep it reaches (as the default head's does): its
        // vertices past the limit are bound again without it, so that the bag opens with the lips instead of its
        // back staying in front of the teeth.
        let deep: Vec<u32> = face
            .binding
            .unbound
            .iter()
            .copied()
            .filter(|&v| face.mesh.parts[v as usize] == PartLabel::MouthCavity)
            .collect();
        if !deep.is_empty() {
            let neutral = face.neutral_pose()?.points;
            let positions: Vec<Vec3> = deep.iter().map(|&v| face.mesh.positions[v as usize]).collect();
            let parts = vec![PartLabel::MouthCavity; deep.len()];
            let sub = Binding::new(&face.net, &neutral, &positions, &parts, &BindOptions::default())?;
            face.binding.adopt(&deep, &sub)?;
            for (k, &v) in deep.iter().enumerate() {
                if sub.records[k].patch == hypoface_core::NO_PATCH {
                    face.binding
                        .set_rigid_group(v as usize, face.mesh.rigid_groups[v as usize])?;
                }
            }
        }
        Ok(face)
    }
}
