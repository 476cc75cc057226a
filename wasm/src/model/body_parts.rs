//! Which body part each joint of a skeleton belongs to — the one classification every codec
//! uses: `spiht`'s body-part factor and kinematic chains (thesis § 6.3.3, `codec/spiht/chains`)
//! and `primitives`' lower/upper-body thresholds (thesis ch. 5, `codec/primitives/thresholds`).
//!
//! Contract, per joint in parent-before-child order:
//! 1. **The root** (a joint without a parent) is [`BodyPart::Torso`]. (The `primitives` codec
//!    counts it with the lower body, as the thesis does; that is its rule, not this one's.)
//! 2. **By name**, when the name contains a fragment of [`NAME_RULES`]: CMU ASF (`lfemur`,
//!    `rclavicle`, `lowerneck`, …), cgspeed/MotionBuilder and 3ds Max BVH (`LeftUpLeg`,
//!    `LeftHip`, `Neck`, …) and DAZ/Second Life BVH (`lThigh`, `lShldr`, `abdomen`, …).
//! 3. **By geometry**, for a joint the names do not place whose parent is the root (the top of
//!    a chain): [`BodyPart::Legs`] when the rest pose of the joint and everything under it
//!    lies, on average, below the root (Y is up in every format we read), else
//!    [`BodyPart::Torso`].
//! 4. **Otherwise** (a deeper joint the names do not place) the parent's part.
//!
//! On every skeleton of the shared CMU clips (ASF/AMC, cgspeed MotionBuilder and 3ds Max BVH,
//! DAZ BVH) names alone place every chain top, and the legs by name are exactly the joints the
//! geometry rule puts below the root (checked by `tests/integration/parse_real_clips.rs`). On a skeleton
//! whose names match nothing, rules 3 and 4 make every chain hanging below the root legs and
//! everything else torso, which is the geometric split the `primitives` codec always used.

use super::Skeleton;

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
pub const NAME_RULES: [(BodyPart, &[&str]); 4] = [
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

/// The body part of every joint, by the rules of the module docs. A parent index that does not
/// come before its joint is treated as no parent, as everywhere in the model.
pub fn body_parts(skeleton: &Skeleton) -> Vec<BodyPart> {
    let n = skeleton.joints.len();
    let parent = |j: usize| skeleton.joints[j].parent.filter(|&p| p < j);
    // Rest heights are needed only for a chain top the names do not place.
    let mut rest_y: Option<Vec<f64>> = None;
    let mut parts: Vec<BodyPart> = Vec::with_capacity(n);
    for (j, joint) in skeleton.joints.iter().enumerate() {
        let part = match parent(j) {
            None => BodyPart::Torso,
            Some(p) => match part_from_name(&joint.name) {
                Some(part) => part,
                None if parent(p).is_none() => {
                    let y = rest_y.get_or_insert_with(|| {
                        skeleton.rest_positions().iter().map(|position| position[1]).collect()
                    });
                    below_the_root(skeleton, j, p, y)
                }
                None => parts[p],
            },
        };
        parts.push(part);
    }
    parts
}

/// Rule 3: legs when the chain top `top` and every joint under it lie on average below `root`.
fn below_the_root(skeleton: &Skeleton, top: usize, root: usize, rest_y: &[f64]) -> BodyPart {
    let mut inside = vec![false; skeleton.joints.len()];
    let (mut sum, mut count) = (0.0, 0usize);
    for j in top..skeleton.joints.len() {
        inside[j] = j == top || skeleton.joints[j].parent.is_some_and(|p| p < j && inside[p]);
        if inside[j] {
            sum += rest_y[j];
            count += 1;
        }
    }
    if sum / (count as f64) < rest_y[root] {
        BodyPart::Legs
    } else {
        BodyPart::Torso
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{AngleUnit, EulerOrder, Joint, Quat, SourceFormat};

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

    fn skeleton(joints: &[(&str, Option<usize>, [f64; 3])]) -> Skeleton {
        Skeleton {
            name: "test".into(),
            joints: joints
                .iter()
                .map(|&(name, parent, offset)| Joint {
                    name: name.into(),
                    parent,
                    offset,
                    axis: Quat::IDENTITY,
                    channels: Vec::new(),
                    rotation_order: EulerOrder::new(Vec::new()),
                    is_end_site: false,
                })
                .collect(),
            unit_cm: 1.0,
            angle_unit: AngleUnit::Degrees,
            source: SourceFormat::Bvh,
        }
    }

    #[test]
    fn names_win_then_geometry_places_unnamed_chain_tops_and_children_inherit() {
        let s = skeleton(&[
            ("root", None, [0.0; 3]),
            ("bone_a", Some(0), [10.0, -5.0, 0.0]), // unnamed, below the root: legs
            ("bone_b", Some(1), [0.0, -40.0, 0.0]), // unnamed: inherits legs
            ("bone_c", Some(0), [0.0, 10.0, 0.0]),  // unnamed, above the root: torso
            ("LeftArm", Some(3), [20.0, 30.0, 0.0]), // named: arms
            ("bone_d", Some(4), [20.0, 0.0, 0.0]),  // unnamed: inherits arms
            ("Neck", Some(3), [0.0, 40.0, 0.0]),    // named: head
            ("lfemur", Some(0), [0.0, 50.0, 0.0]),  // named wins over geometry: legs
        ]);
        use BodyPart::*;
        assert_eq!(body_parts(&s), [Torso, Legs, Legs, Torso, Arms, Arms, Head, Legs]);
    }
}
