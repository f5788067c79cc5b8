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
use crate::files::{Durability, temp_sibling};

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
    /// [`null_spans`] of the row columns.
    spans: Vec<usize>,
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
        let spans = null_spans(&columns[keys.len()..]);
        Self {
            columns,
            keys: keys.len(),
            schema,
            spans,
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
            fill_row(
                &self.columns[self.keys..],
                &self.spans,
                &mut values[self.keys..],
                row,
            )?;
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
        self.write_part_with(path, table, metadata, Durability::Synced)
    }

    /// [`Layout::write_part`] with a choice of [`Durability`].
    pub fn write_part_with(
        &self,
        path: &Path,
        table: &Table,
        metadata: &[(String, String)],
        durability: Durability,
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
            if durability == Durability::Synced {
                file.sync_all().map_err(io)?;
            }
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

/// Appends the cells of `row` to `values` (the row columns of a layout), by serializing the
/// row straight into them: the same serde fields, in the same order, as its JSON and its
/// [`ResultRow::columns`], without building either.
fn fill_row(
    columns: &[(String, ColType)],
    spans: &[usize],
    values: &mut [Values],
    row: &ResultRow,
) -> Result<(), String> {
    let mut sink = sink::Sink {
        columns,
        values,
        spans,
        at: 0,
    };
    serde::Serialize::serialize(row, &mut sink).map_err(|e| e.0)?;
    if sink.at != columns.len() {
        return Err(format!("the row ends before column {}", columns[sink.at].0));
    }
    Ok(())
}

/// For each column, how many columns a null starting there covers: a null array
/// (`rod_peak_tension_N` of a diverged event) stands for its numbered columns `_1` .. `_n`.
fn null_spans(columns: &[(String, ColType)]) -> Vec<usize> {
    columns
        .iter()
        .enumerate()
        .map(|(i, (name, _))| match name.strip_suffix("_1") {
            Some(base) => {
                1 + columns[i + 1..]
                    .iter()
                    .enumerate()
                    .take_while(|(j, (n, _))| *n == format!("{base}_{}", j + 2))
                    .count()
            }
            None => 1,
        })
        .collect()
}

/// A serde serializer that writes the leaves of a row into typed columns, in field order.
mod sink {
    use serde::ser::{self, Serialize};

    use super::{Cell, ColType, Values};

    #[derive(Debug)]
    pub struct Error(pub String);

    impl std::fmt::Display for Error {
        fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str(&self.0)
        }
    }

    impl std::error::Error for Error {}

    impl ser::Error for Error {
        fn custom<T: std::fmt::Display>(msg: T) -> Self {
            Error(msg.to_string())
        }
    }

    pub struct Sink<'a> {
        pub columns: &'a [(String, ColType)],
        pub values: &'a mut [Values],
        pub spans: &'a [usize],
        pub at: usize,
    }

    impl Sink<'_> {
        fn leaf(&mut self, cell: Cell) -> Result<(), Error> {
            let Some((name, _)) = self.columns.get(self.at) else {
                return Err(Error(format!(
                    "the row has more leaves than the layout's {} columns",
                    self.columns.len()
                )));
            };
            self.values[self.at]
                .push(cell)
                .map_err(|m| Error(format!("column {name}: {m}")))?;
            self.at += 1;
            Ok(())
        }

        /// A non-finite number is null, as in the row's JSON.
        fn float(&mut self, x: f64) -> Result<(), Error> {
            self.leaf(Cell::F64(x.is_finite().then_some(x)))
        }

        fn whole(&mut self, x: u64) -> Result<(), Error> {
            self.leaf(Cell::U64(Some(x)))
        }

        fn unsupported(&self, what: &str) -> Error {
            Error(format!("a result row has no {what} (column {})", self.at))
        }
    }

    impl ser::Serializer for &mut Sink<'_> {
        type Ok = ();
        type Error = Error;
        type SerializeSeq = Self;
        type SerializeTuple = Self;
        type SerializeTupleStruct = Self;
        type SerializeTupleVariant = ser::Impossible<(), Error>;
        type SerializeMap = Self;
        type SerializeStruct = Self;
        type SerializeStructVariant = ser::Impossible<(), Error>;

        fn serialize_bool(self, v: bool) -> Result<(), Error> {
            self.leaf(Cell::Bool(Some(v)))
        }
        fn serialize_i8(self, v: i8) -> Result<(), Error> {
            self.serialize_i64(v.into())
        }
        fn serialize_i16(self, v: i16) -> Result<(), Error> {
            self.serialize_i64(v.into())
        }
        fn serialize_i32(self, v: i32) -> Result<(), Error> {
            self.serialize_i64(v.into())
        }
        fn serialize_i64(self, v: i64) -> Result<(), Error> {
            let u = u64::try_from(v).map_err(|_| self.unsupported("negative whole number"))?;
            self.whole(u)
        }
        fn serialize_u8(self, v: u8) -> Result<(), Error> {
            self.whole(v.into())
        }
        fn serialize_u16(self, v: u16) -> Result<(), Error> {
            self.whole(v.into())
        }
        fn serialize_u32(self, v: u32) -> Result<(), Error> {
            self.whole(v.into())
        }
        fn serialize_u64(self, v: u64) -> Result<(), Error> {
            self.whole(v)
        }
        fn serialize_f32(self, v: f32) -> Result<(), Error> {
            self.float(v.into())
        }
        fn serialize_f64(self, v: f64) -> Result<(), Error> {
            self.float(v)
        }
        fn serialize_char(self, v: char) -> Result<(), Error> {
            self.leaf(Cell::Str(Some(v.to_string())))
        }
        fn serialize_str(self, v: &str) -> Result<(), Error> {
            self.leaf(Cell::Str(Some(v.to_string())))
        }
        fn serialize_bytes(self, _: &[u8]) -> Result<(), Error> {
            Err(self.unsupported("bytes"))
        }
        fn serialize_none(self) -> Result<(), Error> {
            let span = self.spans.get(self.at).copied().unwrap_or(1);
            let end = (self.at + span).min(self.values.len());
            for v in &mut self.values[self.at..end] {
                v.push_null();
            }
            self.at = end;
            Ok(())
        }
        fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<(), Error> {
            v.serialize(self)
        }
        fn serialize_unit(self) -> Result<(), Error> {
            Err(self.unsupported("unit"))
        }
        fn serialize_unit_struct(self, _: &'static str) -> Result<(), Error> {
            Err(self.unsupported("unit struct"))
        }
        fn serialize_unit_variant(
            self,
            _: &'static str,
            _: u32,
            variant: &'static str,
        ) -> Result<(), Error> {
            self.serialize_str(variant)
        }
        fn serialize_newtype_struct<T: ?Sized + Serialize>(
            self,
            _: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            v.serialize(self)
        }
        fn serialize_newtype_variant<T: ?Sized + Serialize>(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: &T,
        ) -> Result<(), Error> {
            Err(self.unsupported("enum with data"))
        }
        fn serialize_seq(self, _: Option<usize>) -> Result<Self, Error> {
            Ok(self)
        }
        fn serialize_tuple(self, _: usize) -> Result<Self, Error> {
            Ok(self)
        }
        fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
            Ok(self)
        }
        fn serialize_tuple_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeTupleVariant, Error> {
            Err(self.unsupported("enum with data"))
        }
        fn serialize_map(self, _: Option<usize>) -> Result<Self, Error> {
            Ok(self)
        }
        fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, Error> {
            Ok(self)
        }
        fn serialize_struct_variant(
            self,
            _: &'static str,
            _: u32,
            _: &'static str,
            _: usize,
        ) -> Result<Self::SerializeStructVariant, Error> {
            Err(self.unsupported("enum with data"))
        }
    }

    impl ser::SerializeSeq for &mut Sink<'_> {
        type Ok = ();
        type Error = Error;
        fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
            v.serialize(&mut **self)
        }
        fn end(self) -> Result<(), Error> {
            Ok(())
        }
    }

    impl ser::SerializeTuple for &mut Sink<'_> {
        type Ok = ();
        type Error = Error;
        fn serialize_element<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
            v.serialize(&mut **self)
        }
        fn end(self) -> Result<(), Error> {
            Ok(())
        }
    }

    impl ser::SerializeTupleStruct for &mut Sink<'_> {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
            v.serialize(&mut **self)
        }
        fn end(self) -> Result<(), Error> {
            Ok(())
        }
    }

    impl ser::SerializeMap for &mut Sink<'_> {
        type Ok = ();
        type Error = Error;
        /// Keys are the column names, which the layout already knows.
        fn serialize_key<T: ?Sized + Serialize>(&mut self, _: &T) -> Result<(), Error> {
            Ok(())
        }
        fn serialize_value<T: ?Sized + Serialize>(&mut self, v: &T) -> Result<(), Error> {
            v.serialize(&mut **self)
        }
        fn end(self) -> Result<(), Error> {
            Ok(())
        }
    }

    impl ser::SerializeStruct for &mut Sink<'_> {
        type Ok = ();
        type Error = Error;
        fn serialize_field<T: ?Sized + Serialize>(
            &mut self,
            _: &'static str,
            v: &T,
        ) -> Result<(), Error> {
            v.serialize(&mut **self)
        }
        fn end(self) -> Result<(), Error> {
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::{Backend, CpuBackend, NoProgress, Precision};
    use crate::model::{Design, Model};
    use crate::run::row::Source;

    fn dir(name: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("silentblock-store-{}-{name}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    /// Rows of real evaluations, a diverged one among them.
    fn rows() -> Vec<(Vec<Cell>, ResultRow)> {
        let model = Model::paper();
        let space = &model.params.design;
        let mut designs = crate::search::sample::uniform_log(space, 5, 2);
        // A candidate whose event diverges: absurdly stiff, so RK4 at dt blows up.
        designs.push(Design::unchecked([1e13; 5]));
        let mut cpu = CpuBackend::new(Precision::F64);
        let evals = cpu.evaluate(&model, &designs, &NoProgress).unwrap();
        assert!(
            evals.iter().any(|e| e.dynamic.outputs().is_none()),
            "one diverges"
        );
        let source = Source::of(&cpu);
        evals
            .iter()
            .enumerate()
            .map(|(i, e)| {
                let keys = vec![
                    Cell::U64(Some(i as u64 % 2)),
                    Cell::Str(Some(format!("k{i}"))),
                ];
                (keys, ResultRow::new(i as u64, e, space, &source))
            })
            .collect()
    }

    #[test]
    fn a_part_reads_back_with_every_column_type_and_value() {
        let layout = Layout::new(&[("event", ColType::U64), ("tag", ColType::Str)]);
        let rows = rows();
        let table = layout.table(&rows).unwrap();
        let d = dir("roundtrip");
        let path = d.join("part-000000.parquet");
        let meta = vec![("silentblock.manifest".to_string(), "{}".to_string())];
        layout.write_part(&path, &table, &meta).unwrap();
        let (back, kv) = layout.read_part(&path).unwrap();
        assert!(back.identical(&table));
        assert!(kv.contains(&meta[0]));
        // Every column of the row is there, with its JSON value.
        for (i, (_, row)) in rows.iter().enumerate() {
            for (name, v) in row.columns() {
                let column = back.column(&name);
                match (column, &v) {
                    (Some(Values::F64(c)), Value::Number(n)) => {
                        assert_eq!(c[i], n.as_f64(), "{name}")
                    }
                    (Some(Values::U64(c)), Value::Number(n)) => {
                        assert_eq!(c[i], n.as_u64(), "{name}")
                    }
                    (Some(Values::Bool(c)), Value::Bool(b)) => assert_eq!(c[i], Some(*b), "{name}"),
                    (Some(Values::Str(c)), Value::String(s)) => {
                        assert_eq!(c[i].as_deref(), Some(s.as_str()))
                    }
                    (Some(c), Value::Null) => assert!(c.is_null(i), "{name}"),
                    // A null array stands for its numbered columns.
                    (None, Value::Null) => {
                        let below: Vec<_> = back
                            .columns
                            .iter()
                            .filter(|(n, _)| n.starts_with(&format!("{name}_")))
                            .collect();
                        assert_eq!(below.len(), 5, "{name}");
                        assert!(below.iter().all(|(_, c)| c.is_null(i)), "{name}");
                    }
                    (c, v) => panic!("{name}: {c:?} against {v}"),
                }
            }
        }
        let types: Vec<ColType> = layout.columns.iter().map(|(_, t)| *t).collect();
        let names: Vec<&str> = layout.columns.iter().map(|(n, _)| n.as_str()).collect();
        let at = |n: &str| types[names.iter().position(|x| *x == n).unwrap()];
        assert_eq!(at("index"), ColType::U64);
        assert_eq!(at("diverged_at_step"), ColType::U64);
        assert_eq!(at("r4"), ColType::F64);
        assert_eq!(at("criteria_r2_in_range"), ColType::Bool);
        assert_eq!(at("status"), ColType::Str);
        assert_eq!(at("precision"), ColType::Str);
        // Nothing but the part is left in the directory.
        assert_eq!(parts(&d).unwrap(), vec![path.clone()]);
        assert_eq!(fs::read_dir(&d).unwrap().count(), 1);
        // A file of other columns is refused by name.
        let other = Layout::new(&[("generation", ColType::U64)]);
        let e = other.read_part(&path).unwrap_err().to_string();
        assert!(
            e.contains("part-000000.parquet") && e.contains("columns"),
            "{e}"
        );
    }

    #[test]
    fn csv_quotes_what_needs_it() {
        let layout = Layout::new(&[("event", ColType::U64), ("tag", ColType::Str)]);
        let table = layout.table(&rows()).unwrap();
        let csv = table.to_csv();
        assert_eq!(csv.lines().count(), 7);
        // The backend column reads "cpu (rayon, f64)": a comma inside, so quoted.
        assert!(csv.contains("\"cpu (rayon, f64)\""));
        let header = csv.lines().next().unwrap();
        assert!(header.starts_with("event,tag,index,design_kN_per_mm_1"));
    }

    #[test]
    fn writing_a_part_of_65536_rows() {
        // Timing is printed, not asserted (benchmarks measure; tests check).
        let layout = Layout::new(&[("event", ColType::U64), ("tag", ColType::Str)]);
        let base = rows();
        let many: Vec<_> = (0..65_536).map(|i| base[i % base.len()].clone()).collect();
        let d = dir("big");
        let t = std::time::Instant::now();
        let table = layout.table(&many).unwrap();
        let built = t.elapsed().as_secs_f64();
        layout
            .write_part(&d.join("part-000000.parquet"), &table, &[])
            .unwrap();
        let total = t.elapsed().as_secs_f64();
        eprintln!("65,536 rows: built in {built:.3} s, built and written in {total:.3} s");
        let (back, _) = layout.read_part(&d.join("part-000000.parquet")).unwrap();
        assert_eq!(back.rows(), 65_536);
        let _ = fs::remove_dir_all(&d);
    }
}
