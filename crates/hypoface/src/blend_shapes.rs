//! Blend shapes generated on any face the hypothetical face binds: ARKit's 52 and the 15 visemes (Ready Player Me's
//! `viseme_*` names), each its FAP configuration deformed through the net, the rigid parts (jaw, eyes) turned with it.

use fap_codec::{FapFrame, FapId, LipEncoder, LipMapping, MuscleModel};
use glam::Vec3;
use hypoface_core::{Execution, JAW_GROUP, LEFT_EYE_GROUP, RIGHT_EYE_GROUP};
use hypoface_lipsync::LipTable;
use rayon::prelude::*;

use crate::weights::ARKIT_NAMES;
use crate::{ArkitSolver, Error, Face, Performance, WeightTrack};

/// The 15 visemes as morph-target names (Ready Player Me's), in MPEG-4's viseme order (= Oculus's order).
pub const VISEME_MORPH_NAMES: [&str; 15] = [
    "viseme_sil",
    "viseme_PP",
    "viseme_FF",
    "viseme_TH",
    "viseme_DD",
    "viseme_kk",
    "viseme_CH",
    "viseme_SS",
    "viseme_nn",
    "viseme_RR",
    "viseme_aa",
    "viseme_E",
    "viseme_I",
    "viseme_O",
    "viseme_U",
];

/// A vertex moved by less than this fraction of MNS0 counts as unmoved (and is left out of a shape's sparse
/// deltas). 1e-4 MNS0 is 3 µm on an adult face.
const UNMOVED_MNS: f32 = 1e-4;

/// The weight each shape is measured at (its delta divided by it): the ARKit fit linearises its basis there too.
const LINEARISED_AT: f32 = 0.5;

/// Named shapes on one face: per shape, the vertices it moves and by how much at weight 1 (model units, the MPEG-4
/// frame, head rotation left out).
#[derive(Clone, Debug, PartialEq)]
pub struct BlendShapes {
    /// Shape names: [`ARKIT_NAMES`] then [`VISEME_MORPH_NAMES`].
    pub names: Vec<String>,
    /// Per shape, `(vertex, delta)` for every vertex it moves, vertex indices increasing.
    pub deltas: Vec<Vec<(u32, Vec3)>>,
    /// Per shape, `(vertex, normal delta)` for every vertex whose smooth normal it turns (by more than 0.001): the
    /// secant through half weight, doubled (as the positions), which viewers add to the neutral normal and
    /// normalise.
    pub normal_deltas: Vec<Vec<(u32, Vec3)>>,
    /// Per shape, the FAPs it stands for at weight 1.
    pub frames: Vec<FapFrame>,
}

impl BlendShapes {
    /// How many shapes.
    pub fn len(&self) -> usize {
        self.names.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The index of shape `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    /// `neutral` plus each shape's deltas times its weight (as a glTF viewer adds morph targets) into `out`.
    /// `weights` has one entry per shape (missing ones count 0).
    pub fn apply(&self, neutral: &[Vec3], weights: &[f32], out: &mut Vec<Vec3>) {
        out.clear();
        out.extend_from_slice(neutral);
        for (d, &w) in self.deltas.iter().zip(weights) {
            if w != 0.0 {
                for &(v, x) in d {
                    if let Some(p) = out.get_mut(v as usize) {
                        *p += x * w;
                    }
                }
            }
        }
    }
}

/// How far a set of shapes driven by weights lands from the face's own deformation, per frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ShapeError {
    /// Per frame, the mean distance over every vertex of the mesh (model units).
    pub mean_all: Vec<f32>,
    /// Per frame, the mean distance over the vertices the frame moves by more than 0.01 MNS0 (model units).
    pub mean_moved: Vec<f32>,
    /// Per frame, the largest distance of any vertex (model units).
    pub max: Vec<f32>,
}

impl Face {
    /// The 52 ARKit shapes ([`ArkitSolver::row`]: the shape table's FAPs, mouthClose measured on this face) and the
    /// 15 visemes (each viseme's lip shape through the lip encoder), deformed through the net. The jaw, the lower
    /// teeth and tongue with it, and the eyes turn as the FAPs turn them, so their vertices move in the shapes too.
    pub fn blend_shapes(&self, solver: &ArkitSolver) -> Result<BlendShapes, Error> {
        let encoder = LipEncoder::new(self.geometry.clone(), LipMapping::default(), MuscleModel::default())?;
        let table = LipTable::builtin();
        let mut frames = Vec::with_capacity(67);
        for i in 0..ARKIT_NAMES.len() {
            let mut f = FapFrame::new();
            for &(id, v) in solver.row(i) {
                f.set(id, v)?;
            }
            frames.push(f);
        }
        for v in 0..15u8 {
            let mut f = FapFrame::new();
            for x in encoder.encode(&table.shape(v)).faps {
                f.set(x.id, x.value)?;
            }
            frames.push(f);
        }
        let neutral = self.neutral_positions()?;
        let tiny = UNMOVED_MNS * self.geometry.fapu.MNS0;
        let deltas = frames
            .par_iter()
            .map(|f| {
                // Each shape is the secant through half weight, doubled, as the ARKit fit's basis is: speech keeps
                // most weights under 0.5, and the jaw's turn (and what rides on it) is not linear in its weight.
                let mut half = FapFrame::new();
                for (id, v) in f.iter() {
                    half.set(id, v * LINEARISED_AT)?;
                }
                let mut out = vec![Vec3::ZERO; neutral.len()];
                self.deform_with(&self.pose(&half)?, Execution::Serial, &mut out)?;
                Ok(out
                    .iter()
                    .zip(&neutral)
                    .enumerate()
                    .filter_map(|(v, (p, n))| {
                        let d = (*p - *n) / LINEARISED_AT;
                        (d.abs().max_element() > tiny).then_some((v as u32, d))
                    })
                    .collect())
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let rings = hypoface_core::VertexRings::from_triangles(neutral.len(), &self.mesh.triangles)?;
        let normals_of = |positions: &[Vec3]| -> Result<Vec<Vec3>, Error> {
            let mut out = vec![hypoface_core::MeshVertex::default(); positions.len()];
            hypoface_core::vertex_normals(positions, &rings, &mut out)?;
            Ok(out.iter().map(|v| Vec3::from_array(v.normal)).collect())
        };
        let neutral_normals = normals_of(&neutral)?;
        let normal_deltas = deltas
            .par_iter()
            .map(|d: &Vec<(u32, Vec3)>| {
                if d.is_empty() {
                    return Ok(Vec::new());
                }
                // The secant through half weight, as the positions: at weight 1 a shape can fold the mouth's inside
                // over itself, and a normal turned past 90° blends into nonsense.
                let mut p = neutral.clone();
                for &(v, x) in d {
                    p[v as usize] += x * LINEARISED_AT;
                }
                Ok(normals_of(&p)?
                    .iter()
                    .zip(&neutral_normals)
                    .enumerate()
                    .filter_map(|(v, (a, b))| {
                        let dn = (*a - *b) / LINEARISED_AT;
                        (dn.abs().max_element() > 1e-3).then_some((v as u32, dn))
                    })
                    .collect())
            })
            .collect::<Result<Vec<_>, Error>>()?;
        let names = ARKIT_NAMES
            .iter()
            .chain(VISEME_MORPH_NAMES.iter())
            .map(|s| s.to_string())
            .collect();
        Ok(BlendShapes {
            names,
            deltas,
            normal_deltas,
            frames,
        })
    }

    /// The mesh deformed by the neutral pose (every FAP 0): the positions the shapes' deltas add to. (The bound mesh
    /// reproduces its neutral positions to rounding; this is that rounding's exact value.)
    pub fn neutral_positions(&self) -> Result<Vec<Vec3>, Error> {
        let mut out = vec![Vec3::ZERO; self.mesh.positions.len()];
        self.deform(&self.neutral_pose()?, &mut out)?;
        Ok(out)
    }

    /// Frame `k` of `performance` deformed without its head rotation (FAPs 48–50 cleared): what the shapes, which
    /// a rig turns with the head's node, have to reproduce.
    pub fn deform_without_head(&self, frame: &FapFrame, out: &mut [Vec3]) -> Result<(), Error> {
        let mut f = frame.clone();
        for id in [FapId::HEAD_PITCH, FapId::HEAD_YAW, FapId::HEAD_ROLL] {
            f.clear(id);
        }
        self.deform(&self.pose(&f)?, out)
    }

    /// How far `shapes` driven by `track` (one weight per shape per frame, by name: a track of ARKit weights drives
    /// the ARKit shapes) land from this face's own deformation of `performance`'s frames (head rotation left out;
    /// `rigid_by_nodes`: the jaw's and eyes' vertices are left to their nodes' rotations, which are exact, and
    /// counted as exact).
    pub fn shape_error(
        &self,
        shapes: &BlendShapes,
        performance: &Performance,
        track: &WeightTrack,
        rigid_by_nodes: bool,
    ) -> Result<ShapeError, Error> {
        let neutral = self.neutral_positions()?;
        let moved = 0.01 * self.geometry.fapu.MNS0;
        let columns: Vec<Option<usize>> = shapes
            .names
            .iter()
            .map(|n| track.names.iter().position(|m| m == n))
            .collect();
        let per_frame: Vec<(f32, f32, f32)> = performance
            .stream
            .frames
            .par_iter()
            .enumerate()
            .map(|(k, frame)| {
                let mut truth = vec![Vec3::ZERO; neutral.len()];
                let mut f = frame.clone();
                for id in [FapId::HEAD_PITCH, FapId::HEAD_YAW, FapId::HEAD_ROLL] {
                    f.clear(id);
                }
                self.deform_with(&self.pose(&f)?, Execution::Serial, &mut truth)?;
                let w: Vec<f32> = columns
                    .iter()
                    .map(|c| c.and_then(|c| track.frames.get(k)?.get(c).copied()).unwrap_or(0.0))
                    .collect();
                let mut fit = Vec::new();
                shapes.apply(&neutral, &w, &mut fit);
                let (mut sum, mut sum_moved, mut n_moved, mut max) = (0.0f64, 0.0f64, 0usize, 0.0f32);
                for (v, (a, b)) in fit.iter().zip(&truth).enumerate() {
                    let rigid = matches!(self.mesh.rigid_groups[v], JAW_GROUP | LEFT_EYE_GROUP | RIGHT_EYE_GROUP);
                    let e = if rigid && rigid_by_nodes { 0.0 } else { a.distance(*b) };
                    sum += f64::from(e);
                    if truth[v].distance(neutral[v]) > moved {
                        sum_moved += f64::from(e);
                        n_moved += 1;
                    }
                    max = max.max(e);
                }
                Ok((
                    (sum / neutral.len().max(1) as f64) as f32,
                    (sum_moved / n_moved.max(1) as f64) as f32,
                    max,
                ))
            })
            .collect::<Result<_, Error>>()?;
        Ok(ShapeError {
            mean_all: per_frame.iter().map(|x| x.0).collect(),
            mean_moved: per_frame.iter().map(|x| x.1).collect(),
            max: per_frame.iter().map(|x| x.2).collect(),
        })
    }
}
