//! Perceptual channel scores S_c (thesis eq. 6.1–6.3) and the positional-impact factor.
//!
//! S_c is the product of the factors switched on by the `factors` parameter:
//! - `body`: the chain's body-part score (legs 1.0, arms/torso/head 0.5 by default);
//! - `depth`: (h − d + 1)/(h + 1) with d the joint's depth in its chain and h the chain's
//!   deepest joint (eq. 6.2);
//! - `energy`: E = Σ|x(t+1) − x(t)| / (W · D), D = max |x(t+1) − x(t)| (eq. 6.3 as
//!   extracted: a unitless 0…1 "how steadily does it move"); it is sent per segment as 4 bits
//!   (round(15 E), at least 1 — a channel that does not move still needs its mean value);
//! - `bone`: the length of the bone the joint drives over the longest bone of its chain
//!   (at least 0.05, so a zero-length bone does not silence its channel);
//! - `impact` (ours, not the thesis's): how far one unit of error in the channel moves the
//!   joints — for a rotation the root-sum-square rest-pose distance from the joint to itself
//!   and every joint below it (the column norm of the position Jacobian in the rest pose, in
//!   cm per radian), for a root translation √joints. This is the lever ALGORITHMS.md measured
//!   to matter most.
//!
//! Root and translation channels have body part torso, depth 0 and bone factor 1.

use super::chains::{BodyPart, Chains};
use crate::error::{Error, Result};
use crate::model::Skeleton;

/// One switchable factor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Factor {
    Body,
    Depth,
    Energy,
    Bone,
    Impact,
}

impl Factor {
    pub const ALL: [Factor; 5] =
        [Factor::Body, Factor::Depth, Factor::Energy, Factor::Bone, Factor::Impact];

    pub fn name(self) -> &'static str {
        match self {
            Factor::Body => "body",
            Factor::Depth => "depth",
            Factor::Energy => "energy",
            Factor::Bone => "bone",
            Factor::Impact => "impact",
        }
    }

    fn bit(self) -> u8 {
        1 << Factor::ALL.iter().position(|&f| f == self).unwrap_or(0)
    }
}

/// The set of factors in S_c, written `body+depth+energy+bone+impact` (any subset, in that
/// order) or `none`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Factors(u8);

impl Factors {
    pub const NONE: Factors = Factors(0);

    pub fn has(self, factor: Factor) -> bool {
        self.0 & factor.bit() != 0
    }

    pub fn bits(self) -> u8 {
        self.0
    }

    /// From the stored bit mask; unknown bits are corruption.
    pub fn from_bits(bits: u8) -> Result<Factors> {
        if bits >> Factor::ALL.len() != 0 {
            return Err(Error::Corrupt { what: format!("spiht factor mask {bits:#x}") });
        }
        Ok(Factors(bits))
    }

    pub fn parse(text: &str) -> Result<Factors> {
        if text == "none" {
            return Ok(Factors::NONE);
        }
        let mut bits = 0u8;
        for name in text.split('+') {
            let factor = Factor::ALL
                .iter()
                .find(|f| f.name() == name)
                .ok_or_else(|| Error::parameter("factors", format!("unknown factor `{name}`")))?;
            bits |= factor.bit();
        }
        Ok(Factors(bits))
    }

    /// The canonical name (`none` or the factors joined by `+` in [`Factor::ALL`] order).
    pub fn name(self) -> String {
        let names: Vec<&str> =
            Factor::ALL.iter().filter(|&&f| self.has(f)).map(|f| f.name()).collect();
        if names.is_empty() {
            "none".into()
        } else {
            names.join("+")
        }
    }

    /// Every subset's canonical name (the `factors` parameter's choices).
    pub fn all_names() -> Vec<String> {
        (0..1u8 << Factor::ALL.len()).map(|bits| Factors(bits).name()).collect()
    }
}

/// Body-part scores (Table 6.3: legs 1, everything else 0.5 beat equal weights).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyScores {
    pub legs: f64,
    pub arms: f64,
    pub torso: f64,
    pub head: f64,
}

impl BodyScores {
    /// The thesis's scores (Table 6.3: legs apart from the rest beat equal weights).
    pub const THESIS: BodyScores = BodyScores { legs: 1.0, arms: 0.5, torso: 0.5, head: 0.5 };

    pub fn of(&self, part: BodyPart) -> f64 {
        match part {
            BodyPart::Legs => self.legs,
            BodyPart::Arms => self.arms,
            BodyPart::Torso => self.torso,
            BodyPart::Head => self.head,
        }
    }
}

/// Levels of the transmitted energy factor: E is sent as round(E · 15) in 4 bits.
pub const ENERGY_BITS: u32 = 4;
const ENERGY_LEVELS: f64 = 15.0;
/// Bone factors are at least this, so a zero-length bone does not silence its channel.
const MIN_BONE: f64 = 0.05;
/// Impacts below this fraction of the largest are raised to it, so no channel's weight is 0.
const MIN_IMPACT_FRACTION: f64 = 1e-3;

/// Eq. 6.3 for one channel of a segment, quantised for transmission (1…15).
pub fn energy_level(values: &[f64]) -> u8 {
    let steps = values.windows(2).map(|w| (w[1] - w[0]).abs());
    let (sum, max) = steps.fold((0.0f64, 0.0f64), |(s, m), d| (s + d, m.max(d)));
    let energy = if max > 0.0 && max.is_finite() { sum / (values.len() as f64 * max) } else { 0.0 };
    (energy * ENERGY_LEVELS).round().clamp(1.0, ENERGY_LEVELS) as u8
}

/// The energy factor a transmitted level stands for.
pub fn energy_factor(level: u8) -> f64 {
    f64::from(level.clamp(1, ENERGY_LEVELS as u8)) / ENERGY_LEVELS
}

/// The static (per-skeleton) factors of every channel, and each channel's unit weight.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelFactors {
    pub body: Vec<f64>,
    pub depth: Vec<f64>,
    pub bone: Vec<f64>,
    /// cm of joint displacement per channel unit (see the module docs).
    pub impact: Vec<f64>,
    /// cm per channel unit when `impact` is off: every rotation is taken to move a point at
    /// the skeleton's longest reach, every translation the whole body.
    pub uniform_impact: Vec<f64>,
    /// Which body part each channel belongs to.
    pub part: Vec<BodyPart>,
    /// The joint group (see [`super::boost`]) of each channel: the rank of its joint among
    /// the joints with channels.
    pub group: Vec<usize>,
    /// The skeleton joint of each group.
    pub group_joint: Vec<usize>,
}

impl ChannelFactors {
    pub fn new(skeleton: &Skeleton, scores: &BodyScores) -> ChannelFactors {
        let chains = Chains::of(skeleton);
        let bones = skeleton.bone_lengths();
        let mut longest_in_chain = vec![0.0f64; chains.height.len()];
        for (j, &c) in chains.chain.iter().enumerate() {
            longest_in_chain[c] = longest_in_chain[c].max(bones[j]);
        }
        let reach = subtree_reach(skeleton);
        let unit_cm = skeleton.unit_cm;
        let to_radians = skeleton.angle_unit.to_radians();
        let longest_reach = skeleton.limb_lengths().iter().cloned().fold(0.0f64, f64::max);
        let whole_body = (skeleton.joints.len().max(1) as f64).sqrt() * unit_cm;
        let mut factors = ChannelFactors {
            body: Vec::new(),
            depth: Vec::new(),
            bone: Vec::new(),
            impact: Vec::new(),
            uniform_impact: Vec::new(),
            part: Vec::new(),
            group: Vec::new(),
            group_joint: Vec::new(),
        };
        for channel in skeleton.channels() {
            let j = channel.joint;
            if factors.group_joint.last() != Some(&j) {
                factors.group_joint.push(j);
            }
            factors.group.push(factors.group_joint.len() - 1);
            let root = skeleton.joints[j].parent.is_none();
            let (part, depth, bone) = if root || !channel.kind.is_rotation() {
                (BodyPart::Torso, 1.0, 1.0)
            } else {
                let c = chains.chain[j];
                let h = chains.height[c] as f64;
                let d = chains.depth[j] as f64;
                let longest = longest_in_chain[c];
                let bone = if longest > 0.0 { (bones[j] / longest).max(MIN_BONE) } else { 1.0 };
                (chains.part[j], (h - d + 1.0) / (h + 1.0), bone)
            };
            let (impact, uniform) = if channel.kind.is_rotation() {
                (reach[j] * unit_cm * to_radians, longest_reach * unit_cm * to_radians)
            } else {
                (whole_body, unit_cm)
            };
            factors.part.push(part);
            factors.body.push(scores.of(part));
            factors.depth.push(depth);
            factors.bone.push(bone);
            factors.impact.push(impact);
            factors.uniform_impact.push(uniform);
        }
        let floor = |v: &mut Vec<f64>| {
            let top = v.iter().cloned().fold(0.0f64, f64::max);
            let low = if top > 0.0 { top * MIN_IMPACT_FRACTION } else { 1.0 };
            v.iter_mut().for_each(|x| *x = x.max(low));
        };
        floor(&mut factors.impact);
        floor(&mut factors.uniform_impact);
        factors
    }

    pub fn channel_count(&self) -> usize {
        self.body.len()
    }

    pub fn group_count(&self) -> usize {
        self.group_joint.len()
    }

    /// S_c of channel `c` with the enabled factors and the segment's energy level.
    pub fn score(&self, c: usize, factors: Factors, energy: Option<u8>) -> f64 {
        let mut s = 1.0;
        if factors.has(Factor::Body) {
            s *= self.body[c];
        }
        if factors.has(Factor::Depth) {
            s *= self.depth[c];
        }
        if let (true, Some(level)) = (factors.has(Factor::Energy), energy) {
            s *= energy_factor(level);
        }
        if factors.has(Factor::Bone) {
            s *= self.bone[c];
        }
        if factors.has(Factor::Impact) {
            s *= self.impact[c];
        }
        s
    }
}

/// Root-sum-square rest-pose distance from every joint to itself and every joint below it.
fn subtree_reach(skeleton: &Skeleton) -> Vec<f64> {
    let rest = skeleton.rest_positions();
    let mut sum_sq = vec![0.0f64; skeleton.joints.len()];
    for (k, position) in rest.iter().enumerate() {
        let mut ancestor = skeleton.joints[k].parent;
        while let Some(a) = ancestor {
            let d: f64 = (0..3).map(|i| (position[i] - rest[a][i]).powi(2)).sum();
            sum_sq[a] += d;
            ancestor = skeleton.joints[a].parent;
        }
    }
    sum_sq.into_iter().map(f64::sqrt).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{AngleUnit, Axis, ChannelKind, EulerOrder, Joint, Quat, SourceFormat};

    fn joint(name: &str, parent: Option<usize>, offset: [f64; 3], dofs: usize) -> Joint {
        let axes = [Axis::X, Axis::Y, Axis::Z][..dofs].to_vec();
        Joint {
            name: name.into(),
            parent,
            offset,
            axis: Quat::IDENTITY,
            channels: axes.iter().map(|&a| ChannelKind::Rotation(a)).collect(),
            rotation_order: EulerOrder::new(axes),
            is_end_site: dofs == 0,
        }
    }

    /// root → lfemur (4 down) → ltibia (3 down) → lfoot (1 forward, end site);
    /// root → lowerback (2 up) → lhumerus (1 left) → lradius (2 left, end site).
    fn skeleton() -> Skeleton {
        let mut root = joint("root", None, [0.0; 3], 1);
        root.channels.insert(0, ChannelKind::Translation(Axis::X));
        Skeleton {
            name: "hand-built".into(),
            joints: vec![
                root,
                joint("lfemur", Some(0), [0.0, -0.5, 0.0], 1),
                joint("ltibia", Some(1), [0.0, -4.0, 0.0], 1),
                joint("lfoot", Some(2), [0.0, -3.0, 0.0], 0),
                joint("lowerback", Some(0), [0.0, 2.0, 0.0], 1),
                joint("lhumerus", Some(4), [1.0, 0.0, 0.0], 1),
                joint("lradius", Some(5), [2.0, 0.0, 0.0], 0),
            ],
            unit_cm: 2.0,
            angle_unit: AngleUnit::Radians,
            source: SourceFormat::AsfAmc,
        }
    }

    const SCORES: BodyScores = BodyScores::THESIS;

    #[test]
    fn factors_match_hand_computed_values() {
        let f = ChannelFactors::new(&skeleton(), &SCORES);
        // Channels: root tx, root rx, lfemur, ltibia, lowerback, lhumerus.
        assert_eq!(f.channel_count(), 6);
        assert_eq!(f.group, vec![0, 0, 1, 2, 3, 4]);
        assert_eq!(f.group_joint, vec![0, 1, 2, 4, 5]);
        assert_eq!(f.body, vec![0.5, 0.5, 1.0, 1.0, 0.5, 0.5]);
        // Leg chain lfemur (d 0), ltibia (d 1), lfoot (end site): h = 1 → 1, 1/2.
        // Torso chain root (0), lowerback (1): h = 1. Arm chain lhumerus alone: h = 0 → 1.
        assert_eq!(f.depth, vec![1.0, 1.0, 1.0, 0.5, 0.5, 1.0]);
        // Bones: lfemur drives 4, ltibia 3 (longest in leg 4); lowerback drives 1 of torso's
        // longest 2 (root → lowerback); lhumerus drives the arm's only bone.
        assert_eq!(f.bone, vec![1.0, 1.0, 1.0, 0.75, 0.5, 1.0]);
        // Impact (cm per radian, unit 2 cm): ltibia moves lfoot 3 → 6 cm; lfemur moves
        // ltibia 4 and lfoot 7 → √65 · 2; lhumerus moves lradius 2 → 4 cm.
        assert!((f.impact[3] - 6.0).abs() < 1e-12);
        assert!((f.impact[2] - 65f64.sqrt() * 2.0).abs() < 1e-12);
        assert!((f.impact[5] - 4.0).abs() < 1e-12);
        // Root translation moves all 7 joints: √7 · 2 cm per unit.
        assert!((f.impact[0] - 7f64.sqrt() * 2.0).abs() < 1e-12);
        let all = Factors::parse("body+depth+bone").unwrap();
        assert!((f.score(3, all, None) - 1.0 * 0.5 * 0.75).abs() < 1e-12);
        assert!((f.score(4, all, None) - 0.5 * 0.5 * 0.5).abs() < 1e-12);
        assert_eq!(f.score(4, Factors::NONE, Some(3)), 1.0);
        let energy = Factors::parse("energy").unwrap();
        assert!((f.score(0, energy, Some(3)) - 0.2).abs() < 1e-12);
    }

    #[test]
    fn energy_is_eq_6_3() {
        // Steps 1, 1, 2: Σ = 4, D = 2, W = 4 → E = 0.5 → level 7.5 → 8.
        assert_eq!(energy_level(&[0.0, 1.0, 2.0, 4.0]), 8);
        assert_eq!(energy_level(&[3.0; 10]), 1);
        assert!((energy_factor(8) - 8.0 / 15.0).abs() < 1e-15);
    }

    #[test]
    fn factor_names_round_trip() {
        let names = Factors::all_names();
        assert_eq!(names.len(), 32);
        for name in &names {
            assert_eq!(&Factors::parse(name).unwrap().name(), name);
        }
        assert!(Factors::parse("body+legs").is_err());
        assert!(Factors::from_bits(0x40).is_err());
    }
}
