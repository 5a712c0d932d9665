//! The procedural default head of hypoface, built in code from named anthropometric parameters ([`HeadParams`]):
//! skin with separate upper and lower lips and lids, a closed mouth cavity, teeth and gums, tongue, eyeballs with
//! iris and pupil; every MPEG-4 feature point known by construction; FAPU; and the hypothetical-face net.
//!
//! The skin is a control cage ([`build_skin`]: a ray grid over skull, face and neck, with the mouth and the eyes
//! rebuilt as concentric edge loops) refined by two Catmull–Clark levels with semi-sharp creases ([`catmull_clark`]);
//! cage vertices keep their indices, so the lip and lid feature points are exact loop vertices.
//!
//! Coordinates: MPEG-4 — x the face's own left, y up, z out of the face; millimetres; origin between the pupils.
//!
//! # Example
//! ```
//! use hypoface_head_gen::{HeadParams, generate};
//!
//! // A variant of the default head, one parameter away.
//! let params = HeadParams::default().with_settings(&["mouth_width=56"])?;
//! let head = generate(&params)?;
//! let corner = |n: &str| head.feature_points[&n.parse().unwrap()].position;
//! // MW0, the mouth width FAPU, follows the parameter (outer corners 8.3 and 8.4).
//! assert!(((corner("8.3") - corner("8.4")).length() - 56.0).abs() < 2.0);
//! assert_eq!(head.skin.mouth.rings.len(), 5);
//! # Ok::<(), hypoface_head_gen::HeadError>(())
//! ```

mod assets;
mod features;
mod glb;
mod lip_figures;
mod mesh;
mod params;
mod parts;
mod rig;
mod sdf;
mod skin;
mod subdivide;

pub use assets::{ASSET_FILES, asset_bytes, write_assets};
pub use features::{FeaturePoint, feature_points};
pub use glb::{METRES_PER_MM, write_glb};
pub use hypoface_core::{JAW_GROUP, LEFT_EYE_GROUP, RIGHT_EYE_GROUP, SKULL_GROUP};
pub use lip_figures::{H_SHAPE, W_SHAPE, encode_frame};
pub use mesh::{HeadMesh, Submesh};
pub use params::HeadParams;
pub use parts::{PartsLayout, build_parts};
pub use rig::HeadRig;
pub use sdf::HeadSdf;
pub use skin::{COLUMNS, EdgeLoops, SkinLayout, build_skin, column_angle};
pub use subdivide::{Creases, Subdivided, catmull_clark};

use glam::Vec3;

/// Errors of the head generator.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum HeadError {
    /// The surface model rejected the head (a bug in the generator or parameters far outside human ranges).
    #[error(transparent)]
    Core(#[from] hypoface_core::CoreError),
    /// Feature points or FAPU.
    #[error(transparent)]
    Fap(#[from] fap_codec::FapError),
    /// A head parameter that does not exist.
    #[error("no head parameter called `{name}` (known: {known})")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// The parameters there are.
        known: String,
    },
    /// A head parameter setting that is not `NAME=MILLIMETRES` with a positive number.
    #[error("head parameter `{name}`: `{value}` is not a positive length in millimetres")]
    BadParameter {
        /// The parameter (or the whole setting).
        name: String,
        /// What was given.
        value: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A pose that does not fit the head: the feature point is neither on a bound vertex nor in the net.
    #[error("feature point {point} cannot be posed: it is on no bound vertex and not in the net")]
    Pose {
        /// The feature point.
        point: String,
    },
}

/// A generated head.
#[derive(Clone, Debug)]
pub struct Head {
    /// The parameters it was made from.
    pub params: HeadParams,
    /// Geometry.
    pub mesh: HeadMesh,
    /// Skin layout.
    pub skin: SkinLayout,
    /// Parts layout.
    pub parts: PartsLayout,
    /// Every MPEG-4 feature point of the head.
    pub feature_points: std::collections::BTreeMap<hypoface_core::FeaturePointId, FeaturePoint>,
    /// The hypothetical-face net.
    pub net: hypoface_core::FaceNet,
}

/// The skin's submeshes, subdivided together.
const SUBDIVIDED: [&str; 3] = ["skin", "lid_tuck", "mouth"];
/// Catmull–Clark levels over the cage.
pub const SUBDIVISION_LEVELS: usize = 2;
/// Subdivides the skin `SUBDIVISION_LEVELS` times; returns the lip line's upper and lower chains, refined with it.
fn subdivide_skin(mesh: &mut HeadMesh, skin: &SkinLayout, levels: usize) -> (Vec<u32>, Vec<u32>) {
    let (mut upper, mut lower) = (skin.mouth.upper(0), skin.mouth.lower(0));
    let mut creases = skin.creases.clone();
    for _ in 0..levels {
        let step = catmull_clark(mesh, &SUBDIVIDED, &creases);
        let refine = |chain: &[u32]| -> Vec<u32> {
            let mut out = Vec::with_capacity(chain.len() * 2);
            for w in chain.windows(2) {
                out.push(w[0]);
                if let Some(&e) = step.edge_points.get(&(w[0].min(w[1]), w[0].max(w[1]))) {
                    out.push(e);
                }
            }
            out.extend(chain.last());
            out
        };
        upper = refine(&upper);
        lower = refine(&lower);
        creases = step.creases;
    }
    (upper, lower)
}

/// The neutral mouth is closed (MPEG-4): after smoothing, the two sides of the lip line (the upper lip's chain and
/// the lower lip's) are put back together, on their average.
fn close_mouth(mesh: &mut HeadMesh, upper: &[u32], lower: &[u32]) {
    for (&u, &l) in upper.iter().zip(lower) {
        let m = (mesh.positions[u as usize] + mesh.positions[l as usize]) * 0.5;
        mesh.positions[u as usize] = m;
        mesh.positions[l as usize] = m;
    }
}

/// Generates the head.
pub fn generate(params: &HeadParams) -> Result<Head, HeadError> {
    generate_with_levels(params, SUBDIVISION_LEVELS)
}

/// The head with `levels` Catmull–Clark levels over the skin's cage (1–3; [`generate`] uses
/// [`SUBDIVISION_LEVELS`]): one level less is a lighter mesh of the same head, a quarter of the skin's triangles,
/// for a renderer that cannot afford the full one (bind it to the full head's net: `Face::lighter`).
pub fn generate_with_levels(params: &HeadParams, levels: usize) -> Result<Head, HeadError> {
    let mut mesh = HeadMesh::default();
    let skin = build_skin(params, &mut mesh);
    // Catmull–Clark levels refine the cage; cage vertices keep their indices.
    let (upper, lower) = subdivide_skin(&mut mesh, &skin, levels.clamp(1, 3));
    close_mouth(&mut mesh, &upper, &lower);
    let parts = build_parts(params, &mut mesh);
    let feature_points = feature_points(&mesh, &skin, &parts);
    let net = hypoface_core::FaceNet::standard()?;
    Ok(Head {
        params: *params,
        mesh,
        skin,
        parts,
        feature_points,
        net,
    })
}

impl Head {
    /// Neutral feature-point positions by name.
    pub fn feature_point_positions(&self) -> std::collections::HashMap<hypoface_core::FeaturePointId, Vec3> {
        self.feature_points.iter().map(|(k, v)| (*k, v.position)).collect()
    }

    /// The net's neutral point array.
    pub fn neutral_points(&self) -> Result<Vec<Vec3>, HeadError> {
        Ok(self.net.positions_from_map(&self.feature_point_positions())?)
    }

    /// Binds the whole head to its net; the parts no patch takes get their rigid groups.
    pub fn bind(&self) -> Result<hypoface_core::Binding, HeadError> {
        let mut b = hypoface_core::Binding::new(
            &self.net,
            &self.neutral_points()?,
            &self.mesh.positions,
            &self.mesh.parts,
            &hypoface_core::BindOptions::default(),
        )?;
        for v in b.unbound.clone() {
            b.set_rigid_group(v as usize, self.mesh.rigid_groups[v as usize])?;
        }
        Ok(b)
    }

    /// Smooth per-vertex normals (area-weighted, the core's `vertex_normals`).
    pub fn normals(&self) -> Result<Vec<Vec3>, HeadError> {
        let rings = hypoface_core::VertexRings::from_triangles(self.mesh.positions.len(), &self.mesh.all_triangles())?;
        let mut out = vec![hypoface_core::MeshVertex::default(); self.mesh.positions.len()];
        hypoface_core::vertex_normals(&self.mesh.positions, &rings, &mut out)?;
        Ok(out.iter().map(|v| Vec3::from_array(v.normal)).collect())
    }

    /// How many triangles at the start of [`HeadMesh::all_triangles`] belong to the skin, which is wound
    /// counter-clockwise seen from outside and can be drawn with back faces culled.
    pub fn skin_triangles(&self) -> usize {
        self.mesh
            .submeshes
            .iter()
            .take_while(|s| s.name == "skin")
            .map(|s| s.triangles().len())
            .sum()
    }

    /// The display material of every vertex: linear RGB colour and, in alpha, gloss (0 matte … 1 wet), as
    /// `hypoface_gpu::FaceRenderer` takes it.
    pub fn materials(&self) -> Vec<[f32; 4]> {
        use hypoface_core::PartLabel as P;
        let colors = self.colors();
        self.mesh
            .parts
            .iter()
            .zip(colors)
            .map(|(p, c)| {
                let gloss = match p {
                    P::Skin => 0.10,
                    P::UpperLip | P::LowerLip => 0.35,
                    P::UpperTeeth | P::LowerTeeth => 0.45,
                    P::UpperGums | P::LowerGums => 0.4,
                    P::UpperEyelid | P::LowerEyelid => 0.15,
                    P::Tongue => 0.5,
                    P::LeftEye | P::RightEye => 0.9,
                    _ => 0.0,
                };
                [c.x, c.y, c.z, gloss]
            })
            .collect()
    }

    /// The display colour of every vertex (linear RGB), from its material and part.
    pub fn colors(&self) -> Vec<Vec3> {
        use hypoface_core::PartLabel as P;
        let mut c: Vec<Vec3> = self
            .mesh
            .parts
            .iter()
            .map(|p| match p {
                P::UpperLip | P::LowerLip => Vec3::new(0.62, 0.27, 0.26),
                _ => Vec3::new(0.80, 0.55, 0.42),
            })
            .collect();
        let skin: std::collections::HashSet<u32> = self
            .mesh
            .submeshes
            .iter()
            .filter(|s| s.name == "skin")
            .flat_map(|s| s.faces.iter().flatten().copied())
            .collect();
        // The inside of the mouth darkens with depth behind the lips: pink mucosa at the lip line, near black at the
        // back, as light reaches it less.
        let lip_z = hypoface_core::FeaturePointId::new(2, 2)
            .ok()
            .and_then(|id| self.feature_points.get(&id))
            .map_or(80.0, |f| f.position.z);
        let cavity = |q: Vec3| {
            let t = ((lip_z - q.z - 2.0) / 16.0).clamp(0.0, 1.0);
            let t = t * t * (3.0 - 2.0 * t);
            Vec3::new(0.52, 0.17, 0.17).lerp(Vec3::new(0.08, 0.015, 0.015), t)
        };
        for s in &self.mesh.submeshes {
            let col = match s.material {
                "eye_white" => Vec3::new(0.92, 0.92, 0.90),
                "iris" => Vec3::new(0.22, 0.32, 0.45),
                "pupil" => Vec3::new(0.02, 0.02, 0.02),
                "teeth" => Vec3::new(0.92, 0.90, 0.82),
                "gums" => Vec3::new(0.75, 0.30, 0.32),
                "tongue" => Vec3::new(0.72, 0.30, 0.30),
                "mouth" => Vec3::new(0.35, 0.08, 0.08),
                "conjunctiva" => Vec3::new(0.78, 0.42, 0.40),
                _ => continue,
            };
            for t in &s.faces {
                for &v in t {
                    if !matches!(s.material, "mouth" | "conjunctiva") || !skin.contains(&v) {
                        c[v as usize] = if s.material == "mouth" {
                            cavity(self.mesh.positions[v as usize])
                        } else {
                            col
                        };
                    }
                }
            }
        }
        c
    }
}
