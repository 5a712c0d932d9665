//! The crate's error type.

/// Everything that can go wrong in the `hypoface` library. Each lower crate's error comes through as it is, so a
/// caller can match on it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The surface model (net, binding, deformation).
    #[error(transparent)]
    Core(#[from] hypoface_core::CoreError),
    /// FAPs, FAPU, `.fap` files, the lip encoder.
    #[error(transparent)]
    Fap(#[from] fap_codec::FapError),
    /// Timelines, lip shapes, coarticulation, importers.
    #[error(transparent)]
    Lipsync(#[from] hypoface_lipsync::LipsyncError),
    /// espeak-ng.
    #[cfg(feature = "espeak")]
    #[error(transparent)]
    Espeak(#[from] hypoface_espeak::EspeakError),
    /// The default head.
    #[cfg(feature = "default-head")]
    #[error(transparent)]
    Head(#[from] hypoface_head_gen::HeadError),
    /// Importing a glTF/OBJ head.
    #[cfg(feature = "import")]
    #[error(transparent)]
    Import(#[from] hypoface_import::ImportError),
    /// The GPU.
    #[cfg(feature = "gpu")]
    #[error(transparent)]
    Gpu(#[from] hypoface_gpu::GpuError),
    /// A mesh or feature points a face cannot be made of.
    #[error("invalid face: {0}")]
    InvalidFace(String),
    /// A FAP frame that moves the face somewhere it cannot be posed.
    #[error("invalid pose: {0}")]
    InvalidPose(String),
    /// Bad text markup (SSML and the face's `<express>`), at its 1-based line and column.
    #[error("markup {line}:{column}: {message}")]
    Markup {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A bad line in a data table (the ARKit shape table …): its 1-based line and field.
    #[error("table line {line}, field {field}: {message}")]
    Table {
        /// 1-based line.
        line: usize,
        /// 1-based field (tab-separated).
        field: usize,
        /// What is wrong and what was expected.
        message: String,
    },
    /// A file could not be written (or read).
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// An argument out of range.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A WAV file could not be read or written.
    #[error("{path}: {source}")]
    Wav {
        /// The file.
        path: String,
        /// What the WAV codec said.
        source: hound::Error,
    },
    /// The background synthesis of a stream stopped (its thread could not start or ended early).
    #[error("speech stream: {0}")]
    Stream(String),
}
