//! Crowd bandwidth sharing (thesis § 6.5, eqs. 6.4–6.5): character k gets
//! B_k = I_k · B / Σ I of the scene's motion budget B, with I_k = d_0 / d_k, d_0 the distance
//! of the character closest to the camera — so the front character's share is the largest
//! and a character twice as far gets half as much.
//!
//! An error-bounded codec shares the scene the other way round ([`crowd_bounds`]): character k
//! may be off by b_k = b_0 / I_k, so every character's error covers the same angle at the
//! camera (the nearest exactly b_0) — a rate-free level of detail.
//!
//! Other importance terms (activity, occlusion, screen size; the thesis names them but did
//! not study them) multiply I_k through [`Character::extra_importance`].

use crate::error::{Error, Result};

/// One character of the scene.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Character {
    /// Distance to the camera, in any unit shared by all characters (> 0).
    pub distance: f64,
    /// Product of further importance terms (1 = none), ≥ 0.
    pub extra_importance: f64,
}

impl Character {
    pub fn at(distance: f64) -> Character {
        Character { distance, extra_importance: 1.0 }
    }
}

/// Each character's importance I_k (eq. 6.5 times its extra terms), checked.
fn importances(characters: &[Character]) -> Result<Vec<f64>> {
    for (k, c) in characters.iter().enumerate() {
        if !(c.distance.is_finite() && c.distance > 0.0) {
            return Err(Error::parameter(
                "distance",
                format!("character {k}: distance must be finite and positive, got {}", c.distance),
            ));
        }
        if !(c.extra_importance.is_finite() && c.extra_importance >= 0.0) {
            return Err(Error::parameter(
                "importance",
                format!("character {k}: importance must be finite and ≥ 0"),
            ));
        }
    }
    let nearest = characters.iter().map(|c| c.distance).fold(f64::INFINITY, f64::min);
    Ok(characters.iter().map(|c| nearest / c.distance * c.extra_importance).collect())
}

/// Each character's share of `total` (any rate unit, e.g. kbit/s), in input order.
pub fn crowd_budgets(characters: &[Character], total: f64) -> Result<Vec<f64>> {
    if !(total.is_finite() && total >= 0.0) {
        return Err(Error::parameter("total", format!("must be finite and ≥ 0, got {total}")));
    }
    let importance = importances(characters)?;
    let sum: f64 = importance.iter().sum();
    Ok(importance.iter().map(|i| if sum > 0.0 { i * total / sum } else { 0.0 }).collect())
}

/// Each character's error bound when a character of importance 1 (the nearest, without extra
/// terms) gets `nearest_bound`:
/// `nearest_bound / I_k`, in input order; infinite for a character of importance 0.
pub fn crowd_bounds(characters: &[Character], nearest_bound: f64) -> Result<Vec<f64>> {
    if !(nearest_bound.is_finite() && nearest_bound > 0.0) {
        return Err(Error::parameter(
            "bound",
            format!("must be finite and positive, got {nearest_bound}"),
        ));
    }
    Ok(importances(characters)?.iter().map(|i| nearest_bound / i).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shares_follow_eqs_6_4_and_6_5() {
        // I = 1, 1/2, 1/4 → Σ 1.75; B = 70 → 40, 20, 10.
        let b = crowd_budgets(&[Character::at(2.0), Character::at(4.0), Character::at(8.0)], 70.0)
            .unwrap();
        for (got, want) in b.iter().zip([40.0, 20.0, 10.0]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        let with_extra = crowd_budgets(
            &[Character::at(1.0), Character { distance: 1.0, extra_importance: 3.0 }],
            8.0,
        )
        .unwrap();
        assert_eq!(with_extra, vec![2.0, 6.0]);
        assert_eq!(crowd_budgets(&[], 10.0).unwrap(), Vec::<f64>::new());
        assert!(crowd_budgets(&[Character::at(0.0)], 1.0).is_err());
        assert!(crowd_budgets(&[Character::at(1.0)], f64::NAN).is_err());
    }

    #[test]
    fn bounds_grow_with_distance_so_the_error_covers_one_angle() {
        let b = crowd_bounds(&[Character::at(4.0), Character::at(2.0), Character::at(6.0)], 0.5)
            .unwrap();
        for (got, want) in b.iter().zip([1.0, 0.5, 1.5]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        let unimportant = Character { distance: 2.0, extra_importance: 0.0 };
        assert_eq!(
            crowd_bounds(&[Character::at(2.0), unimportant], 1.0).unwrap()[1],
            f64::INFINITY
        );
        assert!(crowd_bounds(&[Character::at(1.0)], 0.0).is_err());
        assert!(crowd_bounds(&[Character::at(-1.0)], 1.0).is_err());
    }
}
