//! General-purpose compressors on the raw float32 channels of clips: the baselines a motion
//! codec must beat. Each clip's samples are piped, as little-endian f32, through `gzip -9`,
//! `xz -9` and `zstd -19` (Debian CLI tools; a missing one is reported, not fatal), once in
//! the stored frame-major order and once channel-major (each channel's samples contiguous,
//! which suits these compressors better), so the comparison is against their best.
//!
//! Run: `cargo bench --bench raw_baselines -- --out FILE CLIP…` (one JSON object per clip
//! per compressor per layout, one per line). `npm run bench` drives it.

use mocap_codec::parse::{load_clip, LoadOptions};
use std::io::{Read, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// Compressor name in the report, program, arguments (single-threaded, to stdout).
const COMPRESSORS: [(&str, &str, &[&str]); 3] = [
    ("gzip-9", "gzip", &["-9", "-c", "-n"]),
    ("xz-9", "xz", &["-9", "-c", "-T1"]),
    ("zstd-19", "zstd", &["-19", "-c", "-q", "-T1"]),
];

fn main() {
    let (out, inputs) = parse_args();
    let mut lines = Vec::new();
    for input in &inputs {
        let clip = load_clip(input, &LoadOptions::default())
            .unwrap_or_else(|e| panic!("baseline clip {}: {e}", input.display()));
        let motion = &clip.motion;
        let layouts = [
            ("frame-major", le_bytes(motion.data.iter().copied())),
            ("channel-major", le_bytes(channel_major(&motion.data, motion.channels))),
        ];
        for (compressor, program, args) in COMPRESSORS {
            for (layout, bytes) in &layouts {
                let line = match compressed_size(program, args, bytes) {
                    Ok(size) => serde_json::json!({
                        "clip": clip.name, "compressor": compressor, "layout": layout,
                        "frames": motion.frame_count(), "channels": motion.channels,
                        "raw_bytes": bytes.len(), "compressed_bytes": size,
                    }),
                    Err(message) => serde_json::json!({
                        "clip": clip.name, "compressor": compressor, "layout": layout,
                        "error": message,
                    }),
                };
                lines.push(line.to_string());
            }
        }
    }
    std::fs::write(&out, lines.join("\n") + "\n")
        .unwrap_or_else(|e| panic!("writing {}: {e}", out.display()));
}

/// `--out FILE` and the clip paths; cargo's own `--bench` flag is ignored.
fn parse_args() -> (PathBuf, Vec<PathBuf>) {
    let mut out = None;
    let mut inputs = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        match arg.as_str() {
            "--out" => out = args.next().map(PathBuf::from),
            "--bench" => {}
            _ => inputs.push(PathBuf::from(arg)),
        }
    }
    (out.expect("usage: raw_baselines --out FILE CLIP…"), inputs)
}

fn le_bytes(samples: impl Iterator<Item = f32>) -> Vec<u8> {
    samples.flat_map(f32::to_le_bytes).collect()
}

fn channel_major(data: &[f32], channels: usize) -> impl Iterator<Item = f32> + '_ {
    let frames = data.len() / channels.max(1);
    (0..channels).flat_map(move |c| (0..frames).map(move |f| data[f * channels + c]))
}

/// Bytes `program` writes for `input` on stdin (fed from a thread so neither pipe blocks).
fn compressed_size(program: &str, args: &[&str], input: &[u8]) -> Result<usize, String> {
    let mut child = Command::new(program)
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("`{program}` not available: {e}"))?;
    let mut stdin = child.stdin.take().ok_or("no stdin")?;
    let mut stdout = child.stdout.take().ok_or("no stdout")?;
    let mut output = Vec::new();
    std::thread::scope(|scope| {
        scope.spawn(move || stdin.write_all(input));
        stdout.read_to_end(&mut output)
    })
    .map_err(|e| format!("reading `{program}`: {e}"))?;
    let status = child.wait().map_err(|e| format!("`{program}`: {e}"))?;
    if !status.success() {
        return Err(format!("`{program}` exited with {status}"));
    }
    Ok(output.len())
}
