//! The crate's error type.

/// Everything that can go wrong while importing a head. Library code returns these; it never panics on input, and an
/// import that fails writes nothing.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ImportError {
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// What the OS said.
        source: std::io::Error,
    },
    /// Malformed input: the file, where in it (a 1-based line for OBJ, a JSON path or byte offset for glTF) and what
    /// was expected.
    #[error("{file}: {at}: {message}")]
    Parse {
        /// The file.
        file: String,
        /// Where: `line 12`, `accessors[3]`, `byte 20` …
        at: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// The file needs an extension this importer does not decode.
    #[error("{file}: the file requires the glTF extension {extension}, which hypoface cannot read: {hint}")]
    UnsupportedExtension {
        /// The file.
        file: String,
        /// The extension's name.
        extension: String,
        /// What to do instead.
        hint: String,
    },
    /// Input beyond the importer's limits (size, counts): refused rather than read into unbounded memory.
    #[error("{file}: limit exceeded: {message}")]
    Limit {
        /// The file.
        file: String,
        /// Which limit.
        message: String,
    },
    /// The file reads, but what it holds is not a head the importer can animate (no triangles, no face found …).
    #[error("{file}: {message}")]
    NotAHead {
        /// The file.
        file: String,
        /// Why.
        message: String,
    },
    /// The scene holds more than one head (or head-sized object that passes as a face): which one is meant is the
    /// user's choice (`--node NAME`, [`crate::ImportOptions::node`]).
    #[error("{file}: {count} heads in one scene ({}); pick one with `hypoface head import FILE --node NAME`", candidates.join("; "))]
    SeveralHeads {
        /// The file.
        file: String,
        /// How many heads were found.
        count: usize,
        /// Each head's meshes (node or group names), to pass to `--node`.
        candidates: Vec<String>,
    },
    /// `--node NAME` names nothing in the file.
    #[error("{file}: no node, mesh or group is named {node:?}; the file has: {}", names.join(", "))]
    NoSuchNode {
        /// The file.
        file: String,
        /// The name asked for.
        node: String,
        /// The names the file has.
        names: Vec<String>,
    },
    /// A point given by hand (`--points`, the editor) cannot be used.
    #[error("feature point {id}: {message}")]
    InvalidPoint {
        /// The point's FDP id.
        id: String,
        /// Why.
        message: String,
    },
    /// Binding or FAPU measurement failed on the located points.
    #[error(transparent)]
    Core(#[from] hypoface_core::CoreError),
    /// FAPU could not be measured on the located points.
    #[error(transparent)]
    Fap(#[from] fap_codec::FapError),
    /// The default head (the template and the donor of missing parts) could not be built.
    #[error(transparent)]
    Head(#[from] hypoface_head_gen::HeadError),
}
