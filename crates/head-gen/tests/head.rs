//! The default head: regenerated assets match the committed bytes, and the head is a sound, bindable MPEG-4 face.
//! `HYPOFACE_UPDATE_ASSETS=1 cargo test -p hypoface-head-gen` rewrites `assets/` after a deliberate change.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic, reason = "test code")]

use std::collections::{HashMap, HashSet};

use glam::Vec3;
use hypoface_core::mirror_point;
use hypoface_core::{DeformForm, Deformer, FeaturePointId, PartLabel};
use hypoface_head_gen::{ASSET_FILES, Head, HeadParams, HeadSdf, asset_bytes, generate};

fn head() -> Head {
    generate(&HeadParams::default()).unwrap()
}

fn fp(h: &Head, n: &str) -> Vec3 {
    h.feature_points[&n.parse::<FeaturePointId>().unwrap()].position
}

#[test]
fn committed_assets_are_what_the_generator_makes() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets");
    let bytes = asset_bytes(&head()).unwrap();
    let update = std::env::var("HYPOFACE_UPDATE_ASSETS").as_deref() == Ok("1");
    for (name, b) in ASSET_FILES.iter().zip(bytes.iter()) {
        let p = dir.join(name);
        if update {
            std::fs::write(&p, b).unwrap();
            continue;
        }
        let committed =
            std::fs::read(&p).unwrap_or_else(|e| panic!("{}: {e} (HYPOFACE_UPDATE_ASSETS=1 writes it)", p.display()));
        assert!(
            committed == *b,
            "{name} differs from the generator's output (HYPOFACE_UPDATE_ASSETS=1 rewrites it)"
        );
    }
    // Same input, same bytes.
    assert_eq!(asset_bytes(&head()).unwrap()[0], bytes[0]);
}

#[test]
fn skin_is_manifold_and_mirror_symmetric() {
    let h = head();
    let skin = &h.mesh.submeshes.iter().find(|s| s.name == "skin").unwrap().triangles();
    let mut edges: HashMap<(u32, u32), usize> = HashMap::new();
    for t in skin {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *edges.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    assert!(
        edges.values().all(|&n| n <= 2),
        "an edge is shared by more than two triangles"
    );
    // Every skin vertex has a mirror partner within 1 µm (a grid hash with its neighbours, so rounding cannot split a
    // pair across cells).
    let cell = |p: Vec3| {
        (
            (p.x * 100.0).floor() as i64,
            (p.y * 100.0).floor() as i64,
            (p.z * 100.0).floor() as i64,
        )
    };
    let used: HashSet<u32> = skin.iter().flatten().copied().collect();
    let mut grid: HashMap<(i64, i64, i64), Vec<Vec3>> = HashMap::new();
    for &v in &used {
        let p = h.mesh.positions[v as usize];
        grid.entry(cell(p)).or_default().push(p);
    }
    let has_partner = |p: Vec3| {
        let m = Vec3::new(-p.x, p.y, p.z);
        let (cx, cy, cz) = cell(m);
        (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dz| {
                    grid.get(&(cx + dx, cy + dy, cz + dz))
                        .is_some_and(|c| c.iter().any(|q| (*q - m).length() < 1e-3))
                })
            })
        })
    };
    let asym = used
        .iter()
        .filter(|&&v| !has_partner(h.mesh.positions[v as usize]))
        .count();
    assert_eq!(asym, 0);
}

#[test]
fn feature_points_are_all_there_and_on_the_right_side() {
    let h = head();
    // Every point some FAP moves, and the FAPU points.
    let mut needed: Vec<String> = fap_codec::FAPS
        .iter()
        .filter_map(|f| f.feature_point.map(String::from))
        .collect();
    needed.extend(["3.1", "3.3", "3.5", "3.6", "9.15", "2.2", "8.3", "8.4"].map(String::from));
    for n in &needed {
        assert!(h.feature_points.contains_key(&n.parse().unwrap()), "{n} missing");
    }
    assert!(h.feature_points.len() >= 80, "{}", h.feature_points.len());
    for id in h.feature_points.keys() {
        let name = id.to_string();
        let m = mirror_point(&name);
        let p = fp(&h, &name);
        if m == name {
            assert!(p.x.abs() < 1e-3, "{name} should be on the midline: {p}");
        } else if let Some(q) = h.feature_points.get(&m.parse().unwrap()) {
            assert!(
                (p.x + q.position.x).abs() < 1e-3 && (p.y - q.position.y).abs() < 1e-3,
                "{name}/{m} not mirrored"
            );
        }
    }
    // The face's own left is +x.
    for (l, r) in [
        ("3.5", "3.6"),
        ("8.3", "8.4"),
        ("2.4", "2.5"),
        ("4.5", "4.6"),
        ("5.1", "5.2"),
        ("10.1", "10.2"),
    ] {
        assert!(fp(&h, l).x > 0.0 && fp(&h, r).x < 0.0, "{l}/{r}");
    }
}

#[test]
fn fapu_is_plausible_for_a_human_face() {
    let f = fap_codec::Fapu::measure(&h_points()).unwrap();
    assert!(f.IRISD0 > 9.0 && f.IRISD0 < 14.0, "{f:?}");
    assert!((f.ES0 / f.MW0) < 1.5 && (f.MW0 / f.ES0) < 1.5, "{f:?}");
    assert!(f.MNS0 < f.ENS0, "{f:?}");
    assert!(f.MNS0 > 10.0 && f.ENS0 > 30.0, "{f:?}");
}

fn h_points() -> HashMap<FeaturePointId, Vec3> {
    head().feature_point_positions()
}

#[test]
fn neutral_face_lips_teeth_and_eyes_sit_right() {
    let h = head();
    let p = &h.params;
    // Mouth closed: the inner lips touch; upper lip above the lower.
    assert!((fp(&h, "2.2") - fp(&h, "2.3")).length() < 1e-4);
    assert!(fp(&h, "8.1").y > fp(&h, "2.2").y && fp(&h, "8.2").y < fp(&h, "2.3").y);
    // The lips do not cross: along the mouth, the upper lip's row lies above the lip line and the lower lip's below.
    let y = |v: u32| h.mesh.positions[v as usize].y;
    let mouth = &h.skin.mouth;
    let n = mouth.len() / 2;
    for (j, k) in (1..mouth.rings.len()).flat_map(|j| (1..n).map(move |k| (j, k))) {
        let (line, upper, lower) = (y(mouth.upper(0)[k]), y(mouth.upper(j)[k]), y(mouth.lower(j)[k]));
        assert!(
            upper > line && lower < line,
            "loop {j}, vertex {k}: {upper} / {line} / {lower}"
        );
    }
    // On the smooth mesh, no red-lip vertex crosses the closed lip line.
    let line: Vec<f32> = mouth.upper(0).iter().map(|&v| y(v)).collect();
    let (lo, hi) = (
        line.iter().copied().fold(f32::MAX, f32::min),
        line.iter().copied().fold(f32::MIN, f32::max),
    );
    for (v, part) in h.mesh.parts.iter().enumerate() {
        match part {
            PartLabel::UpperLip => assert!(y(v as u32) >= lo - 0.05, "upper lip vertex {v} below the lip line"),
            PartLabel::LowerLip => assert!(y(v as u32) <= hi + 0.05, "lower lip vertex {v} above the lip line"),
            _ => {}
        }
    }
    // Teeth touching, behind the lips.
    assert!((fp(&h, "9.10").y - fp(&h, "9.11").y).abs() < 1e-4);
    assert!(fp(&h, "9.10").z < fp(&h, "2.2").z - 2.0);
    // Eyeballs inside their sockets: the pupil behind the lid margins, the centre inside the head.
    let sdf = HeadSdf::new(p);
    for (pupil, lid) in [("3.5", "3.1"), ("3.6", "3.2")] {
        assert!(fp(&h, pupil).z < fp(&h, lid).z, "{pupil}");
        assert!(sdf.eval(fp(&h, pupil) - Vec3::Z * p.eyeball_diameter * 0.5) < 0.0);
    }
    // Lids tangent to the iris: the opening at the pupil is the iris diameter.
    assert!(((fp(&h, "3.1").y - fp(&h, "3.3").y) - p.iris_diameter).abs() < 0.05);
}

#[test]
fn the_whole_skin_binds_and_returns_with_neutral_points() {
    let h = head();
    let b = h.bind().unwrap();
    for &v in &b.unbound {
        let part = h.mesh.parts[v as usize];
        assert!(
            !matches!(
                part,
                PartLabel::Skin
                    | PartLabel::UpperLip
                    | PartLabel::LowerLip
                    | PartLabel::UpperEyelid
                    | PartLabel::LowerEyelid
            ),
            "skin vertex {v} ({part:?}) unbound"
        );
    }
    let n = h.mesh.positions.len();
    let neutral = h.neutral_points().unwrap();
    let mut d = Deformer::new(h.net.clone(), b);
    let mut out = vec![Vec3::ZERO; n];
    d.deform(
        &neutral,
        DeformForm::Linear,
        hypoface_core::Execution::Parallel,
        &mut out,
    )
    .unwrap();
    let err = out
        .iter()
        .zip(&h.mesh.positions)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f32::max);
    assert!(err < 1e-5 * 250.0, "{err}");
}

#[test]
fn a_variant_head_is_one_parameter_away() {
    let wide = generate(&HeadParams {
        mouth_width: 56.0,
        pupil_distance: 66.0,
        ..HeadParams::default()
    })
    .unwrap();
    let f = fap_codec::Fapu::measure(&wide.feature_point_positions()).unwrap();
    assert!((f.ES0 - 66.0).abs() < 1.0, "{f:?}");
    let base = fap_codec::Fapu::measure(&head().feature_point_positions()).unwrap();
    assert!(f.MW0 > base.MW0 + 4.0, "{f:?} vs {base:?}");
    assert!(wide.bind().is_ok());
}

#[test]
fn lip_encoder_round_trips_on_the_default_head() {
    use hypoface_head_gen::{H_SHAPE, HeadRig, W_SHAPE, encode_frame};
    let rig = HeadRig::new(head()).unwrap();
    for shape in [W_SHAPE, H_SHAPE] {
        let (frame, e) = encode_frame(&rig, &shape, 0.075).unwrap();
        // Fig. 9's depth term does not depend on the face; FAP 17 is that depth in this face's MNS.
        if shape == W_SHAPE {
            assert!((e.intermediate.lip_depth_mw - 75.66).abs() < 0.01);
            assert!((e.fap(17) - e.intermediate.lip_depth_mw * e.fapu.MW0 / e.fapu.MNS0).abs() < 1e-2);
        }
        let pose = rig.face.apply(&frame);
        for f in &e.faps {
            let info = f.id.info();
            let Some(name) = info.feature_point else { continue };
            let id: FeaturePointId = name.parse().unwrap();
            let Some(want) = e.displacements.get(&id) else { continue };
            let axis = Vec3::from_array(info.direction.vector());
            let got = pose.points[&id] - rig.face.points[&id];
            assert!(
                (got.dot(axis) - want.dot(axis)).abs() <= e.fapu_unit(f.id),
                "FAP {} on {name}",
                f.id
            );
        }
        // The deformed head moves its lips and stays finite.
        let moved = rig.deform(&frame).unwrap();
        assert!(moved.iter().all(|p| p.is_finite()));
        let v = rig.head.feature_points[&"2.3".parse().unwrap()].vertex.unwrap() as usize;
        assert!((moved[v] - rig.head.mesh.positions[v]).length() > 0.5);
    }
}

#[test]
fn the_cage_follows_the_face_edge_loops_and_two_levels_refine_it() {
    let h = head();
    let s = &h.skin;
    // Four loops inside the mouth's rim, three inside each eye's; every loop of a hole has the rim's vertex count.
    assert_eq!(s.mouth.rings.len(), 5);
    assert_eq!(s.left_eye.rings.len(), 4);
    assert_eq!(s.right_eye.rings.len(), 4);
    for loops in [&s.mouth, &s.left_eye, &s.right_eye] {
        assert!(loops.len() >= 16 && loops.len().is_multiple_of(4), "{}", loops.len());
        assert!(loops.rings.iter().all(|r| r.len() == loops.len()));
    }
    // The nose: two loops round a core grid whose rim is the first loop; the tip is the core's foremost point.
    assert_eq!(s.nose.rings.len(), 3);
    let core = &s.nose_core;
    let (rows, cols) = (core.len() - 1, core[0].len() - 1);
    assert_eq!(2 * (rows + cols), s.nose.len());
    assert!(core.iter().flatten().all(|&v| v != u32::MAX));
    let tip = fp(&h, "9.3");
    assert!(
        tip.x.abs() < 1e-3 && tip.z > fp(&h, "9.15").z && tip.z > fp(&h, "9.1").z + 10.0,
        "{tip}"
    );
    // A loop vertex sits right over each pupil and on the midline of the mouth.
    assert!((fp(&h, "3.1").x - fp(&h, "3.5").x).abs() < 1e-3);
    assert!(fp(&h, "2.2").x.abs() < 1e-3 && fp(&h, "8.1").x.abs() < 1e-3);
    // Creases: the lid margins, the lip line and the vermilion border.
    let sharp = |a: u32, b: u32| s.creases.get(&(a.min(b), a.max(b))).copied().unwrap_or(0.0);
    let (m, e) = (&s.mouth.rings, &s.left_eye.rings);
    assert!(sharp(m[0][1], m[0][2]) > 0.0 && sharp(m[1][1], m[1][2]) > 0.0 && sharp(e[0][1], e[0][2]) > 0.0);
    assert_eq!(sharp(m[2][1], m[2][2]), 0.0);
    // The alar groove: the lower half of the loop round the wings is creased, the upper half (the dorsum) is not.
    let wings = s.nose.lower(0);
    assert!(wings.windows(2).all(|w| sharp(w[0], w[1]) > 0.0));
    let dorsum = s.nose.upper(0);
    assert!(dorsum.windows(2).all(|w| sharp(w[0], w[1]) == 0.0));
    // Two Catmull–Clark levels: every skin face is a quad, sixteen per cage quad.
    let skin = h.mesh.submeshes.iter().find(|s| s.name == "skin").unwrap();
    assert!(skin.faces.iter().all(|f| f.len() == 4));
    assert!(skin.faces.len() > 16 * 1000, "{}", skin.faces.len());
    // The red lips' colour ends at the vermilion border: the loop outside it is skin.
    assert!(m[2].iter().all(|&v| h.mesh.parts[v as usize] == PartLabel::Skin));
    assert!(
        m[1][1..m[1].len() / 2]
            .iter()
            .all(|&v| h.mesh.parts[v as usize] == PartLabel::UpperLip)
    );
}

#[test]
fn the_committed_glb_reads_back_with_an_independent_gltf_reader() {
    let h = head();
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../assets/head.glb");
    let bytes = std::fs::read(&path).unwrap();
    let gltf = gltf::Gltf::from_slice(&bytes).unwrap();
    let blob = gltf.blob.as_deref().unwrap();
    let mut meshes: Vec<&str> = gltf.meshes().filter_map(|m| m.name()).collect();
    meshes.sort_unstable();
    assert_eq!(meshes, ["eyes", "mouth", "skin", "teeth", "tongue"]);
    let materials: HashSet<&str> = gltf.materials().filter_map(|m| m.name()).collect();
    for m in ["skin", "lips", "teeth", "gums", "tongue", "eye_white", "iris"] {
        assert!(materials.contains(m), "material {m} missing");
    }
    let (mut triangles, mut lo, mut hi) = (0, Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for mesh in gltf.meshes() {
        for prim in mesh.primitives() {
            let reader = prim.reader(|_| Some(blob));
            let pos: Vec<Vec3> = reader.read_positions().unwrap().map(Vec3::from_array).collect();
            let nor: Vec<Vec3> = reader.read_normals().unwrap().map(Vec3::from_array).collect();
            let uv: Vec<[f32; 2]> = reader.read_tex_coords(0).unwrap().into_f32().collect();
            let idx: Vec<u32> = reader.read_indices().unwrap().into_u32().collect();
            assert!(nor.len() == pos.len() && uv.len() == pos.len());
            assert!(
                nor.iter().all(|n| (n.length() - 1.0).abs() < 1e-3),
                "normals are unit length"
            );
            assert!(idx.len().is_multiple_of(3) && idx.iter().all(|&i| (i as usize) < pos.len()));
            triangles += idx.len() / 3;
            for p in &pos {
                (lo, hi) = (lo.min(*p), hi.max(*p));
            }
        }
    }
    // Every triangle of the head, in metres (glTF's unit: a head 0.25–0.32 m tall), mirror-symmetric bounds, the
    // face looking along +z (the nose tip is the front-most point).
    assert_eq!(triangles, h.mesh.all_triangles().len());
    assert!((lo.x + hi.x).abs() < 1e-6, "{lo} {hi}");
    assert!(hi.y - lo.y > 0.250 && hi.y - lo.y < 0.320, "{lo} {hi}");
    let nose = h.feature_points[&"9.3".parse().unwrap()].position;
    assert!(
        (hi.z - nose.z * 0.001).abs() < 0.002,
        "front {} nose {}",
        hi.z,
        nose.z * 0.001
    );
}

#[test]
fn the_lids_close_over_the_eyeballs() {
    let rig = hypoface_head_gen::HeadRig::default_head().unwrap();
    let fapu = rig.face.fapu;
    // Each lid travels half the iris diameter (FAPs 19–22 in IRISD = IRISD0 / 1024).
    let mut frame = fap_codec::FapFrame::new();
    for n in 19..=22 {
        frame.set(fap_codec::FapId::new(n).unwrap(), 512.0).unwrap();
    }
    let closed = rig.deform(&frame).unwrap();
    let open = rig.deform(&fap_codec::FapFrame::new()).unwrap();
    for loops in [&rig.head.skin.left_eye, &rig.head.skin.right_eye] {
        let (upper, lower) = (loops.upper(0), loops.lower(0));
        for (&u, &l) in upper.iter().zip(&lower).skip(1).take(upper.len() - 2) {
            let gap_open = open[u as usize].y - open[l as usize].y;
            let gap = closed[u as usize].y - closed[l as usize].y;
            assert!(gap_open > 0.0, "the neutral eye is open");
            assert!(
                gap.abs() < 0.1 * fapu.IRISD0,
                "lid margins {u}/{l} still {gap} mm apart"
            );
        }
    }
    // The upper margin over the pupil came down by about half the iris.
    let v = rig.head.feature_points[&"3.1".parse().unwrap()].vertex.unwrap() as usize;
    let drop = open[v].y - closed[v].y;
    assert!((drop - 0.5 * fapu.IRISD0).abs() < 0.1 * fapu.IRISD0, "{drop}");
}
