//! The Sobol sensitivity indices of a Saltelli sweep (`sampler = "saltelli"`): every criterion
//! the summary covers, on each event where it depends on the event, on its value and on its
//! logarithm (`search::sensitivity` holds the estimators).
//!
//! The logarithm's indices come first in the report: the criteria span decades over the
//! design box (r4 about 30x, the K&C residuals more), and on the raw value the few designs at
//! a corner where a criterion blows up own most of the variance, so its indices say which rod
//! moves those designs. On the logarithm every design's relative change weighs alike, which
//! is how the criteria enter the problem (as ratios to C0).

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::SweepSpec;
use crate::model::Model;
use crate::model::criteria::{CriterionId, Source};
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

/// Every output's indices, in report order: by criterion (registry order), each event's in
/// event order, each as `name` and `name_log`; named `r4` with one event and `r4@<event
/// name>` with several.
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
    for &c in criteria {
        let values = table.require_f64s(c.entry().column)?;
        let on_events: Vec<usize> = if c.entry().source == Source::Kc {
            vec![0]
        } else {
            (0..events).collect()
        };
        for e in on_events {
            // The criterion at every sample of the design, NaN where a row is missing or
            // has none.
            let mut f = vec![f64::NAN; spec.count];
            for row in 0..table.rows() {
                let (Some(j), Some(ev), Some(x)) = (index[row], event[row], values[row]) else {
                    continue;
                };
                if ev as usize != e || j as usize >= spec.count {
                    continue;
                }
                f[j as usize] = match models.and_then(|m| m.get(e)) {
                    Some(m) => c.from_column(x, m),
                    None => c.from_column_alone(x).unwrap_or(f64::NAN),
                };
            }
            let name = if events > 1 && c.entry().source != Source::Kc {
                let event_name = spec.events[e]
                    .name
                    .clone()
                    .unwrap_or_else(|| format!("event {e}"));
                format!("{c}@{event_name}")
            } else {
                c.to_string()
            };
            let seed = 0x5eed ^ (c.index() as u64) << 8 ^ e as u64;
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
