//! Rate targets (`cr` or `kbps`) → byte budgets per segment payload.
//!
//! The counted payload of a stream is everything but the skeleton block (header, index and
//! segments; see [`crate::eval::SizeMetrics`]), so the budgets are what is left of the target
//! after the header and every index entry: a stream encoded to `cr = 40` is never larger
//! than raw / 40. The rest is shared by frame count (`first..end` of each segment gets
//! ⌊R·end/F⌋ − ⌊R·first/F⌋ bytes), so a short tail costs only its frames.

use crate::bitstream::bytes::ByteWriter;
use crate::bitstream::container::{write_container, Container, StreamHeader};
use crate::error::{Error, Result};

/// What the encoder (or the truncator) aims at.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RateTarget {
    /// raw bytes (channels × frames × 4) / counted bytes.
    Ratio(f64),
    /// Counted kbit per second of motion at the clip's frame rate.
    Kbps(f64),
}

impl RateTarget {
    /// The counted bytes this target allows for a clip.
    fn total_bytes(self, frames: usize, channels: usize, frame_rate: f64) -> f64 {
        match self {
            RateTarget::Ratio(cr) => (frames * channels * 4) as f64 / cr,
            RateTarget::Kbps(kbps) => kbps * 1000.0 / 8.0 * frames as f64 / frame_rate,
        }
    }

    pub fn check(self) -> Result<RateTarget> {
        let (name, value) = match self {
            RateTarget::Ratio(v) => ("cr", v),
            RateTarget::Kbps(v) => ("kbps", v),
        };
        if value.is_finite() && value > 0.0 {
            Ok(self)
        } else {
            Err(Error::parameter(name, format!("must be positive and finite, got {value}")))
        }
    }
}

/// Bytes of a varint.
fn varint_len(value: u64) -> usize {
    let mut w = ByteWriter::new();
    w.varint(value);
    w.len()
}

/// Payload byte budget of every segment (`(first_frame, frame_count)` in order) of a stream
/// with this header and skeleton block.
pub fn segment_budgets(
    target: RateTarget,
    header: &StreamHeader,
    skeleton: &[u8],
    segments: &[(u32, u32)],
) -> Result<Vec<usize>> {
    target.check()?;
    let frames = header.frame_count as usize;
    let channels = header.channel_count as usize;
    let empty = Container { header: header.clone(), skeleton: skeleton.to_vec(), segments: vec![] };
    // Header + index of a stream without segments, minus the skeleton itself, plus the
    // segment count's extra varint bytes.
    let fixed =
        write_container(&empty).len() - skeleton.len() + varint_len(segments.len() as u64) - 1;
    let total = target.total_bytes(frames, channels, header.frame_rate).floor();
    let shared = (total - fixed as f64).max(0.0) as u128;
    let frames_u = (frames as u128).max(1);
    Ok(segments
        .iter()
        .map(|&(first, count)| {
            let end = u128::from(first) + u128::from(count);
            let share = (shared * end / frames_u - shared * u128::from(first) / frames_u) as usize;
            let entry = varint_len(u64::from(first)) + varint_len(u64::from(count)) + 4;
            let mut budget = share.saturating_sub(entry);
            budget = budget.saturating_sub(varint_len(budget as u64));
            budget
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bitstream::container::{size_report, Segment};

    #[test]
    fn a_stream_filled_to_its_budgets_meets_the_target_exactly() {
        let header = StreamHeader {
            codec: "spiht".into(),
            params: vec![1, 2, 3],
            frame_rate: 120.0,
            frame_count: 1000,
            channel_count: 62,
        };
        let skeleton = vec![b'x'; 300];
        let spans: Vec<(u32, u32)> = (0..8).map(|k| (k * 128, 128.min(1000 - k * 128))).collect();
        for target in [RateTarget::Ratio(40.0), RateTarget::Kbps(20.0), RateTarget::Ratio(400.0)] {
            let budgets = segment_budgets(target, &header, &skeleton, &spans).unwrap();
            let container = Container {
                header: header.clone(),
                skeleton: skeleton.clone(),
                segments: spans
                    .iter()
                    .zip(&budgets)
                    .map(|(&(f, c), &b)| Segment {
                        first_frame: f,
                        frame_count: c,
                        payload: vec![7; b],
                    })
                    .collect(),
            };
            let sizes = size_report(&write_container(&container)).unwrap();
            let counted = (sizes.total - sizes.skeleton) as f64;
            let allowed = target.total_bytes(1000, 62, 120.0);
            assert!(counted <= allowed, "{target:?}: {counted} > {allowed}");
            assert!(
                counted > allowed - 8.0 * 3.0,
                "{target:?}: {counted} wastes bytes of {allowed}"
            );
            // The 104-frame tail gets about 104/128 of a full segment.
            let ratio = budgets[7] as f64 / budgets[0] as f64;
            assert!((ratio - 104.0 / 128.0).abs() < 0.02, "{ratio}");
        }
        assert!(segment_budgets(RateTarget::Ratio(0.0), &header, &skeleton, &spans).is_err());
    }
}
