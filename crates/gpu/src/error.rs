//! The crate's error type.

/// Everything that can go wrong in hypoface-gpu.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum GpuError {
    /// No GPU adapter (not even lavapipe) could be found.
    #[error("no GPU adapter: {0} (on Debian, `apt-get install mesa-vulkan-drivers libvulkan1` gives lavapipe)")]
    NoAdapter(String),
    /// The device could not be created.
    #[error("GPU device: {0}")]
    Device(String),
    /// The mesh does not fit the device's limits.
    #[error("too large for this device: {0}")]
    TooLarge(String),
    /// Reading results back failed.
    #[error("GPU readback: {0}")]
    Readback(String),
    /// Input rejected by the CPU side.
    #[error(transparent)]
    Core(#[from] hypoface_core::CoreError),
}
