//! Temporal blending bindings (thesis ch. 4, [`crate::blend`]): the joined clip and where its
//! transition was placed.

use super::clip::WasmClip;
use super::js_error;
use crate::boundary::to_json;
use crate::model;
use wasm_bindgen::prelude::*;

/// Joins clip `a` to clip `b` (or a clip to itself, for a loop) through a `frames`-frame SLERP
/// transition at their most similar frames (thesis ch. 4; see `crate::blend`).
#[wasm_bindgen(js_name = blendClips)]
pub fn blend_clips(
    a: &WasmClip,
    b: &WasmClip,
    frames: usize,
    bone_weighted: bool,
) -> Result<WasmBlendedClip, JsError> {
    let options = crate::blend::BlendOptions { frames, bone_weighted };
    crate::blend::blend(&a.clip, &b.clip, &options)
        .map(|(clip, transition)| WasmBlendedClip { clip, transition })
        .map_err(js_error)
}

/// Result of [`blend_clips`]: the joined clip and where its transition was placed.
#[wasm_bindgen(js_name = BlendedClip)]
pub struct WasmBlendedClip {
    clip: model::Clip,
    transition: crate::blend::Transition,
}

#[wasm_bindgen(js_class = BlendedClip)]
impl WasmBlendedClip {
    /// The joined clip, a copy each call (free it; the `BlendedClip` keeps its own).
    pub fn clip(&self) -> WasmClip {
        WasmClip { clip: self.clip.clone() }
    }

    /// The transition as JSON (`from_frame`, `to_frame`, `distance`, `frames`; the CLI prints
    /// the same): A's frames before `from_frame`, `frames` blended frames, then B from
    /// `to_frame + frames`.
    pub fn transition(&self) -> Result<String, JsError> {
        to_json("transition", &self.transition).map_err(js_error)
    }
}
