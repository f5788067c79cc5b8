//! The figures of a design sweep (scatter plots, histograms, heat maps of the criteria), PNG and SVG:
//! what they show and what they share (the designs' axes, which designs are drawn as dots and
//! the legend's marks), one file a figure.

mod criteria_vs_design;
mod heatmap;
mod histograms;
mod r4_vs_compliance;
mod scatter_matrix;

use std::fs;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::axis::{Scale, Ticked, thousands, unit};
use super::frame::{Axes, LegendItem, LegendLayout, LegendMark, LegendRows, mesh_chart, message};
use super::{BLUE, DrawErr, Figure, PlotError, RED, render};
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
    fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let sweep = Sweep::new(fig, grid);
    let mut written = Vec::new();
    for kind in Kind::ALL {
        if kind == Kind::Heatmap && fig.grid.is_none() {
            continue;
        }
        let plot = Plot {
            sweep: &sweep,
            kind,
        };
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{}.{ext}", kind.name()));
            render(&path, &plot)?;
            written.push(path);
        }
    }
    Ok(written)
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
        vec![
            LegendItem::new(Mark::Dot(BLUE), designs),
            LegendItem::new(
                Mark::Dot(RED),
                format!(
                    "non-dominated over {} ({}, all shown)",
                    self.criteria_span(),
                    thousands(self.non_dominated)
                ),
            ),
        ]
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::testing::{PNG_SIGNATURE, Rng, TempDir, file_names};
    use super::*;

    /// The default criteria r1..r5 drawn by a sweep.
    fn defaults() -> Vec<CriterionId> {
        CriterionId::defaults()
    }

    /// `values` of the default criteria as a registry vector, the others NaN.
    fn of_defaults(values: [f64; 5]) -> Criteria {
        let mut c = [f64::NAN; COUNT];
        for (id, v) in defaults().into_iter().zip(values) {
            c[id.index()] = v;
        }
        c
    }

    /// A design with criteria that depend on the stiffnesses over several decades, like the
    /// real ones, and a few exact zeros; `non_dominated` is set by [`mark_front`]. The added
    /// criteria: comfort, road holding and compliance of the same stiffnesses.
    fn synthetic(k: [f64; 5], rng: &mut Rng) -> PlotPoint {
        let l = k.map(|k| (k / 1.4).ln());
        let noise = |rng: &mut Rng| rng.next() - 0.5;
        let mut criteria = [
            10f64.powf(-3.0 + 1.5 * l[0] - 0.8 * l[2] + 0.6 * l[1] + noise(rng)),
            10f64.powf(-2.0 + (l[1] - l[3]).abs() + noise(rng)),
            10f64.powf(-4.0 + 2.0 * l[4].abs() + 0.5 * l[3].abs() + noise(rng)),
            0.5 + 3.0 * (l[0] - 0.3 * l[2] + 0.5 * l[3] - 0.3 * l[1]).tanh().abs()
                + 0.1 * noise(rng),
            10f64.powf(-5.0 + 1.5 * (l[1] + l[4]) + noise(rng)),
        ];
        if rng.next() < 0.01 {
            criteria[0] = 0.0;
        }
        let compliance = 1.0 / k[0] + 0.5 / k[2] + 0.3 / k[3] + 0.02 * rng.next();
        let mut criteria = of_defaults(criteria);
        criteria[CriterionId::COMFORT.index()] = 0.3 + 0.2 * (l[3] - l[1]).tanh().abs();
        criteria[CriterionId::ROAD_HOLDING.index()] = 0.1 + 0.05 * (l[0] + l[4]).abs();
        criteria[CriterionId::COMPLIANCE.index()] = compliance * 1e-6;
        PlotPoint {
            criteria,
            compliance_mm_per_kn: compliance,
            design_kn_per_mm: k,
            non_dominated: false,
        }
    }

    /// Marks the best 2% of the designs by a weighted sum of the log criteria as the
    /// "non-dominated" ones: a stand-in for the real front (quadratic to find), clustered in
    /// the good corners as that is.
    fn mark_front(points: &mut [PlotPoint]) {
        let score = |p: &PlotPoint| -> f64 {
            let r = |c: CriterionId| p.criteria[c.index()];
            defaults()
                .into_iter()
                .map(|c| r(c).max(1e-9).log10())
                .sum::<f64>()
                + 4.0 * r(CriterionId::R4).log10()
        };
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by(|&a, &b| score(&points[a]).total_cmp(&score(&points[b])));
        for &i in &order[..points.len() / 50] {
            points[i].non_dominated = true;
        }
    }

    fn log_uniform(rng: &mut Rng) -> f64 {
        0.14 * 100f64.powf(rng.next())
    }

    fn random_sweep(n: usize) -> Vec<PlotPoint> {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        let mut points: Vec<PlotPoint> = (0..n)
            .map(|_| {
                let k = [0; 5].map(|_| log_uniform(&mut rng));
                synthetic(k, &mut rng)
            })
            .collect();
        mark_front(&mut points);
        points
    }

    /// A grid over k2 and k4 (the others fixed at 1.4 kN/mm), with every 13th design diverged.
    pub(super) fn grid_sweep(n: usize) -> Vec<PlotPoint> {
        let mut rng = Rng(7);
        let at = |i: usize| 0.14 * 100f64.powf(i as f64 / (n - 1) as f64);
        let mut points = Vec::new();
        for j in 0..n {
            for i in 0..n {
                if (i + n * j) % 13 == 5 {
                    continue;
                }
                let k = [1.4, at(i), 1.4, at(j), 1.4];
                points.push(synthetic(k, &mut rng));
            }
        }
        mark_front(&mut points);
        points
    }

    fn check_files(paths: &[PathBuf], label: &str) {
        for path in paths {
            let bytes = fs::read(path).unwrap();
            match path.extension().unwrap().to_str().unwrap() {
                "png" => assert_eq!(bytes[..8], PNG_SIGNATURE, "{}", path.display()),
                _ => {
                    let text = String::from_utf8(bytes).unwrap();
                    assert!(text.contains("<svg"), "{}", path.display());
                    assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
                    assert!(text.contains(label), "{}: no {label:?}", path.display());
                }
            }
        }
    }

    #[test]
    fn random_sweep_writes_every_figure_but_the_heat_map() {
        let dir = TempDir::new("sweep-plots", "random");
        let points = random_sweep(2000);
        let fig = SweepFigures {
            criteria: &defaults(),
            title: "sweeps/synthetic.toml: 2,000 designs (2,000 ok), r4 worst of 3 events",
            points: &points,
            varied: &[0, 1, 2, 3, 4],
            grid: None,
        };
        let paths = write_sweep_figures(&dir.0, &fig).unwrap();
        let expected: Vec<String> = FIGURE_NAMES[..4]
            .iter()
            .flat_map(|n| [format!("{n}.png"), format!("{n}.svg")])
            .collect();
        assert_eq!(file_names(&paths), expected);
        check_files(&paths, "r4 ((m/s²)²)");
        let svg = |name: &str| fs::read_to_string(dir.0.join(name)).unwrap();
        assert!(svg("r4_vs_compliance.svg").contains("longitudinal compliance (mm/kN)"));
        assert!(svg("criteria_vs_design.svg").contains("k3 (kN/mm)"));
        assert!(svg("histograms.svg").contains("r4 ((m/s²)²)"));
        // 2,000 designs fit the budget: nothing is subsampled.
        assert!(!svg("scatter_matrix.svg").contains("designs shown"));
        // The zeros of r1 sit on its log axis's floor, and a note says so.
        assert!(svg("scatter_matrix.svg").contains("zeros included"));
        dir.holds_only(&paths);
    }

    #[test]
    fn grid_sweep_writes_the_heat_map() {
        let dir = TempDir::new("sweep-plots", "grid");
        let points = grid_sweep(40);
        let fig = SweepFigures {
            criteria: &defaults(),
            title: "synthetic grid: k2 × k4",
            points: &points,
            varied: &[1, 3],
            grid: Some([40, 40]),
        };
        let paths = write_sweep_figures(&dir.0, &fig).unwrap();
        assert_eq!(paths.len(), 10);
        assert!(paths.contains(&dir.0.join("heatmap.png")));
        check_files(&paths, "r4 ((m/s²)²)");
        let svg = fs::read_to_string(dir.0.join("heatmap.svg")).unwrap();
        assert!(svg.contains("no design (diverged)"));
        let diverged = (0..1600).filter(|c| c % 13 == 5).count();
        assert!(svg.contains(&format!("{diverged} of 1,600 grid points have no design")));
    }

    #[test]
    fn the_figures_draw_any_criteria_of_the_registry() {
        let dir = TempDir::new("sweep-plots", "added");
        let points = grid_sweep(12);
        let criteria = [
            CriterionId::R4,
            CriterionId::COMFORT,
            CriterionId::ROAD_HOLDING,
            CriterionId::COMPLIANCE,
        ];
        let fig = SweepFigures {
            criteria: &criteria,
            title: "synthetic grid, the added criteria",
            points: &points,
            varied: &[1, 3],
            grid: Some([12, 12]),
        };
        let paths = write_sweep_figures(&dir.0, &fig).unwrap();
        let expected: Vec<String> = FIGURE_NAMES
            .iter()
            .flat_map(|n| [format!("{n}.png"), format!("{n}.svg")])
            .collect();
        assert_eq!(file_names(&paths), expected);
        check_files(&paths, "r4 ((m/s²)²)");
        let svg = |name: &str| fs::read_to_string(dir.0.join(name)).unwrap();
        for name in [
            "scatter_matrix.svg",
            "histograms.svg",
            "criteria_vs_design.svg",
            "heatmap.svg",
        ] {
            let text = svg(name);
            for label in ["road_holding (-)", "compliance (m/N)", "r4 ((m/s²)²)"] {
                assert!(text.contains(label), "{name}: no {label:?}");
            }
            assert!(!text.contains("r1 (deg²)"), "{name} draws r1");
        }
        assert!(svg("scatter_matrix.svg").contains("non-dominated over r4..compliance"));
        // One criterion: no pairs for the scatter matrix, the other figures as usual.
        let fig = SweepFigures {
            criteria: &[CriterionId::COMFORT],
            grid: None,
            ..fig
        };
        write_sweep_figures(&dir.0, &fig).unwrap();
        assert!(svg("scatter_matrix.svg").contains("no pairs"));
        assert!(svg("histograms.svg").contains("comfort ((m/s²)²)"));
    }

    #[test]
    fn six_panels_are_two_rows_of_three() {
        assert_eq!(panel_grid(6), (2, 3));
        assert_eq!(panel_grid(5), (2, 3));
        assert_eq!(panel_grid(9), (3, 3));
        for n in 1..=12 {
            let (r, c) = panel_grid(n);
            assert!(r * c >= n && r * c < n + c, "{n}: {r} x {c}");
        }
    }

    #[test]
    fn bad_requests_are_refused_before_writing() {
        let dir = TempDir::new("sweep-plots", "refuse");
        let points = grid_sweep(4);
        let cases = [
            (&[1, 5][..], None, "varied rod index 5"),
            (&[1, 3, 1][..], None, "k2 is listed twice"),
            (&[1][..], Some([4, 4]), "needs two varied rods"),
            (&[1, 3][..], Some([3, 4]), "distinct values"),
        ];
        for (varied, grid, expected) in cases {
            let fig = SweepFigures {
                criteria: &defaults(),
                title: "bad",
                points: &points,
                varied,
                grid,
            };
            let err = write_sweep_figures(&dir.0.join("out"), &fig).unwrap_err();
            assert!(err.to_string().contains(expected), "{err}");
        }
        let twice = [CriterionId::R1, CriterionId::R4, CriterionId::R1];
        for (criteria, expected) in [
            (&[][..], "no criteria to draw"),
            (&twice[..], "criterion r1 is listed twice"),
        ] {
            let fig = SweepFigures {
                criteria,
                title: "bad",
                points: &points,
                varied: &[1, 3],
                grid: None,
            };
            let err = write_sweep_figures(&dir.0.join("out"), &fig).unwrap_err();
            assert!(err.to_string().contains(expected), "{err}");
        }
        assert!(!dir.0.join("out").exists());
    }

    #[test]
    fn no_designs_say_so() {
        let dir = TempDir::new("sweep-plots", "empty");
        for grid in [None, Some([8, 8])] {
            let fig = SweepFigures {
                criteria: &defaults(),
                title: "empty sweep",
                points: &[],
                varied: &[0, 2],
                grid,
            };
            let paths = write_sweep_figures(&dir.0, &fig).unwrap();
            assert_eq!(paths.len(), if grid.is_some() { 10 } else { 8 });
            check_files(&paths, "no designs");
        }
    }

    #[test]
    fn odd_input_is_drawn_without_panicking() {
        let dir = TempDir::new("sweep-plots", "odd");
        let mut points = grid_sweep(6);
        points[0].criteria = of_defaults([f64::NAN, f64::INFINITY, -1.0, f64::NEG_INFINITY, 0.0]);
        points[1].compliance_mm_per_kn = f64::NAN;
        points[2].design_kn_per_mm[1] = f64::INFINITY;
        for (varied, grid) in [
            (&[1usize, 3][..], Some([6, 6])),
            (&[3][..], None),
            (&[][..], None),
        ] {
            for n in [1, 2, points.len()] {
                let fig = SweepFigures {
                    criteria: &defaults(),
                    title: "odd",
                    points: &points[..n],
                    varied,
                    grid,
                };
                let paths = write_sweep_figures(&dir.0, &fig).unwrap();
                check_files(&paths, "odd");
            }
        }
        let text = fs::read_to_string(dir.0.join("criteria_vs_design.svg")).unwrap();
        assert!(text.contains("no rod varies"));
    }

    #[test]
    fn subsample_keeps_every_non_dominated_design() {
        let mut points = random_sweep(20_000);
        let front: Vec<usize> = (0..points.len())
            .filter(|&i| points[i].non_dominated)
            .collect();
        assert!(front.len() > 100);
        let shown = subsample(&points, MAX_SHOWN);
        let (dominated, rest) = shown.indices.split_at(shown.dominated);
        assert_eq!(rest, &front[..]);
        assert_eq!(shown.indices.len(), MAX_SHOWN);
        assert!(dominated.iter().all(|&i| !points[i].non_dominated));
        // Evenly strided: from the start to near the end.
        assert_eq!(
            Some(dominated[0]),
            (0..).find(|&i| !points[i].non_dominated)
        );
        assert!(dominated[dominated.len() - 1] > 19_900);
        assert_eq!(subsample(&points, MAX_SHOWN), shown, "deterministic");
        // A huge front is kept whole, with half the budget of ordinary designs for context.
        for p in points.iter_mut().take(5000) {
            p.non_dominated = true;
        }
        let shown = subsample(&points, MAX_SHOWN);
        assert_eq!(shown.dominated, MAX_SHOWN / 2);
        let front = points.iter().filter(|p| p.non_dominated).count();
        assert_eq!(shown.indices.len() - shown.dominated, front);
        // Few designs: all of them.
        let few = random_sweep(300);
        assert_eq!(subsample(&few, MAX_SHOWN).indices.len(), 300);
    }
}
