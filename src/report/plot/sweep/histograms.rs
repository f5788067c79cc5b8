//! The histograms: every criterion and the compliance, the non-dominated designs over all.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::axis::{Scale, thousands};
use super::super::frame::{LegendItem, TICK_FONT, frame};
use super::super::{BLUE, DrawErr, RED};
use super::{C0_COLOR, Mark, PanelAxes, Quantity, Sweep, panel_chart, panel_grid};

/// Bins of one histogram.
const BINS: usize = 40;

/// Every criterion and the compliance: counts of all designs, the non-dominated ones over them.
pub(super) fn histograms<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    title: &str,
) -> Result<(), DrawErr> {
    let total = s.fig.points.len();
    let mut legend = vec![
        LegendItem::new(
            Mark::Square(BLUE),
            format!("all designs ({})", thousands(total)),
        ),
        LegendItem::new(
            Mark::Square(RED),
            format!(
                "non-dominated over {} ({})",
                s.criteria_span(),
                thousands(s.non_dominated)
            ),
        ),
    ];
    legend.extend(s.c0_legend());
    let mut quantities = s.drawn();
    quantities.push(Quantity::Compliance);
    let mut notes = s.clamp_notes(&quantities);
    notes.push(format!(
        "{BINS} bins, evenly spaced on each axis (in log10 of the value on a log axis)"
    ));
    let body = frame(root, title, &legend, &notes)?;
    let cells = body.split_evenly(panel_grid(quantities.len()));
    for (cell, &q) in cells.iter().zip(&quantities) {
        histogram(cell, s, q)?;
    }
    Ok(())
}

/// One histogram: `q` of all designs in [`BINS`] bins over its data range, the non-dominated
/// designs' counts over them.
fn histogram<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Sweep,
    q: Quantity,
) -> Result<(), DrawErr> {
    let scale = s.scale(q);
    let (lo, hi) = (scale.data_lo, scale.data_hi);
    let width = (hi - lo) / BINS as f64;
    let mut counts = [[0usize; BINS]; 2];
    for p in s.fig.points {
        if let Some(a) = scale.axis(q.of(p)) {
            let bin = (((a - lo) / width) as usize).min(BINS - 1);
            counts[0][bin] += 1;
            if p.non_dominated {
                counts[1][bin] += 1;
            }
        }
    }
    let top = counts[0].iter().copied().max().unwrap_or(0).max(1) as f64;
    let x_desc = q.label();
    let mut chart = panel_chart(
        area,
        &PanelAxes {
            x: &scale.spanning(lo - 0.02 * (hi - lo), hi + 0.02 * (hi - lo)),
            y: &Scale::linear(0.0, top * 1.08),
            x_desc: Some(&x_desc),
            y_desc: Some("designs"),
            x_area: 40,
            y_area: 56,
            tick_font: TICK_FONT,
        },
    )?;
    let fills = [BLUE.mix(0.6).filled(), RED.mix(0.85).filled()];
    for (bins, fill) in counts.iter().zip(fills) {
        chart.draw_series(
            bins.iter()
                .enumerate()
                .filter(|(_, n)| **n > 0)
                .map(|(b, &n)| {
                    let x0 = lo + width * b as f64;
                    Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], fill)
                }),
        )?;
    }
    // C0's value, as a line across the bins, where it is within them.
    if let Some(a) = s.fig.c0.as_ref().and_then(|c0| scale.axis(q.of(c0)))
        && (lo..=hi).contains(&a)
    {
        chart.draw_series(LineSeries::new(
            [(a, 0.0), (a, top * 1.08)],
            C0_COLOR.stroke_width(3),
        ))?;
    }
    Ok(())
}
