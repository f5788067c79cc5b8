//! The bump criterion r4 against the static longitudinal compliance, one large panel.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::frame::frame;
use super::{PanelAxes, Quantity, Shown, Sweep, dots, panel_chart};
use crate::model::criteria::CriterionId;

/// The bump criterion against the static longitudinal compliance, one large panel.
pub(super) fn r4_vs_compliance<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    shown: &Shown,
    title: &str,
) -> Result<(), DrawErr> {
    let (x, y) = (Quantity::Compliance, Quantity::Criterion(CriterionId::R4));
    let body = frame(root, title, &s.dot_legend(shown), &s.clamp_notes(&[x, y]))?;
    let (x_desc, y_desc) = (x.label(), y.label());
    let area = body.margin(6, 6, 10, 16);
    let mut chart = panel_chart(
        &area,
        &PanelAxes {
            x: &s.scale(x).with_ticks(8),
            y: &s.scale(y).with_ticks(8),
            x_desc: Some(&x_desc),
            y_desc: Some(&y_desc),
            x_area: 56,
            y_area: 72,
            tick_font: 16,
        },
    )?;
    dots(&mut chart, s, shown, [x, y], 2.5)
}
