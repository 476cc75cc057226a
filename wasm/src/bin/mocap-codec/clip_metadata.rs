//! `--clip-metadata FILE`: frame rates and units for clips whose files do not carry them
//! (format of `public/cmu-clip-metadata.json`: `{ "clips": { "<path suffix>": { "fps", "unitCm" } } }`).

use mocap_codec::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

#[derive(Debug, Default, Clone, Copy, Deserialize)]
pub struct ClipHints {
    pub fps: Option<f64>,
    #[serde(rename = "unitCm")]
    pub unit_cm: Option<f64>,
}

#[derive(Deserialize)]
struct MetadataFile {
    clips: BTreeMap<String, ClipHints>,
}

/// The hints whose key is the longest suffix of `clip`'s path (none if no key matches).
pub fn lookup(file: &Path, clip: &Path) -> Result<ClipHints> {
    let text = std::fs::read_to_string(file)
        .map_err(|e| Error::Io { path: file.display().to_string(), message: e.to_string() })?;
    let metadata: MetadataFile = serde_json::from_str(&text).map_err(|e| Error::Malformed {
        source: file.display().to_string(),
        line: Some(e.line()),
        message: e.to_string(),
    })?;
    let path = clip.to_string_lossy().replace('\\', "/");
    Ok(metadata
        .clips
        .iter()
        .filter(|(key, _)| {
            path.ends_with(key.as_str())
                && (path.len() == key.len() || path[..path.len() - key.len()].ends_with('/'))
        })
        .max_by_key(|(key, _)| key.len())
        .map(|(_, hints)| *hints)
        .unwrap_or_default())
}
