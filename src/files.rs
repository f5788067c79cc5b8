//! Files that survive a crash: a file is replaced through a temporary sibling and a rename,
//! so a killed run never leaves a half-written one. Used by the run layer (parts, manifests,
//! checkpoints) and by reports (plots, traces) alike.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Writes `bytes` to `path` atomically: the bytes go to a temporary sibling file (same
/// directory, named `.{file}.tmp-{pid}-{n}`), which is flushed to disk and then renamed over
/// the target, so an interrupted run never leaves a half-written file. On error the temporary
/// file is removed; nothing else is created (the directory must exist).
pub fn atomic_write(path: &Path, bytes: &[u8]) -> io::Result<()> {
    replace_file(path, bytes, Durability::Synced)
}

/// How far a replaced file is safe.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Durability {
    /// Flushed to disk before the rename: survives a power loss.
    Synced,
    /// Renamed into place without a flush: survives a killed process (the kernel writes the
    /// page cache out), not a power loss; for files replaced many times a second.
    Renamed,
}

/// Writes `bytes` to `path` through a temporary sibling and a rename, as [`atomic_write`],
/// flushing first only when `durability` asks for it.
pub fn replace_file(path: &Path, bytes: &[u8], durability: Durability) -> io::Result<()> {
    let tmp = temp_sibling(path, "")?;
    let result = (|| {
        let mut file = fs::File::create(&tmp)?;
        file.write_all(bytes)?;
        if durability == Durability::Synced {
            file.sync_all()?;
        }
        drop(file);
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// A fresh temporary path next to `path`: `.{file}.tmp-{pid}-{n}{suffix}`, unique within this
/// process (`n` counts up) and across processes (`pid`). `suffix` lets a caller keep an
/// extension that a writer dispatches on (e.g. `.png`).
pub fn temp_sibling(path: &Path, suffix: &str) -> io::Result<PathBuf> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let name = path.file_name().ok_or_else(|| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("{}: not a file path", path.display()),
        )
    })?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp_name = format!(
        ".{}.tmp-{}-{}{}",
        name.to_string_lossy(),
        std::process::id(),
        n,
        suffix
    );
    Ok(path.with_file_name(tmp_name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_leaves_no_temp() {
        let dir = std::env::temp_dir().join(format!("silentblock-atomic-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.txt");
        atomic_write(&target, b"first").unwrap();
        atomic_write(&target, b"second").unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"second");
        let names: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("out.txt")]);
        // A missing directory is an error and creates nothing.
        assert!(atomic_write(&dir.join("missing").join("x.txt"), b"x").is_err());
        assert!(!dir.join("missing").exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temp_sibling_is_hidden_and_unique() {
        let a = temp_sibling(Path::new("/some/dir/plot.png"), ".png").unwrap();
        let b = temp_sibling(Path::new("/some/dir/plot.png"), ".png").unwrap();
        assert_ne!(a, b);
        assert_eq!(a.parent(), Some(Path::new("/some/dir")));
        let name = a.file_name().unwrap().to_str().unwrap();
        assert!(name.starts_with(".plot.png.tmp-"), "{name}");
        assert!(name.ends_with(".png"));
        assert!(temp_sibling(Path::new("/"), "").is_err());
    }
}
