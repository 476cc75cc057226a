//! `db`: build and inspect primitive databases for the `primitives` codec (thesis ch. 5).

use super::{load, write_file, InputOptions};
use clap::{Args, Subcommand};
use mocap_codec::codec::primitives::kmeans::KMeansSettings;
use mocap_codec::codec::primitives::segmentation::Segmentation;
use mocap_codec::codec::primitives::{BuildSettings, Database, MIN_SEGMENT_FRAMES};
use mocap_codec::{Error, Result};
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(Subcommand)]
pub enum DbCommand {
    /// Train a database on clips (k-means++ per joint; seeded, so reproducible).
    Build(BuildArgs),
    /// Print what a database holds.
    Info {
        db: PathBuf,
        /// One JSON object instead of text.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Args)]
pub struct BuildArgs {
    /// Training clips.
    #[arg(long = "train", required = true, num_args = 1..)]
    train: Vec<PathBuf>,
    #[command(flatten)]
    input_options: InputOptions,
    #[arg(short, long)]
    output: PathBuf,
    /// L_s of the training segmentation (use the codec's `max_segment`).
    #[arg(long = "max-segment", default_value_t = 32)]
    max_segment: usize,
    #[arg(long = "k-min", default_value_t = 5)]
    k_min: usize,
    #[arg(long = "k-max", default_value_t = 25)]
    k_max: usize,
    /// Stop growing K once the clustering error (radians) is below this.
    #[arg(long = "max-error", default_value_t = 0.01)]
    max_error: f64,
    #[arg(long, default_value_t = KMeansSettings::default().seed)]
    seed: u64,
}

pub fn run(command: &DbCommand) -> Result<()> {
    match command {
        DbCommand::Build(args) => build(args),
        DbCommand::Info { db, json } => info(db, *json),
    }
}

/// Reads and validates a database file.
pub fn load_database(path: &Path) -> Result<Arc<Database>> {
    let bytes = std::fs::read(path)
        .map_err(|e| Error::Io { path: path.display().to_string(), message: e.to_string() })?;
    Database::from_bytes(&bytes).map(Arc::new)
}

fn build(args: &BuildArgs) -> Result<()> {
    if !(1..=1024).contains(&args.k_min) || args.k_max < args.k_min || args.k_max > 1024 {
        return Err(Error::parameter("k-max", "need 1 ≤ k-min ≤ k-max ≤ 1024"));
    }
    if !(MIN_SEGMENT_FRAMES..=256).contains(&args.max_segment) {
        return Err(Error::parameter("max-segment", "must be in 15..=256"));
    }
    let clips =
        args.train.iter().map(|p| load(p, &args.input_options)).collect::<Result<Vec<_>>>()?;
    let settings = BuildSettings {
        segmentation: Segmentation { min_frames: MIN_SEGMENT_FRAMES, max_frames: args.max_segment },
        kmeans: KMeansSettings {
            k_min: args.k_min,
            k_max: args.k_max,
            max_error: args.max_error,
            seed: args.seed,
            ..KMeansSettings::default()
        },
    };
    let database = Database::build(&clips, &settings)?;
    write_file(&args.output, &database.to_bytes())?;
    eprintln!(
        "{}: {} joints, {} primitives, {} bytes",
        args.output.display(),
        database.joints.len(),
        database.joints.iter().map(|j| j.primitives.len()).sum::<usize>(),
        database.file_bytes
    );
    Ok(())
}

fn info(path: &Path, json: bool) -> Result<()> {
    let database = load_database(path)?;
    let s = &database.settings;
    let summary = serde_json::json!({
        "id": format!("{:08x}", database.id),
        "bytes": database.file_bytes,
        "training": database.training,
        "max_segment": s.segmentation.max_frames,
        "k_min": s.kmeans.k_min,
        "k_max": s.kmeans.k_max,
        "max_error": s.kmeans.max_error,
        "seed": s.kmeans.seed,
        "joints": database.joints.iter().map(|j| serde_json::json!({"name": j.name, "primitives": j.primitives.len()})).collect::<Vec<_>>(),
    });
    if json {
        say!("{summary}");
    } else {
        say!(
            "database {:08x} ({} bytes), trained on {}",
            database.id,
            database.file_bytes,
            database.training.join(", ")
        );
        say!(
            "segments ≤ {} frames; K {}..={}, target error {} rad, seed {}",
            s.segmentation.max_frames,
            s.kmeans.k_min,
            s.kmeans.k_max,
            s.kmeans.max_error,
            s.kmeans.seed
        );
        for joint in &database.joints {
            say!("{:>14}: {:>3} primitives", joint.name, joint.primitives.len());
        }
    }
    Ok(())
}

/// After an `eval` table: the total CR when the database is counted as sent with these clips
/// (the thesis reports it apart; a client that already holds it pays nothing).
pub fn print_cr_with_database(
    reports: &[mocap_codec::eval::EvalReport],
    database_bytes: usize,
) -> Result<()> {
    let raw: u64 = reports.iter().map(|r| r.raw_bytes).sum();
    let payload: u64 = reports.iter().map(|r| r.payload_bytes).sum();
    let with = payload + database_bytes as u64;
    say!(
        "primitive database: {database_bytes} bytes; CR {:.1}:1 without it, {:.1}:1 with it sent once for these clips",
        raw as f64 / payload.max(1) as f64,
        raw as f64 / with.max(1) as f64
    );
    Ok(())
}
