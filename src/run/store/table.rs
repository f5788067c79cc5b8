//! The store's table in memory: named, typed columns of equal length, nulls as `None`.

pub use super::cell::Cell;
use super::cell::ColType;

/// A column's values.
#[derive(Clone, Debug)]
pub enum Values {
    F64(Vec<Option<f64>>),
    U64(Vec<Option<u64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
}

impl Values {
    /// An empty column of type `t`.
    pub fn new(t: ColType) -> Self {
        match t {
            ColType::F64 => Values::F64(Vec::new()),
            ColType::U64 => Values::U64(Vec::new()),
            ColType::Bool => Values::Bool(Vec::new()),
            ColType::Str => Values::Str(Vec::new()),
        }
    }

    /// The column's type.
    pub fn col_type(&self) -> ColType {
        match self {
            Values::F64(_) => ColType::F64,
            Values::U64(_) => ColType::U64,
            Values::Bool(_) => ColType::Bool,
            Values::Str(_) => ColType::Str,
        }
    }

    pub fn len(&self) -> usize {
        match self {
            Values::F64(v) => v.len(),
            Values::U64(v) => v.len(),
            Values::Bool(v) => v.len(),
            Values::Str(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether row `i` is null.
    pub fn is_null(&self, i: usize) -> bool {
        match self {
            Values::F64(v) => v[i].is_none(),
            Values::U64(v) => v[i].is_none(),
            Values::Bool(v) => v[i].is_none(),
            Values::Str(v) => v[i].is_none(),
        }
    }

    /// The value of row `i` as a cell.
    pub fn cell(&self, i: usize) -> Cell {
        match self {
            Values::F64(v) => Cell::F64(v[i]),
            Values::U64(v) => Cell::U64(v[i]),
            Values::Bool(v) => Cell::Bool(v[i]),
            Values::Str(v) => Cell::Str(v[i].clone()),
        }
    }

    pub(super) fn push(&mut self, c: Cell) -> Result<(), String> {
        match (self, c) {
            (Values::F64(v), Cell::F64(x)) => v.push(x),
            (Values::U64(v), Cell::U64(x)) => v.push(x),
            (Values::Bool(v), Cell::Bool(x)) => v.push(x),
            (Values::Str(v), Cell::Str(x)) => v.push(x),
            (_, c) => return Err(format!("cell {c:?} does not match the column's type")),
        }
        Ok(())
    }

    pub(super) fn push_null(&mut self) {
        match self {
            Values::F64(v) => v.push(None),
            Values::U64(v) => v.push(None),
            Values::Bool(v) => v.push(None),
            Values::Str(v) => v.push(None),
        }
    }

    pub(super) fn extend(&mut self, other: Values) {
        match (self, other) {
            (Values::F64(a), Values::F64(b)) => a.extend(b),
            (Values::U64(a), Values::U64(b)) => a.extend(b),
            (Values::Bool(a), Values::Bool(b)) => a.extend(b),
            (Values::Str(a), Values::Str(b)) => a.extend(b),
            _ => unreachable!("columns of one schema"),
        }
    }

    /// Whether two columns hold the same type and values, floats compared bit for bit.
    fn identical(&self, other: &Values) -> bool {
        match (self, other) {
            (Values::F64(x), Values::F64(y)) => {
                x.len() == y.len()
                    && x.iter()
                        .zip(y)
                        .all(|(p, q)| p.map(f64::to_bits) == q.map(f64::to_bits))
            }
            (Values::U64(x), Values::U64(y)) => x == y,
            (Values::Bool(x), Values::Bool(y)) => x == y,
            (Values::Str(x), Values::Str(y)) => x == y,
            _ => false,
        }
    }
}

/// A column a reader needs and the table does not hold (or holds of another type).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the results have no column {0}")]
pub struct MissingColumn(pub String);

/// A table in memory: named, typed columns of equal length.
#[derive(Clone, Debug)]
pub struct Table {
    pub columns: Vec<(String, Values)>,
}

impl Table {
    /// Number of rows.
    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, |(_, v)| v.len())
    }

    /// The column called `name`.
    pub fn column(&self, name: &str) -> Option<&Values> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// A f64 column by name.
    pub fn f64s(&self, name: &str) -> Option<&[Option<f64>]> {
        match self.column(name)? {
            Values::F64(v) => Some(v),
            _ => None,
        }
    }

    /// A u64 column by name.
    pub fn u64s(&self, name: &str) -> Option<&[Option<u64>]> {
        match self.column(name)? {
            Values::U64(v) => Some(v),
            _ => None,
        }
    }

    /// A bool column by name.
    pub fn bools(&self, name: &str) -> Option<&[Option<bool>]> {
        match self.column(name)? {
            Values::Bool(v) => Some(v),
            _ => None,
        }
    }

    /// A string column by name.
    pub fn strs(&self, name: &str) -> Option<&[Option<String>]> {
        match self.column(name)? {
            Values::Str(v) => Some(v),
            _ => None,
        }
    }

    /// A f64 column by name, or the typed error that names it.
    pub fn require_f64s(&self, name: &str) -> Result<&[Option<f64>], MissingColumn> {
        self.f64s(name).ok_or_else(|| MissingColumn(name.into()))
    }

    /// A u64 column by name, or the typed error that names it.
    pub fn require_u64s(&self, name: &str) -> Result<&[Option<u64>], MissingColumn> {
        self.u64s(name).ok_or_else(|| MissingColumn(name.into()))
    }

    /// A bool column by name, or the typed error that names it.
    pub fn require_bools(&self, name: &str) -> Result<&[Option<bool>], MissingColumn> {
        self.bools(name).ok_or_else(|| MissingColumn(name.into()))
    }

    /// A string column by name, or the typed error that names it.
    pub fn require_strs(&self, name: &str) -> Result<&[Option<String>], MissingColumn> {
        self.strs(name).ok_or_else(|| MissingColumn(name.into()))
    }

    /// The rows reordered by `order` (row indices).
    pub fn reordered(&self, order: &[usize]) -> Table {
        let columns = self
            .columns
            .iter()
            .map(|(n, v)| {
                let mut out = Values::new(v.col_type());
                for &i in order {
                    out.push(v.cell(i)).expect("same type");
                }
                (n.clone(), out)
            })
            .collect();
        Table { columns }
    }

    /// Whether two tables hold the same columns, types and values, floats compared bit for bit.
    pub fn identical(&self, other: &Table) -> bool {
        self.columns.len() == other.columns.len()
            && self
                .columns
                .iter()
                .zip(&other.columns)
                .all(|((na, a), (nb, b))| na == nb && a.identical(b))
    }
}
