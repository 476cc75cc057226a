//! The base a joint-segment's residual is coded against (thesis §5.3.4 uses the closest
//! primitive; the other kinds are ours, see below), built identically by encoder and decoder.
//!
//! The thesis matches each segment to a primitive and codes the difference. On clips the
//! database was not trained on the difference is often as large as the motion itself, and
//! every segment pays again for where the joint *is* (the residual's lowest band). Segments
//! decode in order, so the decoder also knows how the joint ended the previous segment
//! (its last two decoded rotations, the [`Tail`]) and the encoder may pick, per joint and
//! segment, whichever base makes the residual cheapest:
//! - [`Base::Hold`]: the previous segment's last rotation, held;
//! - [`Base::Continue`]: the rotation carried on at the previous segment's final angular
//!   velocity (SLERP extrapolation of the last two rotations);
//! - [`Base::Anchored`]: primitive k's *motion* — its rotations relative to its first frame —
//!   started from the previous segment's last rotation;
//! - [`Base::Primitive`]: primitive k as it is (the thesis's base);
//! - [`Base::Constant`]: one rotation sent with the segment (x, y, z in steps of
//!   1/[`CONSTANT_SCALE`]); the only kind besides `Primitive` for a stream's first segment.
//!
//! Measured on the 13 shared AMC clips the database was not trained on (Et = 0.01): 14.3:1
//! with the primitive and constant bases alone and per-segment entropy coding; 20.7:1 with
//! these kinds and the cross-segment models of [`super::stream_models`] together.

use super::kmeans::Primitive;
use super::resample::resample;
use super::slerp::{positive, slerp};
use crate::model::Quat;

/// Constant bases are sent as x, y, z in steps of 1/CONSTANT_SCALE.
pub const CONSTANT_SCALE: f64 = 2048.0;

/// A joint's last two decoded rotations of the previous segment (older first).
pub type Tail = [Quat; 2];

/// Number of base kinds (the side symbol's alphabet).
pub const KINDS: usize = 5;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Base {
    Hold,
    Continue,
    Anchored(usize),
    Primitive(usize),
    Constant([i32; 3]),
}

impl Base {
    /// The side symbol of the kind, most frequent first.
    pub fn kind(&self) -> usize {
        match self {
            Base::Hold => 0,
            Base::Continue => 1,
            Base::Anchored(_) => 2,
            Base::Primitive(_) => 3,
            Base::Constant(_) => 4,
        }
    }

    /// Whether the kind is built from the previous segment's [`Tail`].
    pub fn needs_tail(kind: usize) -> bool {
        kind <= 2
    }

    /// The constant base for `original`'s middle rotation.
    pub fn constant_for(original: &[Quat]) -> Base {
        let middle = positive(original[original.len() / 2]);
        Base::Constant([middle.x, middle.y, middle.z].map(|c| (c * CONSTANT_SCALE).round() as i32))
    }

    /// The base's `n` rotations. `primitives` are the joint's; `tail` must be present for
    /// the kinds that need it and the index in range (the decoder checks both first).
    pub fn rotations(&self, n: usize, primitives: &[Primitive], tail: Option<&Tail>) -> Vec<Quat> {
        let last = tail.map_or(Quat::IDENTITY, |t| t[1]);
        match *self {
            Base::Hold => vec![last; n],
            Base::Continue => {
                let older = tail.map_or(Quat::IDENTITY, |t| t[0]);
                (0..n).map(|t| slerp(older, last, 2.0 + t as f64)).collect()
            }
            Base::Anchored(k) => {
                let stretched = stretch(&primitives[k], n);
                let anchor = last.compose(stretched[0].conjugate());
                stretched.iter().map(|q| anchor.compose(*q).normalized()).collect()
            }
            Base::Primitive(k) => stretch(&primitives[k], n),
            Base::Constant(components) => vec![constant_rotation(&components); n],
        }
    }
}

/// A primitive's rotations relative to its first frame: what [`Base::Anchored`] matches.
pub fn relative(primitive: &Primitive) -> Primitive {
    let first = primitive[0].conjugate();
    std::array::from_fn(|f| first.compose(primitive[f]))
}

/// A primitive stretched to `n` frames.
fn stretch(primitive: &Primitive, n: usize) -> Vec<Quat> {
    resample(primitive, n).into_iter().map(Quat::normalized).collect()
}

/// The rotation a constant base's three transmitted components stand for.
fn constant_rotation(components: &[i32; 3]) -> Quat {
    let v = components.map(|c| c as f64 / CONSTANT_SCALE);
    let norm2: f64 = v.iter().map(|c| c * c).sum();
    if norm2 > 1.0 {
        let n = norm2.sqrt();
        Quat::new(0.0, v[0] / n, v[1] / n, v[2] / n)
    } else {
        Quat::new((1.0 - norm2).sqrt(), v[0], v[1], v[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::primitives::slerp::distance;
    use crate::model::Axis;

    #[test]
    fn continuation_keeps_the_last_angular_velocity() {
        let tail = [Quat::from_axis(Axis::Y, 0.10), Quat::from_axis(Axis::Y, 0.12)];
        let base = Base::Continue.rotations(3, &[], Some(&tail));
        for (t, q) in base.iter().enumerate() {
            assert!(distance(*q, Quat::from_axis(Axis::Y, 0.14 + 0.02 * t as f64)) < 1e-12);
        }
        assert_eq!(Base::Hold.rotations(2, &[], Some(&tail)), vec![tail[1]; 2]);
    }

    #[test]
    fn anchored_primitive_starts_from_the_previous_rotation_and_keeps_its_motion() {
        let primitive: Primitive =
            std::array::from_fn(|f| Quat::from_axis(Axis::X, 0.5 + 0.01 * f as f64));
        let last = Quat::from_axis(Axis::Z, 0.3);
        let base = Base::Anchored(0).rotations(16, &[primitive], Some(&[last, last]));
        for f in 0..16 {
            let motion = primitive[0].conjugate().compose(primitive[f]);
            let expected = last.compose(motion);
            assert!(distance(base[f], expected) < 1e-9, "frame {f}");
        }
        assert_eq!(relative(&primitive)[0].angle(), 0.0);
    }

    #[test]
    fn constant_base_round_trips_the_middle_rotation_to_its_step() {
        let original = vec![Quat::from_axis(Axis::X, 0.4); 5];
        let base = Base::constant_for(&original).rotations(5, &[], None);
        assert!(distance(base[2], original[2]) < 2.0 / CONSTANT_SCALE);
    }
}
