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
use crate::parse::{parse_amc, parse_asf, parse_bvh, write_bvh};
use std::sync::Mutex;
use wasm_bindgen::prelude::*;

static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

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
    /// Parses BVH text; `unit_cm` is the length of one file unit in centimetres.
    #[wasm_bindgen(js_name = fromBvh)]
    pub fn from_bvh(name: &str, text: &str, unit_cm: f64) -> Result<WasmClip, JsError> {
        parse_bvh(name, text, unit_cm).map(|clip| WasmClip { clip }).map_err(js_error)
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
        stream::encode_clip(&clip.clip, codec, &params, &Resources::default())
    };
    run().map_err(js_error)
}

/// Decodes a stream produced by any registered codec.
#[wasm_bindgen(js_name = decodeStream)]
pub fn decode_stream(bytes: &[u8]) -> Result<WasmClip, JsError> {
    stream::decode_stream("decoded", bytes, &Resources::default())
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
        evaluate(&clip.clip, codec, &params, &Resources::default())
    };
    run().map(|evaluation| WasmEvaluation { evaluation }).map_err(js_error)
}
