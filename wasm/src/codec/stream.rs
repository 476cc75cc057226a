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

/// Decodes a stream one segment at a time, as segments arrive (network simulation, crowds),
/// holding only the header, skeleton and index: memory stays bounded by one segment.
pub struct StreamDecoder {
    index: crate::bitstream::container::ContainerIndex,
    skeleton: crate::model::Skeleton,
    decoder: Box<dyn SegmentDecoder>,
}

impl StreamDecoder {
    /// From the start of a stream holding at least its header, skeleton and index (the
    /// payloads may follow or be missing).
    pub fn new(prefix: &[u8], resources: &Resources) -> Result<StreamDecoder> {
        let index = read_index(prefix)?;
        let skeleton = read_skeleton(&index.skeleton)?;
        if index.header.channel_count as usize != skeleton.channel_count() {
            return Err(Error::Corrupt {
                what: "header and skeleton disagree on the channel count".into(),
            });
        }
        let decoder =
            codec_by_name(&index.header.codec)?.decoder(&skeleton, &index.header, resources)?;
        Ok(StreamDecoder { index, skeleton, decoder })
    }

    pub fn header(&self) -> &StreamHeader {
        &self.index.header
    }

    pub fn skeleton(&self) -> &crate::model::Skeleton {
        &self.skeleton
    }

    /// Where each segment's payload lies in the complete stream.
    pub fn segments(&self) -> &[crate::bitstream::container::SegmentEntry] {
        &self.index.segments
    }

    /// Samples (`frame_count × channels`, row-major) of segment `index` from its payload,
    /// which must match the index's length and CRC.
    pub fn decode_segment(&mut self, index: usize, payload: &[u8]) -> Result<Vec<f32>> {
        let entry = self.entry(index)?;
        if payload.len() != entry.length {
            return Err(Error::Truncated {
                what: format!("segment {index}"),
                needed: entry.length as u64,
                available: payload.len() as u64,
            });
        }
        if crc32fast::hash(payload) != entry.crc32 {
            return Err(Error::Corrupt { what: format!("segment {index}: CRC mismatch") });
        }
        self.decode_entry(index, entry, payload)
    }

    /// Samples of segment `index` from a payload the sender cut short (an embedded codec's
    /// packet cut to fit a link, e.g. by `spiht::truncate::truncate_stream_segment`): at most
    /// the index's length. Its CRC covers the whole payload, so it cannot be checked; the
    /// codec decodes whatever bytes it gets without panicking.
    pub fn decode_cut_segment(&mut self, index: usize, payload: &[u8]) -> Result<Vec<f32>> {
        let entry = self.entry(index)?;
        if payload.len() > entry.length {
            return Err(Error::parameter(
                "payload",
                format!(
                    "{} bytes for segment {index}, longer than its {} bytes",
                    payload.len(),
                    entry.length
                ),
            ));
        }
        self.decode_entry(index, entry, payload)
    }

    fn entry(&self, index: usize) -> Result<crate::bitstream::container::SegmentEntry> {
        self.index.segments.get(index).copied().ok_or_else(|| {
            Error::parameter(
                "segment",
                format!(
                    "segment {index} does not exist (the stream has {})",
                    self.index.segments.len()
                ),
            )
        })
    }

    fn decode_entry(
        &mut self,
        index: usize,
        entry: crate::bitstream::container::SegmentEntry,
        payload: &[u8],
    ) -> Result<Vec<f32>> {
        let frames = entry.frame_count as usize;
        let samples = self.decoder.decode_segment(entry.first_frame as usize, frames, payload)?;
        if samples.len() != frames * self.skeleton.channel_count() {
            return Err(Error::Corrupt {
                what: format!("segment {index} decoded to the wrong number of samples"),
            });
        }
        Ok(samples)
    }
}
