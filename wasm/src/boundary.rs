//! The shapes that cross the crate's edge: every JSON answer of the WASM bindings and of the
//! CLI's `--json` is the serde form of one struct of this crate, and the TypeScript types the
//! page uses are generated from those structs into `web/src/codec/boundary-types.ts`.
//!
//! Contract:
//! - One struct per answer, shared by both front ends: a clip's summary is [`ClipSummary`]
//!   (`Clip.info()`, `mocap-codec info --json`), an evaluation [`crate::eval::EvalReport`]
//!   (`Evaluation.report()`, `measureDecoded`, `eval --json`), a codec
//!   [`crate::codec::CodecInfo`] (`codecList()`, `codecs --json`).
//! - JSON is written by [`to_json`] only, so a failure is always [`Error::Serialise`].
//! - `boundary-types.ts` is generated, never edited: the test below fails when it is stale and
//!   rewrites it when run with `MOCAP_WRITE_BOUNDARY_TYPES=1`
//!   (`MOCAP_WRITE_BOUNDARY_TYPES=1 cargo test --lib boundary`).
//!
//! The generator is ts-rs, not tsify-next: ts-rs is a dev-dependency whose derive exists only
//! under `cfg(test)`, so the WASM binary and the bindings' signatures stay as they are (JSON
//! strings), while tsify-next would change every binding to `JsValue` via serde-wasm-bindgen
//! and ship its glue. ts-rs reads the serde attributes, so the types follow the JSON exactly.

use crate::error::{Error, Result};
use crate::model::Clip;
use serde::Serialize;

/// The JSON of an answer. `what` names it in the error.
pub fn to_json<T: Serialize + ?Sized>(what: &str, value: &T) -> Result<String> {
    serde_json::to_string(value)
        .map_err(|e| Error::Serialise { what: what.to_string(), message: e.to_string() })
}

/// What a clip is: its skeleton, motion and units.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct ClipSummary {
    /// The clip's name (as in [`crate::eval::EvalReport::clip`]).
    pub clip: String,
    /// The file format it was read from (`Bvh`, `AsfAmc`, …).
    pub source: String,
    pub joints: usize,
    pub end_sites: usize,
    pub channels: usize,
    pub frames: usize,
    pub fps: f64,
    pub duration_s: f64,
    /// Centimetres per skeleton length unit.
    pub unit_cm: f64,
    pub angle_unit: String,
    /// The skeleton's rest height in cm: vertical extent of the rest-pose joint positions
    /// (lowest foot joint to the head's top) × `unit_cm` ([`crate::model::Skeleton::rest_height_cm`]).
    pub rest_height_cm: f64,
    /// Set when `rest_height_cm` is implausible for a human (below 50 or above 300 cm): the
    /// length unit is probably wrong, and the text says what to pass (`--unit-cm`).
    pub unit_warning: Option<String>,
}

impl ClipSummary {
    pub fn of(clip: &Clip) -> ClipSummary {
        let skeleton = &clip.skeleton;
        ClipSummary {
            clip: clip.name.clone(),
            source: format!("{:?}", skeleton.source),
            joints: skeleton.joints.len(),
            end_sites: skeleton.joints.iter().filter(|j| j.is_end_site).count(),
            channels: skeleton.channel_count(),
            frames: clip.motion.frame_count(),
            fps: clip.motion.frame_rate,
            duration_s: clip.motion.duration_seconds(),
            unit_cm: skeleton.unit_cm,
            angle_unit: format!("{:?}", skeleton.angle_unit),
            rest_height_cm: skeleton.rest_height_cm(),
            unit_warning: skeleton.unit_warning(),
        }
    }
}

/// A primitive database once loaded (`loadPrimitiveDatabase`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(test, derive(ts_rs::TS))]
pub struct DatabaseSummary {
    /// crc32 of the file, 8 hex digits: the id streams encoded with it carry.
    pub id: String,
    pub bytes: usize,
    pub joints: usize,
    pub primitives: usize,
    /// Names of the training clips, in training order.
    pub training: Vec<String>,
}

impl DatabaseSummary {
    pub fn of(database: &crate::codec::primitives::Database) -> DatabaseSummary {
        DatabaseSummary {
            id: format!("{:08x}", database.id),
            bytes: database.file_bytes,
            joints: database.joints.len(),
            primitives: database.joints.iter().map(|j| j.primitives.len()).sum(),
            training: database.training.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blend::Transition;
    use crate::codec::params::{ParamKind, ParamSpec, ParamValue, Params};
    use crate::codec::spiht::spent::{BitAllocation, ChannelBits, JointBits};
    use crate::codec::{Capabilities, CodecInfo, KnobScale};
    use crate::eval::{ErrorReport, EvalReport, JointError};
    use ts_rs::{Config, TS};

    const GENERATED: &str = "web/src/codec/boundary-types.ts";

    /// Every boundary type, dependencies first, as one TypeScript module.
    fn typescript() -> String {
        // JSON numbers are JS numbers: byte and bit counts stay far below 2^53.
        let cfg = Config::new().with_large_int("number");
        let decls = [
            ClipSummary::decl(&cfg),
            DatabaseSummary::decl(&cfg),
            ParamKind::decl(&cfg),
            ParamSpec::decl(&cfg),
            ParamValue::decl(&cfg),
            Params::decl(&cfg),
            KnobScale::decl(&cfg),
            Capabilities::decl(&cfg),
            CodecInfo::decl(&cfg),
            JointError::decl(&cfg),
            ErrorReport::decl(&cfg),
            EvalReport::decl(&cfg),
            Transition::decl(&cfg),
            ChannelBits::decl(&cfg),
            JointBits::decl(&cfg),
            BitAllocation::decl(&cfg),
        ];
        let mut out = String::from(
            "// Generated by wasm/src/boundary.rs (ts-rs) from the codec crate's serde structs: do not edit.\n\
             // Regenerate: cd wasm && MOCAP_WRITE_BOUNDARY_TYPES=1 cargo test --lib boundary\n",
        );
        for decl in decls {
            out.push_str("\nexport ");
            out.push_str(&decl);
            out.push('\n');
        }
        out
    }

    #[test]
    fn typescript_types_are_current() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(GENERATED);
        let expected = typescript();
        if std::env::var_os("MOCAP_WRITE_BOUNDARY_TYPES").is_some() {
            std::fs::write(&path, &expected).unwrap();
        }
        let committed = std::fs::read_to_string(&path).unwrap_or_default();
        assert!(
            committed == expected,
            "{GENERATED} is stale: regenerate it with \
             `cd wasm && MOCAP_WRITE_BOUNDARY_TYPES=1 cargo test --lib boundary`"
        );
    }

    #[test]
    fn codec_descriptors_serialise_with_the_typescript_field_names() {
        let json = to_json("codecs", &crate::codec::registry().map(|c| c.info())).unwrap();
        let codecs: serde_json::Value = serde_json::from_str(&json).unwrap();
        let spiht = codecs.as_array().unwrap().iter().find(|c| c["name"] == "spiht").unwrap();
        assert_eq!(spiht["knobScale"], "log");
        assert_eq!(spiht["capabilities"]["embedded"], true);
        assert_eq!(spiht["capabilities"]["needsDatabase"], false);
        assert_eq!(spiht["capabilities"]["sequential"], false);
        assert_eq!(spiht["params"][0]["kind"], "number");
        assert_eq!(spiht["params"][0]["integer"], false);
        let bounded = codecs.as_array().unwrap().iter().find(|c| c["name"] == "bounded").unwrap();
        assert_eq!(bounded["capabilities"]["errorBound"], true);
        assert_eq!(spiht["capabilities"]["errorBound"], false);
    }
}
