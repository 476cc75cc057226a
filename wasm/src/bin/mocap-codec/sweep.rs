//! `sweep`: evaluate clips over a range of one codec parameter (an R–D curve).

use mocap_codec::codec::{codec_by_name, Resources};
use mocap_codec::eval::{evaluate, EvalReport, Totals};
use mocap_codec::model::Clip;
use mocap_codec::{Error, Result};

/// Guard against a typo such as `alpha=0:1:0.0000001` running for hours.
const MAX_STEPS: usize = 1000;

/// `NAME=FROM:TO:STEP`.
pub struct ParamRange {
    pub name: String,
    values: Vec<f64>,
}

impl ParamRange {
    pub fn parse(text: &str) -> Result<ParamRange> {
        let malformed = || Error::parameter("param", format!("`{text}` is not NAME=FROM:TO:STEP"));
        let (name, range) = text.split_once('=').ok_or_else(malformed)?;
        let parts: Vec<f64> = range
            .split(':')
            .map(|p| p.trim().parse::<f64>())
            .collect::<std::result::Result<_, _>>()
            .map_err(|_| malformed())?;
        let [from, to, step] = parts[..] else { return Err(malformed()) };
        if !(from.is_finite() && to.is_finite() && step.is_finite() && step > 0.0 && to >= from) {
            return Err(Error::parameter("param", "need FROM ≤ TO and a positive STEP"));
        }
        let count = ((to - from) / step + 1e-9).floor() as usize + 1;
        Error::check_limit("sweep steps", count as u64, MAX_STEPS as u64)?;
        // Values are computed from the index (not accumulated) and rounded to the step's
        // precision, so `0.002:0.03:0.002` prints 0.012, not 0.012000000000000002.
        let decimals = (-step.log10().floor()).max(0.0) as i32 + 3;
        let scale = 10f64.powi(decimals);
        let values =
            (0..count).map(|i| ((from + i as f64 * step) * scale).round() / scale).collect();
        Ok(ParamRange { name: name.trim().to_string(), values })
    }
}

/// One row: a clip (or "ALL") at one parameter value.
pub struct Row {
    pub clip: String,
    pub value: f64,
    pub report: Option<EvalReport>,
    pub totals: Totals,
}

pub fn run(
    clips: &[Clip],
    codec: &str,
    fixed: &[(String, String)],
    range: &ParamRange,
    resources: &Resources,
) -> Result<Vec<Row>> {
    let codec_impl = codec_by_name(codec)?;
    let mut rows = Vec::new();
    for &value in &range.values {
        let mut given = fixed.to_vec();
        given.retain(|(k, _)| k != &range.name);
        given.push((range.name.clone(), value.to_string()));
        let params = codec_impl.params(&given)?;
        let mut reports = Vec::with_capacity(clips.len());
        for clip in clips {
            let report = evaluate(clip, codec, &params, resources)?.report;
            let totals = Totals::of(std::slice::from_ref(&report));
            rows.push(Row { clip: clip.name.clone(), value, totals, report: Some(report.clone()) });
            reports.push(report);
        }
        if clips.len() > 1 {
            rows.push(Row {
                clip: "ALL".into(),
                value,
                report: None,
                totals: Totals::of(&reports),
            });
        }
    }
    Ok(rows)
}

pub fn print(rows: &[Row], name: &str, csv: bool) -> Result<()> {
    if csv {
        say!("clip,{name},frames,payload_bytes,cr,kbps,pos_err_mean_cm,pos_err_max_cm,vtx_err_max_cm,rot_err_mean_deg");
    } else {
        say!(
            "{:<14} {:>9} {:>8} {:>10} {:>9} {:>9} {:>9} {:>9}",
            "clip",
            name,
            "frames",
            "CR",
            "kbit/s",
            "mean cm",
            "max cm",
            "vtx cm"
        );
    }
    for row in rows {
        let t = &row.totals;
        let rot =
            row.report.as_ref().map(|r| format!("{:.4}", r.rot_err_mean_deg)).unwrap_or_default();
        if csv {
            say!(
                "{},{},{},{},{:.3},{:.3},{:.4},{:.4},{:.4},{}",
                row.clip,
                row.value,
                t.frames,
                t.payload_bytes,
                t.cr,
                t.kbps,
                t.pos_err_mean_cm,
                t.pos_err_max_cm,
                t.vtx_err_max_cm,
                rot
            );
        } else {
            say!(
                "{:<14} {:>9} {:>8} {:>8.1}:1 {:>9.2} {:>9.3} {:>9.3} {:>9.3}",
                row.clip,
                row.value,
                t.frames,
                t.cr,
                t.kbps,
                t.pos_err_mean_cm,
                t.pos_err_max_cm,
                t.vtx_err_max_cm
            );
        }
    }
    Ok(())
}
