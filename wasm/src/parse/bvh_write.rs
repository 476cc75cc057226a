//! Writing any [`Clip`] as BVH.
//!
//! BVH joints have no `axis` frame, so each joint's channels are written one of three ways:
//! - as listed, when the axis is the identity and the rotation channels are already listed
//!   outermost first (every BVH-sourced joint): values are copied bit for bit;
//! - reordered, when the axis is the identity but the channels are listed innermost first
//!   (an ASF joint with a zero axis): the same values, permuted;
//! - converted, when the axis is not the identity (most ASF joints, whose `axis · R · axis⁻¹`
//!   is no rotation about coordinate axes): the local rotation is re-expressed as
//!   `Zrotation Yrotation Xrotation`, the order CMU's own BVH conversions use.
//!
//! Lengths stay in the skeleton's unit (re-read with the same `unit_cm`); angles become
//! degrees. Joints are written depth-first, which is the order they come back in.

use super::bvh::channel_name;
use super::text::{format_f32, format_f64, shortest_decimal};
use crate::error::{Error, Result};
use crate::model::{AngleUnit, Axis, ChannelKind, Clip, Kinematics, Skeleton};
use std::fmt::Write as _;

/// Largest axis rotation (radians) still treated as the identity.
const IDENTITY_AXIS: f64 = 1e-12;

/// Writes a clip as BVH text.
pub fn write_bvh(clip: &Clip) -> Result<String> {
    let skeleton = &clip.skeleton;
    let motion = &clip.motion;
    clip.check_channels()?;
    if skeleton.joints.is_empty() {
        return Err(Error::parameter("clip", "a BVH file needs at least one joint"));
    }
    let kinematics = Kinematics::new(skeleton)?;
    let order = depth_first(skeleton)?;
    let starts = skeleton.channel_starts();
    let plans: Vec<JointPlan> =
        order.iter().map(|&j| JointPlan::new(skeleton, j, starts[j])).collect();

    let mut out = String::from("HIERARCHY\n");
    write_hierarchy(&mut out, skeleton, &plans);
    let frame_time = shortest_decimal(1.0 / motion.frame_rate, |t| 1.0 / t == motion.frame_rate);
    let _ = write!(out, "MOTION\nFrames: {}\nFrame Time: {frame_time}\n", motion.frame_count());
    let to_radians = skeleton.angle_unit.to_radians();
    for f in 0..motion.frame_count() {
        let frame = motion.frame(f);
        let mut first = true;
        for plan in &plans {
            for value in plan.values(&kinematics, frame, to_radians) {
                if !first {
                    out.push(' ');
                }
                first = false;
                out.push_str(&format_f32(value));
            }
        }
        out.push('\n');
    }
    Ok(out)
}

/// Joints in the depth-first order the BVH nesting imposes.
fn depth_first(skeleton: &Skeleton) -> Result<Vec<usize>> {
    let children = skeleton.children();
    let mut stack: Vec<usize> =
        (0..skeleton.joints.len()).rev().filter(|&j| skeleton.joints[j].parent.is_none()).collect();
    let mut order = Vec::with_capacity(skeleton.joints.len());
    while let Some(j) = stack.pop() {
        let joint = &skeleton.joints[j];
        if joint.name.is_empty() || joint.name.contains(char::is_whitespace) {
            return Err(Error::parameter(
                "joint name",
                format!("`{}` cannot be written to BVH", joint.name),
            ));
        }
        if joint.is_end_site
            && (joint.parent.is_none() || !joint.channels.is_empty() || !children[j].is_empty())
        {
            return Err(Error::Unsupported {
                what: format!(
                    "end site `{}` must hang from a joint and have no channels or children",
                    joint.name
                ),
            });
        }
        order.push(j);
        stack.extend(children[j].iter().rev());
    }
    Ok(order)
}

/// How one joint's BVH channels are produced from a model frame.
struct JointPlan {
    joint: usize,
    depth: usize,
    channels: Vec<ChannelKind>,
    /// Model channel of every copied BVH channel, or `None` for the converted rotations.
    sources: Vec<Option<usize>>,
    /// Factor from the model's angle unit to degrees.
    to_degrees: f64,
    converted: bool,
}

impl JointPlan {
    /// Plan for joint `j`, whose first channel is at `start` in a model frame.
    fn new(skeleton: &Skeleton, j: usize, start: usize) -> JointPlan {
        let joint = &skeleton.joints[j];
        let mut depth = 0;
        let mut at = joint.parent;
        while let Some(p) = at {
            depth += 1;
            at = skeleton.joints[p].parent;
        }
        let to_degrees = match skeleton.angle_unit {
            AngleUnit::Degrees => 1.0,
            AngleUnit::Radians => 180.0 / std::f64::consts::PI,
        };
        let listed: Vec<Axis> = joint.rotation_channels().map(|(_, axis)| axis).collect();
        let outermost_first: Vec<Axis> =
            joint.rotation_order.axes().iter().rev().copied().collect();
        let has_rotations = !listed.is_empty();
        let mut plan = JointPlan {
            joint: j,
            depth,
            channels: Vec::new(),
            sources: Vec::new(),
            to_degrees,
            converted: false,
        };
        if !has_rotations || (joint.axis.angle() <= IDENTITY_AXIS && listed == outermost_first) {
            plan.channels = joint.channels.clone();
            plan.sources = (start..start + joint.channels.len()).map(Some).collect();
            return plan;
        }
        for (i, kind) in joint.channels.iter().enumerate().filter(|(_, c)| !c.is_rotation()) {
            plan.channels.push(*kind);
            plan.sources.push(Some(start + i));
        }
        if joint.axis.angle() <= IDENTITY_AXIS {
            for axis in outermost_first {
                let i = joint.channels.iter().position(|&c| c == ChannelKind::Rotation(axis));
                plan.channels.push(ChannelKind::Rotation(axis));
                plan.sources.push(i.map(|i| start + i));
            }
        } else {
            plan.converted = true;
            for axis in [Axis::Z, Axis::Y, Axis::X] {
                plan.channels.push(ChannelKind::Rotation(axis));
                plan.sources.push(None);
            }
        }
        plan
    }

    /// This joint's BVH values for one model frame.
    fn values(&self, kinematics: &Kinematics, frame: &[f32], to_radians: f64) -> Vec<f32> {
        let euler = if self.converted {
            let local = kinematics.local_rotation(self.joint, frame, to_radians);
            // [X, Y, Z] innermost first is R = Rz·Ry·Rx, listed as Z, Y, X.
            local
                .to_euler([Axis::X, Axis::Y, Axis::Z])
                .map(|[x, y, z]| [z, y, x])
                .unwrap_or_default()
        } else {
            [0.0; 3]
        };
        let mut converted = euler.iter();
        self.channels
            .iter()
            .zip(&self.sources)
            .map(|(kind, source)| match source {
                Some(c) => {
                    let v = frame.get(*c).copied().unwrap_or_default();
                    if kind.is_rotation() && self.to_degrees != 1.0 {
                        (v as f64 * self.to_degrees) as f32
                    } else {
                        v
                    }
                }
                None => converted.next().map(|r| r.to_degrees() as f32).unwrap_or_default(),
            })
            .collect()
    }
}

fn write_hierarchy(out: &mut String, skeleton: &Skeleton, plans: &[JointPlan]) {
    // Close braces of joints whose subtree has ended before opening the next one.
    let mut open: Vec<usize> = Vec::new();
    for plan in plans {
        while open.len() > plan.depth {
            open.pop();
            let _ = writeln!(out, "{}}}", "\t".repeat(open.len()));
        }
        let joint = &skeleton.joints[plan.joint];
        let indent = "\t".repeat(plan.depth);
        let [x, y, z] = joint.offset.map(format_f64);
        if joint.is_end_site {
            let _ = writeln!(
                out,
                "{indent}End Site\n{indent}{{\n{indent}\tOFFSET {x} {y} {z}\n{indent}}}"
            );
            continue;
        }
        let keyword = if joint.parent.is_none() { "ROOT" } else { "JOINT" };
        let _ = writeln!(
            out,
            "{indent}{keyword} {}\n{indent}{{\n{indent}\tOFFSET {x} {y} {z}",
            joint.name
        );
        let mut channels = format!("{indent}\tCHANNELS {}", plan.channels.len());
        for &kind in &plan.channels {
            channels.push(' ');
            channels.push_str(&channel_name(kind));
        }
        let _ = writeln!(out, "{channels}");
        open.push(plan.joint);
    }
    while open.pop().is_some() {
        let _ = writeln!(out, "{}}}", "\t".repeat(open.len()));
    }
}
