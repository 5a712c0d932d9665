//! The crate's error type.

use std::path::Path;

/// Everything that can go wrong in hypoface-render.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// The surface model rejected the mesh or the net.
    #[error(transparent)]
    Core(#[from] hypoface_core::CoreError),
    /// FAPs or the lip encoder.
    #[error(transparent)]
    Fap(#[from] fap_codec::FapError),
    /// The head (generation, binding, posing).
    #[error(transparent)]
    Head(#[from] hypoface_head_gen::HeadError),
    /// A folder could not be made.
    #[error("{path}: {source}")]
    Io {
        /// The folder or file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A picture could not be encoded or written.
    #[error("{path}: {source}")]
    Image {
        /// The file.
        path: String,
        /// What the encoder said.
        source: image::ImageError,
    },
}

pub(crate) fn io_error(path: &Path, source: std::io::Error) -> RenderError {
    RenderError::Io {
        path: path.display().to_string(),
        source,
    }
}

pub(crate) fn image_error(path: &Path, source: image::ImageError) -> RenderError {
    RenderError::Image {
        path: path.display().to_string(),
        source,
    }
}
