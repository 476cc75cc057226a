//! Run-length coding of zero runs.
//!
//! Quantised wavelet coefficients are mostly zero once the small ones are dropped (about 95 %
//! in the chapter-3 codec), and the zeros cluster in the fine bands. Replacing them by run
//! lengths turns a long sequence into a few (run, value) tokens that an entropy coder then
//! models; [`crate::entropy::coefficients`] codes exactly these tokens.

/// `zeros` zero values followed by `value`. Only the last run of a sequence may have
/// `value == 0`, meaning "trailing zeros, no value follows".
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Run {
    pub zeros: u64,
    pub value: i32,
}

/// Splits `values` into runs; concatenating them (`expand` in the tests) gives `values` back.
pub fn zero_runs(values: &[i32]) -> Vec<Run> {
    let mut runs = Vec::new();
    let mut zeros = 0u64;
    for &value in values {
        if value != 0 {
            runs.push(Run { zeros, value });
            zeros = 0;
        } else {
            zeros += 1;
        }
    }
    if zeros > 0 {
        runs.push(Run { zeros, value: 0 });
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::error::{Error, Result};
    use proptest::prelude::*;

    /// Rebuilds the sequence from `runs`, which must describe exactly `count` values
    /// ([`Error::Corrupt`] otherwise, checked before allocating more than `count`).
    pub fn expand(runs: &[Run], count: usize) -> Result<Vec<i32>> {
        let mut values = Vec::with_capacity(count);
        for run in runs {
            let left = (count - values.len()) as u64;
            if run.zeros.saturating_add(u64::from(run.value != 0)) > left {
                return Err(Error::Corrupt {
                    what: format!("zero runs describe more than {count} values"),
                });
            }
            // Fits: `run.zeros ≤ left ≤ count`.
            values.resize(values.len() + run.zeros as usize, 0);
            if run.value != 0 {
                values.push(run.value);
            }
        }
        if values.len() != count {
            return Err(Error::Corrupt {
                what: format!("zero runs describe {} values, expected {count}", values.len()),
            });
        }
        Ok(values)
    }

    #[test]
    fn runs_of_a_typical_band_layout() {
        let values = [12, -3, 0, 0, 1, 0, 0, 0, 0];
        let runs = zero_runs(&values);
        assert_eq!(
            runs,
            vec![
                Run { zeros: 0, value: 12 },
                Run { zeros: 0, value: -3 },
                Run { zeros: 2, value: 1 },
                Run { zeros: 4, value: 0 }
            ]
        );
        assert_eq!(expand(&runs, 9).unwrap(), values);
        assert!(expand(&runs, 8).is_err());
        assert!(expand(&runs, 10).is_err());
        assert!(zero_runs(&[]).is_empty());
    }

    proptest! {
        #[test]
        fn round_trip(values in proptest::collection::vec(prop_oneof![Just(0), any::<i32>()], 0..300)) {
            prop_assert_eq!(expand(&zero_runs(&values), values.len()).unwrap(), values);
        }
    }
}
