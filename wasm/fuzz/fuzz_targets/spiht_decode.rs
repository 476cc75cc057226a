//! Arbitrary bytes into the `spiht` segment decoder (the container's CRCs would stop random
//! bytes before it, so the payload is fed straight in), the parameter-blob reader and the
//! truncator: typed errors or samples, never a panic, and always the right sample count.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::bitstream::container::StreamHeader;
use mocap_codec::codec::spiht::budget::RateTarget;
use mocap_codec::codec::spiht::truncate::truncate_stream;
use mocap_codec::codec::{codec_by_name, Resources};
use mocap_codec::parse::parse_bvh;

const BVH: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT LeftUpLeg\n  {\n    OFFSET 1 -1 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 -4 0\n    }\n  }\n  JOINT Spine\n  {\n    OFFSET 0 2 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 2 0\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0 0 0 0\n";

/// A valid blob: layout version 1 (no boost header) or 2 (boosted), window 16, CDF 9/7,
/// weighted/proportional, factor mask, 4 scores.
fn blob(allocation: u8, factors: u8) -> Vec<u8> {
    let version = 1 + (factors >> 7);
    let mut b = vec![version, 16, 0, allocation & 1, factors & 0x1f];
    for score in [1.0f64, 0.5, 0.5, 0.5] {
        b.extend_from_slice(&score.to_le_bytes());
    }
    b
}

fuzz_target!(|data: &[u8]| {
    let Ok(clip) = parse_bvh("fuzz", BVH, 1.0) else { return };
    let Some((&control, rest)) = data.split_first() else { return };
    let Some((&factors, payload)) = rest.split_first() else { return };
    let params = if control & 0x80 != 0 { payload.to_vec() } else { blob(control, factors) };
    let header = StreamHeader {
        codec: "spiht".into(),
        params,
        frame_rate: 100.0,
        frame_count: 1,
        channel_count: 12,
    };
    let Ok(codec) = codec_by_name("spiht") else { return };
    if let Ok(mut decoder) = codec.decoder(&clip.skeleton, &header, &Resources::default()) {
        let frames = 1 + usize::from(control & 0x1f);
        if let Ok(samples) = decoder.decode_segment(0, frames, payload) {
            assert_eq!(samples.len(), frames * 12);
        }
    }
    let _ = truncate_stream(data, RateTarget::Kbps(1.0 + f64::from(control)));
});
