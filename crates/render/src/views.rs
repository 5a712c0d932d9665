//! The head from the front, three-quarter and side, with its feature points and net (the paper's Fig. 2).

use std::path::{Path, PathBuf};

use glam::Vec3;
use hypoface_core::FaceNet;
use hypoface_head_gen::Head;

use crate::raster::{View, dot, polyline, render};
use crate::{RenderError, image_error, io_error};

/// A mesh to draw in the three views, with its net and feature points (model units: millimetres, MPEG-4 frame).
pub struct MeshViews<'a> {
    /// Vertex positions.
    pub positions: &'a [Vec3],
    /// Vertex normals.
    pub normals: &'a [Vec3],
    /// Vertex colours (linear RGB).
    pub colors: &'a [Vec3],
    /// Triangles.
    pub triangles: &'a [[u32; 3]],
    /// The hypothetical-face net and its neutral points (for the overlay).
    pub net: &'a FaceNet,
    /// The net's points in its order.
    pub net_points: &'a [Vec3],
    /// Feature points to mark (for the overlay).
    pub feature_points: &'a [Vec3],
    /// Each feature point's confidence, in the same order (an imported head's, 0 to 1), to colour it by
    /// ([`confidence_rgb`]); empty: every point red.
    pub feature_point_confidence: &'a [f32],
}

/// The colour of a feature point by its confidence (an imported head's: the chance that it lies within 0.05 ENS0
/// of its true place): green at 0.8 and over, amber over 0.5, white at exactly 0.5 (not measured: no test head
/// gives its kind a true place), red under 0.5 (worth checking), grey at 0 (missing: nothing in the mesh near it,
/// an estimate).
pub fn confidence_rgb(confidence: f32) -> [u8; 3] {
    if confidence >= 0.8 {
        [40, 200, 70]
    } else if confidence == 0.5 {
        [240, 240, 240]
    } else if confidence > 0.5 {
        [245, 160, 30]
    } else if confidence > 0.0 {
        [230, 40, 40]
    } else {
        [170, 170, 170]
    }
}

/// Renders the head from the front, three-quarter and side into PNG files in `dir`; with `overlay`, the feature points
/// (red; an imported head's coloured by confidence, see [`MeshViews::feature_point_confidence`]) and the
/// hypothetical-face net (yellow, occluded parts hidden) are drawn over it (the paper's Fig. 2a/2d).
pub fn render_views(head: &Head, dir: &Path, overlay: bool) -> Result<Vec<PathBuf>, RenderError> {
    let normals = head.normals()?;
    let colors = head.colors();
    let tris = head.mesh.all_triangles();
    let neutral = head.neutral_points()?;
    let points: Vec<Vec3> = head.feature_points.values().map(|fp| fp.position).collect();
    render_mesh_views(
        &MeshViews {
            positions: &head.mesh.positions,
            normals: &normals,
            colors: &colors,
            triangles: &tris,
            net: &head.net,
            net_points: &neutral,
            feature_points: &points,
            feature_point_confidence: &[],
        },
        dir,
        overlay,
    )
}

/// [`render_views`] for any mesh with a net (an imported head).
pub fn render_mesh_views(m: &MeshViews<'_>, dir: &Path, overlay: bool) -> Result<Vec<PathBuf>, RenderError> {
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    let frame = m.net.frame(m.net_points)?;
    let mut out = Vec::new();
    for (name, yaw) in [("front", 0.0), ("three_quarter", 35.0), ("side", 90.0)] {
        let view = View::head(yaw, (640, 720));
        let (mut img, depth) = render(&view, m.positions, m.normals, m.colors, m.triangles);
        if overlay {
            let visible = |p: Vec3| -> Option<(f32, f32)> {
                let (x, y, z) = view.project(p)?;
                let (xi, yi) = (x as i64, y as i64);
                if xi < 0 || yi < 0 || xi >= view.size.0 as i64 || yi >= view.size.1 as i64 {
                    return None;
                }
                let d = depth[(yi as u32 * view.size.0 + xi as u32) as usize];
                (z <= d + 2e-4).then_some((x, y))
            };
            for patch in 0..m.net.patches.len() {
                for side in 0..4 {
                    let pts: Vec<Option<(f32, f32)>> = (0..=24)
                        .map(|k| {
                            let p = frame.side_point(m.net, patch, side, k as f32 / 24.0);
                            // Lift the curve a hair off the skin so the depth test keeps it.
                            visible(p + (p - Vec3::new(0.0, p.y, -10.0)).normalize_or_zero() * 0.8)
                        })
                        .collect();
                    for run in pts.split(|p| p.is_none()) {
                        let run: Vec<(f32, f32)> = run.iter().flatten().copied().collect();
                        polyline(&mut img, &run, [255, 220, 60]);
                    }
                }
            }
            for (k, &p) in m.feature_points.iter().enumerate() {
                if let Some((x, y)) = visible(p + (p - Vec3::new(0.0, p.y, -10.0)).normalize_or_zero() * 1.0) {
                    let colour = m
                        .feature_point_confidence
                        .get(k)
                        .map_or([230, 40, 40], |&c| confidence_rgb(c));
                    dot(&mut img, x, y, 2.5, colour);
                }
            }
        }
        let path = dir.join(format!("{name}.png"));
        img.save(&path).map_err(|e| image_error(&path, e))?;
        out.push(path);
    }
    Ok(out)
}
