//! Tables as Parquet part files: written to a temporary name (a dot file, which no
//! `*.parquet` glob matches), flushed and renamed into place; read back checked against a
//! layout; and a part's footer (row count, key-value metadata) read alone.

use std::collections::BTreeMap;
use std::fs;
use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::{BooleanBuilder, Float64Builder, StringBuilder, UInt64Builder};
use arrow_array::{
    Array, ArrayRef, BooleanArray, Float64Array, RecordBatch, StringArray, UInt64Array,
};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::Compression;
use parquet::file::metadata::{FileMetaData, KeyValue, RowGroupMetaData};
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::statistics::Statistics;

use super::checksum::{self, Damage, Hashing};
use super::schema::{ColType, FACTOR_PREFIX, Layout, RELATIVE_PREFIX};
use super::table::{MissingColumn, Table, Values};
use super::{StoreError, parts};
use crate::files::{Durability, temp_sibling};

/// What a part's footer says, read without decoding its rows.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Footer {
    /// Rows in the part.
    pub rows: u64,
    /// The file's key-value metadata (the run's own keys and Arrow's `ARROW:schema`); a key
    /// without a value has an empty one.
    pub metadata: BTreeMap<String, String>,
    /// [min, max] of each unsigned whole-number column asked for, over every row group.
    pub ranges: BTreeMap<String, [u64; 2]>,
}

/// The footer of the part file `path`, once the part is proven whole ([`checksum`]), with
/// the ranges of `columns` (whole-number columns) from the column statistics.
pub fn read_footer(path: &Path, columns: &[&str]) -> Result<Footer, StoreError> {
    let (footer, whole) = examine(path, columns)?;
    whole.map(|()| footer)
}

/// The footer of part `path` as [`read_footer`] reads it, beside whether the part is whole:
/// for a check that says whose a part is (a copy of another run's) before it says that the
/// part's bytes are not the ones committed here. Err: the footer does not read (the
/// checksum's verdict first where it has one), or an I/O error.
pub fn examine(
    path: &Path,
    columns: &[&str],
) -> Result<(Footer, Result<(), StoreError>), StoreError> {
    let bytes = checksum::read(path)?;
    let whole = checksum::verify(path, &bytes);
    if let Err(e) = &whole
        && !e.is_input()
    {
        return Err(whole.unwrap_err());
    }
    match footer_of(path, bytes::Bytes::from(bytes), columns) {
        Ok(footer) => Ok((footer, whole)),
        Err(e) => Err(whole.err().unwrap_or(e)),
    }
}

fn footer_of(path: &Path, bytes: bytes::Bytes, columns: &[&str]) -> Result<Footer, StoreError> {
    let damaged = |message: String| StoreError::Damaged {
        path: path.to_path_buf(),
        why: if bytes.is_empty() {
            Damage::Empty
        } else {
            Damage::Unreadable(message)
        },
    };
    let reader = SerializedFileReader::new(bytes.clone()).map_err(|e| damaged(e.to_string()))?;
    let meta = reader.metadata();
    let file_meta = meta.file_metadata();
    let rows = u64::try_from(file_meta.num_rows())
        .map_err(|_| damaged(format!("a row count of {}", file_meta.num_rows())))?;
    let mut ranges = BTreeMap::new();
    for &name in columns {
        if let Some(r) = range_of(path, meta.row_groups(), name)? {
            ranges.insert(name.to_string(), r);
        }
    }
    Ok(Footer {
        rows,
        metadata: key_values(file_meta).into_iter().collect(),
        ranges,
    })
}

/// [min, max] of whole-number column `name` over the row groups that hold rows.
fn range_of(
    path: &Path,
    groups: &[RowGroupMetaData],
    name: &str,
) -> Result<Option<[u64; 2]>, StoreError> {
    let foreign = |message: String| StoreError::Foreign {
        path: path.to_path_buf(),
        message,
    };
    let mut range: Option<[u64; 2]> = None;
    for rg in groups.iter().filter(|rg| rg.num_rows() > 0) {
        let chunk = rg
            .columns()
            .iter()
            .find(|c| c.column_path().string() == name)
            .ok_or_else(|| foreign(MissingColumn(name.to_string()).to_string()))?;
        let Some(Statistics::Int64(s)) = chunk.statistics() else {
            return Err(foreign(format!(
                "column {name} has no whole-number statistics"
            )));
        };
        let (Some(&lo), Some(&hi)) = (s.min_opt(), s.max_opt()) else {
            return Err(foreign(format!("column {name} has no statistics")));
        };
        let (lo, hi) = (lo as u64, hi as u64);
        range = Some(range.map_or([lo, hi], |[a, b]| [a.min(lo), b.max(hi)]));
    }
    Ok(range)
}

/// The reader of part `path`, its bytes proven whole first.
fn open(path: &Path) -> Result<ParquetRecordBatchReaderBuilder<bytes::Bytes>, StoreError> {
    let bytes = checksum::read_verified(path)?;
    ParquetRecordBatchReaderBuilder::try_new(bytes).map_err(|e| StoreError::Damaged {
        path: path.to_path_buf(),
        why: Damage::Unreadable(e.to_string()),
    })
}

fn key_values(meta: &FileMetaData) -> Vec<(String, String)> {
    meta.key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default()
}

impl Values {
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

impl Layout {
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
        let batch = RecordBatch::try_new(self.schema().clone(), arrays).map_err(|e| format(&e))?;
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
            let file = Hashing::new(fs::File::create(&tmp).map_err(io)?);
            let mut writer = ArrowWriter::try_new(file, self.schema().clone(), Some(props))
                .map_err(|e| format(&e))?;
            writer.write(&batch).map_err(|e| format(&e))?;
            let (file, sum) = writer.into_inner().map_err(|e| format(&e))?.finish();
            if durability == Durability::Synced {
                file.sync_all().map_err(io)?;
            }
            drop(file);
            // The checksum is in place before the part is: a part present has its own.
            checksum::record(path, sum, durability)?;
            fs::rename(&tmp, path).map_err(io)
        })();
        if result.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        result
    }

    /// Reads one part file back, proven whole, checking that its columns and types are this
    /// layout's.
    pub fn read_part(&self, path: &Path) -> Result<(Table, Vec<(String, String)>), StoreError> {
        let format = |message: String| StoreError::Foreign {
            path: path.to_path_buf(),
            message,
        };
        let damaged = |e: &dyn std::fmt::Display| StoreError::Damaged {
            path: path.to_path_buf(),
            why: Damage::Unreadable(e.to_string()),
        };
        let builder = open(path)?;
        let metadata = key_values(builder.metadata().file_metadata());
        let schema = builder.schema().clone();
        let names: Vec<&str> = schema.fields().iter().map(|f| f.name().as_str()).collect();
        let expected: Vec<&str> = self.names().collect();
        if names != expected {
            // The parts of a study with the other kind of bushings (MODEL.md 1.3), or with
            // brake_band where this layout has none or the other way round (MODEL.md 5.1).
            if let Some(other) = self
                .variants()
                .find(|l| names.iter().copied().eq(l.names()))
            {
                return other.read_part(path);
            }
            // The parts of a study with design factors (MODEL.md 2.1) or of a sweep with a
            // reference design: their columns end the row's, the relative values' last.
            let tail = |names: &[&str], prefix: &str| -> Vec<String> {
                let mut t: Vec<String> = names
                    .iter()
                    .rev()
                    .map_while(|n| n.strip_prefix(prefix))
                    .map(str::to_string)
                    .collect();
                t.reverse();
                t
            };
            let relative = tail(&names, RELATIVE_PREFIX);
            let factors = tail(&names[..names.len() - relative.len()], FACTOR_PREFIX);
            if (!factors.is_empty() || !relative.is_empty())
                && (self.factors() != factors.as_slice() || self.relative() != relative.as_slice())
            {
                return self
                    .with_factors(&factors)
                    .with_relative(&relative)
                    .read_part(path);
            }
        }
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
        let reader = builder.build().map_err(|e| damaged(&e))?;
        let mut values: Vec<Values> = self.columns.iter().map(|c| Values::new(c.ty)).collect();
        for batch in reader {
            let batch = batch.map_err(|e| damaged(&e))?;
            for ((v, c), a) in values.iter_mut().zip(&self.columns).zip(batch.columns()) {
                let part = Values::from_arrow(c.ty, a.as_ref()).ok_or_else(|| {
                    format(format!("column {} is not of type {:?}", c.name, c.ty))
                })?;
                v.extend(part);
            }
        }
        let table = Table {
            columns: self.names().map(str::to_string).zip(values).collect(),
        };
        Ok((table, metadata))
    }

    /// Every `part-*.parquet` of `dir`, in name order, as one table.
    /// The parts may have the bushings' or brake_band's columns or not
    /// ([`Layout::with_bushings`], [`Layout::with_brake`]), all alike.
    pub fn read_dir(&self, dir: &Path) -> Result<Table, StoreError> {
        let mut table: Option<Table> = None;
        for path in parts(dir)? {
            let (part, _) = self.read_part(&path)?;
            match &mut table {
                None => table = Some(part),
                Some(t) => {
                    if !t
                        .columns
                        .iter()
                        .map(|c| &c.0)
                        .eq(part.columns.iter().map(|c| &c.0))
                    {
                        return Err(StoreError::Foreign {
                            path,
                            message: "its columns are not those of the directory's first part"
                                .into(),
                        });
                    }
                    for ((_, a), (_, b)) in t.columns.iter_mut().zip(part.columns) {
                        a.extend(b);
                    }
                }
            }
        }
        Ok(table.unwrap_or_else(|| Table {
            columns: self
                .columns
                .iter()
                .map(|c| (c.name.clone(), Values::new(c.ty)))
                .collect(),
        }))
    }
}

#[cfg(test)]
mod tests {
    use serde_json::Value;

    use super::super::testing::{dir, rows};
    use super::super::{Cell, parts};
    use super::*;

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
        let at = |n: &str| layout.columns.iter().find(|c| c.name == n).unwrap().ty;
        assert_eq!(at("index"), ColType::U64);
        assert_eq!(at("diverged_at_step"), ColType::U64);
        assert_eq!(at("r4"), ColType::F64);
        assert_eq!(at("criteria_r2_in_range"), ColType::Bool);
        assert_eq!(at("status"), ColType::Str);
        assert_eq!(at("precision"), ColType::Str);
        // The footer alone says as much, and the ranges of its whole-number columns.
        let footer = read_footer(&path, &["event", "index"]).unwrap();
        assert_eq!(footer.rows, rows.len() as u64);
        assert_eq!(footer.metadata, kv.iter().cloned().collect());
        assert_eq!(footer.ranges["event"], [0, 1]);
        assert_eq!(footer.ranges["index"], [0, rows.len() as u64 - 1]);
        let e = read_footer(&path, &["generation"]).unwrap_err();
        assert!(matches!(e, StoreError::Foreign { .. }), "{e}");
        assert!(e.to_string().contains("no column generation"), "{e}");
        // Nothing but the part and its checksum is left in the directory.
        assert_eq!(parts(&d).unwrap(), vec![path.clone()]);
        assert_eq!(fs::read_dir(&d).unwrap().count(), 2);
        assert_eq!(fs::read_dir(d.join(checksum::DIR)).unwrap().count(), 1);
        // A file of other columns is refused by name.
        let other = Layout::new(&[("generation", ColType::U64)]);
        let e = other.read_part(&path).unwrap_err().to_string();
        assert!(
            e.contains("part-000000.parquet") && e.contains("columns"),
            "{e}"
        );
        let _ = fs::remove_dir_all(&d);
    }

    /// The reader hands a part back in batches of 1024 rows: a bigger part comes back whole.
    #[test]
    fn a_part_of_many_batches_reads_back_whole() {
        let layout = Layout::new(&[("event", ColType::U64), ("tag", ColType::Str)]);
        let base = rows();
        let many: Vec<_> = (0..3000)
            .map(|i| {
                let (_, row) = base[i % base.len()].clone();
                (vec![Cell::U64(Some(i as u64)), Cell::Str(None)], row)
            })
            .collect();
        let table = layout.table(&many).unwrap();
        let d = dir("big");
        let path = d.join("part-000000.parquet");
        layout
            .write_part_with(&path, &table, &[], Durability::Renamed)
            .unwrap();
        let back = layout.read_dir(&d).unwrap();
        assert_eq!(back.rows(), 3000);
        assert!(back.identical(&table));
        assert_eq!(read_footer(&path, &[]).unwrap().rows, 3000);
        let _ = fs::remove_dir_all(&d);
    }

    /// Every single-bit flip of a part, and of its checksum, is refused as damage (the check,
    /// in memory, for every bit; every reader, on the file, for 200 of them); none is read
    /// back as rows.
    #[test]
    fn every_bit_flip_of_a_part_is_refused() {
        let layout = Layout::new(&[("event", ColType::U64), ("tag", ColType::Str)]);
        let rows = rows();
        let table = layout.table(&rows[..2]).unwrap();
        let d = dir("flips");
        let path = d.join("part-000000.parquet");
        layout.write_part(&path, &table, &[]).unwrap();
        let whole = fs::read(&path).unwrap();
        let side = checksum::sidecar(&path);
        let sum = fs::read(&side).unwrap();
        let flip = |bytes: &[u8], bit: usize| {
            let mut flipped = bytes.to_vec();
            flipped[bit / 8] ^= 1 << (bit % 8);
            flipped
        };
        for bit in 0..whole.len() * 8 {
            let e = checksum::verify(&path, &flip(&whole, bit)).unwrap_err();
            assert!(matches!(e, StoreError::Damaged { .. }), "bit {bit}: {e}");
        }
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut refused = 0;
        for n in 0..200 + sum.len() * 8 {
            // 200 bits of the part drawn at random, then every bit of its checksum.
            let (file, bytes, bit) = if n < 200 {
                x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
                (&path, &whole, (x >> 11) as usize % (whole.len() * 8))
            } else {
                (&side, &sum, n - 200)
            };
            fs::write(file, flip(bytes, bit)).unwrap();
            for e in [
                layout.read_part(&path).map(|_| ()).unwrap_err(),
                read_footer(&path, &["event"]).map(|_| ()).unwrap_err(),
            ] {
                assert!(matches!(e, StoreError::Damaged { .. }), "bit {bit}: {e}");
                assert!(e.is_input(), "{e}");
            }
            refused += 1;
            fs::write(file, bytes).unwrap();
        }
        assert_eq!(refused, 200 + sum.len() * 8);
        assert!(layout.read_part(&path).unwrap().0.identical(&table));
        // Empty, cut short, garbage, or without its checksum: damaged, said so.
        let says = |bytes: &[u8], words: &str| {
            fs::write(&path, bytes).unwrap();
            let e = layout.read_part(&path).unwrap_err();
            assert!(matches!(e, StoreError::Damaged { .. }), "{e}");
            assert!(e.to_string().contains(words), "{words:?} not in {e}");
        };
        says(b"", "empty file");
        says(&whole[..whole.len() / 2], "damaged: xxh64");
        says(b"not a parquet file at all", "were committed");
        fs::remove_file(&side).unwrap();
        says(&whole, "no checksum recorded");
        let _ = fs::remove_dir_all(&d);
    }
}
