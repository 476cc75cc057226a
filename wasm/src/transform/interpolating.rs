//! The (6, 4) interpolating lifting wavelet (Sweldens 1996): each odd sample is predicted by
//! the degree-5 polynomial through its six even neighbours (the Deslauriers–Dubuc
//! interpolant), and the even samples are updated with four taps of the prediction errors.
//! Polynomials up to degree 5 leave no interior detail coefficients (CDF 9/7: degree 3), and
//! the approximation stays close to the even samples themselves. `bounded` uses it: at equal
//! mean joint error it took 3–4 % fewer bytes than CDF 9/7 on the shared clips
//! (`codec/bounded.md`).
//!
//! Predict: `d −= (3·s[i−2] − 25·s[i−1] + 150·s[i] + 150·s[i+1] − 25·s[i+2] + 3·s[i+3]) / 256`;
//! update: `s += (−d[i−2] + 9·d[i−1] + 9·d[i] − d[i+1]) / 32`; then `s ·= √2`, `d ·= 1/√2`
//! (the band scaling measured best for `bounded`, as for CDF 9/7's near-orthonormal one).
//! These steps reach up to three samples past an edge, which [`crate::transform::wavelet`]
//! clamps to the edge sample: invertible, though not a symmetric extension.

use super::wavelet::{lift, scale, Wavelet};
use std::f64::consts::SQRT_2;

const PREDICT: [(isize, f64); 6] = [
    (-2, -3.0 / 256.0),
    (-1, 25.0 / 256.0),
    (0, -150.0 / 256.0),
    (1, -150.0 / 256.0),
    (2, 25.0 / 256.0),
    (3, -3.0 / 256.0),
];
const UPDATE: [(isize, f64); 4] =
    [(-2, -1.0 / 32.0), (-1, 9.0 / 32.0), (0, 9.0 / 32.0), (1, -1.0 / 32.0)];

/// The (6, 4) interpolating filter; see the module docs.
#[derive(Debug, Clone, Copy, Default)]
pub struct Interpolating;

impl Wavelet for Interpolating {
    fn forward_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        lift(detail, approx, lanes, &PREDICT);
        lift(approx, detail, lanes, &UPDATE);
        scale(approx, SQRT_2);
        scale(detail, 1.0 / SQRT_2);
    }

    fn inverse_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize) {
        scale(approx, 1.0 / SQRT_2);
        scale(detail, SQRT_2);
        lift(approx, detail, lanes, &UPDATE.map(|(offset, weight)| (offset, -weight)));
        lift(detail, approx, lanes, &PREDICT.map(|(offset, weight)| (offset, -weight)));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::transform::{forward, Cdf97};

    /// Largest interior detail coefficient of one level on a polynomial of `degree`.
    fn interior_detail(wavelet: &dyn Wavelet, degree: i32) -> f64 {
        let mut x: Vec<f64> = (0..64).map(|t| (t as f64 / 8.0 - 3.0).powi(degree)).collect();
        forward(wavelet, &mut x, 1);
        x[32 + 4..64 - 4].iter().map(|d| d.abs()).fold(0.0, f64::max)
    }

    #[test]
    fn polynomials_up_to_degree_five_leave_no_interior_detail() {
        for degree in 0..=5 {
            let d = interior_detail(&Interpolating, degree);
            assert!(d < 1e-9, "degree {degree}: detail {d}");
        }
        assert!(interior_detail(&Interpolating, 6) > 1e-6);
        // CDF 9/7 stops at degree 3.
        assert!(interior_detail(&Cdf97, 4) > 1e-6);
    }
}
