//! An optimize run's results directory read back for the explorer: its parts' rows, its
//! report where the run has finished, and which rows belong to the non-dominated set over the
//! run's objectives.

use std::collections::{BTreeMap, HashSet};
use std::path::Path;

use super::{OptimizeError, RunReport};
use crate::model::criteria::{CriterionId, Source};
use crate::run::row::{CriteriaRow, Status};
use crate::run::store::{MissingColumn, Table, names};
use crate::run::sweep::summary;
use crate::search::pareto;

/// The rows of a run, its report and its front.
#[derive(Debug)]
pub struct RunRows {
    pub table: Table,
    /// `_result.json`, where the run has finished.
    pub report: Option<RunReport>,
    /// Events in the rows (at least 1).
    pub events: usize,
    /// The criteria of the registry that the rows hold and that read without a model.
    pub covered: Vec<CriterionId>,
    pub front: RowFront,
}

/// Each row's flag (1: its design is non-dominated), over which objectives and why those.
#[derive(Clone, Debug)]
pub struct RowFront {
    pub flags: Vec<u8>,
    pub objectives: Vec<CriterionId>,
    /// Where the objectives come from, in words.
    pub how: &'static str,
    /// Only designs with every K&C response within its range take part, as in the run's
    /// own front (`_result.json`'s `front`, [`super::front::OwnFront`]).
    pub kc_in_range: bool,
}

/// Reads the parts and the report of the run in `dir`.
pub fn read_dir(dir: &Path) -> Result<RunRows, OptimizeError> {
    // The parts checked as a resume checks them: the checkpoint's, every one, whole.
    super::checkpoint::verified(dir)?;
    let table = super::layout().read_dir(dir)?;
    if table.rows() == 0 {
        return Err(OptimizeError::Rows(format!(
            "{}: holds no rows yet (no part-*.parquet): nothing to explore",
            dir.display()
        )));
    }
    let report = RunReport::read(dir)?;
    let in_dir = |m: String| OptimizeError::Rows(format!("{}: {m}", dir.display()));
    let events = table.u64s(names::EVENT).map_or(1, |e| {
        e.iter().flatten().collect::<HashSet<_>>().len().max(1)
    });
    let covered = summary::covered(&table, None);
    let (objectives, how) = objectives(report.as_ref(), &covered);
    let kc_in_range = report
        .as_ref()
        .and_then(|r| r.front.as_ref())
        .is_some_and(|f| f.kc_in_range);
    let flags = flags(&table, &objectives, kc_in_range).map_err(in_dir)?;
    Ok(RunRows {
        table,
        report,
        events,
        covered,
        front: RowFront {
            flags,
            objectives,
            how,
            kc_in_range,
        },
    })
}

/// The objectives of the front: the run's (its report's), else its reported criteria, else
/// the default criteria; those the rows hold (`covered`) only.
fn objectives(
    report: Option<&RunReport>,
    covered: &[CriterionId],
) -> (Vec<CriterionId>, &'static str) {
    let mut objectives = report.map(RunReport::objective_ids).unwrap_or_default();
    let mut how = "the run's objectives";
    if objectives.is_empty() {
        objectives = report
            .and_then(|r| r.criteria.as_ref())
            .map(|c| c.ids())
            .unwrap_or_default();
        how = "the run's reported criteria";
    }
    if objectives.is_empty() {
        objectives = CriterionId::defaults();
        how = "the default criteria (the run has no _result.json yet)";
    }
    objectives.retain(|c| covered.contains(c));
    (objectives, how)
}

/// Each row's flag: its design (generation, index) is non-dominated over `objectives`, a
/// design's event criteria its worst over its rows; designs with a row not ok or a value
/// missing, or (`kc_in_range`) a K&C response out of its range, take no part.
pub fn flags(
    table: &Table,
    objectives: &[CriterionId],
    kc_in_range: bool,
) -> Result<Vec<u8>, String> {
    let feasible = feasible_rows(table, kc_in_range)?;
    let designs = design_points(table, objectives, &|r| feasible[r])?;
    let points: Vec<Vec<f64>> = designs.iter().map(|d| d.point.clone()).collect();
    let mut flags = vec![0u8; table.rows()];
    for m in pareto::non_dominated(&points) {
        for &r in &designs[m].rows {
            flags[r] = 1;
        }
    }
    Ok(flags)
}

/// Each row's feasibility: every K&C response within its range where `constrained`.
pub fn feasible_rows(table: &Table, constrained: bool) -> Result<Vec<bool>, String> {
    let mut ok = vec![true; table.rows()];
    if !constrained {
        return Ok(ok);
    }
    for c in CriteriaRow::criteria() {
        let column = table
            .require_bools(&CriteriaRow::column(c, "in_range"))
            .map_err(|e| e.to_string())?;
        for (o, v) in ok.iter_mut().zip(column) {
            *o &= *v == Some(true);
        }
    }
    Ok(ok)
}

/// A design of the rows and its point over some objectives.
#[derive(Clone, Debug)]
pub struct DesignPoint {
    pub generation: u64,
    pub index: u64,
    /// Its rows (one per event).
    pub rows: Vec<usize>,
    /// Its objectives in registry units: a K&C criterion its first row's, an event criterion
    /// its worst over its rows.
    pub point: Vec<f64>,
}

/// Each design (generation, index) of the rows whose rows are all ok, hold every objective
/// finite and pass `keep`, with its point over `objectives` (none without objectives).
pub fn design_points(
    table: &Table,
    objectives: &[CriterionId],
    keep: &dyn Fn(usize) -> bool,
) -> Result<Vec<DesignPoint>, String> {
    let missing = |name: &str| MissingColumn(name.into()).to_string();
    let index = table
        .require_u64s(names::INDEX)
        .map_err(|e| e.to_string())?;
    let generation = table
        .require_u64s(names::GENERATION)
        .map_err(|e| e.to_string())?;
    let values = objectives
        .iter()
        .map(|c| criterion_values(table, *c).ok_or_else(|| missing(c.entry().column)))
        .collect::<Result<Vec<_>, _>>()?;
    let status = table.strs(names::STATUS);
    let mut designs: BTreeMap<(u64, u64), Vec<usize>> = BTreeMap::new();
    for row in 0..table.rows() {
        if let (Some(g), Some(i)) = (generation[row], index[row]) {
            designs.entry((g, i)).or_default().push(row);
        }
    }
    let mut out = Vec::new();
    for ((g, i), rows_of) in designs {
        let healthy = rows_of.iter().all(|&r| {
            status.is_some_and(|s| Status::is_ok_cell(s[r].as_deref()))
                && values.iter().all(|v| v[r].is_some_and(f64::is_finite))
                && keep(r)
        });
        if !healthy || values.is_empty() {
            continue;
        }
        let point: Vec<f64> = objectives
            .iter()
            .zip(&values)
            .map(|(c, v)| {
                if c.entry().source == Source::Kc {
                    v[rows_of[0]].unwrap_or(f64::NAN)
                } else {
                    rows_of
                        .iter()
                        .map(|&r| v[r].unwrap_or(f64::NAN))
                        .fold(f64::NEG_INFINITY, f64::max)
                }
            })
            .collect();
        out.push(DesignPoint {
            generation: g,
            index: i,
            rows: rows_of,
            point,
        });
    }
    Ok(out)
}

/// Criterion `c` of every row, read without a model (None: the rows have no such column).
fn criterion_values(table: &Table, c: CriterionId) -> Option<Vec<Option<f64>>> {
    let x = table.f64s(c.entry().column)?;
    Some(x.iter().map(|v| c.from_column_alone((*v)?)).collect())
}
