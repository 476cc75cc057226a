//! Objective error between an original clip and its decoded version.
//!
//! - Joint-position error: distance between world joint positions, in cm (mean, RMS, max, per
//!   joint), on every joint including end sites.
//! - Virtual-vertex error (ACL's measure, so our figures can be put beside ACL's): for every
//!   joint, three points 3 cm from it along its local axes; per joint and frame the largest of
//!   their three displacements; reported as max and 99th percentile.
//! - Rotation error: angle of the difference of each rotating joint's local rotation, degrees.

use crate::error::{Error, Result};
use crate::model::{Clip, Kinematics, Pose, Quat};
use serde::Serialize;

/// Distance of ACL's virtual vertices from their joint, in cm.
pub const VIRTUAL_VERTEX_CM: f64 = 3.0;

/// Error of one joint over the clip.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct JointError {
    pub joint: String,
    pub pos_err_mean_cm: f64,
    pub pos_err_max_cm: f64,
    /// `None` for joints without rotation channels.
    pub rot_err_mean_deg: Option<f64>,
}

/// Error summary of a decoded clip.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct ErrorReport {
    pub pos_err_mean_cm: f64,
    pub pos_err_rms_cm: f64,
    pub pos_err_max_cm: f64,
    /// Joint where the largest position error occurs.
    pub pos_err_max_joint: String,
    pub vtx_err_max_cm: f64,
    pub vtx_err_p99_cm: f64,
    pub rot_err_mean_deg: f64,
    pub rot_err_max_deg: f64,
    pub per_joint: Vec<JointError>,
}

/// Compares two clips with the same skeleton layout and frame count.
pub fn compare(original: &Clip, decoded: &Clip) -> Result<ErrorReport> {
    let (a, b) = (&original.motion, &decoded.motion);
    if a.channels != b.channels || a.frame_count() != b.frame_count() {
        return Err(Error::parameter(
            "decoded",
            format!(
                "shape {}×{} differs from the original's {}×{}",
                b.frame_count(),
                b.channels,
                a.frame_count(),
                a.channels
            ),
        ));
    }
    let skeleton = &original.skeleton;
    let kin_a = Kinematics::new(skeleton)?;
    let kin_b = Kinematics::new(&decoded.skeleton)?;
    if kin_a.joint_count() != kin_b.joint_count() {
        return Err(Error::parameter("decoded", "skeletons have different joint counts"));
    }
    let joints = skeleton.joints.len();
    let rotating: Vec<bool> =
        skeleton.joints.iter().map(|j| j.rotation_channels().next().is_some()).collect();
    let unit = skeleton.unit_cm;
    let to_rad_a = skeleton.angle_unit.to_radians();
    let to_rad_b = decoded.skeleton.angle_unit.to_radians();
    let vertex = VIRTUAL_VERTEX_CM / unit;

    let mut pos_sum = vec![0.0f64; joints];
    let mut pos_max = vec![0.0f64; joints];
    let mut rot_sum = vec![0.0f64; joints];
    let (mut sum_sq, mut rot_max) = (0.0f64, 0.0f64);
    let mut vertex_errors = Vec::with_capacity(a.frame_count() * joints);
    for f in 0..a.frame_count() {
        let pa = kin_a.pose(a.frame(f), to_rad_a);
        let pb = kin_b.pose(b.frame(f), to_rad_b);
        for j in 0..joints {
            let e = distance(pa.positions[j], pb.positions[j]) * unit;
            pos_sum[j] += e;
            sum_sq += e * e;
            pos_max[j] = pos_max[j].max(e);
            vertex_errors.push(vertex_error(&pa, &pb, j, vertex) * unit);
            if rotating[j] {
                let angle = local_rotation(&pa, skeleton, j)
                    .angle_to(local_rotation(&pb, skeleton, j))
                    .to_degrees();
                rot_sum[j] += angle;
                rot_max = rot_max.max(angle);
            }
        }
    }
    let frames = a.frame_count().max(1) as f64;
    let samples = frames * joints.max(1) as f64;
    let rotating_count = rotating.iter().filter(|&&r| r).count().max(1) as f64;
    let (max_joint, max_value) =
        pos_max
            .iter()
            .enumerate()
            .fold((0, 0.0f64), |best, (j, &v)| if v > best.1 { (j, v) } else { best });
    let per_joint = skeleton
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| JointError {
            joint: joint.name.clone(),
            pos_err_mean_cm: pos_sum[j] / frames,
            pos_err_max_cm: pos_max[j],
            rot_err_mean_deg: rotating[j].then(|| rot_sum[j] / frames),
        })
        .collect();
    let vtx_err_max_cm = vertex_errors.iter().cloned().fold(0.0f64, f64::max);
    Ok(ErrorReport {
        pos_err_mean_cm: pos_sum.iter().sum::<f64>() / samples,
        pos_err_rms_cm: (sum_sq / samples).sqrt(),
        pos_err_max_cm: max_value,
        pos_err_max_joint: skeleton
            .joints
            .get(max_joint)
            .map(|j| j.name.clone())
            .unwrap_or_default(),
        vtx_err_max_cm,
        vtx_err_p99_cm: percentile(&mut vertex_errors, 0.99),
        rot_err_mean_deg: rot_sum.iter().sum::<f64>() / (frames * rotating_count),
        rot_err_max_deg: rot_max,
        per_joint,
    })
}

fn distance(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Largest displacement of joint `j`'s three virtual vertices (in file units).
fn vertex_error(a: &Pose, b: &Pose, j: usize, distance_units: f64) -> f64 {
    let mut worst = 0.0f64;
    for axis in 0..3 {
        let mut v = [0.0; 3];
        v[axis] = distance_units;
        let ra = a.rotations[j].rotate(v);
        let rb = b.rotations[j].rotate(v);
        let pa = [a.positions[j][0] + ra[0], a.positions[j][1] + ra[1], a.positions[j][2] + ra[2]];
        let pb = [b.positions[j][0] + rb[0], b.positions[j][1] + rb[1], b.positions[j][2] + rb[2]];
        worst = worst.max(distance(pa, pb));
    }
    worst
}

fn local_rotation(pose: &Pose, skeleton: &crate::model::Skeleton, j: usize) -> Quat {
    match skeleton.joints[j].parent {
        Some(p) => pose.rotations[p].conjugate().compose(pose.rotations[j]),
        None => pose.rotations[j],
    }
}

/// The `q`-quantile (nearest rank) of `values`; reorders them.
fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    let rank = ((q * values.len() as f64).ceil() as usize).clamp(1, values.len()) - 1;
    let (_, value, _) = values.select_nth_unstable_by(rank, f64::total_cmp);
    *value
}
