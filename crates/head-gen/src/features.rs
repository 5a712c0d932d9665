//! The MPEG-4 feature points of the generated head, known by construction: the slits' corners and sides give the
//! lip and lid points, the parts give pupils, teeth and tongue; the rest snap to the skin vertex at the anatomical
//! position of the reference proportions.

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
    let grid = &skin.grid;
    let (rm, re) = (skin.lip_row, skin.eye_row);
    let x_of = |v: u32| mesh.positions[v as usize].x;
    let col_near = |row: usize, range: std::ops::RangeInclusive<usize>, x: f32| -> usize {
        range
            .min_by(|&a, &b| {
                (x_of(grid[row][a]) - x)
                    .abs()
                    .total_cmp(&(x_of(grid[row][b]) - x).abs())
            })
            .unwrap_or(0)
    };
    // Lips: corners, the upper side of the slit, the lower copies.
    let (ma, mb) = skin.mouth;
    put(&mut out, "2.4", grid[rm][mb]);
    put(&mut out, "2.5", grid[rm][ma]);
    put(&mut out, "8.3", grid[rm][mb + 1]);
    put(&mut out, "8.4", grid[rm][ma - 1]);
    let mid = col_near(rm, ma + 1..=mb - 1, 0.0);
    let (ql, qr) = (
        col_near(rm, ma + 1..=mb - 1, x_of(grid[rm][mb]) * 0.5),
        col_near(rm, ma + 1..=mb - 1, x_of(grid[rm][ma]) * 0.5),
    );
    put(&mut out, "2.2", grid[rm][mid]);
    put(&mut out, "2.6", grid[rm][ql]);
    put(&mut out, "2.7", grid[rm][qr]);
    put(&mut out, "2.3", skin.lower[&(rm, mid)]);
    put(&mut out, "2.8", skin.lower[&(rm, ql)]);
    put(&mut out, "2.9", skin.lower[&(rm, qr)]);
    // Eyes: corners and lid margins at the pupils.
    let (la, lb) = skin.left_eye;
    let (ra, rb) = skin.right_eye;
    put(&mut out, "3.11", grid[re][la]);
    put(&mut out, "3.7", grid[re][lb]);
    put(&mut out, "3.12", grid[re][ra]);
    put(&mut out, "3.8", grid[re][rb]);
    let lp = col_near(re, la + 1..=lb - 1, (x_of(grid[re][la]) + x_of(grid[re][lb])) * 0.5);
    let rp = col_near(re, ra + 1..=rb - 1, (x_of(grid[re][ra]) + x_of(grid[re][rb])) * 0.5);
    put(&mut out, "3.1", grid[re][lp]);
    put(&mut out, "3.2", grid[re][rp]);
    put(&mut out, "3.3", skin.lower[&(re, lp)]);
    put(&mut out, "3.4", skin.lower[&(re, rp)]);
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
    // Everything else: the skin vertex at the reference position (front points matched in x and y, the rest in 3-D).
    let reference = fap_codec::reference_face_points();
    let skin_vertices: Vec<u32> = grid.iter().flatten().copied().collect();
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
