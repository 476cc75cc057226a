//! Plain bit packing (most significant bit first) with a hard capacity, so SPIHT's output can
//! be cut at any bit: the writer refuses bits beyond its budget, and the reader reports the
//! end of its input instead of inventing bits.

/// Collects bits up to a fixed capacity.
#[derive(Debug, Clone)]
pub struct BitWriter {
    bytes: Vec<u8>,
    len: usize,
    capacity: usize,
}

impl BitWriter {
    /// A writer that accepts at most `capacity` bits.
    pub fn with_capacity(capacity: usize) -> BitWriter {
        BitWriter { bytes: Vec::with_capacity(capacity.div_ceil(8).min(1 << 20)), len: 0, capacity }
    }

    /// Appends a bit; `false` when the budget is used up (the bit is dropped).
    pub fn put(&mut self, bit: bool) -> bool {
        if self.len >= self.capacity {
            return false;
        }
        if self.len % 8 == 0 {
            self.bytes.push(0);
        }
        if bit {
            if let Some(last) = self.bytes.last_mut() {
                *last |= 0x80 >> (self.len % 8);
            }
        }
        self.len += 1;
        true
    }

    /// Appends the low `count` bits of `value`, most significant first; `false` if they did
    /// not all fit.
    pub fn put_bits(&mut self, value: u64, count: u32) -> bool {
        (0..count).rev().all(|shift| self.put((value >> shift) & 1 == 1))
    }

    /// Bits written so far.
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The bits, zero-padded to whole bytes.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }
}

/// Reads the bits of a byte slice, or of its first `limit` bits.
#[derive(Debug, Clone)]
pub struct BitReader<'a> {
    bytes: &'a [u8],
    position: usize,
    end: usize,
}

impl<'a> BitReader<'a> {
    pub fn new(bytes: &'a [u8]) -> BitReader<'a> {
        BitReader { bytes, position: 0, end: bytes.len() * 8 }
    }

    /// Reads bits `start..start + count` only (clamped to the input).
    pub fn window(bytes: &'a [u8], start: usize, count: usize) -> BitReader<'a> {
        let end = start.saturating_add(count).min(bytes.len() * 8);
        BitReader { bytes, position: start.min(end), end }
    }

    /// The next bit, `None` at the end of the input.
    pub fn get(&mut self) -> Option<bool> {
        if self.position >= self.end {
            return None;
        }
        let byte = *self.bytes.get(self.position / 8)?;
        let bit = byte & (0x80 >> (self.position % 8)) != 0;
        self.position += 1;
        Some(bit)
    }

    /// The next `count` bits as an unsigned number, `None` if the input ends first.
    pub fn get_bits(&mut self, count: u32) -> Option<u64> {
        (0..count).try_fold(0u64, |value, _| Some((value << 1) | u64::from(self.get()?)))
    }

    /// Bits read so far (from the start of the slice).
    pub fn position(&self) -> usize {
        self.position
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_capacity() {
        let mut w = BitWriter::with_capacity(11);
        assert!(w.put_bits(0b1011, 4));
        assert!(w.put_bits(0b0110011, 7));
        assert!(!w.put(true));
        assert_eq!(w.len(), 11);
        let bytes = w.into_bytes();
        assert_eq!(bytes, vec![0b1011_0110, 0b0110_0000]);
        let mut r = BitReader::new(&bytes);
        assert_eq!(r.get_bits(4), Some(0b1011));
        assert_eq!(r.get_bits(7), Some(0b0110011));
        assert_eq!(r.get_bits(5), Some(0));
        assert_eq!(r.get(), None);
        let mut w = BitReader::window(&bytes, 2, 3);
        assert_eq!(w.get_bits(3), Some(0b110));
        assert_eq!(w.get(), None);
    }
}
