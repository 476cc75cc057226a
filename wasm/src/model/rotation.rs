//! Rotations: unit quaternions and Euler angles in every axis order.
//!
//! Convention: column vectors, `q * v` rotates `v`. An [`EulerOrder`] lists axes in the order
//! in which they are *applied to the vector* (first = innermost). So order `[X, Y, Z]` means
//! `R = Rz · Ry · Rx`. File formats list their channels differently (BVH lists the outermost
//! rotation first, Acclaim AMC the innermost); the parsers translate into this one convention.

use serde::{Deserialize, Serialize};

/// A coordinate axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Axis {
    X,
    Y,
    Z,
}

impl Axis {
    /// 0, 1, 2 for X, Y, Z.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }

    /// Axis from its letter (case-insensitive).
    pub fn from_letter(c: char) -> Option<Axis> {
        match c.to_ascii_uppercase() {
            'X' => Some(Axis::X),
            'Y' => Some(Axis::Y),
            'Z' => Some(Axis::Z),
            _ => None,
        }
    }

    /// Upper-case letter of the axis.
    pub fn letter(self) -> char {
        match self {
            Axis::X => 'X',
            Axis::Y => 'Y',
            Axis::Z => 'Z',
        }
    }
}

/// Unit quaternion `w + xi + yj + zk` in f64.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quat {
    pub w: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Quat {
    pub const IDENTITY: Quat = Quat { w: 1.0, x: 0.0, y: 0.0, z: 0.0 };

    pub fn new(w: f64, x: f64, y: f64, z: f64) -> Quat {
        Quat { w, x, y, z }
    }

    /// Rotation by `angle_rad` about a coordinate axis.
    pub fn from_axis(axis: Axis, angle_rad: f64) -> Quat {
        let (s, c) = (angle_rad * 0.5).sin_cos();
        match axis {
            Axis::X => Quat::new(c, s, 0.0, 0.0),
            Axis::Y => Quat::new(c, 0.0, s, 0.0),
            Axis::Z => Quat::new(c, 0.0, 0.0, s),
        }
    }

    /// Hamilton product `self * rhs` (apply `rhs` first).
    pub fn compose(self, r: Quat) -> Quat {
        let a = self;
        Quat {
            w: a.w * r.w - a.x * r.x - a.y * r.y - a.z * r.z,
            x: a.w * r.x + a.x * r.w + a.y * r.z - a.z * r.y,
            y: a.w * r.y - a.x * r.z + a.y * r.w + a.z * r.x,
            z: a.w * r.z + a.x * r.y - a.y * r.x + a.z * r.w,
        }
    }

    /// Inverse of a unit quaternion.
    pub fn conjugate(self) -> Quat {
        Quat::new(self.w, -self.x, -self.y, -self.z)
    }

    pub fn dot(self, r: Quat) -> f64 {
        self.w * r.w + self.x * r.x + self.y * r.y + self.z * r.z
    }

    pub fn norm(self) -> f64 {
        self.dot(self).sqrt()
    }

    /// This quaternion scaled to unit length (identity if it has none).
    pub fn normalized(self) -> Quat {
        let n = self.norm();
        if n > 0.0 && n.is_finite() {
            Quat::new(self.w / n, self.x / n, self.y / n, self.z / n)
        } else {
            Quat::IDENTITY
        }
    }

    /// Rotate a vector.
    pub fn rotate(self, v: [f64; 3]) -> [f64; 3] {
        // v' = v + 2w(u×v) + 2u×(u×v), u = (x, y, z)
        let u = [self.x, self.y, self.z];
        let t = scale(cross(u, v), 2.0);
        let ut = cross(u, t);
        [v[0] + self.w * t[0] + ut[0], v[1] + self.w * t[1] + ut[1], v[2] + self.w * t[2] + ut[2]]
    }

    /// Rotation angle in radians, in [0, π]; accurate for tiny angles too (unlike `acos`),
    /// so it can tell an identity frame from an almost-identity one.
    pub fn angle(self) -> f64 {
        2.0 * (self.x * self.x + self.y * self.y + self.z * self.z).sqrt().atan2(self.w.abs())
    }

    /// Rotation angle of `self⁻¹ · other` in radians, in [0, π].
    pub fn angle_to(self, other: Quat) -> f64 {
        let d = self.dot(other).abs().min(1.0);
        2.0 * d.acos()
    }

    /// Rotation from Euler angles (radians) applied in `order`; `angles[i]` goes with `order[i]`.
    pub fn from_euler(order: &EulerOrder, angles: &[f64]) -> Quat {
        Quat::from_axes(order.axes(), angles)
    }

    /// [`Quat::from_euler`] for axes given as a slice (no [`EulerOrder`] to build in inner
    /// loops); angles beyond the axes are ignored.
    pub fn from_axes(axes: &[Axis], angles: &[f64]) -> Quat {
        let mut q = Quat::IDENTITY;
        for (axis, &angle) in axes.iter().zip(angles) {
            q = Quat::from_axis(*axis, angle).compose(q);
        }
        q
    }

    /// Euler angles (radians) that [`Quat::from_euler`] turns back into this rotation, for an
    /// order of three different axes (innermost first); `None` if an axis repeats. The middle
    /// angle lies in [-π/2, π/2]. The outermost angle is taken from what the inner two leave,
    /// so the result stays exact at gimbal lock (writers use this to convert between formats).
    pub fn to_euler(self, order: [Axis; 3]) -> Option<[f64; 3]> {
        let [i, j, k] = order.map(Axis::index);
        if i == j || j == k || i == k {
            return None;
        }
        let q = self.normalized();
        let m = q.matrix();
        // +1 when (i, j, k) is a cyclic permutation of (X, Y, Z).
        let s = if (i + 1) % 3 == j { 1.0 } else { -1.0 };
        let middle = (-s * m[k][i]).atan2(m[k][j].hypot(m[k][k]));
        let inner = (s * m[k][j]).atan2(m[k][k]);
        let mut rest =
            q.compose(Quat::from_axes(&[order[0], order[1]], &[inner, middle]).conjugate());
        if rest.w < 0.0 {
            rest = Quat::new(-rest.w, -rest.x, -rest.y, -rest.z);
        }
        let outer = 2.0 * [rest.x, rest.y, rest.z][k].atan2(rest.w);
        Some([inner, middle, outer])
    }

    /// Rotation matrix, `m[row][column]`.
    fn matrix(self) -> [[f64; 3]; 3] {
        let Quat { w, x, y, z } = self;
        [
            [1.0 - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)],
            [2.0 * (x * y + w * z), 1.0 - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)],
            [2.0 * (x * z - w * y), 2.0 * (y * z + w * x), 1.0 - 2.0 * (x * x + y * y)],
        ]
    }
}

/// Axes of a joint's rotation in the order they are applied to a vector (1 to 3 axes).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct EulerOrder(Vec<Axis>);

impl EulerOrder {
    /// An order from 0–3 axes; repeated axes are allowed (proper Euler angles).
    pub fn new(axes: Vec<Axis>) -> EulerOrder {
        EulerOrder(axes)
    }

    pub fn axes(&self) -> &[Axis] {
        &self.0
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

pub(crate) fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn length(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn euler_order_applies_first_axis_first() {
        // Rotate x̂ by 90° about Z first, then 90° about X: x̂ → ŷ → ẑ.
        let q = Quat::from_euler(
            &EulerOrder::new(vec![Axis::Z, Axis::X]),
            &[90f64.to_radians(), 90f64.to_radians()],
        );
        let v = q.rotate([1.0, 0.0, 0.0]);
        assert!((v[0]).abs() < 1e-12 && (v[1]).abs() < 1e-12 && (v[2] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn euler_round_trip_in_every_order() {
        use Axis::*;
        let orders = [[X, Y, Z], [X, Z, Y], [Y, X, Z], [Y, Z, X], [Z, X, Y], [Z, Y, X]];
        let angles = [
            [0.3, -1.1, 2.9],
            [-2.0, 0.7, -0.4],
            [1.0, std::f64::consts::FRAC_PI_2, 0.5],
            [0.2, -std::f64::consts::FRAC_PI_2, -3.0],
        ];
        for order in orders {
            for a in angles {
                let q = Quat::from_euler(&EulerOrder::new(order.to_vec()), &a);
                let back = q.to_euler(order).expect("distinct axes");
                let q2 = Quat::from_euler(&EulerOrder::new(order.to_vec()), &back);
                assert!(q.conjugate().compose(q2).angle() < 1e-12, "{order:?} {a:?} -> {back:?}");
                assert!(back[1].abs() <= std::f64::consts::FRAC_PI_2 + 1e-12);
            }
        }
        assert_eq!(Quat::IDENTITY.to_euler([X, X, Y]), None);
    }

    #[test]
    fn angle_between_quaternions() {
        let a = Quat::from_axis(Axis::Y, 0.3);
        let b = Quat::from_axis(Axis::Y, 0.8);
        assert!((a.angle_to(b) - 0.5).abs() < 1e-12);
    }
}
