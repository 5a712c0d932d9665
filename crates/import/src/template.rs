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
        // The template is the default head at one level; its feature points are the default head's as it is made
        // and exported (two levels: `EXPORTED_FEATURE_POINTS`).
        let head = generate_with_levels(&HeadParams::default(), 1)?;
        let exported = exported_feature_points();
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
        let bound: Vec<Option<Sample>> = head
            .mesh
            .positions
            .iter()
            .enumerate()
            .map(|(k, p)| sample(&binding, k, *p))
            .collect();
        let triangles = head.mesh.all_triangles();
        let mut feature_points: BTreeMap<FeaturePointId, Vec3> =
            head.feature_points.iter().map(|(k, v)| (*k, v.position)).collect();
        let mut feature_samples = BTreeMap::new();
        for (k, v) in &head.feature_points {
            let Some(i) = v.vertex else { continue };
            let Some(Some(at_vertex)) = bound.get(i as usize) else {
                continue;
            };
            // A point on an edge loop (lips, lids, the nose's wings) is the same cage vertex at every level. The
            // others snap to the skin vertex nearest a reference position (brows, cheeks, jaw, ears, forehead, the
            // nose's sides), another vertex at each level — up to 4 mm from the exported head's at this one: they
            // are put where the exported head has them, on this one's skin, bound as their triangle's corners blend.
            // The Cupid's bow's peaks (between the border's vertices, `data/template-feature-points.tsv`) lie on
            // the border, where the upper lip's triangles meet the skin's.
            let parts: &[PartLabel] = if is_cupids_bow(k) {
                &[PartLabel::Skin, PartLabel::UpperLip]
            } else {
                &[PartLabel::Skin]
            };
            let moved = exported
                .get(k)
                .filter(|e| e.0 != Some(i))
                .and_then(|e| blended_sample(&bound, &triangles, &head.mesh.parts, parts, e.1, i));
            match moved {
                Some(s) => {
                    feature_points.insert(*k, s.position);
                    feature_samples.insert(*k, s);
                }
                None => {
                    feature_samples.insert(*k, at_vertex.clone());
                }
            }
        }
        Ok(Template {
            positions: head.mesh.positions.clone(),
            triangles,
            rigid_groups: head.mesh.rigid_groups.clone(),
            materials: head.materials(),
            bound,
            feature_samples,
            points,
            feature_points,
            parts: head.mesh.parts.clone(),
            net: head.net,
            face,
            rest,
            ens0_mm,
        })
    }
}

/// The default head's feature points as `hypoface-head-gen` makes and exports it (two subdivision levels, as
/// `assets/head.glb`): tab-separated lines of FDP, vertex (`-` for none), x, y, z (mm). Written by the test
/// `the_exported_feature_points_are_the_generators` with `HYPOFACE_UPDATE_TEMPLATE=1`, which fails where the
/// generator has changed them; read here instead of generating the two-level head (85 ms) at every import.
const EXPORTED_FEATURE_POINTS: &str = include_str!("../data/template-feature-points.tsv");

/// [`EXPORTED_FEATURE_POINTS`] read: vertex and position by FDP (a line that does not read is left out; the
/// test checks every line).
fn exported_feature_points() -> BTreeMap<FeaturePointId, (Option<u32>, Vec3)> {
    EXPORTED_FEATURE_POINTS
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
        .filter_map(|line| {
            let f: Vec<&str> = line.split('\t').collect();
            let [id, vertex, x, y, z] = f[..] else { return None };
            let vertex = if vertex == "-" {
                None
            } else {
                Some(vertex.parse().ok()?)
            };
            let p = Vec3::new(x.parse().ok()?, y.parse().ok()?, z.parse().ok()?);
            Some((id.parse().ok()?, (vertex, p)))
        })
        .collect()
}

/// The Cupid's bow's peaks (8.9, 8.10).
fn is_cupids_bow(id: &FeaturePointId) -> bool {
    id.group == 8 && matches!(id.index, 9 | 10)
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

/// The sample at the point of the template's surface closest to `target`: the closest triangle whose corners are
/// all of the `allowed` parts (plain skin; the upper lip too for the Cupid's bow) and bound, its corners' samples blended by the point's barycentric coordinates (the binding is
/// linear, so the blend deforms as the surface between them does). `vertex` names it (for the cues that hold it).
fn blended_sample(
    bound: &[Option<Sample>],
    triangles: &[[u32; 3]],
    parts: &[PartLabel],
    allowed: &[PartLabel],
    target: Vec3,
    vertex: u32,
) -> Option<Sample> {
    let corner = |v: u32| -> Option<&Sample> {
        parts
            .get(v as usize)
            .is_some_and(|p| allowed.contains(p))
            .then(|| bound.get(v as usize)?.as_ref())
            .flatten()
    };
    let (_, q, tri) = triangles
        .iter()
        .filter_map(|t| {
            let [a, b, c] = [corner(t[0])?, corner(t[1])?, corner(t[2])?];
            let q = crate::spatial::closest_on_triangle(target, a.position, b.position, c.position);
            Some(((q - target).length_squared(), q, [a, b, c]))
        })
        .min_by(|x, y| x.0.total_cmp(&y.0))?;
    let w = barycentric(q, tri[0].position, tri[1].position, tri[2].position);
    let mut weights: BTreeMap<u32, f32> = BTreeMap::new();
    let mut residual = Vec3::ZERO;
    for (s, b) in tri.iter().zip(w) {
        for (j, wj) in &s.weights {
            *weights.entry(*j).or_default() += b * wj;
        }
        residual += s.residual * b;
    }
    Some(Sample {
        vertex,
        position: q,
        weights: weights.into_iter().collect(),
        residual,
    })
}

/// Barycentric coordinates of `q` (on the triangle's plane) in triangle abc; a degenerate triangle gives its first
/// corner.
fn barycentric(q: Vec3, a: Vec3, b: Vec3, c: Vec3) -> [f32; 3] {
    let (ab, ac, aq) = (b - a, c - a, q - a);
    let (d00, d01, d11) = (ab.dot(ab), ab.dot(ac), ac.dot(ac));
    let (d20, d21) = (aq.dot(ab), aq.dot(ac));
    let det = d00 * d11 - d01 * d01;
    if det.abs() <= f32::EPSILON * d00.max(d11).powi(2) {
        return [1.0, 0.0, 0.0];
    }
    let v = (d11 * d20 - d01 * d21) / det;
    let w = (d00 * d21 - d01 * d20) / det;
    [1.0 - v - w, v, w]
}

/// A deformed sample: Σ wⱼ·Pⱼ + residual.
pub(crate) fn deformed(s: &Sample, points: &[Vec3]) -> Vec3 {
    s.weights.iter().fold(s.residual, |acc, (j, w)| {
        acc + points.get(*j as usize).copied().unwrap_or(Vec3::ZERO) * *w
    })
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    #[test]
    fn barycentric_coordinates_rebuild_the_point() {
        let (a, b, c) = (
            Vec3::new(0.0, 0.0, 0.0),
            Vec3::new(4.0, 0.0, 1.0),
            Vec3::new(0.0, 3.0, 2.0),
        );
        let w = barycentric(a * 0.2 + b * 0.5 + c * 0.3, a, b, c);
        for (got, want) in w.iter().zip([0.2, 0.5, 0.3]) {
            assert!((got - want).abs() < 1e-5, "{w:?}");
        }
        assert_eq!(barycentric(Vec3::ONE, a, a, a), [1.0, 0.0, 0.0]);
    }

    /// The template's feature points are the exported default head's (two levels): on the edge loops the same
    /// vertices, the others at the exported head's points (each within what the second level's smoothing moves the
    /// surface), and each sample, deformed by the
    /// template's own neutral net, lands on its point.
    #[test]
    fn the_exported_feature_points_are_the_generators() {
        let head = hypoface_head_gen::generate(&HeadParams::default()).unwrap();
        let mut text = String::from(
            "# The default head's feature points as hypoface-head-gen exports it (two levels): FDP, vertex, x, y, z (mm).\n\
             # Written by HYPOFACE_UPDATE_TEMPLATE=1 cargo test -p hypoface-import --lib the_exported_feature_points.\n",
        );
        // The Cupid's bow's peaks where the border's curve has them, not at its highest vertex.
        let bow: BTreeMap<FeaturePointId, Vec3> = crate::test_heads::cupids_bow(&head, &head.mesh.positions)
            .into_iter()
            .collect();
        let want = |id: &FeaturePointId, p: &hypoface_head_gen::FeaturePoint| match bow.get(id) {
            Some(b) => (None, *b),
            None => (p.vertex, p.position),
        };
        for (id, p) in &head.feature_points {
            let (vertex, position) = want(id, p);
            let v = vertex.map_or("-".to_string(), |v| v.to_string());
            text.push_str(&format!("{id}\t{v}\t{}\t{}\t{}\n", position.x, position.y, position.z));
        }
        if std::env::var_os("HYPOFACE_UPDATE_TEMPLATE").is_some() {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/template-feature-points.tsv");
            std::fs::write(path, &text).unwrap();
        }
        assert_eq!(
            EXPORTED_FEATURE_POINTS, text,
            "the generator's feature points changed: run with HYPOFACE_UPDATE_TEMPLATE=1"
        );
        let read = exported_feature_points();
        assert_eq!(read.len(), head.feature_points.len());
        for (id, p) in &head.feature_points {
            assert_eq!(read[id], want(id, p), "{id}");
        }
        assert_eq!(bow.len(), 2);
    }

    #[test]
    fn the_templates_feature_points_are_the_exported_heads() {
        let t = Template::new().unwrap();
        let exported = hypoface_head_gen::generate(&HeadParams::default()).unwrap();
        let mut moved = 0;
        let bow: BTreeMap<FeaturePointId, Vec3> = crate::test_heads::cupids_bow(&exported, &exported.mesh.positions)
            .into_iter()
            .collect();
        for (id, s) in &t.feature_samples {
            let e = bow.get(id).copied().unwrap_or(exported.feature_points[id].position);
            let p = t.feature_points[id];
            // Apart by what the second level's smoothing moves the surface (the chin's bottom most, 1 mm).
            assert!((p - e).length() < 0.025 * t.ens0_mm, "{id}: {p} against {e}");
            assert!((deformed(s, &t.points) - p).length() < 1e-3, "{id}");
            moved += usize::from(s.position != t.positions[s.vertex as usize]);
        }
        // Brows, cheeks, the jaw's sides, ears, forehead and back, the nose's sides: 26 (the others snap to a
        // vertex both levels share); the Cupid's bow's peaks, 2.
        assert!(moved >= 20, "{moved}");
    }
}
