//! Euler channels ↔ one quaternion signal per rotating joint (thesis §5.3.1: the motion is the
//! root position plus every joint's orientation in its parent's frame).
//!
//! A joint's quaternion is its local rotation `axis · R(euler) · axis⁻¹`, the same one forward
//! kinematics uses ([`Kinematics::local_rotation`]), so distances between quaternions are the
//! rotation errors the viewer shows.
//!
//! # Joints with fewer than three DOFs
//! A decoded quaternion is any rotation, but a joint with one or two rotation channels can only
//! express rotations about its own axes, so [`RotatingJoint::project`] maps it back:
//! - one DOF about axis `a`: the twist about `a` (`2·atan2(q_a, q_w)`), the closest rotation
//!   about `a`;
//! - two DOFs `[a, b]`: Euler decomposition with the missing axis `c` added outermost and
//!   innermost; the one whose dropped angle leaves the closer rotation wins.
//!
//! The projection can move a decoded rotation by up to its own distance from the joint's DOF
//! manifold. The primitive codec measures every joint's error *after* projection and f32
//! rounding, so the thresholds hold for what is decoded; the projection's cost shows up as
//! extra residual bits (measured in `tests/integration/primitives_real_clips.rs`,
//! `projection_error_of_reduced_dof_joints`).

use super::slerp::{align_signs, distance};
use crate::error::{Error, Result};
use crate::model::{Axis, Clip, Kinematics, Quat, Skeleton};

/// A joint with rotation channels and where its angles sit in a frame.
#[derive(Debug, Clone)]
pub struct RotatingJoint {
    /// Index of the joint in the skeleton.
    pub joint: usize,
    pub name: String,
    /// Rotation axes in application order (innermost first), 1 to 3 distinct axes.
    order: Vec<Axis>,
    /// Frame channel index of each axis of `order`.
    channels: Vec<usize>,
    axis: Quat,
    axis_inv: Quat,
}

impl RotatingJoint {
    /// Every joint of `skeleton` with rotation channels, in skeleton order. Fails for repeated
    /// rotation axes (proper Euler angles), which no shared clip uses.
    pub fn all(skeleton: &Skeleton) -> Result<Vec<RotatingJoint>> {
        Kinematics::new(skeleton)?;
        let starts = skeleton.channel_starts();
        let mut joints = Vec::new();
        for (j, joint) in skeleton.joints.iter().enumerate() {
            let order = joint.rotation_order.axes().to_vec();
            if order.is_empty() {
                continue;
            }
            let distinct = (0..order.len()).all(|a| (0..a).all(|b| order[a] != order[b]));
            if !distinct || order.len() > 3 {
                return Err(Error::Unsupported {
                    what: format!("joint `{}` repeats a rotation axis", joint.name),
                });
            }
            let channels = order
                .iter()
                .map(|&axis| {
                    let at = joint.rotation_channels().find(|&(_, a)| a == axis).map(|(i, _)| i);
                    at.map(|i| starts[j] + i).ok_or_else(|| {
                        Error::malformed_bytes(&skeleton.name, "rotation order without channel")
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            joints.push(RotatingJoint {
                joint: j,
                name: joint.name.clone(),
                order,
                channels,
                axis: joint.axis,
                axis_inv: joint.axis.conjugate(),
            });
        }
        Ok(joints)
    }

    /// The frame the joint's Euler angles are stated in (ASF `axis`; identity for BVH).
    pub fn euler_frame(&self) -> Quat {
        self.axis
    }

    /// Frame channel index of each DOF, in application order.
    pub fn channels(&self) -> &[usize] {
        &self.channels
    }

    /// Number of rotation DOFs (1–3).
    pub fn dofs(&self) -> usize {
        self.order.len()
    }

    /// Local rotation from angles in radians (one per DOF, in application order); the same
    /// arithmetic as [`Kinematics::local_rotation`].
    pub fn rotation(&self, radians: &[f64]) -> Quat {
        let m = Quat::from_axes(&self.order, radians);
        self.axis.compose(m).compose(self.axis_inv)
    }

    /// Local rotation at one frame of channel values.
    pub fn rotation_at(&self, frame: &[f32], to_radians: f64) -> Quat {
        let radians: Vec<f64> =
            self.channels.iter().map(|&c| frame[c] as f64 * to_radians).collect();
        self.rotation(&radians)
    }

    /// Angles (radians, application order) of the joint's DOFs closest to rotation `q`, the
    /// first [`RotatingJoint::dofs`] of the three (the rest 0); see the module docs for 1 and
    /// 2 DOFs. An array, not a `Vec`: the encoder projects every candidate rotation it checks.
    pub fn project(&self, q: Quat) -> [f64; 3] {
        let m = self.axis_inv.compose(q).compose(self.axis).normalized();
        match self.order[..] {
            [a] => {
                let along = [m.x, m.y, m.z][a.index()];
                let mut angle = 2.0 * along.atan2(m.w);
                if angle > std::f64::consts::PI {
                    angle -= 2.0 * std::f64::consts::PI;
                } else if angle < -std::f64::consts::PI {
                    angle += 2.0 * std::f64::consts::PI;
                }
                [angle, 0.0, 0.0]
            }
            [a, b] => {
                let c = missing_axis(a, b);
                let outer = m.to_euler([a, b, c]).map(|e| [e[0], e[1], 0.0]);
                let inner = m.to_euler([c, a, b]).map(|e| [e[1], e[2], 0.0]);
                let error = |angles: &[f64; 3]| distance(Quat::from_axes(&[a, b], angles), m);
                match (outer, inner) {
                    (Some(o), Some(i)) => {
                        if error(&i) < error(&o) {
                            i
                        } else {
                            o
                        }
                    }
                    (Some(o), None) => o,
                    (None, Some(i)) => i,
                    (None, None) => [0.0; 3],
                }
            }
            [a, b, c] => m.to_euler([a, b, c]).unwrap_or([0.0; 3]),
            _ => [0.0; 3],
        }
    }

    /// Writes `q` into the joint's channels of `frame` (projected, in channel units as f32)
    /// and returns the rotation those f32 values stand for: what a decoder outputs.
    pub fn write(&self, q: Quat, frame: &mut [f32], to_radians: f64) -> Quat {
        let angles = self.project(q);
        let mut stored = Vec::with_capacity(angles.len());
        for (&channel, angle) in self.channels.iter().zip(angles) {
            let value = (angle / to_radians) as f32;
            frame[channel] = value;
            stored.push(value as f64 * to_radians);
        }
        self.rotation(&stored)
    }

    /// The rotation [`RotatingJoint::write`] would output for `q`, without a frame.
    pub fn decoded(&self, q: Quat, to_radians: f64) -> Quat {
        let stored = self.project(q).map(|angle| ((angle / to_radians) as f32) as f64 * to_radians);
        self.rotation(&stored)
    }
}

fn missing_axis(a: Axis, b: Axis) -> Axis {
    [Axis::X, Axis::Y, Axis::Z].into_iter().find(|&c| c != a && c != b).unwrap_or(Axis::Z)
}

/// Every rotating joint's quaternion signal over the whole clip, hemisphere-continuous.
pub fn quaternion_signals(clip: &Clip) -> Result<(Vec<RotatingJoint>, Vec<Vec<Quat>>)> {
    let joints = RotatingJoint::all(&clip.skeleton)?;
    let to_radians = clip.skeleton.angle_unit.to_radians();
    let motion = &clip.motion;
    let signals = joints
        .iter()
        .map(|joint| {
            let mut signal: Vec<Quat> = (0..motion.frame_count())
                .map(|f| joint.rotation_at(motion.frame(f), to_radians))
                .collect();
            align_signs(&mut signal);
            signal
        })
        .collect();
    Ok((joints, signals))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::model::{AngleUnit, ChannelKind, EulerOrder, Joint, SourceFormat};

    /// A one-joint skeleton's rotating joint with DOFs `order` in a tilted Euler frame.
    pub(crate) fn joint(order: Vec<Axis>) -> RotatingJoint {
        let skeleton = Skeleton {
            name: "test".into(),
            joints: vec![Joint {
                name: "j".into(),
                parent: None,
                offset: [0.0; 3],
                axis: Quat::from_axis(Axis::Y, 0.4).compose(Quat::from_axis(Axis::X, -0.2)),
                channels: order.iter().map(|&a| ChannelKind::Rotation(a)).collect(),
                rotation_order: EulerOrder::new(order),
                is_end_site: false,
            }],
            unit_cm: 1.0,
            angle_unit: AngleUnit::Degrees,
            source: SourceFormat::AsfAmc,
        };
        RotatingJoint::all(&skeleton).unwrap().remove(0)
    }

    #[test]
    fn projection_is_exact_on_the_joints_own_dofs() {
        use Axis::*;
        for order in [vec![Z], vec![X, Z], vec![Z, Y], vec![X, Y, Z], vec![Z, X, Y]] {
            let j = joint(order.clone());
            let angles: Vec<f64> = [0.7, -0.4, 1.1][..order.len()].to_vec();
            let q = j.rotation(&angles);
            let back = j.project(q);
            assert!(distance(j.rotation(&back), q) < 1e-12, "{order:?}: {back:?}");
        }
    }

    #[test]
    fn projection_of_an_off_manifold_rotation_is_the_closest_twist() {
        let j = joint(vec![Axis::X]);
        let on = j.rotation(&[0.5]);
        let off = on.compose(Quat::from_axis(Axis::Y, 0.01));
        let back = j.rotation(&j.project(off));
        // The twist is at most as far from `off` as the on-manifold original.
        assert!(distance(back, off) <= distance(on, off) + 1e-12);
        assert!(distance(back, on) < 0.011);
    }
}
