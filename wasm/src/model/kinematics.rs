//! Forward kinematics: channel values of a frame → world position and rotation of every joint.
//!
//! See [`super::skeleton`] for the frame conventions. Computation is in f64; positions come out
//! in the skeleton's file length unit (multiply by `Skeleton::unit_cm` for centimetres).

use super::motion::Motion;
use super::rotation::{add, Axis, Quat};
use super::skeleton::{ChannelKind, Skeleton};
use crate::error::{Error, Result};

/// World pose of every joint at one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Pose {
    pub positions: Vec<[f64; 3]>,
    pub rotations: Vec<Quat>,
}

/// Precomputed channel lookup for one skeleton; reuse it for every frame.
#[derive(Debug, Clone)]
pub struct Kinematics {
    joints: Vec<JointPlan>,
    channels: usize,
}

#[derive(Debug, Clone)]
struct JointPlan {
    parent: Option<usize>,
    offset: [f64; 3],
    axis: Quat,
    axis_inv: Quat,
    /// (channel index in the frame, axis, to-radians factor) in application order.
    rotations: Vec<(usize, Axis)>,
    /// (channel index in the frame, axis index) of translation channels.
    translations: Vec<(usize, usize)>,
}

impl Kinematics {
    /// Plans FK for a skeleton; fails if a joint's rotation order does not match its channels.
    pub fn new(skeleton: &Skeleton) -> Result<Kinematics> {
        let starts = skeleton.channel_starts();
        let mut joints = Vec::with_capacity(skeleton.joints.len());
        for (j, joint) in skeleton.joints.iter().enumerate() {
            if let Some(p) = joint.parent {
                if p >= j {
                    return Err(Error::malformed_bytes(
                        &skeleton.name,
                        format!("joint `{}` comes before its parent", joint.name),
                    ));
                }
            }
            let mut rotations = Vec::new();
            for &axis in joint.rotation_order.axes() {
                let position =
                    joint.channels.iter().position(|&c| c == ChannelKind::Rotation(axis));
                match position {
                    Some(i) => rotations.push((starts[j] + i, axis)),
                    None => {
                        return Err(Error::malformed_bytes(
                            &skeleton.name,
                            format!(
                                "joint `{}` rotates about {} but has no such channel",
                                joint.name,
                                axis.letter()
                            ),
                        ))
                    }
                }
            }
            let rotation_channels = joint.channels.iter().filter(|c| c.is_rotation()).count();
            if rotation_channels != rotations.len() {
                return Err(Error::Unsupported {
                    what: format!(
                        "joint `{}` has rotation channels outside its rotation order",
                        joint.name
                    ),
                });
            }
            let translations = joint
                .channels
                .iter()
                .enumerate()
                .filter_map(|(i, c)| match c {
                    ChannelKind::Translation(a) => Some((starts[j] + i, a.index())),
                    ChannelKind::Rotation(_) => None,
                })
                .collect();
            joints.push(JointPlan {
                parent: joint.parent,
                offset: joint.offset,
                axis: joint.axis,
                axis_inv: joint.axis.conjugate(),
                rotations,
                translations,
            });
        }
        Ok(Kinematics { joints, channels: skeleton.channel_count() })
    }

    /// Local rotation of joint `j` in its parent's frame, with angles in radians
    /// (`to_radians` converts the channel unit). `j` must be a joint of the planned skeleton.
    pub fn local_rotation(&self, j: usize, frame: &[f32], to_radians: f64) -> Quat {
        let plan = &self.joints[j];
        let mut m = Quat::IDENTITY;
        for &(channel, axis) in &plan.rotations {
            m = Quat::from_axis(axis, frame[channel] as f64 * to_radians).compose(m);
        }
        plan.axis.compose(m).compose(plan.axis_inv)
    }

    /// Position of joint `j` in its parent's frame: its rest offset moved by its translation
    /// channels (file length units).
    pub fn local_translation(&self, j: usize, frame: &[f32]) -> [f64; 3] {
        let plan = &self.joints[j];
        let mut local = plan.offset;
        for &(channel, axis) in &plan.translations {
            local[axis] += frame[channel] as f64;
        }
        local
    }

    /// World pose for one frame of channel values (`frame.len()` must equal the channel count).
    pub fn pose(&self, frame: &[f32], to_radians: f64) -> Pose {
        debug_assert_eq!(frame.len(), self.channels);
        let n = self.joints.len();
        let mut positions = Vec::with_capacity(n);
        let mut rotations = Vec::with_capacity(n);
        for (j, plan) in self.joints.iter().enumerate() {
            let local = self.local_translation(j, frame);
            let rotation = self.local_rotation(j, frame, to_radians);
            match plan.parent {
                Some(p) => {
                    let parent_rot: Quat = rotations[p];
                    positions.push(add(positions[p], parent_rot.rotate(local)));
                    rotations.push(parent_rot.compose(rotation).normalized());
                }
                None => {
                    positions.push(local);
                    rotations.push(rotation.normalized());
                }
            }
        }
        Pose { positions, rotations }
    }

    /// World positions of every joint at every frame, in centimetres, as
    /// `frames × joints × 3` f32 (the layout the viewer uploads).
    pub fn positions_cm(&self, skeleton: &Skeleton, motion: &Motion) -> Vec<f32> {
        let to_radians = skeleton.angle_unit.to_radians();
        let mut out = Vec::with_capacity(motion.frame_count() * self.joints.len() * 3);
        for f in 0..motion.frame_count() {
            let pose = self.pose(motion.frame(f), to_radians);
            for p in pose.positions {
                out.extend(p.iter().map(|&c| (c * skeleton.unit_cm) as f32));
            }
        }
        out
    }

    pub fn joint_count(&self) -> usize {
        self.joints.len()
    }
}
