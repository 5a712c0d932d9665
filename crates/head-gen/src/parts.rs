//! The rigid parts: eyeballs with iris and pupil, upper and lower teeth arches with gums, the tongue.

use glam::Vec3;
use hypoface_core::{JAW_GROUP, LEFT_EYE_GROUP, PartLabel, RIGHT_EYE_GROUP, SKULL_GROUP};

use crate::{HeadMesh, HeadParams};

/// Indices of the special vertices of the parts.
#[derive(Clone, Debug, Default)]
pub struct PartsLayout {
    /// Front (pupil centre) vertex of the left and right eyeball.
    pub pupils: [u32; 2],
    /// Upper teeth: top front (gum line, 9.8) and incisal edge (9.10).
    pub upper_teeth: [u32; 2],
    /// Lower teeth: incisal edge (9.11) and bottom front (9.9).
    pub lower_teeth: [u32; 2],
    /// Tongue: tip (6.1), body centre (6.2), left border (6.3), right border (6.4).
    pub tongue: [u32; 4],
}

/// A UV sphere cap (θ from the +z pole up to `max_angle`), as its own vertices; returns the pole's index.
#[allow(clippy::too_many_arguments, reason = "a small geometric helper")]
fn sphere_cap(
    mesh: &mut HeadMesh,
    name: &'static str,
    material: &'static str,
    c: Vec3,
    r: f32,
    max_angle: f32,
    rings: usize,
    segs: usize,
    part: PartLabel,
    group: u32,
) -> u32 {
    let pole = mesh.vertex(c + Vec3::Z * r, [0.5, 0.5], part, group);
    let mut ring_idx = Vec::new();
    for k in 1..=rings {
        let a = max_angle * k as f32 / rings as f32;
        let mut ring = Vec::new();
        for s in 0..segs {
            let b = std::f32::consts::TAU * s as f32 / segs as f32;
            let d = Vec3::new(a.sin() * b.cos(), a.sin() * b.sin(), a.cos());
            let uv = [0.5 + 0.5 * d.x, 0.5 - 0.5 * d.y];
            ring.push(mesh.vertex(c + d * r, uv, part, group));
        }
        ring_idx.push(ring);
    }
    let list = mesh.submesh(name, material);
    for s in 0..segs {
        let t = (s + 1) % segs;
        HeadMesh::tri(list, pole, ring_idx[0][s], ring_idx[0][t]);
    }
    for k in 0..rings - 1 {
        for s in 0..segs {
            let t = (s + 1) % segs;
            let (a, b, c2, d) = (ring_idx[k][s], ring_idx[k + 1][s], ring_idx[k + 1][t], ring_idx[k][t]);
            HeadMesh::quad(list, a, b, c2, d);
        }
    }
    pole
}

/// A band along the dental arch z = front − depth·(x/half)²: a closed box section between heights `y0` (top) and
/// `y1` (bottom), `thickness` deep, as its own vertices. Returns (front top, front bottom) vertex indices.
#[allow(clippy::too_many_arguments, reason = "a small geometric helper")]
fn arch_band(
    mesh: &mut HeadMesh,
    name: &'static str,
    material: &'static str,
    p: &HeadParams,
    front_z: f32,
    y0: f32,
    y1: f32,
    thickness: f32,
    part: PartLabel,
    group: u32,
) -> (u32, u32) {
    let half = p.arch_width * 0.5;
    let n = 24usize;
    let mut sections = Vec::new();
    let mut front = (0, 0);
    for k in 0..=n {
        let s = -1.0 + 2.0 * k as f32 / n as f32;
        let x = half * s;
        let z = front_z - p.arch_depth * s * s;
        let tangent = Vec3::new(1.0, 0.0, -2.0 * p.arch_depth * s / half).normalize();
        let outward = Vec3::new(-tangent.z, 0.0, tangent.x);
        let o = Vec3::new(x, 0.0, z);
        let inner = o - outward * thickness;
        let uv = [k as f32 / n as f32, 0.0];
        let quad = [
            mesh.vertex(o + Vec3::Y * y0, uv, part, group),
            mesh.vertex(o + Vec3::Y * y1, uv, part, group),
            mesh.vertex(inner + Vec3::Y * y1, uv, part, group),
            mesh.vertex(inner + Vec3::Y * y0, uv, part, group),
        ];
        if k == n / 2 {
            front = (quad[0], quad[1]);
        }
        sections.push(quad);
    }
    let list = mesh.submesh(name, material);
    for k in 0..n {
        for e in 0..4 {
            let f = (e + 1) % 4;
            let (a, b, c, d) = (sections[k][e], sections[k][f], sections[k + 1][f], sections[k + 1][e]);
            HeadMesh::quad(list, a, b, c, d);
        }
    }
    for (sec, flip) in [(sections[0], true), (sections[n], false)] {
        if flip {
            HeadMesh::tri(list, sec[0], sec[2], sec[1]);
            HeadMesh::tri(list, sec[0], sec[3], sec[2]);
        } else {
            HeadMesh::tri(list, sec[0], sec[1], sec[2]);
            HeadMesh::tri(list, sec[0], sec[2], sec[3]);
        }
    }
    front
}

/// Adds eyes, teeth, gums and tongue to `mesh`.
pub fn build_parts(p: &HeadParams, mesh: &mut HeadMesh) -> PartsLayout {
    let mut lay = PartsLayout::default();
    let r = p.eyeball_diameter * 0.5;
    let iris_angle = (p.iris_diameter * 0.5 / r).asin();
    let pupil_angle = (p.iris_diameter / 6.0 / r).asin();
    for (k, sign, part, group) in [
        (0usize, 1.0f32, PartLabel::LeftEye, LEFT_EYE_GROUP),
        (1, -1.0, PartLabel::RightEye, RIGHT_EYE_GROUP),
    ] {
        let c = p.left_eye_center() * Vec3::new(sign, 1.0, 1.0);
        sphere_cap(
            mesh,
            "eye_white",
            "eye_white",
            c,
            r,
            std::f32::consts::PI,
            16,
            32,
            part,
            group,
        );
        sphere_cap(mesh, "iris", "iris", c, r + 0.05, iris_angle, 4, 32, part, group);
        lay.pupils[k] = sphere_cap(mesh, "pupil", "pupil", c, r + 0.1, pupil_angle, 2, 16, part, group);
    }
    // Teeth touch at the lip line's height, a little behind the lips.
    let lip = p.lip_y();
    let front_z = 78.0;
    let edge = lip - 0.5;
    let up = arch_band(
        mesh,
        "teeth",
        "teeth",
        p,
        front_z,
        edge + p.incisor_height,
        edge,
        6.5,
        PartLabel::UpperTeeth,
        SKULL_GROUP,
    );
    let lo = arch_band(
        mesh,
        "teeth",
        "teeth",
        p,
        front_z - 1.0,
        edge,
        edge - p.incisor_height * 0.9,
        6.0,
        PartLabel::LowerTeeth,
        JAW_GROUP,
    );
    lay.upper_teeth = [up.0, up.1];
    lay.lower_teeth = [lo.0, lo.1];
    arch_band(
        mesh,
        "gums",
        "gums",
        p,
        front_z - 1.0,
        edge + p.incisor_height + 5.0,
        edge + p.incisor_height - 0.5,
        8.5,
        PartLabel::UpperGums,
        SKULL_GROUP,
    );
    arch_band(
        mesh,
        "gums",
        "gums",
        p,
        front_z - 2.0,
        edge - p.incisor_height * 0.9 + 0.5,
        edge - p.incisor_height * 0.9 - 5.0,
        8.0,
        PartLabel::LowerGums,
        JAW_GROUP,
    );
    // Tongue: a flattened ellipsoid inside the lower arch, its tip at the teeth's boundary.
    let tip_z = front_z - 5.0;
    let c = Vec3::new(0.0, edge - 4.0, tip_z - 24.0);
    let radii = Vec3::new(19.0, 5.0, 24.0);
    let (rings, segs) = (10usize, 24usize);
    let mut grid = Vec::new();
    for k in 0..=rings {
        let a = std::f32::consts::PI * k as f32 / rings as f32;
        let mut ring = Vec::new();
        for s in 0..segs {
            let b = std::f32::consts::TAU * s as f32 / segs as f32;
            let d = Vec3::new(a.sin() * b.cos(), a.sin() * b.sin(), a.cos());
            let uv = [s as f32 / segs as f32, k as f32 / rings as f32];
            ring.push(mesh.vertex(c + d * radii, uv, PartLabel::Tongue, JAW_GROUP));
            if k > 0 && k < rings {
                continue;
            }
            break;
        }
        grid.push(ring);
    }
    let list = mesh.submesh("tongue", "tongue");
    for k in 0..rings {
        for s in 0..segs {
            let t = (s + 1) % segs;
            let g = |k: usize, s: usize| grid[k][s.min(grid[k].len() - 1)];
            HeadMesh::quad(list, g(k, s), g(k + 1, s), g(k + 1, t), g(k, t));
        }
    }
    // Tip = the +z pole; centre top = the ring at the middle, straight up; borders = the middle ring at ±x.
    let mid = rings / 2;
    lay.tongue = [grid[0][0], grid[mid][segs / 4], grid[mid][0], grid[mid][segs / 2]];
    lay
}
