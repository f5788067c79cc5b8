//! Each criterion against each varied stiffness.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::frame::{TICK_FONT, frame};
use super::{PanelAxes, Shown, Sweep, dots, panel_chart};

/// Each criterion (rows) against each varied stiffness (columns).
pub(super) fn criteria_vs_design<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    shown: &Shown,
    title: &str,
) -> Result<(), DrawErr> {
    let varied = s.varied();
    let criteria = s.drawn();
    let body = frame(root, title, &s.dot_legend(shown), &s.clamp_notes(&criteria))?;
    let cells = body.split_evenly((criteria.len(), varied.len()));
    for (row, &y) in criteria.iter().enumerate() {
        for (col, &x) in varied.iter().enumerate() {
            // Only the outer panels carry the descriptions; the sizes stay shared.
            let x_desc = (row + 1 == criteria.len()).then(|| x.label());
            let y_desc = (col == 0).then(|| y.label());
            let mut chart = panel_chart(
                &cells[row * varied.len() + col],
                &PanelAxes {
                    x: s.scale(x),
                    y: s.scale(y),
                    x_desc: x_desc.as_deref(),
                    y_desc: y_desc.as_deref(),
                    x_area: 38,
                    y_area: 64,
                    tick_font: TICK_FONT,
                },
            )?;
            dots(&mut chart, s, shown, [x, y], 1.0)?;
        }
    }
    Ok(())
}
