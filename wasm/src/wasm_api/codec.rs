//! Codec bindings: the registry's descriptors, encode, decode, evaluate, the figures of a
//! picture already decoded, and the cuts of embedded (`spiht`) streams.

use super::clip::WasmClip;
use super::{js_error, shared_resources};
use crate::boundary::to_json;
use crate::codec::{codec_by_name, registry, stream};
use crate::eval::{evaluate, EvalReport, Evaluation, Timings};
use wasm_bindgen::prelude::*;

/// JSON list of the registered codecs' [`crate::codec::CodecInfo`]: parameters, knob, knob
/// scale and capabilities (what `mocap-codec codecs --json` prints).
#[wasm_bindgen(js_name = codecList)]
pub fn codec_list() -> Result<String, JsError> {
    to_json("codec list", &registry().map(|c| c.info())).map_err(js_error)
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

/// Decodes a stream produced by any registered codec. The stream does not carry the clip's
/// name: `name` is what the clip is called (a shipped clip's own name), "decoded" without it.
#[wasm_bindgen(js_name = decodeStream)]
pub fn decode_stream(bytes: &[u8], name: Option<String>) -> Result<WasmClip, JsError> {
    stream::decode_stream(name.as_deref().unwrap_or("decoded"), bytes, &shared_resources())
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
    pub fn report(&self) -> Result<String, JsError> {
        to_json("evaluation report", &self.evaluation.report).map_err(js_error)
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

/// The [`EvalReport`] of a stream the page encoded (or cut) and decoded itself, as
/// `evaluateCodec` would report it, so a picture decoded for the screen is measured without
/// encoding it again: `stream` is `codec` with `params_json` applied to `clip`, `decoded` its
/// decode, and `encode_ms` / `decode_ms` what those took.
#[wasm_bindgen(js_name = measureDecoded)]
#[allow(clippy::too_many_arguments)]
pub fn measure_decoded(
    clip: &WasmClip,
    codec: &str,
    params_json: &str,
    stream: &[u8],
    decoded: &WasmClip,
    encode_ms: f64,
    decode_ms: f64,
) -> Result<String, JsError> {
    let run = || {
        let params = codec_by_name(codec)?.params_from_json(params_json)?;
        let timings = Timings { encode_us: encode_ms * 1000.0, decode_us: decode_ms * 1000.0 };
        let report =
            EvalReport::measure(&clip.clip, codec, &params, stream, &decoded.clip, timings)?;
        to_json("evaluation report", &report)
    };
    run().map_err(js_error)
}

/// Where the bits of a `spiht` stream went, read back from the stream (the bits the decoder
/// reads for every channel, summed over segments; not the planned shares): the JSON of
/// [`crate::codec::spiht::spent::BitAllocation`] — `channels` and `joints` with their `bits`,
/// `side_bits`, `unused_bits`, `payload_bytes`, `stream_bytes`. Other codecs' streams throw.
#[wasm_bindgen(js_name = spihtBitAllocation)]
pub fn spiht_bit_allocation(bytes: &[u8]) -> Result<String, JsError> {
    let allocation = crate::codec::spiht::spent::spent_bits(bytes).map_err(js_error)?;
    to_json("bit allocation", &allocation).map_err(js_error)
}
