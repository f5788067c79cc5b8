//! The part files of a results directory as a run checks them before trusting them: each
//! part's number from its name, and its footer (row count, embedded key-value metadata, the
//! range of its key columns from the column statistics), read without decoding its rows once
//! the part is proven whole (see [`crate::run::store::checksum`]).

use std::path::Path;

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
}
