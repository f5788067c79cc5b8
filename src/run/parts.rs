//! The part files of a results directory as a run checks them before trusting them: each
//! part's number from its name, and its footer (row count, embedded key-value metadata, the
//! range of its key columns from the column statistics), read without reading its rows.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::Path;

use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::statistics::Statistics;

/// `part-000012.parquet` -> 12.
pub fn number_of(path: &Path) -> Option<usize> {
    let name = path.file_name()?.to_str()?;
    let digits = name.strip_prefix("part-")?.strip_suffix(".parquet")?;
    if digits.len() < 6 || !digits.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    digits.parse().ok()
}

/// `part-{n:06}.parquet`.
pub fn name_of(n: usize) -> String {
    format!("part-{n:06}.parquet")
}

/// Every file of `dir` named like a part (`part-*.parquet`), sorted.
pub use super::store::parts as candidates;

/// What a part's footer says.
#[derive(Clone, Debug, Default)]
pub struct Footer {
    pub rows: u64,
    pub metadata: BTreeMap<String, String>,
    /// [min, max] of each unsigned whole-number column asked for, over every row group.
    pub ranges: BTreeMap<String, [u64; 2]>,
}

/// Reads the footer of the part at `path`, with the ranges of `columns` (whole-number
/// columns); an error says why the file is not a readable part.
pub fn footer(path: &Path, columns: &[&str]) -> Result<Footer, String> {
    let file = File::open(path).map_err(|e| e.to_string())?;
    if file.metadata().map_err(|e| e.to_string())?.len() == 0 {
        return Err("empty file".into());
    }
    let reader = SerializedFileReader::new(file).map_err(|e| format!("unreadable: {e}"))?;
    let meta = reader.metadata();
    let file_meta = meta.file_metadata();
    let rows = u64::try_from(file_meta.num_rows()).map_err(|_| "a negative row count")?;
    let metadata = file_meta
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|k| (k.key.clone(), k.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default();
    let mut ranges = BTreeMap::new();
    for &name in columns {
        let mut range: Option<[u64; 2]> = None;
        for rg in meta.row_groups() {
            if rg.num_rows() == 0 {
                continue;
            }
            let chunk = rg
                .columns()
                .iter()
                .find(|c| c.column_path().string() == name)
                .ok_or(format!("no column {name}"))?;
            let (lo, hi) = match chunk.statistics() {
                Some(Statistics::Int64(s)) => match (s.min_opt(), s.max_opt()) {
                    (Some(&lo), Some(&hi)) => (lo as u64, hi as u64),
                    _ => return Err(format!("column {name} has no statistics")),
                },
                _ => return Err(format!("column {name} has no whole-number statistics")),
            };
            range = Some(match range {
                None => [lo, hi],
                Some([a, b]) => [a.min(lo), b.max(hi)],
            });
        }
        if let Some(r) = range {
            ranges.insert(name.to_string(), r);
        }
    }
    Ok(Footer {
        rows,
        metadata,
        ranges,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn part_numbers_from_names() {
        assert_eq!(number_of(Path::new("d/part-000012.parquet")), Some(12));
        assert_eq!(number_of(Path::new("part-1234567.parquet")), Some(1234567));
        assert_eq!(number_of(Path::new("part-12.parquet")), None);
        assert_eq!(number_of(Path::new("part-00001x.parquet")), None);
        assert_eq!(number_of(Path::new("part-000001.parquet.tmp")), None);
        assert_eq!(name_of(7), "part-000007.parquet");
        assert_eq!(number_of(Path::new(&name_of(99))), Some(99));
    }

    #[test]
    fn footers_of_damaged_files_are_errors() {
        let d = std::env::temp_dir().join(format!("silentblock-footer-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        let empty = d.join(name_of(0));
        std::fs::write(&empty, b"").unwrap();
        assert_eq!(footer(&empty, &[]).unwrap_err(), "empty file");
        let garbage = d.join(name_of(1));
        std::fs::write(&garbage, b"not a parquet file at all").unwrap();
        assert!(footer(&garbage, &[]).unwrap_err().starts_with("unreadable"));
        std::fs::remove_dir_all(&d).unwrap();
    }
}
