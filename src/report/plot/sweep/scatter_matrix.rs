//! The scatter matrix: every criterion against every other, a lower triangle of panels.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::frame::{TICK_FONT, frame};
use super::{PanelAxes, Shown, Sweep, dots, panel_chart};

/// Each criterion drawn against each before it, as a lower triangle (for r1..r5: rows
/// r2..r5, columns r1..r4); at least two criteria.
pub(super) fn scatter_matrix<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    shown: &Shown,
    title: &str,
) -> Result<(), DrawErr> {
    let criteria = s.drawn();
    let n = criteria.len() - 1;
    let body = frame(root, title, &s.dot_legend(shown), &s.clamp_notes(&criteria))?;
    let cells = body.split_evenly((n, n));
    for row in 0..n {
        for col in 0..=row {
            let (x, y) = (criteria[col], criteria[row + 1]);
            let (x_desc, y_desc) = (x.label(), y.label());
            let mut chart = panel_chart(
                &cells[row * n + col],
                &PanelAxes {
                    x: s.scale(x),
                    y: s.scale(y),
                    x_desc: Some(&x_desc),
                    y_desc: Some(&y_desc),
                    x_area: 40,
                    y_area: 64,
                    tick_font: TICK_FONT,
                },
            )?;
            dots(&mut chart, s, shown, [x, y], 1.5)?;
        }
    }
    Ok(())
}
