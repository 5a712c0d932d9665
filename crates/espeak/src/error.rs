//! The crate's error type.

/// Everything that can go wrong in hypoface-espeak.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum EspeakError {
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
    /// The lip-sync step after synthesis.
    #[error(transparent)]
    Lipsync(#[from] hypoface_lipsync::LipsyncError),
}
