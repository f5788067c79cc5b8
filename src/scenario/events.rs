//! A study's list of events (MODEL.md 4.7, 5.2): `[[events]]` tables, each any of `[event]`'s
//! keys (the others keep `[event]`'s values) plus a `name` and a `share` (its weight in a
//! mean over the events, default 1). Without the list a study has the one event `[event]`.
//!
//! ```toml
//! [[events]]
//! name = "pothole at 60"
//! road = "pothole"        # an event that names its road takes none of [event]'s road keys
//! depth_mm = 30.0
//! ramp_mm = 60.0
//! floor_mm = 280.0
//!
//! [[events]]
//! name = "paper's bump at 30"
//! speed_km_h = 30.0
//! share = 2.0
//! ```

use toml::de::{DeTable, DeValue};

use super::buildable;
use super::draft::RoadDraft;
use super::error::{ScenarioError, Violation};
use super::fields::{self, Draft, Field, Kind};
use super::parse::{Reader, as_written, tables_of, written_in};
use super::relations::{self, Finding};
use super::rules;
use super::units::user;
use super::value::{EVENTS, describe, line_column, number};
use super::{Scenario, Unit};
use crate::model::params::BumpEvent;

/// The keys of an `[[events]]` table besides `[event]`'s.
const OWN_KEYS: [&str; 2] = ["name", "share"];

/// One event of a study.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyEvent {
    /// Its name in reports and rows; `event N` (from 1) where the file gives none.
    pub name: String,
    /// Its weight p_e in a mean over the events (MODEL.md 5.2), > 0.
    pub share: f64,
    pub event: BumpEvent,
}

/// The `[[events]]` of the file whose tree is `root`, each read over `main`, the draft of the
/// rest of the file (which holds every rule).
pub(super) fn read(
    text: &str,
    origin: &str,
    root: &DeTable<'_>,
    main: &Draft,
) -> Result<Vec<StudyEvent>, ScenarioError> {
    let Some((array_pos, items)) = tables_of(root, EVENTS, text, origin)? else {
        return Ok(Vec::new());
    };
    let type_error = |pos: usize, field: String, message: String| ScenarioError::Type {
        origin: origin.into(),
        location: Some(line_column(text, pos)),
        field,
        message,
    };
    if items.is_empty() {
        return Err(type_error(
            array_pos,
            "[[events]]".into(),
            "holds at least one event (or leave it out)".into(),
        ));
    }
    let section = fields::section("event").expect("the format has [event]");
    let mut out: Vec<StudyEvent> = Vec::new();
    let mut violations = Vec::new();
    for (i, &(item_pos, t)) in items.iter().enumerate() {
        let label = format!("[[events]] #{}", i + 1);
        let name = match t.get("name") {
            None => format!("event {}", i + 1),
            Some(v) => match v.get_ref() {
                DeValue::String(s) if !s.trim().is_empty() => s.to_string(),
                other => {
                    return Err(type_error(
                        v.span().start,
                        format!("{label} name"),
                        format!("invalid value: {}, expected a name", describe(other)),
                    ));
                }
            },
        };
        let label = format!("{label} {name:?}:");
        let share = match t.get("share") {
            None => 1.0,
            Some(v) => {
                let x = number(v.get_ref())
                    .map_err(|m| type_error(v.span().start, format!("{label} share"), m))?;
                if let Err(rule) = rules::SHARE.check(Unit::One, x) {
                    violations.push(Violation {
                        field: format!("{label} share"),
                        value: user(Unit::One, x),
                        rule,
                        location: Some(line_column(text, v.span().start)),
                    });
                }
                x
            }
        };
        if out.iter().any(|e| e.name == name) {
            violations.push(Violation {
                field: format!("{label} name"),
                value: format!("{name:?}"),
                rule: "must differ from every other event's".into(),
                location: Some(line_column(
                    text,
                    t.get("name").map_or(item_pos, |v| v.span().start),
                )),
            });
        }
        let mut draft = main.clone();
        if t.contains_key("road") {
            draft.road = RoadDraft::default();
        }
        let mut reader = Reader::new(text, origin, draft, &[]);
        reader.skip = &OWN_KEYS;
        reader
            .table(section, "", t)
            .map_err(|e| relabel(e, &label))?;
        let Reader {
            draft,
            mut findings,
            unstored,
            ..
        } = reader;
        findings.extend(relations::check(&draft, &unstored));
        if findings.is_empty() {
            findings.extend(buildable::model_finding(&draft));
        }
        let table_pos = item_pos;
        violations.extend(
            findings
                .into_iter()
                .map(|f| located(f, text, t, table_pos, &label)),
        );
        let event = draft.into_scenario().params.event;
        out.push(StudyEvent { name, share, event });
    }
    if violations.is_empty() {
        Ok(out)
    } else {
        Err(ScenarioError::Invalid {
            origin: origin.into(),
            violations,
        })
    }
}

/// An error of an event's table, its field named as the event's.
fn relabel(e: ScenarioError, label: &str) -> ScenarioError {
    match e {
        ScenarioError::Type {
            origin,
            location,
            field,
            message,
        } => ScenarioError::Type {
            origin,
            location,
            field: format!("{label} {field}"),
            message,
        },
        ScenarioError::UnknownField {
            origin,
            location,
            table: _,
            name,
            expected,
        } => ScenarioError::UnknownField {
            origin,
            location,
            table: label.trim_end_matches(':').to_string(),
            name,
            expected: format!("{expected}, name, share"),
        },
        other => other,
    }
}

/// A finding of an event as a violation: located at the first of its keys the event's table
/// sets (else at the table, which starts at `table_pos`), each named as the table writes it,
/// the values it takes from the rest of the file marked so.
fn located(f: Finding, text: &str, t: &DeTable<'_>, table_pos: usize, label: &str) -> Violation {
    let spots: Vec<_> = f
        .keys
        .iter()
        .map(|&(s, k)| (s == "event").then(|| written_in(t, s, k)).flatten())
        .collect();
    let pos = spots.iter().flatten().map(|&(_, pos)| pos).next();
    let v = as_written(f, &spots, "(not set in the event)");
    Violation {
        field: format!("{label} {}", v.field),
        location: Some(line_column(text, pos.unwrap_or(table_pos))),
        ..v
    }
}

/// Every event of `s` against every rule, as [`super::validate`] checks the rest.
pub(super) fn violations(s: &Scenario) -> Vec<Violation> {
    let mut out = Vec::new();
    for (i, e) in s.events.iter().enumerate() {
        let d = Draft::of(&s.with_event(&e.event));
        let label = format!("[[events]] #{} {:?}:", i + 1, e.name);
        for f in relations::check(&d, &[]) {
            let mut v = super::parse::unlocated(f);
            v.field = format!("{label} {}", v.field);
            out.push(v);
        }
    }
    out
}

/// The `[[events]]` tables of `s`, each with the keys whose values differ from `[event]`'s;
/// an event on another kind of road names it and its keys.
pub(super) fn to_toml(s: &Scenario) -> String {
    let main = Draft::of(s);
    let section = fields::section("event").expect("the format has [event]");
    let mut out = String::new();
    for e in &s.events {
        let d = Draft::of(&s.with_event(&e.event));
        out.push_str(&format!("\n[[events]]\nname = {:?}\n", e.name));
        if e.share != 1.0 {
            out.push_str(&format!("share = {}\n", user(Unit::One, e.share)));
        }
        let other_road = d.road.kind != main.road.kind;
        for f in section.fields {
            if written(f, &d, &main, other_road) {
                out.push_str(&format!("{} = {}\n", f.key, f.text(&d)));
            }
        }
    }
    out
}

/// Whether an event's table writes field `f`: a road field where the event names another road
/// (then all of its own), else any field whose value differs from `[event]`'s.
fn written(f: &Field, d: &Draft, main: &Draft, other_road: bool) -> bool {
    match f.kind {
        Kind::Alias { .. } => false,
        Kind::Choice { .. } => other_road,
        Kind::RoadParam { .. } | Kind::Points { .. } if other_road => !f.omitted(d),
        _ => f.text(d) != f.text(main),
    }
}

#[cfg(test)]
mod tests {
    use crate::model::params::RoadKind;
    use crate::scenario::tests::{assert_has, err};
    use crate::scenario::{Scenario, parse, to_toml, validate};

    const FILE: &str = "[event]\nspeed_km_h = 50\n\n\
        [[events]]\nname = \"pothole\"\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n\n\
        [[events]]\nspeed_km_h = 30\nshare = 2.5\n\n\
        [[events]]\nname = \"table\"\nroad = \"trapezoid\"\nheight_mm = 50\nramp_mm = 100\ntop_mm = 300\nspeed_km_h = 40\n";

    #[test]
    fn events_take_event_s_values_for_the_keys_they_leave_out() {
        let s = parse(FILE, "x.toml").unwrap();
        let main = &s.params.event;
        assert_eq!(main.speed, 50.0 / 3.6);
        let e = s.study_events();
        assert_eq!(e.len(), 3);
        assert_eq!(e[0].name, "pothole");
        assert_eq!(e[0].event.speed, main.speed);
        assert_eq!(
            e[0].event.road,
            RoadKind::of("pothole", &[0.03, 0.06, 0.28])
        );
        assert_eq!((e[1].name.as_str(), e[1].share), ("event 2", 2.5));
        assert_eq!(e[1].event.speed, 30.0 / 3.6);
        assert_eq!(e[1].event.road, RoadKind::default());
        assert_eq!(e[1].event.bump_height, main.bump_height);
        assert_eq!(e[2].event.road, RoadKind::of("trapezoid", &[0.1, 0.3]));
        assert_eq!(e[0].share, 1.0);
        // Written out and read back: the same study; and it checks.
        let written = to_toml(&s);
        assert_eq!(parse(&written, "w.toml").unwrap(), s, "{written}");
        validate(&s, "x.toml").unwrap();
        // Without a list: one event, [event].
        let one = Scenario::default().study_events();
        assert_eq!((one.len(), one[0].name.as_str()), (1, "event"));
    }

    #[test]
    fn an_event_on_another_road_takes_none_of_event_s_road_keys() {
        let text = "[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n\
                    [[events]]\nroad = \"ramp\"\nrise_mm = 40\nlength_mm = 80\n\
                    [[events]]\nname = \"deeper\"\ndepth_mm = 33\n";
        let s = parse(text, "x.toml").unwrap();
        let e = s.study_events();
        assert_eq!(e[0].event.road, RoadKind::of("ramp", &[0.04, 0.08]));
        assert_eq!(
            e[1].event.road,
            RoadKind::of("pothole", &[0.033, 0.06, 0.28])
        );
        let written = to_toml(&s);
        assert_eq!(parse(&written, "w.toml").unwrap(), s, "{written}");
    }

    #[test]
    fn a_key_that_the_event_s_road_does_not_take_is_refused_set_there_or_inherited() {
        // The kind set in the event.
        let m = err(
            "[[events]]\nname = \"step\"\nroad = \"ramp\"\nrise_mm = 40\nlength_mm = 80\nbump_height_mm = 40\n",
        );
        assert_has(
            &m,
            &[
                "x.toml:6:1: [[events]] #1 \"step\": [event] bump_height_mm = 40",
                "is not a parameter of road = \"ramp\"",
            ],
        );
        // The kind inherited from [event].
        let pothole = "[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n";
        for key in ["height_mm", "base_mm", "top_mm"] {
            let m = err(&format!(
                "{pothole}[[events]]\nname = \"deeper\"\n{key} = 40\n"
            ));
            assert_has(
                &m,
                &[
                    &format!("x.toml:8:1: [[events]] #1 \"deeper\": [event] {key} = 40"),
                    "is not a parameter of road = \"pothole\"",
                ],
            );
        }
        // [event]'s own height does not follow an event onto another road.
        let s = parse(
            "[event]\nbump_height_mm = 40\n[[events]]\nroad = \"ramp\"\nrise_mm = 40\nlength_mm = 80\n",
            "x.toml",
        )
        .unwrap();
        assert_eq!(s.events[0].event.road, RoadKind::of("ramp", &[0.04, 0.08]));
    }

    #[test]
    fn a_bad_event_is_named_by_its_number_and_name() {
        let m = err("[[events]]\nname = \"fast\"\nspeed_kmh = 80\n");
        assert_has(
            &m,
            &[
                "x.toml:3:1",
                "unknown field `speed_kmh` in [[events]] #1 \"fast\"",
                "share",
            ],
        );
        let m = err("[[events]]\nname = \"a\"\n[[events]]\nname = \"a\"\nshare = 0\n");
        assert_has(
            &m,
            &[
                "[[events]] #2 \"a\": name",
                "must differ",
                "[[events]] #2 \"a\": share = 0",
            ],
        );
        let m = err("[[events]]\nname = \"kerb\"\nbump_height_mm = 70\nbump_base_mm = 150\n");
        assert_has(
            &m,
            &[
                "x.toml:3:1: [[events]] #1 \"kerb\": [event] bump_height_mm, bump_base_mm",
                "segment 1 has slope 0.9333",
            ],
        );
        let m = err("[[events]]\nroad = \"pothole\"\ndepth_mm = 30\n");
        assert_has(
            &m,
            &[
                "[[events]] #1 \"event 1\": [event] ramp_mm",
                "must be given",
            ],
        );
        let m = err("[[events]]\nspeed_km_h = \"fast\"\n");
        assert_has(&m, &["[[events]] #1 \"event 1\": [event] speed_km_h"]);
        let m = err("events = []\n");
        assert_has(&m, &["[[events]]", "at least one event"]);
        let m = err("[[events]]\nname = 3\n");
        assert_has(&m, &["[[events]] #1 name", "expected a name"]);
    }
}
