//! The whole import: read the file, place the template, fit it, read the feature points off the fit, label the
//! parts and express everything in the MPEG-4 frame.

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Instant;

use glam::{Mat4, Vec3};
use hypoface_core::{FeaturePointId, JAW_GROUP, LEFT_EYE_GROUP, PartLabel, RIGHT_EYE_GROUP, SKULL_GROUP, STATIC_GROUP};
use rayon::prelude::*;
use serde::Serialize;

use crate::ImportError;
use crate::fit::{LANDMARK_STAGES, Landmark, fit_net, fit_net_from};
use crate::landmarks::{self, Openings};
use crate::mouth::{VertexArrays, cut_mouth};
use crate::orient::place;
use crate::parts::added_parts;
use crate::scene::Scene;
use crate::spatial::TriangleGrid;
use crate::template::{Template, deformed};

/// The length unit a file was written in, guessed from the head's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Units {
    /// Metres.
    M,
    /// Decimetres.
    Dm,
    /// Centimetres.
    Cm,
    /// Millimetres.
    Mm,
}

impl Units {
    /// Millimetres per file unit.
    pub fn mm(self) -> f32 {
        match self {
            Units::M => 1000.0,
            Units::Dm => 100.0,
            Units::Cm => 10.0,
            Units::Mm => 1.0,
        }
    }
}

/// What a mesh of the file is to the face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum MeshRole {
    /// Facial skin (follows the net).
    Skin,
    /// The face's left eyeball (+x).
    LeftEye,
    /// The face's right eyeball.
    RightEye,
    /// Anything else (hair, clothes, lashes, helpers): follows the net where it is near the face, else stays.
    Other,
    /// Both eyeballs in one mesh.
    Eyes,
    /// Teeth, tongue or a mouth bag behind the lips.
    Mouth,
    /// Parts the import added from the default head.
    Added,
}

/// The state of the mouth in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mouth {
    /// The lips were apart (a slit): nothing to do.
    Open,
    /// The lips were joined (filled or welded) and were cut apart along the inner lip line.
    Cut,
}

/// One mesh of the file as the import saw it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeshInfo {
    /// Its name in the file (made unique).
    pub name: String,
    /// Vertices.
    pub vertices: usize,
    /// Triangles.
    pub triangles: usize,
    /// What it is to the face.
    pub role: MeshRole,
}

/// A head read from a file, with its feature points found: everything `Face::import` binds, in the MPEG-4 frame
/// (x the face's own left, y up, z out of the face; millimetres; origin between the pupils).
#[derive(Clone, Debug)]
pub struct ImportedHead {
    /// The file.
    pub file: String,
    /// Its meshes.
    pub meshes: Vec<MeshInfo>,
    /// The unit the file was written in.
    pub units: Units,
    /// File coordinates → MPEG-4 frame (millimetres).
    pub to_mpeg4: Mat4,
    /// Every feature point the net needs, MPEG-4 frame; the ones in `missing` are estimates from the fit.
    pub feature_points: BTreeMap<FeaturePointId, Vec3>,
    /// Each point's confidence, 0 to 1: the share of points of its kind (the same FDP, placed by the same cues or by
    /// the fit alone, as close to the mesh: `fit_gap_ens0`) that lay within
    /// [`CONFIDENCE_WITHIN_ENS0`](crate::CONFIDENCE_WITHIN_ENS0) of their truth on the calibration heads;
    /// [`UNMEASURED_CONFIDENCE`](crate::UNMEASURED_CONFIDENCE) where no calibration head gives the point a true place,
    /// 0 for a point with no mesh near it (in `missing`), 1 for a point given or edited.
    pub confidence: BTreeMap<FeaturePointId, f32>,
    /// What in the mesh placed each point, where something did ("mouth slit", "eye opening", "midline profile",
    /// "chin edge", "fold pit", "fill rim", "eyeball", "filled eye pit", "filled eye margin", "fissure groove", "welded opening",
    /// "contour midpoint" (a lip contour's midpoint put halfway in width between its middle and its corner where no
    /// slit or fill rim placed it);
    /// "given" by `--points`, "edited" in the window); the others were placed by fitting the template's surface alone.
    pub cues: BTreeMap<FeaturePointId, Vec<String>>,
    /// How far each found point's place on the fitted template lay from the mesh before it was put on it (ENS0): a
    /// fit that lies on the mesh there is surer of it. One of the confidence's inputs; a fresh import's only (not
    /// saved in `head.json`: empty when read back).
    pub fit_gap_ens0: BTreeMap<FeaturePointId, f32>,
    /// The points as found on the file's mesh (MPEG-4 frame), before closing lips that are apart at rest.
    pub found_points: BTreeMap<FeaturePointId, Vec3>,
    /// Points the mesh does not have (no surface there): they come from the template's fit alone.
    pub missing: Vec<FeaturePointId>,
    /// All meshes merged, MPEG-4 frame.
    pub positions: Vec<Vec3>,
    /// Triangles of the merged mesh.
    pub triangles: Vec<[u32; 3]>,
    /// Which mesh each merged vertex came from (index into `meshes`).
    pub mesh_of_vertex: Vec<u32>,
    /// Part labels per merged vertex.
    pub parts: Vec<PartLabel>,
    /// Rigid groups per merged vertex.
    pub rigid_groups: Vec<u32>,
    /// Display colour per merged vertex (linear RGB).
    pub colors: Vec<[f32; 3]>,
    /// Whether the lips were apart in the file (`Open`) or had to be cut apart (`Cut`).
    pub mouth: Mouth,
    /// Parts taken from the default head because the file has none ("mouth cavity", "teeth", "eyes" …).
    pub added: Vec<String>,
    /// The file's morph targets (blend shapes), carried over: name and one offset per merged vertex (MPEG-4 frame,
    /// millimetres; zero on added parts). Saved in `head.glb` as morph targets again.
    pub morph_targets: Vec<(String, Vec<Vec3>)>,
    /// Meshes of the file that are not part of the head: separate objects beside it in the scene.
    pub left_out: Vec<String>,
    /// What became of the meshes' base-colour textures ("skin: 1024×1024 PNG base-colour texture, baked into the
    /// vertex colours", or why one is not drawn).
    pub textures: Vec<String>,
    /// Points moved by hand ([`ImportedHead::set_point`]): the user's, not the import's.
    pub edited: Vec<FeaturePointId>,
    /// How well the template's face lies on the mesh after the fit: median distance, millimetres.
    pub fit_median_mm: f32,
    /// How long the import took, milliseconds.
    pub import_ms: f64,
}

impl ImportedHead {
    /// Whether the template lies on this mesh as closely as it did on the heads its confidences were measured on
    /// ([`CALIBRATED_FIT_MM`](crate::CALIBRATED_FIT_MM)); where it does not, they are likely too high.
    pub fn confidence_calibrated(&self) -> bool {
        self.fit_median_mm <= crate::CALIBRATED_FIT_MM
    }

    /// The found points worth checking by hand: confidence under
    /// [`CHECK_BELOW_CONFIDENCE`](crate::CHECK_BELOW_CONFIDENCE), neither missing nor edited, least sure first.
    pub fn points_to_check(&self) -> Vec<(FeaturePointId, f32)> {
        let mut doubtful: Vec<(FeaturePointId, f32)> = self
            .confidence
            .iter()
            .filter(|(id, c)| {
                **c < crate::CHECK_BELOW_CONFIDENCE && !self.missing.contains(id) && !self.edited.contains(id)
            })
            .map(|(id, c)| (*id, *c))
            .collect();
        doubtful.sort_by(|a, b| a.1.total_cmp(&b.1));
        doubtful
    }

    /// The feature points in the input file's own coordinates (glTF scene space, OBJ as written).
    /// The points as found on the mesh, before the lips were closed at rest (where they were apart).
    pub fn feature_points_in_file(&self) -> BTreeMap<FeaturePointId, Vec3> {
        let back = self.to_mpeg4.inverse();
        self.found_points
            .iter()
            .map(|(k, p)| (*k, back.transform_point3(*p)))
            .collect()
    }
}

/// A face's nose, measured from the inner eye corners, is at least this part as deep as the template's once fitted
/// (a cube's or a sphere's fit flattens it: 67 % on a cube; MediaPipe's canonical face gives 123 %).
const NOSE_RATIO_MIN: f32 = 0.8;
/// The fit may move the template's feature vertices this far (90th percentile, ENS0) on a face (a cube takes 0.19;
/// MediaPipe's face 0.12, variants of the default head 0.02).
const BEND_MAX: f32 = 0.16;

/// Options of [`import_head`].
#[derive(Clone, Debug, Default)]
pub struct ImportOptions {
    /// Points given by the user (file coordinates), replacing what the import finds.
    pub points: BTreeMap<FeaturePointId, Vec3>,
    /// Import only what sits under this node, object, group or mesh name (`--node NAME`): picks one of several heads
    /// in a scene ([`ImportError::SeveralHeads`] lists them).
    pub node: Option<String>,
}

/// Reads `path` and finds its head ([`import_scene`] on the file's scene).
pub fn import_head(path: &Path, options: &ImportOptions) -> Result<ImportedHead, ImportError> {
    let start = Instant::now();
    let scene = Scene::read(path)?;
    let mut head = import_scene(&scene, options)?;
    head.import_ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(head)
}

/// Finds the head in a scene that is already read.
///
/// A scene of several separate objects (meshes whose bounds do not touch, or pieces of one mesh that do not: such a
/// mesh is split into `NAME#1`, `NAME#2`, …, largest first) has each object big enough to be a head tried on its
/// own: one face among them is the head, and the other objects are left out (listed in [`ImportedHead::left_out`]);
/// two or more faces are [`ImportError::SeveralHeads`], and [`ImportOptions::node`] picks one.
pub fn import_scene(scene: &Scene, options: &ImportOptions) -> Result<ImportedHead, ImportError> {
    // A mesh that holds several objects apart (two heads merged into one) is split into one mesh per object first.
    let split = crate::objects::split_apart(scene);
    let scene = split.as_ref().unwrap_or(scene);
    let picked;
    let scene = match &options.node {
        Some(name) => {
            let keep = scene.meshes_named(name);
            if keep.is_empty() {
                let mut names = scene.node_names();
                names.truncate(40);
                return Err(ImportError::NoSuchNode {
                    file: scene.file.clone(),
                    node: name.clone(),
                    names,
                });
            }
            picked = scene.subset(&keep);
            &picked
        }
        None => scene,
    };
    let objects = crate::objects::separate_objects(scene);
    if objects.len() <= 1 {
        return import_one(scene, options);
    }
    let mut heads = Vec::new();
    let mut refusal = None;
    for object in &objects {
        match import_one(&scene.subset(object), options) {
            Ok(head) => heads.push((object, head)),
            Err(e @ ImportError::NotAHead { .. }) => refusal = Some(e),
            Err(e) => return Err(e),
        }
    }
    // Each head by the outermost node (object, group) that holds all of its meshes and no other head's, else by its
    // meshes' names.
    let prefix = |object: &[usize]| -> Vec<String> {
        let mut p = scene.meshes[object[0]].path.clone();
        for &i in object {
            let q = &scene.meshes[i].path;
            let common = p.iter().zip(q).take_while(|(a, b)| a == b).count();
            p.truncate(common);
        }
        p
    };
    let prefixes: Vec<Vec<String>> = heads.iter().map(|(o, _)| prefix(o)).collect();
    let label = |k: usize, object: &[usize]| {
        let own = prefixes[k]
            .iter()
            .find(|name| prefixes.iter().enumerate().all(|(j, p)| j == k || !p.contains(name)));
        match own {
            Some(name) => name.clone(),
            None => {
                let mut n: Vec<&str> = object.iter().map(|&i| scene.meshes[i].name.as_str()).collect();
                n.truncate(6);
                format!("meshes {}", n.join(", "))
            }
        }
    };
    match heads.len() {
        0 => Err(refusal.unwrap_or_else(|| ImportError::NotAHead {
            file: scene.file.clone(),
            message: "no face found in any of the scene's objects".into(),
        })),
        1 => {
            let (object, mut head) = heads.remove(0);
            head.left_out = (0..scene.meshes.len())
                .filter(|i| !object.contains(i))
                .map(|i| scene.meshes[i].name.clone())
                .collect();
            Ok(head)
        }
        count => Err(ImportError::SeveralHeads {
            file: scene.file.clone(),
            count,
            candidates: heads.iter().enumerate().map(|(k, (o, _))| label(k, o)).collect(),
        }),
    }
}

/// Finds the head in a scene that holds one object (or that the caller has narrowed to one).
fn import_one(scene: &Scene, options: &ImportOptions) -> Result<ImportedHead, ImportError> {
    let start = Instant::now();
    let not_a_head = |message: String| ImportError::NotAHead {
        file: scene.file.clone(),
        message,
    };
    let mut positions = Vec::with_capacity(scene.vertex_count());
    let mut triangles = Vec::with_capacity(scene.triangle_count());
    let mut mesh_of_vertex = Vec::with_capacity(scene.vertex_count());
    let mut colors = Vec::with_capacity(scene.vertex_count());
    for (m, mesh) in scene.meshes.iter().enumerate() {
        let base = positions.len() as u32;
        positions.extend_from_slice(&mesh.positions);
        mesh_of_vertex.extend(std::iter::repeat_n(m as u32, mesh.positions.len()));
        if mesh.vertex_colors.len() == mesh.positions.len() {
            colors.extend_from_slice(&mesh.vertex_colors);
        } else {
            colors.extend(std::iter::repeat_n(
                mesh.color.unwrap_or([0.80, 0.55, 0.42]),
                mesh.positions.len(),
            ));
        }
        triangles.extend(mesh.triangles.iter().map(|t| t.map(|v| v + base)));
    }
    let extent = positions.iter().fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let size = (extent.1 - extent.0).max_element();
    if size.is_nan() || size <= 0.0 || !size.is_finite() {
        return Err(not_a_head("the mesh has no extent (every vertex at one place)".into()));
    }
    let template = Template::new()?;
    // Every step that reads the mesh's shape works on it in an order of its own, not the file's: the grid holds it
    // (`grid.positions()`, `grid.triangles()`), `file_vertex` maps its vertices back.
    let canonical = crate::canonical::canonical_mesh(&positions, &triangles);
    let file_vertex = canonical.file_vertex;
    let grid = TriangleGrid::new(canonical.positions, canonical.triangles);
    let placement = place(&template, &grid).ok_or_else(|| not_a_head("the template could not be placed".into()))?;
    let to_file = placement.template_to_file;
    let to_template = to_file.inverse();
    let points = fit_net(&template, &grid, &placement);
    // Landmarks from the mesh's own cues: the mouth's corners where the lips end at a boundary loop (a slit), or,
    // where they are joined, the midline profile's cleft, a filled mouth's membrane, chin and subnasale, and the
    // pits of folded corners; the eye openings' corners and lids, or the outer corners where a welded fissure's
    // groove ends and the eyes' height (the eyeball's, or the narrower opening's), filled eyes' inner corners and
    // lid creases; points the user gave, in full. All are held in a second fit, so that their neighbours follow
    // them (the ones the mesh shows directly held firmer). The mesh in the template frame, once, for every cue.
    let positions_t: Vec<Vec3> = grid.positions().par_iter().map(|p| to_template.apply(*p)).collect();
    let triangles_c = grid.triangles();
    let same = crate::similarity::Similarity::IDENTITY;
    let openings = Openings::new(&positions_t, triangles_c, &same);
    use landmarks::cue;
    let mut held = cue(
        "mouth slit",
        landmarks::mouth_slit(&template, &openings, &positions_t, triangles_c, &same, &points),
    );
    if !held.is_empty() {
        held.extend(cue(
            "midline profile",
            landmarks::slit_upper_lip_border(&template, &positions_t, triangles_c, &same, &points),
        ));
    } else {
        let mut midline = landmarks::midline_profile(&template, &positions_t, triangles_c, &same, &points);
        // A filled mouth open at rest: its corners where the upper lip's edge runs out, in place of the midline's
        // guess between the lips.
        let mut rim_found = false;
        if let Some(edge) = midline.fill_edge {
            let (rim, found) = landmarks::fill_rim_corners(&template, &positions_t, triangles_c, &same, &points, edge);
            rim_found = found.iter().any(|f| *f);
            for (name, _) in ["2.4", "2.5"].into_iter().zip(found).filter(|(_, found)| *found) {
                if let Some(s) = name.parse().ok().and_then(|id| template.feature_samples.get(&id)) {
                    midline.landmarks.retain(|l| l.sample.vertex != s.vertex);
                }
            }
            held.extend(rim);
        }
        held.extend(cue("midline profile", midline.landmarks));
        held.extend(cue("chin edge", midline.chin_edge.into_iter().collect()));
        let pits = cue(
            "fold pit",
            landmarks::mouth_corner_pits(&template, &positions_t, triangles_c, &same, &points),
        );
        // Joined full lips whose side falls steeply into a fold at the cheek: their corners at the fold.
        let lip_folds = if rim_found {
            Vec::new()
        } else {
            cue(
                "lip fold",
                landmarks::lip_fold_corners(&template, &positions_t, triangles_c, &same, &points),
            )
        };
        // The contours' midpoints halfway in width to the corners (the fold's pits, else the fitted ones), where
        // the fill rim or the lips' folds did not put them.
        if !rim_found && lip_folds.is_empty() {
            held.extend(cue(
                "contour midpoint",
                landmarks::midpoints_to_corners(&template, &points, &pits),
            ));
        }
        held.extend(pits);
        held.extend(lip_folds);
    }
    let eyes = cue("eye opening", landmarks::eye_openings(&template, &openings, &points));
    // The face's own piece of the mesh: the one under the fitted nose tip.
    let piece = crate::loops::pieces(triangles_c, positions_t.len());
    let face = template
        .feature_samples
        .get(&FeaturePointId::new(9, 3)?)
        .and_then(|s| grid.closest(to_file.apply(deformed(s, &points))))
        .and_then(|c| triangles_c.get(c.triangle as usize))
        .map(|t| piece[t[0] as usize]);
    let face_piece: Vec<[u32; 3]> = match face {
        Some(f) => triangles_c
            .iter()
            .filter(|t| piece[t[0] as usize] == f)
            .copied()
            .collect(),
        None => Vec::new(),
    };
    let balls = match face {
        Some(f) => cue(
            "eyeball",
            landmarks::eyeball_heights(&template, &positions_t, &piece, f, &same, &points, &eyes),
        ),
        None => Vec::new(),
    };
    // Filled eyes (the face's surface runs between the lids), tested once for both of their cues.
    let filled = landmarks::filled_eyes(&template, &positions_t, &face_piece, &same, &points, &eyes);
    let pits = cue(
        "filled eye pit",
        landmarks::eye_corner_pits(&template, &positions_t, &face_piece, &same, &points, filled),
    );
    held.extend(cue(
        "filled eye margin",
        landmarks::filled_eye_lids(&template, &positions_t, &face_piece, &same, &points, filled, &pits),
    ));
    held.extend(pits);
    held.extend(cue(
        "fissure groove",
        landmarks::eye_creases(&template, &openings, &positions_t, triangles_c, &same, &points, &eyes),
    ));
    // A welded opening's rim round an eyeball lies on the eyeball, behind the lids: there the eyeball gives the
    // height.
    let placed: Vec<Landmark> = eyes.iter().chain(&balls).cloned().collect();
    held.extend(cue(
        "welded opening",
        landmarks::welded_heights(&template, &openings, &points, &placed),
    ));
    held.extend(balls);
    held.extend(eyes);
    held.extend(options.points.iter().filter_map(|(id, p)| {
        template.feature_samples.get(id).map(|s| Landmark {
            sample: s.clone(),
            target: to_template.apply(*p),
            axes: Vec3::ONE,
            cue: "given",
        })
    }));
    // Which cues placed each point (the rest were placed by the fit of the template's surface alone).
    let vertex_id: BTreeMap<u32, FeaturePointId> =
        template.feature_samples.iter().map(|(id, s)| (s.vertex, *id)).collect();
    let mut cues: BTreeMap<FeaturePointId, Vec<String>> = BTreeMap::new();
    for l in &held {
        if let Some(id) = vertex_id.get(&l.sample.vertex) {
            let list = cues.entry(*id).or_default();
            if !list.iter().any(|c| c == l.cue) {
                list.push(l.cue.to_string());
            }
        }
    }
    let points = if held.is_empty() {
        points
    } else {
        fit_net_from(&template, &grid, &placement, &points, &LANDMARK_STAGES, &held)
    };

    // How well does the fitted face lie on the mesh? A cube, a sphere or a teapot leaves it far off.
    // Where each fitted face sample lands on the mesh: the fit's distance here, which meshes are skin below.
    let landings: Vec<crate::spatial::Closest> = template
        .face
        .par_iter()
        .filter_map(|s| grid.closest(to_file.apply(deformed(s, &points))))
        .collect();
    let mut dist: Vec<f32> = landings.iter().map(|c| c.distance / to_file.scale).collect();
    dist.sort_by(f32::total_cmp);
    let fit_median_mm = dist.get(dist.len() / 2).copied().unwrap_or(f32::INFINITY);
    let p90 = dist.get(dist.len() * 9 / 10).copied().unwrap_or(f32::INFINITY);
    let ens0 = template.ens0_mm;
    // How far the fit had to bend the template's face: a cube or a sphere flattens its nose and brows. Measured
    // above the mouth: an open jaw moves the lower lip and the chin far from the template's, and bends nothing.
    let lip_line_y = template
        .feature_samples
        .get(&FeaturePointId::new(2, 2)?)
        .map_or(f32::NEG_INFINITY, |s| s.position.y);
    let mut bend: Vec<f32> = template
        .feature_samples
        .values()
        .filter(|s| s.position.y > lip_line_y)
        .map(|s| (deformed(s, &points) - s.position).length())
        .collect();
    bend.sort_by(f32::total_cmp);
    let bend_p90 = bend.get(bend.len() * 9 / 10).copied().unwrap_or(f32::INFINITY) / ens0;
    let nose_depth = |pts: &[Vec3]| -> Option<f32> {
        let get = |n: &str| -> Option<Vec3> {
            let id: FeaturePointId = n.parse().ok()?;
            template.feature_samples.get(&id).map(|s| deformed(s, pts))
        };
        Some(get("9.3")?.z - (get("3.8")?.z + get("3.11")?.z) * 0.5)
    };
    let nose_ratio = match (nose_depth(&points), nose_depth(&template.points)) {
        (Some(a), Some(b)) if b > 0.0 => a / b,
        _ => 0.0,
    };
    if !(fit_median_mm < 0.08 * ens0 && p90 < 0.35 * ens0 && nose_ratio > NOSE_RATIO_MIN && bend_p90 < BEND_MAX) {
        return Err(not_a_head(format!(
            "no face found: the best fit of a face leaves it {fit_median_mm:.1} mm (median) and {p90:.1} mm (90th \
             percentile) from the mesh (a face: at most {:.1} and {:.1}), bends the template by {bend_p90:.2} ENS0 \
             (a face: under {BEND_MAX}) and leaves its nose {:.0} % as deep as the template's (a face: over {:.0} %); \
             if this is a face, give its points with --points",
            0.08 * ens0,
            0.35 * ens0,
            nose_ratio * 100.0,
            NOSE_RATIO_MIN * 100.0
        )));
    }

    // Feature points: the template's own vertices, deformed, put on the mesh; the other net points as fitted.
    let mut fp_template: BTreeMap<FeaturePointId, Vec3> = BTreeMap::new();
    let mut confidence = BTreeMap::new();
    let mut fit_gap_ens0 = BTreeMap::new();
    let mut missing = Vec::new();
    let near = 0.12 * ens0;
    for (id, neutral) in &template.feature_points {
        let fitted = match (template.feature_samples.get(id), template.net.point_index(*id)) {
            (Some(s), _) => deformed(s, &points),
            (None, Some(j)) => points[j],
            // Off the net (pupils, teeth, tongue): moved as the four nearest net points moved.
            (None, None) => *neutral + local_motion(&template.points, &points, *neutral),
        };
        let on_mesh = grid
            .closest(to_file.apply(fitted))
            .map(|c| (to_template.apply(c.point), c.distance / to_file.scale));
        match on_mesh {
            Some((p, d)) if d <= near => {
                fp_template.insert(*id, p);
                let placed_by = cues.get(id).map_or(&[][..], Vec::as_slice);
                let gap_ens0 = d / ens0;
                fit_gap_ens0.insert(*id, gap_ens0);
                confidence.insert(*id, crate::confidence::measured_confidence(*id, placed_by, gap_ens0));
            }
            _ => {
                fp_template.insert(*id, fitted);
                confidence.insert(*id, 0.0);
                missing.push(*id);
            }
        }
    }
    // The net needs each of its points; those not in the template's list come from the fit.
    for (j, id) in template.net.points.iter().enumerate() {
        fp_template.entry(*id).or_insert(points[j]);
    }
    for (id, p) in &options.points {
        fp_template.insert(*id, to_template.apply(*p));
        confidence.insert(*id, 1.0);
        missing.retain(|m| m != id);
    }

    let (pupil_l_id, pupil_r_id) = (FeaturePointId::new(3, 5)?, FeaturePointId::new(3, 6)?);
    // Units: the scale of template millimetres in file units, to the nearest power of ten.
    let units = match to_file.scale.log10().round() as i32 {
        i32::MIN..=-3 => Units::M,
        -2 => Units::Dm,
        -1 => Units::Cm,
        _ => Units::Mm,
    };
    // MPEG-4 frame: the template's axes, the file's own scale in millimetres, origin between the pupils.
    let mid_pupil_t = match (fp_template.get(&pupil_l_id), fp_template.get(&pupil_r_id)) {
        (Some(l), Some(r)) => (*l + *r) * 0.5,
        _ => Vec3::ZERO,
    };
    let rotation = to_template.rotation;
    let mm = units.mm();
    let mid_pupil_file = to_file.apply(mid_pupil_t);
    let to_mpeg4 =
        Mat4::from_scale(Vec3::splat(mm)) * Mat4::from_quat(rotation) * Mat4::from_translation(-mid_pupil_file);
    let feature_points: BTreeMap<FeaturePointId, Vec3> = fp_template
        .iter()
        .map(|(k, p)| (*k, to_mpeg4.transform_point3(to_file.apply(*p))))
        .collect();

    // Labels: each skin vertex takes the label of the nearest fitted template vertex.
    let deformed_template: Vec<(Vec3, PartLabel)> = template
        .face
        .iter()
        .chain(&template.rest)
        .map(|s| (to_file.apply(deformed(s, &points)), template.parts[s.vertex as usize]))
        .collect();
    let label_grid = TriangleGrid::points(deformed_template.iter().map(|d| d.0).collect());
    // Which meshes are skin: the ones the fitted face lies on.
    let mut hits = vec![0usize; scene.meshes.len()];
    for c in &landings {
        let v = grid.triangles()[c.triangle as usize][0] as usize;
        hits[mesh_of_vertex[file_vertex[v] as usize] as usize] += 1;
    }
    let total_hits: usize = hits.iter().sum();
    // Parts by connected component of the meshes that are not skin: eyeballs at the fitted pupils, teeth and
    // tongue behind the lips (above the lip line: the skull's; below: the jaw's), a mouth bag across it.
    let skin_mesh: Vec<bool> = hits.iter().map(|h| h * 10 >= total_hits).collect();
    let pieces = component_parts(
        &fp_template,
        &positions,
        &triangles,
        &mesh_of_vertex,
        &skin_mesh,
        &to_template,
    );
    let mut meshes = Vec::new();
    let mut roles: Vec<MeshRole> = Vec::new();
    for (m, mesh) in scene.meshes.iter().enumerate() {
        let role = if skin_mesh[m] {
            MeshRole::Skin
        } else {
            // The part most of its vertices are.
            let mut count = [0usize; 4];
            for (v, _) in mesh_of_vertex.iter().enumerate().filter(|(_, k)| **k as usize == m) {
                count[match pieces[v] {
                    Some((PartLabel::LeftEye, _)) => 0,
                    Some((PartLabel::RightEye, _)) => 1,
                    Some(_) => 2,
                    None => 3,
                }] += 1;
            }
            let best = (0..4).max_by_key(|&k| count[k]).unwrap_or(3);
            if count[0] > 0 && count[1] > 0 && count[0] + count[1] >= count[2] + count[3] {
                MeshRole::Eyes
            } else {
                [MeshRole::LeftEye, MeshRole::RightEye, MeshRole::Mouth, MeshRole::Other][best]
            }
        };
        roles.push(role);
        meshes.push(MeshInfo {
            name: mesh.name.clone(),
            vertices: mesh.positions.len(),
            triangles: mesh.triangles.len(),
            role,
        });
    }
    // Eyes the file gives no colour: white of the eye (the default head's).
    for (i, m) in mesh_of_vertex.iter().enumerate() {
        if matches!(pieces[i], Some((PartLabel::LeftEye | PartLabel::RightEye, _)))
            && scene.meshes[*m as usize].color.is_none()
            && scene.meshes[*m as usize].vertex_colors.is_empty()
        {
            colors[i] = [0.85, 0.84, 0.80];
        }
    }
    let labels: Vec<(PartLabel, u32)> = positions
        .par_iter()
        .zip(&mesh_of_vertex)
        .zip(&pieces)
        .map(|((p, m), piece)| match (roles[*m as usize], piece) {
            (_, Some(part)) => *part,
            _ => {
                let label = label_grid
                    .closest_within(*p, 0.25 * ens0 * to_file.scale)
                    .map_or(PartLabel::Skin, |c| deformed_template[c.triangle as usize].1);
                (label, STATIC_GROUP)
            }
        })
        .collect();
    let mut parts: Vec<PartLabel> = labels.iter().map(|l| l.0).collect();
    let mut rigid_groups: Vec<u32> = labels.iter().map(|l| l.1).collect();
    let mut positions_mpeg4: Vec<Vec3> = positions.iter().map(|p| to_mpeg4.transform_point3(*p)).collect();
    let source_vertices = positions_mpeg4.len();
    hang_mouth_from_lips(&positions_mpeg4, &triangles, &mut parts, &feature_points);

    // Parts the head lacks come from the template, placed by the fit.
    let has_eyes = parts.contains(&PartLabel::LeftEye) && parts.contains(&PartLabel::RightEye);
    // A mouth inside: at least a few dozen vertices in the box behind the lips (the middle 60 % of the mouth's width,
    // within 0.8 MNS0 of the lip line's height, 12–35 mm behind it, template frame, deeper than the lips' own inner
    // surface reaches): a cavity, teeth or a tongue.
    let has_inside = match (
        fp_template.get(&FeaturePointId::new(2, 2)?),
        fp_template.get(&FeaturePointId::new(2, 4)?),
        fp_template.get(&FeaturePointId::new(2, 5)?),
        fp_template.get(&FeaturePointId::new(9, 15)?),
    ) {
        (Some(line), Some(left), Some(right), Some(nose)) => {
            let half = (left.x - right.x).abs() * 0.5 * 0.6;
            let mns0 = (nose.y - line.y).abs();
            positions
                .iter()
                .map(|p| to_template.apply(*p))
                .filter(|p| {
                    (p.x - line.x).abs() < half
                        && (p.y - line.y).abs() < 0.8 * mns0
                        && p.z < line.z - 12.0
                        && p.z > line.z - 35.0
                })
                .take(24)
                .count()
                >= 24
        }
        _ => true,
    };
    let mut wanted = Vec::new();
    let mut added: Vec<String> = Vec::new();
    if !has_inside {
        wanted.extend([
            PartLabel::MouthCavity,
            PartLabel::UpperTeeth,
            PartLabel::LowerTeeth,
            PartLabel::UpperGums,
            PartLabel::LowerGums,
            PartLabel::Tongue,
        ]);
        added.extend(["mouth cavity", "teeth", "gums", "tongue"].map(String::from));
    }
    // Eyeballs are added only behind eye openings: a mask whose eyes are filled (its surface runs over the pupils)
    // would show them poking through its lids.
    let ens0_mm = match (
        feature_points.get(&pupil_l_id),
        feature_points.get(&pupil_r_id),
        feature_points.get(&FeaturePointId::new(9, 15)?),
    ) {
        (Some(l), Some(r), Some(n)) => ((*l + *r) * 0.5 - *n).y.abs().max(1.0),
        _ => 30.0,
    };
    // The middle of each eye's opening: between the upper and lower lids' middles (3.1–3.3 left, 3.2–3.4 right).
    let lid_middles = [((3, 1), (3, 3)), ((3, 2), (3, 4))];
    let mut eye_openings = true;
    for ((ga, ia), (gb, ib)) in lid_middles {
        let (Some(a), Some(b)) = (
            feature_points.get(&FeaturePointId::new(ga, ia)?),
            feature_points.get(&FeaturePointId::new(gb, ib)?),
        ) else {
            eye_openings = false;
            continue;
        };
        let middle = (*a + *b) * 0.5;
        let origin = middle + Vec3::Z * ens0_mm;
        let first =
            crate::edit::nearest_hit(&positions_mpeg4, &triangles, origin, Vec3::NEG_Z).unwrap_or(f32::INFINITY);
        // Open: looking in between the lids, the mesh is met well behind them (or not at all).
        eye_openings &= first > ens0_mm * 1.15;
    }
    if !has_eyes && eye_openings {
        wanted.extend([PartLabel::LeftEye, PartLabel::RightEye]);
        added.push("eyes".into());
    } else if !has_eyes {
        added.push("no eyes (the eye openings are closed: none added)".into());
    }
    if !wanted.is_empty() {
        let extra = added_parts(&template, &points, &wanted);
        let base = positions_mpeg4.len() as u32;
        let mesh = meshes.len() as u32;
        meshes.push(MeshInfo {
            name: "added from the default head".into(),
            vertices: extra.positions.len(),
            triangles: extra.triangles.len(),
            role: MeshRole::Added,
        });
        roles.push(MeshRole::Added);
        positions_mpeg4.extend(
            extra
                .positions
                .iter()
                .map(|p| to_mpeg4.transform_point3(to_file.apply(*p))),
        );
        triangles.extend(extra.triangles.iter().map(|t| t.map(|i| i + base)));
        parts.extend_from_slice(&extra.parts);
        rigid_groups.extend_from_slice(&extra.rigid_groups);
        colors.extend_from_slice(&extra.colors);
        mesh_of_vertex.extend(std::iter::repeat_n(mesh, extra.positions.len()));
    }
    let feature_points: BTreeMap<FeaturePointId, Vec3> = feature_points;
    let mut source: Vec<u32> = (0..positions_mpeg4.len() as u32)
        .map(|i| if (i as usize) < source_vertices { i } else { u32::MAX })
        .collect();
    // The skin, and other meshes of the file's own (an inner-lip strip behind the lips, a mouth's rim): what is joined
    // across the lip line in any of them is cut.
    let skin_vertex =
        |i: usize| i < source_vertices && matches!(roles[mesh_of_vertex[i] as usize], MeshRole::Skin | MeshRole::Other);
    let skin_flags: Vec<bool> = (0..positions_mpeg4.len()).map(skin_vertex).collect();
    let cut = cut_mouth(
        VertexArrays {
            positions: &mut positions_mpeg4,
            parts: &mut parts,
            rigid_groups: &mut rigid_groups,
            mesh_of_vertex: &mut mesh_of_vertex,
            colors: &mut colors,
            source: &mut source,
        },
        &mut triangles,
        &|i| skin_flags.get(i).copied().unwrap_or(false),
        &feature_points,
    );
    let mouth = if cut.was_cut() { Mouth::Cut } else { Mouth::Open };
    // MPEG-4's neutral face has its lips closed: lips apart at rest are brought together through the net.
    let found_points = feature_points.clone();
    let mut feature_points = feature_points;
    let closed_mm = close_lips(&template.net, &mut positions_mpeg4, &parts, &mut feature_points)?;
    if closed_mm > 0.0 {
        added.push(format!("lips closed at rest ({closed_mm:.1} mm apart in the file)"));
    }
    let (sealed, sealed_mm) = crate::mouth::seal_at_rest(&mut positions_mpeg4, &triangles, &parts, &feature_points);
    if sealed > 0 && sealed_mm > 0.05 {
        added.push(format!(
            "lip edges met at rest ({sealed} vertices, up to {sealed_mm:.1} mm)"
        ));
    }
    let morph_targets = morph_targets(scene, &source, &to_mpeg4);
    Ok(ImportedHead {
        file: scene.file.clone(),
        morph_targets,
        meshes,
        units,
        to_mpeg4,
        feature_points,
        found_points,
        confidence,
        cues,
        fit_gap_ens0,
        missing,
        positions: positions_mpeg4,
        triangles,
        mesh_of_vertex,
        parts,
        rigid_groups,
        colors,
        mouth,
        added,
        edited: options.points.keys().copied().collect(),
        left_out: Vec::new(),
        textures: scene
            .meshes
            .iter()
            .filter_map(|m| m.texture.as_ref().map(|t| format!("{}: {t}", m.name)))
            .collect(),
        fit_median_mm,
        import_ms: start.elapsed().as_secs_f64() * 1e3,
    })
}

/// A mouth bag's front edge hangs from the lips: where the bag meets the lips at the lip line its upper sheet's
/// edge and its lower sheet's lie together, and binding by nearness alone could hang the upper sheet from the lower
/// lip (it then drops with the jaw, across the teeth). The bag's vertices at the lip line (within 0.1 MNS0 of it in
/// height, 0.15 MNS0 in depth) take the lip of the sheet they belong to — above the line if their neighbours in the
/// bag, up to three edges away, lie above it on the whole — as their label (upper or lower lip), so that only that lip's patches take them.
fn hang_mouth_from_lips(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    parts: &mut [PartLabel],
    fp: &BTreeMap<FeaturePointId, Vec3>,
) {
    let get = |a: u8, b: u8| FeaturePointId::new(a, b).ok().and_then(|id| fp.get(&id)).copied();
    let (Some(up), Some(down), Some(nose)) = (get(2, 2), get(2, 3), get(9, 15)) else {
        return;
    };
    let line = (up + down) * 0.5;
    let mns0 = (nose.y - line.y).abs().max(1e-3);
    let at_line = |p: Vec3| (p.y - line.y).abs() < 0.1 * mns0 && p.z > line.z - 0.15 * mns0;
    let cavity = |i: u32| parts[i as usize] == PartLabel::MouthCavity;
    let mut next: std::collections::HashMap<u32, Vec<u32>> = std::collections::HashMap::new();
    for t in triangles {
        if !t.iter().all(|&v| cavity(v)) {
            continue;
        }
        for e in 0..3 {
            let (a, b) = (t[e], t[(e + 1) % 3]);
            next.entry(a).or_default().push(b);
            next.entry(b).or_default().push(a);
        }
    }
    let mut side = Vec::new();
    for (&v, _) in next.iter().filter(|(v, _)| at_line(positions[**v as usize])) {
        // The bag's vertices up to three edges away that lie off the line: which side they are on.
        let mut seen = vec![v];
        let mut ring = vec![v];
        let mut dy = 0.0;
        for _ in 0..3 {
            let mut out = Vec::new();
            for a in ring {
                for &b in next.get(&a).into_iter().flatten() {
                    if !seen.contains(&b) {
                        seen.push(b);
                        out.push(b);
                        let p = positions[b as usize];
                        if !at_line(p) {
                            dy += p.y - line.y;
                        }
                    }
                }
            }
            ring = out;
        }
        side.push((v, dy));
    }
    for (v, dy) in side {
        if dy != 0.0 {
            parts[v as usize] = if dy > 0.0 {
                PartLabel::UpperLip
            } else {
                PartLabel::LowerLip
            };
        }
    }
}

/// The file's morph targets over the imported vertices (MPEG-4 frame, mm): one list per target name, in the order
/// the names first appear; vertices of meshes without the target, and added parts, get no offset.
fn morph_targets(scene: &Scene, source: &[u32], to_mpeg4: &Mat4) -> Vec<(String, Vec<Vec3>)> {
    let mut names: Vec<&str> = Vec::new();
    for m in &scene.meshes {
        for (n, _) in &m.morph_targets {
            if !names.contains(&n.as_str()) {
                names.push(n);
            }
        }
    }
    if names.is_empty() {
        return Vec::new();
    }
    let mut file_offsets = vec![vec![Vec3::ZERO; scene.vertex_count()]; names.len()];
    let mut base = 0;
    for m in &scene.meshes {
        for (n, d) in &m.morph_targets {
            if let Some(k) = names.iter().position(|x| x == n) {
                for (i, v) in d.iter().enumerate() {
                    file_offsets[k][base + i] = to_mpeg4.transform_vector3(*v);
                }
            }
        }
        base += m.positions.len();
    }
    names
        .iter()
        .zip(file_offsets)
        .map(|(n, d)| {
            let offsets = source
                .iter()
                .map(|&s| d.get(s as usize).copied().unwrap_or(Vec3::ZERO))
                .collect();
            (n.to_string(), offsets)
        })
        .collect()
}

/// The mean motion of the four net points nearest `at` (template frame).
pub(crate) fn local_motion(neutral: &[Vec3], fitted: &[Vec3], at: Vec3) -> Vec3 {
    let mut near: Vec<(f32, usize)> = neutral
        .iter()
        .enumerate()
        .map(|(j, p)| ((*p - at).length(), j))
        .collect();
    near.sort_by(|a, b| a.0.total_cmp(&b.0));
    let k = near.len().clamp(1, 4);
    near.iter().take(k).map(|(_, j)| fitted[*j] - neutral[*j]).sum::<Vec3>() / k as f32
}

/// Per vertex, the part its connected component is, for the meshes that are not skin (None: not a part; it follows
/// the fitted template's labels). Template frame for the tests: eyeballs within 0.3 ES0 of a fitted pupil and smaller
/// than 0.45 ES0; behind the lip line (within the mouth's width and 1.2 MNS0 of its height): a piece across the line
/// is the mouth bag, one above it the upper teeth (the skull's), one below the lower teeth or tongue (the jaw's).
fn component_parts(
    fp: &BTreeMap<FeaturePointId, Vec3>,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    mesh_of_vertex: &[u32],
    skin_mesh: &[bool],
    to_template: &crate::similarity::Similarity,
) -> Vec<Option<(PartLabel, u32)>> {
    let n = positions.len();
    let mut out = vec![None; n];
    let get = |a: u8, b: u8| FeaturePointId::new(a, b).ok().and_then(|id| fp.get(&id)).copied();
    let (Some(pl), Some(pr), Some(line), Some(cl), Some(cr), Some(nose)) =
        (get(3, 5), get(3, 6), get(2, 2), get(2, 4), get(2, 5), get(9, 15))
    else {
        return out;
    };
    let es0 = (pl - pr).length().max(1e-3);
    let mns0 = (nose.y - line.y).abs().max(1e-3);
    let half_width = (cl.x - cr.x).abs() * 0.5;
    // Union–find over the triangles of non-skin meshes.
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(parent: &mut [u32], mut v: u32) -> u32 {
        while parent[v as usize] != v {
            parent[v as usize] = parent[parent[v as usize] as usize];
            v = parent[v as usize];
        }
        v
    }
    for t in triangles {
        if skin_mesh
            .get(mesh_of_vertex[t[0] as usize] as usize)
            .copied()
            .unwrap_or(true)
        {
            continue;
        }
        let a = find(&mut parent, t[0]);
        for &v in &t[1..] {
            let b = find(&mut parent, v);
            if a != b {
                parent[b as usize] = a;
            }
        }
    }
    let mut groups: BTreeMap<u32, Vec<u32>> = BTreeMap::new();
    for v in 0..n as u32 {
        if !skin_mesh
            .get(mesh_of_vertex[v as usize] as usize)
            .copied()
            .unwrap_or(true)
        {
            let r = find(&mut parent, v);
            groups.entry(r).or_default().push(v);
        }
    }
    // Each component's triangles, for its boundary: an eyeball is closed or a cap (one rim at most); a lid's tuck
    // behind it is a band (two rims).
    let mut tris_of: BTreeMap<u32, Vec<[u32; 3]>> = BTreeMap::new();
    for t in triangles {
        if !skin_mesh
            .get(mesh_of_vertex[t[0] as usize] as usize)
            .copied()
            .unwrap_or(true)
        {
            let r = find(&mut parent, t[0]);
            tris_of.entry(r).or_default().push(*t);
        }
    }
    for (root, members) in &groups {
        let rims = tris_of.get(root).map_or(0, |t| crate::loops::boundary_loops(t).len());
        let pts: Vec<Vec3> = members
            .iter()
            .map(|&v| to_template.apply(positions[v as usize]))
            .collect();
        let c = pts.iter().copied().sum::<Vec3>() / pts.len().max(1) as f32;
        let r = pts.iter().map(|p| (*p - c).length()).fold(0.0, f32::max);
        let (lo, hi) = pts.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.y), hi.max(p.y))
        });
        let part = if (c - pl).length() < 0.3 * es0 && r < 0.45 * es0 && rims <= 1 {
            Some((PartLabel::LeftEye, LEFT_EYE_GROUP))
        } else if (c - pr).length() < 0.3 * es0 && r < 0.45 * es0 && rims <= 1 {
            Some((PartLabel::RightEye, RIGHT_EYE_GROUP))
        } else if c.x.abs() < half_width * 1.4
            && c.z < line.z - 0.1 * mns0
            && (c.y - line.y).abs() < 1.2 * mns0
            && r < 1.5 * half_width * 2.0
        {
            if lo < line.y - 0.2 * mns0 && hi > line.y + 0.2 * mns0 {
                Some((PartLabel::MouthCavity, STATIC_GROUP))
            } else if c.y > line.y {
                Some((PartLabel::UpperTeeth, SKULL_GROUP))
            } else {
                Some((PartLabel::LowerTeeth, JAW_GROUP))
            }
        } else {
            None
        };
        for &v in members {
            out[v as usize] = part;
        }
    }
    out
}

/// Lips apart at rest (the inner lips' middles more than 0.05 MNS0 apart) are closed: the inner contour's upper and
/// lower points meet at their midpoints, the outer contour follows by 70 % of its inner partner's move, and the mesh
/// follows through the net (bound in the linear form at the found points, deformed to the moved ones). Returns the
/// gap closed (mm; 0 when the lips were closed already).
fn close_lips(
    net: &hypoface_core::FaceNet,
    positions: &mut [Vec3],
    parts: &[PartLabel],
    fp: &mut BTreeMap<FeaturePointId, Vec3>,
) -> Result<f32, ImportError> {
    let id = |s: &str| {
        s.parse::<FeaturePointId>()
            .map_err(|_| ImportError::Core(hypoface_core::CoreError::InvalidNet { what: s.into() }))
    };
    let (Some(up), Some(down), Some(nose)) = (
        fp.get(&id("2.2")?).copied(),
        fp.get(&id("2.3")?).copied(),
        fp.get(&id("9.15")?).copied(),
    ) else {
        return Ok(0.0);
    };
    let mns0 = (nose.y - up.y).abs().max(1e-3);
    let gap = (up - down).length();
    if gap <= 0.05 * mns0 {
        return Ok(0.0);
    }
    let map: std::collections::HashMap<FeaturePointId, Vec3> = fp.iter().map(|(k, v)| (*k, *v)).collect();
    let neutral = net.positions_from_map(&map)?;
    let binding = hypoface_core::Binding::new(net, &neutral, positions, parts, &hypoface_core::BindOptions::default())?;
    let mut moved = fp.clone();
    for (u, l, outer_u, outer_l) in [
        ("2.2", "2.3", &["8.1"][..], &["8.2"][..]),
        ("2.6", "2.8", &["8.5", "8.10"][..], &["8.7"][..]),
        ("2.7", "2.9", &["8.6", "8.9"][..], &["8.8"][..]),
    ] {
        let (Some(a), Some(b)) = (fp.get(&id(u)?).copied(), fp.get(&id(l)?).copied()) else {
            continue;
        };
        let mid = (a + b) * 0.5;
        moved.insert(id(u)?, mid);
        moved.insert(id(l)?, mid);
        for (names, d) in [(outer_u, mid - a), (outer_l, mid - b)] {
            for n in names {
                if let Some(p) = fp.get(&id(n)?) {
                    moved.insert(id(n)?, *p + d * 0.7);
                }
            }
        }
    }
    // The corners come down (or up) to the closed line at their neighbours' height: a mouth open at rest has its
    // corners at the tips of the opening, where the upper lip's edge runs out, and closing the lips through the
    // net's patches alone would leave the opening's crescent between the tips and the midpoints.
    for (corner, outer, [u, l]) in [("2.4", "8.3", ["2.6", "2.8"]), ("2.5", "8.4", ["2.7", "2.9"])] {
        let (Some(c), Some(a), Some(b)) = (
            fp.get(&id(corner)?).copied(),
            fp.get(&id(u)?).copied(),
            fp.get(&id(l)?).copied(),
        ) else {
            continue;
        };
        let dy = (a.y + b.y) * 0.5 - c.y;
        moved.insert(id(corner)?, c + Vec3::new(0.0, dy, 0.0));
        if let Some(o) = fp.get(&id(outer)?) {
            moved.insert(id(outer)?, *o + Vec3::new(0.0, dy, 0.0));
        }
    }
    let moved_map: std::collections::HashMap<FeaturePointId, Vec3> = moved.iter().map(|(k, v)| (*k, *v)).collect();
    let points = net.positions_from_map(&moved_map)?;
    let frame = net.frame(&points)?;
    let mut out = vec![Vec3::ZERO; positions.len()];
    hypoface_core::deform_vertices(
        net,
        &binding,
        &frame,
        &points,
        &[],
        hypoface_core::DeformForm::Linear,
        hypoface_core::Execution::Parallel,
        &mut out,
    )?;
    for (p, (o, r)) in positions.iter_mut().zip(out.iter().zip(&binding.records)) {
        if r.patch != hypoface_core::NO_PATCH {
            *p = *o;
        }
    }
    *fp = moved;
    Ok(gap)
}
