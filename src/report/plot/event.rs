//! The time history of one bump event (like the paper's Fig. 6): a_x and the module's
//! extension against time.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::range;
use super::{BLUE, DrawErr, FONT, Figure, PlotError, RED, render};
use crate::model::event::Trace;

/// The bump event of one design: body longitudinal acceleration a_x (top) and module extension
/// s in mm (bottom) against time, sharing the time axis; `title` is the caption.
pub fn plot_event(path: &Path, trace: &Trace, title: &str) -> Result<(), PlotError> {
    let ext_mm: Vec<f64> = trace.module_ext.iter().map(|s| s * 1000.0).collect();
    let figure = EventFigure {
        title,
        t: &trace.t,
        a_x: &trace.a_x,
        ext_mm: &ext_mm,
    };
    render(path, &figure)
}

struct EventFigure<'a> {
    title: &'a str,
    t: &'a [f64],
    a_x: &'a [f64],
    ext_mm: &'a [f64],
}

impl Figure for EventFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        root.fill(&WHITE)?;
        let body = root.titled(self.title, (FONT, 30))?;
        let panels = body.split_evenly((2, 1));
        let t_range = range(self.t.iter().copied(), false, 0.0);
        let a_x = [Line::of(self.t, self.a_x, BLUE)];
        panel(
            &panels[0],
            &Axes {
                caption: "body longitudinal acceleration a_x (m/s²)",
                x_label: "",
                y_label: "a_x (m/s²)",
                x_range: t_range.clone(),
                zero_line: true,
                y_labels: None,
            },
            &a_x,
        )?;
        let ext = [Line::of(self.t, self.ext_mm, RED)];
        panel(
            &panels[1],
            &Axes {
                caption: "module extension s (mm)",
                x_label: "t (s)",
                y_label: "s (mm)",
                x_range: t_range,
                zero_line: true,
                y_labels: None,
            },
            &ext,
        )?;
        Ok(())
    }
}

/// One polyline, as runs of finite points (a non-finite sample breaks the line).
pub(super) struct Line {
    pub(super) points: Vec<Vec<(f64, f64)>>,
    pub(super) color: RGBColor,
    /// Stroke width, pixels.
    pub(super) width: u32,
}

impl Line {
    /// A polyline of `(x, y)` in `color`, two pixels wide.
    pub(super) fn of(x: &[f64], y: &[f64], color: RGBColor) -> Self {
        Line {
            points: finite_runs(x, y),
            color,
            width: 2,
        }
    }
}

pub(super) struct Axes<'a> {
    pub(super) caption: &'a str,
    pub(super) x_label: &'a str,
    pub(super) y_label: &'a str,
    pub(super) x_range: Range<f64>,
    pub(super) zero_line: bool,
    /// How many y labels at most, where not plotters' default.
    pub(super) y_labels: Option<usize>,
}

/// A panel's chart, for series drawn after its lines.
pub(super) type PanelChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// One chart on `area`: caption, labelled axes, light grid, optional zero line, the lines;
/// returns the chart.
pub(super) fn panel<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &Axes,
    lines: &[Line],
) -> Result<PanelChart<'a, DB>, DrawErr> {
    let y_range = range(
        lines
            .iter()
            .flat_map(|l| l.points.iter().flatten().map(|p| p.1)),
        axes.zero_line,
        0.05,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(axes.caption, (FONT, 22))
        .margin(10)
        .margin_right(30)
        .x_label_area_size(if axes.x_label.is_empty() { 30 } else { 55 })
        .y_label_area_size(90)
        .build_cartesian_2d(axes.x_range.clone(), y_range)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(axes.y_label)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240));
    if !axes.x_label.is_empty() {
        mesh.x_desc(axes.x_label);
    }
    if let Some(n) = axes.y_labels {
        mesh.y_labels(n);
    }
    mesh.draw()?;
    if axes.zero_line {
        let (x0, x1) = (axes.x_range.start, axes.x_range.end);
        chart.draw_series(LineSeries::new(
            [(x0, 0.0), (x1, 0.0)],
            BLACK.mix(0.55).stroke_width(1),
        ))?;
    }
    for line in lines {
        for run in &line.points {
            chart.draw_series(LineSeries::new(
                run.iter().copied(),
                line.color.stroke_width(line.width),
            ))?;
        }
    }
    Ok(chart)
}

/// `(x, y)` pairs split into runs of finite points.
pub(super) fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&a, &b) in x.iter().zip(y) {
        if a.is_finite() && b.is_finite() {
            run.push((a, b));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

#[cfg(test)]
mod tests {
    use std::fs;

    use super::super::testing::{PNG_SIGNATURE, TempDir};
    use super::*;
    use crate::model::event::simulate_traced;
    use crate::model::{Design, Model};

    #[test]
    fn event_png_and_svg() {
        let dir = TempDir::new("plot", "event");
        let model = Model::paper();
        let design = Design::baseline(&model.params.design);
        let trace = simulate_traced(&model, &design, 10).1;
        assert!(trace.t.len() > 100);
        let png = dir.0.join("event.png");
        plot_event(&png, &trace, "C0: bump event").unwrap();
        let bytes = fs::read(&png).unwrap();
        assert!(bytes.len() > 1000);
        assert_eq!(bytes[..8], PNG_SIGNATURE);
        let svg = dir.0.join("event.SVG");
        plot_event(&svg, &trace, "C0: bump event").unwrap();
        let text = fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg"));
        assert!(text.contains("module extension s (mm)"));
        assert!(text.trim_end().ends_with("</svg>"));
        // Overwriting works and leaves no temporary file behind.
        plot_event(&png, &trace, "again").unwrap();
        assert_eq!(dir.files(), vec!["event.SVG", "event.png"]);
    }

    #[test]
    fn finite_runs_break_at_non_finite_samples() {
        let runs = finite_runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0]);
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }
}
