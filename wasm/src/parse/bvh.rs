//! Biovision BVH files (skeleton and motion in one text) → [`Clip`].
//!
//! The hierarchy is read token by token (so brace placement does not matter), the motion line
//! by line (one frame per line). BVH lists rotation channels outermost first
//! (`Zrotation Xrotation Yrotation` is `R = Rz · Rx · Ry`); the joint's [`EulerOrder`] is that
//! list reversed. Position channels, on any joint, add to the joint's OFFSET. End sites become
//! joints named `<parent>_end`. Angles are degrees; the length unit is whatever the file uses,
//! which the caller states as `unit_cm` (BVH does not record it).

use super::text::{
    parse_count, parse_f32, parse_f64, parse_vec, MAX_CHANNELS_PER_JOINT, MAX_FRAMES, MAX_JOINTS,
    MAX_SAMPLES,
};
use crate::error::{Error, Result};
use crate::model::{
    AngleUnit, Axis, ChannelKind, Clip, EulerOrder, Joint, Motion, Quat, Skeleton, SourceFormat,
};

/// [`parse_bvh`] at `fps` frames per second when given, instead of the `Frame Time` header:
/// converted files can state the wrong rate (the cgspeed BVH of CMU's 60 fps subjects say 120).
pub fn parse_bvh_at(source: &str, text: &str, unit_cm: f64, fps: Option<f64>) -> Result<Clip> {
    let mut clip = parse_bvh(source, text, unit_cm)?;
    if let Some(fps) = fps {
        clip.motion =
            Motion::new(fps, clip.motion.channels, std::mem::take(&mut clip.motion.data))?;
    }
    Ok(clip)
}

/// Reads a BVH file; `unit_cm` is the length of one file unit in centimetres and the frame
/// rate is `1 / Frame Time`.
pub fn parse_bvh(source: &str, text: &str, unit_cm: f64) -> Result<Clip> {
    if !(unit_cm.is_finite() && unit_cm > 0.0) {
        return Err(Error::parameter(
            "unit_cm",
            format!("must be a positive length in cm, got {unit_cm}"),
        ));
    }
    let mut tokens = Tokens::new(text);
    let joints = read_hierarchy(source, &mut tokens)?;
    let skeleton = Skeleton {
        name: source.to_string(),
        joints,
        unit_cm,
        angle_unit: AngleUnit::Degrees,
        source: SourceFormat::Bvh,
    };
    let motion = read_motion(source, &mut tokens, skeleton.channel_count())?;
    Clip::new(source, skeleton, motion)
}

/// BVH name of a channel (`Xposition`, `Zrotation`, …).
pub(super) fn channel_name(kind: ChannelKind) -> String {
    match kind {
        ChannelKind::Translation(axis) => format!("{}position", axis.letter()),
        ChannelKind::Rotation(axis) => format!("{}rotation", axis.letter()),
    }
}

fn channel_from_name(source: &str, line: usize, name: &str) -> Result<ChannelKind> {
    let lower = name.to_ascii_lowercase();
    let axis = lower.chars().next().and_then(Axis::from_letter);
    match (axis, lower.get(1..)) {
        (Some(axis), Some("position")) => Ok(ChannelKind::Translation(axis)),
        (Some(axis), Some("rotation")) => Ok(ChannelKind::Rotation(axis)),
        _ => Err(Error::malformed(source, line, format!("unknown channel `{name}`"))),
    }
}

/// Whitespace-separated tokens with their 1-based line numbers; the rest of the text can be
/// taken line by line once the header is read.
struct Tokens<'a> {
    lines: std::iter::Enumerate<std::str::Lines<'a>>,
    current: std::str::SplitWhitespace<'a>,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn new(text: &'a str) -> Self {
        Tokens { lines: text.lines().enumerate(), current: "".split_whitespace(), line: 0 }
    }

    fn next(&mut self) -> Option<(usize, &'a str)> {
        loop {
            if let Some(token) = self.current.next() {
                return Some((self.line, token));
            }
            let (i, text) = self.lines.next()?;
            self.line = i + 1;
            self.current = text.split_whitespace();
        }
    }

    /// The next token, or a Malformed error saying what was expected at the end of the file.
    fn require(&mut self, source: &str, expected: &str) -> Result<(usize, &'a str)> {
        let at = self.line.max(1);
        self.next().ok_or_else(|| {
            Error::malformed(source, at, format!("file ends where {expected} was expected"))
        })
    }

    fn expect(&mut self, source: &str, word: &str) -> Result<usize> {
        let (line, token) = self.require(source, &format!("`{word}`"))?;
        if token.eq_ignore_ascii_case(word) {
            Ok(line)
        } else {
            Err(Error::malformed(source, line, format!("expected `{word}`, found `{token}`")))
        }
    }

    /// The next `n` tokens, all on the current line or later.
    fn take(&mut self, source: &str, n: usize, what: &str) -> Result<Vec<&'a str>> {
        let mut out = Vec::with_capacity(n);
        for _ in 0..n {
            out.push(self.require(source, what)?.1);
        }
        Ok(out)
    }
}

/// A joint being read, with whether its OFFSET has been seen.
struct Open {
    joint: usize,
    has_offset: bool,
}

fn read_hierarchy(source: &str, tokens: &mut Tokens) -> Result<Vec<Joint>> {
    tokens.expect(source, "HIERARCHY")?;
    let mut joints: Vec<Joint> = Vec::new();
    let mut open: Vec<Open> = Vec::new();
    loop {
        let (line, token) = tokens.require(source, "a joint or `MOTION`")?;
        let parent = open.last().map(|o| o.joint);
        match token {
            "ROOT" | "JOINT" | "End" => {
                match (token, parent) {
                    ("ROOT", None) => {}
                    ("ROOT", Some(_)) => {
                        return Err(Error::malformed(source, line, "ROOT inside a joint"))
                    }
                    (_, None) => {
                        return Err(Error::malformed(
                            source,
                            line,
                            format!("`{token}` outside ROOT"),
                        ))
                    }
                    (_, Some(p)) if joints[p].is_end_site => {
                        return Err(Error::malformed(
                            source,
                            line,
                            "an End Site cannot have children",
                        ))
                    }
                    _ => {}
                }
                let is_end_site = token == "End";
                let name = if is_end_site {
                    tokens.expect(source, "Site")?;
                    format!("{}_end", parent.map(|p| joints[p].name.as_str()).unwrap_or_default())
                } else {
                    tokens.require(source, "a joint name")?.1.to_string()
                };
                tokens.expect(source, "{")?;
                Error::check_limit("BVH joints", joints.len() as u64 + 1, MAX_JOINTS)?;
                joints.push(Joint {
                    name,
                    parent,
                    offset: [0.0; 3],
                    axis: Quat::IDENTITY,
                    channels: Vec::new(),
                    rotation_order: EulerOrder::new(Vec::new()),
                    is_end_site,
                });
                open.push(Open { joint: joints.len() - 1, has_offset: false });
            }
            "OFFSET" => {
                let current = open
                    .last_mut()
                    .ok_or_else(|| Error::malformed(source, line, "OFFSET outside a joint"))?;
                if current.has_offset {
                    return Err(Error::malformed(source, line, "second OFFSET for one joint"));
                }
                current.has_offset = true;
                let values = tokens.take(source, 3, "an OFFSET value")?;
                joints[current.joint].offset = parse_vec::<3>(source, line, "OFFSET", &values)?;
            }
            "CHANNELS" => {
                let current = open
                    .last()
                    .ok_or_else(|| Error::malformed(source, line, "CHANNELS outside a joint"))?;
                let joint = &mut joints[current.joint];
                if joint.is_end_site || !joint.channels.is_empty() {
                    return Err(Error::malformed(
                        source,
                        line,
                        "CHANNELS on an End Site or given twice",
                    ));
                }
                let count = parse_count(
                    source,
                    line,
                    "channel count",
                    tokens.require(source, "a channel count")?.1,
                )?;
                Error::check_limit("BVH channels per joint", count, MAX_CHANNELS_PER_JOINT)?;
                for name in tokens.take(source, count as usize, "a channel name")? {
                    let kind = channel_from_name(source, line, name)?;
                    if joint.channels.contains(&kind) {
                        return Err(Error::malformed(
                            source,
                            line,
                            format!("channel `{name}` listed twice"),
                        ));
                    }
                    joint.channels.push(kind);
                }
                let mut order: Vec<Axis> =
                    joint.rotation_channels().map(|(_, axis)| axis).collect();
                order.reverse();
                joint.rotation_order = EulerOrder::new(order);
            }
            "}" => match open.pop() {
                Some(closed) if closed.has_offset => {}
                Some(closed) => {
                    return Err(Error::malformed(
                        source,
                        line,
                        format!("joint `{}` has no OFFSET", joints[closed.joint].name),
                    ))
                }
                None => return Err(Error::malformed(source, line, "`}` without an open joint")),
            },
            "MOTION" if open.is_empty() && !joints.is_empty() => return Ok(joints),
            _ => {
                return Err(Error::malformed(
                    source,
                    line,
                    format!("unexpected `{token}` in HIERARCHY"),
                ))
            }
        }
    }
}

fn read_motion(source: &str, tokens: &mut Tokens, channels: usize) -> Result<Motion> {
    let frames_line = tokens.expect(source, "Frames:")?;
    let (_, count) = tokens.require(source, "the frame count")?;
    let frames = parse_count(source, frames_line, "Frames", count)?;
    Error::check_limit("BVH frames", frames, MAX_FRAMES)?;
    let samples = frames.saturating_mul(channels as u64);
    Error::check_limit("BVH samples (frames × channels)", samples, MAX_SAMPLES)?;
    tokens.expect(source, "Frame")?;
    let time_line = tokens.expect(source, "Time:")?;
    let (_, time) = tokens.require(source, "the frame time")?;
    let frame_time = parse_f64(source, time_line, "Frame Time", time)?;
    if !(frame_time > 0.0 && (1.0 / frame_time).is_finite()) {
        return Err(Error::malformed(
            source,
            time_line,
            "Frame Time must be a positive number of seconds",
        ));
    }
    if let Some((line, extra)) = tokens.current.next().map(|t| (tokens.line, t)) {
        return Err(Error::malformed(
            source,
            line,
            format!("unexpected `{extra}` after Frame Time"),
        ));
    }
    // Reserve no more than the text can hold (each value takes at least two bytes).
    let remaining: usize = tokens.lines.clone().map(|(_, l)| l.len() + 1).sum();
    let mut data: Vec<f32> = Vec::with_capacity((samples as usize).min(remaining / 2 + 1));
    let mut read: u64 = 0;
    for (i, text) in tokens.lines.by_ref() {
        let line = i + 1;
        if text.trim().is_empty() {
            continue;
        }
        read += 1;
        if read > frames {
            return Err(Error::malformed(
                source,
                line,
                format!("more motion lines than `Frames: {frames}`"),
            ));
        }
        let before = data.len();
        for token in text.split_whitespace() {
            if data.len() - before == channels {
                return Err(Error::malformed(
                    source,
                    line,
                    format!("more than the {channels} values the hierarchy defines"),
                ));
            }
            data.push(parse_f32(source, line, "motion value", token)?);
        }
        if data.len() - before != channels {
            return Err(Error::malformed(
                source,
                line,
                format!(
                    "{} values, the hierarchy defines {channels} channels",
                    data.len() - before
                ),
            ));
        }
    }
    if read != frames {
        return Err(Error::malformed(
            source,
            frames_line,
            format!("`Frames: {frames}` but the file has {read} motion lines"),
        ));
    }
    Motion::new(1.0 / frame_time, channels, data)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Kinematics;

    const TWO_JOINTS: &str = "HIERARCHY\r\nROOT hips\r\n{ OFFSET 0 0 0\r\n\
        CHANNELS 3 Zrotation Xrotation Yrotation\r\n\
        JOINT arm { OFFSET 0 1 0 CHANNELS 1 Yposition End Site { OFFSET 0 1 0 } }\r\n}\r\n\
        MOTION\r\nFrames: 1\r\nFrame Time: 0.04\r\n90 90 0 0.5\r\n";

    #[test]
    fn a_given_frame_rate_replaces_the_header_and_a_bad_one_is_refused() {
        assert_eq!(parse_bvh_at("t", TWO_JOINTS, 1.0, None).unwrap().motion.frame_rate, 25.0);
        let clip = parse_bvh_at("t", TWO_JOINTS, 1.0, Some(60.0)).unwrap();
        assert_eq!((clip.motion.frame_rate, clip.motion.data.len()), (60.0, 4));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let error = parse_bvh_at("t", TWO_JOINTS, 1.0, Some(bad)).unwrap_err();
            assert!(matches!(error, Error::InvalidParameter { .. }), "{bad}: {error:?}");
        }
    }

    #[test]
    fn rotations_listed_outermost_first_and_positions_add_to_offsets() {
        let clip = parse_bvh("t.bvh", TWO_JOINTS, 1.0).expect("parses");
        assert_eq!(clip.skeleton.joints[0].rotation_order.axes(), &[Axis::Y, Axis::X, Axis::Z]);
        assert_eq!(clip.skeleton.joints[2].name, "arm_end");
        assert_eq!(clip.motion.frame_rate, 25.0);
        let pose = Kinematics::new(&clip.skeleton)
            .expect("plan")
            .pose(clip.motion.frame(0), 1f64.to_radians());
        // R = Rz(90)·Rx(90) takes ŷ to ẑ (the other composition would give -x̂); the arm's
        // Yposition 0.5 lengthens its offset to 1.5.
        let near = |a: [f64; 3], b: [f64; 3]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-12);
        assert!(near(pose.positions[1], [0.0, 0.0, 1.5]), "{:?}", pose.positions[1]);
        assert!(near(pose.positions[2], [0.0, 0.0, 2.5]), "{:?}", pose.positions[2]);
    }

    #[test]
    fn counts_are_checked_against_the_header() {
        let extra_value = TWO_JOINTS.replace("0 0.5\r\n", "0 0.5 1\r\n");
        assert!(matches!(
            parse_bvh("t.bvh", &extra_value, 1.0),
            Err(Error::Malformed { line: Some(10), .. })
        ));
        let two_frames = TWO_JOINTS.replace("Frames: 1", "Frames: 2");
        assert!(matches!(
            parse_bvh("t.bvh", &two_frames, 1.0),
            Err(Error::Malformed { line: Some(8), .. })
        ));
        let many_channels = TWO_JOINTS.replace("CHANNELS 1 Yposition", "CHANNELS 17 Yposition");
        assert!(matches!(parse_bvh("t.bvh", &many_channels, 1.0), Err(Error::Limit { .. })));
    }
}
