//! A cell of the store and a column's type: the leaf the table, the schema and the rows'
//! leaves share.

use arrow_schema::DataType;

/// One value of a column; None is null.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    F64(Option<f64>),
    U64(Option<u64>),
    Bool(Option<bool>),
    Str(Option<String>),
}

/// The type of a column.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColType {
    F64,
    U64,
    Bool,
    Str,
}

impl ColType {
    /// The Arrow type of its Parquet column.
    pub fn arrow(self) -> DataType {
        match self {
            ColType::F64 => DataType::Float64,
            ColType::U64 => DataType::UInt64,
            ColType::Bool => DataType::Boolean,
            ColType::Str => DataType::Utf8,
        }
    }

    /// The type of a cell.
    pub(super) fn of(cell: &Cell) -> Self {
        match cell {
            Cell::F64(_) => ColType::F64,
            Cell::U64(_) => ColType::U64,
            Cell::Bool(_) => ColType::Bool,
            Cell::Str(_) => ColType::Str,
        }
    }
}
