//! The crate's error type.

use std::path::Path;

/// Everything that can go wrong in hypoface-core. Library code returns these; it never panics on input.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// A JSON file is malformed or does not have the expected shape.
    #[error("{}line {line}, column {column}: {message}", file.as_deref().map(|f| format!("{f}: ")).unwrap_or_default())]
    Json {
        /// The file, where known.
        file: Option<String>,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What was expected.
        message: String,
    },
    /// A validation error found in a named file.
    #[error("{file}: {source}")]
    InFile {
        /// The file.
        file: String,
        /// The problem.
        source: Box<CoreError>,
    },
    /// A net file's `format` field is not `hypoface-net`.
    #[error("not a hypoface net file: format is {found:?}, expected \"hypoface-net\"")]
    NetFormat {
        /// The format found.
        found: String,
    },
    /// A net file version this build does not read.
    #[error("net file version {found} is not supported (expected 1)")]
    NetVersion {
        /// The version found.
        found: u32,
    },
    /// A name that is not one of the 84 MPEG-4 feature points.
    #[error("{name:?} is not an MPEG-4 feature point (expected group.index, groups 2-11)")]
    UnknownFeaturePoint {
        /// The name.
        name: String,
    },
    /// A curve uses a point the net does not declare.
    #[error("curve {curve}: point {point} is not in the net's point list")]
    UnknownPoint {
        /// The curve.
        curve: String,
        /// The point.
        point: String,
    },
    /// Two items share an id.
    #[error("duplicate {kind} id {id:?}")]
    DuplicateId {
        /// Point, curve, region or patch.
        kind: &'static str,
        /// The id.
        id: String,
    },
    /// A curve with no points or a repeated point.
    #[error("curve {curve} is degenerate: {reason}")]
    DegenerateCurve {
        /// The curve.
        curve: String,
        /// Why.
        reason: String,
    },
    /// A patch or chain refers to a curve the net does not have.
    #[error("{owner}: unknown curve {curve:?}")]
    UnknownCurve {
        /// The patch or chain.
        owner: String,
        /// The reference.
        curve: String,
    },
    /// A patch's four sides do not meet at a corner: the boundary is open or mismatched.
    #[error("patch {patch}: boundary does not close at corner {corner}: {detail}")]
    CornerMismatch {
        /// The patch.
        patch: String,
        /// P10, P20, P30 or P40.
        corner: &'static str,
        /// Which sides disagree.
        detail: String,
    },
    /// Consecutive curves of a chain do not meet.
    #[error("chain {chain}: {reason}")]
    ChainBreak {
        /// Index of the chain in the file.
        chain: usize,
        /// Why.
        reason: String,
    },
    /// Two chains continue the same curve end differently.
    #[error("curve {curve} is continued differently by two chains")]
    ChainConflict {
        /// The curve.
        curve: String,
    },
    /// Any other structural problem with a net.
    #[error("invalid net: {what}")]
    InvalidNet {
        /// What.
        what: String,
    },
    /// A feature point the net needs is missing.
    #[error("feature point {point} is missing")]
    MissingFeaturePoint {
        /// The point.
        point: String,
    },
    /// A point array of the wrong length.
    #[error("expected {expected} feature points, found {found}")]
    PointCount {
        /// How many the net has.
        expected: usize,
        /// How many were given.
        found: usize,
    },
    /// A feature point is NaN or infinite.
    #[error("feature point {point} is not finite")]
    NonFinitePoint {
        /// The point.
        point: String,
    },
    /// Two consecutive points of a curve coincide.
    #[error("curve {curve}: feature points {a} and {b} coincide")]
    CoincidentPoints {
        /// The curve.
        curve: String,
        /// First point.
        a: String,
        /// Second point.
        b: String,
    },
    /// A mesh with no vertices.
    #[error("the mesh has no vertices")]
    EmptyMesh,
    /// Mesh arrays that disagree in length, or a vertex that is not finite.
    #[error("invalid mesh: {what}")]
    InvalidMesh {
        /// What.
        what: String,
    },
    /// An output buffer of the wrong size.
    #[error("output buffer holds {found} vertices, the binding has {expected}")]
    OutputSize {
        /// Vertices bound.
        expected: usize,
        /// Output length.
        found: usize,
    },
    /// The linear form cannot apply residuals stored in the surface frame.
    #[error("the linear form needs residuals in world axes; this binding stores them in the surface frame")]
    LinearNeedsWorldResiduals,
}

impl CoreError {
    pub(crate) fn json(e: serde_json::Error) -> Self {
        CoreError::Json {
            file: None,
            line: e.line(),
            column: e.column(),
            message: e.to_string(),
        }
    }

    /// Attaches the file name.
    pub(crate) fn in_file(self, path: &Path) -> Self {
        match self {
            CoreError::Json {
                line, column, message, ..
            } => CoreError::Json {
                file: Some(path.display().to_string()),
                line,
                column,
                message,
            },
            e @ (CoreError::Io { .. } | CoreError::InFile { .. }) => e,
            e => CoreError::InFile {
                file: path.display().to_string(),
                source: Box::new(e),
            },
        }
    }
}
