//! Encode and decode speed of every codec on real CMU clips, beside a reference measured in
//! the same run (copying the raw f32 samples), so ratios survive noisy machines.
//!
//! Run: `cargo bench --bench codecs` (data from MOCAP_DATA_DIR, default ../shared/mocap).
//! Throughput is in frames, so criterion prints frames/s; µs/frame = 1e6 / that.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use mocap_codec::codec::{codec_by_name, registry, stream, Resources};
use mocap_codec::model::Clip;
use mocap_codec::parse::{load_clip, LoadOptions};
use std::hint::black_box;
use std::path::PathBuf;

/// Clips benchmarked: a short walk (120 fps) and a long salsa (60 fps).
const CLIPS: [(&str, f64); 2] = [("asf-amc/02/02_01.amc", 120.0), ("asf-amc/61/61_06.amc", 60.0)];

fn data_dir() -> PathBuf {
    std::env::var_os("MOCAP_DATA_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/mocap"))
}

fn load(relative: &str, fps: f64) -> Clip {
    let path = data_dir().join(relative);
    load_clip(&path, &LoadOptions { asf: None, fps: Some(fps), unit_cm: None })
        .unwrap_or_else(|e| panic!("benchmark clip {}: {e} (set MOCAP_DATA_DIR)", path.display()))
}

fn codecs(c: &mut Criterion) {
    for (relative, fps) in CLIPS {
        let clip = load(relative, fps);
        let mut group = c.benchmark_group(clip.name.clone());
        group.throughput(Throughput::Elements(clip.motion.frame_count() as u64));
        group.sample_size(20);
        group.bench_function("reference/copy-raw-f32", |b| {
            b.iter(|| black_box(clip.motion.data.clone()))
        });
        for codec in registry() {
            let name = codec.info().name;
            let params = codec_by_name(name)
                .and_then(|c| c.params(&[]))
                .expect("default parameters are valid");
            let resources = Resources::default();
            let bytes = stream::encode_clip(&clip, name, &params, &resources).expect("encode");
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

criterion_group!(benches, codecs);
criterion_main!(benches);
