//! Small-alphabet symbols (a codec's side information: which base, which step) as truncated
//! unary codes through the adaptive [`BinaryEncoder`], one context per position and per
//! caller-chosen conditioning state — e.g. the symbol the same joint had last segment, which
//! predicts the next one well. Symbols seen often cost a fraction of a bit.

use super::binary::{BinaryDecoder, BinaryEncoder, Context};
use crate::error::{Error, Result};

#[derive(Debug, Clone)]
pub struct SymbolModel {
    alphabet: usize,
    states: usize,
    /// `states × (alphabet − 1)`: state-major, one context per unary position.
    contexts: Vec<Context>,
}

impl SymbolModel {
    /// A model for symbols `0..alphabet` under `states` conditioning states.
    pub fn new(alphabet: usize, states: usize) -> Self {
        let alphabet = alphabet.max(1);
        let states = states.max(1);
        Self { alphabet, states, contexts: vec![Context::new(); states * (alphabet - 1)] }
    }

    pub fn alphabet(&self) -> usize {
        self.alphabet
    }

    fn contexts(&mut self, state: usize) -> &mut [Context] {
        let width = self.alphabet - 1;
        let state = state.min(self.states - 1);
        &mut self.contexts[state * width..(state + 1) * width]
    }

    /// Writes `symbol` (clamped to the alphabet) in conditioning `state` (clamped too).
    pub fn encode(&mut self, encoder: &mut BinaryEncoder, state: usize, symbol: usize) {
        let symbol = symbol.min(self.alphabet - 1);
        for (position, ctx) in self.contexts(state).iter_mut().enumerate() {
            let more = position < symbol;
            encoder.encode_bit(ctx, more);
            if !more {
                break;
            }
        }
    }

    /// Reads a symbol [`Self::encode`] wrote in the same state.
    pub fn decode(&mut self, decoder: &mut BinaryDecoder, state: usize) -> usize {
        let mut symbol = 0;
        for ctx in self.contexts(state).iter_mut() {
            if !decoder.decode_bit(ctx) {
                break;
            }
            symbol += 1;
        }
        symbol
    }
}

/// Adaptive binary-tree code of an index below `count`: one context per tree node, so a
/// few favourite indices become cheap. Indices decoded at or past `count` are corrupt.
#[derive(Debug, Clone)]
pub struct IndexModel {
    count: usize,
    bits: u32,
    nodes: Vec<Context>,
}

impl IndexModel {
    pub fn new(count: usize) -> Self {
        let bits = usize::BITS - count.saturating_sub(1).leading_zeros();
        Self { count, bits, nodes: vec![Context::new(); 1 << bits] }
    }

    pub fn encode(&mut self, encoder: &mut BinaryEncoder, index: usize) {
        let mut node = 1usize;
        for shift in (0..self.bits).rev() {
            let bit = (index >> shift) & 1 == 1;
            encoder.encode_bit(&mut self.nodes[node], bit);
            node = 2 * node + usize::from(bit);
        }
    }

    pub fn decode(&mut self, decoder: &mut BinaryDecoder, what: &str) -> Result<usize> {
        let mut node = 1usize;
        for _ in 0..self.bits {
            let bit = decoder.decode_bit(&mut self.nodes[node]);
            node = 2 * node + usize::from(bit);
        }
        let index = node - (1 << self.bits);
        if index >= self.count {
            return Err(Error::Corrupt {
                what: format!("{what}: index {index} of {} does not exist", self.count),
            });
        }
        Ok(index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn symbols_and_indices_round_trip_and_frequent_symbols_get_cheap() {
        let mut symbols = SymbolModel::new(5, 3);
        let mut indices = IndexModel::new(22);
        let mut encoder = BinaryEncoder::new();
        let sequence: Vec<(usize, usize, usize)> =
            (0..400).map(|i| (i % 3, if i % 7 == 0 { 4 } else { 0 }, (i * 5) % 22)).collect();
        for &(state, symbol, index) in &sequence {
            symbols.encode(&mut encoder, state, symbol);
            indices.encode(&mut encoder, index);
        }
        let bytes = encoder.finish();
        let (mut symbols, mut indices) = (SymbolModel::new(5, 3), IndexModel::new(22));
        let mut decoder = BinaryDecoder::new(&bytes);
        for &(state, symbol, index) in &sequence {
            assert_eq!(symbols.decode(&mut decoder, state), symbol);
            assert_eq!(indices.decode(&mut decoder, "test").unwrap(), index);
        }
        // 400 uniform indices of 22 need ≥ 400·log2(22)/8 ≈ 223 bytes.
        assert!((223..320).contains(&bytes.len()), "{} bytes", bytes.len());

        // A favourite index and symbol cost a small fraction of their plain bit width.
        let (mut symbols, mut indices) = (SymbolModel::new(5, 3), IndexModel::new(22));
        let mut encoder = BinaryEncoder::new();
        for _ in 0..400 {
            symbols.encode(&mut encoder, 1, 2);
            indices.encode(&mut encoder, 3);
        }
        assert!(encoder.finish().len() < 30);
    }

    #[test]
    fn an_index_past_the_count_is_corrupt() {
        let mut encoder = BinaryEncoder::new();
        IndexModel::new(32).encode(&mut encoder, 30);
        let bytes = encoder.finish();
        let error = IndexModel::new(22).decode(&mut BinaryDecoder::new(&bytes), "primitive");
        assert!(matches!(error, Err(Error::Corrupt { .. })));
        assert_eq!(IndexModel::new(1).bits, 0);
    }
}
