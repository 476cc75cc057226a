//! Seeded k-means++ over normalised segments in quaternion space (thesis §5.3.3).
//!
//! - Distance of two segments: the largest per-frame quaternion distance (eq. 5.4).
//! - Seeding: k-means++ [AV07] — each further centre is drawn with probability ∝ D², from a
//!   seeded xorshift generator, so the same input always gives the same clusters.
//! - Centre update: the members are folded in by SLERP, the running centre of M members
//!   weighted M against 1 for the new one (the thesis's incremental mean on the sphere).
//! - K: from `k_min` upward until the clustering error (eq. 5.6, the largest member–centre
//!   distance of any cluster) falls below `max_error`, or `k_max` is reached.

use super::resample::NORMALISED_FRAMES;
use super::slerp::{closeness, distance, slerp};
use crate::model::Quat;

/// A normalised segment: one joint's rotation at 16 evenly spaced instants.
pub type Primitive = [Quat; NORMALISED_FRAMES];

/// Clustering settings (the thesis's values are the defaults).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KMeansSettings {
    pub k_min: usize,
    pub k_max: usize,
    /// Stop growing K once every member is within this distance (radians) of its centre.
    pub max_error: f64,
    /// Lloyd iterations per K at most.
    pub iterations: usize,
    pub seed: u64,
}

impl Default for KMeansSettings {
    fn default() -> Self {
        KMeansSettings { k_min: 5, k_max: 25, max_error: 0.01, iterations: 25, seed: 0x5EED_CAFE }
    }
}

/// Result of clustering one joint's segments.
#[derive(Debug, Clone, PartialEq)]
pub struct Clustering {
    pub centres: Vec<Primitive>,
    /// Clustering error (eq. 5.6), radians.
    pub error: f64,
}

/// Segment distance (eq. 5.4): the largest per-frame distance.
pub fn segment_distance(a: &Primitive, b: &Primitive) -> f64 {
    a.iter().zip(b).map(|(p, q)| distance(*p, *q)).fold(0.0, f64::max)
}

/// min over frames of |p·q|: larger means closer (monotone in [`segment_distance`]). Stops
/// early once below `floor`, as the caller only needs to know it lost.
fn segment_closeness(a: &Primitive, b: &Primitive, floor: f64) -> f64 {
    let mut worst = 1.0f64;
    for (p, q) in a.iter().zip(b) {
        worst = worst.min(closeness(*p, *q));
        if worst < floor {
            break;
        }
    }
    worst
}

/// Index of the centre nearest `segment` by [`segment_distance`] (ties: the lower index).
pub fn nearest(centres: &[Primitive], segment: &Primitive) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, centre) in centres.iter().enumerate() {
        let floor = best.map_or(-1.0, |(_, c)| c);
        let c = segment_closeness(centre, segment, floor);
        if c > floor {
            best = Some((i, c));
        }
    }
    best.map(|(i, _)| i)
}

/// Clusters `segments` (see the module docs); `salt` varies the seed per joint.
pub fn cluster(segments: &[Primitive], settings: &KMeansSettings, salt: u64) -> Clustering {
    if segments.len() <= settings.k_min.max(1) {
        return Clustering { centres: segments.to_vec(), error: 0.0 };
    }
    let mut result = Clustering { centres: Vec::new(), error: f64::INFINITY };
    for k in settings.k_min.max(1)..=settings.k_max.max(settings.k_min).min(segments.len()) {
        let mut rng = XorShift::new(settings.seed ^ salt.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let centres = lloyd(segments, seed_centres(segments, k, &mut rng), settings.iterations);
        let error = clustering_error(segments, &centres);
        result = Clustering { centres, error };
        if error < settings.max_error {
            break;
        }
    }
    result
}

/// k-means++ seeding: the first centre uniformly, each next one with probability ∝ D².
fn seed_centres(segments: &[Primitive], k: usize, rng: &mut XorShift) -> Vec<Primitive> {
    let mut centres = vec![segments[rng.below(segments.len())]];
    let mut nearest_sq: Vec<f64> =
        segments.iter().map(|s| segment_distance(s, &centres[0]).powi(2)).collect();
    while centres.len() < k {
        let total: f64 = nearest_sq.iter().sum();
        let pick = if total > 0.0 {
            let mut target = rng.unit() * total;
            let mut chosen = segments.len() - 1;
            for (i, &d) in nearest_sq.iter().enumerate() {
                if target < d {
                    chosen = i;
                    break;
                }
                target -= d;
            }
            chosen
        } else {
            rng.below(segments.len())
        };
        centres.push(segments[pick]);
        for (s, d) in segments.iter().zip(nearest_sq.iter_mut()) {
            *d = d.min(segment_distance(s, &segments[pick]).powi(2));
        }
    }
    centres
}

/// Lloyd iterations: assign to the nearest centre, rebuild centres by incremental SLERP.
fn lloyd(segments: &[Primitive], mut centres: Vec<Primitive>, iterations: usize) -> Vec<Primitive> {
    let mut assignment: Vec<usize> = vec![usize::MAX; segments.len()];
    for _ in 0..iterations.max(1) {
        let mut changed = false;
        for (s, slot) in segments.iter().zip(assignment.iter_mut()) {
            let best = nearest(&centres, s).unwrap_or(0);
            changed |= *slot != best;
            *slot = best;
        }
        if !changed {
            break;
        }
        for (c, centre) in centres.iter_mut().enumerate() {
            let mut members = segments.iter().zip(&assignment).filter(|(_, &a)| a == c);
            let Some((first, _)) = members.next() else { continue };
            let mut mean = *first;
            for (m, (member, _)) in members.enumerate() {
                let weight = 1.0 / (m as f64 + 2.0);
                for (q, p) in mean.iter_mut().zip(member) {
                    *q = slerp(*q, *p, weight);
                }
            }
            *centre = mean;
        }
    }
    centres
}

/// Eq. 5.6: the largest distance of any segment to its nearest centre.
fn clustering_error(segments: &[Primitive], centres: &[Primitive]) -> f64 {
    segments
        .iter()
        .map(|s| nearest(centres, s).map_or(f64::INFINITY, |i| segment_distance(s, &centres[i])))
        .fold(0.0, f64::max)
}

/// xorshift64*: small, seedable, identical on every platform.
struct XorShift(u64);

impl XorShift {
    fn new(seed: u64) -> XorShift {
        XorShift(seed | 1)
    }

    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in [0, 1).
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn below(&mut self, n: usize) -> usize {
        ((self.unit() * n as f64) as usize).min(n.saturating_sub(1))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Axis;

    fn ramp(axis: Axis, start: f64, speed: f64) -> Primitive {
        std::array::from_fn(|t| Quat::from_axis(axis, start + speed * t as f64))
    }

    #[test]
    fn separates_well_apart_groups_and_is_deterministic() {
        let mut segments = Vec::new();
        for g in 0..6 {
            for m in 0..8 {
                segments.push(ramp(Axis::X, g as f64 * 0.5 + m as f64 * 1e-4, 0.01));
            }
        }
        let settings = KMeansSettings::default();
        let clusters = cluster(&segments, &settings, 7);
        assert!(clusters.error < 0.01, "error {}", clusters.error);
        assert_eq!(clusters.centres.len(), 6, "K grows from 5 until the error is small");
        assert_eq!(cluster(&segments, &settings, 7), clusters);
    }

    #[test]
    fn stops_at_k_max_when_the_error_cannot_be_met() {
        let segments: Vec<Primitive> =
            (0..60).map(|i| ramp(Axis::Y, i as f64 * 0.05, 0.0)).collect();
        let settings = KMeansSettings { k_max: 8, ..KMeansSettings::default() };
        let clusters = cluster(&segments, &settings, 1);
        assert_eq!(clusters.centres.len(), 8);
        assert!(clusters.error > 0.01);
        let few = &segments[..3];
        assert_eq!(cluster(few, &settings, 1).centres.len(), 3);
    }
}
