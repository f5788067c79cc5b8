//! The K&C chart (MODEL.md section 3): each criterion's response, for every design given,
//! against its recommended range and target, one panel a criterion; the longitudinal
//! compliance of each design in the notes.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::frame::{LegendItem, LegendLayout, LegendMark, frame};
use super::{BLUE, DrawErr, FONT, Figure, PlotError, RED, render};

/// One K&C criterion: its name, what it is, its recommended range and target, deg.
pub struct KcCriterion {
    pub name: String,
    pub describe: String,
    pub range_deg: [f64; 2],
    pub target_deg: f64,
}

/// One design's K&C responses, deg, in the criteria's order, and its longitudinal compliance.
pub struct KcDesign {
    pub label: String,
    pub response_deg: Vec<f64>,
    pub compliance_mm_per_kn: f64,
}

/// The designs' colours in order: C0's, C1's (those of the optimize figures), then more.
const COLORS: [RGBColor; 3] = [BLUE, RED, RGBColor(44, 160, 44)];
const RANGE_COLOR: RGBColor = RGBColor(160, 210, 160);
const TARGET_COLOR: RGBColor = RGBColor(60, 120, 60);

fn color(i: usize) -> RGBColor {
    COLORS[i % COLORS.len()]
}

/// The K&C chart of `designs` over `criteria`, titled `title`.
pub fn plot_kc(
    path: &Path,
    criteria: &[KcCriterion],
    designs: &[KcDesign],
    title: &str,
) -> Result<(), PlotError> {
    render(
        path,
        &KcChart {
            criteria,
            designs,
            title,
        },
    )
}

struct KcChart<'a> {
    criteria: &'a [KcCriterion],
    designs: &'a [KcDesign],
    title: &'a str,
}

#[derive(Clone, Copy)]
enum Mark {
    Range,
    Target,
    Design(RGBColor),
}

impl LegendMark for Mark {
    const LAYOUT: LegendLayout = LegendLayout::WRAPPED;

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: i32,
        y: i32,
    ) -> Result<(), DrawErr> {
        match *self {
            Mark::Range => area.draw(&Rectangle::new(
                [(x, y - 7), (x + 22, y + 7)],
                RANGE_COLOR.filled(),
            ))?,
            Mark::Target => {
                for dash in [x, x + 9, x + 18] {
                    area.draw(&PathElement::new(
                        [(dash, y), (dash + 5, y)],
                        TARGET_COLOR.stroke_width(2),
                    ))?;
                }
            }
            Mark::Design(c) => area.draw(&Circle::new((x + 11, y), 6, c.filled()))?,
        }
        Ok(())
    }
}

impl Figure for KcChart<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let mut legend = vec![
            LegendItem::new(Mark::Range, "recommended range"),
            LegendItem::new(Mark::Target, "target (its middle)"),
        ];
        for (i, d) in self.designs.iter().enumerate() {
            legend.push(LegendItem::new(Mark::Design(color(i)), d.label.clone()));
        }
        let notes: Vec<String> = self
            .designs
            .iter()
            .map(|d| {
                let inside = self
                    .criteria
                    .iter()
                    .zip(&d.response_deg)
                    .filter(|(c, r)| inside(c, **r))
                    .count();
                format!(
                    "{}: {inside} of {} responses in range; longitudinal compliance q_x/f_x (M2) {:.4} mm/kN",
                    d.label,
                    self.criteria.len(),
                    d.compliance_mm_per_kn
                )
            })
            .collect();
        let body = frame(root, self.title, &legend, &notes)?;
        let cols = self.criteria.len().div_ceil(2).max(1);
        let panels = body.split_evenly((2, cols));
        for (i, (c, area)) in self.criteria.iter().zip(&panels).enumerate() {
            self.panel(area, i, c)?;
        }
        Ok(())
    }
}

/// A tick's label: three decimals at most, no "-0".
fn tick(v: &f64) -> String {
    let text = format!("{v:.3}");
    let text = text.trim_end_matches('0').trim_end_matches('.');
    match text {
        "-0" | "" => "0".into(),
        t => t.into(),
    }
}

fn inside(c: &KcCriterion, r: f64) -> bool {
    r >= c.range_deg[0] && r <= c.range_deg[1]
}

impl KcChart<'_> {
    /// Criterion `i`'s panel: the range as a band, the target dashed, each design a dot with
    /// its value.
    fn panel<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        i: usize,
        c: &KcCriterion,
    ) -> Result<(), DrawErr> {
        let values: Vec<f64> = self
            .designs
            .iter()
            .filter_map(|d| d.response_deg.get(i).copied())
            .filter(|v| v.is_finite())
            .collect();
        let (lo, hi) = values
            .iter()
            .chain(&c.range_deg)
            .fold((0.0f64, 0.0f64), |(lo, hi), &v| (lo.min(v), hi.max(v)));
        let pad = 0.12 * (hi - lo).max(1e-6);
        let caption = format!("{} {}", c.name, c.describe);
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, 18))
            .margin(12)
            .margin_right(24)
            .x_label_area_size(10)
            .y_label_area_size(80)
            .build_cartesian_2d(0.0..1.0, (lo - pad)..(hi + pad))?;
        chart
            .configure_mesh()
            .disable_x_mesh()
            .disable_x_axis()
            .y_desc("response (deg)")
            .y_label_formatter(&tick)
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 16))
            .bold_line_style(RGBColor(215, 215, 215))
            .light_line_style(RGBColor(240, 240, 240))
            .draw()?;
        chart.draw_series(std::iter::once(Rectangle::new(
            [(0.0, c.range_deg[0]), (1.0, c.range_deg[1])],
            RANGE_COLOR.mix(0.55).filled(),
        )))?;
        chart.draw_series(DashedLineSeries::new(
            [(0.0, c.target_deg), (1.0, c.target_deg)],
            8,
            5,
            TARGET_COLOR.stroke_width(2),
        ))?;
        chart.draw_series(LineSeries::new(
            [(0.0, 0.0), (1.0, 0.0)],
            BLACK.mix(0.55).stroke_width(1),
        ))?;
        let m = self.designs.len() as f64;
        let style = TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
        for (j, d) in self.designs.iter().enumerate() {
            let Some(&v) = d.response_deg.get(i) else {
                continue;
            };
            if !v.is_finite() {
                continue;
            }
            let x = (j as f64 + 0.6) / (m + 0.4);
            chart.draw_series(std::iter::once(Circle::new((x, v), 7, color(j).filled())))?;
            let text = format!("{v:+.4}° {}", if inside(c, v) { "in" } else { "out" });
            chart.draw_series(std::iter::once(Text::new(
                text,
                (x + 0.04, v),
                style.clone().color(&color(j)),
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

    fn criteria() -> Vec<KcCriterion> {
        [
            ("r1", -0.1, 0.0),
            ("r2", 0.0, 0.15),
            ("r3", -0.05, 0.0),
            ("r5", -0.3, 0.0),
        ]
        .into_iter()
        .map(|(n, lo, hi)| KcCriterion {
            name: n.into(),
            describe: "compliance steer".into(),
            range_deg: [lo, hi],
            target_deg: 0.5 * (lo + hi),
        })
        .collect()
    }

    #[test]
    fn ticks_have_no_negative_zero() {
        assert_eq!(tick(&-0.0000001), "0");
        assert_eq!(tick(&0.0), "0");
        assert_eq!(tick(&-0.05), "-0.05");
        assert_eq!(tick(&0.15), "0.15");
        assert_eq!(tick(&1.0), "1");
    }

    #[test]
    fn kc_png_and_svg_show_each_design_and_whether_it_is_in_range() {
        let dir = TempDir::new("plot", "kc");
        let designs = [
            KcDesign {
                label: "C0".into(),
                response_deg: vec![0.1542, 0.0255, -0.0837, -0.3110],
                compliance_mm_per_kn: 0.936,
            },
            KcDesign {
                label: "C1".into(),
                response_deg: vec![-0.03, 0.05, -0.02, -0.15],
                compliance_mm_per_kn: 0.5,
            },
        ];
        let png = dir.0.join("kc.png");
        plot_kc(&png, &criteria(), &designs, "K&C").unwrap();
        let bytes = fs::read(&png).unwrap();
        assert_eq!(bytes[..8], PNG_SIGNATURE);
        assert!(bytes.len() > 10_000, "{}", bytes.len());
        let svg = dir.0.join("kc.svg");
        plot_kc(&svg, &criteria(), &designs, "K&C").unwrap();
        let text = fs::read_to_string(&svg).unwrap();
        for needle in [
            "+0.1542° out",
            "+0.0255° in",
            "-0.0300° in",
            "C0: 1 of 4 responses in range",
            "C1: 4 of 4 responses in range",
            "0.9360 mm/kN",
            "recommended range",
        ] {
            assert!(text.contains(needle), "{needle}");
        }
    }
}
