//! Optional smoothing across a segment join (thesis §5.3.4, the 4-step procedure):
//! 1. A = the last `window` frames of s1, B = the first `window` frames of s2;
//! 2. (i, j) = the closest pair (a ∈ A, b ∈ B) by quaternion distance;
//! 3. s1(k), i ≤ k ≤ N, becomes SLERP(s1(i), s2(j), (k − i)/(N − i + j));
//! 4. s2(k), 1 ≤ k ≤ j, becomes SLERP(s1(i), s2(j), (k + N − i)/(N − i + j)).
//!
//! A streaming decoder has already output s1 when s2 arrives, so the codec applies the
//! procedure with s1 reduced to its last decoded frame (i = N): only step 4 changes samples,
//! bridging from the last output frame to s2's best-matching early frame. Smoothing runs after
//! the threshold check, so with `smooth=1` the per-segment error bound no longer holds for
//! the first `window` frames of a segment.

use super::slerp::{distance, slerp};
use crate::model::Quat;

/// Frames searched on each side of a join (thesis: 10 of s1, 9 of s2).
pub const WINDOW: usize = 10;

/// Applies the 4-step procedure to one joint's consecutive segments in place.
pub fn smooth_join(s1: &mut [Quat], s2: &mut [Quat], window: usize) {
    let n = s1.len();
    if n == 0 || s2.is_empty() || window == 0 {
        return;
    }
    let first_a = n.saturating_sub(window);
    let last_b = window.min(s2.len());
    let mut best = (n - 1, 0, f64::INFINITY);
    for (i, a) in s1.iter().enumerate().skip(first_a) {
        for (j, b) in s2[..last_b].iter().enumerate() {
            let d = distance(*a, *b);
            if d < best.2 {
                best = (i, j, d);
            }
        }
    }
    let (i, j, _) = best;
    let (from, to) = (s1[i], s2[j]);
    let span = (n - i + j) as f64;
    for (k, q) in s1.iter_mut().enumerate().skip(i) {
        *q = slerp(from, to, (k - i) as f64 / span);
    }
    for (k, q) in s2.iter_mut().enumerate().take(j + 1) {
        *q = slerp(from, to, (k + n - i) as f64 / span);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;

    #[test]
    fn bridges_a_jump_between_the_best_matching_frames() {
        // s1 ramps up to 0.5 rad, s2 starts with a glitch before resuming the ramp.
        let mut s1: Vec<Quat> =
            (0..20).map(|t| Quat::from_axis(Axis::X, 0.025 * t as f64)).collect();
        let mut s2: Vec<Quat> = (0..20)
            .map(|t| {
                Quat::from_axis(Axis::X, if t < 3 { 0.9 } else { 0.5 + 0.025 * (t - 3) as f64 })
            })
            .collect();
        smooth_join(&mut s1, &mut s2, WINDOW);
        let joined: Vec<Quat> = s1.iter().chain(&s2).copied().collect();
        let biggest_step = joined.windows(2).map(|w| distance(w[0], w[1])).fold(0.0, f64::max);
        assert!(biggest_step < 0.1, "largest frame step {biggest_step}");
        // Nothing to do between identical continuations.
        let mut a = vec![Quat::IDENTITY; 5];
        let mut b = vec![Quat::IDENTITY; 5];
        smooth_join(&mut a, &mut b, WINDOW);
        assert!(a.iter().chain(&b).all(|q| distance(*q, Quat::IDENTITY) < 1e-12));
    }
}
