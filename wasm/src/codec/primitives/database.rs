//! The primitive database (thesis §5.3.3): per joint name, up to K normalised segments found
//! by k-means++ over training clips. Built offline, sent to the client once, and shared by
//! every encode and decode through [`crate::codec::Resources`].
//!
//! # File layout (little-endian; varints are LEB128 as in the container)
//! ```text
//! "MOCAPDB\0"  u16 version  u32 crc32(body)  body:
//!   varint min_frames, varint max_frames            segmentation used for training
//!   varint k_min, varint k_max, f64 max_error, varint iterations, varint seed
//!   varint training clips, each a string            (names, for `db info`)
//!   varint joints, each: string name, varint K, K × 16 × (i16 w, x, y, z)
//! ```
//! Quaternion components are stored as round(c · 32767) (error ≈ 5·10⁻⁵ rad, far below any
//! threshold) and held in memory as exactly those values, not renormalised — users normalise
//! (SLERP does) — so a freshly built database and its re-read copy are equal and encode to the
//! same bytes.

use super::kmeans::{cluster, KMeansSettings, Primitive};
use super::quaternion_motion::quaternion_signals;
use super::resample::{resample, NORMALISED_FRAMES};
use super::segmentation::Segmentation;
use super::{segment_weights, slerp::align_signs};
use crate::bitstream::bytes::{ByteReader, ByteWriter};
use crate::error::{Error, Result};
use crate::model::{Clip, Quat};

/// First bytes of a database file.
pub const MAGIC: &[u8; 8] = b"MOCAPDB\0";
/// The version this crate writes and the newest it reads.
pub const VERSION: u16 = 1;
/// Guards against hostile sizes, checked before allocating.
pub const MAX_JOINTS: u64 = 1024;
pub const MAX_PRIMITIVES: u64 = 4096;
const MAX_NAME_BYTES: usize = 256;
const MAX_TRAINING_CLIPS: u64 = 4096;
const COMPONENT_SCALE: f64 = 32767.0;
/// Bytes of one stored primitive.
const PRIMITIVE_BYTES: usize = NORMALISED_FRAMES * 4 * 2;

/// How a database is trained.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BuildSettings {
    pub segmentation: Segmentation,
    pub kmeans: KMeansSettings,
}

impl Default for BuildSettings {
    fn default() -> Self {
        BuildSettings {
            segmentation: Segmentation { min_frames: 15, max_frames: 32 },
            kmeans: KMeansSettings::default(),
        }
    }
}

/// One joint's primitives.
#[derive(Debug, Clone, PartialEq)]
pub struct JointPrimitives {
    pub name: String,
    pub primitives: Vec<Primitive>,
}

/// A loaded or freshly built database.
#[derive(Debug, Clone, PartialEq)]
pub struct Database {
    pub settings: BuildSettings,
    pub training: Vec<String>,
    pub joints: Vec<JointPrimitives>,
    /// crc32 of the file bytes: identifies the database a stream was encoded with.
    pub id: u32,
    /// Size of the file in bytes (what sending it to a client costs).
    pub file_bytes: usize,
}

impl Database {
    /// Trains a database on `clips`: every rotating joint's segments are normalised to 16
    /// frames and clustered per joint name (names in first-seen order; see [`super::kmeans`]).
    pub fn build(clips: &[Clip], settings: &BuildSettings) -> Result<Database> {
        let mut joints: Vec<(String, Vec<Primitive>)> = Vec::new();
        for clip in clips {
            let (rotating, signals) = quaternion_signals(clip)?;
            let weights = segment_weights(&clip.skeleton, &rotating);
            let segments =
                settings.segmentation.segments(&signals, &weights, clip.motion.frame_rate);
            for (joint, signal) in rotating.iter().zip(&signals) {
                let slot = match joints.iter().position(|(name, _)| *name == joint.name) {
                    Some(slot) => slot,
                    None => {
                        joints.push((joint.name.clone(), Vec::new()));
                        joints.len() - 1
                    }
                };
                for range in &segments {
                    let mut normal = resample(&signal[range.clone()], NORMALISED_FRAMES);
                    align_signs(&mut normal);
                    joints[slot].1.push(std::array::from_fn(|f| normal[f]));
                }
            }
        }
        let joints = joints
            .into_iter()
            .map(|(name, segments)| {
                let clusters = cluster(&segments, &settings.kmeans, name_hash(&name));
                let primitives = clusters.centres.iter().map(quantise).collect();
                JointPrimitives { name, primitives }
            })
            .collect();
        let training = clips.iter().map(|c| c.name.clone()).collect();
        let mut database = Database { settings: *settings, training, joints, id: 0, file_bytes: 0 };
        let bytes = database.to_bytes();
        database.id = crc32fast::hash(&bytes);
        database.file_bytes = bytes.len();
        Ok(database)
    }

    /// The primitives of the joint called `name`, if the database knows it.
    pub fn joint(&self, name: &str) -> Option<&[Primitive]> {
        self.joints.iter().find(|j| j.name == name).map(|j| j.primitives.as_slice())
    }

    /// The database file (see the module docs).
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut body = ByteWriter::new();
        let s = &self.settings;
        body.varint(s.segmentation.min_frames as u64);
        body.varint(s.segmentation.max_frames as u64);
        body.varint(s.kmeans.k_min as u64);
        body.varint(s.kmeans.k_max as u64);
        body.f64(s.kmeans.max_error);
        body.varint(s.kmeans.iterations as u64);
        body.varint(s.kmeans.seed);
        body.varint(self.training.len() as u64);
        for name in &self.training {
            body.string(name);
        }
        body.varint(self.joints.len() as u64);
        for joint in &self.joints {
            body.string(&joint.name);
            body.varint(joint.primitives.len() as u64);
            for primitive in &joint.primitives {
                for q in primitive {
                    for c in [q.w, q.x, q.y, q.z] {
                        body.u16(component_to_i16(c) as u16);
                    }
                }
            }
        }
        let body = body.into_bytes();
        let mut file = ByteWriter::new();
        file.raw(MAGIC);
        file.u16(VERSION);
        file.u32(crc32fast::hash(&body));
        file.raw(&body);
        file.into_bytes()
    }

    /// Reads and validates a database file; every defect is a typed error.
    pub fn from_bytes(bytes: &[u8]) -> Result<Database> {
        const WHAT: &str = "primitive database";
        let mut header = ByteReader::new(bytes);
        if header.raw(MAGIC.len(), "database magic")? != MAGIC {
            return Err(Error::malformed_bytes(WHAT, "not a primitive database (bad magic)"));
        }
        let version = header.u16("database version")?;
        if version > VERSION {
            return Err(Error::FutureVersion { found: version as u32, supported: VERSION as u32 });
        }
        if version == 0 {
            return Err(Error::Corrupt { what: "database version 0".into() });
        }
        let crc = header.u32("database checksum")?;
        let body = header.raw(header.remaining(), "database body")?;
        if crc32fast::hash(body) != crc {
            return Err(Error::Corrupt { what: "database checksum does not match".into() });
        }
        let mut r = ByteReader::new(body);
        let frames = |r: &mut ByteReader, what: &str| -> Result<usize> {
            Ok(r.varint_at_most(what, 1 << 16)? as usize)
        };
        let segmentation = Segmentation {
            min_frames: frames(&mut r, "database min_frames")?,
            max_frames: frames(&mut r, "database max_frames")?,
        };
        let kmeans = KMeansSettings {
            k_min: frames(&mut r, "database k_min")?,
            k_max: frames(&mut r, "database k_max")?,
            max_error: r.f64("database max_error")?,
            iterations: frames(&mut r, "database iterations")?,
            seed: r.varint("database seed")?,
        };
        let clips = r.varint_at_most("database training clips", MAX_TRAINING_CLIPS)?;
        let mut training = Vec::new();
        for _ in 0..clips {
            training.push(r.string("database training clip name", MAX_NAME_BYTES)?);
        }
        let count = r.varint_at_most("database joints", MAX_JOINTS)?;
        let mut joints: Vec<JointPrimitives> = Vec::new();
        for _ in 0..count {
            let name = r.string("database joint name", MAX_NAME_BYTES)?;
            if joints.iter().any(|j| j.name == name) {
                return Err(Error::Corrupt { what: format!("database joint `{name}` repeats") });
            }
            let k = r.varint_at_most("database primitives per joint", MAX_PRIMITIVES)? as usize;
            let data = r.raw(k * PRIMITIVE_BYTES, "database primitives")?;
            let primitives = data
                .chunks_exact(PRIMITIVE_BYTES)
                .map(|chunk| {
                    let c = |i: usize| {
                        i16::from_le_bytes([chunk[2 * i], chunk[2 * i + 1]]) as f64
                            / COMPONENT_SCALE
                    };
                    std::array::from_fn(|f| {
                        Quat::new(c(4 * f), c(4 * f + 1), c(4 * f + 2), c(4 * f + 3))
                    })
                })
                .collect();
            joints.push(JointPrimitives { name, primitives });
        }
        if r.remaining() != 0 {
            return Err(Error::Corrupt {
                what: format!("{} bytes after the database's last joint", r.remaining()),
            });
        }
        Ok(Database {
            settings: BuildSettings { segmentation, kmeans },
            training,
            joints,
            id: crc32fast::hash(bytes),
            file_bytes: bytes.len(),
        })
    }
}

fn component_to_i16(c: f64) -> i16 {
    (c * COMPONENT_SCALE).round().clamp(-COMPONENT_SCALE, COMPONENT_SCALE) as i16
}

/// A centre as the file stores it, so built and re-read databases agree exactly.
fn quantise(primitive: &Primitive) -> Primitive {
    std::array::from_fn(|f| {
        let q = primitive[f];
        let c = |v: f64| component_to_i16(v) as f64 / COMPONENT_SCALE;
        Quat::new(c(q.w), c(q.x), c(q.y), c(q.z))
    })
}

/// FNV-1a of a joint name: a per-joint seed salt that does not depend on joint order.
fn name_hash(name: &str) -> u64 {
    name.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ b as u64).wrapping_mul(0x100_0000_01b3))
}
