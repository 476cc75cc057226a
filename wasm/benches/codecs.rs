//! Encode and decode speed of every codec on real CMU clips, beside a reference measured in
//! the same run (copying the raw f32 samples), so ratios survive noisy machines.
//!
//! Run: `cargo bench --bench codecs` (data from MOCAP_DATA_DIR, default ../shared/mocap).
//! Throughput is in frames, so criterion prints frames/s; µs/frame = 1e6 / that.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mocap_codec::codec::{codec_by_name, registry, stream};
use std::hint::black_box;
use std::time::Duration;
use support::load;

mod support;

/// Clips benchmarked: a short walk (120 fps) and a long salsa (60 fps).
const CLIPS: [(&str, f64); 2] = [("asf-amc/02/02_01.amc", 120.0), ("asf-amc/61/61_06.amc", 60.0)];

fn codecs(c: &mut Criterion) {
    for (relative, fps) in CLIPS {
        let clip = load(relative, fps);
        let mut group = c.benchmark_group(clip.name.clone());
        group.throughput(Throughput::Elements(clip.motion.frame_count() as u64));
        group.bench_function("reference/copy-raw-f32", |b| {
            b.iter(|| black_box(clip.motion.data.clone()))
        });
        for codec in registry() {
            let name = codec.info().name;
            let params = codec_by_name(name)
                .and_then(|c| c.params(&[]))
                .expect("default parameters are valid");
            let resources = support::resources();
            // A codec that cannot round-trip this clip (e.g. one needing a resource that is not
            // set up) is reported and skipped, so it does not cost every other codec its numbers.
            let round_trip = stream::encode_clip(&clip, name, &params, &resources).and_then(|b| {
                stream::decode_stream("bench", &b, &resources)?;
                Ok(b)
            });
            let bytes = match round_trip {
                Ok(bytes) => bytes,
                Err(error) => {
                    eprintln!("skipping {name} on {}: {error}", clip.name);
                    continue;
                }
            };
            group.bench_with_input(BenchmarkId::new("encode", name), &clip, |b, clip| {
                b.iter(|| {
                    stream::encode_clip(black_box(clip), name, &params, &resources).expect("encode")
                })
            });
            group.bench_with_input(BenchmarkId::new("decode", name), &bytes, |b, bytes| {
                b.iter(|| {
                    stream::decode_stream("bench", black_box(bytes), &resources).expect("decode")
                })
            });
        }
        group.finish();
    }
}

// Short by default so `npm run bench` fits its time budget; criterion's command-line flags
// (`-- --measurement-time 5 --sample-size 50`) override these for careful runs.
criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(1));
    targets = codecs
}
criterion_main!(benches);
