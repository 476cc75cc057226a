//! Codecs on the real shared CMU clips: exactness of `lossless`, the rate–distortion
//! behaviour of `wavelet` (thesis ch. 3), and the contract every registered codec meets
//! (round trip, typed errors on damaged streams).

use crate::common;

use std::sync::Arc;

use mocap_codec::codec::primitives::{BuildSettings, Database};
use mocap_codec::codec::{codec_by_name, registry, stream, Resources};
use mocap_codec::eval::{evaluate, EvalReport, Totals};
use mocap_codec::model::Clip;

fn params(codec: &str, pairs: &[(&str, &str)]) -> mocap_codec::codec::params::Params {
    let given: Vec<(String, String)> =
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    codec_by_name(codec).and_then(|c| c.params(&given)).expect("valid parameters")
}

fn amc_clips() -> Vec<Clip> {
    common::all_shared_clips()
        .iter()
        .filter(|p| p.ends_with(".amc"))
        .map(|p| common::load_shared_clip(p))
        .collect()
}

fn eval(clip: &Clip, codec: &str, pairs: &[(&str, &str)]) -> EvalReport {
    evaluate(clip, codec, &params(codec, pairs), &Resources::default())
        .unwrap_or_else(|e| panic!("{}: {e}", clip.name))
        .report
}

#[test]
fn lossless_reproduces_every_sample_of_every_clip() {
    for path in common::all_shared_clips() {
        let clip = common::load_shared_clip(&path);
        let bytes =
            stream::encode_clip(&clip, "lossless", &params("lossless", &[]), &Resources::default())
                .expect("encode");
        let decoded =
            stream::decode_stream(&clip.name, &bytes, &Resources::default()).expect("decode");
        assert_eq!(decoded.skeleton, clip.skeleton, "{path}: skeleton block");
        let same = decoded
            .motion
            .data
            .iter()
            .zip(&clip.motion.data)
            .all(|(a, b)| a.to_bits() == b.to_bits());
        assert!(
            same && decoded.motion.data.len() == clip.motion.data.len(),
            "{path}: samples differ"
        );
        assert!(bytes.len() < clip.motion.data.len() * 4, "{path}: lossless larger than raw");
    }
}

#[test]
fn wavelet_error_falls_and_size_grows_with_alpha() {
    for path in ["asf-amc/02/02_01.amc", "asf-amc/61/61_06.amc", "bvh/94_01.bvh"] {
        let clip = common::load_shared_clip(path);
        let reports: Vec<EvalReport> = ["0.01", "0.03", "0.1", "0.3"]
            .iter()
            .map(|a| eval(&clip, "wavelet", &[("alpha", a)]))
            .collect();
        for pair in reports.windows(2) {
            assert!(
                pair[1].payload_bytes > pair[0].payload_bytes,
                "{path}: size must grow with alpha"
            );
            assert!(
                pair[1].pos_err_mean_cm < pair[0].pos_err_mean_cm,
                "{path}: error must fall with alpha"
            );
        }
    }
}

#[test]
fn wavelet_at_full_alpha_and_fine_quantisation_is_near_lossless() {
    let clip = common::load_shared_clip("asf-amc/02/02_01.amc");
    let report = eval(&clip, "wavelet", &[("alpha", "1"), ("qp", "16")]);
    assert!(report.pos_err_max_cm < 0.05, "max error {} cm", report.pos_err_max_cm);
}

/// The thesis's "little visible difference" point: over the whole shared AMC set, a total CR
/// of at least 25:1 with mean joint error at most 1 cm, and no clip's worst joint error
/// exploding (angle channels are unwrapped before the transform).
#[test]
fn wavelet_reaches_25_to_1_at_one_centimetre_on_the_shared_set() {
    let clips = amc_clips();
    assert!(clips.len() >= 15, "expected the 15 shared AMC clips");
    let reports: Vec<EvalReport> =
        clips.iter().map(|c| eval(c, "wavelet", &[("alpha", OPERATING_ALPHA)])).collect();
    let total = Totals::of(&reports);
    assert!(total.cr >= 25.0, "total CR {:.1}:1", total.cr);
    assert!(total.pos_err_mean_cm <= 1.0, "mean error {:.3} cm", total.pos_err_mean_cm);
    for r in &reports {
        assert!(
            r.pos_err_max_cm < 15.0,
            "{}: worst joint error {:.2} cm at {}",
            r.clip,
            r.pos_err_max_cm,
            r.pos_err_max_joint
        );
    }
}

/// The `alpha` the closing note reports as the 25:1 point (found with `mocap-codec sweep`).
const OPERATING_ALPHA: &str = "0.1";

#[test]
fn baseline_weightings_run_and_differ() {
    let clip = common::load_shared_clip("asf-amc/05/05_02.amc");
    let perceptual = eval(&clip, "wavelet", &[("alpha", "0.05")]);
    let bone = eval(&clip, "wavelet", &[("alpha", "0.05"), ("weights", "bone")]);
    let uniform = eval(&clip, "wavelet", &[("alpha", "0.05"), ("weights", "uniform")]);
    assert!(perceptual.pos_err_mean_cm != uniform.pos_err_mean_cm);
    assert!(bone.pos_err_mean_cm != uniform.pos_err_mean_cm);
    // Same coefficient count, so sizes stay within a factor of two of each other.
    for r in [&bone, &uniform] {
        let ratio = r.payload_bytes as f64 / perceptual.payload_bytes as f64;
        assert!((0.5..2.0).contains(&ratio), "payload ratio {ratio}");
    }
}

/// The contract every registered codec meets, so a codec added to the registry is checked here
/// without touching this file: at its defaults a real clip decodes to the clip's frames and
/// channels with finite samples, and damaged or cut streams give typed errors.
#[test]
fn every_registered_codec_round_trips_and_refuses_damage() {
    let clip = common::load_shared_clip("asf-amc/09/09_06.amc");
    let training: Vec<Clip> =
        ["asf-amc/02/02_02.amc", "asf-amc/61/61_04.amc"].map(common::load_shared_clip).into();
    let database = Database::build(&training, &BuildSettings::default()).expect("database builds");
    let with_database = Resources { primitive_database: Some(Arc::new(database)) };
    for codec in registry() {
        let info = codec.info();
        let resources = if info.capabilities.needs_database {
            with_database.clone()
        } else {
            Resources::default()
        };
        let defaults = codec.params(&[]).expect("defaults are valid");
        let bytes = stream::encode_clip(&clip, info.name, &defaults, &resources)
            .unwrap_or_else(|e| panic!("{}: encode: {e}", info.name));
        let decoded = stream::decode_stream(info.name, &bytes, &resources)
            .unwrap_or_else(|e| panic!("{}: decode: {e}", info.name));
        assert_eq!(decoded.motion.frame_count(), clip.motion.frame_count(), "{}", info.name);
        assert_eq!(decoded.motion.channels, clip.motion.channels, "{}", info.name);
        assert!(
            decoded.motion.data.iter().all(|v| v.is_finite()),
            "{}: non-finite sample",
            info.name
        );
        common::assert_damage_detected_with(info.name, &bytes, &resources);
    }
}
