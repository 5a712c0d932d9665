//! The crate's error type.

/// Everything that can go wrong in fap-codec. Library code returns these; it never panics on input.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum FapError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// Malformed `.fap` text: the first problem, with its 1-based line and column.
    #[error("{line}:{column}: {message}")]
    Parse {
        /// 1-based line.
        line: usize,
        /// 1-based column (of the offending token).
        column: usize,
        /// What was expected.
        message: String,
    },
    /// Input beyond the reader's limits (line length, frame count): refused rather than read into unbounded memory.
    #[error("{line}:{column}: limit exceeded: {message}")]
    Limit {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Which limit.
        message: String,
    },
    /// A FAP number outside 1–68.
    #[error("FAP {0} does not exist (FAPs are numbered 1-68)")]
    UnknownFap(u32),
    /// A feature point needed to measure FAPU or apply a FAP is missing.
    #[error("feature point {0} is missing from the face")]
    MissingFeaturePoint(String),
    /// A FAPU distance that is not positive and finite.
    #[error("FAPU {unit} measures {value}: the neutral face must give a positive distance")]
    BadFapu {
        /// The unit.
        unit: &'static str,
        /// The distance measured.
        value: f32,
    },
    /// A value that is not finite.
    #[error("{what} is not a finite number")]
    NonFinite {
        /// What.
        what: String,
    },
    /// An argument outside what it may be (an expression name or intensity …).
    #[error("{what}")]
    InvalidArgument {
        /// What was wrong and what was expected.
        what: String,
    },
    /// A FAP stream with a frame rate that is not positive and finite.
    #[error("frame rate {0} is not positive")]
    BadFrameRate(f32),
}
