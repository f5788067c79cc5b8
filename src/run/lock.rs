//! One writer per results directory: an OS file lock (`flock`) on `DIR/_lock`, which the
//! kernel releases when its process ends, `kill -9` included, so a dead run never leaves a
//! stale lock behind.
//!
//! A run holds the lock alone. The shards of one sweep (`--shard I/N`, e.g. the tasks of a
//! Slurm job array over a shared directory) hold it together, each shard holding its own
//! `_lock.shard-I-of-N` alone; whether two shards are of the same sweep is the manifest's to
//! say. Within one process a lock is reentrant, so a command that holds it can call library
//! functions that take it again. The lock files begin with `_`, so dataset readers (pyarrow,
//! pandas, DuckDB globs of `*.parquet`) skip them.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, Weak};

/// The lock file's name in a results directory.
pub const LOCK: &str = "_lock";

/// How a run shares its directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    /// The run is the directory's only writer (and reader).
    Alone,
    /// Shard `index` of `count` of one sweep, beside the other shards of that sweep.
    Shard { index: usize, count: usize },
}

impl Access {
    fn describe(self) -> String {
        match self {
            Access::Alone => "a run".into(),
            Access::Shard { index, count } => format!("shard {index}/{count}"),
        }
    }
}

/// Why a directory could not be locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error(
        "{}: in use by {}; one run writes a results directory at a time (wait for it to end, or use another --out)",
        dir.display(),
        holders.join("; ")
    )]
    Busy { dir: PathBuf, holders: Vec<String> },
}

impl LockError {
    /// Whether the error is the user's to fix (the directory is another run's: exit 2), not
    /// the machine's (the lock file could not be created or locked: exit 1).
    pub fn is_input(&self) -> bool {
        matches!(self, LockError::Busy { .. })
    }
}

/// A held lock on a results directory; released when its last clone is dropped (or the
/// process ends).
#[derive(Clone, Debug)]
pub struct DirLock {
    held: Arc<Held>,
}

#[derive(Debug)]
struct Held {
    /// The directory, canonical.
    dir: PathBuf,
    access: Access,
    /// The open lock files: the kernel holds the locks as long as they are open.
    _files: Vec<File>,
}

/// The locks this process holds, for reentrancy.
static HELD: Mutex<Vec<Weak<Held>>> = Mutex::new(Vec::new());

impl DirLock {
    /// Locks `dir` (which must exist) for `access`, or says who holds it.
    pub fn acquire(dir: &Path, access: Access) -> Result<Self, LockError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| LockError::Io { path, source }
        };
        let key = std::fs::canonicalize(dir).map_err(io(dir))?;
        let mut held = HELD.lock().unwrap_or_else(|p| p.into_inner());
        held.retain(|w| w.strong_count() > 0);
        if let Some(h) = held.iter().filter_map(Weak::upgrade).find(|h| h.dir == key) {
            return if h.access == Access::Alone || h.access == access {
                Ok(DirLock { held: h })
            } else {
                Err(LockError::Busy {
                    dir: dir.to_path_buf(),
                    holders: vec![format!("this process, as {}", h.access.describe())],
                })
            };
        }
        let busy = || LockError::Busy {
            dir: dir.to_path_buf(),
            holders: holders(&key),
        };
        let main = key.join(LOCK);
        let files = match access {
            Access::Alone => {
                let mut f = open(&main).map_err(io(&main))?;
                if !take(&f, false).map_err(io(&main))? {
                    return Err(busy());
                }
                stamp(&mut f, access).map_err(io(&main))?;
                vec![f]
            }
            Access::Shard { index, count } => {
                let f = open(&main).map_err(io(&main))?;
                if !take(&f, true).map_err(io(&main))? {
                    return Err(busy());
                }
                let own = key.join(shard_lock_name(index, count));
                let mut g = open(&own).map_err(io(&own))?;
                if !take(&g, false).map_err(io(&own))? {
                    return Err(busy());
                }
                stamp(&mut g, access).map_err(io(&own))?;
                vec![f, g]
            }
        };
        let h = Arc::new(Held {
            dir: key,
            access,
            _files: files,
        });
        held.push(Arc::downgrade(&h));
        Ok(DirLock { held: h })
    }

    /// How this lock is held.
    pub fn access(&self) -> Access {
        self.held.access
    }
}

/// `_lock.shard-I-of-N`.
fn shard_lock_name(index: usize, count: usize) -> String {
    format!("{LOCK}.shard-{index}-of-{count}")
}

fn open(path: &Path) -> std::io::Result<File> {
    OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
}

/// Tries to lock `f` (shared or alone) without waiting: false when another holds it.
fn take(f: &File, shared: bool) -> std::io::Result<bool> {
    let r = if shared {
        f.try_lock_shared()
    } else {
        f.try_lock()
    };
    match r {
        Ok(()) => Ok(true),
        Err(TryLockError::WouldBlock) => Ok(false),
        Err(TryLockError::Error(e)) => Err(e),
    }
}

/// Writes who holds the lock into its file (only its sole holder writes it).
fn stamp(f: &mut File, access: Access) -> std::io::Result<()> {
    let command: Vec<String> = std::env::args().collect();
    f.set_len(0)?;
    f.seek(SeekFrom::Start(0))?;
    writeln!(
        f,
        "pid {} ({}): {}",
        std::process::id(),
        access.describe(),
        command.join(" ")
    )?;
    f.flush()
}

/// How many times (10 ms apart) a holder's lock file is read before it is given up on.
const STAMP_TRIES: usize = 50;

/// Who holds `dir`'s lock, as their lock files say: the sole holder, or every shard.
fn holders(dir: &Path) -> Vec<String> {
    // A holder stamps its file right after taking the lock: one found empty (or cut short)
    // is read again for a moment before it is called another process.
    let read = |path: &Path| -> Option<String> {
        for _ in 0..STAMP_TRIES {
            let mut text = String::new();
            File::open(path).ok()?.read_to_string(&mut text).ok()?;
            if text.ends_with('\n') && !text.trim().is_empty() {
                return Some(text.trim().to_string());
            }
            std::thread::sleep(std::time::Duration::from_millis(10));
        }
        None
    };
    let main = dir.join(LOCK);
    let alone = open(&main)
        .ok()
        .is_some_and(|f| matches!(take(&f, true), Ok(false)));
    if alone {
        return vec![read(&main).unwrap_or_else(|| "another process".into())];
    }
    let mut out: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with(&format!("{LOCK}.shard-"))
        })
        .filter(|e| {
            open(&e.path())
                .ok()
                .is_some_and(|f| matches!(take(&f, false), Ok(false)))
        })
        .filter_map(|e| read(&e.path()))
        .collect();
    out.sort();
    if out.is_empty() {
        out.push("another process".into());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fresh(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("silentblock-lock-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn reentrant_within_a_process_and_released_on_drop() {
        let d = fresh("reentrant");
        let a = DirLock::acquire(&d, Access::Alone).unwrap();
        let b = DirLock::acquire(&d, Access::Alone).unwrap();
        // A shard inside a run alone is covered by it.
        let c = DirLock::acquire(&d, Access::Shard { index: 0, count: 2 }).unwrap();
        assert_eq!(c.access(), Access::Alone);
        drop((a, b, c));
        let shard = DirLock::acquire(&d, Access::Shard { index: 1, count: 2 }).unwrap();
        // This process holds a shard: a run alone is refused, naming it.
        let err = DirLock::acquire(&d, Access::Alone).unwrap_err().to_string();
        assert!(err.contains("shard 1/2"), "{err}");
        drop(shard);
        DirLock::acquire(&d, Access::Alone).unwrap();
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn another_open_file_description_is_refused_with_the_holder() {
        // flock locks belong to open file descriptions: a second open of the lock file in
        // this process competes like another process would.
        let d = fresh("busy");
        let lock = DirLock::acquire(&d, Access::Alone).unwrap();
        let f = open(&d.join(LOCK)).unwrap();
        assert!(!take(&f, false).unwrap());
        assert!(!take(&f, true).unwrap());
        let who = holders(&d.canonicalize().unwrap());
        assert_eq!(who.len(), 1);
        assert!(
            who[0].starts_with(&format!("pid {} (a run)", std::process::id())),
            "{who:?}"
        );
        drop(lock);
        assert!(take(&f, false).unwrap());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
