//! The skeleton: joints, their hierarchy, rest offsets, rotation conventions and the layout of
//! the degrees of freedom (channels) in a motion frame. One model serves ASF/AMC and BVH.
//!
//! Frames: every joint has a *local frame* whose rest orientation is aligned with its parent's
//! (so rest offsets are plain vectors in the parent's rest frame, as in BVH). A joint's local
//! rotation for a frame is `axis · R(euler) · axis⁻¹`, where `axis` is the constant rotation of
//! the frame in which the file states the Euler angles (the ASF `axis` line; identity for BVH).
//! Forward kinematics is then `world_rot_j = world_rot_parent · local_rot_j` and
//! `world_pos_j = world_pos_parent + world_rot_parent · (offset_j + translation_j)`.

use super::rotation::{Axis, EulerOrder, Quat};
use serde::{Deserialize, Serialize};

/// What one channel (degree of freedom) of a joint moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ChannelKind {
    /// Translation along an axis of the parent's frame, in the skeleton's length unit.
    Translation(Axis),
    /// Euler rotation about an axis of the joint's `axis` frame, in the skeleton's angle unit.
    Rotation(Axis),
}

impl ChannelKind {
    pub fn is_rotation(self) -> bool {
        matches!(self, ChannelKind::Rotation(_))
    }
}

/// Unit of the rotation channels as stored in the file (kept so files round-trip exactly).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum AngleUnit {
    Degrees,
    Radians,
}

impl AngleUnit {
    /// Multiply a channel value by this to get radians.
    pub fn to_radians(self) -> f64 {
        match self {
            AngleUnit::Degrees => std::f64::consts::PI / 180.0,
            AngleUnit::Radians => 1.0,
        }
    }

    /// A half turn in this unit (180 or π); used to unwrap angle channels.
    pub fn half_turn(self) -> f64 {
        match self {
            AngleUnit::Degrees => 180.0,
            AngleUnit::Radians => std::f64::consts::PI,
        }
    }
}

/// One joint of the hierarchy. End sites (BVH `End Site`, the far end of an ASF leaf bone) are
/// joints without channels or children, flagged so writers can restore them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    pub name: String,
    /// Index of the parent joint; parents always come before their children.
    pub parent: Option<usize>,
    /// Rest position relative to the parent joint, in the parent's rest frame, file length units.
    pub offset: [f64; 3],
    /// Constant frame in which Euler angles are stated (ASF `axis`); identity for BVH.
    pub axis: Quat,
    /// Channels in the order the file lists them for this joint.
    pub channels: Vec<ChannelKind>,
    /// The rotation axes in the order they are applied to a vector (innermost first).
    pub rotation_order: EulerOrder,
    pub is_end_site: bool,
}

impl Joint {
    /// Channels of this joint that are rotations, in file order.
    pub fn rotation_channels(&self) -> impl Iterator<Item = (usize, Axis)> + '_ {
        self.channels.iter().enumerate().filter_map(|(i, c)| match c {
            ChannelKind::Rotation(a) => Some((i, *a)),
            ChannelKind::Translation(_) => None,
        })
    }
}

/// Where a joint's values sit in a motion frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct ChannelRef {
    pub joint: usize,
    pub kind: ChannelKind,
}

/// Which file format a skeleton came from; writers and UIs use it for defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum SourceFormat {
    AsfAmc,
    Bvh,
}

/// Rest heights ([`Skeleton::rest_height_cm`]) a human skeleton can have, in cm: outside
/// them the length unit is almost certainly wrong ([`Skeleton::unit_warning`]). Wide on
/// purpose — a child, a crouching rest pose or a tall performer must not trip it; a metres
/// file read as cm (≈ 1.7) or a cm file read as metres (≈ 17 000) always does.
pub const HUMAN_REST_HEIGHT_CM: (f64, f64) = (50.0, 300.0);

/// A skeleton: joints in parent-before-child order plus unit information.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Skeleton {
    pub name: String,
    pub joints: Vec<Joint>,
    /// Length of one file length unit in centimetres (ASF: 2.54 / `:units length`).
    pub unit_cm: f64,
    pub angle_unit: AngleUnit,
    pub source: SourceFormat,
}

impl Skeleton {
    /// Channel layout of a motion frame: joints in order, each joint's channels in file order.
    pub fn channels(&self) -> Vec<ChannelRef> {
        self.joints
            .iter()
            .enumerate()
            .flat_map(|(j, joint)| {
                joint.channels.iter().map(move |&kind| ChannelRef { joint: j, kind })
            })
            .collect()
    }

    pub fn channel_count(&self) -> usize {
        self.joints.iter().map(|j| j.channels.len()).sum()
    }

    /// Index of the first channel of every joint in a frame (length = joints + 1).
    pub fn channel_starts(&self) -> Vec<usize> {
        let mut starts = Vec::with_capacity(self.joints.len() + 1);
        let mut at = 0;
        for joint in &self.joints {
            starts.push(at);
            at += joint.channels.len();
        }
        starts.push(at);
        starts
    }

    /// Children of every joint.
    pub fn children(&self) -> Vec<Vec<usize>> {
        let mut children = vec![Vec::new(); self.joints.len()];
        for (j, joint) in self.joints.iter().enumerate() {
            if let Some(p) = joint.parent {
                children[p].push(j);
            }
        }
        children
    }

    /// Length of the bone a joint drives: the longest rest offset among its children (0 for
    /// end sites). This is the thesis's "length of the bone driven by the channel's joint".
    pub fn bone_lengths(&self) -> Vec<f64> {
        let mut lengths = vec![0.0f64; self.joints.len()];
        for joint in &self.joints {
            if let Some(p) = joint.parent {
                lengths[p] = lengths[p].max(super::rotation::length(joint.offset));
            }
        }
        lengths
    }

    /// Rest-pose position of every joint relative to the root.
    pub fn rest_positions(&self) -> Vec<[f64; 3]> {
        let mut positions: Vec<[f64; 3]> = Vec::with_capacity(self.joints.len());
        for joint in &self.joints {
            let base = joint.parent.and_then(|p| positions.get(p).copied()).unwrap_or([0.0; 3]);
            positions.push(super::rotation::add(base, joint.offset));
        }
        positions
    }

    /// Length of the limb a joint moves: the farthest rest-pose distance from the joint to
    /// any joint below it (a hip's is the whole leg, a wrist's the hand). Rotating the joint
    /// by an angle moves that far point by about angle × this length.
    pub fn limb_lengths(&self) -> Vec<f64> {
        let rest = self.rest_positions();
        let mut lengths = vec![0.0f64; self.joints.len()];
        for (j, position) in rest.iter().enumerate() {
            let mut ancestor = self.joints[j].parent;
            while let Some(a) = ancestor {
                let reach = super::rotation::length(super::rotation::sub(*position, rest[a]));
                lengths[a] = lengths[a].max(reach);
                ancestor = self.joints[a].parent;
            }
        }
        lengths
    }

    /// Rest height in cm: the vertical (Y, up in every format we read) extent of the rest-pose
    /// joint positions, end sites included — from the lowest foot or toe joint to the head's
    /// top (its end site, where the file has one) — times [`Self::unit_cm`]. It is the
    /// skeleton's standing height for the usual standing or T rest pose, a little under the
    /// performer's (a head end site stops short of the crown). 0 for an empty skeleton.
    pub fn rest_height_cm(&self) -> f64 {
        let rest = self.rest_positions();
        let (low, high) = rest.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), p| {
            (low.min(p[1]), high.max(p[1]))
        });
        if rest.is_empty() {
            0.0
        } else {
            (high - low) * self.unit_cm
        }
    }

    /// A warning when [`Self::rest_height_cm`] is implausible for a human (outside
    /// [`HUMAN_REST_HEIGHT_CM`]), which almost always means a wrong length unit: a BVH in
    /// metres or in DAZ's scaled units read as the default centimetres. It names what to pass.
    pub fn unit_warning(&self) -> Option<String> {
        let height = self.rest_height_cm();
        let (low, high) = HUMAN_REST_HEIGHT_CM;
        if (low..=high).contains(&height) {
            return None;
        }
        let fix = match self.source {
            SourceFormat::Bvh => format!(
                "the file's length unit is probably not {} cm: pass --unit-cm with the centimetres per file unit (e.g. --unit-cm 100 for metres, 2.54 for inches)",
                self.unit_cm
            ),
            SourceFormat::AsfAmc => format!(
                "check the ASF's `:units length`, which makes one unit {} cm (--unit-cm applies to BVH only)",
                self.unit_cm
            ),
        };
        Some(format!(
            "rest height {height:.3} cm is implausible for a human (expected {low}–{high} cm); {fix}"
        ))
    }

    /// Index of a joint by name.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joints.iter().position(|j| j.name == name)
    }
}

#[cfg(test)]
mod tests {
    use crate::parse::parse_bvh;

    const METRES: &str = include_str!("../../tests/fixtures/units/standing-1.7m-in-metres.bvh");

    #[test]
    fn rest_height_is_the_vertical_extent_of_the_rest_pose_in_cm() {
        // Foot end sites at 0, head end site at 1.70 file units.
        let metres = parse_bvh("metres.bvh", METRES, 1.0).unwrap().skeleton;
        assert!((metres.rest_height_cm() - 1.7).abs() < 1e-9, "{}", metres.rest_height_cm());
        let read_right = parse_bvh("metres.bvh", METRES, 100.0).unwrap().skeleton;
        assert!((read_right.rest_height_cm() - 170.0).abs() < 1e-9);
    }

    #[test]
    fn an_implausible_rest_height_warns_and_names_the_flag() {
        let skeleton = |unit_cm| parse_bvh("metres.bvh", METRES, unit_cm).unwrap().skeleton;
        let warning = skeleton(1.0).unit_warning().expect("1.7 cm warns");
        assert!(warning.contains("rest height 1.700 cm"), "{warning}");
        assert!(warning.contains("--unit-cm 100"), "{warning}");
        assert_eq!(skeleton(100.0).unit_warning(), None);
        // The bounds: 50 cm and 300 cm are still human, just outside is not.
        assert_eq!(skeleton(50.0 / 1.7).unit_warning(), None);
        assert_eq!(skeleton(300.0 / 1.7 - 1e-9).unit_warning(), None);
        assert!(skeleton(49.0 / 1.7).unit_warning().is_some());
        assert!(skeleton(301.0 / 1.7).unit_warning().is_some());
        // A centimetre file read as metres.
        assert!(skeleton(10_000.0).unit_warning().unwrap().contains("implausible"));
    }
}
