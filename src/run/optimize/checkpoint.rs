//! The checkpoint: everything a run needs to go on, written after every generation, and the
//! one place that reads and writes it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Archive, Engine, Method, OptimizeError};
use crate::files::{Durability, replace_file};
use crate::run::sealed;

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

/// The format tag of a sealed checkpoint (see [`crate::run::sealed`]). 3: the generations'
/// rows gained the bushings' deflections (MODEL.md 1.2), so a run of format 2 is not resumed
/// into.
pub const FORMAT: &str = "silentblock-optimize-checkpoint/4";

/// The checkpoint held in `dir`: sealed, so an edited, damaged or foreign file is refused,
/// and exact, NaN and infinities included. The archive's front is not in it: see
/// [`Archive::restore_front`].
pub fn load(dir: &Path) -> Result<Checkpoint, OptimizeError> {
    let path = path(dir);
    let text = std::fs::read_to_string(&path).map_err(|source| OptimizeError::Io {
        path: path.clone(),
        source,
    })?;
    let c: Checkpoint = sealed::open(FORMAT, &text).map_err(|e| OptimizeError::Checkpoint {
        path: path.clone(),
        message: e.to_string(),
    })?;
    if c.history.len() as u64 != c.generation || c.evaluations > c.budget {
        return Err(OptimizeError::Checkpoint {
            path,
            message: format!(
                "it contradicts itself: generation {} with {} generation records, {} evaluations of a budget of {}",
                c.generation,
                c.history.len(),
                c.evaluations,
                c.budget
            ),
        });
    }
    Ok(c)
}

/// Replaces `dir`'s checkpoint with `checkpoint`, sealed and atomically (renamed into place,
/// and flushed to disk when `durability` says so).
pub fn save(
    dir: &Path,
    checkpoint: &Checkpoint,
    durability: Durability,
) -> Result<(), OptimizeError> {
    let path = path(dir);
    let text = sealed::seal(FORMAT, checkpoint).map_err(|message| OptimizeError::Checkpoint {
        path: path.clone(),
        message,
    })?;
    replace_file(&path, text.as_bytes(), durability)
        .map_err(|source| OptimizeError::Io { path, source })
}
