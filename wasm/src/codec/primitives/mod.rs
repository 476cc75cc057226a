//! `primitives` — motion-primitive database + incremental coding with one threshold Et
//! (thesis chapter 5).
//!
//! Per segment (cut at angular-acceleration zero-crossings, ≤ L_s = `max_segment` frames;
//! [`segmentation`]) and rotating joint ([`quaternion_motion`]):
//! 1. a base ([`base`]): the joint's closest database primitive (the segment normalised to
//!    16 frames, [`resample`], compared by the largest per-frame distance; [`kmeans`])
//!    stretched back to the segment's length, as the thesis does — or whichever of our
//!    other kinds (built from how the joint ended the previous segment, or a sent constant)
//!    makes the residual cheapest;
//! 2. if the base is farther than the joint's threshold from the segment, the difference
//!    q_p⁻¹·q is wavelet coded just finely enough to come within it ([`residual`]).
//!
//! Thresholds ([`thresholds`]): lower body (the root and the leg chains) E_l = `et`, upper
//! body E_u = `upper_ratio` · `et` — the thesis's two. `limb_scaling` > 1 (ours, off by
//! default) raises the threshold of joints that move short limbs. Every threshold is checked
//! on the decoded output (after projection onto the joint's DOFs and f32 rounding), so each
//! joint's largest rotation error in every segment is within it — unless `smooth=1`, which bends the start of each segment
//! afterwards ([`smoothing`]). Translation channels: [`root`].
//!
//! # Skeletons the database does not know
//! Joints are matched to the database by name. A joint without primitives (27 of the 31 of a
//! cgspeed BVH skeleton, whose names differ from CMU's ASF names) is coded against the
//! per-segment constant base alone — residual-only coding; it still meets its threshold
//! (measured in `tests/integration/primitives_real_clips.rs`: 131_01 38.3:1, 94_01 37.9:1 at Et = 0.01).
//! The codec fails only when no database is given at all, or a different one than the
//! stream was encoded with (the stream stores the database's crc32).
//!
//! # Segment payload and decoding order
//! One range-coder payload per segment, laid out as [`stream_models`] describes, with the
//! adaptive models carried from segment to segment. A segment therefore decodes only after
//! the one before it (the decoder refuses anything else with [`Error::Unsupported`]);
//! random access means decoding from the stream's start, which takes ≈ 10 µs per frame.

pub mod band_model;
pub mod base;
pub mod database;
pub mod kmeans;
pub mod quaternion_motion;
pub mod resample;
pub mod residual;
pub mod root;
pub mod segmentation;
mod settings;
pub mod slerp;
pub mod smoothing;
pub mod stream_models;
pub mod thresholds;

pub use database::{BuildSettings, Database};
pub use thresholds::{joint_thresholds, lower_body};

use super::params::{ParamKind, ParamSpec, Params};
use super::{Capabilities, Codec, CodecInfo, Encoded, KnobScale, Resources, SegmentDecoder};
use crate::bitstream::container::{Segment, StreamHeader};
use crate::entropy::binary::{BinaryDecoder, BinaryEncoder};
use crate::entropy::check_complete;
use crate::error::{Error, Result};
use crate::model::{ChannelKind, Clip, Quat, Skeleton};
use base::{Base, Tail};
use kmeans::{nearest, Primitive};
use quaternion_motion::{quaternion_signals, RotatingJoint};
use resample::{resample, NORMALISED_FRAMES};
use residual::{Decoding, Residual, Target};
use settings::Settings;
use std::sync::Arc;
use stream_models::StreamModels;

/// Segments are never cut closer than this to their start (thesis: 15 frames).
pub const MIN_SEGMENT_FRAMES: usize = 15;
/// Largest `max_segment` accepted (and the decoder's guard on segment length).
const MAX_SEGMENT_FRAMES: usize = 256;

pub struct PrimitivesCodec;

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
            knob_scale: KnobScale::Log,
            capabilities: Capabilities { embedded: false, needs_database: true, sequential: true, error_bound: false },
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
                    name: "limb_scaling",
                    kind: number(1.0, 1.0, 20.0, 0.5, false),
                    description: "Ours, not the thesis's: up to this factor larger thresholds for joints moving short limbs (hands, toes, head), so every joint's error moves its limb's end about as far as E_l or E_u moves the longest limb of its body part. 1 = the thesis's two thresholds.",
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
        let mut models = layout.models();
        // Each joint's tail from the previous segment; empty before the first.
        let mut tails: Vec<Tail> = Vec::with_capacity(signals.len());
        for range in ranges {
            let n = range.len();
            let mut encoder = BinaryEncoder::new();
            let mut residuals = Vec::new();
            for (j, signal) in signals.iter().enumerate() {
                let choice = layout.encode_joint(j, &signal[range.clone()], tails.get(j));
                let shift = choice.residual.as_ref().map(|r| r.shift);
                models.encode_joint(&mut encoder, j, &choice.base, shift);
                match tails.get_mut(j) {
                    Some(tail) => *tail = choice.tail,
                    None => tails.push(choice.tail),
                }
                residuals.extend(choice.residual);
            }
            for residual in &residuals {
                models.residuals.encode(&mut encoder, residual, n);
            }
            let mut translation = Vec::new();
            for block in root::blocks(n) {
                for (c, &channel) in layout.translations.iter().enumerate() {
                    let values: Vec<f64> = block
                        .clone()
                        .map(|f| motion.data[(range.start + f) * motion.channels + channel] as f64)
                        .collect();
                    let coded = root::encode_block(&values);
                    models.encode_exponent(&mut encoder, c, coded.exponent);
                    translation.extend_from_slice(&coded.coefficients);
                }
            }
            models.translation.encode(&mut encoder, &translation);
            segments.push(Segment {
                first_frame: range.start as u32,
                frame_count: n as u32,
                payload: encoder.finish(),
            });
        }
        Ok(Encoded { params: settings.to_blob(database.id), segments })
    }

    fn decoder(
        &self,
        skeleton: &Skeleton,
        header: &StreamHeader,
        resources: &Resources,
    ) -> Result<Box<dyn SegmentDecoder>> {
        let (settings, database_id) = Settings::from_blob(&header.params)?;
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
        let layout = Layout::new(skeleton, &settings, database)?;
        let models = layout.models();
        Ok(Box::new(PrimitivesDecoder {
            layout,
            settings,
            models,
            tails: Vec::new(),
            shown: Vec::new(),
            next_frame: 0,
        }))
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

/// What both sides derive from the skeleton, the settings and the database.
struct Layout {
    joints: Vec<RotatingJoint>,
    thresholds: Vec<f64>,
    /// Index of each joint's primitives in the database, if it knows the joint.
    primitives: Vec<Option<usize>>,
    /// Each joint's primitives relative to their first frame ([`base::relative`]).
    relative: Vec<Vec<Primitive>>,
    database: Arc<Database>,
    translations: Vec<usize>,
    to_radians: f64,
    channels: usize,
}

/// One joint-segment as the encoder chose it, and the tail it leaves the next segment.
struct JointChoice {
    base: Base,
    residual: Option<Residual>,
    tail: Tail,
}

impl Layout {
    fn new(skeleton: &Skeleton, settings: &Settings, database: &Arc<Database>) -> Result<Layout> {
        let joints = RotatingJoint::all(skeleton)?;
        let thresholds = joint_thresholds(
            skeleton,
            &joints,
            settings.et,
            settings.upper_ratio,
            settings.limb_scaling,
        );
        let primitives: Vec<Option<usize>> = joints
            .iter()
            .map(|j| {
                database.joints.iter().position(|d| d.name == j.name && !d.primitives.is_empty())
            })
            .collect();
        let relative = primitives
            .iter()
            .map(|d| {
                d.map_or(Vec::new(), |d| {
                    database.joints[d].primitives.iter().map(base::relative).collect()
                })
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
            relative,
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

    /// Fresh entropy models for a stream with this layout.
    fn models(&self) -> StreamModels {
        let counts: Vec<usize> =
            (0..self.joints.len()).map(|j| self.joint_primitives(j).len()).collect();
        StreamModels::new(&counts, self.translations.len())
    }

    /// The base + residual with the fewest estimated bits. Candidates are tried cheapest
    /// side information first, and the search stops at one that needs no residual.
    fn encode_joint(&self, j: usize, original: &[Quat], tail: Option<&Tail>) -> JointChoice {
        let joint = &self.joints[j];
        let threshold = self.thresholds[j];
        let decode = |q: Quat| joint.decoded(q, self.to_radians);
        let (frame, decoding) = (joint.euler_frame(), Decoding::of_dofs(joint.dofs()));
        let n = original.len();
        let primitives = self.joint_primitives(j);
        let normal = resample(original, NORMALISED_FRAMES);
        let normal: Primitive = std::array::from_fn(|f| normal[f]);
        let index_bits = (primitives.len() as f64).log2().max(0.0);
        // (base, estimated side bits); the side estimates only rank the candidates.
        let mut candidates: Vec<(Base, f64)> = Vec::new();
        if tail.is_some() {
            candidates.push((Base::Hold, 1.0));
            candidates.push((Base::Continue, 2.0));
            if let Some(k) = nearest(&self.relative[j], &base::relative(&normal)) {
                candidates.push((Base::Anchored(k), 3.0 + index_bits));
            }
        }
        if let Some(k) = nearest(primitives, &normal) {
            candidates.push((Base::Primitive(k), 3.0 + index_bits));
        }
        let constant = Base::constant_for(original);
        if let Base::Constant(components) = &constant {
            candidates.push((constant, 4.0 + residual::estimated_bits(components)));
        }
        let mut best: Option<(f64, Base, Vec<Quat>, Option<Residual>)> = None;
        for (base, side_bits) in candidates {
            if best.as_ref().is_some_and(|b| side_bits >= b.0) {
                continue;
            }
            let rotations = base.rotations(n, primitives, tail);
            let residual = residual::encode(&Target::new(
                original, &rotations, threshold, frame, &decode, decoding,
            ));
            let bits = side_bits + residual.as_ref().map_or(0.0, |r| r.1);
            let done = residual.is_none();
            if best.as_ref().is_none_or(|b| bits < b.0) {
                best = Some((bits, base, rotations, residual.map(|r| r.0)));
            }
            if done {
                break;
            }
        }
        let (_, base, rotations, residual) = best.expect("the constant base is always a candidate");
        let residual = residual.map(|r| {
            residual::prune(
                &Target::new(original, &rotations, threshold, frame, &decode, decoding),
                r,
            )
        });
        let rotations = match &residual {
            Some(r) => residual::reconstruct(&rotations, r, threshold, frame),
            None => rotations,
        };
        JointChoice { base, residual, tail: tail_of(&rotations) }
    }
}

/// The [`Tail`] a segment's decoded rotations leave the next one.
fn tail_of(rotations: &[Quat]) -> Tail {
    let n = rotations.len();
    [rotations[n.saturating_sub(2)], rotations[n - 1]]
}

struct PrimitivesDecoder {
    layout: Layout,
    settings: Settings,
    models: StreamModels,
    /// Each joint's tail from the previous segment (before smoothing, as the encoder saw it);
    /// empty before the first segment.
    tails: Vec<Tail>,
    /// Each joint's last rotation as output (after smoothing), where smoothing starts from.
    shown: Vec<Quat>,
    /// The first frame of the segment that must come next.
    next_frame: usize,
}

impl SegmentDecoder for PrimitivesDecoder {
    fn decode_segment(
        &mut self,
        first_frame: usize,
        frame_count: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>> {
        let n = frame_count;
        if n == 0 || n > self.settings.max_segment.max(MIN_SEGMENT_FRAMES) {
            return Err(Error::Corrupt {
                what: format!(
                    "primitives segment of {n} frames (at most {} allowed)",
                    self.settings.max_segment
                ),
            });
        }
        if first_frame != self.next_frame {
            return Err(Error::Unsupported {
                what: format!(
                    "primitives segments decode in order from the stream's start: the segment at frame {first_frame} was asked for, frame {} is next",
                    self.next_frame
                ),
            });
        }
        // Decode into copies and keep them only if the whole segment decodes, so a damaged
        // payload leaves the decoder where it was.
        let mut models = self.models.clone();
        let layout = &self.layout;
        let mut decoder = BinaryDecoder::new(payload);
        let mut choices = Vec::with_capacity(layout.joints.len());
        for (j, joint) in layout.joints.iter().enumerate() {
            let has_tail = self.tails.get(j).is_some();
            choices.push(models.decode_joint(&mut decoder, j, has_tail, &joint.name)?);
        }
        let residuals = choices
            .iter()
            .map(|(_, shift)| {
                shift.map(|s| models.residuals.decode(&mut decoder, s, n)).transpose()
            })
            .collect::<Result<Vec<Option<Residual>>>>()?;
        let blocks: Vec<std::ops::Range<usize>> = root::blocks(n).collect();
        let mut exponents = Vec::with_capacity(blocks.len() * layout.translations.len());
        for _ in &blocks {
            for c in 0..layout.translations.len() {
                exponents.push(models.decode_exponent(&mut decoder, c, root::MAX_EXPONENT)?);
            }
        }
        let translation = models.translation.decode(&mut decoder, n * layout.translations.len())?;
        check_complete(&decoder, payload.len(), "primitives segment")?;

        let mut samples = vec![0f32; n * layout.channels];
        let mut tails = Vec::with_capacity(layout.joints.len());
        let mut shown = Vec::with_capacity(layout.joints.len());
        let smooth_from = if self.settings.smooth { self.shown.as_slice() } else { &[] };
        for (j, ((joint, (base, _)), residual)) in
            layout.joints.iter().zip(&choices).zip(&residuals).enumerate()
        {
            let base = base.rotations(n, layout.joint_primitives(j), self.tails.get(j));
            let mut rotations = match residual {
                Some(residual) => residual::reconstruct(
                    &base,
                    residual,
                    layout.thresholds[j],
                    joint.euler_frame(),
                ),
                None => base,
            };
            tails.push(tail_of(&rotations));
            if let Some(previous) = smooth_from.get(j) {
                smoothing::smooth_join(&mut [*previous], &mut rotations, smoothing::WINDOW);
            }
            for (f, q) in rotations.iter().enumerate() {
                joint.write(
                    *q,
                    &mut samples[f * layout.channels..(f + 1) * layout.channels],
                    layout.to_radians,
                );
            }
            shown.push(rotations[n - 1]);
        }
        let mut values = translation.iter().copied();
        for (b, block) in blocks.iter().enumerate() {
            for (c, &channel) in layout.translations.iter().enumerate() {
                let coded = root::Block {
                    exponent: exponents[b * layout.translations.len() + c],
                    coefficients: values.by_ref().take(block.len()).collect(),
                };
                for (f, v) in block.clone().zip(root::decode_block(&coded)) {
                    samples[f * layout.channels + channel] = v as f32;
                }
            }
        }
        self.models = models;
        self.tails = tails;
        self.shown = shown;
        self.next_frame = first_frame + n;
        Ok(samples)
    }
}
