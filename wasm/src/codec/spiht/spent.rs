//! Where a `spiht` stream's bits went: the bits the decoder reads for every channel (and so
//! for every joint), summed over the segments — the allocation the stream actually carries,
//! not the planned one. `weighted` streams code all channels in one pass, so only decoding
//! says which bits described which channel; [`decode_segment_tallied`] counts them.
//!
//! Every payload bit is one of: a channel's (its SPIHT significance, sign and refinement
//! bits), shared side information (energy levels, boost header, the bit-plane header,
//! channel-group sets, a last step the budget cut short) or unused (byte rounding, the zero
//! fill of `proportional` channels whose stream ended before their B_c, a lossless stream's
//! rest). The container around the payloads (header, skeleton, index, CRCs) is reported apart.

use super::allocation::ChannelFactors;
use super::chains::Chains;
use super::layout::Layout;
use super::segment::decode_segment_tallied;
use super::set_partitioning::BitTally;
use super::{check_segment_frames, NAME};
use crate::bitstream::container::read_container;
use crate::codec::skeleton_block::read_skeleton;
use crate::error::{Error, Result};
use crate::model::ChannelKind;
use serde::Serialize;

/// Bits of one channel over the whole stream.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct ChannelBits {
    /// `joint rx`, `root tx`, … (axis letters in lower case).
    pub name: String,
    pub joint: usize,
    pub bits: u64,
}

/// Bits of one joint's channels over the whole stream.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct JointBits {
    pub name: String,
    /// Index in the skeleton (what [`ChannelBits::joint`] refers to).
    pub joint: usize,
    /// `legs`, `arms`, `torso` or `head` (the chain class the body factor scores).
    pub part: &'static str,
    pub channels: usize,
    pub bits: u64,
}

/// The spent bits of a stream.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct BitAllocation {
    pub frames: u32,
    pub frame_rate: f64,
    pub segments: usize,
    /// The whole stream.
    pub stream_bytes: usize,
    /// Sum of the segment payloads: `8 · payload_bytes = Σ channel bits + side + unused`.
    pub payload_bytes: usize,
    pub side_bits: u64,
    pub unused_bits: u64,
    pub channels: Vec<ChannelBits>,
    /// Joints with channels, in skeleton order.
    pub joints: Vec<JointBits>,
}

/// Adds up what [`BitTally`] reports.
struct Counter {
    channel: Vec<u64>,
    side: u64,
    last: usize,
}

impl BitTally for Counter {
    fn start(&mut self, position: usize) {
        self.last = position;
    }

    fn charge(&mut self, tree: Option<usize>, position: usize) {
        let bits = position.saturating_sub(self.last) as u64;
        self.last = self.last.max(position);
        match tree.and_then(|c| self.channel.get_mut(c)) {
            Some(count) => *count += bits,
            None => self.side += bits,
        }
    }
}

/// The spent bits of `bytes`, a complete `spiht` stream.
pub fn spent_bits(bytes: &[u8]) -> Result<BitAllocation> {
    let container = read_container(bytes)?;
    if container.header.codec != NAME {
        return Err(Error::Unsupported {
            what: format!(
                "bit allocation of a `{}` stream (only `{NAME}` streams are read)",
                container.header.codec
            ),
        });
    }
    let layout = Layout::from_bytes(&container.header.params)?;
    let skeleton = read_skeleton(&container.skeleton)?;
    let refs = skeleton.channels();
    if refs.len() != container.header.channel_count as usize {
        return Err(Error::Corrupt { what: "header and skeleton disagree on channels".into() });
    }
    let factors = ChannelFactors::new(&skeleton, &layout.scores);
    let mut counter = Counter { channel: vec![0; refs.len()], side: 0, last: 0 };
    let mut payload_bytes = 0usize;
    for segment in &container.segments {
        let frames = segment.frame_count as usize;
        check_segment_frames(&layout, frames)?;
        decode_segment_tallied(&segment.payload, frames, &layout, &factors, &mut counter);
        payload_bytes += segment.payload.len();
    }
    let spent: u64 = counter.channel.iter().sum::<u64>() + counter.side;
    let channels: Vec<ChannelBits> = refs
        .iter()
        .zip(&counter.channel)
        .map(|(r, &bits)| ChannelBits {
            name: format!("{} {}", skeleton.joints[r.joint].name, channel_label(r.kind)),
            joint: r.joint,
            bits,
        })
        .collect();
    let chains = Chains::of(&skeleton);
    let joints = skeleton
        .joints
        .iter()
        .enumerate()
        .filter(|(_, joint)| !joint.channels.is_empty())
        .map(|(j, joint)| JointBits {
            name: joint.name.clone(),
            joint: j,
            part: chains.part[j].name(),
            channels: joint.channels.len(),
            bits: channels.iter().filter(|c| c.joint == j).map(|c| c.bits).sum(),
        })
        .collect();
    Ok(BitAllocation {
        frames: container.header.frame_count,
        frame_rate: container.header.frame_rate,
        segments: container.segments.len(),
        stream_bytes: bytes.len(),
        payload_bytes,
        side_bits: counter.side,
        unused_bits: (payload_bytes as u64 * 8).saturating_sub(spent),
        channels,
        joints,
    })
}

fn channel_label(kind: ChannelKind) -> String {
    let (prefix, axis) = match kind {
        ChannelKind::Translation(axis) => ('t', axis),
        ChannelKind::Rotation(axis) => ('r', axis),
    };
    format!("{prefix}{}", axis.letter().to_ascii_lowercase())
}
