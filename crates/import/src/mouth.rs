//! Opening the mouth: a head whose lips are joined (a filled mouth, a welded lip line) is cut along the inner lip
//! line between the corners. Near the line, each vertex is above it, below it or on it (within a tolerance);
//! triangles with vertices on both sides fill the mouth and are removed, vertices on the line shared by upper- and
//! lower-lip triangles are split in two (the lower lip's triangles take the copy), and the vertices near the line
//! are labelled upper or lower lip so that binding keeps them on their own patches.

use std::collections::{BTreeMap, HashMap};

use glam::Vec3;
use hypoface_core::{FeaturePointId, PartLabel};

/// What the cut did.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct MouthCut {
    /// Triangles that joined the lips, removed.
    pub removed_triangles: usize,
    /// Vertices on the lip line split in two.
    pub split_vertices: usize,
}

impl MouthCut {
    pub fn was_cut(&self) -> bool {
        self.removed_triangles > 0 || self.split_vertices > 0
    }
}

/// The mesh's per-vertex arrays that a split vertex copies.
pub(crate) struct VertexArrays<'a> {
    pub positions: &'a mut Vec<Vec3>,
    pub parts: &'a mut Vec<PartLabel>,
    pub rigid_groups: &'a mut Vec<u32>,
    pub mesh_of_vertex: &'a mut Vec<u32>,
    pub colors: &'a mut Vec<[f32; 3]>,
    /// The file's vertex each vertex stands for (`u32::MAX` for added parts).
    pub source: &'a mut Vec<u32>,
}

fn point(fp: &BTreeMap<FeaturePointId, Vec3>, name: &str) -> Option<Vec3> {
    name.parse::<FeaturePointId>().ok().and_then(|id| fp.get(&id)).copied()
}

/// The lip line: the middle of the inner contours (2.5 2.7 2.2 2.6 2.4 over 2.5 2.9 2.3 2.8 2.4) as knots in x
/// order, and MNS0 measured on it.
struct LipLine {
    knots: Vec<Vec3>,
    mns0: f32,
}

impl LipLine {
    fn new(fp: &BTreeMap<FeaturePointId, Vec3>) -> Option<LipLine> {
        let names_upper = ["2.5", "2.7", "2.2", "2.6", "2.4"];
        let names_lower = ["2.5", "2.9", "2.3", "2.8", "2.4"];
        let upper: Vec<Vec3> = names_upper.iter().map(|n| point(fp, n)).collect::<Option<_>>()?;
        let lower: Vec<Vec3> = names_lower.iter().map(|n| point(fp, n)).collect::<Option<_>>()?;
        let nose = point(fp, "9.15")?;
        let mut knots: Vec<Vec3> = upper.iter().zip(&lower).map(|(a, b)| (*a + *b) * 0.5).collect();
        let mns0 = (nose.y - knots[2].y).abs().max(1e-3);
        knots.sort_by(|a, b| a.x.total_cmp(&b.x));
        Some(LipLine { knots, mns0 })
    }

    /// The line at `x` (held at the corners beyond them).
    fn at(&self, x: f32) -> Vec3 {
        let k = &self.knots;
        for w in k.windows(2) {
            if x >= w[0].x && x <= w[1].x {
                let t = (x - w[0].x) / (w[1].x - w[0].x).max(1e-6);
                return w[0] + (w[1] - w[0]) * t;
            }
        }
        if x < k[0].x { k[0] } else { k[k.len() - 1] }
    }

    /// The corners' x: (right, left).
    fn x_range(&self) -> (f32, f32) {
        (self.knots[0].x, self.knots[self.knots.len() - 1].x)
    }
}

/// Cuts the mouth open where the lips are joined (MPEG-4 frame; `skin` tells which vertices may be cut).
pub(crate) fn cut_mouth(
    v: VertexArrays<'_>,
    triangles: &mut Vec<[u32; 3]>,
    skin: &dyn Fn(usize) -> bool,
    fp: &BTreeMap<FeaturePointId, Vec3>,
) -> MouthCut {
    let Some(line) = LipLine::new(fp) else {
        return MouthCut::default();
    };
    let mns0 = line.mns0;
    let (x_lo, x_hi) = line.x_range();
    let margin = (x_hi - x_lo) * 0.03;
    let line_at = |x: f32| line.at(x);
    let eps = 0.03 * mns0;
    let band = 0.3 * mns0;
    // Side of each vertex near the line: 1 above, -1 below, 0 on it; None outside the mouth's band.
    let side: Vec<Option<i8>> = v
        .positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            if !skin(i) || p.x <= x_lo + margin || p.x >= x_hi - margin {
                return None;
            }
            let l = line_at(p.x);
            let s = p.y - l.y;
            if s.abs() > band || p.z < l.z - 0.5 * mns0 {
                return None;
            }
            Some(if s > eps {
                1
            } else if s < -eps {
                -1
            } else {
                0
            })
        })
        .collect();
    let mut cut = MouthCut::default();
    let mut keep = Vec::with_capacity(triangles.len());
    let mut tri_side = Vec::with_capacity(triangles.len());
    for t in triangles.iter() {
        let s: Option<Vec<i8>> = t.iter().map(|&i| side[i as usize]).collect();
        match s {
            Some(s) => {
                let above = s.contains(&1);
                let below = s.contains(&-1);
                if above && below || (!above && !below) {
                    cut.removed_triangles += 1;
                    continue;
                }
                keep.push(*t);
                tri_side.push(if above { 1 } else { -1 });
            }
            None => {
                keep.push(*t);
                tri_side.push(0);
            }
        }
    }
    // Vertices on the line used from both sides are split: the lower lip's triangles take a copy.
    let mut used: HashMap<u32, (bool, bool)> = HashMap::new();
    for (t, s) in keep.iter().zip(&tri_side) {
        for &i in t {
            if side[i as usize] == Some(0) {
                let e = used.entry(i).or_default();
                if *s > 0 {
                    e.0 = true;
                } else if *s < 0 {
                    e.1 = true;
                }
            }
        }
    }
    let mut copy: HashMap<u32, u32> = HashMap::new();
    let mut shared: Vec<u32> = used.iter().filter(|(_, (a, b))| *a && *b).map(|(i, _)| *i).collect();
    shared.sort_unstable();
    for i in shared {
        let n = v.positions.len() as u32;
        let k = i as usize;
        v.positions.push(v.positions[k]);
        v.parts.push(PartLabel::LowerLip);
        v.rigid_groups.push(v.rigid_groups[k]);
        v.mesh_of_vertex.push(v.mesh_of_vertex[k]);
        v.colors.push(v.colors[k]);
        v.source.push(v.source[k]);
        v.parts[k] = PartLabel::UpperLip;
        copy.insert(i, n);
        cut.split_vertices += 1;
    }
    for (t, s) in keep.iter_mut().zip(&tri_side) {
        if *s < 0 {
            for i in t.iter_mut() {
                if let Some(c) = copy.get(i) {
                    *i = *c;
                }
            }
        }
    }
    // Labels near the line follow the side.
    for (i, s) in side.iter().enumerate() {
        match s {
            Some(1) => v.parts[i] = PartLabel::UpperLip,
            Some(-1) => v.parts[i] = PartLabel::LowerLip,
            _ => {}
        }
    }
    for (i, (up, down)) in &used {
        if copy.contains_key(i) {
            continue;
        }
        if *up && !*down {
            v.parts[*i as usize] = PartLabel::UpperLip;
        } else if *down && !*up {
            v.parts[*i as usize] = PartLabel::LowerLip;
        }
    }
    *triangles = keep;
    cut
}

/// How far from the lip line the boundary vertices moved may lie: in height, and behind it in depth (MNS0).
const BAND_MNS0: f32 = 0.25;
const DEPTH_MNS0: f32 = 0.5;
/// How far past the lip line each lip's edge is put at rest (MNS0).
const OVERLAP_MNS0: f32 = 0.005;
/// A lip's top row closed over at the line: how much nearer the line a neighbour of its own lip may lie (MNS0), and
/// how near in x a boundary vertex of its own lip keeps it from being taken for one (MNS0).
const RIDGE_MNS0: f32 = 0.02;
const RIDGE_EDGE_REACH_MNS0: f32 = 0.1;

/// Seals the lips at rest on the mesh itself: after the cut (or a slit the file had) and after the net closed lips
/// that were apart, the inner edges of the two lips may still leave a sliver between them where the edge runs
/// between the contour's points (a row of removed triangles, a crescent toward the corners). Every vertex on the
/// mouth's open boundary between the corners, labelled upper or lower lip, is put a hair (0.005 MNS0) past the lip
/// line's height (the middle of the inner contour, through 2.5 2.7 2.2 2.6 2.4 and 2.9 2.3 2.8), so that the two
/// edges overlap rather than meet exactly (a seam that leaves pixel centres neither covers), and the lip vertices
/// next to it follow by half its move; depth is kept. Only vertices within 0.25 MNS0 of the line's height and 0.5
/// MNS0 of its depth move (a re-meshed lip's slit edge can lie that far from the line). Returns how many boundary
/// vertices moved, and the largest move (mm).
pub(crate) fn seal_at_rest(
    positions: &mut [Vec3],
    triangles: &[[u32; 3]],
    parts: &[PartLabel],
    fp: &BTreeMap<FeaturePointId, Vec3>,
) -> (usize, f32) {
    let Some(line) = LipLine::new(fp) else {
        return (0, 0.0);
    };
    let mns0 = line.mns0;
    let (x_lo, x_hi) = line.x_range();
    let line_at = |x: f32| line.at(x);
    let line_y = |x: f32| line_at(x).y;
    let lip = |i: usize| matches!(parts.get(i), Some(PartLabel::UpperLip | PartLabel::LowerLip));
    let near: Vec<bool> = positions
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let l = line_at(p.x);
            lip(i) && p.x > x_lo && p.x < x_hi && (p.y - l.y).abs() < BAND_MNS0 * mns0 && p.z > l.z - DEPTH_MNS0 * mns0
        })
        .collect();
    // Boundary edges (used by one triangle) between lip vertices near the line: only triangles with two such
    // vertices can hold one.
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    for t in triangles
        .iter()
        .filter(|t| t.iter().filter(|&&v| near[v as usize]).count() >= 2)
    {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            if near[a as usize] && near[b as usize] {
                *edges.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
    }
    let mut edge_vertices: Vec<u32> = edges
        .iter()
        .filter(|(_, n)| **n == 1)
        .flat_map(|(e, _)| [e.0, e.1])
        .collect();
    edge_vertices.sort_unstable();
    edge_vertices.dedup();
    if edge_vertices.is_empty() {
        return (0, 0.0);
    }
    let mut delta: Vec<Option<f32>> = vec![None; positions.len()];
    let mut largest = 0f32;
    // Each lip's edge a hair past the line, so that the two overlap rather than meet on it: edges that meet exactly
    // leave pixel centres on the seam that neither covers (a row of teeth seen through closed lips).
    let past_the_line = |i: u32| {
        let past = match parts.get(i as usize) {
            Some(PartLabel::UpperLip) => -OVERLAP_MNS0 * mns0,
            Some(PartLabel::LowerLip) => OVERLAP_MNS0 * mns0,
            _ => 0.0,
        };
        let p = positions[i as usize];
        line_y(p.x) + past - p.y
    };
    for &i in &edge_vertices {
        let d = past_the_line(i);
        largest = largest.max(d.abs());
        delta[i as usize] = Some(d);
    }
    // A lip closed over at the line (a cut that ran along the other lip's edge, which is the boundary there, and left
    // this one's top whole: h28's lower lip 0.6 mm under the upper's edge, the added teeth seen between them): its
    // top row, where no boundary vertex of its own is near — lip vertices near the line, off the boundary, with no
    // neighbour of their own lip nearer the line by more than [`RIDGE_MNS0`] — goes a hair past the line as an edge
    // does, where it falls short of it.
    let edge_x: Vec<(f32, PartLabel)> = edge_vertices
        .iter()
        .filter_map(|&i| Some((positions[i as usize].x, *parts.get(i as usize)?)))
        .collect();
    let mut neighbours: HashMap<u32, Vec<u32>> = HashMap::new();
    for t in triangles
        .iter()
        .filter(|t| t.iter().any(|&v| near[v as usize] && delta[v as usize].is_none()))
    {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            neighbours.entry(a).or_default().push(b);
            neighbours.entry(b).or_default().push(a);
        }
    }
    let mut ridges: Vec<u32> = neighbours
        .iter()
        .filter(|(i, _)| near[**i as usize] && delta[**i as usize].is_none())
        .filter_map(|(&i, around)| {
            let part = *parts.get(i as usize)?;
            // Towards the line: up for the lower lip, down for the upper.
            let up = match part {
                PartLabel::LowerLip => 1.0,
                PartLabel::UpperLip => -1.0,
                _ => return None,
            };
            let p = positions[i as usize];
            let own_edge_near = edge_x
                .iter()
                .any(|(x, q)| *q == part && (x - p.x).abs() < RIDGE_EDGE_REACH_MNS0 * mns0);
            let top = around.iter().all(|&j| {
                parts.get(j as usize) != Some(&part) || up * (positions[j as usize].y - p.y) <= RIDGE_MNS0 * mns0
            });
            (top && !own_edge_near && up * (line_y(p.x) - p.y) > 0.0).then_some(i)
        })
        .collect();
    ridges.sort_unstable();
    for &i in &ridges {
        let d = past_the_line(i);
        largest = largest.max(d.abs());
        delta[i as usize] = Some(d);
    }
    // The lip vertices one edge away follow by half (the mean of their boundary neighbours' moves).
    let mut follow: HashMap<u32, (f32, u32)> = HashMap::new();
    for t in triangles
        .iter()
        .filter(|t| t.iter().any(|&v| delta[v as usize].is_some()))
    {
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            for (x, y) in [(a, b), (b, a)] {
                if let (Some(d), None) = (delta[x as usize], delta[y as usize])
                    && lip(y as usize)
                {
                    let f = follow.entry(y).or_default();
                    f.0 += d;
                    f.1 += 1;
                }
            }
        }
    }
    for (i, d) in delta.iter().enumerate() {
        if let Some(d) = d {
            positions[i].y += d;
        }
    }
    for (i, (sum, n)) in follow {
        positions[i as usize].y += 0.5 * sum / n.max(1) as f32;
    }
    (edge_vertices.len() + ridges.len(), largest)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    /// A lip of three rows (x from −18 to 18 every 2 mm) at the heights given, edge first, labelled `part`.
    fn lip(mesh: &mut (Vec<Vec3>, Vec<PartLabel>, Vec<[u32; 3]>), rows: [f32; 3], part: PartLabel) {
        lip_rows(mesh, rows.map(|y| (y, 10.0)), part);
    }

    /// A lip of three rows (x from −18 to 18 every 2 mm) at the heights and depths given, labelled `part`.
    fn lip_rows(mesh: &mut (Vec<Vec3>, Vec<PartLabel>, Vec<[u32; 3]>), rows: [(f32, f32); 3], part: PartLabel) {
        let n = 19u32;
        let base = mesh.0.len() as u32;
        for (y, z) in rows {
            for k in 0..n {
                mesh.0.push(Vec3::new(-18.0 + 2.0 * k as f32, y, z));
                mesh.1.push(part);
            }
        }
        for r in 0..2 {
            for k in 0..n - 1 {
                let a = base + r * n + k;
                mesh.2.push([a, a + 1, a + n]);
                mesh.2.push([a + 1, a + n + 1, a + n]);
            }
        }
    }

    /// The lip line's points (y = 0, z = 10 in the middle, 40 mm wide) and a subnasale 30 mm above: MNS0 30 mm.
    fn line_points() -> BTreeMap<FeaturePointId, Vec3> {
        [
            ("2.2", Vec3::new(0.0, 0.0, 10.0)),
            ("2.3", Vec3::new(0.0, 0.0, 10.0)),
            ("2.6", Vec3::new(10.0, 0.0, 10.0)),
            ("2.8", Vec3::new(10.0, 0.0, 10.0)),
            ("2.7", Vec3::new(-10.0, 0.0, 10.0)),
            ("2.9", Vec3::new(-10.0, 0.0, 10.0)),
            ("2.4", Vec3::new(20.0, 0.0, 9.0)),
            ("2.5", Vec3::new(-20.0, 0.0, 9.0)),
            ("9.15", Vec3::new(0.0, 30.0, 12.0)),
        ]
        .into_iter()
        .map(|(n, p)| (n.parse().unwrap(), p))
        .collect()
    }

    #[test]
    fn a_lip_closed_over_at_the_line_has_its_top_met_with_the_other_lips_edge() {
        let fp = line_points();
        // The upper lip's edge 0.6 mm over the line; the lower lip whole across it, its top row 0.6 mm under the
        // line between a front row and a back row 9 mm under it (no boundary of its own near the line).
        let mut mesh = (Vec::new(), Vec::new(), Vec::new());
        lip(&mut mesh, [0.6, 9.0, 15.0], PartLabel::UpperLip);
        let base = mesh.0.len();
        lip_rows(&mut mesh, [(-9.0, 10.0), (-0.6, 9.0), (-9.0, 5.0)], PartLabel::LowerLip);
        let (mut positions, parts, triangles) = mesh;
        let (moved, _) = seal_at_rest(&mut positions, &triangles, &parts, &fp);
        assert_eq!(moved, 2 * 19);
        for k in 0..19 {
            let (edge, top) = (positions[k], positions[base + 19 + k]);
            assert!((edge.y + 0.15).abs() < 1e-4, "upper edge {edge}");
            assert!((top.y - 0.15).abs() < 1e-4 && top.z == 9.0, "lower lip's top {top}");
        }
        // Its front and back rows follow by half.
        assert!((positions[base].y + 9.0 - 0.375).abs() < 1e-4);
        // A lip whose top lies over the line already stays.
        let mut raised = positions.clone();
        for p in raised.iter_mut().skip(base + 19).take(19) {
            p.y = 0.5;
        }
        let before = raised.clone();
        seal_at_rest(&mut raised, &triangles, &parts, &fp);
        assert_eq!(raised[base + 19..base + 38], before[base + 19..base + 38]);
    }

    #[test]
    fn lips_apart_at_rest_are_met_a_hair_past_the_lip_line() {
        let fp = line_points();
        // The lips' edges 1.2 mm apart about the line (y = 0); the rows behind them 9 and 15 mm off it, beyond the
        // 0.25 MNS0 within which an edge may move.
        let mut mesh = (Vec::new(), Vec::new(), Vec::new());
        lip(&mut mesh, [0.6, 9.0, 15.0], PartLabel::UpperLip);
        lip(&mut mesh, [-0.6, -9.0, -15.0], PartLabel::LowerLip);
        let (mut positions, parts, triangles) = mesh;
        let (moved, largest) = seal_at_rest(&mut positions, &triangles, &parts, &fp);
        assert_eq!(moved, 2 * 19);
        // MNS0 is 30 mm: each edge goes 0.15 mm past the line, so that the lips overlap rather than meet on it.
        assert!((largest - 0.75).abs() < 1e-4, "{largest}");
        let (upper, lower) = (0, 57);
        for k in 0..19 {
            assert!(
                (positions[upper + k].y + 0.15).abs() < 1e-4,
                "upper edge {}",
                positions[upper + k]
            );
            assert!(
                (positions[lower + k].y - 0.15).abs() < 1e-4,
                "lower edge {}",
                positions[lower + k]
            );
            assert_eq!(positions[upper + k].z, 10.0);
        }
        // The rows behind follow by half their edge's move; the far rows stay.
        for k in 0..19 {
            let (u, l) = (positions[upper + 19 + k], positions[lower + 19 + k]);
            assert!(
                (u.y - (9.0 - 0.375)).abs() < 1e-4 && (l.y + (9.0 - 0.375)).abs() < 1e-4,
                "{u} {l}"
            );
            assert_eq!(positions[upper + 38 + k].y, 15.0);
        }
    }
}
