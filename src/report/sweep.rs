//! What a sweep leaves beside its parts: `_summary.json`, with `csv` `_results.csv`, its
//! figures in `_plots` and its explorer page (`_explore/`).

use std::path::{Path, PathBuf};

use super::ReportError;
use super::explore::{self, build};
use super::plot::sensitivity::{
    CriterionIndices, MAX_DIMENSIONS, MAX_FACTORS, RankedFigure, SensitivityFigure, ranking,
    write_ranked_figure, write_sensitivity_figure,
};
use super::plot::sweep::{PlotPoint, SweepFigures, write_event_figures, write_sweep_figures};
use crate::files::atomic_write;
use crate::model::criteria::{COUNT, CriterionId};
use crate::model::{Design, kc};
use crate::run::store::names;
use crate::run::sweep::sensitivity::Entry;
use crate::run::sweep::summary::{self, Summarized};
use crate::search::pareto;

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
        c0: c0_point(s, None),
        title: &title,
        criteria: &CriterionId::defaults(),
        points: &points,
        varied: &spec.vary,
        grid,
    };
    let mut files = write_sweep_figures(&plots, &fig)?;
    files.extend(sensitivity_figure(&plots, s)?);
    files.extend(ranked_figure(&plots, s)?);
    if summary.events > 1 {
        for e in 0..summary.events {
            files.extend(event_figures(&plots, s, e)?);
        }
    }
    Ok(files)
}

/// The name of event `e` in a directory's name: its index, and its name in the file's
/// `[[events]]` with every character but a letter or digit as `-`.
fn event_dir(s: &Summarized, e: usize) -> String {
    match s.summary.event_names.get(e) {
        Some(name) => {
            let slug: String = name
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
                .collect();
            format!("{e}-{slug}")
        }
        None => e.to_string(),
    }
}

/// `_plots/events/E-NAME/`: the figures of r4 on event `e` of several (its own r4, not the
/// worst over the events), C0 on that event marked.
fn event_figures(plots: &Path, s: &Summarized, e: usize) -> Result<Vec<PathBuf>, ReportError> {
    let Some(event) = s.table.u64s(names::EVENT) else {
        return Ok(Vec::new());
    };
    let rows: Vec<usize> = (0..event.len())
        .filter(|&r| event[r] == Some(e as u64))
        .collect();
    let table = s.table.reordered(&rows);
    let models = s.models.as_deref();
    let criteria = summary::covered(&table, models);
    let Ok((designs, _)) = summary::designs(&table, 1, &criteria, models) else {
        return Ok(Vec::new());
    };
    let defaults: Vec<Vec<f64>> = designs.iter().map(|d| d.defaults()).collect();
    let mut flags = vec![false; designs.len()];
    for m in pareto::non_dominated(&defaults) {
        flags[m] = true;
    }
    let points: Vec<PlotPoint> = designs
        .iter()
        .zip(&flags)
        .map(|(d, &nd)| PlotPoint {
            criteria: d.criteria,
            compliance_mm_per_kn: d.compliance_mm_per_kn,
            design_kn_per_mm: d.design_kn_per_mm,
            non_dominated: nd,
        })
        .collect();
    let name = s
        .summary
        .event_names
        .get(e)
        .map_or(String::new(), |n| format!(" ({n:?})"));
    let title = format!(
        "{}: event {e} of {}{name}, {} designs",
        s.manifest.sweep_file,
        s.summary.events,
        points.len()
    );
    let fig = SweepFigures {
        title: &title,
        criteria: &CriterionId::defaults(),
        points: &points,
        varied: &s.manifest.sweep.vary,
        grid: None,
        c0: c0_point(s, Some(e)),
    };
    let dir = plots.join("events").join(event_dir(s, e));
    Ok(write_event_figures(&dir, &fig)?)
}

/// C0 as the sweep figures mark it, where the sweep's models are known: on event `event`, or
/// each criterion's worst over the events (a K&C criterion's value), its compliance in mm/kN.
fn c0_point(s: &Summarized, event: Option<usize>) -> Option<PlotPoint> {
    let baseline = s.baseline.as_ref()?;
    let model = s.models.as_ref()?.first()?;
    let mut criteria = [f64::NAN; COUNT];
    let on = |e: usize| event.is_none_or(|x| x == e);
    for e in baseline.events.iter().filter(|b| on(b.event)) {
        for &(c, v) in &e.criteria {
            let slot = &mut criteria[c.index()];
            *slot = if slot.is_nan() { v } else { slot.max(v) };
        }
    }
    let design = Design::baseline(&model.params.design);
    Some(PlotPoint {
        criteria,
        compliance_mm_per_kn: kc::evaluate(model, &design).longitudinal_compliance * 1e6,
        design_kn_per_mm: baseline.k_kn_per_mm,
        non_dominated: false,
    })
}

/// The indices a Saltelli sweep's figures draw: on the logarithm of each criterion (with
/// several events, the K&C criteria and each event's r4), at most 12; none without indices.
fn shown_indices(s: &Summarized) -> Vec<(&str, &Entry)> {
    let summary = &s.summary;
    summary
        .sensitivity
        .entries
        .iter()
        .filter(|(name, _)| {
            name.ends_with("_log")
                && (summary.events == 1 || !name.contains('@') || name.starts_with("r4@"))
        })
        .take(12)
        .map(|(name, e)| (name.as_str(), e))
        .collect()
}

/// `_plots/sensitivity_factors.{png,svg}` of a Saltelli sweep with design factors: each
/// factor's total index on each criterion of the sensitivity figure, the factors ranked by
/// their largest (at most [`MAX_FACTORS`] of them); nothing without factors.
fn ranked_figure(plots: &Path, s: &Summarized) -> Result<Vec<PathBuf>, ReportError> {
    let shown = shown_indices(s);
    let factors = &s.manifest.sweep.factors;
    let Some(first) = shown.first().filter(|_| !factors.is_empty()) else {
        return Ok(Vec::new());
    };
    let dims: Vec<usize> = factors
        .iter()
        .filter_map(|f| first.1.vary.iter().position(|v| *v == f.name))
        .collect();
    let total = |e: &Entry, d: usize| e.indices.total.get(d).copied().unwrap_or(f64::NAN);
    let every: Vec<&str> = dims.iter().map(|&d| first.1.vary[d].as_str()).collect();
    let indices: Vec<(&str, Vec<f64>)> = shown
        .iter()
        .map(|(name, e)| (*name, dims.iter().map(|&d| total(e, d)).collect()))
        .collect();
    // The figure's own ranking picks the factors drawn, kept in the study's order.
    let mut kept = ranking(&RankedFigure {
        title: "",
        factors: &every,
        criteria: &indices,
        note: "",
    });
    kept.truncate(MAX_FACTORS);
    kept.sort_unstable();
    let names: Vec<&str> = kept.iter().map(|&i| every[i]).collect();
    let criteria: Vec<(&str, Vec<f64>)> = indices
        .iter()
        .map(|(name, t)| (*name, kept.iter().map(|&i| t[i]).collect()))
        .collect();
    let sens = &s.summary.sensitivity;
    let note = format!(
        "Saltelli design, N = {} base points ({} evaluations), over {} dimensions{}; each \
         cell is a design factor's total index S_Ti (Jansen) on a criterion's logarithm, the \
         factors ranked by their largest over these criteria{}. Intervals and first-order \
         indices are in _summary.json.",
        sens.base,
        sens.evaluations,
        first.1.vary.len(),
        if first.1.vary.len() > dims.len() {
            " (the rods' stiffnesses among them, not drawn here: see sensitivity.png)"
        } else {
            ""
        },
        if dims.len() > MAX_FACTORS {
            format!(
                "; the {MAX_FACTORS} of the {} factors that rank first",
                dims.len()
            )
        } else {
            String::new()
        }
    );
    let title = s.manifest.sweep_file.to_string();
    let fig = RankedFigure {
        title: &title,
        factors: &names,
        criteria: &criteria,
        note: &note,
    };
    Ok(write_ranked_figure(plots, &fig)?)
}

/// `_plots/sensitivity.{png,svg}` of a Saltelli sweep: the indices on the logarithm of each
/// criterion (with several events, the K&C criteria and each event's r4), at most 12 panels.
fn sensitivity_figure(plots: &Path, s: &Summarized) -> Result<Vec<PathBuf>, ReportError> {
    let summary = &s.summary;
    let sens = &summary.sensitivity;
    let shown = shown_indices(s);
    let Some(first) = shown.first() else {
        return Ok(Vec::new());
    };
    // With more dimensions than a panel holds (design factors, MODEL.md 2.1), the ones of the
    // largest total index over the criteria shown, largest first.
    let all = first.1.vary.len();
    let mut order: Vec<usize> = (0..all).collect();
    let top = |i: usize| {
        shown
            .iter()
            .map(|(_, e)| e.indices.total.get(i).copied().unwrap_or(f64::NAN))
            .filter(|x| x.is_finite())
            .fold(0.0, f64::max)
    };
    if all > MAX_DIMENSIONS {
        order.sort_by(|&a, &b| top(b).total_cmp(&top(a)));
        order.truncate(MAX_DIMENSIONS);
    }
    let pick = |xs: &[f64]| order.iter().map(|&i| xs[i]).collect::<Vec<f64>>();
    let pick_ci = |xs: &[[f64; 2]]| order.iter().map(|&i| xs[i]).collect::<Vec<[f64; 2]>>();
    let vary: Vec<&str> = order.iter().map(|&i| first.1.vary[i].as_str()).collect();
    let picked: Vec<_> = shown
        .iter()
        .map(|(_, e)| {
            let x = &e.indices;
            (
                pick(&x.first),
                pick_ci(&x.first_ci),
                pick(&x.total),
                pick_ci(&x.total_ci),
            )
        })
        .collect();
    let criteria: Vec<CriterionIndices> = shown
        .iter()
        .zip(&picked)
        .map(
            |((name, _), (first, first_ci, total, total_ci))| CriterionIndices {
                name,
                first,
                first_ci,
                total,
                total_ci,
            },
        )
        .collect();
    let title = format!("{}: Sobol indices", s.manifest.sweep_file);
    let note = format!(
        "Saltelli design, N = {} base points ({} evaluations); on each criterion's logarithm \
         (_log; the raw values' indices are in _summary.json); first order by Saltelli 2010, \
         total by Jansen; intervals: 95 % bootstrap percentiles over {} resamples.{}",
        sens.base,
        sens.evaluations,
        crate::search::sensitivity::RESAMPLES,
        if all > MAX_DIMENSIONS {
            format!(
                " Of the {all} dimensions, the {MAX_DIMENSIONS} of the largest total index over these criteria, largest first; every index is in _summary.json."
            )
        } else {
            String::new()
        }
    );
    let fig = SensitivityFigure {
        title: &title,
        vary: &vary,
        criteria: &criteria,
        note: &note,
    };
    Ok(write_sensitivity_figure(plots, &fig)?)
}
