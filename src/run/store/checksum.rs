//! Every part proven whole before it is read: when a part is committed, the xxHash64 of its
//! bytes and its length go to a sidecar, `DIR/_checksums/part-NNNNNN.parquet.xxh64`, renamed
//! into place before the part is (so a part present always has its sidecar); every reader
//! reads the part's bytes once, checks them against the sidecar and parses only those bytes.
//!
//! A part without a sidecar (written before checksums, or its sidecar lost) cannot be proven
//! whole and is refused like a damaged one: a sweep's `--resume --repair` computes it anew.

use std::fmt;
use std::hash::Hasher;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use twox_hash::XxHash64;

use super::StoreError;
use crate::files::{Durability, replace_file};

/// The folder of the sidecars in a results directory (a leading `_`, so dataset readers skip
/// it).
pub const DIR: &str = "_checksums";

/// The checksum of a part file as committed: its xxHash64 (seed 0) and its length.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sum {
    pub xxh64: u64,
    pub len: u64,
}

impl Sum {
    /// The checksum of `bytes`.
    pub fn of(bytes: &[u8]) -> Self {
        let mut h = XxHash64::with_seed(0);
        h.write(bytes);
        Sum {
            xxh64: h.finish(),
            len: bytes.len() as u64,
        }
    }

    /// The sidecar's text: `xxh64 HEX16 LEN`.
    fn text(&self) -> String {
        format!("xxh64 {:016x} {}\n", self.xxh64, self.len)
    }

    fn parse(text: &str) -> Option<Self> {
        let mut words = text.strip_suffix('\n')?.split(' ');
        let (tag, hex, len) = (words.next()?, words.next()?, words.next()?);
        // Exactly as written (lower-case hex, digits only), so that no flipped bit reads as
        // the same sum.
        let lower_hex = |t: &str| t.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'));
        let digits = |t: &str| !t.is_empty() && t.bytes().all(|b| b.is_ascii_digit());
        if tag != "xxh64"
            || hex.len() != 16
            || !lower_hex(hex)
            || !digits(len)
            || words.next().is_some()
        {
            return None;
        }
        Some(Sum {
            xxh64: u64::from_str_radix(hex, 16).ok()?,
            len: len.parse().ok()?,
        })
    }
}

impl fmt::Display for Sum {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "xxh64 {:016x} of {} bytes", self.xxh64, self.len)
    }
}

/// Why a part file is not whole, or cannot be proven so.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum Damage {
    #[error("empty file")]
    Empty,
    #[error(
        "no checksum recorded ({DIR}/{sidecar}): written by a version before checksums, or its checksum was lost, so it cannot be proven whole"
    )]
    NoChecksum { sidecar: String },
    #[error("its checksum file {DIR}/{sidecar} is damaged")]
    BadChecksumFile { sidecar: String },
    #[error("damaged: {found} where {written} were committed")]
    Mismatch { written: Sum, found: Sum },
    #[error("unreadable: {0}")]
    Unreadable(String),
}

/// The sidecar of part `path`.
pub fn sidecar(path: &Path) -> PathBuf {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    path.with_file_name(DIR).join(format!("{name}.xxh64"))
}

/// Records `sum` as the checksum of part `path` (atomically, through a temporary sibling).
pub fn record(path: &Path, sum: Sum, durability: Durability) -> Result<(), StoreError> {
    let side = sidecar(path);
    let io = |source| StoreError::Io {
        path: side.clone(),
        source,
    };
    std::fs::create_dir_all(side.parent().expect("a sidecar has a folder")).map_err(io)?;
    replace_file(&side, sum.text().as_bytes(), durability).map_err(io)
}

/// The bytes of part `path`, once they match the checksum recorded when it was committed.
pub fn read_verified(path: &Path) -> Result<bytes::Bytes, StoreError> {
    let bytes = read(path)?;
    verify(path, &bytes)?;
    Ok(bytes::Bytes::from(bytes))
}

/// The bytes of part `path`, unchecked.
pub fn read(path: &Path) -> Result<Vec<u8>, StoreError> {
    std::fs::read(path).map_err(|source| StoreError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Whether `bytes`, read from part `path`, are what its sidecar says was committed.
pub fn verify(path: &Path, bytes: &[u8]) -> Result<(), StoreError> {
    let damaged = |why| StoreError::Damaged {
        path: path.to_path_buf(),
        why,
    };
    if bytes.is_empty() {
        return Err(damaged(Damage::Empty));
    }
    let side = sidecar(path);
    let name = || {
        side.file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned()
    };
    let text = match std::fs::read(&side) {
        Ok(t) => t,
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(damaged(Damage::NoChecksum { sidecar: name() }));
        }
        Err(source) => {
            return Err(StoreError::Io {
                path: side.clone(),
                source,
            });
        }
    };
    let written = std::str::from_utf8(&text)
        .ok()
        .and_then(Sum::parse)
        .ok_or_else(|| damaged(Damage::BadChecksumFile { sidecar: name() }))?;
    let found = Sum::of(bytes);
    if found != written {
        return Err(damaged(Damage::Mismatch { written, found }));
    }
    Ok(())
}

/// A writer that hashes what goes through it, for a part's checksum as it is written.
pub struct Hashing<W> {
    inner: W,
    hasher: XxHash64,
    len: u64,
}

impl<W: Write> Hashing<W> {
    pub fn new(inner: W) -> Self {
        Hashing {
            inner,
            hasher: XxHash64::with_seed(0),
            len: 0,
        }
    }

    /// The inner writer and the checksum of everything written.
    pub fn finish(self) -> (W, Sum) {
        let sum = Sum {
            xxh64: self.hasher.finish(),
            len: self.len,
        };
        (self.inner, sum)
    }
}

impl<W: Write> Write for Hashing<W> {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.inner.write(buf)?;
        self.hasher.write(&buf[..n]);
        self.len += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.inner.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sum_reads_back_from_its_text_and_nothing_else_does() {
        let s = Sum::of(b"a part's bytes");
        assert_eq!(Sum::parse(&s.text()), Some(s));
        assert_eq!(s.len, 14);
        for bad in [
            "",
            "xxh64 0123 14\n",
            "xxh64 0123456789abcdeg 14\n",
            "crc32 0123456789abcdef 14\n",
            "xxh64 0123456789abcdef 14",
            "xxh64 0123456789abcdef 14 x\n",
            "xxh64 0123456789ABCDEF 14\n",
            "xxh64 0123456789abcdef +14\n",
        ] {
            assert_eq!(Sum::parse(bad), None, "{bad:?}");
        }
        // The streaming hash is the hash of the whole.
        let mut w = Hashing::new(Vec::new());
        w.write_all(b"a part's ").unwrap();
        w.write_all(b"bytes").unwrap();
        let (bytes, sum) = w.finish();
        assert_eq!((bytes.as_slice(), sum), (&b"a part's bytes"[..], s));
    }

    #[test]
    fn the_sidecar_sits_in_the_checksums_folder() {
        assert_eq!(
            sidecar(Path::new("/r/out/part-000003.parquet")),
            Path::new("/r/out/_checksums/part-000003.parquet.xxh64")
        );
    }
}
