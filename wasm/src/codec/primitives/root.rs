//! Translation channels (the root position) as the thesis codes them (§5.4): blocks of 32
//! frames, CDF 9/7, the smallest 50 % of coefficients zeroed, the rest quantised to 10 bits.
//!
//! Blocks never cross a stream segment, so segments stay independently decodable: a segment
//! of up to L_s frames holds ⌈n/32⌉ blocks. Per block and channel the step is the largest kept
//! coefficient over 511, stored as a 1/16-octave exponent (one side symbol). A step from the
//! detail peak alone (as [`crate::codec::wavelet`] does) was measured too: mean error on
//! 02_01 at Et = 0.01 fell 0.46 → 0.40 cm but CR fell 16.5 → 14.4, so the thesis's rule stays.

use crate::transform::{self, Cdf97};

/// Frames per translation block (thesis: 32).
pub const BLOCK_FRAMES: usize = 32;
/// Wavelet levels per block.
const LEVELS: usize = 4;
/// Largest quantised magnitude (10 bits with sign).
const TEN_BITS: f64 = 511.0;
/// Steps are 2^(exponent / STEP_RESOLUTION).
const STEP_RESOLUTION: f64 = 16.0;
/// Exponents outside ±this are corrupt.
pub const MAX_EXPONENT: i32 = 4000;

/// One channel block as transmitted: its step exponent and quantised coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    pub exponent: i32,
    pub coefficients: Vec<i32>,
}

/// Frame ranges of the blocks of an `n`-frame segment (relative to its start).
pub fn blocks(n: usize) -> impl Iterator<Item = std::ops::Range<usize>> {
    (0..n.div_ceil(BLOCK_FRAMES)).map(move |b| b * BLOCK_FRAMES..((b + 1) * BLOCK_FRAMES).min(n))
}

pub fn step(exponent: i32) -> f64 {
    (exponent as f64 / STEP_RESOLUTION).exp2()
}

/// Codes one block of one translation channel.
pub fn encode_block(values: &[f64]) -> Block {
    let mut coefficients = values.to_vec();
    transform::forward(&Cdf97, &mut coefficients, LEVELS);
    let mut order: Vec<usize> = (0..coefficients.len()).collect();
    order.sort_by(|&a, &b| coefficients[b].abs().total_cmp(&coefficients[a].abs()).then(a.cmp(&b)));
    let keep = coefficients.len().div_ceil(2);
    for &i in &order[keep..] {
        coefficients[i] = 0.0;
    }
    let peak = coefficients.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let exponent = if peak > 0.0 && peak.is_finite() {
        ((STEP_RESOLUTION * (peak / TEN_BITS).log2()).ceil() as i32)
            .clamp(-MAX_EXPONENT, MAX_EXPONENT)
    } else {
        0
    };
    let step = step(exponent);
    Block {
        exponent,
        coefficients: coefficients.iter().map(|c| (c / step).round() as i32).collect(),
    }
}

/// Inverse of [`encode_block`].
pub fn decode_block(block: &Block) -> Vec<f64> {
    let step = step(block.exponent);
    let mut values: Vec<f64> = block.coefficients.iter().map(|&q| q as f64 * step).collect();
    transform::inverse(&Cdf97, &mut values, LEVELS);
    values
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_smooth_trajectory_survives_within_a_percent_of_its_range() {
        let values: Vec<f64> =
            (0..32).map(|t| 10.0 + 0.3 * t as f64 + (t as f64 / 5.0).sin()).collect();
        let block = encode_block(&values);
        assert!(block.coefficients.iter().filter(|&&c| c != 0).count() <= 16);
        assert!(block.coefficients.iter().all(|c| c.abs() <= 511), "10 bits");
        let back = decode_block(&block);
        let error = back.iter().zip(&values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(error < 0.1, "error {error} of a range of 11");
        assert_eq!(blocks(70).collect::<Vec<_>>(), vec![0..32, 32..64, 64..70]);
    }
}
