//! Tables of fields over a draft: the machinery of the scenario's own field table
//! (`fields`) for the extension tables of a scenario file (`[sweep]`, `[[sweep.events]]`,
//! `[optimize]`), whose values are held by their own readers' drafts.
//!
//! Each table is a list of [`Field`]s over a draft type `D`: a key, its unit, a doc line, what
//! it holds with its rule, and the place of `D` it fills. Walking a table (in file order),
//! finding unknown keys and listing the known ones, and locating every error are derived from
//! the list, so a new key is one line in it, e.g.
//!
//! ```text
//! whole("seed", 0..=MAX_WHOLE, "seed of the sampler; default 1", |d, n| d.seed = n),
//! num("speed_km_h", KmH, "forward speed, km/h", |e| &mut e.speed_km_h),
//! ```
//!
//! and a value that no [`Kind`] reads (a list of names, a pair) is read by a function of its
//! own, given a [`Value`] that names it in every message.
//!
//! Errors have the scenario's style: every message names the file, line and column, the
//! field and its value.

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// Names quoted as a rule lists them: `"a", "b" or "c"` (`"a"` alone, `"a" or "b"`): a rule
/// that says what a choice must be derives it from the choices' own list (`Method::ALL`,
/// `Sampler::ALL`), so a new choice is named in every message at once.
pub fn quoted_or(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("{n:?}")).collect();
    match quoted.split_last() {
        None => String::new(),
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
    }
}

use super::error::{ScenarioError, Violation};
use super::rules::Real;
use super::units::Unit;
use super::value::{describe, line_column, number};

/// One key of an extension table.
pub(crate) struct Field<D> {
    /// Key in its table, ending in the unit's suffix.
    pub key: &'static str,
    /// The value's unit (the tables hold values in it): the key's suffix says it.
    #[cfg_attr(not(test), allow(dead_code))]
    pub unit: Unit,
    /// One line: what the value is.
    pub doc: &'static str,
    pub kind: Kind<D>,
}

/// What a field holds, its rule, and its place in the draft `D`.
pub(crate) enum Kind<D> {
    /// A finite number.
    Num { at: fn(&mut D) -> &mut f64 },
    /// A whole number in `min..=max`.
    Whole {
        min: u64,
        max: u64,
        set: fn(&mut D, u64),
    },
    /// Any other value, read (and checked) by its own function.
    Read(Read<D>),
}

/// How a field of [`Kind::Read`] reads its value into the draft `D`.
pub(crate) type Read<D> = fn(&Value<'_>, &mut D) -> Result<(), ScenarioError>;

/// The largest whole number of a file (TOML's integers reach 2^63 - 1).
pub(crate) const MAX_WHOLE: u64 = i64::MAX as u64;

/// A finite number, stored at `at`.
pub(crate) const fn num<D>(
    key: &'static str,
    unit: Unit,
    doc: &'static str,
    at: fn(&mut D) -> &mut f64,
) -> Field<D> {
    Field {
        key,
        unit,
        doc,
        kind: Kind::Num { at },
    }
}

/// A whole number in `range` (up to [`MAX_WHOLE`]), stored by `set`.
pub(crate) const fn whole<D>(
    key: &'static str,
    range: std::ops::RangeInclusive<u64>,
    doc: &'static str,
    set: fn(&mut D, u64),
) -> Field<D> {
    Field {
        key,
        unit: Unit::One,
        doc,
        kind: Kind::Whole {
            min: *range.start(),
            max: *range.end(),
            set,
        },
    }
}

/// A field read by its own function.
pub(crate) const fn field<D>(
    key: &'static str,
    unit: Unit,
    doc: &'static str,
    read: Read<D>,
) -> Field<D> {
    Field {
        key,
        unit,
        doc,
        kind: Kind::Read(read),
    }
}

/// The keys of `fields` with what each holds, in file order.
pub(crate) fn keys<D>(fields: &[Field<D>]) -> Vec<(&'static str, &'static str)> {
    fields.iter().map(|f| (f.key, f.doc)).collect()
}

/// The reader of one extension table of a file.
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

    /// Reads every entry of `table` (called `name` in messages, e.g. `[sweep]`) into `d`
    /// through its field of `fields`, in file order; a key that none has is an error that
    /// lists them.
    pub(crate) fn fields<D>(
        &self,
        name: &str,
        fields: &[Field<D>],
        table: &DeTable<'_>,
        d: &mut D,
    ) -> Result<(), ScenarioError> {
        for (key, value) in entries(table) {
            let key_name = key.get_ref().as_ref();
            let Some(f) = fields.iter().find(|f| f.key == key_name) else {
                let names: Vec<&str> = fields.iter().map(|f| f.key).collect();
                return Err(ScenarioError::UnknownField {
                    origin: self.origin.into(),
                    location: self.at(key.span().start),
                    table: name.into(),
                    name: key_name.into(),
                    expected: expected_one_of(&names),
                });
            };
            let v = Value {
                reader: self,
                field: format!("{name} {key_name}"),
                value,
            };
            match &f.kind {
                Kind::Num { at } => *at(d) = v.num()?,
                Kind::Whole { min, max, set } => set(d, v.whole_in(*min, *max)?),
                Kind::Read(read) => read(&v, d)?,
            }
        }
        Ok(())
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

    fn wrong_type(
        &self,
        pos: usize,
        field: &str,
        v: &DeValue<'_>,
        expected: &str,
    ) -> ScenarioError {
        ScenarioError::Type {
            origin: self.origin.into(),
            location: self.at(pos),
            field: field.into(),
            message: format!("invalid type: {}, expected {expected}", describe(v)),
        }
    }
}

/// One value of a table, as its field reads it: the value, and its name in messages
/// (`[sweep] count`, `[sweep] vary[1]`).
pub(crate) struct Value<'a> {
    pub reader: &'a Reader<'a>,
    pub field: String,
    pub value: &'a Spanned<DeValue<'a>>,
}

impl<'a> Value<'a> {
    /// Where the value starts in the text.
    pub(crate) fn pos(&self) -> usize {
        self.value.span().start
    }

    /// The TOML value.
    pub(crate) fn get(&self) -> &'a DeValue<'a> {
        self.value.get_ref()
    }

    /// Item `i` of an array, named `field[i]`.
    pub(crate) fn item(&self, i: usize, item: &'a Spanned<DeValue<'a>>) -> Value<'a> {
        Value {
            reader: self.reader,
            field: format!("{}[{i}]", self.field),
            value: item,
        }
    }

    /// The value breaks `rule`; `value` is how the message writes it.
    pub(crate) fn invalid(&self, value: String, rule: impl Into<String>) -> ScenarioError {
        self.reader
            .invalid(self.pos(), &self.field, value, rule.into())
    }

    /// The value is not of the shape `expected` (`a pair [lo, hi]`).
    pub(crate) fn type_error(&self, expected: &str) -> ScenarioError {
        self.reader
            .type_error(self.pos(), self.field.clone(), expected)
    }

    /// A finite number (a TOML float or integer).
    pub(crate) fn num(&self) -> Result<f64, ScenarioError> {
        let x = number(self.get()).map_err(|m| ScenarioError::Type {
            origin: self.reader.origin.into(),
            location: self.reader.at(self.pos()),
            field: self.field.clone(),
            message: m,
        })?;
        Real::FINITE
            .check(Unit::One, x)
            .map_err(|rule| self.invalid(x.to_string(), rule))?;
        Ok(x)
    }

    /// A whole number of at least `min` (up to [`MAX_WHOLE`]).
    pub(crate) fn whole(&self, min: u64) -> Result<u64, ScenarioError> {
        self.whole_in(min, MAX_WHOLE)
    }

    /// A whole number in `min..=max`.
    pub(crate) fn whole_in(&self, min: u64, max: u64) -> Result<u64, ScenarioError> {
        let DeValue::Integer(i) = self.get() else {
            return Err(self.reader.wrong_type(
                self.pos(),
                &self.field,
                self.get(),
                "a whole number",
            ));
        };
        let n = i64::from_str_radix(i.as_str(), i.radix()).ok();
        match n.and_then(|n| u64::try_from(n).ok()) {
            Some(n) if (min..=max).contains(&n) => Ok(n),
            _ => Err(self.invalid(
                i.to_string(),
                if max == MAX_WHOLE {
                    format!(
                        "must be a whole number >= {min} (and at most 2^63 - 1, TOML's largest)"
                    )
                } else {
                    format!("must be a whole number in {min}..={max}")
                },
            )),
        }
    }

    /// A string.
    pub(crate) fn word(&self) -> Result<&'a str, ScenarioError> {
        match self.get() {
            DeValue::String(s) => Ok(s.as_ref()),
            other => Err(self
                .reader
                .wrong_type(self.pos(), &self.field, other, "a string")),
        }
    }

    /// A string that `from_name` knows; else the value breaks `rule`.
    pub(crate) fn choice<T>(
        &self,
        from_name: impl Fn(&str) -> Option<T>,
        rule: &str,
    ) -> Result<T, ScenarioError> {
        let w = self.word()?;
        from_name(w).ok_or_else(|| self.invalid(format!("{w:?}"), rule))
    }

    /// An array.
    pub(crate) fn array(&self) -> Result<&'a [Spanned<DeValue<'a>>], ScenarioError> {
        match self.get() {
            DeValue::Array(items) => Ok(items),
            other => Err(self
                .reader
                .wrong_type(self.pos(), &self.field, other, "an array")),
        }
    }

    /// The items of an array, each named `field[i]`.
    pub(crate) fn items(&self) -> Result<Vec<Value<'a>>, ScenarioError> {
        let items = self.array()?;
        Ok(items
            .iter()
            .enumerate()
            .map(|(i, item)| self.item(i, item))
            .collect())
    }

    /// A list of strings, each one that `from_name` knows (else it breaks `unknown`) and none
    /// twice (else it breaks `twice`).
    pub(crate) fn names<T: PartialEq>(
        &self,
        from_name: impl Fn(&str) -> Option<T>,
        unknown: &str,
        twice: &str,
    ) -> Result<Vec<T>, ScenarioError> {
        let mut list = Vec::new();
        for item in self.items()? {
            let w = item.word()?;
            match from_name(w) {
                Some(x) if !list.contains(&x) => list.push(x),
                Some(_) => return Err(item.invalid(format!("{w:?}"), twice)),
                None => return Err(item.invalid(format!("{w:?}"), unknown)),
            }
        }
        Ok(list)
    }
}

/// `expected one of `a`, `b``: the known keys, as an unknown key's message lists them.
pub(crate) fn expected_one_of(names: &[&str]) -> String {
    let list: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    format!("expected one of {}", list.join(", "))
}

/// The entries of a table in the order of the text (the tree holds them sorted by name), so
/// that the first error of a file is the one reported.
pub(crate) fn entries<'t, 'i>(table: &'t DeTable<'i>) -> Vec<Entry<'t, 'i>> {
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    entries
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

/// Checks a table of fields: no key twice, each key ending in its unit's suffix (and a key
/// without a unit in none), each doc one line.
#[cfg(test)]
pub(crate) fn check_fields<D>(fields: &[Field<D>]) {
    for (i, f) in fields.iter().enumerate() {
        assert!(
            fields[..i].iter().all(|g| g.key != f.key),
            "{} twice",
            f.key
        );
        assert!(!f.doc.is_empty() && !f.doc.contains('\n'), "{}", f.key);
        match f.unit.suffix() {
            Some(suffix) => assert!(f.key.ends_with(suffix), "{}: {:?}", f.key, f.unit),
            None => {
                for u in Unit::ALL.iter().filter_map(|u| u.suffix()) {
                    assert!(!f.key.ends_with(u), "{}", f.key);
                }
            }
        }
    }
}
