//! `primitives` — motion-primitive database + incremental coding with one threshold Et
//! (thesis chapter 5).
//!
//! Per segment (cut at angular-acceleration zero-crossings, ≤ L_s = `max_segment` frames;
//! [`segmentation`]) and rotating joint ([`quaternion_motion`]):
//! 1. the base is the joint's closest database primitive (the segment normalised to 16
//!    frames, [`resample`], compared by the largest per-frame distance; [`kmeans`]) stretched
//!    back to the segment's length — or, when that codes cheaper or the database does not
//!    know the joint, a constant rotation sent with the segment (x, y, z at 1/2048);
//! 2. if the base is farther than the joint's threshold from the segment, the difference
//!    q_p⁻¹·q is wavelet coded just finely enough to come within it ([`residual`]).
//!
//! Thresholds: lower body (the root and the leg chains) E_l = `et`, upper body
//! E_u = `upper_ratio` · `et`. Every threshold is checked on the decoded output (after
//! projection onto the joint's DOFs and f32 rounding), so each joint's largest rotation error
//! in every segment is within it — unless `smooth=1`, which bends the start of each segment
//! afterwards ([`smoothing`]). Translation channels: [`root`].
//!
//! # Skeletons the database does not know
//! Joints are matched to the database by name. A joint without primitives (27 of the 31 of a
//! cgspeed BVH skeleton, whose names differ from CMU's ASF names) is coded against the
//! per-segment constant base alone — residual-only coding; it still meets its threshold
//! (measured in `tests/primitives_real_clips.rs`: 131_01 21.9:1, 94_01 20.9:1 at Et = 0.01).
//! The codec fails only when no database is given at all, or a different one than the
//! stream was encoded with (the stream stores the database's crc32).
//!
//! # Segment payload
//! `varint side_bytes · side symbols · coefficient symbols`, both entropy coded
//! ([`encode_coefficients`]). Side symbols: per rotating joint (base: 0 = constant,
//! k + 1 = primitive k; residual: 0 = none, shift + 1), then per translation block and
//! channel the step exponent. Coefficients: per joint the constant base (3) and/or the
//! residual (3 × n), then every translation block's coefficients.

pub mod database;
pub mod kmeans;
pub mod quaternion_motion;
pub mod resample;
pub mod residual;
pub mod root;
pub mod segmentation;
pub mod slerp;
pub mod smoothing;

pub use database::{BuildSettings, Database};

use super::params::{ParamKind, ParamSpec, Params};
use super::{Codec, CodecInfo, Encoded, Resources, SegmentDecoder};
use crate::bitstream::bytes::{ByteReader, ByteWriter};
use crate::bitstream::container::{Segment, StreamHeader};
use crate::entropy::{decode_coefficients, encode_coefficients};
use crate::error::{Error, Result};
use crate::model::{ChannelKind, Clip, Quat, Skeleton};
use kmeans::{nearest, Primitive};
use quaternion_motion::{quaternion_signals, RotatingJoint};
use resample::{resample, NORMALISED_FRAMES};
use residual::Residual;
use segmentation::Segmentation;
use slerp::positive;
use std::sync::Arc;

/// Version of this codec's parameter blob and segment layout.
const LAYOUT_VERSION: u8 = 1;
/// Segments are never cut closer than this to their start (thesis: 15 frames).
pub const MIN_SEGMENT_FRAMES: usize = 15;
/// Largest `max_segment` accepted (and the decoder's guard on segment length).
const MAX_SEGMENT_FRAMES: usize = 256;
/// Constant bases are sent as x, y, z in steps of 1/CONSTANT_SCALE.
const CONSTANT_SCALE: f64 = 2048.0;

pub struct PrimitivesCodec;

/// Encoder and decoder settings, resolved from [`Params`] or the stream's parameter blob.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Settings {
    et: f64,
    max_segment: usize,
    upper_ratio: f64,
    smooth: bool,
}

impl Settings {
    fn from_params(params: &Params) -> Result<Settings> {
        Ok(Settings {
            et: params.number("et")?,
            max_segment: params.number("max_segment")? as usize,
            upper_ratio: params.number("upper_ratio")?,
            smooth: params.number("smooth")? != 0.0,
        })
    }

    fn segmentation(&self) -> Segmentation {
        Segmentation { min_frames: MIN_SEGMENT_FRAMES, max_frames: self.max_segment }
    }
}

impl Codec for PrimitivesCodec {
    fn info(&self) -> CodecInfo {
        let number = |default, min, max, step, integer| ParamKind::Number {
            default,
            min,
            max,
            step,
            integer,
        };
        CodecInfo {
            name: "primitives",
            description: "Thesis ch. 5: per-joint motion-primitive database (k-means++ in quaternion space) + wavelet-coded differences within one perceptual threshold Et. Needs a primitive database.",
            knob: "et",
            params: vec![
                ParamSpec {
                    name: "et",
                    kind: number(0.01, 0.0005, 0.5, 0.0005, false),
                    description: "Lower-body threshold E_l in radians: the largest rotation error a joint may have in any segment (JND ≈ 0.012).",
                },
                ParamSpec {
                    name: "max_segment",
                    kind: number(32.0, 16.0, MAX_SEGMENT_FRAMES as f64, 1.0, true),
                    description: "L_s: longest segment in frames, i.e. the encoder's delay (thesis: 16, 32, 64).",
                },
                ParamSpec {
                    name: "upper_ratio",
                    kind: number(2.0, 1.0, 10.0, 0.1, false),
                    description: "Upper-body threshold E_u as a multiple of Et (thesis: 2).",
                },
                ParamSpec {
                    name: "smooth",
                    kind: number(0.0, 0.0, 1.0, 1.0, true),
                    description: "1 = SLERP-smooth segment joins on decoding (thesis §5.3.4); voids the per-segment bound near joins.",
                },
            ],
        }
    }

    fn encode(&self, clip: &Clip, params: &Params, resources: &Resources) -> Result<Encoded> {
        let settings = Settings::from_params(params)?;
        let database = require_database(resources)?;
        let layout = Layout::new(&clip.skeleton, &settings, database)?;
        let (_, signals) = quaternion_signals(clip)?;
        let weights = segment_weights(&clip.skeleton, &layout.joints);
        let ranges = settings.segmentation().segments(&signals, &weights, clip.motion.frame_rate);
        let motion = &clip.motion;
        let mut segments = Vec::with_capacity(ranges.len());
        for range in ranges {
            let mut side = Vec::new();
            let mut coefficients = Vec::new();
            for (j, signal) in signals.iter().enumerate() {
                let choice = layout.encode_joint(j, &signal[range.clone()]);
                side.push(choice.base_symbol);
                side.push(choice.residual.as_ref().map_or(0, |r| r.shift as i32 + 1));
                coefficients.extend_from_slice(&choice.constant);
                if let Some(residual) = choice.residual {
                    coefficients.extend_from_slice(&residual.coefficients);
                }
            }
            for block in root::blocks(range.len()) {
                for &channel in &layout.translations {
                    let values: Vec<f64> = block
                        .clone()
                        .map(|f| motion.data[(range.start + f) * motion.channels + channel] as f64)
                        .collect();
                    let coded = root::encode_block(&values);
                    side.push(coded.exponent);
                    coefficients.extend_from_slice(&coded.coefficients);
                }
            }
            let side_bytes = encode_coefficients(&side);
            let mut payload = ByteWriter::new();
            payload.blob(&side_bytes);
            payload.raw(&encode_coefficients(&coefficients));
            segments.push(Segment {
                first_frame: range.start as u32,
                frame_count: range.len() as u32,
                payload: payload.into_bytes(),
            });
        }
        let mut blob = ByteWriter::new();
        blob.u8(LAYOUT_VERSION);
        blob.f64(settings.et);
        blob.f64(settings.upper_ratio);
        blob.varint(settings.max_segment as u64);
        blob.u8(settings.smooth as u8);
        blob.u32(database.id);
        Ok(Encoded { params: blob.into_bytes(), segments })
    }

    fn decoder(
        &self,
        skeleton: &Skeleton,
        header: &StreamHeader,
        resources: &Resources,
    ) -> Result<Box<dyn SegmentDecoder>> {
        let mut reader = ByteReader::new(&header.params);
        let version = reader.u8("primitives layout version")?;
        if version != LAYOUT_VERSION {
            return Err(Error::FutureVersion {
                found: version as u32,
                supported: LAYOUT_VERSION as u32,
            });
        }
        let et = reader.f64("primitives et")?;
        let upper_ratio = reader.f64("primitives upper_ratio")?;
        let max_segment =
            reader.varint_at_most("primitives max_segment", MAX_SEGMENT_FRAMES as u64)? as usize;
        let smooth = reader.u8("primitives smooth")? != 0;
        let database_id = reader.u32("primitives database id")?;
        let valid = |v: f64| v.is_finite() && v > 0.0 && v <= 100.0;
        if !valid(et) || !valid(upper_ratio) || max_segment == 0 {
            return Err(Error::Corrupt { what: "primitives parameters out of range".into() });
        }
        let database = require_database(resources)?;
        if database.id != database_id {
            return Err(Error::parameter(
                "db",
                format!(
                    "the stream was encoded with primitive database {database_id:08x}, but database {:08x} is loaded",
                    database.id
                ),
            ));
        }
        let settings = Settings { et, max_segment, upper_ratio, smooth };
        let layout = Layout::new(skeleton, &settings, database)?;
        Ok(Box::new(PrimitivesDecoder { layout, settings, previous: None }))
    }
}

fn require_database(resources: &Resources) -> Result<&Arc<Database>> {
    resources.primitive_database.as_ref().ok_or_else(|| {
        Error::parameter(
            "db",
            "the primitives codec needs a primitive database (CLI: --db FILE, built by `mocap-codec db build`; web: loadPrimitiveDatabase)",
        )
    })
}

/// Segmentation weight of every rotating joint: the reach of the limb it moves over the
/// longest reach (see [`segmentation`]).
pub fn segment_weights(skeleton: &Skeleton, joints: &[RotatingJoint]) -> Vec<f64> {
    let limbs = skeleton.limb_lengths();
    let longest = limbs.iter().cloned().fold(0.0f64, f64::max);
    joints.iter().map(|j| if longest > 0.0 { limbs[j.joint] / longest } else { 1.0 }).collect()
}

/// Which joints are lower body: the root and every joint under a child of the root whose
/// rest pose lies, on average, below the root (the leg chains); the rest is upper body.
pub fn lower_body(skeleton: &Skeleton) -> Vec<bool> {
    let rest = skeleton.rest_positions();
    let mut lower = vec![false; skeleton.joints.len()];
    let mut chain = vec![None; skeleton.joints.len()];
    for (j, joint) in skeleton.joints.iter().enumerate() {
        chain[j] = match joint.parent {
            None => None,
            Some(p) if skeleton.joints[p].parent.is_none() => Some(j),
            Some(p) => chain[p],
        };
    }
    let roots: Vec<usize> =
        (0..skeleton.joints.len()).filter(|&j| skeleton.joints[j].parent.is_none()).collect();
    for top in (0..skeleton.joints.len()).filter(|&j| chain[j] == Some(j)) {
        let members: Vec<usize> =
            (0..skeleton.joints.len()).filter(|&j| chain[j] == Some(top)).collect();
        let root_y = skeleton.joints[top].parent.map_or(0.0, |p| rest[p][1]);
        let mean_y = members.iter().map(|&m| rest[m][1]).sum::<f64>() / members.len() as f64;
        if mean_y < root_y {
            members.iter().for_each(|&m| lower[m] = true);
        }
    }
    roots.iter().for_each(|&r| lower[r] = true);
    lower
}

/// What both sides derive from the skeleton, the settings and the database.
struct Layout {
    joints: Vec<RotatingJoint>,
    thresholds: Vec<f64>,
    /// Index of each joint's primitives in the database, if it knows the joint.
    primitives: Vec<Option<usize>>,
    database: Arc<Database>,
    translations: Vec<usize>,
    to_radians: f64,
    channels: usize,
}

/// One joint-segment as the encoder chose it.
struct JointChoice {
    base_symbol: i32,
    constant: Vec<i32>,
    residual: Option<Residual>,
}

impl Layout {
    fn new(skeleton: &Skeleton, settings: &Settings, database: &Arc<Database>) -> Result<Layout> {
        let joints = RotatingJoint::all(skeleton)?;
        let lower = lower_body(skeleton);
        let thresholds = joints
            .iter()
            .map(|j| if lower[j.joint] { settings.et } else { settings.et * settings.upper_ratio })
            .collect();
        let primitives = joints
            .iter()
            .map(|j| {
                database.joints.iter().position(|d| d.name == j.name && !d.primitives.is_empty())
            })
            .collect();
        let translations = skeleton
            .channels()
            .iter()
            .enumerate()
            .filter(|(_, c)| matches!(c.kind, ChannelKind::Translation(_)))
            .map(|(i, _)| i)
            .collect();
        Ok(Layout {
            joints,
            thresholds,
            primitives,
            database: Arc::clone(database),
            translations,
            to_radians: skeleton.angle_unit.to_radians(),
            channels: skeleton.channel_count(),
        })
    }

    fn joint_primitives(&self, j: usize) -> &[Primitive] {
        match self.primitives[j] {
            Some(d) => &self.database.joints[d].primitives,
            None => &[],
        }
    }

    /// The cheaper of "closest primitive + residual" and "constant base + residual".
    fn encode_joint(&self, j: usize, original: &[Quat]) -> JointChoice {
        let joint = &self.joints[j];
        let threshold = self.thresholds[j];
        let decode = |q: Quat| joint.decoded(q, self.to_radians);
        let n = original.len();
        let mut best: Option<(f64, JointChoice)> = None;
        let primitives = self.joint_primitives(j);
        let normal = resample(original, NORMALISED_FRAMES);
        let normal: Primitive = std::array::from_fn(|f| normal[f]);
        if let Some(k) = nearest(primitives, &normal) {
            let base = stretch(&primitives[k], n);
            let residual =
                residual::encode(original, &base, threshold, joint.euler_frame(), &decode);
            let bits = residual.as_ref().map_or(0.0, |r| r.1);
            best = Some((
                bits,
                JointChoice {
                    base_symbol: k as i32 + 1,
                    constant: Vec::new(),
                    residual: residual.map(|r| r.0),
                },
            ));
        }
        let needs_more = best.as_ref().is_none_or(|(bits, _)| *bits > 0.0);
        if needs_more {
            let middle = positive(original[n / 2]);
            let constant: Vec<i32> = [middle.x, middle.y, middle.z]
                .iter()
                .map(|c| (c * CONSTANT_SCALE).round() as i32)
                .collect();
            let base = vec![constant_base(&constant); n];
            let residual =
                residual::encode(original, &base, threshold, joint.euler_frame(), &decode);
            let bits = residual::estimated_bits(&constant) + residual.as_ref().map_or(0.0, |r| r.1);
            if best.as_ref().is_none_or(|(b, _)| bits < *b) {
                best = Some((
                    bits,
                    JointChoice { base_symbol: 0, constant, residual: residual.map(|r| r.0) },
                ));
            }
        }
        best.map(|(_, choice)| choice).unwrap_or(JointChoice {
            base_symbol: 0,
            constant: vec![0; 3],
            residual: None,
        })
    }
}

/// A primitive stretched to `n` frames.
fn stretch(primitive: &Primitive, n: usize) -> Vec<Quat> {
    resample(primitive, n).into_iter().map(Quat::normalized).collect()
}

/// The rotation a constant base's three transmitted components stand for.
fn constant_base(components: &[i32]) -> Quat {
    let v: Vec<f64> = components.iter().map(|&c| c as f64 / CONSTANT_SCALE).collect();
    let norm2: f64 = v.iter().map(|c| c * c).sum();
    if norm2 > 1.0 {
        let n = norm2.sqrt();
        Quat::new(0.0, v[0] / n, v[1] / n, v[2] / n)
    } else {
        Quat::new((1.0 - norm2).sqrt(), v[0], v[1], v[2])
    }
}

struct PrimitivesDecoder {
    layout: Layout,
    settings: Settings,
    /// Last decoded rotation of every joint and the frame after it (for smoothing).
    previous: Option<(usize, Vec<Quat>)>,
}

impl SegmentDecoder for PrimitivesDecoder {
    fn decode_segment(
        &mut self,
        first_frame: usize,
        frame_count: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>> {
        let layout = &self.layout;
        let n = frame_count;
        if n == 0 || n > self.settings.max_segment.max(MIN_SEGMENT_FRAMES) {
            return Err(Error::Corrupt {
                what: format!(
                    "primitives segment of {n} frames (at most {} allowed)",
                    self.settings.max_segment
                ),
            });
        }
        let mut reader = ByteReader::new(payload);
        let side_bytes = reader.blob("primitives side symbols", payload.len())?;
        let blocks: Vec<std::ops::Range<usize>> = root::blocks(n).collect();
        let side = decode_coefficients(
            side_bytes,
            2 * layout.joints.len() + blocks.len() * layout.translations.len(),
        )?;
        let mut count = 0usize;
        for (j, pair) in side.chunks(2).take(layout.joints.len()).enumerate() {
            let (base, code) = (pair[0], pair[1]);
            if base < 0 || base as usize > layout.joint_primitives(j).len() {
                return Err(Error::Corrupt {
                    what: format!(
                        "joint `{}`: primitive {base} does not exist",
                        layout.joints[j].name
                    ),
                });
            }
            if code < 0 || code as u32 > residual::MAX_SHIFT + 1 {
                return Err(Error::Corrupt {
                    what: format!(
                        "joint `{}`: residual code {code} out of range",
                        layout.joints[j].name
                    ),
                });
            }
            count += if base == 0 { 3 } else { 0 } + if code > 0 { 3 * n } else { 0 };
        }
        let exponents = &side[2 * layout.joints.len()..];
        if exponents.iter().any(|e| e.abs() > root::MAX_EXPONENT) {
            return Err(Error::Corrupt { what: "translation step exponent out of range".into() });
        }
        count += n * layout.translations.len();
        let coefficients =
            decode_coefficients(reader.raw(reader.remaining(), "primitives coefficients")?, count)?;

        let mut samples = vec![0f32; n * layout.channels];
        let mut at = 0usize;
        let mut take = |len: usize| {
            let slice = &coefficients[at..at + len];
            at += len;
            slice
        };
        let mut last = Vec::with_capacity(layout.joints.len());
        let previous =
            self.previous.take().filter(|(end, _)| self.settings.smooth && *end == first_frame);
        for (j, joint) in layout.joints.iter().enumerate() {
            let (base_symbol, code) = (side[2 * j], side[2 * j + 1]);
            let base = if base_symbol == 0 {
                vec![constant_base(take(3)); n]
            } else {
                stretch(&layout.joint_primitives(j)[base_symbol as usize - 1], n)
            };
            let mut rotations = if code > 0 {
                let residual =
                    Residual { shift: code as u32 - 1, coefficients: take(3 * n).to_vec() };
                residual::reconstruct(&base, &residual, layout.thresholds[j], joint.euler_frame())
            } else {
                base
            };
            if let Some((_, tails)) = &previous {
                smoothing::smooth_join(&mut [tails[j]], &mut rotations, smoothing::WINDOW);
            }
            for (f, q) in rotations.iter().enumerate() {
                joint.write(
                    *q,
                    &mut samples[f * layout.channels..(f + 1) * layout.channels],
                    layout.to_radians,
                );
            }
            last.push(rotations[n - 1]);
        }
        for (b, block) in blocks.iter().enumerate() {
            for (c, &channel) in layout.translations.iter().enumerate() {
                let coded = root::Block {
                    exponent: exponents[b * layout.translations.len() + c],
                    coefficients: take(block.len()).to_vec(),
                };
                for (f, v) in block.clone().zip(root::decode_block(&coded)) {
                    samples[f * layout.channels + channel] = v as f32;
                }
            }
        }
        self.previous = Some((first_frame + n, last));
        Ok(samples)
    }
}
