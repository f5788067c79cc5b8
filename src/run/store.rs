//! The results store: a directory of Parquet part files, one per finished batch, whose columns
//! are a few key columns (a sweep's event, an optimizer's generation) followed by the
//! flattened fields of [`ResultRow`]. pandas, polars and DuckDB read it as it is
//! (`read_parquet('DIR/*.parquet')`).
//!
//! A part is written to a temporary name (a dot file, which no `*.parquet` glob matches),
//! flushed to disk and renamed into place, so a crash or `kill -9` loses at most the part in
//! flight and every `part-*.parquet` present is complete.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use serde_json::Value;

use super::row::ResultRow;
use crate::report::temp_sibling;

/// Why the store could not be written or read; every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Format { path: PathBuf, message: String },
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
    fn arrow(self) -> DataType {
        match self {
            ColType::F64 => DataType::Float64,
            ColType::U64 => DataType::UInt64,
            ColType::Bool => DataType::Boolean,
            ColType::Str => DataType::Utf8,
        }
    }
}

/// One value of a column; None is null.
#[derive(Clone, Debug, PartialEq)]
pub enum Cell {
    F64(Option<f64>),
    U64(Option<u64>),
    Bool(Option<bool>),
    Str(Option<String>),
}

/// A column's values.
#[derive(Clone, Debug)]
pub enum Values {
    F64(Vec<Option<f64>>),
    U64(Vec<Option<u64>>),
    Bool(Vec<Option<bool>>),
    Str(Vec<Option<String>>),
}

impl Values {
    fn new(t: ColType) -> Self {
        match t {
            ColType::F64 => Values::F64(Vec::new()),
            ColType::U64 => Values::U64(Vec::new()),
            ColType::Bool => Values::Bool(Vec::new()),
            ColType::Str => Values::Str(Vec::new()),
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

    /// The value of row `i` as a cell.
    pub fn cell(&self, i: usize) -> Cell {
        match self {
            Values::F64(v) => Cell::F64(v[i]),
            Values::U64(v) => Cell::U64(v[i]),
            Values::Bool(v) => Cell::Bool(v[i]),
            Values::Str(v) => Cell::Str(v[i].clone()),
        }
    }

    fn push(&mut self, c: Cell) -> Result<(), String> {
        match (self, c) {
            (Values::F64(v), Cell::F64(x)) => v.push(x),
            (Values::U64(v), Cell::U64(x)) => v.push(x),
            (Values::Bool(v), Cell::Bool(x)) => v.push(x),
            (Values::Str(v), Cell::Str(x)) => v.push(x),
            (_, c) => return Err(format!("cell {c:?} does not match the column's type")),
        }
        Ok(())
    }

    fn push_null(&mut self) {
        match self {
            Values::F64(v) => v.push(None),
            Values::U64(v) => v.push(None),
            Values::Bool(v) => v.push(None),
            Values::Str(v) => v.push(None),
        }
    }

    fn extend(&mut self, other: Values) {
        match (self, other) {
            (Values::F64(a), Values::F64(b)) => a.extend(b),
            (Values::U64(a), Values::U64(b)) => a.extend(b),
            (Values::Bool(a), Values::Bool(b)) => a.extend(b),
            (Values::Str(a), Values::Str(b)) => a.extend(b),
            _ => unreachable!("columns of one schema"),
        }
    }

    fn to_arrow(&self) -> ArrayRef {
        match self {
            Values::F64(v) => {
                let mut b = Float64Builder::with_capacity(v.len());
                b.extend(v.iter().copied());
                Arc::new(b.finish())
            }
            Values::U64(v) => {
                let mut b = UInt64Builder::with_capacity(v.len());
                b.extend(v.iter().copied());
                Arc::new(b.finish())
            }
            Values::Bool(v) => {
                let mut b = BooleanBuilder::with_capacity(v.len());
                b.extend(v.iter().copied());
                Arc::new(b.finish())
            }
            Values::Str(v) => {
                let mut b = StringBuilder::new();
                b.extend(v.iter().map(|s| s.as_deref()));
                Arc::new(b.finish())
            }
        }
    }

    fn from_arrow(t: ColType, a: &dyn Array) -> Option<Self> {
        let any = a.as_any();
        Some(match t {
            ColType::F64 => Values::F64(any.downcast_ref::<Float64Array>()?.iter().collect()),
            ColType::U64 => Values::U64(any.downcast_ref::<UInt64Array>()?.iter().collect()),
            ColType::Bool => Values::Bool(any.downcast_ref::<BooleanArray>()?.iter().collect()),
            ColType::Str => Values::Str(
                any.downcast_ref::<StringArray>()?
                    .iter()
                    .map(|s| s.map(str::to_string))
                    .collect(),
            ),
        })
    }
}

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

    /// The rows reordered by `order` (row indices).
    pub fn reordered(&self, order: &[usize]) -> Table {
        let columns = self
            .columns
            .iter()
            .map(|(n, v)| {
                let mut out = Values::new(match v {
                    Values::F64(_) => ColType::F64,
                    Values::U64(_) => ColType::U64,
                    Values::Bool(_) => ColType::Bool,
                    Values::Str(_) => ColType::Str,
                });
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
                .all(|((na, a), (nb, b))| {
                    na == nb
                        && match (a, b) {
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
                })
    }

    /// The table as CSV: a header of column names, one line per row; nulls are empty.
    pub fn to_csv(&self) -> String {
        let mut out = String::new();
        let names: Vec<&str> = self.columns.iter().map(|(n, _)| n.as_str()).collect();
        out.push_str(&names.join(","));
        out.push('\n');
        for i in 0..self.rows() {
            let cells: Vec<String> = self
                .columns
                .iter()
                .map(|(_, v)| match v.cell(i) {
                    Cell::F64(Some(x)) => format!("{x:?}"),
                    Cell::U64(Some(x)) => x.to_string(),
                    Cell::Bool(Some(x)) => x.to_string(),
                    Cell::Str(Some(s)) if s.contains([',', '"', '\n']) => {
                        format!("\"{}\"", s.replace('"', "\"\""))
                    }
                    Cell::Str(Some(s)) => s,
                    _ => String::new(),
                })
                .collect();
            out.push_str(&cells.join(","));
            out.push('\n');
        }
        out
    }
}

/// The columns of a store: its key columns, then those of the result row.
#[derive(Clone, Debug)]
pub struct Layout {
    pub columns: Vec<(String, ColType)>,
    keys: usize,
    schema: SchemaRef,
}

impl Layout {
    /// `keys` (name and type) first, then every column of [`ResultRow`].
    pub fn new(keys: &[(&str, ColType)]) -> Self {
        let mut columns: Vec<(String, ColType)> =
            keys.iter().map(|(n, t)| (n.to_string(), *t)).collect();
        columns.extend(row_columns());
        let schema = Arc::new(Schema::new(
            columns
                .iter()
                .map(|(n, t)| Field::new(n, t.arrow(), true))
                .collect::<Vec<_>>(),
        ));
        Self {
            columns,
            keys: keys.len(),
            schema,
        }
    }

    /// The Arrow schema of a part.
    pub fn schema(&self) -> &SchemaRef {
        &self.schema
    }

    /// The rows (key cells, result row) as one table.
    pub fn table(&self, rows: &[(Vec<Cell>, ResultRow)]) -> Result<Table, String> {
        let mut values: Vec<Values> = self.columns.iter().map(|(_, t)| Values::new(*t)).collect();
        for (keys, row) in rows {
            if keys.len() != self.keys {
                return Err(format!("{} key cells, expected {}", keys.len(), self.keys));
            }
            for (v, c) in values.iter_mut().zip(keys.iter().cloned()) {
                v.push(c)?;
            }
            fill_row(&self.columns[self.keys..], &mut values[self.keys..], row)?;
        }
        Ok(Table {
            columns: self
                .columns
                .iter()
                .map(|(n, _)| n.clone())
                .zip(values)
                .collect(),
        })
    }

    /// Writes `table` as the part file `path`, atomically, with `metadata` as the Parquet
    /// file's key-value metadata.
    pub fn write_part(
        &self,
        path: &Path,
        table: &Table,
        metadata: &[(String, String)],
    ) -> Result<(), StoreError> {
        let io = |source| StoreError::Io {
            path: path.to_path_buf(),
            source,
        };
        let format = |e: &dyn std::fmt::Display| StoreError::Format {
            path: path.to_path_buf(),
            message: e.to_string(),
        };
        let arrays: Vec<ArrayRef> = table.columns.iter().map(|(_, v)| v.to_arrow()).collect();
        let batch = RecordBatch::try_new(self.schema.clone(), arrays).map_err(|e| format(&e))?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_key_value_metadata(Some(
                metadata
                    .iter()
                    .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                    .collect(),
            ))
            .build();
        let tmp = temp_sibling(path, "").map_err(io)?;
        let result = (|| {
            let file = fs::File::create(&tmp).map_err(io)?;
            let mut writer = ArrowWriter::try_new(file, self.schema.clone(), Some(props))
                .map_err(|e| format(&e))?;
            writer.write(&batch).map_err(|e| format(&e))?;
            let file = writer.into_inner().map_err(|e| format(&e))?;
            file.sync_all().map_err(io)?;
            drop(file);
            fs::rename(&tmp, path).map_err(io)
        })();
        if result.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        result
    }

    /// Reads one part file back, checking that its columns and types are this layout's.
    pub fn read_part(&self, path: &Path) -> Result<(Table, Vec<(String, String)>), StoreError> {
        let format = |message: String| StoreError::Format {
            path: path.to_path_buf(),
            message,
        };
        let file = fs::File::open(path).map_err(|source| StoreError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        let builder =
            ParquetRecordBatchReaderBuilder::try_new(file).map_err(|e| format(e.to_string()))?;
        let metadata = builder
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .map(|kv| {
                kv.iter()
                    .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                    .collect()
            })
            .unwrap_or_default();
        let schema = builder.schema().clone();
        let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
        let expected: Vec<&str> = self.columns.iter().map(|(n, _)| n.as_str()).collect();
        if names != expected {
            return Err(format(format!(
                "its columns are not those of this version's result rows (first difference: {:?})",
                names
                    .iter()
                    .zip(&expected)
                    .find(|(a, b)| a != b)
                    .map(|(a, _)| *a)
                    .or_else(|| names.get(expected.len()).copied())
                    .unwrap_or("a missing column")
            )));
        }
        let reader = builder.build().map_err(|e| format(e.to_string()))?;
        let mut values: Vec<Values> = self.columns.iter().map(|(_, t)| Values::new(*t)).collect();
        for batch in reader {
            let batch = batch.map_err(|e| format(e.to_string()))?;
            for ((v, (name, t)), a) in values.iter_mut().zip(&self.columns).zip(batch.columns()) {
                let part = Values::from_arrow(*t, a.as_ref())
                    .ok_or_else(|| format(format!("column {name} is not of type {t:?}")))?;
                v.extend(part);
            }
        }
        let table = Table {
            columns: self
                .columns
                .iter()
                .map(|(n, _)| n.clone())
                .zip(values)
                .collect(),
        };
        Ok((table, metadata))
    }

    /// Every `part-*.parquet` of `dir`, in name order, as one table.
    pub fn read_dir(&self, dir: &Path) -> Result<Table, StoreError> {
        let mut table = Table {
            columns: self
                .columns
                .iter()
                .map(|(n, t)| (n.clone(), Values::new(*t)))
                .collect(),
        };
        for path in parts(dir)? {
            let (part, _) = self.read_part(&path)?;
            for ((_, a), (_, b)) in table.columns.iter_mut().zip(part.columns) {
                a.extend(b);
            }
        }
        Ok(table)
    }
}

/// The complete part files of `dir` (`part-*.parquet`), in name order.
pub fn parts(dir: &Path) -> Result<Vec<PathBuf>, StoreError> {
    let entries = fs::read_dir(dir).map_err(|source| StoreError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut out: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| {
            p.file_name()
                .and_then(|n| n.to_str())
                .is_some_and(|n| n.starts_with("part-") && n.ends_with(".parquet"))
        })
        .collect();
    out.sort();
    Ok(out)
}

/// The name and type of every column of a result row, read off a row whose every field is
/// filled (types from its JSON: integers are u64, other numbers f64).
fn row_columns() -> Vec<(String, ColType)> {
    super::row::full_row_template()
        .columns()
        .into_iter()
        .map(|(name, v)| {
            let t = match v {
                Value::Bool(_) => ColType::Bool,
                Value::String(_) => ColType::Str,
                Value::Number(n) if n.is_u64() => ColType::U64,
                Value::Number(_) => ColType::F64,
                other => unreachable!("a filled row has no {other:?} column"),
            };
            (name, t)
        })
        .collect()
}

/// Appends the cells of `row` to `values` (the row columns of a layout). A null in the row
/// (a diverged event) covers every column below its name (`rod_peak_tension_N` stands for
/// `rod_peak_tension_N_1` .. `_5`).
fn fill_row(
    columns: &[(String, ColType)],
    values: &mut [Values],
    row: &ResultRow,
) -> Result<(), String> {
    let mut i = 0;
    for (cell_name, value) in row.columns() {
        let Some((name, t)) = columns.get(i) else {
            return Err(format!(
                "the row has a column {cell_name} beyond the layout's"
            ));
        };
        if *name == cell_name {
            push_json(&mut values[i], *t, value).map_err(|m| format!("column {name}: {m}"))?;
            i += 1;
            continue;
        }
        let below = format!("{cell_name}_");
        let covered = columns[i..]
            .iter()
            .take_while(|(n, _)| n.starts_with(&below))
            .count();
        if covered == 0 || !value.is_null() {
            return Err(format!(
                "the row has {cell_name} where column {name} is expected"
            ));
        }
        for v in &mut values[i..i + covered] {
            v.push_null();
        }
        i += covered;
    }
    match columns.get(i) {
        None => Ok(()),
        Some((name, _)) => Err(format!("the row ends before column {name}")),
    }
}

fn push_json(v: &mut Values, t: ColType, x: Value) -> Result<(), String> {
    let cell = match (t, x) {
        (_, Value::Null) => {
            v.push_null();
            return Ok(());
        }
        (ColType::F64, Value::Number(n)) => Cell::F64(n.as_f64()),
        (ColType::U64, Value::Number(n)) => {
            Cell::U64(Some(n.as_u64().ok_or("not a whole number")?))
        }
        (ColType::Bool, Value::Bool(b)) => Cell::Bool(Some(b)),
        (ColType::Str, Value::String(s)) => Cell::Str(Some(s)),
        (t, x) => return Err(format!("{x} is not of type {t:?}")),
    };
    v.push(cell)
}
