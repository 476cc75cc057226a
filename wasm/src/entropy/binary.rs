//! An adaptive binary range coder (the LZMA design): each binary decision is coded with a
//! [`Context`], an 11-bit probability that moves towards every bit it sees, so a caller gets
//! context modelling by choosing which `Context` codes which decision. Used by
//! [`crate::entropy::coefficients`] and meant for the SPIHT codec's significance,
//! sign and refinement bits.
//!
//! Output is compact: the leading byte LZMA always writes as zero is not emitted, the final
//! interval is closed with the value that has the most trailing zero bits, and up to
//! [`FLUSH_BYTES`] trailing zero bytes are dropped. The decoder reads missing bytes as zero,
//! which restores them.
//!
//! Past the end of its input the decoder keeps returning bits (decoded from zero bytes); it
//! never panics and every call does a bounded amount of work, so a loop over a known symbol
//! count always ends. [`BinaryDecoder::overrun`] tells how many bytes were invented; more
//! than [`FLUSH_BYTES`] means the input was truncated.

const PROBABILITY_BITS: u32 = 11;
const PROBABILITY_ONE: u32 = 1 << PROBABILITY_BITS;
/// How fast a context adapts: it moves 1/2^ADAPT_SHIFT of the way towards each new bit
/// (3 measured best on short coefficient blocks, see [`crate::entropy`]).
const ADAPT_SHIFT: u32 = 3;
const TOP: u32 = 1 << 24;
/// Bytes the encoder's final flush writes; at most this many are dropped as trailing zeros.
pub const FLUSH_BYTES: usize = 4;

/// The adaptive probability that the next bit coded with it is 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Context(u16);

impl Context {
    /// A context with no knowledge: P(0) = 1/2.
    pub const fn new() -> Self {
        Context((PROBABILITY_ONE / 2) as u16)
    }

    fn bound(self, range: u32) -> u32 {
        (range >> PROBABILITY_BITS) * u32::from(self.0)
    }

    fn update(&mut self, bit: bool) {
        if bit {
            self.0 -= self.0 >> ADAPT_SHIFT;
        } else {
            self.0 += ((PROBABILITY_ONE - u32::from(self.0)) >> ADAPT_SHIFT) as u16;
        }
    }
}

impl Default for Context {
    fn default() -> Self {
        Self::new()
    }
}

/// Writes bits; see the module docs.
#[derive(Debug, Clone)]
pub struct BinaryEncoder {
    low: u64,
    range: u32,
    cache: u8,
    pending: u64,
    started: bool,
    out: Vec<u8>,
}

impl Default for BinaryEncoder {
    fn default() -> Self {
        Self::new()
    }
}

impl BinaryEncoder {
    /// An encoder with an empty output.
    pub fn new() -> Self {
        Self { low: 0, range: u32::MAX, cache: 0, pending: 0, started: false, out: Vec::new() }
    }

    /// Codes `bit` with the probability in `ctx`, then adapts `ctx`.
    pub fn encode_bit(&mut self, ctx: &mut Context, bit: bool) {
        let bound = ctx.bound(self.range);
        if bit {
            self.low += u64::from(bound);
            self.range -= bound;
        } else {
            self.range = bound;
        }
        ctx.update(bit);
        self.normalize();
    }

    /// Codes the low `count` bits of `value` (most significant first) at exactly one bit
    /// each, for bits no model can predict. `count` above 32 is treated as 32.
    pub fn encode_raw_bits(&mut self, value: u32, count: u32) {
        for shift in (0..count.min(32)).rev() {
            self.range >>= 1;
            if (value >> shift) & 1 == 1 {
                self.low += u64::from(self.range);
            }
            self.normalize();
        }
    }

    /// Closes the interval and returns the bytes.
    pub fn finish(mut self) -> Vec<u8> {
        // Any value in [low, low + range) decodes the same; take the one with the most
        // trailing zero bits so the flush ends in zero bytes that need not be stored.
        let end = self.low + u64::from(self.range);
        for bits in (0..=32).rev() {
            let mask = (1u64 << bits) - 1;
            let candidate = (self.low + mask) & !mask;
            if candidate < end {
                self.low = candidate;
                break;
            }
        }
        for _ in 0..=FLUSH_BYTES {
            self.shift_low();
        }
        let keep = self.out.len()
            - self.out.iter().rev().take(FLUSH_BYTES).take_while(|&&b| b == 0).count();
        self.out.truncate(keep);
        self.out
    }

    fn normalize(&mut self) {
        while self.range < TOP {
            self.range <<= 8;
            self.shift_low();
        }
    }

    /// LZMA's carry-propagating byte output: a byte is held back (with any 0xFF bytes after
    /// it) until it is known whether a carry will still increment it.
    fn shift_low(&mut self) {
        if self.low < 0xFF00_0000 || self.low >= 1 << 32 {
            let carry = (self.low >> 32) as u8;
            if self.started {
                self.out.push(self.cache.wrapping_add(carry));
            }
            for _ in 0..self.pending {
                self.out.push(0xFFu8.wrapping_add(carry));
            }
            self.pending = 0;
            self.started = true;
            self.cache = (self.low >> 24) as u8;
        } else {
            self.pending += 1;
        }
        self.low = (self.low & 0x00FF_FFFF) << 8;
    }
}

/// Reads bits written by [`BinaryEncoder`]; see the module docs for behaviour past the end.
#[derive(Debug, Clone)]
pub struct BinaryDecoder<'a> {
    input: &'a [u8],
    position: usize,
    range: u32,
    code: u32,
}

impl<'a> BinaryDecoder<'a> {
    /// Starts decoding `input` (primes the code register with its first four bytes).
    pub fn new(input: &'a [u8]) -> Self {
        let mut decoder = Self { input, position: 0, range: u32::MAX, code: 0 };
        for _ in 0..4 {
            decoder.code = (decoder.code << 8) | u32::from(decoder.next_byte());
        }
        decoder
    }

    /// Decodes one bit with `ctx` (which must be in the state the encoder's was), adapting it.
    pub fn decode_bit(&mut self, ctx: &mut Context) -> bool {
        let bound = ctx.bound(self.range);
        let bit = if self.code < bound {
            self.range = bound;
            false
        } else {
            self.code -= bound;
            self.range -= bound;
            true
        };
        ctx.update(bit);
        self.normalize();
        bit
    }

    /// Decodes `count` raw bits (at most 32), most significant first.
    pub fn decode_raw_bits(&mut self, count: u32) -> u32 {
        let mut value = 0u32;
        for _ in 0..count.min(32) {
            self.range >>= 1;
            let bit = self.code >= self.range;
            if bit {
                self.code -= self.range;
            }
            value = (value << 1) | u32::from(bit);
            self.normalize();
        }
        value
    }

    /// Bytes read beyond the end of the input (invented as zeros).
    pub fn overrun(&self) -> usize {
        self.position.saturating_sub(self.input.len())
    }

    fn normalize(&mut self) {
        while self.range < TOP {
            self.range <<= 8;
            self.code = (self.code << 8) | u32::from(self.next_byte());
        }
    }

    fn next_byte(&mut self) -> u8 {
        let byte = self.input.get(self.position).copied().unwrap_or(0);
        self.position = self.position.saturating_add(1);
        byte
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Bits coded with one context per `slot`, plus a raw field after each.
    fn round_trip(bits: &[(bool, u8, u32)]) -> (usize, usize) {
        let mut contexts = [Context::new(); 4];
        let mut encoder = BinaryEncoder::new();
        for &(bit, slot, raw) in bits {
            encoder.encode_bit(&mut contexts[slot as usize % 4], bit);
            encoder.encode_raw_bits(raw, u32::from(slot) * 8);
        }
        let bytes = encoder.finish();
        let mut contexts = [Context::new(); 4];
        let mut decoder = BinaryDecoder::new(&bytes);
        for &(bit, slot, raw) in bits {
            assert_eq!(decoder.decode_bit(&mut contexts[slot as usize % 4]), bit);
            let count = u32::from(slot) * 8;
            let mask = if count >= 32 { u32::MAX } else { (1 << count) - 1 };
            assert_eq!(decoder.decode_raw_bits(count), raw & mask);
        }
        (bytes.len(), decoder.overrun())
    }

    #[test]
    fn skewed_bits_cost_far_less_than_one_bit() {
        let bits: Vec<_> = (0..8000).map(|i| (i % 50 == 0, 0u8, 0u32)).collect();
        let (len, _) = round_trip(&bits);
        // Entropy of p = 0.02 is 0.14 bit; allow adaptation noise.
        assert!(len < 8000 / 8 / 5, "{len} bytes");
    }

    #[test]
    fn empty_and_tiny_streams() {
        assert_eq!(BinaryEncoder::new().finish(), Vec::<u8>::new());
        round_trip(&[(true, 0, 0)]);
        round_trip(&[(false, 4, u32::MAX)]);
    }

    #[test]
    fn reading_past_the_end_terminates_with_zeros() {
        let mut decoder = BinaryDecoder::new(&[]);
        let mut ctx = Context::new();
        for _ in 0..10_000 {
            decoder.decode_bit(&mut ctx);
        }
        assert_eq!(decoder.decode_raw_bits(32), 0);
        assert!(decoder.overrun() > FLUSH_BYTES);
    }

    proptest! {
        #[test]
        fn arbitrary_bit_sequences_round_trip(bits in proptest::collection::vec((any::<bool>(), 0u8..5, any::<u32>()), 0..400)) {
            let (_, overrun) = round_trip(&bits);
            prop_assert!(overrun <= FLUSH_BYTES);
        }

        #[test]
        fn arbitrary_input_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
            let mut decoder = BinaryDecoder::new(&bytes);
            let mut ctx = Context::new();
            for _ in 0..300 {
                decoder.decode_bit(&mut ctx);
                decoder.decode_raw_bits(7);
            }
        }
    }
}
