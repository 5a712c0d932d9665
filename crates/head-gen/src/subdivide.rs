//! Catmull–Clark subdivision of the skin (and the mouth it continues into), keeping every cage vertex's index, so the
//! feature points chosen on the cage stay known exactly on the smooth mesh. Boundary edges (the neck's rim) follow
//! the curve rules; part labels and rigid groups of new vertices come from their parents.

use std::collections::BTreeMap;

use glam::Vec3;
use hypoface_core::PartLabel;

use crate::HeadMesh;

fn pick_label(labels: &[PartLabel]) -> PartLabel {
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

/// One Catmull–Clark step over the submeshes named in `names`. Returns the new vertex of every old edge.
pub fn catmull_clark(mesh: &mut HeadMesh, names: &[&str]) -> BTreeMap<(u32, u32), u32> {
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
        face_point.push(mesh.vertex(c, [uv[0] / n, uv[1] / n], pick_label(&labels), pick_group(&groups)));
    }
    // Edge points.
    let mut edge_point: BTreeMap<(u32, u32), u32> = BTreeMap::new();
    let mut vertex_faces: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    let mut vertex_edges: BTreeMap<u32, Vec<(u32, u32)>> = BTreeMap::new();
    for (&(a, b), fs) in &edges {
        let (pa, pb) = (old[a as usize], old[b as usize]);
        let p = if fs.len() == 2 {
            (pa + pb + mesh.positions[face_point[fs[0]] as usize] + mesh.positions[face_point[fs[1]] as usize]) * 0.25
        } else {
            (pa + pb) * 0.5
        };
        let uv = [
            (mesh.uvs[a as usize][0] + mesh.uvs[b as usize][0]) * 0.5,
            (mesh.uvs[a as usize][1] + mesh.uvs[b as usize][1]) * 0.5,
        ];
        let mut labels = vec![mesh.parts[a as usize], mesh.parts[b as usize]];
        labels.extend(fs.iter().map(|&f| mesh.parts[face_point[f] as usize]));
        let groups = [mesh.rigid_groups[a as usize], mesh.rigid_groups[b as usize]];
        let v = mesh.vertex(p, uv, pick_label(&labels), pick_group(&groups));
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
        let boundary: Vec<u32> = es
            .iter()
            .filter(|e| edges[e].len() != 2)
            .map(|&(a, b)| if a == v { b } else { a })
            .collect();
        let p = if boundary.is_empty() {
            let n = es.len() as f32;
            let q = fs.iter().map(|&f| mesh.positions[face_point[f] as usize]).sum::<Vec3>() / fs.len() as f32;
            let r = es
                .iter()
                .map(|&(a, b)| (old[a as usize] + old[b as usize]) * 0.5)
                .sum::<Vec3>()
                / n;
            (q + r * 2.0 + s * (n - 3.0)) / n
        } else if boundary.len() == 2 {
            (old[boundary[0] as usize] + old[boundary[1] as usize] + s * 6.0) / 8.0
        } else {
            s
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
    edge_point
}
