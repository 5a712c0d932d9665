//! Bring your own head: read a glTF (`.glb`/`.gltf`) or OBJ head — a scan, a mask, a game character, a head on a
//! full body — find which way it looks, which way is up, its units and its MPEG-4 feature points, open its mouth
//! where the lips are joined, give it the parts it lacks, and hand it over in the MPEG-4 frame for binding to the
//! hypothetical face (`hypoface::Face::import`).
//!
//! How: the default head (`hypoface-head-gen`, every feature point known by construction) is the template. Its
//! face is placed on the mesh (the mesh's symmetry plane gives the left–right axis; every front and up direction in
//! that plane, and for a body the crown at the mesh's top, seeds a similarity ICP), then its net's points are fitted
//! so that the template, deformed by its own binding — linear in the points — lies on the mesh
//! (a least-squares problem on about 90 points). The feature points are read off the fitted
//! template and put on the mesh. Left and right follow from up and front (x = y × z); names in the file never
//! decide them.
//!
//! Coordinates: the MPEG-4 frame — x the face's own left, y up, z out of the face; millimetres; origin between the
//! pupils. [`ImportedHead::feature_points_in_file`] gives the points back in the file's own coordinates.
//!
//! # Example
//! ```
//! use hypoface_import::test_heads::{VariantSpec, variant_head};
//! use hypoface_import::{ImportOptions, Scene, Units, import_scene};
//!
//! // A variant of the default head, re-meshed, in centimetres and turned 30° — then found again.
//! let built = variant_head(&VariantSpec {
//!     settings: vec!["mouth_width=54".into()],
//!     cell_mm: 2.0,
//!     units: Units::Cm,
//!     turn: glam::Quat::from_rotation_y(0.5),
//!     offset: glam::Vec3::new(0.0, 160.0, 0.0),
//!     eyes: true,
//!     body_vertices: 0,
//!     levels: 2,
//!     filled_mouth_open_jaw: None,
//!     filled_eyes: false,
//! })?;
//! let scene = Scene::from_bytes("variant.obj", built.obj.as_bytes())?;
//! let head = import_scene(&scene, &ImportOptions::default())?;
//! assert_eq!(head.units, Units::Cm);
//! let nose_tip = "9.3".parse().unwrap();
//! let found = head.feature_points_in_file()[&nose_tip];
//! assert!((found - built.truth[&nose_tip]).length() < 0.05 * built.ens0);
//! # Ok::<(), hypoface_import::ImportError>(())
//! ```

mod canonical;
mod confidence;
mod depth_map;
mod draco;
mod edit;
mod error;
mod field;
mod fit;
mod gltf;
mod head_file;
mod import;
mod landmarks;
mod loops;
mod meshopt;
mod mouth;
mod obj;
mod objects;
mod orient;
mod parts;
mod scene;
mod similarity;
mod spatial;
mod template;
pub mod test_heads;
mod texture;

pub use confidence::{
    CALIBRATED_FIT_MM, CHECK_BELOW_CONFIDENCE, CONFIDENCE_WITHIN_ENS0, UNMEASURED_CONFIDENCE, confidence_is_measured,
    cues_key, fit_gap_class,
};
pub use edit::PointSet;
pub use error::ImportError;
pub use head_file::{HEAD_GLB, HEAD_JSON, HEAD_OBJ};
pub use import::{ImportOptions, ImportedHead, MeshInfo, MeshRole, Mouth, Units, import_head, import_scene};
pub use scene::{MAX_FILE_BYTES, MAX_TRIANGLES, MAX_VERTICES, Scene, SceneMesh};
