//! The figures of a design sweep (scatter plots, histograms, heat maps of the criteria), PNG and SVG:
//! what they show and what they share (the designs' axes, which designs are drawn as dots and
//! the legend's marks), one file a figure.

mod criteria_vs_design;
mod heatmap;
mod histograms;
mod r4_vs_compliance;
mod scatter_matrix;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{Scale, Ticked, thousands, unit};
use super::frame::{Axes, LegendItem, LegendLayout, LegendMark, LegendRows, mesh_chart, message};
use super::{BLUE, DrawErr, Figure, PlotError, RED, write_figures};
use crate::model::criteria::{COUNT, Criteria, CriterionId};
use heatmap::{Grid, ring};

/// One evaluated design as the sweep figures see it (diverged designs are never passed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotPoint {
    /// Every criterion of the registry, by [`CriterionId::index`], in its unit; those drawn
    /// finite and >= 0 (may be 0 or tiny), the others may be NaN.
    pub criteria: Criteria,
    /// Static longitudinal compliance, mm/kN (> 0).
    pub compliance_mm_per_kn: f64,
    /// k1..k5, kN/mm.
    pub design_kn_per_mm: [f64; 5],
    /// Member of the non-dominated set over the criteria drawn.
    pub non_dominated: bool,
}

/// What the sweep figures show.
#[derive(Clone, Copy, Debug)]
pub struct SweepFigures<'a> {
    /// Heads every figure, e.g. "sweeps/global.toml: 65,536 designs".
    pub title: &'a str,
    /// The criteria drawn, in order (a sweep's: the defaults, r1..r5); the points'
    /// `non_dominated` is over them.
    pub criteria: &'a [CriterionId],
    pub points: &'a [PlotPoint],
    /// Which rods vary (0-based indices into k1..k5); the others are fixed.
    pub varied: &'a [usize],
    /// For a 2-variable grid sweep: the points per axis of `varied[0]` and `varied[1]`; the
    /// heat map is drawn only then.
    pub grid: Option<[usize; 2]>,
    /// The baseline C0, marked on every figure where given (its `non_dominated` unused).
    pub c0: Option<PlotPoint>,
}

/// Most designs drawn in one scatter panel: an evenly strided subsample of the dominated ones,
/// then every non-dominated one on top (even past this number); at least half of it stays for
/// dominated designs, for context.
pub const MAX_SHOWN: usize = 4000;

/// Most dots in one figure: a figure of many panels draws fewer than [`MAX_SHOWN`] in each,
/// which keeps its SVG to a few MB (about 90 bytes a dot).
pub const MAX_DOTS: usize = 40_000;

/// The figures, in the order they are written; each is `NAME.png` and `NAME.svg`.
pub const FIGURE_NAMES: [&str; 5] = [
    "scatter_matrix",
    "histograms",
    "r4_vs_compliance",
    "criteria_vs_design",
    "heatmap",
];

/// Writes every figure into `dir` (created if missing) as `NAME.png` and `NAME.svg`, `NAME`
/// from [`FIGURE_NAMES`] (the heat map only when `fig.grid` is given), and returns the paths
/// written. With no designs, each figure says so. Bad `varied` indices, or a grid that the
/// designs do not fit, are refused before anything is written.
pub fn write_sweep_figures(dir: &Path, fig: &SweepFigures) -> Result<Vec<PathBuf>, PlotError> {
    let refuse = |message: String| PlotError::Draw {
        path: dir.to_path_buf(),
        message,
    };
    if fig.criteria.is_empty() {
        return Err(refuse("no criteria to draw".into()));
    }
    if let Some(i) = (1..fig.criteria.len()).find(|&i| fig.criteria[..i].contains(&fig.criteria[i]))
    {
        return Err(refuse(format!(
            "criterion {} is listed twice among those drawn",
            fig.criteria[i]
        )));
    }
    if let Some(&k) = fig.varied.iter().find(|&&k| k >= 5) {
        return Err(refuse(format!(
            "varied rod index {k} is out of range (k1..k5 are 0..=4)"
        )));
    }
    if let Some(i) = (1..fig.varied.len()).find(|&i| fig.varied[..i].contains(&fig.varied[i])) {
        return Err(refuse(format!(
            "rod k{} is listed twice among the varied ones",
            fig.varied[i] + 1
        )));
    }
    let grid = match fig.grid {
        None => None,
        Some(size) => {
            let [a, b] = match fig.varied {
                [a, b, ..] => [*a, *b],
                _ => {
                    return Err(refuse(format!(
                        "a grid sweep needs two varied rods, got {}",
                        fig.varied.len()
                    )));
                }
            };
            Some(Grid::build(fig.points, [a, b], size).map_err(refuse)?)
        }
    };
    let sweep = Sweep::new(fig, grid);
    let plots = Kind::ALL
        .into_iter()
        .filter(|&kind| kind != Kind::Heatmap || fig.grid.is_some())
        .map(|kind| {
            let plot = Plot {
                sweep: &sweep,
                kind,
            };
            (kind.name(), plot)
        });
    write_figures(dir, plots)
}

/// The figures of one event of several ([`write_event_figures`]): those of r4 on it.
pub const EVENT_FIGURE_NAMES: [&str; 2] = ["r4_vs_compliance", "histograms"];

/// Writes the figures of one event of a sweep over several into `dir`: r4 against the
/// compliance and the histograms, over that event's rows, as `NAME.png` and `NAME.svg`
/// (`NAME` from [`EVENT_FIGURE_NAMES`]); returns the paths written.
pub fn write_event_figures(dir: &Path, fig: &SweepFigures) -> Result<Vec<PathBuf>, PlotError> {
    let sweep = Sweep::new(fig, None);
    let plots = [Kind::R4VsCompliance, Kind::Histograms].map(|kind| {
        let plot = Plot {
            sweep: &sweep,
            kind,
        };
        (kind.name(), plot)
    });
    write_figures(dir, plots)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    ScatterMatrix,
    Histograms,
    R4VsCompliance,
    CriteriaVsDesign,
    Heatmap,
}

impl Kind {
    const ALL: [Kind; 5] = [
        Kind::ScatterMatrix,
        Kind::Histograms,
        Kind::R4VsCompliance,
        Kind::CriteriaVsDesign,
        Kind::Heatmap,
    ];

    fn name(self) -> &'static str {
        FIGURE_NAMES[self as usize]
    }

    fn caption(self) -> &'static str {
        match self {
            Kind::ScatterMatrix => "criteria pairwise",
            Kind::Histograms => "distributions of the criteria and the compliance",
            Kind::R4VsCompliance => "r4 against longitudinal compliance",
            Kind::CriteriaVsDesign => "criteria against the varied stiffnesses",
            Kind::Heatmap => "criteria over the grid",
        }
    }
}

/// A quantity that a figure puts on an axis or a colour scale.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Quantity {
    Criterion(CriterionId),
    Compliance,
    /// k1..k5 (0-based).
    Stiffness(usize),
}

impl Quantity {
    fn of(self, p: &PlotPoint) -> f64 {
        match self {
            Quantity::Criterion(c) => p.criteria[c.index()],
            Quantity::Compliance => p.compliance_mm_per_kn,
            Quantity::Stiffness(i) => p.design_kn_per_mm[i],
        }
    }

    fn name(self) -> String {
        match self {
            Quantity::Criterion(c) => c.to_string(),
            Quantity::Compliance => "compliance".to_string(),
            Quantity::Stiffness(i) => format!("k{}", i + 1),
        }
    }

    /// Axis label with units.
    fn label(self) -> String {
        match self {
            Quantity::Criterion(c) => format!("{c} ({})", unit(c.entry().unit)),
            Quantity::Compliance => "longitudinal compliance (mm/kN)".to_string(),
            Quantity::Stiffness(i) => format!("k{} (kN/mm)", i + 1),
        }
    }
}

/// Rows and columns of a figure of `panels` panels of about the same width and height: two
/// rows of three for six.
fn panel_grid(panels: usize) -> (usize, usize) {
    let rows = (1..).find(|&r| 3 * r * r >= 2 * panels).unwrap_or(1);
    (rows, panels.div_ceil(rows).max(1))
}

/// The designs a figure draws as dots.
#[derive(Debug, PartialEq)]
struct Shown {
    /// Indices into the points: the dominated designs first, then the non-dominated ones
    /// (drawn last, so on top).
    indices: Vec<usize>,
    /// How many of `indices` are dominated designs.
    dominated: usize,
}

/// An evenly strided subsample of the dominated designs, then every non-dominated one, about
/// `budget` in all (see [`MAX_SHOWN`]). Deterministic: the same sweep shows the same designs.
fn subsample(points: &[PlotPoint], budget: usize) -> Shown {
    let (front, dominated): (Vec<usize>, Vec<usize>) =
        (0..points.len()).partition(|&i| points[i].non_dominated);
    let room = budget.saturating_sub(front.len()).max(budget / 2);
    let mut indices: Vec<usize> = if dominated.len() > room {
        (0..room)
            .map(|i| dominated[i * dominated.len() / room])
            .collect()
    } else {
        dominated
    };
    let n_dominated = indices.len();
    indices.extend(front);
    Shown {
        indices,
        dominated: n_dominated,
    }
}

/// The designs and everything fitted to them once, shared by all the figures.
struct Sweep<'a> {
    fig: &'a SweepFigures<'a>,
    /// Axes of every criterion of the registry, fitted to all the designs.
    criteria: [Scale; COUNT],
    compliance: Scale,
    /// Axes of k1..k5 (always log).
    stiffness: [Scale; 5],
    non_dominated: usize,
    grid: Option<Grid>,
}

/// Fraction of the span left free at each end of a scatter axis.
const PAD: f64 = 0.04;

impl<'a> Sweep<'a> {
    fn new(fig: &'a SweepFigures<'a>, grid: Option<Grid>) -> Sweep<'a> {
        let points = fig.points;
        let fit =
            |q: Quantity, force_log| Scale::fit(points.iter().map(|p| q.of(p)), force_log, PAD);
        Sweep {
            fig,
            criteria: CriterionId::ALL.map(|c| fit(Quantity::Criterion(c), false)),
            compliance: fit(Quantity::Compliance, false),
            stiffness: [0, 1, 2, 3, 4].map(|i| fit(Quantity::Stiffness(i), true)),
            non_dominated: points.iter().filter(|p| p.non_dominated).count(),
            grid,
        }
    }

    fn scale(&self, q: Quantity) -> &Scale {
        match q {
            Quantity::Criterion(c) => &self.criteria[c.index()],
            Quantity::Compliance => &self.compliance,
            Quantity::Stiffness(i) => &self.stiffness[i],
        }
    }

    /// The figure's title; it says how many designs it shows where that is not all.
    fn title(&self, kind: Kind, shown: Option<&Shown>) -> String {
        let total = self.fig.points.len();
        let mut title = format!("{} — {}", self.fig.title, kind.caption());
        if let Some(shown) = shown.filter(|s| s.indices.len() < total) {
            title += &format!(
                " ({} of {} designs shown)",
                thousands(shown.indices.len()),
                thousands(total)
            );
        }
        title
    }

    /// The legend of the figures that draw designs as dots.
    fn dot_legend(&self, shown: &Shown) -> Vec<LegendItem<Mark>> {
        let dominated = self.fig.points.len() - self.non_dominated;
        let designs = if shown.dominated < dominated {
            format!(
                "dominated designs ({} of {} shown, evenly strided)",
                thousands(shown.dominated),
                thousands(dominated)
            )
        } else {
            format!("dominated designs ({})", thousands(dominated))
        };
        let mut items = vec![
            LegendItem::new(Mark::Dot(BLUE), designs),
            LegendItem::new(
                Mark::Dot(RED),
                format!(
                    "non-dominated over {} ({}, all shown)",
                    self.criteria_span(),
                    thousands(self.non_dominated)
                ),
            ),
        ];
        items.extend(self.c0_legend());
        items
    }

    /// The legend's item of C0, where it is marked.
    fn c0_legend(&self) -> Option<LegendItem<Mark>> {
        self.fig
            .c0
            .map(|_| LegendItem::new(Mark::C0, "C0, the baseline"))
    }

    fn clamp_notes(&self, quantities: &[Quantity]) -> Vec<String> {
        quantities
            .iter()
            .filter_map(|&q| self.scale(q).clamp_note(&q.name()))
            .collect()
    }

    /// The criteria drawn, as quantities.
    fn drawn(&self) -> Vec<Quantity> {
        self.fig
            .criteria
            .iter()
            .map(|&c| Quantity::Criterion(c))
            .collect()
    }

    /// `first..last` of the criteria drawn (`r1..r5`), or the one drawn.
    fn criteria_span(&self) -> String {
        let c = self.fig.criteria;
        match c {
            [] => String::new(),
            [one] => one.to_string(),
            [first, .., last] => format!("{first}..{last}"),
        }
    }

    fn varied(&self) -> Vec<Quantity> {
        self.fig
            .varied
            .iter()
            .map(|&k| Quantity::Stiffness(k))
            .collect()
    }
}

/// One figure of one sweep.
struct Plot<'a> {
    sweep: &'a Sweep<'a>,
    kind: Kind,
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let (s, kind) = (self.sweep, self.kind);
        if s.fig.points.is_empty() {
            return message(root, &s.title(kind, None), "no designs");
        }
        // The designs that a figure of `panels` dot panels draws, and its title.
        let dots = |panels: usize| {
            let shown = subsample(s.fig.points, (MAX_DOTS / panels).min(MAX_SHOWN));
            let title = s.title(kind, Some(&shown));
            (shown, title)
        };
        match kind {
            Kind::ScatterMatrix if s.fig.criteria.len() < 2 => {
                message(root, &s.title(kind, None), "one criterion drawn: no pairs")
            }
            Kind::ScatterMatrix => {
                let n = s.fig.criteria.len();
                let (shown, title) = dots(n * (n - 1) / 2);
                scatter_matrix::scatter_matrix(root, s, &shown, &title)
            }
            Kind::Histograms => histograms::histograms(root, s, &s.title(kind, None)),
            Kind::R4VsCompliance => {
                let (shown, title) = dots(1);
                r4_vs_compliance::r4_vs_compliance(root, s, &shown, &title)
            }
            Kind::CriteriaVsDesign if s.fig.varied.is_empty() => {
                message(root, &s.title(kind, None), "no rod varies in this sweep")
            }
            Kind::CriteriaVsDesign => {
                let (shown, title) = dots(s.fig.criteria.len() * s.fig.varied.len());
                criteria_vs_design::criteria_vs_design(root, s, &shown, &title)
            }
            Kind::Heatmap => match &s.grid {
                Some(grid) => heatmap::heatmap(root, s, grid, &s.title(kind, None)),
                None => message(root, &s.title(kind, None), "not a grid sweep"),
            },
        }
    }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Ticked, Ticked>>;

/// How one panel's axes look. Panels of one figure share label-area sizes, so that their plot
/// areas line up whether or not they carry the axis descriptions.
struct PanelAxes<'a> {
    x: &'a Scale,
    y: &'a Scale,
    x_desc: Option<&'a str>,
    y_desc: Option<&'a str>,
    x_area: u32,
    y_area: u32,
    tick_font: u32,
}

/// A panel's chart with its mesh drawn, ready for series.
fn panel_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    axes: &PanelAxes,
) -> Result<Chart<'a, DB>, DrawErr> {
    let x_label = |a: &f64| axes.x.label(*a);
    mesh_chart(
        area,
        axes.x.coord(),
        &x_label,
        axes.y,
        &Axes {
            caption: None,
            x_desc: axes.x_desc,
            y_desc: axes.y_desc,
            x_area: axes.x_area,
            y_area: axes.y_area,
            tick_font: axes.tick_font,
            x_mesh: true,
            margin: [4, 14],
        },
    )
}

/// How a sweep figure's legend marks an item.
#[derive(Clone, Copy)]
enum Mark {
    Dot(RGBColor),
    Square(RGBColor),
    /// The heat map's mark of a panel's lowest value (see [`ring`]).
    Ring,
    /// C0's mark (see [`c0_square`]).
    C0,
}

/// C0's colour on the sweep figures.
const C0_COLOR: RGBColor = RGBColor(255, 127, 14);

/// C0's mark: an orange square edged in black, centred on `at` (pixels).
fn c0_square<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    at: (i32, i32),
) -> Result<(), DrawErr> {
    let (x, y) = at;
    area.draw(&Rectangle::new(
        [(x - 6, y - 6), (x + 6, y + 6)],
        C0_COLOR.filled(),
    ))?;
    area.draw(&Rectangle::new(
        [(x - 6, y - 6), (x + 6, y + 6)],
        BLACK.stroke_width(2),
    ))?;
    Ok(())
}

impl LegendMark for Mark {
    const LAYOUT: LegendLayout = LegendLayout {
        mark: 18,
        gap: 36,
        rows: LegendRows::One(26),
    };

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: i32,
        y: i32,
    ) -> Result<(), DrawErr> {
        match *self {
            Mark::Dot(color) => area.draw(&Circle::new((x + 6, y), 5, color.filled()))?,
            Mark::Square(color) => area.draw(&Rectangle::new(
                [(x, y - 6), (x + 12, y + 6)],
                color.filled(),
            ))?,
            Mark::Ring => {
                for circle in ring((x + 6, y)) {
                    area.draw(&circle)?;
                }
            }
            Mark::C0 => c0_square(area, (x + 6, y))?,
        }
        Ok(())
    }
}

/// The `shown` designs as dots of `y` against `x`; `radius` (pixels) of the dominated ones,
/// the non-dominated ones half a pixel larger.
fn dots<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    s: &Sweep,
    shown: &Shown,
    [x, y]: [Quantity; 2],
    radius: f64,
) -> Result<(), DrawErr> {
    let (sx, sy) = (s.scale(x), s.scale(y));
    let (dominated, front) = shown.indices.split_at(shown.dominated);
    let styles = [
        (BLUE.mix(0.35).filled(), radius),
        (RED.mix(0.8).filled(), radius + 0.5),
    ];
    for (indices, (style, r)) in [dominated, front].into_iter().zip(styles) {
        chart.draw_series(indices.iter().filter_map(|&i| {
            let p = &s.fig.points[i];
            let at = (sx.axis(x.of(p))?, sy.axis(y.of(p))?);
            Some(Circle::new(at, r, style))
        }))?;
    }
    c0_mark(chart, s, [x, y])
}

/// C0 on a panel of `y` against `x`, on top of the designs, where it is given and inside the
/// panel's axes.
fn c0_mark<DB: DrawingBackend>(
    chart: &mut Chart<DB>,
    s: &Sweep,
    [x, y]: [Quantity; 2],
) -> Result<(), DrawErr> {
    let Some(c0) = &s.fig.c0 else {
        return Ok(());
    };
    let (Some(ax), Some(ay)) = (s.scale(x).axis(x.of(c0)), s.scale(y).axis(y.of(c0))) else {
        return Ok(());
    };
    let (ax0, ax1) = (s.scale(x).lo, s.scale(x).hi);
    let (ay0, ay1) = (s.scale(y).lo, s.scale(y).hi);
    if !(ax0..=ax1).contains(&ax) || !(ay0..=ay1).contains(&ay) {
        return Ok(());
    }
    let square = [(-6, -6), (6, 6)];
    chart.draw_series(std::iter::once(
        EmptyElement::at((ax, ay))
            + Rectangle::new(square, C0_COLOR.filled())
            + Rectangle::new(square, BLACK.stroke_width(2)),
    ))?;
    Ok(())
}

#[cfg(test)]
mod tests;
