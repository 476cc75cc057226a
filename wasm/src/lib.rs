//! Mocap Perception Lab codec core: parse → model → codec → bitstream → decode.
//!
//! - [`model`]: skeleton, motion, rotations, forward kinematics.
//! - [`parse`]: CMU ASF/AMC and BVH readers and writers.
//! - [`transform`]: wavelets (Haar, D4, CDF 9/7) and angle unwrapping.
//! - [`entropy`]: run-length and adaptive arithmetic coding.
//! - [`bitstream`]: the versioned, checksummed container every codec writes.
//! - [`codec`]: the codec trait, the registry and one module per codec.
//! - [`blend`]: temporal blending of two clips through their most similar frames (ch. 4).
//! - [`eval`]: compression ratio, bitrate and error metrics shared by CLI, tests and web.
//! - [`boundary`]: the JSON answers of the WASM bindings and the CLI, and their TypeScript types.

pub mod bitstream;
pub mod blend;
pub mod boundary;
pub mod codec;
pub mod entropy;
pub mod error;
pub mod eval;
pub mod model;
pub mod parse;
pub mod transform;
#[cfg(target_arch = "wasm32")]
mod wasm_api;

pub use error::{Error, Result};
