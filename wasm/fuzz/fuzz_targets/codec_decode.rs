//! Every registered codec's decoder on arbitrary segment payloads and parameter blobs.
//!
//! Random bytes almost never pass the container's CRCs, so this target wraps the fuzzer's
//! bytes in a *valid* container (small real skeleton, CRCs computed) and so reaches the codec
//! decoders themselves: they must return Ok or a typed error, never panic or hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::bitstream::{write_container, Container, Segment, StreamHeader};
use mocap_codec::codec::{registry, skeleton_block::write_skeleton, stream, Resources};
use mocap_codec::parse::parse_bvh;
use std::sync::OnceLock;

const SKELETON: &str = "HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT Knee\n {\n  OFFSET 0 -40 0\n  CHANNELS 3 Zrotation Xrotation Yrotation\n  End Site\n  {\n   OFFSET 0 -40 0\n  }\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.008333\n0 90 0 0 0 0 10 20 30\n";

fn skeleton_block() -> &'static [u8] {
    static BLOCK: OnceLock<Vec<u8>> = OnceLock::new();
    BLOCK.get_or_init(|| {
        let clip = parse_bvh("fuzz.bvh", SKELETON, 1.0).expect("fixed skeleton parses");
        write_skeleton(&clip.skeleton).expect("fixed skeleton serialises")
    })
}

fuzz_target!(|data: &[u8]| {
    let [selector, frames, params_len, rest @ ..] = data else { return };
    let codecs = registry();
    let codec = codecs[*selector as usize % codecs.len()].info().name;
    let (params, payload) = rest.split_at((*params_len as usize).min(rest.len()));
    let frame_count = u32::from(*frames) + 1;
    let container = Container {
        header: StreamHeader {
            codec: codec.to_string(),
            params: params.to_vec(),
            frame_rate: 120.0,
            frame_count,
            channel_count: 9,
        },
        skeleton: skeleton_block().to_vec(),
        segments: vec![Segment { first_frame: 0, frame_count, payload: payload.to_vec() }],
    };
    let _ = stream::decode_stream("fuzz", &write_container(&container), &Resources::default());
});
