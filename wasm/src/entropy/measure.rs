//! The coder measurement recorded in the module docs: real CMU channels, 256-frame windows,
//! D4 and CDF 9/7, top 5 % of each channel's coefficients, 9-bit quantisation; total bytes per
//! coder. The `constriction` candidate it was compared with lost and was removed (numbers in
//! the module docs of [`crate::entropy`]). Run: `cargo test --release --lib entropy::measure -- --ignored --nocapture`.

use super::{decode_coefficients, encode_coefficients};
use crate::parse::{parse_amc, parse_asf};
use crate::transform::unwrap::{unwrap, DEGREES};
use crate::transform::{forward, Cdf97, Wavelet, D4};
use std::time::{Duration, Instant};

const CLIPS: [&str; 3] = ["02/02_01", "61/61_06", "17/17_10"];
const WINDOW: usize = 256;
const KEEP: usize = 13; // ≈ 5 % of 256
const QUANT_MAX: f64 = 255.0; // 9 bits with sign

/// Channel-major samples of one CMU clip (`subject/clip`), read with the crate's parsers.
fn read_clip(clip: &str) -> Vec<Vec<f64>> {
    let root = "/work/shared/mocap/asf-amc";
    let subject = clip.split('/').next().unwrap_or_default();
    let read =
        |path: String| std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let skeleton = parse_asf("asf", &read(format!("{root}/{subject}/{subject}.asf"))).unwrap();
    let motion = parse_amc("amc", &read(format!("{root}/{clip}.amc")), &skeleton, 120.0).unwrap();
    (0..motion.channels).map(|c| motion.channel(c)).collect()
}

/// Quantised coefficients of every (window, channel): root translations as they are, angles
/// unwrapped first.
fn quantised(wavelet: &dyn Wavelet) -> Vec<Vec<i32>> {
    let mut blocks = Vec::new();
    for clip in CLIPS {
        let mut channels = read_clip(clip);
        for channel in channels.iter_mut().skip(3) {
            unwrap(channel, DEGREES).unwrap();
        }
        let frames = channels.first().map_or(0, Vec::len);
        for start in (0..frames / WINDOW).map(|w| w * WINDOW) {
            for channel in &channels {
                let mut x = channel[start..start + WINDOW].to_vec();
                forward(wavelet, &mut x, 5);
                let mut order: Vec<usize> = (0..WINDOW).collect();
                order.sort_by(|&a, &b| x[b].abs().total_cmp(&x[a].abs()));
                let peak = x[order[0]].abs().max(1e-12);
                let mut q = vec![0i32; WINDOW];
                for &i in &order[..KEEP] {
                    q[i] = (x[i] / peak * QUANT_MAX).round() as i32;
                }
                blocks.push(q);
            }
        }
    }
    blocks
}

/// Ideal code length (bytes) of an adaptive order-0 model over the 511 9-bit values with
/// Krichevsky–Trofimov counts, restarted per call like the real coders.
fn order0_bytes(values: &[i32]) -> f64 {
    let mut counts = std::collections::HashMap::new();
    let mut bits = 0.0;
    for (seen, &v) in values.iter().enumerate() {
        let c = counts.entry(v).or_insert(0.0);
        bits -= ((*c + 0.5) / (seen as f64 + 0.5 * 511.0)).log2();
        *c += 1.0;
    }
    bits / 8.0
}

#[test]
#[ignore = "reads /work/shared/mocap; run explicitly, see module docs"]
fn coder_comparison_on_real_clips() {
    println!("| transform | call unit | calls | nonzeros | binary | order-0 ideal |");
    println!("|---|---|---|---|---|---|");
    for (name, wavelet) in [("D4", &D4 as &dyn Wavelet), ("CDF 9/7", &Cdf97)] {
        let blocks = quantised(wavelet);
        let windows: Vec<Vec<i32>> = blocks.chunks(62).map(|c| c.concat()).collect();
        for (unit, calls) in
            [("channel window (256)", &blocks), ("all channels of a window", &windows)]
        {
            let (mut binary, mut order0) = (0usize, 0.0);
            let (mut encode_time, mut decode_time) = (Duration::ZERO, Duration::ZERO);
            for values in calls.iter() {
                let start = Instant::now();
                let bytes = encode_coefficients(values);
                encode_time += start.elapsed();
                let start = Instant::now();
                assert_eq!(decode_coefficients(&bytes, values.len()).unwrap(), *values);
                decode_time += start.elapsed();
                binary += bytes.len();
                order0 += order0_bytes(values);
            }
            let values: usize = calls.iter().map(Vec::len).sum();
            let per_value = |t: Duration| t.as_nanos() as f64 / values as f64;
            println!(
                "{name}, {unit}: encode {:.1} ns/value, decode {:.1} ns/value",
                per_value(encode_time),
                per_value(decode_time)
            );
            let nonzeros: usize = calls.iter().map(|v| v.iter().filter(|&&x| x != 0).count()).sum();
            println!("| {name} | {unit} | {} | {nonzeros} | {binary} | {order0:.0} |", calls.len());
            assert!(
                (binary as f64) < 0.8 * order0,
                "{name} {unit}: binary {binary} vs order-0 {order0:.0}"
            );
        }
    }
}
