//! `bounded` — wavelet coding under a guaranteed joint-position error bound.
//!
//! The knob is `bound_cm`: no joint (end sites included) of any decoded frame is further
//! than that from its original world position. The bound is on joint positions, not on
//! ACL's 3 cm virtual-vertex shell; `eval` reports both (`vtx_err_max_cm`).
//!
//! Per segment of at most `segment_seconds` (one second by default, so any second decodes on
//! its own for seeking, streaming and the crowd view):
//! 1. rotation channels are unwrapped over the clip (as in `wavelet`); every channel of the
//!    segment is extended symmetrically to the next power of two and transformed down to one
//!    approximation coefficient by the (6, 4) interpolating wavelet ([`segment_layout`],
//!    [`Interpolating`]; streams of layout version 1 used CDF 9/7 and still decode);
//! 2. every coefficient is quantised with a dead zone, channel `c` of joint `j` with the step
//!    `2^((e + 4·o_j)/8) cm · scale_c` ([`channel_scales`]): `scale_c` turns centimetres of
//!    motion at the far end of what the channel moves into channel units, so one exponent
//!    spends error evenly over the body instead of by channel units;
//! 3. closed loop: the encoder decodes what it would write and runs forward kinematics on it.
//!    `e` is the largest exponent with all offsets `o_j` = 0 whose decoded segment keeps every
//!    joint of every frame within the bound (bracketed, then bisected); then, from the root
//!    down, each joint's offset `o_j` is raised while the bound still holds — limbs far from
//!    the segment's worst chain get coarser steps. Before its offset is raised, each joint
//!    below the root is quantised against its parent's *decoded* rotation: its angles
//!    re-derived so that its world rotation is the original one ([`Decoded::compensate`]),
//!    where that keeps the bound. Then, in passes, every nonzero coefficient
//!    of each channel's finest bands is moved one step towards zero where the bound still
//!    holds, so the frames the worst ones leave below the bound are spent too; in the
//!    coarser bands only where the bytes saved pay for the error added; descent and trade
//!    run [`ROUNDS`] times. Error adds up along the hierarchy, so only checking the decoded
//!    positions makes the bound hold;
//! 4. the quantised coefficients are run-length and context coded by [`crate::entropy`],
//!    band by band ([`coding_order`]).
//!
//! With `weighting=thesis` each joint has its own tolerance ([`Tolerance`]), the thesis's
//! body-part and chain-depth scores turned into tighter bounds for the legs and chain tops.
//!
//! Segment payload: `e` as one signed byte; the offsets `o_j` of the joints that have
//! channels, in skeleton order, two nibbles to a byte (low first); the coefficients. The
//! parameter blob is the layout version alone: the scales follow from the skeleton block.
//!
//! What was measured and not kept is in `bounded.md`.

use super::params::{ParamKind, ParamSpec, Params};
use super::primitives::quaternion_motion::RotatingJoint;
use super::slice_layout::SliceLayout;
use super::spiht::allocation::BodyScores;
use super::spiht::chains::Chains;
use super::{Capabilities, Codec, CodecInfo, Encoded, KnobScale, Resources, SegmentDecoder};
use crate::bitstream::bytes::ByteReader;
use crate::bitstream::container::{Segment, StreamHeader};
use crate::entropy::{decode_nonzero_coefficients, encode_coefficients, MAX_COEFFICIENTS};
use crate::error::{Error, Result};
use crate::model::rotation::{add, length, sub};
use crate::model::{Clip, Kinematics, Quat, Skeleton};
use crate::transform::{self, unwrap, Cdf97, Interpolating, Wavelet};

/// Version of this codec's parameter blob and segment layout: 2 transforms with
/// [`Interpolating`]. Version 1, the same layout transformed with CDF 9/7, still decodes
/// ([`wavelet_of`]).
const LAYOUT_VERSION: u8 = 2;
/// Steps are `2^(e / STEP_RESOLUTION)` cm.
const STEP_RESOLUTION: f64 = 8.0;
/// Smallest and largest step exponents: 0.004 cm … 2^15.9 cm. The smallest keeps every
/// quantised value of a real clip far inside `i32` and reaches every bound the knob allows.
const EXPONENT_RANGE: (i32, i32) = (-64, 127);
/// A joint's step offset counts in units of this many exponent steps (half octaves), up to
/// [`MAX_OFFSET`] (one nibble).
const OFFSET_UNIT: i32 = 4;
const MAX_OFFSET: u8 = 15;
/// After the steps are chosen, the nonzero coefficients of each channel's detail bands above
/// this frequency are moved towards zero, one step at a time and wherever the bound still
/// holds ([`Decoded::shrink`]): a segment's steps are set by its worst frames, and this spends
/// the bound the other frames leave. Lower bands move more frames each, and the mean error
/// rose more than the bytes fell (`bounded.md`; the finest 3 bands at 120 fps, 2 at 60).
const SHRUNK_ABOVE_HZ: f64 = 7.5;
/// Passes of that descent; it stops earlier when a pass changes nothing. The last of these
/// passes gain well under 1 % (`bounded.md`).
const MAX_SHRINK_PASSES: usize = 12;
/// Then the coarser bands' values are traded ([`Decoded::trade`]): one moved a step towards
/// zero if the bound holds and it adds at most this × the bound of joint error, summed over
/// the joints and frames it moves, per bit its shorter code saves (an exchange rate near the
/// codec's own: measured best among 0.1–1, `bounded.md`).
const TRADE_PER_BIT: f64 = 0.3;
/// The descent and the trade run this many times: the trade's moves (some of which lower the
/// error) leave room for more descent. A third round gained under 1 % (`bounded.md`).
const ROUNDS: usize = 2;
/// A joint's angles re-derived against its decoded parent ([`Decoded::compensate`]) differ from
/// the original ones by the parent's error, at most a few degrees at the loosest bounds; a
/// difference past this is the Euler decomposition taking its other branch (about π away),
/// not a correction, and that frame keeps the original angles.
const MAX_COMPENSATION_RAD: f64 = 0.5;
/// Dead-zone rounding offset: a coefficient becomes nonzero from `(0.5 + DEAD_ZONE) · step`.
const DEAD_ZONE: f64 = 0.1;
/// Rotation channels of joints that move less than this (a finger, a toe tip) are scaled as
/// if they moved a point this far, so their angles are not left unbounded — ACL's virtual
/// vertices sit at the same 3 cm.
const MIN_REACH_CM: f64 = 3.0;
/// The encoder keeps this much of the bound in reserve for the f32 rounding of positions
/// that `eval` and viewers do after it.
const BOUND_MARGIN: f64 = 1e-4;

pub struct BoundedCodec;

impl Codec for BoundedCodec {
    fn info(&self) -> CodecInfo {
        CodecInfo {
            name: "bounded",
            description: "(6, 4) interpolating wavelet per channel in one-second segments, steps scaled by limb reach, the step chosen in closed loop so that no joint of any frame moves further than the bound.",
            knob: "bound_cm",
            knob_scale: KnobScale::Log,
            capabilities: Capabilities { embedded: false, needs_database: false, sequential: false, error_bound: true },
            params: vec![
                ParamSpec {
                    name: "bound_cm",
                    kind: ParamKind::Number { default: 1.0, min: 0.02, max: 50.0, step: 0.01, integer: false },
                    description: "Largest allowed distance of any decoded joint from its original position, in cm.",
                },
                ParamSpec {
                    name: "weighting",
                    kind: ParamKind::Choice { default: "none", choices: vec!["none", "thesis"] },
                    description: "`none`: every joint within the bound. `thesis`: joint j within bound × S_min / S_j, S_j the thesis's body-part × chain-depth score (eq. 6.2; legs and chain starts held tighter).",
                },
                ParamSpec {
                    name: "segment_seconds",
                    kind: ParamKind::Number { default: 1.0, min: 0.05, max: 10.0, step: 0.05, integer: false },
                    description: "Length of each independently decodable segment, in seconds of motion.",
                },
            ],
        }
    }

    fn encode(&self, clip: &Clip, params: &Params, _resources: &Resources) -> Result<Encoded> {
        let bound_cm = params.number("bound_cm")?;
        let segment_frames =
            ((params.number("segment_seconds")? * clip.motion.frame_rate).round() as usize).max(1);
        let shape = ChannelShape::new(&clip.skeleton, wavelet_of(&[LAYOUT_VERSION])?);
        let tree = Hierarchy::new(&clip.skeleton)?;
        let channels = unwrap::unwrapped_channels(clip)?;
        let tolerance = Tolerance::new(
            &clip.skeleton,
            bound_cm,
            Weighting::parse(params.choice("weighting")?)?,
        );
        let (frames, width) = (clip.motion.frame_count(), shape.channels());
        let segments = (0..frames)
            .step_by(segment_frames)
            .map(|first| {
                let len = segment_frames.min(frames - first);
                let original = &clip.motion.data[first * width..(first + len) * width];
                let slices: Vec<&[f64]> =
                    channels.iter().map(|ch| &ch[first..first + len]).collect();
                let payload = SegmentEncoder::new(&shape, &tree, &tolerance, &slices, original)
                    .encode(shrunk_levels(clip.motion.frame_rate))?;
                Ok(Segment { first_frame: first as u32, frame_count: len as u32, payload })
            })
            .collect::<Result<_>>()?;
        // The blob is the layout version alone (module docs).
        Ok(Encoded { params: vec![LAYOUT_VERSION], segments })
    }

    fn decoder(
        &self,
        skeleton: &Skeleton,
        header: &StreamHeader,
        _resources: &Resources,
    ) -> Result<Box<dyn SegmentDecoder>> {
        let wavelet = wavelet_of(&header.params)?;
        Ok(Box::new(BoundedDecoder { shape: ChannelShape::new(skeleton, wavelet) }))
    }
}

/// What the encoder and decoder both derive from the skeleton.
struct ChannelShape {
    rotation: Vec<bool>,
    /// Per channel, the index of its joint among the joints that have channels (the joint's
    /// step offset in [`Steps`]).
    slot: Vec<usize>,
    slots: usize,
    /// The channels of each slot's joint (consecutive in a frame).
    slot_channels: Vec<std::ops::Range<usize>>,
    scales: Vec<f64>,
    half_turn: f64,
    /// The stream's transform ([`wavelet_of`]).
    wavelet: &'static dyn Wavelet,
}

impl ChannelShape {
    fn new(skeleton: &Skeleton, wavelet: &'static dyn Wavelet) -> ChannelShape {
        let channels = skeleton.channels();
        let mut slot = Vec::with_capacity(channels.len());
        let mut slot_channels: Vec<std::ops::Range<usize>> = Vec::new();
        for (i, c) in channels.iter().enumerate() {
            match slot_channels.last_mut() {
                Some(range) if channels[i - 1].joint == c.joint => range.end = i + 1,
                _ => slot_channels.push(i..i + 1),
            }
            slot.push(slot_channels.len() - 1);
        }
        ChannelShape {
            rotation: channels.iter().map(|c| c.kind.is_rotation()).collect(),
            slot,
            slots: slot_channels.len(),
            slot_channels,
            scales: channel_scales(skeleton),
            half_turn: skeleton.angle_unit.half_turn(),
            wavelet,
        }
    }

    fn channels(&self) -> usize {
        self.rotation.len()
    }

    /// Step of channel `c` in channel units.
    fn delta(&self, steps: &Steps, c: usize) -> f64 {
        let exponent = steps.base + OFFSET_UNIT * i32::from(steps.offsets[self.slot[c]]);
        (exponent as f64 / STEP_RESOLUTION).exp2() * self.scales[c]
    }

    /// The coefficients of one channel's segment `signal`: extended to the layout's power of two
    /// and transformed with the stream's wavelet.
    fn analyse(&self, layout: SliceLayout, signal: &[f64]) -> Vec<f64> {
        let mut coefficients = layout.extend(signal);
        transform::forward(self.wavelet, &mut coefficients, layout.levels);
        coefficients
    }

    /// Quantises `coefficients`, the coefficients of `channels` one channel after another, with
    /// `steps` into the same channels of `quantised` (every channel's).
    fn quantise(
        &self,
        steps: &Steps,
        layout: SliceLayout,
        channels: std::ops::Range<usize>,
        coefficients: &[f64],
        quantised: &mut [i32],
    ) {
        let span = &mut quantised[channels.start * layout.padded..channels.end * layout.padded];
        for ((c, values), out) in channels
            .zip(coefficients.chunks_exact(layout.padded))
            .zip(span.chunks_exact_mut(layout.padded))
        {
            let delta = self.delta(steps, c);
            for (q, &v) in out.iter_mut().zip(values) {
                let level = (v.abs() / delta + 0.5 - DEAD_ZONE).floor().max(0.0);
                *q = (level.min(i32::MAX as f64) as i32) * if v < 0.0 { -1 } else { 1 };
            }
        }
    }

    /// Decoded samples (`frame_count × channels`, row-major) of quantised coefficients coded
    /// with `steps`: the decoder's output, and what the encoder verifies. Every channel is
    /// transformed at once, frame-major, which gives each channel exactly the bits
    /// [`Self::reconstruct_column`] gives it ([`transform::inverse_lanes`]).
    fn reconstruct(
        &self,
        quantised: &[i32],
        steps: &Steps,
        layout: SliceLayout,
    ) -> Result<Vec<f32>> {
        let channels = self.channels();
        let mut rows = vec![0f64; layout.padded * channels];
        for (c, coefficients) in quantised.chunks_exact(layout.padded).enumerate() {
            let delta = self.delta(steps, c);
            for (k, &q) in coefficients.iter().enumerate() {
                rows[k * channels + c] = q as f64 * delta;
            }
        }
        self.synthesize(rows, layout)
    }

    /// Decoded samples from the dequantised coefficients of every channel as rows (row `k`
    /// holds coefficient `k` of each channel).
    fn synthesize(&self, mut rows: Vec<f64>, layout: SliceLayout) -> Result<Vec<f32>> {
        let channels = self.channels();
        if channels == 0 {
            return Ok(Vec::new());
        }
        transform::inverse_lanes(self.wavelet, &mut rows, channels, layout.levels);
        let mut samples = Vec::with_capacity(layout.len * channels);
        for row in rows[..layout.len * channels].chunks_exact(channels) {
            // Most rows need no wrap: test them all at once, then convert without a branch.
            let inside = |(v, &rotation): (&f64, &bool)| !rotation || self.inside(*v);
            if row.iter().zip(&self.rotation).all(inside) {
                samples.extend(row.iter().map(|&v| v as f32));
            } else {
                for (c, &v) in row.iter().enumerate() {
                    samples.push(self.sample(c, v)?);
                }
            }
        }
        Ok(samples)
    }

    /// Channel `c` of [`Self::reconstruct`] as one column of `layout.len` values (`signal` is
    /// scratch of `layout.padded` values): what the encoder re-decodes when it changes one joint.
    fn reconstruct_column(
        &self,
        c: usize,
        quantised: &[i32],
        steps: &Steps,
        layout: SliceLayout,
        signal: &mut [f64],
        column: &mut [f32],
    ) -> Result<()> {
        let delta = self.delta(steps, c);
        let coefficients = &quantised[c * layout.padded..(c + 1) * layout.padded];
        for (v, &q) in signal.iter_mut().zip(coefficients) {
            *v = q as f64 * delta;
        }
        transform::inverse(self.wavelet, signal, layout.levels);
        for (out, &v) in column.iter_mut().zip(&signal[..layout.len]) {
            *out = self.sample(c, v)?;
        }
        Ok(())
    }

    /// Whether an angle lies in the file's range.
    fn inside(&self, angle: f64) -> bool {
        (-self.half_turn..self.half_turn).contains(&angle)
    }

    /// A decoded value of channel `c` as the clip stores it: angles outside the file's range
    /// wrapped back into it (the wrap is slow, and most angles are inside).
    fn sample(&self, c: usize, mut v: f64) -> Result<f32> {
        if self.rotation[c] && !self.inside(v) {
            unwrap::wrap(std::slice::from_mut(&mut v), 2.0 * self.half_turn, -self.half_turn)?;
        }
        Ok(v as f32)
    }
}

/// The skeleton's tree as the encoder's closed loop walks it: which joints a joint's
/// channels move, and each joint's world pose from its parent's, exactly as
/// [`Kinematics::pose`] does it. The decoder needs none of it.
struct Hierarchy {
    kinematics: Kinematics,
    to_radians: f64,
    parents: Vec<Option<usize>>,
    /// Per joint, itself and every joint below it, parents before children.
    subtrees: Vec<Vec<usize>>,
    /// The joint of each slot.
    slot_joint: Vec<usize>,
    /// Per joint, its rotation channels as [`Decoded::compensate`] re-derives them (`None`
    /// without rotation channels, and for every joint of a skeleton that repeats a rotation
    /// axis, which is then coded without that step).
    rotating: Vec<Option<RotatingJoint>>,
}

impl Hierarchy {
    fn new(skeleton: &Skeleton) -> Result<Hierarchy> {
        // First: it refuses a joint listed before its parent, so the walk up below ends.
        let kinematics = Kinematics::new(skeleton)?;
        let joints = &skeleton.joints;
        let parents: Vec<Option<usize>> = joints.iter().map(|j| j.parent).collect();
        let below = |k: usize, j: usize| {
            let mut at = Some(k);
            while let Some(a) = at {
                if a == j {
                    return true;
                }
                at = parents[a];
            }
            false
        };
        let subtrees = (0..joints.len())
            .map(|j| (j..joints.len()).filter(|&k| below(k, j)).collect())
            .collect();
        let slot_joint = joints
            .iter()
            .enumerate()
            .filter(|(_, j)| !j.channels.is_empty())
            .map(|(i, _)| i)
            .collect();
        let mut rotating: Vec<Option<RotatingJoint>> = vec![None; joints.len()];
        for r in RotatingJoint::all(skeleton).unwrap_or_default() {
            let j = r.joint;
            rotating[j] = Some(r);
        }
        Ok(Hierarchy {
            kinematics,
            to_radians: skeleton.angle_unit.to_radians(),
            parents,
            subtrees,
            slot_joint,
            rotating,
        })
    }

    /// World rotation and position of a joint from its local rotation and vector and its
    /// parent's world pose.
    fn world(parent: Option<(Quat, [f64; 3])>, local: Quat, vector: [f64; 3]) -> (Quat, [f64; 3]) {
        match parent {
            Some((rotation, position)) => {
                (rotation.compose(local).normalized(), add(position, rotation.rotate(vector)))
            }
            None => (local.normalized(), vector),
        }
    }
}

/// Per channel, the channel units that move the farthest point the channel drives by 1 cm:
/// for a rotation, 1 / (reach in cm × radians per unit) with the reach of everything below
/// the joint ([`Skeleton::limb_lengths`], at least [`MIN_REACH_CM`]); for a translation,
/// 1 / (cm per length unit). An error of `s · scale` in every channel moves each joint by
/// about `s` per channel above it.
pub fn channel_scales(skeleton: &Skeleton) -> Vec<f64> {
    let reach = skeleton.limb_lengths();
    let to_radians = skeleton.angle_unit.to_radians();
    skeleton
        .channels()
        .iter()
        .map(|c| {
            if c.kind.is_rotation() {
                1.0 / ((reach[c.joint] * skeleton.unit_cm).max(MIN_REACH_CM) * to_radians)
            } else {
                1.0 / skeleton.unit_cm
            }
        })
        .collect()
}

/// How the bound is spread over the joints (the `weighting` parameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Weighting {
    None,
    Thesis,
}

impl Weighting {
    fn parse(name: &str) -> Result<Weighting> {
        match name {
            "none" => Ok(Weighting::None),
            "thesis" => Ok(Weighting::Thesis),
            other => Err(Error::parameter("weighting", format!("unknown weighting `{other}`"))),
        }
    }
}

/// How far each decoded joint may be from its original: the knob's bound, or with
/// [`Weighting::Thesis`] the bound × S_min / S_j, where S_j is the thesis's body-part score
/// (legs 1, the rest 0.5, Table 6.3) times its chain-depth factor (h − d + 1)/(h + 1)
/// (eq. 6.2; end sites count as their chain's deepest joint, the root as a torso chain
/// start). The least important joints get the whole bound, so it still holds everywhere.
struct Tolerance {
    bound_cm: f64,
    /// The bound in file units.
    bound: f64,
    /// Per joint, in file units, less the reserve for f32 rounding ([`BOUND_MARGIN`]).
    joints: Vec<f64>,
}

impl Tolerance {
    fn new(skeleton: &Skeleton, bound_cm: f64, weighting: Weighting) -> Tolerance {
        let limit = bound_cm * (1.0 - BOUND_MARGIN) / skeleton.unit_cm;
        let scores = match weighting {
            Weighting::None => vec![1.0; skeleton.joints.len()],
            Weighting::Thesis => {
                let chains = Chains::of(skeleton);
                (0..skeleton.joints.len())
                    .map(|j| {
                        let h = chains.height[chains.chain[j]] as f64;
                        let d = (chains.depth[j] as f64).min(h);
                        BodyScores::THESIS.of(chains.part[j]) * (h - d + 1.0) / (h + 1.0)
                    })
                    .collect()
            }
        };
        let least = scores.iter().cloned().fold(f64::INFINITY, f64::min);
        let joints = scores.iter().map(|s| limit * least / s).collect();
        Tolerance { bound_cm, bound: bound_cm / skeleton.unit_cm, joints }
    }
}

/// A segment's steps: channel `c` of the joint in slot `j` has the step
/// `2^((base + OFFSET_UNIT · offsets[j]) / STEP_RESOLUTION)` cm `· scale_c`.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Steps {
    base: i32,
    offsets: Vec<u8>,
}

impl Steps {
    /// Exponent byte, then the offsets two to a byte (low nibble first).
    fn write(&self, out: &mut Vec<u8>) {
        out.push(self.base as i8 as u8);
        out.extend(self.offsets.chunks(2).map(|p| p[0] | p.get(1).map_or(0, |&h| h << 4)));
    }

    fn read(reader: &mut ByteReader, slots: usize) -> Result<Steps> {
        let base = reader.u8("bounded step exponent")? as i8 as i32;
        let (min, max) = EXPONENT_RANGE;
        if !(min..=max).contains(&base) {
            return Err(Error::Corrupt {
                what: format!("bounded step exponent {base} out of range"),
            });
        }
        let packed = reader.raw(slots.div_ceil(2), "bounded step offsets")?;
        let offsets = (0..slots).map(|j| (packed[j / 2] >> (4 * (j % 2))) & 0x0f).collect();
        Ok(Steps { base, offsets })
    }
}

/// One segment's transform and the closed-loop choice of its step.
struct SegmentEncoder<'a> {
    shape: &'a ChannelShape,
    tree: &'a Hierarchy,
    tolerance: &'a Tolerance,
    layout: SliceLayout,
    /// The segment's channels (rotations unwrapped), as transformed.
    slices: &'a [&'a [f64]],
    /// Coefficients of every channel ([`ChannelShape::wavelet`]), channel after channel.
    coefficients: Vec<f64>,
    /// World joint positions of the original frames, frame after frame, file units.
    original: Vec<[f64; 3]>,
    /// World joint rotations of the original frames, as `original`.
    original_rotations: Vec<Quat>,
}

impl<'a> SegmentEncoder<'a> {
    fn new(
        shape: &'a ChannelShape,
        tree: &'a Hierarchy,
        tolerance: &'a Tolerance,
        slices: &'a [&'a [f64]],
        original_samples: &[f32],
    ) -> Self {
        let len = slices.first().map_or(0, |s| s.len());
        let layout = segment_layout(len).expect("a clip's segment length fits usize");
        let coefficients = slices.iter().flat_map(|slice| shape.analyse(layout, slice)).collect();
        let (mut original, mut original_rotations) = (Vec::new(), Vec::new());
        for frame in original_samples.chunks_exact(shape.channels().max(1)) {
            let pose = tree.kinematics.pose(frame, tree.to_radians);
            original.extend(pose.positions);
            original_rotations.extend(pose.rotations);
        }
        SegmentEncoder {
            shape,
            tree,
            tolerance,
            layout,
            slices,
            coefficients,
            original,
            original_rotations,
        }
    }

    fn quantise(&self, steps: &Steps) -> Vec<i32> {
        let mut quantised = vec![0; self.coefficients.len()];
        let all = 0..self.shape.channels();
        self.shape.quantise(steps, self.layout, all, &self.coefficients, &mut quantised);
        quantised
    }

    /// The quantised coefficients with `steps` if their decoded frames keep every joint
    /// within its tolerance.
    fn within(&self, steps: &Steps) -> Result<Option<Vec<i32>>> {
        let quantised = self.quantise(steps);
        let samples = self.shape.reconstruct(&quantised, steps, self.layout)?;
        let joints = self.tree.kinematics.joint_count();
        let limits = &self.tolerance.joints;
        for (f, frame) in samples.chunks_exact(self.shape.channels().max(1)).enumerate() {
            let pose = self.tree.kinematics.pose(frame, self.tree.to_radians);
            let original = &self.original[f * joints..(f + 1) * joints];
            let errors = pose.positions.iter().zip(original).map(|(&p, &o)| length(sub(p, o)));
            if errors.zip(limits).any(|(e, &limit)| e > limit) {
                return Ok(None);
            }
        }
        Ok(Some(quantised))
    }

    /// The payload with the coarsest steps found that keep the bound: the largest common
    /// exponent (bracketed from the bound itself in octave jumps, then bisected), then each
    /// joint's offset raised while the bound still holds, root first (measured better than
    /// leaves first, `bounded.md`), each joint first quantised against its parent's decoded
    /// rotation where that holds it ([`Decoded::compensate`]); then, [`ROUNDS`] times, the
    /// finest bands' coefficients moved towards zero where it still holds
    /// ([`Decoded::shrink`]) and the coarser bands' where that pays ([`Decoded::trade`]). Only
    /// what passed is written.
    fn encode(&self, shrunk_levels: usize) -> Result<Vec<u8>> {
        let bound_cm = self.tolerance.bound_cm;
        let (min, max) = EXPONENT_RANGE;
        let slots = self.shape.slots;
        let at = |base: i32| Steps { base, offsets: vec![0; slots] };
        let start = ((STEP_RESOLUTION * bound_cm.log2()).round() as i32).clamp(min, max);
        let (mut pass, mut fail);
        let mut jump = STEP_RESOLUTION as i32;
        if let Some(q) = self.within(&at(start))? {
            pass = (at(start), q);
            fail = max + 1;
            while pass.0.base < max {
                let next = at((pass.0.base + jump).min(max));
                match self.within(&next)? {
                    Some(q) => pass = (next, q),
                    None => {
                        fail = next.base;
                        break;
                    }
                }
                jump *= 2;
            }
        } else {
            fail = start;
            loop {
                if fail == min {
                    return Err(Error::Unsupported {
                        what: format!("bounded: no step reaches the bound of {bound_cm} cm"),
                    });
                }
                let next = at((fail - jump).max(min));
                if let Some(q) = self.within(&next)? {
                    pass = (next, q);
                    break;
                }
                fail = next.base;
                jump *= 2;
            }
        }
        while fail - pass.0.base > 1 {
            let mid = at(pass.0.base + (fail - pass.0.base) / 2);
            match self.within(&mid)? {
                Some(q) => pass = (mid, q),
                None => fail = mid.base,
            }
        }
        let mut best = Decoded::new(self, pass.0, pass.1)?;
        for slot in 0..slots {
            best.compensate(self, slot)?;
            while best.steps.offsets[slot] < MAX_OFFSET
                && best.steps.base + OFFSET_UNIT * i32::from(best.steps.offsets[slot] + 1) <= max
            {
                if !best.coarsen(self, slot)? {
                    break;
                }
            }
        }
        for _ in 0..ROUNDS {
            for _ in 0..MAX_SHRINK_PASSES {
                if !best.shrink(self, shrunk_levels)? {
                    break;
                }
            }
            best.trade(self, shrunk_levels + 1)?;
        }
        let pass = (best.steps, best.quantised);
        let mut payload = Vec::new();
        pass.0.write(&mut payload);
        let padded = self.layout.padded;
        let coded: Vec<i32> = coding_order(self.layout, self.shape.channels())
            .map(|(c, k)| pass.1[c * padded + k])
            .collect();
        payload.extend_from_slice(&encode_coefficients(&coded));
        Ok(payload)
    }
}

/// The best steps found so far for a segment, with their decoded frames and world poses
/// (frames × joints), so that a change to one joint's coefficients is checked by decoding
/// only the channels it changed and recomputing only the joints below it, in the frames that
/// moved.
struct Decoded {
    steps: Steps,
    quantised: Vec<i32>,
    /// What [`Self::coarsen`] quantises each channel from: the encoder's coefficients, or those
    /// [`Self::compensate`] re-derived. Both run before the descent, which moves `quantised`
    /// away from these on purpose (a later requantisation would undo it).
    coefficients: Vec<f64>,
    samples: Vec<f32>,
    locals: Vec<Quat>,
    vectors: Vec<[f64; 3]>,
    world: Vec<(Quat, [f64; 3])>,
}

impl Decoded {
    fn new(encoder: &SegmentEncoder, steps: Steps, quantised: Vec<i32>) -> Result<Decoded> {
        let (shape, tree) = (encoder.shape, encoder.tree);
        let samples = shape.reconstruct(&quantised, &steps, encoder.layout)?;
        let joints = tree.kinematics.joint_count();
        let frames = encoder.layout.len;
        let (mut locals, mut vectors, mut world) = (
            Vec::with_capacity(frames * joints),
            Vec::with_capacity(frames * joints),
            Vec::with_capacity(frames * joints),
        );
        for frame in samples.chunks_exact(shape.channels().max(1)) {
            let first = world.len();
            for j in 0..joints {
                let local = tree.kinematics.local_rotation(j, frame, tree.to_radians);
                let vector = tree.kinematics.local_translation(j, frame);
                let parent = tree.parents[j].map(|p| world[first + p]);
                locals.push(local);
                vectors.push(vector);
                world.push(Hierarchy::world(parent, local, vector));
            }
        }
        let coefficients = encoder.coefficients.clone();
        Ok(Decoded { steps, quantised, coefficients, samples, locals, vectors, world })
    }

    /// Raises the step offset of `slot` by one if every joint it moves stays within
    /// its tolerance in every frame; tells whether it did.
    fn coarsen(&mut self, encoder: &SegmentEncoder, slot: usize) -> Result<bool> {
        let mut steps = self.steps.clone();
        steps.offsets[slot] += 1;
        let coarser = steps.clone();
        let channels = encoder.shape.slot_channels[slot].clone();
        let padded = encoder.layout.padded;
        let targets = self.coefficients[channels.start * padded..channels.end * padded].to_vec();
        let quantise = |quantised: &mut [i32]| {
            encoder.shape.quantise(&coarser, encoder.layout, channels.clone(), &targets, quantised)
        };
        self.try_change(encoder, slot, channels.clone(), Some(steps), quantise, f64::INFINITY)
    }

    /// Closed loop through the hierarchy: re-derives the rotation angles of `slot`'s joint
    /// against its parent's *decoded* world rotation, frame by frame, so that its world rotation
    /// is the original one as far as its DOFs allow ([`RotatingJoint::project`]), and keeps them,
    /// quantised with the current steps, if every joint it moves stays within its tolerance.
    /// The parent's error then moves the joints below as a whole instead of turning them with
    /// it (lever arms down to the bone instead of the whole limb). Tells whether it kept them.
    fn compensate(&mut self, encoder: &SegmentEncoder, slot: usize) -> Result<bool> {
        let (shape, tree, layout) = (encoder.shape, encoder.tree, encoder.layout);
        let joint = tree.slot_joint[slot];
        let (Some(parent), Some(rotating)) = (tree.parents[joint], &tree.rotating[joint]) else {
            return Ok(false);
        };
        let (joints, padded, to_radians) =
            (tree.kinematics.joint_count(), layout.padded, tree.to_radians);
        let channels = shape.slot_channels[slot].clone();
        let mut targets =
            self.coefficients[channels.start * padded..channels.end * padded].to_vec();
        let mut series: Vec<Vec<f64>> =
            rotating.channels().iter().map(|&c| encoder.slices[c].to_vec()).collect();
        for f in 0..layout.len {
            let parent_rotation = self.world[f * joints + parent].0;
            let local =
                parent_rotation.conjugate().compose(encoder.original_rotations[f * joints + joint]);
            let change: Vec<f64> = rotating
                .channels()
                .iter()
                .zip(rotating.project(local))
                .map(|(&c, angle)| {
                    let d = angle - encoder.slices[c][f] * to_radians;
                    d - (d / std::f64::consts::TAU).round() * std::f64::consts::TAU
                })
                .collect();
            if change.iter().all(|d| d.abs() <= MAX_COMPENSATION_RAD) {
                for (values, d) in series.iter_mut().zip(change) {
                    values[f] += d / to_radians;
                }
            }
        }
        for (&c, values) in rotating.channels().iter().zip(series) {
            let at = (c - channels.start) * padded;
            targets[at..at + padded].copy_from_slice(&shape.analyse(layout, &values));
        }
        let steps = self.steps.clone();
        let quantise = |quantised: &mut [i32]| {
            shape.quantise(&steps, layout, channels.clone(), &targets, quantised)
        };
        if !self.try_change(encoder, slot, channels.clone(), None, quantise, f64::INFINITY)? {
            return Ok(false);
        }
        self.coefficients[channels.start * padded..channels.end * padded].copy_from_slice(&targets);
        Ok(true)
    }

    /// One pass of the descent: each nonzero coefficient of each channel's finest `levels`
    /// detail bands moved one step towards zero where the bound still holds, joint after joint
    /// from the root. One step a pass, not as far as each will go, spreads the error over all
    /// of them (measured better, `bounded.md`). Tells whether anything moved.
    fn shrink(&mut self, encoder: &SegmentEncoder, levels: usize) -> Result<bool> {
        self.towards_zero(encoder, 1..=levels, |m| (m != 0).then_some(f64::INFINITY))
    }

    /// The Lagrangian step for the detail bands from `level` to the coarsest, where the bound
    /// alone would let the mean error rise faster than the bytes fall: each value whose
    /// shorter code saves bits moved one step towards zero if the bound holds and the summed
    /// joint error rises by at most [`TRADE_PER_BIT`] × the bound per bit saved.
    fn trade(&mut self, encoder: &SegmentEncoder, level: usize) -> Result<()> {
        let per_bit = TRADE_PER_BIT * encoder.tolerance.bound;
        let budget = |m| Some(bits_saved(m) * per_bit).filter(|&b| b > 0.0);
        self.towards_zero(encoder, level..=encoder.layout.levels, budget).map(drop)
    }

    /// Each coefficient of each channel's detail bands `levels` (1 = finest), joint after joint
    /// from the root, moved one step towards zero where [`Self::try_change`] keeps it with
    /// the budget `budget(magnitude)` gives (`None`: not tried). Tells whether any moved.
    fn towards_zero(
        &mut self,
        encoder: &SegmentEncoder,
        levels: std::ops::RangeInclusive<usize>,
        budget: impl Fn(u32) -> Option<f64>,
    ) -> Result<bool> {
        let (layout, mut moved) = (encoder.layout, false);
        for slot in 0..encoder.shape.slots {
            for c in encoder.shape.slot_channels[slot].clone() {
                for level in levels.clone().filter(|&l| l <= layout.levels) {
                    for k in detail_band(layout, level).map(|k| c * layout.padded + k) {
                        if let Some(budget) = budget(self.quantised[k].unsigned_abs()) {
                            let step = |q: &mut [i32]| q[k] -= q[k].signum();
                            moved |=
                                self.try_change(encoder, slot, c..c + 1, None, step, budget)?;
                        }
                    }
                }
            }
        }
        Ok(moved)
    }

    /// Applies `change` to the coefficients of `changed` (some or all of `slot`'s channels) and
    /// decodes them with `steps` (`None`: the current ones; else differing from them only in
    /// `slot`'s offset); keeps both if every joint the slot moves stays within its tolerance in every
    /// frame whose decoded values changed (no other frame can have moved) and their summed
    /// error rises by at most `budget` (file units; infinite: the bound alone decides), else
    /// puts the coefficients back. Tells whether it kept them.
    fn try_change(
        &mut self,
        encoder: &SegmentEncoder,
        slot: usize,
        changed: std::ops::Range<usize>,
        steps: Option<Steps>,
        change: impl FnOnce(&mut [i32]),
        budget: f64,
    ) -> Result<bool> {
        let (shape, layout, tree) = (encoder.shape, encoder.layout, encoder.tree);
        let (len, width) = (layout.len, shape.channels());
        let span = changed.start * layout.padded..changed.end * layout.padded;
        let saved = self.quantised[span.clone()].to_vec();
        change(&mut self.quantised);
        // The changed channels decoded anew, one column of `len` values each.
        let mut columns = vec![0f32; changed.len() * len];
        let mut signal = vec![0f64; layout.padded];
        for (column, c) in columns.chunks_exact_mut(len.max(1)).zip(changed.clone()) {
            let steps = steps.as_ref().unwrap_or(&self.steps);
            shape.reconstruct_column(c, &self.quantised, steps, layout, &mut signal, column)?;
        }
        let columns = &columns;
        let new =
            |f: usize| changed.clone().enumerate().map(move |(i, c)| (c, columns[i * len + f]));
        let differs = |f: &usize| new(*f).any(|(c, v)| v != self.samples[f * width + c]);
        let frames = match ((0..len).find(differs), (0..len).rev().find(differs)) {
            (Some(first), Some(last)) => first..last + 1,
            _ => 0..0,
        };
        let joint = tree.slot_joint[slot];
        let subtree = &tree.subtrees[joint];
        let joints = tree.kinematics.joint_count();
        let limits = &encoder.tolerance.joints;
        // New world poses of the subtree in those frames, frame after frame (subtree order),
        // and the joint's new local pose in each.
        let mut moved = Vec::with_capacity(subtree.len() * frames.len());
        let mut joint_locals = Vec::with_capacity(frames.len());
        let mut scratch = vec![(Quat::IDENTITY, [0.0; 3]); joints];
        let mut row = vec![0f32; width];
        let mut added = 0.0;
        let within = 'check: {
            for f in frames.clone() {
                let at = f * joints;
                row.copy_from_slice(&self.samples[f * width..(f + 1) * width]);
                new(f).for_each(|(c, v)| row[c] = v);
                let local = tree.kinematics.local_rotation(joint, &row, tree.to_radians);
                let vector = tree.kinematics.local_translation(joint, &row);
                joint_locals.push((local, vector));
                for &k in subtree {
                    let (local, vector, parent) = if k == joint {
                        (local, vector, tree.parents[k].map(|p| self.world[at + p]))
                    } else {
                        (
                            self.locals[at + k],
                            self.vectors[at + k],
                            tree.parents[k].map(|p| scratch[p]),
                        )
                    };
                    scratch[k] = Hierarchy::world(parent, local, vector);
                    let error = length(sub(scratch[k].1, encoder.original[at + k]));
                    if budget.is_finite() {
                        added +=
                            error - length(sub(self.world[at + k].1, encoder.original[at + k]));
                    }
                    if error > limits[k] {
                        break 'check false;
                    }
                    moved.push(scratch[k]);
                }
            }
            added <= budget
        };
        if !within {
            self.quantised[span].copy_from_slice(&saved);
            return Ok(false);
        }
        for (f, (poses, &local)) in
            frames.clone().zip(moved.chunks_exact(subtree.len()).zip(&joint_locals))
        {
            let at = f * joints;
            (self.locals[at + joint], self.vectors[at + joint]) = local;
            for (&k, &pose) in subtree.iter().zip(poses) {
                self.world[at + k] = pose;
            }
        }
        for f in frames {
            new(f).for_each(|(c, v)| self.samples[f * width + c] = v);
        }
        if let Some(steps) = steps {
            self.steps = steps;
        }
        Ok(true)
    }
}

/// Bits a value of magnitude `m` saves by moving one step towards zero, in the binarisation
/// of [`crate::entropy`] (Exp-Golomb of `m − 1` after a raw sign): its sign, its one-bit code
/// and about two for the zero run it splits when it becomes zero; two when `m` is a power of
/// two (the shorter code), none otherwise.
fn bits_saved(m: u32) -> f64 {
    match m {
        0 => 0.0,
        1 => 4.0,
        m if m.is_power_of_two() => 2.0,
        _ => 0.0,
    }
}

/// The transform of a stream with parameter blob `params` (its layout version): 1 CDF 9/7, 2
/// [`Interpolating`].
fn wavelet_of(params: &[u8]) -> Result<&'static dyn Wavelet> {
    match ByteReader::new(params).u8("bounded layout version")? {
        1 => Ok(&Cdf97),
        2 => Ok(&Interpolating),
        found => Err(match found {
            0 => Error::Corrupt { what: "bounded layout version 0".into() },
            _ => Error::FutureVersion { found: found.into(), supported: LAYOUT_VERSION.into() },
        }),
    }
}

/// How many of the finest detail bands lie above [`SHRUNK_ABOVE_HZ`] at `frame_rate` (band
/// `l` spans `frame_rate / 2^(l+1)` to `frame_rate / 2^l`); at least the finest.
fn shrunk_levels(frame_rate: f64) -> usize {
    (1..=30).take_while(|&l| frame_rate / 2f64.powi(l + 1) >= SHRUNK_ABOVE_HZ).count().max(1)
}

/// A segment of `len` frames extended to the next power of two and transformed down to one
/// approximation coefficient per channel: the approximation band holds absolute angles, the
/// costliest values, and every level that moves signal into detail bands makes them cheaper.
/// `None` when the power of two does not fit `usize` (a hostile frame count).
fn segment_layout(len: usize) -> Option<SliceLayout> {
    let padded = len.max(1).checked_next_power_of_two()?;
    Some(SliceLayout { len, padded, levels: padded.trailing_zeros() as usize, approx: 1 })
}

/// The order coefficients are entropy coded in: band by band from the approximation to the
/// finest detail, each band channel after channel, so the long zero runs of the fine bands
/// of every channel follow each other. Items are (channel, coefficient index).
fn coding_order(layout: SliceLayout, channels: usize) -> impl Iterator<Item = (usize, usize)> {
    bands(layout)
        .flat_map(move |band| (0..channels).flat_map(move |c| band.clone().map(move |k| (c, k))))
}

/// The coefficient indices of each band, approximation first, then detail from coarse to
/// fine (the Mallat layout of [`SliceLayout`]).
fn bands(layout: SliceLayout) -> impl Iterator<Item = std::ops::Range<usize>> {
    std::iter::once(0..layout.padded >> layout.levels)
        .chain((1..=layout.levels).rev().map(move |level| detail_band(layout, level)))
}

/// The coefficient indices of detail band `level` (1 = finest).
fn detail_band(layout: SliceLayout, level: usize) -> std::ops::Range<usize> {
    (layout.padded >> level)..(layout.padded >> (level - 1))
}

struct BoundedDecoder {
    shape: ChannelShape,
}

impl SegmentDecoder for BoundedDecoder {
    fn decode_segment(
        &mut self,
        _first_frame: usize,
        frame_count: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>> {
        let mut reader = ByteReader::new(payload);
        let steps = Steps::read(&mut reader, self.shape.slots)?;
        let overflow = || Error::Corrupt { what: "bounded segment size overflows".into() };
        let layout = segment_layout(frame_count).ok_or_else(overflow)?;
        let channels = self.shape.channels();
        let count = layout.padded.checked_mul(channels).ok_or_else(overflow)?;
        Error::check_limit("bounded coefficient count", count as u64, MAX_COEFFICIENTS as u64)?;
        let deltas: Vec<f64> = (0..channels).map(|c| self.shape.delta(&steps, c)).collect();
        let rest = reader.raw(reader.remaining(), "bounded coefficients")?;
        let mut rows = vec![0f64; count];
        // Positions come in increasing order: walk the coding order's bands alongside them.
        let bands: Vec<std::ops::Range<usize>> = bands(layout).collect();
        let (mut band, mut first) = (0, 0);
        decode_nonzero_coefficients(rest, count, |position, value| {
            while position >= first + bands[band].len() * channels {
                first += bands[band].len() * channels;
                band += 1;
            }
            let (offset, len) = (position - first, bands[band].len());
            let (c, k) = (offset / len, bands[band].start + offset % len);
            rows[k * channels + c] = value as f64 * deltas[c];
        })?;
        self.shape.synthesize(rows, layout)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::codec::stream::{decode_stream, encode_clip};
    use crate::codec::Codec;
    use crate::eval::compare;
    use crate::parse::parse_bvh;

    /// A hip–knee–ankle chain swinging through 300 frames at 120 fps, with a root walk.
    fn swinging_leg() -> Clip {
        let mut text = String::from(
            "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Knee\n {\n  OFFSET 0 -40 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  JOINT Ankle\n  {\n   OFFSET 0 -40 0\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 0 0 10\n   }\n  }\n }\n}\nMOTION\nFrames: 300\nFrame Time: 0.008333\n",
        );
        for f in 0..300 {
            let t = f as f64 / 120.0;
            let w = |hz: f64, a: f64| a * (std::f64::consts::TAU * hz * t).sin();
            let row = [
                t * 100.0,
                90.0 + w(2.0, 3.0),
                0.0,
                w(0.5, 170.0),
                w(1.0, 20.0),
                w(0.3, 5.0),
                w(1.5, 60.0),
                w(1.1, 8.0),
                0.0,
                w(2.5, 30.0),
                0.0,
                w(0.7, 10.0),
            ];
            text += &row.map(|v| format!("{v:.4}")).join(" ");
            text.push('\n');
        }
        parse_bvh("leg.bvh", &text, 1.0).expect("fixture parses")
    }

    fn encoded(clip: &Clip, bound: f64) -> Vec<u8> {
        let params = BoundedCodec.params(&[("bound_cm".into(), bound.to_string())]).unwrap();
        encode_clip(clip, "bounded", &params, &Resources::default()).unwrap()
    }

    #[test]
    fn no_joint_of_any_frame_leaves_the_bound_and_a_looser_bound_costs_less() {
        let clip = swinging_leg();
        let mut sizes = Vec::new();
        for bound in [0.1, 0.5, 2.0] {
            let bytes = encoded(&clip, bound);
            let decoded = decode_stream("leg", &bytes, &Resources::default()).unwrap();
            let errors = compare(&clip, &decoded).unwrap();
            assert!(
                errors.pos_err_max_cm <= bound,
                "bound {bound}: worst {}",
                errors.pos_err_max_cm
            );
            // The loop spends the bound, not a tenth of it.
            assert!(
                errors.pos_err_max_cm > bound / 4.0,
                "bound {bound}: worst {}",
                errors.pos_err_max_cm
            );
            sizes.push(bytes.len());
        }
        assert!(sizes[0] > sizes[1] && sizes[1] > sizes[2], "sizes {sizes:?}");
    }

    /// The swinging leg's first second as one segment's encoder with the bound `bound_cm`.
    fn first_second(bound_cm: f64, test: impl FnOnce(&SegmentEncoder)) {
        let clip = swinging_leg();
        let shape = ChannelShape::new(&clip.skeleton, &Interpolating);
        let tree = Hierarchy::new(&clip.skeleton).unwrap();
        let tolerance = Tolerance::new(&clip.skeleton, bound_cm, Weighting::None);
        let channels = unwrap::unwrapped_channels(&clip).unwrap();
        let len = 120;
        let slices: Vec<&[f64]> = channels.iter().map(|ch| &ch[..len]).collect();
        let original = &clip.motion.data[..len * shape.channels()];
        test(&SegmentEncoder::new(&shape, &tree, &tolerance, &slices, original));
    }

    /// Whether every joint of every decoded frame of `quantised` is within the tolerance, and
    /// the summed joint error: the whole-segment check that [`Decoded::try_change`] narrows to
    /// the frames that moved.
    fn whole_check(encoder: &SegmentEncoder, steps: &Steps, quantised: &[i32]) -> (bool, f64) {
        let samples = encoder.shape.reconstruct(quantised, steps, encoder.layout).unwrap();
        let (tree, joints) = (encoder.tree, encoder.tree.kinematics.joint_count());
        let (mut within, mut sum) = (true, 0.0);
        for (f, frame) in samples.chunks_exact(encoder.shape.channels()).enumerate() {
            let pose = tree.kinematics.pose(frame, tree.to_radians);
            let original = &encoder.original[f * joints..(f + 1) * joints];
            for ((&p, &o), &limit) in
                pose.positions.iter().zip(original).zip(&encoder.tolerance.joints)
            {
                within &= length(sub(p, o)) <= limit;
                sum += length(sub(p, o));
            }
        }
        (within, sum)
    }

    #[test]
    fn a_change_is_kept_exactly_when_the_whole_segment_holds_the_bound_and_the_budget() {
        first_second(0.5, |encoder| {
            let (shape, width) = (encoder.shape, encoder.shape.channels());
            // A step at which some changes pass and some fail.
            let base = (0..100).rev().map(|b| b - 64).find(|&b| {
                encoder.within(&Steps { base: b, offsets: vec![0; shape.slots] }).unwrap().is_some()
            });
            let steps = Steps { base: base.unwrap(), offsets: vec![0; shape.slots] };
            let quantised = encoder.within(&steps).unwrap().unwrap();
            let mut decoded = Decoded::new(encoder, steps.clone(), quantised).unwrap();
            let (mut kept, mut refused, mut over_budget) = (0, 0, 0);
            let padded = encoder.layout.padded;
            for c in 0..width {
                for k in (c * padded..(c + 1) * padded).filter(|k| k % 3 == 0) {
                    if decoded.quantised[k] == 0 {
                        continue;
                    }
                    let mut candidate = decoded.quantised.clone();
                    candidate[k] -= candidate[k].signum();
                    let (_, before) = whole_check(encoder, &steps, &decoded.quantised);
                    let (within, after) = whole_check(encoder, &steps, &candidate);
                    // Every other change with a budget of no added error at all.
                    let budget = if k % 2 == 0 { f64::INFINITY } else { 0.0 };
                    if (after - before).abs() < 1e-9 && budget == 0.0 {
                        continue; // summation order could decide it
                    }
                    let expected = within && after - before <= budget;
                    over_budget += usize::from(within && !expected);
                    let slot = shape.slot[c];
                    let towards_zero = |q: &mut [i32]| q[k] -= q[k].signum();
                    let got = decoded
                        .try_change(encoder, slot, c..c + 1, None, towards_zero, budget)
                        .unwrap();
                    assert_eq!(got, expected, "channel {c}, coefficient {k}");
                    if got {
                        kept += 1;
                        assert_eq!(decoded.quantised, candidate);
                    } else {
                        refused += 1;
                    }
                }
            }
            assert!(
                kept > 0 && refused > over_budget && over_budget > 0,
                "{kept} kept, {refused} refused, {over_budget} of them over budget"
            );
            // What the descent kept is what decoding from scratch gives.
            let fresh = Decoded::new(encoder, steps, decoded.quantised.clone()).unwrap();
            assert_eq!(decoded.samples, fresh.samples);
            assert_eq!(decoded.world, fresh.world);
        });
    }

    #[test]
    fn a_joint_quantised_against_its_decoded_parent_keeps_its_world_rotation() {
        // A bound that never binds, fine steps, and a root four octaves coarser than the rest.
        first_second(50.0, |encoder| {
            let (shape, tree, len) = (encoder.shape, encoder.tree, encoder.layout.len);
            let mut steps = Steps { base: -24, offsets: vec![0; shape.slots] };
            steps.offsets[0] = 8;
            let quantised = encoder.quantise(&steps);
            let mut decoded = Decoded::new(encoder, steps.clone(), quantised).unwrap();
            let joints = tree.kinematics.joint_count();
            // Mean angle between the decoded and the original world rotation of joint `j`.
            let error = |decoded: &Decoded, j: usize| {
                let angle = |f: usize| {
                    decoded.world[f * joints + j]
                        .0
                        .angle_to(encoder.original_rotations[f * joints + j])
                };
                (0..len).map(angle).sum::<f64>() / len as f64
            };
            let (knee, ankle) = (tree.slot_joint[1], tree.slot_joint[2]);
            let before = [error(&decoded, knee), error(&decoded, ankle)];
            assert!(!decoded.compensate(encoder, 0).unwrap(), "the root has no parent");
            assert!(decoded.compensate(encoder, 1).unwrap());
            assert!(decoded.compensate(encoder, 2).unwrap());
            let after = [error(&decoded, knee), error(&decoded, ankle)];
            assert!(
                after[0] < 0.5 * before[0] && after[1] < 0.5 * before[1],
                "{before:?} → {after:?}"
            );
            assert!(whole_check(encoder, &steps, &decoded.quantised).0);
            let fresh = Decoded::new(encoder, steps.clone(), decoded.quantised.clone()).unwrap();
            assert_eq!((&decoded.samples, &decoded.world), (&fresh.samples, &fresh.world));
            // Raising an offset quantises what was re-derived, not the original angles.
            let mut coarser = steps.clone();
            coarser.offsets[1] += 1;
            let padded = encoder.layout.padded;
            let knee_channels = shape.slot_channels[1].clone();
            let span = knee_channels.start * padded..knee_channels.end * padded;
            let (mut expected, mut original) =
                (decoded.quantised.clone(), decoded.quantised.clone());
            let targets = decoded.coefficients[span.clone()].to_vec();
            assert_ne!(targets, encoder.coefficients[span.clone()], "kept the re-derived angles");
            let layout = encoder.layout;
            shape.quantise(&coarser, layout, knee_channels.clone(), &targets, &mut expected);
            let from = &encoder.coefficients[span.clone()];
            shape.quantise(&coarser, layout, knee_channels, from, &mut original);
            assert_ne!(expected[span.clone()], original[span.clone()]);
            assert!(decoded.coarsen(encoder, 1).unwrap());
            assert_eq!(decoded.quantised[span.clone()], expected[span]);
        });
    }

    #[test]
    fn thesis_weighting_holds_legs_and_chain_starts_tighter() {
        let clip = swinging_leg();
        let weighted = Tolerance::new(&clip.skeleton, 2.0, Weighting::Thesis);
        let plain = Tolerance::new(&clip.skeleton, 2.0, Weighting::None);
        // S: the root a torso chain start, 0.5; the knee the legs' chain start, 1; the ankle
        // the legs' deepest joint, 0.5, and its end site counted as that.
        let ratios: Vec<f64> =
            weighted.joints.iter().zip(&plain.joints).map(|(w, p)| w / p).collect();
        assert_eq!(ratios, [1.0, 0.5, 1.0, 1.0]);
        let params = BoundedCodec
            .params(&[("bound_cm".into(), "2".into()), ("weighting".into(), "thesis".into())])
            .unwrap();
        let bytes = encode_clip(&clip, "bounded", &params, &Resources::default()).unwrap();
        let errors =
            compare(&clip, &decode_stream("leg", &bytes, &Resources::default()).unwrap()).unwrap();
        for (joint, ratio) in errors.per_joint.iter().zip(ratios) {
            assert!(
                joint.pos_err_max_cm <= 2.0 * ratio,
                "{}: {}",
                joint.joint,
                joint.pos_err_max_cm
            );
        }
        assert!(bytes.len() > encoded(&clip, 2.0).len());
        assert!(BoundedCodec.params(&[("weighting".into(), "legs".into())]).is_err());
    }

    #[test]
    fn segments_are_one_second_and_decode_alone() {
        let clip = swinging_leg();
        let (encoded, header) = encoded_with_header(&clip);
        let lengths: Vec<u32> = encoded.segments.iter().map(|s| s.frame_count).collect();
        assert_eq!(lengths, vec![120, 120, 60]);
        // The last segment first, on a fresh decoder: no state from earlier segments.
        let last = &encoded.segments[2];
        let mut decoder =
            BoundedCodec.decoder(&clip.skeleton, &header, &Resources::default()).unwrap();
        let alone = decoder.decode_segment(240, 60, &last.payload).unwrap();
        let full = decode_stream("leg", &encoded_stream(&clip), &Resources::default()).unwrap();
        assert_eq!(alone, full.motion.data[240 * 12..].to_vec());
    }

    /// The fixture's segments at the defaults and the header a stream of them has.
    fn encoded_with_header(clip: &Clip) -> (Encoded, StreamHeader) {
        let params = BoundedCodec.params(&[]).unwrap();
        let encoded = BoundedCodec.encode(clip, &params, &Resources::default()).unwrap();
        let header = StreamHeader {
            codec: "bounded".into(),
            params: encoded.params.clone(),
            frame_rate: 120.0,
            frame_count: 300,
            channel_count: 12,
        };
        (encoded, header)
    }

    fn encoded_stream(clip: &Clip) -> Vec<u8> {
        encode_clip(clip, "bounded", &BoundedCodec.params(&[]).unwrap(), &Resources::default())
            .unwrap()
    }

    #[test]
    fn damaged_payloads_are_refused_with_what_is_wrong() {
        let clip = swinging_leg();
        let (encoded, header) = encoded_with_header(&clip);
        let mut decoder =
            BoundedCodec.decoder(&clip.skeleton, &header, &Resources::default()).unwrap();
        let payload = &encoded.segments[0].payload;
        let mut message = |bytes: &[u8], frames: usize| decoder_error(&mut *decoder, bytes, frames);
        assert!(message(&[], 120).contains("step exponent"));
        assert!(message(&[0x80, 0, 0], 120).contains("out of range"));
        assert!(message(&payload[..1], 120).contains("step offsets"));
        // Cut anywhere in the coefficients short of the last few bytes (the coder drops up to
        // `FLUSH_BYTES` trailing zeros and reads missing bytes as zeros, so a cut there can
        // decode): refused, naming them — the missing bytes, or a zero run past the end.
        let steps_bytes = 1 + ChannelShape::new(&clip.skeleton, &Interpolating).slots.div_ceil(2);
        for cut in steps_bytes..payload.len() - crate::entropy::binary::FLUSH_BYTES {
            let m = message(&payload[..cut], 120);
            assert!(m.contains("coefficients"), "cut at {cut} of {}: {m}", payload.len());
        }
        assert!(message(payload, usize::MAX).contains("overflows"));
        let future = StreamHeader { params: vec![LAYOUT_VERSION + 1], ..header };
        assert!(BoundedCodec.decoder(&clip.skeleton, &future, &Resources::default()).is_err());
    }

    fn decoder_error(decoder: &mut dyn SegmentDecoder, payload: &[u8], frames: usize) -> String {
        match decoder.decode_segment(0, frames, payload) {
            Ok(_) => panic!("a damaged payload decoded"),
            Err(e) => e.to_string(),
        }
    }

    #[test]
    fn a_stream_of_layout_version_1_still_decodes() {
        // Written by the CDF 9/7 encoder of 2026-12-22 (default 1 cm) from `swinging_leg`.
        let bytes = include_bytes!("../../tests/fixtures/bounded-v1-swinging-leg.stream");
        let clip = swinging_leg();
        let decoded = decode_stream("leg", bytes, &Resources::default()).unwrap();
        let worst = compare(&clip, &decoded).unwrap().pos_err_max_cm;
        assert!(worst <= 1.0 && worst > 0.25, "worst {worst}");
        // The same segments read as version 2 are another motion: the version picks the filter.
        let (encoded, header) = encoded_with_header(&clip);
        let v1 = StreamHeader { params: vec![1], ..header.clone() };
        let mut as_v1 = BoundedCodec.decoder(&clip.skeleton, &v1, &Resources::default()).unwrap();
        let mut as_v2 =
            BoundedCodec.decoder(&clip.skeleton, &header, &Resources::default()).unwrap();
        let payload = &encoded.segments[0].payload;
        let (a, b) = (as_v1.decode_segment(0, 120, payload), as_v2.decode_segment(0, 120, payload));
        assert_ne!(a.unwrap(), b.unwrap());
        let zero = StreamHeader { params: vec![0], ..header };
        let error = BoundedCodec.decoder(&clip.skeleton, &zero, &Resources::default()).err();
        assert!(error.unwrap().to_string().contains("layout version 0"));
    }

    #[test]
    fn steps_round_trip_through_their_bytes() {
        let steps = Steps { base: -37, offsets: vec![0, 15, 3, 7, 1] };
        let mut bytes = Vec::new();
        steps.write(&mut bytes);
        assert_eq!(bytes.len(), 1 + 3);
        assert_eq!(Steps::read(&mut ByteReader::new(&bytes), 5).unwrap(), steps);
    }

    #[test]
    fn the_descent_takes_the_bands_above_its_frequency() {
        assert_eq!([120.0, 60.0, 30.0, 24.0, 240.0].map(shrunk_levels), [3, 2, 1, 1, 4]);
    }

    #[test]
    fn scales_follow_limb_reach() {
        let clip = swinging_leg();
        let scales = channel_scales(&clip.skeleton);
        // Translations: 1 cm per cm. The hip turns the 80 cm leg (plus the 10 cm foot); the
        // ankle only the 10 cm foot, so its angles may be eight times coarser.
        assert_eq!(scales[0], 1.0);
        let hip = scales[3];
        let ankle = scales[9];
        assert!((hip * (80.5f64).to_radians() - 1.0).abs() < 0.02, "hip {hip}");
        assert!((ankle * 10f64.to_radians() - 1.0).abs() < 1e-9, "ankle {ankle}");
    }
}
