//! The Sobol sensitivity indices of a Saltelli sweep (`sampler = "saltelli"`): gamma relative
//! to the sweep's reference design where it has one (`relative`), then every criterion the
//! summary covers, each on every event where it depends on the event, on its value and on its
//! logarithm (`search::sensitivity` holds the estimators).
//!
//! The logarithm's indices come first in the report: the criteria span decades over the
//! design box (r4 about 30x, the K&C residuals more), and on the raw value the few designs at
//! a corner where a criterion blows up own most of the variance, so its indices say which rod
//! moves those designs. On the logarithm every design's relative change weighs alike, which
//! is how the criteria enter the problem (as ratios to C0).

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::SweepSpec;
use super::relative::GAMMA;
use crate::model::Model;
use crate::model::criteria::{COUNT, CriterionId, Source};
use crate::run::store::Table;
use crate::run::store::{MissingColumn, names};
use crate::search::sample::Sampler;
use crate::search::sensitivity::{self, Indices};

/// One output's indices, with the rods they are over.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Entry {
    pub vary: Vec<String>,
    #[serde(flatten)]
    pub indices: Indices,
}

/// Every output's indices, in report order: gamma relative to the reference design (where
/// the sweep has one), then by criterion (registry order), each event's in event order, each
/// as `name` and `name_log`; named `r4` with one event and `r4@<event name>` with several.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sensitivity {
    pub entries: Vec<(String, Entry)>,
    /// The design's base count N and the evaluations (designs x events) it took.
    pub base: usize,
    pub evaluations: usize,
}

impl Serialize for Sensitivity {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.entries.len()))?;
        for (k, v) in &self.entries {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl Sensitivity {
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The entry called `name`.
    pub fn get(&self, name: &str) -> Option<&Entry> {
        self.entries.iter().find(|(k, _)| k == name).map(|(_, e)| e)
    }
}

/// The indices of the Saltelli sweep `spec`'s rows `table` over `criteria`, each read with
/// the model of its row's event where `models` are given; empty for another sampler.
pub fn of_sweep(
    spec: &SweepSpec,
    table: &Table,
    criteria: &[CriterionId],
    models: Option<&[Model]>,
) -> Result<Sensitivity, MissingColumn> {
    if spec.sampler != Sampler::Saltelli {
        return Ok(Sensitivity::default());
    }
    let index = table.require_u64s(names::INDEX)?;
    let event = table.require_u64s(names::EVENT)?;
    let d = spec.dims();
    let events = spec.events.len();
    let vary: Vec<String> = spec.dim_names();
    let mut out = Sensitivity {
        base: spec.count / (d + 2),
        evaluations: spec.count * events,
        ..Sensitivity::default()
    };
    // Output `name` of column `values` on event `e` (each of the sweep's where `e` is None,
    // a K&C criterion's once), read by `read`.
    let mut push = |name: &str,
                    values: &[Option<f64>],
                    per_event: bool,
                    slot: u64,
                    read: &dyn Fn(f64, usize) -> f64| {
        let on_events: Vec<usize> = if per_event {
            (0..events).collect()
        } else {
            vec![0]
        };
        for e in on_events {
            // The output at every sample of the design, NaN where a row is missing or has
            // none.
            let mut f = vec![f64::NAN; spec.count];
            for row in 0..table.rows() {
                let (Some(j), Some(ev), Some(x)) = (index[row], event[row], values[row]) else {
                    continue;
                };
                if ev as usize != e || j as usize >= spec.count {
                    continue;
                }
                f[j as usize] = read(x, e);
            }
            let name = if events > 1 && per_event {
                let event_name = spec.events[e]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("event {e}"));
                format!("{name}@{event_name}")
            } else {
                name.to_string()
            };
            let seed = 0x5eed ^ slot << 8 ^ e as u64;
            let log: Vec<f64> = f
                .iter()
                .map(|&x| if x > 0.0 { x.ln() } else { f64::NAN })
                .collect();
            for (suffix, v) in [("_log", &log), ("", &f)] {
                if let Some(indices) = sensitivity::indices(&sensitivity::groups(v, d), seed) {
                    out.entries.push((
                        format!("{name}{suffix}"),
                        Entry {
                            vary: vary.clone(),
                            indices,
                        },
                    ));
                }
            }
        }
    };
    // gamma of the sweep's reference design, each event's (a slot past the registry's).
    let gamma = format!("{}{GAMMA}", crate::run::store::schema::RELATIVE_PREFIX);
    if spec.reference.is_some()
        && let Some(values) = table.f64s(&gamma)
    {
        push(GAMMA, values, true, COUNT as u64, &|x, _| x);
    }
    for &c in criteria {
        let values = table.require_f64s(c.entry().column)?;
        let read = |x: f64, e: usize| match models.and_then(|m| m.get(e)) {
            Some(m) => c.from_column(x, m),
            None => c.from_column_alone(x).unwrap_or(f64::NAN),
        };
        let per_event = c.entry().source != Source::Kc;
        push(c.name(), values, per_event, c.index() as u64, &read);
    }
    Ok(out)
}

/// The report's table: each output's first-order and total indices per rod, with intervals.
pub fn text(s: &Sensitivity) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let Some((_, first)) = s.entries.first() else {
        return out;
    };
    let _ = writeln!(
        out,
        "  Sobol indices (Saltelli design, N = {} base points, {} evaluations; S first order, \
         ST total, [95 % bootstrap]; _log on the criterion's logarithm, reported first):",
        s.base, s.evaluations
    );
    let width = s.entries.iter().map(|(k, _)| k.len()).max().unwrap_or(4);
    let _ = write!(out, "    {:<width$}   ", "");
    for v in &first.vary {
        let _ = write!(out, " {:>27}", v);
    }
    let _ = writeln!(out);
    for (name, e) in &s.entries {
        for (what, x, ci) in [
            ("S ", &e.indices.first, &e.indices.first_ci),
            ("ST", &e.indices.total, &e.indices.total_ci),
        ] {
            let label = if what == "S " { name.as_str() } else { "" };
            let _ = write!(out, "    {label:<width$} {what}");
            for (x, ci) in x.iter().zip(ci) {
                let _ = write!(out, "  {:>6.3} [{:>6.3}, {:>6.3}]  ", x, ci[0], ci[1]);
            }
            let _ = writeln!(out);
        }
    }
    out
}
