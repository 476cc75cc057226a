//! Damaged `primitives` streams: a valid stream (encoded once with a small database) with the
//! fuzzer's bytes overwriting a stretch of it, checksums repaired so the codec's own parser is
//! reached. Decoding must give a clip or a typed error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use mocap_codec::codec::primitives::{BuildSettings, Database};
use mocap_codec::codec::{codec_by_name, stream, Resources};
use mocap_codec::model::{
    AngleUnit, Axis, ChannelKind, Clip, EulerOrder, Joint, Motion, Quat, Skeleton, SourceFormat,
};
use std::sync::{Arc, OnceLock};

fn fixture() -> &'static (Vec<u8>, Resources) {
    static FIXTURE: OnceLock<(Vec<u8>, Resources)> = OnceLock::new();
    FIXTURE.get_or_init(|| {
        let joint = |name: &str,
                     parent: Option<usize>,
                     channels: Vec<ChannelKind>,
                     order: Vec<Axis>| Joint {
            name: name.into(),
            parent,
            offset: [0.0, -1.0, 0.0],
            axis: Quat::IDENTITY,
            channels,
            rotation_order: EulerOrder::new(order),
            is_end_site: false,
        };
        use Axis::*;
        use ChannelKind::*;
        let skeleton = Skeleton {
            name: "fuzz".into(),
            joints: vec![
                joint(
                    "root",
                    None,
                    vec![
                        Translation(X),
                        Translation(Y),
                        Translation(Z),
                        Rotation(Z),
                        Rotation(Y),
                        Rotation(X),
                    ],
                    vec![X, Y, Z],
                ),
                joint("knee", Some(0), vec![Rotation(X)], vec![X]),
                joint("foot", Some(1), vec![Rotation(X), Rotation(Z)], vec![X, Z]),
            ],
            unit_cm: 1.0,
            angle_unit: AngleUnit::Degrees,
            source: SourceFormat::Bvh,
        };
        let frames = 90;
        let data: Vec<f32> = (0..frames)
            .flat_map(|f| {
                let t = f as f32 / 10.0;
                [
                    t,
                    1.0,
                    0.5 * t,
                    30.0 * t.sin(),
                    10.0 * t.cos(),
                    5.0,
                    40.0 * (t * 0.7).sin(),
                    20.0 * t.cos(),
                    7.0 * t.sin(),
                ]
            })
            .collect();
        let clip = Clip::new("fuzz", skeleton, Motion::new(120.0, 9, data).unwrap()).unwrap();
        let database =
            Database::build(std::slice::from_ref(&clip), &BuildSettings::default()).unwrap();
        let resources = Resources { primitive_database: Some(Arc::new(database)) };
        let params = codec_by_name("primitives").unwrap().params(&[]).unwrap();
        let bytes = stream::encode_clip(&clip, "primitives", &params, &resources).unwrap();
        (bytes, resources)
    })
}

fuzz_target!(|data: &[u8]| {
    let (stream_bytes, resources) = fixture();
    let Some((&at, patch)) = data.split_first() else { return };
    // Overwrite inside the container, then decode through the container reader, which checks
    // CRCs: re-encoding the damaged parts is what `container_decode` covers; here the codec
    // layer gets the damaged payload directly.
    let index = match mocap_codec::bitstream::container::read_index(stream_bytes) {
        Ok(index) => index,
        Err(_) => return,
    };
    let header = &index.header;
    let skeleton = mocap_codec::codec::skeleton_block::read_skeleton(&index.skeleton).unwrap();
    let mut params = header.params.clone();
    let mut header = header.clone();
    if at % 4 == 0 && !params.is_empty() {
        let start = (at as usize / 4) % params.len();
        for (p, &b) in params[start..].iter_mut().zip(patch) {
            *p = b;
        }
    }
    header.params = params;
    let Ok(mut decoder) =
        codec_by_name("primitives").unwrap().decoder(&skeleton, &header, resources)
    else {
        return;
    };
    for entry in &index.segments {
        let mut payload =
            mocap_codec::bitstream::container::read_segment(stream_bytes, entry).unwrap().to_vec();
        if !payload.is_empty() {
            let start = at as usize % payload.len();
            for (p, &b) in payload[start..].iter_mut().zip(patch) {
                *p = b;
            }
        }
        let frames =
            (entry.frame_count as usize).wrapping_add(patch.first().map_or(0, |&b| b as usize % 3));
        let _ = decoder.decode_segment(
            entry.first_frame as usize,
            frames.saturating_sub(1).max(1),
            &payload,
        );
    }
});
