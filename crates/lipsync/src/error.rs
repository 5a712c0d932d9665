//! The crate's error type.

/// Everything that can go wrong in hypoface-lipsync.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum LipsyncError {
    /// An argument out of range.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A data file (lip table, coarticulation parameters) is malformed.
    #[error("{what}, line {line}: {message}")]
    Data {
        /// Which file.
        what: String,
        /// 1-based line (0 when not tied to a line).
        line: usize,
        /// What was expected.
        message: String,
    },
    /// A timing file from another engine is malformed.
    #[error("{format} line {line}, {field}: {message}")]
    Import {
        /// Which format.
        format: &'static str,
        /// 1-based line.
        line: usize,
        /// The field.
        field: String,
        /// What was expected.
        message: String,
    },
    /// A recording could not be read: not a WAV, FLAC or Ogg Vorbis file, damaged, empty or too long.
    #[error("{path}: {message}")]
    Audio {
        /// The file.
        path: String,
        /// What was wrong.
        message: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
}
