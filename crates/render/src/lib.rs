//! CPU renders of hypoface heads: a small deterministic rasterizer ([`render`]: perspective camera, z-buffer,
//! two-sided Lambert shading, per-vertex colours) for any mesh, the default head's views with its feature points and
//! hypothetical-face net ([`render_views`], the paper's Fig. 2) and the paper's lip figures ([`render_lip_figures`],
//! Fig. 10 and 11). The GPU renderer lives in `hypoface-gpu`; this one needs no device and gives the same bytes on
//! every machine, which makes it the one the figures in `docs/` and the tests use.
//!
//! # Example
//! ```
//! use hypoface_render::{View, render};
//! use glam::Vec3;
//!
//! // One triangle facing the camera, drawn red on the grey background.
//! let positions = [Vec3::new(-40.0, -40.0, 0.0), Vec3::new(40.0, -40.0, 0.0), Vec3::new(0.0, 40.0, 0.0)];
//! let normals = [Vec3::Z; 3];
//! let colors = [Vec3::new(0.9, 0.1, 0.1); 3];
//! let view = View { target: Vec3::ZERO, ..View::head(0.0, (64, 64)) };
//! let (image, depth) = render(&view, &positions, &normals, &colors, &[[0, 1, 2]]);
//! let centre = image.get_pixel(32, 36);
//! assert!(centre[0] > centre[1] && depth[36 * 64 + 32].is_finite());
//! # Ok::<(), hypoface_render::RenderError>(())
//! ```

mod error;
mod figures;
mod raster;
mod views;

pub use error::RenderError;
pub(crate) use error::{image_error, io_error};
pub use figures::render_lip_figures;
pub use raster::{NO_LABEL, View, dot, polyline, render, render_labels};
pub use views::{MeshViews, confidence_rgb, render_mesh_views, render_views};
