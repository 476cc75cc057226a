//! The motion model shared by every parser, codec and viewer: skeleton, motion samples,
//! rotations and forward kinematics.

pub mod body_parts;
pub mod kinematics;
pub mod motion;
pub mod rotation;
pub mod skeleton;

pub use body_parts::{body_parts, BodyPart};
pub use kinematics::{Kinematics, Pose};
pub use motion::{Clip, Motion};
pub use rotation::{Axis, EulerOrder, Quat};
pub use skeleton::{
    AngleUnit, ChannelKind, ChannelRef, Joint, Skeleton, SourceFormat, HUMAN_REST_HEIGHT_CM,
};
