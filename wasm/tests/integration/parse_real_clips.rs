//! The parsers, writers and forward kinematics on the real shared CMU clips: counts from the
//! manifest, positions against the independent reference CSVs, constant bone lengths,
//! bit-exact round trips, the ASF → BVH converter, typed errors for broken files, and
//! property tests that no text makes a parser panic.

use crate::common;

use common::{all_shared_clips, data_dir, load_shared_clip};
use mocap_codec::model::{body_parts, BodyPart, Clip, Kinematics, Skeleton};
use mocap_codec::parse::{
    load_clip, parse_amc, parse_asf, parse_bvh, write_amc, write_asf, write_bvh, LoadOptions,
};
use mocap_codec::Error;
use proptest::prelude::*;
use std::collections::HashMap;
use std::path::Path;

fn read(rel: &str) -> String {
    let path = data_dir().join(rel);
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// World positions (file units) of every joint at every frame.
fn all_positions(clip: &Clip) -> Vec<Vec<[f64; 3]>> {
    let kinematics = Kinematics::new(&clip.skeleton).expect("plannable skeleton");
    let to_radians = clip.skeleton.angle_unit.to_radians();
    (0..clip.motion.frame_count())
        .map(|f| kinematics.pose(clip.motion.frame(f), to_radians).positions)
        .collect()
}

fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// (frames, joints incl. end sites, channels) of every AMC and BVH row of MANIFEST.md.
fn manifest_counts() -> HashMap<String, (usize, usize, usize)> {
    let number = |cell: &str| {
        cell.trim()
            .split(|c: char| !c.is_ascii_digit())
            .next()
            .and_then(|n| n.parse::<usize>().ok())
    };
    let mut rows = HashMap::new();
    for line in read("MANIFEST.md").lines() {
        let cells: Vec<&str> = line.split('|').collect();
        let Some(file) = cells.get(1).map(|c| c.trim()) else { continue };
        if !(file.ends_with(".amc") || file.ends_with(".bvh")) {
            continue;
        }
        let frames = number(cells[6]).expect("frame count");
        let channels = number(cells[9]).expect("channel count");
        // "31 (+7 end sites)" for BVH; AMC rows describe animated joints, the ASF has 30 bones
        // + root and 7 leaves, so 38 model joints.
        let joints = match cells[8].split_once("(+") {
            Some((bones, ends)) => {
                number(bones).expect("joints") + number(ends).expect("end sites")
            }
            None => 38,
        };
        rows.insert(file.to_string(), (frames, joints, channels));
    }
    rows
}

#[test]
fn every_shared_clip_parses_with_the_manifest_counts() {
    let manifest = manifest_counts();
    let clips = all_shared_clips();
    assert_eq!(clips.iter().filter(|c| c.ends_with(".amc")).count(), 15);
    assert_eq!(clips.iter().filter(|c| c.ends_with(".bvh")).count(), 6);
    for rel in &clips {
        let clip = load_shared_clip(rel);
        let expected =
            manifest.get(rel.as_str()).unwrap_or_else(|| panic!("{rel} is not in MANIFEST.md"));
        let got =
            (clip.motion.frame_count(), clip.skeleton.joints.len(), clip.skeleton.channel_count());
        assert_eq!(got, *expected, "{rel}: (frames, joints, channels)");
    }
}

#[test]
fn fps_and_units_come_from_the_metadata() {
    let salsa = load_shared_clip("asf-amc/61/61_04.amc");
    assert_eq!(salsa.motion.frame_rate, 60.0);
    assert!((salsa.skeleton.unit_cm - 2.54 / 0.45).abs() < 1e-12);
    let daz = load_shared_clip("bvh/61_04_daz_scaled.bvh");
    assert_eq!((daz.motion.frame_rate, daz.skeleton.unit_cm), (60.0, 128.0));
    // Without an override the BVH header rate is used: Frame Time 0.008333.
    let text = read("bvh/61_04_daz_scaled.bvh");
    let header = parse_bvh("61_04_daz_scaled.bvh", &text, 128.0).expect("parses");
    assert_eq!(header.motion.frame_rate, 1.0 / 0.008333);
}

/// Max deviation (cm) of our FK from a reference CSV (tests/fixtures/fk-reference) over every listed frame and point.
fn reference_deviation(clip_rel: &str, csv_rel: &str) -> f64 {
    let clip = load_shared_clip(clip_rel);
    let kinematics = Kinematics::new(&clip.skeleton).expect("plannable");
    let to_radians = clip.skeleton.angle_unit.to_radians();
    let mut worst = 0.0f64;
    let mut points = 0;
    let mut per_frame: HashMap<usize, usize> = HashMap::new();
    let csv = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fk-reference").join(csv_rel),
    )
    .unwrap_or_else(|e| panic!("{csv_rel}: {e}"));
    for line in csv.lines().skip(1) {
        let cells: Vec<&str> = line.split(',').collect();
        let frame: usize = cells[0].parse().expect("frame");
        let joint = clip
            .skeleton
            .joint_index(cells[1])
            .unwrap_or_else(|| panic!("{csv_rel}: no joint {}", cells[1]));
        let expected: Vec<f64> =
            cells[2..5].iter().map(|c| c.parse().expect("coordinate")).collect();
        let pose = kinematics.pose(clip.motion.frame(frame), to_radians);
        let got = pose.positions[joint].map(|c| c * clip.skeleton.unit_cm);
        worst = worst.max(distance(got, [expected[0], expected[1], expected[2]]));
        points += 1;
        *per_frame.entry(frame).or_default() += 1;
    }
    assert_eq!(per_frame.len(), 7, "{csv_rel}: seven frames");
    assert!(
        per_frame.values().all(|&n| n == clip.skeleton.joints.len()),
        "{csv_rel}: every joint at every frame"
    );
    println!("{csv_rel}: {points} points, max deviation {worst:.3e} cm");
    worst
}

#[test]
fn forward_kinematics_matches_the_reference_positions() {
    assert!(reference_deviation("asf-amc/02/02_01.amc", "02_01_positions_cm.csv") < 1e-4);
    assert!(reference_deviation("asf-amc/61/61_04.amc", "61_04_positions_cm.csv") < 1e-4);
}

#[test]
fn bone_lengths_are_constant_on_every_frame_of_every_clip() {
    for rel in all_shared_clips() {
        let clip = load_shared_clip(&rel);
        let joints = &clip.skeleton.joints;
        let mut worst = 0.0f64;
        for positions in all_positions(&clip) {
            for (j, joint) in joints
                .iter()
                .enumerate()
                .filter(|(_, j)| j.channels.iter().all(|c| c.is_rotation()))
            {
                let Some(p) = joint.parent else { continue };
                let rest = distance(joint.offset, [0.0; 3]);
                let error = (distance(positions[j], positions[p]) - rest).abs();
                assert!(
                    error <= 1e-6 * rest + 1e-9,
                    "{rel}: `{}` is {error} off its rest length {rest}",
                    joint.name
                );
                worst = worst.max(error / rest.max(1e-9));
            }
        }
        println!("{rel}: worst relative bone-length change {worst:.2e}");
    }
}

/// The geometric lower body the `primitives` codec used before the shared classification:
/// the root and every chain under a child of the root whose rest pose lies, on average, below
/// the root. Stated here independently of `model::body_parts`.
fn below_the_root(skeleton: &Skeleton) -> Vec<bool> {
    let rest = skeleton.rest_positions();
    let n = skeleton.joints.len();
    let mut top: Vec<Option<usize>> = vec![None; n];
    for (j, joint) in skeleton.joints.iter().enumerate() {
        top[j] = match joint.parent {
            None => None,
            Some(p) if skeleton.joints[p].parent.is_none() => Some(j),
            Some(p) => top[p],
        };
    }
    (0..n)
        .map(|j| match top[j] {
            None => true,
            Some(t) => {
                let members: Vec<usize> = (0..n).filter(|&m| top[m] == Some(t)).collect();
                let mean = members.iter().map(|&m| rest[m][1]).sum::<f64>() / members.len() as f64;
                mean < rest[skeleton.joints[t].parent.unwrap()][1]
            }
        })
        .collect()
}

#[test]
fn body_parts_by_name_agree_with_the_geometry_on_every_clip() {
    for rel in all_shared_clips() {
        let skeleton = load_shared_clip(&rel).skeleton;
        let parts = body_parts(&skeleton);
        let by_name: Vec<bool> = parts
            .iter()
            .zip(&skeleton.joints)
            .map(|(&part, joint)| joint.parent.is_none() || part == BodyPart::Legs)
            .collect();
        assert_eq!(by_name, below_the_root(&skeleton), "{rel}: legs by name ≠ legs by geometry");
        // Names place every chain top, so the geometry fallback is never what decides here.
        for joint in &skeleton.joints {
            let chain_top = joint.parent.is_some_and(|p| skeleton.joints[p].parent.is_none());
            let named = mocap_codec::model::body_parts::part_from_name(&joint.name).is_some();
            assert!(!chain_top || named, "{rel}: chain top {} has no body-part name", joint.name);
        }
        let legs = parts.iter().filter(|&&p| p == BodyPart::Legs).count();
        let expected = if rel.contains("daz") { 10 } else { 12 };
        assert_eq!(legs, expected, "{rel}: leg joints (end sites included)");
    }
}

#[test]
fn every_clip_has_a_human_rest_height_with_its_metadata_unit() {
    for rel in all_shared_clips() {
        let skeleton = load_shared_clip(&rel).skeleton;
        let height = skeleton.rest_height_cm();
        assert!((120.0..200.0).contains(&height), "{rel}: rest height {height} cm");
        assert_eq!(skeleton.unit_warning(), None, "{rel}");
    }
    // Without its metadata unit (1 unit = 128 cm) the DAZ-scaled file reads as 1.2 cm tall.
    let path = data_dir().join("bvh/61_04_daz_scaled.bvh");
    let unitless = load_clip(&path, &LoadOptions::default()).unwrap().skeleton;
    assert!((unitless.rest_height_cm() - 1.193).abs() < 1e-3, "{}", unitless.rest_height_cm());
    assert!(unitless.unit_warning().is_some_and(|w| w.contains("--unit-cm")));
}

fn assert_same_skeleton(a: &Skeleton, b: &Skeleton, offset_tolerance: f64) {
    assert_eq!(a.joints.len(), b.joints.len());
    for (x, y) in a.joints.iter().zip(&b.joints) {
        assert_eq!(
            (&x.name, x.parent, &x.channels, &x.rotation_order, x.is_end_site),
            (&y.name, y.parent, &y.channels, &y.rotation_order, y.is_end_site)
        );
        assert!(
            distance(x.offset, y.offset) <= offset_tolerance,
            "{}: offset {:?} vs {:?}",
            x.name,
            x.offset,
            y.offset
        );
        assert!(x.axis.conjugate().compose(y.axis).angle() < 1e-9, "{}: axis", x.name);
    }
    assert_eq!((a.angle_unit, a.source), (b.angle_unit, b.source));
    assert!((a.unit_cm - b.unit_cm).abs() <= 1e-12 * a.unit_cm);
}

#[test]
fn asf_and_amc_round_trip_exactly() {
    for rel in all_shared_clips().into_iter().filter(|c| c.ends_with(".amc")) {
        let clip = load_shared_clip(&rel);
        let asf = write_asf(&clip.skeleton).expect("ASF out");
        let skeleton = parse_asf("written.asf", &asf).expect("ASF back in");
        assert_same_skeleton(&clip.skeleton, &skeleton, 1e-9);
        let amc = write_amc(&clip).expect("AMC out");
        let motion =
            parse_amc("written.amc", &amc, &skeleton, clip.motion.frame_rate).expect("AMC back in");
        assert_eq!(motion.channels, clip.motion.channels, "{rel}");
        assert!(motion.data == clip.motion.data, "{rel}: channel values changed in the round trip");
    }
}

#[test]
fn bvh_round_trips_exactly() {
    for rel in all_shared_clips().into_iter().filter(|c| c.ends_with(".bvh")) {
        let clip = load_shared_clip(&rel);
        let text = write_bvh(&clip).expect("BVH out");
        let back = parse_bvh("written.bvh", &text, clip.skeleton.unit_cm).expect("BVH back in");
        assert_same_skeleton(&clip.skeleton, &back.skeleton, 0.0);
        assert_eq!(back.motion.frame_rate, clip.motion.frame_rate, "{rel}");
        assert!(
            back.motion.data == clip.motion.data,
            "{rel}: channel values changed in the round trip"
        );
    }
    // The header's own frame time comes back as written in the file.
    let original = parse_bvh("131_01.bvh", &read("bvh/131_01.bvh"), 1.0).expect("parses");
    assert!(write_bvh(&original).expect("BVH out").contains("\nFrame Time: 0.0083333\n"));
}

#[test]
fn asf_clips_converted_to_bvh_keep_every_joint_position() {
    for rel in all_shared_clips().into_iter().filter(|c| c.ends_with(".amc")) {
        let clip = load_shared_clip(&rel);
        let converted =
            parse_bvh("converted.bvh", &write_bvh(&clip).expect("BVH out"), clip.skeleton.unit_cm)
                .expect("BVH in");
        let names = |s: &Skeleton| s.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>();
        assert_eq!(
            names(&clip.skeleton),
            names(&converted.skeleton),
            "{rel}: joints in the same order"
        );
        let mut worst = 0.0f64;
        for (a, b) in all_positions(&clip).iter().zip(all_positions(&converted)) {
            for (p, q) in a.iter().zip(&b) {
                worst = worst.max(distance(*p, *q) * clip.skeleton.unit_cm);
            }
        }
        println!("{rel}: ASF → BVH max joint deviation {worst:.3e} cm");
        assert!(worst < 1e-3, "{rel}: {worst} cm");
    }
}

/// The 1-based line number of the first line equal to `text` (trimmed).
fn line_of(file: &str, text: &str) -> usize {
    file.lines()
        .position(|l| l.trim() == text)
        .map(|i| i + 1)
        .unwrap_or_else(|| panic!("no line `{text}`"))
}

fn malformed_line(result: Result<impl std::fmt::Debug, Error>) -> usize {
    match result {
        Err(Error::Malformed { line: Some(line), .. }) => line,
        other => panic!("expected a Malformed error with a line, got {other:?}"),
    }
}

#[test]
fn broken_files_give_typed_errors_with_line_numbers() {
    let asf = read("asf-amc/02/02.asf");
    let amc = read("asf-amc/02/02_01.amc");
    let bvh = read("bvh/131_01.bvh");
    let skeleton = parse_asf("02.asf", &asf).expect("ASF");
    let amc_err = |text: &str| malformed_line(parse_amc("02_01.amc", text, &skeleton, 120.0));

    // Truncated files.
    let cut = asf.find("name rtibia").expect("rtibia");
    assert!(malformed_line(parse_asf("02.asf", &asf[..cut])) > 0);
    let frame_3 = line_of(&amc, "3");
    let truncated: String = amc.lines().take(frame_3 + 10).map(|l| format!("{l}\n")).collect();
    assert_eq!(amc_err(&truncated), frame_3, "names the incomplete frame's line");
    let frames_line = line_of(&bvh, "Frames: 994");
    let whole_lines: String =
        bvh.lines().take(frames_line + 100).map(|l| format!("{l}\n")).collect();
    assert_eq!(
        malformed_line(parse_bvh("131_01.bvh", &whole_lines, 1.0)),
        frames_line,
        "Frames: vs lines"
    );
    let mid_line = bvh[..bvh.len() / 2].lines().count();
    assert_eq!(
        malformed_line(parse_bvh("131_01.bvh", &bvh[..bvh.len() / 2], 1.0)),
        mid_line,
        "cut motion line"
    );

    // Wrong value count, bad number, NaN in AMC.
    let at = line_of(&amc, "rradius 46.2257");
    assert_eq!(amc_err(&amc.replacen("rradius 46.2257\n", "rradius 46.2257 1\n", 1)), at);
    assert_eq!(amc_err(&amc.replacen("rradius 46.2257\n", "rradius 46.2x57\n", 1)), at);
    assert_eq!(amc_err(&amc.replacen("rradius 46.2257\n", "rradius NaN\n", 1)), at);
    // Non-contiguous frame numbers.
    assert_eq!(amc_err(&amc.replacen("\n3\n", "\n4\n", 1)), frame_3);
    // Missing parent in the hierarchy.
    let at = line_of(&asf, "lhipjoint lfemur");
    assert_eq!(
        malformed_line(parse_asf(
            "02.asf",
            &asf.replacen("lhipjoint lfemur", "lhipjoint2 lfemur", 1)
        )),
        at
    );

    // BVH: wrong value count on a motion line, a huge Frames: header.
    let first_motion = frames_line + 2;
    let mut lines: Vec<&str> = bvh.lines().collect();
    let shortened = lines[first_motion - 1].rsplit_once(' ').expect("values").0.to_string();
    lines[first_motion - 1] = &shortened;
    assert_eq!(malformed_line(parse_bvh("131_01.bvh", &lines.join("\n"), 1.0)), first_motion);
    let huge = bvh.replacen("Frames: 994", "Frames: 9999999999", 1);
    assert!(matches!(parse_bvh("131_01.bvh", &huge, 1.0), Err(Error::Limit { .. })));
    let many = bvh.replacen("Frames: 994", "Frames: 9999999", 1);
    assert!(
        matches!(parse_bvh("131_01.bvh", &many, 1.0), Err(Error::Limit { .. })),
        "frames × channels over the sample limit"
    );

    // Features we do not implement, and outputs that do not fit the format.
    let with_length_dof = asf.replacen("dof rx\n", "dof rx l\n", 1);
    assert!(matches!(parse_asf("02.asf", &with_length_dof), Err(Error::Unsupported { .. })));
    let bvh_clip = parse_bvh("131_01.bvh", &bvh, 1.0).expect("BVH");
    assert!(matches!(write_amc(&bvh_clip), Err(Error::Unsupported { .. })));
    assert!(matches!(write_asf(&bvh_clip.skeleton), Err(Error::Unsupported { .. })));
    assert!(matches!(parse_bvh("x.bvh", &bvh, 0.0), Err(Error::InvalidParameter { .. })));
}

#[test]
fn loader_errors_name_the_path() {
    let missing = data_dir().join("bvh/no_such_clip.bvh");
    match load_clip(&missing, &LoadOptions::default()) {
        Err(Error::Io { path, .. }) => assert!(path.ends_with("no_such_clip.bvh")),
        other => panic!("expected Io, got {other:?}"),
    }
    // 77_01.amc would need 77.asf next to it.
    let dir = std::env::temp_dir().join(format!("mocap-parse-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let amc = dir.join("77_01.amc");
    std::fs::write(&amc, ":FULLY-SPECIFIED\n").expect("write");
    let result = load_clip(&amc, &LoadOptions::default());
    std::fs::remove_dir_all(&dir).expect("clean up");
    match result {
        Err(Error::Io { path, .. }) => assert!(path.ends_with("77.asf"), "{path}"),
        other => panic!("expected Io for the missing ASF, got {other:?}"),
    }
    let explicit =
        LoadOptions { asf: Some(data_dir().join("asf-amc/02/02.asf")), ..LoadOptions::default() };
    let clip =
        load_clip(&data_dir().join("asf-amc/02/02_01.amc"), &explicit).expect("explicit ASF");
    assert_eq!((clip.name.as_str(), clip.motion.frame_rate), ("02_01", 120.0));
}

/// A small real AMC (the first `frames` frames of 09_06) with its skeleton.
fn small_amc(frames: usize) -> (Skeleton, String) {
    let skeleton = parse_asf("09.asf", &read("asf-amc/09/09.asf")).expect("ASF");
    let amc = read("asf-amc/09/09_06.amc");
    let end = amc.find(&format!("\n{}\n", frames + 1)).expect("frame");
    (skeleton, amc[..end + 1].to_string())
}

/// `text` with bytes `at..at+len` replaced by `insert`, snapped to char boundaries.
fn mutate(text: &str, at: usize, len: usize, insert: &str) -> String {
    let mut start = at % (text.len() + 1);
    while !text.is_char_boundary(start) {
        start -= 1;
    }
    let mut end = (start + len).min(text.len());
    while !text.is_char_boundary(end) {
        end += 1;
    }
    format!("{}{insert}{}", &text[..start], &text[end..])
}

fn edits() -> impl Strategy<Value = Vec<(usize, usize, String)>> {
    prop::collection::vec(
        (
            any::<usize>(),
            0usize..40,
            "[ -~\n\t]{0,12}|-?[0-9]{1,25}(\\.[0-9]+)?(e-?[0-9]{1,4})?|nan|inf|\\{|\\}|:[a-z]+",
        ),
        1..6,
    )
}

fn apply(text: &str, edits: &[(usize, usize, String)]) -> String {
    edits.iter().fold(text.to_string(), |t, (at, len, insert)| mutate(&t, *at, *len, insert))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text_never_panics(text in "(?s).{0,400}", unit in -2.0f64..200.0) {
        let skeleton = parse_asf("09.asf", &read("asf-amc/09/09.asf")).expect("ASF");
        let _ = parse_asf("fuzz.asf", &text);
        let _ = parse_amc("fuzz.amc", &text, &skeleton, 120.0);
        let _ = parse_bvh("fuzz.bvh", &text, unit);
    }

    #[test]
    fn mutated_asf_never_panics(edits in edits()) {
        let text = apply(&read("asf-amc/09/09.asf"), &edits);
        if let Ok(skeleton) = parse_asf("mutated.asf", &text) {
            let _ = Kinematics::new(&skeleton);
            let _ = write_asf(&skeleton);
        }
    }

    #[test]
    fn mutated_amc_never_panics(edits in edits()) {
        let (skeleton, amc) = small_amc(4);
        let text = apply(&amc, &edits);
        if let Ok(motion) = parse_amc("mutated.amc", &text, &skeleton, 120.0) {
            prop_assert_eq!(motion.channels, skeleton.channel_count());
        }
    }

    #[test]
    fn mutated_bvh_never_panics(edits in edits()) {
        let bvh = read("bvh/131_01.bvh");
        let end = bvh.find("\nFrames:").expect("motion");
        let header = bvh[..end].to_string() + "\nFrames: 2\nFrame Time: .0083333\n";
        let motion_lines: Vec<&str> = bvh[end..].lines().skip(3).take(2).collect();
        let text = apply(&(header + &motion_lines.join("\n")), &edits);
        if let Ok(clip) = parse_bvh("mutated.bvh", &text, 1.0) {
            let written = write_bvh(&clip);
            prop_assert!(written.is_ok());
        }
    }
}
