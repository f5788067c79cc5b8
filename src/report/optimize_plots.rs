//! The figures of an optimization run (stiffnesses, criteria, non-dominated set, convergence), PNG and SVG.

use std::fs;
use std::ops::Range;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::element::ComposedElement;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::plot::{BLUE, DrawErr, FONT, Figure, PlotError, RED, range, render};
use super::sweep_plots::{Scale, Ticked, fmt_value, thousands, titled};

/// One method's progress, one entry per generation (batch of evaluations), in order; the four
/// series have the same length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Convergence {
    /// The method's name as the legend shows it, e.g. "cmaes".
    pub method: String,
    /// Evaluations so far (cumulative) after each generation.
    pub evaluations: Vec<u64>,
    /// The lowest goal-attainment factor gamma = max_i (r_i / r_i(C0) - g_i) / w_i so far
    /// (dimensionless; may be negative or above 1).
    pub best_gamma: Vec<f64>,
    /// Hypervolume of the non-dominated set so far, in normalized criteria r_i / r_i(C0) with
    /// the reference point C0 = (1, .., 1): the fraction of C0's unit box it dominates, in [0, 1].
    pub hypervolume: Vec<f64>,
    /// Wall-clock seconds since the method started.
    pub seconds: Vec<f64>,
}

/// What the optimization figures show.
#[derive(Clone, Copy, Debug)]
pub struct OptimizeFigures<'a> {
    /// Heads every figure, e.g. "scenarios/paper.toml: cmaes, 4,000 evaluations".
    pub title: &'a str,
    /// The baseline design C0, k1..k5 in kN/mm.
    pub c0_kn_per_mm: [f64; 5],
    /// The optimum C1, k1..k5 in kN/mm.
    pub c1_kn_per_mm: [f64; 5],
    /// The search box of every k, [lower, upper] in kN/mm (0 < lower < upper).
    pub bounds_kn_per_mm: [f64; 2],
    /// Names of the criteria shown, e.g. `["r1", "r2", "r3", "r4", "r5"]`: 1 to
    /// [`MAX_CRITERIA`] of them (the front needs 2 for a panel).
    pub criteria: &'a [&'a str],
    /// r_i(C1) / r_i(C0) for those criteria, in their order (1 = as good as C0; may be > 1).
    pub c1_relative: &'a [f64],
    /// An optional second set of relative values drawn beside C1's, with its legend name,
    /// e.g. `("paper", &[0.2, 0.3, 0.7, 0.8, 1.1])`.
    pub reference: Option<(&'a str, &'a [f64])>,
    /// The non-dominated set found, in normalized criteria r_i / r_i(C0) (same order), one
    /// row per design.
    pub front: &'a [Vec<f64>],
    /// C1's normalized criteria (C0's are all 1).
    pub c1_point: &'a [f64],
    /// One per method: one for a normal run, several for a comparison on one budget.
    pub convergence: &'a [Convergence],
}

/// The figures, in the order they are written; each is `NAME.png` and `NAME.svg`.
pub const FIGURE_NAMES: [&str; 4] = ["stiffness", "criteria", "front", "convergence"];

/// Most criteria a run shows: r1..r5 and the longitudinal compliance.
pub const MAX_CRITERIA: usize = 6;

/// Most designs of the non-dominated set drawn in one panel of the front: an evenly strided
/// subsample of a larger set (the same designs in every panel).
pub const MAX_SHOWN: usize = 4000;

/// Fraction of the span left free at each end of a front panel's axes, so that the markers of
/// C0 and C1 at the ends of a small set stay clear of the axes.
const FRONT_PAD: f64 = 0.08;

/// A quantity spanning more than this many decades gets a log axis.
const LOG_DECADES: f64 = 1.5;

/// Writes every figure of [`FIGURE_NAMES`] into `dir` (created if missing) as `NAME.png` and
/// `NAME.svg` and returns the paths written. Input whose lengths do not fit together (the
/// criteria and their values, a front row, a method's series) or a bad search box is refused
/// before anything is written.
pub fn write_optimize_figures(
    dir: &Path,
    fig: &OptimizeFigures,
) -> Result<Vec<PathBuf>, PlotError> {
    check(fig).map_err(|message| PlotError::Draw {
        path: dir.to_path_buf(),
        message,
    })?;
    fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    for kind in Kind::ALL {
        let plot = Plot { fig, kind };
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{}.{ext}", kind.name()));
            render(&path, &plot)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// Why `fig` cannot be drawn, if it cannot.
fn check(fig: &OptimizeFigures) -> Result<(), String> {
    let n = fig.criteria.len();
    if !(1..=MAX_CRITERIA).contains(&n) {
        return Err(format!(
            "{n} criteria given: 1 to {MAX_CRITERIA} can be drawn"
        ));
    }
    let same = |what: &str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(format!("{what} has {len} values for {n} criteria"))
        }
    };
    same("c1_relative", fig.c1_relative.len())?;
    same("c1_point", fig.c1_point.len())?;
    if let Some((name, values)) = fig.reference {
        same(&format!("the reference {name:?}"), values.len())?;
    }
    if let Some((i, row)) = fig.front.iter().enumerate().find(|(_, r)| r.len() != n) {
        same(&format!("row {i} of the front"), row.len())?;
    }
    let [lo, hi] = fig.bounds_kn_per_mm;
    if !(lo.is_finite() && hi.is_finite() && 0.0 < lo && lo < hi) {
        return Err(format!(
            "the search box {lo}..{hi} kN/mm is not 0 < lower < upper"
        ));
    }
    for c in fig.convergence {
        let lens = [
            c.evaluations.len(),
            c.best_gamma.len(),
            c.hypervolume.len(),
            c.seconds.len(),
        ];
        if lens.iter().any(|&l| l != lens[0]) {
            return Err(format!(
                "the convergence of {:?} has {} evaluations, {} best_gamma, {} hypervolume and {} seconds entries (one per generation each)",
                c.method, lens[0], lens[1], lens[2], lens[3]
            ));
        }
    }
    Ok(())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Stiffness,
    Criteria,
    Front,
    Convergence,
}

impl Kind {
    const ALL: [Kind; 4] = [
        Kind::Stiffness,
        Kind::Criteria,
        Kind::Front,
        Kind::Convergence,
    ];

    fn name(self) -> &'static str {
        FIGURE_NAMES[self as usize]
    }

    fn caption(self) -> &'static str {
        match self {
            Kind::Stiffness => "bushing stiffnesses of the baseline C0 and the optimum C1",
            Kind::Criteria => "criteria of C1 relative to C0",
            Kind::Front => "non-dominated set, criteria pairwise (relative to C0)",
            Kind::Convergence => "convergence",
        }
    }
}

/// One figure of one run.
struct Plot<'a> {
    fig: &'a OptimizeFigures<'a>,
    kind: Kind,
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let title = format!("{} — {}", self.fig.title, self.kind.caption());
        match self.kind {
            Kind::Stiffness => stiffness(root, self.fig, &title),
            Kind::Criteria => criteria(root, self.fig, &title),
            Kind::Front if self.fig.criteria.len() < 2 => {
                message(root, &title, "one criterion only: no pairs to draw")
            }
            Kind::Front => front(root, self.fig, &title),
            Kind::Convergence if self.fig.convergence.is_empty() => {
                message(root, &title, "no convergence recorded")
            }
            Kind::Convergence => convergence(root, self.fig, &title),
        }
    }
}

/// The baseline's colour in every figure.
const C0_COLOR: RGBColor = BLUE;
/// The optimum's colour in every figure.
const C1_COLOR: RGBColor = RED;
const REFERENCE_COLOR: RGBColor = RGBColor(255, 127, 14);
const FRONT_COLOR: RGBColor = RGBColor(148, 103, 189);
const GUIDE_COLOR: RGBColor = RGBColor(90, 90, 90);
const NOTE_COLOR: RGBColor = RGBColor(80, 80, 80);
/// The methods' colours, in the order given (repeated past six).
const METHOD_COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];
const TICK_FONT: u32 = 12;
/// Fraction of the span left free at each end of an axis.
const PAD: f64 = 0.04;

fn method_color(i: usize) -> RGBColor {
    METHOD_COLORS[i % METHOD_COLORS.len()]
}

/// How a legend item, or a marked design, looks.
#[derive(Clone, Copy)]
enum Mark {
    /// A filled square: a bar's colour.
    Bar(RGBColor),
    /// A short solid line with a dot: a method's curve.
    Line(RGBColor),
    /// A short dashed line: a guide (bounds, C0's level).
    Dashed(RGBColor),
    Dot(RGBColor),
    /// C0's marker: a square.
    C0,
    /// C1's marker: a star.
    C1,
}

struct LegendItem {
    mark: Mark,
    text: String,
}

impl LegendItem {
    fn new(mark: Mark, text: impl Into<String>) -> Self {
        LegendItem {
            mark,
            text: text.into(),
        }
    }
}

/// A marker of `outline` points (pixels, around `at`), filled with `color` and edged in black.
type Marker<C, DB> = ComposedElement<C, DB, Polygon<(i32, i32)>, PathElement<(i32, i32)>>;

fn marker<C, DB: DrawingBackend>(
    at: C,
    color: RGBColor,
    outline: Vec<(i32, i32)>,
) -> Marker<C, DB> {
    let mut closed = outline.clone();
    closed.push(outline[0]);
    EmptyElement::at(at)
        + Polygon::new(outline, color.filled())
        + PathElement::new(closed, BLACK.stroke_width(1))
}

/// C0's marker: a blue square.
fn c0_marker<C, DB: DrawingBackend>(at: C) -> Marker<C, DB> {
    marker(at, C0_COLOR, vec![(-6, -6), (6, -6), (6, 6), (-6, 6)])
}

/// C1's marker: a red five-pointed star.
fn c1_marker<C, DB: DrawingBackend>(at: C) -> Marker<C, DB> {
    let star = (0..10)
        .map(|i| {
            let r = if i % 2 == 0 { 10.0 } else { 4.2 };
            let a = std::f64::consts::PI * (i as f64 / 5.0 - 0.5);
            ((r * a.cos()).round() as i32, (r * a.sin()).round() as i32)
        })
        .collect();
    marker(at, C1_COLOR, star)
}

/// A figure that only says `text` under its title.
fn message<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    text: &str,
) -> Result<(), DrawErr> {
    root.fill(&WHITE)?;
    let body = titled(root, title)?;
    let (w, h) = body.dim_in_pixel();
    let style = TextStyle::from((FONT, 32).into_font())
        .color(&NOTE_COLOR)
        .pos(Pos::new(HPos::Center, VPos::Center));
    body.draw_text(text, &style, (w as i32 / 2, h as i32 / 2))?;
    Ok(())
}

/// Title, legend strip and notes (at the bottom) of a figure; returns the area for the panels.
fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &[LegendItem],
    notes: &[String],
) -> Result<DrawingArea<DB, Shift>, DrawErr> {
    root.fill(&WHITE)?;
    let body = titled(root, title)?;
    let rows = legend_rows(&body, legend)?;
    let (strip, body) = body.split_vertically(4 + LEGEND_ROW * rows.len() as u32);
    let strip = strip.margin(2, 2, 0, 0);
    for (area, row) in strip.split_evenly((rows.len(), 1)).iter().zip(&rows) {
        draw_legend(area, row)?;
    }
    const LINE: u32 = 17;
    let (_, h) = body.dim_in_pixel();
    let foot_h = if notes.is_empty() {
        0
    } else {
        6 + LINE * notes.len() as u32
    };
    let (body, foot) = body.split_vertically(h.saturating_sub(foot_h));
    let style = TextStyle::from((FONT, 13).into_font())
        .color(&NOTE_COLOR)
        .pos(Pos::new(HPos::Left, VPos::Top));
    for (i, line) in notes.iter().enumerate() {
        foot.draw_text(line, &style, (12, 3 + (LINE * i as u32) as i32))?;
    }
    Ok(body)
}

/// Height of a row of the legend, pixels.
const LEGEND_ROW: u32 = 24;
/// Width of a legend item's mark, and the gap between items, pixels.
const LEGEND_MARK: i32 = 30;
const LEGEND_GAP: i32 = 32;

fn legend_style() -> TextStyle<'static> {
    TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center))
}

/// The legend's items in rows that fit the width of `area`, each item with its text's width.
fn legend_rows<'i, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &'i [LegendItem],
) -> Result<Vec<Vec<(&'i LegendItem, i32)>>, DrawErr> {
    // A row that would run to the edges is hard to read: some room is kept free.
    let room = area.dim_in_pixel().0 as i32 * 92 / 100;
    let style = legend_style();
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut used = 0;
    for item in items {
        let width = area.estimate_text_size(&item.text, &style)?.0 as i32 + LEGEND_MARK;
        if !row.is_empty() && used + LEGEND_GAP + width > room {
            rows.push(std::mem::take(&mut row));
            used = 0;
        }
        used += if row.is_empty() { 0 } else { LEGEND_GAP } + width;
        row.push((item, width));
    }
    rows.push(row);
    Ok(rows)
}

/// One row of the legend, centred on `area`; each item comes with its width (mark and text).
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[(&LegendItem, i32)],
) -> Result<(), DrawErr> {
    const MARK: i32 = LEGEND_MARK;
    let style = legend_style();
    let total: i32 =
        items.iter().map(|(_, w)| w).sum::<i32>() + LEGEND_GAP * (items.len() as i32 - 1).max(0);
    let (w, h) = area.dim_in_pixel();
    let mut x = ((w as i32 - total) / 2).max(4);
    let y = h as i32 / 2;
    for &(item, width) in items {
        let c = (x + 11, y);
        match item.mark {
            Mark::Bar(color) => area.draw(&Rectangle::new(
                [(x + 4, y - 7), (x + 18, y + 7)],
                color.filled(),
            ))?,
            Mark::Line(color) => {
                area.draw(&PathElement::new(
                    [(x, y), (x + 22, y)],
                    color.stroke_width(3),
                ))?;
                area.draw(&Circle::new(c, 3, color.filled()))?;
            }
            Mark::Dashed(color) => {
                for dash in [x, x + 9, x + 18] {
                    area.draw(&PathElement::new(
                        [(dash, y), (dash + 5, y)],
                        color.stroke_width(2),
                    ))?;
                }
            }
            Mark::Dot(color) => area.draw(&Circle::new(c, 4, color.filled()))?,
            Mark::C0 => area.draw(&c0_marker(c))?,
            Mark::C1 => area.draw(&c1_marker(c))?,
        }
        area.draw_text(&item.text, &style, (x + MARK, y))?;
        x += width + LEGEND_GAP;
    }
    Ok(())
}

/// A category axis: slot `i` of `n` centred at `i` (the range is -0.5..n-0.5), labelled at the
/// centres.
struct Categories {
    linear: RangedCoordf64,
    n: usize,
}

impl Categories {
    fn new(n: usize) -> Self {
        Categories {
            linear: (-0.5..n as f64 - 0.5).into(),
            n,
        }
    }
}

impl Ranged for Categories {
    // The names come through the mesh's formatter.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            (0..self.n).map(|i| i as f64).collect()
        }
    }

    fn range(&self) -> Range<f64> {
        self.linear.range()
    }
}

/// How one chart's axes look.
struct Axes<'a> {
    caption: Option<&'a str>,
    x_desc: Option<&'a str>,
    y_desc: Option<&'a str>,
    x_area: u32,
    y_area: u32,
    tick_font: u32,
    /// Grid lines across the x axis (off for bars).
    x_mesh: bool,
}

/// A chart on `area` with its mesh drawn: `x` labelled by `x_label`, `y` by its scale.
fn mesh_chart<
    'a,
    DB: DrawingBackend,
    X: Ranged<ValueType = f64, FormatOption = DefaultFormatting>,
>(
    area: &'a DrawingArea<DB, Shift>,
    x: X,
    x_label: &dyn Fn(&f64) -> String,
    y: &Scale,
    axes: &Axes,
) -> Result<ChartContext<'a, DB, Cartesian2d<X, Ticked>>, DrawErr> {
    let mut builder = ChartBuilder::on(area);
    if let Some(caption) = axes.caption {
        builder.caption(caption, (FONT, axes.tick_font + 4));
    }
    let mut chart = builder
        .margin(6)
        .margin_right(16)
        .x_label_area_size(axes.x_area)
        .y_label_area_size(axes.y_area)
        .build_cartesian_2d(x, y.coord())?;
    let y_label = |a: &f64| y.label(*a);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(x_label)
        .y_label_formatter(&y_label)
        .label_style((FONT, axes.tick_font))
        .axis_desc_style((FONT, axes.tick_font + 2))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240));
    if !axes.x_mesh {
        mesh.disable_x_mesh();
    }
    if let Some(desc) = axes.x_desc {
        mesh.x_desc(desc);
    }
    if let Some(desc) = axes.y_desc {
        mesh.y_desc(desc);
    }
    mesh.draw()?;
    Ok(chart)
}

/// Whether the positive finite `values` span more than [`LOG_DECADES`].
fn spans_decades(values: impl Iterator<Item = f64>) -> bool {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    lo < hi && (hi / lo).log10() > LOG_DECADES
}

/// A bar's label: `text` in `size` points, centred just above the point `at` of the chart.
fn label_at<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<Categories, Ticked>>,
    at: (f64, f64),
    text: String,
    size: u32,
) -> Result<(), DrawErr> {
    let style = TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Bottom));
    chart.draw_series(std::iter::once(
        EmptyElement::at(at) + Text::new(text, (0, -3), style),
    ))?;
    Ok(())
}

/// A horizontal dashed line across a bar chart at `y` (axis units).
fn guide<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<Categories, Ticked>>,
    n: usize,
    y: f64,
    style: ShapeStyle,
) -> Result<(), DrawErr> {
    chart.draw_series(DashedLineSeries::new(
        [(-0.5, y), (n as f64 - 0.5, y)],
        9,
        6,
        style,
    ))?;
    Ok(())
}

/// k1..k5 of C0 and C1 side by side on a log axis, with the search box as dashed lines.
fn stiffness<DB: DrawingBackend>(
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

/// The change from C0 as a percentage, e.g. "-78 %" or "+12 %": whole percent from 10 % on,
/// one decimal below, and enough decimals near -100 % to tell it apart from a zero.
fn change_label(relative: f64) -> String {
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
fn criteria<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &OptimizeFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let mut sets = vec![("C1 (optimum)", fig.c1_relative, C1_COLOR)];
    if let Some((name, values)) = fig.reference {
        sets.push((name, values, REFERENCE_COLOR));
    }
    let mut legend: Vec<LegendItem> = sets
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
    let n = fig.criteria.len();
    let x_label = |v: &f64| {
        fig.criteria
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
        },
    )?;
    let width = if sets.len() == 1 { 0.5 } else { 0.36 };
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

/// An evenly strided subsample of `0..n`, at most `budget` of them (all if they fit).
fn strided(n: usize, budget: usize) -> Vec<usize> {
    if n <= budget {
        (0..n).collect()
    } else {
        (0..budget).map(|i| i * n / budget).collect()
    }
}

/// The non-dominated set as a lower triangle of pairwise panels, C0 and C1 marked.
fn front<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &OptimizeFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let n = fig.criteria.len();
    let shown = strided(fig.front.len(), MAX_SHOWN);
    let designs = if shown.len() < fig.front.len() {
        format!(
            "non-dominated designs ({} of {} shown, evenly strided)",
            thousands(shown.len()),
            thousands(fig.front.len())
        )
    } else {
        format!("non-dominated designs ({})", thousands(fig.front.len()))
    };
    let legend = [
        LegendItem::new(Mark::Dot(FRONT_COLOR), designs),
        LegendItem::new(Mark::C0, "C0 (baseline, 1 on every axis)"),
        LegendItem::new(Mark::C1, "C1 (optimum)"),
    ];
    let scales: Vec<Scale> = (0..n)
        .map(|i| {
            let values = || {
                fig.front
                    .iter()
                    .map(move |row| row[i])
                    .chain([1.0, fig.c1_point[i]])
            };
            Scale::fit(values(), spans_decades(values()), FRONT_PAD)
        })
        .collect();
    let names: Vec<String> = fig
        .criteria
        .iter()
        .map(|c| format!("{c} / {c}(C0)"))
        .collect();
    let mut notes = vec![
        "Normalized criteria, lower is better: designs left of and below the dashed lines beat C0 in both."
            .to_string(),
    ];
    if fig.front.is_empty() {
        notes.push("The non-dominated set is empty.".to_string());
    }
    for (scale, c) in scales.iter().zip(fig.criteria) {
        if scale.log && scale.clamped > 0 {
            let floor = fmt_value(scale.floor);
            notes.push(format!(
                "{c}: {} values below {floor} (zeros included) are drawn at {floor} on the log axis",
                thousands(scale.clamped)
            ));
        }
    }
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
                let row = &fig.front[d];
                let at = (sx.axis(row[xi])?, sy.axis(row[yi])?);
                Some(Circle::new(at, radius, FRONT_COLOR.mix(0.45).filled()))
            }))?;
            chart.draw_series(std::iter::once(c0_marker((x1, y1))))?;
            if let (Some(x), Some(y)) = (sx.axis(fig.c1_point[xi]), sy.axis(fig.c1_point[yi])) {
                chart.draw_series(std::iter::once(c1_marker((x, y))))?;
            }
        }
    }
    Ok(())
}

/// The best-gamma axis and, where a few early values would flatten the rest, the value above
/// which the curves run off its top. All positive and spanning decades: log; else linear.
fn gamma_scale(values: &[f64]) -> (Scale, Option<f64>) {
    let mut finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.iter().all(|&v| v > 0.0) && spans_decades(finite.iter().copied()) {
        return (Scale::fit(finite.into_iter(), true, PAD), None);
    }
    finite.sort_by(f64::total_cmp);
    let Some((&lo, &hi)) = finite.first().zip(finite.last()) else {
        return (Scale::linear(0.0, 1.0), None);
    };
    // The top tenth of the values (the first generations) spanning three times the rest.
    let q = finite[(finite.len() - 1) * 9 / 10];
    if q > lo && hi - q > 3.0 * (q - lo) {
        let top = q + 0.5 * (q - lo);
        let r = range([lo, top].into_iter(), false, PAD);
        return (Scale::linear(r.start, top), Some(top));
    }
    let r = range(finite.into_iter(), false, PAD);
    (Scale::linear(r.start, r.end), None)
}

/// The hypervolume axis: its data range, padded but kept within [0, 1] where the data are.
fn hypervolume_scale(values: impl Iterator<Item = f64> + Clone) -> Scale {
    let r = range(values.clone(), false, PAD);
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let start = if lo >= 0.0 { r.start.max(0.0) } else { r.start };
    let end = if hi <= 1.0 { r.end.min(1.0) } else { r.end };
    if end > start {
        Scale::linear(start, end)
    } else {
        Scale::linear(r.start, r.end)
    }
}

/// A time axis or a count from 0 to a little past the largest of `values`.
fn from_zero(values: impl Iterator<Item = f64>) -> Scale {
    let max = values.filter(|v| v.is_finite()).fold(0.0f64, f64::max);
    Scale::linear(0.0, if max > 0.0 { max * 1.02 } else { 1.0 }).with_ticks(10)
}

/// `points` (axis units) as runs of line clipped to `y` (axis units): a non-finite point breaks
/// the line, a segment leaving the range is cut where it crosses the edge.
fn clipped_runs(points: &[(f64, f64)], y: Range<f64>) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.1 >= y.start && p.1 <= y.end;
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut prev: Option<(f64, f64)> = None;
    for &p in points {
        if !finite(&p) {
            prev = None;
            if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
            continue;
        }
        match prev {
            None if inside(p) => run.push(p),
            None => {}
            Some(a) => {
                // The part t0..t1 of the segment a -> p that lies within the range.
                let dy = p.1 - a.1;
                let (mut t0, mut t1) = (0.0f64, 1.0f64);
                for edge in [y.start, y.end] {
                    if dy != 0.0 {
                        let t = (edge - a.1) / dy;
                        let entering = (edge == y.start) == (dy > 0.0);
                        if entering {
                            t0 = t0.max(t);
                        } else {
                            t1 = t1.min(t);
                        }
                    }
                }
                // The ends exactly, so that a run continues from the point it ended at.
                let at = |t: f64| {
                    if t <= 0.0 {
                        a
                    } else if t >= 1.0 {
                        p
                    } else {
                        (a.0 + t * (p.0 - a.0), a.1 + t * dy)
                    }
                };
                if (dy == 0.0 && !inside(a)) || t0 > t1 {
                    // Wholly outside.
                } else {
                    if t0 > 0.0 || run.is_empty() {
                        if !run.is_empty() {
                            runs.push(std::mem::take(&mut run));
                        }
                        run.push(at(t0));
                    }
                    run.push(at(t1));
                }
                if !inside(p) && !run.is_empty() {
                    runs.push(std::mem::take(&mut run));
                }
            }
        }
        prev = Some(p);
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// Best gamma and hypervolume against evaluations; with several methods, best gamma against
/// wall time too.
fn convergence<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &OptimizeFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let methods = fig.convergence;
    let legend: Vec<LegendItem> = methods
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let text = match c.evaluations.len() {
                0 => format!("{}: no generation recorded", c.method),
                n => format!(
                    "{}: γ {}, HV {} after {} evaluations, {:.1} s",
                    c.method,
                    fmt_value(c.best_gamma[n - 1]),
                    fmt_value(c.hypervolume[n - 1]),
                    thousands(c.evaluations[n - 1] as usize),
                    c.seconds[n - 1]
                ),
            };
            LegendItem::new(Mark::Line(method_color(i)), text)
        })
        .collect();
    let gammas: Vec<f64> = methods
        .iter()
        .flat_map(|c| c.best_gamma.iter().copied())
        .collect();
    let (gamma, cap) = gamma_scale(&gammas);
    let mut notes = vec![
        "γ = max_i (r_i / r_i(C0) - g_i) / w_i of the best design so far (lower is better); hypervolume of the non-dominated set so far in r_i / r_i(C0), reference point C0 = (1, …, 1) (higher is better)."
            .to_string(),
    ];
    if let Some(top) = cap {
        notes.push(format!(
            "γ above {} (the first generations) runs off the top of the γ axes.",
            fmt_value(top)
        ));
    }
    let body = frame(root, title, &legend, &notes)?;
    let wall = methods.len() > 1;
    let panels = body.split_evenly((if wall { 3 } else { 2 }, 1));
    let evaluations = from_zero(
        methods
            .iter()
            .flat_map(|c| c.evaluations.iter().map(|&e| e as f64)),
    );
    let hv = hypervolume_scale(methods.iter().flat_map(|c| c.hypervolume.iter().copied()));
    let seconds = from_zero(methods.iter().flat_map(|c| c.seconds.iter().copied()));
    let evals_of =
        |c: &Convergence| -> Vec<f64> { c.evaluations.iter().map(|&e| e as f64).collect() };
    let gamma_desc = if gamma.log {
        "best γ (log scale)"
    } else {
        "best γ"
    };
    let mut specs: Vec<(&Scale, &Scale, &str, &str, &str, SeriesOf)> = vec![
        (
            &evaluations,
            &gamma,
            "best goal-attainment factor γ so far",
            "evaluations",
            gamma_desc,
            SeriesOf::Gamma,
        ),
        (
            &evaluations,
            &hv,
            "hypervolume of the non-dominated set so far",
            "evaluations",
            "hypervolume (fraction of C0's box)",
            SeriesOf::Hypervolume,
        ),
    ];
    if wall {
        specs.push((
            &seconds,
            &gamma,
            "best γ so far against wall time",
            "wall time (s)",
            gamma_desc,
            SeriesOf::GammaBySeconds,
        ));
    }
    for (area, (x, y, caption, x_desc, y_desc, series)) in panels.iter().zip(specs) {
        let x_label = |a: &f64| x.label(*a);
        let mut chart = mesh_chart(
            area,
            x.coord(),
            &x_label,
            y,
            &Axes {
                caption: Some(caption),
                x_desc: Some(x_desc),
                y_desc: Some(y_desc),
                x_area: 48,
                y_area: 80,
                tick_font: 14,
                x_mesh: true,
            },
        )?;
        for (i, c) in methods.iter().enumerate() {
            let (xs, ys) = match series {
                SeriesOf::Gamma => (evals_of(c), &c.best_gamma),
                SeriesOf::Hypervolume => (evals_of(c), &c.hypervolume),
                SeriesOf::GammaBySeconds => (c.seconds.clone(), &c.best_gamma),
            };
            let points: Vec<(f64, f64)> = xs
                .iter()
                .zip(ys)
                .map(|(&a, &v)| (a, y.axis(v).unwrap_or(f64::NAN)))
                .collect();
            let color = method_color(i);
            for run in clipped_runs(&points, y.lo..y.hi) {
                chart.draw_series(LineSeries::new(run, color.stroke_width(2)))?;
            }
            // Few generations: each one is marked (a single one would not show otherwise).
            if points.len() <= 40 {
                chart.draw_series(
                    points
                        .iter()
                        .filter(|p| p.0.is_finite() && p.1 >= y.lo && p.1 <= y.hi)
                        .map(|&p| Circle::new(p, 3, color.filled())),
                )?;
            }
        }
    }
    Ok(())
}

/// Which series of a method a convergence panel draws.
#[derive(Clone, Copy)]
enum SeriesOf {
    Gamma,
    Hypervolume,
    GammaBySeconds,
}

#[cfg(test)]
mod tests {
    use super::*;

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

    /// A fresh, empty directory under the system temp dir, removed on drop (kept when
    /// `OPTIMIZE_PLOTS_KEEP` is set, to look at the figures).
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!(
                "silentblock-optimize-plots-{}-{}",
                name,
                std::process::id()
            ));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }

        fn svg(&self, name: &str) -> String {
            fs::read_to_string(self.0.join(name)).unwrap()
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            if std::env::var_os("OPTIMIZE_PLOTS_KEEP").is_none() {
                let _ = fs::remove_dir_all(&self.0);
            }
        }
    }

    /// Deterministic uniform numbers in [0, 1) (xorshift64*).
    struct Rng(u64);

    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    const CRITERIA: [&str; 5] = ["r1", "r2", "r3", "r4", "r5"];
    const C1_RELATIVE: [f64; 5] = [0.22, 0.02, 0.7, 0.81, 1.12];
    const PAPER: [f64; 5] = [0.2, 0.3, 0.7, 0.8, 1.1];

    /// `n` designs in normalized criteria: r1, r2 and r5 over decades (a few r1 exactly 0), r3
    /// and r4 within one, traded off against each other like a front.
    fn synthetic_front(n: usize) -> Vec<Vec<f64>> {
        let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
        (0..n)
            .map(|_| {
                let t = rng.next();
                let noise = |rng: &mut Rng| 0.3 * (rng.next() - 0.5);
                let r1 = if rng.next() < 0.01 {
                    0.0
                } else {
                    10f64.powf(-3.0 + 3.2 * t + noise(&mut rng))
                };
                vec![
                    r1,
                    10f64.powf(-2.0 + 2.5 * (1.0 - t) + noise(&mut rng)),
                    0.5 + 0.6 * rng.next(),
                    0.6 + 0.5 * (1.0 - t) + 0.1 * noise(&mut rng),
                    10f64.powf(-1.0 + 1.2 * rng.next()),
                ]
            })
            .collect()
    }

    /// A method's progress over `generations` of 100 evaluations: gamma falling from `start`
    /// to `end`, the hypervolume rising to `hv`, `speed` seconds a generation.
    fn synthetic_convergence(
        method: &str,
        generations: usize,
        [start, end, hv, speed]: [f64; 4],
    ) -> Convergence {
        let g: Vec<f64> = (0..generations).map(|g| g as f64).collect();
        Convergence {
            method: method.to_string(),
            evaluations: (1..=generations as u64).map(|g| 100 * g).collect(),
            best_gamma: g
                .iter()
                .map(|g| end + (start - end) * (-g / 6.0).exp())
                .collect(),
            hypervolume: g.iter().map(|g| hv * (1.0 - (-g / 9.0).exp())).collect(),
            seconds: g.iter().map(|g| speed * (g + 1.0)).collect(),
        }
    }

    fn figures<'a>(
        front: &'a [Vec<f64>],
        c1_point: &'a [f64],
        convergence: &'a [Convergence],
    ) -> OptimizeFigures<'a> {
        OptimizeFigures {
            title: "scenarios/paper.toml: cmaes, 4,000 evaluations",
            c0_kn_per_mm: [1.4, 1.4, 0.7, 2.8, 1.4],
            c1_kn_per_mm: [0.14, 3.9, 0.41, 14.0, 1.1],
            bounds_kn_per_mm: [0.14, 14.0],
            criteria: &CRITERIA,
            c1_relative: &C1_RELATIVE,
            reference: Some(("paper", &PAPER)),
            front,
            c1_point,
            convergence,
        }
    }

    fn names(paths: &[PathBuf]) -> Vec<String> {
        paths
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
    }

    /// Every file is a PNG or a complete SVG; `labels[i]` is in the SVG of figure `i`.
    fn check_files(paths: &[PathBuf], labels: &[&str; 4]) {
        assert_eq!(paths.len(), 8);
        for (path, label) in paths.iter().zip(labels.iter().flat_map(|l| [l, l])) {
            let bytes = fs::read(path).unwrap();
            match path.extension().unwrap().to_str().unwrap() {
                "png" => {
                    assert!(bytes.len() > 1000, "{}", path.display());
                    assert_eq!(bytes[..8], PNG_SIGNATURE, "{}", path.display());
                }
                _ => {
                    let text = String::from_utf8(bytes).unwrap();
                    assert!(text.contains("<svg"), "{}", path.display());
                    assert!(text.trim_end().ends_with("</svg>"), "{}", path.display());
                    assert!(text.contains(label), "{}: no {label:?}", path.display());
                }
            }
        }
    }

    const LABELS: [&str; 4] = [
        "stiffness k (kN/mm, log scale)",
        "r_i(C1) / r_i(C0)",
        "r4 / r4(C0)",
        "evaluations",
    ];

    #[test]
    fn a_run_writes_every_figure() {
        let dir = TempDir::new("run");
        let front = synthetic_front(3000);
        let convergence = [synthetic_convergence("cmaes", 40, [2.5, 0.4, 0.55, 0.3])];
        let fig = figures(&front, &C1_RELATIVE, &convergence);
        let paths = write_optimize_figures(&dir.0, &fig).unwrap();
        let expected: Vec<String> = FIGURE_NAMES
            .iter()
            .flat_map(|n| [format!("{n}.png"), format!("{n}.svg")])
            .collect();
        assert_eq!(names(&paths), expected);
        check_files(&paths, &LABELS);
        let stiffness = dir.svg("stiffness.svg");
        assert!(stiffness.contains("C0 (baseline)") && stiffness.contains("C1 (optimum)"));
        assert!(stiffness.contains("search box 0.14 to 14 kN/mm"));
        let criteria = dir.svg("criteria.svg");
        for label in [
            "-78 %", "-98 %", "-30 %", "-19 %", "+12 %", "+10 %", "paper",
        ] {
            assert!(criteria.contains(label), "criteria.svg: no {label:?}");
        }
        // 0.02 .. 1.12 spans more than 1.5 decades: a log axis.
        assert!(criteria.contains("(log scale)"));
        let front_svg = dir.svg("front.svg");
        assert!(front_svg.contains("non-dominated designs (3,000)"));
        assert!(front_svg.contains("zeros included"), "r1's zeros are noted");
        let conv = dir.svg("convergence.svg");
        assert!(conv.contains("hypervolume (fraction of C0"));
        assert!(conv.contains("cmaes: γ"));
        assert!(
            !conv.contains("wall time (s)"),
            "one method: no wall-time panel"
        );
        let mut listed: Vec<String> = fs::read_dir(&dir.0)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        listed.sort();
        let mut written = names(&paths);
        written.sort();
        assert_eq!(listed, written, "no temporary file is left behind");
    }

    #[test]
    fn a_comparison_has_the_wall_time_panel() {
        let dir = TempDir::new("compare");
        let front = synthetic_front(800);
        let convergence = [
            synthetic_convergence("goal", 12, [1.0, 0.45, 0.3, 2.0]),
            synthetic_convergence("cmaes", 40, [3.0, 0.35, 0.5, 0.25]),
            // Negative gamma: goals beaten.
            synthetic_convergence("nsga2", 40, [1.5, -0.2, 0.6, 0.3]),
        ];
        let fig = figures(&front, &C1_RELATIVE, &convergence);
        let paths = write_optimize_figures(&dir.0, &fig).unwrap();
        check_files(&paths, &LABELS);
        let conv = dir.svg("convergence.svg");
        assert!(conv.contains("wall time (s)"));
        assert!(conv.contains("best γ so far against wall time"));
        for method in ["goal: γ", "cmaes: γ", "nsga2: γ"] {
            assert!(conv.contains(method), "no {method:?}");
        }
    }

    #[test]
    fn two_criteria_only() {
        let dir = TempDir::new("two");
        let front: Vec<Vec<f64>> = synthetic_front(500)
            .into_iter()
            .map(|r| vec![r[0], r[3]])
            .collect();
        let convergence = [synthetic_convergence("nsga2", 30, [1.2, 0.6, 0.4, 0.1])];
        let fig = OptimizeFigures {
            criteria: &["r1", "r4"],
            c1_relative: &[0.3, 0.9],
            reference: None,
            c1_point: &[0.3, 0.9],
            ..figures(&front, &[], &convergence)
        };
        let paths = write_optimize_figures(&dir.0, &fig).unwrap();
        check_files(&paths, &LABELS);
        let criteria = dir.svg("criteria.svg");
        // 0.3 .. 1 is within 1.5 decades: linear from 0.
        assert!(!criteria.contains("(log scale)") && criteria.contains("-70 %"));
        assert!(dir.svg("front.svg").contains("r1 / r1(C0)"));
    }

    #[test]
    fn empty_front_and_short_convergence_are_drawn() {
        let dir = TempDir::new("empty");
        let convergence = [
            synthetic_convergence("cmaes", 1, [0.7, 0.7, 0.2, 0.5]),
            synthetic_convergence("goal", 0, [1.0, 1.0, 0.0, 1.0]),
        ];
        let fig = figures(&[], &C1_RELATIVE, &convergence);
        let paths = write_optimize_figures(&dir.0.join("short"), &fig).unwrap();
        check_files(&paths, &LABELS);
        assert!(
            dir.svg("short/front.svg")
                .contains("non-dominated set is empty")
        );
        assert!(
            dir.svg("short/convergence.svg")
                .contains("goal: no generation recorded")
        );
        // No method at all, one criterion, odd values: still every file, no panic.
        let front = [vec![0.5], vec![f64::NAN]];
        let fig = OptimizeFigures {
            criteria: &["r4"],
            c1_relative: &[f64::NAN],
            reference: Some(("paper", &[0.0])),
            c1_point: &[f64::INFINITY],
            c1_kn_per_mm: [0.14, f64::NAN, -1.0, 14.0, 1.0],
            ..figures(&front, &[], &[])
        };
        let paths = write_optimize_figures(&dir.0.join("odd"), &fig).unwrap();
        check_files(&paths, &["Not drawn", "n/a", "no pairs", "no convergence"]);
    }

    #[test]
    fn mismatched_input_is_refused_before_writing() {
        let dir = TempDir::new("refuse");
        let front = synthetic_front(10);
        let convergence = [synthetic_convergence("cmaes", 5, [1.0, 0.5, 0.4, 0.1])];
        let base = figures(&front, &C1_RELATIVE, &convergence);
        let mut short_row = front.clone();
        short_row[3].pop();
        let mut ragged = convergence.clone();
        ragged[0].seconds.pop();
        let cases = [
            (
                OptimizeFigures {
                    c1_relative: &C1_RELATIVE[..4],
                    ..base
                },
                "c1_relative has 4 values for 5 criteria",
            ),
            (
                OptimizeFigures {
                    c1_point: &[1.0; 6],
                    ..base
                },
                "c1_point has 6 values for 5 criteria",
            ),
            (
                OptimizeFigures {
                    reference: Some(("paper", &PAPER[..2])),
                    ..base
                },
                "reference \"paper\" has 2 values",
            ),
            (
                OptimizeFigures {
                    front: &short_row,
                    ..base
                },
                "row 3 of the front has 4 values",
            ),
            (
                OptimizeFigures {
                    convergence: &ragged,
                    ..base
                },
                "4 seconds entries",
            ),
            (
                OptimizeFigures {
                    criteria: &[],
                    ..base
                },
                "0 criteria given",
            ),
            (
                OptimizeFigures {
                    bounds_kn_per_mm: [14.0, 0.14],
                    ..base
                },
                "not 0 < lower < upper",
            ),
        ];
        for (fig, expected) in cases {
            let err = write_optimize_figures(&dir.0.join("out"), &fig).unwrap_err();
            assert!(err.to_string().contains(expected), "{err}");
        }
        assert!(!dir.0.join("out").exists());
    }

    #[test]
    fn a_huge_front_is_subsampled() {
        let dir = TempDir::new("huge");
        let front = synthetic_front(20_000);
        let convergence = [synthetic_convergence("nsga2", 200, [40.0, 0.3, 0.6, 0.05])];
        let fig = figures(&front, &C1_RELATIVE, &convergence);
        let paths = write_optimize_figures(&dir.0, &fig).unwrap();
        check_files(&paths, &LABELS);
        assert!(
            dir.svg("front.svg")
                .contains("non-dominated designs (4,000 of 20,000 shown, evenly strided)")
        );
        let shown = strided(20_000, MAX_SHOWN);
        assert_eq!(shown.len(), MAX_SHOWN);
        assert_eq!((shown[0], shown[1], shown[MAX_SHOWN - 1]), (0, 5, 19_995));
        assert_eq!(strided(3, MAX_SHOWN), vec![0, 1, 2]);
    }

    #[test]
    fn a_long_legend_wraps() {
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, (1200, 800)).into_drawing_area();
        let items: Vec<LegendItem> = (0..3)
            .map(|i| {
                let text = format!("method {i}: γ 0.538, HV 0.212 after 1,200 evaluations, 24.0 s");
                LegendItem::new(Mark::Line(method_color(i)), text)
            })
            .collect();
        let rows = legend_rows(&root, &items).map_err(|e| e.0).unwrap();
        assert_eq!(rows.iter().map(Vec::len).collect::<Vec<_>>(), [2, 1]);
        let rows = legend_rows(&root, &items[..1]).map_err(|e| e.0).unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(legend_rows(&root, &[]).map_err(|e| e.0).unwrap().len(), 1);
    }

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

    #[test]
    fn gamma_axis() {
        // Positive over decades: log.
        let (s, cap) = gamma_scale(&[300.0, 20.0, 1.0, 0.5]);
        assert!(s.log && cap.is_none());
        // A few early values far above the rest: cut off, and said so.
        let mut values = vec![8.0];
        values.extend((0..30).map(|g| 0.9 - 0.01 * g as f64));
        let (s, cap) = gamma_scale(&values);
        let top = cap.unwrap();
        assert!(!s.log && top < 1.1 && s.hi == top && s.lo < 0.61);
        // Negative values: linear over the data.
        let (s, cap) = gamma_scale(&[1.0, 0.5, -0.2]);
        assert!(!s.log && cap.is_none() && s.lo < -0.2 && s.hi > 1.0);
        // Nothing finite.
        let (s, _) = gamma_scale(&[f64::NAN]);
        assert_eq!((s.lo, s.hi), (0.0, 1.0));
        let hv = hypervolume_scale([0.2, 0.9].into_iter());
        assert!(hv.lo > 0.1 && hv.hi > 0.9 && hv.hi <= 1.0);
        let hv = hypervolume_scale([0.0, 1.0].into_iter());
        assert_eq!((hv.lo, hv.hi), (0.0, 1.0));
    }

    #[test]
    fn lines_are_clipped_to_the_axis() {
        let runs = clipped_runs(&[(0.0, 3.0), (1.0, 1.0), (2.0, 0.5)], 0.0..2.0);
        assert_eq!(runs, vec![vec![(0.5, 2.0), (1.0, 1.0), (2.0, 0.5)]]);
        // Out and back in: two runs; a NaN breaks the line; wholly outside draws nothing.
        let runs = clipped_runs(&[(0.0, 1.0), (1.0, 3.0), (2.0, 1.0)], 0.0..2.0);
        assert_eq!(
            runs,
            vec![vec![(0.0, 1.0), (0.5, 2.0)], vec![(1.5, 2.0), (2.0, 1.0)]]
        );
        let runs = clipped_runs(
            &[(0.0, 1.0), (1.0, f64::NAN), (2.0, 1.0), (3.0, 1.5)],
            0.0..2.0,
        );
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 1.0), (3.0, 1.5)]]);
        assert!(clipped_runs(&[(0.0, 5.0), (1.0, 4.0)], 0.0..2.0).is_empty());
        // Crossing the whole range in one segment.
        let runs = clipped_runs(&[(0.0, 4.0), (4.0, -4.0)], 0.0..2.0);
        assert_eq!(runs, vec![vec![(1.0, 2.0), (2.0, 0.0)]]);
    }
}
