//! Kinematic chains of a skeleton (thesis § 6.3.3 A, B, D), over the body parts every codec
//! shares ([`crate::model::body_parts`]: by name, with geometry for chain tops the names do
//! not place).
//!
//! A *kinematic chain* is a connected run of joints with the same part (the thesis's left and
//! right arm, left and right leg, torso, head); depth counts from the chain's first joint
//! (depth 0) and `height` is the deepest animated joint of the chain (`h` of eq. 6.2).

pub use crate::model::body_parts::BodyPart;
use crate::model::{body_parts, Skeleton};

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
        let part = body_parts(skeleton);
        let n = skeleton.joints.len();
        let (mut chain, mut depth) = (Vec::with_capacity(n), Vec::with_capacity(n));
        let mut height: Vec<usize> = Vec::new();
        for (j, joint) in skeleton.joints.iter().enumerate() {
            let (c, d) = match joint.parent.filter(|&p| p < j) {
                Some(p) if part[p] == part[j] => (chain[p], depth[p] + 1),
                _ => {
                    height.push(0);
                    (height.len() - 1, 0)
                }
            };
            if !joint.channels.is_empty() {
                height[c] = height[c].max(d);
            }
            chain.push(c);
            depth.push(d);
        }
        Chains { part, chain, depth, height }
    }
}
