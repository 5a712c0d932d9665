//! Separate objects in a scene: meshes grouped by touching bounds (a head with its eyes, teeth, hair and body is one
//! object; a second head, or a prop beside it, is another). Each object that could be a head is tried on its own.

use glam::Vec3;

use crate::scene::Scene;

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
            let (lo, hi) = it.fold((first, first), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
            let grow = (hi - lo).length() * GROW;
            Some((lo - Vec3::splat(grow), hi + Vec3::splat(grow)))
        })
        .collect();
    // Union–find over touching bounds.
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for i in 0..n {
        for j in i + 1..n {
            if let (Some(a), Some(b)) = (bounds[i], bounds[j])
                && a.0.cmple(b.1).all()
                && b.0.cmple(a.1).all()
            {
                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                parent[ri.max(rj)] = ri.min(rj);
            }
        }
    }
    let mut objects: Vec<Vec<usize>> = Vec::new();
    let mut of_root = std::collections::HashMap::new();
    for i in (0..n).filter(|&i| bounds[i].is_some()) {
        let r = root(&mut parent, i);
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]
    use super::*;
    use crate::scene::SceneMesh;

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
}
