//! The figure of C1's r4 relative to C0 against speed, for the events of a robust run that
//! differ in speed only (`r4_speed.{png,svg}`, written beside the per-event bars).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::axis::{Scale, fmt_value, range};
use super::super::frame::{Axes, LegendItem, frame, mesh_chart};
use super::{LISTED, MARGIN, Mark, PAD, method_color, spans_decades};

/// Events that differ in speed only: a label and (speed km/h, C1's r4 / C0's r4) points.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedSeries<'a> {
    pub label: &'a str,
    pub points: Vec<(f64, f64)>,
}

/// How many distinct finite speeds `series` has.
pub(super) fn speeds(series: &SpeedSeries) -> usize {
    let mut s: Vec<f64> = series
        .points
        .iter()
        .map(|p| p.0)
        .filter(|v| v.is_finite())
        .collect();
    s.sort_by(f64::total_cmp);
    s.dedup();
    s.len()
}

/// C1's r4 relative to C0 against speed, a line with markers per group of events.
pub(super) fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    speed: &[SpeedSeries],
    title: &str,
) -> Result<(), DrawErr> {
    let series: Vec<Vec<(f64, f64)>> = speed
        .iter()
        .map(|s| {
            let mut points: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|p| p.0.is_finite())
                .collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            points
        })
        .collect();
    let mut legend: Vec<LegendItem<Mark>> = speed
        .iter()
        .enumerate()
        .map(|(i, s)| LegendItem::new(Mark::Line(method_color(i)), s.label))
        .collect();
    legend.push(LegendItem::new(Mark::Dashed(BLACK), "C0 = 1 (baseline)"));
    let values = || {
        series
            .iter()
            .flatten()
            .map(|p| p.1)
            .chain([1.0])
            .filter(|v| v.is_finite())
    };
    let log = spans_decades(values());
    let y = if log {
        Scale::fit(values(), true, PAD)
    } else {
        let r = range(values(), false, 0.08);
        Scale::linear(r.start, r.end)
    };
    let x = {
        let r = range(series.iter().flatten().map(|p| p.0), false, 0.06);
        Scale::linear(r.start, r.end).with_ticks(8)
    };
    let mut notes = vec![format!(
        "Each line is one kind of road taken at several speeds: C1's r4 relative to C0's on each event (below the dashed line is better than C0); {} axis.",
        if log { "log" } else { "linear" }
    )];
    let absent: Vec<String> = speed
        .iter()
        .flat_map(|s| {
            s.points
                .iter()
                .filter(|p| !(p.0.is_finite() && p.1.is_finite()))
                .map(move |p| format!("{} at {} km/h", s.label, fmt_value(p.0)))
        })
        .collect();
    if !absent.is_empty() {
        let mut list = absent[..absent.len().min(LISTED)].join(", ");
        if absent.len() > LISTED {
            list.push_str(&format!(" and {} more", absent.len() - LISTED));
        }
        notes.push(format!(
            "Not drawn (not finite, e.g. a diverged event): {list}."
        ));
    }
    notes.extend(y.clamp_note("r4"));
    let body = frame(root, title, &legend, &notes)?;
    let area = body.margin(4, 4, 10, 16);
    let x_label = |a: &f64| x.label(*a);
    let mut chart = mesh_chart(
        &area,
        x.coord(),
        &x_label,
        &y,
        &Axes {
            caption: None,
            x_desc: Some("speed (km/h)"),
            y_desc: Some(if log {
                "r4(C1) / r4(C0) (log scale)"
            } else {
                "r4(C1) / r4(C0)"
            }),
            x_area: 60,
            y_area: 80,
            tick_font: 16,
            x_mesh: true,
            margin: MARGIN,
        },
    )?;
    if let Some(one) = y.axis(1.0) {
        chart.draw_series(DashedLineSeries::new(
            [(x.lo, one), (x.hi, one)],
            9,
            6,
            BLACK.stroke_width(2),
        ))?;
    }
    for (i, points) in series.iter().enumerate() {
        let color = method_color(i);
        let drawn: Vec<(f64, Option<f64>)> = points.iter().map(|&(s, v)| (s, y.axis(v))).collect();
        // A point that is not drawn breaks the line.
        for run in drawn.split(|p| p.1.is_none()).filter(|r| r.len() >= 2) {
            chart.draw_series(LineSeries::new(
                run.iter().filter_map(|&(s, a)| Some((s, a?))),
                color.stroke_width(3),
            ))?;
        }
        chart.draw_series(
            drawn
                .iter()
                .filter_map(|&(s, a)| Some(Circle::new((s, a?), 5, color.filled()))),
        )?;
    }
    Ok(())
}
