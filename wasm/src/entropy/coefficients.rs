//! The codec-facing coder for quantised wavelet coefficients: zero runs ([`super::rle`]) and
//! nonzero values binarised as Exp-Golomb codes whose bits go through the adaptive
//! [`BinaryEncoder`] with contexts chosen by the previous value's magnitude.
//!
//! Binarisation of each [`Run`]: the zero count `z` as Exp-Golomb (`k` = bit length of
//! `z + 1` minus one: `k` ones and a zero, then the low `k` bits of `z + 1`), then — unless the
//! run reaches the end of the sequence — the value as a sign bit (raw: wavelet signs are
//! unpredictable) and `|v| − 1` as Exp-Golomb. Prefix and suffix bits have their own
//! contexts per bit position, and each group of contexts is selected by the magnitude class
//! of the previous nonzero value: large coarse-band values come in clusters with short runs,
//! small fine-band values are separated by long runs. The decoder knows `count`, so the
//! trailing run needs no end marker.

use super::binary::{BinaryDecoder, BinaryEncoder, Context, FLUSH_BYTES};
use super::rle::zero_runs;
use crate::error::{Error, Result};

/// Upper bound on `count` in [`decode_coefficients`] (a codec passes frames × channels of
/// one segment, far below this); refused with [`Error::Limit`] before allocating.
pub const MAX_COEFFICIENTS: usize = 1 << 26;

/// Magnitude classes of the previous value that select a context group (0 = none yet).
const CLASSES: usize = 5;
/// Exp-Golomb exponents of a `u64` run length stay below 64; one context per prefix position.
const EXPONENTS: usize = 64;
/// Leading suffix bits with their own context per exponent; lower bits are close to uniform
/// and go raw.
const MODELLED_SUFFIX_BITS: usize = 2;

/// Encodes any `i32` sequence (extremes included); decode with the same `count`.
pub fn encode_coefficients(values: &[i32]) -> Vec<u8> {
    let mut encoder = BinaryEncoder::new();
    CoefficientModel::new().encode(&mut encoder, values);
    encoder.finish()
}

/// Decodes `count` values written by [`encode_coefficients`]. Runs past `count` or values
/// beyond `i32` are [`Error::Corrupt`]; needing more bytes than the input holds is
/// [`Error::Truncated`]. A damaged stream can still decode to wrong values of the right
/// count — the container's CRC is what detects that.
pub fn decode_coefficients(bytes: &[u8], count: usize) -> Result<Vec<i32>> {
    let mut decoder = BinaryDecoder::new(bytes);
    let values = CoefficientModel::new().decode(&mut decoder, count)?;
    check_complete(&decoder, bytes.len(), "coefficients")?;
    Ok(values)
}

/// [`decode_coefficients`] without building the sequence: `place(position, value)` is
/// called for each nonzero value, in order (for a decoder that scatters values straight into
/// its own layout, where most are zero). Same errors.
pub fn decode_nonzero_coefficients(
    bytes: &[u8],
    count: usize,
    place: impl FnMut(usize, i32),
) -> Result<()> {
    let mut decoder = BinaryDecoder::new(bytes);
    CoefficientModel::new().decode_nonzero(&mut decoder, count, place)?;
    check_complete(&decoder, bytes.len(), "coefficients")
}

/// [`Error::Truncated`] when `decoder` had to invent more bytes than the encoder's flush
/// drops: the `input_len`-byte input ended before what was decoded from it.
pub fn check_complete(decoder: &BinaryDecoder, input_len: usize, what: &str) -> Result<()> {
    if decoder.overrun() > FLUSH_BYTES {
        return Err(Error::Truncated {
            what: what.into(),
            needed: (input_len + decoder.overrun() - FLUSH_BYTES) as u64,
            available: input_len as u64,
        });
    }
    Ok(())
}

/// The adaptive state of one kind of coefficient sequence. [`encode_coefficients`] starts a
/// fresh one per call; a codec whose segments decode in order can instead keep one per kind
/// of value across segments (and share one range coder among several), so short segments
/// do not each pay for learning the statistics again.
#[derive(Clone)]
pub struct CoefficientModel {
    model: Model,
}

impl Default for CoefficientModel {
    fn default() -> Self {
        Self::new()
    }
}

impl CoefficientModel {
    pub fn new() -> Self {
        Self { model: Model::new() }
    }

    /// Appends `values` to `encoder`'s output.
    pub fn encode(&mut self, encoder: &mut BinaryEncoder, values: &[i32]) {
        let model = &mut self.model;
        let mut remaining = values.len() as u64;
        for run in zero_runs(values) {
            model.runs[model.class].encode(encoder, run.zeros);
            remaining -= run.zeros;
            if remaining == 0 {
                break;
            }
            encoder.encode_raw_bits(u32::from(run.value < 0), 1);
            model.magnitudes[model.class].encode(encoder, u64::from(run.value.unsigned_abs()) - 1);
            model.class = class_of(run.value.unsigned_abs());
            remaining -= 1;
        }
    }

    /// Reads `count` values [`Self::encode`] wrote with the same model state. Runs past
    /// `count` or values beyond `i32` are [`Error::Corrupt`]; the caller checks truncation
    /// with [`check_complete`] once it has read everything.
    pub fn decode(&mut self, decoder: &mut BinaryDecoder, count: usize) -> Result<Vec<i32>> {
        Error::check_limit("coefficient count", count as u64, MAX_COEFFICIENTS as u64)?;
        let mut values = vec![0; count];
        self.decode_nonzero(decoder, count, |i, v| values[i] = v)?;
        Ok(values)
    }

    /// [`Self::decode`], handing each nonzero value to `place(position, value)` in order
    /// instead of building the sequence.
    pub fn decode_nonzero(
        &mut self,
        decoder: &mut BinaryDecoder,
        count: usize,
        mut place: impl FnMut(usize, i32),
    ) -> Result<()> {
        Error::check_limit("coefficient count", count as u64, MAX_COEFFICIENTS as u64)?;
        let model = &mut self.model;
        let mut position = 0u64;
        let count = count as u64;
        while position < count {
            let zeros = model.runs[model.class].decode(decoder)?;
            let remaining = count - position;
            if zeros > remaining {
                return Err(Error::Corrupt {
                    what: format!(
                        "coefficients: zero run of {zeros} exceeds the {remaining} values left"
                    ),
                });
            }
            position += zeros;
            if position == count {
                break;
            }
            let negative = decoder.decode_raw_bits(1) == 1;
            let magnitude = model.magnitudes[model.class].decode(decoder)? + 1;
            let value = signed(magnitude, negative).ok_or_else(|| Error::Corrupt {
                what: format!("coefficients: magnitude {magnitude} does not fit i32"),
            })?;
            // Fits: `position < count ≤ MAX_COEFFICIENTS`.
            place(position as usize, value);
            model.class = class_of(magnitude as u32);
            position += 1;
        }
        Ok(())
    }
}

/// All adaptive state; encoder and decoder evolve identical copies.
#[derive(Clone)]
struct Model {
    runs: [ExpGolomb; CLASSES],
    magnitudes: [ExpGolomb; CLASSES],
    class: usize,
}

impl Model {
    fn new() -> Self {
        Self {
            runs: [ExpGolomb::new(); CLASSES],
            magnitudes: [ExpGolomb::new(); CLASSES],
            class: 0,
        }
    }
}

fn class_of(magnitude: u32) -> usize {
    match magnitude {
        0 => 0,
        1 => 1,
        2..=3 => 2,
        4..=15 => 3,
        _ => 4,
    }
}

fn signed(magnitude: u64, negative: bool) -> Option<i32> {
    if negative {
        i32::try_from(-i64::try_from(magnitude).ok()?).ok()
    } else {
        i32::try_from(magnitude).ok()
    }
}

/// Adaptive Exp-Golomb code of a `u64 < 2^63` (see the module docs).
#[derive(Clone, Copy)]
pub(crate) struct ExpGolomb {
    prefix: [Context; EXPONENTS],
    suffix: [[Context; MODELLED_SUFFIX_BITS]; EXPONENTS],
}

impl ExpGolomb {
    pub(crate) fn new() -> Self {
        Self {
            prefix: [Context::new(); EXPONENTS],
            suffix: [[Context::new(); MODELLED_SUFFIX_BITS]; EXPONENTS],
        }
    }

    pub(crate) fn encode(&mut self, encoder: &mut BinaryEncoder, value: u64) {
        let shifted = value.saturating_add(1);
        let exponent = (63 - shifted.leading_zeros()) as usize;
        for ctx in self.prefix.iter_mut().take(exponent) {
            encoder.encode_bit(ctx, true);
        }
        if let Some(stop) = self.prefix.get_mut(exponent) {
            encoder.encode_bit(stop, false);
        }
        let modelled = exponent.min(MODELLED_SUFFIX_BITS);
        if let Some(contexts) = self.suffix.get_mut(exponent) {
            for (position, ctx) in contexts.iter_mut().take(modelled).enumerate() {
                encoder.encode_bit(ctx, (shifted >> (exponent - 1 - position)) & 1 == 1);
            }
        }
        let mut raw_bits = exponent - modelled;
        while raw_bits > 0 {
            let chunk = raw_bits.min(32);
            raw_bits -= chunk;
            encoder.encode_raw_bits((shifted >> raw_bits) as u32, chunk as u32);
        }
    }

    pub(crate) fn decode(&mut self, decoder: &mut BinaryDecoder) -> Result<u64> {
        let mut exponent = 0;
        while self.prefix.get_mut(exponent).is_some_and(|ctx| decoder.decode_bit(ctx)) {
            exponent += 1;
        }
        if exponent >= EXPONENTS {
            return Err(Error::Corrupt {
                what: "coefficients: Exp-Golomb prefix longer than 63 bits".into(),
            });
        }
        let modelled = exponent.min(MODELLED_SUFFIX_BITS);
        let mut shifted = 1u64;
        if let Some(contexts) = self.suffix.get_mut(exponent) {
            for ctx in contexts.iter_mut().take(modelled) {
                shifted = (shifted << 1) | u64::from(decoder.decode_bit(ctx));
            }
        }
        let mut raw_bits = exponent - modelled;
        while raw_bits > 0 {
            let chunk = raw_bits.min(32);
            raw_bits -= chunk;
            shifted = (shifted << chunk) | u64::from(decoder.decode_raw_bits(chunk as u32));
        }
        Ok(shifted - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn round_trip(values: &[i32]) -> usize {
        let bytes = encode_coefficients(values);
        assert_eq!(decode_coefficients(&bytes, values.len()).unwrap(), values);
        bytes.len()
    }

    #[test]
    fn extremes_and_edge_shapes() {
        assert_eq!(round_trip(&[]), 0);
        round_trip(&[0]);
        round_trip(&[0; 1000]);
        round_trip(&[i32::MIN, i32::MAX, 0, -1, 1, i32::MIN]);
        round_trip(&[7; 300]);
    }

    #[test]
    fn sparse_decaying_coefficients_are_cheap() {
        // 256 coefficients, 13 nonzero, large ones first: a kept-top-5 % channel window.
        let mut values = vec![0; 256];
        for (i, v) in
            [200, -150, 90, 40, -33, 20, 0, 11, -9, 0, 5, 0, 0, 3, -2, 1].iter().enumerate()
        {
            values[i * 2] = *v;
        }
        assert!(round_trip(&values) < 24, "{} bytes", encode_coefficients(&values).len());
    }

    #[test]
    fn bad_streams_give_typed_errors() {
        assert!(matches!(decode_coefficients(&[], MAX_COEFFICIENTS + 1), Err(Error::Limit { .. })));
        // All-ones input decodes ever-longer prefixes.
        assert!(decode_coefficients(&[0xff; 64], 100).is_err());
        let bytes = encode_coefficients(&(1..200).collect::<Vec<_>>());
        assert!(matches!(
            decode_coefficients(&bytes[..bytes.len() / 2], 199),
            Err(Error::Truncated { .. }) | Err(Error::Corrupt { .. })
        ));
    }

    proptest! {
        #[test]
        fn arbitrary_sequences_round_trip(values in proptest::collection::vec(
            prop_oneof![4 => Just(0), 2 => -3i32..=3, 1 => any::<i32>()], 0..500)) {
            round_trip(&values);
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..100), count in 0usize..2000) {
            let _ = decode_coefficients(&bytes, count);
        }
    }
}
