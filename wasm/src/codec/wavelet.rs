//! `wavelet` — perceptually guided wavelet coding (thesis chapter 3).
//!
//! The clip is cut into slices of `window` frames (the tail slice may be shorter); each slice
//! is one stream segment, decodable on its own. Per slice and channel:
//! 1. rotation channels are unwrapped over the whole clip first, so ±180° jumps do not spread
//!    over many coefficients (ALGORITHMS.md, "Euler wrap-around");
//! 2. Daubechies D4 transform, levels repeated while the approximation band has more than
//!    four coefficients;
//! 3. of the `alpha · W · N` coefficients the slice may keep, every channel gets at least
//!    `min_coeffs` and the rest in proportion to its importance A_i ([`Weights`]); each
//!    channel keeps that many largest-magnitude coefficients and zeroes the others;
//! 4. kept coefficients are quantised linearly: the step is the channel's largest kept
//!    *detail* magnitude over 2^(qp−1) − 1, rounded up to 1/16 octave so it fits in a small
//!    integer. Approximation coefficients share that step and are simply larger integers —
//!    quantising them on their own range would put errors of centimetres into the root
//!    translation's pose offset;
//! 5. the quantised coefficients of all channels (zeros included) are run-length and
//!    entropy coded by [`crate::entropy`].
//!
//! Importance (A_i = l_i · c_i) uses [`ChannelImportance`]: l_i the joint's length factor
//! (`length=limb`, the default, or `length=bone`; see [`super::importance`]), c_i the channel's
//! summed frame-to-frame variation in the slice. The thesis's two baselines are
//! `weights=bone` (l_i only) and `weights=uniform` (the same fraction `alpha` for every
//! channel, its "standard wavelet").

use super::importance::{ChannelImportance, LengthMeasure};
use super::params::{ParamKind, ParamSpec, Params};
use super::slice_layout::SliceLayout;
use super::{
    check_layout_version, Capabilities, Codec, CodecInfo, Encoded, KnobScale, Resources,
    SegmentDecoder,
};
use crate::bitstream::bytes::{ByteReader, ByteWriter};
use crate::bitstream::container::{Segment, StreamHeader};
use crate::entropy::{decode_coefficients, encode_coefficients};
use crate::error::{Error, Result};
use crate::model::{Clip, Skeleton};
use crate::transform::{self, unwrap, D4};

/// Coefficient budget weighting across channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Weights {
    /// A_i = bone length × variation (the thesis's perceptual allocation).
    Perceptual,
    /// A_i = bone length only.
    Bone,
    /// Every channel keeps the same number of coefficients ("standard wavelet").
    Uniform,
}

impl Weights {
    fn parse(name: &str) -> Result<Weights> {
        match name {
            "perceptual" => Ok(Weights::Perceptual),
            "bone" => Ok(Weights::Bone),
            "uniform" => Ok(Weights::Uniform),
            other => Err(Error::parameter("weights", format!("unknown weighting `{other}`"))),
        }
    }
}

/// Steps are stored as `2^(exponent / STEP_RESOLUTION)`.
const STEP_RESOLUTION: f64 = 16.0;
/// Quantised coefficients stay below 2^MAX_INTEGER_BITS in magnitude.
const MAX_INTEGER_BITS: u32 = 20;
/// Version of this codec's parameter blob and segment layout.
const LAYOUT_VERSION: u8 = 1;

pub struct WaveletCodec;

impl Codec for WaveletCodec {
    fn info(&self) -> CodecInfo {
        CodecInfo {
            name: "wavelet",
            description: "Thesis ch. 3: D4 wavelet per channel, coefficient budget by limb length × variation, linear quantisation, RLE + adaptive arithmetic coding.",
            knob: "alpha",
            knob_scale: KnobScale::Log,
            capabilities: Capabilities { embedded: false, needs_database: false, sequential: false, error_bound: false },
            params: vec![
                ParamSpec {
                    name: "alpha",
                    kind: ParamKind::Number { default: 0.1, min: 0.001, max: 1.0, step: 0.001, integer: false },
                    description: "Fraction of wavelet coefficients kept per slice (smaller = smaller stream, larger error).",
                },
                ParamSpec {
                    name: "window",
                    kind: ParamKind::Number { default: 256.0, min: 8.0, max: 4096.0, step: 1.0, integer: true },
                    description: "Slice length W in frames; each slice is an independently decodable segment.",
                },
                ParamSpec {
                    name: "qp",
                    kind: ParamKind::Number { default: 9.0, min: 4.0, max: 16.0, step: 1.0, integer: true },
                    description: "Quantisation bits QP for the detail coefficients of each channel.",
                },
                ParamSpec {
                    name: "min_coeffs",
                    kind: ParamKind::Number { default: 4.0, min: 0.0, max: 64.0, step: 1.0, integer: true },
                    description: "Minimum coefficients C kept per channel and slice.",
                },
                ParamSpec {
                    name: "length",
                    kind: ParamKind::Choice { default: "limb", choices: vec!["limb", "bone"] },
                    description: "Length factor l_i: reach of the limb the joint moves, or the driven bone alone.",
                },
                ParamSpec {
                    name: "weights",
                    kind: ParamKind::Choice { default: "perceptual", choices: vec!["perceptual", "bone", "uniform"] },
                    description: "Budget allocation: bone length × variation, bone length only, or uniform.",
                },
            ],
        }
    }

    fn encode(&self, clip: &Clip, params: &Params, _resources: &Resources) -> Result<Encoded> {
        let settings = Settings::from_params(params)?;
        let motion = &clip.motion;
        let importance = ChannelImportance::new(&clip.skeleton, settings.length);
        let channels = unwrap::unwrapped_channels(clip)?;

        let mut segments = Vec::new();
        let frames = motion.frame_count();
        let mut norms = NormCache::default();
        let mut first = 0;
        while first < frames {
            let len = settings.window.min(frames - first);
            let slices: Vec<&[f64]> = channels.iter().map(|ch| &ch[first..first + len]).collect();
            let payload = encode_slice(&slices, &settings, &importance, &mut norms);
            segments.push(Segment { first_frame: first as u32, frame_count: len as u32, payload });
            first += len;
        }
        let mut blob = ByteWriter::new();
        blob.u8(LAYOUT_VERSION);
        Ok(Encoded { params: blob.into_bytes(), segments })
    }

    fn decoder(
        &self,
        skeleton: &Skeleton,
        header: &StreamHeader,
        _resources: &Resources,
    ) -> Result<Box<dyn SegmentDecoder>> {
        check_layout_version(&header.params, "wavelet", LAYOUT_VERSION)?;
        let rotation: Vec<bool> =
            skeleton.channels().iter().map(|c| c.kind.is_rotation()).collect();
        Ok(Box::new(WaveletDecoder { rotation, half_turn: skeleton.angle_unit.half_turn() }))
    }
}

/// Encoder settings resolved from [`Params`].
struct Settings {
    alpha: f64,
    window: usize,
    qp: u32,
    min_coeffs: usize,
    weights: Weights,
    length: LengthMeasure,
}

impl Settings {
    fn from_params(params: &Params) -> Result<Settings> {
        Ok(Settings {
            alpha: params.number("alpha")?,
            window: params.number("window")? as usize,
            qp: params.number("qp")? as u32,
            min_coeffs: params.number("min_coeffs")? as usize,
            weights: Weights::parse(params.choice("weights")?)?,
            length: LengthMeasure::parse(params.choice("length")?)?,
        })
    }
}

fn encode_slice(
    slices: &[&[f64]],
    settings: &Settings,
    importance: &ChannelImportance,
    norms: &mut NormCache,
) -> Vec<u8> {
    let layout = SliceLayout::new(slices.first().map_or(0, |s| s.len()));
    let weights: Vec<f64> = (0..slices.len())
        .map(|c| match settings.weights {
            Weights::Perceptual => importance.bone_factor(c) * importance.variation(c, slices[c]),
            Weights::Bone => importance.bone_factor(c),
            Weights::Uniform => 1.0,
        })
        .collect();
    let budget = (settings.alpha * (layout.len * slices.len()) as f64).round() as usize;
    let counts = allocate(budget, &weights, settings.min_coeffs, layout.padded);

    let norms = norms.get(layout);
    let mut header = ByteWriter::new();
    let mut quantised = Vec::with_capacity(layout.padded * slices.len());
    for (slice, &keep) in slices.iter().zip(&counts) {
        let mut coeffs = layout.extend(slice);
        transform::forward(&D4, &mut coeffs, layout.levels);
        keep_largest(&mut coeffs, norms, keep);
        let exponent = step_exponent(&coeffs, layout.approx, settings.qp);
        header.signed_varint(exponent as i64);
        let step = step_from_exponent(exponent);
        quantised.extend(coeffs.iter().map(|&c| (c / step).round() as i32));
    }
    let mut payload = header.into_bytes();
    payload.extend_from_slice(&encode_coefficients(&quantised));
    payload
}

/// Splits `budget` coefficients over channels: `min_each` each, the rest in proportion to
/// `weights` (largest remainders first), never more than `cap` per channel.
pub fn allocate(budget: usize, weights: &[f64], min_each: usize, cap: usize) -> Vec<usize> {
    let n = weights.len();
    let base = min_each.min(cap);
    let mut counts = vec![base; n];
    let mut left = budget.saturating_sub(base * n);
    // Hand out in rounds so that capped channels pass their share on to the others.
    while left > 0 {
        let open: Vec<usize> = (0..n).filter(|&c| counts[c] < cap).collect();
        if open.is_empty() {
            break;
        }
        let total: f64 = open.iter().map(|&c| weights[c].max(0.0)).sum();
        let shares: Vec<f64> = open
            .iter()
            .map(|&c| {
                if total > 0.0 {
                    left as f64 * weights[c].max(0.0) / total
                } else {
                    left as f64 / open.len() as f64
                }
            })
            .collect();
        let mut given = 0;
        let mut remainders = Vec::with_capacity(open.len());
        for (&c, &share) in open.iter().zip(&shares) {
            let room = cap - counts[c];
            let whole = (share.floor() as usize).min(room);
            counts[c] += whole;
            given += whole;
            if counts[c] < cap {
                remainders.push((share - share.floor(), c));
            }
        }
        let mut rest = left - given;
        if given == 0 {
            // Less than one coefficient per open channel is left: largest remainders win.
            remainders.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
            for &(_, c) in &remainders {
                if rest == 0 {
                    break;
                }
                counts[c] += 1;
                rest -= 1;
            }
            if rest == left {
                break;
            }
        }
        left = rest;
    }
    counts
}

/// Norm of the signal each coefficient synthesises on its own, per slice layout. Inside a
/// slice D4 is orthonormal, but its mirrored edges are not, so a coefficient there can stand
/// for more signal than its magnitude says; ranking by |c| · norm ranks by what each
/// coefficient contributes to the decoded slice (the thesis's "largest", made edge-proof).
#[derive(Default)]
struct NormCache {
    entries: Vec<(SliceLayout, Vec<f64>)>,
}

impl NormCache {
    fn get(&mut self, layout: SliceLayout) -> &[f64] {
        let position = match self.entries.iter().position(|(l, _)| *l == layout) {
            Some(position) => position,
            None => {
                let mut unit = vec![0.0; layout.padded];
                let norms = (0..layout.padded)
                    .map(|i| {
                        unit.iter_mut().for_each(|v| *v = 0.0);
                        unit[i] = 1.0;
                        transform::inverse(&D4, &mut unit, layout.levels);
                        unit[..layout.len].iter().map(|v| v * v).sum::<f64>().sqrt()
                    })
                    .collect();
                self.entries.push((layout, norms));
                self.entries.len() - 1
            }
        };
        &self.entries[position].1
    }
}

/// Zeroes all but the `keep` coefficients that contribute most (|c| · synthesis norm; ties
/// keep the earlier one).
fn keep_largest(coeffs: &mut [f64], norms: &[f64], keep: usize) {
    if keep >= coeffs.len() {
        return;
    }
    let mut order: Vec<usize> = (0..coeffs.len()).collect();
    let weight = |i: usize| coeffs[i].abs() * norms[i];
    order.sort_by(|&a, &b| weight(b).total_cmp(&weight(a)).then(a.cmp(&b)));
    for &i in &order[keep..] {
        coeffs[i] = 0.0;
    }
}

/// Quantiser step exponent: the largest kept detail magnitude maps to 2^(qp−1) − 1 levels,
/// rounded up to the stored resolution. The step never falls below the largest coefficient
/// over 2^[`MAX_INTEGER_BITS`], so a channel whose details are (nearly) zero — a constant
/// finger angle — does not blow its approximation up into integers that overflow.
fn step_exponent(coeffs: &[f64], approx: usize, qp: u32) -> i32 {
    let peak = |band: &[f64]| band.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let detail_peak = peak(&coeffs[approx.min(coeffs.len())..]);
    let levels = ((1u64 << (qp - 1)) - 1) as f64;
    let step = (detail_peak / levels).max(peak(coeffs) / (1u64 << MAX_INTEGER_BITS) as f64);
    if step <= 0.0 || !step.is_finite() {
        return 0;
    }
    let exponent = (STEP_RESOLUTION * step.log2()).ceil();
    exponent.clamp(-4000.0, 4000.0) as i32
}

fn step_from_exponent(exponent: i32) -> f64 {
    (exponent as f64 / STEP_RESOLUTION).exp2()
}

struct WaveletDecoder {
    rotation: Vec<bool>,
    half_turn: f64,
}

impl SegmentDecoder for WaveletDecoder {
    fn decode_segment(
        &mut self,
        _first_frame: usize,
        frame_count: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>> {
        let channels = self.rotation.len();
        let mut reader = ByteReader::new(payload);
        let mut steps = Vec::with_capacity(channels);
        for _ in 0..channels {
            let exponent = reader.signed_varint("wavelet step exponent")?;
            if !(-4000..=4000).contains(&exponent) {
                return Err(Error::Corrupt {
                    what: format!("wavelet step exponent {exponent} out of range"),
                });
            }
            steps.push(step_from_exponent(exponent as i32));
        }
        let layout = SliceLayout::new(frame_count);
        let count = layout
            .padded
            .checked_mul(channels)
            .ok_or_else(|| Error::Corrupt { what: "segment size overflows".into() })?;
        let rest = reader.raw(reader.remaining(), "wavelet coefficients")?;
        let quantised = decode_coefficients(rest, count)?;
        let mut samples = vec![0f32; frame_count * channels];
        for (c, step) in steps.iter().enumerate() {
            let mut signal: Vec<f64> = quantised[c * layout.padded..(c + 1) * layout.padded]
                .iter()
                .map(|&q| q as f64 * step)
                .collect();
            transform::inverse(&D4, &mut signal, layout.levels);
            signal.truncate(frame_count);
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn allocation_respects_budget_minimum_and_cap() {
        let counts = allocate(100, &[1.0, 3.0, 0.0, 6.0], 2, 40);
        assert_eq!(counts.iter().sum::<usize>(), 100);
        assert!(counts.iter().all(|&c| (2..=40).contains(&c)));
        assert_eq!(counts[2], 2);
        // 92 shared 1:3:0:6 → 9.2, 27.6, 0, 55.2; the last is capped at 40 and passes on.
        assert_eq!(counts[3], 40);
        assert!(counts[1] > counts[0]);
    }

    #[test]
    fn allocation_with_budget_below_minimum_gives_minimum() {
        assert_eq!(allocate(3, &[1.0, 1.0, 1.0], 4, 256), vec![4, 4, 4]);
        assert_eq!(allocate(1000, &[1.0, 1.0], 0, 8), vec![8, 8]);
    }

    #[test]
    fn keeps_largest_magnitudes() {
        let mut c = vec![0.1, -5.0, 3.0, 0.2, -4.0];
        keep_largest(&mut c, &[1.0; 5], 2);
        assert_eq!(c, vec![0.0, -5.0, 0.0, 0.0, -4.0]);
        let mut c = vec![0.1, -5.0, 3.0, 0.2, -4.0];
        keep_largest(&mut c, &[1.0, 1.0, 1.0, 30.0, 1.0], 2);
        assert_eq!(c, vec![0.0, -5.0, 0.0, 0.2, 0.0]);
    }
}
