//! Why a scenario could not be read: typed errors that name the file, and where the text
//! allows it the line, column and field.

use std::fmt;

use super::fields::sections;
pub(crate) use super::value::clip;
use super::value::{EVENTS, FACTORS};

/// One value (or set of values, for a rule that relates several fields) that breaks a rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The field as written in TOML, e.g. `[tire] ray_count`, or the fields a relation
    /// involves, e.g. `[event] duration_s, step_s`.
    pub field: String,
    /// The offending value in user units, as TOML would write it (one per field, comma
    /// separated); a value the file does not set is marked `(default, not set in the file)`.
    pub value: String,
    /// What must hold, e.g. `must be odd and in 3..=255`.
    pub rule: String,
    /// Line and column (1-based) of the first of the fields' keys that the file sets.
    pub location: Option<(usize, usize)>,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.field, clip(&self.value), self.rule)
    }
}

/// Why a scenario could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: cannot read scenario file: {source}")]
    Read {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// Not valid TOML.
    #[error("{}: {message}", at(origin, *location))]
    Syntax {
        origin: String,
        location: Option<(usize, usize)>,
        message: String,
    },
    /// A section that the format does not have.
    #[error(
        "{}: unknown section [{name}]{}, expected one of {}",
        at(origin, *location),
        nearest_section(name).map_or(String::new(), |n| format!(" (did you mean {n}?)")),
        known_sections().join(", ")
    )]
    UnknownSection {
        origin: String,
        location: Option<(usize, usize)>,
        name: String,
    },
    /// A key that its section (or inline table) does not have.
    #[error("{}: unknown field `{name}` in {table}, {expected}", at(origin, *location))]
    UnknownField {
        origin: String,
        location: Option<(usize, usize)>,
        /// `[module]`, or `[module] damper_extension` for an inline table.
        table: String,
        name: String,
        /// The known fields there: `expected one of `a`, `b``.
        expected: String,
    },
    /// A value of the wrong type or shape (a string for a number, 4 numbers for 3).
    #[error("{}: {field}: {message}", at(origin, *location))]
    Type {
        origin: String,
        location: Option<(usize, usize)>,
        field: String,
        message: String,
    },
    /// Values that parse but break a rule (one line each).
    #[error("{}", invalid_lines(origin, violations))]
    Invalid {
        origin: String,
        violations: Vec<Violation>,
    },
}

/// `[vehicle], [module], ...`: every section of the format.
pub(crate) fn section_list() -> String {
    sections()
        .iter()
        .map(|s| format!("[{}]", s.name))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Every top-level table a study file may hold, as written: the scenario's sections, its
/// `[[events]]`, and the commands' own tables (`[sweep]`, `[optimize]`); every command reads
/// the ones it needs and skips the others.
pub(crate) fn known_sections() -> Vec<String> {
    sections()
        .iter()
        .map(|s| format!("[{}]", s.name))
        .chain([format!("[[{}]]", EVENTS)])
        .chain([format!("[[{}]]", FACTORS)])
        .chain(super::EXTENSION_TABLES.iter().map(|t| format!("[{t}]")))
        .collect()
}

/// The known table nearest to `name` by edit distance (as written), where it is near enough
/// to be a typo: at most a third of the name's letters (and at least one) changed.
fn nearest_section(name: &str) -> Option<String> {
    let bare = |t: &str| t.trim_matches(|c| c == '[' || c == ']').to_string();
    known_sections()
        .into_iter()
        .map(|t| (edit_distance(name, &bare(&t)), t))
        .filter(|(d, _)| *d <= (name.chars().count() / 3).max(1))
        .min_by_key(|(d, _)| *d)
        .map(|(_, t)| t)
}

/// Levenshtein distance between `a` and `b`, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let replaced = diagonal + usize::from(ca != *cb);
            diagonal = row[j + 1];
            row[j + 1] = replaced.min(row[j] + 1).min(diagonal + 1);
        }
    }
    row[b.len()]
}

fn at(origin: &str, location: Option<(usize, usize)>) -> String {
    match location {
        Some((line, column)) => format!("{origin}:{line}:{column}"),
        None => origin.to_string(),
    }
}

fn invalid_lines(origin: &str, violations: &[Violation]) -> String {
    violations
        .iter()
        .map(|v| format!("{}: {v}", at(origin, v.location)))
        .collect::<Vec<_>>()
        .join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_typo_of_a_section_is_told_the_nearest() {
        assert_eq!(edit_distance("optimise", "optimize"), 1);
        assert_eq!(edit_distance("", "sweep"), 5);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(nearest_section("optimise").as_deref(), Some("[optimize]"));
        assert_eq!(nearest_section("swep").as_deref(), Some("[sweep]"));
        assert_eq!(nearest_section("evnts").as_deref(), Some("[[events]]"));
        assert_eq!(nearest_section("evnt").as_deref(), Some("[event]"));
        assert_eq!(nearest_section("limits"), None);
        let known = known_sections();
        for t in [
            "[vehicle]",
            "[objectives]",
            "[[events]]",
            "[sweep]",
            "[optimize]",
        ] {
            assert!(known.iter().any(|k| k == t), "{t} not in {known:?}");
        }
    }
}
