//! Per-joint weight boosts of a `weighted` segment, sent in its header.
//!
//! The weights S_c minimise a weighted squared error, which says nothing about the worst
//! frame: a fast transient at the end of an arm can cost 8 cm at one frame while the segment's
//! mean stays at 0.4 cm. The encoder's error feedback ([`super::feedback`]) raises the weight
//! of the joints that cause such peaks; the decoder needs the same weights, so they travel
//! with the segment. Every joint with channels costs one flag bit, and a boosted joint
//! [`LEVEL_BITS`] more for its level L (weight × √2^L on all its channels) — about 4 bytes
//! per CMU segment, against ~800 at cr = 40.

use super::bits::{BitReader, BitWriter};

/// Bits of a boost level after its flag.
pub const LEVEL_BITS: u32 = 3;
/// Highest level (a weight × 11.3).
pub const MAX_LEVEL: u8 = (1 << LEVEL_BITS) - 1;

/// Boost level of every joint group (a joint with channels, in channel order).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Boosts {
    levels: Vec<u8>,
}

impl Boosts {
    /// No boost for any of `groups` joints.
    pub fn none(groups: usize) -> Boosts {
        Boosts { levels: vec![0; groups] }
    }

    pub fn level(&self, group: usize) -> u8 {
        self.levels.get(group).copied().unwrap_or(0)
    }

    /// Raises a group's level by one; `false` if it is already at [`MAX_LEVEL`] (or unknown).
    pub fn raise(&mut self, group: usize) -> bool {
        match self.levels.get_mut(group) {
            Some(level) if *level < MAX_LEVEL => {
                *level += 1;
                true
            }
            _ => false,
        }
    }

    /// The weight multiplier of a group.
    pub fn factor(&self, group: usize) -> f64 {
        std::f64::consts::SQRT_2.powi(i32::from(self.level(group)))
    }

    /// Writes the header; `false` if the writer filled up first.
    pub fn write(&self, out: &mut BitWriter) -> bool {
        self.levels.iter().all(|&level| {
            if level == 0 {
                out.put(false)
            } else {
                out.put(true) && out.put_bits(u64::from(level - 1), LEVEL_BITS)
            }
        })
    }

    /// Reads the header of `groups` joints; `None` if the input ends inside it.
    pub fn read(input: &mut BitReader, groups: usize) -> Option<Boosts> {
        let levels = (0..groups)
            .map(|_| match input.get()? {
                false => Some(0),
                true => input.get_bits(LEVEL_BITS).map(|v| v as u8 + 1),
            })
            .collect::<Option<Vec<u8>>>()?;
        Some(Boosts { levels })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_round_trips_and_costs_a_bit_per_unboosted_joint() {
        let mut boosts = Boosts::none(5);
        assert!(boosts.raise(1));
        for _ in 0..MAX_LEVEL {
            assert!(boosts.raise(3));
        }
        assert!(!boosts.raise(3));
        assert!(!boosts.raise(9));
        assert_eq!(boosts.level(3), MAX_LEVEL);
        assert!((boosts.factor(1) - std::f64::consts::SQRT_2).abs() < 1e-15);
        assert_eq!(boosts.factor(0), 1.0);
        let mut out = BitWriter::with_capacity(64);
        assert!(boosts.write(&mut out));
        assert_eq!(out.len(), 5 + 2 * LEVEL_BITS as usize);
        let bytes = out.into_bytes();
        let mut input = BitReader::new(&bytes);
        assert_eq!(Boosts::read(&mut input, 5), Some(boosts.clone()));
        assert_eq!(input.position(), 11);
        assert_eq!(Boosts::read(&mut BitReader::window(&bytes, 0, 6), 5), None);
        let mut full = BitWriter::with_capacity(3);
        assert!(!boosts.write(&mut full));
    }
}
