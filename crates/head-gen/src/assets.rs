//! The committed assets: `head.glb`, `head.json` (feature points, FAPU, per-vertex part labels and rigid groups) and
//! `head_net.json` (the net hypoface-core loads). Deterministic: regenerating gives the same bytes.

use std::path::Path;

use serde_json::json;

use crate::{Head, HeadError};

/// File names in `assets/`.
pub const ASSET_FILES: [&str; 3] = ["head.glb", "head.json", "head_net.json"];

/// The three files' bytes.
pub fn asset_bytes(head: &Head) -> Result<[Vec<u8>; 3], HeadError> {
    let normals = head.normals()?;
    let glb = crate::glb::write_glb(head, &normals);
    let fapu = fap_codec::Fapu::measure(&head.feature_point_positions())?;
    let fps: serde_json::Map<String, serde_json::Value> = head
        .feature_points
        .iter()
        .map(|(k, v)| {
            (
                k.to_string(),
                json!({"vertex": v.vertex, "position": v.position.to_array()}),
            )
        })
        .collect();
    let sidecar = json!({
        "format": "hypoface-head",
        "version": 1,
        "units": "mm",
        "axes": "x = the face's left, y up, z out of the face",
        "params": head.params,
        "fapu": {"IRISD0": fapu.IRISD0, "ES0": fapu.ES0, "ENS0": fapu.ENS0, "MNS0": fapu.MNS0, "MW0": fapu.MW0},
        "feature_points": fps,
        "vertex_count": head.mesh.positions.len(),
        "parts": head.mesh.parts,
        "rigid_groups": head.mesh.rigid_groups,
        "rigid_group_names": ["static", "jaw", "left_eye", "right_eye", "skull"],
    });
    let mut side = serde_json::to_vec(&sidecar).map_err(|e| HeadError::Io {
        path: "head.json".into(),
        source: e.into(),
    })?;
    side.push(b'\n');
    let mut net = serde_json::to_vec_pretty(&head.net.file).map_err(|e| HeadError::Io {
        path: "head_net.json".into(),
        source: e.into(),
    })?;
    net.push(b'\n');
    Ok([glb, side, net])
}

/// Writes the assets into `dir`.
pub fn write_assets(head: &Head, dir: &Path) -> Result<(), HeadError> {
    std::fs::create_dir_all(dir).map_err(|source| HeadError::Io {
        path: dir.display().to_string(),
        source,
    })?;
    for (name, bytes) in ASSET_FILES.iter().zip(asset_bytes(head)?) {
        let p = dir.join(name);
        std::fs::write(&p, bytes).map_err(|source| HeadError::Io {
            path: p.display().to_string(),
            source,
        })?;
    }
    Ok(())
}
