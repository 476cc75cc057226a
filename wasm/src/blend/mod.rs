//! Temporal blending (thesis chapter 4): join clip A to clip B — or a clip to itself, for a
//! loop — through a short SLERP transition between their most similar frames.
//!
//! 1. Transition: the pair (i, j) minimising the distance map ([`distance_map`], eq. 4.3)
//!    with i in the second half of A and j in the first half of B (for a loop, a later frame
//!    of the clip back to one at least half the clip earlier), both leaving room for the
//!    transition.
//! 2. Rotations: over `frames` frames every joint's quaternion goes from A(i + t) to
//!    B(j + t) by SLERP with weight (t + 1)/(frames + 1) (eq. 4.2), then back onto the
//!    joint's DOFs ([`RotatingJoint::write`]). The thesis blends over about a quarter of a
//!    segment; the default, 16 frames, is a quarter of the 64-frame segments of chapter 5.
//! 3. Root: the horizontal root position (X and Z) is re-positioned from velocities — each
//!    frame advances by the blend of both clips' root velocities, and after the transition by
//!    B's — so B continues from where A left off; the height blends directly (eq. 4.1).
//!
//! Both clips must share the channel layout and joint names (the same skeleton type); the
//! output uses A's skeleton.

pub mod distance_map;

use crate::codec::primitives::quaternion_motion::RotatingJoint;
use crate::codec::primitives::slerp::slerp;
use crate::error::{Error, Result};
use crate::model::{Axis, ChannelKind, Clip, Motion};
use distance_map::{closest_pair, joint_weights, root_relative_positions};
use serde::Serialize;

/// How to blend.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlendOptions {
    /// Transition length in frames.
    pub frames: usize,
    /// Weight the distance map by bone length.
    pub bone_weighted: bool,
}

impl Default for BlendOptions {
    fn default() -> Self {
        BlendOptions { frames: 16, bone_weighted: false }
    }
}

/// Where the transition was placed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct Transition {
    /// First blended frame of A.
    pub from_frame: usize,
    /// First blended frame of B.
    pub to_frame: usize,
    /// Eq. 4.3 at (from_frame, to_frame), in the skeleton's length unit (× weight).
    pub distance: f64,
    pub frames: usize,
}

/// Blends `a` into `b` (see the module docs).
pub fn blend(a: &Clip, b: &Clip, options: &BlendOptions) -> Result<(Clip, Transition)> {
    check_compatible(a, b)?;
    let length = options.frames.max(1);
    let (na, nb) = (a.motion.frame_count(), b.motion.frame_count());
    // Compared as halves: 2 × length wraps around for an absurd `frames`.
    if length > na / 2 || length > nb / 2 {
        return Err(Error::parameter(
            "frames",
            format!("clips of {na} and {nb} frames are too short for a {length}-frame transition"),
        ));
    }
    let weights = joint_weights(a, options.bone_weighted);
    let positions_a = root_relative_positions(a)?;
    // A clip joined to itself is a loop: it must jump back at least half the clip, or the
    // "most similar frames" are simply neighbours.
    let same = a.motion == b.motion && a.skeleton == b.skeleton;
    let positions_b = if same { positions_a.clone() } else { root_relative_positions(b)? };
    let min_gap = if same { na / 2 } else { 0 };
    let (i, j, distance) =
        closest_pair(&positions_a, &positions_b, &weights, na / 2..na - length, 0..nb / 2, min_gap)
            .ok_or_else(|| Error::parameter("frames", "no room for a transition"))?;

    let channels = a.motion.channels;
    let frames = i + (nb - j);
    let mut data = Vec::with_capacity(frames * channels);
    data.extend_from_slice(&a.motion.data[..i * channels]);
    data.extend_from_slice(&b.motion.data[j * channels..]);
    let joints = RotatingJoint::all(&a.skeleton)?;
    let to_radians = a.skeleton.angle_unit.to_radians();
    for t in 0..length {
        let weight = (t + 1) as f64 / (length + 1) as f64;
        let (frame_a, frame_b) = (a.motion.frame(i + t), b.motion.frame(j + t));
        let out = &mut data[(i + t) * channels..(i + t + 1) * channels];
        for joint in &joints {
            let q = slerp(
                joint.rotation_at(frame_a, to_radians),
                joint.rotation_at(frame_b, to_radians),
                weight,
            );
            joint.write(q, out, to_radians);
        }
    }
    reposition_root(a, b, i, j, length, &mut data);
    let motion = Motion::new(a.motion.frame_rate, channels, data)?;
    let clip = Clip::new(format!("{}+{}", a.name, b.name), a.skeleton.clone(), motion)?;
    Ok((clip, Transition { from_frame: i, to_frame: j, distance, frames: length }))
}

fn check_compatible(a: &Clip, b: &Clip) -> Result<()> {
    let layout = |c: &Clip| -> Vec<(String, Vec<ChannelKind>)> {
        c.skeleton.joints.iter().map(|j| (j.name.clone(), j.channels.clone())).collect()
    };
    if layout(a) != layout(b) {
        return Err(Error::Unsupported {
            what: format!(
                "blending `{}` and `{}`: their skeletons differ in joints or channels",
                a.name, b.name
            ),
        });
    }
    Ok(())
}

/// Root translation channels (X, Z re-positioned from velocities, Y blended); see the docs.
fn reposition_root(a: &Clip, b: &Clip, i: usize, j: usize, length: usize, data: &mut [f32]) {
    let channels = a.motion.channels;
    let root_translations =
        a.skeleton.channels().into_iter().enumerate().filter_map(|(c, r)| {
            match (a.skeleton.joints[r.joint].parent, r.kind) {
                (None, ChannelKind::Translation(axis)) => Some((c, axis)),
                _ => None,
            }
        });
    let frames = data.len() / channels.max(1);
    for (c, axis) in root_translations.collect::<Vec<_>>() {
        let value_a = |f: usize| a.motion.data[f * channels + c] as f64;
        let value_b = |f: usize| b.motion.data[f * channels + c] as f64;
        let horizontal = axis != Axis::Y;
        let mut position = value_a(i.saturating_sub(1));
        for out in i..frames {
            let t = out - i;
            let weight = if t < length { (t + 1) as f64 / (length + 1) as f64 } else { 1.0 };
            let fb = j + t;
            let velocity_b = if fb > 0 { value_b(fb) - value_b(fb - 1) } else { 0.0 };
            let value = if horizontal {
                let velocity_a = if t < length && i + t > 0 {
                    value_a(i + t) - value_a(i + t - 1)
                } else {
                    velocity_b
                };
                position += (1.0 - weight) * velocity_a + weight * velocity_b;
                position
            } else if t < length {
                (1.0 - weight) * value_a(i + t) + weight * value_b(fb)
            } else {
                value_b(fb)
            };
            data[out * channels + c] = value as f32;
        }
    }
}
