//! Writing an ASF-sourced [`Skeleton`] back as ASF (the inverse of [`super::parse_asf`]).
//!
//! Each bone's `direction × length` is its children's common offset (its end site's for a
//! leaf), its `axis` the joint's axis as `X Y Z` Euler angles. Bone ids are numbered in joint
//! order; limits, masses and the root `position` were not kept and are not written.

use super::asf::{channel_token, listed_rotation_order};
use super::text::format_derived;
use crate::error::{Error, Result};
use crate::model::rotation::{length, sub};
use crate::model::{AngleUnit, Axis, Joint, Quat, Skeleton, SourceFormat};
use std::fmt::Write as _;

/// Writes an ASF skeleton; skeletons that did not come from ASF are refused as unsupported.
pub fn write_asf(skeleton: &Skeleton) -> Result<String> {
    let unsupported = |what: String| Error::Unsupported {
        what: format!("ASF output of `{}`: {what}", skeleton.name),
    };
    if skeleton.source != SourceFormat::AsfAmc {
        return Err(unsupported("the skeleton came from BVH; write BVH instead".into()));
    }
    let joints = &skeleton.joints;
    let Some(root) = joints.first().filter(|r| r.parent.is_none() && r.name == "root") else {
        return Err(unsupported("the first joint must be the parentless `root`".into()));
    };
    let children = skeleton.children();
    for (j, joint) in joints.iter().enumerate() {
        if joint.name.is_empty() || joint.name.contains(char::is_whitespace) {
            return Err(unsupported(format!("joint name `{}` cannot be written", joint.name)));
        }
        if j > 0 && joint.parent.is_none_or(|p| p >= j) {
            return Err(unsupported(format!("`{}` needs a parent listed before it", joint.name)));
        }
        if joint.rotation_order != listed_rotation_order(&joint.channels) {
            return Err(unsupported(format!(
                "`{}` applies its rotations in another order than it lists them",
                joint.name
            )));
        }
        if joint.parent == Some(0) && joint.offset != [0.0; 3] {
            return Err(unsupported(format!(
                "`{}` hangs from the root at a non-zero offset",
                joint.name
            )));
        }
    }
    let unit = match skeleton.angle_unit {
        AngleUnit::Degrees => "deg",
        AngleUnit::Radians => "rad",
    };
    let mut out = format!(
        ":version 1.10\n:name {}\n:units\n  mass 1.0\n  length {}\n  angle {unit}\n:root\n   order {}\n   axis XYZ\n   position 0 0 0\n   orientation {}\n:bonedata\n",
        skeleton.name.replace(['\n', '\r'], " "),
        format_derived(2.54 / skeleton.unit_cm),
        root.channels.iter().map(|&c| channel_token(c).to_ascii_uppercase()).collect::<Vec<_>>().join(" "),
        axis_angles(root.axis, skeleton.angle_unit),
    );
    let mut id = 0;
    for (j, joint) in joints.iter().enumerate().skip(1).filter(|(_, joint)| !joint.is_end_site) {
        id += 1;
        let vector = bone_vector(joint, &children[j], joints).map_err(unsupported)?;
        let bone_length = length(vector);
        let direction = if bone_length > 0.0 { vector.map(|v| v / bone_length) } else { [0.0; 3] };
        let _ = write!(
            out,
            "  begin\n     id {id}\n     name {}\n     direction {}\n     length {}\n     axis {} XYZ\n",
            joint.name,
            direction.map(format_derived).join(" "),
            format_derived(bone_length),
            axis_angles(joint.axis, skeleton.angle_unit),
        );
        if !joint.channels.is_empty() {
            let dofs: Vec<String> = joint.channels.iter().map(|&c| channel_token(c)).collect();
            let _ = writeln!(out, "    dof {}", dofs.join(" "));
        }
        out.push_str("  end\n");
    }
    out.push_str(":hierarchy\n  begin\n");
    for (j, joint) in joints.iter().enumerate() {
        let bones: Vec<&str> = children[j]
            .iter()
            .map(|&c| &joints[c])
            .filter(|c| !c.is_end_site)
            .map(|c| c.name.as_str())
            .collect();
        if !bones.is_empty() {
            let _ = writeln!(out, "    {} {}", joint.name, bones.join(" "));
        }
    }
    out.push_str("  end\n");
    Ok(out)
}

/// The bone's `direction × length`: the offset every child shares.
fn bone_vector(
    joint: &Joint,
    children: &[usize],
    joints: &[Joint],
) -> std::result::Result<[f64; 3], String> {
    let mut offsets = children.iter().map(|&c| joints[c].offset);
    let Some(first) = offsets.next() else {
        return Err(format!("bone `{}` has neither children nor an end site", joint.name));
    };
    let tolerance = 1e-9 * length(first).max(1.0);
    if offsets.any(|o| length(sub(o, first)) > tolerance) {
        return Err(format!("the children of `{}` start at different points", joint.name));
    }
    Ok(first)
}

/// The axis as `x y z` angles in the skeleton's unit, X applied first.
fn axis_angles(axis: Quat, unit: AngleUnit) -> String {
    let angles = axis.to_euler([Axis::X, Axis::Y, Axis::Z]).unwrap_or_default();
    angles.map(|a| format_derived(a / unit.to_radians())).join(" ")
}
