//! The MPEG-4 feature points of the generated head, known by construction: the mouth's and eyes' edge loops give the
//! lip and lid points (cage vertices, which keep their indices through subdivision), the parts give pupils, teeth and
//! tongue; the rest snap to the skin vertex at the anatomical position of the reference proportions.

use std::collections::BTreeMap;

use glam::Vec3;
use hypoface_core::FeaturePointId;

use crate::{HeadMesh, PartsLayout, SkinLayout};

/// A feature point: its mesh vertex (None for 7.1, inside the neck) and position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FeaturePoint {
    /// Vertex index, when the point is a mesh vertex.
    pub vertex: Option<u32>,
    /// Position (mm).
    pub position: Vec3,
}

fn id(s: &str) -> FeaturePointId {
    match s.parse() {
        Ok(p) => p,
        Err(_) => unreachable!("fixed feature point name {s}"),
    }
}

/// Finds every feature point on the head.
pub fn feature_points(
    mesh: &HeadMesh,
    skin: &SkinLayout,
    parts: &PartsLayout,
) -> BTreeMap<FeaturePointId, FeaturePoint> {
    let mut out = BTreeMap::new();
    let put = |out: &mut BTreeMap<FeaturePointId, FeaturePoint>, name: &str, v: u32| {
        out.insert(
            id(name),
            FeaturePoint {
                vertex: Some(v),
                position: mesh.positions[v as usize],
            },
        );
    };
    // Lips: the lip line's corners and sides, the vermilion border's.
    let m = skin.mouth.len();
    let (q, h) = (m / 4, m / 2);
    let x_of = |v: u32| mesh.positions[v as usize].x;
    let lip = |j: usize, k: usize| skin.mouth.rings[j][k % m];
    // The upper-side vertex of loop j nearest x (searched over the left half, so that the right half mirrors it).
    let upper_near = |j: usize, x: f32| -> usize {
        (q..=h)
            .min_by(|&a, &b| (x_of(lip(j, a)) - x).abs().total_cmp(&(x_of(lip(j, b)) - x).abs()))
            .unwrap_or(q)
    };
    // The same eight points on the inner contour (the lip line, loop 0) and the outer one (the vermilion border,
    // loop 1): left and right corner, upper and lower middle, and the four midpoints between them.
    for (j, [left, right, up, down, up_left, up_right, down_left, down_right]) in [
        (0, ["2.4", "2.5", "2.2", "2.3", "2.6", "2.7", "2.8", "2.9"]),
        (1, ["8.3", "8.4", "8.1", "8.2", "8.5", "8.6", "8.7", "8.8"]),
    ] {
        put(&mut out, left, lip(j, h));
        put(&mut out, right, lip(j, 0));
        put(&mut out, up, lip(j, q));
        put(&mut out, down, lip(j, m - q));
        let k = upper_near(j, x_of(lip(j, h)) * 0.5);
        put(&mut out, up_left, lip(j, k));
        put(&mut out, up_right, lip(j, h - k));
        put(&mut out, down_left, lip(j, m - k));
        put(&mut out, down_right, lip(j, h + k));
    }
    // Cupid's bow: the highest vertex of the upper border on the left half.
    let y_of = |v: u32| mesh.positions[v as usize].y;
    let k = (q..h)
        .max_by(|&a, &b| y_of(lip(1, a)).total_cmp(&y_of(lip(1, b))))
        .unwrap_or(q);
    put(&mut out, "8.10", lip(1, k));
    put(&mut out, "8.9", lip(1, h - k));
    // Eyes: corners and lid margins over the pupils (a loop vertex sits right over each pupil), the fold above and
    // below them.
    for (loops, [inner_corner, outer_corner, upper, lower, upper_outer, lower_outer]) in [
        (&skin.left_eye, ["3.11", "3.7", "3.1", "3.3", "3.13", "3.9"]),
        (&skin.right_eye, ["3.8", "3.12", "3.2", "3.4", "3.14", "3.10"]),
    ] {
        let m = loops.len();
        let (lo_x, hi_x) = (loops.rings[0][0], loops.rings[0][m / 2]);
        // Loop vertex 0 is the corner at the lower x: the inner one on the left eye, the outer on the right.
        let (inner, outer) = if x_of(lo_x).abs() < x_of(hi_x).abs() {
            (lo_x, hi_x)
        } else {
            (hi_x, lo_x)
        };
        put(&mut out, inner_corner, inner);
        put(&mut out, outer_corner, outer);
        put(&mut out, upper, loops.rings[0][m / 4]);
        put(&mut out, lower, loops.rings[0][3 * m / 4]);
        put(&mut out, upper_outer, loops.rings[1][m / 4]);
        put(&mut out, lower_outer, loops.rings[1][3 * m / 4]);
    }
    // Nose: the tip is the core's foremost vertex on the midline, the wings' outer borders the corners of the loop
    // round them.
    let core = &skin.nose_core;
    let mid = core.first().map_or(0, |row| row.len() / 2);
    if let Some(tip) = core
        .iter()
        .map(|row| row[mid])
        .max_by(|&a, &b| mesh.positions[a as usize].z.total_cmp(&mesh.positions[b as usize].z))
    {
        put(&mut out, "9.3", tip);
    }
    let m = skin.nose.len();
    put(&mut out, "9.1", skin.nose.rings[0][m / 2]);
    put(&mut out, "9.2", skin.nose.rings[0][0]);
    put(&mut out, "3.5", parts.pupils[0]);
    put(&mut out, "3.6", parts.pupils[1]);
    put(&mut out, "9.8", parts.upper_teeth[0]);
    put(&mut out, "9.10", parts.upper_teeth[1]);
    put(&mut out, "9.11", parts.lower_teeth[0]);
    put(&mut out, "9.9", parts.lower_teeth[1]);
    for (k, n) in ["6.1", "6.2", "6.3", "6.4"].iter().enumerate() {
        put(&mut out, n, parts.tongue[k]);
    }
    put(&mut out, "11.4", skin.pole);
    // Everything else: the skin vertex at the reference position (front points matched in x and y, the rest in 3-D),
    // among the subdivided skin's plain-skin vertices.
    let reference = fap_codec::reference_face_points();
    let skin_vertices: Vec<u32> = {
        let mut v: Vec<u32> = mesh
            .submeshes
            .iter()
            .filter(|s| s.name == "skin")
            .flat_map(|s| s.faces.iter().flatten().copied())
            .filter(|&v| mesh.parts[v as usize] == hypoface_core::PartLabel::Skin)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    for (fid, target) in &reference {
        if out.contains_key(fid) || fid.to_string() == "7.1" || fid.to_string() == "11.5" {
            continue;
        }
        let front = target.z > 40.0;
        let score = |v: u32| {
            let d = mesh.positions[v as usize] - *target;
            if front {
                d.x * d.x + d.y * d.y + 0.02 * d.z * d.z
            } else {
                d.length_squared()
            }
        };
        if let Some(v) = skin_vertices
            .iter()
            .copied()
            .min_by(|&a, &b| score(a).total_cmp(&score(b)))
        {
            put(&mut out, &fid.to_string(), v);
        }
    }
    out.insert(
        id("7.1"),
        FeaturePoint {
            vertex: None,
            position: Vec3::new(0.0, -100.0, -15.0),
        },
    );
    out
}
