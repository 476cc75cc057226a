//! Shared helpers for integration tests that read the real CMU clips.
//!
//! The data lives outside the repo (never copy it in): `MOCAP_DATA_DIR`, or
//! `<repo>/../shared/mocap` by default. Missing data is a test failure everywhere, not a skip,
//! so a green run always means the real clips were checked.

use mocap_codec::codec::{codec_by_name, stream, Resources};
use mocap_codec::model::Clip;
use mocap_codec::parse::{load_clip, LoadOptions};
use mocap_codec::Error;
use std::path::{Path, PathBuf};

/// The shared clip directory; panics with instructions when it is missing.
pub fn data_dir() -> PathBuf {
    let dir = match std::env::var_os("MOCAP_DATA_DIR") {
        Some(dir) => PathBuf::from(dir),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/mocap"),
    };
    if !dir.join("MANIFEST.md").is_file() {
        let ci = if std::env::var_os("CI").is_some() {
            " (CI is set: the data must be provisioned)"
        } else {
            ""
        };
        panic!(
            "shared mocap data not found at {}{ci}; set MOCAP_DATA_DIR to the directory holding \
             MANIFEST.md, asf-amc/ and bvh/ (e.g. MOCAP_DATA_DIR=/work/shared/mocap cargo test)",
            dir.display()
        );
    }
    dir
}

/// Frame rate and BVH unit of every shared clip, from `public/cmu-clip-metadata.json`.
fn metadata() -> serde_json::Value {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../public/cmu-clip-metadata.json");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// Loads a clip by its path relative to the data dir (e.g. `asf-amc/02/02_01.amc`), with the
/// frame rate and (BVH) unit recorded in the metadata file.
pub fn load_shared_clip(rel_path: &str) -> Clip {
    let meta = metadata();
    let entry = &meta["clips"][rel_path];
    let fps = entry["fps"].as_f64().or_else(|| meta["defaults"]["fps"].as_f64());
    let unit_cm = if rel_path.ends_with(".bvh") {
        let unit = entry["unitCm"].as_f64();
        assert!(unit.is_some(), "{rel_path}: no unitCm in public/cmu-clip-metadata.json; add it");
        unit
    } else {
        None
    };
    let path = data_dir().join(rel_path);
    load_clip(&path, &LoadOptions { asf: None, fps, unit_cm })
        .unwrap_or_else(|e| panic!("{rel_path}: {e}"))
}

/// Every AMC and BVH clip in the data dir, as paths relative to it, sorted.
pub fn all_shared_clips() -> Vec<String> {
    let root = data_dir();
    let mut clips = Vec::new();
    let mut folders = vec![root.clone()];
    while let Some(folder) = folders.pop() {
        let entries =
            std::fs::read_dir(&folder).unwrap_or_else(|e| panic!("{}: {e}", folder.display()));
        for entry in entries {
            let path = entry.unwrap_or_else(|e| panic!("{}: {e}", folder.display())).path();
            let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
            if path.is_dir() {
                folders.push(path);
            } else if matches!(extension.as_deref(), Some("amc" | "bvh")) {
                let rel = path.strip_prefix(&root).unwrap_or(&path);
                clips.push(rel.to_string_lossy().replace('\\', "/"));
            }
        }
    }
    clips.sort();
    clips
}

/// `clip` encoded by `codec` with its default parameters (no resources).
pub fn encode_with_defaults(clip: &Clip, codec: &str) -> Vec<u8> {
    let params = codec_by_name(codec).and_then(|c| c.params(&[])).expect("known codec");
    stream::encode_clip(clip, codec, &params, &Resources::default()).expect("encodes")
}

/// Every sampled truncation of a stream must fail to decode, and every sampled single-byte flip
/// must be caught with a typed error (CRC or structure), never decode or panic.
pub fn assert_damage_detected(label: &str, bytes: &[u8]) {
    assert_damage_detected_with(label, bytes, &Resources::default());
}

/// [`assert_damage_detected`] for a codec that decodes with `resources` (a database).
pub fn assert_damage_detected_with(label: &str, bytes: &[u8], resources: &Resources) {
    for cut in (0..bytes.len()).step_by((bytes.len() / 97).max(1)) {
        assert!(
            stream::decode_stream("cut", &bytes[..cut], resources).is_err(),
            "{label}: truncated at {cut} decoded"
        );
    }
    for at in (0..bytes.len()).step_by((bytes.len() / 211).max(1)) {
        let mut damaged = bytes.to_vec();
        damaged[at] ^= 0x5A;
        match stream::decode_stream("flipped", &damaged, resources) {
            Err(
                Error::Corrupt { .. }
                | Error::Truncated { .. }
                | Error::Malformed { .. }
                | Error::FutureVersion { .. }
                | Error::Limit { .. }
                | Error::InvalidParameter { .. },
            ) => {}
            Err(other) => panic!("{label}: byte {at}: unexpected error kind {other:?}"),
            Ok(_) => panic!("{label}: flipped byte {at} went undetected"),
        }
    }
}
