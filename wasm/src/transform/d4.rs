//! Daubechies D4 as lifting (Sweldens' factorisation), the wavelet chapter 3 of the thesis
//! uses. Orthonormal with two vanishing moments: constant and linear stretches of a channel
//! produce no interior detail coefficients.
//!
//! Steps (Daubechies & Sweldens 1998): `s += √3·d`; `d −= (√3/4)·s[i] + ((√3−2)/4)·s[i−1]`;
//! `s −= d[i+1]`; then `s ·= (√3−1)/√2`, `d ·= (√3+1)/√2`. Edges use the reflection of
//! [`crate::transform::wavelet`]; the filter is asymmetric, so there it is a stable,
//! invertible boundary rule rather than an exact symmetric extension.

use super::wavelet::{lift, scale, Wavelet};
use std::f64::consts::SQRT_2;

const SQRT_3: f64 = 1.732_050_807_568_877_2;

/// Daubechies D4 filter; see the module docs.
#[derive(Debug, Clone, Copy, Default)]
pub struct D4;

impl Wavelet for D4 {
    fn forward_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        lift(approx, detail, lanes, &[(0, SQRT_3)]);
        lift(detail, approx, lanes, &[(0, -SQRT_3 / 4.0), (-1, -(SQRT_3 - 2.0) / 4.0)]);
        lift(approx, detail, lanes, &[(1, -1.0)]);
        scale(approx, (SQRT_3 - 1.0) / SQRT_2);
        scale(detail, (SQRT_3 + 1.0) / SQRT_2);
    }

    fn inverse_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        scale(approx, SQRT_2 / (SQRT_3 - 1.0));
        scale(detail, SQRT_2 / (SQRT_3 + 1.0));
        lift(approx, detail, lanes, &[(1, 1.0)]);
        lift(detail, approx, lanes, &[(0, SQRT_3 / 4.0), (-1, (SQRT_3 - 2.0) / 4.0)]);
        lift(approx, detail, lanes, &[(0, -SQRT_3)]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transform::forward;

    fn energy(x: &[f64]) -> f64 {
        x.iter().map(|v| v * v).sum()
    }

    #[test]
    fn interior_impulses_keep_unit_energy() {
        // Away from the edges the transform is the orthonormal D4 filter bank, so a unit
        // impulse must map to coefficients of unit energy (one level and several).
        for levels in [1, 3] {
            for position in 24..40 {
                let mut x = vec![0.0; 64];
                x[position] = 1.0;
                forward(&D4, &mut x, levels);
                assert!(
                    (energy(&x) - 1.0).abs() < 1e-12,
                    "levels {levels} impulse {position}: {}",
                    energy(&x)
                );
            }
        }
    }

    #[test]
    fn two_vanishing_moments_in_the_interior() {
        let mut x: Vec<f64> = (0..32).map(|t| 3.0 + 0.5 * t as f64).collect();
        forward(&D4, &mut x, 1);
        // Interior detail coefficients of a ramp vanish; only the reflected edges may not.
        for &d in &x[17..31] {
            assert!(d.abs() < 1e-12, "{:?}", &x[16..]);
        }
    }
}
