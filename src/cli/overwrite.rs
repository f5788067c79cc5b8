//! `--overwrite`: a results directory emptied of this program's own files before a run starts
//! anew there, under the directory's lock. Only what a sweep, an optimize run or their reports
//! write is removed (the manifest, checkpoint, parts, checksums, reports, figures, explorer,
//! their temporaries, and the runs nested in it: a progressive study's linear twin, a
//! comparison's methods); any other file stays where it is, and so do the lock files.

use std::io;
use std::path::{Path, PathBuf};

use crate::report::{self, explore};
use crate::run::lock::{self, Access, DirLock, LockError};
use crate::run::optimize::{CHECKPOINT, COMPARISON, Method, RESULT, progression};
use crate::run::store::checksum;
use crate::run::sweep::MANIFEST;

/// The files of a results directory that are this program's, by name.
const FILES: [&str; 6] = [
    MANIFEST,
    CHECKPOINT,
    RESULT,
    report::SUMMARY,
    report::RESULTS_CSV,
    COMPARISON,
];

/// The folders of a results directory that are this program's, whole.
const FOLDERS: [&str; 3] = [checksum::DIR, report::PLOTS, explore::FOLDER];

/// Whether `name` is one of this program's files in a results directory (not a folder).
fn owned_file(name: &str) -> bool {
    FILES.contains(&name) || crate::run::parts::number_of(Path::new(name)).is_some()
}

/// Whether `name` is a temporary sibling of one of this program's files or folders
/// (`.{name}.tmp-{pid}-{n}{suffix}`, see [`crate::files::temp_sibling`]).
fn owned_temporary(name: &str) -> bool {
    name.strip_prefix('.')
        .and_then(|rest| rest.split_once(".tmp-"))
        .is_some_and(|(of, _)| owned_file(of) || FOLDERS.contains(&of))
}

/// The runs a results directory may hold inside it, by folder name.
fn nested(name: &str) -> bool {
    let twin = progression::twin_dir(Path::new(""));
    Path::new(name) == twin || Method::ALL.iter().any(|m| m.name() == name)
}

/// Removes this program's files from `dir` (whose lock the caller holds), and from the runs
/// nested in it (each under its own lock, removed once empty); returns what was removed.
pub fn clear(dir: &Path) -> Result<Vec<PathBuf>, OverwriteError> {
    let mut removed = Vec::new();
    let entries = std::fs::read_dir(dir).map_err(|e| OverwriteError::io(dir, e))?;
    let mut paths: Vec<(PathBuf, bool)> = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| OverwriteError::io(dir, e))?;
        let kind = entry
            .file_type()
            .map_err(|e| OverwriteError::io(&entry.path(), e))?;
        paths.push((entry.path(), kind.is_dir()));
    }
    paths.sort();
    for (path, is_dir) in paths {
        let name = path.file_name().unwrap_or_default().to_string_lossy();
        let io = |e| OverwriteError::io(&path, e);
        if is_dir && FOLDERS.contains(&name.as_ref()) {
            std::fs::remove_dir_all(&path).map_err(io)?;
        } else if is_dir && nested(&name) {
            let lock = DirLock::acquire(&path, Access::Alone)?;
            removed.extend(clear(&path)?);
            drop(lock);
            remove_if_only_the_lock(&path).map_err(io)?;
        } else if !is_dir && (owned_file(&name) || owned_temporary(&name)) {
            std::fs::remove_file(&path).map_err(io)?;
        } else {
            continue;
        }
        removed.push(path);
    }
    Ok(removed)
}

/// Creates `dir` where it is missing, locks it and removes this program's files from it;
/// the lock, held.
pub fn emptied(dir: &Path) -> Result<DirLock, OverwriteError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OverwriteError::NotADirectory(dir.to_path_buf()));
    }
    std::fs::create_dir_all(dir).map_err(|e| OverwriteError::io(dir, e))?;
    let lock = DirLock::acquire(dir, Access::Alone)?;
    clear(dir)?;
    Ok(lock)
}

/// Removes folder `dir` where nothing but its lock file is left in it.
fn remove_if_only_the_lock(dir: &Path) -> io::Result<()> {
    let left: Vec<_> = std::fs::read_dir(dir)?.collect::<Result<_, _>>()?;
    if left.iter().all(|e| e.file_name() == lock::LOCK) {
        for e in left {
            std::fs::remove_file(e.path())?;
        }
        std::fs::remove_dir(dir)?;
    }
    Ok(())
}

/// Why a directory could not be emptied of this program's files.
#[derive(Debug, thiserror::Error)]
pub enum OverwriteError {
    #[error("{}: --overwrite: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: io::Error,
    },
    #[error("{}: is not a directory (--out names a results directory)", .0.display())]
    NotADirectory(PathBuf),
    #[error(transparent)]
    Lock(#[from] LockError),
}

impl OverwriteError {
    fn io(path: &Path, source: io::Error) -> Self {
        OverwriteError::Io {
            path: path.to_path_buf(),
            source,
        }
    }

    /// Whether the error is the user's to fix (an --out that is a file, a run in use by
    /// another process).
    pub fn is_input(&self) -> bool {
        match self {
            OverwriteError::Io { .. } => false,
            OverwriteError::NotADirectory(_) => true,
            OverwriteError::Lock(e) => e.is_input(),
        }
    }
}

impl From<OverwriteError> for super::CliError {
    fn from(e: OverwriteError) -> Self {
        let input = e.is_input();
        Self::of(e, input)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_programs_files_are_named_its_own() {
        for own in [
            "_manifest.json",
            "_checkpoint.json",
            "_result.json",
            "_summary.json",
            "part-000003.parquet",
            ".part-000003.parquet.tmp-12-0",
            "._result.json.tmp-7-1",
        ] {
            assert!(
                owned_file(own) || owned_temporary(own),
                "{own} is the program's"
            );
        }
        for foreign in [
            "notes.txt",
            "part-3.parquet",
            "my.parquet",
            ".notes.txt.tmp-1-0",
            "_lock",
            ".hidden",
        ] {
            assert!(
                !owned_file(foreign) && !owned_temporary(foreign),
                "{foreign} is not the program's"
            );
        }
        assert!(nested("linear") && nested("nsga2") && !nested("mine"));
    }

    #[test]
    fn clear_leaves_foreign_files_and_removes_nested_runs() {
        let d = std::env::temp_dir().join(format!("silentblock-overwrite-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        for sub in ["_plots", "linear/_plots", "mine", "cmaes"] {
            std::fs::create_dir_all(d.join(sub)).unwrap();
        }
        for f in [
            "_result.json",
            "part-000000.parquet",
            "_plots/front.png",
            "linear/_checkpoint.json",
            "linear/part-000000.parquet",
            "cmaes/notes.txt",
            "mine/part-000000.parquet",
            "notes.txt",
        ] {
            std::fs::write(d.join(f), b"x").unwrap();
        }
        let held = DirLock::acquire(&d, Access::Alone).unwrap();
        clear(&d).unwrap();
        for gone in ["_result.json", "part-000000.parquet", "_plots", "linear"] {
            assert!(!d.join(gone).exists(), "{gone} left");
        }
        for kept in [
            "notes.txt",
            "mine/part-000000.parquet",
            "cmaes/notes.txt",
            "_lock",
        ] {
            assert!(d.join(kept).exists(), "{kept} removed");
        }
        drop(held);
        std::fs::remove_dir_all(&d).unwrap();
    }
}
