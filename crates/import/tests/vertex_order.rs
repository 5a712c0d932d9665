//! The import does not depend on the order a file lists its vertices, triangles, triangles' corners and meshes in:
//! an exporter's order is its own (a re-exported, re-meshed or decimated head lists the same surface in any order),
//! so the same surface in another order must give the same head — the same feature points to the bit, the same
//! cues, parts, cut and seal — on a third-party mesh and on generated heads made for this test (a coarse re-mesh
//! whose mouth slit touches itself where it is broken, a mask with a filled mouth and filled eyes, a head on a body).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use glam::{Quat, Vec3};
use hypoface_import::{ImportOptions, ImportedHead, Scene, import_scene};
use support::{Variant, mediapipe_face, variant_head, variant_head_with};

/// A small deterministic generator (xorshift64*), so that each shuffle is the same on every run.
struct Shuffle(u64);

impl Shuffle {
    fn below(&mut self, n: usize) -> usize {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 33) as usize % n.max(1)
    }

    fn permutation(&mut self, n: usize) -> Vec<usize> {
        let mut p: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            p.swap(i, self.below(i + 1));
        }
        p
    }
}

/// The same scene in another order: each mesh's vertices and triangles shuffled, each triangle started at another
/// corner (its winding kept), the meshes reversed.
fn reordered(scene: &Scene, seed: u64) -> Scene {
    let mut rng = Shuffle(seed);
    let mut out = scene.clone();
    for mesh in &mut out.meshes {
        let n = mesh.positions.len();
        // new_of_old[i]: where the file's vertex i goes.
        let new_of_old = rng.permutation(n);
        let place = |values: &[Vec3]| -> Vec<Vec3> {
            let mut v = vec![Vec3::ZERO; values.len()];
            for (i, &to) in new_of_old.iter().enumerate() {
                v[to] = values[i];
            }
            v
        };
        mesh.positions = place(&mesh.positions);
        if mesh.vertex_colors.len() == n {
            let mut c = vec![[0.0; 3]; n];
            for (i, &to) in new_of_old.iter().enumerate() {
                c[to] = mesh.vertex_colors[i];
            }
            mesh.vertex_colors = c;
        }
        for (_, offsets) in &mut mesh.morph_targets {
            *offsets = place(offsets);
        }
        let order = rng.permutation(mesh.triangles.len());
        mesh.triangles = order
            .iter()
            .map(|&k| {
                let t = mesh.triangles[k].map(|v| new_of_old[v as usize] as u32);
                let r = rng.below(3);
                [t[r], t[(r + 1) % 3], t[(r + 2) % 3]]
            })
            .collect();
    }
    out.meshes.reverse();
    out
}

/// Positions as bits, sorted: the same multiset of vertices whatever their order.
fn sorted_bits(positions: &[Vec3]) -> Vec<[u32; 3]> {
    let mut v: Vec<[u32; 3]> = positions.iter().map(|p| p.to_array().map(f32::to_bits)).collect();
    v.sort_unstable();
    v
}

fn assert_same_head(name: &str, a: &ImportedHead, b: &ImportedHead) {
    for (id, p) in &a.feature_points {
        let q = b.feature_points.get(id).unwrap_or_else(|| panic!("{name}: {id} lost"));
        assert_eq!(p.to_array(), q.to_array(), "{name}: feature point {id}");
    }
    assert_eq!(a.feature_points.len(), b.feature_points.len(), "{name}");
    assert_eq!(a.found_points, b.found_points, "{name}: points as found");
    assert_eq!(a.missing, b.missing, "{name}: missing");
    assert_eq!(a.cues, b.cues, "{name}: cues");
    assert_eq!(a.confidence, b.confidence, "{name}: confidences");
    assert_eq!(a.mouth, b.mouth, "{name}: mouth");
    assert_eq!(a.added, b.added, "{name}: added");
    assert_eq!(a.units, b.units, "{name}: units");
    assert_eq!(a.to_mpeg4, b.to_mpeg4, "{name}: the file → MPEG-4 transform");
    let mut roles_a: Vec<(String, String)> = a
        .meshes
        .iter()
        .map(|m| (m.name.clone(), format!("{:?}", m.role)))
        .collect();
    let mut roles_b: Vec<(String, String)> = b
        .meshes
        .iter()
        .map(|m| (m.name.clone(), format!("{:?}", m.role)))
        .collect();
    roles_a.sort();
    roles_b.sort();
    assert_eq!(roles_a, roles_b, "{name}: meshes' roles");
    assert_eq!(a.triangles.len(), b.triangles.len(), "{name}: triangles after the cut");
    assert!(
        sorted_bits(&a.positions) == sorted_bits(&b.positions),
        "{name}: the normalised, cut and sealed mesh"
    );
}

fn check(name: &str, scene: &Scene) {
    let options = ImportOptions::default();
    let first = import_scene(scene, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
    for seed in [0x9e37_79b9_7f4a_7c15, 0x2545_f491_4f6c_dd1d] {
        let other = import_scene(&reordered(scene, seed), &options).unwrap_or_else(|e| panic!("{name} reordered: {e}"));
        assert_same_head(name, &first, &other);
    }
}

#[test]
fn mediapipes_face_in_another_order_is_the_same_head() {
    let head = mediapipe_face();
    check(&head.name, &Scene::read(&head.file).unwrap());
}

#[test]
fn a_coarse_slit_mouth_in_another_order_is_the_same_head() {
    // Re-meshed coarsely: its mouth slit is broken at an edge two triangles share and touches itself there, where
    // the boundary walk must choose between two edges (the file's order chose, before: its corners were found or
    // not, 0.6 ENS0 apart at the chin).
    let head = variant_head(&Variant {
        name: "o1-coarse-slit-mm",
        settings: &["eye_width=28", "mouth_width=51", "lower_lip_height=8.5"],
        cell_mm: 2.3,
        units: "mm",
        turn: Quat::from_xyzw(0.0, -0.087_156, 0.0, 0.996_195), // −10° about y
        offset: Vec3::new(1.0, 30.0, -5.0),
        eyes: false,
        body_vertices: 0,
    });
    check(&head.name, &Scene::read(&head.file).unwrap());
}

#[test]
fn a_filled_mask_in_another_order_is_the_same_head() {
    let head = variant_head_with(
        &Variant {
            name: "o2-mask-open-filled-eyes-cm",
            settings: &["mouth_width=50", "upper_lip_height=10"],
            cell_mm: 1.9,
            units: "cm",
            turn: Quat::from_xyzw(0.043_619, 0.0, 0.0, 0.999_048), // 5° about x
            offset: Vec3::new(0.5, 1.0, 0.0),
            eyes: false,
            body_vertices: 0,
        },
        Some(220.0),
        true,
    );
    check(&head.name, &Scene::read(&head.file).unwrap());
}

#[test]
fn a_head_on_a_body_in_another_order_is_the_same_head() {
    // Before, the symmetry plane's samples were every n-th vertex of the file: another order of h6's body gave no
    // face at all.
    let head = variant_head(&Variant {
        name: "o3-on-a-body-m",
        settings: &["head_breadth=150"],
        cell_mm: 2.0,
        units: "m",
        turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
        offset: Vec3::new(0.0, 1.2, 0.0),
        eyes: true,
        body_vertices: 30_000,
    });
    check(&head.name, &Scene::read(&head.file).unwrap());
}
