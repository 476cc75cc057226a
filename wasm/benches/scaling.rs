//! Cost against clip length: encode and decode time and peak heap per codec for clips of 1 k
//! to 100 k frames, made in memory by looping the three salsa takes of subject 61 (one
//! skeleton, 60 fps), so that per-frame cost can be seen to stay flat.
//!
//! Peak heap comes from a counting global allocator (current and peak live bytes), reset
//! before each encode and decode; it includes what the call returns (the stream or the
//! decoded clip). Each length is timed as the fastest of a few runs. A codec stops
//! growing when the next length, projected linearly from this one, would cost more than
//! `SCALING_BUDGET_S` seconds (default 120: up to about 1.2 ms/frame to encode and decode
//! reaches 100 k frames), so a slow codec cannot blow the bench's time budget while a codec
//! that is merely slow per frame still reaches 100 k frames; the report says where it stopped.
//!
//! Run: `cargo bench --bench scaling -- --out FILE` (JSON). `npm run bench` drives it.

use mocap_codec::codec::{codec_by_name, registry, stream};
use mocap_codec::model::{Clip, Motion};
use std::alloc::{GlobalAlloc, Layout, System};
use std::hint::black_box;
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

mod support;

const SOURCES: [&str; 3] = ["asf-amc/61/61_04.amc", "asf-amc/61/61_06.amc", "asf-amc/61/61_09.amc"];
const SOURCE_FPS: f64 = 60.0;
const LENGTHS: [usize; 5] = [1_000, 3_000, 10_000, 30_000, 100_000];
/// Repeat short runs until this much time is spent (at most `MAX_RUNS`), keep the fastest.
const MIN_TIMED_S: f64 = 0.3;
const MAX_RUNS: usize = 5;

struct CountingAllocator;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for CountingAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let pointer = unsafe { System.alloc(layout) };
        if !pointer.is_null() {
            let live = LIVE.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(live, Ordering::Relaxed);
        }
        pointer
    }

    unsafe fn dealloc(&self, pointer: *mut u8, layout: Layout) {
        unsafe { System.dealloc(pointer, layout) };
        LIVE.fetch_sub(layout.size(), Ordering::Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

/// Runs `work`, returning its result, the fastest wall time in seconds and the peak heap it
/// added above what was live before it started.
fn measure<T>(mut work: impl FnMut() -> T) -> (T, f64, usize) {
    let mut best = f64::INFINITY;
    let mut peak_added = 0;
    let mut spent = 0.0;
    let mut runs = 0;
    loop {
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let start = Instant::now();
        let result = black_box(work());
        let seconds = start.elapsed().as_secs_f64();
        peak_added = peak_added.max(PEAK.load(Ordering::Relaxed) - before);
        best = best.min(seconds);
        spent += seconds;
        runs += 1;
        if spent >= MIN_TIMED_S || runs >= MAX_RUNS {
            return (result, best, peak_added);
        }
        drop(result);
    }
}

/// A clip of `frames` frames: the source samples looped.
fn looped(source: &Clip, frames: usize) -> Clip {
    let channels = source.motion.channels;
    let samples = source.motion.data.iter().copied().cycle().take(frames * channels).collect();
    let motion = Motion::new(source.motion.frame_rate, channels, samples).expect("looped motion");
    Clip::new(format!("salsa-{frames}"), source.skeleton.clone(), motion).expect("looped clip")
}

fn main() {
    let out = std::env::args()
        .skip_while(|a| a != "--out")
        .nth(1)
        .map(PathBuf::from)
        .expect("usage: scaling --out FILE");
    let budget_s: f64 =
        std::env::var("SCALING_BUDGET_S").ok().and_then(|v| v.parse().ok()).unwrap_or(120.0);
    let clips: Vec<Clip> = SOURCES.iter().map(|s| support::load(s, SOURCE_FPS)).collect();
    let mut source = clips[0].clone();
    for clip in &clips[1..] {
        source.motion.data.extend_from_slice(&clip.motion.data);
    }
    let resources = support::resources();
    let mut rows = Vec::new();
    let mut notes = Vec::new();
    for codec in registry() {
        let name = codec.info().name;
        let params = codec_by_name(name).and_then(|c| c.params(&[])).expect("default params");
        for (index, frames) in LENGTHS.into_iter().enumerate() {
            let clip = looped(&source, frames);
            let (encoded, encode_s, encode_peak) =
                measure(|| stream::encode_clip(&clip, name, &params, &resources));
            let bytes = match encoded {
                Ok(bytes) => bytes,
                Err(error) => {
                    notes.push(format!("{name}: encode failed at {frames} frames: {error}"));
                    break;
                }
            };
            let (decoded, decode_s, decode_peak) =
                measure(|| stream::decode_stream("scaling", &bytes, &resources));
            if let Err(error) = decoded {
                notes.push(format!("{name}: decode failed at {frames} frames: {error}"));
                break;
            }
            let per_frame = |s: f64| s * 1e6 / frames as f64;
            rows.push(serde_json::json!({
                "codec": name, "frames": frames, "fps": SOURCE_FPS,
                "raw_bytes": clip.motion.data.len() * 4, "stream_bytes": bytes.len(),
                "encode_us_per_frame": per_frame(encode_s), "decode_us_per_frame": per_frame(decode_s),
                "encode_peak_heap_bytes": encode_peak, "decode_peak_heap_bytes": decode_peak,
            }));
            eprintln!(
                "scaling {name} {frames:>6} frames: encode {:.2} µs/f, decode {:.2} µs/f, peak {:.1}/{:.1} MB",
                per_frame(encode_s),
                per_frame(decode_s),
                encode_peak as f64 / 1e6,
                decode_peak as f64 / 1e6
            );
            let Some(&next) = LENGTHS.get(index + 1) else { continue };
            let projected = (encode_s + decode_s) * next as f64 / frames as f64;
            if projected > budget_s {
                notes.push(format!(
                    "{name}: stopped after {frames} frames ({next} frames projected at {projected:.0} s > {budget_s} s budget per length)"
                ));
                break;
            }
        }
    }
    let report = serde_json::json!({
        "source": SOURCES, "lengths": LENGTHS, "rows": rows, "notes": notes,
    });
    std::fs::write(&out, report.to_string())
        .unwrap_or_else(|e| panic!("writing {}: {e}", out.display()));
}
