//! Sizes, compression ratio and bitrate.

use crate::bitstream::container::size_report;
use crate::error::Result;
use serde::Serialize;

/// Size figures of one stream against its clip.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SizeMetrics {
    /// channels × frames × 4 bytes: every sample as an f32 (the thesis's raw size).
    pub raw_bytes: u64,
    /// Everything in the stream except the skeleton block: header, index and segments.
    pub payload_bytes: u64,
    /// The skeleton block, sent once and reported separately.
    pub skeleton_bytes: u64,
    /// raw_bytes / payload_bytes.
    pub cr: f64,
    /// payload bits per second of motion at the clip's frame rate, in kbit/s.
    pub kbps: f64,
}

impl SizeMetrics {
    /// Measures a stream of a clip with `frames × channels` samples at `fps`.
    pub fn of_stream(
        stream: &[u8],
        frames: usize,
        channels: usize,
        fps: f64,
    ) -> Result<SizeMetrics> {
        let sizes = size_report(stream)?;
        let skeleton_bytes = sizes.skeleton as u64;
        let payload_bytes = (sizes.total - sizes.skeleton) as u64;
        let raw_bytes = (frames * channels * 4) as u64;
        let seconds = frames as f64 / fps;
        Ok(SizeMetrics {
            raw_bytes,
            payload_bytes,
            skeleton_bytes,
            cr: if payload_bytes > 0 { raw_bytes as f64 / payload_bytes as f64 } else { 0.0 },
            kbps: if seconds > 0.0 { payload_bytes as f64 * 8.0 / seconds / 1000.0 } else { 0.0 },
        })
    }
}
