//! The explorer's data from a results directory's rows: a sweep's (with its summary: the
//! non-dominated set, the Sobol indices) or an optimization's (with its `_result.json`: C0 and
//! C1). One entry per row, a design on one event, as the parts hold them.

use std::collections::HashSet;

use serde_json::{Map, Value};

use super::{
    Column, Explorer, Labels, MAX_DRAWN, Mark, PLOTLY_VERSION, Reference, Role, Sensitivity,
    SensitivityEntry, Simulate,
};
use crate::model::Model;
use crate::model::criteria::{CriterionId, Source};
use crate::run::optimize::report::{BasinReport, Named, RunReport};
use crate::run::optimize::rows::RunRows;
use crate::run::store::schema::{FACTOR_PREFIX, RELATIVE_PREFIX};
use crate::run::store::{Table, names as cols};
use crate::run::sweep::baseline::Baseline;
use crate::run::sweep::spec::FactorDim;
use crate::run::sweep::summary::{Summarized, Summary};

/// The k1..k5 columns of `table`, kN/mm.
fn k_columns(table: &Table) -> Result<Vec<Column>, String> {
    (1..=5)
        .map(|i| {
            let values = table
                .require_f64s(&cols::design_k(i))
                .map_err(|e| e.to_string())?;
            Ok(Column {
                key: format!("k{i}"),
                unit: "kN/mm".into(),
                what: format!("axial stiffness of rod {i}'s bushings"),
                role: Role::K,
                per_event: false,
                values: values.to_vec(),
            })
        })
        .collect()
}

/// The design factors' columns of `table` (`factor_<name>`, MODEL.md 2.1), each an axis,
/// with its unit and field from `dims` where the sweep's manifest gives them.
fn factor_columns(table: &Table, dims: &[FactorDim]) -> Vec<Column> {
    table
        .columns
        .iter()
        .filter_map(|(name, _)| {
            let key = name.strip_prefix(FACTOR_PREFIX)?;
            let dim = dims.iter().find(|d| d.name == key);
            Some(Column {
                key: key.to_string(),
                unit: dim.map_or(String::new(), |d| d.unit.clone()),
                what: match dim {
                    Some(d) => format!("design factor {} ({})", d.field, d.unit),
                    None => "design factor".into(),
                },
                role: Role::Factor,
                per_event: false,
                values: table.f64s(name)?.to_vec(),
            })
        })
        .collect()
}

/// The rows' values relative to the sweep's reference design on their own cars
/// (`relative_<name>`, `[sweep] reference_kn_per_mm`), each an axis beside the criteria and,
/// like them, of its row's event.
fn relative_columns(table: &Table) -> Vec<Column> {
    table
        .columns
        .iter()
        .filter_map(|(name, _)| {
            let key = name.strip_prefix(RELATIVE_PREFIX)?;
            let what = if key == crate::run::sweep::relative::GAMMA {
                "gamma: the largest weighted ratio of the objectives to the reference design's \
                 on the row's own car"
                    .to_string()
            } else {
                format!("{key} over the reference design's {key} on the row's own car")
            };
            Some(Column {
                key: name.clone(),
                unit: "ratio".into(),
                what,
                role: Role::Criterion,
                per_event: true,
                values: table.f64s(name)?.to_vec(),
            })
        })
        .collect()
}

/// Criterion `c` of every row of `table`, each read with the model of its row's event where
/// `models` are given (None: a criterion that needs the model is not read).
fn criterion_column(
    table: &Table,
    c: CriterionId,
    models: Option<&[Model]>,
) -> Result<Option<Column>, String> {
    let name = c.entry().column;
    let x = table.require_f64s(name).map_err(|e| e.to_string())?;
    let event = table.u64s(cols::EVENT);
    let model_of = |row: usize| {
        let e = usize::try_from(event?[row]?).ok()?;
        models?.get(e)
    };
    if c.needs_model() && models.is_none() {
        return Ok(None);
    }
    let (unit, factor) = c.shown();
    let values = x
        .iter()
        .enumerate()
        .map(|(row, v)| {
            let v = (*v)?;
            match model_of(row) {
                Some(m) => Some(c.from_column(v, m) * factor),
                None => c.from_column_alone(v).map(|v| v * factor),
            }
        })
        .collect();
    Ok(Some(Column {
        key: c.name().into(),
        unit: unit.into(),
        what: c.describe().into(),
        role: Role::Criterion,
        per_event: c.entry().source != Source::Kc,
        values,
    }))
}

/// With progressive bushings (MODEL.md 1.3), each rod's tangent and static deflection at rest
/// (`kt1`.., `d1`..), for the menus, the table and the CSV; none for linear bushings.
fn bushing_columns(table: &Table) -> Vec<Column> {
    let groups = [
        ("bushing_tangent_kN_per_mm_", "kt", "kN/mm", "tangent"),
        ("bushing_static_deflection_mm_", "d", "mm", "deflection"),
    ];
    let mut out = Vec::new();
    for (prefix, key, unit, what) in groups {
        for i in 1..=5 {
            if let Some(values) = table.f64s(&format!("{prefix}{i}")) {
                out.push(Column {
                    key: format!("{key}{i}"),
                    unit: unit.into(),
                    what: format!("rod {i}'s bushing {what} at rest (progressive bushings)"),
                    role: Role::Extra,
                    per_event: false,
                    values: values.to_vec(),
                });
            }
        }
    }
    out
}

/// A u64 column as numbers.
fn extra_u64(table: &Table, name: &str, what: &str) -> Option<Column> {
    let v = table.u64s(name)?;
    Some(Column {
        key: name.into(),
        unit: String::new(),
        what: what.into(),
        role: Role::Extra,
        per_event: false,
        values: v.iter().map(|x| x.map(|x| x as f64)).collect(),
    })
}

/// The text columns the page shows: status, event_name and a Saltelli sweep's block.
fn labels(table: &Table) -> Vec<Labels> {
    [cols::STATUS, cols::EVENT_NAME, cols::BLOCK]
        .into_iter()
        .filter_map(|name| {
            let v = table.strs(name)?;
            (name == cols::STATUS || v.iter().any(Option::is_some)).then(|| Labels::of(name, v))
        })
        .collect()
}

/// `first, ..., last` of the criteria's names.
fn names(criteria: &[CriterionId]) -> String {
    criteria
        .iter()
        .map(|c| c.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The explorer of a sweep read as `s`: its rows, their summary, the sweep's models (one per
/// event) where known (they read the criteria that need them) and C0 on its events.
pub fn of_sweep(source: &str, s: &Summarized) -> Result<Explorer, String> {
    let (manifest, table, summary) = (&s.manifest, &s.table, &s.summary);
    let events = summary.events;
    let index = table
        .require_u64s(cols::INDEX)
        .map_err(|e| e.to_string())?
        .to_vec();
    let (columns, mut notes) = sweep_columns(s)?;
    let (non_dominated, non_dominated_note) = sweep_non_dominated(summary, &index);
    let (references, c0_notes) = sweep_references(s);
    notes.extend(c0_notes);
    Ok(Explorer {
        kind: "sweep",
        title: format!(
            "{}: {} designs x {} event{}",
            manifest.sweep_file,
            summary.designs,
            events,
            if events == 1 { "" } else { "s" }
        ),
        source: source.into(),
        rows_note: format!(
            "one entry per row of the dataset: a design on one event ({} designs x {} \
             event{}, {} of {} parts present)",
            summary.designs,
            events,
            if events == 1 { "" } else { "s" },
            summary.parts_present,
            summary.parts
        ),
        rows: table.rows(),
        index,
        columns,
        labels: labels(table),
        non_dominated,
        non_dominated_note,
        references,
        simulate: Simulate {
            scenario: Some(manifest.sweep_file.clone()),
            event: events > 1 && !summary.event_names.is_empty(),
            note: (events > 1 && summary.event_names.is_empty()).then(|| {
                "the sweep's [[sweep.events]] are not the scenario's [[events]]: the line \
                 runs the scenario's own event"
                    .to_string()
            }),
        },
        sensitivity: sweep_sensitivity(summary),
        notes,
        version: env!("CARGO_PKG_VERSION").into(),
        plotly: PLOTLY_VERSION,
        max_drawn: MAX_DRAWN,
    })
}

/// A sweep's columns: the stiffnesses, the summary's criteria (those that need the models
/// only where they are known), the values relative to a reference design, the event's
/// position over several events and the bushings'; with a note naming the criteria left out
/// for want of the models.
fn sweep_columns(s: &Summarized) -> Result<(Vec<Column>, Vec<String>), String> {
    let (table, summary) = (&s.table, &s.summary);
    let models = s.models.as_deref();
    let mut columns = k_columns(table)?;
    columns.extend(factor_columns(table, &s.manifest.sweep.factors));
    let mut notes = Vec::new();
    for &c in &summary.criteria {
        if let Some(col) = criterion_column(table, c, models)? {
            columns.push(col);
        }
    }
    columns.extend(relative_columns(table));
    if summary.events > 1 {
        columns.extend(extra_u64(
            table,
            cols::EVENT,
            "the event's position in the sweep",
        ));
    }
    columns.extend(bushing_columns(table));
    let left_out: Vec<CriterionId> = CriterionId::ALL
        .into_iter()
        .filter(|c| !summary.criteria.contains(c) && table.f64s(c.entry().column).is_some())
        .collect();
    if !left_out.is_empty() {
        notes.push(format!(
            "{} left out: it needs the sweep's scenario, and {} is not found from here or is no \
             longer this sweep's",
            names(&left_out),
            s.manifest.sweep_file
        ));
    }
    Ok((columns, notes))
}

/// Each row's flag (1: its design is in the summary's non-dominated set), and what the flag
/// means.
fn sweep_non_dominated(summary: &Summary, index: &[Option<u64>]) -> (Vec<u8>, String) {
    let members: HashSet<u64> = summary.non_dominated.iter().map(|d| d.index).collect();
    let flags = index
        .iter()
        .map(|i| u8::from(i.is_some_and(|i| members.contains(&i))))
        .collect();
    let note = format!(
        "{} of {} designs non-dominated over {}{} (the summary's set); every row of such a \
         design is flagged",
        members.len(),
        summary.designs,
        names(&CriterionId::defaults()),
        if summary.events > 1 {
            ", an event's criterion taken as its worst over the events"
        } else {
            ""
        }
    );
    (flags, note)
}

/// C0 on the sweep's events with the baseline's notes, or the note that says why it is not
/// shown.
fn sweep_references(s: &Summarized) -> (Vec<Reference>, Vec<String>) {
    match (s.models.as_deref(), &s.baseline) {
        (Some(models), Some(b)) => (
            sweep_c0(b, models.len(), &s.summary.event_names),
            b.notes.clone(),
        ),
        _ => (
            Vec::new(),
            vec![format!(
                "C0 not shown: its scenario, {}, is not found from here (run `silentblock \
                 explore` from the directory the sweep ran in)",
                s.manifest.sweep_file
            )],
        ),
    }
}

/// A Saltelli sweep's indices as the page draws them; None for another sampler.
fn sweep_sensitivity(summary: &Summary) -> Option<Sensitivity> {
    (!summary.sensitivity.is_empty()).then(|| Sensitivity {
        base: summary.sensitivity.base,
        evaluations: summary.sensitivity.evaluations,
        note: "Saltelli design; first order by Saltelli 2010, total by Jansen; whiskers: 95 % \
               bootstrap intervals; _log: on the criterion's logarithm"
            .into(),
        entries: summary
            .sensitivity
            .entries
            .iter()
            .map(|(name, e)| SensitivityEntry {
                name: name.clone(),
                vary: e.vary.clone(),
                first: e.indices.first.clone(),
                first_ci: e.indices.first_ci.clone(),
                total: e.indices.total.clone(),
                total_ci: e.indices.total_ci.clone(),
                n: e.indices.n,
            })
            .collect(),
    })
}

/// C0, the scenario's baseline, on each of the sweep's `events` that it was evaluated on (by
/// the CPU reference, in f64: [`Baseline`]), with its finite criteria.
fn sweep_c0(b: &Baseline, events: usize, event_names: &[String]) -> Vec<Reference> {
    b.events
        .iter()
        .map(|ev| {
            let mut values = k_values(&b.k_kn_per_mm);
            for (c, v) in &ev.criteria {
                values.insert(c.name().into(), (*v * c.shown().1).into());
            }
            let e = ev.event;
            let event = match (events, event_names.get(e)) {
                (1, _) => None,
                (_, Some(n)) => Some(n.clone()),
                (_, None) => Some(format!("event {e}")),
            };
            Reference {
                name: event.as_ref().map_or("C0".into(), |n| format!("C0 {n}")),
                mark: Mark::C0,
                note: "the scenario's baseline, evaluated by the CPU reference (f64)".into(),
                event,
                gamma: None,
                k: b.k_kn_per_mm,
                values,
            }
        })
        .collect()
}

/// k1..k5 by key.
fn k_values(k: &[f64; 5]) -> Map<String, Value> {
    k.iter()
        .enumerate()
        .map(|(i, &x)| (format!("k{}", i + 1), x.into()))
        .collect()
}

/// A design of a run's report (stiffnesses `k`, criteria `criteria`) as a reference marked
/// `mark`, its criteria unmarked by event.
fn result_reference(
    k: [f64; 5],
    criteria: Option<&Named>,
    (name, mark): (&str, Mark),
    note: &str,
) -> Reference {
    let mut values = k_values(&k);
    for (c, v) in criteria.map(|n| n.0.as_slice()).unwrap_or_default() {
        if v.is_finite() {
            values.insert(c.name().into(), (*v * c.shown().1).into());
        }
    }
    Reference {
        name: name.into(),
        mark,
        note: note.into(),
        event: None,
        gamma: None,
        k,
        values,
    }
}

/// C0, C1 and a `basins` run's runner-up basins of a finished run's `report`, over `events`
/// events.
fn result_references(report: &RunReport, events: usize) -> Vec<Reference> {
    let several = events > 1;
    let mut out = Vec::new();
    if let Some(f) = &report.found {
        let mut c0 = result_reference(
            f.c0_kN_per_mm,
            Some(&f.c0_criteria),
            ("C0", Mark::C0),
            if several {
                "the baseline, its criteria on the first event (_result.json)"
            } else {
                "the baseline (_result.json)"
            },
        );
        c0.event = report
            .per_event
            .as_ref()
            .and_then(|p| Some(p.first()?.event.clone()))
            .filter(|_| several);
        out.push(c0);
    }
    if let Some(k) = report.c1_kN_per_mm {
        let mut c1 = result_reference(
            k,
            report.criteria.as_ref(),
            ("C1", Mark::C1),
            if several {
                "the run's best design, its effective criteria over the events (_result.json)"
            } else {
                "the run's best design (_result.json)"
            },
        );
        c1.gamma = report.gamma;
        out.push(c1);
    }
    if let (Some(basins), Some(f)) = (&report.basins, &report.found) {
        out.extend(runner_ups(basins, &f.c0_criteria));
    }
    out
}

/// The runner-up basins of a `basins` run (`basins[0]` is C1), `B2`, `B3`, ..., as the text
/// table names them: each with its criteria, its ratios to C0 times C0's `c0` (over several
/// events, an event criterion's worst ratio times C0's value on the first event).
fn runner_ups(basins: &[BasinReport], c0: &Named) -> Vec<Reference> {
    let best = basins.first().map_or(f64::NAN, |b| b.gamma);
    basins
        .iter()
        .enumerate()
        .skip(1)
        .map(|(n, b)| {
            let criteria = Named(
                b.relative_to_c0
                    .0
                    .iter()
                    .filter_map(|(c, r)| Some((*c, r * c0.get(*c)?)))
                    .collect(),
            );
            let name = format!("B{}", n + 1);
            let note = format!(
                "basin {} of {}: gamma {:.5} ({:+.2} % off C1), {} evaluations spent in it; its \
                 chosen criteria as their ratios to C0 times C0's (_result.json's basins)",
                n + 1,
                basins.len(),
                b.gamma,
                100.0 * (b.gamma - best) / best.abs(),
                b.evaluations
            );
            let mut r =
                result_reference(b.k_kN_per_mm, Some(&criteria), (&name, Mark::Basin), &note);
            r.gamma = Some(b.gamma);
            r
        })
        .collect()
}

/// The explorer of an optimization read as `r`: its parts' rows, its report where the run
/// has finished, and its front (over the run's objectives, each design's event criteria
/// folded to their worst over the events).
pub fn of_optimize(source: &str, r: &RunRows) -> Result<Explorer, String> {
    let (table, events) = (&r.table, r.events);
    let rows = table.rows();
    let index = table
        .require_u64s(cols::INDEX)
        .map_err(|e| e.to_string())?
        .to_vec();
    let columns = optimize_columns(r)?;
    let mut notes = Vec::new();
    let left_out: Vec<CriterionId> = CriterionId::ALL
        .into_iter()
        .filter(|c| !r.covered.contains(c) && table.f64s(c.entry().column).is_some())
        .collect();
    if !left_out.is_empty() {
        notes.push(format!(
            "{} left out: it needs the run's scenario, which the results directory does not name",
            names(&left_out)
        ));
    }
    let references = match &r.report {
        Some(report) => result_references(report, events),
        None => {
            notes.push("C0 and C1 not shown: the run has not finished (no _result.json)".into());
            Vec::new()
        }
    };
    let method = r
        .report
        .as_ref()
        .map_or("unfinished run", |r| r.method.as_str());
    let evaluations = r.report.as_ref().map(|r| r.evaluations);
    Ok(Explorer {
        kind: "optimize",
        title: format!(
            "{source}: {method}{}",
            evaluations.map_or(String::new(), |e| format!(", {e} evaluations"))
        ),
        source: source.into(),
        rows_note: format!(
            "one entry per row of the parts: a design asked in a generation, on one event \
             ({rows} rows, {events} event{}); index is the design's position in its \
             generation",
            if events == 1 { "" } else { "s" }
        ),
        rows,
        index,
        columns,
        labels: labels(table),
        non_dominated: r.front.flags.clone(),
        non_dominated_note: front_note(r),
        references,
        simulate: Simulate {
            scenario: None,
            event: events > 1,
            note: Some(
                "add --scenario FILE, the run's scenario file (the results do not name it)".into(),
            ),
        },
        sensitivity: None,
        notes,
        version: env!("CARGO_PKG_VERSION").into(),
        plotly: PLOTLY_VERSION,
        max_drawn: MAX_DRAWN,
    })
}

/// The columns of an optimization's rows: k1..k5, the criteria covered, the bushings at rest,
/// generation, instance, gamma and (several events) the event.
fn optimize_columns(r: &RunRows) -> Result<Vec<Column>, String> {
    let table = &r.table;
    let mut columns = k_columns(table)?;
    columns.extend(factor_columns(table, &[]));
    for &c in &r.covered {
        columns.extend(criterion_column(table, c, None)?);
    }
    columns.extend(bushing_columns(table));
    columns.extend(extra_u64(
        table,
        cols::GENERATION,
        "the generation the design was asked in",
    ));
    columns.extend(extra_u64(
        table,
        cols::INSTANCE,
        "the optimizer instance that asked it",
    ));
    if let Some(g) = table.f64s(cols::GAMMA) {
        columns.push(Column {
            key: cols::GAMMA.into(),
            unit: String::new(),
            what: "goal-attainment factor of the design over all events".into(),
            role: Role::Extra,
            per_event: false,
            values: g.to_vec(),
        });
    }
    if r.events > 1 {
        columns.extend(extra_u64(
            table,
            cols::EVENT,
            "the event's position in the study",
        ));
    }
    Ok(columns)
}

/// What the front of run `r` is over, and how many rows it flags.
fn front_note(r: &RunRows) -> String {
    let members = r.front.flags.iter().filter(|&&f| f == 1).count();
    format!(
        "non-dominated over {} ({}){}{}: {members} of {} rows",
        names(&r.front.objectives),
        r.front.how,
        if r.front.kc_in_range {
            ", of the designs with every K&C response in range (the run's constraint)"
        } else {
            ""
        },
        if r.events > 1 {
            ", a design (generation, index) on all its events, an event's criterion taken as its \
             worst over them; every row of such a design is flagged"
        } else {
            ""
        },
        r.table.rows()
    )
}
