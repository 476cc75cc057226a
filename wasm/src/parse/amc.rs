//! Acclaim AMC motion files (values per frame for the joints of an ASF skeleton).
//!
//! A frame is a line holding its number followed by one line per animated joint, in any
//! order: `name v1 v2 …` with exactly the joint's ASF dof count, in dof order. Frame numbers
//! must run on by one; every animated joint must appear once per frame. AMC has no frame
//! rate, so the caller gives it.

use super::text::{content_lines, format_f32, parse_f32, MAX_FRAMES, MAX_SAMPLES};
use crate::error::{Error, Result};
use crate::model::{AngleUnit, Clip, Motion, Skeleton, SourceFormat};
use std::collections::HashMap;
use std::fmt::Write as _;

/// Reads the frames of an AMC file for `skeleton` (from [`super::parse_asf`]) at `fps`.
/// Angles are stored in the skeleton's unit; an AMC in the other unit is converted.
pub fn parse_amc(source: &str, text: &str, skeleton: &Skeleton, fps: f64) -> Result<Motion> {
    let channels = skeleton.channel_count();
    let starts = skeleton.channel_starts();
    let mut joints: HashMap<&str, usize> = HashMap::with_capacity(skeleton.joints.len());
    for (j, joint) in skeleton.joints.iter().enumerate().filter(|(_, joint)| !joint.is_end_site) {
        joints.insert(joint.name.as_str(), j);
    }
    let animated: Vec<usize> =
        (0..skeleton.joints.len()).filter(|&j| !skeleton.joints[j].channels.is_empty()).collect();

    let mut file_unit = skeleton.angle_unit;
    let mut data: Vec<f32> = Vec::new();
    let mut frame: Option<FrameInProgress> = None;
    let mut frames: u64 = 0;
    let mut last_line = 0;
    for (line, content) in content_lines(text, Some('#')) {
        last_line = line;
        let mut tokens = content.split_whitespace();
        let Some(first) = tokens.next() else { continue };
        if let Some(keyword) = first.strip_prefix(':') {
            if frame.is_some() {
                return Err(Error::malformed(
                    source,
                    line,
                    format!("`:{keyword}` after the first frame"),
                ));
            }
            match keyword.to_ascii_uppercase().as_str() {
                "FULLY-SPECIFIED" => {}
                "DEGREES" => file_unit = AngleUnit::Degrees,
                "RADIANS" => file_unit = AngleUnit::Radians,
                _ => {
                    return Err(Error::Unsupported {
                        what: format!("{source}:{line}: AMC keyword `:{keyword}`"),
                    })
                }
            }
            continue;
        }
        if let Ok(number) = first.parse::<i64>() {
            if tokens.next().is_some() {
                return Err(Error::malformed(
                    source,
                    line,
                    "a frame number line holds only the number",
                ));
            }
            if let Some(done) = frame.take() {
                done.finish(source, skeleton, &animated)?;
                if done.number.checked_add(1) != Some(number) {
                    return Err(Error::malformed(
                        source,
                        line,
                        format!(
                            "frame {number} follows frame {}; frame numbers must be contiguous",
                            done.number
                        ),
                    ));
                }
            }
            frames += 1;
            Error::check_limit("AMC frames", frames, MAX_FRAMES)?;
            Error::check_limit(
                "AMC samples (frames × channels)",
                frames.saturating_mul(channels as u64),
                MAX_SAMPLES,
            )?;
            data.resize(data.len() + channels, 0.0);
            frame =
                Some(FrameInProgress { number, line, seen: vec![false; skeleton.joints.len()] });
            continue;
        }
        let Some(current) = frame.as_mut() else {
            return Err(Error::malformed(
                source,
                line,
                format!("`{first}` before the first frame number"),
            ));
        };
        let Some(&j) = joints.get(first) else {
            return Err(Error::malformed(
                source,
                line,
                format!("`{first}` is not a joint of skeleton `{}`", skeleton.name),
            ));
        };
        if std::mem::replace(&mut current.seen[j], true) {
            return Err(Error::malformed(
                source,
                line,
                format!("joint `{first}` appears twice in frame {}", current.number),
            ));
        }
        let joint = &skeleton.joints[j];
        let row = data.len() - channels;
        let values: Vec<&str> = tokens.collect();
        if values.len() != joint.channels.len() {
            return Err(Error::malformed(
                source,
                line,
                format!(
                    "joint `{first}` has {} values, its ASF dofs need {}",
                    values.len(),
                    joint.channels.len()
                ),
            ));
        }
        let slots = data.get_mut(row + starts[j]..row + starts[j + 1]).unwrap_or_default();
        for ((slot, token), kind) in slots.iter_mut().zip(&values).zip(&joint.channels) {
            let value = parse_f32(source, line, first, token)?;
            *slot = if kind.is_rotation() {
                convert_angle(value, file_unit, skeleton.angle_unit)
            } else {
                value
            };
        }
    }
    if let Some(done) = frame {
        done.finish(source, skeleton, &animated)?;
    } else if last_line == 0 {
        return Err(Error::malformed(source, 1, "empty AMC file"));
    }
    Motion::new(fps, channels, data)
}

fn convert_angle(value: f32, from: AngleUnit, to: AngleUnit) -> f32 {
    if from == to {
        value
    } else {
        (value as f64 * from.to_radians() / to.to_radians()) as f32
    }
}

struct FrameInProgress {
    number: i64,
    line: usize,
    seen: Vec<bool>,
}

impl FrameInProgress {
    fn finish(&self, source: &str, skeleton: &Skeleton, animated: &[usize]) -> Result<()> {
        match animated.iter().find(|&&j| !self.seen[j]) {
            Some(&j) => Err(Error::malformed(
                source,
                self.line,
                format!(
                    "frame {} has no line for joint `{}`",
                    self.number, skeleton.joints[j].name
                ),
            )),
            None => Ok(()),
        }
    }
}

/// Writes the motion of an ASF-sourced clip as AMC (frames numbered from 1, joints in skeleton
/// order, values in the skeleton's angle unit, printed so they parse back bit-identically).
pub fn write_amc(clip: &Clip) -> Result<String> {
    let skeleton = &clip.skeleton;
    if skeleton.source != SourceFormat::AsfAmc {
        return Err(Error::Unsupported {
            what: format!(
                "AMC output needs an ASF skeleton; `{}` came from BVH (write BVH instead)",
                clip.name
            ),
        });
    }
    let motion = &clip.motion;
    clip.check_channels()?;
    if let Some(joint) =
        skeleton.joints.iter().find(|j| j.name.is_empty() || j.name.contains(char::is_whitespace))
    {
        return Err(Error::parameter(
            "joint name",
            format!("`{}` cannot be written to AMC", joint.name),
        ));
    }
    let starts = skeleton.channel_starts();
    let unit = match skeleton.angle_unit {
        AngleUnit::Degrees => ":DEGREES",
        AngleUnit::Radians => ":RADIANS",
    };
    let mut out = format!(
        "#!OML:ASF {}\n:FULLY-SPECIFIED\n{unit}\n",
        skeleton.name.replace(['\n', '\r'], " ")
    );
    for f in 0..motion.frame_count() {
        let values = motion.frame(f);
        let _ = writeln!(out, "{}", f + 1);
        for (j, joint) in
            skeleton.joints.iter().enumerate().filter(|(_, joint)| !joint.channels.is_empty())
        {
            out.push_str(&joint.name);
            for &v in &values[starts[j]..starts[j + 1]] {
                out.push(' ');
                out.push_str(&format_f32(v));
            }
            out.push('\n');
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::parse::parse_asf;

    const ASF: &str = ":units\n length 1\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n\
        :bonedata\n begin\n name femur\n direction 0 -1 0\n length 2\n axis 0 0 0 XYZ\n dof rz rx\n end\n\
        :hierarchy\n begin\n root femur\n end\n";

    #[test]
    fn radian_files_are_converted_to_the_skeleton_unit_and_joints_may_come_in_any_order() {
        let skeleton = parse_asf("t.asf", ASF).expect("ASF");
        let amc = ":RADIANS\n1\nfemur 3.14159265 0\nroot 1 2 3 0 0 0\n";
        let motion = parse_amc("t.amc", amc, &skeleton, 30.0).expect("AMC");
        assert_eq!(motion.frame(0), &[1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 180.0, 0.0]);
    }

    #[test]
    fn missing_and_repeated_joints_are_errors() {
        let skeleton = parse_asf("t.asf", ASF).expect("ASF");
        let missing = parse_amc("t.amc", "1\nroot 1 2 3 0 0 0\n2\n", &skeleton, 30.0);
        assert!(matches!(missing, Err(Error::Malformed { line: Some(1), .. })));
        let twice = parse_amc("t.amc", "1\nroot 1 2 3 0 0 0\nroot 1 2 3 0 0 0\n", &skeleton, 30.0);
        assert!(matches!(twice, Err(Error::Malformed { line: Some(3), .. })));
    }
}
