//! Spent-bit allocation of `spiht` streams on real shared clips ([`spent_bits`]): the channels
//! account for the payload, the container for the rest, the bits follow the perceptual scores,
//! and a truncated (embedded) stream never gives a channel more bits than the whole stream.

use crate::common;

use mocap_codec::bitstream::container::size_report;
use mocap_codec::codec::spiht::budget::RateTarget;
use mocap_codec::codec::spiht::spent::{spent_bits, BitAllocation};
use mocap_codec::codec::spiht::truncate::truncate_stream;
use mocap_codec::codec::{codec_by_name, stream, Resources};
use mocap_codec::model::Clip;
use mocap_codec::Error;

fn encode(clip: &Clip, pairs: &[(&str, &str)]) -> Vec<u8> {
    let given: Vec<(String, String)> =
        pairs.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
    let params = codec_by_name("spiht").and_then(|c| c.params(&given)).expect("valid parameters");
    stream::encode_clip(clip, "spiht", &params, &Resources::default())
        .unwrap_or_else(|e| panic!("{}: {e}", clip.name))
}

fn joint_bits(allocation: &BitAllocation, name: &str) -> u64 {
    let joint = allocation.joints.iter().find(|j| j.name == name);
    joint.map(|j| j.bits).unwrap_or_else(|| panic!("no joint {name}"))
}

/// Share of the channel bits that goes to joints of `part`.
fn part_share(allocation: &BitAllocation, part: &str) -> f64 {
    let total: u64 = allocation.joints.iter().map(|j| j.bits).sum();
    let of_part: u64 = allocation.joints.iter().filter(|j| j.part == part).map(|j| j.bits).sum();
    of_part as f64 / total as f64
}

const CLIPS: [&str; 2] = ["asf-amc/01/01_04.amc", "asf-amc/02/02_01.amc"];

#[test]
fn channels_side_and_unused_bits_account_for_the_payload() {
    for path in CLIPS {
        let clip = common::load_shared_clip(path);
        for pairs in [
            vec![("cr", "40")],
            vec![("cr", "200")],
            vec![("kbps", "8"), ("allocation", "proportional")],
        ] {
            let bytes = encode(&clip, &pairs);
            let a = spent_bits(&bytes).unwrap_or_else(|e| panic!("{path} {pairs:?}: {e}"));
            let sizes = size_report(&bytes).expect("size report");
            let channel_bits: u64 = a.channels.iter().map(|c| c.bits).sum();
            assert_eq!(a.payload_bytes, sizes.segments, "{path} {pairs:?}");
            assert_eq!(a.stream_bytes - a.payload_bytes, sizes.skeleton + sizes.header_and_index);
            assert_eq!(channel_bits + a.side_bits + a.unused_bits, a.payload_bytes as u64 * 8);
            assert_eq!(a.joints.iter().map(|j| j.bits).sum::<u64>(), channel_bits);
            assert_eq!(a.channels.len(), clip.skeleton.channel_count());
            // At cr = 40 the channels get nearly everything: side information is a few per
            // cent (it is about constant per segment, so it weighs more at cr = 200).
            if pairs == [("cr", "40")] {
                assert!(a.side_bits * 10 < channel_bits, "{path}: side {}", a.side_bits);
            }
            if pairs[0] != ("kbps", "8") {
                // A weighted payload is one SPIHT stream read to its end (a budget-cut stream
                // has no byte-rounding left over either).
                assert!(a.unused_bits < 8 * a.segments as u64, "{path}: unused {}", a.unused_bits);
            }
        }
    }
}

#[test]
fn bits_follow_the_perceptual_scores() {
    for path in CLIPS {
        let clip = common::load_shared_clip(path);
        let default = spent_bits(&encode(&clip, &[("cr", "40")])).expect("spent bits");
        // Legs score 1, arms 0.5, and a femur moves more of the body than a wrist.
        for side in ["l", "r"] {
            let femur = joint_bits(&default, &format!("{side}femur"));
            for arm in ["humerus", "wrist", "hand"] {
                let other = joint_bits(&default, &format!("{side}{arm}"));
                assert!(femur > other, "{path}: {side}femur {femur} ≤ {side}{arm} {other}");
            }
        }
        // Scoring the arms like the legs moves bits from the legs to the arms at equal rate.
        let arms = spent_bits(&encode(&clip, &[("cr", "40"), ("arms", "1")])).expect("spent");
        let (before, after) = (part_share(&default, "arms"), part_share(&arms, "arms"));
        assert!(after > before * 1.1, "{path}: arm share {before:.3} → {after:.3}");
        assert!(part_share(&arms, "legs") < part_share(&default, "legs"), "{path}: legs");
    }
}

#[test]
fn a_truncated_stream_never_gives_a_channel_more_bits() {
    let clip = common::load_shared_clip(CLIPS[0]);
    let whole = encode(&clip, &[("cr", "6")]);
    let all = spent_bits(&whole).expect("spent bits");
    let mut last: Option<BitAllocation> = None;
    for kbps in [16.0, 8.0, 2.0] {
        let cut = spent_bits(&truncate_stream(&whole, RateTarget::Kbps(kbps)).expect("truncate"))
            .expect("spent bits of the cut stream");
        let upper = last.as_ref().unwrap_or(&all);
        // Every cut segment is a prefix of the longer one, so no channel gains bits.
        for (c, u) in cut.channels.iter().zip(&upper.channels) {
            assert!(c.bits <= u.bits, "{kbps} kbit/s: {} {} > {}", c.name, c.bits, u.bits);
        }
        assert!(cut.payload_bytes < upper.payload_bytes);
        last = Some(cut);
    }
}

#[test]
fn other_streams_and_damage_give_typed_errors() {
    let clip = common::load_shared_clip(CLIPS[1]);
    let wavelet = {
        let params = codec_by_name("wavelet").and_then(|c| c.params(&[])).expect("params");
        stream::encode_clip(&clip, "wavelet", &params, &Resources::default()).expect("encode")
    };
    assert!(matches!(spent_bits(&wavelet), Err(Error::Unsupported { .. })));
    let bytes = encode(&clip, &[("cr", "40")]);
    for cut in [0, 10, bytes.len() / 2, bytes.len() - 1] {
        assert!(spent_bits(&bytes[..cut]).is_err(), "cut at {cut} read as a stream");
    }
    let mut flipped = bytes.clone();
    flipped[bytes.len() - 3] ^= 0x10;
    assert!(spent_bits(&flipped).is_err(), "a flipped payload byte passed the CRC");
}
