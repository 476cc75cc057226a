//! Acclaim ASF skeletons (the CMU database's skeleton files) → [`Skeleton`].
//!
//! Mapping (checked against `reference/*_positions_cm.csv` of the shared data):
//! - one joint per bone at the bone's *start*, root first, then depth-first in `:hierarchy`
//!   order (for CMU files this is also the `:bonedata` order, so bone ids come back unchanged);
//! - a joint's offset is its parent bone's `direction × length` (zero under the root: the AMC
//!   root translation is absolute, so the ASF root `position` is not used);
//! - `axis a b c ORDER` becomes [`Joint::axis`]: the i-th angle turns about the i-th listed axis
//!   and the first listed is applied first, `C = R(ORDER[2]) · R(ORDER[1]) · R(ORDER[0])`;
//! - `dof` rotations are applied first-listed-first, which is exactly the model's
//!   innermost-first [`EulerOrder`];
//! - every leaf bone gets an end-site joint `<bone>_end` at its far end.
//!
//! Not kept: bone ids (rewritten as 1, 2, … in joint order), `limits`, `bodymass`, `cofmass`,
//! the root `position`, `:documentation`, and sections this crate has no use for (skipped).

use super::text::{content_lines, parse_f64, parse_vec, MAX_JOINTS};
use crate::error::{Error, Result};
use crate::model::{AngleUnit, Axis, ChannelKind, EulerOrder, Joint, Quat, Skeleton, SourceFormat};

/// Reads an ASF skeleton; `source` names the file in errors.
pub fn parse_asf(source: &str, text: &str) -> Result<Skeleton> {
    let raw = RawAsf::read(source, text)?;
    raw.into_skeleton(source)
}

/// A `dof`/`order` token as a channel; `l` (bone length) is refused as unsupported.
pub(super) fn channel_from_token(source: &str, line: usize, token: &str) -> Result<ChannelKind> {
    let lower = token.to_ascii_lowercase();
    let mut letters = lower.chars();
    let kind = letters.next();
    let axis = letters.next().and_then(Axis::from_letter);
    match (kind, axis, letters.next()) {
        (Some('r'), Some(axis), None) => Ok(ChannelKind::Rotation(axis)),
        (Some('t'), Some(axis), None) => Ok(ChannelKind::Translation(axis)),
        (Some('l'), None, None) => Err(Error::Unsupported {
            what: format!("{source}:{line}: the bone-length dof `l` is not supported"),
        }),
        _ => Err(Error::malformed(source, line, format!("unknown dof `{token}`"))),
    }
}

/// Lower-case `dof` token of a channel (`rx`, `ty`, …).
pub(super) fn channel_token(kind: ChannelKind) -> String {
    match kind {
        ChannelKind::Rotation(axis) => format!("r{}", axis.letter().to_ascii_lowercase()),
        ChannelKind::Translation(axis) => format!("t{}", axis.letter().to_ascii_lowercase()),
    }
}

/// Rotation axes of a channel list in listed (= applied) order.
pub(super) fn listed_rotation_order(channels: &[ChannelKind]) -> EulerOrder {
    EulerOrder::new(
        channels
            .iter()
            .filter_map(|c| match c {
                ChannelKind::Rotation(axis) => Some(*axis),
                ChannelKind::Translation(_) => None,
            })
            .collect(),
    )
}

/// An axis-order token such as `XYZ` (three different axes).
fn axis_order(source: &str, line: usize, token: &str) -> Result<[Axis; 3]> {
    let axes: Vec<Axis> = token.chars().filter_map(Axis::from_letter).collect();
    match axes[..] {
        [a, b, c] if token.chars().count() == 3 && a != b && b != c && a != c => Ok([a, b, c]),
        _ => Err(Error::malformed(
            source,
            line,
            format!("axis order `{token}` must name X, Y and Z once each"),
        )),
    }
}

/// A channel list with no channel named twice.
fn channel_list(source: &str, line: usize, tokens: &[&str]) -> Result<Vec<ChannelKind>> {
    let mut channels = Vec::with_capacity(tokens.len().min(6));
    for token in tokens {
        let kind = channel_from_token(source, line, token)?;
        if channels.contains(&kind) {
            return Err(Error::malformed(source, line, format!("dof `{token}` is listed twice")));
        }
        channels.push(kind);
    }
    Ok(channels)
}

#[derive(Default)]
struct RawBone {
    line: usize,
    name: Option<String>,
    direction: Option<[f64; 3]>,
    length: Option<f64>,
    axis: Option<([f64; 3], [Axis; 3])>,
    dofs: Vec<ChannelKind>,
}

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Units,
    Root,
    BoneData,
    Hierarchy,
    Skipped,
}

/// The file's content before units are applied and the hierarchy is resolved.
struct RawAsf {
    name: Option<String>,
    length_unit: f64,
    angle_unit: AngleUnit,
    root_channels: Vec<ChannelKind>,
    root_axis_order: [Axis; 3],
    root_orientation: [f64; 3],
    bones: Vec<RawBone>,
    /// (line, parent, children) of every `:hierarchy` line.
    hierarchy: Vec<(usize, String, Vec<String>)>,
}

impl RawAsf {
    fn read(source: &str, text: &str) -> Result<RawAsf> {
        let mut raw = RawAsf {
            name: None,
            length_unit: 1.0,
            angle_unit: AngleUnit::Degrees,
            root_channels: Vec::new(),
            root_axis_order: [Axis::X, Axis::Y, Axis::Z],
            root_orientation: [0.0; 3],
            bones: Vec::new(),
            hierarchy: Vec::new(),
        };
        let mut section = Section::Skipped;
        let mut open_bone: Option<RawBone> = None;
        let mut in_hierarchy_block = false;
        let mut has_root = false;
        let mut last_line = 0;
        for (line, content) in content_lines(text, Some('#')) {
            last_line = line;
            let tokens: Vec<&str> = content.split_whitespace().collect();
            let Some(&keyword) = tokens.first() else { continue };
            if let Some(name) = keyword.strip_prefix(':') {
                if open_bone.is_some() || in_hierarchy_block {
                    return Err(Error::malformed(
                        source,
                        line,
                        "section starts before the previous `begin` block ends",
                    ));
                }
                section = match name {
                    "units" => Section::Units,
                    "root" => {
                        has_root = true;
                        Section::Root
                    }
                    "bonedata" => Section::BoneData,
                    "hierarchy" => Section::Hierarchy,
                    "name" => {
                        raw.name = Some(content[keyword.len()..].trim().to_string());
                        Section::Skipped
                    }
                    _ => Section::Skipped,
                };
                continue;
            }
            match section {
                Section::Units => raw.read_unit(source, line, &tokens)?,
                Section::Root => raw.read_root(source, line, &tokens)?,
                Section::BoneData => match (&mut open_bone, keyword) {
                    (None, "begin") => {
                        Error::check_limit("ASF bones", raw.bones.len() as u64 + 2, MAX_JOINTS)?;
                        open_bone = Some(RawBone { line, ..RawBone::default() });
                    }
                    (None, _) => {
                        return Err(Error::malformed(
                            source,
                            line,
                            format!("expected `begin`, found `{keyword}`"),
                        ))
                    }
                    (Some(_), "end") => {
                        if let Some(bone) = open_bone.take() {
                            raw.bones.push(bone);
                        }
                    }
                    (Some(bone), _) => read_bone_field(source, line, &tokens, bone)?,
                },
                Section::Hierarchy => match (in_hierarchy_block, keyword) {
                    (false, "begin") => in_hierarchy_block = true,
                    (false, _) => {
                        return Err(Error::malformed(
                            source,
                            line,
                            format!("expected `begin`, found `{keyword}`"),
                        ))
                    }
                    (true, "end") => in_hierarchy_block = false,
                    (true, _) => {
                        let children = tokens.iter().skip(1).map(|t| t.to_string()).collect();
                        raw.hierarchy.push((line, keyword.to_string(), children));
                    }
                },
                Section::Skipped => {}
            }
        }
        if open_bone.is_some() || in_hierarchy_block {
            return Err(Error::malformed(
                source,
                last_line,
                "file ends inside a `begin` … `end` block",
            ));
        }
        if !has_root {
            return Err(Error::malformed(
                source,
                last_line.max(1),
                "no `:root` section (is this an ASF file?)",
            ));
        }
        Ok(raw)
    }

    fn read_unit(&mut self, source: &str, line: usize, tokens: &[&str]) -> Result<()> {
        match tokens {
            ["mass", _] => {}
            ["length", value] => {
                let length = parse_f64(source, line, "length unit", value)?;
                if length <= 0.0 {
                    return Err(Error::malformed(source, line, "length unit must be positive"));
                }
                self.length_unit = length;
            }
            ["angle", unit] => {
                self.angle_unit = match unit.to_ascii_lowercase().as_str() {
                    "deg" | "degree" | "degrees" => AngleUnit::Degrees,
                    "rad" | "radian" | "radians" => AngleUnit::Radians,
                    _ => {
                        return Err(Error::malformed(
                            source,
                            line,
                            format!("unknown angle unit `{unit}`"),
                        ))
                    }
                }
            }
            _ => {
                return Err(Error::malformed(
                    source,
                    line,
                    "expected `mass`, `length` or `angle` with one value",
                ))
            }
        }
        Ok(())
    }

    fn read_root(&mut self, source: &str, line: usize, tokens: &[&str]) -> Result<()> {
        match tokens {
            ["order", channels @ ..] => self.root_channels = channel_list(source, line, channels)?,
            ["axis", order] => self.root_axis_order = axis_order(source, line, order)?,
            ["position", values @ ..] => {
                parse_vec::<3>(source, line, "root position", values)?;
            }
            ["orientation", values @ ..] => {
                self.root_orientation = parse_vec::<3>(source, line, "root orientation", values)?
            }
            _ => {
                return Err(Error::malformed(
                    source,
                    line,
                    "expected `order`, `axis`, `position` or `orientation`",
                ))
            }
        }
        Ok(())
    }

    fn into_skeleton(self, source: &str) -> Result<Skeleton> {
        let to_radians = self.angle_unit.to_radians();
        let mut bones = Vec::with_capacity(self.bones.len());
        for raw in self.bones {
            bones.push(Bone::from_raw(source, raw, to_radians)?);
        }
        let children = resolve_hierarchy(source, &bones, &self.hierarchy)?;
        let root = Joint {
            name: "root".to_string(),
            parent: None,
            offset: [0.0; 3],
            axis: euler_quat(self.root_axis_order, self.root_orientation, to_radians),
            rotation_order: listed_rotation_order(&self.root_channels),
            channels: self.root_channels,
            is_end_site: false,
        };
        let joints = build_joints(source, root, &bones, &children)?;
        Ok(Skeleton {
            name: self.name.unwrap_or_else(|| source.to_string()),
            joints,
            unit_cm: 2.54 / self.length_unit,
            angle_unit: self.angle_unit,
            source: SourceFormat::AsfAmc,
        })
    }
}

fn read_bone_field(source: &str, line: usize, tokens: &[&str], bone: &mut RawBone) -> Result<()> {
    match tokens {
        ["id", _] | ["limits", ..] | ["bodymass", _] | ["cofmass", _] => {}
        [first, ..] if first.starts_with('(') => {} // continuation of `limits`
        ["name", name] => {
            if *name == "root" {
                return Err(Error::malformed(source, line, "a bone may not be called `root`"));
            }
            bone.name = Some(name.to_string());
        }
        ["direction", values @ ..] => {
            bone.direction = Some(parse_vec::<3>(source, line, "direction", values)?)
        }
        ["length", value] => {
            let length = parse_f64(source, line, "length", value)?;
            if length < 0.0 {
                return Err(Error::malformed(source, line, "bone length must not be negative"));
            }
            bone.length = Some(length);
        }
        ["axis", a, b, c, order] => {
            let angles = parse_vec::<3>(source, line, "axis", &[a, b, c])?;
            bone.axis = Some((angles, axis_order(source, line, order)?));
        }
        ["dof", dofs @ ..] => bone.dofs = channel_list(source, line, dofs)?,
        [key, ..] => {
            return Err(Error::malformed(source, line, format!("unknown bone field `{key}`")))
        }
        [] => {}
    }
    Ok(())
}

/// A bone with units applied.
struct Bone {
    line: usize,
    name: String,
    vector: [f64; 3],
    axis: Quat,
    dofs: Vec<ChannelKind>,
}

impl Bone {
    fn from_raw(source: &str, raw: RawBone, to_radians: f64) -> Result<Bone> {
        let line = raw.line;
        let missing =
            |field: &str| Error::malformed(source, line, format!("bone has no `{field}`"));
        let name = raw.name.ok_or_else(|| missing("name"))?;
        let direction = raw.direction.ok_or_else(|| missing("direction"))?;
        let length = raw.length.ok_or_else(|| missing("length"))?;
        let (angles, order) = raw.axis.unwrap_or(([0.0; 3], [Axis::X, Axis::Y, Axis::Z]));
        let axis = euler_quat(order, angles, to_radians);
        let translates = raw.dofs.iter().any(|c| !c.is_rotation());
        if translates && axis.angle() > 1e-12 {
            // Acclaim translates along the bone's axis frame, the model along the parent's;
            // the two agree only for an identity axis.
            return Err(Error::Unsupported {
                what: format!(
                    "{source}:{line}: bone `{name}` has translation dofs and a non-zero axis"
                ),
            });
        }
        let vector = direction.map(|d| d * length);
        if vector.iter().any(|v| !v.is_finite()) {
            return Err(Error::malformed(source, line, "direction × length is not finite"));
        }
        Ok(Bone { line, name, vector, axis, dofs: raw.dofs })
    }
}

/// Rotation from angles paired with listed axes, first listed applied first.
fn euler_quat(order: [Axis; 3], angles: [f64; 3], to_radians: f64) -> Quat {
    Quat::from_euler(&EulerOrder::new(order.to_vec()), &angles.map(|a| a * to_radians))
}

/// Children of the root (index `bones.len()`) and of every bone, in `:hierarchy` order.
fn resolve_hierarchy(
    source: &str,
    bones: &[Bone],
    lines: &[(usize, String, Vec<String>)],
) -> Result<Vec<Vec<usize>>> {
    let root = bones.len();
    let mut index = std::collections::HashMap::with_capacity(bones.len() + 1);
    for (b, bone) in bones.iter().enumerate() {
        if index.insert(bone.name.as_str(), b).is_some() {
            return Err(Error::malformed(
                source,
                bone.line,
                format!("bone `{}` is defined twice", bone.name),
            ));
        }
    }
    index.insert("root", root);
    let mut children = vec![Vec::new(); bones.len() + 1];
    let mut has_parent = vec![false; bones.len()];
    for (line, parent, kids) in lines {
        let lookup = |name: &str, role: &str| {
            index.get(name).copied().ok_or_else(|| {
                Error::malformed(
                    source,
                    *line,
                    format!("{role} `{name}` is not a bone of :bonedata"),
                )
            })
        };
        let p = lookup(parent, "parent")?;
        for kid in kids {
            let c = lookup(kid, "child")?;
            match has_parent.get_mut(c) {
                Some(seen) if !*seen => *seen = true,
                Some(_) => {
                    return Err(Error::malformed(
                        source,
                        *line,
                        format!("bone `{kid}` has a second parent"),
                    ))
                }
                None => return Err(Error::malformed(source, *line, "`root` cannot be a child")),
            }
            if let Some(list) = children.get_mut(p) {
                list.push(c);
            }
        }
    }
    if let Some(b) = has_parent.iter().position(|seen| !seen) {
        let bone = &bones[b];
        return Err(Error::malformed(
            source,
            bone.line,
            format!("bone `{}` has no parent in :hierarchy", bone.name),
        ));
    }
    Ok(children)
}

/// Joints depth-first from the root, with an end site after every leaf bone.
fn build_joints(
    source: &str,
    root: Joint,
    bones: &[Bone],
    children: &[Vec<usize>],
) -> Result<Vec<Joint>> {
    let root_index = bones.len();
    let mut joints = vec![root];
    // (bone, parent joint, offset) still to visit; popped in hierarchy order.
    let mut stack: Vec<(usize, usize, [f64; 3])> = Vec::new();
    let push_children = |stack: &mut Vec<_>, of: usize, joint: usize, offset: [f64; 3]| {
        for &c in children.get(of).map(Vec::as_slice).unwrap_or(&[]).iter().rev() {
            stack.push((c, joint, offset));
        }
    };
    push_children(&mut stack, root_index, 0, [0.0; 3]);
    let mut visited = vec![false; bones.len()];
    while let Some((b, parent, offset)) = stack.pop() {
        let bone = &bones[b];
        visited[b] = true;
        Error::check_limit("ASF joints", joints.len() as u64 + 1, MAX_JOINTS)?;
        joints.push(Joint {
            name: bone.name.clone(),
            parent: Some(parent),
            offset,
            axis: bone.axis,
            channels: bone.dofs.clone(),
            rotation_order: listed_rotation_order(&bone.dofs),
            is_end_site: false,
        });
        let joint = joints.len() - 1;
        if children[b].is_empty() {
            let name = format!("{}_end", bone.name);
            if bones.iter().any(|other| other.name == name) {
                return Err(Error::Unsupported {
                    what: format!(
                        "{source}: end site of `{}` would clash with bone `{name}`",
                        bone.name
                    ),
                });
            }
            Error::check_limit("ASF joints", joints.len() as u64 + 1, MAX_JOINTS)?;
            joints.push(Joint {
                name,
                parent: Some(joint),
                offset: bone.vector,
                axis: Quat::IDENTITY,
                channels: Vec::new(),
                rotation_order: EulerOrder::new(Vec::new()),
                is_end_site: true,
            });
        } else {
            push_children(&mut stack, b, joint, bone.vector);
        }
    }
    if let Some(b) = visited.iter().position(|v| !v) {
        let bone = &bones[b];
        return Err(Error::malformed(
            source,
            bone.line,
            format!("bone `{}` is not connected to the root (cycle in :hierarchy)", bone.name),
        ));
    }
    Ok(joints)
}
