//! JavaScript bindings (wasm-bindgen, `--target web`), one file per thing bound:
//! [`clip`] (parse, inspect, slice, bone data), [`codec`] (list, encode, decode, evaluate,
//! measure, truncate), [`stream`] (segment-by-segment decoding, crowd rates), [`database`]
//! (the primitive database) and [`blend`] (temporal blending).
//!
//! Contract for every binding: a fallible call returns a JS `Error` carrying the crate's
//! message ([`js_error`]); a JSON answer is the serde form of a crate struct, the same one the
//! CLI's `--json` prints, and its TypeScript type is generated from that struct
//! (`web/src/codec/boundary-types.ts`), never written by hand. The crate does not panic on bad
//! input; should a bug panic anyway, the hook installed at start-up keeps the message
//! (`lastPanicMessage()`) and logs it, so the page can say what happened instead of showing a
//! bare `unreachable` trap.

mod blend;
mod clip;
mod codec;
mod database;
mod stream;

use crate::codec::Resources;
use crate::error::Error;
use std::sync::Mutex;
use wasm_bindgen::prelude::*;

static LAST_PANIC: Mutex<String> = Mutex::new(String::new());

thread_local! {
    /// Resources every encode, decode and evaluation uses: set once by
    /// `loadPrimitiveDatabase` (the thesis's client-side database), then shared.
    static RESOURCES: std::cell::RefCell<Resources> = std::cell::RefCell::new(Resources::default());
}

fn shared_resources() -> Resources {
    RESOURCES.with(|r| r.borrow().clone())
}

#[wasm_bindgen]
extern "C" {
    #[wasm_bindgen(js_namespace = console, js_name = error)]
    fn console_error(message: &str);
}

#[wasm_bindgen(start)]
pub fn start() {
    std::panic::set_hook(Box::new(|info| {
        let message = format!("mocap-codec internal error: {info}");
        console_error(&message);
        if let Ok(mut last) = LAST_PANIC.lock() {
            *last = message;
        }
    }));
}

/// The message of the last Rust panic, empty if none happened.
#[wasm_bindgen(js_name = lastPanicMessage)]
pub fn last_panic_message() -> String {
    LAST_PANIC.lock().map(|m| m.clone()).unwrap_or_default()
}

fn js_error(error: Error) -> JsError {
    JsError::new(&error.to_string())
}
