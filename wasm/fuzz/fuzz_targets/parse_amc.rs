//! Any text given to the AMC parser (against a fixed CMU-shaped skeleton) yields a motion or
//! an error, never a panic; a parsed motion must also survive the AMC writer.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::model::Clip;
use mocap_codec::parse::{parse_amc, parse_asf, write_amc};
use std::sync::OnceLock;

/// A small skeleton using every dof kind the AMC parser maps.
const ASF: &str = ":units\n length 0.45\n angle deg\n:root\n order TX TY TZ RX RY RZ\n axis XYZ\n\
    position 0 0 0\n orientation 0 0 0\n:bonedata\n begin\n id 1\n name femur\n direction 0 -1 0\n\
    length 7\n axis 0 0 20 XYZ\n dof rx ry rz\n end\n begin\n id 2\n name tibia\n direction 0 -1 0\n\
    length 7\n axis 0 0 0 XYZ\n dof rz tx\n end\n:hierarchy\n begin\n root femur\n femur tibia\n end\n";

fuzz_target!(|data: &[u8]| {
    static SKELETON: OnceLock<mocap_codec::model::Skeleton> = OnceLock::new();
    let skeleton =
        SKELETON.get_or_init(|| parse_asf("fuzz.asf", ASF).expect("fixed skeleton parses"));
    let Ok(text) = std::str::from_utf8(data) else { return };
    if let Ok(motion) = parse_amc("fuzz.amc", text, skeleton, 120.0) {
        if let Ok(clip) = Clip::new("fuzz", skeleton.clone(), motion) {
            let _ = write_amc(&clip);
        }
    }
});
