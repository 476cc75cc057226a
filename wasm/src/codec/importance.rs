//! Per-channel perceptual importance factors shared by the codecs (thesis ch. 3 and 6).
//!
//! The length factor l_i has two readings, selectable because they differ measurably:
//! [`LengthMeasure::Bone`] is the length of the bone the joint drives (ALGORITHMS.md's
//! literal reading); [`LengthMeasure::Limb`] is the reach of everything the joint moves,
//! the thesis's "effect of a joint on the whole hierarchy" (ch. 3.2). With `wavelet`'s
//! perceptual weights on the 15 shared AMC clips at 25:1, the limb reading lowers the mean
//! joint error from 0.92 to 0.68 cm (table in `wavelet.md`).
//!
//! Every factor is expressed in "lengths of the longest bone moved", so rotation and
//! translation channels can be compared: a rotation channel's variation is in radians and is
//! multiplied by the length of the bone its joint drives; a translation channel moves the whole
//! body, so its factor is its variation in units of the longest bone.

use crate::model::{ChannelKind, ChannelRef, Skeleton};

/// Which length stands for a joint in the importance factors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LengthMeasure {
    /// The bone the joint drives ([`Skeleton::bone_lengths`]).
    Bone,
    /// Everything the joint moves ([`Skeleton::limb_lengths`]).
    Limb,
}

impl LengthMeasure {
    /// Parses the `length` codec parameter.
    pub fn parse(name: &str) -> crate::Result<LengthMeasure> {
        match name {
            "bone" => Ok(LengthMeasure::Bone),
            "limb" => Ok(LengthMeasure::Limb),
            other => {
                Err(crate::Error::parameter("length", format!("unknown length measure `{other}`")))
            }
        }
    }
}

/// Importance factors of a skeleton's channels, computed once per stream.
#[derive(Debug, Clone)]
pub struct ChannelImportance {
    channels: Vec<ChannelRef>,
    bone: Vec<f64>,
    longest_bone: f64,
    to_radians: f64,
}

impl ChannelImportance {
    pub fn new(skeleton: &Skeleton, measure: LengthMeasure) -> ChannelImportance {
        let lengths = match measure {
            LengthMeasure::Bone => skeleton.bone_lengths(),
            LengthMeasure::Limb => skeleton.limb_lengths(),
        };
        let longest_bone = lengths.iter().cloned().fold(0.0f64, f64::max);
        let channels = skeleton.channels();
        let bone = channels
            .iter()
            .map(|c| {
                let root = skeleton.joints[c.joint].parent.is_none();
                if root || !c.kind.is_rotation() || longest_bone <= 0.0 {
                    1.0
                } else {
                    lengths[c.joint] / longest_bone
                }
            })
            .collect();
        ChannelImportance {
            channels,
            bone,
            longest_bone,
            to_radians: skeleton.angle_unit.to_radians(),
        }
    }

    /// The channel's joint length over the longest such length (thesis ch. 3, l_i). Root
    /// channels and translations move the whole body and get 1.
    pub fn bone_factor(&self, channel: usize) -> f64 {
        self.bone[channel]
    }

    /// Sum of absolute frame-to-frame differences (thesis ch. 3, c_i), in radians for rotations
    /// and in longest-bone units for translations.
    pub fn variation(&self, channel: usize, values: &[f64]) -> f64 {
        let total: f64 = values.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
        match self.channels[channel].kind {
            ChannelKind::Rotation(_) => total * self.to_radians,
            ChannelKind::Translation(_) if self.longest_bone > 0.0 => total / self.longest_bone,
            ChannelKind::Translation(_) => total,
        }
    }

    pub fn channel_count(&self) -> usize {
        self.channels.len()
    }
}
