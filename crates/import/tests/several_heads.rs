//! Scenes with more than one object: two heads in one file are refused with both named, `--node` picks one (and its
//! points are found as well as on a file of its own), also where both are merged into one mesh; a head beside a prop
//! is found and the prop left out.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use glam::{Quat, Vec3};
use hypoface_import::{ImportError, ImportOptions, Scene, import_head};
use support::{TestHead, Variant, errors, variant_head};

// Held out: built for this test after the importer's tuning, with proportions no other test head has.
const ALICE: Variant = Variant {
    name: "s1-alice",
    settings: &["mouth_width=51", "lips_to_chin=44"],
    cell_mm: 1.8,
    units: "cm",
    turn: Quat::from_xyzw(0.0, 0.149, 0.0, 0.989),
    offset: Vec3::new(0.0, 160.0, 0.0),
    eyes: true,
    body_vertices: 0,
};
const BOB: Variant = Variant {
    name: "s2-bob",
    settings: &["mouth_width=57", "nose_protrusion=20"],
    cell_mm: 1.8,
    units: "cm",
    turn: Quat::from_xyzw(0.0, -0.199, 0.0, 0.980),
    offset: Vec3::new(45.0, 170.0, -10.0),
    eyes: false,
    body_vertices: 0,
};

/// OBJ texts joined into one file, each under `o NAME`, the later ones' vertex numbers shifted.
fn joined(parts: &[(&str, &str)]) -> String {
    let mut out = String::new();
    let mut base = 0usize;
    for (name, text) in parts {
        out += &format!("o {name}\n");
        let mut count = 0;
        for line in text.lines() {
            if let Some(f) = line.strip_prefix("f ") {
                let shifted: Vec<String> = f
                    .split_whitespace()
                    .map(|i| (i.parse::<usize>().unwrap() + base).to_string())
                    .collect();
                out += &format!("f {}\n", shifted.join(" "));
            } else {
                count += usize::from(line.starts_with("v "));
                out += line;
                out.push('\n');
            }
        }
        base += count;
    }
    out
}

fn report(name: &str, head: &TestHead, found: &hypoface_import::ImportedHead) -> (f32, f32) {
    let (median, max, worst, _) = errors(head, &found.feature_points_in_file());
    println!("{name}: median {median:.3} ENS0, max {max:.3} at {worst}");
    (median, max)
}

#[test]
fn two_heads_are_named_and_node_picks_one() {
    let (alice, bob) = (variant_head(&ALICE), variant_head(&BOB));
    let text = joined(&[
        ("alice", &std::fs::read_to_string(&alice.file).unwrap()),
        ("bob", &std::fs::read_to_string(&bob.file).unwrap()),
    ]);
    let path = support::cache_dir().join("two-heads.obj");
    std::fs::write(&path, text).unwrap();
    let e = import_head(&path, &ImportOptions::default()).unwrap_err();
    match &e {
        ImportError::SeveralHeads { count, candidates, .. } => {
            assert_eq!(*count, 2);
            let mut c = candidates.clone();
            c.sort();
            assert_eq!(c, ["alice", "bob"], "{e}");
        }
        other => panic!("two heads: {other}"),
    }
    assert!(e.to_string().contains("--node"), "{e}");
    for (name, truth) in [("bob", &bob), ("alice", &alice)] {
        let options = ImportOptions {
            node: Some(name.into()),
            ..Default::default()
        };
        let head = import_head(&path, &options).unwrap();
        // Bob's file has no eyeballs but open eyes: he gets the default head's; Alice keeps her own.
        assert_eq!(
            head.added.iter().any(|a| a == "eyes"),
            name == "bob",
            "{name}: {:?}",
            head.added
        );
        assert!(
            head.left_out.is_empty(),
            "--node leaves the rest out of the scene: {:?}",
            head.left_out
        );
        let (median, max) = report(&format!("{name} picked with --node"), truth, &head);
        // Picked from the scene, the head is found as it is in a file of its own.
        let alone = import_head(&truth.file, &ImportOptions::default()).unwrap();
        let from_file = alone.feature_points_in_file();
        for (id, p) in head.feature_points_in_file() {
            assert!(
                (p - from_file[&id]).length() < 1e-3 * truth.ens0,
                "{name} {id}: {p} vs {}",
                from_file[&id]
            );
        }
        // Bob (mouth 57 mm, the widest of the test heads, no eyes) missed the 0.08 target at 8.10 (0.080) until his
        // lip contours widened with the corners his slit gives (stop 28: 0.074).
        assert!(
            median <= 0.03 && max <= 0.08,
            "{name}: median {median:.3}, max {max:.3}"
        );
    }
    let options = ImportOptions {
        node: Some("carol".into()),
        ..Default::default()
    };
    let e = import_head(&path, &options).unwrap_err().to_string();
    assert!(
        e.contains("\"carol\"") && e.contains("alice") && e.contains("bob"),
        "{e}"
    );
}

/// Two heads merged into one mesh (one object, one group, no names to tell them by: a crowd exported as one, a
/// scan of two people) are told apart by their pieces: the mesh is split into `heads#1` and `heads#2`, both are
/// named in the refusal, and `--node heads#2` picks one, found as well as on a file of its own.
#[test]
fn two_heads_merged_into_one_mesh_are_told_apart() {
    let (alice, bob) = (variant_head(&ALICE), variant_head(&BOB));
    // Every vertex and face of both files under one object, their own objects, groups and materials dropped.
    let mut text = String::from("o heads\n");
    let mut base = 0usize;
    for head in [&alice, &bob] {
        let mut count = 0;
        for line in std::fs::read_to_string(&head.file).unwrap().lines() {
            if let Some(f) = line.strip_prefix("f ") {
                let shifted: Vec<String> = f
                    .split_whitespace()
                    .map(|i| (i.split('/').next().unwrap().parse::<usize>().unwrap() + base).to_string())
                    .collect();
                text += &format!("f {}\n", shifted.join(" "));
            } else if line.starts_with("v ") {
                count += 1;
                text += line;
                text.push('\n');
            }
        }
        base += count;
    }
    let path = support::cache_dir().join("two-heads-one-mesh.obj");
    std::fs::write(&path, text).unwrap();
    let e = import_head(&path, &ImportOptions::default()).unwrap_err();
    match &e {
        ImportError::SeveralHeads { count, candidates, .. } => {
            assert_eq!(*count, 2, "{e}");
            for piece in ["heads#1", "heads#2"] {
                assert!(candidates.iter().any(|c| c.contains(piece)), "{piece} in {e}");
            }
        }
        other => panic!("two heads in one mesh: {other}"),
    }
    let mut picked = Vec::new();
    for piece in ["heads#1", "heads#2"] {
        let options = ImportOptions {
            node: Some(piece.into()),
            ..Default::default()
        };
        let head = import_head(&path, &options).unwrap();
        // Which of the two it is: the truth it lies nearer.
        let found = head.feature_points_in_file();
        let (name, truth) = [("alice", &alice), ("bob", &bob)]
            .into_iter()
            .min_by(|a, b| errors(a.1, &found).0.total_cmp(&errors(b.1, &found).0))
            .unwrap();
        let (median, max) = report(&format!("{name} picked from one mesh as {piece}"), truth, &head);
        assert!(
            median <= 0.03 && max <= 0.08,
            "{piece} ({name}): median {median:.3}, max {max:.3}"
        );
        picked.push(name);
    }
    picked.sort_unstable();
    assert_eq!(picked, ["alice", "bob"]);
}

#[test]
fn a_head_beside_a_prop_is_found_and_the_prop_left_out() {
    let alice = variant_head(&ALICE);
    // A box as big as the head, a head's width beside it (a crate, a stand), in the same file.
    let mut text = std::fs::read_to_string(&alice.file).unwrap();
    let scene = Scene::read(&alice.file).unwrap();
    let n = scene.vertex_count();
    text += "g prop\n";
    let (size, at) = (22.0, Vec3::new(-50.0, 150.0, 0.0));
    // A box subdivided 12×12 on each face, so that it is big enough (in triangles) to be tried as a head.
    let k = 12;
    let mut count = 0;
    for axis in 0..3 {
        for side in [0.0f32, 1.0] {
            for i in 0..=k {
                for j in 0..=k {
                    let (u, v) = (i as f32 / k as f32, j as f32 / k as f32);
                    let mut p = [0.0; 3];
                    p[axis] = side;
                    p[(axis + 1) % 3] = u;
                    p[(axis + 2) % 3] = v;
                    let q = at + Vec3::from_array(p) * size;
                    text += &format!("v {} {} {}\n", q.x, q.y, q.z);
                }
            }
            let first = n + 1 + count;
            for i in 0..k {
                for j in 0..k {
                    let a = first + i * (k + 1) + j;
                    let b = a + k + 1;
                    text += &format!("f {a} {b} {}\nf {} {b} {}\n", a + 1, a + 1, b + 1);
                }
            }
            count += (k + 1) * (k + 1);
        }
    }
    let path = support::cache_dir().join("head-and-prop.obj");
    std::fs::write(&path, text).unwrap();
    let head = import_head(&path, &ImportOptions::default()).unwrap();
    assert_eq!(head.left_out, ["prop"]);
    assert!(head.meshes.iter().all(|m| m.name != "prop"));
    let (median, max) = report("alice beside a prop", &alice, &head);
    assert!(median <= 0.03 && max <= 0.08, "median {median:.3}, max {max:.3}");
}
