//! The optimization loop: an ask/tell method proposes points of the unit cube, the run layer
//! maps them to designs (MODEL.md section 2), evaluates each generation as one batch on the
//! backend, scores the criteria relative to the baseline C0 and tells the scores back.
//!
//! Several independent instances (NSGA-II islands, CMA-ES-IPOP runs with their own seeds)
//! share each batch, so that a GPU evaluates thousands of candidates at once. After every
//! generation the rows go to a Parquet part and the whole state (the instances' states, their
//! random streams, the archive of the best and the non-dominated designs) to a checkpoint,
//! written atomically, so `--resume` continues a killed run to exactly the result of an
//! uninterrupted one.
//!
//! The rooms: [`problem`] (the model, C0 and how an evaluation becomes a score), [`methods`]
//! (the optimizers' registry, a file a method, behind one ask/tell trait), [`archive`] (the best and the non-dominated
//! designs), [`checkpoint`] (the state on disk), [`generation`] (the loop), [`study`] (one
//! method's run of a study carried to its report), [`report`] (`_result.json`), [`front`] (an NSGA-II run's front over its own objectives), [`comparison`] (`_comparison.json`: several methods side by
//! side) and
//! [`progression`] (a progressive study against its linear twin); [`rows`] reads a run's
//! directory back for the explorer.

pub mod archive;
pub mod checkpoint;
pub mod comparison;
pub mod front;
pub mod generation;
pub mod methods;
pub mod problem;
pub mod progression;
pub mod report;
pub mod rows;
pub mod spec;
pub mod study;

use std::path::PathBuf;

use serde::Serialize;

use super::store::{ColType, Layout, StoreError, names};
use crate::backend::{BackendError, Precision};
use crate::search::SearchError;
pub use crate::search::instance_seed;
pub use archive::{Archive, Candidate};
pub use checkpoint::{CHECKPOINT, Checkpoint, GenerationRecord};
pub use comparison::{COMPARISON, Comparison};
pub use generation::{ABORT_AT_GENERATION, run};
pub use methods::{Engine, Method};
pub use problem::Problem;
pub use report::{RESULT, RunReport};
pub use spec::{Objective, OptimizeFile, OptimizeSpec};

/// The columns an optimization puts before the result row's.
pub const KEY_COLUMNS: [(&str, ColType); 5] = [
    (names::GENERATION, ColType::U64),
    (names::INSTANCE, ColType::U64),
    (names::GAMMA, ColType::F64),
    (names::EVENT, ColType::U64),
    (names::EVENT_NAME, ColType::Str),
];

/// The layout of an optimization's part files.
pub fn layout() -> Layout {
    Layout::new(&KEY_COLUMNS)
}

/// Why an optimization could not run.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: refused as this run's checkpoint: {message}", path.display())]
    Checkpoint { path: PathBuf, message: String },
    #[error("{}: is not a directory (--out names a results directory)", path.display())]
    NotADirectory { path: PathBuf },
    #[error(
        "{}: holds {parts} part file(s) but no {CHECKPOINT}, so nothing says whose they are or how to go on; use another --out, or delete the directory",
        dir.display()
    )]
    Orphans { dir: PathBuf, parts: usize },
    #[error(
        "{}: its parts do not match its checkpoint (generation {generation}), so the directory is not one run, whole:\n  {}\n(delete the directory, or use another --out)",
        dir.display(),
        problems.join("\n  ")
    )]
    Parts {
        dir: PathBuf,
        generation: u64,
        problems: Vec<String>,
    },
    #[error("{origin}: {field} = {value}: {rule}")]
    Setting {
        origin: String,
        field: String,
        value: String,
        rule: String,
    },
    #[error(transparent)]
    Lock(#[from] crate::run::lock::LockError),
    #[error(
        "{}: holds a run of another problem, method or precision (fingerprint {held}, now {now}); use another --out",
        dir.display()
    )]
    Refused {
        dir: PathBuf,
        held: String,
        now: String,
    },
    #[error(
        "{}: already holds a run of this study, unfinished; --resume continues it (or --overwrite starts it anew)",
        dir.display()
    )]
    Exists { dir: PathBuf },
    #[error(
        "{}: holds the run of another study ({why}); use another --out, or --overwrite to remove this program's files there and run anew",
        dir.display()
    )]
    Another { dir: PathBuf, why: String },
    #[error(
        "the baseline C0 has no criteria on this backend (its event diverged): nothing to normalize by"
    )]
    Baseline,
    #[error("{origin}: {message}")]
    Scenario { origin: String, message: String },
    /// The rows of a results directory refused (unreadable, none, a column missing).
    #[error("{0}")]
    Rows(String),
    #[error("{}: {message}", path.display())]
    ResultFile { path: PathBuf, message: String },
    #[error(
        "{}: none of the {evaluations} candidates of {generations} generations finished its event with finite criteria, so there is no C1 (the checkpoint and the parts hold them)",
        dir.display()
    )]
    NoC1 {
        dir: PathBuf,
        evaluations: u64,
        generations: u64,
    },
    #[error("{}: evaluating the two C1s: {source}", dir.display())]
    Comparing {
        dir: PathBuf,
        source: Box<OptimizeError>,
    },
    #[error(
        "the baseline C0's {what} is {value} on the events {}: nothing to normalize by (an event criterion 0 at C0 has the ratio 0 / 0 there); choose other criteria or events",
        events.iter().map(|e| format!("{e:?}")).collect::<Vec<_>>().join(", ")
    )]
    BaselineNotFinite {
        what: String,
        value: f64,
        events: Vec<String>,
    },
    #[error(transparent)]
    Search(#[from] SearchError),
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Backend(#[from] BackendError),
}

impl OptimizeError {
    /// Whether the error is the input's (files, settings, the directory), not the machine's.
    pub fn is_input(&self) -> bool {
        match self {
            OptimizeError::Store(e) => e.is_input(),
            OptimizeError::Lock(e) => e.is_input(),
            OptimizeError::Io { .. }
            | OptimizeError::Baseline
            | OptimizeError::NoC1 { .. }
            | OptimizeError::Comparing { .. }
            | OptimizeError::Search(_)
            | OptimizeError::Backend(_) => false,
            _ => true,
        }
    }
}

/// The most instances side by side (SLSQP starts, CMA-ES runs, NSGA-II islands).
pub const MAX_INSTANCES: u64 = 4096;

/// The largest budget, evaluations.
pub const MAX_BUDGET: u64 = 1 << 40;

/// How a run is done.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub out: PathBuf,
    pub resume: bool,
    /// Overrides `[optimize] budget`.
    pub budget: Option<u64>,
    /// Overrides `[optimize] instances`.
    pub instances: Option<usize>,
}

/// Evaluations per instance when a file sets no budget: the default run's budget grows with
/// the instances that fill a GPU's batch (CPU CMA-ES: 4 x 1500 = 6000; a GPU: 256 x 1500).
pub const BUDGET_PER_INSTANCE: u64 = 1500;

/// The budget of a run: the file's, else [`BUDGET_PER_INSTANCE`] per instance.
pub fn default_budget(spec: &OptimizeSpec, instances: usize) -> u64 {
    spec.budget
        .unwrap_or(BUDGET_PER_INSTANCE * instances as u64)
}

/// The fingerprint of a run: FNV-1a 64 over the scenario, the spec, the method, the
/// instances, the budget and the precision.
pub fn fingerprint(
    file: &OptimizeFile,
    method: Method,
    instances: usize,
    budget: u64,
    precision: Precision,
) -> String {
    let text = format!(
        "{}\n{}\n{}\n{instances}\n{budget}\n{}",
        crate::scenario::to_toml(&file.scenario),
        serde_json::to_string(&file.spec).expect("a spec serializes"),
        method.name(),
        precision.name()
    );
    super::fingerprint_of(&text)
}

/// What a finished run found.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    pub method: Method,
    pub evaluations: u64,
    pub generations: u64,
    pub instances: usize,
    pub archive: Archive,
    pub history: Vec<GenerationRecord>,
    pub resumed_at: Option<u64>,
    /// The distinct local optima the method found, best first, in the unit cube (`basins`;
    /// none for the other methods).
    pub basins: Vec<crate::search::basins::Basin>,
    /// The run was finished already, asked again: no generation ran, and its report is the
    /// `_result.json` there.
    #[serde(skip)]
    pub answered: bool,
    /// The lock on the results directory, held as long as the result is, so that the caller
    /// writes the result's files before another run may enter.
    #[serde(skip)]
    pub lock: Option<crate::run::lock::DirLock>,
}

impl RunResult {
    /// C1's gamma; infinite without a C1. (An NSGA-II run over objectives of its own has its
    /// front's C1, not the best gamma: [`RunResult::best_gamma_found`].)
    pub fn best_gamma(&self) -> f64 {
        self.archive
            .best
            .as_ref()
            .map_or(f64::INFINITY, |b| b.gamma)
    }

    /// The best gamma of every design the run evaluated, as its last generation recorded it
    /// (C1's gamma where no generation is recorded).
    pub fn best_gamma_found(&self) -> f64 {
        self.history
            .last()
            .map_or_else(|| self.best_gamma(), |h| h.best_gamma)
    }
}
