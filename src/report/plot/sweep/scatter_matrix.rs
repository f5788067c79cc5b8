//! The scatter matrix: every criterion against every other, a lower triangle of panels.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::frame::{TICK_FONT, frame};
use super::{CRITERIA, PanelAxes, Shown, Sweep, dots, panel_chart};

/// r(i+1) against r(j+1) for every pair, as a lower triangle: rows r2..r5, columns r1..r4.
pub(super) fn scatter_matrix<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    shown: &Shown,
    title: &str,
) -> Result<(), DrawErr> {
    let body = frame(root, title, &s.dot_legend(shown), &s.clamp_notes(&CRITERIA))?;
    let cells = body.split_evenly((4, 4));
    for row in 0..4 {
        for col in 0..=row {
            let (x, y) = (CRITERIA[col], CRITERIA[row + 1]);
            let (x_desc, y_desc) = (x.label(), y.label());
            let mut chart = panel_chart(
                &cells[row * 4 + col],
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
