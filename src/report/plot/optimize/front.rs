//! The non-dominated set: the criteria pairwise, a lower triangle of panels, C0 and C1 marked.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::axis::{Scale, thousands};
use super::super::frame::{Axes, LegendItem, TICK_FONT, frame, mesh_chart};
use super::{
    FRONT_COLOR, FRONT_PAD, FrontOver, GUIDE_COLOR, MARGIN, MAX_SHOWN, Mark, OptimizeFigures,
    c0_marker, c1_marker, spans_decades,
};

/// An evenly strided subsample of `0..n`, at most `budget` of them (all if they fit).
pub(super) fn strided(n: usize, budget: usize) -> Vec<usize> {
    if n <= budget {
        (0..n).collect()
    } else {
        (0..budget).map(|i| i * n / budget).collect()
    }
}

/// What the front figure draws: criteria, the designs (relative to C0), a marked design and
/// what it is, notes of its own.
struct Panels<'a> {
    criteria: &'a [&'a str],
    points: &'a [Vec<f64>],
    marked: Option<(&'a [f64], String)>,
    notes: Vec<String>,
}

/// The non-dominated set as a lower triangle of pairwise panels, C0 and C1 marked.
pub(super) fn front<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &OptimizeFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let panels = Panels {
        criteria: fig.criteria,
        points: fig.front,
        marked: Some((fig.c1_point, "C1 (optimum)".to_string())),
        notes: Vec::new(),
    };
    draw(root, &panels, title)
}

/// A front over objectives of its own (an NSGA-II run's), C0 and its knee marked.
pub(super) fn front_over<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    o: &FrontOver,
    title: &str,
) -> Result<(), DrawErr> {
    let feasible = if o.kc_in_range {
        "Only designs with every K&C response within its recommended range take part."
    } else {
        "Every design that finished its event takes part."
    };
    let mut rule = o.knee_rule.to_string();
    if let Some(first) = rule.get(..1) {
        rule = format!("{}{}.", first.to_uppercase(), &rule[1..]);
    }
    let panels = Panels {
        criteria: o.criteria,
        points: o.points,
        marked: o
            .knee
            .map(|k| (o.points[k].as_slice(), "knee point".to_string())),
        notes: vec![feasible.to_string(), rule],
    };
    draw(root, &panels, title)
}

/// The panels of `p`, C0 at 1 on every axis.
fn draw<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    p: &Panels,
    title: &str,
) -> Result<(), DrawErr> {
    let n = p.criteria.len();
    let shown = strided(p.points.len(), MAX_SHOWN);
    let designs = if shown.len() < p.points.len() {
        format!(
            "non-dominated designs ({} of {} shown, evenly strided)",
            thousands(shown.len()),
            thousands(p.points.len())
        )
    } else {
        format!("non-dominated designs ({})", thousands(p.points.len()))
    };
    let mut legend = vec![
        LegendItem::new(Mark::Dot(FRONT_COLOR), designs),
        LegendItem::new(Mark::C0, "C0 (baseline, 1 on every axis)"),
    ];
    if let Some((_, name)) = &p.marked {
        legend.push(LegendItem::new(Mark::C1, name.clone()));
    }
    let marked = p.marked.as_ref().map(|(m, _)| *m);
    let scales: Vec<Scale> = (0..n)
        .map(|i| {
            let values = || {
                p.points
                    .iter()
                    .map(move |row| row[i])
                    .chain([1.0])
                    .chain(marked.map(|m| m[i]))
            };
            Scale::fit(values(), spans_decades(values()), FRONT_PAD)
        })
        .collect();
    let names: Vec<String> = p
        .criteria
        .iter()
        .map(|c| format!("{c} / {c}(C0)"))
        .collect();
    let mut notes = vec![
        "Normalized criteria, lower is better: designs left of and below the dashed lines beat C0 in both."
            .to_string(),
    ];
    notes.extend(p.notes.iter().cloned());
    if p.points.is_empty() {
        notes.push("The non-dominated set is empty.".to_string());
    }
    notes.extend(
        scales
            .iter()
            .zip(p.criteria)
            .filter_map(|(scale, c)| scale.clamp_note(c)),
    );
    let body = frame(root, title, &legend, &notes)?;
    let m = n - 1;
    let cells = if m == 1 {
        vec![body.margin(4, 4, 10, 16)]
    } else {
        body.split_evenly((m, m))
    };
    let (tick_font, x_area, y_area, radius) = match m {
        1 => (16, 56, 80, 3),
        2 => (14, 46, 72, 2),
        _ => (TICK_FONT, 40, 64, 2),
    };
    for row in 0..m {
        for col in 0..=row {
            let (xi, yi) = (col, row + 1);
            let (sx, sy) = (&scales[xi], &scales[yi]);
            let x_label = |a: &f64| sx.label(*a);
            let mut chart = mesh_chart(
                &cells[row * m + col],
                sx.coord(),
                &x_label,
                sy,
                &Axes {
                    caption: None,
                    x_desc: Some(&names[xi]),
                    y_desc: Some(&names[yi]),
                    x_area,
                    y_area,
                    tick_font,
                    x_mesh: true,
                    margin: MARGIN,
                },
            )?;
            let (Some(x1), Some(y1)) = (sx.axis(1.0), sy.axis(1.0)) else {
                continue;
            };
            let dashed = GUIDE_COLOR.mix(0.7).stroke_width(1);
            for line in [[(x1, sy.lo), (x1, sy.hi)], [(sx.lo, y1), (sx.hi, y1)]] {
                chart.draw_series(DashedLineSeries::new(line, 6, 5, dashed))?;
            }
            chart.draw_series(shown.iter().filter_map(|&d| {
                let row = &p.points[d];
                let at = (sx.axis(row[xi])?, sy.axis(row[yi])?);
                Some(Circle::new(at, radius, FRONT_COLOR.mix(0.45).filled()))
            }))?;
            chart.draw_series(std::iter::once(c0_marker((x1, y1))))?;
            if let Some(m) = marked
                && let (Some(x), Some(y)) = (sx.axis(m[xi]), sy.axis(m[yi]))
            {
                chart.draw_series(std::iter::once(c1_marker((x, y))))?;
            }
        }
    }
    Ok(())
}
