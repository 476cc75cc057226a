//! Quaternion helpers the primitive codec and the blender share: the thesis's rotation
//! distance (eq. 5.3), spherical linear interpolation (eq. 4.2) and sign alignment.
//!
//! `q` and `−q` are the same rotation. Distances ignore the sign; interpolation needs both
//! ends in one hemisphere, so [`slerp`] flips the far end and signals are kept hemisphere-
//! continuous with [`align_signs`].

use crate::model::Quat;

/// The thesis's distance d(q1, q2) = arccos(2(q1·q2)² − 1) (eq. 5.3): the angle in radians of
/// the rotation between the two, in [0, π]. Computed as the angle of q1⁻¹·q2 through `atan2`,
/// which is the same value but stays accurate for the tiny distances thresholds compare
/// (arccos loses half the digits near 0, where Et ≈ 0.01 rad lives).
pub fn distance(a: Quat, b: Quat) -> f64 {
    a.conjugate().compose(b).angle()
}

/// |q1·q2|, a monotone stand-in for the distance (larger = closer) used where only the
/// ordering matters (nearest-primitive searches), avoiding trigonometry in inner loops.
pub fn closeness(a: Quat, b: Quat) -> f64 {
    a.dot(b).abs()
}

/// Spherical linear interpolation from `a` (t = 0) to `b` (t = 1) along the shorter arc.
pub fn slerp(a: Quat, b: Quat, t: f64) -> Quat {
    let mut cos = a.dot(b);
    let b = if cos < 0.0 {
        cos = -cos;
        Quat::new(-b.w, -b.x, -b.y, -b.z)
    } else {
        b
    };
    let (wa, wb) = if cos > 1.0 - 1e-9 {
        // Nearly equal: the sine ratios are 0/0; linear weights are exact to rounding.
        (1.0 - t, t)
    } else {
        let theta = cos.min(1.0).acos();
        let sin = theta.sin();
        (((1.0 - t) * theta).sin() / sin, (t * theta).sin() / sin)
    };
    Quat::new(wa * a.w + wb * b.w, wa * a.x + wb * b.x, wa * a.y + wb * b.y, wa * a.z + wb * b.z)
        .normalized()
}

/// Flips signs so every quaternion lies in the hemisphere of its predecessor (the first is
/// put into w ≥ 0), making the signal continuous in R⁴.
pub fn align_signs(signal: &mut [Quat]) {
    let mut previous = Quat::IDENTITY;
    for q in signal.iter_mut() {
        if q.dot(previous) < 0.0 {
            *q = Quat::new(-q.w, -q.x, -q.y, -q.z);
        }
        previous = *q;
    }
}

/// `q` with w ≥ 0 (the representative whose vector part a residual coder transmits).
pub fn positive(q: Quat) -> Quat {
    if q.w < 0.0 {
        Quat::new(-q.w, -q.x, -q.y, -q.z)
    } else {
        q
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;

    #[test]
    fn distance_is_the_thesis_formula_and_sign_blind() {
        let a = Quat::from_axis(Axis::X, 0.3);
        let b = Quat::from_axis(Axis::Y, -0.5).compose(a);
        let thesis = (2.0 * a.dot(b).powi(2) - 1.0).acos();
        assert!((distance(a, b) - thesis).abs() < 1e-9);
        let minus_b = Quat::new(-b.w, -b.x, -b.y, -b.z);
        assert!((distance(a, minus_b) - distance(a, b)).abs() < 1e-12);
        assert!((distance(a, b) - 0.5).abs() < 1e-12);
    }

    #[test]
    fn slerp_moves_at_constant_angular_speed_on_the_short_arc() {
        let a = Quat::from_axis(Axis::Z, 0.2);
        let b = Quat::from_axis(Axis::Z, 1.4);
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let q = slerp(a, b, t);
            assert!((distance(q, Quat::from_axis(Axis::Z, 0.2 + 1.2 * t)) < 1e-12));
        }
        let far = Quat::new(-b.w, -b.x, -b.y, -b.z);
        assert!(distance(slerp(a, far, 0.5), Quat::from_axis(Axis::Z, 0.8)) < 1e-12);
        assert!(distance(slerp(a, a, 0.3), a) < 1e-12);
    }
}
