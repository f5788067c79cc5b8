//! A table as CSV: the `--csv` copy of a results directory.

use super::table::{Cell, Table};

impl Table {
    /// The table as CSV: a header of column names, one line per row; nulls are empty, floats
    /// are written as Rust's shortest round-trip form (`{:?}`), and a string with a comma,
    /// a quote or a newline is quoted.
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

#[cfg(test)]
mod tests {
    use super::super::testing::rows;
    use super::super::{ColType, Layout};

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
}
