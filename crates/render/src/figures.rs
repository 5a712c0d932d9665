//! The paper's lip figures on the default head: Fig. 10 (a stretched mouth from the front, the neutral and the
//! deformed net and the cheek point) and Fig. 11 (/w/ from the side, with and without the lip extrusion of eq. 7).

use std::path::{Path, PathBuf};

use glam::Vec3;
use hypoface_core::{MeshVertex, VertexRings, vertex_normals};
use hypoface_head_gen::{H_SHAPE, HeadRig, W_SHAPE, encode_frame};

use crate::raster::{View, dot, polyline, render};
use crate::{RenderError, image_error, io_error};

fn shade(rig: &HeadRig, positions: &[Vec3], view: &View) -> Result<(image::RgbImage, Vec<f32>), RenderError> {
    let tris = rig.head.mesh.all_triangles();
    let rings = VertexRings::from_triangles(positions.len(), &tris)?;
    let mut mv = vec![MeshVertex::default(); positions.len()];
    vertex_normals(positions, &rings, &mut mv)?;
    let normals: Vec<Vec3> = mv.iter().map(|v| Vec3::from_array(v.normal)).collect();
    Ok(render(view, positions, &normals, &rig.head.colors(), &tris))
}

fn save(img: &image::RgbImage, p: PathBuf) -> Result<PathBuf, RenderError> {
    img.save(&p).map_err(|e| image_error(&p, e))?;
    Ok(p)
}

/// Writes `fig10_front_stretch.png`, `fig11_w_side.png` (and the two side views it overlays) into `dir`.
pub fn render_lip_figures(rig: &HeadRig, dir: &Path) -> Result<Vec<PathBuf>, RenderError> {
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    let mut out = Vec::new();
    // Fig. 11: the side view of /w/, B with the extrusion, A (outline) without.
    let side = View {
        target: Vec3::new(0.0, -60.0, 60.0),
        distance: 420.0,
        ..View::head(90.0, (640, 640))
    };
    let (fw, _) = encode_frame(rig, &W_SHAPE, 0.075)?;
    let (f0, _) = encode_frame(rig, &W_SHAPE, 0.0)?;
    let with = rig.deform(&fw)?;
    let without = rig.deform(&f0)?;
    let (mut img, _) = shade(rig, &with, &side)?;
    let (img0, depth0) = shade(rig, &without, &side)?;
    out.push(save(&img, dir.join("fig11_w_side_extruded.png"))?);
    out.push(save(&img0, dir.join("fig11_w_side_flat.png"))?);
    // The silhouette of the flat version, drawn over the extruded one.
    let (w, h) = side.size;
    let covered = |x: u32, y: u32| depth0[(y * w + x) as usize].is_finite();
    for y in 1..h - 1 {
        for x in 1..w - 1 {
            if covered(x, y) && (!covered(x + 1, y) || !covered(x - 1, y) || !covered(x, y + 1) || !covered(x, y - 1)) {
                img.put_pixel(x, y, image::Rgb([60, 200, 255]));
            }
        }
    }
    out.push(save(&img, dir.join("fig11_w_side.png"))?);
    // Fig. 10: the front of a stretched mouth with the neutral net (blue) and the deformed one (yellow), cheek point
    // A (neutral, blue) and B (moved, yellow).
    let front = View {
        target: Vec3::new(0.0, -45.0, 60.0),
        distance: 480.0,
        ..View::head(0.0, (640, 640))
    };
    let (fh, _) = encode_frame(rig, &H_SHAPE, 0.075)?;
    let moved = rig.deform(&fh)?;
    let (mut img, _) = shade(rig, &moved, &front)?;
    let neutral = rig.head.neutral_points()?;
    let (posed, _) = rig.pose(&fh)?;
    let net = &rig.head.net;
    for (pts, color) in [(&neutral, [70u8, 110, 255]), (&posed, [255, 220, 60])] {
        let frame = net.frame(pts)?;
        for (i, patch) in net.patches.iter().enumerate() {
            if !["cheek", "upper_lip", "lower_lip", "nose"]
                .iter()
                .any(|r| net.regions[patch.region as usize].starts_with(r))
            {
                continue;
            }
            for side in 0..4 {
                let line: Vec<(f32, f32)> = (0..=24)
                    .filter_map(|k| {
                        let t = k as f32 / 24.0;
                        let (u, v) = [(t, 0.0), (0.0, t), (t, 1.0), (1.0, t)][side];
                        front
                            .project(frame.eval(net, i, u, v) + Vec3::Z * 2.0)
                            .map(|p| (p.0, p.1))
                    })
                    .collect();
                polyline(&mut img, &line, color);
            }
        }
    }
    let cheek = net.point_index("5.1".parse().map_err(RenderError::Core)?).unwrap_or(0);
    for (pts, color) in [(&neutral, [70u8, 110, 255]), (&posed, [255, 220, 60])] {
        if let Some((x, y, _)) = front.project(pts[cheek] + Vec3::Z * 2.0) {
            dot(&mut img, x, y, 4.0, color);
        }
    }
    out.push(save(&img, dir.join("fig10_front_stretch.png"))?);
    Ok(out)
}
