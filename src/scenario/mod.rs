//! Scenario files (TOML): the paper's car, bump and objectives overridden field by field.
//!
//! A scenario file is written in the paper's (user) units: mm, kg, N/mm, kN/mm, km/h, degrees,
//! seconds. Every field is optional; a field that is absent keeps its value of
//! [`Scenario::default()`]. Field names carry their unit (`coil_rate_n_per_mm`), and the
//! conversion to SI uses the constants of [`crate::model::params`] exactly as its `Default`
//! impls do, so `sweeps/paper.toml` (the paper's case written out in full) parses to a
//! `Scenario` bit-for-bit equal to the default.
//!
//! The format is one table of fields (`fields`): each gives its section, key, unit, rule, doc
//! and the place it fills, and parsing (`parse`), checking (`rules`), error locations and
//! writing (`write`) are derived from it. Sections: `[vehicle]`, `[module]`, `[tire]`,
//! `[bushings]`, `[event]`, `[kc]`, `[design]`, `[objectives]`. `Params::limits` (the divergence
//! guards) is not part of the format and always keeps its default. The extension tables
//! (`[sweep]`, `[optimize]`) are read by their own modules from field tables of the same kind
//! (`table`), over drafts of their own.
//!
//! Errors name the file, and where the text allows it the line, column and field, e.g.
//! `sweeps/x.toml:12:1: unknown field `coil_rat_n_per_mm` in [module], expected one of ...`.
//! Every value is checked against its rule, and related values against their relations (a
//! range's lo < hi, the baseline within the bounds, ...); the error lists every violation, one
//! per line.

mod buildable;
mod draft;
mod error;
mod events;
mod factors;
mod fields;
mod file;
mod parse;
mod relations;
mod road;
mod rules;
pub(crate) mod table;
mod units;
mod value;
mod write;

#[cfg(test)]
mod tests;

use std::path::Path;

pub use error::{ScenarioError, Violation};
pub use events::StudyEvent;
pub use factors::MAX_FACTORS;
/// The TOML tree of a file, for the readers of extension tables (`[sweep]`).
pub(crate) use parse::tree;
/// The user units, which the fields of extension tables carry too.
pub(crate) use units::Unit;

use crate::model::objectives::Objectives;
use crate::model::params::{BumpEvent, Params};
use crate::model::{Model, ModelError};

/// Everything a scenario file sets: the physics and the multi-criteria problem.
/// `Default` is the paper's case (`sweeps/paper.toml`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Scenario {
    /// The car, the bump event, the K&C specification and the design box (SI).
    pub params: Params,
    /// The criteria minimized, their goals and weights (MODEL.md section 5).
    pub objectives: Objectives,
    /// The study's events (`[[events]]`), each a whole event; empty: the one event
    /// `params.event`.
    pub events: Vec<StudyEvent>,
}

impl Scenario {
    /// The study's events: the `[[events]]` list, or `params.event` alone (named `event`).
    pub fn study_events(&self) -> Vec<StudyEvent> {
        if self.events.is_empty() {
            return vec![StudyEvent {
                name: "event".into(),
                share: 1.0,
                event: self.params.event.clone(),
            }];
        }
        self.events.clone()
    }

    /// Whether the file lists its events (`[[events]]`).
    pub fn lists_events(&self) -> bool {
        !self.events.is_empty()
    }

    /// The model of each of the study's events ([`Scenario::study_events`]), in order; the
    /// first that cannot be built names its event.
    pub fn event_models(&self) -> Result<Vec<(StudyEvent, Model)>, EventModelError> {
        let listed = self.lists_events();
        self.study_events()
            .into_iter()
            .enumerate()
            .map(
                |(index, e)| match Model::new(self.with_event(&e.event).params) {
                    Ok(m) => Ok((e, m)),
                    Err(source) => Err(EventModelError {
                        event: listed.then(|| (index + 1, e.name.clone())),
                        source,
                    }),
                },
            )
            .collect()
    }

    /// The scenario with `event` as its `[event]` and no list: what runs one event.
    pub fn with_event(&self, event: &BumpEvent) -> Scenario {
        let mut s = self.clone();
        s.params.event = event.clone();
        s.events.clear();
        s
    }
}

/// Why the model of one of a study's events could not be built.
#[derive(Debug, thiserror::Error)]
#[error("{}{source}", event.as_ref().map_or(String::new(), |(n, name)| format!("[[events]] #{n} {name:?}: ")))]
pub struct EventModelError {
    /// The event's number (from 1) and name, where the scenario lists its events.
    pub event: Option<(usize, String)>,
    #[source]
    pub source: ModelError,
}

/// Reads and parses a scenario file; errors name the path.
pub fn load(path: &Path) -> Result<Scenario, ScenarioError> {
    let (text, origin) = read_file(path)?;
    parse(&text, &origin)
}

/// The text of a scenario file (or a file that extends one) and its name for messages.
pub fn read_file(path: &Path) -> Result<(String, String), ScenarioError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: origin.clone(),
        source,
    })?;
    Ok((text, origin))
}

/// Parses a scenario from `text`; `origin` (the file name) heads every message.
pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
    file::read(text, origin, &EXTENSION_TABLES)
}

/// Tables of a scenario file that other readers own (`run::sweep::spec`,
/// `run::optimize::spec`): a scenario read skips them, and the command that needs one reads
/// it, so one study file serves every command.
pub const EXTENSION_TABLES: [&str; 2] = ["sweep", "optimize"];

/// Line and column (1-based) of byte `pos` of `text`, as scenario errors give them.
pub fn line_column(text: &str, pos: usize) -> (usize, usize) {
    value::line_column(text, pos)
}

/// Checks every value of `s` against its rule and every relation between values; the error
/// lists all violations, each naming the field as written in TOML, its value in user units and
/// the rule.
pub fn validate(s: &Scenario, origin: &str) -> Result<(), ScenarioError> {
    let findings = relations::check(&fields::Draft::of(s), &[]);
    let mut violations: Vec<Violation> = findings.into_iter().map(parse::unlocated).collect();
    violations.extend(events::violations(s));
    if violations.is_empty() {
        return Ok(());
    }
    Err(ScenarioError::Invalid {
        origin: origin.into(),
        violations,
    })
}

/// The scenario file of `s`: every field, in user units and the layout of the format, with
/// its doc, such that `parse(&to_toml(s), ..) == s` for every `s` that a scenario file can
/// express.
pub fn to_toml(s: &Scenario) -> String {
    write::to_toml(s) + &events::to_toml(s) + &factors::to_toml(&s.params.design.factors)
}
