//! Result rows into a table: each row walked straight into the typed columns, a `None` of
//! the row becoming nulls over the columns the schema marks for it.

use super::leaves::{self, Error, Leaves};
use super::schema::{Column, Layout};
use super::table::{Cell, Table, Values};
use crate::run::row::ResultRow;

impl Layout {
    /// The rows (key cells, result row) as one table.
    pub fn table(&self, rows: &[(Vec<Cell>, ResultRow)]) -> Result<Table, String> {
        let keys = self.keys().len();
        let mut values: Vec<Values> = self.columns.iter().map(|c| Values::new(c.ty)).collect();
        for (cells, row) in rows {
            if cells.len() != keys {
                return Err(format!("{} key cells, expected {keys}", cells.len()));
            }
            for (v, c) in values.iter_mut().zip(cells.iter().cloned()) {
                v.push(c)?;
            }
            // The factors' and the relative values' columns end the layout, each group only
            // where the row has it.
            let row_end = self.columns.len() - self.factors().len() - self.relative().len();
            let bare;
            let plain = if row.factors.is_none() && row.relative.is_none() {
                row
            } else {
                bare = ResultRow {
                    factors: None,
                    relative: None,
                    ..row.clone()
                };
                &bare
            };
            fill_row(self.row(), &mut values[keys..row_end], plain)?;
            let mut at = row_end;
            for (what, names, got) in [
                ("factors", self.factors(), &row.factors),
                ("relative values", self.relative(), &row.relative),
            ] {
                let got = match got {
                    Some(n) if !names.is_empty() => &n.0,
                    None if names.is_empty() => continue,
                    _ => return Err(format!("the row's {what} are not the layout's")),
                };
                if got.len() != names.len() || got.iter().zip(names).any(|((n, _), m)| n != m) {
                    return Err(format!("the row's {what} are not the layout's"));
                }
                for (v, (_, x)) in values[at..].iter_mut().zip(got) {
                    v.push(Cell::F64(x.is_finite().then_some(*x)))?;
                }
                at += names.len();
            }
        }
        Ok(Table {
            columns: self.names().map(str::to_string).zip(values).collect(),
        })
    }
}

/// Appends the cells of `row` to `values`, the columns `columns` of a layout.
fn fill_row(columns: &[Column], values: &mut [Values], row: &ResultRow) -> Result<(), String> {
    let mut sink = Sink {
        columns,
        values,
        at: 0,
    };
    leaves::walk(row, &mut sink).map_err(|e| e.0)?;
    if sink.at != columns.len() {
        return Err(format!(
            "the row ends before column {}",
            columns[sink.at].name
        ));
    }
    Ok(())
}

/// Pushes each leaf onto the next column.
struct Sink<'a> {
    columns: &'a [Column],
    values: &'a mut [Values],
    at: usize,
}

impl<'a> Sink<'a> {
    fn column(&self) -> Result<&'a Column, Error> {
        let columns: &'a [Column] = self.columns;
        columns.get(self.at).ok_or_else(|| {
            Error(format!(
                "the row has more leaves than the layout's {} columns",
                columns.len()
            ))
        })
    }
}

impl Leaves for Sink<'_> {
    fn leaf(&mut self, cell: Cell) -> Result<(), Error> {
        let name = &self.column()?.name;
        self.values[self.at]
            .push(cell)
            .map_err(|m| Error(format!("column {name}: {m}")))?;
        self.at += 1;
        Ok(())
    }

    fn none(&mut self) -> Result<(), Error> {
        let column = self.column()?;
        if column.null_span == 0 {
            return Err(Error(format!(
                "column {}: a null where the row type has no Option",
                column.name
            )));
        }
        let end = self.at + column.null_span;
        for v in &mut self.values[self.at..end] {
            v.push_null();
        }
        self.at = end;
        Ok(())
    }

    fn at(&self) -> usize {
        self.at
    }
}
