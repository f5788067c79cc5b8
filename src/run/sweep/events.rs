//! The bump events of a sweep file: `[[sweep.events]]` (each key defaulting to the file's
//! `[event]`), or the scenario's own `[[events]]`, each checked by the scenario's rules and
//! made a model.

use serde::{Deserialize, Serialize};
use toml::de::{DeTable, DeValue};

use crate::model::Model;
use crate::model::params::MM;
use crate::scenario::table::{self, Field, Reader, Value, num};
use crate::scenario::{self, Scenario, ScenarioError, Unit, Violation};

/// The name of the events' tables in a sweep file.
const TABLE: &str = "[[sweep.events]]";

use Unit::{KmH, Mm};

/// The keys of one `[[sweep.events]]` table; each defaults to the file's `[event]` value.
pub fn event_keys() -> Vec<(&'static str, &'static str)> {
    table::keys(EVENT_FIELDS)
}

/// The fields of one `[[sweep.events]]` table, in file order.
#[rustfmt::skip]
const EVENT_FIELDS: &[Field<EventSpec>] = &[
    num("speed_km_h", KmH, "forward speed, km/h", |e| &mut e.speed_km_h),
    num("bump_height_mm", Mm, "bump height, mm", |e| &mut e.bump_height_mm),
    num("bump_base_mm", Mm, "bump base length, mm", |e| &mut e.bump_base_mm),
];

/// The events of `[[sweep.events]]` (value `v`), each key defaulting to `own`'s.
pub(super) fn read(v: &Value<'_>, own: &EventSpec) -> Result<Vec<EventSpec>, ScenarioError> {
    let mut events = Vec::new();
    let DeValue::Array(items) = v.get() else {
        return Err(v.type_error("an array of tables ([[sweep.events]])"));
    };
    for (i, item) in items.iter().enumerate() {
        let name = format!("{TABLE} #{}", i + 1);
        let DeValue::Table(t) = item.get_ref() else {
            return Err(v.reader.type_error(item.span().start, name, "a table"));
        };
        let mut e = own.clone();
        v.reader.fields(&name, EVENT_FIELDS, t, &mut e)?;
        events.push(e);
    }
    if events.is_empty() {
        return Err(v.invalid("[]".into(), "holds at least one event (or leave it out)"));
    }
    Ok(events)
}

/// One bump event of a sweep, in the file's units: its speed and bump, and its name where
/// it is one of the scenario's `[[events]]` (whose other keys the scenario holds).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EventSpec {
    pub speed_km_h: f64,
    pub bump_height_mm: f64,
    pub bump_base_mm: f64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
}

impl EventSpec {
    /// The speed and bump of `e` in the file's units.
    pub fn of(e: &crate::model::params::BumpEvent) -> Self {
        Self {
            // The number the file gave (60, not 60.00000000000001).
            speed_km_h: KmH.user_value(e.speed),
            bump_height_mm: Mm.user_value(e.bump_height),
            bump_base_mm: Mm.user_value(e.bump_base),
            name: None,
        }
    }
}

impl Reader<'_> {
    /// The scenario's `[[events]]` as the sweep's events, with their models (each already
    /// holds the scenario's rules); `[[sweep.events]]` beside them is refused.
    pub(super) fn listed_events(
        &self,
        scenario: &Scenario,
        table: &DeTable<'_>,
    ) -> Result<(Vec<EventSpec>, Vec<Model>), ScenarioError> {
        if let Some(v) = table.get("events") {
            return Err(ScenarioError::Type {
                origin: self.origin.into(),
                location: self.at(v.span().start),
                field: TABLE.into(),
                message: "the scenario lists its [[events]]: give the sweep's events there, \
                          not in [[sweep.events]]"
                    .into(),
            });
        }
        let listed = scenario.event_models().map_err(|err| {
            let (n, name) = err.event.clone().unwrap_or_default();
            ScenarioError::Invalid {
                origin: self.origin.into(),
                violations: vec![Violation {
                    field: format!("[[events]] #{n} {name:?}"),
                    value: name,
                    rule: err.source.to_string(),
                    location: None,
                }],
            }
        })?;
        let events = listed
            .iter()
            .map(|(e, _)| EventSpec {
                name: Some(e.name.clone()),
                ..EventSpec::of(&e.event)
            })
            .collect();
        Ok((events, listed.into_iter().map(|(_, m)| m).collect()))
    }

    /// The scenario's model on event `i`: its values pass the scenario's own rules.
    pub(super) fn event_model(
        &self,
        scenario: &Scenario,
        e: &EventSpec,
        i: usize,
        table: &DeTable<'_>,
    ) -> Result<Model, ScenarioError> {
        let s = event_scenario(scenario, e);
        let pos = event_pos(table, i);
        let located = |violations: Vec<Violation>| ScenarioError::Invalid {
            origin: self.origin.into(),
            violations: violations
                .into_iter()
                .map(|v| Violation {
                    field: format!("{TABLE} #{}: {}", i + 1, v.field),
                    location: pos.and_then(|p| self.at(p)),
                    ..v
                })
                .collect(),
        };
        match scenario::validate(&s, self.origin) {
            Err(ScenarioError::Invalid { violations, .. }) => return Err(located(violations)),
            Err(other) => return Err(other),
            Ok(()) => {}
        }
        Model::new(s.params).map_err(|err| {
            located(vec![Violation {
                field: "[event]".into(),
                value: format!("{e:?}"),
                rule: err.to_string(),
                location: None,
            }])
        })
    }
}

/// `scenario` with the speed and bump of `e` (converted as the scenario's own fields are).
pub fn event_scenario(scenario: &Scenario, e: &EventSpec) -> Scenario {
    let mut s = scenario.clone();
    let own = EventSpec::of(&s.params.event);
    let ev = &mut s.params.event;
    // A value equal to the file's own keeps its SI value, bit for bit.
    if e.speed_km_h != own.speed_km_h {
        ev.speed = e.speed_km_h / 3.6;
    }
    if e.bump_height_mm != own.bump_height_mm {
        ev.bump_height = e.bump_height_mm * MM;
    }
    if e.bump_base_mm != own.bump_base_mm {
        ev.bump_base = e.bump_base_mm * MM;
    }
    s
}

fn event_pos(table: &DeTable<'_>, i: usize) -> Option<usize> {
    match table.get("events")?.get_ref() {
        DeValue::Array(items) => items.get(i).map(|v| v.span().start),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_table_is_well_formed() {
        table::check_fields(EVENT_FIELDS);
        assert_eq!(event_keys()[0].0, "speed_km_h");
    }
}
