//! The adaptive model of the residuals' wavelet coefficients (the thesis run-length codes
//! them; this is ours). Each coefficient is coded on its own, with contexts that follow where
//! a residual's coefficients are zero:
//! - its wavelet level (approximation, then detail levels coarse to fine);
//! - whether the coefficient before it in the same level is zero;
//! - whether its parent, one detail level coarser, is zero;
//! - the residual's quantiser shift (a finer step gives larger values).
//!
//! Beyond that, a band that is all zeros is one flag per band: these are the off-axis bands
//! of most 1- and 2-DOF joints. Magnitudes use an adaptive Exp-Golomb code per level, shift
//! and predecessor magnitude, and signs are sent raw.
//!
//! Measured on the 13 shared AMC clips the database was not trained on, at Et = 0.01: the
//! coefficients take 12.2 % fewer bytes than with the run-length model
//! ([`crate::entropy::CoefficientModel`], kept across segments, position-major).

use super::residual::{Residual, LEVELS};
use crate::entropy::binary::{BinaryDecoder, BinaryEncoder, Context};
use crate::entropy::coefficients::ExpGolomb;
use crate::error::{Error, Result};
use crate::transform::wavelet::level_lengths;

/// Level classes: the approximation and up to [`LEVELS`] detail levels.
const LEVEL_CLASSES: usize = LEVELS + 1;
/// Shifts 0, 1, 2 and 3 or more.
const SHIFT_CLASSES: usize = 4;
/// A neighbour is zero, nonzero, or absent (first of its level; no parent).
const NEIGHBOUR_STATES: usize = 3;
/// Predecessor magnitudes 0, 1 and 2 or more.
const MAGNITUDE_STATES: usize = 3;

#[derive(Clone)]
pub struct BandModel {
    empty: [Context; 3],
    significance: Vec<Context>,
    magnitudes: Vec<ExpGolomb>,
}

impl Default for BandModel {
    fn default() -> Self {
        Self::new()
    }
}

/// Where a coefficient sits in the Mallat layout of an n-frame band (see
/// [`crate::transform::wavelet`]).
#[derive(Clone, Copy)]
struct Position {
    level: usize,
    /// The coefficient before it in its level, if any.
    previous: Option<usize>,
    /// The coefficient one detail level coarser at half its offset, for all but the
    /// approximation and the coarsest detail level.
    parent: Option<usize>,
}

/// Every position of an n-frame band after a [`LEVELS`]-level transform.
fn positions(n: usize) -> Vec<Position> {
    let lengths = level_lengths(n, LEVELS);
    // Level ranges coarse to fine: the approximation, then each detail band.
    let approximation = 0..lengths.last().map_or(n, |l| l.div_ceil(2));
    let details = lengths.iter().rev().map(|&l| l.div_ceil(2)..l);
    let ranges: Vec<std::ops::Range<usize>> =
        std::iter::once(approximation).chain(details).collect();
    let mut out = Vec::with_capacity(n);
    for (level, range) in ranges.iter().enumerate() {
        for p in range.clone() {
            let previous = (p > range.start).then(|| p - 1);
            let parent = (level >= 2).then(|| {
                let coarser = &ranges[level - 1];
                (coarser.start + (p - range.start) / 2).min(coarser.end - 1)
            });
            out.push(Position { level, previous, parent });
        }
    }
    out
}

fn state(band: &[i32], at: Option<usize>) -> usize {
    at.map_or(2, |i| usize::from(band[i] != 0))
}

impl BandModel {
    pub fn new() -> Self {
        BandModel {
            empty: [Context::new(); 3],
            significance: vec![
                Context::new();
                LEVEL_CLASSES * NEIGHBOUR_STATES * NEIGHBOUR_STATES * SHIFT_CLASSES
            ],
            magnitudes: vec![ExpGolomb::new(); LEVEL_CLASSES * SHIFT_CLASSES * MAGNITUDE_STATES],
        }
    }

    fn significance_index(shift: u32, band: &[i32], at: &Position) -> usize {
        let neighbours = state(band, at.previous) * NEIGHBOUR_STATES + state(band, at.parent);
        (at.level * NEIGHBOUR_STATES * NEIGHBOUR_STATES + neighbours) * SHIFT_CLASSES
            + shift_class(shift)
    }

    fn magnitude_index(shift: u32, band: &[i32], at: &Position) -> usize {
        let previous = at.previous.map_or(0, |i| band[i].unsigned_abs().min(2) as usize);
        (at.level * SHIFT_CLASSES + shift_class(shift)) * MAGNITUDE_STATES + previous
    }

    /// Writes the 3 × `n` coefficients of `residual` (x, y, z bands of an n-frame segment).
    pub fn encode(&mut self, encoder: &mut BinaryEncoder, residual: &Residual, n: usize) {
        let positions = positions(n);
        for (c, band) in residual.coefficients.chunks_exact(n.max(1)).take(3).enumerate() {
            let empty = band.iter().all(|&v| v == 0);
            encoder.encode_bit(&mut self.empty[c], empty);
            if empty {
                continue;
            }
            for (p, at) in positions.iter().enumerate() {
                let value = band[p];
                let ctx =
                    &mut self.significance[Self::significance_index(residual.shift, band, at)];
                encoder.encode_bit(ctx, value != 0);
                if value != 0 {
                    encoder.encode_raw_bits(u32::from(value < 0), 1);
                    let model =
                        &mut self.magnitudes[Self::magnitude_index(residual.shift, band, at)];
                    model.encode(encoder, u64::from(value.unsigned_abs()) - 1);
                }
            }
        }
    }

    /// Reads a residual [`Self::encode`] wrote for a segment of `n` frames with `shift`.
    /// Magnitudes beyond `i32` are [`Error::Corrupt`]; the caller checks truncation.
    pub fn decode(
        &mut self,
        decoder: &mut BinaryDecoder,
        shift: u32,
        n: usize,
    ) -> Result<Residual> {
        let positions = positions(n);
        let mut coefficients = vec![0i32; 3 * n];
        for (c, band) in coefficients.chunks_exact_mut(n.max(1)).take(3).enumerate() {
            if decoder.decode_bit(&mut self.empty[c]) {
                continue;
            }
            for (p, at) in positions.iter().enumerate() {
                let ctx = &mut self.significance[Self::significance_index(shift, band, at)];
                if !decoder.decode_bit(ctx) {
                    continue;
                }
                let negative = decoder.decode_raw_bits(1) == 1;
                let model = &mut self.magnitudes[Self::magnitude_index(shift, band, at)];
                let magnitude =
                    model.decode(decoder)?.checked_add(1).and_then(|m| i32::try_from(m).ok());
                let magnitude = magnitude.ok_or_else(|| Error::Corrupt {
                    what: "primitives residual coefficient beyond 32 bits".into(),
                })?;
                band[p] = if negative { -magnitude } else { magnitude };
            }
        }
        Ok(Residual { shift, coefficients })
    }
}

fn shift_class(shift: u32) -> usize {
    (shift as usize).min(SHIFT_CLASSES - 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_follow_the_mallat_layout() {
        // 32 frames, 4 levels: approximation 0..2, details 2..4, 4..8, 8..16, 16..32.
        let at = positions(32);
        let levels: Vec<usize> = at.iter().map(|p| p.level).collect();
        assert_eq!(&levels[..5], &[0, 0, 1, 1, 2]);
        assert_eq!((levels[15], levels[16], levels[31]), (3, 4, 4));
        assert_eq!((at[0].previous, at[1].previous, at[2].previous), (None, Some(0), None));
        assert_eq!((at[3].parent, at[4].parent, at[7].parent), (None, Some(2), Some(3)));
        assert_eq!(at[31].parent, Some(15));
        for n in [1, 2, 15, 17, 64] {
            assert_eq!(positions(n).len(), n);
        }
    }

    #[test]
    fn residuals_round_trip_across_segments_and_damage_is_an_error_or_other_values() {
        let residuals = [
            (
                5,
                Residual {
                    shift: 2,
                    coefficients: [vec![40, -3, 0, 1, 0], vec![0; 5], vec![0, 0, 0, 0, -511]]
                        .concat(),
                },
            ),
            (3, Residual { shift: 0, coefficients: vec![0; 9] }),
            (17, Residual { shift: 9, coefficients: (0..51).map(|i| (i * 37 % 11) - 5).collect() }),
        ];
        let mut writer = BandModel::new();
        let mut reader = writer.clone();
        for (n, residual) in &residuals {
            let mut encoder = BinaryEncoder::new();
            writer.encode(&mut encoder, residual, *n);
            let bytes = encoder.finish();
            let mut decoder = BinaryDecoder::new(&bytes);
            assert_eq!(&reader.decode(&mut decoder, residual.shift, *n).unwrap(), residual);
        }
        let mut encoder = BinaryEncoder::new();
        BandModel::new().encode(
            &mut encoder,
            &Residual { shift: 1, coefficients: vec![i32::MAX; 3] },
            1,
        );
        let mut bytes = encoder.finish();
        for b in bytes.iter_mut() {
            *b ^= 0xA5;
        }
        // Damaged bytes decode to other values or a typed error, never a panic.
        let _ = BandModel::new().decode(&mut BinaryDecoder::new(&bytes), 1, 1);
    }
}
