//! Error feedback: the encoder bounds a segment's worst joint error by boosting the joints
//! that cause it ([`Boosts`]), at the same byte budget.
//!
//! Round after round the segment is encoded, decoded and posed (forward kinematics); while
//! its worst joint-position error is above the target, the ancestor joint (or the joint
//! itself) whose decoded channels account for most of that error at that frame — measured by
//! putting that joint's original channels back — gets one boost level more. The payload with
//! the lowest worst error is kept. The boosts are in the payload, so the decoder does not
//! repeat any of this, and the stream stays one embedded SPIHT pass per segment.

use super::allocation::ChannelFactors;
use super::boost::Boosts;
use super::layout::Layout;
use super::segment::{decode_segment, encode_segment, has_boosts};
use crate::error::Result;
use crate::model::{Kinematics, Pose, Skeleton};

/// The encoder's search, planned once per clip.
pub struct Feedback<'a> {
    skeleton: &'a Skeleton,
    kinematics: Kinematics,
    /// First channel of every joint, and one past the last.
    starts: Vec<usize>,
    /// Group of every joint that has channels (see [`ChannelFactors::group`]).
    group_of_joint: Vec<Option<usize>>,
    /// Re-encodes at most this many times per segment (0 = off).
    pub rounds: usize,
    /// Stops once the segment's worst joint error is at most this, in cm.
    pub target_cm: f64,
}

impl<'a> Feedback<'a> {
    pub fn new(
        skeleton: &'a Skeleton,
        factors: &ChannelFactors,
        rounds: usize,
        target_cm: f64,
    ) -> Result<Feedback<'a>> {
        let mut group_of_joint = vec![None; skeleton.joints.len()];
        for (g, &j) in factors.group_joint.iter().enumerate() {
            if let Some(slot) = group_of_joint.get_mut(j) {
                *slot = Some(g);
            }
        }
        Ok(Feedback {
            skeleton,
            kinematics: Kinematics::new(skeleton)?,
            starts: skeleton.channel_starts(),
            group_of_joint,
            rounds,
            target_cm,
        })
    }

    /// [`encode_segment`] with the boosts this search settles on.
    pub fn encode(
        &self,
        channels: &[&[f64]],
        layout: &Layout,
        factors: &ChannelFactors,
        budget: usize,
    ) -> Vec<u8> {
        let none = Boosts::none(factors.group_count());
        let payload = encode_segment(channels, layout, factors, &none, budget);
        if self.rounds == 0 || !has_boosts(layout) {
            return payload;
        }
        let frames = channels.first().map_or(0, |c| c.len());
        let original = frames_of(channels, frames);
        let to_radians = self.skeleton.angle_unit.to_radians();
        let reference: Vec<Pose> =
            original.iter().map(|f| self.kinematics.pose(f, to_radians)).collect();
        // The worst error of a payload and the groups to raise next, most guilty first.
        let assess = |payload: &[u8]| -> (f64, Vec<usize>) {
            let decoded = decode_segment(payload, frames, layout, factors);
            let slices: Vec<&[f64]> = decoded.iter().map(Vec::as_slice).collect();
            let decoded = frames_of(&slices, frames);
            let (worst, frame, joint) = self.worst(&decoded, &reference);
            let suspects = match worst > self.target_cm {
                true => self.suspects(&original[frame], &decoded[frame], joint, &reference[frame]),
                false => Vec::new(),
            };
            (worst, suspects)
        };
        // Always continue from the last round, even when it made things worse: raising one
        // chain takes bits from the others, and a greedy climb that only accepts
        // improvements stalls within a few rounds (61_09 stuck at 5.9 cm instead of 4.6).
        let (mut worst, mut suspects) = assess(&payload);
        let mut best = (worst, payload);
        let mut boosts = none;
        for _ in 0..self.rounds {
            if !suspects.into_iter().any(|g| boosts.raise(g)) {
                break;
            }
            let payload = encode_segment(channels, layout, factors, &boosts, budget);
            (worst, suspects) = assess(&payload);
            if worst < best.0 {
                best = (worst, payload);
            }
        }
        best.1
    }

    fn distance_cm(&self, a: [f64; 3], b: [f64; 3]) -> f64 {
        (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt() * self.skeleton.unit_cm
    }

    /// The largest joint-position error of the decoded frames, its frame and its joint.
    fn worst(&self, decoded: &[Vec<f32>], reference: &[Pose]) -> (f64, usize, usize) {
        let to_radians = self.skeleton.angle_unit.to_radians();
        let mut worst = (0.0, 0, 0);
        for (f, (frame, want)) in decoded.iter().zip(reference).enumerate() {
            let got = self.kinematics.pose(frame, to_radians);
            for (j, (&a, &b)) in got.positions.iter().zip(&want.positions).enumerate() {
                let e = self.distance_cm(a, b);
                if e > worst.0 {
                    worst = (e, f, j);
                }
            }
        }
        worst
    }

    /// The groups on the chain from `joint` up to the root, most guilty first: the error of
    /// `joint` that remains when the group's original channels are put back, lowest first.
    fn suspects(
        &self,
        original: &[f32],
        decoded: &[f32],
        joint: usize,
        reference: &Pose,
    ) -> Vec<usize> {
        let to_radians = self.skeleton.angle_unit.to_radians();
        let mut candidates: Vec<(f64, usize)> = Vec::new();
        let mut frame = decoded.to_vec();
        let mut at = Some(joint);
        while let Some(j) = at {
            if let Some(g) = self.group_of_joint[j] {
                let channels = self.starts[j]..self.starts[j + 1];
                frame[channels.clone()].copy_from_slice(&original[channels.clone()]);
                let pose = self.kinematics.pose(&frame, to_radians);
                candidates
                    .push((self.distance_cm(pose.positions[joint], reference.positions[joint]), g));
                frame[channels.clone()].copy_from_slice(&decoded[channels]);
            }
            at = self.skeleton.joints[j].parent;
        }
        candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
        candidates.into_iter().map(|(_, g)| g).collect()
    }
}

/// Frames (f32, as the decoder delivers them) of a segment's per-channel samples.
fn frames_of(channels: &[&[f64]], frames: usize) -> Vec<Vec<f32>> {
    (0..frames).map(|f| channels.iter().map(|c| c[f] as f32).collect()).collect()
}
