//! `blend`: join two clips (or a clip to itself, for a loop) through a SLERP transition at
//! their most similar frames (thesis ch. 4).

use super::{load, write_file, InputOptions};
use clap::Args;
use mocap_codec::blend::{blend, BlendOptions};
use mocap_codec::parse::{write_amc, write_asf, write_bvh};
use mocap_codec::{Error, Result};
use std::path::PathBuf;

#[derive(Args)]
pub struct BlendArgs {
    /// The clip played first.
    a: PathBuf,
    /// The clip played after the transition (the same file as A makes a loop).
    b: PathBuf,
    #[command(flatten)]
    input_options: InputOptions,
    /// Output, `.bvh` or `.amc` (an AMC output also gets its ASF beside it).
    #[arg(short, long)]
    output: PathBuf,
    /// Transition length in frames.
    #[arg(long, default_value_t = BlendOptions::default().frames)]
    frames: usize,
    /// Weight the distance map by bone length.
    #[arg(long = "bone-weighted")]
    bone_weighted: bool,
}

pub fn run(args: &BlendArgs) -> Result<()> {
    let a = load(&args.a, &args.input_options)?;
    let b = if args.b == args.a { a.clone() } else { load(&args.b, &args.input_options)? };
    let options = BlendOptions { frames: args.frames, bone_weighted: args.bone_weighted };
    let (clip, transition) = blend(&a, &b, &options)?;
    match args.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("bvh") => write_file(&args.output, write_bvh(&clip)?.as_bytes())?,
        Some("amc") => {
            write_file(&args.output, write_amc(&clip)?.as_bytes())?;
            write_file(&args.output.with_extension("asf"), write_asf(&clip.skeleton)?.as_bytes())?;
        }
        _ => return Err(Error::parameter("output", "must end in .bvh or .amc")),
    }
    eprintln!(
        "{}: A frames 0..{} → {}-frame SLERP → B from frame {} ({} frames; distance {:.3})",
        args.output.display(),
        transition.from_frame,
        transition.frames,
        transition.to_frame,
        clip.motion.frame_count(),
        transition.distance
    );
    Ok(())
}
