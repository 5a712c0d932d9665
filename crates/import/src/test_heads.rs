//! Test heads built from the default head, for the importer's own measurements (tests, `hypoface bench import`):
//! a variant of the default head (other parameters), re-meshed by vertex clustering so that no loop, index or vertex
//! of the generated mesh survives, turned, rescaled and moved, optionally with separate eyes and a simple body under
//! it, written as OBJ; with the true feature points in the file's coordinates.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use glam::{Mat4, Quat, Vec3};
use hypoface_core::{FeaturePointId, PartLabel};
use hypoface_head_gen::{HeadParams, generate_with_levels};

use crate::{ImportError, Units};

/// How to build a test head.
#[derive(Clone, Debug)]
pub struct VariantSpec {
    /// `NAME=MM` settings of [`HeadParams`].
    pub settings: Vec<String>,
    /// The clustering cell (mm): about the new mesh's edge length.
    pub cell_mm: f32,
    /// The unit the file is written in.
    pub units: Units,
    /// Turn applied to the head (about its origin, between the pupils).
    pub turn: Quat,
    /// Offset after the turn (file units).
    pub offset: Vec3,
    /// Separate eye meshes (named from the viewer's side, as files in the wild often are).
    pub eyes: bool,
    /// A simple body under the head (torso, arms, legs; about `body_vertices` vertices).
    pub body_vertices: usize,
    /// Catmull–Clark levels of the generated head before re-meshing (2 is the default head's; 3 for a denser
    /// source when `cell_mm` is small).
    pub levels: usize,
    /// A mask's mouth: the jaw opened by this much (FAP 3, `open_jaw`, in MNS/1024) and the opening between the
    /// lips filled flat, as a scan or a face mask fills it; the truth is the posed head's. `None`: as generated.
    pub filled_mouth_open_jaw: Option<f32>,
    /// A mask's eyes: the skin behind the front-most surface (eyeballs included) in each eye's window removed and
    /// the opening's rim fanned to a point on the eyeball's front, as a scan sees an eye (no hole, no eyeball).
    pub filled_eyes: bool,
}

/// A test head: OBJ text, the true feature points (file coordinates) and ENS0 (file units).
#[derive(Clone, Debug)]
pub struct VariantHead {
    /// The OBJ file's text.
    pub obj: String,
    /// Every feature point of the generated head, in the file's coordinates.
    pub truth: BTreeMap<FeaturePointId, Vec3>,
    /// ENS0 in file units.
    pub ens0: f32,
    /// Vertices written.
    pub vertices: usize,
}

/// Builds a test head.
pub fn variant_head(spec: &VariantSpec) -> Result<VariantHead, ImportError> {
    let params = HeadParams::default().with_settings(&spec.settings)?;
    let head = generate_with_levels(&params, spec.levels)?;
    // Posed (a mask's open mouth) or as generated; the feature points on vertices move with them.
    let (positions, fill) = match spec.filled_mouth_open_jaw {
        Some(open_jaw) => {
            let mut frame = fap_codec::FapFrame::new();
            frame.set(fap_codec::FapId::OPEN_JAW, open_jaw)?;
            (hypoface_head_gen::HeadRig::new(head.clone())?.deform(&frame)?, true)
        }
        None => (head.mesh.positions.clone(), false),
    };
    let posed = |p: &hypoface_head_gen::FeaturePoint| p.vertex.and_then(|v| positions.get(v as usize)).copied();
    let mm = spec.units.mm();
    let to_file =
        Mat4::from_translation(spec.offset) * Mat4::from_quat(spec.turn) * Mat4::from_scale(Vec3::splat(1.0 / mm));
    let tris = head.mesh.all_triangles();
    let mut text = format!("# hypoface test head: {:?}\n", spec.settings);
    let mut base = 1usize;
    let mut groups: Vec<(&str, Vec<PartLabel>)> = vec![(
        "body",
        vec![
            PartLabel::Skin,
            PartLabel::UpperLip,
            PartLabel::LowerLip,
            PartLabel::UpperEyelid,
            PartLabel::LowerEyelid,
        ],
    )];
    if spec.eyes {
        groups.push(("Eye_R_viewer", vec![PartLabel::LeftEye]));
        groups.push(("Eye_L_viewer", vec![PartLabel::RightEye]));
    }
    for (k, (name, labels)) in groups.iter().enumerate() {
        let mut keep: Vec<[u32; 3]> = tris
            .iter()
            .copied()
            .filter(|t| t.iter().all(|&i| labels.contains(&head.mesh.parts[i as usize])))
            .collect();
        let mut pos = positions.clone();
        if fill && k == 0 {
            fill_mouth(&head, &mut pos, &mut keep, &posed);
        }
        if spec.filled_eyes && k == 0 {
            let eyeballs: Vec<[u32; 3]> = tris
                .iter()
                .copied()
                .filter(|t| {
                    t.iter()
                        .all(|&i| matches!(head.mesh.parts[i as usize], PartLabel::LeftEye | PartLabel::RightEye))
                })
                .collect();
            fill_eyes(&head, &mut pos, &mut keep, &eyeballs, &posed);
        }
        let (pos, faces) = cluster(&pos, &keep, spec.cell_mm);
        base += write_group(&mut text, name, &pos, &faces, &to_file, base);
    }
    if spec.body_vertices > 0 {
        let neck_y = head.mesh.positions.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
        let (pos, faces) = simple_body(neck_y, spec.body_vertices);
        base += write_group(&mut text, "torso_and_limbs", &pos, &faces, &to_file, base);
    }
    let mut truth: BTreeMap<FeaturePointId, Vec3> = head
        .feature_points
        .iter()
        .map(|(k, p)| (*k, to_file.transform_point3(posed(p).unwrap_or(p.position))))
        .collect();
    for (id, p) in points_between_vertices(&head, &positions) {
        truth.insert(id, to_file.transform_point3(p));
    }
    let fp = |n: &str| -> Vec3 {
        n.parse::<FeaturePointId>()
            .ok()
            .and_then(|id| head.feature_points.get(&id))
            .map_or(Vec3::ZERO, |p| p.position)
    };
    let ens0 = ((fp("3.5") + fp("3.6")) * 0.5 - fp("9.15")).y.abs() / mm;
    Ok(VariantHead {
        obj: text,
        truth,
        ens0,
        vertices: base - 1,
    })
}

/// The points ISO/IEC 14496-2 defines that lie between the generated head's vertices (its own are the nearest or
/// highest loop vertex): the lip contours' midpoints and the Cupid's bow's peaks, where `positions` put the loops.
/// The truth of every generated test head has these in place of the generator's.
pub fn points_between_vertices(head: &hypoface_head_gen::Head, positions: &[Vec3]) -> Vec<(FeaturePointId, Vec3)> {
    let mut out = contour_midpoints(head, positions);
    out.extend(cupids_bow(head, positions));
    out
}

/// The lip contours' midpoints as ISO/IEC 14496-2 defines them (2.6 the midpoint of 2.2 and 2.4 on the inner upper
/// lip, 8.5 of 8.1 and 8.3 on the outer upper lip, and so on): on each side of the generated contour (the mouth's
/// loop 0, the lip line, and loop 1, the vermilion border, where `positions` put them), the point halfway in width
/// between its middle and its corner, between the two loop vertices on either side of it. The generator's own
/// points are the loop vertex nearest that width (`features.rs`): on its coarse loop that lies 0.43 of the way on
/// the default mouth and jumps to 0.51 on mouths 54 mm wide or wider, off the standard's point by as much as a
/// landmarker may miss it (0.03–0.04 ENS0), so the truth is the standard's.
fn contour_midpoints(head: &hypoface_head_gen::Head, positions: &[Vec3]) -> Vec<(FeaturePointId, Vec3)> {
    let loops = &head.skin.mouth;
    let m = loops.len();
    let mut out = Vec::new();
    if m < 8 || loops.rings.len() < 2 {
        return out;
    }
    let (q, h) = (m / 4, m / 2);
    for (j, names) in [(0, ["2.6", "2.7", "2.8", "2.9"]), (1, ["8.5", "8.6", "8.7", "8.8"])] {
        let at = |k: usize| positions.get(loops.rings[j][k % m] as usize).copied();
        // Each side from its middle to its corner: the upper left (q → h), upper right (q → 0), lower left
        // (m − q → h), lower right (m − q → m).
        let sides: [(&str, Vec<usize>); 4] = [
            (names[0], (q..=h).collect()),
            (names[1], (0..=q).rev().collect()),
            (names[2], (h..=m - q).rev().collect()),
            (names[3], (m - q..=m).collect()),
        ];
        for (name, side) in sides {
            let chain: Option<Vec<Vec3>> = side.iter().map(|&k| at(k)).collect();
            let Some(chain) = chain.filter(|c| c.len() >= 2) else {
                continue;
            };
            let (middle, corner) = (chain[0], chain[chain.len() - 1]);
            let x = (middle.x + corner.x) * 0.5;
            let found = chain.windows(2).find_map(|w| {
                let (a, b) = (w[0].x - x, w[1].x - x);
                (a * b <= 0.0 && a != b).then(|| w[0] + (w[1] - w[0]) * (a / (a - b)))
            });
            if let (Some(p), Ok(id)) = (found, name.parse::<FeaturePointId>()) {
                out.push((id, p));
            }
        }
    }
    out
}

/// The Cupid's bow's peaks (8.10 on the left, 8.9 on the right: ISO/IEC 14496-2's upper lip peaks) on the
/// generated vermilion border (the mouth's loop 1, where `positions` put it): on each upper side, the curve through
/// the highest loop vertex and its two neighbours (quadratic in x, for height and depth) at its own highest point.
/// The generator's own points are the highest vertex (`features.rs`): on a wide mouth its loop's vertices lie
/// 3.9 mm apart there and the two beside the smooth peak (at 0.21 of the half-width) nearly tie, so which one is
/// higher flips with a head's proportions — a truth quantized at the loop's spacing. The template's points are
/// these too (`data/template-feature-points.tsv`).
pub fn cupids_bow(head: &hypoface_head_gen::Head, positions: &[Vec3]) -> Vec<(FeaturePointId, Vec3)> {
    let loops = &head.skin.mouth;
    let m = loops.len();
    let mut out = Vec::new();
    if m < 8 || loops.rings.len() < 2 {
        return out;
    }
    let (q, h) = (m / 4, m / 2);
    let at = |k: usize| positions.get(loops.rings[1][k % m] as usize).copied();
    // Each upper side from the middle to (not including) the corner: the left (q → h) and the right (q → 0).
    for (name, side) in [("8.10", (q..h).collect::<Vec<_>>()), ("8.9", (1..=q).rev().collect())] {
        let chain: Option<Vec<Vec3>> = side.iter().map(|&k| at(k)).collect();
        let Some(chain) = chain.filter(|c| c.len() >= 3) else {
            continue;
        };
        let top = (1..chain.len() - 1)
            .max_by(|&a, &b| chain[a].y.total_cmp(&chain[b].y))
            .unwrap_or(1);
        let (a, b, c) = (chain[top - 1], chain[top], chain[top + 1]);
        if let (Some(p), Ok(id)) = (quadratic_peak(a, b, c), name.parse::<FeaturePointId>()) {
            out.push((id, p));
        }
    }
    out
}

/// The highest point of the curve through `a`, `b`, `c` (y and z quadratic in x), `b` the highest of the three:
/// between `a` and `c`; `None` where two share an x.
fn quadratic_peak(a: Vec3, b: Vec3, c: Vec3) -> Option<Vec3> {
    let (xa, xb, xc) = (a.x, b.x, c.x);
    if (xa - xb).abs() < 1e-6 || (xb - xc).abs() < 1e-6 || (xa - xc).abs() < 1e-6 {
        return None;
    }
    // Lagrange's basis at x.
    let basis = |x: f32| {
        [
            (x - xb) * (x - xc) / ((xa - xb) * (xa - xc)),
            (x - xa) * (x - xc) / ((xb - xa) * (xb - xc)),
            (x - xa) * (x - xb) / ((xc - xa) * (xc - xb)),
        ]
    };
    // y = α x² + β x + γ: its top at −β / 2α (α < 0 where b is the highest).
    let alpha = a.y / ((xa - xb) * (xa - xc)) + b.y / ((xb - xa) * (xb - xc)) + c.y / ((xc - xa) * (xc - xb));
    let beta = -(a.y * (xb + xc) / ((xa - xb) * (xa - xc))
        + b.y * (xa + xc) / ((xb - xa) * (xb - xc))
        + c.y * (xa + xb) / ((xc - xa) * (xc - xb)));
    let x = if alpha < 0.0 { -beta / (2.0 * alpha) } else { xb };
    let x = x.clamp(xa.min(xc), xa.max(xc));
    let w = basis(x);
    Some(Vec3::new(
        x,
        w[0] * a.y + w[1] * b.y + w[2] * c.y,
        w[0] * a.z + w[1] * b.z + w[2] * c.z,
    ))
}

/// A feature point of the generated head where the pose put it.
fn posed_point(
    head: &hypoface_head_gen::Head,
    posed: &dyn Fn(&hypoface_head_gen::FeaturePoint) -> Option<Vec3>,
    name: &str,
) -> Option<Vec3> {
    name.parse::<FeaturePointId>()
        .ok()
        .and_then(|id| head.feature_points.get(&id))
        .and_then(posed)
}

/// Fills the skin's opening between the lips (the mouth's) as a scanner sees it: flat, fanned about its rim's centre.
fn fill_mouth(
    head: &hypoface_head_gen::Head,
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    posed: &dyn Fn(&hypoface_head_gen::FeaturePoint) -> Option<Vec3>,
) {
    let at = |n: &str| posed_point(head, posed, n);
    let (Some(upper), Some(lower), Some(left), Some(right)) = (at("2.2"), at("2.3"), at("2.4"), at("2.5")) else {
        return;
    };
    let half_width = (left.x - right.x).abs() * 0.5 + 3.0;
    let mid = (upper + lower) * 0.5;
    let window = ((mid.x - half_width, lower.y - 8.0), (mid.x + half_width, upper.y + 8.0));
    fill_window(positions, triangles, &[], window, mid.z - 15.0, false);
}

/// Fills each eye's opening as a scanner sees it: what the eyeball hides goes, and the rim is fanned to a point on
/// the eyeball's front (a cone, bulging as an eye does).
fn fill_eyes(
    head: &hypoface_head_gen::Head,
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    eyeballs: &[[u32; 3]],
    posed: &dyn Fn(&hypoface_head_gen::FeaturePoint) -> Option<Vec3>,
) {
    let at = |n: &str| posed_point(head, posed, n);
    for [outer, inner, upper, lower] in [["3.7", "3.11", "3.1", "3.3"], ["3.12", "3.8", "3.2", "3.4"]] {
        let (Some(o), Some(i), Some(u), Some(l)) = (at(outer), at(inner), at(upper), at(lower)) else {
            continue;
        };
        let window = ((o.x.min(i.x) - 3.0, l.y - 5.0), (o.x.max(i.x) + 3.0, u.y + 5.0));
        fill_window(positions, triangles, eyeballs, window, o.z.min(i.z) - 15.0, true);
    }
}

/// Removes what lies more than 1 mm behind the front-most surface (of `triangles` and `occluders`) in a window
/// ((x, y) low and high corners; a scanner sees only the front) and fans the boundary edges left in it (in front of
/// `behind_z`) to their centre, or to the front-most surface there (`bulge`).
fn fill_window(
    positions: &mut Vec<Vec3>,
    triangles: &mut Vec<[u32; 3]>,
    occluders: &[[u32; 3]],
    (lo, hi): ((f32, f32), (f32, f32)),
    behind_z: f32,
    bulge: bool,
) {
    let identity = crate::similarity::Similarity::IDENTITY;
    let seen: Vec<[u32; 3]> = triangles.iter().chain(occluders).copied().collect();
    let front = crate::depth_map::DepthMap::new(positions, &seen, &identity, lo, hi, 0.25);
    let inside = |p: Vec3| p.x > lo.0 && p.x < hi.0 && p.y > lo.1 && p.y < hi.1;
    let hidden = |v: u32| {
        let p = positions[v as usize];
        inside(p) && front.depth_at(p.x, p.y).is_some_and(|z| p.z < z - 1.0)
    };
    triangles.retain(|t| !t.iter().any(|&v| hidden(v)));
    // The opening's rim: the boundary edges in the window (in their triangles' direction), fanned to its centre.
    let rim_point = |v: u32| {
        let p = positions[v as usize];
        inside(p) && p.z > behind_z
    };
    let rim: Vec<(u32, u32)> = crate::loops::boundary_edges(triangles)
        .into_iter()
        .filter(|(a, b)| rim_point(*a) && rim_point(*b))
        .collect();
    if rim.is_empty() {
        return;
    }
    let mut centre = rim.iter().map(|(a, _)| positions[*a as usize]).sum::<Vec3>() / rim.len() as f32;
    if bulge && let Some(z) = front.depth_at(centre.x, centre.y) {
        centre.z = centre.z.max(z);
    }
    let c = positions.len() as u32;
    positions.push(centre);
    // Against the rim's direction, so that the fill faces as the skin does.
    triangles.extend(rim.iter().map(|(a, b)| [*b, *a, c]));
}

fn write_group(text: &mut String, name: &str, pos: &[Vec3], faces: &[[u32; 3]], to_file: &Mat4, base: usize) -> usize {
    let _ = writeln!(text, "g {name}");
    for p in pos {
        let q = to_file.transform_point3(*p);
        let _ = writeln!(text, "v {:.6} {:.6} {:.6}", q.x, q.y, q.z);
    }
    for f in faces {
        let _ = writeln!(
            text,
            "f {} {} {}",
            f[0] as usize + base,
            f[1] as usize + base,
            f[2] as usize + base
        );
    }
    pos.len()
}

/// A torso (an elliptic tube from the neck down), two arms hanging at its sides and two legs (mm, MPEG-4 axes).
fn simple_body(neck_y: f32, vertices: usize) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut pos = Vec::new();
    let mut faces = Vec::new();
    // Tubes: (centre top, centre bottom, radius x, radius z, share of the vertices).
    let top = neck_y - 10.0;
    let tubes = [
        (
            Vec3::new(0.0, top, 0.0),
            Vec3::new(0.0, top - 650.0, 0.0),
            170.0,
            110.0,
            0.4,
        ),
        (
            Vec3::new(215.0, top - 40.0, 0.0),
            Vec3::new(235.0, top - 700.0, 0.0),
            45.0,
            45.0,
            0.1,
        ),
        (
            Vec3::new(-215.0, top - 40.0, 0.0),
            Vec3::new(-235.0, top - 700.0, 0.0),
            45.0,
            45.0,
            0.1,
        ),
        (
            Vec3::new(90.0, top - 650.0, 0.0),
            Vec3::new(100.0, top - 1500.0, 0.0),
            70.0,
            70.0,
            0.2,
        ),
        (
            Vec3::new(-90.0, top - 650.0, 0.0),
            Vec3::new(-100.0, top - 1500.0, 0.0),
            70.0,
            70.0,
            0.2,
        ),
    ];
    for (a, b, rx, rz, share) in tubes {
        let n = (vertices as f32 * share) as usize;
        let around = ((n as f32).sqrt() * 0.8).max(8.0) as usize;
        let rows = (n / around).max(2);
        let first = pos.len() as u32;
        for r in 0..rows {
            let t = r as f32 / (rows - 1) as f32;
            let c = a + (b - a) * t;
            for k in 0..around {
                let ang = std::f32::consts::TAU * k as f32 / around as f32;
                pos.push(c + Vec3::new(rx * ang.cos(), 0.0, rz * ang.sin()));
            }
        }
        for r in 0..rows as u32 - 1 {
            for k in 0..around as u32 {
                let i = first + r * around as u32 + k;
                let j = first + r * around as u32 + (k + 1) % around as u32;
                faces.push([i, j, j + around as u32]);
                faces.push([i, j + around as u32, i + around as u32]);
            }
        }
    }
    (pos, faces)
}

/// Vertex clustering: vertices in one grid cell become their mean; triangles that collapse are dropped.
fn cluster(positions: &[Vec3], triangles: &[[u32; 3]], cell: f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut cells: BTreeMap<(i32, i32, i32), u32> = BTreeMap::new();
    let mut sums: Vec<(Vec3, f32)> = Vec::new();
    let mut map = BTreeMap::new();
    for t in triangles {
        for &i in t {
            map.entry(i).or_insert_with(|| {
                let p = positions[i as usize];
                // An offset grid, so that cells do not line up with the head's symmetry plane.
                let k = (
                    (p.x / cell + 0.37).floor() as i32,
                    (p.y / cell + 0.11).floor() as i32,
                    (p.z / cell + 0.73).floor() as i32,
                );
                let c = *cells.entry(k).or_insert_with(|| {
                    sums.push((Vec3::ZERO, 0.0));
                    (sums.len() - 1) as u32
                });
                sums[c as usize].0 += p;
                sums[c as usize].1 += 1.0;
                c
            });
        }
    }
    let pos = sums.iter().map(|(s, n)| *s / *n).collect();
    let faces = triangles
        .iter()
        .map(|t| t.map(|i| map[&i]))
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[0] != t[2])
        .collect();
    (pos, faces)
}

/// A morph target for [`scene_glb`]: its name and each vertex's offset as a function of its position (file units).
pub type MorphFn<'a> = (&'a str, &'a dyn Fn(Vec3) -> Vec3);

/// A scene as a glTF binary: one node and mesh per scene mesh, float positions, float vertex colours (`COLOR_0`)
/// where a mesh has one per vertex, `u32` indices, and on every mesh the morph targets `morphs` (named in
/// `extras.targetNames`). For tests of the glTF path with blend shapes and colours.
pub fn scene_glb(scene: &crate::Scene, morphs: &[MorphFn<'_>]) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    let (mut views, mut accessors, mut meshes, mut nodes) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut vec3s = |bin: &mut Vec<u8>, data: &[Vec3]| {
        let start = bin.len();
        let lo = data.iter().fold(Vec3::splat(f32::INFINITY), |a, p| a.min(*p));
        let hi = data.iter().fold(Vec3::splat(f32::NEG_INFINITY), |a, p| a.max(*p));
        for p in data {
            for c in p.to_array() {
                bin.extend_from_slice(&c.to_le_bytes());
            }
        }
        views.push(serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": bin.len() - start}));
        accessors.push(serde_json::json!({
            "bufferView": views.len() - 1, "componentType": 5126, "count": data.len(), "type": "VEC3",
            "min": lo.to_array(), "max": hi.to_array()
        }));
        accessors.len() - 1
    };
    let mut index_views = Vec::new();
    for (i, m) in scene.meshes.iter().enumerate() {
        let position = vec3s(&mut bin, &m.positions);
        let colour = (m.vertex_colors.len() == m.positions.len() && !m.positions.is_empty()).then(|| {
            let c: Vec<Vec3> = m.vertex_colors.iter().map(|c| Vec3::from_array(*c)).collect();
            vec3s(&mut bin, &c)
        });
        let targets: Vec<usize> = morphs
            .iter()
            .map(|(_, f)| {
                let d: Vec<Vec3> = m.positions.iter().map(|p| f(*p)).collect();
                vec3s(&mut bin, &d)
            })
            .collect();
        let start = bin.len();
        for t in &m.triangles {
            for v in t {
                bin.extend_from_slice(&v.to_le_bytes());
            }
        }
        index_views.push((start, bin.len() - start, m.triangles.len() * 3));
        let mut prim = serde_json::json!({"attributes": {"POSITION": position}, "indices": usize::MAX});
        if let Some(c) = colour {
            prim["attributes"]["COLOR_0"] = c.into();
        }
        if !targets.is_empty() {
            prim["targets"] = targets.iter().map(|t| serde_json::json!({"POSITION": t})).collect();
        }
        let mut mesh = serde_json::json!({"name": m.name, "primitives": [prim]});
        if !morphs.is_empty() {
            mesh["extras"] = serde_json::json!({"targetNames": morphs.iter().map(|m| m.0).collect::<Vec<_>>()});
        }
        meshes.push(mesh);
        nodes.push(serde_json::json!({"name": m.name, "mesh": i}));
    }
    for (mesh, (start, len, count)) in meshes.iter_mut().zip(index_views) {
        views.push(serde_json::json!({"buffer": 0, "byteOffset": start, "byteLength": len}));
        accessors.push(serde_json::json!({
            "bufferView": views.len() - 1, "componentType": 5125, "count": count, "type": "SCALAR"
        }));
        mesh["primitives"][0]["indices"] = (accessors.len() - 1).into();
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": "hypoface test heads"},
        "scene": 0,
        "scenes": [{"nodes": (0..nodes.len()).collect::<Vec<_>>()}],
        "nodes": nodes,
        "meshes": meshes,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    glb_bytes(&serde_json::to_vec(&json).unwrap_or_default(), &bin)
}

/// A GLB container around a JSON chunk and a binary chunk (none when `bin` is empty), for tests that write glTF.
pub fn glb_bytes(json: &[u8], bin: &[u8]) -> Vec<u8> {
    crate::gltf::glb_container(json, bin)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    #[test]
    fn a_quadratic_peak_is_the_top_of_the_curve_through_three_points() {
        // y = 5 − (x − 1.3)², z = 2 + 0.5·x (a straight line is its own quadratic).
        let at = |x: f32| Vec3::new(x, 5.0 - (x - 1.3) * (x - 1.3), 2.0 + 0.5 * x);
        let p = quadratic_peak(at(0.0), at(1.0), at(2.0)).unwrap();
        assert!((p - Vec3::new(1.3, 5.0, 2.65)).length() < 1e-4, "{p}");
        // In either order along the loop.
        let q = quadratic_peak(at(2.0), at(1.0), at(0.0)).unwrap();
        assert!((q - p).length() < 1e-4, "{q}");
        // A top past the outer points is held between them.
        let far = |x: f32| Vec3::new(x, -(x - 9.0) * (x - 9.0), 0.0);
        assert_eq!(quadratic_peak(far(0.0), far(1.0), far(2.0)).unwrap().x, 2.0);
        assert!(quadratic_peak(at(1.0), at(1.0), at(2.0)).is_none());
    }

    #[test]
    fn the_cupids_bow_peaks_lie_between_the_loops_vertices_and_mirror() {
        let head = hypoface_head_gen::generate(&HeadParams::default()).unwrap();
        let bow: BTreeMap<FeaturePointId, Vec3> = cupids_bow(&head, &head.mesh.positions).into_iter().collect();
        let (l, r) = (bow[&"8.10".parse().unwrap()], bow[&"8.9".parse().unwrap()]);
        assert!(
            (l.x + r.x).abs() < 1e-3 && (l.y - r.y).abs() < 1e-3 && (l.z - r.z).abs() < 1e-3,
            "{l} {r}"
        );
        // At or above the generator's highest vertex, within a loop spacing of it.
        let vertex = head.feature_points[&"8.10".parse().unwrap()].position;
        assert!(l.y >= vertex.y - 1e-4 && (l - vertex).length() < 4.0, "{l} {vertex}");
        assert!(l.x > 0.0, "{l}");
    }
}
