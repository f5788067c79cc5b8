//! Reading a scenario file: the TOML tree walked against the field table, so that unknown
//! sections and keys and values of the wrong type are found from the table itself, and the
//! locations (line, column) of the keys that break a rule.

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use super::error::{ScenarioError, Violation, section_list};
use super::fields::{self, Draft, Field, Key, Kind, Section};
use super::relations::Finding;
use super::rules;
use super::table;
use super::value::{EVENTS, FACTORS, describe, line_column, number};
use crate::model::params::RODS;

/// The other name of `field` in `section`: the field an alias names, or the alias of a field.
fn twin(section: &Section, field: &Field) -> Option<&'static str> {
    match field.kind {
        Kind::Alias { of } => Some(of),
        _ => section.fields.iter().find_map(|f| match f.kind {
            Kind::Alias { of } if of == field.key => Some(f.key),
            _ => None,
        }),
    }
}

/// The TOML tree of `text` (the file `origin`), a syntax error located.
pub(crate) fn tree<'i>(text: &'i str, origin: &str) -> Result<Spanned<DeTable<'i>>, ScenarioError> {
    DeTable::parse(text).map_err(|e| ScenarioError::Syntax {
        origin: origin.into(),
        location: e.span().map(|s| line_column(text, s.start)),
        message: e.message().to_string(),
    })
}

/// A finding as a violation of the file: located at the first of its keys that the file sets
/// (else at the table of the first), each named as the file writes it, its other values
/// marked as defaults.
pub(super) fn located(f: Finding, text: &str, root: &DeTable<'_>) -> Violation {
    let table = |section: &str| root.get(section).and_then(|v| v.get_ref().as_table());
    let header = |section: &str| root.get_key_value(section).map(|(k, _)| k.span().start);
    let spots: Vec<_> = f
        .keys
        .iter()
        .map(|&(s, k)| table(s).and_then(|t| written_in(t, s, k)))
        .collect();
    let location = spots
        .iter()
        .flatten()
        .map(|&(_, pos)| pos)
        .next()
        .or_else(|| f.keys.first().and_then(|k| header(k.0)))
        .map(|start| line_column(text, start));
    Violation {
        location,
        ..as_written(f, &spots, "(default, not set in the file)")
    }
}

/// A finding's violation, each key named as the file writes it where `spots` finds it (an
/// alias), each value the file does not set marked `unset`.
pub(super) fn as_written(
    f: Finding,
    spots: &[Option<(&'static str, usize)>],
    unset: &str,
) -> Violation {
    let keys: Vec<Key> = f
        .keys
        .iter()
        .zip(spots)
        .map(|(&(s, k), spot)| (s, spot.map_or(k, |w| w.0)))
        .collect();
    let values: Vec<String> = f
        .values
        .iter()
        .zip(spots)
        .map(|(v, spot)| match spot {
            Some(_) => v.clone(),
            None => format!("{v} {unset}"),
        })
        .collect();
    let named = Finding {
        keys,
        values: Vec::new(),
        rule: String::new(),
    };
    Violation {
        field: named.field(),
        value: values.join(", "),
        rule: f.rule,
        location: None,
    }
}

/// Where `table` (of `section`) sets `key` or an alias of it: the key as the file writes it
/// and the position of its first byte.
pub(super) fn written_in(
    table: &DeTable<'_>,
    section: &str,
    key: &'static str,
) -> Option<(&'static str, usize)> {
    if let Some(pos) = key_in(table, key) {
        return Some((key, pos));
    }
    fields::section(section)?
        .fields
        .iter()
        .find_map(|f| match f.kind {
            Kind::Alias { of } if of == key => key_in(table, f.key).map(|pos| (f.key, pos)),
            _ => None,
        })
}

/// A finding as a violation of a scenario that has no file.
pub(super) fn unlocated(f: Finding) -> Violation {
    Violation {
        field: f.field(),
        value: f.values.join(", "),
        rule: f.rule,
        location: None,
    }
}

/// The walk of one file (or of one table of it against one section).
pub(super) struct Reader<'a> {
    text: &'a str,
    origin: &'a str,
    pub draft: Draft,
    /// Values that parse but cannot be held (a negative count, an unknown name).
    pub findings: Vec<Finding>,
    /// Their keys, which keep their defaults and are not checked again.
    pub unstored: Vec<Key>,
    /// Top-level tables read by someone else.
    extensions: &'a [&'a str],
    /// Keys of a section's table read by someone else (an event's `name`).
    pub skip: &'a [&'a str],
}

impl<'a> Reader<'a> {
    pub fn new(text: &'a str, origin: &'a str, draft: Draft, extensions: &'a [&'a str]) -> Self {
        Self {
            text,
            origin,
            draft,
            findings: Vec::new(),
            unstored: Vec::new(),
            extensions,
            skip: &[],
        }
    }

    fn location(&self, pos: usize) -> Option<(usize, usize)> {
        Some(line_column(self.text, pos))
    }

    fn type_error(&self, pos: usize, field: String, message: String) -> ScenarioError {
        ScenarioError::Type {
            origin: self.origin.into(),
            location: self.location(pos),
            field,
            message,
        }
    }

    /// Reads every section of the file's root into the draft; the extension tables and
    /// `[[events]]` are left to their readers.
    pub fn root(&mut self, root: &DeTable<'_>) -> Result<(), ScenarioError> {
        for (key, value) in table::entries(root) {
            let name = key.get_ref().as_ref();
            if self.extensions.contains(&name) || name == EVENTS || name == FACTORS {
                continue;
            }
            match (fields::section(name), value.get_ref()) {
                (Some(section), DeValue::Table(table)) => self.table(section, "", table)?,
                (Some(_), other) => {
                    return Err(self.type_error(
                        value.span().start,
                        format!("[{name}]"),
                        format!("invalid type: {}, expected a table", describe(other)),
                    ));
                }
                (None, DeValue::Table(_)) => {
                    return Err(ScenarioError::UnknownSection {
                        origin: self.origin.into(),
                        location: self.location(key.span().start),
                        name: name.into(),
                    });
                }
                (None, _) => {
                    return Err(self.type_error(
                        key.span().start,
                        format!("`{name}`"),
                        format!(
                            "a top-level key is not allowed: every field belongs in one of {}",
                            section_list()
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The table at `prefix` (`""`: the section itself, else the head of an inline table).
    pub fn table(
        &mut self,
        section: &'static Section,
        prefix: &str,
        table: &DeTable<'_>,
    ) -> Result<(), ScenarioError> {
        for (key, value) in table::entries(table) {
            let name = key.get_ref().as_ref();
            if prefix.is_empty() && self.skip.contains(&name) {
                continue;
            }
            let dotted = if prefix.is_empty() {
                name.to_string()
            } else {
                format!("{prefix}.{name}")
            };
            if let Some(field) = section.fields.iter().find(|f| f.key == dotted) {
                if let Some(twin) = twin(section, field)
                    && table::entries(table)
                        .iter()
                        .any(|(k, _)| k.get_ref().as_ref() == twin)
                {
                    return Err(self.type_error(
                        key.span().start,
                        format!("[{}] {dotted}", section.name),
                        format!("{dotted} and {twin} name one field: give one of them"),
                    ));
                }
                if section.name == "event" {
                    self.draft.road.note_given(field.key);
                }
                self.value(section, field, value)?;
            } else if section.fields.iter().any(|f| is_below(f.key, &dotted)) {
                match value.get_ref() {
                    DeValue::Table(inner) => self.table(section, &dotted, inner)?,
                    other => {
                        return Err(self.type_error(
                            value.span().start,
                            format!("[{}] {dotted}", section.name),
                            format!("invalid type: {}, expected a table", describe(other)),
                        ));
                    }
                }
            } else {
                return Err(ScenarioError::UnknownField {
                    origin: self.origin.into(),
                    location: self.location(key.span().start),
                    table: if prefix.is_empty() {
                        format!("[{}]", section.name)
                    } else {
                        format!("[{}] {prefix}", section.name)
                    },
                    name: name.into(),
                    expected: expected(section, prefix),
                });
            }
        }
        Ok(())
    }

    /// Stores the value of one field, in SI.
    fn value(
        &mut self,
        section: &'static Section,
        field: &'static Field,
        value: &Spanned<DeValue<'_>>,
    ) -> Result<(), ScenarioError> {
        let name = format!("[{}] {}", section.name, field.key);
        let pos = value.span().start;
        let unit = field.unit;
        match (&field.kind, value.get_ref()) {
            (Kind::Alias { of }, _) => {
                let target = section
                    .fields
                    .iter()
                    .find(|f| f.key == *of)
                    .expect("an alias names a field of its section");
                return self.value(section, target, value);
            }
            (Kind::RoadParam { slot }, v) => {
                let x = number(v).map_err(|m| self.type_error(pos, name, m))?;
                self.draft.road.values[*slot] = Some(unit.to_si(x));
            }
            (Kind::Choice { choices, set, .. }, v) => {
                let choices = choices();
                let DeValue::String(word) = v else {
                    let m = format!("invalid type: {}, expected a string", describe(v));
                    return Err(self.type_error(pos, name, m));
                };
                match choices.iter().position(|c| c == word) {
                    Some(i) => *set(&mut self.draft) = i,
                    None => {
                        let list: Vec<String> = choices.iter().map(|c| format!("{c:?}")).collect();
                        let rule = format!("must be one of {}", list.join(", "));
                        self.unstored(section, field, format!("{word:?}"), rule);
                    }
                }
            }
            (Kind::Points { set, .. }, v) => {
                let expected = "an array of points [s, z]";
                let DeValue::Array(items) = v else {
                    let m = format!("invalid type: {}, expected {expected}", describe(v));
                    return Err(self.type_error(pos, name, m));
                };
                let mut points = Vec::with_capacity(items.len());
                for (i, item) in items.iter().enumerate() {
                    let at = item.span().start;
                    let DeValue::Array(pair) = item.get_ref() else {
                        let m = format!(
                            "invalid type: {}, expected a point [s, z]",
                            describe(item.get_ref())
                        );
                        return Err(self.type_error(at, format!("{name}[{i}]"), m));
                    };
                    if pair.len() != 2 {
                        let m = format!("invalid length {}, expected a point [s, z]", pair.len());
                        return Err(self.type_error(at, format!("{name}[{i}]"), m));
                    }
                    let mut p = [0.0; 2];
                    for (j, x) in pair.iter().enumerate() {
                        let v = number(x.get_ref()).map_err(|m| {
                            self.type_error(x.span().start, format!("{name}[{i}][{j}]"), m)
                        })?;
                        p[j] = unit.to_si(v);
                    }
                    points.push(p);
                }
                *set(&mut self.draft) = points;
            }
            (Kind::Num { set, .. }, v) => {
                let x = number(v).map_err(|m| self.type_error(pos, name, m))?;
                *set(&mut self.draft) = unit.to_si(x);
            }
            (
                Kind::PerCriterion {
                    part, criterion, ..
                },
                v,
            ) => {
                let x = number(v).map_err(|m| self.type_error(pos, name, m))?;
                *part.set(&mut self.draft, *criterion) = unit.to_si(x);
            }
            (Kind::Nums { set, .. }, v) => {
                let n = set(&mut self.draft).len();
                let expected = format!("an array of {n} numbers");
                let DeValue::Array(items) = v else {
                    let m = format!("invalid type: {}, expected {expected}", describe(v));
                    return Err(self.type_error(pos, name, m));
                };
                if items.len() != n {
                    let m = format!("invalid length {}, expected {expected}", items.len());
                    return Err(self.type_error(pos, name, m));
                }
                let mut xs = Vec::with_capacity(n);
                for (i, item) in items.iter().enumerate() {
                    let x = number(item.get_ref()).map_err(|m| {
                        self.type_error(item.span().start, format!("{name}[{i}]"), m)
                    })?;
                    xs.push(unit.to_si(x));
                }
                set(&mut self.draft).copy_from_slice(&xs);
            }
            (Kind::PerRod { set, .. }, DeValue::Array(items)) => {
                if items.len() != RODS {
                    let m = format!(
                        "invalid length {}, expected one number or an array of {RODS} numbers",
                        items.len()
                    );
                    return Err(self.type_error(pos, name, m));
                }
                let mut xs = [0.0; RODS];
                for (i, item) in items.iter().enumerate() {
                    let x = number(item.get_ref()).map_err(|m| {
                        self.type_error(item.span().start, format!("{name}[{i}]"), m)
                    })?;
                    xs[i] = unit.to_si(x);
                }
                set(&mut self.draft, xs);
            }
            (Kind::PerRod { set, .. }, v) => {
                let x = number(v).map_err(|m| {
                    let m = match v {
                        DeValue::Float(_) | DeValue::Integer(_) => m,
                        _ => format!(
                            "invalid type: {}, expected one number or an array of {RODS} numbers",
                            describe(v)
                        ),
                    };
                    self.type_error(pos, name, m)
                })?;
                set(&mut self.draft, [unit.to_si(x); RODS]);
            }
            (Kind::Whole { rule, set, .. }, DeValue::Integer(i)) => {
                let n = i64::from_str_radix(i.as_str(), i.radix())
                    .ok()
                    .and_then(|n| usize::try_from(n).ok());
                match n {
                    Some(n) => *set(&mut self.draft) = n,
                    None => self.unstored(section, field, i.to_string(), rule.text()),
                }
            }
            (Kind::Whole { .. }, v) => {
                let m = format!("invalid type: {}, expected a whole number", describe(v));
                return Err(self.type_error(pos, name, m));
            }
            (Kind::Names { choices, set, .. }, v) => {
                let choices = choices();
                let DeValue::Array(items) = v else {
                    let m = format!("invalid type: {}, expected an array of names", describe(v));
                    return Err(self.type_error(pos, name, m));
                };
                let mut words = Vec::with_capacity(items.len());
                for (i, item) in items.iter().enumerate() {
                    let DeValue::String(s) = item.get_ref() else {
                        let m = format!(
                            "invalid type: {}, expected a string",
                            describe(item.get_ref())
                        );
                        return Err(self.type_error(item.span().start, format!("{name}[{i}]"), m));
                    };
                    words.push(s.as_ref());
                }
                let indices: Option<Vec<usize>> = words
                    .iter()
                    .map(|w| choices.iter().position(|c| c == w))
                    .collect();
                match indices {
                    Some(indices) => set(&mut self.draft, indices),
                    None => {
                        let text = format!(
                            "[{}]",
                            words
                                .iter()
                                .map(|w| format!("{w:?}"))
                                .collect::<Vec<_>>()
                                .join(", ")
                        );
                        self.unstored(section, field, text, rules::names_text(&choices));
                    }
                }
            }
        }
        Ok(())
    }

    /// A value that parses but that the scenario cannot hold: a violation, its field kept at
    /// its default.
    fn unstored(&mut self, section: &Section, field: &Field, value: String, rule: String) {
        let key = (section.name, field.key);
        self.findings.push(Finding {
            keys: vec![key],
            values: vec![value],
            rule,
        });
        self.unstored.push(key);
    }
}

/// Whether `key` lies in the inline table `head` (`damper_extension.knee_m_s` in
/// `damper_extension`).
fn is_below(key: &str, head: &str) -> bool {
    key.strip_prefix(head)
        .is_some_and(|rest| rest.starts_with('.'))
}

/// `expected one of `a1_mm`, `a2_mm`, ...`: the names the table at `prefix` has.
fn expected(section: &Section, prefix: &str) -> String {
    let mut names: Vec<&str> = Vec::new();
    for f in section.fields {
        let rest = if prefix.is_empty() {
            Some(f.key)
        } else {
            f.key.strip_prefix(prefix).and_then(|r| r.strip_prefix('.'))
        };
        if let Some(name) = rest.map(|r| r.split('.').next().unwrap_or(r))
            && !names.contains(&name)
        {
            names.push(name);
        }
    }
    match names.as_slice() {
        [one] => format!("expected `{one}`"),
        _ => table::expected_one_of(&names),
    }
}

/// Start of `key` (a section and a dotted key, e.g. `carrier_inertia_kg_m2.xx`) in the text,
/// if the text has it.
pub(super) fn key_span(root: &DeTable<'_>, key: Key) -> Option<usize> {
    let (section, dotted) = key;
    key_in(root.get(section)?.get_ref().as_table()?, dotted)
}

/// Where `table` sets the (dotted) key `dotted`: the key's first byte.
pub(super) fn key_in(table: &DeTable<'_>, dotted: &str) -> Option<usize> {
    let mut table = table;
    let mut parts = dotted.split('.').peekable();
    while let Some(part) = parts.next() {
        let (k, value) = table.get_key_value(part)?;
        if parts.peek().is_none() {
            return Some(k.span().start);
        }
        table = value.get_ref().as_table()?;
    }
    None
}

/// Where an array of tables starts, and each of its tables with where it starts.
type Tables<'t, 'i> = (usize, Vec<(usize, &'t DeTable<'i>)>);

/// The tables of the array of tables `[[key]]` of `root` with where each starts, and where the
/// array starts; None where the file has none. Another value, or an item that is not a table,
/// is a type error naming it (`[[events]] #2`).
pub(super) fn tables_of<'t, 'i>(
    root: &'t DeTable<'i>,
    key: &str,
    text: &str,
    origin: &str,
) -> Result<Option<Tables<'t, 'i>>, ScenarioError> {
    let Some(value) = root.get(key) else {
        return Ok(None);
    };
    let type_error = |pos: usize, field: String, message: String| ScenarioError::Type {
        origin: origin.into(),
        location: Some(line_column(text, pos)),
        field,
        message,
    };
    let DeValue::Array(items) = value.get_ref() else {
        return Err(type_error(
            value.span().start,
            format!("[[{key}]]"),
            format!(
                "invalid type: {}, expected an array of tables ([[{key}]])",
                describe(value.get_ref())
            ),
        ));
    };
    let mut tables = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let DeValue::Table(t) = item.get_ref() else {
            return Err(type_error(
                item.span().start,
                format!("[[{key}]] #{}", i + 1),
                format!(
                    "invalid type: {}, expected a table",
                    describe(item.get_ref())
                ),
            ));
        };
        tables.push((item.span().start, t));
    }
    Ok(Some((value.span().start, tables)))
}
