//! SLERP resampling of a segment to another number of frames (thesis §5.3.2: every segment is
//! normalised to 16 frames so it can be compared with the primitives, and a primitive is
//! stretched back to the segment's length on decoding).

use super::slerp::slerp;
use crate::model::Quat;

/// Frames of a normalised segment and of every primitive.
pub const NORMALISED_FRAMES: usize = 16;

/// `segment` resampled to `frames` samples with the first and last frames kept: sample `k`
/// sits at position k·(n−1)/(frames−1) of the input and is SLERPed between its neighbours.
pub fn resample(segment: &[Quat], frames: usize) -> Vec<Quat> {
    let n = segment.len();
    if n == 0 {
        return vec![Quat::IDENTITY; frames];
    }
    if n == 1 || frames == 1 {
        return vec![segment[0]; frames];
    }
    (0..frames)
        .map(|k| {
            let position = k as f64 * (n - 1) as f64 / (frames - 1) as f64;
            let i = (position.floor() as usize).min(n - 2);
            slerp(segment[i], segment[i + 1], position - i as f64)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::primitives::slerp::distance;
    use crate::model::Axis;

    #[test]
    fn a_uniform_spin_survives_resampling_both_ways() {
        let spin = |n: usize| -> Vec<Quat> {
            (0..n).map(|t| Quat::from_axis(Axis::Z, 1.2 * t as f64 / (n - 1) as f64)).collect()
        };
        for n in [15, 16, 23, 64] {
            let normal = resample(&spin(n), NORMALISED_FRAMES);
            assert_eq!(normal.len(), NORMALISED_FRAMES);
            assert!(normal.iter().zip(spin(16)).all(|(a, b)| distance(*a, b) < 1e-12));
            let back = resample(&normal, n);
            assert!(back.iter().zip(spin(n)).all(|(a, b)| distance(*a, b) < 1e-12));
        }
        assert_eq!(resample(&[Quat::IDENTITY], 3), vec![Quat::IDENTITY; 3]);
    }
}
