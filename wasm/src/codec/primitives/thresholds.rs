//! The `primitives` codec's per-joint error bounds (thesis ch. 5, § 5.3): how far each
//! rotating joint's decoded rotation may be from the original in any segment.
//!
//! Contract:
//! - **Inputs**: the skeleton, its rotating joints ([`RotatingJoint::all`]) and three settings
//!   ([`super::settings`]): `et` = E_l in radians, `upper_ratio` (E_u = `upper_ratio` · E_l,
//!   thesis: 2) and `limb_scaling` (ours; 1 = off).
//! - **Lower body** ([`lower_body`]): the root and the joints the shared body-part
//!   classification ([`crate::model::body_parts`]: by name, with geometry for unnamed chain
//!   tops) calls legs get E_l, every other joint E_u — the thesis's two thresholds.
//! - **Limb scaling** ([`joint_thresholds`]): with `limb_scaling` > 1 a joint's threshold grows
//!   by R / reach, capped at `limb_scaling`, where reach is the limb the joint moves
//!   ([`Skeleton::limb_lengths`]) and R the longest such limb of its body part. It never
//!   lowers a threshold, and leaves the joints with the longest limbs at E_l or E_u.
//! - **Derived, never sent**: encoder and decoder compute the same thresholds from the
//!   skeleton and the settings in the stream's parameter blob; nothing of them is in the
//!   stream. A change to the rules here changes the reconstruction of existing streams (the
//!   residual's quantiser step follows the threshold, [`super::residual`]), so it needs a new
//!   parameter-blob layout version ([`super::settings`]).
//! - **Meaning**: every threshold is met on the decoded output (after projection onto the
//!   joint's DOFs and f32 rounding) in every segment, unless `smooth=1` bends segment starts
//!   afterwards (`tests/integration/primitives_real_clips.rs` checks it).

use super::quaternion_motion::RotatingJoint;
use crate::model::{body_parts, BodyPart, Skeleton};

/// Which joints are lower body: the root and the legs of the body-part classification every
/// codec shares ([`crate::model::body_parts`]); the rest (torso, arms, head) is upper body.
pub fn lower_body(skeleton: &Skeleton) -> Vec<bool> {
    body_parts(skeleton)
        .iter()
        .zip(&skeleton.joints)
        .map(|(&part, joint)| joint.parent.is_none() || part == BodyPart::Legs)
        .collect()
}

/// Each rotating joint's threshold: E_l = `et` for the lower body, E_u = `upper_ratio` · `et`
/// for the upper body (thesis), times min(`limb_scaling`, R / reach) where reach is the
/// limb the joint moves ([`Skeleton::limb_lengths`]) and R the longest such limb of its body
/// part below the root. A rotation error θ moves the limb's end by about θ · reach, so with
/// scaling a hand or toe may turn as far as moves its end the distance E_l or E_u moves the
/// whole leg or arm — capped, since a short limb still shows its orientation.
pub fn joint_thresholds(
    skeleton: &Skeleton,
    joints: &[RotatingJoint],
    et: f64,
    upper_ratio: f64,
    limb_scaling: f64,
) -> Vec<f64> {
    let lower = lower_body(skeleton);
    let reach = skeleton.limb_lengths();
    let longest = |part: bool| {
        (0..skeleton.joints.len())
            .filter(|&i| lower[i] == part && skeleton.joints[i].parent.is_some())
            .map(|i| reach[i])
            .fold(0.0f64, f64::max)
    };
    let longest = [longest(false), longest(true)];
    joints
        .iter()
        .map(|j| {
            let part = lower[j.joint];
            let threshold = if part { et } else { et * upper_ratio };
            let ratio = longest[part as usize] / reach[j.joint].max(f64::MIN_POSITIVE);
            threshold * ratio.clamp(1.0, limb_scaling.max(1.0))
        })
        .collect()
}
