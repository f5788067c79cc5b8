//! The columns of a part: a run's key columns, then those of [`ResultRow`], each with its
//! name, its type and which nulls it takes. Declared once, by the row type itself: names
//! are [`ResultRow::columns`] (the row's fields flattened), types and null marks are traced
//! from its serde fields (the Rust type of each leaf, the extent of each `Option`).

use std::sync::{Arc, OnceLock};

use arrow_schema::{Field, Schema, SchemaRef};

use super::cell::Cell;
pub use super::cell::ColType;
use super::leaves::{self, Error, Leaves};
use crate::run::row::{self, ResultRow, full_row_template};

/// One column of a part.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Column {
    pub name: String,
    pub ty: ColType,
    /// How many columns, this one first, a `None` of the row stands for when it comes here:
    /// 1 for an optional number (`r4`), 5 for an optional array of five
    /// (`rod_peak_tension_N_1` .. `_5`), 0 where no `Option` of the row begins. A key
    /// column takes its nulls from its cells and has 1. Every column of the file is nullable
    /// all the same: a non-finite number is written as null, as in the row's JSON.
    pub null_span: usize,
}

/// The columns of a store: its key columns, then those of the result row.
#[derive(Clone, Debug)]
pub struct Layout {
    pub columns: Vec<Column>,
    keys: usize,
    schema: SchemaRef,
    bushings: bool,
    brake: bool,
    /// The design factors' names (MODEL.md 2.1), whose columns `factor_<name>` follow the
    /// row's; none for a study without factors, whose parts are as they always were.
    factors: Vec<String>,
    /// The names of the values relative to a sweep's reference design (`relative_<name>`,
    /// `run::sweep::relative`), which end the layout; none without a reference.
    relative: Vec<String>,
}

/// The prefix of a design factor's column: `factor_a4_y`.
pub const FACTOR_PREFIX: &str = "factor_";

/// The prefix of a column relative to a sweep's reference design: `relative_gamma`.
pub const RELATIVE_PREFIX: &str = "relative_";

impl Layout {
    /// `keys` (name and type) first, then every column of [`ResultRow`] but the bushings'
    /// (the rows of linear bushings: [`Layout::with_bushings`]) and brake_band's (the rows of
    /// a study that does not ask for it: [`Layout::with_brake`]).
    pub fn new(keys: &[(&str, ColType)]) -> Self {
        let keys: Vec<Column> = keys
            .iter()
            .map(|(n, t)| Column {
                name: n.to_string(),
                ty: *t,
                null_span: 1,
            })
            .collect();
        Self::of(keys, false, false, Vec::new(), Vec::new())
    }

    fn of(
        keys: Vec<Column>,
        bushings: bool,
        brake: bool,
        factors: Vec<String>,
        relative: Vec<String>,
    ) -> Self {
        let n = keys.len();
        let mut columns = keys;
        columns.extend(
            row_columns()
                .iter()
                .filter(|c| bushings || !row::is_bushing_column(&c.name))
                .filter(|c| brake || !row::is_brake_column(&c.name))
                .cloned(),
        );
        let named = |prefix: &str, names: &[String]| {
            names
                .iter()
                .map(|n| Column {
                    name: format!("{prefix}{n}"),
                    ty: ColType::F64,
                    null_span: 1,
                })
                .collect::<Vec<_>>()
        };
        columns.extend(named(FACTOR_PREFIX, &factors));
        columns.extend(named(RELATIVE_PREFIX, &relative));
        let schema = Arc::new(Schema::new(
            columns
                .iter()
                .map(|c| Field::new(&c.name, c.ty.arrow(), true))
                .collect::<Vec<_>>(),
        ));
        Self {
            columns,
            keys: n,
            schema,
            bushings,
            brake,
            factors,
            relative,
        }
    }

    /// The same layout with the bushings' columns (progressive bushings, MODEL.md 1.3:
    /// `ResultRow::bushings`) or without them.
    pub fn with_bushings(&self, bushings: bool) -> Self {
        Self::of(
            self.keys().to_vec(),
            bushings,
            self.brake,
            self.factors.clone(),
            self.relative.clone(),
        )
    }

    /// The same layout with brake_band's columns (a study that asks for it, MODEL.md 5.1:
    /// `ResultRow::brake`) or without them.
    pub fn with_brake(&self, brake: bool) -> Self {
        Self::of(
            self.keys().to_vec(),
            self.bushings,
            brake,
            self.factors.clone(),
            self.relative.clone(),
        )
    }

    /// The same layout with a column `factor_<name>` for each design factor of `names`.
    pub fn with_factors(&self, names: &[String]) -> Self {
        Self::of(
            self.keys().to_vec(),
            self.bushings,
            self.brake,
            names.to_vec(),
            self.relative.clone(),
        )
    }

    /// The same layout with a column `relative_<name>` for each of `names`, the values of a
    /// row relative to a sweep's reference design.
    pub fn with_relative(&self, names: &[String]) -> Self {
        Self::of(
            self.keys().to_vec(),
            self.bushings,
            self.brake,
            self.factors.clone(),
            names.to_vec(),
        )
    }

    /// The design factors' names whose columns follow the row's.
    pub fn factors(&self) -> &[String] {
        &self.factors
    }

    /// The names of the relative values whose columns end the layout.
    pub fn relative(&self) -> &[String] {
        &self.relative
    }

    /// The design factors' columns.
    pub fn factor_columns(&self) -> &[Column] {
        let end = self.columns.len() - self.relative.len();
        &self.columns[end - self.factors.len()..end]
    }

    /// Every layout of these key columns: with and without each optional group of columns.
    pub fn variants(&self) -> impl Iterator<Item = Layout> + '_ {
        [(false, false), (true, false), (false, true), (true, true)]
            .into_iter()
            .map(|(bushings, brake)| {
                Self::of(
                    self.keys().to_vec(),
                    bushings,
                    brake,
                    self.factors.clone(),
                    self.relative.clone(),
                )
            })
    }

    /// Whether its rows have the bushings' columns.
    pub fn has_bushings(&self) -> bool {
        self.bushings
    }

    /// The Arrow schema of a part.
    pub fn schema(&self) -> &SchemaRef {
        &self.schema
    }

    /// The key columns.
    pub fn keys(&self) -> &[Column] {
        &self.columns[..self.keys]
    }

    /// The columns of the result row.
    pub fn row(&self) -> &[Column] {
        &self.columns[self.keys..self.columns.len() - self.factors.len() - self.relative.len()]
    }

    /// Every column's name, in order.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.columns.iter().map(|c| c.name.as_str())
    }
}

/// The columns of a result row, traced once from a row whose every field is filled.
pub fn row_columns() -> &'static [Column] {
    static COLUMNS: OnceLock<Vec<Column>> = OnceLock::new();
    COLUMNS.get_or_init(|| trace(&full_row_template()).expect("the template row traces"))
}

/// The columns of `row`, which must have every `Option` filled.
fn trace(row: &ResultRow) -> Result<Vec<Column>, Error> {
    let mut tracer = Tracer::default();
    leaves::walk(row, &mut tracer)?;
    let names = row.columns();
    if names.len() != tracer.types.len() {
        return Err(Error(format!(
            "{} column names but {} leaves",
            names.len(),
            tracer.types.len()
        )));
    }
    Ok(names
        .into_iter()
        .zip(tracer.types)
        .enumerate()
        .map(|(i, ((name, _), ty))| Column {
            name,
            ty,
            null_span: tracer.spans.get(&i).copied().unwrap_or(0),
        })
        .collect())
}

/// Records each leaf's type, and where each `Some` begins and how many leaves it holds.
#[derive(Default)]
struct Tracer {
    types: Vec<ColType>,
    open: Vec<usize>,
    spans: std::collections::HashMap<usize, usize>,
}

impl Leaves for Tracer {
    fn leaf(&mut self, cell: Cell) -> Result<(), Error> {
        self.types.push(ColType::of(&cell));
        Ok(())
    }

    fn none(&mut self) -> Result<(), Error> {
        Err(Error(format!(
            "the template row has a None at column {}",
            self.types.len()
        )))
    }

    fn some_begin(&mut self) {
        self.open.push(self.types.len());
    }

    /// An `Option` of an `Option` begins where its inner one does and spans at least as much.
    fn some_end(&mut self) {
        let start = self.open.pop().expect("a Some ends after it begins");
        let span = self.types.len() - start;
        let e = self.spans.entry(start).or_insert(0);
        *e = (*e).max(span);
    }

    fn at(&self) -> usize {
        self.types.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::Value;

    #[test]
    fn the_traced_types_are_those_of_the_rows_json() {
        for ((name, v), c) in full_row_template().columns().iter().zip(row_columns()) {
            assert_eq!(*name, c.name);
            let json = match v {
                Value::Bool(_) => ColType::Bool,
                Value::String(_) => ColType::Str,
                Value::Number(n) if n.is_u64() => ColType::U64,
                Value::Number(_) => ColType::F64,
                other => panic!("{name}: {other}"),
            };
            assert_eq!(c.ty, json, "{name}");
        }
    }

    #[test]
    fn nulls_are_marked_where_an_option_begins() {
        let span = |n: &str| {
            row_columns()
                .iter()
                .find(|c| c.name == n)
                .unwrap_or_else(|| panic!("{n}"))
                .null_span
        };
        assert_eq!(span("rod_peak_tension_N_1"), 5);
        assert_eq!(span("bushing_deflection_peak_mm_1"), 5);
        for n in [
            "rod_peak_tension_N_2",
            "rod_peak_tension_N_5",
            "bushing_deflection_peak_mm_5",
        ] {
            assert_eq!(span(n), 0, "{n}");
        }
        for n in [
            "r4",
            "diverged_at_step",
            "diverged_reason",
            "bumper_engaged",
            "deflection_mm",
        ] {
            assert_eq!(span(n), 1, "{n}");
        }
        for n in [
            "index",
            "design_u_1",
            "criteria_r1_response_deg",
            "status",
            "backend",
        ] {
            assert_eq!(span(n), 0, "{n}");
        }
        // Every optional column is covered once.
        let covered: usize = row_columns().iter().map(|c| c.null_span).sum();
        assert_eq!(covered, 23);
    }
}
