//! The `spiht` codec (thesis ch. 6) on the real shared CMU clips: operating points, exact
//! per-segment budgets, embedded truncation, streaming decode, perceptual allocation on the
//! legs, and typed errors on damaged streams.

use crate::common;

use mocap_codec::bitstream::container::read_container;
use mocap_codec::codec::spiht::budget::{segment_budgets, RateTarget};
use mocap_codec::codec::spiht::chains::{BodyPart, Chains};
use mocap_codec::codec::spiht::truncate::truncate_stream;
use mocap_codec::codec::{codec_by_name, stream, Resources};
use mocap_codec::eval::{compare, evaluate, EvalReport, Totals};
use mocap_codec::model::Clip;
use mocap_codec::Error;

fn params(pairs: &[(&str, &str)]) -> mocap_codec::codec::params::Params {
    let given: Vec<(String, String)> =
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    codec_by_name("spiht").and_then(|c| c.params(&given)).expect("valid parameters")
}

fn encode(clip: &Clip, pairs: &[(&str, &str)]) -> Vec<u8> {
    stream::encode_clip(clip, "spiht", &params(pairs), &Resources::default())
        .unwrap_or_else(|e| panic!("{}: {e}", clip.name))
}

fn amc_clips() -> Vec<Clip> {
    let clips: Vec<Clip> = common::all_shared_clips()
        .iter()
        .filter(|p| p.ends_with(".amc"))
        .map(|p| common::load_shared_clip(p))
        .collect();
    assert!(clips.len() >= 15, "expected the 15 shared AMC clips");
    clips
}

fn eval(clip: &Clip, pairs: &[(&str, &str)]) -> EvalReport {
    evaluate(clip, "spiht", &params(pairs), &Resources::default())
        .unwrap_or_else(|e| panic!("{}: {e}", clip.name))
        .report
}

/// Mean joint error of the joints of one body part, weighted by frames.
fn part_error(clips: &[Clip], reports: &[EvalReport], part: BodyPart) -> f64 {
    let (mut sum, mut count) = (0.0, 0.0);
    for (clip, report) in clips.iter().zip(reports) {
        let chains = Chains::of(&clip.skeleton);
        for (j, joint) in report.per_joint.iter().enumerate() {
            if chains.part[j] == part {
                sum += joint.pos_err_mean_cm * report.frames as f64;
                count += report.frames as f64;
            }
        }
    }
    sum / count
}

#[test]
fn operating_points_on_the_shared_set() {
    let clips = amc_clips();
    // The issue's targets at cr 40 (mean 0.437, worst 4.59 cm measured with error feedback);
    // cr 60 has no worst-case target: 8.40 cm measured (16.8 cm without feedback).
    for (cr, mean_limit, worst_limit) in [(40.0, 0.5, 5.0), (60.0, 1.0, 9.0)] {
        let cr_text = cr.to_string();
        let reports: Vec<EvalReport> = clips.iter().map(|c| eval(c, &[("cr", &cr_text)])).collect();
        let total = Totals::of(&reports);
        assert!(
            total.pos_err_mean_cm <= mean_limit,
            "cr {cr}: mean {:.3} cm",
            total.pos_err_mean_cm
        );
        for r in &reports {
            // The rate is honest: header, index and segments together stay within raw / cr.
            assert!(r.cr >= cr, "{}: CR {:.3} below {cr}", r.clip, r.cr);
            assert!(r.cr < cr * 1.02, "{}: CR {:.3} wastes budget", r.clip, r.cr);
            assert!(
                r.pos_err_max_cm < worst_limit,
                "{} at cr {cr}: worst {:.2} cm at {}",
                r.clip,
                r.pos_err_max_cm,
                r.pos_err_max_joint
            );
        }
    }
}

/// Error feedback (boosts on the joints behind each segment's worst error) bounds the worst
/// case at the same rate without raising the mean.
#[test]
fn error_feedback_lowers_the_worst_error_at_equal_rate() {
    let clip = common::load_shared_clip("asf-amc/61/61_09.amc");
    let plain = eval(&clip, &[("cr", "40"), ("feedback", "0")]);
    let fed = eval(&clip, &[("cr", "40")]);
    assert!(fed.cr >= 40.0 && plain.cr >= 40.0);
    assert!(
        fed.pos_err_max_cm < 0.7 * plain.pos_err_max_cm,
        "worst {:.2} cm with feedback, {:.2} cm without",
        fed.pos_err_max_cm,
        plain.pos_err_max_cm
    );
    assert!(fed.pos_err_mean_cm <= plain.pos_err_mean_cm * 1.02);
}

#[test]
fn every_segment_of_every_clip_fills_its_budget_exactly() {
    for path in common::all_shared_clips() {
        let clip = common::load_shared_clip(&path);
        for (pairs, target) in [
            (vec![("cr", "40")], RateTarget::Ratio(40.0)),
            (vec![("kbps", "4"), ("allocation", "proportional")], RateTarget::Kbps(4.0)),
        ] {
            let container = read_container(&encode(&clip, &pairs)).expect("readable");
            let spans: Vec<(u32, u32)> =
                container.segments.iter().map(|s| (s.first_frame, s.frame_count)).collect();
            let budgets =
                segment_budgets(target, &container.header, &container.skeleton, &spans).unwrap();
            for (segment, budget) in container.segments.iter().zip(budgets) {
                // At these rates SPIHT never runs out of bits, so "never above" is "equal".
                assert_eq!(
                    segment.payload.len(),
                    budget,
                    "{path} {pairs:?}: segment at frame {}",
                    segment.first_frame
                );
            }
        }
    }
}

#[test]
fn truncation_is_a_prefix_and_more_bytes_never_raise_the_error() {
    for path in ["asf-amc/02/02_01.amc", "asf-amc/61/61_06.amc", "bvh/94_01.bvh"] {
        let clip = common::load_shared_clip(path);
        for allocation in ["weighted", "proportional"] {
            let source = encode(&clip, &[("cr", "8"), ("allocation", allocation)]);
            let mut last_error = f64::INFINITY;
            let mut last_size = 0;
            for kbps in [1.0, 2.0, 4.0, 8.0, 12.0] {
                let cut = truncate_stream(&source, RateTarget::Kbps(kbps)).expect("truncate");
                let decoded = stream::decode_stream("cut", &cut, &Resources::default())
                    .unwrap_or_else(|e| panic!("{path} {allocation} {kbps}: {e}"));
                let error = compare(&clip, &decoded).expect("compare").pos_err_mean_cm;
                assert!(cut.len() > last_size, "{path} {allocation}: {kbps} kbit/s not larger");
                assert!(
                    error <= last_error,
                    "{path} {allocation}: {kbps} kbit/s error {error:.4} above {last_error:.4}"
                );
                (last_error, last_size) = (error, cut.len());
                if allocation == "weighted" {
                    // One embedded stream: every cut segment is a prefix of the original (a
                    // direct encode at the lower rate may choose other error-feedback boosts).
                    let (whole, part) = (read_container(&source), read_container(&cut));
                    for (a, b) in whole.unwrap().segments.iter().zip(part.unwrap().segments) {
                        assert!(a.payload.starts_with(&b.payload), "{path} {kbps}: not a prefix");
                    }
                }
            }
        }
    }
}

#[test]
fn streaming_decoder_matches_the_whole_stream_decoder() {
    let clip = common::load_shared_clip("asf-amc/09/09_06.amc");
    let bytes = encode(&clip, &[("cr", "40"), ("window", "64")]);
    let whole = stream::decode_stream("whole", &bytes, &Resources::default()).unwrap();
    let mut decoder = stream::StreamDecoder::new(&bytes, &Resources::default()).unwrap();
    let entries = decoder.segments().to_vec();
    assert!(entries.len() >= 2);
    let mut samples = Vec::new();
    for (i, entry) in entries.iter().enumerate() {
        let payload = &bytes[entry.offset..entry.offset + entry.length];
        samples.extend(decoder.decode_segment(i, payload).unwrap());
    }
    assert_eq!(samples, whole.motion.data);
    // A payload that is not the indexed one is refused with a typed error.
    let first = &bytes[entries[0].offset..entries[0].offset + entries[0].length];
    assert!(matches!(
        decoder.decode_segment(1, first),
        Err(Error::Truncated { .. } | Error::Corrupt { .. })
    ));
    assert!(matches!(decoder.decode_segment(99, first), Err(Error::InvalidParameter { .. })));
}

/// Table 6.3's rationale: scoring the legs above the rest lowers the leg error at equal CR,
/// against both the same coder without the body-part factor and uniform weights.
#[test]
fn body_part_scores_lower_the_leg_error_at_equal_rate() {
    let clips = amc_clips();
    let run = |factors: &str| -> Vec<EvalReport> {
        clips.iter().map(|c| eval(c, &[("cr", "40"), ("factors", factors)])).collect()
    };
    let perceptual = run("body+impact");
    let legs = part_error(&clips, &perceptual, BodyPart::Legs);
    for baseline in ["impact", "none"] {
        let other = part_error(&clips, &run(baseline), BodyPart::Legs);
        assert!(legs < other, "legs: body+impact {legs:.3} cm vs {baseline} {other:.3} cm");
    }
}

#[test]
fn damaged_and_cut_streams_give_typed_errors() {
    let clip = common::load_shared_clip("asf-amc/02/02_02.amc");
    let bytes = encode(&clip, &[]);
    common::assert_damage_detected("spiht", &bytes);
    for cut in (0..bytes.len()).step_by((bytes.len() / 97).max(1)) {
        let _ = truncate_stream(&bytes[..cut], RateTarget::Kbps(2.0));
    }
    let wavelet = common::encode_with_defaults(&clip, "wavelet");
    assert!(matches!(
        truncate_stream(&wavelet, RateTarget::Kbps(2.0)),
        Err(Error::Unsupported { .. })
    ));
    assert!(matches!(
        truncate_stream(&bytes, RateTarget::Kbps(-1.0)),
        Err(Error::InvalidParameter { .. })
    ));
    let bad_window = codec_by_name("spiht").unwrap().params(&[("window".into(), "100".into())]);
    let encoded =
        bad_window.and_then(|p| stream::encode_clip(&clip, "spiht", &p, &Resources::default()));
    assert!(matches!(encoded, Err(Error::InvalidParameter { .. })));
}
