//! Whole streams: clip → container bytes with a named codec, and container bytes → clip.

use super::skeleton_block::{read_skeleton, write_skeleton};
use super::{codec_by_name, params::Params, Resources, SegmentDecoder};
use crate::bitstream::container::{
    read_index, read_segment, write_container, Container, StreamHeader,
};
use crate::error::{Error, Result};
use crate::model::motion::MAX_SAMPLES;
use crate::model::{Clip, Motion};

/// Encodes a clip with the codec registered as `codec` into a complete stream.
pub fn encode_clip(
    clip: &Clip,
    codec: &str,
    params: &Params,
    resources: &Resources,
) -> Result<Vec<u8>> {
    let codec_impl = codec_by_name(codec)?;
    let encoded = codec_impl.encode(clip, params, resources)?;
    let frame_count = u32::try_from(clip.motion.frame_count()).map_err(|_| Error::Limit {
        field: "frames".into(),
        value: clip.motion.frame_count() as u64,
        max: u32::MAX as u64,
    })?;
    let container = Container {
        header: StreamHeader {
            codec: codec.to_string(),
            params: encoded.params,
            frame_rate: clip.motion.frame_rate,
            frame_count,
            channel_count: clip.motion.channels as u32,
        },
        skeleton: write_skeleton(&clip.skeleton)?,
        segments: encoded.segments,
    };
    Ok(write_container(&container))
}

/// Decodes a complete stream (any registered codec) back into a clip named `name`.
pub fn decode_stream(name: &str, bytes: &[u8], resources: &Resources) -> Result<Clip> {
    let index = read_index(bytes)?;
    let skeleton = read_skeleton(&index.skeleton)?;
    let header = &index.header;
    if header.channel_count as usize != skeleton.channel_count() {
        return Err(Error::Corrupt {
            what: format!(
                "header says {} channels but the skeleton has {}",
                header.channel_count,
                skeleton.channel_count()
            ),
        });
    }
    let mut decoder: Box<dyn SegmentDecoder> =
        codec_by_name(&header.codec)?.decoder(&skeleton, header, resources)?;
    let channels = skeleton.channel_count();
    Error::check_limit(
        "frames × channels",
        header.frame_count as u64 * channels as u64,
        MAX_SAMPLES,
    )?;
    let mut data = Vec::with_capacity(header.frame_count as usize * channels);
    for entry in &index.segments {
        let payload = read_segment(bytes, entry)?;
        let samples = decoder.decode_segment(
            entry.first_frame as usize,
            entry.frame_count as usize,
            payload,
        )?;
        if samples.len() != entry.frame_count as usize * channels {
            return Err(Error::Corrupt {
                what: format!(
                    "segment at frame {} decoded to the wrong number of samples",
                    entry.first_frame
                ),
            });
        }
        data.extend_from_slice(&samples);
    }
    let motion = Motion::new(header.frame_rate, channels, data)?;
    Clip::new(name, skeleton, motion)
}
