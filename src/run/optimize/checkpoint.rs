//! The checkpoint: everything a run needs to go on, written after every generation, and the
//! one place that reads and writes it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Archive, Engine, Method, OptimizeError};
use crate::files::{Durability, replace_file};

/// The checkpoint's name in a results directory.
pub const CHECKPOINT: &str = "_checkpoint.json";

/// One generation, as the progress line and the convergence plot see it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    pub generation: u64,
    pub evaluations: u64,
    pub batch: usize,
    pub best_gamma: f64,
    pub hypervolume: f64,
    /// Wall seconds since the start (summed over resumed sessions).
    pub seconds: f64,
    /// Seconds of this generation inside the backend.
    pub evaluate_seconds: f64,
    /// Seconds of this generation in the optimizers' own work: ask, tell, the archive's
    /// non-dominated update and the checkpoint.
    pub optimizer_seconds: f64,
    /// Seconds of this generation in reporting and storing results: the rows, their Parquet
    /// part and the hypervolume of the progress line.
    #[serde(default)]
    pub report_seconds: f64,
}

/// Everything a run needs to go on: written after every generation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    pub fingerprint: String,
    pub method: Method,
    pub instances: usize,
    pub budget: u64,
    pub generation: u64,
    pub evaluations: u64,
    pub engine: Engine,
    pub archive: Archive,
    pub history: Vec<GenerationRecord>,
}

/// The checkpoint's path in results directory `dir`.
pub fn path(dir: &Path) -> PathBuf {
    dir.join(CHECKPOINT)
}

/// Whether `dir` holds a checkpoint.
pub fn exists(dir: &Path) -> bool {
    path(dir).exists()
}

/// The checkpoint held in `dir`. The archive's front is not in it: see
/// [`Archive::restore_front`].
pub fn load(dir: &Path) -> Result<Checkpoint, OptimizeError> {
    let path = path(dir);
    let text = std::fs::read_to_string(&path).map_err(|source| OptimizeError::Io {
        path: path.clone(),
        source,
    })?;
    serde_json::from_str(&text).map_err(|e| OptimizeError::Checkpoint {
        path,
        message: e.to_string(),
    })
}

/// Replaces `dir`'s checkpoint with `checkpoint`, atomically (renamed into place, and
/// flushed to disk when `durability` says so).
pub fn save(
    dir: &Path,
    checkpoint: &Checkpoint,
    durability: Durability,
) -> Result<(), OptimizeError> {
    let path = path(dir);
    let text = serde_json::to_string(checkpoint).expect("a checkpoint serializes");
    replace_file(&path, text.as_bytes(), durability)
        .map_err(|source| OptimizeError::Io { path, source })
}
