//! The crate's error type.

/// Everything that can go wrong in hypoface-speech.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SpeechError {
    /// libespeak-ng (or its voice data) is not installed.
    #[error(
        "espeak-ng is not available ({library}: {why}); install it with `apt-get install espeak-ng libespeak-ng1` (Debian/Ubuntu)"
    )]
    EspeakMissing {
        /// The library tried.
        library: String,
        /// What failed.
        why: String,
    },
    /// A voice espeak does not know; lists the ones it does.
    #[error("unknown voice {voice:?}; available voices: {}", available.join(", "))]
    UnknownVoice {
        /// The voice asked for.
        voice: String,
        /// Every voice identifier installed.
        available: Vec<String>,
    },
    /// Text that cannot be spoken (empty, NUL bytes).
    #[error("invalid text: {0}")]
    InvalidText(String),
    /// An argument out of range.
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// espeak reported a failure.
    #[error("speech synthesis failed: {0}")]
    Synthesis(String),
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
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
}
