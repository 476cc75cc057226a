//! `Clip` bindings: parse BVH or ASF/AMC, read a clip's skeleton and motion in the layouts
//! three.js wants (world positions, local rotations, rest offsets, bone data), measure one clip
//! against another, and cut or splice frame windows for the playground's window previews.
//! Every array is `f32` in cm (or quaternions `x, y, z, w`) with its layout in its doc.

use super::js_error;
use crate::boundary::{to_json, ClipSummary};
use crate::error::Error;
use crate::model::{self, Kinematics};
use crate::parse::{parse_amc, parse_asf, parse_bvh_at, write_bvh};
use wasm_bindgen::prelude::*;

/// A parsed or decoded clip.
#[wasm_bindgen(js_name = Clip)]
pub struct WasmClip {
    pub(super) clip: model::Clip,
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

    /// The JSON of [`ClipSummary`] (what `mocap-codec info --json` prints).
    pub fn info(&self) -> Result<String, JsError> {
        to_json("clip summary", &ClipSummary::of(&self.clip)).map_err(js_error)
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
        to_json("error report", &report).map_err(js_error)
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
