//! `spiht` — 1-D SPIHT with perceptual bit allocation (thesis chapter 6).
//!
//! The clip is cut into segments of `window` frames (a power of two; a tail of at least half
//! a window is a segment of its own, a shorter one joins the last window — see
//! [`segment_spans`]), each an independently decodable stream segment. Per segment:
//! 1. rotation channels are unwrapped over the whole clip first ([`transform::unwrap`]);
//! 2. every channel is extended symmetrically and transformed (CDF 9/7 by default, D4
//!    selectable) — see [`segment`];
//! 3. the segment's byte budget ([`budget`], from `cr` or `kbps`) is spent by SPIHT
//!    ([`set_partitioning`]) on the channels as [`allocation`] scores them: `weighted`
//!    (default) codes all channels in one embedded pass on weighted magnitudes,
//!    `proportional` gives every channel B_c = S_c · B_T / Σ S bits (eq. 6.1).
//!
//! A segment payload never exceeds its budget, and it is embedded: [`truncate`] cuts a
//! stream to a lower rate without re-encoding.

pub mod allocation;
pub mod bits;
pub mod boost;
pub mod budget;
pub mod chains;
pub mod feedback;
pub mod layout;
pub mod segment;
pub mod set_partitioning;
pub mod spent;
pub mod truncate;

use super::params::{ParamKind, ParamSpec, Params};
use super::skeleton_block::write_skeleton;
use super::{Capabilities, Codec, CodecInfo, Encoded, KnobScale, Resources, SegmentDecoder};
use crate::bitstream::container::{Segment, StreamHeader};
use crate::error::{Error, Result};
use crate::model::{Clip, Skeleton};
use crate::transform::unwrap;
use allocation::{BodyScores, ChannelFactors, Factors};
use budget::{segment_budgets, RateTarget};
use feedback::Feedback;
use layout::{Allocation, Filter, Layout, MAX_WINDOW};
use std::sync::OnceLock;

/// The registry name.
pub const NAME: &str = "spiht";
/// The default `factors`, from the ablation on the 15 shared AMC clips at cr = 40 (weighted):
/// impact alone 0.420 cm mean, body + impact 0.437 cm with the lowest leg (0.389) and foot
/// (0.559) error; adding depth, energy or bone to impact raised the mean to 0.48–0.60 cm.
const DEFAULT_FACTORS: &str = "body+impact";
/// Error-feedback defaults (see [`feedback`]).
const DEFAULT_ROUNDS: f64 = 32.0;
const DEFAULT_WORST_CM: f64 = 4.0;

fn number(default: f64, min: f64, max: f64, step: f64, integer: bool) -> ParamKind {
    ParamKind::Number { default, min, max, step, integer }
}

fn factor_choices() -> Vec<&'static str> {
    static NAMES: OnceLock<Vec<String>> = OnceLock::new();
    NAMES.get_or_init(Factors::all_names).iter().map(String::as_str).collect()
}

pub struct SpihtCodec;

impl Codec for SpihtCodec {
    fn info(&self) -> CodecInfo {
        CodecInfo {
            name: NAME,
            description: "Thesis ch. 6: CDF 9/7 wavelet per channel, 1-D SPIHT, bits shared by perceptual channel scores; exact rate, embedded (truncatable) segments.",
            knob: "cr",
            knob_scale: KnobScale::Log,
            capabilities: Capabilities { embedded: true, needs_database: false, sequential: false, error_bound: false },
            params: vec![
                ParamSpec { name: "cr", kind: number(40.0, 1.0, 2000.0, 1.0, false), description: "Target compression ratio (raw f32 size / stream without skeleton); ignored when kbps > 0." },
                ParamSpec { name: "kbps", kind: number(0.0, 0.0, 100000.0, 0.5, false), description: "Target bitrate in kbit/s of motion (0 = use cr)." },
                ParamSpec { name: "window", kind: number(128.0, 8.0, MAX_WINDOW as f64, 1.0, true), description: "Segment length W in frames, a power of two." },
                ParamSpec { name: "wavelet", kind: ParamKind::Choice { default: "cdf97", choices: vec!["cdf97", "d4"] }, description: "Wavelet filter." },
                ParamSpec { name: "allocation", kind: ParamKind::Choice { default: "weighted", choices: vec!["weighted", "proportional"] }, description: "weighted: one embedded pass over weighted coefficients; proportional: B_c = S_c·B/ΣS bits per channel (eq. 6.1)." },
                ParamSpec { name: "factors", kind: ParamKind::Choice { default: DEFAULT_FACTORS, choices: factor_choices() }, description: "Factors of the channel score S_c: body, depth, energy, bone (thesis) and impact (positional lever arm), joined by +, or none." },
                ParamSpec { name: "feedback", kind: number(DEFAULT_ROUNDS, 0.0, 64.0, 1.0, true), description: "Error-feedback rounds per segment: re-encodes with boosted weights on the joints behind the worst joint error (0 = off)." },
                ParamSpec { name: "worst_cm", kind: number(DEFAULT_WORST_CM, 0.0, 1000.0, 0.1, false), description: "Error feedback stops once a segment's worst joint error is at most this (cm)." },
                ParamSpec { name: "legs", kind: number(1.0, 0.01, 1.0, 0.01, false), description: "Body-part score of the legs." },
                ParamSpec { name: "arms", kind: number(0.5, 0.01, 1.0, 0.01, false), description: "Body-part score of the arms." },
                ParamSpec { name: "torso", kind: number(0.5, 0.01, 1.0, 0.01, false), description: "Body-part score of the torso (and the root)." },
                ParamSpec { name: "head", kind: number(0.5, 0.01, 1.0, 0.01, false), description: "Body-part score of neck and head." },
            ],
        }
    }

    fn encode(&self, clip: &Clip, params: &Params, _resources: &Resources) -> Result<Encoded> {
        let layout = layout_from_params(params)?;
        let target = rate_target(params)?;
        let skeleton = &clip.skeleton;
        let motion = &clip.motion;
        let channels = unwrap::unwrapped_channels(clip)?;
        let frames = motion.frame_count();
        let spans = segment_spans(frames, layout.window);
        let blob = layout.to_bytes();
        let header = StreamHeader {
            codec: NAME.into(),
            params: blob.clone(),
            frame_rate: motion.frame_rate,
            frame_count: u32::try_from(frames).map_err(|_| Error::Limit {
                field: "frames".into(),
                value: frames as u64,
                max: u32::MAX as u64,
            })?,
            channel_count: motion.channels as u32,
        };
        let budgets = segment_budgets(target, &header, &write_skeleton(skeleton)?, &spans)?;
        let factors = ChannelFactors::new(skeleton, &layout.scores);
        let feedback = Feedback::new(
            skeleton,
            &factors,
            params.number("feedback")? as usize,
            params.number("worst_cm")?,
        )?;
        let segments = spans
            .iter()
            .zip(budgets)
            .map(|(&(first, count), budget)| {
                let range = first as usize..(first + count) as usize;
                let slices: Vec<&[f64]> = channels.iter().map(|c| &c[range.clone()]).collect();
                Segment {
                    first_frame: first,
                    frame_count: count,
                    payload: feedback.encode(&slices, &layout, &factors, budget),
                }
            })
            .collect();
        Ok(Encoded { params: blob, segments })
    }

    fn decoder(
        &self,
        skeleton: &Skeleton,
        header: &StreamHeader,
        _resources: &Resources,
    ) -> Result<Box<dyn SegmentDecoder>> {
        let layout = Layout::from_bytes(&header.params)?;
        let factors = ChannelFactors::new(skeleton, &layout.scores);
        let rotation: Vec<bool> =
            skeleton.channels().iter().map(|c| c.kind.is_rotation()).collect();
        Ok(Box::new(SpihtDecoder {
            layout,
            factors,
            rotation,
            half_turn: skeleton.angle_unit.half_turn(),
        }))
    }
}

/// `(first_frame, frame_count)` of every segment: windows of `window` frames, except that
/// a tail shorter than half a window joins the segment before it. Every segment pays for
/// each channel's coarse approximation, whatever its length; a 13-frame tail given 13/128
/// of a window's bytes cannot pay for 62 of them and decoded to 17 cm errors.
pub fn segment_spans(frames: usize, window: usize) -> Vec<(u32, u32)> {
    let mut spans: Vec<(u32, u32)> = (0..frames)
        .step_by(window.max(1))
        .map(|first| (first as u32, window.min(frames - first) as u32))
        .collect();
    if spans.len() >= 2 && (spans[spans.len() - 1].1 as usize) < window / 2 {
        if let Some((_, tail)) = spans.pop() {
            if let Some(last) = spans.last_mut() {
                last.1 += tail;
            }
        }
    }
    spans
}

/// The rate target the parameters ask for.
pub fn rate_target(params: &Params) -> Result<RateTarget> {
    let kbps = params.number("kbps")?;
    if kbps > 0.0 {
        RateTarget::Kbps(kbps).check()
    } else {
        RateTarget::Ratio(params.number("cr")?).check()
    }
}

fn layout_from_params(params: &Params) -> Result<Layout> {
    let window = params.number("window")? as usize;
    if !window.is_power_of_two() {
        return Err(Error::parameter("window", format!("{window} is not a power of two")));
    }
    Ok(Layout {
        window,
        filter: Filter::parse(params.choice("wavelet")?)?,
        allocation: Allocation::parse(params.choice("allocation")?)?,
        factors: Factors::parse(params.choice("factors")?)?,
        scores: BodyScores {
            legs: params.number("legs")?,
            arms: params.number("arms")?,
            torso: params.number("torso")?,
            head: params.number("head")?,
        },
        boosted: true,
    })
}

/// A segment is a window plus a tail of under half a window (see [`segment_spans`]); a
/// longer one is corruption, refused before it is decoded.
pub fn check_segment_frames(layout: &Layout, frame_count: usize) -> Result<()> {
    if frame_count >= layout.window + layout.window / 2 {
        return Err(Error::Corrupt {
            what: format!(
                "segment of {frame_count} frames in a stream of {}-frame windows",
                layout.window
            ),
        });
    }
    Ok(())
}

struct SpihtDecoder {
    layout: Layout,
    factors: ChannelFactors,
    rotation: Vec<bool>,
    half_turn: f64,
}

impl SegmentDecoder for SpihtDecoder {
    fn decode_segment(
        &mut self,
        _first_frame: usize,
        frame_count: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>> {
        check_segment_frames(&self.layout, frame_count)?;
        let channels = self.rotation.len();
        let decoded = segment::decode_segment(payload, frame_count, &self.layout, &self.factors);
        let mut samples = vec![0f32; frame_count * channels];
        for (c, mut signal) in decoded.into_iter().enumerate() {
            if self.rotation[c] {
                unwrap::wrap(&mut signal, 2.0 * self.half_turn, -self.half_turn)?;
            }
            for (f, &v) in signal.iter().enumerate() {
                samples[f * channels + c] = v as f32;
            }
        }
        Ok(samples)
    }
}
