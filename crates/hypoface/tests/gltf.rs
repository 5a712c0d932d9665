//! Blend shapes and the glTF export on the default head: each shape is its FAP configuration deformed through the
//! net (analytic checks at the weight it is measured at), the file reads back with an independent glTF reader
//! (sparse morph targets, names, node tree, metres), and bad arguments are refused without writing anything.
#![cfg(feature = "default-head")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use hypoface::core::{JAW_GROUP, LEFT_EYE_GROUP};
use hypoface::{
    ARKIT_NAMES, ArkitSolver, ArkitTable, Error, Face, FapFrame, GltfAnimation, GltfOptions, VISEME_MORPH_NAMES, Vec3,
    write_glb, write_glb_file,
};

fn face_and_shapes() -> (Face, hypoface::BlendShapes) {
    let face = Face::default_head().unwrap();
    let solver = ArkitSolver::new(&face.geometry, &ArkitTable::builtin()).unwrap();
    let shapes = face.blend_shapes(&solver).unwrap();
    (face, shapes)
}

#[test]
fn each_shape_at_half_weight_is_its_faps_deformed_through_the_net() {
    let (face, shapes) = face_and_shapes();
    assert_eq!(shapes.len(), 67);
    assert_eq!(&shapes.names[..52], ARKIT_NAMES.map(String::from).as_slice());
    assert_eq!(&shapes.names[52..], VISEME_MORPH_NAMES.map(String::from).as_slice());
    let neutral = face.neutral_positions().unwrap();
    let mut truth = vec![Vec3::ZERO; neutral.len()];
    let mut fit = Vec::new();
    for name in [
        "jawOpen",
        "mouthSmileLeft",
        "eyeBlinkRight",
        "eyeLookOutLeft",
        "viseme_U",
    ] {
        let i = shapes.index(name).unwrap();
        // The shape is the secant through half weight: at 0.5 it is the face's own deformation exactly.
        let mut half = FapFrame::new();
        for (id, v) in shapes.frames[i].iter() {
            half.set(id, v * 0.5).unwrap();
        }
        face.deform(&face.pose(&half).unwrap(), &mut truth).unwrap();
        let mut w = vec![0.0; shapes.len()];
        w[i] = 0.5;
        shapes.apply(&neutral, &w, &mut fit);
        let worst = fit
            .iter()
            .zip(&truth)
            .map(|(a, b)| a.distance(*b))
            .fold(0.0f32, f32::max);
        assert!(worst < 2e-3, "{name}: {worst} mm");
    }
    // jawOpen moves the lower teeth (rigid, about the hinge) and leaves the upper head alone; eyeLookOutLeft turns
    // only the left eye among the rigid parts; viseme_sil is the neutral face.
    let moved = |name: &str, group: u32| {
        let d = &shapes.deltas[shapes.index(name).unwrap()];
        d.iter()
            .filter(|(v, _)| face.mesh.rigid_groups[*v as usize] == group)
            .count()
    };
    let jaw_vertices = face.mesh.rigid_groups.iter().filter(|&&g| g == JAW_GROUP).count();
    assert_eq!(moved("jawOpen", JAW_GROUP), jaw_vertices);
    assert!(moved("eyeLookOutLeft", LEFT_EYE_GROUP) > 100);
    assert_eq!(moved("eyeLookOutLeft", JAW_GROUP), 0);
    assert!(shapes.deltas[shapes.index("viseme_sil").unwrap()].is_empty());
    // mouthDimple has no FAP to express it: an empty shape, not a made-up one.
    assert!(shapes.deltas[shapes.index("mouthDimpleLeft").unwrap()].is_empty());
}

#[test]
fn the_export_reads_back_with_an_independent_gltf_reader() {
    let (face, shapes) = face_and_shapes();
    let bytes = write_glb(&face, &shapes, None, &GltfOptions::default()).unwrap();
    assert_eq!(
        bytes,
        write_glb(&face, &shapes, None, &GltfOptions::default()).unwrap(),
        "deterministic"
    );
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = gltf.blob.as_deref().unwrap();
    let neutral = face.neutral_positions().unwrap();
    let jaw_open = shapes.index("jawOpen").unwrap();
    let mut names: Vec<&str> = Vec::new();
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    let mut largest_jaw_delta = 0.0f32;
    for node in gltf.nodes() {
        let mesh = node.mesh().unwrap();
        names.push(node.name().unwrap());
        let extras: serde_json::Value = serde_json::from_str(mesh.extras().as_ref().unwrap().get()).unwrap();
        assert_eq!(extras["targetNames"].as_array().unwrap().len(), 67);
        // Positions are relative to the node; the node sits at the part's pivot, in metres.
        let (t, _, _) = node.transform().decomposed();
        let parent = if node.name() == Some("head") {
            Vec3::ZERO
        } else {
            face.geometry.head_pivot * 1e-3
        };
        let origin = Vec3::from_array(t) + parent;
        for prim in mesh.primitives() {
            let reader = prim.reader(|_| Some(blob));
            let pos: Vec<Vec3> = reader
                .read_positions()
                .unwrap()
                .map(|p| Vec3::from_array(p) + origin)
                .collect();
            for p in &pos {
                (lo, hi) = (lo.min(*p), hi.max(*p));
            }
            let targets: Vec<_> = reader.read_morph_targets().collect();
            assert_eq!(targets.len(), 67);
            let deltas: Vec<Vec3> = targets[jaw_open].0.clone().unwrap().map(Vec3::from_array).collect();
            // Normals turn with the shapes (the open jaw turns the chin's).
            let normals: Vec<Vec3> = targets[jaw_open].1.clone().unwrap().map(Vec3::from_array).collect();
            assert_eq!(normals.len(), pos.len());
            if node.name() == Some("head") {
                assert!(normals.iter().any(|n| n.length() > 0.05));
            }
            assert_eq!(deltas.len(), pos.len());
            largest_jaw_delta = deltas.iter().map(|d| d.length()).fold(largest_jaw_delta, f32::max);
        }
    }
    names.sort_unstable();
    assert_eq!(names, ["eye_left", "eye_right", "head", "jaw"]);
    // Metres, the same extent as the mesh in millimetres.
    let (mut mlo, mut mhi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for p in &neutral {
        (mlo, mhi) = (mlo.min(*p), mhi.max(*p));
    }
    assert!((lo - mlo * 1e-3).abs().max_element() < 1e-5, "{lo} {mlo}");
    assert!((hi - mhi * 1e-3).abs().max_element() < 1e-5, "{hi} {mhi}");
    // jawOpen's largest motion read back through the sparse accessors, in metres.
    let want = shapes.deltas[jaw_open]
        .iter()
        .map(|(_, d)| d.length())
        .fold(0.0f32, f32::max)
        * 1e-3;
    assert!((largest_jaw_delta - want).abs() < 1e-6, "{largest_jaw_delta} {want}");
}

#[test]
fn bad_arguments_are_refused_and_nothing_is_half_written() {
    let (face, shapes) = face_and_shapes();
    let bad = GltfOptions {
        metres_per_unit: 0.0,
        ..GltfOptions::default()
    };
    assert!(matches!(
        write_glb(&face, &shapes, None, &bad),
        Err(Error::InvalidArgument(_))
    ));
    let mut anim = GltfAnimation {
        name: "t".into(),
        times_s: vec![0.0, 0.1],
        weights: vec![vec![0.0; 67]; 2],
        head: vec![Default::default(); 2],
        jaw: vec![Default::default(); 2],
        eye_left: vec![Default::default(); 2],
        eye_right: vec![Default::default(); 1],
    };
    assert!(matches!(
        write_glb(&face, &shapes, Some(&anim), &GltfOptions::default()),
        Err(Error::InvalidArgument(_))
    ));
    anim.eye_right.push(Default::default());
    anim.times_s[1] = 0.0;
    assert!(
        write_glb(&face, &shapes, Some(&anim), &GltfOptions::default()).is_err(),
        "times must increase"
    );
    let dir = std::env::temp_dir().join(format!("hypoface-gltf-bad-{}", std::process::id()));
    let missing = dir.join("no/such/folder/x.glb");
    let e = write_glb_file(&missing, &face, &shapes, None, &GltfOptions::default()).unwrap_err();
    assert!(matches!(e, Error::Io { .. }), "{e}");
    assert!(!missing.exists());
}
