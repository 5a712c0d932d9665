//! Landmarks from the mesh's own cues, held in a second fit so that their neighbours follow them: where the lips end
//! at a boundary loop (a mouth slit) and where the lids end at one (an eye opening), the loop's corners and the
//! middles of its upper and lower edges; where the lips are joined, the midline profile's extrema (the mouth's cleft,
//! the chin), a filled mouth's flat membrane and the subnasale, and the pits that folded mouth corners make in a
//! depth map; where an eye opening is welded towards its corners, the fissure's groove and the eye's height (from
//! the eyeball, or from the narrower opening where there is no eyeball); where the eyes are filled, the pits of their
//! inner corners and the creases where the fill meets the lids.

use glam::Vec3;
use hypoface_core::FeaturePointId;

use crate::depth_map::DepthMap;
use crate::fit::Landmark;
use crate::similarity::Similarity;
use crate::template::{Sample, Template, deformed};

/// The mesh's boundary loops in the template frame, each marked whether it was closed only across a broken edge.
pub(crate) struct Openings {
    loops: Vec<(Vec<Vec3>, bool)>,
}

impl Openings {
    /// The closed loops, and the open chains whose ends lie within three of their median edges of each other (a
    /// rim broken at one edge that two triangles share, as a re-meshed file's slivers leave), closed.
    pub fn new(positions: &[Vec3], triangles: &[[u32; 3]], to_template: &Similarity) -> Openings {
        let (closed, open) = crate::loops::boundary_walks(triangles);
        let at = |i: &u32| positions.get(*i as usize).map(|p| to_template.apply(*p));
        let nearly_closed = open.into_iter().filter(|chain| {
            let pts: Vec<Vec3> = chain.iter().filter_map(at).collect();
            let mut edges: Vec<f32> = pts.windows(2).map(|w| (w[1] - w[0]).length()).collect();
            edges.sort_by(f32::total_cmp);
            match (edges.get(edges.len() / 2), pts.first(), pts.last()) {
                (Some(m), Some(a), Some(b)) => (*b - *a).length() <= 3.0 * m,
                _ => false,
            }
        });
        let loops = closed
            .into_iter()
            .map(|lp| (lp, false))
            .chain(nearly_closed.map(|lp| (lp, true)))
            .filter(|(lp, _)| lp.len() >= 4)
            .map(|(lp, broken)| (lp.iter().filter_map(at).collect(), broken))
            .collect();
        Openings { loops }
    }

    /// The loop whose centre is nearest `centre` among those `accept` takes (given its centre, its lowest- and
    /// highest-x points, its height); `whole`: only loops closed all round.
    fn nearest(
        &self,
        centre: Vec3,
        whole: bool,
        accept: &dyn Fn(Vec3, Vec3, Vec3, f32) -> bool,
    ) -> Option<Opening<'_>> {
        self.loops
            .iter()
            .filter(|(_, broken)| !(whole && *broken))
            .filter_map(|(pts, _)| {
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

/// How far in from an opening's end (ENS0, in x) its two edges are taken for the wedge they close in, the fewest
/// loop points each edge needs there (the end among them), the least difference of their slopes, and how far past
/// the end the wedge's tip may lie. The reach was chosen on the re-meshed test heads' slits (19 of them, not h24,
/// w34 and those made after): their ends lay a median 0.0096 ENS0 short of the truth's corners, the tips 0.0032
/// from it at 0.06 (with the end point left out of the edges' points: 0.0040 at 0.05, 0.0054 at 0.06, 0.0119 at
/// 0.08, and w28 and w30 missed again).
const WEDGE_REACH_ENS0: f32 = 0.06;
const WEDGE_LEAST_POINTS: usize = 3;
const WEDGE_LEAST_SPREAD: f32 = 0.05;
const WEDGE_MOST_PAST_ENS0: f32 = 0.03;

impl Opening<'_> {
    /// The opening's end on one side (`side`: +1 its highest-x end, −1 its lowest) where its edges meet: where the
    /// straight lines through its upper and lower edge's last [`WEDGE_REACH_ENS0`] (the loop's points from the end
    /// point along each way round, the end point among them; least squares in x and y) cross, where that lies past
    /// the end point (by at most [`WEDGE_MOST_PAST_ENS0`]); else the end point. A re-meshed mesh closes a slit's
    /// wedge where its edges come nearer than its facets, a little short of the tip (0.3–0.9 mm on the test heads'
    /// 2 mm facets), with a blunt end; z is the end point's.
    fn wedge_tip(&self, side: f32, e: f32) -> Vec3 {
        let n = self.points.len();
        let end = if side > 0.0 { self.hi } else { self.lo };
        let Some(k) = self.points.iter().position(|p| *p == end) else {
            return end;
        };
        let reach = WEDGE_REACH_ENS0 * e;
        // One edge: the loop's points from the end on, one way round, while within reach of it in x.
        let edge = |step: usize| -> Option<(f32, f32)> {
            let pts: Vec<Vec3> = (0..n)
                .map(|i| self.points[(k + i * step) % n])
                .take_while(|p| side * (end.x - p.x) <= reach && side * (end.x - p.x) >= -1e-6)
                .collect();
            (pts.len() >= WEDGE_LEAST_POINTS).then_some(())?;
            // y = a·x + b, least squares.
            let m = pts.len() as f32;
            let (sx, sy) = pts.iter().fold((0.0, 0.0), |(x, y), p| (x + p.x, y + p.y));
            let (mx, my) = (sx / m, sy / m);
            let (sxx, sxy) = pts.iter().fold((0.0, 0.0), |(xx, xy), p| {
                (xx + (p.x - mx).powi(2), xy + (p.x - mx) * (p.y - my))
            });
            (sxx > 1e-9).then_some(())?;
            let a = sxy / sxx;
            Some((a, my - a * mx))
        };
        let (Some((a1, b1)), Some((a2, b2))) = (edge(1), edge(n - 1)) else {
            return end;
        };
        if (a1 - a2).abs() < WEDGE_LEAST_SPREAD {
            return end;
        }
        let x = (b2 - b1) / (a1 - a2);
        let past = side * (x - end.x);
        if !(0.0..=WEDGE_MOST_PAST_ENS0 * e).contains(&past) {
            return end;
        }
        Vec3::new(x, a1 * x + b1, end.z)
    }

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
        cue: "",
    })
}

/// The landmarks, each marked as placed by `cue`.
pub(crate) fn cue(cue: &'static str, landmarks: Vec<Landmark>) -> Vec<Landmark> {
    landmarks.into_iter().map(|l| Landmark { cue, ..l }).collect()
}

/// The mouth's corners where the lips end at a slit (a boundary loop across the fitted lip line about as wide as
/// the fitted mouth): the inner ones (2.4, 2.5) at the slit's ends ([`Opening::wedge_tip`]: where its edges meet,
/// past a re-meshed slit's last vertex), in width and height; the outer ones (8.3, 8.4)
/// as far out and up from them as the template's are from its own inner corners, on the surface (the front-most
/// one there, `positions` and `triangles` in the template frame through `to_template`). Full lips round a slit
/// fall steeply at their sides into the fold where they meet the cheek, and their outer corners lie down that side
/// (w28: 6 mm behind the slit's end, 1.6 mm out); the fit kept them at the lips' front. The contours' midpoints
/// halfway to these corners.
pub(crate) fn mouth_slit(
    template: &Template,
    openings: &Openings,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
) -> Vec<Landmark> {
    let Some(slit) = find_slit(template, openings, points) else {
        return Vec::new();
    };
    let axes = Vec3::new(1.0, 1.0, 0.0);
    let e = template.ens0_mm;
    let (left, right) = (slit.wedge_tip(1.0, e), slit.wedge_tip(-1.0, e));
    let mut out: Vec<Landmark> = [("2.4", left), ("2.5", right)]
        .iter()
        .filter_map(|(n, p)| landmark(template, n, *p, axes))
        .collect();
    let outer = [("2.4", "8.3", left), ("2.5", "8.4", right)].map(|(inner, outer, at)| {
        let p = slit_outer_corner(template, positions, triangles, to_template, inner, outer, at)?;
        out.extend(landmark(template, outer, p, Vec3::ONE));
        Some(p.x)
    });
    out.extend(contour_midpoints(template, points, left, right, outer));
    out
}

/// The outer corner (`outer`) beside a slit's end `at` (template frame), where the template's `inner` corner is:
/// offset as the template's own, on the front-most surface there.
fn slit_outer_corner(
    template: &Template,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    inner: &str,
    outer: &str,
    at: Vec3,
) -> Option<Vec3> {
    let offset = neutral(template, outer)? - neutral(template, inner)?;
    let (x, y) = (at.x + offset.x, at.y + offset.y);
    // A map of the one cell there.
    let map = DepthMap::new(
        positions,
        triangles,
        to_template,
        (x, y),
        (x, y),
        0.001 * template.ens0_mm,
    );
    map.depth_at(x, y).map(|z| Vec3::new(x, y, z))
}

/// The slit between the lips: the boundary loop across the fitted lip line about as wide as the fitted mouth.
fn find_slit<'a>(template: &Template, openings: &'a Openings, points: &[Vec3]) -> Option<Opening<'a>> {
    let (Some((_, left)), Some((_, right)), Some((_, mid))) = (
        fitted(template, points, "2.4"),
        fitted(template, points, "2.5"),
        fitted(template, points, "2.2"),
    ) else {
        return None;
    };
    let width = (left.x - right.x).abs();
    let e = template.ens0_mm;
    let accept = |c: Vec3, lo: Vec3, hi: Vec3, height: f32| {
        let w = hi.x - lo.x;
        let near = (c.x - mid.x).abs() < 0.1 * e && (c.y - mid.y).abs() < 0.15 * e && (c.z - mid.z).abs() < 0.3 * e;
        near && w > 0.7 * width && w < 1.4 * width && height < 0.5 * w
    };
    // A broken rim is not taken for the mouth: a welded mouth's rim behind its lips (where their inner faces meet
    // the mouth's inside) breaks where the weld's slivers double an edge, and cutting that mouth open along its lip
    // line seals it, where taking the broken rim for a slit did not (h10: 0/253 bilabials showing nothing).
    openings.nearest(mid, true, &accept)
}

/// The lip contours' midpoints halfway to the mouth's corners where no slit or fill rim gave them: the corners
/// as `corners` hold them (a folded mouth's pits), else as fitted.
pub(crate) fn midpoints_to_corners(template: &Template, points: &[Vec3], corners: &[Landmark]) -> Vec<Landmark> {
    let corner = |name: &str| -> Option<Vec3> {
        let s = name.parse().ok().and_then(|id| template.feature_samples.get(&id))?;
        corners
            .iter()
            .find(|l| l.sample.vertex == s.vertex)
            .map(|l| l.target)
            .or_else(|| fitted(template, points, name).map(|(_, p)| p))
    };
    match (corner("2.4"), corner("2.5")) {
        (Some(left), Some(right)) => contour_midpoints(template, points, left, right, [None; 2]),
        _ => Vec::new(),
    }
}

/// How far a lip contour's midpoint lies from its middle to its corner, in width: halfway (ISO/IEC 14496-2 Annex C).
const MIDPOINT_SHARE: f32 = 0.5;

/// The lip contours' midpoints as ISO/IEC 14496-2 Annex C defines them (2.6 the midpoint of the inner upper
/// contour's middle 2.2 and its corner 2.4, 8.5 of 8.1 and 8.3 on the outer one, and so on): each halfway in width
/// between its middle (as fitted) and its corner (`left`, `right`: the inner corners found; the outer contour's
/// corners 8.3, 8.4 where `outer` gives their width (left, right), else moved in width as far as the inner ones from
/// their fitted places), its height and depth left to the fit. The template's own points are its loop's vertices
/// nearest those (0.43 of the way on its mouth), so the fit alone would keep them short of the middle of a mouth,
/// and more so of a wide one.
fn contour_midpoints(
    template: &Template,
    points: &[Vec3],
    left: Vec3,
    right: Vec3,
    outer: [Option<f32>; 2],
) -> Vec<Landmark> {
    let f = |n: &str| fitted(template, points, n).map(|(_, p)| p);
    let mut out = Vec::new();
    for (corner, found, outer_corner, outer_found, [inner_up, inner_down, outer_up, outer_down]) in [
        ("2.4", left, "8.3", outer[0], ["2.6", "2.8", "8.5", "8.7"]),
        ("2.5", right, "8.4", outer[1], ["2.7", "2.9", "8.6", "8.8"]),
    ] {
        let (Some(c), Some(oc)) = (f(corner), f(outer_corner)) else {
            continue;
        };
        let outer_x = outer_found.unwrap_or(oc.x + (found.x - c.x));
        for (name, middle, corner_x) in [
            (inner_up, "2.2", found.x),
            (inner_down, "2.3", found.x),
            (outer_up, "8.1", outer_x),
            (outer_down, "8.2", outer_x),
        ] {
            if let (Some(p), Some(m)) = (f(name), f(middle)) {
                let x = m.x + (corner_x - m.x) * MIDPOINT_SHARE;
                out.extend(landmark(template, name, Vec3::new(x, p.y, p.z), Vec3::X));
            }
        }
    }
    out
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
        let Some(eye) = openings.nearest(centre, false, &accept) else {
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

/// The depth map's step around a mouth corner, a pit's least prominence and its reach, in ENS0.
const PIT_STEP_ENS0: f32 = 0.01;
const PIT_PROMINENCE_ENS0: f32 = 0.015;
const PIT_REACH_ENS0: f32 = 0.15;

/// The mouth's corners where the lips are joined and end in a fold (a mask's or a scan's mouth corners, folded in
/// deeper than the lips and cheeks beside them): the deepest pit of the depth map around each fitted corner
/// (between 0.7 and 1.3 times its distance from the midline, within 0.15 ENS0 of its height), in all three axes;
/// the outer lip contour's corners (8.3, 8.4) move as far with them.
/// A mouth whose lips meet without a fold (the surface going smoothly back past the corners) gives none.
pub(crate) fn mouth_corner_pits(
    template: &Template,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
) -> Vec<Landmark> {
    let e = template.ens0_mm;
    let mut out = Vec::new();
    for (name, outer) in [("2.4", "8.3"), ("2.5", "8.4")] {
        let Some((_, corner)) = fitted(template, points, name) else {
            continue;
        };
        let (near, far) = (corner.x * 0.7, corner.x * 1.3);
        let window = (
            (near.min(far), corner.y - 0.15 * e),
            (near.max(far), corner.y + 0.15 * e),
        );
        let Some(pit) = deepest_pit(template, positions, triangles, to_template, window) else {
            continue;
        };
        out.extend(landmark(template, name, pit, Vec3::ONE));
        // The outer lip contour's corner goes into the fold with it.
        if let Some((_, o)) = fitted(template, points, outer) {
            out.extend(landmark(template, outer, o + (pit - corner), Vec3::ONE));
        }
    }
    out
}

/// The deepest pit of the depth map over a window ((x, y) low and high corners, template frame).
fn deepest_pit(
    template: &Template,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    (lo, hi): ((f32, f32), (f32, f32)),
) -> Option<Vec3> {
    let e = template.ens0_mm;
    DepthMap::new(positions, triangles, to_template, lo, hi, PIT_STEP_ENS0 * e)
        .row_pits(PIT_PROMINENCE_ENS0 * e, PIT_REACH_ENS0 * e)
        .into_iter()
        .min_by(|a, b| a.z.total_cmp(&b.z))
}

/// The inner eye corners of filled eyes (a mask's or a scan's: the face's own surface runs between the lids, with no
/// hole and no eyeball seen there): the deepest pit of the face's depth map between the nose and the fitted eye's
/// middle (from 0.3 eye widths inside the fitted inner corner to the eye's centre, within 0.15 ENS0 of the corner's
/// height), where the nose's side meets the eye, in all three axes. `face` is the face's connected piece of the mesh
/// (eyeballs are pieces of their own); `filled` says which eyes are (left, right: [`filled_eyes`]).
pub(crate) fn eye_corner_pits(
    template: &Template,
    positions: &[Vec3],
    face: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
    filled: [bool; 2],
) -> Vec<Landmark> {
    let e = template.ens0_mm;
    let mut out = Vec::new();
    for ((outer, inner), _) in [("3.7", "3.11"), ("3.12", "3.8")]
        .into_iter()
        .zip(filled)
        .filter(|(_, f)| *f)
    {
        let (Some((_, o)), Some((_, i))) = (fitted(template, points, outer), fitted(template, points, inner)) else {
            continue;
        };
        let (from, to) = (i.x - (o.x - i.x) * 0.3, (o.x + i.x) * 0.5);
        let window = ((from.min(to), i.y - 0.15 * e), (from.max(to), i.y + 0.15 * e));
        if let Some(pit) = deepest_pit(template, positions, face, to_template, window) {
            out.extend(landmark(template, inner, pit, Vec3::ONE));
        }
    }
    out
}

/// A filled eye's lid margins: the crease's least turn (slope change) and its reach (ENS0).
const LID_CREASE_TURN: f32 = 0.1;
const LID_CREASE_REACH_ENS0: f32 = 0.03;

/// The lid margins (3.1–3.4) of filled eyes, where the face's surface runs between the lids as on a mask or a scan:
/// on a vertical section through each fitted lid, the sharpest crease (the fill, lying back between the lids,
/// meets each lid in a fold) between the eye's middle and a quarter of the fitted lids' distance past the fitted
/// lid, in height and depth; on the eyes `filled` names (left, right: [`filled_eyes`]).
pub(crate) fn filled_eye_lids(
    template: &Template,
    positions: &[Vec3],
    face: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
    filled: [bool; 2],
    corners: &[Landmark],
) -> Vec<Landmark> {
    let e = template.ens0_mm;
    let mut out = Vec::new();
    let eyes = [("3.7", "3.11", "3.1", "3.3"), ("3.12", "3.8", "3.2", "3.4")];
    for ((outer, inner, upper, lower), _) in eyes.into_iter().zip(filled).filter(|(_, f)| *f) {
        let (Some((_, o)), Some((_, i)), Some((_, u)), Some((_, l))) = (
            fitted(template, points, outer),
            fitted(template, points, inner),
            fitted(template, points, upper),
            fitted(template, points, lower),
        ) else {
            continue;
        };
        let (middle, apart) = ((u.y + l.y) * 0.5, (u.y - l.y).abs());
        // The corners as other cues found them (the inner's pit), else as fitted.
        let corner = |name: &str, fitted_at: Vec3| {
            let id: Option<FeaturePointId> = name.parse().ok();
            corners
                .iter()
                .find(|c| {
                    id.and_then(|id| template.feature_samples.get(&id))
                        .is_some_and(|s| s.vertex == c.sample.vertex)
                })
                .map_or(fitted_at, |c| c.target)
        };
        let (o, i) = (corner(outer, o), corner(inner, i));
        for (name, at, span) in [
            (upper, u, (middle, u.y + 0.25 * apart)),
            (lower, l, (l.y - 0.25 * apart, middle)),
        ] {
            // In width, the lid's middle keeps the template's share of the way between the corners (it lies over
            // the pupil).
            let x = match (
                neutral(template, name),
                neutral(template, outer),
                neutral(template, inner),
            ) {
                (Some(t), Some(t_o), Some(t_i)) if (t_o.x - t_i.x).abs() > 1e-3 => {
                    i.x + (o.x - i.x) * (t.x - t_i.x) / (t_o.x - t_i.x)
                }
                _ => at.x,
            };
            let reach = LID_CREASE_REACH_ENS0 * e;
            let section = Profile::section(
                positions,
                face,
                to_template,
                x,
                span.1 + 2.0 * reach,
                span.0 - 2.0 * reach,
                PROFILE_STEP_ENS0 * e,
            );
            if let Some(p) = section.crease(span, reach, LID_CREASE_TURN) {
                out.extend(landmark(template, name, Vec3::new(x, p.y, p.z), Vec3::ONE));
            }
        }
    }
    out
}

/// Which eyes (left, right) are filled, as a mask's or a scan's are: across the fitted eye the face's own surface is
/// there, no deeper than 0.3 ENS0 behind its corners (an opening shows a hole, or the inside of the head through
/// it). Eyes with an opening (in `found`) are not. `face` is the face's connected piece of the mesh.
pub(crate) fn filled_eyes(
    template: &Template,
    positions: &[Vec3],
    face: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
    found: &[Landmark],
) -> [bool; 2] {
    let e = template.ens0_mm;
    [("3.7", "3.11"), ("3.12", "3.8")].map(|(outer, inner)| {
        let (Some((sample, o)), Some((_, i))) = (fitted(template, points, outer), fitted(template, points, inner))
        else {
            return false;
        };
        if found.iter().any(|l| l.sample.vertex == sample.vertex) {
            return false;
        }
        let (lo, hi) = (o.min(i), o.max(i));
        DepthMap::new(
            positions,
            face,
            to_template,
            (lo.x, lo.y - 0.1 * e),
            (hi.x, hi.y + 0.1 * e),
            PIT_STEP_ENS0 * e,
        )
        .covered_within(lo.z - 0.3 * e)
    })
}

/// The height of eyes that have eyeballs but no opening to show where the lids part (a re-meshed head whose
/// openings are welded towards the corners): the eyeball (the largest piece of the mesh other than the face's near
/// the fitted eye, about an eyeball's size: between 0.4 and 1.1 of the fitted corners' distance across) is fitted
/// with a sphere, and the eye's corners and lids move in height with the template's pupil onto its centre, keeping
/// their fitted shape. `piece` is each vertex's piece, `face` the face's.
pub(crate) fn eyeball_heights(
    template: &Template,
    positions: &[Vec3],
    piece: &[u32],
    face: u32,
    to_template: &Similarity,
    points: &[Vec3],
    found: &[Landmark],
) -> Vec<Landmark> {
    let mut out = Vec::new();
    let moved: Vec<Vec3> = positions.iter().map(|p| to_template.apply(*p)).collect();
    for (pupil, names) in [
        ("3.5", ["3.7", "3.11", "3.1", "3.3"]),
        ("3.6", ["3.12", "3.8", "3.2", "3.4"]),
    ] {
        let (Some((sample, o)), Some((_, i))) =
            (fitted(template, points, names[0]), fitted(template, points, names[1]))
        else {
            continue;
        };
        if found.iter().any(|l| l.sample.vertex == sample.vertex) {
            continue;
        }
        let (Some(t_pupil), Some(t_outer), Some(t_inner)) = (
            neutral(template, pupil),
            neutral(template, names[0]),
            neutral(template, names[1]),
        ) else {
            continue;
        };
        let width = (o.x - i.x).abs();
        let centre = (o + i) * 0.5;
        // The pieces near the eye, by how many of their vertices lie there.
        let mut near: std::collections::BTreeMap<u32, usize> = std::collections::BTreeMap::new();
        for (v, p) in moved.iter().enumerate() {
            if let Some(&k) = piece.get(v)
                && k != face
                && (*p - centre).length() < 0.5 * width
            {
                *near.entry(k).or_insert(0) += 1;
            }
        }
        let Some((&ball, _)) = near.iter().max_by_key(|(_, n)| **n) else {
            continue;
        };
        let (lo, hi) = moved
            .iter()
            .zip(piece)
            .filter(|(_, k)| **k == ball)
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), (p, _)| {
                (lo.min(*p), hi.max(*p))
            });
        let across = (hi - lo).max_element();
        if !(across > 0.4 * width && across < 1.1 * width) {
            continue;
        }
        // The pieces serve as the sphere fit's groups.
        let Some(c) = hypoface_core::sphere_center(&moved, piece, ball) else {
            continue;
        };
        // Where the template's pupil would be, given the fitted corners; then all four move by as much.
        let pupil_from_corners = t_pupil.y - (t_outer.y + t_inner.y) * 0.5;
        let dy = c.y - ((o.y + i.y) * 0.5 + pupil_from_corners);
        for n in names {
            if let Some((_, p)) = fitted(template, points, n) {
                out.extend(landmark(template, n, p + Vec3::new(0.0, dy, 0.0), Vec3::Y));
            }
        }
    }
    out
}

fn neutral(template: &Template, name: &str) -> Option<Vec3> {
    let id: FeaturePointId = name.parse().ok()?;
    template.feature_points.get(&id).copied()
}

/// A welded fissure's groove: its least prominence, how far above and below it is looked for and the surface's
/// rise measured (ENS0), and how far past the opening's end it may run (eye widths).
const GROOVE_PROMINENCE_ENS0: f32 = 0.008;
const GROOVE_HALF_HEIGHT_ENS0: f32 = 0.03;
const GROOVE_REACH_ENS0: f32 = 0.08;
const GROOVE_MAX_RUN: f32 = 0.45;
const GROOVE_DRIFT_ENS0: f32 = 0.06;
/// The groove ends where it has faded to this share of the deepest it was since the opening's end (stop 33: h5's
/// and h14's grooves ran on 3–4 mm past their corners down to the least prominence; of the shares tried, 0.2, 0.25
/// and 0.3, only 0.25 met the targets on every generated head).
const GROOVE_FADE: f32 = 0.25;

/// The outer eye corners of eyes whose opening is welded shut towards its corners (a re-meshed or decimated head:
/// the lids meet in a groove there): where the lids still part, a boundary loop around the fitted eye narrower than
/// an opening (a fifth to 0.6 of the fitted corners' distance); from its outer end the fissure's groove is followed
/// outwards across the depth map's columns for as long as it stays a groove near that height (not up into the
/// lid's fold) and has not faded to [`GROOVE_FADE`] of its depth, and its end is the corner (in width). Eyes with an
/// opening (in `found`) are left alone.
pub(crate) fn eye_creases(
    template: &Template,
    openings: &Openings,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
    found: &[Landmark],
) -> Vec<Landmark> {
    let e = template.ens0_mm;
    let mut out = Vec::new();
    for (outer, inner, left) in [("3.7", "3.11", true), ("3.12", "3.8", false)] {
        let (Some((sample, o)), Some((_, i))) = (fitted(template, points, outer), fitted(template, points, inner))
        else {
            continue;
        };
        if found.iter().any(|l| l.sample.vertex == sample.vertex) {
            continue;
        }
        let (width, centre) = ((o.x - i.x).abs(), (o + i) * 0.5);
        let Some(eye) = welded_opening(openings, o, i) else {
            continue;
        };
        let step = PIT_STEP_ENS0 * e * 0.5;
        let map = DepthMap::new(
            positions,
            triangles,
            to_template,
            (eye.lo.x - GROOVE_MAX_RUN * width, centre.y - 0.3 * e),
            (eye.hi.x + GROOVE_MAX_RUN * width, centre.y + 0.3 * e),
            step,
        );
        // The outer end only: at the inner corner the lids meet round a recess, not in a groove. The left eye
        // (x > 0) has its outer corner at larger x.
        let (end, direction) = if left { (eye.hi, 1.0f32) } else { (eye.lo, -1.0) };
        let mut at = end;
        let mut x = end.x;
        // The deepest the groove has been on the way: where the lids part it is deep, and it fades out past the
        // corner into the skin's creases, which can run on as deep as the least prominence.
        let mut deepest = 0.0f32;
        while (x - end.x).abs() < GROOVE_MAX_RUN * width {
            x += direction * step;
            match map.groove_at(x, at.y, GROOVE_HALF_HEIGHT_ENS0 * e, GROOVE_REACH_ENS0 * e) {
                // Not up into the lid's fold.
                Some((g, rise))
                    if rise >= (GROOVE_PROMINENCE_ENS0 * e).max(GROOVE_FADE * deepest)
                        && (g.y - end.y).abs() <= GROOVE_DRIFT_ENS0 * e =>
                {
                    deepest = deepest.max(rise);
                    at = g;
                }
                _ => break,
            }
        }
        if at != end {
            out.extend(landmark(template, outer, at, Vec3::X));
        }
    }
    out
}

/// The height of eyes whose opening is welded shut towards its corners and that have no eyeball to give it (as for
/// [`eye_creases`]): the eye's corners and lids move in height, keeping their fitted shape, so that the lids' middle
/// lies where the narrower loop's upper and lower edges are halfway apart at its middle. Eyes with an opening or an
/// eyeball (in `found`) are left alone.
pub(crate) fn welded_heights(
    template: &Template,
    openings: &Openings,
    points: &[Vec3],
    found: &[Landmark],
) -> Vec<Landmark> {
    let mut out = Vec::new();
    for names in [["3.7", "3.11", "3.1", "3.3"], ["3.12", "3.8", "3.2", "3.4"]] {
        let (Some((sample, o)), Some((_, i)), Some((_, u)), Some((_, l))) = (
            fitted(template, points, names[0]),
            fitted(template, points, names[1]),
            fitted(template, points, names[2]),
            fitted(template, points, names[3]),
        ) else {
            continue;
        };
        if found.iter().any(|l| l.sample.vertex == sample.vertex) {
            continue;
        }
        let Some(eye) = welded_opening(openings, o, i) else {
            continue;
        };
        let x = (eye.lo.x + eye.hi.x) * 0.5;
        let (Some(top), Some(bottom)) = (eye.crossing(x, true), eye.crossing(x, false)) else {
            continue;
        };
        let dy = (top.y + bottom.y - u.y - l.y) * 0.5;
        for n in names {
            if let Some((_, p)) = fitted(template, points, n) {
                out.extend(landmark(template, n, p + Vec3::new(0.0, dy, 0.0), Vec3::Y));
            }
        }
    }
    out
}

/// A welded eye's opening: a boundary loop around the fitted eye (corners `o`, `i`) narrower than an opening (a
/// fifth to 0.6 of the fitted corners' distance).
fn welded_opening(openings: &Openings, o: Vec3, i: Vec3) -> Option<Opening<'_>> {
    let width = (o.x - i.x).abs();
    let centre = (o + i) * 0.5;
    let accept = |c: Vec3, lo: Vec3, hi: Vec3, height: f32| {
        let w = hi.x - lo.x;
        let near = (c.x - centre.x).abs() < 0.25 * width
            && (c.y - centre.y).abs() < 0.25 * width
            && (c.z - centre.z).abs() < 0.5 * width;
        near && w > 0.2 * width && w <= 0.6 * width && height < 0.9 * w
    };
    openings.nearest(centre, false, &accept)
}

/// The profile's sampling step and the smallest extremum it tells apart, in ENS0.
const PROFILE_STEP_ENS0: f32 = 0.004;
const PROMINENCE_ENS0: f32 = 0.005;
/// A filled mouth's membrane: straight within this (ENS0) for longer than that below the cleft.
const FLAT_TOLERANCE_ENS0: f32 = 0.002;
const FILL_MIN_ENS0: f32 = 0.08;
/// A shorter run is a fill where it is at least this much longer than the straight run above the cleft.
const FILL_SHORT_MIN_ENS0: f32 = 0.05;
const FILL_ASYMMETRY: f32 = 2.0;
/// How far past the lower lip's foremost point a fill's straight run may go (ENS0): a fill meeting a lower lip whose
/// front is flat runs on past the maximum until the profile bends.
const RUN_PAST_ENS0: f32 = 0.1;
/// How far above the upper lip's foremost point its border is looked for (ENS0): the lip's front rounds there.
const BORDER_ABOVE_FRONT_ENS0: f32 = 0.05;
/// Where a filled mouth's fill meets the upper lip: the edge's reach and least turn (slope change).
const RIM_REACH_ENS0: f32 = 0.01;
const RIM_TURN: f32 = 0.1;
/// The steepest (dz/dy) a filled mouth's fill runs: a surface facing forward more than down.
const FILL_MAX_SLOPE: f32 = 2.0;
/// The most samples a profile takes.
const MAX_PROFILE_SAMPLES: f32 = 100_000.0;

/// The midline profile: the front-most surface point at each height on the symmetry plane (template frame x = 0),
/// sampled from the nose tip down past the chin, as (y, z) pairs in order of falling y; `None` where the plane meets
/// no surface in front.
pub(crate) struct Profile {
    samples: Vec<(f32, Option<f32>)>,
}

impl Profile {
    pub fn new(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        to_template: &Similarity,
        top: f32,
        bottom: f32,
        step: f32,
    ) -> Profile {
        Profile::section(positions, triangles, to_template, 0.0, top, bottom, step)
    }

    /// The same on the plane at `x` (template frame) rather than the symmetry plane.
    pub fn section(
        positions: &[Vec3],
        triangles: &[[u32; 3]],
        to_template: &Similarity,
        x: f32,
        top: f32,
        bottom: f32,
        step: f32,
    ) -> Profile {
        // A fit gone wrong (non-finite points) or a step too fine gives no profile rather than a huge one.
        let span = ((top - bottom) / step.max(1e-6)).ceil();
        if !span.is_finite() || !(0.0..=MAX_PROFILE_SAMPLES).contains(&span) {
            return Profile { samples: Vec::new() };
        }
        // Where the plane cuts each triangle: a segment in (y, z).
        let mut segments: Vec<(Vec3, Vec3)> = Vec::new();
        for t in triangles {
            let [a, b, c] = t.map(|v| to_template.apply(positions[v as usize]));
            let mut ends = Vec::with_capacity(2);
            for (p, q) in [(a, b), (b, c), (c, a)] {
                if (p.x <= x) != (q.x <= x) {
                    let s = (p.x - x) / (p.x - q.x);
                    ends.push(p + (q - p) * s);
                }
            }
            if let [p, q] = ends[..] {
                let (lo, hi) = (p.y.min(q.y), p.y.max(q.y));
                if hi >= bottom && lo <= top {
                    segments.push((p, q));
                }
            }
        }
        let n = span as usize + 1;
        let mut front = vec![None::<f32>; n];
        for (p, q) in &segments {
            let (lo, hi) = (p.y.min(q.y), p.y.max(q.y));
            let first = ((top - hi) / step).ceil().max(0.0) as usize;
            let last = (((top - lo) / step).floor().max(0.0) as usize).min(n - 1);
            for (k, f) in front.iter_mut().enumerate().take(last + 1).skip(first) {
                let y = top - k as f32 * step;
                let s = if (q.y - p.y).abs() < 1e-9 {
                    0.5
                } else {
                    (y - p.y) / (q.y - p.y)
                };
                let z = p.z + (q.z - p.z) * s;
                if f.is_none_or(|g| z > g) {
                    *f = Some(z);
                }
            }
        }
        Profile {
            samples: front
                .into_iter()
                .enumerate()
                .map(|(k, z)| (top - k as f32 * step, z))
                .collect(),
        }
    }

    /// The profile's alternating extrema (maxima and minima in z) below `from_y`, each at least `prominence` from
    /// its neighbours (hysteresis), as (y, z, is_max); stops at a gap.
    pub fn extrema(&self, from_y: f32, prominence: f32) -> Vec<(f32, f32, bool)> {
        let mut out = Vec::new();
        // Running maximum and minimum since the last extremum; `rising`: which of them is being followed.
        let mut hi: Option<(f32, f32)> = None;
        let mut lo: Option<(f32, f32)> = None;
        let mut rising: Option<bool> = None;
        for &(y, z) in self.samples.iter().filter(|s| s.0 <= from_y) {
            let Some(z) = z else {
                if hi.is_some() {
                    break;
                }
                continue;
            };
            let (h, l) = (hi.get_or_insert((y, z)), lo.get_or_insert((y, z)));
            if z > h.1 {
                *h = (y, z);
            }
            if z < l.1 {
                *l = (y, z);
            }
            let (h, l) = (*h, *l);
            if rising != Some(false) && z < h.1 - prominence {
                if rising == Some(true) {
                    out.push((h.0, h.1, true));
                }
                rising = Some(false);
                lo = Some((y, z));
            } else if rising != Some(true) && z > l.1 + prominence {
                if rising == Some(false) {
                    out.push((l.0, l.1, false));
                }
                rising = Some(true);
                hi = Some((y, z));
            }
        }
        out
    }

    /// The end of the straight stretch of profile below `from` (a point on it) and above `above_y`: the last sample
    /// such that every sample between lies within `tol` of the chord from `from` to it (a filled mouth's membrane
    /// is flat; a lip curves away from its cleft at once).
    pub fn straight_run_end(&self, from: Vec3, above_y: f32, tol: f32) -> Vec3 {
        Self::straight_run(self.samples.iter().filter(|s| s.0 < from.y && s.0 > above_y), from, tol)
    }

    /// The same upwards: the end of the straight stretch above `from` and below `below_y`.
    pub fn straight_run_up(&self, from: Vec3, below_y: f32, tol: f32) -> Vec3 {
        Self::straight_run(
            self.samples.iter().rev().filter(|s| s.0 > from.y && s.0 < below_y),
            from,
            tol,
        )
    }

    /// Behind the chord from the nose tip `tip` to `cleft` (the lip line): the deepest point of the nose's base
    /// (the subnasale).
    pub fn subnasale(&self, tip: Vec3, cleft: Vec3) -> Option<Vec3> {
        let d = (cleft - tip).normalize_or_zero();
        self.samples
            .iter()
            .filter(|s| s.0 < tip.y && s.0 > cleft.y)
            .filter_map(|&(y, z)| {
                let p = Vec3::new(0.0, y, z?);
                let r = p - tip;
                let across = r - d * r.dot(d);
                (across.z < 0.0).then_some((across.length(), p))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, p)| p)
    }

    fn straight_run<'a>(samples: impl Iterator<Item = &'a (f32, Option<f32>)>, from: Vec3, tol: f32) -> Vec3 {
        let mut run: Vec<Vec3> = Vec::new();
        let mut end = from;
        for &(y, z) in samples {
            let Some(z) = z else { break };
            let p = Vec3::new(0.0, y, z);
            let d = (p - from).normalize_or_zero();
            let straight = run.iter().all(|q| {
                let r = *q - from;
                (r - d * r.dot(d)).length() <= tol
            });
            if !straight {
                break;
            }
            run.push(p);
            end = p;
        }
        end
    }

    /// The sharpest crease between heights `lo` and `hi`: the sample where the profile's slope (dz/dy) falls most
    /// from above it to below it over `reach` (a fold seen from the front: the surface turns in there), if it
    /// falls by more than `least`.
    pub fn crease(&self, span: (f32, f32), reach: f32, least: f32) -> Option<Vec3> {
        self.sharpest_turn(span, reach, least, 1.0)
    }

    /// The sharpest edge between heights `lo` and `hi`: the sample where the profile's slope (dz/dy) rises most
    /// from above it to below it over `reach` (the surface turns back more steeply below it, as at a lip's edge
    /// where it meets a filled mouth's fill), if it rises by more than `least`.
    pub fn edge(&self, span: (f32, f32), reach: f32, least: f32) -> Option<Vec3> {
        self.sharpest_turn(span, reach, least, -1.0)
    }

    /// The sample where the slope changes most (falls, `sign` 1, or rises, −1) over `reach`, by more than `least`.
    fn sharpest_turn(&self, (lo, hi): (f32, f32), reach: f32, least: f32, sign: f32) -> Option<Vec3> {
        let step = match self.samples.as_slice() {
            [a, b, ..] => a.0 - b.0,
            _ => return None,
        };
        let k = ((reach / step).round() as usize).max(1);
        (k..self.samples.len().saturating_sub(k))
            .filter_map(|i| {
                let (y, z) = (self.samples[i].0, self.samples[i].1?);
                if y < lo || y > hi {
                    return None;
                }
                let (ya, za) = (self.samples[i - k].0, self.samples[i - k].1?);
                let (yb, zb) = (self.samples[i + k].0, self.samples[i + k].1?);
                let turn = sign * ((za - z) / (ya - y) - (z - zb) / (y - yb));
                (turn > least).then_some((turn, Vec3::new(0.0, y, z)))
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, p)| p)
    }

    /// The last height before the profile ends or drops back by more than `drop` from one sample to the next (the
    /// chin's bottom, where the surface below turns under it), and whether the profile ended there (the mesh's
    /// edge, as a mask's chin is) rather than dropped back or run on past the samples.
    pub fn lowest(&self, from_y: f32, drop: f32) -> Option<(Vec3, bool)> {
        let mut last: Option<(f32, f32)> = None;
        let mut ended = false;
        for &(y, z) in self.samples.iter().filter(|s| s.0 <= from_y) {
            match (z, last) {
                (Some(z), Some((_, lz))) if lz - z > drop => break,
                (Some(z), _) => last = Some((y, z)),
                (None, Some(_)) => {
                    ended = true;
                    break;
                }
                (None, None) => {}
            }
        }
        last.map(|(y, z)| (Vec3::new(0.0, y, z), ended))
    }
}

/// What the midline profile gives: its landmarks, and the chin's bottom where the profile ends at the mesh's edge.
#[derive(Default)]
pub(crate) struct MidlineCues {
    pub landmarks: Vec<Landmark>,
    pub chin_edge: Option<Landmark>,
    /// A filled mouth open at rest: the upper lip's edge on the midline, where the fill drops away below it.
    pub fill_edge: Option<Vec3>,
}

/// Landmarks on the midline profile of a mouth with no slit (joined or filled lips): the profile's maxima and minima
/// (in depth) give the nose tip (9.3: the first maximum, the foremost point), the mouth's cleft (2.2 and 2.3: the
/// minimum nearest the fitted inner lips; the corners and the inner contours' other points move with them in height,
/// the lower outer contour (8.2, 8.7, 8.8) with the lower inner lip, as a jaw open at rest lowers the whole lower lip),
/// the lower lip (the next maximum) and the chin's front (2.10: the maximum nearest the fitted one below it, where it
/// has one); the chin's bottom (2.1) is where the profile ends or turns under below it, the subnasale (9.15) the
/// point between the nose tip and the cleft farthest behind their chord. Held in height and depth. The chin's bottom
/// where the profile ends at the mesh's edge (a mask cut off at the chin) comes back apart, as the second value: the
/// mesh shows it directly, so it is held firmly.
pub(crate) fn midline_profile(
    template: &Template,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
) -> MidlineCues {
    let f = |n: &str| fitted(template, points, n).map(|(_, p)| p);
    let (Some(tip), Some(mid), Some(chin_fitted), Some(bottom)) = (f("9.3"), f("2.2"), f("2.10"), f("2.1")) else {
        return MidlineCues::default();
    };
    let e = template.ens0_mm;
    let top = tip.y + 0.1 * e;
    let profile = Profile::new(
        positions,
        triangles,
        to_template,
        top,
        bottom.y - 0.5 * e,
        PROFILE_STEP_ENS0 * e,
    );
    let ex = profile.extrema(top, PROMINENCE_ENS0 * e);
    let Some(&(tip_y, tip_z, true)) = ex.first() else {
        return MidlineCues::default();
    };
    let tip = Vec3::new(0.0, tip_y, tip_z);
    let nearest = |y: f32, max: bool, below: f32, within: f32| {
        ex.iter()
            .filter(|x| x.2 == max && x.0 < below && (x.0 - y).abs() < within)
            .min_by(|a, b| (a.0 - y).abs().total_cmp(&(b.0 - y).abs()))
            .map(|&(y, z, _)| Vec3::new(0.0, y, z))
    };
    let Some(cleft) = nearest(mid.y, false, tip_y, 0.15 * e) else {
        return MidlineCues::default();
    };
    let Some(&(lower_lip_y, lower_lip_z, _)) = ex.iter().find(|x| x.2 && x.0 < cleft.y) else {
        return MidlineCues::default();
    };
    // A chin that stands no farther forward than the fold above it (a receding chin, or one an open jaw has drawn
    // back) has no maximum there: then only its bottom is looked for, below the fitted chin.
    let chin = nearest(chin_fitted.y, true, lower_lip_y, 0.2 * e);
    let axes = Vec3::new(0.0, 1.0, 1.0);
    let mut out: Vec<Landmark> = chin
        .and_then(|chin| landmark(template, "2.10", chin, axes))
        .into_iter()
        .collect();
    out.extend(landmark(template, "9.3", tip, axes));
    // The cleft places the upper inner lip's middle, and the lower's where the lips are joined; a filled mouth open
    // at rest (a flat membrane below the cleft, longer than a lip's facet) has the lower inner lip where the
    // membrane ends, or at the lower lip's foremost point where the membrane runs on flat past it. The rest of the
    // inner contours move with their middles in height and the corners with both, so that the lip line keeps the
    // fitted shape (one point pulled alone notches it).
    let run_end = profile.straight_run_end(cleft, lower_lip_y - RUN_PAST_ENS0 * e, FLAT_TOLERANCE_ENS0 * e);
    // A short fill (lips barely apart) is told from lips pressed together by its shape: the fill runs straight on
    // below the cleft, where pressed lips curve away as soon above it as below.
    let (down, up) = (
        cleft.y - run_end.y,
        profile.straight_run_up(cleft, tip_y, FLAT_TOLERANCE_ENS0 * e).y - cleft.y,
    );
    let filled = down > FILL_MIN_ENS0 * e || (down > FILL_SHORT_MIN_ENS0 * e && down >= FILL_ASYMMETRY * up);
    let lower = if filled {
        if run_end.y < lower_lip_y {
            Vec3::new(0.0, lower_lip_y, lower_lip_z)
        } else {
            run_end
        }
    } else {
        cleft
    };
    // A filled mouth open at rest: the upper inner lip is the upper lip's edge, where it meets the fill (the
    // sharpest edge between the lip's front and the cleft), not the cleft itself, which lies in the fill.
    // The upper lip's foremost point: the nearest maximum above the cleft (none on a profile whose upper lip has no
    // maximum of its own).
    let front = ex.iter().rev().find(|x| x.2 && x.0 > cleft.y).map(|x| x.0);
    let upper = if lower == cleft {
        cleft
    } else {
        front
            .and_then(|front| profile.edge((cleft.y, front), RIM_REACH_ENS0 * e, RIM_TURN))
            // The stretch from the edge down to the cleft is fill only where it faces forward, as a surface across
            // the mouth's opening does; steeper, it faces down: the lip's own inner face, down to the fill.
            .filter(|edge| edge.y > cleft.y && (edge.z - cleft.z) / (edge.y - cleft.y) <= FILL_MAX_SLOPE)
            .unwrap_or(cleft)
    };
    let fill_edge = (upper != cleft).then_some(upper);
    let cleft = upper;
    out.extend(landmark(template, "2.2", cleft, axes));
    out.extend(landmark(template, "2.3", lower, axes));
    let dy_upper = cleft.y - mid.y;
    let dy_lower = if lower == cleft {
        dy_upper
    } else {
        f("2.3").map_or(dy_upper, |p| lower.y - p.y)
    };
    for (names, dy) in [
        (&["2.6", "2.7"][..], dy_upper),
        (&["2.8", "2.9"][..], dy_lower),
        (&["8.2", "8.7", "8.8"][..], dy_lower),
        (&["2.4", "2.5"][..], (dy_upper + dy_lower) * 0.5),
    ] {
        for n in names {
            if let Some(p) = f(n) {
                out.extend(landmark(template, n, p + Vec3::new(0.0, dy, 0.0), Vec3::Y));
            }
        }
    }
    // The chin's bottom: with the profile's landmarks where the surface turns under it, apart where the mesh ends.
    let mut chin_edge = None;
    if let Some((p, ended)) = profile.lowest(chin.map_or(chin_fitted.y, |c| c.y), 0.05 * e) {
        let bottom = landmark(template, "2.1", p, axes);
        if ended {
            chin_edge = bottom;
        } else {
            out.extend(bottom);
        }
    }
    let subnasale = profile.subnasale(tip, cleft);
    out.extend(subnasale.and_then(|p| landmark(template, "9.15", p, axes)));
    out.extend(upper_lip_border(template, points, &profile, subnasale, front));
    MidlineCues {
        landmarks: out,
        chin_edge,
        fill_edge,
    }
}

/// The upper lip's border (8.1) on the midline profile: where the lip's front, straight above its foremost point
/// (`front`, a height; from 0.05 ENS0 above it, past the point's rounding), turns into the philtrum that slopes up
/// and back to the subnasale; the upper outer contour (8.5, 8.6, 8.9, 8.10) moves with it in height. A profile with
/// no maximum of its own on the upper lip gives none.
fn upper_lip_border(
    template: &Template,
    points: &[Vec3],
    profile: &Profile,
    subnasale: Option<Vec3>,
    front: Option<f32>,
) -> Vec<Landmark> {
    let e = template.ens0_mm;
    let f = |n: &str| fitted(template, points, n).map(|(_, p)| p);
    let border = match (subnasale, front) {
        (Some(sn), Some(front)) => {
            let from_y = front + BORDER_ABOVE_FRONT_ENS0 * e;
            profile
                .samples
                .iter()
                .find(|s| s.0 <= from_y)
                .and_then(|&(y, z)| Some(Vec3::new(0.0, y, z?)))
                .filter(|from| from.y < sn.y)
                .map(|from| profile.straight_run_up(from, sn.y, FLAT_TOLERANCE_ENS0 * e))
        }
        _ => None,
    };
    let mut out = Vec::new();
    if let (Some(border), Some(fitted_border)) = (border, f("8.1")) {
        out.extend(landmark(template, "8.1", border, Vec3::new(0.0, 1.0, 1.0)));
        let dy = border.y - fitted_border.y;
        for n in ["8.5", "8.6", "8.9", "8.10"] {
            if let Some(p) = f(n) {
                out.extend(landmark(template, n, p + Vec3::new(0.0, dy, 0.0), Vec3::Y));
            }
        }
    }
    out
}

/// The upper lip's border (8.1, and the upper outer contour's height with it) on a mouth with a slit (its lips
/// end at a boundary loop): on the midline profile from the nose tip to past the lower lip's front, the lip line
/// is the minimum nearest the fitted upper inner lip (closed lips dip by as little as 0.2 mm where they meet, so
/// the extrema here need only 0.002 ENS0 of prominence), the upper lip's foremost point the last maximum above it,
/// the subnasale the deepest point behind the chord from the nose tip to the lip line, and the border as
/// [`midline_profile`] finds it on joined lips. The fit alone keeps the template's lip height (8 mm): a fuller
/// upper lip's border was put 3.5 mm low (11.5 mm), a longer lower face's 1.8 mm.
pub(crate) fn slit_upper_lip_border(
    template: &Template,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
) -> Vec<Landmark> {
    let f = |n: &str| fitted(template, points, n).map(|(_, p)| p);
    let (Some(tip), Some(mid)) = (f("9.3"), f("2.2")) else {
        return Vec::new();
    };
    let e = template.ens0_mm;
    let top = tip.y + 0.1 * e;
    let profile = Profile::new(
        positions,
        triangles,
        to_template,
        top,
        mid.y - SLIT_PROFILE_BELOW_ENS0 * e,
        PROFILE_STEP_ENS0 * e,
    );
    let ex = profile.extrema(top, SLIT_PROMINENCE_ENS0 * e);
    let Some(&(tip_y, tip_z, true)) = ex.first() else {
        return Vec::new();
    };
    // The lip line on the midline: the profile's minimum nearest the fitted one (where closed lips meet, or the
    // slit between them falls away to the mouth's inside). A profile that breaks off into the slit gives none.
    let Some(&(cleft_y, cleft_z, _)) = ex
        .iter()
        .filter(|x| !x.2 && x.0 < tip_y && (x.0 - mid.y).abs() < 0.15 * e)
        .min_by(|a, b| (a.0 - mid.y).abs().total_cmp(&(b.0 - mid.y).abs()))
    else {
        return Vec::new();
    };
    let lip_line = Vec3::new(0.0, cleft_y, cleft_z);
    let front = ex
        .iter()
        .rev()
        .find(|x| x.2 && x.0 < tip_y && x.0 > cleft_y)
        .map(|x| x.0);
    let subnasale = profile.subnasale(Vec3::new(0.0, tip_y, tip_z), lip_line);
    upper_lip_border(template, points, &profile, subnasale, front)
}

/// A slit mouth's profile: the least prominence of its extrema (ENS0: where closed lips meet, the profile dips
/// by as little as 0.2 mm).
const SLIT_PROMINENCE_ENS0: f32 = 0.002;
/// How far below the fitted upper inner lip a slit mouth's profile is read (ENS0): past the lower lip's front.
const SLIT_PROFILE_BELOW_ENS0: f32 = 0.25;

/// Tracing a filled mouth's rim: the step across (ENS0), how far the edge may climb or fall from one step to the
/// next (ENS0), and the share of its sharpest turn under which it has run out.
const RIM_STEP_ENS0: f32 = 0.006;
const RIM_DRIFT_ENS0: f32 = 0.008;
const RIM_RUN_OUT: f32 = 0.25;
/// The least length of a traced rim on each side (ENS0).
const RIM_LEAST_RUN_ENS0: f32 = 0.2;
/// The lips' side, past the rim's end: how far out it is looked for, the reach of its turn (ENS0) and its least
/// turn (slope change).
const LIP_SIDE_SEARCH_ENS0: f32 = 0.2;
const LIP_SIDE_REACH_ENS0: f32 = 0.024;
const LIP_SIDE_TURN: f32 = 0.3;
/// Full lips standing out of the cheek: how far past the lips' front rounding off (ENS0) the fold where their side
/// meets the cheek is looked for, the least share of the rounding's turn its (concave) turn must reach, and the
/// least slope of the side between them (depth over width: 4 is 76° from the front).
const LIP_FOLD_REACH_ENS0: f32 = 0.04;
/// Joined (closed) lips: how far past the rounding their fold is looked for (ENS0). Full lips closed at rest stand
/// out of the cheek by up to 8 mm on a wide mouth, their side falling at a slope of 3–6 into the fold, 2–3 mm out
/// (w26: at 0.065 ENS0); a filled mouth's rim keeps [`LIP_FOLD_REACH_ENS0`] (twice that found folds in a mask's
/// cheek, m6 and m32).
const JOINED_LIP_FOLD_REACH_ENS0: f32 = 0.08;
const LIP_FOLD_SHARE: f32 = 0.4;
const LIP_FOLD_SLOPE: f32 = 4.0;

/// The mouth's corners of a filled mouth open at rest (a mask's or a scan's, whose fill hides where the lips meet):
/// the upper lip's edge (where the fill drops away below it, `edge` on the midline) is traced sideways on a depth
/// map, each step taking the sharpest convex turn of the vertical section near the last one's height, until the
/// turn runs out (under a quarter of its sharpest) as the opening narrows to the corner. Past that end, along its
/// row, the sharpest convex turn is where the lips' front rounds off into the cheek: the outer lip contour's corner
/// (8.3, 8.4), at the edge's height and on the surface — or, where full lips stand out of the cheek with a side
/// that falls steeply (over 76° from the front) into a fold just past that rounding (a concave turn at least 0.4
/// times as sharp within 0.04 ENS0, turning less again before that reach's end), at the fold, where the lips meet
/// the cheek (cue "lip fold", the rest "fill rim"); the inner corner (2.4, 2.5) lies as far inside it as the
/// fitted template's does. The other contour points are held in width with the corners (as on a slit). Returns the
/// landmarks and which corners were found (left, right).
pub(crate) fn fill_rim_corners(
    template: &Template,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
    edge: Vec3,
) -> (Vec<Landmark>, [bool; 2]) {
    let e = template.ens0_mm;
    let f = |n: &str| fitted(template, points, n).map(|(_, p)| p);
    let (Some(left), Some(right), Some(left_outer), Some(right_outer)) = (f("2.4"), f("2.5"), f("8.3"), f("8.4"))
    else {
        return (Vec::new(), [false; 2]);
    };
    let half = left.x.abs().max(right.x.abs()) + LIP_SIDE_SEARCH_ENS0 * e * 2.0;
    let step = 0.0025 * e;
    let map = DepthMap::new(
        positions,
        triangles,
        to_template,
        (-half, edge.y - 0.15 * e),
        (half, edge.y + 0.15 * e),
        step,
    );
    let z = |x: f32, y: f32| map.depth_at(x, y);
    // The slope change across (x, y) over `reach`, along y: positive where the surface turns away (convex), as at
    // an edge.
    let turn = |x: f32, y: f32, reach: f32| -> Option<f32> {
        let (a, m, b) = (z(x, y - reach)?, z(x, y)?, z(x, y + reach)?);
        Some((2.0 * m - a - b) / reach)
    };
    let reach = RIM_REACH_ENS0 * e;
    let rows = (RIM_DRIFT_ENS0 * e / step).ceil() as i32;
    let mut out = Vec::new();
    let mut found = [false; 2];
    let mut inner = [left, right];
    for (k, (side, fitted_inner, fitted_outer)) in [(1.0f32, left, left_outer), (-1.0, right, right_outer)]
        .into_iter()
        .enumerate()
    {
        // The rim, traced out from the midline.
        let (mut y, mut peak, mut end) = (edge.y, 0.0f32, None::<Vec3>);
        let mut along = 0.0;
        while along < half {
            along += RIM_STEP_ENS0 * e;
            let x = side * along;
            let best = (-rows..=rows)
                .filter_map(|r| {
                    let yr = y + r as f32 * step;
                    turn(x, yr, reach).map(|t| (t, yr))
                })
                .max_by(|a, b| a.0.total_cmp(&b.0));
            let Some((t, yr)) = best.filter(|b| b.0 > RIM_TURN.max(RIM_RUN_OUT * peak)) else {
                break;
            };
            peak = peak.max(t);
            y = yr;
            end = z(x, yr).map(|zz| Vec3::new(x, yr, zz));
        }
        let Some(end) = end.filter(|p| p.x.abs() >= RIM_LEAST_RUN_ENS0 * e) else {
            continue;
        };
        // The lips' side past the rim's end, along its row.
        let cells = (LIP_SIDE_SEARCH_ENS0 * e / step).ceil() as i32;
        let Some((outer, folded)) = lips_side(&map, e, end, side, cells, LIP_FOLD_REACH_ENS0) else {
            continue;
        };
        let x = outer.x - (fitted_outer.x - fitted_inner.x);
        let Some(corner) = z(x, end.y).map(|zz| Vec3::new(x, end.y, zz)) else {
            continue;
        };
        let (inner_name, outer_name) = if k == 0 { ("2.4", "8.3") } else { ("2.5", "8.4") };
        out.extend(cue(
            "fill rim",
            landmark(template, inner_name, corner, Vec3::ONE).into_iter().collect(),
        ));
        let outer_cue = if folded { "lip fold" } else { "fill rim" };
        out.extend(cue(
            outer_cue,
            landmark(template, outer_name, outer, Vec3::ONE).into_iter().collect(),
        ));
        inner[k] = corner;
        found[k] = true;
    }
    if found.iter().any(|f| *f) {
        out.extend(cue(
            "fill rim",
            contour_midpoints(template, points, inner[0], inner[1], [None; 2]),
        ));
    }
    (out, found)
}

/// The lips' side along the row through `from` (template frame), going out (`side`: +1 to the left, −1 to the
/// right) for up to `cells` of the map's step: the sharpest convex turn past `from`, where the lips' front rounds
/// off into the cheek — or, where full lips' side falls from there steeply (over [`LIP_FOLD_SLOPE`]) into a fold
/// (a concave turn at least [`LIP_FOLD_SHARE`] as sharp within `fold_reach_ens0`, turning less again before
/// that reach's end), the fold, where the lips meet the cheek. The point on the surface, and whether it is a fold.
fn lips_side(map: &DepthMap, e: f32, from: Vec3, side: f32, cells: i32, fold_reach_ens0: f32) -> Option<(Vec3, bool)> {
    let step = map.step();
    let reach = LIP_SIDE_REACH_ENS0 * e;
    let fold_cells = (fold_reach_ens0 * e / step).ceil() as usize;
    let z = |x: f32| map.depth_at(x, from.y);
    // The row's profile, cell by cell out from `from`: the turn there (positive where convex) and the surface point,
    // far enough for a fold past a rounding at the last cell.
    let profile: Vec<Option<(f32, Vec3)>> = (0..=cells.max(0) as usize + fold_cells)
        .map(|c| {
            let x = from.x + side * c as f32 * step;
            let (a, m, b) = (z(x - reach)?, z(x)?, z(x + reach)?);
            Some(((2.0 * m - a - b) / reach, Vec3::new(x, from.y, m)))
        })
        .collect();
    let (rounding, (sharpest, outer)) = profile[..=cells.max(0) as usize]
        .iter()
        .enumerate()
        .filter_map(|(c, a)| a.map(|a| (c, a)))
        .filter(|(_, (t, _))| *t > LIP_SIDE_TURN)
        .max_by(|a, b| a.1.0.total_cmp(&b.1.0))?;
    let steepest = |to: usize| {
        profile[rounding..=to]
            .windows(2)
            .filter_map(|w| Some((w[0]?.1.z - w[1]?.1.z) / step))
            .fold(0.0f32, f32::max)
    };
    let fold = (rounding + 1..=rounding + fold_cells)
        .filter_map(|c| profile[c].map(|a| (c, a)))
        .min_by(|a, b| a.1.0.total_cmp(&b.1.0))
        .filter(|(c, (t, _))| {
            *c < rounding + fold_cells && *t < -LIP_FOLD_SHARE * sharpest && steepest(*c) >= LIP_FOLD_SLOPE
        });
    Some(match fold {
        Some((_, (_, p))) => (p, true),
        None => (outer, false),
    })
}

/// The mouth's corners of joined lips (a closed mouth with no slit) where full lips stand out of the cheek: along
/// the lip line's row at each fitted corner, from 0.7 of its distance from the midline, the lips' side
/// ([`lips_side`]); where it falls steeply into a fold, the outer corner (8.3, 8.4) is at the fold and the inner
/// one (2.4, 2.5) as far inside it as the fitted template's, with the contours' midpoints halfway in width; the
/// fold is looked for up to [`JOINED_LIP_FOLD_REACH_ENS0`] past the rounding, and where only one side shows it, the
/// other corner mirrors it. Lips without such a side give none (their fitted corners stand).
pub(crate) fn lip_fold_corners(
    template: &Template,
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    to_template: &Similarity,
    points: &[Vec3],
) -> Vec<Landmark> {
    let e = template.ens0_mm;
    let f = |n: &str| fitted(template, points, n).map(|(_, p)| p);
    let (Some(left), Some(right), Some(left_outer), Some(right_outer)) = (f("2.4"), f("2.5"), f("8.3"), f("8.4"))
    else {
        return Vec::new();
    };
    let step = 0.0025 * e;
    let half = left_outer.x.abs().max(right_outer.x.abs()) + LIP_SIDE_SEARCH_ENS0 * e;
    let (lo_y, hi_y) = (left.y.min(right.y), left.y.max(right.y));
    let map = DepthMap::new(
        positions,
        triangles,
        to_template,
        (-half, lo_y - 0.02 * e),
        (half, hi_y + 0.02 * e),
        step,
    );
    let sides = [(1.0f32, left, left_outer), (-1.0, right, right_outer)];
    let folds = sides.map(|(side, fitted_inner, fitted_outer)| {
        let from = Vec3::new(fitted_inner.x * 0.7, fitted_inner.y, 0.0);
        let cells = ((fitted_outer.x.abs() + LIP_SIDE_SEARCH_ENS0 * e - from.x.abs()) / step).ceil() as i32;
        match lips_side(&map, e, from, side, cells, JOINED_LIP_FOLD_REACH_ENS0) {
            Some((outer, true)) => Some(outer),
            _ => None,
        }
    });
    // A fold on one side only: the other corner mirrors it across the symmetry plane (x = 0 in the template frame),
    // on the surface at its own row. A re-meshed full mouth's folds are the same, but a coarse mesh's facets can
    // leave one side's a little under the thresholds (w22: turn 0.51 of 0.57, slope 3.1), and the fitted corner
    // left there put that side 0.044 ENS0 short and the lips askew (3.2 mm).
    let mirrored = |p: Vec3, y: f32| map.depth_at(-p.x, y).map(|z| Vec3::new(-p.x, y, z));
    let folds = match folds {
        [Some(l), None] => [Some(l), mirrored(l, right.y)],
        [None, Some(r)] => [mirrored(r, left.y), Some(r)],
        both_or_none => both_or_none,
    };
    let mut out = Vec::new();
    let mut inner = [left, right];
    let mut found = false;
    for (k, ((_, fitted_inner, fitted_outer), fold)) in sides.into_iter().zip(folds).enumerate() {
        let Some(outer) = fold else {
            continue;
        };
        let (x, y) = (outer.x - (fitted_outer.x - fitted_inner.x), fitted_inner.y);
        let Some(corner) = map.depth_at(x, y).map(|z| Vec3::new(x, y, z)) else {
            continue;
        };
        let (inner_name, outer_name) = if k == 0 { ("2.4", "8.3") } else { ("2.5", "8.4") };
        out.extend(landmark(template, inner_name, corner, Vec3::ONE));
        out.extend(landmark(template, outer_name, outer, Vec3::ONE));
        inner[k] = corner;
        found = true;
    }
    if found {
        out.extend(contour_midpoints(template, points, inner[0], inner[1], [None; 2]));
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

    /// A strip across the plane x = 0 (x from −1 to 1) with `rows` rows from y = `top` down to `bottom`, at depth
    /// `z(y)`.
    fn strip(rows: usize, top: f32, bottom: f32, z: impl Fn(f32) -> f32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let mut positions = Vec::new();
        let mut triangles = Vec::new();
        for k in 0..rows {
            let y = top + (bottom - top) * k as f32 / (rows - 1) as f32;
            for x in [-1.0, 1.0] {
                positions.push(Vec3::new(x, y, z(y)));
            }
            if k > 0 {
                let (a, b, c, d) = (2 * k as u32 - 2, 2 * k as u32 - 1, 2 * k as u32, 2 * k as u32 + 1);
                triangles.push([a, b, c]);
                triangles.push([b, d, c]);
            }
        }
        (positions, triangles)
    }

    /// A strip whose depth is z = cos(y) for y from 1 down to −10.
    fn wavy_strip() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        strip(221, 1.0, -10.0, f32::cos)
    }

    #[test]
    fn a_profiles_extrema_and_bottom_are_where_the_surface_turns_and_ends() {
        let (positions, triangles) = wavy_strip();
        let profile = Profile::new(&positions, &triangles, &Similarity::IDENTITY, 1.0, -12.0, 0.01);
        let ex = profile.extrema(1.0, 0.05);
        let pi = std::f32::consts::PI;
        let want = [(0.0, true), (-pi, false), (-2.0 * pi, true), (-3.0 * pi, false)];
        assert_eq!(ex.len(), want.len(), "{ex:?}");
        for ((y, z, max), (wy, wmax)) in ex.iter().zip(want) {
            // Within one row of the strip (0.05) of the true extremum.
            assert!((y - wy).abs() < 0.05 && *max == wmax, "{ex:?}");
            assert!((z - wy.cos()).abs() < 1e-3, "{ex:?}");
        }
        // The profile ends at y = −10.
        let (bottom, ended) = profile.lowest(-7.0, 0.5).unwrap();
        assert!(ended, "the strip's edge");
        // Sampled only down to y = −9, the surface runs on past the samples: not an edge.
        let short = Profile::new(&positions, &triangles, &Similarity::IDENTITY, 1.0, -9.0, 0.01);
        let (last, ended) = short.lowest(-7.0, 0.5).unwrap();
        assert!(!ended && (last.y + 9.0).abs() < 0.02, "{last}");
        assert!(
            (bottom.y + 10.0).abs() < 0.02 && (bottom.z - (-10.0f32).cos()).abs() < 1e-3,
            "{bottom}"
        );
    }

    /// A strip whose depth is z = 0.3·(−y) (a flat membrane) from y = 0 down to y = −2, then curves forward as
    /// z = 0.6 + 0.3·(−y − 2) + (−y − 2)² (a lip) down to y = −4.
    fn membrane_strip() -> (Vec<Vec3>, Vec<[u32; 3]>) {
        strip(201, 0.0, -4.0, |y| {
            let d = (-y - 2.0).max(0.0);
            0.3 * -y + d * d
        })
    }

    #[test]
    fn a_flat_stretch_ends_where_the_surface_curves_away() {
        let (positions, triangles) = membrane_strip();
        let profile = Profile::new(&positions, &triangles, &Similarity::IDENTITY, 0.0, -4.0, 0.01);
        let end = profile.straight_run_end(Vec3::ZERO, -4.0, 0.002);
        // Off the line by 0.002 where (−y − 2)² = 0.002·√(1 + 0.09): 0.047 past y = −2, within a sample.
        assert!((end.y + 2.047).abs() < 0.015, "{end}");
        // Bounded above `above_y`, and a tolerance wide enough takes all of it.
        assert!((profile.straight_run_end(Vec3::ZERO, -1.0, 0.002).y + 0.99).abs() < 0.015);
        assert!(profile.straight_run_end(Vec3::ZERO, -4.0, 10.0).y < -3.98);
    }

    #[test]
    fn a_crease_is_where_the_slope_falls_most() {
        // Steep above y = 0.3 (a lid), shallow below (the fill), and a gentler turn at y = −0.5.
        let (positions, triangles) = strip(401, 2.0, -2.0, |y| {
            if y > 0.3 {
                0.9 * (y - 0.3)
            } else if y > -0.5 {
                0.15 * (y - 0.3)
            } else {
                0.15 * -0.8 + 0.05 * (y + 0.5)
            }
        });
        let section = Profile::section(&positions, &triangles, &Similarity::IDENTITY, 0.0, 2.0, -2.0, 0.01);
        let crease = section.crease((-1.5, 1.5), 0.1, 0.1).unwrap();
        assert!((crease.y - 0.3).abs() < 0.015, "{crease}");
        // The gentler one where only it lies in the span; none where the surface turns by less than asked.
        assert!((section.crease((-1.5, 0.0), 0.1, 0.05).unwrap().y + 0.5).abs() < 0.015);
        assert!(section.crease((-1.5, 0.0), 0.1, 0.2).is_none());
        // Off the strip (x = 5) there is no surface to crease.
        let off = Profile::section(&positions, &triangles, &Similarity::IDENTITY, 5.0, 2.0, -2.0, 0.01);
        assert!(off.crease((-1.5, 1.5), 0.1, 0.1).is_none());
    }

    #[test]
    fn an_openings_crossings_lie_on_its_upper_and_lower_edges() {
        let pts = ellipse();
        let o = Openings {
            loops: vec![(pts, false)],
        };
        let eye = o.nearest(Vec3::new(30.0, 0.0, 70.0), true, &|_, _, _, _| true).unwrap();
        assert!((eye.lo - Vec3::new(15.0, -1.0, 70.0)).length() < 1e-3, "{}", eye.lo);
        assert!((eye.hi - Vec3::new(45.0, 1.0, 70.0)).length() < 1e-3, "{}", eye.hi);
        // At the middle the polygon's edge lies within its chord's sag (0.02) of the ellipse.
        let up = eye.crossing(30.0, true).unwrap();
        let down = eye.crossing(30.0, false).unwrap();
        assert!((up.y - 5.0).abs() < 0.05 && (down.y + 5.0).abs() < 0.05, "{up} {down}");
        assert!(o.nearest(Vec3::ZERO, false, &|_, _, _, h| h > 20.0).is_none());
    }

    /// A height field z(x, y) over a grid (template frame, mm), triangulated.
    fn height_field(
        (x0, x1): (f32, f32),
        (y0, y1): (f32, f32),
        step: f32,
        z: impl Fn(f32, f32) -> f32,
    ) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let (nx, ny) = (((x1 - x0) / step) as u32 + 1, ((y1 - y0) / step) as u32 + 1);
        let mut positions = Vec::new();
        for j in 0..ny {
            for i in 0..nx {
                let (x, y) = (x0 + i as f32 * step, y0 + j as f32 * step);
                positions.push(Vec3::new(x, y, z(x, y)));
            }
        }
        let mut triangles = Vec::new();
        for j in 0..ny - 1 {
            for i in 0..nx - 1 {
                let a = j * nx + i;
                triangles.push([a, a + 1, a + nx]);
                triangles.push([a + 1, a + nx + 1, a + nx]);
            }
        }
        (positions, triangles)
    }

    /// A filled open mouth about the template's upper inner lip (x0, y0, z0): the lips' front flat out to a shoulder
    /// at |x| = 24 mm (where it turns back, 1 mm per mm, into the cheek), and a lens-shaped fill 20 mm half-wide
    /// below the upper lip's edge at y0, dropping 2·(1 − (x/20)²) mm within 0.5 mm below the edge and rising back
    /// to the lower lip 6·√(1 − (x/20)²) mm below it.
    fn filled_mouth(template: &Template, shoulder_mm: Option<f32>) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec3) {
        filled_mouth_with(template, |x| shoulder_mm.map_or(0.0, |s| -(x.abs() - s).max(0.0)))
    }

    /// A filled mouth open at rest whose lips' front (depth across, 0 at the midline) is `front`.
    fn filled_mouth_with(template: &Template, front: impl Fn(f32) -> f32) -> (Vec<Vec3>, Vec<[u32; 3]>, Vec3) {
        let edge = fitted(template, &template.points, "2.2").unwrap().1;
        let field = height_field((-45.0, 45.0), (edge.y - 15.0, edge.y + 15.0), 0.5, |x, y| {
            let front = front(x);
            let (u, below) = (x / 20.0, edge.y - y);
            let open = 1.0 - u * u;
            let fill = if open > 0.0 && below > 0.0 && below < 6.0 * open.sqrt() {
                let depth = 2.0 * open;
                let down = depth * (below / 0.5).min(1.0);
                let up = depth * ((6.0 * open.sqrt() - below) / 1.0).min(1.0);
                down.min(up)
            } else {
                0.0
            };
            edge.z + front - fill
        });
        (field.0, field.1, Vec3::new(0.0, edge.y, edge.z))
    }

    /// Lips' front across (depth, 0 at the midline): flat to 24 mm out, their side falling at `wall_slope` for
    /// 1.5 mm, then the cheek going back gently.
    fn lips_with_side(x: f32, wall_slope: f32) -> f32 {
        let out = x.abs() - 24.0;
        if out <= 0.0 {
            0.0
        } else if out <= 1.5 {
            -wall_slope * out
        } else {
            -wall_slope * 1.5 - 0.8 * (out - 1.5)
        }
    }

    /// The landmark held in all three axes at feature point `name`.
    fn held<'a>(template: &Template, marks: &'a [Landmark], name: &str) -> &'a Landmark {
        let vertex = template.feature_samples[&name.parse::<FeaturePointId>().unwrap()].vertex;
        marks
            .iter()
            .find(|l| l.sample.vertex == vertex && l.axes == Vec3::ONE)
            .unwrap()
    }

    /// A midline strip through piecewise-straight (y, z) nodes (in order of falling y), 0.05 mm rows.
    fn profile_strip(nodes: &[(f32, f32)]) -> (Vec<Vec3>, Vec<[u32; 3]>) {
        let (top, bottom) = (nodes[0].0, nodes[nodes.len() - 1].0);
        let rows = ((top - bottom) / 0.05) as usize + 1;
        strip(rows, top, bottom, |y| {
            nodes
                .windows(2)
                .find(|w| y <= w[0].0 && y >= w[1].0)
                .map_or(nodes[nodes.len() - 1].1, |w| {
                    w[0].1 + (w[1].1 - w[0].1) * (w[0].0 - y) / (w[0].0 - w[1].0)
                })
        })
    }

    #[test]
    fn a_slit_mouths_upper_lip_border_is_where_the_lips_straight_front_turns_into_the_philtrum() {
        let template = Template::new().unwrap();
        let f = |n: &str| fitted(&template, &template.points, n).unwrap().1;
        let (tip, mid) = (f("9.3"), f("2.2"));
        let z = mid.z;
        // The nose tip, the subnasale 16 mm above the lip line, the philtrum rising forward to the border 10 mm
        // above it (the template's lip is 8 mm), the lip's straight front to its foremost point 2 mm above the
        // line, a 0.4 mm dip where the closed lips meet at the line, the lower lip below.
        let lips = |dip: f32| {
            profile_strip(&[
                (tip.y + 8.0, tip.z - 10.0),
                (tip.y, tip.z),
                (mid.y + 16.0, z - 2.0),
                (mid.y + 10.0, z + 1.0),
                (mid.y + 2.0, z + 2.6),
                (mid.y, z + 2.6 - dip),
                (mid.y - 3.0, z + 2.8),
                (mid.y - 16.0, z - 3.0),
            ])
        };
        let (positions, triangles) = lips(0.4);
        let marks = slit_upper_lip_border(
            &template,
            &positions,
            &triangles,
            &Similarity::IDENTITY,
            &template.points,
        );
        let border = marks
            .iter()
            .find(|l| l.sample.vertex == template.feature_samples[&"8.1".parse().unwrap()].vertex)
            .unwrap();
        assert!(
            (border.target.y - (mid.y + 10.0)).abs() < 0.6,
            "{} {}",
            border.target,
            mid
        );
        // The upper outer contour moves with it in height only.
        let dy = border.target.y - f("8.1").y;
        for n in ["8.5", "8.6", "8.9", "8.10"] {
            let vertex = template.feature_samples[&n.parse().unwrap()].vertex;
            let l = marks.iter().find(|l| l.sample.vertex == vertex).unwrap();
            assert_eq!(l.axes, Vec3::Y);
            assert!((l.target.y - (f(n).y + dy)).abs() < 1e-3, "{n}");
        }
        // Lips that do not dip where they meet give no lip line on the profile, and no border.
        let (positions, triangles) = lips(-0.1);
        let none = slit_upper_lip_border(
            &template,
            &positions,
            &triangles,
            &Similarity::IDENTITY,
            &template.points,
        );
        assert!(
            none.is_empty(),
            "{:?}",
            none.iter().map(|l| l.target).collect::<Vec<_>>()
        );
    }

    #[test]
    fn full_lips_whose_side_falls_steeply_into_a_fold_have_their_outer_corners_at_the_fold() {
        let template = Template::new().unwrap();
        let outer_of = |wall_slope: f32| {
            let (positions, triangles, edge) = filled_mouth_with(&template, |x| lips_with_side(x, wall_slope));
            let (marks, found) = fill_rim_corners(
                &template,
                &positions,
                &triangles,
                &Similarity::IDENTITY,
                &template.points,
                edge,
            );
            assert_eq!(found, [true, true]);
            ["8.3", "8.4"].map(|name| {
                let l = held(&template, &marks, name);
                (l.target, l.cue, edge)
            })
        };
        // A side steeper than 76° from the front (slope 5): the corner at the fold, deep with it.
        for ((p, cue, edge), side) in outer_of(5.0).into_iter().zip([1.0, -1.0]) {
            assert_eq!(cue, "lip fold");
            assert!((p.x - side * 25.5).abs() < 0.3, "{p}");
            assert!((p.z - (edge.z - 7.5)).abs() < 1.0, "{p} {edge}");
        }
        // A gentler side (slope 2, 63°) is the lips' front rounding off into the cheek, as before.
        for ((p, cue, _), side) in outer_of(2.0).into_iter().zip([1.0, -1.0]) {
            assert_eq!(cue, "fill rim");
            assert!((p.x - side * 24.0).abs() < 0.3, "{p}");
        }
    }

    #[test]
    fn joined_full_lips_have_their_corners_at_the_fold_and_other_lips_keep_the_fitted_ones() {
        let template = Template::new().unwrap();
        let lips = |wall_slope: f32| {
            // Closed lips.
            let edge = fitted(&template, &template.points, "2.2").unwrap().1;
            let (positions, triangles) = height_field((-45.0, 45.0), (edge.y - 15.0, edge.y + 15.0), 0.5, |x, _| {
                edge.z + lips_with_side(x, wall_slope)
            });
            (
                lip_fold_corners(
                    &template,
                    &positions,
                    &triangles,
                    &Similarity::IDENTITY,
                    &template.points,
                ),
                edge,
            )
        };
        let (marks, edge) = lips(5.0);
        let fitted_x = |name: &str| fitted(&template, &template.points, name).unwrap().1.x;
        for (outer, inner, side) in [("8.3", "2.4", 1.0), ("8.4", "2.5", -1.0)] {
            let (o, i) = (
                held(&template, &marks, outer).target,
                held(&template, &marks, inner).target,
            );
            assert!(
                (o.x - side * 25.5).abs() < 0.3 && (o.z - (edge.z - 7.5)).abs() < 1.0,
                "{outer} {o}"
            );
            assert!(
                (i.x - (o.x - (fitted_x(outer) - fitted_x(inner)))).abs() < 1e-3,
                "{inner} {i}"
            );
        }
        // The contour midpoints are held in width with the corners.
        assert!(marks.iter().filter(|l| l.axes == Vec3::X).count() >= 8);
        // A gentler side (63° from the front) is no fold: the fitted corners stand.
        assert!(lips(2.0).0.is_empty());
        // A fold on the left only (the right side gentle): the right corner mirrors the left's.
        let edge = fitted(&template, &template.points, "2.2").unwrap().1;
        let (positions, triangles) = height_field((-45.0, 45.0), (edge.y - 15.0, edge.y + 15.0), 0.5, |x, _| {
            edge.z + lips_with_side(x, if x > 0.0 { 5.0 } else { 2.0 })
        });
        let marks = lip_fold_corners(
            &template,
            &positions,
            &triangles,
            &Similarity::IDENTITY,
            &template.points,
        );
        let (l, r) = (
            held(&template, &marks, "8.3").target,
            held(&template, &marks, "8.4").target,
        );
        assert!((l.x - 25.5).abs() < 0.3 && (r.x + l.x).abs() < 1e-3, "{l} {r}");
        // On the surface at its own row (the depth map read between its samples): the gentle side's depth there.
        assert!((r.z - (edge.z + lips_with_side(r.x, 2.0))).abs() < 0.2, "{r} {edge}");
    }

    /// A slit from x = −`tip` to `tip` whose edges close in a wedge (y = ±0.3·(tip − |x|)), its points 1 mm apart,
    /// cut off at |x| = `cut` by a blunt end through an end point at (±(cut + 0.2), 0); not cut where `cut` is `tip`
    /// (the edges meet at the tips).
    fn cut_wedge(tip: f32, cut: f32) -> Vec<Vec3> {
        let edge = |x: f32| 0.3 * (tip - x.abs());
        let end = if cut < tip { cut + 0.2 } else { tip };
        let xs: Vec<f32> = (0..=(2.0 * cut) as i32)
            .map(|k| -cut + k as f32)
            .filter(|x| x.abs() < end)
            .collect();
        let mut out: Vec<Vec3> = xs.iter().map(|&x| Vec3::new(x, edge(x), 0.0)).collect();
        out.push(Vec3::new(end, 0.0, 0.0));
        out.extend(xs.iter().rev().map(|&x| Vec3::new(x, -edge(x), 0.0)));
        out.push(Vec3::new(-end, 0.0, 0.0));
        out
    }

    #[test]
    fn a_slits_end_is_where_its_edges_wedge_closes() {
        let e = 48.0;
        let ends = |points: &[Vec3]| {
            let lo = points.iter().copied().min_by(|a, b| a.x.total_cmp(&b.x)).unwrap();
            let hi = points.iter().copied().max_by(|a, b| a.x.total_cmp(&b.x)).unwrap();
            let slit = Opening { points, lo, hi };
            ((slit.wedge_tip(1.0, e), slit.wedge_tip(-1.0, e)), (hi, lo))
        };
        // Cut 0.8 mm short of its tips: the ends go out towards the tips (the end point, one of the points fitted,
        // holds them back: 0.4 of the way on this wedge), never past them.
        let ((left, right), _) = ends(&cut_wedge(25.0, 24.0));
        assert!(left.x > 24.2 + 0.25 && left.x <= 25.0 && left.y.abs() < 1e-3, "{left}");
        assert!((right.x + left.x).abs() < 1e-3 && right.y.abs() < 1e-3, "{right}");
        // Edges that meet at the end point: it stands.
        let ((left, right), (hi, lo)) = ends(&cut_wedge(25.0, 25.0));
        assert!(
            (left - hi).length() < 1e-3 && (right - lo).length() < 1e-3,
            "{left} {right}"
        );
        // Cut so far short that the edges cross farther past the end than a tip may lie (1.44 mm): the end stands.
        let ((left, right), (hi, lo)) = ends(&cut_wedge(100.0, 22.0));
        assert_eq!((left, right), (hi, lo));
    }

    #[test]
    fn a_slits_outer_corners_lie_beside_its_ends_as_the_templates_do_on_the_surface() {
        let template = Template::new().unwrap();
        let own = |n: &str| neutral(&template, n).unwrap();
        let edge = fitted(&template, &template.points, "2.2").unwrap().1;
        // Full lips whose steep side (slope 5) begins 0.5 mm outside the slit's ends, at the lips' front.
        let surface = |x: f32| edge.z + lips_with_side(x + x.signum(), 5.0);
        let (positions, triangles) =
            height_field((-45.0, 45.0), (edge.y - 15.0, edge.y + 15.0), 0.25, |x, _| surface(x));
        for (inner, outer, side) in [("2.4", "8.3", 1.0f32), ("2.5", "8.4", -1.0)] {
            let at = Vec3::new(side * 22.5, edge.y + 0.4, edge.z - 2.0);
            let offset = own(outer) - own(inner);
            let p = slit_outer_corner(
                &template,
                &positions,
                &triangles,
                &Similarity::IDENTITY,
                inner,
                outer,
                at,
            )
            .unwrap();
            // Out and up as the template's; in depth on the lips' side, not at the slit's own depth.
            assert!(
                (p.x - (at.x + offset.x)).abs() < 1e-4 && (p.y - (at.y + offset.y)).abs() < 1e-4,
                "{p}"
            );
            assert!(
                side * offset.x > 1.0 && (p.z - surface(p.x)).abs() < 0.3,
                "{p} {}",
                surface(p.x)
            );
            assert!(p.z < edge.z - 1.0, "{p}");
        }
        // Off the mesh: none.
        let far = Vec3::new(80.0, edge.y, edge.z);
        assert!(
            slit_outer_corner(
                &template,
                &positions,
                &triangles,
                &Similarity::IDENTITY,
                "2.4",
                "8.3",
                far
            )
            .is_none()
        );
    }

    #[test]
    fn a_filled_mouths_corners_are_where_its_rim_runs_out_and_the_lips_front_turns_back() {
        let template = Template::new().unwrap();
        let (positions, triangles, edge) = filled_mouth(&template, Some(24.0));
        let (marks, found) = fill_rim_corners(
            &template,
            &positions,
            &triangles,
            &Similarity::IDENTITY,
            &template.points,
            edge,
        );
        assert_eq!(found, [true, true]);
        let at = |name: &str| held(&template, &marks, name).target;
        let fitted_x = |name: &str| fitted(&template, &template.points, name).unwrap().1.x;
        for (outer, inner, side) in [("8.3", "2.4", 1.0), ("8.4", "2.5", -1.0)] {
            // The outer corner on the shoulder, at the edge's height; the inner one as far inside it as the
            // template's.
            let o = at(outer);
            assert!(
                (o.x - side * 24.0).abs() < 0.3 && (o.y - edge.y).abs() < 0.3,
                "{outer} {o}"
            );
            let i = at(inner);
            let offset = fitted_x(outer) - fitted_x(inner);
            assert!(
                (i.x - (o.x - offset)).abs() < 1e-3 && (i.y - edge.y).abs() < 0.3,
                "{inner} {i}"
            );
        }
        // The contour midpoints are held in width with the corners.
        assert!(marks.iter().filter(|l| l.axes == Vec3::X).count() >= 8);
        // Lips whose front never turns back (no shoulder) give no corners; nor does a mouth with no fill below the
        // edge to trace.
        let (positions, triangles, edge) = filled_mouth(&template, None);
        let none = fill_rim_corners(
            &template,
            &positions,
            &triangles,
            &Similarity::IDENTITY,
            &template.points,
            edge,
        );
        assert_eq!(none.1, [false, false]);
        let flat = height_field((-45.0, 45.0), (edge.y - 15.0, edge.y + 15.0), 0.5, |x, _| {
            edge.z - (x.abs() - 24.0).max(0.0)
        });
        let none = fill_rim_corners(
            &template,
            &flat.0,
            &flat.1,
            &Similarity::IDENTITY,
            &template.points,
            edge,
        );
        assert_eq!(none.1, [false, false]);
    }

    #[test]
    fn a_straight_run_upwards_ends_where_the_profile_bends() {
        // Straight (z = 0.3·y) from y = −6 up to y = −2, then steeper (slope 0.8) above it.
        let (positions, triangles) = strip(
            401,
            2.0,
            -8.0,
            |y| if y < -2.0 { 0.3 * y } else { -0.6 + 0.8 * (y + 2.0) },
        );
        let p = Profile::section(&positions, &triangles, &Similarity::IDENTITY, 0.0, 2.0, -8.0, 0.025);
        let end = p.straight_run_up(Vec3::new(0.0, -6.0, -1.8), 1.5, 0.01);
        assert!((end.y + 2.0).abs() < 0.1, "{end}");
        // Bounded above: it stops at the bound.
        let end = p.straight_run_up(Vec3::new(0.0, -6.0, -1.8), -4.0, 0.01);
        assert!(end.y < -4.0 && end.y > -4.1, "{end}");
    }
}
