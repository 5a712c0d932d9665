//! A synthetic test head: a patch net over the front of an ellipsoid with a dense, slightly bumpy mesh bound to it.
//! It stands in for the default head in tests and benchmarks (and in `hypoface bind` until the default head exists),
//! and scales to any vertex count.

use std::collections::HashMap;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use crate::{CoreError, CurveDef, FaceNet, FeaturePointId, NET_FORMAT, NetFile, PartLabel, PatchDef, RegionDef};

/// Shape of the synthetic head.
#[derive(Clone, Debug)]
pub struct SyntheticHeadOptions {
    /// Ellipsoid semi-axes (model units, millimetres): x = half width, y = half height, z = half depth.
    pub radii: Vec3,
    /// Approximate number of mesh vertices.
    pub vertices: usize,
    /// Amplitude of the bumps that give the mesh residuals off the surface.
    pub bump: f32,
}

impl Default for SyntheticHeadOptions {
    fn default() -> Self {
        SyntheticHeadOptions {
            radii: Vec3::new(75.0, 100.0, 90.0),
            vertices: 4000,
            bump: 1.5,
        }
    }
}

/// A net, its neutral feature points and a mesh to bind.
#[derive(Clone, Debug)]
pub struct SyntheticHead {
    /// The net (8 × 6 grid cells, patches two cells wide: 24 patches in 6 regions).
    pub net: FaceNet,
    /// Neutral feature points, in net order.
    pub neutral_points: Vec<Vec3>,
    /// Mesh vertices.
    pub positions: Vec<Vec3>,
    /// Their labels (the bottom two rows are lower lip, the rest skin).
    pub parts: Vec<PartLabel>,
    /// Triangles, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
}

impl SyntheticHead {
    /// Binds the head's mesh to its net at the neutral feature points.
    pub fn bind(&self, options: &crate::BindOptions) -> Result<crate::Binding, CoreError> {
        crate::Binding::new(&self.net, &self.neutral_points, &self.positions, &self.parts, options)
    }
}

const COLS: usize = 8;
const ROWS: usize = 6;
const AZIMUTH_RAD: (f32, f32) = (-1.2, 1.2);
const ELEVATION_RAD: (f32, f32) = (-0.9, 1.0);

fn on_ellipsoid(radii: Vec3, azimuth: f32, elevation: f32) -> Vec3 {
    // x = face's left, y up, z out of the face.
    Vec3::new(
        radii.x * azimuth.sin() * elevation.cos(),
        radii.y * elevation.sin(),
        radii.z * azimuth.cos() * elevation.cos(),
    )
}

fn grid_angles(col: f32, row: f32) -> (f32, f32) {
    (
        AZIMUTH_RAD.0 + (AZIMUTH_RAD.1 - AZIMUTH_RAD.0) * col / COLS as f32,
        ELEVATION_RAD.0 + (ELEVATION_RAD.1 - ELEVATION_RAD.0) * row / ROWS as f32,
    )
}

/// The synthetic net's file: (COLS+1)·(ROWS+1) = 63 points named after the first 63 MPEG-4 feature points (the names
/// carry no anatomy here), horizontal curves two cells long (n = 2), vertical curves one cell long, chains along every
/// grid line.
pub fn synthetic_net_file() -> NetFile {
    let names: Vec<String> = FeaturePointId::all()
        .take((COLS + 1) * (ROWS + 1))
        .map(|p| p.to_string())
        .collect();
    let name = |c: usize, r: usize| names[r * (COLS + 1) + c].clone();
    let mut curves = Vec::new();
    let mut chains = Vec::new();
    for r in 0..=ROWS {
        let mut chain = Vec::new();
        for k in 0..COLS / 2 {
            let id = format!("h{r}_{k}");
            curves.push(CurveDef {
                id: id.clone(),
                points: (0..3).map(|j| name(2 * k + j, r)).collect(),
            });
            chain.push(id);
        }
        chains.push(chain);
    }
    for k in 0..=COLS / 2 {
        let mut chain = Vec::new();
        for r in 0..ROWS {
            let id = format!("v{k}_{r}");
            curves.push(CurveDef {
                id: id.clone(),
                points: vec![name(2 * k, r), name(2 * k, r + 1)],
            });
            chain.push(id);
        }
        chains.push(chain);
    }
    let regions = (0..ROWS)
        .map(|r| RegionDef {
            id: format!("row{r}"),
            patches: (0..COLS / 2)
                .map(|k| PatchDef {
                    id: format!("r{r}_p{k}"),
                    b1: format!("h{r}_{k}"),
                    b2: format!("v{k}_{r}"),
                    b3: format!("h{}_{k}", r + 1),
                    b4: format!("v{}_{r}", k + 1),
                    parts: if r < 2 {
                        vec![PartLabel::LowerLip]
                    } else {
                        vec![PartLabel::Skin]
                    },
                })
                .collect(),
        })
        .collect();
    NetFile {
        format: NET_FORMAT.into(),
        version: 1,
        tension: 1.0,
        points: names,
        curves,
        chains,
        regions,
    }
}

/// Builds the synthetic head.
pub fn synthetic_head(options: &SyntheticHeadOptions) -> SyntheticHead {
    let file = synthetic_net_file();
    let net = match FaceNet::from_file(file) {
        Ok(net) => net,
        // The generator above is fixed; a failure here is a bug caught by the tests.
        Err(e) => unreachable!("synthetic net is invalid: {e}"),
    };
    let neutral_points = (0..=ROWS)
        .flat_map(|r| (0..=COLS).map(move |c| (c, r)))
        .map(|(c, r)| {
            let (a, e) = grid_angles(c as f32, r as f32);
            on_ellipsoid(options.radii, a, e)
        })
        .collect();
    // A mesh grid over the same angular range, with bumps along the ellipsoid normal.
    let aspect = COLS as f32 / ROWS as f32;
    let nv = ((options.vertices.max(4) as f32 / aspect).sqrt().round() as usize).max(2);
    let nu = (options.vertices.max(4) / nv).max(2);
    let mut positions = Vec::with_capacity(nu * nv);
    let mut parts = Vec::with_capacity(nu * nv);
    for j in 0..nv {
        for i in 0..nu {
            let (c, r) = (
                i as f32 / (nu - 1) as f32 * COLS as f32,
                j as f32 / (nv - 1) as f32 * ROWS as f32,
            );
            let (a, e) = grid_angles(c, r);
            let p = on_ellipsoid(options.radii, a, e);
            let normal = (p / (options.radii * options.radii)).normalize_or_zero();
            let bump = options.bump * (3.0 * a).sin() * (4.0 * e).cos();
            positions.push(p + normal * bump);
            parts.push(if r < 2.0 { PartLabel::LowerLip } else { PartLabel::Skin });
        }
    }
    let mut triangles = Vec::with_capacity((nu - 1) * (nv - 1) * 2);
    for j in 0..nv - 1 {
        for i in 0..nu - 1 {
            let a = (j * nu + i) as u32;
            let (b, c, d) = (a + 1, a + 1 + nu as u32, a + nu as u32);
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    SyntheticHead {
        net,
        neutral_points,
        positions,
        parts,
        triangles,
    }
}

/// A bindable head as a JSON file: the net, the neutral feature points by name, the mesh vertices and their labels.
///
/// ```json
/// { "net": { "format": "hypoface-net", … }, "feature_points": { "2.1": [0, -90, 60], … },
///   "vertices": [[x, y, z], …], "parts": ["skin", …] }
/// ```
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeadFile {
    /// The net.
    pub net: NetFile,
    /// Neutral feature-point positions.
    pub feature_points: HashMap<FeaturePointId, [f32; 3]>,
    /// Mesh vertices.
    pub vertices: Vec<[f32; 3]>,
    /// One label per vertex.
    pub parts: Vec<PartLabel>,
    /// Triangles (optional).
    #[serde(default)]
    pub triangles: Vec<[u32; 3]>,
}

impl HeadFile {
    /// Reads a head file and validates its net and points.
    pub fn load(path: &std::path::Path) -> Result<SyntheticHead, CoreError> {
        let text = std::fs::read_to_string(path).map_err(|source| CoreError::Io {
            path: path.display().to_string(),
            source,
        })?;
        let file: HeadFile = serde_json::from_str(&text).map_err(|e| CoreError::json(e).in_file(path))?;
        file.into_head().map_err(|e| e.in_file(path))
    }

    /// Validates the net and resolves the feature points.
    pub fn into_head(self) -> Result<SyntheticHead, CoreError> {
        let net = FaceNet::from_file(self.net)?;
        let map = self
            .feature_points
            .into_iter()
            .map(|(k, v)| (k, Vec3::from_array(v)))
            .collect();
        let neutral_points = net.positions_from_map(&map)?;
        Ok(SyntheticHead {
            net,
            neutral_points,
            positions: self.vertices.into_iter().map(Vec3::from_array).collect(),
            parts: self.parts,
            triangles: self.triangles,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vertex_count_is_close_to_the_request() {
        for n in [1000, 10_000, 100_000] {
            let h = synthetic_head(&SyntheticHeadOptions {
                vertices: n,
                ..Default::default()
            });
            assert!(
                (h.positions.len() as f64 / n as f64 - 1.0).abs() < 0.05,
                "{n}: {}",
                h.positions.len()
            );
            assert_eq!(h.positions.len(), h.parts.len());
        }
    }

    #[test]
    fn head_file_round_trips() {
        let h = synthetic_head(&Default::default());
        let file = HeadFile {
            net: h.net.file.clone(),
            feature_points: h
                .net
                .points
                .iter()
                .zip(&h.neutral_points)
                .map(|(k, v)| (*k, v.to_array()))
                .collect(),
            vertices: h.positions.iter().map(|p| p.to_array()).collect(),
            parts: h.parts.clone(),
            triangles: h.triangles.clone(),
        };
        let text = serde_json::to_string(&file).unwrap();
        let back: HeadFile = serde_json::from_str(&text).unwrap();
        let h2 = back.into_head().unwrap();
        assert_eq!(h2.neutral_points, h.neutral_points);
        assert_eq!(h2.positions, h.positions);
    }
}
