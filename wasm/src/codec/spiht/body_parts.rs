//! Body parts and kinematic chains of a skeleton (thesis § 6.3.3 A, B, D).
//!
//! Each joint gets a [`BodyPart`] from its name, covering CMU ASF (`lfemur`, `rclavicle`,
//! `lowerneck`, …), cgspeed/MotionBuilder and 3ds Max BVH (`LeftUpLeg`, `LeftHip`, `Neck`, …)
//! and DAZ/Second Life BVH (`lThigh`, `lShldr`, `abdomen`, …). The root is torso. **Fallback**:
//! a joint whose name matches nothing inherits its parent's part, so on an unknown skeleton
//! every joint is torso and the body-part factor is uniform rather than wrong.
//!
//! A *kinematic chain* is a connected run of joints with the same part (the thesis's left and
//! right arm, left and right leg, torso, head); depth counts from the chain's first joint
//! (depth 0) and `height` is the deepest animated joint of the chain (`h` of eq. 6.2).

use crate::model::Skeleton;

/// The thesis's kinematic-chain classes (Table 6.3 scores legs apart from the rest).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum BodyPart {
    Legs,
    Arms,
    Torso,
    Head,
}

impl BodyPart {
    pub const ALL: [BodyPart; 4] =
        [BodyPart::Legs, BodyPart::Arms, BodyPart::Torso, BodyPart::Head];

    pub fn name(self) -> &'static str {
        match self {
            BodyPart::Legs => "legs",
            BodyPart::Arms => "arms",
            BodyPart::Torso => "torso",
            BodyPart::Head => "head",
        }
    }
}

/// Name fragments per part, checked in this order (head before arms so `neck` never reads
/// as an arm, arms before legs so `LeftHandIndex` never reads as a leg).
const NAME_RULES: [(BodyPart, &[&str]); 4] = [
    (BodyPart::Head, &["head", "neck", "eye", "jaw", "skull"]),
    (
        BodyPart::Arms,
        &[
            "clavicle", "collar", "shoulder", "shldr", "humerus", "arm", "elbow", "radius",
            "wrist", "hand", "finger", "thumb",
        ],
    ),
    (
        BodyPart::Legs,
        &["hip", "femur", "tibia", "thigh", "shin", "knee", "leg", "ankle", "foot", "toe", "butt"],
    ),
    (BodyPart::Torso, &["back", "spine", "thorax", "chest", "abdomen", "pelvis", "waist", "torso"]),
];

/// The part a joint name names, if any.
pub fn part_from_name(name: &str) -> Option<BodyPart> {
    let lower = name.to_ascii_lowercase();
    NAME_RULES
        .iter()
        .find(|(_, fragments)| fragments.iter().any(|f| lower.contains(f)))
        .map(|(part, _)| *part)
}

/// Body part, chain and depth of every joint.
#[derive(Debug, Clone, PartialEq)]
pub struct Chains {
    pub part: Vec<BodyPart>,
    /// Chain id of every joint (chains are numbered in joint order).
    pub chain: Vec<usize>,
    pub depth: Vec<usize>,
    /// Per chain: the largest depth of a joint with channels (eq. 6.2's h).
    pub height: Vec<usize>,
}

impl Chains {
    pub fn of(skeleton: &Skeleton) -> Chains {
        let n = skeleton.joints.len();
        let (mut part, mut chain, mut depth) =
            (Vec::with_capacity(n), Vec::with_capacity(n), Vec::with_capacity(n));
        let mut height: Vec<usize> = Vec::new();
        for joint in &skeleton.joints {
            let parent = joint.parent.filter(|&p| p < part.len());
            let own = match parent {
                None => BodyPart::Torso,
                Some(p) => part_from_name(&joint.name).unwrap_or(part[p]),
            };
            let (c, d) = match parent {
                Some(p) if part[p] == own => (chain[p], depth[p] + 1),
                _ => {
                    height.push(0);
                    (height.len() - 1, 0)
                }
            };
            if !joint.channels.is_empty() {
                height[c] = height[c].max(d);
            }
            part.push(own);
            chain.push(c);
            depth.push(d);
        }
        Chains { part, chain, depth, height }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_of_cmu_and_bvh_skeletons() {
        for (name, part) in [
            ("lhipjoint", BodyPart::Legs),
            ("rfemur", BodyPart::Legs),
            ("ltoes", BodyPart::Legs),
            ("LeftUpLeg", BodyPart::Legs),
            ("RightToeBase", BodyPart::Legs),
            ("lThigh", BodyPart::Legs),
            ("lowerneck", BodyPart::Head),
            ("Neck", BodyPart::Head),
            ("lclavicle", BodyPart::Arms),
            ("LeftHandIndex1", BodyPart::Arms),
            ("rShldr", BodyPart::Arms),
            ("lthumb", BodyPart::Arms),
            ("upperback", BodyPart::Torso),
            ("Spine1", BodyPart::Torso),
            ("abdomen", BodyPart::Torso),
        ] {
            assert_eq!(part_from_name(name), Some(part), "{name}");
        }
        assert_eq!(part_from_name("bone_17"), None);
    }
}
