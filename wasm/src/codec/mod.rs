//! Codecs: one trait, a registry keyed by the name the CLI and the web UI both use, and one
//! module per codec. A codec turns a clip's motion into a parameter blob plus independent
//! segments; [`stream`] wraps them in the container with the skeleton block.

pub mod bounded;
pub mod crowd;
pub mod importance;
pub mod lossless;
pub mod params;
pub mod primitives;
pub mod skeleton_block;
pub mod slice_layout;
pub mod spiht;
pub mod stream;
pub mod wavelet;

use crate::bitstream::container::{Segment, StreamHeader};
use crate::error::{Error, Result};
use crate::model::{Clip, Skeleton};
use params::{ParamSpec, Params};
use serde::Serialize;

/// What a codec tells front ends about itself, so they ask the descriptor what a codec can do
/// instead of comparing its name (as Symphonia's codec registry describes its decoders).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct CodecInfo {
    pub name: &'static str,
    pub description: &'static str,
    /// The one parameter a user moves to trade size for quality.
    pub knob: &'static str,
    /// How a slider should map to the knob's range.
    #[serde(rename = "knobScale")]
    pub knob_scale: KnobScale,
    pub capabilities: Capabilities,
    pub params: Vec<ParamSpec>,
}

/// What a codec's streams allow and what its encoder and decoder need.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct Capabilities {
    /// Every segment's payload has decodable prefixes: a stream can be cut to a lower rate
    /// without re-encoding (`truncateStream`, `mocap-codec truncate`).
    pub embedded: bool,
    /// Encode and decode need [`Resources::primitive_database`].
    pub needs_database: bool,
    /// Segments must be decoded in stream order, each once (see [`SegmentDecoder`]).
    pub sequential: bool,
    /// The knob is a worst-error bound in cm: no decoded joint of any frame is further than
    /// the knob's value from its original position. The crowd view holds each character's
    /// on-screen error with it (`crowd::crowd_bounds`).
    pub error_bound: bool,
}

/// How a knob's value follows a slider: `log` for knobs spanning decades, where most of the
/// trade-off happens at the small values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
#[serde(rename_all = "lowercase")]
pub enum KnobScale {
    Linear,
    Log,
}

/// Data a codec may need beyond the clip and its parameters: loaded once by a front end and
/// shared by every encode and decode (the thesis's primitive database lives on the client).
/// Codecs that need nothing ignore it.
#[derive(Debug, Clone, Default)]
pub struct Resources {
    /// The `primitives` codec's database (thesis ch. 5), parsed once and shared.
    pub primitive_database: Option<std::sync::Arc<primitives::Database>>,
}

/// A codec's output before it is put into a container.
#[derive(Debug, Clone)]
pub struct Encoded {
    /// Codec-defined parameters the decoder needs (stored once in the header).
    pub params: Vec<u8>,
    /// Independently decodable segments covering the clip in frame order.
    pub segments: Vec<Segment>,
}

/// Decodes the segments of one stream. A codec whose [`Capabilities::sequential`] is false
/// decodes its segments in any order, each independently; a sequential one (`primitives`, whose
/// segments continue the previous one's state) accepts only the next segment in stream order
/// and refuses any other with [`Error::Unsupported`].
pub trait SegmentDecoder {
    /// Samples (`frame_count × channels`, row-major) of one segment.
    fn decode_segment(
        &mut self,
        first_frame: usize,
        frame_count: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>>;
}

/// A motion codec.
pub trait Codec: Sync {
    fn info(&self) -> CodecInfo;

    /// Encodes a clip's motion with validated parameters.
    fn encode(&self, clip: &Clip, params: &Params, resources: &Resources) -> Result<Encoded>;

    /// A decoder for a stream with this header and skeleton.
    fn decoder(
        &self,
        skeleton: &Skeleton,
        header: &StreamHeader,
        resources: &Resources,
    ) -> Result<Box<dyn SegmentDecoder>>;

    /// Parses front-end parameters (`key=value` pairs) against this codec's declaration.
    fn params(&self, given: &[(String, String)]) -> Result<Params> {
        Params::resolve(&self.info().params, given)
    }

    /// Parses front-end parameters given as a JSON object against this codec's declaration.
    fn params_from_json(&self, json: &str) -> Result<Params> {
        Params::resolve_json(&self.info().params, json)
    }
}

/// Checks the layout version a codec writes as the first byte of its parameter blob: a
/// newer one is [`Error::FutureVersion`].
pub(crate) fn check_layout_version(params: &[u8], codec: &str, supported: u8) -> Result<()> {
    let version =
        crate::bitstream::bytes::ByteReader::new(params).u8(&format!("{codec} layout version"))?;
    if version != supported {
        return Err(Error::FutureVersion { found: version as u32, supported: supported as u32 });
    }
    Ok(())
}

/// Every registered codec, in the order UIs list them.
pub fn registry() -> [&'static dyn Codec; 5] {
    [
        &wavelet::WaveletCodec,
        &lossless::LosslessCodec,
        &spiht::SpihtCodec,
        &primitives::PrimitivesCodec,
        &bounded::BoundedCodec,
    ]
}

/// A codec by its registry name.
pub fn codec_by_name(name: &str) -> Result<&'static dyn Codec> {
    registry().into_iter().find(|c| c.info().name == name).ok_or_else(|| {
        let names: Vec<&str> = registry().iter().map(|c| c.info().name).collect();
        Error::parameter(
            "codec",
            format!("unknown codec `{name}`; available: {}", names.join(", ")),
        )
    })
}
