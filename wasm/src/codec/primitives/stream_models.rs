//! The entropy coder's adaptive state for a whole primitives stream. Segments are short
//! (≈ 17–22 frames at 120 fps) and decode in order, so instead of every segment learning its
//! statistics from scratch, encoder and decoder carry these models from one segment to the
//! next; each segment is still one range-coder payload of its own.
//!
//! Per segment, in order: for every rotating joint its base kind (conditioned on the kind the
//! joint had last segment), the primitive index for the primitive kinds (a per-joint tree, so
//! a joint's favourite primitives get cheap), the constant's three components for a constant
//! base, the residual code (0 = none, shift + 1; conditioned on the joint's last code); then
//! the coefficients of every joint's residual in joint order ([`BandModel`]); then per
//! translation block and channel the step exponent as a difference from the channel's
//! previous one; then the translation coefficients.

use super::band_model::BandModel;
use super::base::{Base, KINDS};
use super::residual::MAX_SHIFT;
use crate::entropy::binary::{BinaryDecoder, BinaryEncoder};
use crate::entropy::symbols::{IndexModel, SymbolModel};
use crate::entropy::CoefficientModel;
use crate::error::{Error, Result};

/// Residual codes: 0 (none) and shift + 1 for shifts 0..=MAX_SHIFT.
const RESIDUAL_CODES: usize = MAX_SHIFT as usize + 2;
/// Conditioning states of the residual code: the joint's last code, the largest ones merged.
const RESIDUAL_STATES: usize = 10;

#[derive(Clone)]
pub struct StreamModels {
    kinds: SymbolModel,
    last_kinds: Vec<usize>,
    indices: Vec<IndexModel>,
    residual_codes: SymbolModel,
    last_codes: Vec<usize>,
    constants: CoefficientModel,
    pub residuals: BandModel,
    exponents: CoefficientModel,
    last_exponents: Vec<i32>,
    pub translation: CoefficientModel,
}

impl StreamModels {
    /// Fresh models for joints with `primitive_counts[j]` primitives each and
    /// `translation_channels` translation channels.
    pub fn new(primitive_counts: &[usize], translation_channels: usize) -> Self {
        let joints = primitive_counts.len();
        StreamModels {
            kinds: SymbolModel::new(KINDS, KINDS),
            last_kinds: vec![Base::Constant([0; 3]).kind(); joints],
            indices: primitive_counts.iter().map(|&k| IndexModel::new(k)).collect(),
            residual_codes: SymbolModel::new(RESIDUAL_CODES, RESIDUAL_STATES),
            last_codes: vec![0; joints],
            constants: CoefficientModel::new(),
            residuals: BandModel::new(),
            exponents: CoefficientModel::new(),
            last_exponents: vec![0; translation_channels],
            translation: CoefficientModel::new(),
        }
    }

    /// Writes joint `j`'s base and residual code (`None` = no residual, else its shift).
    pub fn encode_joint(
        &mut self,
        encoder: &mut BinaryEncoder,
        j: usize,
        base: &Base,
        shift: Option<u32>,
    ) {
        self.kinds.encode(encoder, self.last_kinds[j], base.kind());
        self.last_kinds[j] = base.kind();
        match base {
            Base::Anchored(k) | Base::Primitive(k) => self.indices[j].encode(encoder, *k),
            Base::Constant(components) => self.constants.encode(encoder, components),
            Base::Hold | Base::Continue => {}
        }
        let code = shift.map_or(0, |s| s as usize + 1);
        self.residual_codes.encode(encoder, self.last_codes[j], code);
        self.last_codes[j] = code;
    }

    /// Reads what [`Self::encode_joint`] wrote; `has_tail` says whether the kinds built from
    /// the previous segment are possible (not for a stream's first segment).
    pub fn decode_joint(
        &mut self,
        decoder: &mut BinaryDecoder,
        j: usize,
        has_tail: bool,
        name: &str,
    ) -> Result<(Base, Option<u32>)> {
        let kind = self.kinds.decode(decoder, self.last_kinds[j]);
        self.last_kinds[j] = kind;
        if Base::needs_tail(kind) && !has_tail {
            return Err(Error::Corrupt {
                what: format!("joint `{name}`: base kind {kind} needs a previous segment"),
            });
        }
        let what = || format!("joint `{name}` primitive");
        let base = match kind {
            0 => Base::Hold,
            1 => Base::Continue,
            2 => Base::Anchored(self.indices[j].decode(decoder, &what())?),
            3 => Base::Primitive(self.indices[j].decode(decoder, &what())?),
            _ => {
                let c = self.constants.decode(decoder, 3)?;
                Base::Constant([c[0], c[1], c[2]])
            }
        };
        let code = self.residual_codes.decode(decoder, self.last_codes[j]);
        self.last_codes[j] = code;
        Ok((base, code.checked_sub(1).map(|s| s as u32)))
    }

    /// Writes translation channel `c`'s step exponent for its next block.
    pub fn encode_exponent(&mut self, encoder: &mut BinaryEncoder, c: usize, exponent: i32) {
        self.exponents.encode(encoder, &[exponent.wrapping_sub(self.last_exponents[c])]);
        self.last_exponents[c] = exponent;
    }

    /// Reads translation channel `c`'s next exponent; beyond ±`limit` is corrupt.
    pub fn decode_exponent(
        &mut self,
        decoder: &mut BinaryDecoder,
        c: usize,
        limit: i32,
    ) -> Result<i32> {
        let delta = self.exponents.decode(decoder, 1)?[0];
        let exponent =
            self.last_exponents[c].checked_add(delta).filter(|e| e.abs() <= limit).ok_or_else(
                || Error::Corrupt { what: "translation step exponent out of range".into() },
            )?;
        self.last_exponents[c] = exponent;
        Ok(exponent)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn side_information_round_trips_across_segments() {
        let joints = [
            (Base::Constant([3, -7, 1024]), Some(4)),
            (Base::Primitive(21), None),
            (Base::Hold, Some(0)),
            (Base::Anchored(2), Some(20)),
            (Base::Continue, None),
        ];
        let mut encoder_models = StreamModels::new(&[0, 22, 5, 3, 1], 3);
        let mut decoder_models = encoder_models.clone();
        for segment in 0..3 {
            let mut encoder = BinaryEncoder::new();
            for (j, (base, shift)) in joints.iter().enumerate() {
                encoder_models.encode_joint(&mut encoder, j, base, *shift);
            }
            for c in 0..3 {
                encoder_models.encode_exponent(&mut encoder, c, -100 + 7 * segment + c as i32);
            }
            let bytes = encoder.finish();
            let mut decoder = BinaryDecoder::new(&bytes);
            for (j, expected) in joints.iter().enumerate() {
                let got = decoder_models.decode_joint(&mut decoder, j, true, "j").unwrap();
                assert_eq!(&got, expected);
            }
            for c in 0..3 {
                let e = decoder_models.decode_exponent(&mut decoder, c, 4000).unwrap();
                assert_eq!(e, -100 + 7 * segment + c as i32);
            }
        }
    }

    #[test]
    fn kinds_that_need_a_previous_segment_are_corrupt_in_the_first() {
        let mut models = StreamModels::new(&[4], 0);
        let mut encoder = BinaryEncoder::new();
        models.clone().encode_joint(&mut encoder, 0, &Base::Hold, None);
        let bytes = encoder.finish();
        let result = models.decode_joint(&mut BinaryDecoder::new(&bytes), 0, false, "lfemur");
        assert!(matches!(result, Err(Error::Corrupt { .. })));
    }
}
