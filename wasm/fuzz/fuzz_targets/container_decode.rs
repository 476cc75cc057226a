//! Arbitrary bytes into the container reader: it must return Ok or a typed error, never panic,
//! and whatever it accepts must re-encode to the same bytes.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::bitstream::{
    read_container, read_index, read_segment, size_report, write_container,
};

fuzz_target!(|data: &[u8]| {
    if let Ok(index) = read_index(data) {
        for entry in &index.segments {
            let _ = read_segment(data, entry);
        }
    }
    let _ = size_report(data);
    if let Ok(container) = read_container(data) {
        assert_eq!(write_container(&container), data);
    }
});
