//! Incremental coding of one joint over one segment (thesis §5.3.4): the difference between
//! the segment and its base (a stretched primitive, eq. 5.7: r = q_p⁻¹·q) is wavelet coded
//! with just enough coefficients that the decoded segment stays within the joint's threshold.
//!
//! - r(t) is put into the w ≥ 0 hemisphere and its vector part (x, y, z) forms three signals
//!   of the segment's n frames (w follows from |r| = 1), each transformed by a 4-level
//!   CDF 9/7 ([`Cdf97`]; fewer levels when n is short). Coding at the segment's own length
//!   rather than the 16 normalised frames keeps every frame reachable, so the threshold can
//!   always be met.
//! - Quantisation: uniform, step = T / 2^s for the joint threshold T and a shift s the encoder
//!   picks per joint and segment (sent as one small symbol). Every candidate step is one whose
//!   coefficients fit in 10 bits (|q| ≤ 511, the thesis's 10-bit quantiser); only when none
//!   can meet T does the encoder allow larger values.
//! - Zeroing: coefficients are kept largest first; a binary search finds the fewest kept
//!   coefficients whose *decoded* segment — after projection onto the joint's DOFs and f32
//!   rounding, exactly what the decoder outputs — is within T at every frame.
//! - Among the candidate shifts the encoder keeps the cheapest by an Exp-Golomb bit estimate
//!   of the coefficients (the entropy coder's binarisation, [`crate::entropy`]).

use super::slerp::{distance, positive};
use crate::model::Quat;
use crate::transform::{self, Cdf97};

/// Wavelet levels (thesis: 4).
pub const LEVELS: usize = 4;
/// Finest shift a stream may use: step = T / 2^MAX_SHIFT.
pub const MAX_SHIFT: u32 = 20;
/// Shifts tried in the normal case (coarse to fine).
const SHIFTS: std::ops::RangeInclusive<u32> = 0..=7;
/// Largest quantised magnitude of the thesis's 10-bit quantiser.
const TEN_BITS: i32 = 511;

/// A joint-segment's residual as transmitted.
#[derive(Debug, Clone, PartialEq)]
pub struct Residual {
    pub shift: u32,
    /// 3 × n quantised coefficients: x, y, z bands one after the other.
    pub coefficients: Vec<i32>,
}

/// The quantiser step of a joint with threshold `threshold` at `shift`.
pub fn step(threshold: f64, shift: u32) -> f64 {
    threshold / (1u64 << shift.min(MAX_SHIFT)) as f64
}

/// The rotations `base ∘ r` a residual decodes to (eq. 5.8), one per frame of `base`; the
/// residual's vector part is stated in `frame` (see [`encode`]).
pub fn reconstruct(base: &[Quat], residual: &Residual, threshold: f64, frame: Quat) -> Vec<Quat> {
    let n = base.len();
    let step = step(threshold, residual.shift);
    let mut bands: Vec<Vec<f64>> = (0..3)
        .map(|c| {
            let mut band: Vec<f64> = (0..n)
                .map(|t| residual.coefficients.get(c * n + t).map_or(0.0, |&q| q as f64 * step))
                .collect();
            transform::inverse(&Cdf97, &mut band, LEVELS);
            band
        })
        .collect();
    let [x, y, z] = [bands.remove(0), bands.remove(0), bands.remove(0)];
    (0..n)
        .map(|t| {
            let mut v = [x[t], y[t], z[t]];
            let norm2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
            if norm2 > 1.0 {
                let norm = norm2.sqrt();
                v = [v[0] / norm, v[1] / norm, v[2] / norm];
            }
            let w = (1.0 - norm2.min(1.0)).sqrt();
            let r = frame.compose(Quat::new(w, v[0], v[1], v[2])).compose(frame.conjugate());
            base[t].compose(r).normalized()
        })
        .collect()
}

/// Largest per-frame distance between `original` and what `decode` makes of `rotations`.
pub fn max_error(original: &[Quat], rotations: &[Quat], decode: &dyn Fn(Quat) -> Quat) -> f64 {
    original.iter().zip(rotations).map(|(o, r)| distance(*o, decode(*r))).fold(0.0, f64::max)
}

/// Codes `original` against `base` (same length) for a joint with threshold `threshold`;
/// `decode` maps a rotation to what the decoder outputs for it. `None` when the base alone
/// is within the threshold. Returns the residual and its estimated cost in bits.
///
/// The residual's vector part is stated in `frame` — the joint's Euler-angle frame (ASF
/// `axis`) — where a 1-DOF joint's residual has a single nonzero component and a 2-DOF
/// joint's is small in its missing axis, so the other bands are (nearly) all zeros, which
/// cost only a run each.
pub fn encode(
    original: &[Quat],
    base: &[Quat],
    threshold: f64,
    frame: Quat,
    decode: &dyn Fn(Quat) -> Quat,
) -> Option<(Residual, f64)> {
    let n = original.len();
    if max_error(original, base, decode) <= threshold {
        return None;
    }
    let mut bands = vec![0.0f64; 3 * n];
    for (t, (o, b)) in original.iter().zip(base).enumerate() {
        let r = positive(frame.conjugate().compose(b.conjugate().compose(*o)).compose(frame));
        bands[t] = r.x;
        bands[n + t] = r.y;
        bands[2 * n + t] = r.z;
    }
    for band in bands.chunks_mut(n.max(1)) {
        transform::forward(&Cdf97, band, LEVELS);
    }
    let mut order: Vec<usize> = (0..bands.len()).collect();
    order.sort_by(|&a, &b| bands[b].abs().total_cmp(&bands[a].abs()).then(a.cmp(&b)));

    let peak = bands.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let fits_ten_bits = |shift: u32| (peak / step(threshold, shift)).round() <= TEN_BITS as f64;
    let mut best: Option<(Residual, f64, f64)> = None; // (residual, bits, error)
    let try_shift = |shift: u32, best: &mut Option<(Residual, f64, f64)>| {
        let target = Target { original, base, threshold, frame, decode };
        let candidate = fewest_coefficients(&target, &bands, &order, shift);
        let better = match best {
            None => true,
            Some((_, bits, error)) => {
                let (ok, best_ok) = (candidate.2 <= threshold, *error <= threshold);
                (ok && !best_ok)
                    || (ok == best_ok && (candidate.1 < *bits || (!ok && candidate.2 < *error)))
            }
        };
        if better {
            *best = Some(candidate);
        }
        better
    };
    // Bits against shift are close to convex: once two finer steps in a row lose to a step
    // that meets the threshold, the finer ones lose too.
    let mut losses = 0;
    for shift in SHIFTS.filter(|&s| fits_ten_bits(s)) {
        let better = try_shift(shift, &mut best);
        losses = if better { 0 } else { losses + 1 };
        if losses == 2 && best.as_ref().is_some_and(|b| b.2 <= threshold) {
            break;
        }
    }
    // No 10-bit step meets the threshold (a large residual with a tight threshold): finer.
    let mut shift = *SHIFTS.end();
    while best.as_ref().is_none_or(|b| b.2 > threshold) && shift < MAX_SHIFT {
        shift += 1;
        try_shift(shift, &mut best);
    }
    best.map(|(residual, bits, _)| (residual, bits))
}

/// Zeroes kept coefficients of an [`encode`]d residual smallest first wherever the decoded
/// segment stays within the threshold without them: the largest-first count search keeps a
/// few the bound never needed (≈ 4 % of the bits). Costs one reconstruction per coefficient,
/// so the encoder runs it only on the base it chose.
pub fn prune(
    original: &[Quat],
    base: &[Quat],
    threshold: f64,
    frame: Quat,
    decode: &dyn Fn(Quat) -> Quat,
    mut residual: Residual,
) -> Residual {
    if max_error(original, &reconstruct(base, &residual, threshold, frame), decode) > threshold {
        return residual;
    }
    let mut kept: Vec<usize> =
        (0..residual.coefficients.len()).filter(|&i| residual.coefficients[i] != 0).collect();
    kept.sort_by_key(|&i| (residual.coefficients[i].unsigned_abs(), std::cmp::Reverse(i)));
    for i in kept {
        let value = residual.coefficients[i];
        residual.coefficients[i] = 0;
        let decoded = reconstruct(base, &residual, threshold, frame);
        if max_error(original, &decoded, decode) > threshold {
            residual.coefficients[i] = value;
        }
    }
    residual
}

/// What a residual must reach: `original` from `base` within `threshold` after `decode`.
struct Target<'a> {
    original: &'a [Quat],
    base: &'a [Quat],
    threshold: f64,
    frame: Quat,
    decode: &'a dyn Fn(Quat) -> Quat,
}

/// For one shift: the fewest largest coefficients (binary search) whose decoded segment is
/// within the threshold, or all of them if none is. Returns (residual, bits, error).
fn fewest_coefficients(
    target: &Target,
    bands: &[f64],
    order: &[usize],
    shift: u32,
) -> (Residual, f64, f64) {
    let Target { original, base, threshold, frame, decode } = *target;
    let step = step(threshold, shift);
    let keep = |k: usize| -> Residual {
        let mut coefficients = vec![0i32; bands.len()];
        for &i in &order[..k] {
            coefficients[i] =
                (bands[i] / step).round().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
        }
        Residual { shift, coefficients }
    };
    let error_of =
        |r: &Residual| max_error(original, &reconstruct(base, r, threshold, frame), decode);
    let all = keep(order.len());
    let all_error = error_of(&all);
    let (mut residual, mut error) = (all, all_error);
    if all_error <= threshold {
        let (mut low, mut high) = (0, order.len()); // error(high) ≤ threshold
        while low + 1 < high {
            let mid = (low + high) / 2;
            let candidate = keep(mid);
            let e = error_of(&candidate);
            if e <= threshold {
                high = mid;
                residual = candidate;
                error = e;
            } else {
                low = mid;
            }
        }
    }
    let bits = estimated_bits(&residual.coefficients);
    (residual, bits, error)
}

/// Bits of the Exp-Golomb binarisation of `values` as zero runs and nonzero values.
pub fn estimated_bits(values: &[i32]) -> f64 {
    let exp_golomb = |v: u64| (2 * (64 - (v + 1).leading_zeros()) - 1) as f64;
    let mut bits = 0.0;
    let mut run = 0u64;
    for &v in values {
        if v == 0 {
            run += 1;
        } else {
            bits += exp_golomb(run) + 1.0 + exp_golomb(v.unsigned_abs() as u64 - 1);
            run = 0;
        }
    }
    if run > 0 {
        bits += exp_golomb(run);
    }
    bits
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;

    #[test]
    fn meets_the_threshold_with_few_coefficients_on_a_smooth_difference() {
        let n = 29;
        let base: Vec<Quat> = (0..n).map(|t| Quat::from_axis(Axis::X, 0.02 * t as f64)).collect();
        let original: Vec<Quat> = base
            .iter()
            .enumerate()
            .map(|(t, b)| b.compose(Quat::from_axis(Axis::Y, 0.2 * (t as f64 / 9.0).sin())))
            .collect();
        let identity = |q: Quat| q;
        for threshold in [0.002, 0.01, 0.03] {
            let frame = Quat::from_axis(Axis::Z, 0.3);
            let (residual, _) =
                encode(&original, &base, threshold, frame, &identity).expect("needed");
            let decoded = reconstruct(&base, &residual, threshold, frame);
            assert!(max_error(&original, &decoded, &identity) <= threshold);
            let kept = residual.coefficients.iter().filter(|&&c| c != 0).count();
            assert!(kept < n, "threshold {threshold}: {kept} coefficients kept");
        }
        assert!(encode(&base, &base, 0.01, Quat::IDENTITY, &identity).is_none());
    }

    #[test]
    fn bit_estimate_counts_runs_and_values() {
        assert_eq!(estimated_bits(&[]), 0.0);
        assert_eq!(estimated_bits(&[0, 0, 0]), 5.0); // run 3: EG codes 4 = 0b100 in 5 bits
        assert_eq!(estimated_bits(&[1]), 1.0 + 1.0 + 1.0); // run 0, sign, |1| − 1 = 0
        assert_eq!(estimated_bits(&[0, -3]), 3.0 + 1.0 + 3.0);
    }
}
