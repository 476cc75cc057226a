//! Angle unwrapping: make an Euler-angle channel continuous before it is transformed.
//!
//! AMC/BVH angles live in a range such as [−180°, 180°); a joint turning through ±180° shows
//! a 360° jump between two frames. A wavelet spreads such a jump over many coefficients, and
//! dropping any of them gives errors of tens of centimetres at the hand (ALGORITHMS.md). After
//! [`unwrap`] every frame-to-frame step is at most half a `period`, so the channel is smooth.
//!
//! A decoder may keep the unwrapped angles: Euler angles are periodic, so `θ` and `θ + 360°`
//! give the same rotation. [`wrap`] brings values back into `[low, low + period)` where a file
//! format or a viewer wants the original range.

use crate::error::{Error, Result};
use crate::model::Clip;

/// Every channel of `clip` over all frames, rotation channels unwrapped: what the transform
/// codecs cut into slices.
pub fn unwrapped_channels(clip: &Clip) -> Result<Vec<Vec<f64>>> {
    let full_turn = 2.0 * clip.skeleton.angle_unit.half_turn();
    let mut channels = Vec::with_capacity(clip.motion.channels);
    for (c, channel) in clip.skeleton.channels().iter().enumerate() {
        let mut values = clip.motion.channel(c);
        if channel.kind.is_rotation() {
            unwrap(&mut values, full_turn)?;
        }
        channels.push(values);
    }
    Ok(channels)
}

/// Angles in degrees turn once every 360.
pub const DEGREES: f64 = 360.0;

/// Adds multiples of `period` so that no step between consecutive samples exceeds
/// `period / 2`. The first sample is kept; non-finite samples are copied and skipped when
/// computing steps, so one NaN cannot poison the rest of the channel.
pub fn unwrap(values: &mut [f64], period: f64) -> Result<()> {
    check_period(period)?;
    let mut offset = 0.0;
    let mut previous: Option<f64> = None;
    for value in values.iter_mut() {
        if !value.is_finite() {
            continue;
        }
        let original = *value;
        if let Some(prev) = previous {
            offset -= ((original - prev) / period).round() * period;
        }
        previous = Some(original);
        *value = original + offset;
    }
    Ok(())
}

/// Maps every finite value into `[low, low + period)`, undoing [`unwrap`] up to the choice of
/// range.
pub fn wrap(values: &mut [f64], period: f64, low: f64) -> Result<()> {
    check_period(period)?;
    if !low.is_finite() {
        return Err(Error::parameter("low", "must be finite"));
    }
    for value in values.iter_mut().filter(|v| v.is_finite()) {
        let wrapped = low + (*value - low).rem_euclid(period);
        // rem_euclid can round up to exactly `period`; keep the interval half-open.
        *value = if wrapped >= low + period { low } else { wrapped };
    }
    Ok(())
}

fn check_period(period: f64) -> Result<()> {
    if period.is_finite() && period > 0.0 {
        Ok(())
    } else {
        Err(Error::parameter("period", format!("must be finite and positive, got {period}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A hand channel turning steadily through +180° and back, as AMC stores it.
    fn crossing_channel() -> (Vec<f64>, Vec<f64>) {
        let truth: Vec<f64> = (0..200).map(|t| 150.0 + 60.0 * (t as f64 / 30.0).sin()).collect();
        let mut stored = truth.clone();
        wrap(&mut stored, DEGREES, -180.0).unwrap();
        (truth, stored)
    }

    #[test]
    fn removes_jumps_across_180() {
        let (truth, stored) = crossing_channel();
        assert!(stored.windows(2).any(|w| (w[1] - w[0]).abs() > 300.0), "fixture must jump");
        let mut x = stored.clone();
        unwrap(&mut x, DEGREES).unwrap();
        assert!(x.windows(2).all(|w| (w[1] - w[0]).abs() < 10.0));
        for (a, b) in x.iter().zip(&truth) {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
        wrap(&mut x, DEGREES, -180.0).unwrap();
        for (a, b) in x.iter().zip(&stored) {
            assert!((a - b).abs() < 1e-9 && (-180.0..180.0).contains(a));
        }
    }

    #[test]
    fn multiple_turns_and_nan_samples() {
        let mut x = vec![170.0, -175.0, f64::NAN, -150.0, 179.0, -179.0];
        unwrap(&mut x, DEGREES).unwrap();
        assert_eq!(x[0], 170.0);
        assert!((x[1] - 185.0).abs() < 1e-12);
        assert!(x[2].is_nan());
        assert!((x[3] - 210.0).abs() < 1e-12);
        assert!((x[4] - 179.0).abs() < 1e-12);
        assert!((x[5] - 181.0).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_periods() {
        let mut x = vec![1.0];
        assert!(unwrap(&mut x, 0.0).is_err());
        assert!(unwrap(&mut x, f64::NAN).is_err());
        assert!(wrap(&mut x, -1.0, 0.0).is_err());
        assert!(wrap(&mut x, DEGREES, f64::INFINITY).is_err());
    }
}
