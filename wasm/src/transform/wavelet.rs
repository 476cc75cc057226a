//! The multi-level wavelet driver shared by every filter.
//!
//! A filter only describes one analysis/synthesis *step* as lifting on the even (`approx`)
//! and odd (`detail`) samples of a signal; this module splits, interleaves and repeats that
//! step, so Haar, D4, CDF 9/7 and the interpolating filter share one implementation of the
//! multi-level logic.
//!
//! # Coefficient layout (Mallat)
//! A step on `n` samples leaves `ceil(n/2)` approximation coefficients followed by
//! `floor(n/2)` detail coefficients. Level `k + 1` works on the approximation prefix left by
//! level `k`. After `L` levels the buffer holds
//! `[approx_L | detail_L | detail_{L-1} | … | detail_1]`: approximation first, then detail
//! bands from coarse to fine. Any length works, odd lengths included; an odd step simply has
//! one more approximation than detail coefficient.
//!
//! # Boundaries
//! The thesis's filters read at most one neighbour beyond their own index. A neighbour outside
//! its band is reflected onto the band's edge sample (wider steps, as in [`super::interpolating`],
//! get the edge sample for every neighbour past it). For the symmetric CDF 9/7 this
//! is exactly whole-sample symmetric extension of the signal (as in JPEG 2000), so no extra
//! coefficients are needed; for Haar and D4 it is the same reflection applied to their lifting
//! steps. Every step stays exactly invertible, and unlike periodic extension the slice's first
//! and last frames are never treated as neighbours — a periodic wrap turns the jump between
//! them into large detail coefficients, which ALGORITHMS.md measured to lose clearly on
//! 256-frame slices.

/// One level of a lifting wavelet.
///
/// `approx` holds the even samples and `detail` the odd ones as rows of `lanes` values: lane
/// `l` of every row is one signal, and every lane is transformed on its own with exactly the
/// arithmetic of `lanes` = 1 (so a codec may transform all channels of a segment at once,
/// frame-major, and get the same bits as channel by channel). `approx` has as many rows as
/// `detail` or one more, and `detail` is never empty; each method transforms them in place.
/// `inverse_step` must undo `forward_step` exactly (up to rounding).
pub trait Wavelet {
    /// Analysis: even/odd samples → approximation/detail coefficients.
    fn forward_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize);
    /// Synthesis: approximation/detail coefficients → even/odd samples.
    fn inverse_step(&self, approx: &mut [f64], detail: &mut [f64], lanes: usize);
}

/// The number of levels a signal of `len` samples supports: steps are repeated while the
/// approximation still has at least two samples, i.e. `ceil(log2(len))` (0 for 0 or 1).
pub fn max_levels(len: usize) -> usize {
    let mut levels = 0;
    let mut n = len;
    while n >= 2 {
        n = n.div_ceil(2);
        levels += 1;
    }
    levels
}

/// Multi-level forward transform in place into the Mallat layout (see the module docs).
/// `levels` above [`max_levels`] is clamped to it, so encoder and decoder that pass the same
/// length and `levels` always agree.
pub fn forward<W: Wavelet + ?Sized>(wavelet: &W, signal: &mut [f64], levels: usize) {
    forward_lanes(wavelet, signal, 1, levels);
}

/// Inverse of [`forward`] with the same `levels`.
pub fn inverse<W: Wavelet + ?Sized>(wavelet: &W, coefficients: &mut [f64], levels: usize) {
    inverse_lanes(wavelet, coefficients, 1, levels);
}

/// [`forward`] of `lanes` interleaved signals at once: `signal` is rows of `lanes` samples
/// (row `t` holds sample `t` of every signal), and the result is the Mallat layout by rows.
/// Each lane gets exactly the bits [`forward`] gives it alone.
pub fn forward_lanes<W: Wavelet + ?Sized>(
    wavelet: &W,
    signal: &mut [f64],
    lanes: usize,
    levels: usize,
) {
    let rows = row_count(signal.len(), lanes);
    let mut scratch = vec![0.0; signal.len()];
    for n in level_lengths(rows, levels) {
        let (head, _) = signal.split_at_mut(n * lanes);
        deinterleave(head, lanes, &mut scratch[..n * lanes]);
        let (approx, detail) = scratch[..n * lanes].split_at_mut(n.div_ceil(2) * lanes);
        wavelet.forward_step(approx, detail, lanes);
        head.copy_from_slice(&scratch[..n * lanes]);
    }
}

/// Inverse of [`forward_lanes`] with the same `lanes` and `levels`.
pub fn inverse_lanes<W: Wavelet + ?Sized>(
    wavelet: &W,
    coefficients: &mut [f64],
    lanes: usize,
    levels: usize,
) {
    let rows = row_count(coefficients.len(), lanes);
    let mut scratch = vec![0.0; coefficients.len()];
    for n in level_lengths(rows, levels).into_iter().rev() {
        let (head, _) = coefficients.split_at_mut(n * lanes);
        let (approx, detail) = head.split_at_mut(n.div_ceil(2) * lanes);
        wavelet.inverse_step(approx, detail, lanes);
        interleave(head, lanes, &mut scratch[..n * lanes]);
        head.copy_from_slice(&scratch[..n * lanes]);
    }
}

/// Rows of `lanes` values in a buffer of `len`; a buffer that is not whole rows is a caller's
/// bug, not bad input.
fn row_count(len: usize, lanes: usize) -> usize {
    assert!(lanes > 0 && len % lanes == 0, "{len} samples are not rows of {lanes} lanes");
    len / lanes
}

/// One lifting step on rows of `lanes` values: lane `l` of row `i` of `target` gains
/// `Σ weight · source[row i + offset, lane l]` over `taps`. A neighbour row outside
/// the band is reflected onto the band's edge row (see the module docs); rows further out
/// are clamped to it too.
pub(crate) fn lift(target: &mut [f64], source: &[f64], lanes: usize, taps: &[(isize, f64)]) {
    let rows = source.len() / lanes;
    if rows == 0 {
        return;
    }
    let row = |i: isize| {
        let j = i.clamp(0, rows as isize - 1) as usize;
        &source[j * lanes..(j + 1) * lanes]
    };
    // Most steps lift with two taps: the same sum without the generic loop over taps,
    // three times faster and bit-identical (std's float sum starts from −0.0, so it is a + b);
    // one lane gets a plain loop, as the row slicing costs more than the sum there.
    if let [(o0, w0), (o1, w1)] = *taps {
        if lanes == 1 {
            let last = rows as isize - 1;
            for (i, t) in target.iter_mut().enumerate() {
                let j0 = (i as isize + o0).clamp(0, last) as usize;
                let j1 = (i as isize + o1).clamp(0, last) as usize;
                *t += w0 * source[j0] + w1 * source[j1];
            }
            return;
        }
        for (i, t) in target.chunks_exact_mut(lanes).enumerate() {
            let (a, b) = (row(i as isize + o0), row(i as isize + o1));
            for ((t, &a), &b) in t.iter_mut().zip(a).zip(b) {
                *t += w0 * a + w1 * b;
            }
        }
        return;
    }
    // Wider steps: the same per-lane sums with the tap count fixed, so the compiler unrolls
    // them (the encoder re-decodes one channel per change it tries).
    match taps.len() {
        4 => return lift_fixed::<4>(target, source, lanes, taps.try_into().expect("four taps")),
        6 => return lift_fixed::<6>(target, source, lanes, taps.try_into().expect("six taps")),
        _ => {}
    }
    for (i, t) in target.chunks_exact_mut(lanes).enumerate() {
        for (lane, t) in t.iter_mut().enumerate() {
            let sum: f64 =
                taps.iter().map(|&(offset, weight)| weight * row(i as isize + offset)[lane]).sum();
            *t += sum;
        }
    }
}

/// [`lift`] for `N` taps, bit-identical to its general loop: each lane's sum in tap order from
/// −0.0; the rows whose neighbours all lie inside the band without the clamp.
fn lift_fixed<const N: usize>(
    target: &mut [f64],
    source: &[f64],
    lanes: usize,
    taps: &[(isize, f64); N],
) {
    let rows = source.len() / lanes;
    let last = rows as isize - 1;
    let at = |i: usize, k: usize| (i as isize + taps[k].0).clamp(0, last) as usize;
    let low = taps.iter().map(|&(o, _)| (-o).max(0) as usize).max().unwrap_or(0);
    let high = taps.iter().map(|&(o, _)| o.max(0) as usize).max().unwrap_or(0);
    let inside = low..(target.len() / lanes).min(rows.saturating_sub(high)).max(low);
    for i in 0..target.len() / lanes {
        let rows_of: [usize; N] = if inside.contains(&i) {
            std::array::from_fn(|k| (i as isize + taps[k].0) as usize)
        } else {
            std::array::from_fn(|k| at(i, k))
        };
        if lanes == 1 {
            let mut sum = -0.0;
            for k in 0..N {
                sum += taps[k].1 * source[rows_of[k]];
            }
            target[i] += sum;
            continue;
        }
        for (lane, t) in target[i * lanes..(i + 1) * lanes].iter_mut().enumerate() {
            let mut sum = -0.0;
            for k in 0..N {
                sum += taps[k].1 * source[rows_of[k] * lanes + lane];
            }
            *t += sum;
        }
    }
}

/// Multiplies every sample of `band` by `factor` (the normalisation after lifting).
pub(crate) fn scale(band: &mut [f64], factor: f64) {
    band.iter_mut().for_each(|v| *v *= factor);
}

/// Input length of each level, finest first.
pub(crate) fn level_lengths(len: usize, levels: usize) -> Vec<usize> {
    let mut lengths = Vec::new();
    let mut n = len;
    while n >= 2 && lengths.len() < levels {
        lengths.push(n);
        n = n.div_ceil(2);
    }
    lengths
}

/// `out = [even rows | odd rows]` of `signal` (rows of `lanes` values).
fn deinterleave(signal: &[f64], lanes: usize, out: &mut [f64]) {
    let half = (signal.len() / lanes).div_ceil(2);
    for (i, row) in signal.chunks_exact(lanes).enumerate() {
        let slot = if i % 2 == 0 { i / 2 } else { half + i / 2 };
        copy_row(&mut out[slot * lanes..(slot + 1) * lanes], row);
    }
}

/// Inverse of [`deinterleave`].
fn interleave(split: &[f64], lanes: usize, out: &mut [f64]) {
    let half = (split.len() / lanes).div_ceil(2);
    for (i, row) in out.chunks_exact_mut(lanes).enumerate() {
        let slot = if i % 2 == 0 { i / 2 } else { half + i / 2 };
        copy_row(row, &split[slot * lanes..(slot + 1) * lanes]);
    }
}

/// `to = from`, without a `memcpy` call for the one-value rows of a single signal.
fn copy_row(to: &mut [f64], from: &[f64]) {
    if let ([t], [f]) = (&mut *to, from) {
        *t = *f;
    } else {
        to.copy_from_slice(from);
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::transform::{Cdf97, Haar, Interpolating, D4};

    /// Deterministic pseudo-random samples in [-1, 1) (xorshift), so failures reproduce.
    pub(crate) fn noise(len: usize, seed: u64) -> Vec<f64> {
        let mut state = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..len)
            .map(|_| {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    /// A smooth, joint-angle-like signal: a few low-frequency sinusoids plus drift.
    pub(crate) fn smooth(len: usize) -> Vec<f64> {
        (0..len)
            .map(|t| {
                let t = t as f64 / 120.0;
                30.0 * (2.0 * std::f64::consts::PI * 1.1 * t).sin()
                    + 8.0 * (2.0 * std::f64::consts::PI * 2.7 * t + 0.4).cos()
                    + 5.0 * t
            })
            .collect()
    }

    const LENGTHS: [usize; 17] = [1, 2, 3, 4, 5, 6, 7, 9, 17, 63, 64, 65, 127, 128, 129, 256, 1000];

    fn wavelets() -> [(&'static str, &'static dyn Wavelet); 4] {
        [("haar", &Haar), ("d4", &D4), ("cdf97", &Cdf97), ("interpolating", &Interpolating)]
    }

    #[test]
    fn wider_steps_give_the_bits_of_the_plain_clamped_sum() {
        // `lift`'s fixed-tap path against the definition: each lane's sum in tap order from
        // −0.0, neighbours clamped to the band.
        let taps6 = [(-2, -0.01), (-1, 0.1), (0, -0.6), (1, -0.55), (2, 0.09), (3, -0.013)];
        let taps4 = [(-2, -0.03), (-1, 0.28), (0, 0.29), (1, -0.031)];
        for taps in [&taps6[..], &taps4[..]] {
            for (rows, target_rows, lanes) in
                [(1, 1, 1), (3, 2, 1), (7, 7, 3), (8, 9, 2), (19, 18, 1)]
            {
                let source = noise(rows * lanes, rows as u64);
                let start = noise(target_rows * lanes, 99);
                let mut got = start.clone();
                lift(&mut got, &source, lanes, taps);
                for i in 0..target_rows {
                    for lane in 0..lanes {
                        let mut sum = -0.0;
                        for &(offset, weight) in taps {
                            let j = (i as isize + offset).clamp(0, rows as isize - 1) as usize;
                            sum += weight * source[j * lanes + lane];
                        }
                        let want = start[i * lanes + lane] + sum;
                        assert_eq!(
                            got[i * lanes + lane].to_bits(),
                            want.to_bits(),
                            "{rows} rows, row {i}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn max_levels_halves_until_one_sample() {
        assert_eq!(max_levels(0), 0);
        assert_eq!(max_levels(1), 0);
        assert_eq!(max_levels(2), 1);
        assert_eq!(max_levels(3), 2);
        assert_eq!(max_levels(5), 3);
        assert_eq!(max_levels(128), 7);
        assert_eq!(max_levels(129), 8);
    }

    #[test]
    fn perfect_reconstruction_every_length_and_level() {
        for (name, wavelet) in wavelets() {
            for len in LENGTHS {
                for signal in [noise(len, len as u64), smooth(len)] {
                    for levels in 0..=max_levels(len) + 1 {
                        let mut x = signal.clone();
                        forward(wavelet, &mut x, levels);
                        inverse(wavelet, &mut x, levels);
                        let err =
                            x.iter().zip(&signal).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
                        assert!(err < 1e-9, "{name} len {len} levels {levels}: error {err}");
                    }
                }
            }
        }
    }

    #[test]
    fn lanes_give_each_signal_the_bits_it_gets_alone() {
        for (name, wavelet) in wavelets() {
            for len in LENGTHS {
                let signals: Vec<Vec<f64>> =
                    (0..3).map(|s| noise(len, 7 * len as u64 + s)).collect();
                for levels in 0..=max_levels(len) {
                    let mut rows: Vec<f64> =
                        (0..len).flat_map(|t| signals.iter().map(move |s| s[t])).collect();
                    forward_lanes(wavelet, &mut rows, 3, levels);
                    for (lane, signal) in signals.iter().enumerate() {
                        let mut alone = signal.clone();
                        forward(wavelet, &mut alone, levels);
                        let lane_of = |rows: &[f64]| -> Vec<u64> {
                            rows.iter().skip(lane).step_by(3).map(|v| v.to_bits()).collect()
                        };
                        let want: Vec<u64> = alone.iter().map(|v| v.to_bits()).collect();
                        assert_eq!(
                            lane_of(&rows),
                            want,
                            "{name} len {len} levels {levels} forward"
                        );
                        inverse(wavelet, &mut alone, levels);
                        let mut back = rows.clone();
                        inverse_lanes(wavelet, &mut back, 3, levels);
                        let want: Vec<u64> = alone.iter().map(|v| v.to_bits()).collect();
                        assert_eq!(
                            lane_of(&back),
                            want,
                            "{name} len {len} levels {levels} inverse"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn smooth_signals_concentrate_energy_in_the_approximation() {
        // Haar (one vanishing moment) and D4 (asymmetric edges) leave more detail energy.
        for ((name, wavelet), floor) in wavelets().into_iter().zip([0.9, 0.97, 0.99, 0.99]) {
            let mut x = smooth(256);
            let levels = 4;
            forward(wavelet, &mut x, levels);
            let approx: f64 = x[..16].iter().map(|v| v * v).sum();
            let total: f64 = x.iter().map(|v| v * v).sum();
            assert!(approx / total > floor, "{name}: approximation holds only {}", approx / total);
        }
    }
}
