//! Landmarks from the mesh's own openings: where the lips end at a boundary loop (a mouth slit) and where the lids
//! end at one (an eye opening), the loop's corners and the middles of its upper and lower edges tell where the fitted
//! template's points belong. They are held in a second fit so that their neighbours follow them.

use glam::Vec3;
use hypoface_core::FeaturePointId;

use crate::fit::Landmark;
use crate::similarity::Similarity;
use crate::template::{Sample, Template, deformed};

/// The mesh's boundary loops in the template frame.
pub(crate) struct Openings {
    loops: Vec<Vec<Vec3>>,
}

impl Openings {
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]], to_template: &Similarity) -> Openings {
        let loops = crate::loops::boundary_loops(triangles)
            .into_iter()
            .filter(|lp| lp.len() >= 4)
            .map(|lp| lp.iter().map(|&i| to_template.apply(positions[i as usize])).collect())
            .collect();
        Openings { loops }
    }

    /// The loop whose centre is nearest `centre` among those `accept` takes (given its centre, its lowest- and
    /// highest-x points, its height).
    fn nearest(&self, centre: Vec3, accept: &dyn Fn(Vec3, Vec3, Vec3, f32) -> bool) -> Option<Opening<'_>> {
        self.loops
            .iter()
            .filter_map(|pts| {
                let c = pts.iter().copied().sum::<Vec3>() / pts.len() as f32;
                let lo = pts.iter().copied().min_by(|a, b| a.x.total_cmp(&b.x))?;
                let hi = pts.iter().copied().max_by(|a, b| a.x.total_cmp(&b.x))?;
                let top = pts.iter().map(|p| p.y).fold(f32::NEG_INFINITY, f32::max);
                let bottom = pts.iter().map(|p| p.y).fold(f32::INFINITY, f32::min);
                accept(c, lo, hi, top - bottom).then_some(((c - centre).length(), Opening { points: pts, lo, hi }))
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, o)| o)
    }
}

/// One boundary loop and its ends in x.
struct Opening<'a> {
    points: &'a [Vec3],
    lo: Vec3,
    hi: Vec3,
}

impl Opening<'_> {
    /// Where the loop crosses `x` above (`upper`) or below the line between its ends: the crossing farthest from
    /// that line on that side.
    fn crossing(&self, x: f32, upper: bool) -> Option<Vec3> {
        let line_y = |px: f32| {
            let t = ((px - self.lo.x) / (self.hi.x - self.lo.x).max(1e-6)).clamp(0.0, 1.0);
            self.lo.y + (self.hi.y - self.lo.y) * t
        };
        let n = self.points.len();
        (0..n)
            .filter_map(|i| {
                let (a, b) = (self.points[i], self.points[(i + 1) % n]);
                if (a.x - x) * (b.x - x) > 0.0 || a.x == b.x {
                    return None;
                }
                let t = (x - a.x) / (b.x - a.x);
                let p = a + (b - a) * t;
                let side = p.y - line_y(p.x);
                ((side > 0.0) == upper).then_some((side.abs(), p))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, p)| p)
    }
}

fn fitted(template: &Template, points: &[Vec3], name: &str) -> Option<(Sample, Vec3)> {
    let id: FeaturePointId = name.parse().ok()?;
    template
        .feature_samples
        .get(&id)
        .map(|s| (s.clone(), deformed(s, points)))
}

fn landmark(template: &Template, name: &str, target: Vec3, axes: Vec3) -> Option<Landmark> {
    let id: FeaturePointId = name.parse().ok()?;
    Some(Landmark {
        sample: template.feature_samples.get(&id)?.clone(),
        target,
        axes,
    })
}

/// The mouth's corners where the lips end at a slit (a boundary loop across the fitted lip line about as wide as
/// the fitted mouth), in width and height.
pub(crate) fn mouth_slit(template: &Template, openings: &Openings, points: &[Vec3]) -> Vec<Landmark> {
    let (Some((left_s, left)), Some((right_s, right)), Some((_, mid))) = (
        fitted(template, points, "2.4"),
        fitted(template, points, "2.5"),
        fitted(template, points, "2.2"),
    ) else {
        return Vec::new();
    };
    let width = (left.x - right.x).abs();
    let e = template.ens0_mm;
    let accept = |c: Vec3, lo: Vec3, hi: Vec3, height: f32| {
        let w = hi.x - lo.x;
        let near = (c.x - mid.x).abs() < 0.1 * e && (c.y - mid.y).abs() < 0.15 * e && (c.z - mid.z).abs() < 0.3 * e;
        near && w > 0.7 * width && w < 1.4 * width && height < 0.5 * w
    };
    let Some(slit) = openings.nearest(mid, &accept) else {
        return Vec::new();
    };
    let axes = Vec3::new(1.0, 1.0, 0.0);
    vec![
        Landmark {
            sample: left_s,
            target: slit.hi,
            axes,
        },
        Landmark {
            sample: right_s,
            target: slit.lo,
            axes,
        },
    ]
}

/// Each eye's corners (width and height) and the middles of its lids (height) where the lids end at an opening:
/// a boundary loop around the fitted eye, about as wide as the fitted corners are apart.
pub(crate) fn eye_openings(template: &Template, openings: &Openings, points: &[Vec3]) -> Vec<Landmark> {
    let mut out = Vec::new();
    // (outer corner, inner corner, upper lid, lower lid); the left eye (x > 0) has its outer corner at larger x.
    for (outer, inner, upper, lower, left) in [
        ("3.7", "3.11", "3.1", "3.3", true),
        ("3.12", "3.8", "3.2", "3.4", false),
    ] {
        let (Some((_, o)), Some((_, i))) = (fitted(template, points, outer), fitted(template, points, inner)) else {
            continue;
        };
        let width = (o.x - i.x).abs();
        let centre = (o + i) * 0.5;
        let accept = |c: Vec3, lo: Vec3, hi: Vec3, height: f32| {
            let w = hi.x - lo.x;
            let near = (c.x - centre.x).abs() < 0.25 * width
                && (c.y - centre.y).abs() < 0.25 * width
                && (c.z - centre.z).abs() < 0.5 * width;
            near && w > 0.6 * width && w < 1.5 * width && height < 0.9 * w
        };
        let Some(eye) = openings.nearest(centre, &accept) else {
            continue;
        };
        let (o_at, i_at) = if left { (eye.hi, eye.lo) } else { (eye.lo, eye.hi) };
        let corner_axes = Vec3::new(1.0, 1.0, 0.0);
        out.extend(landmark(template, outer, o_at, corner_axes));
        out.extend(landmark(template, inner, i_at, corner_axes));
        // The lids' middles at the fitted lids' own x.
        for (name, up) in [(upper, true), (lower, false)] {
            if let Some((_, at)) = fitted(template, points, name)
                && let Some(p) = eye.crossing(at.x, up)
            {
                out.extend(landmark(template, name, p, Vec3::new(0.0, 1.0, 0.0)));
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "test code")]

    use super::*;

    /// An ellipse of half-width 15 and half-height 5 about (30, 0, 70), tilted so that its right end is 2 lower.
    fn ellipse() -> Vec<Vec3> {
        (0..48)
            .map(|k| {
                let a = std::f32::consts::TAU * k as f32 / 48.0;
                let x = 15.0 * a.cos();
                Vec3::new(30.0 + x, 5.0 * a.sin() + x / 15.0, 70.0)
            })
            .collect()
    }

    #[test]
    fn an_openings_crossings_lie_on_its_upper_and_lower_edges() {
        let pts = ellipse();
        let o = Openings { loops: vec![pts] };
        let eye = o.nearest(Vec3::new(30.0, 0.0, 70.0), &|_, _, _, _| true).unwrap();
        assert!((eye.lo - Vec3::new(15.0, -1.0, 70.0)).length() < 1e-3, "{}", eye.lo);
        assert!((eye.hi - Vec3::new(45.0, 1.0, 70.0)).length() < 1e-3, "{}", eye.hi);
        // At the middle the polygon's edge lies within its chord's sag (0.02) of the ellipse.
        let up = eye.crossing(30.0, true).unwrap();
        let down = eye.crossing(30.0, false).unwrap();
        assert!((up.y - 5.0).abs() < 0.05 && (down.y + 5.0).abs() < 0.05, "{up} {down}");
        assert!(o.nearest(Vec3::ZERO, &|_, _, _, h| h > 20.0).is_none());
    }
}
