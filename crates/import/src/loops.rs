//! Boundary loops of a triangle mesh (edges with one triangle, chained in their triangles' direction): the mouth
//! slit and the eye openings of an avatar, where the file has them; and the connected piece of the mesh a triangle
//! belongs to (the face's skin without eyeballs, teeth or clothes beside it).

use std::collections::HashMap;

/// Every closed boundary loop of `triangles` (vertex indices in order); open chains (non-manifold rims) are left out.
pub(crate) fn boundary_loops(triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    let mut count: HashMap<(u32, u32), u32> = HashMap::new();
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *count.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    let mut next: HashMap<u32, u32> = HashMap::new();
    let mut bad: std::collections::HashSet<u32> = std::collections::HashSet::new();
    for t in triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            if count.get(&(a.min(b), a.max(b))) == Some(&1) && next.insert(a, b).is_some() {
                bad.insert(a);
            }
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

/// The triangles connected to `seed` (sharing vertices, transitively): its connected piece of the mesh.
pub(crate) fn connected_triangles(triangles: &[[u32; 3]], seed: usize) -> Vec<[u32; 3]> {
    let Some(first) = triangles.get(seed) else {
        return Vec::new();
    };
    let vertices = triangles.iter().flatten().map(|&v| v as usize + 1).max().unwrap_or(0);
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
    let piece = root(&mut parent, first[0] as usize);
    triangles
        .iter()
        .filter(|t| root(&mut parent, t[0] as usize) == piece)
        .copied()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_triangles_piece_is_what_shares_vertices_with_it() {
        let triangles = [[0, 1, 2], [5, 6, 7], [2, 3, 4], [6, 8, 9]];
        assert_eq!(connected_triangles(&triangles, 2), vec![[0, 1, 2], [2, 3, 4]]);
        assert_eq!(connected_triangles(&triangles, 3), vec![[5, 6, 7], [6, 8, 9]]);
        assert!(connected_triangles(&triangles, 4).is_empty());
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
