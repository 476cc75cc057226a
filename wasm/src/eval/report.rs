//! One evaluation: encode a clip with a codec, decode it, and measure everything.
//! The JSON field names of [`EvalReport`] are a contract (CLI `eval --json`, the web page,
//! benchmark scripts): add fields freely, never rename.

use super::clock::now_us;
use super::error_metrics::{compare, JointError};
use super::size::SizeMetrics;
use crate::codec::params::Params;
use crate::codec::stream::{decode_stream, encode_clip};
use crate::codec::Resources;
use crate::error::Result;
use crate::model::Clip;
use serde::Serialize;

/// Flat report of one clip × codec × parameter set.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct EvalReport {
    pub clip: String,
    pub codec: String,
    pub params: Params,
    pub frames: usize,
    pub fps: f64,
    pub channels: usize,
    pub raw_bytes: u64,
    pub payload_bytes: u64,
    pub skeleton_bytes: u64,
    pub cr: f64,
    pub kbps: f64,
    pub pos_err_mean_cm: f64,
    pub pos_err_rms_cm: f64,
    pub pos_err_max_cm: f64,
    pub pos_err_max_joint: String,
    pub vtx_err_max_cm: f64,
    pub vtx_err_p99_cm: f64,
    pub rot_err_mean_deg: f64,
    pub rot_err_max_deg: f64,
    /// Single-run wall-clock timings (criterion benchmarks give the careful figures).
    pub encode_us_per_frame: f64,
    pub decode_us_per_frame: f64,
    pub per_joint: Vec<JointError>,
    /// The original's rest height in cm, as in [`crate::boundary::ClipSummary`].
    pub rest_height_cm: f64,
    /// Set when that height is implausible for a human (below 50 or above 300 cm): a wrong
    /// length unit scales every cm figure above; the text says what to pass (`--unit-cm`).
    pub unit_warning: Option<String>,
}

/// A report together with what was measured.
pub struct Evaluation {
    pub report: EvalReport,
    pub stream: Vec<u8>,
    pub decoded: Clip,
}

/// Encodes `clip` with `codec`, decodes the stream and compares it with the original.
pub fn evaluate(
    clip: &Clip,
    codec: &str,
    params: &Params,
    resources: &Resources,
) -> Result<Evaluation> {
    let start = now_us();
    let stream = encode_clip(clip, codec, params, resources)?;
    let encoded_at = now_us();
    let decoded = decode_stream(&clip.name, &stream, resources)?;
    let decoded_at = now_us();
    let timings = Timings { encode_us: encoded_at - start, decode_us: decoded_at - encoded_at };
    let report = EvalReport::measure(clip, codec, params, &stream, &decoded, timings)?;
    Ok(Evaluation { report, stream, decoded })
}

/// Wall-clock time of one encode and one decode of a whole clip, in µs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Timings {
    pub encode_us: f64,
    pub decode_us: f64,
}

impl EvalReport {
    /// The report of `stream` (`codec` with `params` applied to `clip`) and of `decoded`, its
    /// decode: what [`evaluate`] reports, for a stream a front end encoded and decoded itself
    /// (the playground measures the picture on screen without encoding it again).
    pub fn measure(
        clip: &Clip,
        codec: &str,
        params: &Params,
        stream: &[u8],
        decoded: &Clip,
        timings: Timings,
    ) -> Result<EvalReport> {
        let frames = clip.motion.frame_count();
        let per_frame = |us: f64| if frames > 0 { us / frames as f64 } else { 0.0 };
        let sizes =
            SizeMetrics::of_stream(stream, frames, clip.motion.channels, clip.motion.frame_rate)?;
        let errors = compare(clip, decoded)?;
        Ok(EvalReport {
            clip: clip.name.clone(),
            codec: codec.to_string(),
            params: params.clone(),
            frames,
            fps: clip.motion.frame_rate,
            channels: clip.motion.channels,
            raw_bytes: sizes.raw_bytes,
            payload_bytes: sizes.payload_bytes,
            skeleton_bytes: sizes.skeleton_bytes,
            cr: sizes.cr,
            kbps: sizes.kbps,
            pos_err_mean_cm: errors.pos_err_mean_cm,
            pos_err_rms_cm: errors.pos_err_rms_cm,
            pos_err_max_cm: errors.pos_err_max_cm,
            pos_err_max_joint: errors.pos_err_max_joint,
            vtx_err_max_cm: errors.vtx_err_max_cm,
            vtx_err_p99_cm: errors.vtx_err_p99_cm,
            rot_err_mean_deg: errors.rot_err_mean_deg,
            rot_err_max_deg: errors.rot_err_max_deg,
            encode_us_per_frame: per_frame(timings.encode_us),
            decode_us_per_frame: per_frame(timings.decode_us),
            per_joint: errors.per_joint,
            rest_height_cm: clip.skeleton.rest_height_cm(),
            unit_warning: clip.skeleton.unit_warning(),
        })
    }
}

/// Figures over several clips: sizes summed, errors weighted by frames × joints.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Totals {
    pub clips: usize,
    pub frames: usize,
    pub raw_bytes: u64,
    pub payload_bytes: u64,
    pub cr: f64,
    pub kbps: f64,
    pub pos_err_mean_cm: f64,
    pub pos_err_max_cm: f64,
    pub vtx_err_max_cm: f64,
}

impl Totals {
    pub fn of(reports: &[EvalReport]) -> Totals {
        let raw_bytes = reports.iter().map(|r| r.raw_bytes).sum();
        let payload_bytes: u64 = reports.iter().map(|r| r.payload_bytes).sum();
        let seconds: f64 = reports.iter().map(|r| r.frames as f64 / r.fps).sum();
        let weight = |r: &EvalReport| (r.frames * r.per_joint.len()) as f64;
        let weights: f64 = reports.iter().map(weight).sum();
        let max = |f: fn(&EvalReport) -> f64| reports.iter().map(f).fold(0.0f64, f64::max);
        Totals {
            clips: reports.len(),
            frames: reports.iter().map(|r| r.frames).sum(),
            raw_bytes,
            payload_bytes,
            cr: if payload_bytes > 0 { raw_bytes as f64 / payload_bytes as f64 } else { 0.0 },
            kbps: if seconds > 0.0 { payload_bytes as f64 * 8.0 / seconds / 1000.0 } else { 0.0 },
            pos_err_mean_cm: if weights > 0.0 {
                reports.iter().map(|r| r.pos_err_mean_cm * weight(r)).sum::<f64>() / weights
            } else {
                0.0
            },
            pos_err_max_cm: max(|r| r.pos_err_max_cm),
            vtx_err_max_cm: max(|r| r.vtx_err_max_cm),
        }
    }
}
