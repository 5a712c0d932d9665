//! Bring your own head: read a glTF or OBJ head, find its MPEG-4 feature points, bind it to the hypothetical face.
//!
//! Work in progress; see the module docs.

mod error;
mod field;
mod fit;
mod gltf;
mod head_file;
mod import;
mod loops;
mod mouth;
mod obj;
mod orient;
mod parts;
mod scene;
mod similarity;
mod spatial;
mod template;
pub mod test_heads;

pub use error::ImportError;
pub use head_file::{HEAD_JSON, HEAD_OBJ};
pub use import::{ImportOptions, ImportedHead, MeshInfo, MeshRole, Mouth, Units, import_head, import_scene};
#[doc(hidden)]
pub use loops::boundary_loops;
pub use scene::{MAX_FILE_BYTES, MAX_TRIANGLES, MAX_VERTICES, Scene, SceneMesh};
