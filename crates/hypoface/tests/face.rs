//! A face from the default head and from plain arrays: binding, the neutral pose, one source for the rigid motion,
//! posed feature points, bad input, and the GPU path against the CPU on a real device (lavapipe where no GPU exists;
//! under `CI=true` a missing adapter fails).
#![cfg(feature = "default-head")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use std::collections::BTreeMap;
use std::sync::OnceLock;

use hypoface::core::{JAW_GROUP, PartLabel};
use hypoface::head_gen::{Head, HeadParams, HeadRig, generate};
use hypoface::{Error, Face, FaceMesh, FapFrame, FapId, FeaturePointId, Vec3};

fn head() -> &'static Head {
    static HEAD: OnceLock<Head> = OnceLock::new();
    HEAD.get_or_init(|| generate(&HeadParams::default()).unwrap())
}

fn face() -> &'static Face {
    static FACE: OnceLock<Face> = OnceLock::new();
    FACE.get_or_init(|| Face::from_head(head()).unwrap())
}

fn fp(n: &str) -> FeaturePointId {
    n.parse().unwrap()
}

fn frame(faps: &[(FapId, f32)]) -> FapFrame {
    let mut f = FapFrame::new();
    for (id, v) in faps {
        f.set(*id, *v).unwrap();
    }
    f
}

#[test]
fn the_neutral_pose_gives_the_neutral_mesh_back() {
    let face = face();
    let mut out = vec![Vec3::ZERO; face.mesh.positions.len()];
    face.deform(&face.neutral_pose().unwrap(), &mut out).unwrap();
    let worst = out
        .iter()
        .zip(&face.mesh.positions)
        .map(|(a, b)| a.distance(*b))
        .fold(0.0, f32::max);
    assert!(worst < 1e-3, "{worst} mm");
    assert_eq!(
        face.binding.report.bound + face.binding.report.unbound,
        face.mesh.positions.len()
    );
}

#[test]
fn the_eye_centres_are_measured_on_the_eyeballs() {
    let want = head().params.left_eye_center();
    let g = &face().geometry;
    assert!(
        g.left_eye_center.distance(want) < 0.3,
        "{} vs {want}",
        g.left_eye_center
    );
    assert!(g.right_eye_center.distance(want * Vec3::new(-1.0, 1.0, 1.0)) < 0.3);
}

#[test]
fn a_face_from_plain_arrays_binds_and_poses_like_the_generated_one() {
    let h = head();
    let mut mesh = FaceMesh::skin(h.mesh.positions.clone(), h.mesh.all_triangles());
    mesh.parts = h.mesh.parts.clone();
    mesh.rigid_groups = h.mesh.rigid_groups.clone();
    let points: BTreeMap<_, _> = h.feature_points.iter().map(|(k, v)| (*k, v.position)).collect();
    let plain = Face::new(mesh, points, BTreeMap::new()).unwrap();
    assert_eq!(plain.binding.report.bound, face().binding.report.bound);
    let f = frame(&[(FapId::OPEN_JAW, 400.0), (FapId::STRETCH_L_CORNERLIP_O, 200.0)]);
    let (a, b) = (plain.pose(&f).unwrap(), face().pose(&f).unwrap());
    assert_eq!(a.points, b.points);
    assert_eq!(a.rigid, b.rigid);
}

#[test]
fn the_face_and_the_head_rig_pose_from_one_source() {
    let rig = HeadRig::new(head().clone()).unwrap();
    let f = frame(&[
        (FapId::OPEN_JAW, 600.0),
        (FapId::HEAD_YAW, 20_000.0),
        (FapId::YAW_L_EYEBALL, 15_000.0),
        (FapId::PITCH_R_EYEBALL, -9_000.0),
    ]);
    let (points, rigid) = rig.pose(&f).unwrap();
    let pose = face().pose(&f).unwrap();
    assert_eq!(points, pose.points);
    assert_eq!(rigid, pose.rigid.to_vec());
}

#[test]
fn open_jaw_turns_the_jaw_and_drops_the_chin_by_its_fapu() {
    let face = face();
    let f = frame(&[(FapId::OPEN_JAW, 1024.0)]);
    let pose = face.pose(&f).unwrap();
    let moved = face.posed_feature_points(&pose).unwrap();
    let drop = face.feature_points[&fp("2.1")].y - moved[&fp("2.1")].y;
    assert!(
        (drop - face.geometry.fapu.MNS0).abs() < 0.01 * face.geometry.fapu.MNS0,
        "{drop}"
    );
    // A lower-tooth vertex (jaw group) moves down with the jaw; an upper one does not.
    let mut out = vec![Vec3::ZERO; face.mesh.positions.len()];
    face.deform(&pose, &mut out).unwrap();
    let lower = (0..out.len())
        .find(|&v| face.mesh.parts[v] == PartLabel::LowerTeeth && face.mesh.rigid_groups[v] == JAW_GROUP)
        .unwrap();
    let upper = (0..out.len())
        .find(|&v| face.mesh.parts[v] == PartLabel::UpperTeeth)
        .unwrap();
    assert!(face.mesh.positions[lower].y - out[lower].y > 3.0);
    assert!(out[upper].distance(face.mesh.positions[upper]) < 1e-3);
}

#[test]
fn a_nod_turns_every_part_with_the_head_the_upper_teeth_too() {
    // Head pitch alone: every feature point (skin, lips, lids, teeth, tongue, eyes) turns about the head pivot as
    // the FAP model turns it. The upper teeth once stayed behind (no rigid group), so the lower lip missed their edge
    // by the nod's lever at every f and v.
    let f = face();
    let pose = f.pose(&frame(&[(FapId::HEAD_PITCH, 3000.0)])).unwrap();
    let posed = f.posed_feature_points(&pose).unwrap();
    let mut checked = 0;
    for (id, p) in &posed {
        if let Some(model) = pose.face.points.get(id) {
            assert!(p.distance(*model) < 0.1, "{id}: {p} is not at {model}");
            checked += 1;
        }
    }
    assert!(checked > 60, "{checked}");
    let teeth = posed[&fp("9.10")];
    assert!(
        teeth.distance(f.feature_points[&fp("9.10")]) > 2.0,
        "the upper teeth did not move"
    );
}

#[test]
fn bad_faces_are_typed_errors_that_say_what_is_wrong() {
    let h = head();
    let mesh = || {
        let mut m = FaceMesh::skin(h.mesh.positions.clone(), h.mesh.all_triangles());
        m.parts = h.mesh.parts.clone();
        m
    };
    let mut points: BTreeMap<_, _> = h.feature_points.iter().map(|(k, v)| (*k, v.position)).collect();
    points.remove(&fp("9.15"));
    let e = Face::new(mesh(), points.clone(), BTreeMap::new()).unwrap_err();
    assert!(e.to_string().contains("9.15"), "{e}");
    points.insert(fp("9.15"), Vec3::new(f32::NAN, 0.0, 0.0));
    assert!(matches!(Face::new(mesh(), points, BTreeMap::new()), Err(Error::InvalidFace(s)) if s.contains("9.15")));
    let mut m = mesh();
    m.triangles.push([0, 1, u32::MAX]);
    let good: BTreeMap<_, _> = h.feature_points.iter().map(|(k, v)| (*k, v.position)).collect();
    assert!(
        matches!(Face::new(m, good.clone(), BTreeMap::new()), Err(Error::InvalidFace(s)) if s.contains("triangle"))
    );
    let far = BTreeMap::from([(fp("2.2"), u32::MAX)]);
    assert!(matches!(Face::new(mesh(), good, far), Err(Error::InvalidFace(s)) if s.contains("2.2")));
}

#[cfg(feature = "gpu")]
#[test]
fn the_gpu_deforms_the_face_as_the_cpu_does() {
    let gpu = match hypoface::gpu::HeadlessGpu::new() {
        Ok(g) => g,
        Err(e) if std::env::var("CI").as_deref() == Ok("true") => panic!("CI=true and no GPU adapter: {e}"),
        Err(e) => return eprintln!("skipping the GPU test: {e}"),
    };
    let face = face();
    let deformer = face.gpu_deformer(&gpu.device).unwrap();
    let f = frame(&[
        (FapId::OPEN_JAW, 500.0),
        (FapId::RAISE_L_CORNERLIP_O, 300.0),
        (FapId::HEAD_PITCH, 8000.0),
    ]);
    let pose = face.pose(&f).unwrap();
    pose.upload(&deformer, &gpu.queue).unwrap();
    deformer
        .run_frame(&gpu.device, &gpu.queue, &pose.points, &pose.rigid)
        .unwrap();
    let on_gpu = deformer.read_vertices(&gpu.device, &gpu.queue).unwrap();
    let mut on_cpu = vec![Vec3::ZERO; face.mesh.positions.len()];
    face.deform(&pose, &mut on_cpu).unwrap();
    let worst = on_gpu
        .iter()
        .zip(&on_cpu)
        .map(|(g, c)| Vec3::from_array(g.position).distance(*c))
        .fold(0.0, f32::max);
    assert!(worst < 1e-3, "GPU and CPU differ by {worst} mm");
}

#[test]
fn the_light_head_poses_as_the_full_one_with_a_quarter_of_its_triangles() {
    let full = face();
    let light = Face::default_head_light(full).unwrap();
    let (nf, nl) = (full.mesh.triangles.len(), light.mesh.triangles.len());
    assert!(nl * 5 < nf * 2, "light {nl} triangles, full {nf}");
    // The same net over the same points: every pose is the same pose.
    let speech = frame(&[
        (FapId::OPEN_JAW, 400.0),
        (FapId::new(4).unwrap(), 120.0),
        (FapId::new(5).unwrap(), -80.0),
        (FapId::new(6).unwrap(), 90.0),
        (FapId::new(7).unwrap(), 90.0),
    ]);
    let (pf, pl) = (full.pose(&speech).unwrap(), light.pose(&speech).unwrap());
    assert_eq!(pf.points, pl.points);
    // On the meshes, the lip points (vertices of each mesh) land within a fraction of a millimetre of each other.
    let (mf, ml) = (
        full.posed_feature_points(&pf).unwrap(),
        light.posed_feature_points(&pl).unwrap(),
    );
    for id in ["2.2", "2.3", "2.4", "2.5", "8.1", "8.2", "8.3", "8.4"] {
        let d = mf[&fp(id)].distance(ml[&fp(id)]);
        assert!(
            d < 0.05,
            "{id}: the light head's point is {d:.3} mm from the full head's"
        );
    }
    // A bilabial closure closes both: the full head's inner lip gap at a closed mouth is the light head's.
    let closed = frame(&[(FapId::OPEN_JAW, 300.0), (FapId::new(5).unwrap(), 300.0)]);
    let gap = |f: &Face| {
        let p = f.posed_feature_points(&f.pose(&closed).unwrap()).unwrap();
        p[&fp("2.2")].distance(p[&fp("2.3")])
    };
    assert!((gap(full) - gap(&light)).abs() < 0.05, "{} {}", gap(full), gap(&light));
}
