//! The Haar wavelet as lifting (orthonormal): detail = odd − even, approximation = pair mean,
//! both scaled by √2. The simplest baseline; it has one vanishing moment, so smooth motion
//! leaves more detail energy than with D4 or CDF 9/7.
//!
//! On odd lengths the last even sample has no partner; it is only scaled by √2 so that it sits
//! on the same scale as the other approximation coefficients.

use super::wavelet::{lift, scale, Wavelet};
use std::f64::consts::SQRT_2;

/// Haar filter; see the module docs.
#[derive(Debug, Clone, Copy, Default)]
pub struct Haar;

impl Wavelet for Haar {
    fn forward_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        let pairs = detail.len().min(approx.len());
        lift(detail, approx, lanes, &[(0, -1.0)]);
        lift(&mut approx[..pairs], detail, lanes, &[(0, 0.5)]);
        scale(approx, SQRT_2);
        scale(detail, 1.0 / SQRT_2);
    }

    fn inverse_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        let pairs = detail.len().min(approx.len());
        scale(approx, 1.0 / SQRT_2);
        scale(detail, SQRT_2);
        lift(&mut approx[..pairs], detail, lanes, &[(0, -0.5)]);
        lift(detail, approx, lanes, &[(0, 1.0)]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transform::wavelet::tests::noise;
    use crate::transform::{forward, max_levels};

    #[test]
    fn orthonormal_energy_is_preserved_on_dyadic_lengths() {
        for len in [2, 8, 64, 256] {
            let signal = noise(len, 7);
            let mut x = signal.clone();
            forward(&Haar, &mut x, max_levels(len));
            let before: f64 = signal.iter().map(|v| v * v).sum();
            let after: f64 = x.iter().map(|v| v * v).sum();
            assert!(
                (before - after).abs() < 1e-9 * before.max(1.0),
                "len {len}: {before} vs {after}"
            );
        }
    }

    #[test]
    fn one_step_gives_scaled_sums_and_differences() {
        let mut x = [1.0, 3.0, 5.0, 4.0, 9.0];
        forward(&Haar, &mut x, 1);
        let expected = [4.0 / SQRT_2, 9.0 / SQRT_2, 9.0 * SQRT_2, 2.0 / SQRT_2, -1.0 / SQRT_2];
        for (a, b) in x.iter().zip(expected) {
            assert!((a - b).abs() < 1e-12, "{x:?}");
        }
    }
}
