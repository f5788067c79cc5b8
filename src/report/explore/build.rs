//! The explorer's data from a results directory's rows: a sweep's (with its summary: the
//! non-dominated set, the Sobol indices) or an optimization's (with its `_result.json`: C0 and
//! C1). One entry per row, a design on one event, as the parts hold them.

use std::collections::{BTreeMap, HashSet};

use serde_json::{Map, Value};

use super::{
    Column, Explorer, Labels, MAX_DRAWN, PLOTLY_VERSION, Reference, Role, Sensitivity,
    SensitivityEntry, Simulate,
};
use crate::backend::{Backend, CpuBackend, NoProgress, Precision};
use crate::model::criteria::{CriterionId, Source};
use crate::model::{Design, Model};
use crate::run::store::Table;
use crate::run::sweep::Manifest;
use crate::run::sweep::summary::{self, Summary};
use crate::search::pareto;

/// The k1..k5 columns of `table`, kN/mm.
fn k_columns(table: &Table) -> Result<Vec<Column>, String> {
    (1..=5)
        .map(|i| {
            let name = format!("design_kN_per_mm_{i}");
            let values = table
                .f64s(&name)
                .ok_or_else(|| format!("the results have no column {name}"))?;
            Ok(Column {
                key: format!("k{i}"),
                unit: "kN/mm".into(),
                what: format!("axial stiffness of rod {i}'s bushings"),
                role: Role::K,
                values: values.to_vec(),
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
    let x = table
        .f64s(name)
        .ok_or_else(|| format!("the results have no column {name}"))?;
    let event = table.u64s("event");
    let model_of = |row: usize| {
        let e = usize::try_from(event?[row]?).ok()?;
        models?.get(e)
    };
    if c.needs_model() && models.is_none() {
        return Ok(None);
    }
    let values = x
        .iter()
        .enumerate()
        .map(|(row, v)| {
            let v = (*v)?;
            match model_of(row) {
                Some(m) => Some(c.from_column(v, m)),
                None => c.from_column_alone(v),
            }
        })
        .collect();
    Ok(Some(Column {
        key: c.name().into(),
        unit: c.entry().unit.into(),
        what: c.describe().into(),
        role: Role::Criterion,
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
        values: v.iter().map(|x| x.map(|x| x as f64)).collect(),
    })
}

/// The text columns the page shows: status, event_name and a Saltelli sweep's block.
fn labels(table: &Table) -> Vec<Labels> {
    ["status", "event_name", "block"]
        .into_iter()
        .filter_map(|name| {
            let v = table.strs(name)?;
            (name == "status" || v.iter().any(Option::is_some)).then(|| Labels::of(name, v))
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

/// The explorer of a sweep: `table` its rows, `summary` their summary, `models` the sweep's
/// (one per event) where known: they read the criteria that need them and evaluate C0.
pub fn of_sweep(
    source: &str,
    manifest: &Manifest,
    table: &Table,
    summary: &Summary,
    models: Option<&[Model]>,
) -> Result<Explorer, String> {
    let rows = table.rows();
    let events = summary.events;
    let index = table
        .u64s("index")
        .ok_or("the results have no column index")?
        .to_vec();
    let mut columns = k_columns(table)?;
    let mut notes = Vec::new();
    for &c in &summary.criteria {
        if let Some(col) = criterion_column(table, c, models)? {
            columns.push(col);
        }
    }
    if events > 1 {
        columns.extend(extra_u64(
            table,
            "event",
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
            manifest.sweep_file
        ));
    }
    let members: HashSet<u64> = summary.non_dominated.iter().map(|d| d.index).collect();
    let non_dominated = index
        .iter()
        .map(|i| u8::from(i.is_some_and(|i| members.contains(&i))))
        .collect();
    let defaults = CriterionId::defaults();
    let non_dominated_note = format!(
        "{} of {} designs non-dominated over {}{} (the summary's set); every row of such a \
         design is flagged",
        members.len(),
        summary.designs,
        names(&defaults),
        if events > 1 {
            ", an event's criterion taken as its worst over the events"
        } else {
            ""
        }
    );
    let mut references = Vec::new();
    match models {
        Some(models) => {
            references.extend(sweep_c0(models, &summary.criteria, &summary.event_names))
        }
        None => notes.push(format!(
            "C0 not shown: its scenario, {}, is not found from here (run `silentblock explore` \
             from the directory the sweep ran in)",
            manifest.sweep_file
        )),
    }
    let sensitivity = (!summary.sensitivity.is_empty()).then(|| Sensitivity {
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
    });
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
        rows,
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
        sensitivity,
        notes,
        version: env!("CARGO_PKG_VERSION").into(),
        plotly: PLOTLY_VERSION,
        max_drawn: MAX_DRAWN,
    })
}

/// C0, the scenario's baseline, on each of the sweep's events (its K&C criteria are the same
/// on all), evaluated by the CPU reference in f64; a C0 whose event diverged is left out.
fn sweep_c0(models: &[Model], criteria: &[CriterionId], event_names: &[String]) -> Vec<Reference> {
    let Some(first) = models.first() else {
        return Vec::new();
    };
    let design = Design::baseline(&first.params.design);
    let mut cpu = CpuBackend::new(Precision::F64);
    let mut out = Vec::new();
    for (e, model) in models.iter().enumerate() {
        let Ok(evals) = cpu.evaluate(model, &[design], &NoProgress) else {
            continue;
        };
        let Some(eval) = evals.first() else {
            continue;
        };
        let mut values = k_values(&design.kn_per_mm());
        for &c in criteria {
            let v = c.value(eval, model);
            if v.is_finite() {
                values.insert(c.name().into(), v.into());
            }
        }
        let name = match (models.len(), event_names.get(e)) {
            (1, _) => "C0".to_string(),
            (_, Some(n)) => format!("C0 {n}"),
            (_, None) => format!("C0 event {e}"),
        };
        out.push(Reference {
            name,
            note: "the scenario's baseline, evaluated by the CPU reference (f64)".into(),
            k: design.kn_per_mm(),
            values,
        });
    }
    out
}

/// k1..k5 by key.
fn k_values(k: &[f64; 5]) -> Map<String, Value> {
    k.iter()
        .enumerate()
        .map(|(i, &x)| (format!("k{}", i + 1), x.into()))
        .collect()
}

/// The criteria named by the keys of `v` (a JSON object), in registry order.
fn criteria_of(v: &Value) -> Vec<CriterionId> {
    let Some(m) = v.as_object() else {
        return Vec::new();
    };
    CriterionId::ALL
        .into_iter()
        .filter(|c| m.contains_key(c.name()))
        .collect()
}

/// A design of `result` (`c1_kN_per_mm` with `criteria`, or `c0_kN_per_mm` with
/// `c0_criteria`) as a reference.
fn result_reference(
    result: &Value,
    k: &str,
    criteria: &str,
    name: &str,
    note: &str,
) -> Option<Reference> {
    let k: Vec<f64> = result[k]
        .as_array()?
        .iter()
        .map(Value::as_f64)
        .collect::<Option<_>>()?;
    let k: [f64; 5] = k.try_into().ok()?;
    let mut values = k_values(&k);
    if let Some(m) = result[criteria].as_object() {
        for (key, v) in m {
            if v.is_number() {
                values.insert(key.clone(), v.clone());
            }
        }
    }
    Some(Reference {
        name: name.into(),
        note: note.into(),
        k,
        values,
    })
}

/// The explorer of an optimization: `table` its parts' rows, `result` its `_result.json`
/// where the run has finished. The non-dominated set is over the run's objectives
/// (`result`'s `objectives`; else its reported criteria; else r1..r5), each design's event
/// criteria folded to their worst over the events.
pub fn of_optimize(
    source: &str,
    table: &Table,
    result: Option<&Value>,
) -> Result<Explorer, String> {
    let rows = table.rows();
    let index = table
        .u64s("index")
        .ok_or("the results have no column index")?
        .to_vec();
    let generation = table
        .u64s("generation")
        .ok_or("the results have no column generation")?;
    let event_count = table.u64s("event").map_or(1, |e| {
        e.iter().flatten().collect::<HashSet<_>>().len().max(1)
    });
    let mut columns = k_columns(table)?;
    let covered = summary::covered(table, None);
    for &c in &covered {
        columns.extend(criterion_column(table, c, None)?);
    }
    columns.extend(bushing_columns(table));
    columns.extend(extra_u64(
        table,
        "generation",
        "the generation the design was asked in",
    ));
    columns.extend(extra_u64(
        table,
        "instance",
        "the optimizer instance that asked it",
    ));
    if let Some(g) = table.f64s("gamma") {
        columns.push(Column {
            key: "gamma".into(),
            unit: String::new(),
            what: "goal-attainment factor of the design over all events".into(),
            role: Role::Extra,
            values: g.to_vec(),
        });
    }
    if event_count > 1 {
        columns.extend(extra_u64(
            table,
            "event",
            "the event's position in the study",
        ));
    }
    let mut notes = Vec::new();
    let left_out: Vec<CriterionId> = CriterionId::ALL
        .into_iter()
        .filter(|c| !covered.contains(c) && table.f64s(c.entry().column).is_some())
        .collect();
    if !left_out.is_empty() {
        notes.push(format!(
            "{} left out: it needs the run's scenario, which the results directory does not name",
            names(&left_out)
        ));
    }

    // The objectives of the non-dominated set.
    let from_result = |key: &str| -> Vec<CriterionId> {
        let Some(r) = result else { return Vec::new() };
        match &r[key] {
            Value::Array(a) => a
                .iter()
                .filter_map(|n| CriterionId::from_name(n.as_str()?))
                .collect(),
            v => criteria_of(v),
        }
    };
    let mut objectives = from_result("objectives");
    let mut how = "the run's objectives";
    if objectives.is_empty() {
        objectives = from_result("criteria");
        how = "the run's reported criteria";
    }
    if objectives.is_empty() {
        objectives = CriterionId::defaults();
        how = "the default criteria (the run has no _result.json yet)";
    }
    objectives.retain(|c| covered.contains(c));
    let flags = optimize_non_dominated(table, generation, &index, &objectives, &columns);
    let members = flags.iter().filter(|&&f| f == 1).count();
    let non_dominated_note = format!(
        "non-dominated over {} ({how}){}: {members} of {rows} rows",
        names(&objectives),
        if event_count > 1 {
            ", a design (generation, index) on all its events, an event's criterion taken as its \
             worst over them; every row of such a design is flagged"
        } else {
            ""
        }
    );

    let mut references = Vec::new();
    match result {
        Some(r) => {
            let several = event_count > 1;
            references.extend(result_reference(
                r,
                "c0_kN_per_mm",
                "c0_criteria",
                "C0",
                if several {
                    "the baseline, its criteria on the first event (_result.json)"
                } else {
                    "the baseline (_result.json)"
                },
            ));
            references.extend(result_reference(
                r,
                "c1_kN_per_mm",
                "criteria",
                "C1",
                if several {
                    "the run's best design, its effective criteria over the events (_result.json)"
                } else {
                    "the run's best design (_result.json)"
                },
            ));
        }
        None => notes
            .push("C0 and C1 not shown: the run has not finished (no _result.json)".to_string()),
    }
    let method = result
        .and_then(|r| r["method"].as_str())
        .unwrap_or("unfinished run");
    let evaluations = result.and_then(|r| r["evaluations"].as_u64());
    Ok(Explorer {
        kind: "optimize",
        title: format!(
            "{source}: {method}{}",
            evaluations.map_or(String::new(), |e| format!(", {e} evaluations"))
        ),
        source: source.into(),
        rows_note: format!(
            "one entry per row of the parts: a design asked in a generation, on one event \
             ({rows} rows, {event_count} event{}); index is the design's position in its \
             generation",
            if event_count == 1 { "" } else { "s" }
        ),
        rows,
        index,
        columns,
        labels: labels(table),
        non_dominated: flags,
        non_dominated_note,
        references,
        simulate: Simulate {
            scenario: None,
            event: event_count > 1,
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

/// Each row's flag: its design (generation, index) is non-dominated over `objectives`, a
/// design's event criteria its worst over its rows; designs with a row not ok or a value
/// missing take no part.
fn optimize_non_dominated(
    table: &Table,
    generation: &[Option<u64>],
    index: &[Option<u64>],
    objectives: &[CriterionId],
    columns: &[Column],
) -> Vec<u8> {
    let rows = table.rows();
    let status = table.strs("status");
    let values: Vec<&[Option<f64>]> = objectives
        .iter()
        .filter_map(|c| columns.iter().find(|col| col.key == c.name()))
        .map(|col| col.values.as_slice())
        .collect();
    let mut designs: BTreeMap<(u64, u64), Vec<usize>> = BTreeMap::new();
    for row in 0..rows {
        if let (Some(g), Some(i)) = (generation[row], index[row]) {
            designs.entry((g, i)).or_default().push(row);
        }
    }
    let mut points = Vec::new();
    let mut of_point = Vec::new();
    for rows_of in designs.values() {
        let healthy = rows_of.iter().all(|&r| {
            status.is_some_and(|s| s[r].as_deref() == Some("ok"))
                && values.iter().all(|v| v[r].is_some_and(f64::is_finite))
        });
        if !healthy || values.is_empty() {
            continue;
        }
        let point: Vec<f64> = objectives
            .iter()
            .zip(&values)
            .map(|(c, v)| {
                let of_rows = rows_of.iter().map(|&r| v[r].unwrap_or(f64::NAN));
                if c.entry().source == Source::Kc {
                    v[rows_of[0]].unwrap_or(f64::NAN)
                } else {
                    of_rows.fold(f64::NEG_INFINITY, f64::max)
                }
            })
            .collect();
        points.push(point);
        of_point.push(rows_of);
    }
    let mut flags = vec![0u8; rows];
    for m in pareto::non_dominated(&points) {
        for &r in of_point[m] {
            flags[r] = 1;
        }
    }
    flags
}
