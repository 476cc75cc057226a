//! Signal transforms of channels (one at a time, or many at once as interleaved lanes):
//! wavelets and angle unwrapping.
//!
//! - [`wavelet`]: the [`Wavelet`] lifting trait and the one multi-level driver
//!   ([`forward`], [`inverse`], their many-lane forms [`forward_lanes`] and
//!   [`inverse_lanes`], [`max_levels`]) shared by every filter.
//! - [`haar`], [`d4`], [`cdf97`]: the three filters the thesis and its baselines use.
//! - [`interpolating`]: the (6, 4) interpolating filter `bounded` transforms with.
//! - [`unwrap`]: removes ±360° jumps from Euler-angle channels before they are transformed.

pub mod cdf97;
pub mod d4;
pub mod haar;
pub mod interpolating;
pub mod unwrap;
pub mod wavelet;

pub use cdf97::Cdf97;
pub use d4::D4;
pub use haar::Haar;
pub use interpolating::Interpolating;
pub use wavelet::{forward, forward_lanes, inverse, inverse_lanes, max_levels, Wavelet};
