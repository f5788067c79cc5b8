//! What a sweep leaves beside its parts: `_summary.json`, with `csv` `_results.csv`, its
//! figures in `_plots` and its explorer page (`_explore/`).

use std::path::{Path, PathBuf};

use super::ReportError;
use super::explore::{self, build};
use super::plot::sensitivity::{CriterionIndices, SensitivityFigure, write_sensitivity_figure};
use super::plot::sweep::{PlotPoint, SweepFigures, write_sweep_figures};
use crate::files::atomic_write;
use crate::model::criteria::CriterionId;
use crate::run::sweep::sensitivity::Entry;
use crate::run::sweep::summary::Summarized;

/// Writes the summary, the rows as CSV (`csv`), the figures and the explorer of the sweep in
/// `dir` read as `s`; returns the files written.
pub fn write(dir: &Path, s: &Summarized, csv: bool) -> Result<Vec<PathBuf>, ReportError> {
    let mut files = Vec::new();
    let text = serde_json::to_string_pretty(&s.summary).expect("a summary serializes");
    files.push(written(dir.join(super::SUMMARY), text.as_bytes())?);
    if csv {
        files.push(written(
            dir.join(super::RESULTS_CSV),
            s.table.to_csv().as_bytes(),
        )?);
    }
    files.extend(figures(dir, s)?);
    files.extend(explorer(dir, s)?);
    Ok(files)
}

/// `bytes` written to `path`, atomically.
fn written(path: PathBuf, bytes: &[u8]) -> Result<PathBuf, ReportError> {
    atomic_write(&path, bytes).map_err(|source| ReportError::Io {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// Writes the explorer of the sweep in `dir` read as `s`; returns the files written, the
/// page first.
pub fn explorer(dir: &Path, s: &Summarized) -> Result<Vec<PathBuf>, ReportError> {
    let e = build::of_sweep(&dir.display().to_string(), s).map_err(|message| {
        ReportError::Explorer {
            dir: dir.to_path_buf(),
            message,
        }
    })?;
    Ok(explore::write(dir, &e)?)
}

/// The sweep's figures, in `dir/_plots`.
fn figures(dir: &Path, s: &Summarized) -> Result<Vec<PathBuf>, ReportError> {
    let plots = dir.join(super::PLOTS);
    std::fs::create_dir_all(&plots).map_err(|source| ReportError::Io {
        path: plots.clone(),
        source,
    })?;
    let points: Vec<PlotPoint> = s
        .designs
        .iter()
        .zip(&s.flags)
        .map(|(d, &nd)| PlotPoint {
            criteria: d.criteria,
            compliance_mm_per_kn: d.compliance_mm_per_kn,
            design_kn_per_mm: d.design_kn_per_mm,
            non_dominated: nd,
        })
        .collect();
    let (manifest, summary) = (&s.manifest, &s.summary);
    let spec = &manifest.sweep;
    let grid = (spec.sampler == crate::search::sample::Sampler::Grid && spec.dims() == 2)
        .then(|| [spec.points_per_axis[0], spec.points_per_axis[1]]);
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
        varied: &spec.vary,
        grid,
    };
    let mut files = write_sweep_figures(&plots, &fig)?;
    files.extend(sensitivity_figure(&plots, s)?);
    Ok(files)
}

/// `_plots/sensitivity.{png,svg}` of a Saltelli sweep: the indices on the logarithm of each
/// criterion (with several events, the K&C criteria and each event's r4), at most 12 panels.
fn sensitivity_figure(plots: &Path, s: &Summarized) -> Result<Vec<PathBuf>, ReportError> {
    let summary = &s.summary;
    let sens = &summary.sensitivity;
    if sens.is_empty() {
        return Ok(Vec::new());
    }
    let shown: Vec<(&str, &Entry)> = sens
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
    let title = format!("{}: Sobol indices", s.manifest.sweep_file);
    let note = format!(
        "Saltelli design, N = {} base points ({} evaluations); on each criterion's logarithm \
         (_log; the raw values' indices are in _summary.json); first order by Saltelli 2010, \
         total by Jansen; intervals: 95 % bootstrap percentiles over {} resamples.",
        sens.base,
        sens.evaluations,
        crate::search::sensitivity::RESAMPLES
    );
    let fig = SensitivityFigure {
        title: &title,
        vary: &vary,
        criteria: &criteria,
        note: &note,
    };
    Ok(write_sensitivity_figure(plots, &fig)?)
}
