//! Embedded truncation: a `spiht` stream re-cut to a lower rate without re-encoding, so a
//! server can serve many qualities from one encode (thesis § 6.1, "scalability").
//!
//! The new segment budgets are computed exactly as the encoder computes them for the new
//! target ([`segment_budgets`]); a segment already within its budget is kept as it is, so
//! truncating to a higher rate than the stream's returns an equivalent stream.

use super::allocation::ChannelFactors;
use super::budget::{segment_budgets, RateTarget};
use super::layout::Layout;
use super::segment::truncate_segment;
use super::NAME;
use crate::bitstream::container::{read_container, write_container, Container, Segment};
use crate::codec::skeleton_block::read_skeleton;
use crate::error::{Error, Result};

/// `bytes` (a complete `spiht` stream) cut to `target`.
pub fn truncate_stream(bytes: &[u8], target: RateTarget) -> Result<Vec<u8>> {
    let container = read_container(bytes)?;
    let (layout, factors) = cut_settings(&container)?;
    let spans: Vec<(u32, u32)> =
        container.segments.iter().map(|s| (s.first_frame, s.frame_count)).collect();
    let budgets = segment_budgets(target, &container.header, &container.skeleton, &spans)?;
    let segments = container
        .segments
        .iter()
        .zip(budgets)
        .map(|(segment, budget)| Segment {
            first_frame: segment.first_frame,
            frame_count: segment.frame_count,
            payload: truncate_segment(&segment.payload, budget, &layout, &factors),
        })
        .collect();
    Ok(write_container(&Container { segments, ..container }))
}

/// Segment `index`'s payload of `bytes` (a complete `spiht` stream) cut to at most `budget`
/// bytes the way [`truncate_stream`] cuts it: a packet a sender shortens to fit a link.
/// Decode it with [`crate::codec::stream::StreamDecoder::decode_cut_segment`].
pub fn truncate_stream_segment(bytes: &[u8], index: usize, budget: usize) -> Result<Vec<u8>> {
    let container = read_container(bytes)?;
    let (layout, factors) = cut_settings(&container)?;
    let segment = container.segments.get(index).ok_or_else(|| {
        Error::parameter(
            "segment",
            format!("segment {index} does not exist (the stream has {})", container.segments.len()),
        )
    })?;
    Ok(truncate_segment(&segment.payload, budget, &layout, &factors))
}

/// The layout and channel factors a `spiht` container's payloads are cut with.
fn cut_settings(container: &Container) -> Result<(Layout, ChannelFactors)> {
    if container.header.codec != NAME {
        return Err(Error::Unsupported {
            what: format!(
                "truncating a `{}` stream (only `{NAME}` streams are embedded)",
                container.header.codec
            ),
        });
    }
    let layout = Layout::from_bytes(&container.header.params)?;
    let skeleton = read_skeleton(&container.skeleton)?;
    if skeleton.channel_count() != container.header.channel_count as usize {
        return Err(Error::Corrupt { what: "header and skeleton disagree on channels".into() });
    }
    let factors = ChannelFactors::new(&skeleton, &layout.scores);
    Ok((layout, factors))
}
