//! `mocap-codec`: the command-line front end of the codec crate.
//!
//! Its JSON and CSV output is a contract other tools (benchmarks, notebooks) rely on: the
//! field names come from [`mocap_codec::eval::EvalReport`] and the other structs of
//! [`mocap_codec::boundary`], the same the WASM bindings answer with.

use clap::{Args, Parser, Subcommand};
use mocap_codec::boundary::{to_json, ClipSummary};
use mocap_codec::codec::params::ParamKind;
use mocap_codec::codec::{codec_by_name, registry, stream, Resources};
use mocap_codec::eval::{evaluate, EvalReport, Totals};
use mocap_codec::parse::{load_clip, write_amc, write_asf, write_bvh, LoadOptions};
use mocap_codec::{Error, Result};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `println!` that returns [`output::line`]'s error from the enclosing function instead of
/// panicking when standard output has closed.
macro_rules! say {
    ($($arg:tt)*) => {
        crate::output::line(format_args!($($arg)*))?
    };
}

mod blend;
mod clip_metadata;
mod db;
mod output;
mod sweep;
mod truncate;

#[derive(Parser)]
#[command(
    name = "mocap-codec",
    version,
    about = "Perceptual motion-capture compression: encode, decode, evaluate"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How to read motion files whose format leaves something unsaid.
#[derive(Args, Clone)]
struct InputOptions {
    /// Skeleton for `.amc` input (default: `<subject>.asf` beside it, by CMU naming).
    #[arg(long)]
    asf: Option<PathBuf>,
    /// Frame rate; AMC files carry none (default 120), BVH's Frame Time is overridden.
    #[arg(long)]
    fps: Option<f64>,
    /// Centimetres per file length unit where the file does not say (BVH; default 1).
    #[arg(long = "unit-cm")]
    unit_cm: Option<f64>,
    /// JSON of per-clip frame rates and units (e.g. public/cmu-clip-metadata.json); an entry
    /// applies to every input whose path ends with its key. --fps/--unit-cm win over it.
    #[arg(long = "clip-metadata")]
    clip_metadata: Option<PathBuf>,
}

#[derive(Args, Clone)]
struct CodecOptions {
    /// Codec registry name (`wavelet`, `lossless`, …).
    #[arg(long)]
    codec: String,
    /// Codec parameter, repeatable: `--set alpha=0.05`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Primitive database (`mocap-codec db build`) for the `primitives` codec.
    #[arg(long)]
    db: Option<PathBuf>,
}

/// Clips measured with one codec (`eval`, `sweep`).
#[derive(Args, Clone)]
struct ClipsAndCodec {
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    #[command(flatten)]
    input_options: InputOptions,
    #[command(flatten)]
    codec: CodecOptions,
}

#[derive(Subcommand)]
enum Command {
    /// Print joints, channels, frames, frame rate and units of a clip.
    Info {
        input: PathBuf,
        #[command(flatten)]
        input_options: InputOptions,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Encode a clip into a stream.
    Encode {
        input: PathBuf,
        #[command(flatten)]
        input_options: InputOptions,
        #[command(flatten)]
        codec: CodecOptions,
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Decode a stream to BVH or AMC (an AMC output also gets its ASF beside it).
    Decode {
        input: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
        /// Primitive database, for `primitives` streams.
        #[arg(long)]
        db: Option<PathBuf>,
    },
    /// Encode, decode and measure each clip.
    Eval {
        #[command(flatten)]
        run: ClipsAndCodec,
        /// One JSON object per clip per line.
        #[arg(long)]
        json: bool,
    },
    /// List every registered codec: its parameters, ranges, defaults, knob and capabilities.
    Codecs {
        /// The JSON of `codecList()` (the WASM module's codec descriptors) instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Cut an embedded (`spiht`) stream to a lower rate without re-encoding.
    Truncate(truncate::TruncateArgs),
    /// Build or inspect a primitive database (`primitives` codec).
    Db {
        #[command(subcommand)]
        command: db::DbCommand,
    },
    /// Join two clips (or one to itself) through a SLERP transition.
    Blend(blend::BlendArgs),
    /// Rate–distortion curve: evaluate over a range of one parameter.
    Sweep {
        #[command(flatten)]
        run: ClipsAndCodec,
        /// `NAME=FROM:TO:STEP`, e.g. `alpha=0.01:0.2:0.01`.
        #[arg(long)]
        param: String,
        /// CSV output (the default is an aligned text table).
        #[arg(long)]
        csv: bool,
    },
}

fn main() -> ExitCode {
    // A panic is a bug; still print one line, not a backtrace, to the user.
    std::panic::set_hook(Box::new(|info| eprintln!("mocap-codec: internal error: {info}")));
    match run(Cli::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) if output::is_closed(&error) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("mocap-codec: error: {error}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Info { input, input_options, json } => info(&input, &input_options, json),
        Command::Encode { input, input_options, codec, output } => {
            let clip = load(&input, &input_options)?;
            let params = codec_by_name(&codec.codec)?.params(&key_values(&codec.set)?)?;
            let bytes = stream::encode_clip(&clip, &codec.codec, &params, &codec.resources()?)?;
            write_file(&output, &bytes)
        }
        Command::Decode { input, output, db } => decode(&input, &output, db.as_deref()),
        Command::Db { command } => db::run(&command),
        Command::Blend(args) => blend::run(&args),
        Command::Eval { run: ClipsAndCodec { inputs, input_options, codec }, json } => {
            let params = codec_by_name(&codec.codec)?.params(&key_values(&codec.set)?)?;
            let resources = codec.resources()?;
            let mut reports = Vec::new();
            for input in &inputs {
                let clip = load(input, &input_options)?;
                let report = evaluate(&clip, &codec.codec, &params, &resources)?.report;
                if json {
                    say!("{}", to_json("evaluation report", &report)?);
                }
                reports.push(report);
            }
            if !json {
                print_eval_table(&reports)?;
                for report in &reports {
                    if let Some(warning) = &report.unit_warning {
                        eprintln!("mocap-codec: warning: {}: {warning}", report.clip);
                    }
                }
                if let Some(database) = &resources.primitive_database {
                    db::print_cr_with_database(&reports, database.file_bytes)?;
                }
            }
            Ok(())
        }
        Command::Truncate(args) => truncate::run(&args),
        Command::Codecs { json } => codecs(json),
        Command::Sweep { run: ClipsAndCodec { inputs, input_options, codec }, param, csv } => {
            let clips =
                inputs.iter().map(|i| load(i, &input_options)).collect::<Result<Vec<_>>>()?;
            let range = sweep::ParamRange::parse(&param)?;
            let rows = sweep::run(
                &clips,
                &codec.codec,
                &key_values(&codec.set)?,
                &range,
                &codec.resources()?,
            )?;
            sweep::print(&rows, &range.name, csv)?;
            Ok(())
        }
    }
}

impl CodecOptions {
    /// What the codec needs beyond the clip: the primitive database, if `--db` is given.
    fn resources(&self) -> Result<Resources> {
        resources(self.db.as_deref())
    }
}

fn resources(db: Option<&Path>) -> Result<Resources> {
    Ok(Resources { primitive_database: db.map(db::load_database).transpose()? })
}

fn load(path: &Path, options: &InputOptions) -> Result<mocap_codec::model::Clip> {
    let hints = match &options.clip_metadata {
        Some(file) => clip_metadata::lookup(file, path)?,
        None => clip_metadata::ClipHints::default(),
    };
    let load_options = LoadOptions {
        asf: options.asf.clone(),
        fps: options.fps.or(hints.fps),
        unit_cm: options.unit_cm.or(hints.unit_cm),
    };
    load_clip(path, &load_options)
}

fn info(input: &Path, options: &InputOptions, json: bool) -> Result<()> {
    let summary = ClipSummary::of(&load(input, options)?);
    if json {
        say!("{}", to_json("clip summary", &summary)?);
    } else if let Ok(serde_json::Value::Object(object)) = serde_json::to_value(&summary) {
        for (key, value) in object {
            // An absent warning is left out rather than printed as `null`.
            if !value.is_null() {
                say!("{key:>14}: {value}");
            }
        }
    }
    Ok(())
}

/// `codecs`: every registered codec with its parameters (range, step, default) and its knob.
fn codecs(json: bool) -> Result<()> {
    let infos = registry().map(|c| c.info());
    if json {
        say!("{}", to_json("codec list", &infos)?);
        return Ok(());
    }
    for info in &infos {
        let c = info.capabilities;
        let flags = [
            (c.embedded, "embedded"),
            (c.needs_database, "needs a database"),
            (c.sequential, "sequential"),
            (c.error_bound, "knob is a worst-error bound"),
        ];
        let flags: Vec<&str> = flags.iter().filter(|(on, _)| *on).map(|(_, name)| *name).collect();
        say!("{} ({})", info.name, if flags.is_empty() { "-".into() } else { flags.join(", ") });
        for p in &info.params {
            let range = match &p.kind {
                ParamKind::Number { default, min, max, step, integer } => {
                    let whole = if *integer { ", whole" } else { "" };
                    format!("default {default}, [{min}, {max}] step {step}{whole}")
                }
                ParamKind::Choice { default, choices } => {
                    format!("default {default}, one of {}", choices.join(" | "))
                }
            };
            let knob = if p.name == info.knob {
                format!(" (knob, {:?} scale)", info.knob_scale).to_lowercase()
            } else {
                String::new()
            };
            say!("  {:<12} {range}{knob}", p.name);
        }
    }
    Ok(())
}

fn decode(input: &Path, output: &Path, db: Option<&Path>) -> Result<()> {
    let bytes = std::fs::read(input).map_err(|e| io_error(input, e))?;
    let name = output.file_stem().and_then(|s| s.to_str()).unwrap_or("decoded");
    let clip = stream::decode_stream(name, &bytes, &resources(db)?)?;
    match output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("bvh") => write_file(output, write_bvh(&clip)?.as_bytes()),
        Some("amc") => {
            write_file(output, write_amc(&clip)?.as_bytes())?;
            write_file(&output.with_extension("asf"), write_asf(&clip.skeleton)?.as_bytes())
        }
        _ => Err(Error::parameter("output", "must end in .bvh or .amc")),
    }
}

/// `key=value` strings → pairs, with a message naming a malformed one.
fn key_values(items: &[String]) -> Result<Vec<(String, String)>> {
    items
        .iter()
        .map(|item| match item.split_once('=') {
            Some((k, v)) if !k.trim().is_empty() => {
                Ok((k.trim().to_string(), v.trim().to_string()))
            }
            _ => Err(Error::parameter(item, "expected KEY=VALUE")),
        })
        .collect()
}

fn print_eval_table(reports: &[EvalReport]) -> Result<()> {
    say!(
        "{:<16} {:>7} {:>9} {:>9} {:>10} {:>10} {:>10} {:>10}",
        "clip",
        "frames",
        "CR",
        "kbit/s",
        "mean cm",
        "max cm",
        "vtx max",
        "enc µs/f"
    );
    for r in reports {
        say!(
            "{:<16} {:>7} {:>8.1}:1 {:>9.2} {:>10.3} {:>10.3} {:>10.3} {:>10.2}",
            r.clip,
            r.frames,
            r.cr,
            r.kbps,
            r.pos_err_mean_cm,
            r.pos_err_max_cm,
            r.vtx_err_max_cm,
            r.encode_us_per_frame
        );
    }
    if reports.len() > 1 {
        let total = Totals::of(reports);
        say!(
            "{:<16} {:>7} {:>8.1}:1 {:>9} {:>10.3} {:>10.3}",
            "TOTAL",
            total.frames,
            total.cr,
            "",
            total.pos_err_mean_cm,
            total.pos_err_max_cm
        );
    }
    Ok(())
}

fn write_file(path: &Path, bytes: &[u8]) -> Result<()> {
    std::fs::write(path, bytes).map_err(|e| io_error(path, e))
}

fn io_error(path: &Path, error: std::io::Error) -> Error {
    Error::Io { path: path.display().to_string(), message: error.to_string() }
}
