//! Motion segmentation at zero-crossings of angular acceleration (thesis §5.3.2, eqs. 5.1–5.2).
//!
//! Per joint, ω(t) = 2·log(q(t+1)·q(t)⁻¹)/h (the rotation vector between consecutive frames
//! over the frame time h) and α(t) = (ω(t) − ω(t−1))/h. Both are 3-vectors; a "zero-crossing"
//! of a vector is read as a sign change of its component along the motion, α·ω̂ = d|ω|/dt,
//! i.e. an extremum of angular speed — the beat of a rhythmic motion.
//!
//! The codec's segments are the container's independently decodable segments, so all joints
//! share one segmentation: the signal that is cut is the body's angular speed
//! S(t) = Σ_j w_j·|ω_j(t)| (w_j = the reach of the limb joint j moves, so a swinging leg beats a
//! twitching finger), lightly smoothed ([`SPEED_SMOOTHING_RADIUS`]), then differentiated as in
//! eq. 5.2. A segment ends at the first zero-crossing
//! at least `min_frames` after its start, and never later than `max_frames` (L_s, the delay).

use crate::model::Quat;
use std::ops::Range;

/// S(t) is averaged over 2·4 + 1 frames before differentiating: second differences of
/// captured data are noisy, and unsmoothed, nearly every frame is a crossing, pinning every
/// segment at `min_frames`. Measured on 02_01 at Et = 0.01: mean segment 14.9 → 19.1 frames,
/// CR 15.0 → 16.4 (radius 8: 18.1 frames, 16.0).
const SPEED_SMOOTHING_RADIUS: usize = 4;

/// Where segments may be cut.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Segmentation {
    /// No cut closer than this to a segment's start (15 in the thesis).
    pub min_frames: usize,
    /// L_s: segments are cut here at the latest (16, 32 or 64 in the thesis).
    pub max_frames: usize,
}

/// ω(t) for t in 0..n−1 (eq. 5.1), rad/s; `h` is the frame time in seconds.
pub fn angular_velocity(signal: &[Quat], h: f64) -> Vec<[f64; 3]> {
    signal
        .windows(2)
        .map(|pair| {
            let step = super::slerp::positive(pair[1].compose(pair[0].conjugate()));
            let vector = (step.x * step.x + step.y * step.y + step.z * step.z).sqrt();
            // 2·log(q) = axis · angle; angle = 2·atan2(|v|, w).
            let scale = if vector > 1e-300 { 2.0 * vector.atan2(step.w) / vector } else { 2.0 };
            [step.x * scale / h, step.y * scale / h, step.z * scale / h]
        })
        .collect()
}

/// α(t) = (ω(t) − ω(t−1))/h for t in 1..len (eq. 5.2); entry `t − 1` holds α(t).
pub fn angular_acceleration(velocity: &[[f64; 3]], h: f64) -> Vec<[f64; 3]> {
    velocity
        .windows(2)
        .map(|w| [(w[1][0] - w[0][0]) / h, (w[1][1] - w[0][1]) / h, (w[1][2] - w[0][2]) / h])
        .collect()
}

/// The body's tangential angular acceleration per frame (see the module docs): entry `f` is
/// dS/dt between frames f−1 and f (entry 0 is 0), so a sign change between entries f−1 and f
/// puts a cut at frame f.
pub fn body_acceleration(signals: &[Vec<Quat>], weights: &[f64], h: f64) -> Vec<f64> {
    let frames = signals.first().map_or(0, |s| s.len());
    let mut speed = vec![0.0f64; frames.saturating_sub(1)];
    for (signal, &weight) in signals.iter().zip(weights) {
        for (s, w) in speed.iter_mut().zip(angular_velocity(signal, h)) {
            *s += weight * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        }
    }
    let speed: Vec<f64> = (0..speed.len())
        .map(|t| {
            let lo = t.saturating_sub(SPEED_SMOOTHING_RADIUS);
            let hi = (t + SPEED_SMOOTHING_RADIUS + 1).min(speed.len());
            speed[lo..hi].iter().sum::<f64>() / (hi - lo) as f64
        })
        .collect();
    // Rounding noise of a constant speed must not count as crossings.
    let floor = 1e-9 * speed.iter().cloned().fold(0.0, f64::max) / h;
    let mut acceleration = vec![0.0; frames];
    for (t, pair) in speed.windows(2).enumerate() {
        let a = (pair[1] - pair[0]) / h;
        acceleration[t + 1] = if a.abs() > floor { a } else { 0.0 };
    }
    acceleration
}

impl Segmentation {
    /// Cuts `acceleration.len()` frames into segments (see the module docs). The last segment
    /// may be shorter than `min_frames`.
    pub fn cut(&self, acceleration: &[f64]) -> Vec<Range<usize>> {
        let frames = acceleration.len();
        let max = self.max_frames.max(1);
        let min = self.min_frames.clamp(1, max);
        // A crossing is a nonzero value whose sign differs from the last nonzero one before
        // it (a symmetric extremum can put an exact 0 between the two signs).
        let mut last_sign = 0.0f64;
        let crosses: Vec<bool> = acceleration
            .iter()
            .map(|&a| {
                let sign = if a > 0.0 {
                    1.0
                } else if a < 0.0 {
                    -1.0
                } else {
                    0.0
                };
                let crossed = sign != 0.0 && last_sign != 0.0 && sign != last_sign;
                if sign != 0.0 {
                    last_sign = sign;
                }
                crossed
            })
            .collect();
        let mut segments = Vec::new();
        let mut start = 0;
        while start < frames {
            let latest = (start + max).min(frames);
            let crossing = (start + min..latest).find(|&f| crosses[f]);
            let end = crossing.unwrap_or(latest);
            segments.push(start..end);
            start = end;
        }
        segments
    }

    /// Segments of a clip's quaternion signals with per-joint weights at `fps`.
    pub fn segments(&self, signals: &[Vec<Quat>], weights: &[f64], fps: f64) -> Vec<Range<usize>> {
        self.cut(&body_acceleration(signals, weights, 1.0 / fps))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;

    /// A joint swinging θ(t) = A·sin(2πt/P): its angular speed |θ'| peaks at t = 0, P/2, …
    /// and vanishes at P/4, 3P/4, …, so dS/dt changes sign at every multiple of P/4.
    fn swing(frames: usize, period: f64) -> Vec<Quat> {
        (0..frames)
            .map(|t| {
                let angle = 0.8 * (2.0 * std::f64::consts::PI * t as f64 / period).sin();
                Quat::from_axis(Axis::X, angle)
            })
            .collect()
    }

    #[test]
    fn velocity_and_acceleration_of_a_constant_spin() {
        let h = 1.0 / 120.0;
        let spin: Vec<Quat> = (0..10).map(|t| Quat::from_axis(Axis::Y, 0.05 * t as f64)).collect();
        let w = angular_velocity(&spin, h);
        assert!(w.iter().all(|v| (v[1] - 6.0).abs() < 1e-9 && v[0].abs() < 1e-12));
        assert!(angular_acceleration(&w, h).iter().all(|a| a[1].abs() < 1e-6));
    }

    #[test]
    fn cuts_at_the_first_crossing_fifteen_frames_after_the_start() {
        // Period 80: speed extrema at multiples of 20 frames (velocity index t ↔ frames t, t+1).
        let signal = swing(200, 80.0);
        let cuts =
            Segmentation { min_frames: 15, max_frames: 64 }.segments(&[signal], &[1.0], 120.0);
        let starts: Vec<usize> = cuts.iter().map(|r| r.start).collect();
        // Crossings at 20, 40, …, 180 (the last, one-frame segment is the clip's tail).
        assert!((10..=11).contains(&starts.len()), "{cuts:?}");
        for (k, &s) in starts.iter().enumerate().take(10).skip(1) {
            assert!((s as i64 - 20 * k as i64).abs() <= 1, "cut {k} at {s}: {cuts:?}");
        }
    }

    #[test]
    fn crossings_closer_than_the_minimum_are_skipped_and_the_cap_holds() {
        // Speed extrema every 10 frames: the one 10 frames after each start is too early, so
        // every segment runs to the next one, 20 frames on.
        let signal = swing(200, 40.0);
        let cuts =
            Segmentation { min_frames: 15, max_frames: 64 }.segments(&[signal], &[1.0], 120.0);
        let inner = &cuts[1..cuts.len() - 2];
        assert!(inner.iter().all(|r| (19..=21).contains(&r.len())), "{cuts:?}");
        // No crossing at all (constant speed): cut at L_s.
        let spin: Vec<Quat> = (0..100).map(|t| Quat::from_axis(Axis::Y, 0.01 * t as f64)).collect();
        let cuts = Segmentation { min_frames: 15, max_frames: 32 }.segments(&[spin], &[1.0], 120.0);
        assert_eq!(cuts, vec![0..32, 32..64, 64..96, 96..100]);
    }

    #[test]
    fn segments_cover_the_clip_in_order() {
        let acceleration: Vec<f64> = (0..333).map(|t| ((t * 7919) % 13) as f64 - 6.0).collect();
        for max in [16, 32, 64] {
            let cuts = Segmentation { min_frames: 15, max_frames: max }.cut(&acceleration);
            assert_eq!(cuts.first().map(|r| r.start), Some(0));
            assert_eq!(cuts.last().map(|r| r.end), Some(333));
            assert!(cuts.windows(2).all(|w| w[0].end == w[1].start));
            assert!(cuts.iter().all(|r| !r.is_empty() && r.len() <= max));
        }
    }
}
