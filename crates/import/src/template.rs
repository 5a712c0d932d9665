//! The template: the default head (one Catmull–Clark level), bound to the standard net, whose feature points are
//! known by construction. The importer fits it to the imported mesh and reads the feature points off the fit.

use std::collections::BTreeMap;

use glam::Vec3;
use hypoface_core::{Binding, FaceNet, FeaturePointId, NO_PATCH, PartLabel};
use hypoface_head_gen::{HeadParams, generate_with_levels};

use crate::ImportError;

/// A template vertex that takes part in the fit: its index, its neutral position and its linear binding.
#[derive(Clone, Debug)]
pub(crate) struct Sample {
    pub vertex: u32,
    pub position: Vec3,
    /// (net point, weight) pairs: the deformed position is Σ wⱼ·Pⱼ + residual.
    pub weights: Vec<(u32, f32)>,
    pub residual: Vec3,
}

/// The template head.
pub(crate) struct Template {
    pub net: FaceNet,
    /// The net's neutral points (template frame: MPEG-4 axes, millimetres, origin between the pupils).
    pub points: Vec<Vec3>,
    pub feature_points: BTreeMap<FeaturePointId, Vec3>,
    pub parts: Vec<PartLabel>,
    /// The skin of the face's front (brows to chin, between the outer eye corners and a little beyond, in front of
    /// the ears): present on every head, mask or avatar.
    pub face: Vec<Sample>,
    /// The rest of the skin (scalp, back of the head, neck).
    pub rest: Vec<Sample>,
    /// Every template vertex (the donor of parts a head lacks), with its rigid group, material and, where bound,
    /// its binding.
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    pub rigid_groups: Vec<u32>,
    pub materials: Vec<[f32; 4]>,
    pub bound: Vec<Option<Sample>>,
    /// The bound template vertices the feature points sit on.
    pub feature_samples: BTreeMap<FeaturePointId, Sample>,
    /// ENS0 (eye–nose separation) of the template, mm.
    pub ens0_mm: f32,
}

impl Template {
    pub fn new() -> Result<Template, ImportError> {
        let head = generate_with_levels(&HeadParams::default(), 1)?;
        let binding = head.bind()?;
        let points = head.neutral_points()?;
        let fp = |n: &str| -> Vec3 {
            n.parse::<FeaturePointId>()
                .ok()
                .and_then(|id| head.feature_points.get(&id))
                .map_or(Vec3::ZERO, |p| p.position)
        };
        let (chin, brow, eye_l, eye_r, nose) = (fp("2.1"), fp("4.3"), fp("3.7"), fp("3.12"), fp("9.15"));
        let half_width = (eye_l.x - eye_r.x) * 0.5;
        let ens0_mm = ((fp("3.5") + fp("3.6")) * 0.5 - nose).y.abs();
        let mut face = Vec::new();
        let mut rest = Vec::new();
        for (k, p) in head.mesh.positions.iter().enumerate() {
            let part = head.mesh.parts[k];
            if !matches!(
                part,
                PartLabel::Skin
                    | PartLabel::UpperLip
                    | PartLabel::LowerLip
                    | PartLabel::UpperEyelid
                    | PartLabel::LowerEyelid
            ) {
                continue;
            }
            let Some(s) = sample(&binding, k, *p) else { continue };
            let front =
                p.x.abs() < half_width * 1.15 && p.y > chin.y - 20.0 && p.y < brow.y + 12.0 && p.z > eye_l.z - 12.0;
            if front { face.push(s) } else { rest.push(s) }
        }
        let feature_samples = head
            .feature_points
            .iter()
            .filter_map(|(k, v)| {
                let i = v.vertex? as usize;
                Some((*k, sample(&binding, i, *head.mesh.positions.get(i)?)?))
            })
            .collect();
        let bound = head
            .mesh
            .positions
            .iter()
            .enumerate()
            .map(|(k, p)| sample(&binding, k, *p))
            .collect();
        Ok(Template {
            positions: head.mesh.positions.clone(),
            triangles: head.mesh.all_triangles(),
            rigid_groups: head.mesh.rigid_groups.clone(),
            materials: head.materials(),
            bound,
            feature_samples,
            points,
            feature_points: head.feature_points.iter().map(|(k, v)| (*k, v.position)).collect(),
            parts: head.mesh.parts.clone(),
            net: head.net,
            face,
            rest,
            ens0_mm,
        })
    }
}

fn sample(binding: &Binding, k: usize, position: Vec3) -> Option<Sample> {
    let r = binding.records.get(k)?;
    if r.patch == NO_PATCH {
        return None;
    }
    let first = r.first_weight as usize;
    let weights = binding
        .weights
        .get(first..first + r.weight_count as usize)?
        .iter()
        .map(|w| (w.point, w.weight))
        .collect();
    Some(Sample {
        vertex: k as u32,
        position,
        weights,
        residual: Vec3::from_array(r.residual),
    })
}

/// A deformed sample: Σ wⱼ·Pⱼ + residual.
pub(crate) fn deformed(s: &Sample, points: &[Vec3]) -> Vec3 {
    s.weights.iter().fold(s.residual, |acc, (j, w)| {
        acc + points.get(*j as usize).copied().unwrap_or(Vec3::ZERO) * *w
    })
}
