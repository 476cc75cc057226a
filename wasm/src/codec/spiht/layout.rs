//! The `spiht` parameter blob stored once in the stream header: everything the decoder and
//! the truncator need besides the skeleton.

use super::allocation::{BodyScores, Factors};
use crate::bitstream::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::transform::{Cdf97, Wavelet, D4};

/// Version of the blob and of the segment payload layout: 2 adds the boost header to
/// `weighted` segments ([`super::boost`]); version 1 streams still decode.
const LAYOUT_VERSION: u8 = 2;
const UNBOOSTED_VERSION: u8 = 1;
/// Largest segment length accepted (also the `window` parameter's maximum).
pub const MAX_WINDOW: usize = 4096;

/// Which filter transforms each channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Filter {
    Cdf97,
    D4,
}

impl Filter {
    pub fn parse(name: &str) -> Result<Filter> {
        match name {
            "cdf97" => Ok(Filter::Cdf97),
            "d4" => Ok(Filter::D4),
            other => Err(Error::parameter("wavelet", format!("unknown wavelet `{other}`"))),
        }
    }

    pub fn wavelet(self) -> &'static dyn Wavelet {
        match self {
            Filter::Cdf97 => &Cdf97,
            Filter::D4 => &D4,
        }
    }
}

/// How a segment's bits are shared by its channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Allocation {
    /// One SPIHT pass over every channel's coefficients scaled by its weight w_c = S_c (×
    /// the uniform unit weight when `impact` is off): bits go wherever the weighted error
    /// falls most, and the segment's stream can be cut at any bit.
    Weighted,
    /// Thesis eq. 6.1 literally: channel c gets B_c = ⌊S_c · B_T / Σ S⌋ bits of its own SPIHT
    /// stream; truncation re-cuts every channel's stream to its new B_c.
    Proportional,
}

impl Allocation {
    pub fn parse(name: &str) -> Result<Allocation> {
        match name {
            "weighted" => Ok(Allocation::Weighted),
            "proportional" => Ok(Allocation::Proportional),
            other => Err(Error::parameter("allocation", format!("unknown allocation `{other}`"))),
        }
    }
}

/// The decoded parameter blob.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layout {
    pub window: usize,
    pub filter: Filter,
    pub allocation: Allocation,
    pub factors: Factors,
    pub scores: BodyScores,
    /// `weighted` segments carry a boost header (every version-2 stream).
    pub boosted: bool,
}

impl Layout {
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut w = ByteWriter::new();
        w.u8(if self.boosted { LAYOUT_VERSION } else { UNBOOSTED_VERSION });
        w.varint(self.window as u64);
        w.u8(match self.filter {
            Filter::Cdf97 => 0,
            Filter::D4 => 1,
        });
        w.u8(match self.allocation {
            Allocation::Weighted => 0,
            Allocation::Proportional => 1,
        });
        w.u8(self.factors.bits());
        for score in [self.scores.legs, self.scores.arms, self.scores.torso, self.scores.head] {
            w.f64(score);
        }
        w.into_bytes()
    }

    pub fn from_bytes(bytes: &[u8]) -> Result<Layout> {
        let mut r = ByteReader::new(bytes);
        let version = r.u8("spiht layout version")?;
        if version != LAYOUT_VERSION && version != UNBOOSTED_VERSION {
            return Err(Error::FutureVersion {
                found: u32::from(version),
                supported: u32::from(LAYOUT_VERSION),
            });
        }
        let window = r.varint_at_most("spiht window", MAX_WINDOW as u64)? as usize;
        if !window.is_power_of_two() {
            return Err(Error::Corrupt {
                what: format!("spiht window {window} is not a power of two"),
            });
        }
        let filter = match r.u8("spiht wavelet")? {
            0 => Filter::Cdf97,
            1 => Filter::D4,
            other => return Err(Error::Corrupt { what: format!("spiht wavelet id {other}") }),
        };
        let allocation = match r.u8("spiht allocation")? {
            0 => Allocation::Weighted,
            1 => Allocation::Proportional,
            other => return Err(Error::Corrupt { what: format!("spiht allocation id {other}") }),
        };
        let factors = Factors::from_bits(r.u8("spiht factors")?)?;
        let mut score = || -> Result<f64> {
            let v = r.f64("spiht body score")?;
            if v.is_finite() && v > 0.0 && v <= 1.0 {
                Ok(v)
            } else {
                Err(Error::Corrupt { what: format!("spiht body score {v}") })
            }
        };
        let scores = BodyScores { legs: score()?, arms: score()?, torso: score()?, head: score()? };
        if r.remaining() != 0 {
            return Err(Error::Corrupt { what: "bytes after the spiht layout".into() });
        }
        Ok(Layout {
            window,
            filter,
            allocation,
            factors,
            scores,
            boosted: version == LAYOUT_VERSION,
        })
    }
}
