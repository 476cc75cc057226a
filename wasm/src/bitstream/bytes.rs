//! Little-endian byte writing and bounds-checked reading.
//!
//! Every [`ByteReader`] method takes the name of the field it reads, so a truncated or hostile
//! stream fails with [`Error::Truncated`] / [`Error::Limit`] saying *which* field broke,
//! instead of a panic or a generic error. Variable-length integers are LEB128 (7 bits per
//! byte, low group first); signed ones are zigzag-mapped first so small negatives stay short.

use crate::error::{Error, Result};

/// Appends encoded values to a growing buffer.
#[derive(Debug, Default, Clone)]
pub struct ByteWriter {
    bytes: Vec<u8>,
}

impl ByteWriter {
    /// An empty writer.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes written so far.
    pub fn len(&self) -> usize {
        self.bytes.len()
    }

    /// True when nothing has been written.
    pub fn is_empty(&self) -> bool {
        self.bytes.is_empty()
    }

    /// The written bytes.
    pub fn as_slice(&self) -> &[u8] {
        &self.bytes
    }

    /// Consumes the writer, returning its bytes.
    pub fn into_bytes(self) -> Vec<u8> {
        self.bytes
    }

    /// Appends a little-endian `u8`.
    pub fn u8(&mut self, value: u8) {
        self.bytes.push(value);
    }

    /// Appends a little-endian `u16`.
    pub fn u16(&mut self, value: u16) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Appends a little-endian `u32`.
    pub fn u32(&mut self, value: u32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Appends a little-endian `f32`.
    pub fn f32(&mut self, value: f32) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Appends a little-endian `f64`.
    pub fn f64(&mut self, value: f64) {
        self.bytes.extend_from_slice(&value.to_le_bytes());
    }

    /// Unsigned LEB128 varint (1 byte below 128, at most 10 bytes).
    pub fn varint(&mut self, mut value: u64) {
        while value >= 0x80 {
            self.bytes.push((value as u8 & 0x7f) | 0x80);
            value >>= 7;
        }
        self.bytes.push(value as u8);
    }

    /// Zigzag-mapped signed varint: 0, −1, 1, −2, … → 0, 1, 2, 3, …
    pub fn signed_varint(&mut self, value: i64) {
        self.varint(((value << 1) ^ (value >> 63)) as u64);
    }

    /// Raw bytes without a length (the reader must know the length).
    pub fn raw(&mut self, bytes: &[u8]) {
        self.bytes.extend_from_slice(bytes);
    }

    /// Varint length followed by the bytes.
    pub fn blob(&mut self, bytes: &[u8]) {
        self.varint(bytes.len() as u64);
        self.raw(bytes);
    }

    /// UTF-8 string as a [`ByteWriter::blob`].
    pub fn string(&mut self, text: &str) {
        self.blob(text.as_bytes());
    }
}

/// Reads values from a byte slice; every read is bounds-checked.
#[derive(Debug, Clone)]
pub struct ByteReader<'a> {
    bytes: &'a [u8],
    position: usize,
}

impl<'a> ByteReader<'a> {
    /// Starts reading at the first byte of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self { bytes, position: 0 }
    }

    /// Offset of the next byte to read.
    pub fn position(&self) -> usize {
        self.position
    }

    /// Bytes not yet read.
    pub fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.position)
    }

    /// The next `count` bytes, or [`Error::Truncated`] naming `what`.
    pub fn raw(&mut self, count: usize, what: &str) -> Result<&'a [u8]> {
        let available = self.remaining();
        let end = self.position.checked_add(count).filter(|_| count <= available);
        match end.and_then(|end| self.bytes.get(self.position..end)) {
            Some(slice) => {
                self.position += count;
                Ok(slice)
            }
            None => Err(Error::Truncated {
                what: what.to_string(),
                needed: count as u64,
                available: available as u64,
            }),
        }
    }

    fn array<const N: usize>(&mut self, what: &str) -> Result<[u8; N]> {
        let mut out = [0; N];
        out.copy_from_slice(self.raw(N, what)?);
        Ok(out)
    }

    /// Reads a little-endian `u8` named `what`.
    pub fn u8(&mut self, what: &str) -> Result<u8> {
        Ok(self.array::<1>(what)?[0])
    }

    /// Reads a little-endian `u16` named `what`.
    pub fn u16(&mut self, what: &str) -> Result<u16> {
        self.array(what).map(u16::from_le_bytes)
    }

    /// Reads a little-endian `u32` named `what`.
    pub fn u32(&mut self, what: &str) -> Result<u32> {
        self.array(what).map(u32::from_le_bytes)
    }

    /// Reads a little-endian `f32` named `what`.
    pub fn f32(&mut self, what: &str) -> Result<f32> {
        self.array(what).map(f32::from_le_bytes)
    }

    /// Reads a little-endian `f64` named `what`.
    pub fn f64(&mut self, what: &str) -> Result<f64> {
        self.array(what).map(f64::from_le_bytes)
    }

    /// Unsigned LEB128 varint; overlong encodings, more than 10 bytes or bits beyond 64 are
    /// [`Error::Corrupt`].
    pub fn varint(&mut self, what: &str) -> Result<u64> {
        let mut value = 0u64;
        for index in 0..10 {
            let byte = self.u8(what)?;
            let payload = u64::from(byte & 0x7f);
            if index == 9 && payload > 1 {
                break;
            }
            value |= payload << (7 * index);
            if byte & 0x80 == 0 {
                // A zero final group after the first byte is an overlong encoding; refusing it
                // keeps every value's encoding unique, so accepted streams re-encode exactly.
                if index > 0 && payload == 0 {
                    return Err(Error::Corrupt { what: format!("{what}: overlong varint") });
                }
                return Ok(value);
            }
        }
        Err(Error::Corrupt { what: format!("{what}: varint longer than 64 bits") })
    }

    /// A varint that must not exceed `max` ([`Error::Limit`] naming `what` otherwise).
    pub fn varint_at_most(&mut self, what: &str, max: u64) -> Result<u64> {
        let value = self.varint(what)?;
        Error::check_limit(what, value, max)?;
        Ok(value)
    }

    /// Zigzag signed varint written by [`ByteWriter::signed_varint`].
    pub fn signed_varint(&mut self, what: &str) -> Result<i64> {
        let raw = self.varint(what)?;
        Ok((raw >> 1) as i64 ^ -((raw & 1) as i64))
    }

    /// A length-prefixed blob of at most `max` bytes; the limit is checked before the length
    /// is trusted, so a hostile length cannot cause an allocation.
    pub fn blob(&mut self, what: &str, max: usize) -> Result<&'a [u8]> {
        let length = self.varint_at_most(what, max as u64)?;
        self.raw(length as usize, what)
    }

    /// A length-prefixed UTF-8 string of at most `max` bytes.
    pub fn string(&mut self, what: &str, max: usize) -> Result<String> {
        let bytes = self.blob(what, max)?;
        std::str::from_utf8(bytes)
            .map(str::to_string)
            .map_err(|_| Error::Corrupt { what: format!("{what}: not UTF-8") })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn round_trip_of_every_kind() {
        let mut w = ByteWriter::new();
        w.u8(7);
        w.u16(0xBEEF);
        w.u32(0xDEAD_BEEF);
        w.f32(-1.5);
        w.f64(std::f64::consts::PI);
        w.varint(u64::MAX);
        w.signed_varint(i64::MIN);
        w.signed_varint(-3);
        w.string("wavelet");
        w.blob(&[1, 2, 3]);
        let bytes = w.into_bytes();
        let mut r = ByteReader::new(&bytes);
        assert_eq!(r.u8("a").unwrap(), 7);
        assert_eq!(r.u16("b").unwrap(), 0xBEEF);
        assert_eq!(r.u32("c").unwrap(), 0xDEAD_BEEF);
        assert_eq!(r.f32("d").unwrap(), -1.5);
        assert_eq!(r.f64("e").unwrap(), std::f64::consts::PI);
        assert_eq!(r.varint("f").unwrap(), u64::MAX);
        assert_eq!(r.signed_varint("g").unwrap(), i64::MIN);
        assert_eq!(r.signed_varint("h").unwrap(), -3);
        assert_eq!(r.string("i", 100).unwrap(), "wavelet");
        assert_eq!(r.blob("j", 3).unwrap(), &[1, 2, 3]);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn small_values_use_one_byte() {
        let mut w = ByteWriter::new();
        w.varint(127);
        w.signed_varint(-64);
        w.signed_varint(63);
        assert_eq!(w.len(), 3);
    }

    #[test]
    fn errors_name_the_field() {
        let mut r = ByteReader::new(&[1, 2]);
        assert_eq!(
            r.u32("frame_count"),
            Err(Error::Truncated { what: "frame_count".into(), needed: 4, available: 2 })
        );
        let mut w = ByteWriter::new();
        w.blob(&[0; 10]);
        let bytes = w.into_bytes();
        assert!(
            matches!(ByteReader::new(&bytes).blob("params", 9), Err(Error::Limit { field, .. }) if field == "params")
        );
        assert!(
            matches!(ByteReader::new(&bytes[..5]).blob("params", 10), Err(Error::Truncated { what, needed: 10, available: 4 }) if what == "params")
        );
        let overlong = [0xff; 11];
        assert!(matches!(ByteReader::new(&overlong).varint("n"), Err(Error::Corrupt { .. })));
        assert!(matches!(ByteReader::new(&[0x80, 0x80]).varint("n"), Err(Error::Truncated { .. })));
        assert!(matches!(ByteReader::new(&[0x81, 0x00]).varint("n"), Err(Error::Corrupt { .. })));
        assert!(matches!(ByteReader::new(&[1, 0xff]).string("s", 10), Err(Error::Corrupt { .. })));
    }

    proptest! {
        #[test]
        fn varints_round_trip(values in proptest::collection::vec(any::<i64>(), 0..50)) {
            let mut w = ByteWriter::new();
            values.iter().for_each(|&v| { w.signed_varint(v); w.varint(v as u64) });
            let bytes = w.into_bytes();
            let mut r = ByteReader::new(&bytes);
            for &v in &values {
                prop_assert_eq!(r.signed_varint("s").unwrap(), v);
                prop_assert_eq!(r.varint("u").unwrap(), v as u64);
            }
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..64)) {
            let mut r = ByteReader::new(&bytes);
            while r.remaining() > 0 {
                let _ = r.string("s", 16);
                let _ = r.varint("v");
                let _ = r.f64("f");
                let _ = r.u8("b");
            }
        }
    }
}
