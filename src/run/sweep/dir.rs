//! A sweep's results directory holds one sweep, whole: its manifest is claimed atomically
//! (the first run or shard writes it, every later one compares), a directory with parts and
//! no manifest is refused, and every part proves whose it is before a run resumes or a
//! summary reads it: readable, written for this manifest, numbered within the sweep, holding
//! the rows of its own batch and no other.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use super::{MANIFEST, Manifest, SweepError, SweepSpec};
use crate::run::parts;
use crate::run::store::{self, Footer, names};

/// The key-value metadata under which a part embeds its sweep's manifest.
pub const MANIFEST_KEY: &str = "silentblock.manifest";

/// Refuses `dir` when it exists and is not a directory; creates it otherwise.
pub fn create(dir: &Path) -> Result<(), SweepError> {
    if dir.exists() && !dir.is_dir() {
        return Err(SweepError::NotADirectory {
            path: dir.to_path_buf(),
        });
    }
    std::fs::create_dir_all(dir).map_err(|source| SweepError::Io {
        path: dir.to_path_buf(),
        source,
    })
}

/// Makes `manifest` the directory's: written when there is none (atomically, so that of two
/// runs starting together exactly one writes it), else compared with the one there. A
/// directory that holds parts but no manifest is refused.
pub fn claim(dir: &Path, manifest: &Manifest) -> Result<(), SweepError> {
    let path = dir.join(MANIFEST);
    let io = |source| SweepError::Io {
        path: path.clone(),
        source,
    };
    if !path.exists() {
        let orphans = parts::candidates(dir)?;
        if !orphans.is_empty() {
            return Err(SweepError::Orphans {
                dir: dir.to_path_buf(),
                parts: orphans.len(),
            });
        }
        let text = serde_json::to_string_pretty(manifest).expect("a manifest serializes");
        if create_new(&path, text.as_bytes()).map_err(io)? {
            return Ok(());
        }
        // Another run wrote it first: compare with it, as with any manifest present.
    }
    let held = Manifest::read(dir)?;
    let differences = held.differences(manifest);
    if differences.is_empty() {
        Ok(())
    } else {
        Err(SweepError::Refused {
            dir: dir.to_path_buf(),
            differences,
        })
    }
}

/// Writes `bytes` to `path` only if no file is there, whole or not at all: false when one
/// was. The bytes go to a temporary sibling first, then are hard-linked into place, which
/// fails if the target exists.
fn create_new(path: &Path, bytes: &[u8]) -> std::io::Result<bool> {
    let tmp = crate::files::temp_sibling(path, "")?;
    std::fs::write(&tmp, bytes)?;
    std::fs::File::open(&tmp)?.sync_all()?;
    let linked = std::fs::hard_link(&tmp, path);
    let _ = std::fs::remove_file(&tmp);
    match linked {
        Ok(()) => Ok(true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => Ok(false),
        Err(e) => Err(e),
    }
}

/// What is wrong with one part file.
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    pub path: PathBuf,
    /// Its batch number, when its name gives one within the sweep.
    pub batch: Option<usize>,
    pub why: String,
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = self.path.file_name().unwrap_or_default().to_string_lossy();
        write!(f, "{name}: {}", self.why)
    }
}

/// The parts of a directory as checked against its manifest.
#[derive(Clone, Debug, Default)]
pub struct Checked {
    /// Batches whose part is present and sound.
    pub present: BTreeSet<usize>,
    /// Every other part file.
    pub problems: Vec<Problem>,
}

/// Checks every part file of `dir` against `manifest` by its footer (see the module doc).
pub fn check(dir: &Path, manifest: &Manifest) -> Result<Checked, SweepError> {
    let spec = &manifest.sweep;
    let files = parts::candidates(dir)?;
    let mut out = Checked::default();
    for path in files {
        let batch = parts::number_of(&path).filter(|&b| b < manifest.batches);
        match problem_of(&path, manifest, spec)? {
            Ok(b) => {
                out.present.insert(b);
            }
            Err(why) => out.problems.push(Problem { path, batch, why }),
        }
    }
    Ok(out)
}

/// The batch of a sound part, or why it is not one; Err: an I/O error (the machine's, not
/// the part's).
fn problem_of(
    path: &Path,
    manifest: &Manifest,
    spec: &SweepSpec,
) -> Result<Result<usize, String>, SweepError> {
    let Some(b) = parts::number_of(path) else {
        return Ok(Err("not a part's name (part-NNNNNN.parquet)".into()));
    };
    if b >= manifest.batches {
        return Ok(Err(format!(
            "batch {b} is outside this sweep's {} batches (0..={})",
            manifest.batches,
            manifest.batches.saturating_sub(1)
        )));
    }
    // Whose the part is first, then whether it is whole: a copy of another sweep's part is
    // named as such.
    let (footer, whole) = match store::examine(path, &[names::INDEX, names::EVENT]) {
        Ok(f) => f,
        Err(e) if e.is_input() => return Ok(Err(e.why())),
        Err(e) => return Err(e.into()),
    };
    if let Err(why) = identity(&footer, b, manifest, spec) {
        return Ok(Err(why));
    }
    Ok(whole.map(|()| b).map_err(|e| e.why()))
}

/// Whether `footer` is that of batch `b` of this sweep.
fn identity(
    footer: &Footer,
    b: usize,
    manifest: &Manifest,
    spec: &SweepSpec,
) -> Result<(), String> {
    let embedded = footer
        .metadata
        .get(MANIFEST_KEY)
        .ok_or("carries no sweep manifest: not a part of a sweep")?;
    let theirs: Manifest = serde_json::from_str(embedded)
        .map_err(|e| format!("its embedded manifest does not read: {e}"))?;
    let differences = theirs.differences_as(manifest, ["in the part", "in the directory"]);
    if !differences.is_empty() {
        return Err(format!(
            "belongs to another sweep ({})",
            differences.join("; ")
        ));
    }
    let range = spec.batch_range(b);
    let events = spec.events.len();
    let want = (range.len() * events) as u64;
    if footer.rows != want {
        return Err(format!(
            "holds {} rows where batch {b} has {want} (truncated or not this batch's)",
            footer.rows
        ));
    }
    let index = footer.ranges.get(names::INDEX).copied();
    let wanted = [range.start as u64, range.end as u64 - 1];
    if index != Some(wanted) {
        let held = index.map_or("no sample".to_string(), |[lo, hi]| {
            let of = lo as usize / spec.batch.max(1);
            format!("samples {lo}..={hi} (batch {of}'s)")
        });
        return Err(format!(
            "holds {held} where batch {b} is samples {}..={}: a copy of another part",
            wanted[0], wanted[1]
        ));
    }
    if footer.ranges.get(names::EVENT).copied() != Some([0, events as u64 - 1]) {
        return Err(format!("does not hold all {events} events of its designs"));
    }
    Ok(())
}
