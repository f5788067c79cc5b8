//! Global sweeps: the samples of a sweep file evaluated batch by batch on a backend, every
//! design on every event, each finished batch stored as one Parquet part, so that a sweep can
//! be killed and resumed, and sharded over machines that share the results directory.
//!
//! A batch (samples `b * batch ..`) belongs to shard `b mod N`: shards need no coordination,
//! and a part holds the same rows whichever shard or run wrote it. While the backend computes
//! batch b + 1, a writer thread builds the rows of batch b and writes its part (`write`).
//! Where the sweep has a reference design (`relative`), the reference on each car of a batch
//! not evaluated yet rides in the same backend batch, and every row is also given relative to
//! it.

pub mod baseline;
pub mod dir;
pub mod events;
pub mod relative;
pub mod sensitivity;
pub mod spec;
pub mod summary;
mod write;

use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::lock::{Access, DirLock, LockError};
use super::row::Source;
use super::store::{ColType, Layout, StoreError, names};
use crate::backend::{Backend, BackendError, Evaluation, Precision, Progress, Within};
use crate::model::params::DesignSpace;
use crate::model::{Design, Model};
use crate::search::sample;
pub use spec::{SweepFile, SweepSpec};
use write::{Part, send_parts, write_parts};

/// The manifest's name in a results directory (a leading `_`, like every file there that is
/// not a part, so that pyarrow and pandas read the directory as a dataset).
pub const MANIFEST: &str = "_manifest.json";

/// The format tag of the manifest: the layout of the rows its parts hold. 2: rows gained
/// `event_name` and the bushings' deflections (MODEL.md 1.2), so a directory of format 1 is
/// not resumed into (its parts would not read as one dataset with the new ones). 3: rows
/// gained `block`, a Saltelli design's matrix.
pub const FORMAT: &str = "silentblock-sweep/3";

/// The columns a sweep puts before the result row's: which event the row is of, and for the
/// saltelli sampler which matrix of the design the row's sample is of ("A", "B" or "AB_k2":
/// A with k2 from B; null for the other samplers).
pub const KEY_COLUMNS: [(&str, ColType); 6] = [
    (names::EVENT, ColType::U64),
    (names::EVENT_NAME, ColType::Str),
    (names::EVENT_SPEED, ColType::F64),
    (names::EVENT_BUMP_HEIGHT, ColType::F64),
    (names::EVENT_BUMP_BASE, ColType::F64),
    (names::BLOCK, ColType::Str),
];

/// The `block` of sample `j` of `spec` (None unless its sampler is saltelli).
pub fn block_of(spec: &SweepSpec, j: usize) -> Option<String> {
    if spec.sampler != sample::Sampler::Saltelli {
        return None;
    }
    Some(match sample::saltelli_block(spec.dims(), j).1 {
        0 => "A".to_string(),
        1 => "B".to_string(),
        k => format!("AB_{}", spec.dim_names()[k - 2]),
    })
}

/// The layout of a sweep's part files.
pub fn layout() -> Layout {
    Layout::new(&KEY_COLUMNS)
}

/// What a results directory holds: everything that decides its rows. A run joins or resumes a
/// directory only when its own manifest is the same.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    /// The program's version that wrote it.
    pub version: String,
    /// The sweep file as given on the command line.
    pub sweep_file: String,
    /// FNV-1a 64 of the scenario (as written back by the scenario format) and the sweep.
    pub fingerprint: String,
    pub precision: Precision,
    /// Number of part files when every shard is done.
    pub batches: usize,
    pub sweep: SweepSpec,
}

impl Manifest {
    /// The manifest of `file` evaluated at `precision`.
    pub fn of(file: &SweepFile, precision: Precision) -> Self {
        Self {
            format: FORMAT.into(),
            version: env!("CARGO_PKG_VERSION").into(),
            sweep_file: file.origin.clone(),
            fingerprint: fingerprint(file),
            precision,
            batches: file.spec.batches(),
            sweep: file.spec.clone(),
        }
    }

    /// Reads `dir`'s manifest.
    pub fn read(dir: &Path) -> Result<Self, SweepError> {
        let path = dir.join(MANIFEST);
        if !path.exists() {
            return Err(SweepError::NoManifest {
                dir: dir.to_path_buf(),
            });
        }
        let text = std::fs::read_to_string(&path).map_err(|source| SweepError::Io {
            path: path.clone(),
            source,
        })?;
        serde_json::from_str(&text).map_err(|e| SweepError::Manifest {
            path,
            message: e.to_string(),
        })
    }

    /// The models of the sweep file this manifest names, one per event, where that file is
    /// found (its path as given to `sweep`, from the working directory) and still gives this
    /// manifest's fingerprint; None otherwise.
    pub fn models(&self) -> Option<Vec<Model>> {
        let file = spec::load(Path::new(&self.sweep_file)).ok()?;
        (fingerprint(&file) == self.fingerprint).then_some(file.models)
    }

    /// Why a directory holding `self` cannot take rows of `other`, field by field; empty when
    /// it can.
    pub fn differences(&self, other: &Manifest) -> Vec<String> {
        self.differences_as(other, ["in the directory", "now"])
    }

    /// [`Manifest::differences`], each value said `at` where it is (`self`'s, `other`'s).
    pub fn differences_as(&self, other: &Manifest, at: [&str; 2]) -> Vec<String> {
        let mut out = Vec::new();
        let [here, there] = at;
        let mut differ = |what: &str, a: String, b: String| {
            if a != b {
                out.push(format!("{what}: {a} {here}, {b} {there}"));
            }
        };
        differ("format", self.format.clone(), other.format.clone());
        differ(
            "seed",
            self.sweep.seed.to_string(),
            other.sweep.seed.to_string(),
        );
        differ(
            "precision",
            self.precision.name().into(),
            other.precision.name().into(),
        );
        differ(
            "sampler",
            self.sweep.sampler.name().into(),
            other.sweep.sampler.name().into(),
        );
        differ(
            "count",
            self.sweep.count.to_string(),
            other.sweep.count.to_string(),
        );
        differ(
            "batch",
            self.sweep.batch.to_string(),
            other.sweep.batch.to_string(),
        );
        let reference = |m: &Manifest| match &m.sweep.reference {
            None => "none".to_string(),
            Some(r) => serde_json::to_string(r).expect("a reference serializes"),
        };
        differ("reference_kn_per_mm", reference(self), reference(other));
        if out.is_empty() && self.fingerprint != other.fingerprint {
            out.push(format!(
                "the scenario or [sweep] table changed (fingerprint {} {here}, {} {there})",
                self.fingerprint, other.fingerprint
            ));
        }
        out
    }
}

/// FNV-1a 64 of the canonical scenario text and the sweep spec: equal for files that give the
/// same rows (comments and layout do not count).
pub fn fingerprint(file: &SweepFile) -> String {
    let spec = serde_json::to_string(&file.spec).expect("a spec serializes");
    super::fingerprint_of(&format!(
        "{}{spec}",
        crate::scenario::to_toml(&file.scenario)
    ))
}

/// Shard `index` of `count`: the batches b with b mod count == index.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    pub index: usize,
    pub count: usize,
}

impl Shard {
    /// The whole sweep.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N` (0 <= I < N).
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("--shard {s:?}: expected I/N with 0 <= I < N, e.g. 0/4");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count) = (
            i.trim().parse::<usize>().map_err(|_| bad())?,
            n.trim().parse::<usize>().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Whether batch `b` is this shard's.
    pub fn owns(&self, b: usize) -> bool {
        b % self.count == self.index
    }
}

/// How a sweep is run.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub out: PathBuf,
    /// Continue a directory that holds parts of this sweep, skipping them.
    pub resume: bool,
    /// With `resume`: remove the parts that fail their checks (damaged, of another sweep,
    /// misplaced) and compute them anew, instead of refusing the directory.
    pub repair: bool,
    pub shard: Shard,
}

/// Why a sweep could not run. Every variant but `Io`, `Store` and `Backend` is the user's to
/// fix (exit 2): see [`SweepError::is_input`].
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    #[error("{}: is not a directory (--out names a results directory)", path.display())]
    NotADirectory { path: PathBuf },
    #[error("{}: no {MANIFEST}: not a sweep's results directory", dir.display())]
    NoManifest { dir: PathBuf },
    #[error(
        "{}: holds {parts} part file(s) but no {MANIFEST}, so nothing says whose they are; use another --out, or delete the directory",
        dir.display()
    )]
    Orphans { dir: PathBuf, parts: usize },
    #[error(
        "{}: {} part file(s) fail their checks, so the directory is not one sweep, whole:\n  {}\n{}",
        dir.display(),
        problems.len(),
        problems.iter().map(|p| p.to_string()).collect::<Vec<_>>().join("\n  "),
        if *repairable { "(--resume --repair removes them and computes them anew; or delete them)" } else { "(delete them, or use another --out)" }
    )]
    Parts {
        dir: PathBuf,
        problems: Vec<dir::Problem>,
        repairable: bool,
    },
    #[error(transparent)]
    Lock(#[from] LockError),
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not a sweep manifest: {message}", path.display())]
    Manifest { path: PathBuf, message: String },
    #[error(
        "{}: holds another sweep, so its rows cannot be added to:\n  {}\n(use another --out, or --overwrite to remove this program's files there and sweep anew)",
        dir.display(),
        differences.join("\n  ")
    )]
    Refused {
        dir: PathBuf,
        differences: Vec<String>,
    },
    #[error(
        "{}: already holds {present} of this run's {owned} parts; --resume continues it (or --overwrite starts it anew)",
        dir.display()
    )]
    Exists {
        dir: PathBuf,
        present: usize,
        owned: usize,
    },
    #[error("{}: {message}", dir.display())]
    Summary { dir: PathBuf, message: String },
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Backend(#[from] BackendError),
}

impl SweepError {
    /// Whether the error is the input's (the files, the directory), not the machine's.
    pub fn is_input(&self) -> bool {
        match self {
            SweepError::Store(e) => e.is_input(),
            SweepError::Lock(e) => e.is_input(),
            SweepError::Io { .. } | SweepError::Summary { .. } | SweepError::Backend(_) => false,
            _ => true,
        }
    }
}

/// What a run did.
#[derive(Clone, Debug, Serialize)]
pub struct RunReport {
    /// Parts this run wrote.
    pub parts_written: usize,
    /// Parts of this run's share that were present already (resumed).
    pub parts_skipped: usize,
    /// Part files removed by `--repair` (then computed anew when they are this run's).
    pub parts_repaired: Vec<String>,
    /// Designs evaluated by this run, times the events.
    pub candidates: usize,
    /// Evaluations of the reference design (`[sweep] reference_kn_per_mm`), one per distinct
    /// car and event, beside `candidates`; absent without a reference.
    #[serde(skip_serializing_if = "is_zero")]
    pub reference_evaluations: usize,
    pub seconds: f64,
    /// Evaluated candidates per second of wall time (rows written included).
    pub candidates_per_second: f64,
    /// Seconds inside the backend's `evaluate_events`.
    pub evaluate_seconds: f64,
    pub backend: String,
    /// Backend batches this run handed over, and the (design, event) pairs of the largest:
    /// parts are gathered into batches of the backend's preferred size
    /// (`Backend::preferred_pairs`).
    pub backend_batches: usize,
    pub largest_batch_pairs: usize,
}

/// The name of batch `b`'s part file.
pub fn part_name(b: usize) -> String {
    super::parts::name_of(b)
}

/// The designs of a sweep, in sample order.
pub fn designs(spec: &SweepSpec) -> Vec<Design> {
    sample::points(
        spec.sampler,
        spec.dims(),
        spec.count,
        spec.seed,
        &spec.points_per_axis,
    )
    .iter()
    .map(|u| spec.design(u))
    .collect()
}

/// The designs of samples `range` of a sweep, computed alone where the sampler allows.
pub fn designs_in(spec: &SweepSpec, range: std::ops::Range<usize>) -> Vec<Design> {
    sample::points_in(
        spec.sampler,
        spec.dims(),
        spec.count,
        spec.seed,
        &spec.points_per_axis,
        range,
    )
    .iter()
    .map(|u| spec.design(u))
    .collect()
}

/// A design space as the samplers see it: its unit cube, mapped onto designs on a log scale
/// (MODEL.md section 2), so that `sample::uniform_log(space, ..)` draws designs.
impl sample::FromUnitCube for DesignSpace {
    type Point = Design;

    fn dims(&self) -> usize {
        self.dimension()
    }

    fn point(&self, u: &[f64]) -> Design {
        Design::from_unit(u, self)
    }
}

/// Runs this shard's batches of `file` on `backend` into `options.out`.
/// `progress` receives (designs done, designs of this run).
pub fn run(
    file: &SweepFile,
    backend: &mut dyn Backend,
    options: &RunOptions,
    progress: &dyn Progress,
) -> Result<RunReport, SweepError> {
    let t0 = Instant::now();
    let dir = &options.out;
    dir::create(dir)?;
    let access = if options.shard == Shard::ALL {
        Access::Alone
    } else {
        Access::Shard {
            index: options.shard.index,
            count: options.shard.count,
        }
    };
    let _lock = DirLock::acquire(dir, access)?;
    let manifest = Manifest::of(file, backend.precision());
    let parts = claim(dir, &manifest, options, access)?;
    let done = evaluate_parts(file, backend, dir, &manifest, &parts.todo, progress)?;
    let seconds = t0.elapsed().as_secs_f64();
    let candidates = done.designs * file.models.len();
    Ok(RunReport {
        parts_written: done.written,
        parts_skipped: parts.present,
        parts_repaired: parts.repaired,
        candidates,
        reference_evaluations: done.references * file.models.len(),
        seconds,
        candidates_per_second: candidates as f64 / seconds.max(1e-12),
        evaluate_seconds: done.evaluate_seconds,
        backend: done.backend,
        backend_batches: done.backend_batches,
        largest_batch_pairs: done.largest_batch_pairs,
    })
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

/// A run's share of the sweep's parts, once the directory is claimed.
struct Claimed {
    /// This run's batches whose parts are still to be written, in order.
    todo: Vec<usize>,
    /// This run's parts present already (resumed).
    present: usize,
    /// Part files removed by `--repair`.
    repaired: Vec<String>,
}

/// Claims `dir` for the sweep of `manifest` and checks every part file there: without
/// `--resume` none of this run's may exist, with `--repair` the damaged ones of this run's
/// share (`access`) are removed, and any other damage refuses the directory.
fn claim(
    dir: &Path,
    manifest: &Manifest,
    options: &RunOptions,
    access: Access,
) -> Result<Claimed, SweepError> {
    dir::claim(dir, manifest)?;
    let owned: Vec<usize> = (0..manifest.sweep.batches())
        .filter(|&b| options.shard.owns(b))
        .collect();
    let mut checked = dir::check(dir, manifest)?;
    // Without --resume, a run (or shard) starts only where none of its own batches has a
    // part file yet; the other shards' parts are theirs.
    let own_files = owned
        .iter()
        .filter(|b| {
            checked.present.contains(b) || checked.problems.iter().any(|p| p.batch == Some(**b))
        })
        .count();
    // The same sweep asked again of its finished share answers from its parts.
    let finished = checked.problems.is_empty() && owned.iter().all(|b| checked.present.contains(b));
    if !options.resume && own_files > 0 && !finished {
        return Err(SweepError::Exists {
            dir: dir.to_path_buf(),
            present: own_files,
            owned: owned.len(),
        });
    }
    let mut repaired = Vec::new();
    if options.repair {
        // A shard repairs its own batches; a run alone every part.
        let (mine, others): (Vec<_>, Vec<_>) = checked.problems.into_iter().partition(|p| {
            access == Access::Alone || p.batch.is_some_and(|b| options.shard.owns(b))
        });
        for p in mine {
            std::fs::remove_file(&p.path).map_err(|source| SweepError::Io {
                path: p.path.clone(),
                source,
            })?;
            repaired.push(p.to_string());
        }
        checked.problems = others;
    }
    if !checked.problems.is_empty() {
        return Err(SweepError::Parts {
            dir: dir.to_path_buf(),
            problems: checked.problems,
            repairable: !options.repair,
        });
    }
    if options.resume && access == Access::Alone {
        remove_stale_temporaries(dir);
    }
    let (present, todo): (Vec<usize>, Vec<usize>) =
        owned.iter().partition(|b| checked.present.contains(b));
    Ok(Claimed {
        todo,
        present: present.len(),
        repaired,
    })
}

/// What the loop over a run's parts did.
struct Evaluated {
    written: usize,
    /// Designs evaluated (on every event).
    designs: usize,
    /// Reference designs evaluated (on every event).
    references: usize,
    evaluate_seconds: f64,
    backend: String,
    backend_batches: usize,
    largest_batch_pairs: usize,
}

/// Evaluates batches `todo` of `file` on `backend`, consecutive parts gathered into the
/// backend's preferred batch, and writes each part into `dir` as it comes (on a writer
/// thread, so that the backend goes on meanwhile).
fn evaluate_parts(
    file: &SweepFile,
    backend: &mut dyn Backend,
    dir: &Path,
    manifest: &Manifest,
    todo: &[usize],
    progress: &dyn Progress,
) -> Result<Evaluated, SweepError> {
    let spec = &file.spec;
    // A Latin hypercube is one whole (its strata are permutations over every point); the
    // other samplers give each batch's designs alone.
    let all = (spec.sampler == sample::Sampler::Lhs).then(|| designs(spec));
    let total: usize = todo.iter().map(|&b| spec.batch_range(b).len()).sum();
    progress.update(0, total as u64);
    let source = Source::of(backend);
    let gathered = backend.preferred_pairs().unwrap_or(0);
    let mut out = Evaluated {
        written: 0,
        designs: 0,
        references: 0,
        evaluate_seconds: 0.0,
        backend: source.backend.clone(),
        backend_batches: 0,
        largest_batch_pairs: 0,
    };
    let space = &file.scenario.params.design;
    let mut references = spec.reference.map(relative::Cache::new);
    let (send, receive) = mpsc::sync_channel::<Part>(1);
    out.written = std::thread::scope(|scope| -> Result<usize, SweepError> {
        let writer = scope.spawn(|| write_parts(file, dir, manifest, &source, receive));
        let mut failure = None;
        let models: Vec<&Model> = file.models.iter().collect();
        for group in gather(todo, |b| spec.batch_range(b).len(), models.len(), gathered) {
            // The designs of the group's parts, part after part, then the reference on each
            // of their cars not evaluated yet: one backend batch of designs x events pairs.
            let mut batch: Vec<Design> = Vec::new();
            let mut sizes = Vec::with_capacity(group.len());
            for &b in &group {
                let range = spec.batch_range(b);
                sizes.push(range.len());
                match &all {
                    Some(all) => batch.extend_from_slice(&all[range]),
                    None => batch.extend(designs_in(spec, range)),
                }
            }
            let designs = batch.len();
            let missing = match &references {
                Some(cache) => cache.missing(space, &batch),
                None => Vec::new(),
            };
            batch.extend_from_slice(&missing);
            let inner = Within {
                outer: progress,
                done: out.designs,
                size: designs,
                total,
            };
            out.backend_batches += 1;
            out.largest_batch_pairs = out.largest_batch_pairs.max(batch.len() * models.len());
            let t = Instant::now();
            let result = backend.evaluate_events(&models, &batch, &inner);
            out.evaluate_seconds += t.elapsed().as_secs_f64();
            let mut by_event = match result {
                Ok(by_event) => by_event,
                Err(err) => {
                    failure = Some(SweepError::Backend(err));
                    break;
                }
            };
            let reference = references.as_mut().map(|cache| {
                let evals: Vec<&[Evaluation]> = by_event.iter().map(|e| &e[designs..]).collect();
                cache.learn(&missing, &evals, &models);
                cache.take(&batch[..designs], models.len())
            });
            for evals in &mut by_event {
                evals.truncate(designs);
            }
            if !send_parts(&send, &group, &sizes, &by_event, reference.as_deref()) {
                // The writer stopped: its error is returned below.
                break;
            }
            out.designs += designs;
            out.references += missing.len();
            progress.update(out.designs as u64, total as u64);
        }
        drop(send);
        let written = writer.join().expect("the part writer does not panic");
        match failure {
            Some(err) => Err(err),
            None => written,
        }
    })?;
    Ok(out)
}

/// Removes the temporary files of parts that a killed run left behind (only where one
/// process owns the directory: another shard's part in flight looks the same).
fn remove_stale_temporaries(dir: &Path) {
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            let name = e.file_name();
            let name = name.to_string_lossy();
            if name.starts_with(".part-") && name.contains(".parquet.tmp-") {
                let _ = std::fs::remove_file(e.path());
            }
        }
    }
}

/// The batches `todo` in groups of consecutive ones (in `todo`'s order), each group one
/// backend batch: parts are gathered until their designs times `events` reach `pairs`, so a
/// GPU sees its preferred batch whatever the part size (each part is still written alone).
/// `pairs` 0 leaves every part its own batch.
fn gather(
    todo: &[usize],
    size: impl Fn(usize) -> usize,
    events: usize,
    pairs: usize,
) -> Vec<Vec<usize>> {
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut held = 0;
    for &b in todo {
        match groups.last_mut() {
            Some(g) if held * events < pairs => g.push(b),
            _ => {
                groups.push(vec![b]);
                held = 0;
            }
        }
        held += size(b);
    }
    groups
}

/// The manifest of the sweep in `dir` and the batches whose parts are present, once every
/// part file there has passed its checks (any that fails refuses the directory, naming it).
pub fn verified(dir: &Path) -> Result<(Manifest, std::collections::BTreeSet<usize>), SweepError> {
    if !dir.is_dir() {
        return Err(SweepError::NotADirectory {
            path: dir.to_path_buf(),
        });
    }
    let manifest = Manifest::read(dir)?;
    let checked = dir::check(dir, &manifest)?;
    if !checked.problems.is_empty() {
        return Err(SweepError::Parts {
            dir: dir.to_path_buf(),
            problems: checked.problems,
            repairable: true,
        });
    }
    Ok((manifest, checked.present))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_are_gathered_into_batches_of_the_preferred_pairs() {
        let todo = [0, 2, 3, 5, 6, 9];
        let size = |b: usize| if b == 9 { 10 } else { 100 };
        // 4 events: 100 designs are 400 pairs; 1,000 pairs take three parts.
        assert_eq!(
            gather(&todo, size, 4, 1000),
            vec![vec![0, 2, 3], vec![5, 6, 9]]
        );
        assert_eq!(gather(&todo, size, 4, 400), todo.map(|b| vec![b]).to_vec());
        // No preference: every part alone.
        assert_eq!(gather(&todo, size, 4, 0), todo.map(|b| vec![b]).to_vec());
        assert_eq!(gather(&todo, size, 1, 1 << 20), vec![todo.to_vec()]);
        assert!(gather(&[], size, 4, 1000).is_empty());
    }

    #[test]
    fn uniform_designs_are_seeded_and_inside_the_box() {
        let s = DesignSpace::default();
        let a = sample::uniform_log(&s, 100, 7);
        assert_eq!(a, sample::uniform_log(&s, 100, 7));
        assert_ne!(a, sample::uniform_log(&s, 100, 8));
        for d in &a {
            for &k in d.k() {
                assert!(k >= s.bounds[0] && k <= s.bounds[1]);
            }
        }
    }
}
