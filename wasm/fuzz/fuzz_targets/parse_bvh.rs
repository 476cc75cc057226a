//! Any text given to the BVH parser yields a clip or an error, never a panic; a parsed clip
//! must also survive the BVH writer.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::parse::{parse_bvh, write_bvh};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(clip) = parse_bvh("fuzz.bvh", text, 1.0) {
        let _ = write_bvh(&clip);
    }
});
