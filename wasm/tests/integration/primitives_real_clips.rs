//! The `primitives` codec (thesis ch. 5) and temporal blending (ch. 4) on the real shared
//! clips, with a database trained on 02_02 and 61_04 (the thesis's training clips we have).
//!
//! The tables (`--nocapture`) are the figures quoted in the report:
//! `cargo test --release --test integration primitives_real_clips -- --nocapture`.

use crate::common;

use mocap_codec::bitstream::container::{read_index, read_segment};
use mocap_codec::blend::{blend, BlendOptions};
use mocap_codec::codec::primitives::quaternion_motion::RotatingJoint;
use mocap_codec::codec::primitives::slerp::distance;
use mocap_codec::codec::primitives::{joint_thresholds, lower_body, BuildSettings, Database};
use mocap_codec::codec::skeleton_block::read_skeleton;
use mocap_codec::codec::{codec_by_name, stream, Resources};
use mocap_codec::eval::{evaluate, EvalReport, Totals};
use mocap_codec::model::{Axis, Clip, Kinematics, Quat};
use mocap_codec::Error;
use std::sync::{Arc, OnceLock};

const TRAINING: [&str; 2] = ["asf-amc/02/02_02.amc", "asf-amc/61/61_04.amc"];

fn training_clips() -> Vec<Clip> {
    TRAINING.iter().map(|p| common::load_shared_clip(p)).collect()
}

fn database() -> &'static Arc<Database> {
    static DB: OnceLock<Arc<Database>> = OnceLock::new();
    DB.get_or_init(|| {
        Arc::new(Database::build(&training_clips(), &BuildSettings::default()).expect("builds"))
    })
}

fn resources() -> Resources {
    Resources { primitive_database: Some(Arc::clone(database())) }
}

fn params(pairs: &[(&str, &str)]) -> mocap_codec::codec::params::Params {
    let given: Vec<(String, String)> =
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    codec_by_name("primitives").and_then(|c| c.params(&given)).expect("valid parameters")
}

fn eval(clip: &Clip, pairs: &[(&str, &str)]) -> EvalReport {
    evaluate(clip, "primitives", &params(pairs), &resources())
        .unwrap_or_else(|e| panic!("{}: {e}", clip.name))
        .report
}

fn untrained_amc() -> Vec<String> {
    common::all_shared_clips()
        .into_iter()
        .filter(|p| p.ends_with(".amc") && !TRAINING.contains(&p.as_str()))
        .collect()
}

#[test]
fn database_build_is_deterministic_and_round_trips() {
    let start = std::time::Instant::now();
    let again = Database::build(&training_clips(), &BuildSettings::default()).expect("builds");
    eprintln!(
        "database: {} joints, {} primitives, {} bytes, built in {:.2} s",
        again.joints.len(),
        again.joints.iter().map(|j| j.primitives.len()).sum::<usize>(),
        again.file_bytes,
        start.elapsed().as_secs_f64()
    );
    let bytes = database().to_bytes();
    assert_eq!(again.to_bytes(), bytes, "same training clips → byte-identical database");
    assert_eq!(&Database::from_bytes(&bytes).expect("parses"), database().as_ref());
    assert_eq!(again.joints.len(), 29);
    assert!(again.joints.iter().all(|j| (5..=25).contains(&j.primitives.len())));
    // Another seed gives another database: the seed is really used.
    let mut settings = BuildSettings::default();
    settings.kmeans.seed ^= 1;
    assert_ne!(Database::build(&training_clips(), &settings).unwrap().to_bytes(), bytes);
}

#[test]
fn corrupted_databases_give_typed_errors() {
    let bytes = database().to_bytes();
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 0x10;
    assert!(matches!(Database::from_bytes(&flipped), Err(Error::Corrupt { .. })));
    assert!(matches!(Database::from_bytes(&bytes[..5]), Err(Error::Truncated { .. })));
    assert!(matches!(Database::from_bytes(&bytes[..bytes.len() - 3]), Err(Error::Corrupt { .. })));
    let mut magic = bytes.clone();
    magic[0] = b'X';
    assert!(matches!(Database::from_bytes(&magic), Err(Error::Malformed { .. })));
    let mut future = bytes.clone();
    future[8] = 9;
    assert!(matches!(Database::from_bytes(&future), Err(Error::FutureVersion { found: 9, .. })));
    for cut in (0..bytes.len()).step_by(997) {
        assert!(Database::from_bytes(&bytes[..cut]).is_err());
    }
}

#[test]
fn streams_need_the_database_they_were_encoded_with() {
    let clip = common::load_shared_clip("asf-amc/02/02_01.amc");
    let p = params(&[]);
    let missing = stream::encode_clip(&clip, "primitives", &p, &Resources::default());
    assert!(matches!(missing, Err(Error::InvalidParameter { ref name, .. }) if name == "db"));
    let bytes = stream::encode_clip(&clip, "primitives", &p, &resources()).expect("encodes");
    let other = Database::build(std::slice::from_ref(&clip), &BuildSettings::default()).unwrap();
    let wrong = Resources { primitive_database: Some(Arc::new(other)) };
    assert!(matches!(
        stream::decode_stream("x", &bytes, &wrong),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        stream::decode_stream("x", &bytes, &Resources::default()),
        Err(Error::InvalidParameter { .. })
    ));
    // Layouts other than this decoder's: an older one (segments coded independently) is
    // refused as unsupported, a newer one as from the future.
    let index = read_index(&bytes).unwrap();
    let skeleton = read_skeleton(&index.skeleton).unwrap();
    let codec = codec_by_name("primitives").unwrap();
    for (version, older) in [(1u8, true), (9, false)] {
        let mut header = index.header.clone();
        header.params[0] = version;
        match codec.decoder(&skeleton, &header, &resources()) {
            Err(Error::Unsupported { what }) if older => {
                assert!(what.contains("layout 1"), "{what}")
            }
            Err(Error::FutureVersion { found: 9, .. }) if !older => {}
            other => panic!("layout {version}: {:?}", other.err()),
        }
    }
}

#[test]
fn damaged_segments_decode_or_fail_with_typed_errors() {
    let clip = common::load_shared_clip("asf-amc/09/09_06.amc");
    let bytes = stream::encode_clip(&clip, "primitives", &params(&[]), &resources()).unwrap();
    let index = read_index(&bytes).unwrap();
    let skeleton = read_skeleton(&index.skeleton).unwrap();
    let codec = codec_by_name("primitives").unwrap();
    let payloads: Vec<&[u8]> =
        index.segments.iter().map(|e| read_segment(&bytes, e).unwrap()).collect();
    // A decoder that has decoded the segments before `i` (segments decode in order).
    let decoder_before = |i: usize| {
        let mut decoder = codec.decoder(&skeleton, &index.header, &resources()).unwrap();
        for (entry, payload) in index.segments.iter().zip(&payloads).take(i) {
            let (first, count) = (entry.first_frame as usize, entry.frame_count as usize);
            decoder.decode_segment(first, count, payload).unwrap();
        }
        decoder
    };
    let mut failures = 0;
    for (i, entry) in index.segments.iter().enumerate().take(3) {
        let (first, count) = (entry.first_frame as usize, entry.frame_count as usize);
        let intact = decoder_before(i).decode_segment(first, count, payloads[i]).unwrap();
        for at in 0..payloads[i].len() {
            for mask in [0x01u8, 0x80, 0xff] {
                let mut damaged = payloads[i].to_vec();
                damaged[at] ^= mask;
                let mut decoder = decoder_before(i);
                match decoder.decode_segment(first, count, &damaged) {
                    Ok(samples) => assert!(samples.iter().all(|v| v.is_finite())),
                    Err(_) => {
                        failures += 1;
                        // A refused segment leaves the decoder as it was.
                        let again = decoder.decode_segment(first, count, payloads[i]).unwrap();
                        assert_eq!(again, intact);
                    }
                }
            }
            // Truncated payloads: decoded or refused, never a panic.
            let _ = decoder_before(i).decode_segment(first, count, &payloads[i][..at]);
        }
    }
    assert!(failures > 0, "some damage must be detected");
    let mut decoder = decoder_before(0);
    assert!(matches!(decoder.decode_segment(0, 10_000, &[]), Err(Error::Corrupt { .. })));
    let second = &index.segments[1];
    let out_of_order = decoder.decode_segment(
        second.first_frame as usize,
        second.frame_count as usize,
        payloads[1],
    );
    assert!(matches!(out_of_order, Err(Error::Unsupported { .. })), "{out_of_order:?}");
}

/// Largest per-joint rotation error of every segment against its threshold, coded at `et`
/// and `limb_scaling`; `thresholds` are the joints' thresholds in [`RotatingJoint::all`] order.
fn worst_threshold_ratio(clip: &Clip, et: f64, limb_scaling: f64, thresholds: &[f64]) -> f64 {
    let (et_text, scaling_text) = (et.to_string(), limb_scaling.to_string());
    let settings = params(&[("et", &et_text), ("limb_scaling", &scaling_text)]);
    let bytes = stream::encode_clip(clip, "primitives", &settings, &resources()).unwrap();
    let decoded = stream::decode_stream("decoded", &bytes, &resources()).unwrap();
    let index = read_index(&bytes).unwrap();
    let joints = RotatingJoint::all(&clip.skeleton).unwrap();
    let to_radians = clip.skeleton.angle_unit.to_radians();
    let mut worst = 0.0f64;
    for entry in &index.segments {
        let frames = entry.first_frame as usize..(entry.first_frame + entry.frame_count) as usize;
        for (joint, threshold) in joints.iter().zip(thresholds) {
            let error = frames
                .clone()
                .map(|f| {
                    distance(
                        joint.rotation_at(clip.motion.frame(f), to_radians),
                        joint.rotation_at(decoded.motion.frame(f), to_radians),
                    )
                })
                .fold(0.0, f64::max);
            worst = worst.max(error / threshold);
        }
    }
    worst
}

#[test]
fn every_segment_is_within_its_joint_threshold_at_et_0_012() {
    let et = 0.012;
    for path in
        ["asf-amc/02/02_01.amc", "asf-amc/09/09_06.amc", "asf-amc/61/61_06.amc", "bvh/131_01.bvh"]
    {
        let clip = common::load_shared_clip(path);
        // The thesis's thresholds, stated here independently of the codec.
        let lower = lower_body(&clip.skeleton);
        let joints = RotatingJoint::all(&clip.skeleton).unwrap();
        let thesis: Vec<f64> =
            joints.iter().map(|j| if lower[j.joint] { et } else { 2.0 * et }).collect();
        assert_eq!(joint_thresholds(&clip.skeleton, &joints, et, 2.0, 1.0), thesis);
        let ratio = worst_threshold_ratio(&clip, et, 1.0, &thesis);
        eprintln!("{path}: worst segment error / threshold = {ratio:.4}");
        assert!(ratio <= 1.0 + 1e-9, "{path}: a segment exceeds its threshold ({ratio})");
    }
}

#[test]
fn limb_scaling_raises_short_limbs_thresholds_and_still_meets_them() {
    let clip = common::load_shared_clip("asf-amc/02/02_01.amc");
    let joints = RotatingJoint::all(&clip.skeleton).unwrap();
    let scaled = joint_thresholds(&clip.skeleton, &joints, 0.012, 2.0, 4.0);
    let thesis = joint_thresholds(&clip.skeleton, &joints, 0.012, 2.0, 1.0);
    let of = |name: &str| joints.iter().position(|j| j.name == name).unwrap();
    assert_eq!(scaled[of("root")], thesis[of("root")]);
    assert!(scaled[of("lfemur")] < 1.3 * thesis[of("lfemur")]);
    assert!(scaled[of("ltoes")] > 2.0 * thesis[of("ltoes")]);
    assert!(scaled.iter().zip(&thesis).all(|(s, t)| *s >= *t && *s <= 4.0 * t + 1e-12));
    let ratio = worst_threshold_ratio(&clip, 0.012, 4.0, &scaled);
    assert!(ratio <= 1.0 + 1e-9, "a segment exceeds its scaled threshold ({ratio})");
}

#[test]
fn compression_ratio_rises_with_et() {
    eprintln!("Fig. 5.2: CR vs Et");
    for path in ["asf-amc/02/02_01.amc", "asf-amc/09/09_06.amc", "asf-amc/131/131_04.amc"] {
        let clip = common::load_shared_clip(path);
        let ets: Vec<f64> = (1..=15).map(|k| 0.002 * k as f64).collect();
        let crs: Vec<f64> =
            ets.iter().map(|et| eval(&clip, &[("et", &format!("{et:.3}"))]).cr).collect();
        eprintln!(
            "{path:<24} {}",
            crs.iter().map(|c| format!("{c:5.1}")).collect::<Vec<_>>().join(" ")
        );
        for (k, pair) in crs.windows(2).enumerate() {
            assert!(
                pair[1] > pair[0],
                "{path}: CR falls from Et {:.3} to {:.3}",
                ets[k],
                ets[k + 1]
            );
        }
    }
}

/// Table 5.1: every untrained AMC clip at Et = 0.01 with `limb_scaling`; returns the totals.
fn table_5_1(limb_scaling: &str) -> Totals {
    let db_bytes = database().file_bytes as u64;
    eprintln!(
        "Table 5.1 at limb_scaling = {limb_scaling} (thesis: 38–62:1, mean 48:1 at Et = 0.01)"
    );
    eprintln!(
        "{:<28} {:>6} {:>8} {:>9} {:>8} {:>8}",
        "clip", "frames", "CR", "CR+db", "mean cm", "max cm"
    );
    let mut reports = Vec::new();
    for path in untrained_amc() {
        let settings = [("et", "0.01"), ("limb_scaling", limb_scaling)];
        let r = eval(&common::load_shared_clip(&path), &settings);
        let with_db = r.raw_bytes as f64 / (r.payload_bytes + db_bytes) as f64;
        eprintln!(
            "{path:<28} {:>6} {:>6.1}:1 {:>7.1}:1 {:>8.3} {:>8.3}",
            r.frames, r.cr, with_db, r.pos_err_mean_cm, r.pos_err_max_cm
        );
        reports.push(r);
    }
    let t = Totals::of(&reports);
    let with_db = t.raw_bytes as f64 / (t.payload_bytes + db_bytes) as f64;
    eprintln!(
        "{:<28} {:>6} {:>6.1}:1 {:>7.1}:1 {:>8.3} {:>8.3}   (database {} bytes, counted once)",
        "TOTAL", t.frames, t.cr, with_db, t.pos_err_mean_cm, t.pos_err_max_cm, db_bytes
    );
    t
}

#[test]
fn untrained_clips_at_et_0_01() {
    // Measured 2026-12-13 (layout 3): 23.8:1 at 0.55 cm with the thesis's thresholds, 36.4:1
    // at 0.68 cm with limb_scaling = 4. The 35:1 is reached only with limb scaling.
    let thesis = table_5_1("1");
    assert!(thesis.pos_err_mean_cm <= 1.0, "mean error {} cm", thesis.pos_err_mean_cm);
    assert!(thesis.cr > 22.0, "total CR {}", thesis.cr);
    let scaled = table_5_1("4");
    assert!(scaled.pos_err_mean_cm <= 1.0, "mean error {} cm", scaled.pos_err_mean_cm);
    assert!(scaled.cr > 1.35 * thesis.cr, "limb scaling: {} vs {}", scaled.cr, thesis.cr);
}

#[test]
fn bvh_skeletons_fall_back_to_residual_only_coding() {
    // cgspeed names (LeftUpLeg, …) are unknown to a database trained on ASF names: those
    // joints are coded against their per-segment constant base. It still works and meets the
    // thresholds (checked for 131_01 above); this measures what the database is worth.
    for path in ["bvh/131_01.bvh", "bvh/94_01.bvh"] {
        let clip = common::load_shared_clip(path);
        let known: Vec<String> = RotatingJoint::all(&clip.skeleton)
            .unwrap()
            .into_iter()
            .filter(|j| database().joint(&j.name).is_some())
            .map(|j| j.name)
            .collect();
        eprintln!("{path}: joints the database knows: {known:?}");
        // A few cgspeed names equal ASF ones (lowerback, lhand, …), in another Euler frame;
        // their primitives are only used where they code cheaper than the constant base.
        assert!(known.len() <= 4, "{path}: {known:?}");
        let r = eval(&clip, &[("et", "0.01")]);
        eprintln!("{path}: residual-only {:.1}:1 at {:.3} cm mean", r.cr, r.pos_err_mean_cm);
        assert!(r.cr > 5.0 && r.pos_err_mean_cm < 1.0);
    }
}

#[test]
fn segment_length_cap_table_5_4() {
    let clip = common::load_shared_clip("asf-amc/61/61_06.amc");
    let crs: Vec<f64> = ["16", "32", "64"]
        .iter()
        .map(|ls| eval(&clip, &[("et", "0.01"), ("max_segment", ls)]).cr)
        .collect();
    eprintln!(
        "Table 5.4, 61_06 (thesis 46/49/50): L_s 16/32/64 → {:.1} / {:.1} / {:.1}",
        crs[0], crs[1], crs[2]
    );
    assert!(crs[1] >= crs[0] * 0.95 && crs[2] >= crs[1] * 0.95, "{crs:?}");
}

#[test]
fn projection_error_of_reduced_dof_joints() {
    // What projecting a rotation that is `e` off a 1- or 2-DOF joint's manifold costs: the
    // projected rotation's distance from the on-manifold truth, relative to e (at most 2 by
    // the triangle inequality). The codec checks its thresholds after projection, so this is
    // spent as residual bits, never as unbounded error.
    let clip = common::load_shared_clip("asf-amc/02/02_01.amc");
    let to_radians = clip.skeleton.angle_unit.to_radians();
    let e = 0.01;
    for dofs in [1, 2] {
        let (mut worst, mut sum, mut count) = (0.0f64, 0.0, 0);
        for joint in RotatingJoint::all(&clip.skeleton).unwrap().iter().filter(|j| j.dofs() == dofs)
        {
            for f in 0..clip.motion.frame_count() {
                let truth = joint.rotation_at(clip.motion.frame(f), to_radians);
                for axis in [Axis::X, Axis::Y, Axis::Z] {
                    let off = truth.compose(Quat::from_axis(axis, e));
                    let ratio = distance(truth, joint.decoded(off, to_radians)) / e;
                    worst = worst.max(ratio);
                    sum += ratio;
                    count += 1;
                }
            }
        }
        eprintln!(
            "{dofs}-DOF joints: projected error / off-manifold error: mean {:.3}, max {:.3}",
            sum / count as f64,
            worst
        );
        assert!(worst <= 2.0 + 1e-6);
    }
}

/// Largest frame-to-frame displacement of any joint (world positions, cm) in `frames`.
fn largest_step(clip: &Clip, frames: std::ops::Range<usize>) -> f64 {
    let positions =
        Kinematics::new(&clip.skeleton).unwrap().positions_cm(&clip.skeleton, &clip.motion);
    let joints = clip.skeleton.joints.len();
    let at = |f: usize, j: usize| &positions[(f * joints + j) * 3..(f * joints + j) * 3 + 3];
    frames
        .skip(1)
        .map(|f| {
            (0..joints)
                .map(|j| {
                    let (p, q) = (at(f - 1, j), at(f, j));
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
                        as f64
                })
                .fold(0.0, f64::max)
        })
        .fold(0.0, f64::max)
}

#[test]
fn blends_are_continuous_at_the_seam() {
    // Bound: no joint moves more in one frame of the transition (and the frames around it)
    // than 1.5 × the largest one-frame move anywhere in either source clip.
    for (a_path, b_path) in [
        ("asf-amc/02/02_01.amc", "asf-amc/02/02_02.amc"),
        ("asf-amc/61/61_06.amc", "asf-amc/61/61_06.amc"),
    ] {
        let a = common::load_shared_clip(a_path);
        let b = common::load_shared_clip(b_path);
        let (blended, t) = blend(&a, &b, &BlendOptions::default()).expect("blends");
        assert_eq!(
            blended.motion.frame_count(),
            t.from_frame + b.motion.frame_count() - t.to_frame
        );
        let source = largest_step(&a, 0..a.motion.frame_count())
            .max(largest_step(&b, 0..b.motion.frame_count()));
        let seam =
            largest_step(&blended, t.from_frame.saturating_sub(2)..t.from_frame + t.frames + 2);
        eprintln!(
            "{a_path} → {b_path}: transition {t:?}, seam step {seam:.2} cm, source max {source:.2} cm"
        );
        assert!(seam <= 1.5 * source, "seam step {seam} cm vs source {source} cm");
        // Unblended parts are copied exactly.
        assert_eq!(blended.motion.frame(0), a.motion.frame(0));
    }
    let bvh = common::load_shared_clip("bvh/131_01.bvh");
    assert!(matches!(
        blend(&bvh, &common::load_shared_clip("asf-amc/02/02_01.amc"), &BlendOptions::default()),
        Err(Error::Unsupported { .. })
    ));
    // A transition longer than half a clip, up to one whose doubled length wraps around.
    let walk = common::load_shared_clip("asf-amc/02/02_01.amc");
    for frames in [walk.motion.frame_count() / 2 + 1, usize::MAX / 2 + 2] {
        let options = BlendOptions { frames, ..BlendOptions::default() };
        assert!(matches!(blend(&walk, &walk, &options), Err(Error::InvalidParameter { .. })));
    }
}
