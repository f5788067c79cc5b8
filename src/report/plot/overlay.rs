//! Two designs (or more) on one bump event, like the paper's Fig. 6: the road under the hub,
//! the body's longitudinal acceleration a_x, the module's extension s with the jounce bumper's
//! and the rebound spring's gaps, and the compliance steer eps_z, against time.

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::range;
use super::event::{Axes, Line, panel};
use super::frame::{LegendItem, LegendLayout, LegendMark, NOTE_COLOR, frame};
use super::{BLUE, DrawErr, FONT, Figure, PlotError, RED, render};
use crate::model::event::Trace;
use std::path::Path;

/// One design's trace and its name in the legend.
pub struct Run<'a> {
    pub label: String,
    pub trace: &'a Trace,
}

/// The module's extension past which the rebound spring acts and compression past which the
/// jounce bumper does, m (MODEL.md 4.3).
#[derive(Clone, Copy, Debug)]
pub struct Gaps {
    pub bumper: f64,
    pub rebound: f64,
}

/// The colours of the runs, in order: C0's, C1's (those of the optimize figures), then more.
const RUN_COLORS: [RGBColor; 4] = [BLUE, RED, RGBColor(44, 160, 44), RGBColor(148, 103, 189)];
const ROAD_COLOR: RGBColor = RGBColor(90, 90, 90);
const GAP_COLOR: RGBColor = RGBColor(150, 150, 150);

/// The runs' traces on one figure (the first run's road), titled `title`.
pub fn plot_overlay(path: &Path, runs: &[Run], gaps: Gaps, title: &str) -> Result<(), PlotError> {
    render(path, &Overlay { runs, gaps, title })
}

struct Overlay<'a> {
    runs: &'a [Run<'a>],
    gaps: Gaps,
    title: &'a str,
}

/// A legend's line of a run's colour.
#[derive(Clone, Copy)]
pub(super) struct Swatch(pub(super) RGBColor);

impl LegendMark for Swatch {
    const LAYOUT: LegendLayout = LegendLayout::WRAPPED;

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: i32,
        y: i32,
    ) -> Result<(), DrawErr> {
        area.draw(&PathElement::new(
            [(x, y), (x + 22, y)],
            self.0.stroke_width(3),
        ))?;
        Ok(())
    }
}

pub(super) fn color(i: usize) -> RGBColor {
    RUN_COLORS[i % RUN_COLORS.len()]
}

impl Overlay<'_> {
    /// One line per run of `of(trace)`, the first (C0) wider, so that it shows where a
    /// later one runs on it.
    fn lines(&self, of: impl Fn(&Trace) -> Vec<f64>) -> Vec<Line> {
        self.runs
            .iter()
            .enumerate()
            .map(|(i, r)| Line {
                width: if i == 0 && self.runs.len() > 1 { 4 } else { 2 },
                ..Line::of(&r.trace.t, &of(r.trace), color(i))
            })
            .collect()
    }

    fn t_range(&self) -> std::ops::Range<f64> {
        range(
            self.runs.iter().flat_map(|r| r.trace.t.iter().copied()),
            false,
            0.0,
        )
    }
}

impl Figure for Overlay<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let mut legend: Vec<LegendItem<Swatch>> = self
            .runs
            .iter()
            .enumerate()
            .map(|(i, r)| LegendItem::new(Swatch(color(i)), r.label.clone()))
            .collect();
        legend.push(LegendItem::new(Swatch(ROAD_COLOR), "road under the hub"));
        let body = frame(root, self.title, &legend, &[])?;
        let panels = body.split_evenly((4, 1));
        let t = self.t_range();
        let axes = |caption, x_label, y_label| Axes {
            caption,
            x_label,
            y_label,
            x_range: t.clone(),
            zero_line: true,
            y_labels: Some(5),
        };
        let first = self.runs.first().map(|r| r.trace);
        let road: Vec<Line> = first
            .map(|tr| {
                let mm: Vec<f64> = tr.road.iter().map(|z| z * 1e3).collect();
                Line::of(&tr.t, &mm, ROAD_COLOR)
            })
            .into_iter()
            .collect();
        panel(
            &panels[0],
            &axes("road under the hub (mm)", "", "z (mm)"),
            &road,
        )?;
        panel(
            &panels[1],
            &axes(
                "body longitudinal acceleration a_x (m/s²)",
                "",
                "a_x (m/s²)",
            ),
            &self.lines(|tr| tr.a_x.clone()),
        )?;
        self.module_panel(
            &panels[2],
            axes("module extension s (mm), gaps dashed", "", "s (mm)"),
        )?;
        panel(
            &panels[3],
            &axes("compliance steer eps_z (deg)", "t (s)", "eps_z (deg)"),
            &self.lines(|tr| tr.theta.iter().map(|th| th[2].to_degrees()).collect()),
        )?;
        Ok(())
    }
}

impl Overlay<'_> {
    /// The module's extension of each run, with the rebound gap (+) and the bumper gap (-)
    /// as dashed levels inside the range.
    fn module_panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        axes: Axes,
    ) -> Result<(), DrawErr> {
        let mut lines = self.lines(|tr| tr.module_ext.iter().map(|s| s * 1e3).collect());
        let levels = [
            (self.gaps.rebound * 1e3, "rebound spring"),
            (-self.gaps.bumper * 1e3, "jounce bumper"),
        ];
        // Invisible ends that take the gaps into the panel's range.
        let (t0, t1) = (axes.x_range.start, axes.x_range.end);
        for (level, _) in levels {
            lines.push(Line {
                points: vec![vec![(t0, level)]],
                color: WHITE,
                width: 0,
            });
        }
        let mut chart = panel(area, &axes, &lines)?;
        let style = TextStyle::from((FONT, 14).into_font())
            .color(&NOTE_COLOR)
            .pos(Pos::new(HPos::Left, VPos::Bottom));
        for (level, name) in levels {
            chart.draw_series(DashedLineSeries::new(
                [(t0, level), (t1, level)],
                6,
                4,
                GAP_COLOR.stroke_width(2),
            ))?;
            let label = format!("{name} gap {:.0} mm", level.abs());
            chart.draw_series(std::iter::once(Text::new(
                label,
                (t0 + 0.01 * (t1 - t0), level),
                style.clone(),
            )))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::fs;

    use super::super::testing::{PNG_SIGNATURE, TempDir};
    use super::*;
    use crate::model::event::simulate_traced;
    use crate::model::{Design, Model};

    #[test]
    fn overlay_png_and_svg_name_both_designs_and_the_gaps() {
        let dir = TempDir::new("plot", "overlay");
        let model = Model::paper();
        let c0 = Design::baseline(&model.params.design);
        let c1 =
            Design::from_kn_per_mm(&[14.0, 0.95, 3.53, 4.87, 2.42], &model.params.design).unwrap();
        let t0 = simulate_traced(&model, &c0, 10).1;
        let t1 = simulate_traced(&model, &c1, 10).1;
        let runs = [
            Run {
                label: "C0".into(),
                trace: &t0,
            },
            Run {
                label: "C1".into(),
                trace: &t1,
            },
        ];
        let gaps = Gaps {
            bumper: 0.05,
            rebound: 0.07,
        };
        let png = dir.0.join("overlay.png");
        plot_overlay(&png, &runs, gaps, "triangle: C0 against C1").unwrap();
        let bytes = fs::read(&png).unwrap();
        assert_eq!(bytes[..8], PNG_SIGNATURE);
        assert!(bytes.len() > 20_000, "{}", bytes.len());
        let svg = dir.0.join("overlay.svg");
        plot_overlay(&svg, &runs, gaps, "triangle: C0 against C1").unwrap();
        let text = fs::read_to_string(&svg).unwrap();
        for needle in [
            "C0",
            "C1",
            "jounce bumper gap 50 mm",
            "rebound spring gap 70 mm",
            "road under the hub",
            "compliance steer",
        ] {
            assert!(text.contains(needle), "{needle}");
        }
        // Two designs: more polylines than one.
        let one = {
            let p = dir.0.join("one.svg");
            plot_overlay(&p, &runs[..1], gaps, "C0").unwrap();
            fs::read_to_string(&p).unwrap().matches("<polyline").count()
        };
        assert!(text.matches("<polyline").count() > one);
    }
}
