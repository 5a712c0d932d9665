//! The feature-point network: boundary curves over named feature points, four-sided patches, regions.
//! Loaded from a JSON data file and validated on load.

use std::collections::{BTreeSet, HashMap};
use std::path::Path;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::hermite::catmull_rom_tangents;
use crate::{CoreError, FeaturePointId, Lin, PartLabel, PartMask};

/// The `format` field every net file carries.
pub const NET_FORMAT: &str = "hypoface-net";

/// The net as written in its JSON file.
///
/// ```json
/// { "format": "hypoface-net", "version": 1, "tension": 1.0,
///   "points": ["2.2", "2.6", "2.4", …],
///   "curves": [{ "id": "upper_inner_l", "points": ["2.2", "2.6", "2.4"] }, …],
///   "chains": [["upper_inner_r", "-upper_inner_l"], …],
///   "regions": [{ "id": "upper_lip", "patches": [
///       { "id": "ul_l", "b1": "…", "b2": "…", "b3": "…", "b4": "-…", "parts": ["upper_lip"] } ] }] }
/// ```
/// A curve reference is a curve id, or `-id` for the curve traversed backwards. Patch sides follow the paper's eq. 1:
/// `b1` along v = 0 from P10 to P20, `b3` along v = 1 from P40 to P30, `b2` along u = 0 from P10 to P40, `b4` along
/// u = 1 from P20 to P30. A chain lists curves that continue into each other (each one's end is the next one's start;
/// closed when the last ends where the first starts): their tangents use the neighbour across the joint, so the
/// surface stays smooth over the seam.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NetFile {
    /// Always [`NET_FORMAT`].
    pub format: String,
    /// File format version, 1.
    pub version: u32,
    /// Catmull–Rom tension τ (1 = standard).
    #[serde(default = "default_tension")]
    pub tension: f32,
    /// The feature points the net uses; their order is the index order of the point arrays.
    pub points: Vec<String>,
    /// Boundary curves.
    pub curves: Vec<CurveDef>,
    /// Curves that continue into each other.
    #[serde(default)]
    pub chains: Vec<Vec<String>>,
    /// Regions of patches.
    pub regions: Vec<RegionDef>,
}

fn default_tension() -> f32 {
    1.0
}

/// One boundary curve in a [`NetFile`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurveDef {
    /// Unique id.
    pub id: String,
    /// The n + 1 feature points in order.
    pub points: Vec<String>,
}

/// One region in a [`NetFile`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RegionDef {
    /// Unique id.
    pub id: String,
    /// The region's subregions.
    pub patches: Vec<PatchDef>,
}

/// One four-sided subregion (patch) in a [`NetFile`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PatchDef {
    /// Unique id.
    pub id: String,
    /// Side along v = 0, P10 → P20.
    pub b1: String,
    /// Side along u = 0, P10 → P40.
    pub b2: String,
    /// Side along v = 1, P40 → P30.
    pub b3: String,
    /// Side along u = 1, P20 → P30.
    pub b4: String,
    /// The vertex labels this patch may take (default: skin).
    #[serde(default = "default_parts")]
    pub parts: Vec<PartLabel>,
}

fn default_parts() -> Vec<PartLabel> {
    vec![PartLabel::Skin]
}

/// A curve as a patch uses it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CurveRef {
    /// Index into [`FaceNet::curves`].
    pub curve: u32,
    /// Traversed backwards.
    pub reversed: bool,
}

/// A validated boundary curve.
#[derive(Clone, Debug, PartialEq)]
pub struct NetCurve {
    /// Its id in the file.
    pub id: String,
    /// Point indices P0..Pn.
    pub points: Vec<u32>,
    /// The neighbour before P0 along its chain, if the chain continues there.
    pub before: Option<u32>,
    /// The neighbour after Pn along its chain.
    pub after: Option<u32>,
}

/// A validated patch.
#[derive(Clone, Debug, PartialEq)]
pub struct NetPatch {
    /// Its id in the file.
    pub id: String,
    /// Index into [`FaceNet::regions`].
    pub region: u32,
    /// [B1, B2, B3, B4].
    pub sides: [CurveRef; 4],
    /// Corner point indices [P10, P20, P30, P40].
    pub corners: [u32; 4],
    /// Labels the patch may take.
    pub parts: PartMask,
    /// Every point the patch's surface depends on (curve points and tangent neighbours), sorted.
    pub support: Vec<u32>,
}

/// A validated feature-point network.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceNet {
    /// The feature points, in index order.
    pub points: Vec<FeaturePointId>,
    /// Catmull–Rom tension.
    pub tension: f32,
    /// Boundary curves.
    pub curves: Vec<NetCurve>,
    /// Patches.
    pub patches: Vec<NetPatch>,
    /// Region ids.
    pub regions: Vec<String>,
    /// The file it was made from.
    pub file: NetFile,
}

fn parse_ref(s: &str) -> (&str, bool) {
    match s.strip_prefix('-') {
        Some(rest) => (rest, true),
        None => (s, false),
    }
}

impl FaceNet {
    /// Reads and validates a net file.
    pub fn load(path: &Path) -> Result<Self, CoreError> {
        let text = std::fs::read_to_string(path).map_err(|source| CoreError::Io {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_json_str(&text).map_err(|e| e.in_file(path))
    }

    /// Parses and validates a net from JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, CoreError> {
        let file: NetFile = serde_json::from_str(text).map_err(CoreError::json)?;
        Self::from_file(file)
    }

    /// Validates a parsed net file.
    pub fn from_file(file: NetFile) -> Result<Self, CoreError> {
        if file.format != NET_FORMAT {
            return Err(CoreError::NetFormat {
                found: file.format.clone(),
            });
        }
        if file.version != 1 {
            return Err(CoreError::NetVersion { found: file.version });
        }
        if !file.tension.is_finite() || file.tension < 0.0 {
            return Err(CoreError::InvalidNet {
                what: format!("tension must be a finite number >= 0, found {}", file.tension),
            });
        }
        let mut points = Vec::with_capacity(file.points.len());
        let mut point_index: HashMap<&str, u32> = HashMap::new();
        for name in &file.points {
            let id: FeaturePointId = name.parse()?;
            if point_index.insert(name.as_str(), points.len() as u32).is_some() {
                return Err(CoreError::DuplicateId {
                    kind: "point",
                    id: name.clone(),
                });
            }
            points.push(id);
        }

        let mut curves = Vec::with_capacity(file.curves.len());
        let mut curve_index: HashMap<&str, u32> = HashMap::new();
        for c in &file.curves {
            if c.points.is_empty() {
                return Err(CoreError::DegenerateCurve {
                    curve: c.id.clone(),
                    reason: "it has no points".into(),
                });
            }
            let mut idx = Vec::with_capacity(c.points.len());
            for p in &c.points {
                let &i = point_index.get(p.as_str()).ok_or_else(|| CoreError::UnknownPoint {
                    curve: c.id.clone(),
                    point: p.clone(),
                })?;
                if idx.last() == Some(&i) {
                    return Err(CoreError::DegenerateCurve {
                        curve: c.id.clone(),
                        reason: format!("point {p} follows itself"),
                    });
                }
                idx.push(i);
            }
            if curve_index.insert(c.id.as_str(), curves.len() as u32).is_some() {
                return Err(CoreError::DuplicateId {
                    kind: "curve",
                    id: c.id.clone(),
                });
            }
            curves.push(NetCurve {
                id: c.id.clone(),
                points: idx,
                before: None,
                after: None,
            });
        }

        let resolve = |owner: &str, r: &str| -> Result<CurveRef, CoreError> {
            let (id, reversed) = parse_ref(r);
            curve_index
                .get(id)
                .map(|&curve| CurveRef { curve, reversed })
                .ok_or_else(|| CoreError::UnknownCurve {
                    owner: owner.to_owned(),
                    curve: r.to_owned(),
                })
        };
        let ends = |curves: &[NetCurve], r: CurveRef| -> (u32, u32, u32, u32) {
            // (start, second, second-to-last, end) in the traversal direction.
            let p = &curves[r.curve as usize].points;
            let n = p.len();
            let (s, s2, e2, e) = (p[0], p[1.min(n - 1)], p[n.saturating_sub(2)], p[n - 1]);
            if r.reversed { (e, e2, s2, s) } else { (s, s2, e2, e) }
        };

        // Chains: set the neighbours across each joint.
        for (k, chain) in file.chains.iter().enumerate() {
            let owner = format!("chain {k}");
            let refs = chain
                .iter()
                .map(|r| resolve(&owner, r))
                .collect::<Result<Vec<_>, _>>()?;
            if refs.len() < 2 {
                return Err(CoreError::ChainBreak {
                    chain: k,
                    reason: "a chain needs at least two curves".into(),
                });
            }
            let closed = ends(&curves, refs[0]).0 == ends(&curves, refs[refs.len() - 1]).3;
            let joints = if closed { refs.len() } else { refs.len() - 1 };
            for j in 0..joints {
                let a = refs[j];
                let b = refs[(j + 1) % refs.len()];
                let (_, _, a_e2, a_end) = ends(&curves, a);
                let (b_start, b_s2, _, _) = ends(&curves, b);
                if a_end != b_start {
                    return Err(CoreError::ChainBreak {
                        chain: k,
                        reason: format!(
                            "curve {} ends at {} but curve {} starts at {}",
                            chain[j],
                            points[a_end as usize],
                            chain[(j + 1) % chain.len()],
                            points[b_start as usize]
                        ),
                    });
                }
                set_neighbour(&mut curves, a, true, b_s2)?;
                set_neighbour(&mut curves, b, false, a_e2)?;
            }
        }

        let mut regions = Vec::with_capacity(file.regions.len());
        let mut patches = Vec::new();
        let mut patch_ids: BTreeSet<&str> = BTreeSet::new();
        for (ri, region) in file.regions.iter().enumerate() {
            if regions.contains(&region.id) {
                return Err(CoreError::DuplicateId {
                    kind: "region",
                    id: region.id.clone(),
                });
            }
            regions.push(region.id.clone());
            for p in &region.patches {
                if !patch_ids.insert(p.id.as_str()) {
                    return Err(CoreError::DuplicateId {
                        kind: "patch",
                        id: p.id.clone(),
                    });
                }
                let sides = [
                    resolve(&p.id, &p.b1)?,
                    resolve(&p.id, &p.b2)?,
                    resolve(&p.id, &p.b3)?,
                    resolve(&p.id, &p.b4)?,
                ];
                let [b1, b2, b3, b4] = sides.map(|r| ends(&curves, r));
                let checks = [
                    ("P10", "B1", b1.0, "B2", b2.0),
                    ("P20", "B1", b1.3, "B4", b4.0),
                    ("P30", "B3", b3.3, "B4", b4.3),
                    ("P40", "B3", b3.0, "B2", b2.3),
                ];
                for (corner, ca, pa, cb, pb) in checks {
                    if pa != pb {
                        return Err(CoreError::CornerMismatch {
                            patch: p.id.clone(),
                            corner,
                            detail: format!(
                                "{ca} gives {} but {cb} gives {}",
                                points[pa as usize], points[pb as usize]
                            ),
                        });
                    }
                }
                let mut support = BTreeSet::new();
                for r in sides {
                    let c = &curves[r.curve as usize];
                    support.extend(c.points.iter().copied());
                    support.extend(c.before);
                    support.extend(c.after);
                }
                patches.push(NetPatch {
                    id: p.id.clone(),
                    region: ri as u32,
                    sides,
                    corners: [b1.0, b1.3, b3.3, b3.0],
                    parts: PartMask::from_labels(&p.parts),
                    support: support.into_iter().collect(),
                });
            }
        }
        if patches.is_empty() {
            return Err(CoreError::InvalidNet {
                what: "the net has no patches".into(),
            });
        }
        Ok(FaceNet {
            points,
            tension: file.tension,
            curves,
            patches,
            regions,
            file,
        })
    }

    /// The index of a feature point in this net's point arrays.
    pub fn point_index(&self, id: FeaturePointId) -> Option<usize> {
        self.points.iter().position(|p| *p == id)
    }

    /// This net's point array from a map of feature-point positions; every net point must be present.
    pub fn positions_from_map(&self, map: &HashMap<FeaturePointId, Vec3>) -> Result<Vec<Vec3>, CoreError> {
        self.points
            .iter()
            .map(|id| {
                map.get(id)
                    .copied()
                    .ok_or_else(|| CoreError::MissingFeaturePoint { point: id.to_string() })
            })
            .collect()
    }

    /// Checks a point array for this net: the right length, finite, and no curve with two consecutive points at the
    /// same position (a zero-length segment has no direction).
    pub fn check_positions(&self, points: &[Vec3]) -> Result<(), CoreError> {
        self.check_count(points.len())?;
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(CoreError::NonFinitePoint {
                point: self.points[i].to_string(),
            });
        }
        for c in &self.curves {
            for w in c.points.windows(2) {
                let (a, b) = (points[w[0] as usize], points[w[1] as usize]);
                if (a - b).length_squared() <= f32::EPSILON * f32::EPSILON * (1.0 + a.length_squared()) {
                    return Err(CoreError::CoincidentPoints {
                        curve: c.id.clone(),
                        a: self.points[w[0] as usize].to_string(),
                        b: self.points[w[1] as usize].to_string(),
                    });
                }
            }
        }
        Ok(())
    }

    /// Checks only that a point array has the right length.
    pub fn check_count(&self, count: usize) -> Result<(), CoreError> {
        if count != self.points.len() {
            return Err(CoreError::PointCount {
                expected: self.points.len(),
                found: count,
            });
        }
        Ok(())
    }

    /// Computes the per-frame curve data (tangents, then power-basis segment coefficients) for `points`.
    /// Generic so that the same code gives positions (`Vec3`) and linear weights (`f32` impulses).
    pub fn frame<T: Lin>(&self, points: &[T]) -> Result<SurfaceFrame<T>, CoreError> {
        let mut f = SurfaceFrame::default();
        self.update_frame(points, &mut f)?;
        Ok(f)
    }

    /// [`FaceNet::frame`] into an existing frame, reusing its allocations.
    pub fn update_frame<T: Lin>(&self, points: &[T], frame: &mut SurfaceFrame<T>) -> Result<(), CoreError> {
        self.check_count(points.len())?;
        frame.segments.clear();
        frame.curve_segments.clear();
        let mut chain = Vec::new();
        let mut tangents = Vec::new();
        for c in &self.curves {
            chain.clear();
            chain.extend(c.points.iter().map(|&i| points[i as usize]));
            let before = c.before.map(|i| points[i as usize]);
            let after = c.after.map(|i| points[i as usize]);
            catmull_rom_tangents(&chain, before, after, self.tension, &mut tangents);
            let first = frame.segments.len() as u32;
            if chain.len() == 1 {
                // n = 0: a constant curve, stored as one segment so evaluation needs no branch.
                let zero = chain[0] * 0.0;
                frame.segments.push([chain[0], chain[0], zero, zero]);
            } else {
                for i in 0..chain.len() - 1 {
                    frame
                        .segments
                        .push([chain[i], chain[i + 1], tangents[i], tangents[i + 1]]);
                }
            }
            frame.curve_segments.push([first, frame.segments.len() as u32 - first]);
        }
        frame.corners.clear();
        frame
            .corners
            .extend(self.patches.iter().map(|p| p.corners.map(|i| points[i as usize])));
        Ok(())
    }
}

fn set_neighbour(curves: &mut [NetCurve], r: CurveRef, at_end: bool, value: u32) -> Result<(), CoreError> {
    let c = &mut curves[r.curve as usize];
    // At the traversal end of a reversed curve sits its stored start.
    let slot = if at_end != r.reversed {
        &mut c.after
    } else {
        &mut c.before
    };
    match slot {
        Some(v) if *v != value => Err(CoreError::ChainConflict { curve: c.id.clone() }),
        _ => {
            *slot = Some(value);
            Ok(())
        }
    }
}

/// Per-frame curve data: each curve's Hermite segments, and each patch's corners.
///
/// Segments are kept in Hermite form (not power basis) so that a curve passes through its feature points exactly,
/// bit for bit: neighbouring curves meet at a corner without a rounding crack.
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceFrame<T> {
    /// `[Pᵢ, Pᵢ₊₁, Tᵢ, Tᵢ₊₁]` per segment.
    pub segments: Vec<[T; 4]>,
    /// Per curve: [first segment, segment count] (count ≥ 1; a one-point curve has one constant segment).
    pub curve_segments: Vec<[u32; 2]>,
    /// Per patch: [P10, P20, P30, P40].
    pub corners: Vec<[T; 4]>,
}

impl<T> Default for SurfaceFrame<T> {
    fn default() -> Self {
        SurfaceFrame {
            segments: Vec::new(),
            curve_segments: Vec::new(),
            corners: Vec::new(),
        }
    }
}

impl<T: Lin> SurfaceFrame<T> {
    #[inline]
    fn curve(&self, r: CurveRef, u: f32) -> (T, T) {
        let [first, n] = self.curve_segments[r.curve as usize];
        let s = if r.reversed { 1.0 - u } else { u };
        let (i, t) = crate::hermite::locate_segment(n as usize, s);
        let [p0, p1, t0, t1] = self.segments[first as usize + i];
        let h = crate::hermite::hermite_basis(t);
        let p = p0 * h[0] + p1 * h[1] + t0 * h[2] + t1 * h[3];
        let g = crate::hermite::hermite_basis_derivative(t);
        let dp = (p0 * g[0] + p1 * g[1] + t0 * g[2] + t1 * g[3]) * (n as f32);
        (p, if r.reversed { dp * -1.0 } else { dp })
    }

    #[inline]
    fn curve_point(&self, r: CurveRef, u: f32) -> T {
        let [first, n] = self.curve_segments[r.curve as usize];
        let s = if r.reversed { 1.0 - u } else { u };
        let (i, t) = crate::hermite::locate_segment(n as usize, s);
        let [p0, p1, t0, t1] = self.segments[first as usize + i];
        let h = crate::hermite::hermite_basis(t);
        p0 * h[0] + p1 * h[1] + t0 * h[2] + t1 * h[3]
    }

    /// The point at `t` ∈ [0, 1] along side `side` of patch `patch` (0: v = 0, 1: u = 0, 2: v = 1, 3: u = 1; `t` runs
    /// along u or v): the boundary curve itself, as [`SurfaceFrame::eval`] returns it on the border.
    #[inline]
    pub fn side_point(&self, net: &FaceNet, patch: usize, side: usize, t: f32) -> T {
        self.curve_point(net.patches[patch].sides[side % 4], t)
    }

    /// H(u, v) on patch `patch` (eq. 1). On the patch's border it returns the boundary curve itself, bit for bit,
    /// so two patches that share a curve agree exactly along it.
    #[inline]
    pub fn eval(&self, net: &FaceNet, patch: usize, u: f32, v: f32) -> T {
        let p = &net.patches[patch];
        if v == 0.0 {
            return self.curve_point(p.sides[0], u);
        }
        if v == 1.0 {
            return self.curve_point(p.sides[2], u);
        }
        if u == 0.0 {
            return self.curve_point(p.sides[1], v);
        }
        if u == 1.0 {
            return self.curve_point(p.sides[3], v);
        }
        let [p10, p20, p30, p40] = self.corners[patch];
        let b1 = self.curve_point(p.sides[0], u);
        let b2 = self.curve_point(p.sides[1], v);
        let b3 = self.curve_point(p.sides[2], u);
        let b4 = self.curve_point(p.sides[3], v);
        let (iu, iv) = (1.0 - u, 1.0 - v);
        b2 * iu + b4 * u + b1 * iv + b3 * v - (p10 * (iu * iv) + p20 * (u * iv) + p30 * (u * v) + p40 * (iu * v))
    }

    /// (H, ∂H/∂u, ∂H/∂v) on patch `patch`.
    #[inline]
    pub fn eval_with_derivatives(&self, net: &FaceNet, patch: usize, u: f32, v: f32) -> (T, T, T) {
        let p = &net.patches[patch];
        let [p10, p20, p30, p40] = self.corners[patch];
        let (b1, d1) = self.curve(p.sides[0], u);
        let (b2, d2) = self.curve(p.sides[1], v);
        let (b3, d3) = self.curve(p.sides[2], u);
        let (b4, d4) = self.curve(p.sides[3], v);
        let (iu, iv) = (1.0 - u, 1.0 - v);
        // The same border rule as `eval`, so both give the same bits.
        let h = if v == 0.0 {
            b1
        } else if v == 1.0 {
            b3
        } else if u == 0.0 {
            b2
        } else if u == 1.0 {
            b4
        } else {
            b2 * iu + b4 * u + b1 * iv + b3 * v - (p10 * (iu * iv) + p20 * (u * iv) + p30 * (u * v) + p40 * (iu * v))
        };
        let hu = b4 - b2 + d1 * iv + d3 * v - ((p20 - p10) * iv + (p30 - p40) * v);
        let hv = d2 * iu + d4 * u + b3 - b1 - ((p40 - p10) * iu + (p30 - p20) * u);
        (h, hu, hv)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synthetic::synthetic_head;

    fn grid_net_json() -> serde_json::Value {
        serde_json::to_value(&synthetic_head(&Default::default()).net.file).unwrap()
    }

    fn expect_err(v: serde_json::Value) -> CoreError {
        FaceNet::from_json_str(&v.to_string()).unwrap_err()
    }

    #[test]
    fn the_synthetic_net_validates() {
        let v = grid_net_json();
        let net = FaceNet::from_json_str(&v.to_string()).unwrap();
        assert!(!net.patches.is_empty());
    }

    #[test]
    fn unknown_point_names_the_curve() {
        let mut v = grid_net_json();
        v["curves"][0]["points"][1] = "3.1".into();
        v["points"] = serde_json::json!(
            v["points"]
                .as_array()
                .unwrap()
                .iter()
                .filter(|p| *p != "3.1")
                .collect::<Vec<_>>()
        );
        match expect_err(v) {
            CoreError::UnknownPoint { curve, point } => {
                assert_eq!(point, "3.1");
                assert!(!curve.is_empty());
            }
            e => panic!("{e}"),
        }
    }

    #[test]
    fn mismatched_corner_names_patch_and_corner() {
        let mut v = grid_net_json();
        let b1 = v["regions"][0]["patches"][0]["b1"].as_str().unwrap().to_owned();
        v["regions"][0]["patches"][0]["b1"] = format!("-{}", b1.trim_start_matches('-')).into();
        match expect_err(v) {
            CoreError::CornerMismatch { patch, corner, .. } => {
                assert_eq!(patch, "r0_p0");
                assert_eq!(corner, "P10");
            }
            e => panic!("{e}"),
        }
    }

    #[test]
    fn an_open_boundary_is_rejected() {
        let mut v = grid_net_json();
        // Replace a side by a curve elsewhere on the net: the loop no longer closes.
        let other = v["curves"][10]["id"].as_str().unwrap().to_owned();
        v["regions"][0]["patches"][0]["b4"] = other.into();
        assert!(matches!(expect_err(v), CoreError::CornerMismatch { .. }));
    }

    #[test]
    fn degenerate_and_duplicate_curves_are_rejected() {
        let mut v = grid_net_json();
        let p = v["curves"][0]["points"][0].clone();
        v["curves"][0]["points"] = serde_json::json!([p, p]);
        assert!(matches!(expect_err(v), CoreError::DegenerateCurve { .. }));
        let mut v = grid_net_json();
        v["curves"][0]["points"] = serde_json::json!([]);
        assert!(matches!(expect_err(v), CoreError::DegenerateCurve { .. }));
        let mut v = grid_net_json();
        let id = v["curves"][0]["id"].clone();
        v["curves"][1]["id"] = id;
        assert!(matches!(expect_err(v), CoreError::DuplicateId { kind: "curve", .. }));
    }

    #[test]
    fn unknown_curve_and_broken_chain_are_rejected() {
        let mut v = grid_net_json();
        v["regions"][0]["patches"][0]["b2"] = "nope".into();
        assert!(matches!(expect_err(v), CoreError::UnknownCurve { .. }));
        let mut v = grid_net_json();
        let a = v["curves"][0]["id"].clone();
        let b = v["curves"][20]["id"].clone();
        v["chains"] = serde_json::json!([[a, b]]);
        assert!(matches!(expect_err(v), CoreError::ChainBreak { .. }));
    }

    #[test]
    fn syntax_errors_carry_line_and_column() {
        let err = FaceNet::from_json_str("{\n  \"format\": \"hypoface-net\",\n  \"version\": x }").unwrap_err();
        match err {
            CoreError::Json { line, column, .. } => {
                assert_eq!(line, 3);
                assert!(column > 0);
            }
            e => panic!("{e}"),
        }
        assert!(matches!(
            FaceNet::from_json_str(r#"{"format":"other","version":1,"points":[],"curves":[],"regions":[]}"#),
            Err(CoreError::NetFormat { .. })
        ));
        assert!(matches!(
            FaceNet::from_json_str(r#"{"format":"hypoface-net","version":1,"points":[],"curves":[],"regions":[]}"#),
            Err(CoreError::InvalidNet { .. })
        ));
    }

    #[test]
    fn bad_positions_are_typed_errors() {
        let head = synthetic_head(&Default::default());
        let mut pts = head.neutral_points.clone();
        pts[3] = Vec3::new(f32::NAN, 0.0, 0.0);
        assert!(matches!(
            head.net.check_positions(&pts),
            Err(CoreError::NonFinitePoint { .. })
        ));
        let mut pts = head.neutral_points.clone();
        let c = &head.net.curves[0];
        pts[c.points[1] as usize] = pts[c.points[0] as usize];
        assert!(matches!(
            head.net.check_positions(&pts),
            Err(CoreError::CoincidentPoints { .. })
        ));
        assert!(matches!(
            head.net.check_positions(&pts[1..]),
            Err(CoreError::PointCount { .. })
        ));
    }
}
