//! The results store: a directory of Parquet part files, one per finished batch, whose columns
//! are a few key columns (a sweep's event, an optimizer's generation) followed by the
//! flattened fields of [`ResultRow`](crate::run::row::ResultRow). pandas, polars and DuckDB
//! read it as it is (`read_parquet('DIR/*.parquet')`).
//!
//! A part is written to a temporary name, flushed to disk and renamed into place, so a crash
//! or `kill -9` loses at most the part in flight and every `part-*.parquet` present is
//! complete.
//!
//! Every part's checksum is recorded when it is committed and checked by every reader
//! ([`checksum`]), so a damaged part is refused by name, never read.
//!
//! Rooms: [`schema`] (the columns, declared by the row type), [`table`] (columns in memory),
//! `fill` (rows into a table), `leaves` (the serde walk of a row both use), [`parquet`]
//! (part files and their footers), [`checksum`], [`names`] (the column names), `csv` and
//! `cell` (a cell and a column's type, which the others share).

mod cell;
pub mod checksum;
mod csv;
mod fill;
mod leaves;
pub mod names;
pub mod parquet;
pub mod schema;
pub mod table;

use std::fs;
use std::path::{Path, PathBuf};

pub use self::parquet::{Footer, examine, read_footer};
pub use checksum::Damage;
pub use schema::{ColType, Column, Layout};
pub use table::{Cell, MissingColumn, Table, Values};

/// Why the store could not be written or read; every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A table the store could not write (the program's failure, not the input's).
    #[error("{}: {message}", path.display())]
    Format { path: PathBuf, message: String },
    /// A part file that is not whole, or cannot be proven so.
    #[error("{}: {why}", path.display())]
    Damaged { path: PathBuf, why: Damage },
    /// A whole part file that is not one this layout reads (other columns or types).
    #[error("{}: {message}", path.display())]
    Foreign { path: PathBuf, message: String },
}

impl StoreError {
    /// Whether the error is the directory's content (a damaged or foreign part: exit 2), not
    /// the machine's (I/O, a table that does not write: exit 1).
    pub fn is_input(&self) -> bool {
        matches!(
            self,
            StoreError::Damaged { .. } | StoreError::Foreign { .. }
        )
    }

    /// The part file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            StoreError::Io { path, .. }
            | StoreError::Format { path, .. }
            | StoreError::Damaged { path, .. }
            | StoreError::Foreign { path, .. } => path,
        }
    }

    /// Why, without the path.
    pub fn why(&self) -> String {
        match self {
            StoreError::Io { source, .. } => source.to_string(),
            StoreError::Format { message, .. } | StoreError::Foreign { message, .. } => {
                message.clone()
            }
            StoreError::Damaged { why, .. } => why.to_string(),
        }
    }
}

/// The complete part files of `dir` (`part-*.parquet`), in name order.
pub fn parts(dir: &Path) -> Result<Vec<PathBuf>, StoreError> {
    let entries = fs::read_dir(dir).map_err(|source| StoreError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("part-") && n.ends_with(".parquet"))
        })
        .collect();
    out.sort();
    Ok(out)
}

/// Rows and directories for the store's tests.
#[cfg(test)]
mod testing {
    use std::path::PathBuf;

    use super::Cell;
    use crate::backend::{Backend, CpuBackend, NoProgress, Precision};
    use crate::model::{Design, Model};
    use crate::run::row::{ResultRow, Source};

    /// A fresh empty directory for test `name`.
    pub fn dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("silentblock-store-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    /// Rows of real evaluations, a diverged one among them, with keys (a u64, a string).
    pub fn rows() -> Vec<(Vec<Cell>, ResultRow)> {
        let model = Model::paper();
        let space = &model.params.design;
        let mut designs = crate::search::sample::uniform_log(space, 5, 2);
        // A candidate whose event diverges: absurdly stiff, so RK4 at dt blows up.
        designs.push(Design::unchecked([1e13; 5]));
        let mut cpu = CpuBackend::new(Precision::F64);
        let evals = cpu.evaluate(&model, &designs, &NoProgress).unwrap();
        assert!(
            evals.iter().any(|e| e.dynamic.outputs().is_none()),
            "one diverges"
        );
        let source = Source::of(&cpu);
        evals
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let keys = vec![
                    Cell::U64(Some(i as u64 % 2)),
                    Cell::Str(Some(format!("k{i}"))),
                ];
                (keys, ResultRow::new(i as u64, e, space, &source))
            })
            .collect()
    }
}
