//! What a sweep shows: counts, the best design per criterion, the share of designs with every
//! K&C response in range, the non-dominated set over the default criteria (MODEL.md 5: r1..r5),
//! and the rank correlation between the static longitudinal compliance and r4.
//!
//! The summary covers every criterion of the registry whose column the results hold; one that
//! needs the model to read its column (road_holding: the static wheel load) only where the
//! sweep's models are given. Rows are per design and event; the summary is per design. The
//! K&C criteria do not depend on the event; the event's criteria do, and a design's value of one
//! is its worst over the events (the robust choice), with r4's mean reported beside it. A
//! design counts as ok when every one of its events is.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;
use serde::ser::{SerializeMap, SerializeStruct, Serializer};

use super::baseline::{self, Baseline};
use super::relative::{self, GammaSummary};
use super::sensitivity::Sensitivity;
use super::{Manifest, SweepError};
use crate::model::Model;
use crate::model::criteria::{COUNT, Criteria, CriterionId, Source};
use crate::run::row::{CriteriaRow, Status};
use crate::run::store::{Table, names};
use crate::search::pareto;

/// The criterion the summary sorts the non-dominated set by and correlates with the compliance.
const R4: CriterionId = CriterionId::R4;

/// The criterion whose column is the static longitudinal compliance.
const COMPLIANCE: CriterionId = CriterionId::COMPLIANCE;

/// One design of a sweep, with its events folded.
#[derive(Clone, Debug)]
pub struct DesignSummary {
    /// The sample index.
    pub index: u64,
    pub design_kn_per_mm: [f64; 5],
    /// Every criterion of the registry, by [`CriterionId::index`]: a K&C criterion's value, an
    /// event's its worst over the events; NaN for a criterion the summary does not cover.
    pub criteria: Criteria,
    /// r4 averaged over the events.
    pub r4_mean: f64,
    /// The longitudinal compliance as its column holds it, mm/kN.
    pub compliance_mm_per_kn: f64,
    /// Every K&C response with a range (r1, r2, r3, r5) inside it.
    pub kc_in_range: bool,
}

impl DesignSummary {
    /// The default criteria's values, in order: the design's point in the non-dominated set.
    pub fn defaults(&self) -> Vec<f64> {
        CriterionId::defaults()
            .iter()
            .map(|c| self.criteria[c.index()])
            .collect()
    }
}

/// In JSON: `criteria` holds the default criteria in order (the non-dominated set's point),
/// `by_criterion` every criterion with a number, by its name.
impl Serialize for DesignSummary {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_struct("DesignSummary", 7)?;
        m.serialize_field("index", &self.index)?;
        m.serialize_field("design_kN_per_mm", &self.design_kn_per_mm)?;
        m.serialize_field("criteria", &self.defaults())?;
        m.serialize_field("r4_mean", &self.r4_mean)?;
        m.serialize_field(
            "longitudinal_compliance_mm_per_kN",
            &self.compliance_mm_per_kn,
        )?;
        m.serialize_field("kc_in_range", &self.kc_in_range)?;
        m.serialize_field("by_criterion", &ByCriterion(&self.criteria))?;
        m.end()
    }
}

/// Every criterion with a number, as a map from its name, in registry order.
struct ByCriterion<'a>(&'a Criteria);

impl Serialize for ByCriterion<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(None)?;
        for c in CriterionId::ALL {
            let v = self.0[c.index()];
            if !v.is_nan() {
                m.serialize_entry(c.name(), &v)?;
            }
        }
        m.end()
    }
}

/// The best design for one criterion.
#[derive(Clone, Debug, Serialize)]
pub struct Best {
    pub criterion: String,
    pub value: f64,
    pub index: u64,
    #[serde(rename = "design_kN_per_mm")]
    pub design_kn_per_mm: [f64; 5],
}

/// Spearman's rank correlation with its 95 % confidence interval (Fisher's z with the
/// Fieller-Hartley-Pearson variance 1.06 / (n - 3)).
#[derive(Clone, Debug, Serialize)]
pub struct Correlation {
    pub rho: f64,
    pub ci95: [f64; 2],
    pub n: usize,
}

/// The summary of a results directory.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub sweep_file: String,
    pub rows: usize,
    pub designs: usize,
    pub events: usize,
    /// Parts present of the sweep's whole.
    pub parts_present: usize,
    pub parts: usize,
    /// Designs whose every event finished.
    pub ok: usize,
    /// Designs with a diverged event.
    pub diverged: usize,
    /// Over the ok designs: the default criteria (an event's the worst over the events), r4's
    /// mean (several events), the compliance in mm/kN, then the other criteria covered.
    pub best: Vec<Best>,
    /// Share of the ok designs with every K&C response with a range (r1, r2, r3, r5) in it.
    pub kc_in_range_share: f64,
    /// The non-dominated set over the default criteria (an event's the worst over the events),
    /// sorted by r4.
    pub non_dominated: Vec<DesignSummary>,
    /// Longitudinal compliance against r4 (the mean over events), over the ok designs.
    pub spearman_compliance_r4: Option<Correlation>,
    /// The same, event by event (when there are several).
    pub spearman_compliance_r4_by_event: Vec<Option<Correlation>>,
    /// The criteria covered, in registry order.
    pub criteria: Vec<CriterionId>,
    /// The events' names, in event order, where the scenario lists its `[[events]]`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub event_names: Vec<String>,
    /// gamma relative to the sweep's reference design (`[sweep] reference_kn_per_mm`),
    /// event by event; absent without one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub relative: Option<GammaSummary>,
    /// The Sobol indices of a Saltelli sweep (`sensitivity`), by output name.
    #[serde(skip_serializing_if = "Sensitivity::is_empty")]
    pub sensitivity: Sensitivity,
}

/// Why a table could not be summarized.
pub use crate::run::store::MissingColumn;

/// The criteria of the registry that `table` holds the column of and that can be read without
/// a model, or with `models` where they are given: what a summary covers.
pub fn covered(table: &Table, models: Option<&[Model]>) -> Vec<CriterionId> {
    CriterionId::ALL
        .into_iter()
        .filter(|c| table.f64s(c.entry().column).is_some())
        .filter(|c| models.is_some() || !c.needs_model())
        .collect()
}

/// The per-design view of a sweep's rows, over the criteria `criteria` (see [`covered`]),
/// each read with the model of its row's event (`models`, one per event) where given;
/// diverged designs are counted, not returned.
pub fn designs(
    table: &Table,
    events: usize,
    criteria: &[CriterionId],
    models: Option<&[Model]>,
) -> Result<(Vec<DesignSummary>, usize), MissingColumn> {
    let f64s = |name: &str| table.require_f64s(name);
    let index = table.require_u64s(names::INDEX)?;
    let status = table.require_strs(names::STATUS)?;
    let event = match models {
        Some(_) => Some(table.require_u64s(names::EVENT)?),
        None => None,
    };
    let compliance = f64s(COMPLIANCE.entry().column)?;
    // The default criteria are what a sweep is about: their columns must be there.
    for c in CriterionId::defaults() {
        f64s(c.entry().column)?;
    }
    let columns: Vec<(CriterionId, &[Option<f64>])> = criteria
        .iter()
        .map(|&c| Ok((c, f64s(c.entry().column)?)))
        .collect::<Result<_, MissingColumn>>()?;
    let ranges: Vec<&[Option<bool>]> = CriteriaRow::criteria()
        .map(|c| {
            let name = CriteriaRow::column(c, "in_range");
            table.require_bools(&name)
        })
        .collect::<Result<_, _>>()?;
    let k: Vec<&[Option<f64>]> = (1..=5)
        .map(|i| f64s(&names::design_k(i)))
        .collect::<Result<_, _>>()?;
    // A design needs every default criterion of the event at every event to count as ok.
    let required: Vec<&[Option<f64>]> = CriterionId::defaults()
        .into_iter()
        .filter(|c| c.entry().source != Source::Kc)
        .map(|c| f64s(c.entry().column))
        .collect::<Result<_, _>>()?;
    // Criterion `c`'s value in row `row`, read with the model of the row's event.
    let model_of = |row: usize| {
        let e = event?[row]?;
        models?.get(usize::try_from(e).ok()?)
    };
    let read = |c: CriterionId, values: &[Option<f64>], row: usize| -> Option<f64> {
        let x = values[row]?;
        match model_of(row) {
            Some(m) => Some(c.from_column(x, m)),
            None => c.from_column_alone(x),
        }
    };

    // Rows of one design, in any order.
    let mut by_design: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (row, i) in index.iter().enumerate() {
        by_design
            .entry(i.unwrap_or(u64::MAX))
            .or_default()
            .push(row);
    }
    let mut out = Vec::with_capacity(by_design.len());
    let mut diverged = 0;
    for (&i, rows) in &by_design {
        let healthy = rows.len() == events
            && rows.iter().all(|&r| {
                Status::is_ok_cell(status[r].as_deref()) && required.iter().all(|c| c[r].is_some())
            });
        if !healthy {
            diverged += 1;
            continue;
        }
        let first = rows[0];
        // Each event's value of `c`; None where a row has none.
        let per_event = |c: CriterionId, values: &[Option<f64>]| -> Option<Vec<f64>> {
            rows.iter().map(|&r| read(c, values, r)).collect()
        };
        let mut values = [f64::NAN; COUNT];
        let mut r4_mean = f64::NAN;
        for &(c, column) in &columns {
            values[c.index()] = if c.entry().source == Source::Kc {
                read(c, column, first).unwrap_or(f64::NAN)
            } else {
                let Some(v) = per_event(c, column) else {
                    continue;
                };
                if c == R4 {
                    r4_mean = v.iter().sum::<f64>() / v.len() as f64;
                }
                v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            };
        }
        out.push(DesignSummary {
            index: i,
            design_kn_per_mm: std::array::from_fn(|j| k[j][first].unwrap_or(f64::NAN)),
            criteria: values,
            r4_mean,
            compliance_mm_per_kn: compliance[first].unwrap_or(f64::NAN),
            kc_in_range: ranges.iter().all(|c| c[first] == Some(true)),
        });
    }
    Ok((out, diverged))
}

/// `first..last` of the default criteria's names (`r1..r5`).
fn defaults_span() -> String {
    let d = CriterionId::defaults();
    match (d.first(), d.last()) {
        (Some(a), Some(b)) if a != b => format!("{a}..{b}"),
        (Some(a), _) => a.to_string(),
        _ => String::new(),
    }
}

/// Summarizes `table`, the rows of the directory that `manifest` describes; `models` are the
/// sweep's, one per event, where known (without them, a criterion that needs the model is
/// left out).
pub fn summarize(
    manifest: &Manifest,
    table: &Table,
    parts_present: usize,
    models: Option<&[Model]>,
) -> Result<(Summary, Vec<DesignSummary>, Vec<bool>), MissingColumn> {
    let events = manifest.sweep.events.len();
    let criteria = covered(table, models);
    let (designs, diverged) = designs(table, events, &criteria, models)?;
    let mut best = Vec::new();
    let mut consider = |name: &str, value: &dyn Fn(&DesignSummary) -> f64| {
        let found = designs
            .iter()
            .filter(|d| value(d).is_finite())
            .min_by(|a, b| value(a).total_cmp(&value(b)));
        if let Some(d) = found {
            best.push(Best {
                criterion: name.into(),
                value: value(d),
                index: d.index,
                design_kn_per_mm: d.design_kn_per_mm,
            });
        }
    };
    let label = |c: CriterionId| {
        if c.entry().source != Source::Kc && events > 1 {
            format!("{c}_worst")
        } else {
            c.to_string()
        }
    };
    // The defaults, r4's mean and the compliance in mm/kN first, as before the other
    // criteria joined.
    let (defaults, others): (Vec<CriterionId>, Vec<CriterionId>) =
        criteria.iter().partition(|c| c.entry().default);
    for c in defaults {
        consider(&label(c), &|d| d.criteria[c.index()]);
    }
    if events > 1 {
        consider(&format!("{R4}_mean"), &|d| d.r4_mean);
    }
    consider(COMPLIANCE.entry().column, &|d| d.compliance_mm_per_kn);
    // The compliance is listed once, in its column's unit (mm/kN), above.
    for c in others.into_iter().filter(|&c| c != COMPLIANCE) {
        consider(&label(c), &|d| d.criteria[c.index()]);
    }

    let points: Vec<Vec<f64>> = designs.iter().map(DesignSummary::defaults).collect();
    let members = pareto::non_dominated(&points);
    let mut flags = vec![false; designs.len()];
    for &m in &members {
        flags[m] = true;
    }
    let mut non_dominated: Vec<DesignSummary> =
        members.iter().map(|&m| designs[m].clone()).collect();
    non_dominated.sort_by(|a, b| a.criteria[R4.index()].total_cmp(&b.criteria[R4.index()]));

    let compliance: Vec<f64> = designs.iter().map(|d| d.compliance_mm_per_kn).collect();
    let r4_mean: Vec<f64> = designs.iter().map(|d| d.r4_mean).collect();
    let by_event = if events > 1 {
        by_event_correlations(table, events)
    } else {
        Vec::new()
    };
    let ok = designs.len();
    let sensitivity = super::sensitivity::of_sweep(&manifest.sweep, table, &criteria, models)?;
    let summary = Summary {
        sweep_file: manifest.sweep_file.clone(),
        rows: table.rows(),
        designs: ok + diverged,
        events,
        parts_present,
        parts: manifest.batches,
        ok,
        diverged,
        best,
        kc_in_range_share: if ok == 0 {
            0.0
        } else {
            designs.iter().filter(|d| d.kc_in_range).count() as f64 / ok as f64
        },
        non_dominated,
        spearman_compliance_r4: spearman(&compliance, &r4_mean),
        spearman_compliance_r4_by_event: by_event,
        criteria,
        event_names: manifest
            .sweep
            .events
            .iter()
            .map(|e| e.name.clone())
            .collect::<Option<Vec<_>>>()
            .unwrap_or_default(),
        relative: manifest
            .sweep
            .reference
            .and_then(|r| relative::summary(r, table, events)),
        sensitivity,
    };
    Ok((summary, designs, flags))
}

/// Compliance against r4 over the ok rows of each event.
fn by_event_correlations(table: &Table, events: usize) -> Vec<Option<Correlation>> {
    let (Some(event), Some(r4), Some(c)) = (
        table.u64s("event"),
        table.f64s(R4.entry().column),
        table.f64s(COMPLIANCE.entry().column),
    ) else {
        return vec![None; events];
    };
    (0..events as u64)
        .map(|e| {
            let (x, y): (Vec<f64>, Vec<f64>) = (0..table.rows())
                .filter(|&r| event[r] == Some(e))
                .filter_map(|r| Some((c[r]?, r4[r]?)))
                .unzip();
            spearman(&x, &y)
        })
        .collect()
}

/// Ranks from 1, ties given their average rank.
fn ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut out = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && x[order[j + 1]] == x[order[i]] {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        for &o in &order[i..=j] {
            out[o] = rank;
        }
        i = j + 1;
    }
    out
}

/// Spearman's rho of `x` and `y` (Pearson's correlation of their ranks), None below 4 points
/// or when either is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<Correlation> {
    let n = x.len();
    if n < 4 || y.len() != n {
        return None;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let mean = (n as f64 + 1.0) / 2.0;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mean) * (b - mean);
        sxx += (a - mean) * (a - mean);
        syy += (b - mean) * (b - mean);
    }
    if sxx == 0.0 || syy == 0.0 {
        return None;
    }
    let rho = sxy / (sxx * syy).sqrt();
    let z = rho.clamp(-0.999_999_999, 0.999_999_999).atanh();
    let half = 1.96 * (1.06 / (n as f64 - 3.0)).sqrt();
    Some(Correlation {
        rho,
        ci95: [(z - half).tanh(), (z + half).tanh()],
        n,
    })
}

/// A sweep's results directory read and summarized: what its figures and explorer show.
#[derive(Debug)]
pub struct Summarized {
    pub manifest: Manifest,
    pub table: Table,
    /// The sweep's models (one per event) where known.
    pub models: Option<Vec<Model>>,
    pub summary: Summary,
    pub designs: Vec<DesignSummary>,
    /// Each design's flag: non-dominated.
    pub flags: Vec<bool>,
    /// Criteria whose column the rows hold but that need the sweep's models, which are not
    /// known: left out of the summary.
    pub left_out: Vec<CriterionId>,
    /// C0 on each event, where the models are known.
    pub baseline: Option<Baseline>,
}

impl Summarized {
    /// The note on the criteria left out of the summary, where there are any.
    pub fn left_out_note(&self) -> Option<String> {
        let names: Vec<&str> = self.left_out.iter().map(|c| c.name()).collect();
        (!names.is_empty()).then(|| {
            format!(
                "note: {} left out of the summary: it needs the sweep's scenario, and {} is not \
                 found from here or is no longer this sweep's",
                names.join(", "),
                self.manifest.sweep_file
            )
        })
    }
}

/// Reads every part in `dir`, once each has passed its checks, and summarizes them. `models`
/// are the sweep's (one per event); None: those of the sweep file the manifest names, where it
/// is found unchanged, else the criteria that need them are left out ([`Summarized::left_out`]).
pub fn read_dir(dir: &Path, models: Option<&[Model]>) -> Result<Summarized, SweepError> {
    let (manifest, present) = super::verified(dir)?;
    let table = super::layout().read_dir(dir)?;
    let models = match models {
        Some(m) => Some(m.to_vec()),
        None => manifest.models(),
    };
    let (summary, designs, flags) = summarize(&manifest, &table, present.len(), models.as_deref())
        .map_err(|e| SweepError::Summary {
            dir: dir.to_path_buf(),
            message: e.to_string(),
        })?;
    let left_out = CriterionId::ALL
        .into_iter()
        .filter(|c| c.needs_model() && !summary.criteria.contains(c))
        .filter(|c| table.f64s(c.entry().column).is_some())
        .collect();
    let baseline = models
        .as_deref()
        .map(|m| baseline::on_events(m, &summary.criteria, &summary.event_names));
    Ok(Summarized {
        manifest,
        table,
        models,
        summary,
        designs,
        flags,
        left_out,
        baseline,
    })
}

/// The summary as a table for people.
pub fn text(s: &Summary) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(out, "sweep {}", s.sweep_file);
    let _ = writeln!(
        out,
        "  parts {} of {}, rows {}, designs {} ({} ok, {} diverged), events {}",
        s.parts_present, s.parts, s.rows, s.designs, s.ok, s.diverged, s.events
    );
    let _ = writeln!(
        out,
        "  every K&C response in range: {:.1} % of the ok designs",
        100.0 * s.kc_in_range_share
    );
    let _ = writeln!(out, "  best design per criterion:");
    for b in &s.best {
        let k: Vec<String> = b
            .design_kn_per_mm
            .iter()
            .map(|k| format!("{k:.3}"))
            .collect();
        let _ = writeln!(
            out,
            "    {:<34} {:>12.5e}  sample {:>7}  k = [{}] kN/mm",
            b.criterion,
            b.value,
            b.index,
            k.join(", ")
        );
    }
    let _ = writeln!(
        out,
        "  non-dominated over {}: {} designs (lowest {R4} first)",
        defaults_span(),
        s.non_dominated.len()
    );
    for d in s.non_dominated.iter().take(10) {
        let k: Vec<String> = d
            .design_kn_per_mm
            .iter()
            .map(|k| format!("{k:.3}"))
            .collect();
        let r: Vec<String> = d.defaults().iter().map(|r| format!("{r:.3e}")).collect();
        let _ = writeln!(
            out,
            "    sample {:>7}  k = [{}]  r = [{}]",
            d.index,
            k.join(", "),
            r.join(", ")
        );
    }
    if s.non_dominated.len() > 10 {
        let _ = writeln!(
            out,
            "    ... ({} more; --json lists all)",
            s.non_dominated.len() - 10
        );
    }
    match &s.spearman_compliance_r4 {
        Some(c) => {
            let _ = writeln!(
                out,
                "  Spearman rho(longitudinal compliance, {R4}) = {:+.3}, 95 % CI [{:+.3}, {:+.3}], n = {}",
                c.rho, c.ci95[0], c.ci95[1], c.n
            );
        }
        None => {
            let _ = writeln!(
                out,
                "  Spearman rho(longitudinal compliance, {R4}): too few ok designs"
            );
        }
    }
    for (e, c) in s.spearman_compliance_r4_by_event.iter().enumerate() {
        if let Some(c) = c {
            let name = s
                .event_names
                .get(e)
                .map_or(String::new(), |n| format!(" {n:?}"));
            let _ = writeln!(
                out,
                "    event {e}{name}: rho = {:+.3}, 95 % CI [{:+.3}, {:+.3}]",
                c.rho, c.ci95[0], c.ci95[1]
            );
        }
    }
    if let Some(g) = &s.relative {
        out.push_str(&relative::text(g, &s.event_names));
    }
    out.push_str(&super::sensitivity::text(&s.sensitivity));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::{Backend, CpuBackend, Evaluation, NoProgress, Precision};
    use crate::run::row::Source as RowSource;
    use crate::run::sweep::SweepFile;

    /// A sweep of 12 designs on two events, and its rows as a results table; its study asks
    /// for brake_band, so that the rows hold every criterion's column.
    fn small_sweep() -> (SweepFile, Table) {
        let text = "[objectives]\ncriteria = [\"r4\", \"brake_band\"]\n\
                    [sweep]\nvary = [\"k1\", \"k3\"]\ncount = 12\nbatch = 12\nseed = 3\n\
                    [[sweep.events]]\n[[sweep.events]]\nspeed_km_h = 40.0\n";
        let file = super::super::spec::parse(text, "test.toml").unwrap();
        let designs = super::super::designs(&file.spec);
        let mut cpu = CpuBackend::new(Precision::F64);
        let per_event: Vec<Vec<Evaluation>> = file
            .models
            .iter()
            .map(|m| cpu.evaluate(m, &designs, &NoProgress).unwrap())
            .collect();
        let rows =
            super::super::write::batch_rows(&file, 0, &per_event, None, &RowSource::of(&cpu));
        let table = super::super::layout()
            .with_brake(true)
            .table(&rows)
            .unwrap();
        (file, table)
    }

    #[test]
    fn the_summary_covers_every_criterion_whose_column_the_results_hold() {
        let (file, table) = small_sweep();
        let manifest = Manifest::of(&file, Precision::F64);
        let (s, designs, _) = summarize(&manifest, &table, 1, Some(&file.models)).unwrap();
        let with_column: Vec<CriterionId> = CriterionId::ALL
            .into_iter()
            .filter(|c| table.f64s(c.entry().column).is_some())
            .collect();
        assert_eq!(with_column, CriterionId::ALL, "the rows hold every column");
        assert_eq!(s.criteria, with_column);
        assert_eq!(s.ok, 12);
        for c in CriterionId::ALL {
            let label = match c.entry().source {
                // Listed once, in its column's unit.
                _ if c == COMPLIANCE => c.entry().column.to_string(),
                Source::Kc => c.to_string(),
                _ => format!("{c}_worst"),
            };
            assert!(
                s.best.iter().any(|b| b.criterion == label),
                "no best {label}"
            );
            for d in &designs {
                assert!(d.criteria[c.index()].is_finite(), "{c} of {}", d.index);
            }
        }
        let json = serde_json::to_value(&s).unwrap();
        for d in json["non_dominated"].as_array().unwrap() {
            for c in CriterionId::ALL {
                assert!(d["by_criterion"][c.name()].is_f64(), "{c}");
            }
            let defaults = d["criteria"].as_array().unwrap();
            assert_eq!(defaults.len(), CriterionId::defaults().len());
            assert_eq!(defaults[R4.index()], d["by_criterion"]["r4"]);
        }
        // road_holding: each event's column over that event's static wheel load, the worst.
        let (index, event) = (table.u64s("index").unwrap(), table.u64s("event").unwrap());
        let std = table
            .f64s(CriterionId::ROAD_HOLDING.entry().column)
            .unwrap();
        for d in &designs {
            let worst = (0..table.rows())
                .filter(|&r| index[r] == Some(d.index))
                .map(|r| std[r].unwrap() / file.models[event[r].unwrap() as usize].tire.load)
                .fold(f64::NEG_INFINITY, f64::max);
            assert_eq!(d.criteria[CriterionId::ROAD_HOLDING.index()], worst);
        }
    }

    #[test]
    fn without_the_model_a_criterion_that_needs_it_is_left_out() {
        let (file, table) = small_sweep();
        let manifest = Manifest::of(&file, Precision::F64);
        let (with, a, _) = summarize(&manifest, &table, 1, Some(&file.models)).unwrap();
        let (without, b, _) = summarize(&manifest, &table, 1, None).unwrap();
        let expected: Vec<CriterionId> = CriterionId::ALL
            .into_iter()
            .filter(|c| !c.needs_model())
            .collect();
        assert_eq!(without.criteria, expected);
        assert!(!without.criteria.contains(&CriterionId::ROAD_HOLDING));
        for (x, y) in a.iter().zip(&b) {
            for &c in &expected {
                assert_eq!(
                    x.criteria[c.index()].to_bits(),
                    y.criteria[c.index()].to_bits()
                );
            }
            assert!(y.criteria[CriterionId::ROAD_HOLDING.index()].is_nan());
        }
        assert_eq!(with.best.len(), without.best.len() + 1);
        assert_eq!(with.non_dominated.len(), without.non_dominated.len());
    }

    #[test]
    fn a_missing_column_leaves_its_criterion_out_unless_it_is_a_default() {
        let (file, mut table) = small_sweep();
        let manifest = Manifest::of(&file, Precision::F64);
        let comfort = CriterionId::COMFORT.entry().column;
        table.columns.retain(|(name, _)| name != comfort);
        let (s, _, _) = summarize(&manifest, &table, 1, Some(&file.models)).unwrap();
        assert!(!s.criteria.contains(&CriterionId::COMFORT));
        assert_eq!(s.criteria.len(), COUNT - 1);
        let r3 = CriterionId::R3.entry().column;
        table.columns.retain(|(name, _)| name != r3);
        let err = summarize(&manifest, &table, 1, Some(&file.models)).unwrap_err();
        assert_eq!(err.0, r3);
    }

    #[test]
    fn spearman_of_monotone_and_reversed_data() {
        let x: Vec<f64> = (0..50).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| v.powi(3) + 1.0).collect();
        let c = spearman(&x, &y).unwrap();
        assert!((c.rho - 1.0).abs() < 1e-12);
        let rev: Vec<f64> = y.iter().rev().copied().collect();
        let c = spearman(&x, &rev).unwrap();
        assert!((c.rho + 1.0).abs() < 1e-12);
        assert!(spearman(&x[..3], &y[..3]).is_none());
        assert!(spearman(&x, &vec![1.0; 50]).is_none());
    }

    #[test]
    fn spearman_matches_the_textbook_formula_without_ties() {
        // rho = 1 - 6 sum d^2 / (n (n^2 - 1)) when no value repeats.
        let x = [3.0, 1.0, 4.0, 1.5, 5.0, 9.0, 2.0, 6.0];
        let y = [2.0, 7.0, 1.0, 8.0, 2.8, 1.8, 2.9, 0.5];
        let (rx, ry) = (ranks(&x), ranks(&y));
        let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b).powi(2)).sum();
        let n = x.len() as f64;
        let expected = 1.0 - 6.0 * d2 / (n * (n * n - 1.0));
        let c = spearman(&x, &y).unwrap();
        assert!((c.rho - expected).abs() < 1e-12, "{} vs {expected}", c.rho);
        assert!(c.ci95[0] < c.rho && c.rho < c.ci95[1]);
    }

    #[test]
    fn ties_share_their_average_rank() {
        assert_eq!(ranks(&[2.0, 1.0, 2.0, 3.0]), vec![2.5, 1.0, 2.5, 4.0]);
    }
}
