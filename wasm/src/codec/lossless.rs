//! `lossless` — exact reference coder: the floor every lossy codec is compared with.
//!
//! Per segment of up to `segment` frames and per channel, the f32 bit patterns are differenced
//! frame to frame (wrapping integer subtraction, so reconstruction is bit-exact even across
//! sign and exponent changes) and the differences are entropy coded.

use super::params::{ParamKind, ParamSpec, Params};
use super::{Capabilities, Codec, CodecInfo, Encoded, KnobScale, Resources, SegmentDecoder};
use crate::bitstream::container::{Segment, StreamHeader};
use crate::entropy::{decode_coefficients, encode_coefficients};
use crate::error::{Error, Result};
use crate::model::{Clip, Skeleton};

pub struct LosslessCodec;

impl Codec for LosslessCodec {
    fn info(&self) -> CodecInfo {
        CodecInfo {
            name: "lossless",
            description:
                "Exact reference: frame-to-frame differences of the float bits, entropy coded.",
            knob: "segment",
            knob_scale: KnobScale::Log,
            capabilities: Capabilities {
                embedded: false,
                needs_database: false,
                sequential: false,
                error_bound: false,
            },
            params: vec![ParamSpec {
                name: "segment",
                kind: ParamKind::Number {
                    default: 1024.0,
                    min: 1.0,
                    max: 65536.0,
                    step: 1.0,
                    integer: true,
                },
                description: "Frames per independently decodable segment.",
            }],
        }
    }

    fn encode(&self, clip: &Clip, params: &Params, _resources: &Resources) -> Result<Encoded> {
        let segment_frames = params.number("segment")? as usize;
        let motion = &clip.motion;
        let (frames, channels) = (motion.frame_count(), motion.channels);
        let mut segments = Vec::new();
        let mut first = 0;
        while first < frames {
            let len = segment_frames.min(frames - first);
            let mut deltas = Vec::with_capacity(len * channels);
            for c in 0..channels {
                let mut previous = 0u32;
                for f in first..first + len {
                    let bits = motion.data[f * channels + c].to_bits();
                    deltas.push(bits.wrapping_sub(previous) as i32);
                    previous = bits;
                }
            }
            segments.push(Segment {
                first_frame: first as u32,
                frame_count: len as u32,
                payload: encode_coefficients(&deltas),
            });
            first += len;
        }
        Ok(Encoded { params: Vec::new(), segments })
    }

    fn decoder(
        &self,
        skeleton: &Skeleton,
        _header: &StreamHeader,
        _resources: &Resources,
    ) -> Result<Box<dyn SegmentDecoder>> {
        Ok(Box::new(LosslessDecoder { channels: skeleton.channel_count() }))
    }
}

struct LosslessDecoder {
    channels: usize,
}

impl SegmentDecoder for LosslessDecoder {
    fn decode_segment(
        &mut self,
        _first_frame: usize,
        frame_count: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>> {
        let count = frame_count
            .checked_mul(self.channels)
            .ok_or_else(|| Error::Corrupt { what: "segment size overflows".into() })?;
        let deltas = decode_coefficients(payload, count)?;
        let mut samples = vec![0f32; count];
        for c in 0..self.channels {
            let mut bits = 0u32;
            for f in 0..frame_count {
                bits = bits.wrapping_add(deltas[c * frame_count + f] as u32);
                samples[f * self.channels + c] = f32::from_bits(bits);
            }
        }
        Ok(samples)
    }
}
