//! Any text given to the ASF parser yields a skeleton or an error, never a panic; a parsed
//! skeleton must also survive FK planning and the ASF writer.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::model::Kinematics;
use mocap_codec::parse::{parse_asf, write_asf};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(skeleton) = parse_asf("fuzz.asf", text) {
        let _ = Kinematics::new(&skeleton);
        let _ = write_asf(&skeleton);
    }
});
