//! How a per-vertex loop runs: on the calling thread, or split in chunks over rayon's pool.

/// How binding and deformation run over the vertices. Both give the same bytes; `Parallel` uses rayon's current pool
/// (the global one, or the one a caller installed).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Execution {
    /// On the calling thread.
    Serial,
    /// In chunks over rayon's pool.
    #[default]
    Parallel,
}

impl Execution {
    /// `Parallel` when more than one thread is wanted, else `Serial`.
    pub fn for_threads(threads: usize) -> Execution {
        if threads > 1 {
            Execution::Parallel
        } else {
            Execution::Serial
        }
    }
}
