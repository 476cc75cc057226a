//! Primitive database bindings: load a database file once for every later call, or train one
//! in the page exactly as `mocap-codec db build` does.

use super::clip::WasmClip;
use super::{js_error, RESOURCES};
use crate::boundary::{to_json, DatabaseSummary};
use crate::error::Error;
use crate::model;
use wasm_bindgen::prelude::*;

/// Parses a primitive database (`mocap-codec db build`) once and keeps it for every later
/// call; returns the JSON of its [`DatabaseSummary`].
#[wasm_bindgen(js_name = loadPrimitiveDatabase)]
pub fn load_primitive_database(bytes: &[u8]) -> Result<String, JsError> {
    let database = crate::codec::primitives::Database::from_bytes(bytes).map_err(js_error)?;
    let summary = to_json("database summary", &DatabaseSummary::of(&database)).map_err(js_error)?;
    RESOURCES.with(|r| r.borrow_mut().primitive_database = Some(std::sync::Arc::new(database)));
    Ok(summary)
}

/// Trains a primitive database in the page from clips, exactly as `mocap-codec db build`
/// does with its default settings: the same clips (same names, same order) give the same
/// bytes. `build()` returns the database file, ready for `loadPrimitiveDatabase`.
#[wasm_bindgen(js_name = PrimitiveDatabaseBuilder)]
#[derive(Default)]
pub struct WasmPrimitiveDatabaseBuilder {
    clips: Vec<model::Clip>,
}

/// More training clips than any sensible database needs; refused before copying another.
const MAX_TRAINING_CLIPS: u64 = 256;

#[wasm_bindgen(js_class = PrimitiveDatabaseBuilder)]
impl WasmPrimitiveDatabaseBuilder {
    #[wasm_bindgen(constructor)]
    pub fn new() -> WasmPrimitiveDatabaseBuilder {
        WasmPrimitiveDatabaseBuilder::default()
    }

    /// Adds a copy of `clip` to the training set (order matters, as on the CLI).
    #[wasm_bindgen(js_name = addTrainingClip)]
    pub fn add_training_clip(&mut self, clip: &WasmClip) -> Result<(), JsError> {
        Error::check_limit("training clips", self.clips.len() as u64 + 1, MAX_TRAINING_CLIPS)
            .map_err(js_error)?;
        self.clips.push(clip.clip.clone());
        Ok(())
    }

    #[wasm_bindgen(getter, js_name = clipCount)]
    pub fn clip_count(&self) -> usize {
        self.clips.len()
    }

    /// The database file trained on the clips added so far.
    pub fn build(&self) -> Result<Vec<u8>, JsError> {
        use crate::codec::primitives::{BuildSettings, Database};
        if self.clips.is_empty() {
            return Err(js_error(Error::parameter("training clips", "add at least one clip")));
        }
        Database::build(&self.clips, &BuildSettings::default())
            .map(|database| database.to_bytes())
            .map_err(js_error)
    }
}
