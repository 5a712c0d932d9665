//! Separate objects in a scene: meshes grouped by touching bounds (a head with its eyes, teeth, hair and body is one
//! object; a second head, or a prop beside it, is another), and meshes that hold several such objects split apart
//! (two heads merged into one mesh). Each object that could be a head is tried on its own.

use std::collections::HashMap;

use glam::Vec3;

use crate::loops::root;
use crate::scene::{Scene, SceneMesh};

/// Bounds are grown by this part of their own diagonal before they are tested for touching: a lash or an eyeball a
/// hair away from the skin belongs to it.
const GROW: f32 = 0.05;
/// An object is tried as a head when its bounds' diagonal is at least this part of the largest object's; smaller
/// ones (a ring, a button) only ride along as left-out meshes.
const MIN_PART: f32 = 0.25;
/// …and when it has this many triangles.
const MIN_TRIANGLES: usize = 200;

/// The scene's objects big enough to be a head, each a list of mesh indices, largest first; one object (or none)
/// when all of the scene's meshes touch.
pub(crate) fn separate_objects(scene: &Scene) -> Vec<Vec<usize>> {
    let n = scene.meshes.len();
    let bounds: Vec<Option<(Vec3, Vec3)>> = scene
        .meshes
        .iter()
        .map(|m| {
            let mut it = m
                .triangles
                .iter()
                .flatten()
                .filter_map(|&v| m.positions.get(v as usize));
            let first = *it.next()?;
            Some(grown(it.fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)))))
        })
        .collect();
    let roots = touching_groups(&bounds);
    let mut objects: Vec<Vec<usize>> = Vec::new();
    let mut of_root = HashMap::new();
    for i in (0..n).filter(|&i| bounds[i].is_some()) {
        let r = roots[i];
        let k = *of_root.entry(r).or_insert_with(|| {
            objects.push(Vec::new());
            objects.len() - 1
        });
        objects[k].push(i);
    }
    if objects.len() <= 1 {
        return objects;
    }
    let size = |o: &Vec<usize>| {
        let (lo, hi) = o
            .iter()
            .filter_map(|&i| bounds[i])
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), b| {
                (lo.min(b.0), hi.max(b.1))
            });
        (hi - lo).length()
    };
    let triangles = |o: &Vec<usize>| o.iter().map(|&i| scene.meshes[i].triangles.len()).sum::<usize>();
    let mut sized: Vec<(f32, Vec<usize>)> = objects.into_iter().map(|o| (size(&o), o)).collect();
    sized.sort_by(|a, b| b.0.total_cmp(&a.0));
    let largest = sized[0].0;
    sized
        .into_iter()
        .filter(|(s, o)| *s >= MIN_PART * largest && triangles(o) >= MIN_TRIANGLES)
        .map(|(_, o)| o)
        .collect()
}

/// The most pieces big enough to count that a mesh may have for it to be split apart (a mesh of hundreds of separate
/// big pieces, a crowd or a particle system, is left whole: the head is looked for in it as one).
const MAX_BIG_PIECES: usize = 200;

/// The scene with each mesh that holds several objects apart (two heads merged into one mesh, a head and a prop
/// exported as one) split into one mesh per object, named `NAME#1`, `NAME#2`, … (largest first), so that each is
/// tried on its own and `--node NAME#2` picks one; `None` where no mesh holds more than one. A mesh's connected
/// pieces with at least [`MIN_TRIANGLES`] triangles are grouped by touching bounds (a head with the eyeballs and
/// teeth inside it is one group) and the groups of at least [`MIN_PART`] of the largest one's size, and of the
/// scene's largest object's (a mesh, or such a group), are objects; each smaller piece goes with the object whose
/// bounds it touches, else the nearest.
pub(crate) fn split_apart(scene: &Scene) -> Option<Scene> {
    let groupings: Vec<Option<Grouping>> = scene.meshes.iter().map(group_pieces).collect();
    // Objects are big next to the scene's largest one: two eyeballs in one mesh are not two objects beside a head.
    let size = |b: &(Vec3, Vec3)| (b.1 - b.0).length();
    let largest = scene
        .meshes
        .iter()
        .zip(&groupings)
        .filter_map(|(m, g)| match g {
            Some(g) => g.groups.first().map(|(_, b)| size(b)),
            None => {
                let mut it = m.positions.iter();
                let first = *it.next()?;
                Some(size(&it.fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)))))
            }
        })
        .fold(0.0f32, f32::max);
    let mut split_any = false;
    let mut meshes = Vec::with_capacity(scene.meshes.len());
    for (mesh, grouping) in scene.meshes.iter().zip(groupings) {
        match grouping.and_then(|g| split_mesh(mesh, g, MIN_PART * largest)) {
            Some(parts) => {
                split_any = true;
                meshes.extend(parts);
            }
            None => meshes.push(mesh.clone()),
        }
    }
    split_any.then(|| Scene {
        file: scene.file.clone(),
        meshes,
    })
}

/// A mesh's connected pieces, and its big ones grouped by touching bounds.
struct Grouping {
    /// Each piece's bounds and triangle count.
    pieces: Vec<((Vec3, Vec3), usize)>,
    /// Each triangle's piece.
    piece_of_triangle: Vec<usize>,
    /// Each piece's group (an index into `groups`), for the big pieces.
    group_of_piece: HashMap<usize, usize>,
    /// The groups' bounds, largest first.
    groups: Vec<(usize, (Vec3, Vec3))>,
}

/// Bounds (low, high) grown by [`GROW`] of their diagonal.
fn grown((lo, hi): (Vec3, Vec3)) -> (Vec3, Vec3) {
    let g = (hi - lo).length() * GROW;
    (lo - Vec3::splat(g), hi + Vec3::splat(g))
}

fn touch(a: (Vec3, Vec3), b: (Vec3, Vec3)) -> bool {
    a.0.cmple(b.1).all() && b.0.cmple(a.1).all()
}

/// Groups of the (already grown) bounds that touch, transitively: each one's group as the index of a member (by
/// union–find); those without bounds are alone.
fn touching_groups(bounds: &[Option<(Vec3, Vec3)>]) -> Vec<usize> {
    let n = bounds.len();
    let mut parent: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in i + 1..n {
            if let (Some(a), Some(b)) = (bounds[i], bounds[j])
                && touch(a, b)
            {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    (0..n).map(|i| root(&mut parent, i)).collect()
}

/// A mesh's pieces grouped, or `None` where it has fewer than two big ones (or too many to group).
fn group_pieces(mesh: &SceneMesh) -> Option<Grouping> {
    if mesh.triangles.len() < 2 * MIN_TRIANGLES {
        return None;
    }
    let piece_of_vertex = crate::loops::pieces(&mesh.triangles, mesh.positions.len());
    // Each piece (by its root vertex): bounds and triangle count.
    let mut index_of_root: HashMap<u32, usize> = HashMap::new();
    let mut pieces: Vec<((Vec3, Vec3), usize)> = Vec::new();
    let mut piece_of_triangle = Vec::with_capacity(mesh.triangles.len());
    for t in &mesh.triangles {
        let root = piece_of_vertex.get(t[0] as usize).copied()?;
        let k = *index_of_root.entry(root).or_insert_with(|| {
            pieces.push(((Vec3::INFINITY, Vec3::NEG_INFINITY), 0));
            pieces.len() - 1
        });
        let (b, n) = &mut pieces[k];
        for &v in t {
            let p = *mesh.positions.get(v as usize)?;
            *b = (b.0.min(p), b.1.max(p));
        }
        *n += 1;
        piece_of_triangle.push(k);
    }
    let big: Vec<usize> = (0..pieces.len()).filter(|&k| pieces[k].1 >= MIN_TRIANGLES).collect();
    if big.len() < 2 || big.len() > MAX_BIG_PIECES {
        return None;
    }
    // Big pieces grouped by touching (grown) bounds.
    let big_bounds: Vec<Option<(Vec3, Vec3)>> = big.iter().map(|&k| Some(grown(pieces[k].0))).collect();
    let roots = touching_groups(&big_bounds);
    let mut group_bounds: HashMap<usize, (Vec3, Vec3)> = HashMap::new();
    for i in 0..big.len() {
        let r = roots[i];
        let b = pieces[big[i]].0;
        let e = group_bounds.entry(r).or_insert(b);
        *e = (e.0.min(b.0), e.1.max(b.1));
    }
    let mut groups: Vec<(usize, (Vec3, Vec3))> = group_bounds.into_iter().collect();
    let size = |b: &(Vec3, Vec3)| (b.1 - b.0).length();
    groups.sort_by(|a, b| size(&b.1).total_cmp(&size(&a.1)).then(a.0.cmp(&b.0)));
    let group_of_piece = big
        .iter()
        .enumerate()
        .filter_map(|(i, &k)| groups.iter().position(|(gr, _)| *gr == roots[i]).map(|g| (k, g)))
        .collect();
    Some(Grouping {
        pieces,
        piece_of_triangle,
        group_of_piece,
        groups,
    })
}

/// One mesh split into its objects (the groups at least `least_size` across, and [`MIN_PART`] of its largest), or
/// `None` where it is one.
fn split_mesh(mesh: &SceneMesh, grouping: Grouping, least_size: f32) -> Option<Vec<SceneMesh>> {
    let Grouping {
        pieces,
        piece_of_triangle,
        group_of_piece,
        groups,
    } = grouping;
    let size = |b: &(Vec3, Vec3)| (b.1 - b.0).length();
    let largest = size(&groups.first()?.1);
    // The objects: indices into `groups` (largest first) of those big enough.
    let objects: Vec<usize> = (0..groups.len())
        .filter(|&g| size(&groups[g].1) >= (MIN_PART * largest).max(least_size))
        .collect();
    if objects.len() < 2 {
        return None;
    }
    let groups: Vec<(usize, (Vec3, Vec3))> = objects.iter().map(|&g| groups[g]).collect();
    // Every piece to an object: a big one to its group's, where that is an object; the rest to the object whose
    // bounds they touch, else the nearest by centre.
    let mut object_of_piece = vec![usize::MAX; pieces.len()];
    for (&k, &g) in &group_of_piece {
        if let Some(o) = objects.iter().position(|&x| x == g) {
            object_of_piece[k] = o;
        }
    }
    for (k, (b, _)) in pieces.iter().enumerate() {
        if object_of_piece[k] != usize::MAX {
            continue;
        }
        let centre = (b.0 + b.1) * 0.5;
        let distance = |g: &(Vec3, Vec3)| {
            if touch(grown(*b), grown(*g)) {
                0.0
            } else {
                (centre - (g.0 + g.1) * 0.5).length()
            }
        };
        object_of_piece[k] = (0..groups.len())
            .min_by(|&a, &c| distance(&groups[a].1).total_cmp(&distance(&groups[c].1)))
            .unwrap_or(0);
    }
    // One mesh per object, its vertices renumbered in order of first use.
    let mut out = Vec::with_capacity(groups.len());
    for g in 0..groups.len() {
        let mut new_index: HashMap<u32, u32> = HashMap::new();
        let mut used: Vec<u32> = Vec::new();
        let triangles: Vec<[u32; 3]> = mesh
            .triangles
            .iter()
            .zip(&piece_of_triangle)
            .filter(|(_, k)| object_of_piece[**k] == g)
            .map(|(t, _)| {
                t.map(|v| {
                    *new_index.entry(v).or_insert_with(|| {
                        used.push(v);
                        used.len() as u32 - 1
                    })
                })
            })
            .collect();
        let take = |values: &[Vec3]| -> Vec<Vec3> { used.iter().map(|&v| values[v as usize]).collect() };
        out.push(SceneMesh {
            name: format!("{}#{}", mesh.name, g + 1),
            path: mesh.path.clone(),
            material: mesh.material.clone(),
            color: mesh.color,
            vertex_colors: if mesh.vertex_colors.len() == mesh.positions.len() {
                used.iter().map(|&v| mesh.vertex_colors[v as usize]).collect()
            } else {
                Vec::new()
            },
            texture: mesh.texture.clone(),
            positions: take(&mesh.positions),
            triangles,
            morph_targets: mesh
                .morph_targets
                .iter()
                .filter(|(_, offsets)| offsets.len() == mesh.positions.len())
                .map(|(name, offsets)| (name.clone(), take(offsets)))
                .collect(),
            skinned: mesh.skinned,
        });
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]
    use super::*;

    fn cube(name: &str, at: Vec3, size: f32, subdivide: usize) -> SceneMesh {
        // A grid of triangles on one face of a cube is enough for bounds (and for the triangle count).
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        let k = subdivide + 1;
        for i in 0..=k {
            for j in 0..=k {
                positions.push(at + Vec3::new(i as f32 / k as f32, j as f32 / k as f32, (i * j) as f32 * 0.0) * size);
            }
        }
        positions.push(at + Vec3::splat(size));
        for i in 0..k {
            for j in 0..k {
                let v = (i * (k + 1) + j) as u32;
                let w = v + k as u32 + 1;
                triangles.push([v, w, v + 1]);
                triangles.push([v + 1, w, w + 1]);
            }
        }
        triangles.push([0, 1, positions.len() as u32 - 1]);
        SceneMesh {
            name: name.into(),
            positions,
            triangles,
            ..Default::default()
        }
    }

    #[test]
    fn touching_meshes_are_one_object_and_far_ones_are_tried_apart() {
        let scene = Scene {
            file: "t".into(),
            meshes: vec![
                cube("skin", Vec3::ZERO, 1.0, 12),
                cube("eye", Vec3::splat(0.4), 0.2, 12),
                cube("second", Vec3::new(5.0, 0.0, 0.0), 1.0, 12),
                // Small and far: a prop, not tried.
                cube("ring", Vec3::new(-5.0, 0.0, 0.0), 0.1, 12),
            ],
        };
        let objects = separate_objects(&scene);
        assert_eq!(objects.len(), 2, "{objects:?}");
        assert!(objects.iter().any(|o| o == &vec![0, 1]), "{objects:?}");
        assert!(objects.iter().any(|o| o == &vec![2]), "{objects:?}");
        let one = Scene {
            file: "t".into(),
            meshes: scene.meshes[..2].to_vec(),
        };
        assert_eq!(separate_objects(&one), vec![vec![0, 1]]);
    }

    /// The meshes joined into one, as an exporter that merges everything writes them.
    fn merged(name: &str, parts: &[SceneMesh]) -> SceneMesh {
        let mut out = SceneMesh {
            name: name.into(),
            ..Default::default()
        };
        for m in parts {
            let base = out.positions.len() as u32;
            out.positions.extend_from_slice(&m.positions);
            out.triangles.extend(m.triangles.iter().map(|t| t.map(|v| v + base)));
        }
        out
    }

    #[test]
    fn a_mesh_holding_two_objects_apart_is_split_and_one_holding_one_is_not() {
        let head = cube("skin", Vec3::ZERO, 1.0, 12);
        let eye = cube("eye", Vec3::splat(0.4), 0.2, 12);
        let second = cube("second", Vec3::new(5.0, 0.0, 0.0), 1.0, 12);
        // Small pieces: one just beside the second object (a button), one far from both, nearer the first.
        let button = cube("button", Vec3::new(6.02, 0.5, 0.5), 0.05, 1);
        let speck = cube("speck", Vec3::new(-3.0, 0.0, 0.0), 0.05, 1);
        let parts = [head.clone(), eye.clone(), second.clone(), button.clone(), speck.clone()];
        let scene = Scene {
            file: "t".into(),
            meshes: vec![merged("all", &parts)],
        };
        let split = split_apart(&scene).unwrap();
        let names: Vec<&str> = split.meshes.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(names, ["all#1", "all#2"]);
        let count = |m: &[SceneMesh]| m.iter().map(|m| m.triangles.len()).sum::<usize>();
        // The first object: the head, its eye and the far speck; the second: the second cube and its button.
        assert_eq!(
            split.meshes[0].triangles.len(),
            count(&[head.clone(), eye.clone(), speck])
        );
        assert_eq!(split.meshes[1].triangles.len(), count(&[second, button]));
        // Every triangle's vertices are its own mesh's, at the positions they had.
        for m in &split.meshes {
            assert!(m.triangles.iter().flatten().all(|&v| (v as usize) < m.positions.len()));
        }
        assert!(split.meshes[1].positions.iter().all(|p| p.x >= 5.0));
        // A head with its eye inside, as one mesh, stays whole; so do two eyes in one mesh beside a head.
        let one = Scene {
            file: "t".into(),
            meshes: vec![merged("all", &[head.clone(), eye.clone()])],
        };
        assert!(split_apart(&one).is_none());
        let other_eye = cube("eye", Vec3::new(0.7, 0.4, 0.4), 0.2, 12);
        let eyes = Scene {
            file: "t".into(),
            meshes: vec![head, merged("eyes", &[eye, other_eye])],
        };
        assert!(split_apart(&eyes).is_none());
    }
}
