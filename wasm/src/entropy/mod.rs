//! Lossless coding of quantised values: run-length coding of zero runs and adaptive
//! arithmetic coding.
//!
//! - [`rle`]: zero runs ↔ (run, value) tokens.
//! - [`binary`]: the adaptive binary range coder (LZMA-style) with caller-chosen contexts.
//! - [`coefficients`]: [`encode_coefficients`] / [`decode_coefficients`], the coder every
//!   transform codec uses for its quantised coefficients ([`CoefficientModel`] keeps its
//!   statistics across calls).
//! - [`symbols`]: side-information symbols and indices with adaptive contexts.
//!
//! # Why our own binary coder and not `constriction`
//! Measured (2026-12-13, `cargo test --release --lib entropy::measure -- --ignored
//! --nocapture`) on 02_01, 61_06 and 17_10: 17 windows of 256 frames × 62 channels, angles
//! unwrapped, 5-level transform, 13 largest coefficients (≈ 5 %) per channel kept, quantised
//! to 9 bits; total bytes:
//!
//! | transform | call unit | calls | nonzeros | context-modelled binary | constriction | order-0 |
//! |---|---|---|---|---|---|---|
//! | D4 | one channel window (256 values) | 1054 | 13532 | **24 527** | 40 185 | 82 186 |
//! | D4 | all 62 channels of a window | 17 | 13532 | **19 785** | 20 396 | 26 798 |
//! | CDF 9/7 | one channel window (256 values) | 1054 | 13530 | **24 573** | 40 206 | 82 190 |
//! | CDF 9/7 | all 62 channels of a window | 17 | 13530 | **19 896** | 20 429 | 26 756 |
//!
//! "constriction" was its range coder (`queue`) with per-call categorical models over the
//! bit-length classes of runs and magnitudes, histograms sent as varints, mantissas uniform;
//! "order-0" is the ideal code length of an adaptive (KT) model over the 9-bit values. The
//! binary coder wins by 39 % on per-channel calls (no model to transmit, 1-byte granularity
//! instead of 4) and by 3 % on whole windows, and SPIHT needs a binary coder anyway, so the
//! `constriction` candidate was removed. Adaptation shift 3 beat 4 (−5 % per channel, ±0.1 %
//! per window) and 5; modelling 4 instead of 2 suffix bits gained < 0.1 %. (The table was
//! taken with f64 samples from a throwaway AMC reader; the kept measurement reads the clips
//! with [`crate::parse`] in f32 and gives 24 527 / 19 766 / 24 573 / 19 883 bytes for the
//! binary coder, at 6–10 ns per value to encode and 6–8 ns to decode, release build.)

pub mod binary;
pub mod coefficients;
pub mod rle;
pub mod symbols;

pub use coefficients::{
    check_complete, decode_coefficients, decode_nonzero_coefficients, encode_coefficients,
    CoefficientModel, MAX_COEFFICIENTS,
};

#[cfg(test)]
mod measure;
