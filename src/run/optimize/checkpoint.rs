//! The checkpoint: everything a run needs to go on, written after every generation, and the
//! one place that reads and writes it; and the check of a run's parts against it, which a
//! resume and the explorer both make.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Archive, Engine, Method, OptimizeError};
use crate::files::{Durability, replace_file};
use crate::run::store::{self, Footer, names};
use crate::run::{parts, sealed};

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

/// What a resume must share with the run it continues.
pub struct Settings {
    pub fingerprint: String,
    pub method: Method,
    pub instances: usize,
    pub budget: u64,
}

impl Settings {
    /// How checkpoint `c`'s run differs from a run of these settings, in words; None where
    /// it is the same run.
    pub fn difference(&self, c: &Checkpoint) -> Option<String> {
        if self.method != c.method {
            Some(format!(
                "method {} there, {} now",
                c.method.name(),
                self.method.name()
            ))
        } else if self.budget != c.budget {
            Some(format!("budget {} there, {} now", c.budget, self.budget))
        } else if self.instances != c.instances {
            Some(format!(
                "instances {} there, {} now",
                c.instances, self.instances
            ))
        } else if c.fingerprint != self.fingerprint {
            Some(format!(
                "another problem or precision: fingerprint {} there, {} now",
                c.fingerprint, self.fingerprint
            ))
        } else {
            None
        }
    }

    /// Whether checkpoint `c` (of `dir`) is of a run with these settings: a budget, method or
    /// instances of its own is named with both values, any other change by fingerprint.
    pub fn same_run(&self, dir: &Path, c: &Checkpoint) -> Result<(), OptimizeError> {
        let differ = |field: &str, now: String, held: String, hint: &str| OptimizeError::Setting {
            origin: dir.display().to_string(),
            field: field.into(),
            value: now,
            rule: format!(
                "the run there was started with {field} = {held}; resume it with {hint}{held}, or use another --out"
            ),
        };
        if self.budget != c.budget {
            return Err(differ(
                "budget",
                self.budget.to_string(),
                c.budget.to_string(),
                "--budget ",
            ));
        }
        if self.method != c.method {
            return Err(differ(
                "method",
                self.method.name().into(),
                c.method.name().into(),
                "--method ",
            ));
        }
        if self.instances != c.instances {
            return Err(differ(
                "instances",
                self.instances.to_string(),
                c.instances.to_string(),
                "[optimize] instances = ",
            ));
        }
        if c.fingerprint != self.fingerprint {
            return Err(OptimizeError::Refused {
                dir: dir.to_path_buf(),
                held: c.fingerprint.clone(),
                now: self.fingerprint.clone(),
            });
        }
        Ok(())
    }
}

/// The key-value metadata under which a part names its run (the run's fingerprint).
pub const RUN_KEY: &str = "silentblock.run";

/// Checks every part of `dir` against checkpoint `c` (the parts proven whole, see
/// [`crate::run::store::checksum`]): each generation up to the checkpoint's present, this
/// run's, with its batch's rows (a row per design and event: `events`, or where None the
/// events the parts hold, alike in all); the parts past it (this run's, written before a
/// kill) are returned. Any other part refuses the directory.
pub fn checked_parts(
    dir: &Path,
    c: &Checkpoint,
    events: Option<usize>,
) -> Result<Vec<PathBuf>, OptimizeError> {
    let mut problems = Vec::new();
    let mut seen = BTreeSet::new();
    let mut stale = Vec::new();
    let mut events = events;
    for path in parts::candidates(dir)? {
        let name = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let Some(g) = parts::number_of(&path).map(|g| g as u64) else {
            problems.push(format!("{name}: not a part's name (part-NNNNNN.parquet)"));
            continue;
        };
        let (footer, whole) = match store::examine(&path, &[names::GENERATION, names::EVENT]) {
            Ok(f) => f,
            Err(e) if e.is_input() => {
                problems.push(format!("{name}: {}", e.why()));
                continue;
            }
            Err(e) => return Err(e.into()),
        };
        let verdict =
            identity(&footer, g, c, &mut events).and_then(|()| whole.map_err(|e| e.why()));
        match verdict {
            Err(why) => problems.push(format!("{name}: {why}")),
            Ok(()) if g > c.generation => stale.push(path),
            Ok(()) => {
                seen.insert(g);
            }
        }
    }
    for g in (1..=c.generation).filter(|g| !seen.contains(g)) {
        let name = parts::name_of(g as usize);
        if !problems.iter().any(|p| p.starts_with(&name)) {
            problems.push(format!(
                "{name}: missing (the checkpoint is at generation {})",
                c.generation
            ));
        }
    }
    if problems.is_empty() {
        Ok(stale)
    } else {
        Err(OptimizeError::Parts {
            dir: dir.to_path_buf(),
            generation: c.generation,
            problems,
        })
    }
}

/// Whether `footer` is that of generation `g` of the run of checkpoint `c` (past the
/// checkpoint: only that it is this run's). `events` is set from the first part that says.
fn identity(
    footer: &Footer,
    g: u64,
    c: &Checkpoint,
    events: &mut Option<usize>,
) -> Result<(), String> {
    let run = footer.metadata.get(RUN_KEY).map(String::as_str);
    if run != Some(c.fingerprint.as_str()) {
        return Err(format!(
            "belongs to another run (its fingerprint is {}, the checkpoint's {})",
            run.unwrap_or("none"),
            c.fingerprint
        ));
    }
    if g == 0 {
        return Err("there is no generation 0".into());
    }
    if g > c.generation {
        return Ok(());
    }
    let held = footer
        .ranges
        .get(names::EVENT)
        .map_or(0, |[_, hi]| *hi as usize + 1);
    let events = *events.get_or_insert(held);
    let want = (c.history[g as usize - 1].batch * events) as u64;
    if footer.rows != want || footer.ranges.get(names::GENERATION) != Some(&[g, g]) {
        return Err(format!(
            "holds {} rows of generations {:?} where generation {g} has {want}",
            footer.rows,
            footer.ranges.get(names::GENERATION)
        ));
    }
    Ok(())
}

/// The checkpoint of the run in `dir` once every part there has passed
/// [`checked_parts`], as a resume checks them: for a reader (the explorer), which refuses a
/// directory without its checkpoint, with a part missing, damaged or of another run, or
/// with parts past the checkpoint (a run killed between the two: `--resume` finishes it).
pub fn verified(dir: &Path) -> Result<Checkpoint, OptimizeError> {
    if !exists(dir) {
        return Err(OptimizeError::Checkpoint {
            path: path(dir),
            message: "missing, so nothing says whose the parts are or how many there are".into(),
        });
    }
    let c = load(dir)?;
    let stale = checked_parts(dir, &c, None)?;
    if stale.is_empty() {
        return Ok(c);
    }
    Err(OptimizeError::Parts {
        dir: dir.to_path_buf(),
        generation: c.generation,
        problems: stale
            .iter()
            .map(|p| {
                format!(
                    "{}: past the checkpoint (a run killed before its checkpoint; --resume finishes it)",
                    p.file_name().unwrap_or_default().to_string_lossy()
                )
            })
            .collect(),
    })
}
