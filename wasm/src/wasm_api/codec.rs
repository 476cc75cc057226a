//! Codec bindings: the registry's descriptors, encode, decode, evaluate, the figures of a
//! picture already decoded, and the cuts of embedded (`spiht`) streams.

use super::clip::WasmClip;
use super::{js_error, shared_resources};
use crate::codec::{codec_by_name, registry, stream, CodecInfo};
use crate::error::Error;
use crate::eval::{evaluate, Evaluation};
use wasm_bindgen::prelude::*;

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

/// Where the bits of a `spiht` stream went, read back from the stream (the bits the decoder
/// reads for every channel, summed over segments; not the planned shares): the JSON of
/// [`crate::codec::spiht::spent::BitAllocation`] — `channels` and `joints` with their `bits`,
/// `side_bits`, `unused_bits`, `payload_bytes`, `stream_bytes`. Other codecs' streams throw.
#[wasm_bindgen(js_name = spihtBitAllocation)]
pub fn spiht_bit_allocation(bytes: &[u8]) -> Result<String, JsError> {
    let allocation = crate::codec::spiht::spent::spent_bits(bytes).map_err(js_error)?;
    serde_json::to_string(&allocation).map_err(|e| JsError::new(&e.to_string()))
}
