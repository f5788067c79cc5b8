//! Reading one extension table of a scenario file (`[sweep]`, `[optimize]`) with the
//! scenario's error style: every message names the file, line and column, the field and its
//! value.

use toml::Spanned;
use toml::de::{DeTable, DeValue};

use crate::scenario::{ScenarioError, Violation, describe, line_column, number};

pub(crate) struct Reader<'a> {
    pub text: &'a str,
    pub origin: &'a str,
    /// Where the table starts: the location of errors about a key it lacks.
    pub table_pos: usize,
}

type Entry<'t, 'i> = (
    &'t Spanned<std::borrow::Cow<'i, str>>,
    &'t Spanned<DeValue<'i>>,
);

impl Reader<'_> {
    pub(crate) fn at(&self, pos: usize) -> Option<(usize, usize)> {
        Some(line_column(self.text, pos))
    }

    pub(crate) fn type_error(&self, pos: usize, field: String, expected: &str) -> ScenarioError {
        ScenarioError::Type {
            origin: self.origin.into(),
            location: self.at(pos),
            field,
            message: format!("expected {expected}"),
        }
    }

    pub(crate) fn invalid(
        &self,
        pos: usize,
        field: &str,
        value: String,
        rule: String,
    ) -> ScenarioError {
        ScenarioError::Invalid {
            origin: self.origin.into(),
            violations: vec![Violation {
                field: field.into(),
                value,
                rule,
                location: self.at(pos),
            }],
        }
    }

    pub(crate) fn unknown(
        &self,
        pos: usize,
        table: &str,
        name: &str,
        keys: &[(&str, &str)],
    ) -> ScenarioError {
        let names: Vec<String> = keys.iter().map(|(k, _)| format!("`{k}`")).collect();
        ScenarioError::UnknownField {
            origin: self.origin.into(),
            location: self.at(pos),
            table: table.into(),
            name: name.into(),
            expected: format!("expected one of {}", names.join(", ")),
        }
    }

    pub(crate) fn num(&self, field: &str, v: &Spanned<DeValue<'_>>) -> Result<f64, ScenarioError> {
        let x = number(v.get_ref()).map_err(|m| ScenarioError::Type {
            origin: self.origin.into(),
            location: self.at(v.span().start),
            field: field.into(),
            message: m,
        })?;
        if !x.is_finite() {
            return Err(self.invalid(
                v.span().start,
                field,
                x.to_string(),
                "must be a finite number".into(),
            ));
        }
        Ok(x)
    }

    /// A whole number of at least `min` (TOML's integers reach 2^63 - 1).
    pub(crate) fn whole(
        &self,
        field: &str,
        v: &Spanned<DeValue<'_>>,
        min: u64,
    ) -> Result<u64, ScenarioError> {
        self.whole_in(field, v, min, i64::MAX as u64)
    }

    /// A whole number in `min..=max`.
    pub(crate) fn whole_in(
        &self,
        field: &str,
        v: &Spanned<DeValue<'_>>,
        min: u64,
        max: u64,
    ) -> Result<u64, ScenarioError> {
        let DeValue::Integer(i) = v.get_ref() else {
            let what = describe(v.get_ref());
            return Err(ScenarioError::Type {
                origin: self.origin.into(),
                location: self.at(v.span().start),
                field: field.into(),
                message: format!("invalid type: {what}, expected a whole number"),
            });
        };
        let n = i64::from_str_radix(i.as_str(), i.radix()).ok();
        match n.and_then(|n| u64::try_from(n).ok()) {
            Some(n) if (min..=max).contains(&n) => Ok(n),
            _ => Err(self.invalid(
                v.span().start,
                field,
                i.to_string(),
                if max == i64::MAX as u64 {
                    format!(
                        "must be a whole number >= {min} (and at most 2^63 - 1, TOML's largest)"
                    )
                } else {
                    format!("must be a whole number in {min}..={max}")
                },
            )),
        }
    }

    pub(crate) fn word<'t>(
        &self,
        field: &str,
        v: &'t Spanned<DeValue<'_>>,
    ) -> Result<&'t str, ScenarioError> {
        match v.get_ref() {
            DeValue::String(s) => Ok(s.as_ref()),
            other => Err(ScenarioError::Type {
                origin: self.origin.into(),
                location: self.at(v.span().start),
                field: field.into(),
                message: format!("invalid type: {}, expected a string", describe(other)),
            }),
        }
    }

    pub(crate) fn array<'t, 'i>(
        &self,
        field: &str,
        v: &'t Spanned<DeValue<'i>>,
    ) -> Result<&'t [Spanned<DeValue<'i>>], ScenarioError> {
        match v.get_ref() {
            DeValue::Array(items) => Ok(items),
            other => Err(ScenarioError::Type {
                origin: self.origin.into(),
                location: self.at(v.span().start),
                field: field.into(),
                message: format!("invalid type: {}, expected an array", describe(other)),
            }),
        }
    }

    pub(crate) fn entries<'t, 'i>(table: &'t DeTable<'i>) -> Vec<Entry<'t, 'i>> {
        let mut entries: Vec<_> = table.iter().collect();
        entries.sort_by_key(|(k, _)| k.span().start);
        entries
    }
}

/// The table `name` of a parsed file: where its key starts, and the table; None when the file
/// has no such key, an error when it is not a table.
pub(crate) fn find<'t, 'i>(
    tree: &'t DeTable<'i>,
    name: &str,
    text: &str,
    origin: &str,
) -> Result<Option<(usize, &'t DeTable<'i>)>, ScenarioError> {
    let Some((key, value)) = tree.get_key_value(name) else {
        return Ok(None);
    };
    match value.get_ref() {
        DeValue::Table(t) => Ok(Some((key.span().start, t))),
        other => Err(ScenarioError::Type {
            origin: origin.into(),
            location: Some(line_column(text, value.span().start)),
            field: format!("[{name}]"),
            message: format!("invalid type: {}, expected a table", describe(other)),
        }),
    }
}
