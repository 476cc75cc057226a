//! Loading clips from files (native builds only; the web app hands text to the parsers).

use super::{parse_amc, parse_asf, parse_bvh_at};
use crate::error::{Error, Result};
use crate::model::Clip;
use std::path::{Path, PathBuf};

/// Largest file the loader reads (the largest shared clip is 3.4 MB).
const MAX_FILE_BYTES: u64 = 1 << 30;

/// What the files themselves do not say.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoadOptions {
    /// Skeleton for an AMC file; by default `<subject>.asf` next to it (CMU naming:
    /// `SS_TT.amc` → `SS.asf`).
    pub asf: Option<PathBuf>,
    /// Frame rate: required knowledge for AMC (default 120, the CMU capture rate); for BVH it
    /// overrides the `Frame Time` header (some converted files state the wrong rate).
    pub fps: Option<f64>,
    /// Centimetres per BVH length unit (default 1.0); ASF files state their own unit.
    pub unit_cm: Option<f64>,
}

/// Frame rate used for AMC files when [`LoadOptions::fps`] is not given.
pub const DEFAULT_AMC_FPS: f64 = 120.0;

/// Reads a `.bvh` or `.amc` file (plus its ASF) into a clip named after the file stem.
pub fn load_clip(path: &Path, options: &LoadOptions) -> Result<Clip> {
    let extension = path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let source = path.display().to_string();
    match extension.as_deref() {
        Some("bvh") => {
            let unit_cm = options.unit_cm.unwrap_or(1.0);
            let mut clip = parse_bvh_at(&source, &read_text(path)?, unit_cm, options.fps)?;
            clip.name = name;
            Ok(clip)
        }
        Some("amc") => {
            let asf_path = match &options.asf {
                Some(asf) => asf.clone(),
                None => subject_asf(path)?,
            };
            let skeleton = parse_asf(&asf_path.display().to_string(), &read_text(&asf_path)?)?;
            let motion = parse_amc(
                &source,
                &read_text(path)?,
                &skeleton,
                options.fps.unwrap_or(DEFAULT_AMC_FPS),
            )?;
            Clip::new(name, skeleton, motion)
        }
        _ => Err(Error::Unsupported { what: format!("{source}: expected a .bvh or .amc file") }),
    }
}

/// `<folder>/SS.asf` for `<folder>/SS_TT.amc`.
fn subject_asf(amc: &Path) -> Result<PathBuf> {
    let stem = amc.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
    match stem.split_once('_') {
        Some((subject, _)) if !subject.is_empty() => Ok(amc.with_file_name(format!("{subject}.asf"))),
        _ => Err(Error::Io {
            path: amc.display().to_string(),
            message: "cannot tell the skeleton from the name (expected CMU `SS_TT.amc`); give the ASF explicitly".into(),
        }),
    }
}

/// A UTF-8 text file, refused before reading when larger than [`MAX_FILE_BYTES`].
fn read_text(path: &Path) -> Result<String> {
    let io =
        |e: std::io::Error| Error::Io { path: path.display().to_string(), message: e.to_string() };
    let size = std::fs::metadata(path).map_err(io)?.len();
    Error::check_limit(&format!("size of {} in bytes", path.display()), size, MAX_FILE_BYTES)?;
    let bytes = std::fs::read(path).map_err(io)?;
    String::from_utf8(bytes).map_err(|e| Error::Io {
        path: path.display().to_string(),
        message: format!("not UTF-8 text: {e}"),
    })
}
