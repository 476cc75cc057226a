//! Streaming bindings: a `StreamDecoder` that decodes segments as they arrive (memory bounded
//! by one segment), and the crowd's sharing of one rate, or of one on-screen error, among
//! characters.

use super::clip::WasmClip;
use super::{js_error, shared_resources};
use crate::boundary::to_json;
use crate::codec::{crowd, stream};
use crate::error::Error;
use crate::model::{self, Kinematics};
use wasm_bindgen::prelude::*;

/// Shares `total_kbps` among characters by distance to the camera (thesis eqs. 6.4–6.5):
/// `distances_json` is a JSON array of positive distances, the result a JSON array of
/// per-character kbit/s in the same order (the nearest gets the most).
#[wasm_bindgen(js_name = crowdBudgets)]
pub fn crowd_budgets(distances_json: &str, total_kbps: f64) -> Result<String, JsError> {
    let run = || {
        let budgets = crowd::crowd_budgets(&characters(distances_json)?, total_kbps)?;
        to_json("crowd budgets", &budgets)
    };
    run().map_err(js_error)
}

/// Each character's error bound, in cm, when the nearest may be off by `nearest_cm`
/// (`crowd::crowd_bounds`: proportional to distance): a JSON array in `distances_json`'s order.
#[wasm_bindgen(js_name = crowdBounds)]
pub fn crowd_bounds(distances_json: &str, nearest_cm: f64) -> Result<String, JsError> {
    let run = || {
        let bounds = crowd::crowd_bounds(&characters(distances_json)?, nearest_cm)?;
        to_json("crowd bounds", &bounds)
    };
    run().map_err(js_error)
}

/// Characters at the distances of a JSON array of numbers.
fn characters(distances_json: &str) -> Result<Vec<crowd::Character>, Error> {
    let distances: Vec<f64> = serde_json::from_str(distances_json)
        .map_err(|e| Error::parameter("distances", format!("not a JSON array of numbers: {e}")))?;
    Ok(distances.into_iter().map(crowd::Character::at).collect())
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
