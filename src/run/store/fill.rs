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
            let (row_end, factors) = (self.columns.len() - self.factors().len(), self.factors());
            match &row.factors {
                Some(f) if !factors.is_empty() => {
                    let bare = ResultRow {
                        factors: None,
                        ..row.clone()
                    };
                    fill_row(self.row(), &mut values[keys..row_end], &bare)?;
                    if f.0.len() != factors.len()
                        || f.0.iter().zip(factors).any(|((n, _), m)| n != m)
                    {
                        return Err("the row's factors are not the layout's".into());
                    }
                    for (v, (_, x)) in values[row_end..].iter_mut().zip(&f.0) {
                        v.push(Cell::F64(x.is_finite().then_some(*x)))?;
                    }
                }
                None if factors.is_empty() => fill_row(self.row(), &mut values[keys..], row)?,
                _ => return Err("the row's factors are not the layout's".into()),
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
