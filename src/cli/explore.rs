//! `silentblock explore DIR`: the explorer page of a results directory, a sweep's (it holds
//! `_manifest.json`) or an optimization's (`_checkpoint.json` or `_result.json`), written to
//! `DIR/_explore/index.html` with its plotly.js and data beside it.

use std::path::{Path, PathBuf};

use serde_json::Value;

use super::CliError;
use crate::model::Model;
use crate::report::explore::{self, build};
use crate::run::lock::{Access, DirLock};
use crate::run::optimize;
use crate::run::store::Table;
use crate::run::sweep::summary::Summary;
use crate::run::sweep::{MANIFEST, Manifest};

/// The file an optimization's report goes to.
const RESULT: &str = "_result.json";

pub(super) fn run(dir: &Path, json: bool) -> Result<(), CliError> {
    if !dir.is_dir() {
        return Err(CliError::Input(format!(
            "{}: is not a directory (explore takes a results directory: a sweep's or an \
             optimize run's)",
            dir.display()
        )));
    }
    let files = if dir.join(MANIFEST).is_file() {
        let _lock = lock(dir)?;
        super::sweep::explore_dir(dir)?
    } else if optimize::checkpoint::exists(dir) || dir.join(RESULT).is_file() {
        let _lock = lock(dir)?;
        optimize_dir(dir)?
    } else {
        return Err(CliError::Input(not_results(dir)));
    };
    let page = files
        .first()
        .cloned()
        .unwrap_or_else(|| explore::index_path(dir));
    if json {
        println!("{}", serde_json::json!({ "page": page, "files": files }));
    } else {
        println!("{}", page.display());
    }
    Ok(())
}

/// Why `dir` is refused: neither kind of results directory (with a hint where its
/// subdirectories are, as a comparison of methods has them).
fn not_results(dir: &Path) -> String {
    let runs: Vec<String> = std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.join(RESULT).is_file() || p.join(MANIFEST).is_file())
        .filter_map(|p| p.file_name().map(|n| n.to_string_lossy().into_owned()))
        .collect();
    let mut msg = format!(
        "{}: not a results directory: no {MANIFEST} (a sweep's) and no {} or {RESULT} (an \
         optimize run's)",
        dir.display(),
        optimize::CHECKPOINT
    );
    if !runs.is_empty() {
        let shown = runs.len().min(6);
        msg.push_str(&format!(
            "; its subdirector{} {}{} {}: explore one of them",
            if runs.len() == 1 { "y" } else { "ies" },
            runs[..shown].join(", "),
            if runs.len() > shown {
                format!(" and {} more", runs.len() - shown)
            } else {
                String::new()
            },
            if runs.len() == 1 { "is one" } else { "are" }
        ));
    }
    msg
}

fn lock(dir: &Path) -> Result<DirLock, CliError> {
    DirLock::acquire(dir, Access::Alone).map_err(|e| CliError::Input(e.to_string()))
}

/// Writes the explorer of the sweep in `dir` from its rows and summary; returns the files
/// written, the page first.
pub(super) fn write_sweep(
    dir: &Path,
    manifest: &Manifest,
    table: &Table,
    summary: &Summary,
    models: Option<&[Model]>,
) -> Result<Vec<PathBuf>, CliError> {
    let e = build::of_sweep(&dir.display().to_string(), manifest, table, summary, models)
        .map_err(|m| CliError::Failed(format!("{}: {m}", dir.display())))?;
    explore::write(dir, &e).map_err(|e| CliError::Failed(e.to_string()))
}

/// Writes the explorer of the optimization in `dir` (its parts and, where it has finished,
/// its `_result.json`); returns the files written, the page first.
pub(super) fn optimize_dir(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let table = optimize::layout()
        .read_dir(dir)
        .map_err(|e| CliError::Input(e.to_string()))?;
    if table.rows() == 0 {
        return Err(CliError::Input(format!(
            "{}: holds no rows yet (no part-*.parquet): nothing to explore",
            dir.display()
        )));
    }
    let path = dir.join(RESULT);
    let result: Option<Value> = if path.is_file() {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
        Some(serde_json::from_str(&text).map_err(|e| {
            CliError::Input(format!(
                "{}: not the JSON of a run's result: {e}",
                path.display()
            ))
        })?)
    } else {
        None
    };
    let e = build::of_optimize(&dir.display().to_string(), &table, result.as_ref())
        .map_err(|m| CliError::Input(format!("{}: {m}", dir.display())))?;
    explore::write(dir, &e).map_err(|e| CliError::Failed(e.to_string()))
}
