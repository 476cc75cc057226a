//! `mocap-codec truncate`: cut an embedded (`spiht`) stream to a lower rate without
//! re-encoding, as a server serving several qualities from one encode would.

use clap::Args;
use mocap_codec::codec::spiht::budget::RateTarget;
use mocap_codec::codec::spiht::truncate::truncate_stream;
use mocap_codec::{Error, Result};
use std::path::PathBuf;

#[derive(Args)]
pub struct TruncateArgs {
    /// A `spiht` stream.
    pub input: PathBuf,
    /// Target bitrate in kbit/s of motion.
    #[arg(long, conflicts_with = "cr")]
    pub kbps: Option<f64>,
    /// Target compression ratio (raw f32 size / stream without skeleton).
    #[arg(long)]
    pub cr: Option<f64>,
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(args: &TruncateArgs) -> Result<()> {
    let target = match (args.kbps, args.cr) {
        (Some(kbps), _) => RateTarget::Kbps(kbps),
        (None, Some(cr)) => RateTarget::Ratio(cr),
        (None, None) => return Err(Error::parameter("kbps", "give --kbps or --cr")),
    };
    let io = |path: &PathBuf, e: std::io::Error| Error::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let bytes = std::fs::read(&args.input).map_err(|e| io(&args.input, e))?;
    let cut = truncate_stream(&bytes, target)?;
    std::fs::write(&args.output, cut).map_err(|e| io(&args.output, e))
}
