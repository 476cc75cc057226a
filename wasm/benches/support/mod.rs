//! What every benchmark binary shares: where the clips are and how to load one, and the
//! resources a codec gets (so a codec that needs data, such as a primitive database, is set
//! up in one place for every benchmark).

// Each benchmark binary uses only part of this module.
#![allow(dead_code)]

use mocap_codec::codec::primitives::Database;
use mocap_codec::codec::Resources;
use mocap_codec::model::Clip;
use mocap_codec::parse::{load_clip, LoadOptions};
use std::path::PathBuf;
use std::sync::Arc;

/// MOCAP_DATA_DIR, else `../shared/mocap` beside the repo.
pub fn data_dir() -> PathBuf {
    std::env::var_os("MOCAP_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/mocap"))
}

/// A clip of the shared set by its path under the data folder (AMC needs the frame rate).
pub fn load(relative: &str, fps: f64) -> Clip {
    let path = data_dir().join(relative);
    load_clip(&path, &LoadOptions { asf: None, fps: Some(fps), unit_cm: None })
        .unwrap_or_else(|e| panic!("benchmark clip {}: {e} (set MOCAP_DATA_DIR)", path.display()))
}

/// The resources benchmarks hand to every codec: the primitive database from the file named
/// by `MOCAP_BENCH_DB` (`npm run bench` builds one with `mocap-codec db build`), if set.
pub fn resources() -> Resources {
    let Some(file) = std::env::var_os("MOCAP_BENCH_DB") else { return Resources::default() };
    let bytes = std::fs::read(&file)
        .unwrap_or_else(|e| panic!("MOCAP_BENCH_DB {}: {e}", PathBuf::from(&file).display()));
    let database = Database::from_bytes(&bytes)
        .unwrap_or_else(|e| panic!("MOCAP_BENCH_DB {}: {e}", PathBuf::from(&file).display()));
    Resources { primitive_database: Some(Arc::new(database)) }
}
