//! The distance map of thesis chapter 4 (eq. 4.3): for frames i of clip A and j of clip B,
//! D(i, j) = Σ_k w_k · ‖p_{i,k} − p_{j,k}‖ over joints k, with joint positions taken relative
//! to the root so that where each clip happens to stand does not count (the root is
//! re-positioned separately). w_k = 1 (the thesis) or the length of the bone ending at joint k
//! (its suggested refinement: long limbs out of place are more visible).

use crate::error::Result;
use crate::model::rotation::length;
use crate::model::{Clip, Kinematics};

/// Joint positions of every frame relative to the root, `frames × joints`.
pub fn root_relative_positions(clip: &Clip) -> Result<Vec<Vec<[f64; 3]>>> {
    let kinematics = Kinematics::new(&clip.skeleton)?;
    let to_radians = clip.skeleton.angle_unit.to_radians();
    Ok((0..clip.motion.frame_count())
        .map(|f| {
            let pose = kinematics.pose(clip.motion.frame(f), to_radians);
            let root = pose.positions.first().copied().unwrap_or([0.0; 3]);
            pose.positions
                .iter()
                .map(|p| [p[0] - root[0], p[1] - root[1], p[2] - root[2]])
                .collect()
        })
        .collect())
}

/// Per-joint weights: all 1, or each joint's bone length (its rest offset).
pub fn joint_weights(clip: &Clip, by_bone_length: bool) -> Vec<f64> {
    clip.skeleton
        .joints
        .iter()
        .map(|j| if by_bone_length { length(j.offset) } else { 1.0 })
        .collect()
}

/// Eq. 4.3 for one pair of frames.
pub fn frame_distance(a: &[[f64; 3]], b: &[[f64; 3]], weights: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .zip(weights)
        .map(|((p, q), w)| {
            w * ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
        })
        .sum()
}

/// The closest pair (i, j) with i in `a_frames`, j in `b_frames` and i ≥ j + `min_gap`, and
/// its distance.
pub fn closest_pair(
    a: &[Vec<[f64; 3]>],
    b: &[Vec<[f64; 3]>],
    weights: &[f64],
    a_frames: std::ops::Range<usize>,
    b_frames: std::ops::Range<usize>,
    min_gap: usize,
) -> Option<(usize, usize, f64)> {
    let mut best: Option<(usize, usize, f64)> = None;
    for i in a_frames {
        for j in b_frames.clone().take_while(|&j| j + min_gap <= i) {
            let d = frame_distance(&a[i], &b[j], weights);
            if best.is_none_or(|(_, _, bd)| d < bd) {
                best = Some((i, j, d));
            }
        }
    }
    best
}
