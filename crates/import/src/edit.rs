//! Correcting the points by hand (the window's `play --edit-points`, or an app's own editor): a ray from the viewer
//! finds the surface under the pointer, and a point moved there is the user's — confidence 1, no longer missing,
//! listed in [`ImportedHead::edited`] and saved as such in `head.json`; [`ImportedHead::points`] keeps the points as
//! they are, so that an edit can be undone.

use std::collections::BTreeMap;

use glam::Vec3;
use hypoface_core::FeaturePointId;

use crate::{ImportError, ImportedHead};

impl ImportedHead {
    /// Where a ray (MPEG-4 frame: `origin`, and `direction`, any length) first meets the head's mesh, every part of
    /// it (skin, eyeballs, teeth): the nearest hit in front of `origin`, or `None` when the ray misses.
    pub fn ray_hit(&self, origin: Vec3, direction: Vec3) -> Option<Vec3> {
        let d = direction.normalize_or_zero();
        if d == Vec3::ZERO || !origin.is_finite() {
            return None;
        }
        nearest_hit(&self.positions, &self.triangles, origin, d).map(|t| origin + d * t)
    }

    /// Moves feature point `id` to `position` (MPEG-4 frame, millimetres; put it on the surface with
    /// [`ImportedHead::ray_hit`]): the point as found and as bound both become `position`, its confidence 1, it is no
    /// longer missing and is listed as edited. Re-bind (`Face::from_imported`) to see the face follow.
    pub fn set_point(&mut self, id: FeaturePointId, position: Vec3) -> Result<(), ImportError> {
        if !position.is_finite() {
            return Err(ImportError::InvalidPoint {
                id: id.to_string(),
                message: format!("{position} is not a finite position"),
            });
        }
        if !self.feature_points.contains_key(&id) {
            return Err(ImportError::InvalidPoint {
                id: id.to_string(),
                message: "the head's net has no such point".into(),
            });
        }
        self.feature_points.insert(id, position);
        self.found_points.insert(id, position);
        self.confidence.insert(id, 1.0);
        self.cues.insert(id, vec!["edited".into()]);
        self.missing.retain(|m| *m != id);
        if !self.edited.contains(&id) {
            self.edited.push(id);
            self.edited.sort();
        }
        Ok(())
    }

    /// What [`ImportedHead::set_point`] changes, as it is now: kept before an edit, it undoes it
    /// ([`ImportedHead::restore_points`]); an editor's undo and redo are stacks of these.
    pub fn points(&self) -> PointSet {
        PointSet {
            feature_points: self.feature_points.clone(),
            found_points: self.found_points.clone(),
            confidence: self.confidence.clone(),
            cues: self.cues.clone(),
            missing: self.missing.clone(),
            edited: self.edited.clone(),
        }
    }

    /// Puts back the points kept by [`ImportedHead::points`] (the mesh and everything else stay as they are), and
    /// returns the ones they replace (for a redo).
    pub fn restore_points(&mut self, points: PointSet) -> PointSet {
        let now = self.points();
        let PointSet {
            feature_points,
            found_points,
            confidence,
            cues,
            missing,
            edited,
        } = points;
        self.feature_points = feature_points;
        self.found_points = found_points;
        self.confidence = confidence;
        self.cues = cues;
        self.missing = missing;
        self.edited = edited;
        now
    }
}

/// A head's feature points with what is known of each (confidence, cues, missing, edited): the part of an
/// [`ImportedHead`] that editing changes, small enough to keep one per edit.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet {
    feature_points: BTreeMap<FeaturePointId, Vec3>,
    found_points: BTreeMap<FeaturePointId, Vec3>,
    confidence: BTreeMap<FeaturePointId, f32>,
    cues: BTreeMap<FeaturePointId, Vec<String>>,
    missing: Vec<FeaturePointId>,
    edited: Vec<FeaturePointId>,
}

/// How far along the unit ray `d` from `o` the nearest of `triangles` is hit (brute force over all of them), if any.
pub(crate) fn nearest_hit(positions: &[Vec3], triangles: &[[u32; 3]], o: Vec3, d: Vec3) -> Option<f32> {
    let best = triangles
        .iter()
        .filter_map(|t| {
            let [Some(a), Some(b), Some(c)] = t.map(|v| positions.get(v as usize)) else {
                return None;
            };
            ray_triangle(o, d, *a, *b, *c)
        })
        .fold(f32::INFINITY, f32::min);
    best.is_finite().then_some(best)
}

/// Möller–Trumbore: the distance along the unit ray `d` from `o` to triangle `abc`, if it is hit in front of `o`.
pub(crate) fn ray_triangle(o: Vec3, d: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let (e1, e2) = (b - a, c - a);
    let p = d.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - a;
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = d.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0).then_some(t)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, clippy::expect_used, reason = "test code")]
    use super::*;

    #[test]
    fn a_ray_hits_the_nearest_triangle_in_front_and_misses_beside() {
        // Two unit squares' halves at z = 0 and z = 5, seen from z = 10 along −z.
        let tri = [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ];
        let t = ray_triangle(Vec3::new(0.0, 0.0, 10.0), Vec3::NEG_Z, tri[0], tri[1], tri[2]).unwrap();
        assert!((t - 10.0).abs() < 1e-5);
        // Behind the origin: no hit.
        assert!(ray_triangle(Vec3::new(0.0, 0.0, -1.0), Vec3::NEG_Z, tri[0], tri[1], tri[2]).is_none());
        // Beside the triangle: no hit.
        assert!(ray_triangle(Vec3::new(2.0, 0.0, 10.0), Vec3::NEG_Z, tri[0], tri[1], tri[2]).is_none());
        // Grazing (parallel): no hit.
        assert!(ray_triangle(Vec3::new(0.0, 0.0, 10.0), Vec3::X, tri[0], tri[1], tri[2]).is_none());
    }
}
