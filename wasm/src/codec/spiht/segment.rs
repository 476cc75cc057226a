//! One segment's payload: transform, weighting, SPIHT bits — and back.
//!
//! Payload bits, most significant first:
//! 1. with the `energy` factor: 4 bits per channel, the segment's energy level (eq. 6.3);
//! 2. `weighted` (layout version 2): the per-joint weight boosts ([`Boosts`]);
//! 3. `weighted`: one SPIHT stream over all channels (see [`Allocation::Weighted`]);
//!    `proportional`: channel after channel, exactly B_c = ⌊S_c · B_T / Σ S⌋ bits of its own
//!    SPIHT stream (zero-padded if it ends early), B_T = payload bits − header bits.
//!
//! Each channel is extended symmetrically to a multiple of 2^levels ([`SliceLayout`]), so a
//! short tail is transformed as safely as a full window; its budget counts only real frames.
//! Coefficients become integers at [`QUANTUM`] of weighted units (about cm), far below any
//! error the budget allows, so the budget alone decides precision.

use super::allocation::{energy_level, ChannelFactors, Factor, ENERGY_BITS};
use super::bits::{BitReader, BitWriter};
use super::boost::Boosts;
use super::layout::{Allocation, Layout};
use super::set_partitioning::{self, BitTally, TreeShape};
use crate::codec::slice_layout::SliceLayout;
use crate::transform;

/// Integer step of the weighted coefficients (2^-12 cm).
pub const QUANTUM: f64 = 1.0 / 4096.0;
/// Quantised magnitudes are clamped here (only absurd inputs reach it).
const MAX_MAGNITUDE: f64 = (1u64 << 52) as f64;

/// Per-channel weights of a segment and the quantisation scale of each channel.
struct Weights {
    /// S_c, which sets the share of bits in `proportional`.
    scores: Vec<f64>,
    /// Multiplies a coefficient before quantisation.
    scale: Vec<f64>,
}

/// What a segment payload starts with.
#[derive(Debug, Clone, PartialEq)]
pub struct Header {
    /// Per channel; `None` without the energy factor.
    pub energy: Vec<Option<u8>>,
    /// All zero where the payload has no boost header.
    pub boosts: Boosts,
}

/// Whether payloads of this layout carry a boost header.
pub fn has_boosts(layout: &Layout) -> bool {
    layout.boosted && layout.allocation == Allocation::Weighted
}

fn weights(layout: &Layout, factors: &ChannelFactors, header: &Header) -> Weights {
    let channels = factors.channel_count();
    let scores: Vec<f64> =
        (0..channels).map(|c| factors.score(c, layout.factors, header.energy[c])).collect();
    let scale = match layout.allocation {
        Allocation::Weighted if layout.factors.has(Factor::Impact) => scores.clone(),
        Allocation::Weighted => {
            scores.iter().zip(&factors.uniform_impact).map(|(s, u)| s * u).collect()
        }
        Allocation::Proportional => factors.impact.clone(),
    };
    let scale = match has_boosts(layout) {
        true => {
            scale.iter().zip(&factors.group).map(|(s, &g)| s * header.boosts.factor(g)).collect()
        }
        false => scale,
    };
    Weights { scores, scale }
}

/// B_c of every channel for `total` bits (monotone in `total`, so a truncated segment's
/// channel streams are prefixes of the original ones).
pub fn channel_bits(scores: &[f64], total: usize) -> Vec<usize> {
    let sum: f64 = scores.iter().sum();
    scores
        .iter()
        .map(|s| if sum > 0.0 { (s / sum * total as f64).floor() as usize } else { 0 })
        .collect()
}

fn header_bits(layout: &Layout, channels: usize) -> usize {
    if layout.factors.has(Factor::Energy) {
        channels * ENERGY_BITS as usize
    } else {
        0
    }
}

/// Encodes one segment (`channels[c]` = the segment's unwrapped samples of channel c) into
/// at most `budget` bytes, with `boosts` where the layout sends them (ignored otherwise).
pub fn encode_segment(
    channels: &[&[f64]],
    layout: &Layout,
    factors: &ChannelFactors,
    boosts: &Boosts,
    budget: usize,
) -> Vec<u8> {
    let frames = channels.first().map_or(0, |c| c.len());
    let slice = SliceLayout::new(frames);
    let shape = TreeShape { len: slice.padded, approx: slice.approx };
    let with_energy = layout.factors.has(Factor::Energy);
    let energy: Vec<Option<u8>> =
        channels.iter().map(|c| with_energy.then(|| energy_level(c))).collect();
    let boosts = match has_boosts(layout) {
        true => boosts.clone(),
        false => Boosts::none(factors.group_count()),
    };
    let header = Header { energy, boosts };
    let w = weights(layout, factors, &header);
    let trees: Vec<Vec<i64>> = channels
        .iter()
        .zip(&w.scale)
        .map(|(samples, &scale)| {
            let mut coefficients = slice.extend(samples);
            transform::forward(layout.filter.wavelet(), &mut coefficients, slice.levels);
            coefficients
                .iter()
                .map(|&x| (x * scale / QUANTUM).round().clamp(-MAX_MAGNITUDE, MAX_MAGNITUDE) as i64)
                .collect()
        })
        .collect();

    let capacity = budget.saturating_mul(8);
    let mut out = BitWriter::with_capacity(capacity);
    for level in header.energy.iter().flatten() {
        out.put_bits(u64::from(*level), ENERGY_BITS);
    }
    match layout.allocation {
        Allocation::Weighted => {
            if !has_boosts(layout) || header.boosts.write(&mut out) {
                set_partitioning::encode(&trees, shape, &mut out);
            }
        }
        Allocation::Proportional => {
            let total = capacity.saturating_sub(header_bits(layout, channels.len()));
            for (tree, bits) in trees.iter().zip(channel_bits(&w.scores, total)) {
                let mut own = BitWriter::with_capacity(bits);
                set_partitioning::encode(std::slice::from_ref(tree), shape, &mut own);
                let written = own.len();
                let bytes = own.into_bytes();
                let mut reader = BitReader::new(&bytes);
                for k in 0..bits {
                    out.put(k < written && reader.get().unwrap_or(false));
                }
            }
            // The decoder derives B_T from the payload length: fill the budget exactly.
            let mut bytes = out.into_bytes();
            bytes.resize(budget, 0);
            return bytes;
        }
    }
    out.into_bytes()
}

/// The header a payload starts with and its length in bits; `None` when the payload is too
/// short to hold it (then the segment decodes to zeros).
pub fn read_header(
    payload: &[u8],
    layout: &Layout,
    factors: &ChannelFactors,
) -> Option<(Header, usize)> {
    let channels = factors.channel_count();
    let mut reader = BitReader::new(payload);
    let energy = match layout.factors.has(Factor::Energy) {
        true => (0..channels)
            .map(|_| reader.get_bits(ENERGY_BITS).map(|v| Some(v as u8)))
            .collect::<Option<Vec<_>>>()?,
        false => vec![None; channels],
    };
    let boosts = match has_boosts(layout) {
        true => Boosts::read(&mut reader, factors.group_count())?,
        false => Boosts::none(factors.group_count()),
    };
    Some((Header { energy, boosts }, reader.position()))
}

/// Decodes one segment of `frames` frames into per-channel samples (unwrapped angles).
pub fn decode_segment(
    payload: &[u8],
    frames: usize,
    layout: &Layout,
    factors: &ChannelFactors,
) -> Vec<Vec<f64>> {
    decode_segment_tallied(payload, frames, layout, factors, &mut ())
}

/// Charges one channel's own SPIHT stream (tree 0 of a `proportional` decode) to channel c.
struct ChannelTally<'a, T: BitTally> {
    inner: &'a mut T,
    channel: usize,
}

impl<T: BitTally> BitTally for ChannelTally<'_, T> {
    fn start(&mut self, position: usize) {
        self.inner.start(position);
    }

    fn charge(&mut self, tree: Option<usize>, position: usize) {
        self.inner.charge(tree.map(|_| self.channel), position);
    }
}

/// [`decode_segment`], reporting to `tally` which channel every payload bit it reads codes
/// (the segment header counts as shared, `None`); bits it never reads are not charged.
pub fn decode_segment_tallied<T: BitTally>(
    payload: &[u8],
    frames: usize,
    layout: &Layout,
    factors: &ChannelFactors,
    tally: &mut T,
) -> Vec<Vec<f64>> {
    let channels = factors.channel_count();
    let slice = SliceLayout::new(frames);
    let shape = TreeShape { len: slice.padded, approx: slice.approx };
    let Some((header, start)) = read_header(payload, layout, factors) else {
        return vec![vec![0.0; frames]; channels];
    };
    tally.start(0);
    tally.charge(None, start);
    let w = weights(layout, factors, &header);
    let available = payload.len() * 8;
    let quantised = match layout.allocation {
        Allocation::Weighted => {
            let mut reader = BitReader::window(payload, start, available);
            set_partitioning::decode_tallied(channels, shape, &mut reader, tally)
        }
        Allocation::Proportional => {
            let mut offset = start;
            channel_bits(&w.scores, available.saturating_sub(start))
                .into_iter()
                .enumerate()
                .map(|(channel, bits)| {
                    let mut reader = BitReader::window(payload, offset, bits);
                    offset += bits;
                    let mut own = ChannelTally { inner: &mut *tally, channel };
                    set_partitioning::decode_tallied(1, shape, &mut reader, &mut own)
                        .pop()
                        .unwrap_or_default()
                })
                .collect()
        }
    };
    quantised
        .into_iter()
        .zip(&w.scale)
        .map(|(q, &scale)| {
            let mut signal: Vec<f64> = q.iter().map(|&v| v * QUANTUM / scale).collect();
            signal.resize(slice.padded, 0.0);
            transform::inverse(layout.filter.wavelet(), &mut signal, slice.levels);
            signal.truncate(frames);
            signal
        })
        .collect()
}

/// A segment payload cut to at most `budget` bytes, still decodable: `weighted` streams are
/// cut as they are; `proportional` ones keep the energy header and the first B_c bits of every
/// channel's stream for the new total (never more than each had, see [`channel_bits`]).
pub fn truncate_segment(
    payload: &[u8],
    budget: usize,
    layout: &Layout,
    factors: &ChannelFactors,
) -> Vec<u8> {
    if payload.len() <= budget {
        return payload.to_vec();
    }
    let channels = factors.channel_count();
    let header = match (layout.allocation, read_header(payload, layout, factors)) {
        (Allocation::Proportional, Some((header, _))) => header,
        _ => return payload[..budget].to_vec(),
    };
    let scores = weights(layout, factors, &header).scores;
    let start = header_bits(layout, channels);
    let old = channel_bits(&scores, (payload.len() * 8).saturating_sub(start));
    let new = channel_bits(&scores, (budget * 8).saturating_sub(start));
    let mut out = BitWriter::with_capacity(budget * 8);
    let mut reader = BitReader::window(payload, 0, start);
    while let Some(bit) = reader.get() {
        out.put(bit);
    }
    let mut offset = start;
    for (old_bits, new_bits) in old.into_iter().zip(new) {
        let mut reader = BitReader::window(payload, offset, new_bits.min(old_bits));
        while let Some(bit) = reader.get() {
            out.put(bit);
        }
        offset += old_bits;
    }
    let mut bytes = out.into_bytes();
    bytes.resize(budget, 0);
    bytes
}
