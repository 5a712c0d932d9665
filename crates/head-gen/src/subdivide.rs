//! Catmull–Clark subdivision of the skin (and the mouth it continues into) with semi-sharp creases (DeRose, Kass and
//! Truong 1998), keeping every cage vertex's index, so the feature points chosen on the cage stay known exactly on the
//! smooth mesh. Boundary edges (the neck's rim, the lids' tucked edges) are infinitely sharp; part labels and rigid
//! groups of new vertices come from their parents.

use std::collections::BTreeMap;

use glam::Vec3;
use hypoface_core::PartLabel;

use crate::HeadMesh;

/// Crease sharpness per edge (lower vertex index first); an edge not listed is smooth.
pub type Creases = BTreeMap<(u32, u32), f32>;

/// What one subdivision step made.
#[derive(Clone, Debug, Default)]
pub struct Subdivided {
    /// The new vertex of every old edge.
    pub edge_points: BTreeMap<(u32, u32), u32>,
    /// The creases of the new mesh: each half of a crease edge, one level less sharp.
    pub creases: Creases,
}

fn pick_label(labels: &[PartLabel], face: bool) -> PartLabel {
    use PartLabel as P;
    let order = [
        P::LowerLip,
        P::UpperLip,
        P::LowerEyelid,
        P::UpperEyelid,
        P::MouthCavity,
        P::Skin,
    ];
    let count = |l: PartLabel| labels.iter().filter(|x| **x == l).count();
    let best = labels.iter().copied().max_by_key(|l| count(*l)).unwrap_or(P::Skin);
    let n = count(best);
    if face && count(P::Skin) == n {
        // A face half on a red lip or lid and half on skin lies outside its border crease.
        return P::Skin;
    }
    // Ties go to the more specific label (a vertex on the lower side of a slit is lower lip or lid).
    order.into_iter().find(|l| count(*l) == n && n > 0).unwrap_or(best)
}

fn pick_group(groups: &[u32]) -> u32 {
    let mut best = (0usize, 0u32);
    for &g in groups {
        let c = groups.iter().filter(|x| **x == g).count();
        if c > best.0 || (c == best.0 && g < best.1) {
            best = (c, g);
        }
    }
    best.1
}

/// One Catmull–Clark step over the submeshes named in `names`, with `creases`.
pub fn catmull_clark(mesh: &mut HeadMesh, names: &[&str], creases: &Creases) -> Subdivided {
    let faces: Vec<(usize, Vec<u32>)> = mesh
        .submeshes
        .iter()
        .enumerate()
        .filter(|(_, s)| names.contains(&s.name))
        .flat_map(|(i, s)| s.faces.iter().map(move |f| (i, f.clone())))
        .collect();
    let old = mesh.positions.clone();
    // Edges with their faces.
    let mut edges: BTreeMap<(u32, u32), Vec<usize>> = BTreeMap::new();
    for (fi, (_, f)) in faces.iter().enumerate() {
        for k in 0..f.len() {
            let (a, b) = (f[k], f[(k + 1) % f.len()]);
            edges.entry((a.min(b), a.max(b))).or_default().push(fi);
        }
    }
    // Face points.
    let mut face_point = Vec::with_capacity(faces.len());
    for (_, f) in &faces {
        let c = f.iter().map(|&v| old[v as usize]).sum::<Vec3>() / f.len() as f32;
        let uv = f.iter().fold([0.0, 0.0], |a, &v| {
            [a[0] + mesh.uvs[v as usize][0], a[1] + mesh.uvs[v as usize][1]]
        });
        let labels: Vec<PartLabel> = f.iter().map(|&v| mesh.parts[v as usize]).collect();
        let groups: Vec<u32> = f.iter().map(|&v| mesh.rigid_groups[v as usize]).collect();
        let n = f.len() as f32;
        face_point.push(mesh.vertex(
            c,
            [uv[0] / n, uv[1] / n],
            pick_label(&labels, true),
            pick_group(&groups),
        ));
    }
    // Edge points.
    let sharpness = |a: u32, b: u32| -> f32 {
        if edges[&(a, b)].len() != 2 {
            f32::INFINITY
        } else {
            creases.get(&(a, b)).copied().unwrap_or(0.0)
        }
    };
    let mut edge_point: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    let mut vertex_faces: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    let mut vertex_edges: BTreeMap<u32, Vec<(u32, u32)>> = BTreeMap::new();
    for (&(a, b), fs) in &edges {
        let (pa, pb) = (old[a as usize], old[b as usize]);
        let sharp = (pa + pb) * 0.5;
        let p = if fs.len() == 2 {
            let smooth =
                (pa + pb + mesh.positions[face_point[fs[0]] as usize] + mesh.positions[face_point[fs[1]] as usize])
                    * 0.25;
            smooth.lerp(sharp, sharpness(a, b).min(1.0))
        } else {
            sharp
        };
        let uv = [
            (mesh.uvs[a as usize][0] + mesh.uvs[b as usize][0]) * 0.5,
            (mesh.uvs[a as usize][1] + mesh.uvs[b as usize][1]) * 0.5,
        ];
        let mut labels = vec![mesh.parts[a as usize], mesh.parts[b as usize]];
        labels.extend(fs.iter().map(|&f| mesh.parts[face_point[f] as usize]));
        let groups = [mesh.rigid_groups[a as usize], mesh.rigid_groups[b as usize]];
        let v = mesh.vertex(p, uv, pick_label(&labels, false), pick_group(&groups));
        edge_point.insert((a, b), v);
        vertex_edges.entry(a).or_default().push((a, b));
        vertex_edges.entry(b).or_default().push((a, b));
    }
    for (fi, (_, f)) in faces.iter().enumerate() {
        for &v in f {
            vertex_faces.entry(v).or_default().push(fi);
        }
    }
    // Vertex points (computed from the old positions, then written).
    let mut moved = Vec::with_capacity(vertex_faces.len());
    for (&v, fs) in &vertex_faces {
        let s = old[v as usize];
        let es = vertex_edges.get(&v).map(Vec::as_slice).unwrap_or(&[]);
        let sharp_edges: Vec<(u32, f32)> = es
            .iter()
            .map(|&(a, b)| (if a == v { b } else { a }, sharpness(a, b)))
            .filter(|e| e.1 > 0.0)
            .collect();
        let smooth = || {
            let n = es.len() as f32;
            let q = fs.iter().map(|&f| mesh.positions[face_point[f] as usize]).sum::<Vec3>() / fs.len() as f32;
            let r = es
                .iter()
                .map(|&(a, b)| (old[a as usize] + old[b as usize]) * 0.5)
                .sum::<Vec3>()
                / n;
            (q + r * 2.0 + s * (n - 3.0)) / n
        };
        let p = if sharp_edges.len() < 2 {
            // Smooth, or a dart (one crease ending here).
            smooth()
        } else {
            let sharp = if sharp_edges.len() == 2 {
                (old[sharp_edges[0].0 as usize] + old[sharp_edges[1].0 as usize] + s * 6.0) / 8.0
            } else {
                s
            };
            let vertex_sharpness = sharp_edges.iter().map(|e| e.1).sum::<f32>() / sharp_edges.len() as f32;
            if vertex_sharpness >= 1.0 {
                sharp
            } else {
                smooth().lerp(sharp, vertex_sharpness)
            }
        };
        moved.push((v, p));
    }
    for (v, p) in moved {
        mesh.positions[v as usize] = p;
    }
    // New faces.
    for s in mesh.submeshes.iter_mut().filter(|s| names.contains(&s.name)) {
        s.faces.clear();
    }
    for (fi, (si, f)) in faces.iter().enumerate() {
        let n = f.len();
        let e = |a: u32, b: u32| edge_point[&(a.min(b), a.max(b))];
        for k in 0..n {
            let (prev, cur, next) = (f[(k + n - 1) % n], f[k], f[(k + 1) % n]);
            mesh.submeshes[*si]
                .faces
                .push(vec![cur, e(cur, next), face_point[fi], e(prev, cur)]);
        }
    }
    let mut child = Creases::new();
    for (&(a, b), &c) in creases {
        let Some(&m) = edge_point.get(&(a, b)) else { continue };
        if c > 1.0 {
            child.insert((a.min(m), a.max(m)), c - 1.0);
            child.insert((b.min(m), b.max(m)), c - 1.0);
        }
    }
    Subdivided {
        edge_points: edge_point,
        creases: child,
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    /// A grid of `n × n` quads over x, y ∈ [0, n] with heights `z(x, y)`; returns the mesh and the vertex at (x, y).
    fn grid(n: u32, z: impl Fn(f32, f32) -> f32) -> (HeadMesh, impl Fn(u32, u32) -> u32) {
        let mut mesh = HeadMesh::default();
        for y in 0..=n {
            for x in 0..=n {
                mesh.vertex(
                    Vec3::new(x as f32, y as f32, z(x as f32, y as f32)),
                    [0.0, 0.0],
                    PartLabel::Skin,
                    0,
                );
            }
        }
        let at = move |x: u32, y: u32| y * (n + 1) + x;
        let faces = mesh.submesh("skin", "skin");
        for y in 0..n {
            for x in 0..n {
                faces.push(vec![at(x, y), at(x + 1, y), at(x + 1, y + 1), at(x, y + 1)]);
            }
        }
        (mesh, at)
    }

    #[test]
    fn a_flat_uniform_grid_refines_to_the_uniform_grid_of_half_the_spacing() {
        let (mut mesh, at) = grid(4, |_, _| 0.0);
        let step = catmull_clark(&mut mesh, &["skin"], &Creases::new());
        assert_eq!(mesh.submeshes[0].faces.len(), 64);
        assert!(mesh.positions.iter().all(|p| p.z == 0.0));
        // Old vertices stay put (interior: regular rule; boundary: curve rule on a straight line) and keep indices.
        assert_eq!(mesh.positions[at(2, 2) as usize], Vec3::new(2.0, 2.0, 0.0));
        assert_eq!(mesh.positions[at(0, 2) as usize], Vec3::new(0.0, 2.0, 0.0));
        let e = step.edge_points[&(at(1, 1), at(2, 1))];
        assert_eq!(mesh.positions[e as usize], Vec3::new(1.5, 1.0, 0.0));
    }

    /// A roof over y = 2 (z = 2 − |y − 2|) whose ridge edges have `sharpness`; returns the ridge's middle vertex
    /// height, an inner ridge edge point's height and the creases of the next level.
    fn roof(sharpness: f32) -> (f32, f32, Creases) {
        let (mut mesh, at) = grid(4, |_, y| 2.0 - (y - 2.0).abs());
        let creases: Creases = (0..4)
            .map(|x| ((at(x, 2), at(x + 1, 2)), sharpness))
            .filter(|_| sharpness > 0.0)
            .collect();
        let step = catmull_clark(&mut mesh, &["skin"], &creases);
        let e = step.edge_points[&(at(1, 2), at(2, 2))];
        (
            mesh.positions[at(2, 2) as usize].z,
            mesh.positions[e as usize].z,
            step.creases,
        )
    }

    #[test]
    fn a_sharp_crease_keeps_the_ridge_and_a_semi_sharp_one_blends() {
        let (smooth_v, smooth_e, none) = roof(0.0);
        let (sharp_v, sharp_e, children) = roof(2.0);
        let (half_v, half_e, last) = roof(0.5);
        // Smooth: the ridge rounds off. Analytic: the vertex rule gives (Q + 2R + S)/4 with face centres Q = 1.5,
        // edge midpoints R = 1.75 and S = 2, so 1.75; the edge rule (2 + 2 + 1.5 + 1.5)/4 = 1.75. Sharp: it stays.
        assert_eq!((smooth_v, smooth_e), (1.75, 1.75));
        assert_eq!((sharp_v, sharp_e), (2.0, 2.0));
        // Sharpness 0.5: halfway between the smooth and the sharp rules.
        assert!((half_e - 0.5 * (smooth_e + sharp_e)).abs() < 1e-6, "{half_e}");
        assert!((half_v - 0.5 * (smooth_v + sharp_v)).abs() < 1e-6, "{half_v}");
        // Each crease edge splits into two of sharpness one less; a crease at ≤ 1 ends.
        assert!(none.is_empty() && last.is_empty());
        assert_eq!(children.len(), 8);
        assert!(children.values().all(|&s| s == 1.0));
    }
}
