//! Packets of a `spiht` stream cut to fit a link (the playground's streaming view): one
//! segment cut by `truncate_stream_segment` equals the same segment of a `truncate_stream`
//! cut, `decode_cut_segment` decodes it, more bytes never raise the error, and damaged or
//! cut packets give samples or typed errors, never a panic.

use crate::common;

use mocap_codec::bitstream::container::read_container;
use mocap_codec::codec::spiht::budget::RateTarget;
use mocap_codec::codec::spiht::truncate::{truncate_stream, truncate_stream_segment};
use mocap_codec::codec::{codec_by_name, stream, Resources};
use mocap_codec::eval::compare;
use mocap_codec::model::{Clip, Motion};
use mocap_codec::Error;

fn encode(clip: &Clip, allocation: &str) -> Vec<u8> {
    let given = [("window", "64"), ("kbps", "16"), ("allocation", allocation)]
        .map(|(k, v)| (k.to_string(), v.to_string()));
    let params = codec_by_name("spiht").and_then(|c| c.params(&given)).expect("parameters");
    stream::encode_clip(clip, "spiht", &params, &Resources::default()).expect("encode")
}

/// Every segment of `bytes` cut to `fraction` of its length, decoded and joined into a clip.
fn decode_cut(clip: &Clip, bytes: &[u8], fraction: f64) -> Clip {
    let mut decoder = stream::StreamDecoder::new(bytes, &Resources::default()).expect("index");
    let mut samples = Vec::new();
    for (i, entry) in decoder.segments().to_vec().iter().enumerate() {
        let budget = (entry.length as f64 * fraction).round() as usize;
        let packet = truncate_stream_segment(bytes, i, budget).expect("cut");
        assert!(packet.len() <= budget.max(1), "segment {i}: {} > {budget}", packet.len());
        samples.extend(decoder.decode_cut_segment(i, &packet).expect("decode cut"));
    }
    let motion = Motion::new(clip.motion.frame_rate, clip.motion.channels, samples).unwrap();
    Clip::new("cut", clip.skeleton.clone(), motion).unwrap()
}

#[test]
fn a_cut_packet_is_the_segment_truncate_stream_makes() {
    let clip = common::load_shared_clip("asf-amc/02/02_01.amc");
    for allocation in ["weighted", "proportional"] {
        let source = encode(&clip, allocation);
        let cut =
            read_container(&truncate_stream(&source, RateTarget::Kbps(4.0)).unwrap()).unwrap();
        assert!(cut.segments.len() >= 4, "{allocation}: {} segments", cut.segments.len());
        for (i, segment) in cut.segments.iter().enumerate() {
            let packet = truncate_stream_segment(&source, i, segment.payload.len()).unwrap();
            assert_eq!(packet, segment.payload, "{allocation} segment {i}");
        }
    }
}

#[test]
fn more_bytes_per_packet_never_raise_the_error() {
    let clip = common::load_shared_clip("asf-amc/02/02_01.amc");
    for allocation in ["weighted", "proportional"] {
        let source = encode(&clip, allocation);
        let whole = stream::decode_stream("whole", &source, &Resources::default()).unwrap();
        // The whole packet through the cut path decodes exactly like the checked path.
        assert_eq!(decode_cut(&clip, &source, 1.0).motion.data, whole.motion.data);
        let mut last = f64::INFINITY;
        for fraction in [0.1, 0.25, 0.5, 1.0] {
            let error = compare(&clip, &decode_cut(&clip, &source, fraction)).unwrap();
            assert!(
                error.pos_err_mean_cm <= last,
                "{allocation} at {fraction}: {:.3} cm above {last:.3} cm",
                error.pos_err_mean_cm
            );
            last = error.pos_err_mean_cm;
        }
        let full = compare(&clip, &whole).unwrap().pos_err_mean_cm;
        let tenth = compare(&clip, &decode_cut(&clip, &source, 0.1)).unwrap().pos_err_mean_cm;
        assert!(tenth > 2.0 * full, "{allocation}: a tenth {tenth:.3} cm vs whole {full:.3} cm");
    }
}

#[test]
fn damaged_packets_decode_or_give_typed_errors() {
    let clip = common::load_shared_clip("asf-amc/02/02_02.amc");
    let source = encode(&clip, "weighted");
    let mut decoder = stream::StreamDecoder::new(&source, &Resources::default()).unwrap();
    let entries = decoder.segments().to_vec();
    let channels = clip.motion.channels;
    for (i, entry) in entries.iter().enumerate() {
        let payload = &source[entry.offset..entry.offset + entry.length];
        // Every prefix, and every prefix with a flipped bit, decodes to a full segment.
        for cut in (0..=payload.len()).step_by((payload.len() / 37).max(1)) {
            let mut packet = payload[..cut].to_vec();
            let samples = decoder.decode_cut_segment(i, &packet).expect("prefix decodes");
            assert_eq!(samples.len(), entry.frame_count as usize * channels);
            if let Some(byte) = packet.get_mut(cut / 2) {
                *byte ^= 0x24;
                let samples = decoder.decode_cut_segment(i, &packet).expect("damaged decodes");
                assert!(samples.iter().all(|v| v.is_finite()), "segment {i} cut {cut}");
            }
        }
        let longer = [payload, &[0u8]].concat();
        assert!(matches!(
            decoder.decode_cut_segment(i, &longer),
            Err(Error::InvalidParameter { .. })
        ));
    }
    assert!(matches!(
        decoder.decode_cut_segment(entries.len(), &[]),
        Err(Error::InvalidParameter { .. })
    ));
    assert!(matches!(
        truncate_stream_segment(&source, entries.len(), 10),
        Err(Error::InvalidParameter { .. })
    ));
    for cut in (0..source.len()).step_by((source.len() / 97).max(1)) {
        let _ = truncate_stream_segment(&source[..cut], 0, 10);
    }
    let wavelet = common::encode_with_defaults(&clip, "wavelet");
    assert!(matches!(truncate_stream_segment(&wavelet, 0, 10), Err(Error::Unsupported { .. })));
}
