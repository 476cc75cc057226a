//! The skeleton block of a stream: the skeleton, sent once, as JSON.
//!
//! JSON (with exact float round-tripping) keeps the block forward-compatible with new model
//! fields at a cost of a few kB per stream; the block is reported separately from the motion
//! payload, as the thesis counts compression ratio on the motion alone.

use crate::error::{Error, Result};
use crate::model::{Kinematics, Skeleton};

/// Largest skeleton accepted from a stream.
pub const MAX_JOINTS: usize = 1024;

pub fn write_skeleton(skeleton: &Skeleton) -> Result<Vec<u8>> {
    serde_json::to_vec(skeleton)
        .map_err(|e| Error::Unsupported { what: format!("skeleton cannot be serialised: {e}") })
}

/// Reads and validates a skeleton block (hierarchy order, channel/rotation consistency).
pub fn read_skeleton(bytes: &[u8]) -> Result<Skeleton> {
    let skeleton: Skeleton = serde_json::from_slice(bytes)
        .map_err(|e| Error::Corrupt { what: format!("skeleton block: {e}") })?;
    Error::check_limit("skeleton joints", skeleton.joints.len() as u64, MAX_JOINTS as u64)?;
    if !(skeleton.unit_cm.is_finite() && skeleton.unit_cm > 0.0) {
        return Err(Error::Corrupt {
            what: "skeleton block: unit must be a positive length".into(),
        });
    }
    let finite = skeleton.joints.iter().all(|j| {
        j.offset.iter().all(|v| v.is_finite())
            && [j.axis.w, j.axis.x, j.axis.y, j.axis.z].iter().all(|v| v.is_finite())
    });
    if !finite {
        return Err(Error::Corrupt { what: "skeleton block: non-finite offset or axis".into() });
    }
    Kinematics::new(&skeleton)
        .map_err(|e| Error::Corrupt { what: format!("skeleton block: {e}") })?;
    Ok(skeleton)
}
