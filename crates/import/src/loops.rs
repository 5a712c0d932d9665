//! Boundary loops of a triangle mesh (edges with one triangle, chained in their triangles' direction): the mouth
//! slit and the eye openings of an avatar, where the file has them; and the connected piece of the mesh each vertex
//! belongs to (the face's skin apart from eyeballs, teeth or clothes beside it).

use std::collections::HashMap;

/// The boundary edges of `triangles` (edges only one triangle has), each in its triangle's direction, in the
/// triangles' order.
pub(crate) fn boundary_edges(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let edges = |t: &[u32; 3]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
    let mut count: HashMap<(u32, u32), u32> = HashMap::new();
    for (a, b) in triangles.iter().flat_map(edges) {
        *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
    }
    triangles
        .iter()
        .flat_map(edges)
        .filter(|(a, b)| count.get(&(*a.min(b), *a.max(b))) == Some(&1))
        .collect()
}

/// Every closed boundary loop of `triangles` (vertex indices in order); open chains (non-manifold rims) are left out.
pub(crate) fn boundary_loops(triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut next: HashMap<u32, u32> = HashMap::new();
    let mut bad: std::collections::HashSet<u32> = std::collections::HashSet::new();
    for (a, b) in boundary_edges(triangles) {
        if next.insert(a, b).is_some() {
            bad.insert(a);
        }
    }
    let mut starts: Vec<u32> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut seen: std::collections::HashSet<u32> = std::collections::HashSet::new();
    let mut out = Vec::new();
    for s in starts {
        if seen.contains(&s) || bad.contains(&s) {
            continue;
        }
        let mut lp = vec![s];
        seen.insert(s);
        let mut v = s;
        let closed = loop {
            let Some(&n) = next.get(&v) else { break false };
            if n == s {
                break true;
            }
            if !seen.insert(n) || bad.contains(&n) || lp.len() > next.len() {
                break false;
            }
            lp.push(n);
            v = n;
        };
        if closed && lp.len() >= 3 {
            out.push(lp);
        }
    }
    out
}

/// The connected piece of the mesh each vertex is in (vertices sharing triangles, transitively), as the piece's
/// representative vertex; a vertex in no triangle is its own piece.
pub(crate) fn pieces(triangles: &[[u32; 3]], vertices: usize) -> Vec<u32> {
    let vertices = triangles
        .iter()
        .flatten()
        .map(|&v| v as usize + 1)
        .max()
        .unwrap_or(0)
        .max(vertices);
    let mut parent: Vec<usize> = (0..vertices).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for t in triangles {
        let a = root(&mut parent, t[0] as usize);
        for &v in &t[1..] {
            let b = root(&mut parent, v as usize);
            parent[b] = a;
        }
    }
    (0..vertices).map(|v| root(&mut parent, v) as u32).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_vertexs_piece_is_what_shares_triangles_with_it() {
        let triangles = [[0, 1, 2], [5, 6, 7], [2, 3, 4], [6, 8, 9]];
        let p = pieces(&triangles, 11);
        assert!(p[0] == p[4] && p[5] == p[9] && p[0] != p[5] && p[10] == 10);
    }

    #[test]
    fn a_square_with_a_square_hole_has_two_loops() {
        // 4×4 grid of vertices, the middle cell left out.
        let mut tris = Vec::new();
        for j in 0..3u32 {
            for i in 0..3u32 {
                if (i, j) == (1, 1) {
                    continue;
                }
                let a = j * 4 + i;
                tris.push([a, a + 1, a + 5]);
                tris.push([a, a + 5, a + 4]);
            }
        }
        let mut loops = boundary_loops(&tris);
        loops.sort_by_key(|l| l.len());
        assert_eq!(loops.len(), 2);
        assert_eq!(loops[0].len(), 4);
        assert_eq!(loops[1].len(), 12);
    }
}
