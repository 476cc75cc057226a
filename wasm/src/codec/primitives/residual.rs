//! Incremental coding of one joint over one segment (thesis §5.3.4): the difference between
//! the segment and its base (a stretched primitive, eq. 5.7: r = q_p⁻¹·q) is wavelet coded
//! with just enough coefficients that the decoded segment stays within the joint's threshold.
//!
//! - r(t) is put into the w ≥ 0 hemisphere and its vector part (x, y, z) forms three signals
//!   of the segment's n frames (w follows from |r| = 1), each transformed by a 4-level
//!   CDF 9/7 ([`Cdf97`]; fewer levels when n is short). Coding at the segment's own length
//!   rather than the 16 normalised frames keeps every frame reachable, so the threshold can
//!   always be met. (Coding the 16 normalised frames and stretching them back, as the thesis
//!   describes, measured 22.6:1 against 21.4:1 (layout 2) on the 13 untrained shared AMC clips at
//!   Et = 0.01, with the same mean error but a worst joint error of 10.4 cm against 5.6 cm:
//!   most segments are 15–24 frames, so normalising saves little and its error is unbounded.)
//! - Quantisation: uniform, step = T / 2^s for the joint threshold T and a shift s the encoder
//!   picks per joint and segment (sent as one small symbol). Every candidate step is one whose
//!   coefficients fit in 10 bits (|q| ≤ 511, the thesis's 10-bit quantiser); only when none
//!   can meet T does the encoder allow larger values.
//! - Zeroing: coefficients are kept largest first; a binary search finds the fewest kept
//!   coefficients whose *decoded* segment — after projection onto the joint's DOFs and f32
//!   rounding, exactly what the decoder outputs — is within T at every frame. Most frames are
//!   decided without decoding them ([`Decoding`]), and a candidate stops at its first frame
//!   outside T.
//! - Among the candidate shifts the encoder keeps the cheapest by an Exp-Golomb bit estimate
//!   of the coefficients (the entropy coder's binarisation, [`crate::entropy`]).

use super::slerp::{distance, positive};
use crate::model::Quat;
use crate::transform::{self, Cdf97};
use std::cell::Cell;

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
    let signals = signals(residual, base.len(), threshold);
    (0..base.len()).map(|t| rotation_at(base, &signals, frame, t)).collect()
}

/// The residual's x, y, z signals over the segment's `n` frames (inverse wavelet of the
/// dequantised bands; an all-zero band, the usual off-axis band of a 1- or 2-DOF joint, is
/// all zeros without transforming it).
fn signals(residual: &Residual, n: usize, threshold: f64) -> [Vec<f64>; 3] {
    let step = step(threshold, residual.shift);
    std::array::from_fn(|c| {
        let coefficients = residual.coefficients.get(c * n..(c + 1) * n).unwrap_or(&[]);
        let mut band = vec![0.0; n];
        if coefficients.iter().any(|&q| q != 0) {
            band.iter_mut().zip(coefficients).for_each(|(b, &q)| *b = q as f64 * step);
            transform::inverse(&Cdf97, &mut band, LEVELS);
        }
        band
    })
}

/// Frame `t` of `base ∘ r` for the residual signals `signals`.
fn rotation_at(base: &[Quat], signals: &[Vec<f64>; 3], frame: Quat, t: usize) -> Quat {
    let mut v = [signals[0][t], signals[1][t], signals[2][t]];
    let norm2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
    if norm2 > 1.0 {
        let norm = norm2.sqrt();
        v = [v[0] / norm, v[1] / norm, v[2] / norm];
    }
    let w = (1.0 - norm2.min(1.0)).sqrt();
    let r = frame.compose(Quat::new(w, v[0], v[1], v[2])).compose(frame.conjugate());
    base[t].compose(r).normalized()
}

/// Largest per-frame distance between `original` and what `decode` makes of `rotations`.
pub fn max_error(original: &[Quat], rotations: &[Quat], decode: &dyn Fn(Quat) -> Quat) -> f64 {
    original.iter().zip(rotations).map(|(o, r)| distance(*o, decode(*r))).fold(0.0, f64::max)
}

/// How far below 1e-5 rad f32 rounding of a joint's angles moves a rotation: each angle in
/// (−π, π] changes by at most 2⁻²⁴·π, and rotations by ε₁, ε₂, ε₃ compose to within
/// ε₁ + ε₂ + ε₃ (≈ 6e-7 rad). The margin is wide, and a pruned residual is re-checked by
/// decoding every frame ([`Target::exact`]).
const ROUNDING_SLACK: f64 = 1e-5;

/// What decoding does to a rotation, as far as the threshold checks need to know; it lets
/// most frames be decided without decoding them, which took two thirds of the encoder's time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Decoding {
    /// Three DOFs: decoding only rounds the angles, so a frame farther than
    /// [`ROUNDING_SLACK`] from the threshold is decided from the rotation itself.
    Rounds,
    /// One DOF: decoding takes the twist about the joint's axis, which is never farther from
    /// an original on that axis than the rotation was (q = twist · swing with the swing ⊥ the
    /// axis, so cos(d(o, q)/2) = cos(d(o, twist)/2) · cos(swing/2)). A frame clearly within
    /// the threshold passes undecoded; one outside it is decoded.
    Contracts,
    /// Two DOFs: the Euler projection has no such bound; every frame is decoded.
    Projects,
}

impl Decoding {
    /// How a joint with `dofs` rotation DOFs decodes.
    pub fn of_dofs(dofs: usize) -> Decoding {
        match dofs {
            3 => Decoding::Rounds,
            1 => Decoding::Contracts,
            _ => Decoding::Projects,
        }
    }
}

/// What a residual must reach: `original` (on the joint's DOFs) from `base` within
/// `threshold` at every frame, as the decoder outputs it.
pub struct Target<'a> {
    pub original: &'a [Quat],
    pub base: &'a [Quat],
    pub threshold: f64,
    /// The joint's Euler frame, in which the residual's vector part is stated.
    pub frame: Quat,
    /// What the decoder outputs for a rotation: projected onto the joint's DOFs and rounded
    /// to the f32 channel values.
    pub decode: &'a dyn Fn(Quat) -> Quat,
    pub decoding: Decoding,
    /// The frame that failed last; the next check starts there (consecutive candidates
    /// mostly fail at the same frame).
    worst: Cell<usize>,
    /// tan(half the angle) below which a frame surely passes (above which a three-DOF frame
    /// surely fails): the rotation angle 2·atan2(|v|, |w|) compared without the arctangent.
    pass_ratio: f64,
    fail_ratio: f64,
}

impl<'a> Target<'a> {
    pub fn new(
        original: &'a [Quat],
        base: &'a [Quat],
        threshold: f64,
        frame: Quat,
        decode: &'a dyn Fn(Quat) -> Quat,
        decoding: Decoding,
    ) -> Target<'a> {
        let half_tan = |angle: f64| {
            if angle >= std::f64::consts::PI {
                f64::INFINITY
            } else {
                (angle / 2.0).tan()
            }
        };
        Target {
            original,
            base,
            threshold,
            frame,
            decode,
            decoding,
            worst: Cell::new(0),
            pass_ratio: half_tan(threshold - ROUNDING_SLACK),
            fail_ratio: half_tan(threshold + ROUNDING_SLACK),
        }
    }

    /// Whether frame `t` decoded from `q` is within the threshold.
    fn frame_within(&self, t: usize, q: Quat) -> bool {
        if self.decoding != Decoding::Projects {
            let d = self.original[t].conjugate().compose(q);
            let (v, w) = ((d.x * d.x + d.y * d.y + d.z * d.z).sqrt(), d.w.abs());
            if v <= self.pass_ratio * w {
                return true;
            }
            if self.decoding == Decoding::Rounds && v > self.fail_ratio * w {
                return false;
            }
        }
        distance(self.original[t], (self.decode)(q)) <= self.threshold
    }

    /// Whether every frame `t` of the segment, as `rotation(t)`, is within the threshold;
    /// stops at the first that is not, so a failing candidate is rarely built whole.
    fn within(&self, rotation: impl Fn(usize) -> Quat) -> bool {
        let n = self.original.len();
        let first = self.worst.get().min(n.saturating_sub(1));
        let order = std::iter::once(first).chain((0..n).filter(|&t| t != first));
        for t in order.take(n) {
            if !self.frame_within(t, rotation(t)) {
                self.worst.set(t);
                return false;
            }
        }
        true
    }

    /// The exact largest error of `rotations` as decoded.
    fn error(&self, rotations: &[Quat]) -> f64 {
        max_error(self.original, rotations, self.decode)
    }

    /// Whether `rotations` is within the threshold, checked by decoding every frame.
    pub fn exact(&self, rotations: &[Quat]) -> bool {
        self.error(rotations) <= self.threshold
    }
}

/// Codes `target.original` against `target.base` (same length). `None` when the base alone
/// is within the threshold. Returns the residual and its estimated cost in bits.
///
/// The residual's vector part is stated in the joint's Euler-angle frame (ASF `axis`), where
/// a 1-DOF joint's residual has a single nonzero component and a 2-DOF joint's is small in
/// its missing axis, so the other bands are (nearly) all zeros, which cost only a run each.
pub fn encode(target: &Target) -> Option<(Residual, f64)> {
    let Target { original, base, threshold, frame, .. } = *target;
    let n = original.len();
    if target.within(|t| base[t]) {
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
    let mut best: Option<Candidate> = None;
    let try_shift = |shift: u32, best: &mut Option<Candidate>| {
        let candidate = fewest_coefficients(target, &bands, &order, shift);
        let better = match best {
            None => true,
            Some(b) => match (candidate.error, b.error) {
                (None, Some(_)) => true,
                (None, None) => candidate.bits < b.bits,
                (Some(e), Some(b_e)) => candidate.bits < b.bits || e < b_e,
                (Some(_), None) => false,
            },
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
        if losses == 2 && best.as_ref().is_some_and(|b| b.error.is_none()) {
            break;
        }
    }
    // No 10-bit step meets the threshold (a large residual with a tight threshold): finer.
    let mut shift = *SHIFTS.end();
    while best.as_ref().is_none_or(|b| b.error.is_some()) && shift < MAX_SHIFT {
        shift += 1;
        try_shift(shift, &mut best);
    }
    best.map(|b| (b.residual, b.bits))
}

/// One shift's result of the count search.
struct Candidate {
    residual: Residual,
    bits: f64,
    /// `None` when within the threshold, else the exact largest error.
    error: Option<f64>,
}

/// Zeroes kept coefficients of an [`encode`]d residual smallest first wherever the decoded
/// segment stays within the threshold without them: the largest-first count search keeps a
/// few the bound never needed (≈ 4 % of the bits). Zeroing one coefficient changes only the
/// frames its synthesis function reaches, so only those are rebuilt and checked.
pub fn prune(target: &Target, residual: Residual) -> Residual {
    let Target { base, threshold, frame, .. } = *target;
    let n = base.len();
    let mut signals = signals(&residual, n, threshold);
    if !target.within(|t| rotation_at(base, &signals, frame, t)) {
        return residual;
    }
    let step = step(threshold, residual.shift);
    let synthesis: Vec<Vec<f64>> = (0..n)
        .map(|p| {
            let mut unit = vec![0.0; n];
            unit[p] = 1.0;
            transform::inverse(&Cdf97, &mut unit, LEVELS);
            unit
        })
        .collect();
    let reach: Vec<std::ops::Range<usize>> = synthesis
        .iter()
        .map(|s| {
            let first = s.iter().position(|v| *v != 0.0).unwrap_or(0);
            let last = s.iter().rposition(|v| *v != 0.0).map_or(0, |l| l + 1);
            first..last.max(first)
        })
        .collect();
    let mut pruned = residual.clone();
    let mut kept: Vec<usize> =
        (0..pruned.coefficients.len()).filter(|&i| pruned.coefficients[i] != 0).collect();
    kept.sort_by_key(|&i| (pruned.coefficients[i].unsigned_abs(), std::cmp::Reverse(i)));
    for i in kept {
        let (band, p) = (i / n, i % n);
        let delta = pruned.coefficients[i] as f64 * step;
        let mut trial = signals.clone();
        for t in reach[p].clone() {
            trial[band][t] -= delta * synthesis[p][t];
        }
        let fits =
            reach[p].clone().all(|t| target.frame_within(t, rotation_at(base, &trial, frame, t)));
        if fits {
            pruned.coefficients[i] = 0;
            signals = trial;
        }
    }
    // The decoder runs the whole inverse transform, whose rounding differs from the
    // incremental updates: keep the pruned residual only if it holds as decoded.
    if target.exact(&reconstruct(base, &pruned, threshold, frame)) {
        pruned
    } else {
        residual
    }
}

/// For one shift: the fewest largest coefficients (binary search) whose decoded segment is
/// within the threshold, or all of them if none is.
fn fewest_coefficients(target: &Target, bands: &[f64], order: &[usize], shift: u32) -> Candidate {
    let Target { base, threshold, frame, .. } = *target;
    let step = step(threshold, shift);
    let keep = |k: usize| -> Residual {
        let mut coefficients = vec![0i32; bands.len()];
        for &i in &order[..k] {
            coefficients[i] =
                (bands[i] / step).round().clamp(i32::MIN as f64, i32::MAX as f64) as i32;
        }
        Residual { shift, coefficients }
    };
    let n = base.len();
    let within = |r: &Residual| {
        let signals = signals(r, n, threshold);
        target.within(|t| rotation_at(base, &signals, frame, t))
    };
    let mut residual = keep(order.len());
    let error = if within(&residual) {
        let (mut low, mut high) = (0, order.len()); // within(high)
        while low + 1 < high {
            let mid = (low + high) / 2;
            let candidate = keep(mid);
            if within(&candidate) {
                high = mid;
                residual = candidate;
            } else {
                low = mid;
            }
        }
        None
    } else {
        Some(target.error(&reconstruct(base, &residual, threshold, frame)))
    };
    let bits = estimated_bits(&residual.coefficients);
    Candidate { residual, bits, error }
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
            let target =
                Target::new(&original, &base, threshold, frame, &identity, Decoding::Rounds);
            let (residual, _) = encode(&target).expect("needed");
            let decoded = reconstruct(&base, &residual, threshold, frame);
            assert!(max_error(&original, &decoded, &identity) <= threshold);
            let kept = residual.coefficients.iter().filter(|&&c| c != 0).count();
            assert!(kept < n, "threshold {threshold}: {kept} coefficients kept");
        }
        assert!(encode(&Target::new(
            &base,
            &base,
            0.01,
            Quat::IDENTITY,
            &identity,
            Decoding::Rounds
        ))
        .is_none());
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(4000))]
        /// The checks that skip decoding decide every frame as decoding it would: a 1- or
        /// 3-DOF original (from f32 angles, as the codec's are) against a rotation moved off
        /// it in any direction by 0.5–1.5 thresholds.
        #[test]
        fn undecoded_decisions_match_decoding(
            three_dofs in proptest::bool::ANY,
            angles in proptest::array::uniform3(-3.1f64..3.1),
            direction in proptest::array::uniform3(-1.0f64..1.0),
            distance_in_thresholds in 0.5f64..1.5,
        ) {
            use crate::codec::primitives::quaternion_motion::tests::joint;
            let order = if three_dofs { vec![Axis::Z, Axis::X, Axis::Y] } else { vec![Axis::X] };
            let j = joint(order);
            let to_radians = std::f64::consts::PI / 180.0;
            let decode = |q: Quat| j.decoded(q, to_radians);
            let original = decode(j.rotation(&angles));
            let norm = direction.iter().map(|c| c * c).sum::<f64>().sqrt().max(1e-9);
            let threshold = 0.01;
            let half = distance_in_thresholds * threshold / 2.0;
            let [x, y, z] = direction.map(|c| c / norm * half.sin());
            let moved = original.compose(Quat::new(half.cos(), x, y, z));
            let target = Target::new(
                std::slice::from_ref(&original),
                std::slice::from_ref(&moved),
                threshold,
                Quat::IDENTITY,
                &decode,
                Decoding::of_dofs(j.dofs()),
            );
            let decoded_within = distance(original, decode(moved)) <= threshold;
            proptest::prop_assert_eq!(target.frame_within(0, moved), decoded_within);
        }
    }

    #[test]
    fn bit_estimate_counts_runs_and_values() {
        assert_eq!(estimated_bits(&[]), 0.0);
        assert_eq!(estimated_bits(&[0, 0, 0]), 5.0); // run 3: EG codes 4 = 0b100 in 5 bits
        assert_eq!(estimated_bits(&[1]), 1.0 + 1.0 + 1.0); // run 0, sign, |1| − 1 = 0
        assert_eq!(estimated_bits(&[0, -3]), 3.0 + 1.0 + 3.0);
    }
}
