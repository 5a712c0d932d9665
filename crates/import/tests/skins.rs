//! Skinned meshes are posed by their joints as a viewer poses them (glTF 2.0 §3.7.3: the skinned mesh's own node
//! transform does not apply; each vertex is Σ weight · jointWorld · inverseBind · position).

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

mod support;

use glam::{Mat4, Quat, Vec3};
use hypoface_import::test_heads::glb_bytes;
use hypoface_import::{ImportOptions, Scene, import_head};
use support::{Variant, errors, variant_head};

fn f32s(v: impl IntoIterator<Item = f32>) -> Vec<u8> {
    v.into_iter().flat_map(f32::to_le_bytes).collect()
}

/// A GLB: `meshes` (positions, triangles) under nodes with a transform that must not apply, skinned to one skin of
/// `joints` (node transforms, the first a root, the rest its children) with inverse bind matrices `ibm`; each vertex
/// with joints and weights `skin(vertex index)`.
fn skinned_glb(
    meshes: &[(Vec<Vec3>, Vec<[u32; 3]>)],
    joints: &[Mat4],
    ibm: &[Mat4],
    skin: &dyn Fn(usize) -> ([u16; 4], [f32; 4]),
) -> Vec<u8> {
    let mut b = support::GlbBin::default();
    let (mut accessors, mut gl_meshes, mut nodes) = (Vec::new(), Vec::new(), Vec::new());
    let first_joint = meshes.len();
    for (positions, triangles) in meshes {
        let n = positions.len();
        let vp = b.view(&f32s(positions.iter().flat_map(|p| p.to_array())));
        let joints_bytes: Vec<u8> = (0..n).flat_map(|v| skin(v).0).flat_map(u16::to_le_bytes).collect();
        let vj = b.view(&joints_bytes);
        let vw = b.view(&f32s((0..n).flat_map(|v| skin(v).1)));
        let vi = b.view(
            &triangles
                .iter()
                .flatten()
                .flat_map(|v| v.to_le_bytes())
                .collect::<Vec<_>>(),
        );
        let lo = positions.iter().fold(Vec3::splat(f32::INFINITY), |a, p| a.min(*p));
        let hi = positions.iter().fold(Vec3::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
        accessors.push(
            serde_json::json!({"bufferView": vp, "componentType": 5126, "count": n, "type": "VEC3",
            "min": lo.to_array(), "max": hi.to_array()}),
        );
        accessors.push(serde_json::json!({"bufferView": vj, "componentType": 5123, "count": n, "type": "VEC4"}));
        accessors.push(serde_json::json!({"bufferView": vw, "componentType": 5126, "count": n, "type": "VEC4"}));
        accessors.push(serde_json::json!({"bufferView": vi, "componentType": 5125, "count": triangles.len() * 3, "type": "SCALAR"}));
        let a = accessors.len();
        gl_meshes.push(serde_json::json!({"primitives": [{
            "attributes": {"POSITION": a - 4, "JOINTS_0": a - 3, "WEIGHTS_0": a - 2}, "indices": a - 1}]}));
        // The skinned mesh's node is moved and scaled: a viewer ignores that, and so must the reader.
        nodes.push(
            serde_json::json!({"name": format!("mesh{}", nodes.len()), "mesh": gl_meshes.len() - 1,
            "skin": 0, "translation": [100.0, 0.0, 0.0], "scale": [3.0, 3.0, 3.0]}),
        );
    }
    let vibm = b.view(&f32s(ibm.iter().flat_map(|m| m.to_cols_array())));
    accessors.push(serde_json::json!({"bufferView": vibm, "componentType": 5126, "count": ibm.len(), "type": "MAT4"}));
    for (k, j) in joints.iter().enumerate() {
        let mut node = serde_json::json!({"name": format!("joint{k}"), "matrix": j.to_cols_array()});
        if k == 0 {
            node["children"] = serde_json::json!((1..joints.len()).map(|c| first_joint + c).collect::<Vec<_>>());
        }
        nodes.push(node);
    }
    let mut roots: Vec<usize> = (0..meshes.len()).collect();
    roots.push(first_joint);
    let json = serde_json::json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "meshes": gl_meshes,
        "skins": [{"joints": (first_joint..first_joint + joints.len()).collect::<Vec<_>>(), "inverseBindMatrices": accessors.len() - 1}],
        "accessors": accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    glb_bytes(&serde_json::to_vec(&json).unwrap(), &b.bin)
}

#[test]
fn a_skinned_triangle_is_posed_by_its_joints_and_weights() {
    // Joint 0 (root): moved by (1, 2, 3). Joint 1, its child: turned 90° about z (its world: the root's times that).
    let root = Mat4::from_translation(Vec3::new(1.0, 2.0, 3.0));
    let turn = Mat4::from_quat(Quat::from_rotation_z(std::f32::consts::FRAC_PI_2));
    // Inverse bind matrices: the root's is the identity; joint 1 was bound 1 along x.
    let ibm = [Mat4::IDENTITY, Mat4::from_translation(Vec3::new(-1.0, 0.0, 0.0))];
    let positions = vec![
        Vec3::new(1.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, 1.0),
    ];
    let weights = |v: usize| match v {
        0 => ([0, 1, 0, 0], [1.0, 0.0, 0.0, 0.0]),
        1 => ([0, 1, 0, 0], [0.0, 1.0, 0.0, 0.0]),
        // Weights that do not sum to one are renormalised.
        _ => ([0, 1, 0, 0], [0.25, 0.25, 0.0, 0.0]),
    };
    let glb = skinned_glb(&[(positions.clone(), vec![[0, 1, 2]])], &[root, turn], &ibm, &weights);
    let scene = Scene::from_bytes("skinned.glb", &glb).unwrap();
    assert!(scene.meshes[0].skinned);
    let j = [root * ibm[0], root * turn * ibm[1]];
    let want = [
        j[0].transform_point3(positions[0]),
        j[1].transform_point3(positions[1]),
        ((j[0] + j[1]) * 0.5).transform_point3(positions[2]),
    ];
    for (got, want) in scene.meshes[0].positions.iter().zip(want) {
        assert!((*got - want).length() < 1e-5, "{got} != {want}");
    }
    // A joint the skin does not have is a located error.
    let bad = skinned_glb(&[(positions, vec![[0, 1, 2]])], &[root, turn], &ibm, &|_| {
        ([0, 7, 0, 0], [0.5, 0.5, 0.0, 0.0])
    });
    let e = Scene::from_bytes("bad.glb", &bad).unwrap_err().to_string();
    assert!(e.contains("JOINTS_0") && e.contains("joint 7"), "{e}");
}

/// A head stored in its bind space (metres, lying down, 100× too small) and placed by its skeleton: an armature turned
/// upright and scaled to size, the head joint under it. The import finds its points where a viewer shows the head.
#[test]
fn a_head_placed_by_its_skeleton_imports_where_a_viewer_shows_it() {
    let v = Variant {
        name: "s1-skinned",
        settings: &["mouth_width=51"],
        cell_mm: 2.0,
        units: "m",
        turn: Quat::from_xyzw(0.0, 0.0, 0.0, 1.0),
        offset: Vec3::new(0.0, 1.6, 0.0),
        eyes: true,
        body_vertices: 0,
    };
    let head = variant_head(&v);
    let scene = Scene::read(&head.file).unwrap();
    // The pose: the armature turned −90° about x and scaled 100 times, the head joint moved up to 1.6 m.
    let armature = Mat4::from_scale_rotation_translation(
        Vec3::splat(100.0),
        Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
        Vec3::ZERO,
    );
    let head_joint = Mat4::from_translation(Vec3::new(0.0, 0.0, 0.016));
    let pose = armature * head_joint;
    let stored: Vec<(Vec<Vec3>, Vec<[u32; 3]>)> = scene
        .meshes
        .iter()
        .map(|m| {
            (
                m.positions
                    .iter()
                    .map(|p| pose.inverse().transform_point3(*p))
                    .collect(),
                m.triangles.clone(),
            )
        })
        .collect();
    let glb = skinned_glb(&stored, &[armature, head_joint], &[Mat4::IDENTITY; 2], &|_| {
        ([1, 0, 0, 0], [1.0, 0.0, 0.0, 0.0])
    });
    let path = support::cache_dir().join("s1-skinned.glb");
    std::fs::write(&path, glb).unwrap();
    let imported = import_head(&path, &ImportOptions::default()).unwrap();
    let from_obj = import_head(&head.file, &ImportOptions::default()).unwrap();
    let (median, max, worst, _) = errors(&head, &imported.feature_points_in_file());
    let (obj_median, obj_max, _, _) = errors(&head, &from_obj.feature_points_in_file());
    println!(
        "skinned glb: median {median:.3}, max {max:.3} ENS0 at {worst}; the OBJ itself {obj_median:.3} / {obj_max:.3}"
    );
    assert_eq!(format!("{:?}", imported.units), "M");
    assert!(
        median <= 0.03 && max <= 0.08,
        "median {median:.3}, max {max:.3} at {worst}"
    );
    assert!(
        (median - obj_median).abs() < 0.005,
        "{median} vs the OBJ's {obj_median}"
    );
}
