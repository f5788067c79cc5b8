//! The brake-vibration response (MODEL.md 5.1): |V(f)|, the carrier's fore-aft velocity at B0
//! relative to the body per kN of harmonic braking force, of one design or several, against
//! frequency, with ABS's band shaded and each design's modes marked at their damped
//! frequencies.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::range;
use super::event::{Axes, Line, panel};
use super::frame::{LegendItem, NOTE_COLOR, frame};
use super::overlay::{Swatch, color};
use super::{DrawErr, FONT, Figure, PlotError, render};

/// One design's curve on the figure's grid, its name, and its modes' damped frequencies.
pub struct FrfCurve {
    pub label: String,
    /// |V|, (m/s)/kN, one per frequency of the grid.
    pub v: Vec<f64>,
    /// The damped frequencies of its oscillatory modes, Hz.
    pub modes_hz: Vec<f64>,
}

/// The shade of ABS's band.
const BAND_COLOR: RGBColor = RGBColor(255, 190, 90);

/// The curves of `curves` over `f_hz` (Hz) with `band` (Hz) shaded, titled `title`, with
/// `notes` under the chart.
pub fn plot_frf(
    path: &Path,
    f_hz: &[f64],
    curves: &[FrfCurve],
    band: [f64; 2],
    title: &str,
    notes: &[String],
) -> Result<(), PlotError> {
    render(
        path,
        &Frf {
            f_hz,
            curves,
            band,
            title,
            notes,
        },
    )
}

struct Frf<'a> {
    f_hz: &'a [f64],
    curves: &'a [FrfCurve],
    band: [f64; 2],
    title: &'a str,
    notes: &'a [String],
}

impl Figure for Frf<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let mut legend: Vec<LegendItem<Swatch>> = self
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| LegendItem::new(Swatch(color(i)), c.label.clone()))
            .collect();
        let [lo, hi] = self.band;
        legend.push(LegendItem::new(
            Swatch(BAND_COLOR),
            format!("ABS band {lo}-{hi} Hz (brake_band: the RMS of |V| over it)"),
        ));
        let body = frame(root, self.title, &legend, self.notes)?;
        let lines: Vec<Line> = self
            .curves
            .iter()
            .enumerate()
            .map(|(i, c)| Line::of(self.f_hz, &c.v, color(i)))
            .collect();
        let axes = Axes {
            caption: "|V(f)|: carrier fore-aft velocity relative to the body per kN of braking force; modes dotted",
            x_label: "f (Hz)",
            y_label: "|V| ((m/s)/kN)",
            x_range: range(self.f_hz.iter().copied(), false, 0.0),
            zero_line: true,
            y_labels: None,
        };
        let mut chart = panel(&body, &axes, &lines)?;
        let (x0, x1) = (axes.x_range.start, axes.x_range.end);
        let y = chart.y_range();
        chart.draw_series(std::iter::once(Rectangle::new(
            [(lo.max(x0), y.start), (hi.min(x1), y.end)],
            BAND_COLOR.mix(0.22).filled(),
        )))?;
        let label = TextStyle::from((FONT, 13).into_font())
            .color(&NOTE_COLOR)
            .pos(Pos::new(HPos::Left, VPos::Top));
        for (i, c) in self.curves.iter().enumerate() {
            for &f in c.modes_hz.iter().filter(|f| (x0..=x1).contains(*f)) {
                chart.draw_series(DashedLineSeries::new(
                    [(f, y.start), (f, y.end)],
                    3,
                    4,
                    color(i).mix(0.8).stroke_width(1),
                ))?;
                // Each design's labels in their own row, so that close modes stay legible.
                let at = y.end - (y.end - y.start) * (0.01 + 0.035 * i as f64);
                chart.draw_series(std::iter::once(Text::new(
                    format!("{f:.1}"),
                    (f, at),
                    label.clone(),
                )))?;
            }
        }
        // The curves again over the shade, so that it does not pale them.
        for line in &lines {
            for run in &line.points {
                chart.draw_series(LineSeries::new(
                    run.iter().copied(),
                    line.color.stroke_width(line.width),
                ))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::fs;

    use super::super::testing::{PNG_SIGNATURE, TempDir};
    use super::*;

    #[test]
    fn frf_png_and_svg() {
        let dir = TempDir::new("plot", "frf");
        let f: Vec<f64> = (10..=400).map(|i| i as f64 / 10.0).collect();
        let curve = |f0: f64| -> Vec<f64> {
            f.iter()
                .map(|x| 1.0 / ((1.0 - (x / f0).powi(2)).powi(2) + 0.01).sqrt())
                .collect()
        };
        let curves = [
            FrfCurve {
                label: "C0".into(),
                v: curve(15.8),
                modes_hz: vec![1.3, 14.0, 15.8, 25.8],
            },
            FrfCurve {
                label: "C1".into(),
                v: curve(20.4),
                modes_hz: vec![1.3, 14.1, 20.4, 30.0],
            },
        ];
        for name in ["frf.png", "frf.svg"] {
            let path = dir.0.join(name);
            plot_frf(&path, &f, &curves, [5.0, 20.0], "t", &["a note".into()]).unwrap();
            let bytes = fs::read(&path).unwrap();
            assert!(bytes.len() > 1000);
            if name.ends_with("png") {
                assert_eq!(bytes[..8], PNG_SIGNATURE);
            } else {
                let text = String::from_utf8(bytes).unwrap();
                assert!(text.contains("ABS band 5-20 Hz") && text.contains("20.4"));
            }
        }
        assert_eq!(dir.files(), vec!["frf.png", "frf.svg"]);
    }
}
