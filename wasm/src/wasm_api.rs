//! JavaScript bindings (wasm-bindgen, `--target web`): parse, encode, decode, evaluate.
//!
//! Every fallible call returns a JS `Error` carrying the crate's message. The crate does not
//! panic on bad input; should a bug panic anyway, the hook installed at start-up keeps the
//! message (`lastPanicMessage()`) and logs it, so the page can say what happened instead of
//! showing a bare `unreachable` trap.

use crate::codec::{codec_by_name, registry, stream, CodecInfo, Resources};
use crate::error::Error;
use crate::eval::{evaluate, Evaluation};
use crate::model::{self, Kinematics};
use crate::parse::{parse_amc, parse_asf, parse_bvh_at, write_bvh};
use std::sync::Mutex;
use wasm_bindgen::prelude::*;

static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

thread_local! {
    /// Resources every encode, decode and evaluation uses: set once by
    /// `loadPrimitiveDatabase` (the thesis's client-side database), then shared.
    static RESOURCES: std::cell::RefCell<Resources> = std::cell::RefCell::new(Resources::default());
}

fn shared_resources() -> Resources {
    RESOURCES.with(|r| r.borrow().clone())
}

/// Parses a primitive database (`mocap-codec db build`) once and keeps it for every later
/// call; returns `{"id", "bytes", "joints", "primitives", "training"}` as JSON.
#[wasm_bindgen(js_name = loadPrimitiveDatabase)]
pub fn load_primitive_database(bytes: &[u8]) -> Result<String, JsError> {
    let database = crate::codec::primitives::Database::from_bytes(bytes).map_err(js_error)?;
    let summary = serde_json::json!({
        "id": format!("{:08x}", database.id),
        "bytes": database.file_bytes,
        "joints": database.joints.len(),
        "primitives": database.joints.iter().map(|j| j.primitives.len()).sum::<usize>(),
        "training": database.training,
    });
    RESOURCES.with(|r| r.borrow_mut().primitive_database = Some(std::sync::Arc::new(database)));
    Ok(summary.to_string())
}

/// Trains a primitive database in the page from clips, exactly as `mocap-codec db build`
/// does with its default settings: the same clips (same names, same order) give the same
/// bytes. `build()` returns the database file, ready for `loadPrimitiveDatabase`.
#[wasm_bindgen(js_name = PrimitiveDatabaseBuilder)]
#[derive(Default)]
pub struct WasmPrimitiveDatabaseBuilder {
    clips: Vec<model::Clip>,
}

/// More training clips than any sensible database needs; refused before copying another.
const MAX_TRAINING_CLIPS: u64 = 256;

#[wasm_bindgen(js_class = PrimitiveDatabaseBuilder)]
impl WasmPrimitiveDatabaseBuilder {
    #[wasm_bindgen(constructor)]
    pub fn new() -> WasmPrimitiveDatabaseBuilder {
        WasmPrimitiveDatabaseBuilder::default()
    }

    /// Adds a copy of `clip` to the training set (order matters, as on the CLI).
    #[wasm_bindgen(js_name = addTrainingClip)]
    pub fn add_training_clip(&mut self, clip: &WasmClip) -> Result<(), JsError> {
        Error::check_limit("training clips", self.clips.len() as u64 + 1, MAX_TRAINING_CLIPS)
            .map_err(js_error)?;
        self.clips.push(clip.clip.clone());
        Ok(())
    }

    #[wasm_bindgen(getter, js_name = clipCount)]
    pub fn clip_count(&self) -> usize {
        self.clips.len()
    }

    /// The database file trained on the clips added so far.
    pub fn build(&self) -> Result<Vec<u8>, JsError> {
        use crate::codec::primitives::{BuildSettings, Database};
        if self.clips.is_empty() {
            return Err(js_error(Error::parameter("training clips", "add at least one clip")));
        }
        Database::build(&self.clips, &BuildSettings::default())
            .map(|database| database.to_bytes())
            .map_err(js_error)
    }
}

/// Joins clip `a` to clip `b` (or a clip to itself, for a loop) through a `frames`-frame SLERP
/// transition at their most similar frames (thesis ch. 4; see `crate::blend`).
#[wasm_bindgen(js_name = blendClips)]
pub fn blend_clips(
    a: &WasmClip,
    b: &WasmClip,
    frames: usize,
    bone_weighted: bool,
) -> Result<WasmBlendedClip, JsError> {
    let options = crate::blend::BlendOptions { frames, bone_weighted };
    crate::blend::blend(&a.clip, &b.clip, &options)
        .map(|(clip, transition)| WasmBlendedClip { clip, transition })
        .map_err(js_error)
}

/// Result of [`blend_clips`]: the joined clip and where its transition was placed.
#[wasm_bindgen(js_name = BlendedClip)]
pub struct WasmBlendedClip {
    clip: model::Clip,
    transition: crate::blend::Transition,
}

#[wasm_bindgen(js_class = BlendedClip)]
impl WasmBlendedClip {
    /// The joined clip, a copy each call (free it; the `BlendedClip` keeps its own).
    pub fn clip(&self) -> WasmClip {
        WasmClip { clip: self.clip.clone() }
    }

    /// The transition as JSON (`from_frame`, `to_frame`, `distance`, `frames`; the CLI prints
    /// the same): A's frames before `from_frame`, `frames` blended frames, then B from
    /// `to_frame + frames`.
    pub fn transition(&self) -> String {
        serde_json::to_string(&self.transition).unwrap_or_else(|_| "{}".into())
    }
}

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = console, js_name = error)]
    fn console_error(message: &str);
}

#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        let message = format!("mocap-codec internal error: {info}");
        console_error(&message);
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = message;
        }
    }));
}

/// The message of the last Rust panic, empty if none happened.
#[wasm_bindgen(js_name = lastPanicMessage)]
pub fn last_panic_message() -> String {
    LAST_PANIC.lock().map(|m| m.clone()).unwrap_or_default()
}

fn js_error(error: Error) -> JsError {
    JsError::new(&error.to_string())
}

/// A parsed or decoded clip.
#[wasm_bindgen(js_name = Clip)]
pub struct WasmClip {
    clip: model::Clip,
}

#[wasm_bindgen(js_class = Clip)]
impl WasmClip {
    /// Parses BVH text; `unit_cm` is the length of one file unit in centimetres, `fps` (when
    /// given) the true frame rate where the `Frame Time` header is wrong.
    #[wasm_bindgen(js_name = fromBvh)]
    pub fn from_bvh(
        name: &str,
        text: &str,
        unit_cm: f64,
        fps: Option<f64>,
    ) -> Result<WasmClip, JsError> {
        parse_bvh_at(name, text, unit_cm, fps).map(|clip| WasmClip { clip }).map_err(js_error)
    }

    /// Parses an ASF skeleton and an AMC motion at `fps` frames per second.
    #[wasm_bindgen(js_name = fromAsfAmc)]
    pub fn from_asf_amc(
        name: &str,
        asf_text: &str,
        amc_text: &str,
        fps: f64,
    ) -> Result<WasmClip, JsError> {
        let load = || {
            let skeleton = parse_asf(&format!("{name}.asf"), asf_text)?;
            let motion = parse_amc(&format!("{name}.amc"), amc_text, &skeleton, fps)?;
            model::Clip::new(name, skeleton, motion)
        };
        load().map(|clip| WasmClip { clip }).map_err(js_error)
    }

    #[wasm_bindgen(getter)]
    pub fn name(&self) -> String {
        self.clip.name.clone()
    }

    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> usize {
        self.clip.motion.frame_count()
    }

    #[wasm_bindgen(getter, js_name = frameRate)]
    pub fn frame_rate(&self) -> f64 {
        self.clip.motion.frame_rate
    }

    #[wasm_bindgen(getter, js_name = jointCount)]
    pub fn joint_count(&self) -> usize {
        self.clip.skeleton.joints.len()
    }

    #[wasm_bindgen(getter, js_name = channelCount)]
    pub fn channel_count(&self) -> usize {
        self.clip.motion.channels
    }

    /// JSON summary: name, joints, channels, frames, fps, unit_cm, source.
    pub fn info(&self) -> String {
        let s = &self.clip.skeleton;
        serde_json::json!({
            "name": self.clip.name,
            "joints": s.joints.len(),
            "channels": s.channel_count(),
            "frames": self.clip.motion.frame_count(),
            "fps": self.clip.motion.frame_rate,
            "unit_cm": s.unit_cm,
            "source": format!("{:?}", s.source),
        })
        .to_string()
    }

    #[wasm_bindgen(js_name = jointNames)]
    pub fn joint_names(&self) -> Vec<String> {
        self.clip.skeleton.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Parent index of every joint, −1 for roots.
    #[wasm_bindgen(js_name = jointParents)]
    pub fn joint_parents(&self) -> Vec<i32> {
        self.clip.skeleton.joints.iter().map(|j| j.parent.map_or(-1, |p| p as i32)).collect()
    }

    /// World joint positions in cm, `frames × joints × 3`, Y up.
    #[wasm_bindgen(js_name = positionsCm)]
    pub fn positions_cm(&self) -> Result<Vec<f32>, JsError> {
        let kinematics = Kinematics::new(&self.clip.skeleton).map_err(js_error)?;
        Ok(kinematics.positions_cm(&self.clip.skeleton, &self.clip.motion))
    }

    #[wasm_bindgen(js_name = toBvh)]
    pub fn to_bvh(&self) -> Result<String, JsError> {
        write_bvh(&self.clip).map_err(js_error)
    }

    /// Rest offset of every joint from its parent in cm, `joints × 3`: the bind pose of a
    /// bone hierarchy (three.js `Bone.position`) that reproduces [`Self::positions_cm`].
    #[wasm_bindgen(js_name = restOffsetsCm)]
    pub fn rest_offsets_cm(&self) -> Vec<f32> {
        let s = &self.clip.skeleton;
        s.joints.iter().flat_map(|j| j.offset.map(|c| (c * s.unit_cm) as f32)).collect()
    }

    /// Local position of every joint in its parent's frame in cm: the rest offset plus the
    /// joint's translation channels. Joint-major, `joints × frames × 3`, so each joint's
    /// samples are one contiguous three.js keyframe track.
    #[wasm_bindgen(js_name = localPositionsCm)]
    pub fn local_positions_cm(&self) -> Vec<f32> {
        let (s, m) = (&self.clip.skeleton, &self.clip.motion);
        let (frames, starts) = (m.frame_count(), s.channel_starts());
        let mut out = vec![0.0f32; s.joints.len() * frames * 3];
        for (j, joint) in s.joints.iter().enumerate() {
            for f in 0..frames {
                let frame = m.frame(f);
                let mut local = joint.offset;
                for (i, kind) in joint.channels.iter().enumerate() {
                    if let model::ChannelKind::Translation(axis) = kind {
                        local[axis.index()] += frame[starts[j] + i] as f64;
                    }
                }
                let at = (j * frames + f) * 3;
                for (k, c) in local.iter().enumerate() {
                    out[at + k] = (c * s.unit_cm) as f32;
                }
            }
        }
        out
    }

    /// Error of `decoded` against this clip (same skeleton and frame count): the JSON of
    /// [`crate::eval::compare`]'s report, for streams decoded outside `evaluateCodec` (e.g.
    /// truncated ones).
    #[wasm_bindgen(js_name = errorAgainst)]
    pub fn error_against(&self, decoded: &WasmClip) -> Result<String, JsError> {
        let report = crate::eval::compare(&self.clip, &decoded.clip).map_err(js_error)?;
        serde_json::to_string(&report).map_err(|e| JsError::new(&e.to_string()))
    }

    /// Joints with translation channels (roots, usually): the only ones whose local position
    /// moves, so the only ones that need a position track.
    #[wasm_bindgen(js_name = translatingJoints)]
    pub fn translating_joints(&self) -> Vec<u32> {
        let joints = self.clip.skeleton.joints.iter().enumerate();
        joints
            .filter(|(_, joint)| joint.channels.iter().any(|c| !c.is_rotation()))
            .map(|(j, _)| j as u32)
            .collect()
    }

    /// Local rotation of every joint in its parent's frame as `x, y, z, w` (three.js order),
    /// from [`Kinematics::local_rotation`]. Joint-major, `joints × frames × 4`.
    #[wasm_bindgen(js_name = localRotations)]
    pub fn local_rotations(&self) -> Result<Vec<f32>, JsError> {
        let (s, m) = (&self.clip.skeleton, &self.clip.motion);
        let kinematics = Kinematics::new(s).map_err(js_error)?;
        let (frames, to_radians) = (m.frame_count(), s.angle_unit.to_radians());
        let mut out = vec![0.0f32; s.joints.len() * frames * 4];
        for f in 0..frames {
            let frame = m.frame(f);
            for j in 0..s.joints.len() {
                let q = kinematics.local_rotation(j, frame, to_radians).normalized();
                let at = (j * frames + f) * 4;
                out[at..at + 4].copy_from_slice(&[q.x as f32, q.y as f32, q.z as f32, q.w as f32]);
            }
        }
        Ok(out)
    }
}

/// JSON list of the registered codecs with their declared parameters.
#[wasm_bindgen(js_name = codecList)]
pub fn codec_list() -> String {
    let infos: Vec<CodecInfo> = registry().iter().map(|c| c.info()).collect();
    serde_json::to_string(&infos).unwrap_or_else(|_| "[]".into())
}

/// Encodes a clip; `params_json` is an object of parameter overrides (may be `{}`).
#[wasm_bindgen(js_name = encodeClip)]
pub fn encode_clip(clip: &WasmClip, codec: &str, params_json: &str) -> Result<Vec<u8>, JsError> {
    let run = || {
        let params = codec_by_name(codec)?.params_from_json(params_json)?;
        stream::encode_clip(&clip.clip, codec, &params, &shared_resources())
    };
    run().map_err(js_error)
}

/// Decodes a stream produced by any registered codec.
#[wasm_bindgen(js_name = decodeStream)]
pub fn decode_stream(bytes: &[u8]) -> Result<WasmClip, JsError> {
    stream::decode_stream("decoded", bytes, &shared_resources())
        .map(|clip| WasmClip { clip })
        .map_err(js_error)
}

/// Result of [`evaluate_codec`].
#[wasm_bindgen(js_name = Evaluation)]
pub struct WasmEvaluation {
    evaluation: Evaluation,
}

#[wasm_bindgen(js_class = Evaluation)]
impl WasmEvaluation {
    /// The report as JSON (same fields as `mocap-codec eval --json`).
    pub fn report(&self) -> String {
        serde_json::to_string(&self.evaluation.report).unwrap_or_else(|_| "{}".into())
    }

    pub fn decoded(&self) -> WasmClip {
        WasmClip { clip: self.evaluation.decoded.clone() }
    }

    pub fn stream(&self) -> Vec<u8> {
        self.evaluation.stream.clone()
    }
}

/// Encodes, decodes and measures a clip in one call.
#[wasm_bindgen(js_name = evaluateCodec)]
pub fn evaluate_codec(
    clip: &WasmClip,
    codec: &str,
    params_json: &str,
) -> Result<WasmEvaluation, JsError> {
    let run = || {
        let params = codec_by_name(codec)?.params_from_json(params_json)?;
        evaluate(&clip.clip, codec, &params, &shared_resources())
    };
    run().map(|evaluation| WasmEvaluation { evaluation }).map_err(js_error)
}

/// Cuts a `spiht` stream to `kbps` kbit/s of motion without re-encoding (the stream is
/// embedded: every segment keeps a decodable prefix). A stream already below the rate comes
/// back unchanged; a stream of another codec throws.
#[wasm_bindgen(js_name = truncateStream)]
pub fn truncate_stream(bytes: &[u8], kbps: f64) -> Result<Vec<u8>, JsError> {
    crate::codec::spiht::truncate::truncate_stream(
        bytes,
        crate::codec::spiht::budget::RateTarget::Kbps(kbps),
    )
    .map_err(js_error)
}

/// Segment `index`'s payload of a complete `spiht` stream cut to at most `budget` bytes, as
/// `truncateStream` would cut it: a packet shortened to fit a link. `StreamDecoder`'s
/// `decodeCutSegment` decodes it.
#[wasm_bindgen(js_name = truncateSegment)]
pub fn truncate_segment(bytes: &[u8], index: usize, budget: usize) -> Result<Vec<u8>, JsError> {
    crate::codec::spiht::truncate::truncate_stream_segment(bytes, index, budget).map_err(js_error)
}

/// Cuts a `spiht` stream to the rate `params_json` asks for (`cr`, or `kbps` when positive,
/// read as a `spiht` encode would read them), so the cut has exactly the segment budgets a
/// direct encode with those parameters gets. The playground cuts one encode to every knob value.
#[wasm_bindgen(js_name = truncateStreamToParams)]
pub fn truncate_stream_to_params(bytes: &[u8], params_json: &str) -> Result<Vec<u8>, JsError> {
    use crate::codec::spiht;
    let run = || {
        let params = codec_by_name(spiht::NAME)?.params_from_json(params_json)?;
        spiht::truncate::truncate_stream(bytes, spiht::rate_target(&params)?)
    };
    run().map_err(js_error)
}

/// The figures of `evaluateCodec` for a stream that is already encoded and decoded (its
/// [`crate::eval::SizeMetrics`] and [`crate::eval::compare`] against `clip`), so a picture
/// decoded for the screen is measured without encoding it again: JSON with the size fields
/// (`raw_bytes`, `payload_bytes`, `skeleton_bytes`, `cr`, `kbps`) and the error fields
/// (`pos_err_mean_cm`, …, `per_joint`) of the evaluation report.
#[wasm_bindgen(js_name = measureDecoded)]
pub fn measure_decoded(
    clip: &WasmClip,
    stream: &[u8],
    decoded: &WasmClip,
) -> Result<String, JsError> {
    #[derive(serde::Serialize)]
    struct Figures {
        #[serde(flatten)]
        sizes: crate::eval::SizeMetrics,
        #[serde(flatten)]
        errors: crate::eval::ErrorReport,
    }
    let run = || {
        let motion = &clip.clip.motion;
        let sizes = crate::eval::SizeMetrics::of_stream(
            stream,
            motion.frame_count(),
            motion.channels,
            motion.frame_rate,
        )?;
        Ok::<_, Error>(Figures { sizes, errors: crate::eval::compare(&clip.clip, &decoded.clip)? })
    };
    let figures = run().map_err(js_error)?;
    serde_json::to_string(&figures).map_err(|e| JsError::new(&e.to_string()))
}

/// What a character on screen needs of a clip, from one forward-kinematics pass:
/// `Clip.positionsCm()` and `Clip.localRotations()` (up to rounding: each local rotation is
/// the parent's world rotation undone from the joint's, instead of being rebuilt from the
/// Euler channels). Each `take…` hands its array over once (later calls return it empty).
#[wasm_bindgen(js_name = BoneData)]
pub struct WasmBoneData {
    positions_cm: Vec<f32>,
    local_rotations: Vec<f32>,
}

#[wasm_bindgen(js_class = BoneData)]
impl WasmBoneData {
    /// World joint positions in cm, `frames × joints × 3` (like `Clip.positionsCm`).
    #[wasm_bindgen(js_name = takePositionsCm)]
    pub fn take_positions_cm(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.positions_cm)
    }

    /// Local rotations `x, y, z, w`, joint-major `joints × frames × 4` (like `Clip.localRotations`).
    #[wasm_bindgen(js_name = takeLocalRotations)]
    pub fn take_local_rotations(&mut self) -> Vec<f32> {
        std::mem::take(&mut self.local_rotations)
    }
}

#[wasm_bindgen(js_class = Clip)]
impl WasmClip {
    /// [`WasmBoneData`] of this clip.
    #[wasm_bindgen(js_name = boneData)]
    pub fn bone_data(&self) -> Result<WasmBoneData, JsError> {
        bone_data(&self.clip)
    }
}

fn bone_data(clip: &model::Clip) -> Result<WasmBoneData, JsError> {
    let (s, m) = (&clip.skeleton, &clip.motion);
    let kinematics = Kinematics::new(s).map_err(js_error)?;
    let (frames, joints, to_radians) = (m.frame_count(), s.joints.len(), s.angle_unit.to_radians());
    let mut positions_cm = Vec::with_capacity(frames * joints * 3);
    let mut local_rotations = vec![0.0f32; joints * frames * 4];
    for f in 0..frames {
        let pose = kinematics.pose(m.frame(f), to_radians);
        for p in &pose.positions {
            positions_cm.extend(p.iter().map(|&c| (c * s.unit_cm) as f32));
        }
        for (j, joint) in s.joints.iter().enumerate() {
            let world = pose.rotations[j];
            let q = match joint.parent {
                Some(p) => pose.rotations[p].conjugate().compose(world).normalized(),
                None => world,
            };
            let at = (j * frames + f) * 4;
            local_rotations[at..at + 4]
                .copy_from_slice(&[q.x as f32, q.y as f32, q.z as f32, q.w as f32]);
        }
    }
    Ok(WasmBoneData { positions_cm, local_rotations })
}

/// Where the bits of a `spiht` stream went, read back from the stream (the bits the decoder
/// reads for every channel, summed over segments; not the planned shares): the JSON of
/// [`crate::codec::spiht::spent::BitAllocation`] — `channels` and `joints` with their `bits`,
/// `side_bits`, `unused_bits`, `payload_bytes`, `stream_bytes`. Other codecs' streams throw.
#[wasm_bindgen(js_name = spihtBitAllocation)]
pub fn spiht_bit_allocation(bytes: &[u8]) -> Result<String, JsError> {
    let allocation = crate::codec::spiht::spent::spent_bits(bytes).map_err(js_error)?;
    serde_json::to_string(&allocation).map_err(|e| JsError::new(&e.to_string()))
}

/// Shares `total_kbps` among characters by distance to the camera (thesis eqs. 6.4–6.5):
/// `distances_json` is a JSON array of positive distances, the result a JSON array of
/// per-character kbit/s in the same order (the nearest gets the most).
#[wasm_bindgen(js_name = crowdBudgets)]
pub fn crowd_budgets(distances_json: &str, total_kbps: f64) -> Result<String, JsError> {
    use crate::codec::crowd::{crowd_budgets, Character};
    let run = || {
        let distances: Vec<f64> = serde_json::from_str(distances_json).map_err(|e| {
            Error::parameter("distances", format!("not a JSON array of numbers: {e}"))
        })?;
        let characters: Vec<Character> = distances.into_iter().map(Character::at).collect();
        let budgets = crowd_budgets(&characters, total_kbps)?;
        serde_json::to_string(&budgets)
            .map_err(|e| Error::Unsupported { what: format!("budgets cannot be serialised: {e}") })
    };
    run().map_err(js_error)
}

/// Decodes a stream segment by segment as the segments arrive, with memory bounded by one
/// segment. `new StreamDecoder(prefix)` takes the stream's first bytes up to at least the end
/// of its segment index (payloads may be missing); `segmentCount`, `segmentFirstFrame(i)`,
/// `segmentFrameCount(i)`, `segmentOffset(i)` and `segmentLength(i)` say where segment `i`
/// lies in the complete stream; `decodeSegment(i, payload)` returns its samples
/// (`frames × channels` f32, row-major, the layout of `Clip`'s motion) and
/// `decodeSegmentPositionsCm(i, payload)` its world joint positions in cm
/// (`frames × joints × 3`, like `Clip.positionsCm`).
#[wasm_bindgen(js_name = StreamDecoder)]
pub struct WasmStreamDecoder {
    decoder: stream::StreamDecoder,
}

#[wasm_bindgen(js_class = StreamDecoder)]
impl WasmStreamDecoder {
    #[wasm_bindgen(constructor)]
    pub fn new(prefix: &[u8]) -> Result<WasmStreamDecoder, JsError> {
        stream::StreamDecoder::new(prefix, &shared_resources())
            .map(|decoder| WasmStreamDecoder { decoder })
            .map_err(js_error)
    }

    #[wasm_bindgen(getter, js_name = segmentCount)]
    pub fn segment_count(&self) -> usize {
        self.decoder.segments().len()
    }

    #[wasm_bindgen(getter, js_name = frameRate)]
    pub fn frame_rate(&self) -> f64 {
        self.decoder.header().frame_rate
    }

    #[wasm_bindgen(getter, js_name = frameCount)]
    pub fn frame_count(&self) -> u32 {
        self.decoder.header().frame_count
    }

    #[wasm_bindgen(getter, js_name = channelCount)]
    pub fn channel_count(&self) -> u32 {
        self.decoder.header().channel_count
    }

    #[wasm_bindgen(js_name = segmentFirstFrame)]
    pub fn segment_first_frame(&self, index: usize) -> Option<u32> {
        self.decoder.segments().get(index).map(|e| e.first_frame)
    }

    #[wasm_bindgen(js_name = segmentFrameCount)]
    pub fn segment_frame_count(&self, index: usize) -> Option<u32> {
        self.decoder.segments().get(index).map(|e| e.frame_count)
    }

    #[wasm_bindgen(js_name = segmentOffset)]
    pub fn segment_offset(&self, index: usize) -> Option<usize> {
        self.decoder.segments().get(index).map(|e| e.offset)
    }

    #[wasm_bindgen(js_name = segmentLength)]
    pub fn segment_length(&self, index: usize) -> Option<usize> {
        self.decoder.segments().get(index).map(|e| e.length)
    }

    #[wasm_bindgen(js_name = decodeSegment)]
    pub fn decode_segment(&mut self, index: usize, payload: &[u8]) -> Result<Vec<f32>, JsError> {
        self.decoder.decode_segment(index, payload).map_err(js_error)
    }

    /// Like `decodeSegment`, for a payload the sender cut short (`truncateSegment`): at most
    /// the segment's length, decoded at the quality its bytes carry.
    #[wasm_bindgen(js_name = decodeCutSegment)]
    pub fn decode_cut_segment(
        &mut self,
        index: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>, JsError> {
        self.decoder.decode_cut_segment(index, payload).map_err(js_error)
    }

    /// The whole stream's samples (`frameCount × channelCount`, row-major: decoded segments,
    /// gaps filled however the caller conceals them) as a `Clip` on the stream's skeleton, so
    /// its bone data, FK positions and errors come from the same code as any decoded clip.
    #[wasm_bindgen(js_name = toClip)]
    pub fn to_clip(&self, samples: Vec<f32>) -> Result<WasmClip, JsError> {
        let run = || {
            let header = self.decoder.header();
            let channels = header.channel_count as usize;
            let expected = header.frame_count as usize * channels;
            if samples.len() != expected {
                return Err(Error::parameter(
                    "samples",
                    format!("{} samples for a stream of {expected}", samples.len()),
                ));
            }
            let motion = model::Motion::new(header.frame_rate, channels, samples)?;
            model::Clip::new("streamed", self.decoder.skeleton().clone(), motion)
        };
        run().map(|clip| WasmClip { clip }).map_err(js_error)
    }

    #[wasm_bindgen(js_name = decodeSegmentPositionsCm)]
    pub fn decode_segment_positions_cm(
        &mut self,
        index: usize,
        payload: &[u8],
    ) -> Result<Vec<f32>, JsError> {
        let mut run = || {
            let samples = self.decoder.decode_segment(index, payload)?;
            let skeleton = self.decoder.skeleton();
            let motion = model::Motion::new(
                self.decoder.header().frame_rate,
                skeleton.channel_count(),
                samples,
            )?;
            Ok(Kinematics::new(skeleton)?.positions_cm(skeleton, &motion))
        };
        run().map_err(js_error)
    }
}

/// Sub-clips and splices, for the playground's window preview of slow encodes: while a knob
/// moves it encodes only a window of the clip and shows that decode inside the previous one.
#[wasm_bindgen(js_class = Clip)]
impl WasmClip {
    /// Frames `first_frame .. first_frame + frame_count` as a clip of their own (same name,
    /// skeleton and frame rate). An empty or out-of-range window is an `InvalidParameter`.
    pub fn slice(&self, first_frame: usize, frame_count: usize) -> Result<WasmClip, JsError> {
        let run = || {
            let motion = &self.clip.motion;
            let end = window_end(motion.frame_count(), first_frame, frame_count)?;
            let channels = motion.channels;
            let data = motion.data[first_frame * channels..end * channels].to_vec();
            let motion = model::Motion::new(motion.frame_rate, channels, data)?;
            let (name, skeleton) = (self.clip.name.clone(), self.clip.skeleton.clone());
            Ok(model::Clip { name, skeleton, motion })
        };
        run().map(|clip| WasmClip { clip }).map_err(js_error)
    }

    /// A copy of this clip whose frames from `first_frame` on are `window`'s frames (all of
    /// them, on this clip's skeleton): a window's new decode inside a whole-clip motion.
    #[wasm_bindgen(js_name = spliceFrames)]
    pub fn splice_frames(
        &self,
        window: &WasmClip,
        first_frame: usize,
    ) -> Result<WasmClip, JsError> {
        let run = || {
            let (base, part) = (&self.clip.motion, &window.clip.motion);
            if part.channels != base.channels {
                return Err(Error::parameter(
                    "window",
                    format!("{} channels for a clip of {}", part.channels, base.channels),
                ));
            }
            let end = window_end(base.frame_count(), first_frame, part.frame_count())?;
            let mut clip = self.clip.clone();
            clip.motion.data[first_frame * base.channels..end * base.channels]
                .copy_from_slice(&part.data);
            Ok(clip)
        };
        run().map(|clip| WasmClip { clip }).map_err(js_error)
    }
}

/// End (exclusive) of a non-empty window of `count` frames from `first` inside `frames` frames.
fn window_end(frames: usize, first: usize, count: usize) -> Result<usize, Error> {
    match first.checked_add(count) {
        Some(end) if count > 0 && end <= frames => Ok(end),
        _ => Err(Error::parameter(
            "frames",
            format!("window of {count} frames from frame {first} does not fit a clip of {frames} frames"),
        )),
    }
}
