//! `silentblock explore DIR`: the explorer page of a results directory, a sweep's (it holds
//! `_manifest.json`) or an optimization's (`_checkpoint.json` or `_result.json`), written to
//! `DIR/_explore/index.html` with its plotly.js and data beside it.

use std::path::Path;

use super::CliError;
use crate::report::{self, explore};
use crate::run::lock::{Access, DirLock};
use crate::run::optimize::{self, RESULT};
use crate::run::sweep::MANIFEST;
use crate::run::sweep::summary;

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
        let s = summary::read_dir(dir, None)?;
        if let Some(note) = s.left_out_note() {
            eprintln!("{note}");
        }
        report::sweep::explorer(dir, &s)?
    } else if optimize::checkpoint::exists(dir) || dir.join(RESULT).is_file() {
        let _lock = lock(dir)?;
        report::optimize::explorer(dir)?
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
    Ok(DirLock::acquire(dir, Access::Alone)?)
}
