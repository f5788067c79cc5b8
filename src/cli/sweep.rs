//! `silentblock sweep FILE` and `silentblock summarize DIR`: a sampled design space evaluated
//! into a Parquet dataset, then its summary, figures and explorer page.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use super::{CliError, open_backend};
use crate::backend::{BackendChoice, Progress};
use crate::files::atomic_write;
use crate::model::Model;
use crate::model::criteria::CriterionId;
use crate::run::lock::{Access, DirLock};
use crate::run::sweep::summary::{self, Summary};
use crate::run::sweep::{self, Manifest, RunOptions, Shard, SweepError, spec};

/// What `sweep` was asked.
pub(super) struct SweepArgs<'a> {
    pub file: &'a Path,
    pub out: Option<&'a Path>,
    pub backend: BackendChoice,
    pub resume: bool,
    pub repair: bool,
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
    let bar = DesignBar::new(a.json);
    // Held through the summary too, so no other run writes between the two.
    sweep::dir::create(&out).map_err(sweep_error)?;
    let _lock = lock_for(&out, shard)?;
    let report = sweep::run(&file, backend.as_mut(), &options, &bar).map_err(sweep_error)?;
    drop(bar);
    for p in &report.parts_repaired {
        eprintln!("repaired (removed, then evaluated anew where this run's): {p}");
    }
    eprintln!(
        "{} parts written, {} present already; {} candidates in {:.1} s: {:.1} candidates/s \
         ({:.1} % of the time in the backend; {} backend batches of up to {} pairs)",
        report.parts_written,
        report.parts_skipped,
        report.candidates,
        report.seconds,
        report.candidates_per_second,
        100.0 * report.evaluate_seconds / report.seconds.max(1e-12),
        report.backend_batches,
        report.largest_batch_pairs
    );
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

/// A sweep's directory read and summarized.
struct Summarized {
    manifest: Manifest,
    table: crate::run::store::Table,
    /// The sweep's models (one per event) where known.
    models: Option<Vec<Model>>,
    summary: Summary,
    designs: Vec<summary::DesignSummary>,
    flags: Vec<bool>,
}

/// Reads every part in `dir` and summarizes them. `models` are the sweep's (one per event);
/// None: those of the sweep file the manifest names, where it is found unchanged, else the
/// criteria that need them are left out, with a note.
fn summarized(dir: &Path, models: Option<&[Model]>) -> Result<Summarized, CliError> {
    let (manifest, present) = sweep::verified(dir).map_err(sweep_error)?;
    let layout = sweep::layout();
    let table = layout
        .read_dir(dir)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    let models = match models {
        Some(m) => Some(m.to_vec()),
        None => manifest.models(),
    };
    let (summary, designs, flags) =
        summary::summarize(&manifest, &table, present.len(), models.as_deref())
            .map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;
    let left_out: Vec<&str> = CriterionId::ALL
        .into_iter()
        .filter(|c| c.needs_model() && !summary.criteria.contains(c))
        .filter(|c| table.f64s(c.entry().column).is_some())
        .map(CriterionId::name)
        .collect();
    if !left_out.is_empty() {
        eprintln!(
            "note: {} left out of the summary: it needs the sweep's scenario, and {} is not \
             found from here or is no longer this sweep's",
            left_out.join(", "),
            manifest.sweep_file
        );
    }
    Ok(Summarized {
        manifest,
        table,
        models,
        summary,
        designs,
        flags,
    })
}

/// Reads every part in `dir`, writes `_summary.json`, the figures, the explorer
/// (`_explore/`) and (with `csv`) `_results.csv` next to them, and returns the summary and
/// the files written. `models` as for [`summarized`].
fn summarize_dir(
    dir: &Path,
    csv: bool,
    models: Option<&[Model]>,
) -> Result<(Summary, Vec<PathBuf>), CliError> {
    let s = summarized(dir, models)?;
    let mut files = Vec::new();
    let write = |path: PathBuf, bytes: &[u8], files: &mut Vec<PathBuf>| {
        atomic_write(&path, bytes)
            .map_err(|e| CliError::Failed(format!("{}: {e}", path.display())))?;
        files.push(path);
        Ok::<(), CliError>(())
    };
    let text = serde_json::to_string_pretty(&s.summary).expect("a summary serializes");
    write(dir.join("_summary.json"), text.as_bytes(), &mut files)?;
    if csv {
        write(
            dir.join("_results.csv"),
            s.table.to_csv().as_bytes(),
            &mut files,
        )?;
    }
    files.extend(figures(dir, &s.manifest, &s.summary, &s.designs, &s.flags)?);
    files.extend(super::explore::write_sweep(
        dir,
        &s.manifest,
        &s.table,
        &s.summary,
        s.models.as_deref(),
    )?);
    Ok((s.summary, files))
}

/// The explorer of the sweep in `dir` alone (`silentblock explore`): the files written, the
/// page first.
pub(super) fn explore_dir(dir: &Path) -> Result<Vec<PathBuf>, CliError> {
    let s = summarized(dir, None)?;
    super::explore::write_sweep(dir, &s.manifest, &s.table, &s.summary, s.models.as_deref())
}

/// The sweep's figures, in `dir/_plots`.
fn figures(
    dir: &Path,
    manifest: &Manifest,
    summary: &Summary,
    designs: &[summary::DesignSummary],
    flags: &[bool],
) -> Result<Vec<PathBuf>, CliError> {
    use crate::report::plot::sweep::{PlotPoint, SweepFigures, write_sweep_figures};
    let plots = dir.join("_plots");
    std::fs::create_dir_all(&plots)
        .map_err(|e| CliError::Failed(format!("{}: {e}", plots.display())))?;
    let points: Vec<PlotPoint> = designs
        .iter()
        .zip(flags)
        .map(|(d, &nd)| PlotPoint {
            criteria: d.criteria,
            compliance_mm_per_kn: d.compliance_mm_per_kn,
            design_kn_per_mm: d.design_kn_per_mm,
            non_dominated: nd,
        })
        .collect();
    let s = &manifest.sweep;
    let grid = (s.sampler == crate::search::sample::Sampler::Grid && s.dims() == 2)
        .then(|| [s.points_per_axis[0], s.points_per_axis[1]]);
    let title = format!(
        "{}: {} designs ({} ok){}",
        manifest.sweep_file,
        summary.designs,
        summary.ok,
        if summary.events > 1 {
            format!(", {} worst of {} events", CriterionId::R4, summary.events)
        } else {
            String::new()
        }
    );
    let fig = SweepFigures {
        title: &title,
        criteria: &CriterionId::defaults(),
        points: &points,
        varied: &s.vary,
        grid,
    };
    let mut files =
        write_sweep_figures(&plots, &fig).map_err(|e| CliError::Failed(e.to_string()))?;
    files.extend(sensitivity_figure(&plots, manifest, summary)?);
    Ok(files)
}

/// `_plots/sensitivity.{png,svg}` of a Saltelli sweep: the indices on the logarithm of each
/// criterion (with several events, the K&C criteria and each event's r4), at most 12 panels.
fn sensitivity_figure(
    plots: &Path,
    manifest: &Manifest,
    summary: &Summary,
) -> Result<Vec<PathBuf>, CliError> {
    use crate::report::plot::sensitivity::{
        CriterionIndices, SensitivityFigure, write_sensitivity_figure,
    };
    let s = &summary.sensitivity;
    if s.is_empty() {
        return Ok(Vec::new());
    }
    let shown: Vec<(&str, &crate::run::sweep::sensitivity::Entry)> = s
        .entries
        .iter()
        .filter(|(name, _)| {
            name.ends_with("_log")
                && (summary.events == 1 || !name.contains('@') || name.starts_with("r4@"))
        })
        .take(12)
        .map(|(name, e)| (name.as_str(), e))
        .collect();
    let Some(first) = shown.first() else {
        return Ok(Vec::new());
    };
    let vary: Vec<&str> = first.1.vary.iter().map(String::as_str).collect();
    let criteria: Vec<CriterionIndices> = shown
        .iter()
        .map(|(name, e)| CriterionIndices {
            name,
            first: &e.indices.first,
            first_ci: &e.indices.first_ci,
            total: &e.indices.total,
            total_ci: &e.indices.total_ci,
        })
        .collect();
    let title = format!("{}: Sobol indices", manifest.sweep_file);
    let note = format!(
        "Saltelli design, N = {} base points ({} evaluations); on each criterion's logarithm \
         (_log; the raw values' indices are in _summary.json); first order by Saltelli 2010, \
         total by Jansen; intervals: 95 % bootstrap percentiles over {} resamples.",
        s.base,
        s.evaluations,
        crate::search::sensitivity::RESAMPLES
    );
    let fig = SensitivityFigure {
        title: &title,
        vary: &vary,
        criteria: &criteria,
        note: &note,
    };
    write_sensitivity_figure(plots, &fig).map_err(|e| CliError::Failed(e.to_string()))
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

/// The sweep's progress on stderr: designs done of the run's, rate and ETA; hidden when
/// stderr is not a terminal or the output is JSON.
struct DesignBar(indicatif::ProgressBar);

impl DesignBar {
    fn new(json: bool) -> Self {
        let pb = if std::io::stderr().is_terminal() && !json {
            indicatif::ProgressBar::new(1)
        } else {
            indicatif::ProgressBar::hidden()
        };
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "sweep [{bar:40}] {pos}/{len} designs {per_sec} eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        Self(pb)
    }
}

impl Progress for DesignBar {
    fn update(&self, done: u64, total: u64) {
        self.0.set_length(total.max(1));
        self.0.set_position(done);
    }
}

impl Drop for DesignBar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}
