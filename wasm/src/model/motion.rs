//! Motion: a frames × channels matrix of f32 samples at a frame rate, bound to a skeleton.
//!
//! f32 is what the thesis counts as a raw sample (4 bytes) and holds every value of the CMU
//! files exactly enough to print them back (they carry 6 significant digits).

use super::skeleton::Skeleton;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Most samples (frames × channels) any motion may hold: 2^27 f32 = 512 MiB. Parsers and
/// decoders check it before allocating, so hostile headers cannot exhaust memory.
pub const MAX_SAMPLES: u64 = 1 << 27;

/// Samples of every channel of every frame, row-major (`frame * channels + channel`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Motion {
    pub frame_rate: f64,
    pub channels: usize,
    pub data: Vec<f32>,
}

impl Motion {
    /// A motion from row-major samples; `data.len()` must be a multiple of `channels`.
    pub fn new(frame_rate: f64, channels: usize, data: Vec<f32>) -> Result<Motion> {
        if !(frame_rate.is_finite() && frame_rate > 0.0) {
            return Err(Error::parameter(
                "fps",
                format!("frame rate must be positive, got {frame_rate}"),
            ));
        }
        if channels == 0 && !data.is_empty() {
            return Err(Error::malformed_bytes("motion", "samples without channels"));
        }
        if channels > 0 && data.len() % channels != 0 {
            return Err(Error::malformed_bytes(
                "motion",
                format!("{} samples do not divide into frames of {channels} channels", data.len()),
            ));
        }
        Ok(Motion { frame_rate, channels, data })
    }

    pub fn frame_count(&self) -> usize {
        self.data.len().checked_div(self.channels).unwrap_or(0)
    }

    /// The samples of one frame.
    pub fn frame(&self, frame: usize) -> &[f32] {
        &self.data[frame * self.channels..(frame + 1) * self.channels]
    }

    /// One channel over all frames, as f64 (what the transforms work on).
    pub fn channel(&self, channel: usize) -> Vec<f64> {
        self.data.iter().skip(channel).step_by(self.channels.max(1)).map(|&v| v as f64).collect()
    }

    /// Overwrite one channel over all frames.
    pub fn set_channel(&mut self, channel: usize, values: &[f64]) {
        for (frame, &v) in values.iter().enumerate() {
            self.data[frame * self.channels + channel] = v as f32;
        }
    }

    pub fn duration_seconds(&self) -> f64 {
        self.frame_count() as f64 / self.frame_rate
    }
}

/// A skeleton and its motion: what parsers produce, codecs consume and viewers show.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Clip {
    pub name: String,
    pub skeleton: Skeleton,
    pub motion: Motion,
}

impl Clip {
    /// A clip whose motion has exactly the skeleton's channel count and only finite samples.
    pub fn new(name: impl Into<String>, skeleton: Skeleton, motion: Motion) -> Result<Clip> {
        let clip = Clip { name: name.into(), skeleton, motion };
        clip.check_channels()?;
        let (name, motion) = (&clip.name, &clip.motion);
        if let Some(i) = motion.data.iter().position(|v| !v.is_finite()) {
            return Err(Error::malformed_bytes(
                name,
                format!(
                    "sample {} of frame {} is not a finite number",
                    i % motion.channels.max(1),
                    i / motion.channels.max(1) + 1
                ),
            ));
        }
        Ok(clip)
    }

    /// Fails unless the motion has exactly the skeleton's channel count. The fields are public,
    /// so writers re-check clips that were put together without [`Clip::new`].
    pub fn check_channels(&self) -> Result<()> {
        if self.motion.channels == self.skeleton.channel_count() {
            return Ok(());
        }
        Err(Error::malformed_bytes(
            &self.name,
            format!(
                "motion has {} channels but the skeleton defines {}",
                self.motion.channels,
                self.skeleton.channel_count()
            ),
        ))
    }
}
