//! The bushing stiffnesses k1..k5 of C0 and C1 as bars, the search box as dashed lines.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::axis::{Scale, fmt_value};
use super::super::frame::{Axes, LegendItem, frame, mesh_chart};
use super::bars::{Categories, guide, label_at};
use super::{C0_COLOR, C1_COLOR, GUIDE_COLOR, MARGIN, Mark, OptimizeFigures};

/// k1..k5 of C0 and C1 side by side on a log axis, with the search box as dashed lines.
pub(super) fn stiffness<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &OptimizeFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let [lower, upper] = fig.bounds_kn_per_mm;
    let legend = [
        LegendItem::new(Mark::Bar(C0_COLOR), "C0 (baseline)"),
        LegendItem::new(Mark::Bar(C1_COLOR), "C1 (optimum)"),
        LegendItem::new(
            Mark::Dashed(GUIDE_COLOR),
            format!(
                "search box {} to {} kN/mm",
                fmt_value(lower),
                fmt_value(upper)
            ),
        ),
    ];
    let designs = [fig.c0_kn_per_mm, fig.c1_kn_per_mm];
    let shown = |k: f64| k.is_finite() && k > 0.0;
    let mut notes = vec![
        "Each bar is labelled with its stiffness in kN/mm; the ratio C1 / C0 is under the rod's name."
            .to_string(),
    ];
    let missing: Vec<String> = designs
        .iter()
        .zip(["C0", "C1"])
        .flat_map(|(k, name)| {
            (0..5)
                .filter(|&i| !shown(k[i]))
                .map(move |i| format!("{name} k{} = {}", i + 1, k[i]))
        })
        .collect();
    if !missing.is_empty() {
        notes.push(format!(
            "Not drawn (not a positive stiffness): {}",
            missing.join(", ")
        ));
    }
    let body = frame(root, title, &legend, &notes)?;
    let all = designs
        .iter()
        .flatten()
        .copied()
        .chain([lower, upper])
        .filter(|&k| shown(k));
    let (lo, hi) = all.fold((lower, upper), |(lo, hi), k| (lo.min(k), hi.max(k)));
    // Room below the lowest bar and above the highest for its label; 0.14..14 stays within the
    // 2.5 decades that get ticks at 1, 2 and 5.
    let (bottom_k, top_k) = (lo / 1.4, hi * 1.6);
    let y = Scale::fit([bottom_k, top_k].into_iter(), true, 0.0).with_ticks(10);
    let names: Vec<String> = (0..5)
        .map(|i| {
            let ratio = fig.c1_kn_per_mm[i] / fig.c0_kn_per_mm[i];
            if ratio.is_finite() && ratio > 0.0 {
                format!("k{}  (×{})", i + 1, fmt_value(ratio))
            } else {
                format!("k{}", i + 1)
            }
        })
        .collect();
    let x_label = |v: &f64| names.get(v.round() as usize).cloned().unwrap_or_default();
    let area = body.margin(4, 4, 10, 16);
    let mut chart = mesh_chart(
        &area,
        Categories::new(5),
        &x_label,
        &y,
        &Axes {
            caption: None,
            x_desc: Some("rod bushing (ratio of C1 to C0)"),
            y_desc: Some("stiffness k (kN/mm, log scale)"),
            x_area: 60,
            y_area: 80,
            tick_font: 16,
            x_mesh: false,
            margin: MARGIN,
        },
    )?;
    let Some(bottom) = y.axis(bottom_k) else {
        return Ok(());
    };
    const WIDTH: f64 = 0.36;
    for (d, (k, color)) in designs.iter().zip([C0_COLOR, C1_COLOR]).enumerate() {
        let offset = (d as f64 - 0.5) * (WIDTH + 0.02);
        for (i, &k) in k.iter().enumerate().filter(|&(_, &k)| shown(k)) {
            let Some(top) = y.axis(k) else { continue };
            let x = i as f64 + offset;
            chart.draw_series(std::iter::once(Rectangle::new(
                [(x - WIDTH / 2.0, bottom), (x + WIDTH / 2.0, top)],
                color.filled(),
            )))?;
            label_at(&mut chart, (x, top), fmt_value(k), 15)?;
        }
    }
    for bound in [lower, upper] {
        if let Some(at) = y.axis(bound) {
            guide(&mut chart, 5, at, GUIDE_COLOR.stroke_width(2))?;
        }
    }
    Ok(())
}
