//! Why a render failed.

use crate::frame_data::FrameError;
use crate::march::MarchOptionsError;
use crate::target::ReadbackError;

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The frame holds something the GPU renderer cannot draw.
    #[error(transparent)]
    Frame(#[from] FrameError),
    /// Reading results back failed.
    #[error(transparent)]
    Readback(#[from] ReadbackError),
    /// `--shadow-mode` is none of `exact`, `paper`, `compute`, `march`.
    #[error("unknown shadow mode '{name}' (expected exact, paper, compute or march)")]
    UnknownShadowMode {
        /// The rejected name.
        name: String,
    },
    /// March mode's options do not fit the device or the frame.
    #[error(transparent)]
    March(#[from] MarchOptionsError),
    /// A zero-sized image.
    #[error("image size {width}×{height} has a zero side")]
    BadSize {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
    },
    /// An Rgba32Float target asked of a device that cannot blend it.
    #[error(
        "Rgba32Float radiance targets need the FLOAT32_BLENDABLE feature, which this device \
         was not created with; use Rgba16Float"
    )]
    Unblendable,
    /// An image larger than one of the device's limits allows.
    #[error("image size {width}×{height} is too large for this device: {what} exceeds its {limit}")]
    TooLarge {
        /// Width, pixels.
        width: u32,
        /// Height, pixels.
        height: u32,
        /// What does not fit, with its size.
        what: String,
        /// The limit, with its value.
        limit: String,
    },
}
