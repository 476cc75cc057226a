//! CDF 9/7, the JPEG 2000 irreversible filter, as four lifting steps plus scaling, with
//! whole-sample symmetric extension at the edges (see [`crate::transform::wavelet`]). The
//! thesis uses it in chapter 5; ALGORITHMS.md measured it well ahead of D4 for mocap because
//! its symmetric filters need no boundary compensation and it has four vanishing moments.
//!
//! Scaling: approximation × √2/K and detail × K/√2, which makes the filter bank nearly
//! orthonormal (lowpass DC gain √2), so coefficient magnitudes are comparable across bands
//! when a codec keeps the largest ones.

use super::wavelet::{lift, scale, Wavelet};
use std::f64::consts::SQRT_2;

const ALPHA: f64 = -1.586_134_342_059_924;
const BETA: f64 = -0.052_980_118_572_961;
const GAMMA: f64 = 0.882_911_075_530_934;
const DELTA: f64 = 0.443_506_852_043_971;
const K: f64 = 1.230_174_104_914_001;

/// CDF 9/7 filter; see the module docs.
#[derive(Debug, Clone, Copy, Default)]
pub struct Cdf97;

impl Wavelet for Cdf97 {
    fn forward_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        lift(detail, approx, lanes, &[(0, ALPHA), (1, ALPHA)]);
        lift(approx, detail, lanes, &[(-1, BETA), (0, BETA)]);
        lift(detail, approx, lanes, &[(0, GAMMA), (1, GAMMA)]);
        lift(approx, detail, lanes, &[(-1, DELTA), (0, DELTA)]);
        scale(approx, SQRT_2 / K);
        scale(detail, K / SQRT_2);
    }

    fn inverse_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        scale(approx, K / SQRT_2);
        scale(detail, SQRT_2 / K);
        lift(approx, detail, lanes, &[(-1, -DELTA), (0, -DELTA)]);
        lift(detail, approx, lanes, &[(0, -GAMMA), (1, -GAMMA)]);
        lift(approx, detail, lanes, &[(-1, -BETA), (0, -BETA)]);
        lift(detail, approx, lanes, &[(0, -ALPHA), (1, -ALPHA)]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transform::wavelet::tests::noise;
    use crate::transform::{forward, max_levels};

    #[test]
    fn symmetric_extension_reproduces_a_mirrored_signal() {
        // Transforming x and its whole-sample mirror image [x, reversed interior of x] must give
        // identical first-half coefficients if the edge rule really is symmetric extension.
        let x: Vec<f64> = noise(17, 3);
        let mut mirrored = x.clone();
        mirrored.extend(x[1..16].iter().rev());
        let mut a = x.clone();
        let mut b = mirrored.clone();
        forward(&Cdf97, &mut a, 1);
        forward(&Cdf97, &mut b, 1);
        for i in 0..5 {
            assert!((a[i] - b[i]).abs() < 1e-12, "approx {i}: {} vs {}", a[i], b[i]);
            assert!((a[9 + i] - b[16 + i]).abs() < 1e-12, "detail {i}");
        }
    }

    #[test]
    fn nearly_orthonormal_and_exact_on_polynomials() {
        let signal = noise(256, 11);
        let mut x = signal.clone();
        forward(&Cdf97, &mut x, max_levels(256));
        let ratio =
            x.iter().map(|v| v * v).sum::<f64>() / signal.iter().map(|v| v * v).sum::<f64>();
        assert!((0.9..1.1).contains(&ratio), "energy ratio {ratio}");

        let mut cubic: Vec<f64> = (0..64).map(|t| (t as f64 / 10.0).powi(3) - t as f64).collect();
        forward(&Cdf97, &mut cubic, 1);
        let scale_ref = cubic[..32].iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        for &d in &cubic[36..60] {
            assert!(d.abs() < 1e-9 * scale_ref, "interior detail {d}");
        }
    }
}
