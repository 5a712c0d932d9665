//! A small CPU rasterizer for looking at the head: perspective camera, z-buffer, two-sided Lambert shading with a key,
//! fill and rim light, per-vertex colours; optional feature-point dots and curve overlays. Deterministic.

use glam::{Mat4, Vec3, Vec4};
use image::{Rgb, RgbImage};

/// A camera looking at the head from `yaw_deg` (0 = front, 90 = from the face's left side).
#[derive(Clone, Copy, Debug)]
pub struct View {
    /// Rotation about +y, degrees.
    pub yaw_deg: f32,
    /// Image width and height.
    pub size: (u32, u32),
    /// Point looked at (mm).
    pub target: Vec3,
    /// Camera distance (mm).
    pub distance: f32,
    /// Vertical field of view, degrees.
    pub fov_deg: f32,
}

impl View {
    /// A view of the face from `yaw_deg`, framing the head.
    pub fn head(yaw_deg: f32, size: (u32, u32)) -> View {
        View {
            yaw_deg,
            size,
            target: Vec3::new(0.0, -20.0, 0.0),
            distance: 700.0,
            fov_deg: 24.0,
        }
    }

    fn matrices(&self) -> (Mat4, Vec3) {
        let yaw = self.yaw_deg.to_radians();
        let eye = self.target + Vec3::new(yaw.sin(), 0.05, yaw.cos()) * self.distance;
        let view = Mat4::look_at_rh(eye, self.target, Vec3::Y);
        let proj = Mat4::perspective_rh(
            self.fov_deg.to_radians(),
            self.size.0 as f32 / self.size.1 as f32,
            10.0,
            5000.0,
        );
        (proj * view, eye)
    }

    /// Pixel coordinates and depth of a point, or None behind the camera.
    pub fn project(&self, p: Vec3) -> Option<(f32, f32, f32)> {
        let (m, _) = self.matrices();
        let c = m * Vec4::new(p.x, p.y, p.z, 1.0);
        if c.w <= 0.0 {
            return None;
        }
        let n = c / c.w;
        Some((
            (n.x * 0.5 + 0.5) * self.size.0 as f32,
            (0.5 - n.y * 0.5) * self.size.1 as f32,
            n.z,
        ))
    }
}

/// Rasterizes `triangles` with a z-buffer: `put(x, y, triangle, barycentrics)` for each pixel a triangle wins when
/// it is drawn (later triangles may overwrite it). Returns the depth buffer.
fn rasterize(
    view: &View,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    mut put: impl FnMut(u32, u32, usize, [f32; 3]),
) -> Vec<f32> {
    let (w, h) = view.size;
    let mut depth = vec![f32::INFINITY; (w * h) as usize];
    let proj: Vec<Option<(f32, f32, f32)>> = positions.iter().map(|p| view.project(*p)).collect();
    for (ti, t) in triangles.iter().enumerate() {
        let [a, b, c] = t.map(|i| i as usize);
        let (Some(&Some(pa)), Some(&Some(pb)), Some(&Some(pc))) = (proj.get(a), proj.get(b), proj.get(c)) else {
            continue;
        };
        let (minx, maxx) = (
            pa.0.min(pb.0).min(pc.0).floor().max(0.0) as i32,
            pa.0.max(pb.0).max(pc.0).ceil().min(w as f32 - 1.0) as i32,
        );
        let (miny, maxy) = (
            pa.1.min(pb.1).min(pc.1).floor().max(0.0) as i32,
            pa.1.max(pb.1).max(pc.1).ceil().min(h as f32 - 1.0) as i32,
        );
        let area = (pb.0 - pa.0) * (pc.1 - pa.1) - (pc.0 - pa.0) * (pb.1 - pa.1);
        if area.abs() < 1e-9 {
            continue;
        }
        for y in miny..=maxy {
            for x in minx..=maxx {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let w0 = ((pb.0 - px) * (pc.1 - py) - (pc.0 - px) * (pb.1 - py)) / area;
                let w1 = ((pc.0 - px) * (pa.1 - py) - (pa.0 - px) * (pc.1 - py)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * pa.2 + w1 * pb.2 + w2 * pc.2;
                let k = (y as u32 * w + x as u32) as usize;
                if z >= depth[k] {
                    continue;
                }
                depth[k] = z;
                put(x as u32, y as u32, ti, [w0, w1, w2]);
            }
        }
    }
    depth
}

/// Renders triangles with per-vertex positions, normals and colours.
pub fn render(
    view: &View,
    positions: &[Vec3],
    normals: &[Vec3],
    colors: &[Vec3],
    triangles: &[[u32; 3]],
) -> (RgbImage, Vec<f32>) {
    let (w, h) = view.size;
    let mut img = RgbImage::from_pixel(w, h, Rgb([38, 44, 58]));
    let (_, eye) = view.matrices();
    let lights = [
        (Vec3::new(0.5, 0.6, 0.8).normalize(), 0.85f32),
        (Vec3::new(-0.7, 0.1, 0.5).normalize(), 0.35),
        (Vec3::new(0.0, 0.4, -1.0).normalize(), 0.25),
    ];
    let yaw = view.yaw_deg.to_radians();
    let rot = Mat4::from_rotation_y(yaw);
    let at = |v: &[Vec3], i: u32| v.get(i as usize).copied().unwrap_or(Vec3::ZERO);
    let depth = rasterize(view, positions, triangles, |x, y, ti, [w0, w1, w2]| {
        let [a, b, c] = triangles[ti];
        let p = at(positions, a) * w0 + at(positions, b) * w1 + at(positions, c) * w2;
        let mut n = (at(normals, a) * w0 + at(normals, b) * w1 + at(normals, c) * w2).normalize_or_zero();
        let to_eye = (eye - p).normalize_or_zero();
        if n.dot(to_eye) < 0.0 {
            n = -n;
        }
        let col = at(colors, a) * w0 + at(colors, b) * w1 + at(colors, c) * w2;
        let mut shade = 0.18;
        for (l, i) in lights {
            shade += i * n.dot(rot.transform_vector3(l)).max(0.0);
        }
        let v = (col * shade).clamp(Vec3::ZERO, Vec3::ONE);
        // Gamma-encode for the PNG.
        let g = |c: f32| (c.powf(1.0 / 2.2) * 255.0).round() as u8;
        img.put_pixel(x, y, Rgb([g(v.x), g(v.y), g(v.z)]));
    });
    (img, depth)
}

/// A label render: each pixel holds the label of the triangle seen there (the label of its first vertex, from
/// `labels`, one per vertex), or [`NO_LABEL`] where no triangle is. Row-major, `view.size` pixels. What tests use
/// to ask what is visible where (teeth between closed lips …), with no shading in the way.
pub fn render_labels(view: &View, positions: &[Vec3], triangles: &[[u32; 3]], labels: &[u8]) -> Vec<u8> {
    let (w, h) = view.size;
    let mut out = vec![NO_LABEL; (w * h) as usize];
    rasterize(view, positions, triangles, |x, y, ti, _| {
        out[(y * w + x) as usize] = labels.get(triangles[ti][0] as usize).copied().unwrap_or(NO_LABEL);
    });
    out
}

/// The label of a pixel no triangle covers in [`render_labels`].
pub const NO_LABEL: u8 = 255;

/// Draws a filled dot.
pub fn dot(img: &mut RgbImage, x: f32, y: f32, r: f32, color: [u8; 3]) {
    let (w, h) = img.dimensions();
    for dy in -(r as i32)..=(r as i32) {
        for dx in -(r as i32)..=(r as i32) {
            if (dx * dx + dy * dy) as f32 <= r * r {
                let (px, py) = (x as i32 + dx, y as i32 + dy);
                if px >= 0 && py >= 0 && (px as u32) < w && (py as u32) < h {
                    img.put_pixel(px as u32, py as u32, Rgb(color));
                }
            }
        }
    }
}

/// Draws a polyline of projected points (1 px).
pub fn polyline(img: &mut RgbImage, pts: &[(f32, f32)], color: [u8; 3]) {
    let (w, h) = img.dimensions();
    for s in pts.windows(2) {
        let (a, b) = (s[0], s[1]);
        let n = ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).max(1);
        for k in 0..=n {
            let t = k as f32 / n as f32;
            let (x, y) = (a.0 + (b.0 - a.0) * t, a.1 + (b.1 - a.1) * t);
            if x >= 0.0 && y >= 0.0 && (x as u32) < w && (y as u32) < h {
                img.put_pixel(x as u32, y as u32, Rgb(color));
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearer_triangle_labels_the_pixel_and_the_background_has_none() {
        // A big far triangle (label 1) and a small near one in front of its middle (label 2).
        let positions = [
            Vec3::new(-60.0, -60.0, 0.0),
            Vec3::new(60.0, -60.0, 0.0),
            Vec3::new(0.0, 60.0, 0.0),
            Vec3::new(-10.0, -10.0, 20.0),
            Vec3::new(10.0, -10.0, 20.0),
            Vec3::new(0.0, 10.0, 20.0),
        ];
        let labels = [1, 1, 1, 2, 2, 2];
        let view = View {
            target: Vec3::ZERO,
            ..View::head(0.0, (64, 64))
        };
        // Drawn near first, then far: the depth test keeps the near one.
        let ids = render_labels(&view, &positions, &[[3, 4, 5], [0, 1, 2]], &labels);
        let at = |x: usize, y: usize| ids[y * 64 + x];
        assert_eq!(at(32, 33), 2);
        assert_eq!(at(32, 40), 1);
        assert_eq!(at(1, 1), NO_LABEL);
        // Shaded and label renders cover the same pixels.
        let (img, _) = render(&view, &positions, &[Vec3::Z; 6], &[Vec3::ONE; 6], &[[0, 1, 2]]);
        let only_far = render_labels(&view, &positions, &[[0, 1, 2]], &labels);
        for (k, p) in img.pixels().enumerate() {
            assert_eq!(only_far[k] == NO_LABEL, p.0 == [38, 44, 58], "pixel {k}");
        }
    }
}
