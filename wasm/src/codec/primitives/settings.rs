//! The `primitives` codec's settings, in one place: resolved from the declared parameters on
//! encoding, written once into the stream's parameter blob, and read back (version-checked and
//! range-checked) by the decoder, so encoder and decoder cannot disagree on a field.
//!
//! Blob layout (the header's codec parameters, `bitstream/FORMAT.md`): `u8` layout version,
//! `f64` et, `f64` upper_ratio, `f64` limb_scaling, varint max_segment, `u8` smooth, `u32` id
//! of the primitive database the stream was encoded with.

use super::segmentation::Segmentation;
use super::{MAX_SEGMENT_FRAMES, MIN_SEGMENT_FRAMES};
use crate::bitstream::bytes::{ByteReader, ByteWriter};
use crate::codec::params::Params;
use crate::error::{Error, Result};

/// Version of this codec's parameter blob and segment layout. Older ones are no longer
/// decoded: 1 coded segments independently, without the previous-segment bases; 2 run-length
/// coded the residual coefficients.
const LAYOUT_VERSION: u8 = 3;

/// Encoder and decoder settings, resolved from [`Params`] or the stream's parameter blob.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Settings {
    pub et: f64,
    pub max_segment: usize,
    pub upper_ratio: f64,
    pub limb_scaling: f64,
    pub smooth: bool,
}

impl Settings {
    pub fn from_params(params: &Params) -> Result<Settings> {
        Ok(Settings {
            et: params.number("et")?,
            max_segment: params.number("max_segment")? as usize,
            upper_ratio: params.number("upper_ratio")?,
            limb_scaling: params.number("limb_scaling")?,
            smooth: params.number("smooth")? != 0.0,
        })
    }

    pub fn segmentation(&self) -> Segmentation {
        Segmentation { min_frames: MIN_SEGMENT_FRAMES, max_frames: self.max_segment }
    }

    /// The stream's parameter blob: these settings and the database's id.
    pub fn to_blob(self, database_id: u32) -> Vec<u8> {
        let mut blob = ByteWriter::new();
        blob.u8(LAYOUT_VERSION);
        blob.f64(self.et);
        blob.f64(self.upper_ratio);
        blob.f64(self.limb_scaling);
        blob.varint(self.max_segment as u64);
        blob.u8(self.smooth as u8);
        blob.u32(database_id);
        blob.into_bytes()
    }

    /// Reads [`Settings::to_blob`]'s bytes back: the settings and the database id.
    pub fn from_blob(bytes: &[u8]) -> Result<(Settings, u32)> {
        let mut reader = ByteReader::new(bytes);
        let version = reader.u8("primitives layout version")?;
        if version < LAYOUT_VERSION {
            return Err(Error::Unsupported {
                what: format!(
                    "primitives stream layout {version} (older than this decoder's {LAYOUT_VERSION}); encode the clip again"
                ),
            });
        }
        if version > LAYOUT_VERSION {
            return Err(Error::FutureVersion {
                found: version as u32,
                supported: LAYOUT_VERSION as u32,
            });
        }
        let et = reader.f64("primitives et")?;
        let upper_ratio = reader.f64("primitives upper_ratio")?;
        let limb_scaling = reader.f64("primitives limb_scaling")?;
        let max_segment =
            reader.varint_at_most("primitives max_segment", MAX_SEGMENT_FRAMES as u64)? as usize;
        let smooth = reader.u8("primitives smooth")? != 0;
        let database_id = reader.u32("primitives database id")?;
        let valid = |v: f64| v.is_finite() && v > 0.0 && v <= 100.0;
        if !valid(et) || !valid(upper_ratio) || !valid(limb_scaling) || max_segment == 0 {
            return Err(Error::Corrupt { what: "primitives parameters out of range".into() });
        }
        Ok((Settings { et, max_segment, upper_ratio, limb_scaling, smooth }, database_id))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blob_round_trips_and_refuses_other_versions() {
        let settings = Settings {
            et: 0.01,
            max_segment: 32,
            upper_ratio: 2.0,
            limb_scaling: 1.0,
            smooth: true,
        };
        let blob = settings.to_blob(0xdead_beef);
        assert_eq!(Settings::from_blob(&blob), Ok((settings, 0xdead_beef)));
        let mut newer = blob.clone();
        newer[0] = LAYOUT_VERSION + 1;
        assert!(matches!(Settings::from_blob(&newer), Err(Error::FutureVersion { .. })));
        let mut older = blob;
        older[0] = LAYOUT_VERSION - 1;
        assert!(matches!(Settings::from_blob(&older), Err(Error::Unsupported { .. })));
    }
}
