//! C1's criteria relative to C0 as bars, a reference set beside them.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::axis::{Scale, fmt_value};
use super::super::frame::{Axes, LegendItem, frame, mesh_chart};
use super::bars::{Categories, guide, label_at};
use super::{C1_COLOR, MARGIN, Mark, OptimizeFigures, REFERENCE_COLOR, spans_decades};

/// The change from C0 as a percentage, e.g. "-78 %" or "+12 %": whole percent from 10 % on,
/// one decimal below, and enough decimals near -100 % to tell it apart from a zero.
pub(super) fn change_label(relative: f64) -> String {
    if !relative.is_finite() {
        return "n/a".to_string();
    }
    let change = (relative - 1.0) * 100.0;
    let decimals = if change.abs() < 10.0 {
        1
    } else if relative > 0.0 && relative < 0.01 {
        // -99.6 % for 0.004, -99.96 % for 0.0004.
        ((-(relative * 100.0).log10()).ceil() as usize).clamp(1, 4)
    } else {
        0
    };
    let text = format!("{change:+.decimals$}");
    if text[1..].chars().all(|c| c == '0' || c == '.') {
        format!("{} %", &text[1..])
    } else {
        format!("{text} %")
    }
}

/// C1's relative criteria as bars against C0's level 1, the reference beside them.
pub(super) fn criteria<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &OptimizeFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let mut sets = vec![("C1 (optimum)", fig.c1_relative, C1_COLOR)];
    if let Some((name, values)) = fig.reference {
        sets.push((name, values, REFERENCE_COLOR));
    }
    relative_bars(root, title, fig.criteria, &sets)
}

/// One set of bars of [`relative_bars`]: its legend name, its values relative to C0 (one per
/// criterion) and its colour.
pub(super) type BarSet<'a> = (&'a str, &'a [f64], RGBColor);

/// Criteria relative to C0 as bars against C0's level 1, one bar per set side by side for
/// each criterion, each labelled with its change from C0.
pub(super) fn relative_bars<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    criteria: &[&str],
    sets: &[BarSet],
) -> Result<(), DrawErr> {
    let mut legend: Vec<LegendItem<Mark>> = sets
        .iter()
        .map(|&(name, _, color)| LegendItem::new(Mark::Bar(color), name))
        .collect();
    legend.push(LegendItem::new(Mark::Dashed(BLACK), "C0 = 1 (baseline)"));
    let values = || sets.iter().flat_map(|s| s.1.iter().copied()).chain([1.0]);
    let log = spans_decades(values());
    let finite_max = values().filter(|v| v.is_finite()).fold(1.0f64, f64::max);
    let (y, bottom) = if log {
        let min_pos = values()
            .filter(|v| v.is_finite() && *v > 0.0)
            .fold(1.0f64, f64::min);
        let y = Scale::fit(values().chain([min_pos / 2.0, finite_max * 1.8]), true, 0.0);
        let bottom = y.lo;
        (y, bottom)
    } else {
        let min = values().filter(|v| v.is_finite()).fold(0.0f64, f64::min);
        let pad = 0.16 * (finite_max - min);
        (
            Scale::linear(min - if min < 0.0 { pad } else { 0.0 }, finite_max + pad),
            0.0,
        )
    };
    let mut notes = vec![format!(
        "Each bar is labelled with its change from C0 (bars below the dashed line are better than C0); {} axis.",
        if log { "log" } else { "linear" }
    )];
    if y.log && y.clamped > 0 {
        notes.push(format!(
            "Values below {} (zeros included) are drawn at {}.",
            fmt_value(y.floor),
            fmt_value(y.floor)
        ));
    }
    let body = frame(root, title, &legend, &notes)?;
    let n = criteria.len();
    let x_label = |v: &f64| {
        criteria
            .get(v.round() as usize)
            .map(|s| s.to_string())
            .unwrap_or_default()
    };
    let area = body.margin(4, 4, 10, 16);
    let mut chart = mesh_chart(
        &area,
        Categories::new(n),
        &x_label,
        &y,
        &Axes {
            caption: None,
            x_desc: Some("criterion"),
            y_desc: Some(if log {
                "r_i(C1) / r_i(C0) (log scale)"
            } else {
                "r_i(C1) / r_i(C0)"
            }),
            x_area: 60,
            y_area: 80,
            tick_font: 16,
            x_mesh: false,
            margin: MARGIN,
        },
    )?;
    // One bar half a category wide; more share 0.72 of it.
    let width = if sets.len() == 1 {
        0.5
    } else {
        0.72 / sets.len() as f64
    };
    for (s, &(_, values, color)) in sets.iter().enumerate() {
        let offset = (s as f64 - (sets.len() - 1) as f64 / 2.0) * (width + 0.02);
        for (i, &v) in values.iter().enumerate() {
            let x = i as f64 + offset;
            if let Some(top) = y.axis(v) {
                chart.draw_series(std::iter::once(Rectangle::new(
                    [(x - width / 2.0, bottom), (x + width / 2.0, top)],
                    color.filled(),
                )))?;
            }
            // A bar below the axis (a negative value) is labelled at the axis.
            let at = y.axis(v).unwrap_or(bottom).max(bottom);
            label_at(&mut chart, (x, at), change_label(v), 16)?;
        }
    }
    if let Some(one) = y.axis(1.0) {
        guide(&mut chart, n, one, BLACK.stroke_width(2))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn change_labels() {
        assert_eq!(change_label(0.22), "-78 %");
        assert_eq!(change_label(1.12), "+12 %");
        assert_eq!(change_label(0.95), "-5.0 %");
        assert_eq!(change_label(1.0), "0.0 %");
        assert_eq!(change_label(0.9996), "0.0 %");
        assert_eq!(change_label(0.004), "-99.6 %");
        assert_eq!(change_label(0.0004), "-99.96 %");
        assert_eq!(change_label(0.0), "-100 %");
        assert_eq!(change_label(3.5), "+250 %");
        assert_eq!(change_label(f64::NAN), "n/a");
    }
}
