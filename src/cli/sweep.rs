//! `silentblock sweep FILE` and `silentblock summarize DIR`: a sampled design space evaluated
//! into a Parquet dataset, then its summary, figures and explorer page.

use std::path::{Path, PathBuf};

use super::{CliError, open_backend};
use crate::backend::{BackendChoice, Progress};
use crate::model::Model;
use crate::report;
use crate::run::lock::{Access, DirLock};
use crate::run::sweep::summary::{self, Summary};
use crate::run::sweep::{self, RunOptions, Shard, SweepError, spec};

/// What `sweep` was asked.
pub(super) struct SweepArgs<'a> {
    pub file: &'a Path,
    pub out: Option<&'a Path>,
    pub backend: BackendChoice,
    pub resume: bool,
    pub repair: bool,
    pub overwrite: bool,
    pub shard: Option<&'a str>,
    pub csv: bool,
    pub json: bool,
}

/// The directory results go to when `--out` is not given: `results/<file stem>`.
fn default_out(file: &Path) -> PathBuf {
    let stem = file
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy());
    Path::new("results").join(stem.as_ref())
}

pub(super) fn run(a: &SweepArgs) -> Result<(), CliError> {
    let shard = match a.shard {
        Some(s) => Shard::parse(s).map_err(CliError::Input)?,
        None => Shard::ALL,
    };
    let file = spec::load(a.file).map_err(|e| CliError::Input(e.to_string()))?;
    let out = a.out.map_or_else(|| default_out(a.file), Path::to_path_buf);
    let mut backend = open_backend(a.backend)?;
    let options = RunOptions {
        out: out.clone(),
        resume: a.resume,
        repair: a.repair,
        shard,
    };
    let s = &file.spec;
    eprintln!(
        "sweep {}: {} designs x {} event(s), {} sampler, {} parts of {}{}",
        file.origin,
        s.count,
        s.events.len(),
        s.sampler.name(),
        s.batches(),
        s.batch,
        if shard == Shard::ALL {
            String::new()
        } else {
            format!(", shard {}/{}", shard.index, shard.count)
        }
    );
    let bar = DesignBar::new(a.json, s.batch);
    // Held through the summary too, so no other run writes between the two.
    sweep::dir::create(&out).map_err(sweep_error)?;
    let _lock = lock_for(&out, shard)?;
    if a.overwrite {
        super::overwrite::clear(&out)?;
    }
    let report = sweep::run(&file, backend.as_mut(), &options, &bar).map_err(sweep_error)?;
    drop(bar);
    for p in &report.parts_repaired {
        eprintln!("repaired (removed, then evaluated anew where this run's): {p}");
    }
    if report.parts_written == 0 && report.parts_skipped > 0 && !a.resume {
        eprintln!(
            "{}: this sweep finished there already ({} parts); its summary follows (--overwrite sweeps it anew)",
            out.display(),
            report.parts_skipped
        );
    } else {
        eprintln!(
            "{} parts written, {} present already; {} candidates{} in {:.1} s: {:.1} candidates/s \
         ({:.1} % of the time in the backend; {} backend batches of up to {} pairs)",
            report.parts_written,
            report.parts_skipped,
            report.candidates,
            match report.reference_evaluations {
                0 => String::new(),
                n => format!(" and {n} evaluations of the reference design"),
            },
            report.seconds,
            report.candidates_per_second,
            100.0 * report.evaluate_seconds / report.seconds.max(1e-12),
            report.backend_batches,
            report.largest_batch_pairs
        );
    }
    if shard != Shard::ALL {
        // A shard's summary would be of a part of the sweep: `summarize` reads every shard.
        if a.json {
            println!("{}", serde_json::json!({ "run": report, "out": out }));
        } else {
            println!(
                "shard {}/{} done in {}; `silentblock summarize {}` once every shard is",
                shard.index,
                shard.count,
                out.display(),
                out.display()
            );
        }
        return Ok(());
    }
    let (summary, files) = summarize_dir(&out, a.csv, Some(&file.models))?;
    if a.json {
        println!(
            "{}",
            serde_json::json!({ "run": report, "summary": summary, "files": files })
        );
    } else {
        print!("{}", summary::text(&summary));
        println!("results in {}", out.display());
    }
    Ok(())
}

pub(super) fn summarize(dir: &Path, csv: bool, json: bool) -> Result<(), CliError> {
    let _lock = lock_for(dir, Shard::ALL)?;
    let (summary, files) = summarize_dir(dir, csv, None)?;
    if json {
        println!(
            "{}",
            serde_json::json!({ "summary": summary, "files": files })
        );
    } else {
        print!("{}", summary::text(&summary));
        if summary.parts_present < summary.parts {
            println!(
                "  ({} parts missing: the sweep or one of its shards has not finished)",
                summary.parts - summary.parts_present
            );
        }
    }
    Ok(())
}

/// Reads every part in `dir`, summarizes them and writes the summary, figures, explorer and
/// (with `csv`) `_results.csv`; returns the summary and the files written. `models` are the
/// sweep's (one per event); None: those of the sweep file the manifest names, where it is
/// found unchanged, else the criteria that need them are left out, with a note.
fn summarize_dir(
    dir: &Path,
    csv: bool,
    models: Option<&[Model]>,
) -> Result<(Summary, Vec<PathBuf>), CliError> {
    let s = summary::read_dir(dir, models)?;
    if let Some(note) = s.left_out_note() {
        eprintln!("{note}");
    }
    let files = report::sweep::write(dir, &s, csv)?;
    Ok((s.summary, files))
}

fn sweep_error(e: SweepError) -> CliError {
    if e.is_input() {
        CliError::Input(e.to_string())
    } else {
        CliError::Failed(e.to_string())
    }
}

/// The lock on `dir` for a sweep's `shard` (or a summary: the whole directory), the directory
/// created when it is a sweep's output.
fn lock_for(dir: &Path, shard: Shard) -> Result<DirLock, CliError> {
    let access = if shard == Shard::ALL {
        Access::Alone
    } else {
        Access::Shard {
            index: shard.index,
            count: shard.count,
        }
    };
    if !dir.is_dir() {
        return Err(sweep_error(SweepError::NotADirectory {
            path: dir.to_path_buf(),
        }));
    }
    DirLock::acquire(dir, access).map_err(|e| sweep_error(e.into()))
}

/// The sweep's progress on stderr: designs and parts done of the run's, designs per second
/// and ETA; hidden when stderr is not a terminal or the output is JSON.
struct DesignBar {
    pb: indicatif::ProgressBar,
    /// Designs per part.
    batch: u64,
}

impl DesignBar {
    fn new(json: bool, batch: usize) -> Self {
        let pb = super::progress::bar(
            "sweep [{bar:40}] {pos}/{len} designs, {msg}, eta {eta}",
            !json,
        );
        pb.enable_steady_tick(std::time::Duration::from_millis(250));
        Self {
            pb,
            batch: batch.max(1) as u64,
        }
    }
}

impl Progress for DesignBar {
    fn update(&self, done: u64, total: u64) {
        self.pb.set_length(total.max(1));
        self.pb.set_position(done);
        // Parts of the run's share: whole ones done, the last one short where it is.
        let parts = total.div_ceil(self.batch);
        let whole = if done >= total {
            parts
        } else {
            done / self.batch
        };
        self.pb.set_message(format!(
            "part {whole}/{parts}, {:.0} designs/s",
            self.pb.per_sec()
        ));
    }
}

impl Drop for DesignBar {
    fn drop(&mut self) {
        self.pb.finish_and_clear();
    }
}
