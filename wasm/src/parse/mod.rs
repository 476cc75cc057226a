//! File formats: CMU ASF (skeleton) + AMC (motion) and BVH, read into the [`crate::model`]
//! and written back.
//!
//! Every parser takes a `source` name used in its errors, refuses absurd sizes before
//! allocating (limits in [`text`]) and never panics. Values are read into f32 once and
//! printed with the shortest round-trip form, so read → write → read is bit-exact.

mod amc;
mod asf;
mod asf_write;
mod bvh;
mod bvh_write;
#[cfg(not(target_arch = "wasm32"))]
mod load;
pub mod text;

pub use amc::{parse_amc, write_amc};
pub use asf::parse_asf;
pub use asf_write::write_asf;
pub use bvh::{parse_bvh, parse_bvh_at};
pub use bvh_write::write_bvh;
#[cfg(not(target_arch = "wasm32"))]
pub use load::{load_clip, LoadOptions, DEFAULT_AMC_FPS};
