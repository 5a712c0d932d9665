//! Boundary loops of a triangle mesh (edges with one triangle, chained): the mouth
//! slit and the eye openings of an avatar, where the file has them; and the connected piece of the mesh each vertex
//! belongs to (the face's skin apart from eyeballs, teeth or clothes beside it).

use std::collections::BTreeMap;

/// The boundary edges of `triangles` (edges only one triangle has), each in its triangle's direction, in the
/// triangles' order.
pub(crate) fn boundary_edges(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    let edges = |t: &[u32; 3]| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])];
    // Every edge as one key (lower vertex, higher), sorted: an edge only one triangle has is a run of one. (Sorting
    // is several times faster than hashing the 3 × triangles edges of a 100k-vertex mesh.)
    let key = |(a, b): (u32, u32)| (u64::from(a.min(b)) << 32) | u64::from(a.max(b));
    let mut keys: Vec<u64> = triangles.iter().flat_map(edges).map(key).collect();
    keys.sort_unstable();
    let mut once: Vec<u64> = Vec::new();
    let mut k = 0;
    while k < keys.len() {
        let mut j = k + 1;
        while j < keys.len() && keys[j] == keys[k] {
            j += 1;
        }
        if j == k + 1 {
            once.push(keys[k]);
        }
        k = j;
    }
    triangles
        .iter()
        .flat_map(edges)
        .filter(|e| once.binary_search(&key(*e)).is_ok())
        .collect()
}

/// Every closed boundary loop of `triangles` (vertex indices in order); open chains (non-manifold rims) are left out.
/// A rim that touches itself at a vertex (a re-meshed or decimated opening pinched where its sides were welded
/// together) is one loop that passes that vertex twice, not dropped.
pub(crate) fn boundary_loops(triangles: &[[u32; 3]]) -> Vec<Vec<u32>> {
    boundary_walks(triangles).0
}

/// The closed boundary loops (as [`boundary_loops`]) and the open chains, from one end to the other: a rim broken
/// where one of its edges has two triangles (a re-meshed file's sliver or doubled triangle).
pub(crate) fn boundary_walks(triangles: &[[u32; 3]]) -> (Vec<Vec<u32>>, Vec<Vec<u32>>) {
    // Each vertex's boundary edges (either way round: a re-meshed file's flipped triangles turn some), in order; the
    // walk takes each edge once.
    let mut around: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for (a, b) in boundary_edges(triangles) {
        around.entry(a).or_default().push(b);
        around.entry(b).or_default().push(a);
    }
    let total: usize = around.values().map(Vec::len).sum::<usize>() / 2;
    let take = |around: &mut BTreeMap<u32, Vec<u32>>, v: u32| -> Option<u32> {
        let n = around.get_mut(&v)?.pop()?;
        if let Some(back) = around.get_mut(&n)
            && let Some(k) = back.iter().position(|&u| u == v)
        {
            back.swap_remove(k);
        }
        Some(n)
    };
    // Walks from s along unused edges until back at s (closed) or stuck (open).
    let walk = |around: &mut BTreeMap<u32, Vec<u32>>, s: u32| -> (Vec<u32>, bool) {
        let mut lp = vec![s];
        let mut v = s;
        loop {
            let Some(n) = take(around, v) else {
                return (lp, false);
            };
            if n == s {
                return (lp, true);
            }
            if lp.len() > total {
                return (lp, false);
            }
            lp.push(n);
            v = n;
        }
    };
    // Open chains first, from their ends (the vertices with an odd number of boundary edges), so that each is walked
    // whole; then what is left is closed rims, each of which a walk can only end where it began.
    let ends: Vec<u32> = around
        .iter()
        .filter(|(_, o)| o.len() % 2 == 1)
        .map(|(v, _)| *v)
        .collect();
    let mut open = Vec::new();
    for s in ends {
        while around.get(&s).is_some_and(|o| o.len() % 2 == 1) {
            let (chain, _) = walk(&mut around, s);
            if chain.len() >= 2 {
                open.push(chain);
            }
        }
    }
    let starts: Vec<u32> = around.keys().copied().collect();
    let mut cycles: Vec<Vec<u32>> = Vec::new();
    for s in starts {
        while around.get(&s).is_some_and(|o| !o.is_empty()) {
            let (lp, closed) = walk(&mut around, s);
            if closed && lp.len() >= 3 {
                cycles.push(lp);
            }
        }
    }
    // Cycles that share a vertex are one rim: each turned to start there, one after the other.
    let mut merged: Vec<Vec<u32>> = Vec::new();
    for c in cycles {
        let mut c = c;
        while let Some((k, at)) = merged
            .iter()
            .enumerate()
            .find_map(|(k, m)| m.iter().position(|v| c.contains(v)).map(|at| (k, at)))
        {
            let mut m = merged.swap_remove(k);
            let v = m[at];
            m.rotate_left(at);
            if let Some(j) = c.iter().position(|&u| u == v) {
                c.rotate_left(j);
            }
            m.extend(c);
            c = m;
        }
        merged.push(c);
    }
    // A rim that touches itself where it is also broken: the part beyond the touching vertex walks as a cycle or
    // as part of the chain, whichever edge the walk took there (the file's order decides); each such cycle goes
    // into the chain at that vertex, so that the chain is the whole rim either way.
    for chain in &mut open {
        while let Some((k, at)) = merged
            .iter()
            .enumerate()
            .find_map(|(k, m)| chain.iter().position(|v| m.contains(v)).map(|at| (k, at)))
        {
            let mut m = merged.swap_remove(k);
            let v = chain[at];
            if let Some(j) = m.iter().position(|&u| u == v) {
                m.rotate_left(j);
            }
            // The chain passes v, then the cycle round from v back to it, then the rest of the chain.
            chain.splice(at + 1..at + 1, m.into_iter().skip(1).chain(std::iter::once(v)));
        }
    }
    (merged, open)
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
    for t in triangles {
        let a = root(&mut parent, t[0] as usize);
        for &v in &t[1..] {
            let b = root(&mut parent, v as usize);
            parent[b] = a;
        }
    }
    (0..vertices).map(|v| root(&mut parent, v) as u32).collect()
}

/// Union–find: the representative of `i`'s set in `parent` (each entry its set's parent), halving the path on the way.
pub(crate) fn root(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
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

    #[test]
    fn a_hole_pinched_at_a_vertex_is_one_loop_through_it_twice() {
        // 5×3 grid of vertices (x 0..4, y 0..2), the cells (1, 0) and (2, 1) left out: two notches, one in the
        // bottom edge and one in the top, touching at vertex 7 (x 2, y 1), so the rim passes that vertex twice.
        let mut tris = Vec::new();
        for j in 0..2u32 {
            for i in 0..4u32 {
                if (i, j) == (1, 0) || (i, j) == (2, 1) {
                    continue;
                }
                let a = j * 5 + i;
                tris.push([a, a + 1, a + 6]);
                tris.push([a, a + 6, a + 5]);
            }
        }
        let loops = boundary_loops(&tris);
        // Every boundary edge is in a loop, and the holes' shared vertex is passed twice by one of them.
        assert_eq!(loops.iter().map(Vec::len).sum::<usize>(), boundary_edges(&tris).len());
        assert!(
            loops.iter().any(|l| l.iter().filter(|&&v| v == 7).count() == 2),
            "{loops:?}"
        );
    }

    #[test]
    fn a_broken_rim_that_touches_itself_is_one_chain_in_any_order() {
        // The pinched grid of the test above, with the corner triangle 3-4-9 doubled: its rim edges 3-4 and 4-9 now
        // have two triangles each, so the rim is a chain from 3 to 9 that passes vertex 7 twice. At 7 the walk
        // chooses between two edges by the triangles' order; either way the chain is the whole rim.
        let mut tris = Vec::new();
        for j in 0..2u32 {
            for i in 0..4u32 {
                if (i, j) == (1, 0) || (i, j) == (2, 1) {
                    continue;
                }
                let a = j * 5 + i;
                tris.push([a, a + 1, a + 6]);
                tris.push([a, a + 6, a + 5]);
            }
        }
        tris.push([3, 4, 9]);
        let rim_edges = boundary_edges(&tris).len();
        for order in 0..4 {
            let mut t = tris.clone();
            if order % 2 == 1 {
                t.reverse();
            }
            t.rotate_left(order * 3);
            let (closed, open) = boundary_walks(&t);
            assert!(closed.is_empty(), "order {order}: {closed:?} {open:?}");
            assert_eq!(open.len(), 1, "order {order}: {open:?}");
            let chain = &open[0];
            assert_eq!(chain.len(), rim_edges + 1, "order {order}: {chain:?}");
            assert_eq!(chain.iter().filter(|&&v| v == 7).count(), 2, "order {order}: {chain:?}");
            let ends = (chain[0], chain[chain.len() - 1]);
            assert!(ends == (3, 9) || ends == (9, 3), "order {order}: {chain:?}");
        }
    }

    #[test]
    fn a_rim_broken_at_one_edge_is_an_open_chain_from_end_to_end() {
        // A fan of four triangles round vertex 0 (rim 1-2-3-4-1), a fifth on the rim's edge 1-2 (the rim there now
        // 1-5-2), and the triangle 0-3-4 doubled: its rim edge 3-4 has two triangles, so the rim breaks there.
        let tris = [[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1], [2, 1, 5], [0, 3, 4]];
        let (closed, open) = boundary_walks(&tris);
        assert!(closed.is_empty(), "{closed:?}");
        assert_eq!(open.len(), 1, "{open:?}");
        let chain = &open[0];
        // From one end of the broken edge (3 or 4) round to the other.
        let ends = (chain[0], chain[chain.len() - 1]);
        assert!(ends == (3, 4) || ends == (4, 3), "{chain:?}");
    }
}
