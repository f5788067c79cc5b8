//! The figure of a sensitivity analysis, PNG and SVG: the variance-based (Sobol) indices of
//! each criterion to the varied rods, one panel a criterion, the first-order and the total
//! index of each rod as bars side by side with their bootstrap intervals.

use std::iter::once;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{Categories, Scale, Ticked};
use super::frame::{
    Axes, LegendItem, LegendLayout, LegendMark, NOTE_COLOR, TICK_FONT, frame, mesh_chart,
};
use super::text::{ellipsis, fill};
use super::{BLUE, DrawErr, FONT, Figure, PlotError, RED, write_checked};

/// One criterion's indices over the varied rods.
#[derive(Clone, Debug, PartialEq)]
pub struct CriterionIndices<'a> {
    /// The panel's caption as given, e.g. "r4", "r4 (log)" or "r4@pothole 60".
    pub name: &'a str,
    /// The first-order index S_i of each rod. Same length as `SensitivityFigure::vary`.
    pub first: &'a [f64],
    /// The interval of each S_i, [low, high].
    pub first_ci: &'a [[f64; 2]],
    /// The total index S_Ti of each rod.
    pub total: &'a [f64],
    /// The interval of each S_Ti, [low, high].
    pub total_ci: &'a [[f64; 2]],
}

/// What the sensitivity figure shows.
#[derive(Clone, Copy, Debug)]
pub struct SensitivityFigure<'a> {
    /// Heads the figure, e.g. "sweeps/sensitivity.toml".
    pub title: &'a str,
    /// The varied rods, e.g. ["k1", "k2", "k3", "k4", "k5"] (1..=5).
    pub vary: &'a [&'a str],
    /// 1..=12 criteria.
    pub criteria: &'a [CriterionIndices<'a>],
    /// The design and the estimators, e.g. "Saltelli design, N = 4096 base points (28,672
    /// evaluations); first order by Saltelli 2010, total by Jansen; intervals: 95 % bootstrap
    /// percentiles.", at the figure's foot.
    pub note: &'a str,
}

/// The figure's file name, without its extension.
const FIGURE_NAME: &str = "sensitivity";

/// Most criteria drawn: one panel each.
const MAX_CRITERIA: usize = 12;

/// Most dimensions drawn in a panel: the varied rods k1..k5, or the design factors of the
/// largest indices where a study has more (MODEL.md 2.1).
pub const MAX_DIMENSIONS: usize = 8;

/// The first-order index's colour, and the total index's.
const FIRST_COLOR: RGBColor = BLUE;
const TOTAL_COLOR: RGBColor = RED;

/// The widest a bar may be, in rod slots and in pixels (a panel of one or two rods would
/// otherwise get broad blocks).
const BAR_WIDTH: f64 = 0.34;
const MAX_BAR_PIXELS: f64 = 56.0;

/// Fraction of the span left free at an end of an axis that goes past 0 or 1.
const PAD: f64 = 0.04;

/// The notes' list of what is not drawn: at most this many criteria by name.
const LISTED: usize = 6;

/// Writes sensitivity.{png,svg} into `dir` (created if missing) and returns the paths; input
/// whose lengths do not fit together (an index list of another length than `vary`, 0 or more
/// than 12 criteria, 0 or more than 8 dimensions) is refused with PlotError before anything is written.
/// A value that is not finite (NaN: a criterion with no variance) is drawn as absent, and a
/// note says so.
pub fn write_sensitivity_figure(
    dir: &Path,
    fig: &SensitivityFigure,
) -> Result<Vec<PathBuf>, PlotError> {
    write_checked(dir, check(fig), [(FIGURE_NAME, Plot(fig))])
}

/// Why `fig` cannot be drawn, if it cannot.
fn check(fig: &SensitivityFigure) -> Result<(), String> {
    let n = fig.vary.len();
    if !(1..=MAX_DIMENSIONS).contains(&n) {
        return Err(format!(
            "{n} dimensions given: 1 to {MAX_DIMENSIONS} can be drawn"
        ));
    }
    let c = fig.criteria.len();
    if !(1..=MAX_CRITERIA).contains(&c) {
        return Err(format!(
            "{c} criteria given: 1 to {MAX_CRITERIA} can be drawn"
        ));
    }
    for criterion in fig.criteria {
        let lens = [
            ("first", criterion.first.len()),
            ("first_ci", criterion.first_ci.len()),
            ("total", criterion.total.len()),
            ("total_ci", criterion.total_ci.len()),
        ];
        if let Some((what, len)) = lens.into_iter().find(|&(_, len)| len != n) {
            return Err(format!(
                "criterion {:?}: {what} has {len} values for {n} varied rods",
                criterion.name
            ));
        }
    }
    Ok(())
}

/// The figure of one analysis.
struct Plot<'a>(&'a SensitivityFigure<'a>);

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        sensitivity(root, self.0)
    }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Categories, Ticked>>;

/// How the legend marks an item.
#[derive(Clone, Copy)]
enum Mark {
    /// A filled square: a bar's colour.
    Bar(RGBColor),
    /// An interval: a vertical line with caps.
    Whisker,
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
            Mark::Bar(color) => area.draw(&Rectangle::new(
                [(x + 4, y - 7), (x + 18, y + 7)],
                color.filled(),
            ))?,
            Mark::Whisker => {
                let style = BLACK.stroke_width(2);
                let c = x + 11;
                area.draw(&PathElement::new([(c, y - 8), (c, y + 8)], style))?;
                for end in [y - 8, y + 8] {
                    area.draw(&PathElement::new([(c - 5, end), (c + 5, end)], style))?;
                }
            }
        }
        Ok(())
    }
}

/// The panels' grid for `n` criteria, (rows, columns): one panel alone, one row of two or
/// three, else three columns (two for four panels).
fn grid(n: usize) -> (usize, usize) {
    match n {
        0 | 1 => (1, 1),
        2 | 3 => (1, n),
        4 => (2, 2),
        _ => (n.div_ceil(3), 3),
    }
}

/// The finite values a panel's axis spans: every index and every interval end.
fn finite_values<'c>(c: &'c CriterionIndices) -> impl Iterator<Item = f64> + 'c {
    c.first
        .iter()
        .chain(c.total)
        .copied()
        .chain(c.first_ci.iter().chain(c.total_ci).flatten().copied())
        .filter(|v| v.is_finite())
}

/// The range of a panel's axis: from min(0, lowest) to max(1, highest) of its values and
/// interval ends, an end past 0 widened a little and the top a little raised, so that the caps
/// there stay clear of the frame.
fn panel_range(c: &CriterionIndices) -> (f64, f64) {
    let lo = finite_values(c).fold(0.0f64, f64::min);
    let hi = finite_values(c).fold(1.0f64, f64::max);
    let pad = PAD * (hi - lo);
    (
        if lo < 0.0 { lo - pad } else { 0.0 },
        if hi > 1.0 { hi + pad } else { hi + pad / 2.0 },
    )
}

/// The rods (by name) whose `values` are not finite.
fn missing<'n, T>(vary: &[&'n str], values: &[T], finite: impl Fn(&T) -> bool) -> Vec<&'n str> {
    vary.iter()
        .zip(values)
        .filter(|(_, v)| !finite(v))
        .map(|(k, _)| *k)
        .collect()
}

fn interval_finite(ci: &[f64; 2]) -> bool {
    ci.iter().all(|v| v.is_finite())
}

/// What of criterion `c` is not drawn, e.g. "r5 (every index)" or "r4 (the S_i interval of
/// k1; S_Ti of k3)"; `None` where everything is drawn.
fn absent(vary: &[&str], c: &CriterionIndices) -> Option<String> {
    let all_missing = c.first.iter().chain(c.total).all(|v| !v.is_finite())
        && c.first_ci
            .iter()
            .chain(c.total_ci)
            .all(|ci| !interval_finite(ci));
    if all_missing {
        return Some(format!("{} (every index)", c.name));
    }
    let mut parts = Vec::new();
    for (label, values, ci) in [("S_i", c.first, c.first_ci), ("S_Ti", c.total, c.total_ci)] {
        let rods = missing(vary, values, |v| v.is_finite());
        if !rods.is_empty() {
            parts.push(format!("{label} of {}", rods.join(", ")));
        }
        // The interval of an index that is itself absent goes without saying.
        let rods: Vec<&str> = missing(vary, ci, interval_finite)
            .into_iter()
            .filter(|k| !rods.contains(k))
            .collect();
        if !rods.is_empty() {
            parts.push(format!("the {label} interval of {}", rods.join(", ")));
        }
    }
    (!parts.is_empty()).then(|| format!("{} ({})", c.name, parts.join("; ")))
}

/// The notes' font, points (as the frame draws them).
const NOTE_FONT: u32 = 13;

/// `text` broken at spaces into lines that fit the width of `area` in the notes' font.
fn wrap_note<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
) -> Result<Vec<String>, DrawErr> {
    let room = area.dim_in_pixel().0.saturating_sub(24);
    let style = TextStyle::from((FONT, NOTE_FONT).into_font());
    fill(text, room, &|t: &str| {
        Ok(area.estimate_text_size(t, &style)?.0)
    })
}

/// `text` cut short with an ellipsis where it is wider than `room` pixels in `font` points.
fn fitted<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    font: u32,
    room: u32,
) -> Result<String, DrawErr> {
    let style = TextStyle::from((FONT, font).into_font());
    ellipsis(text, room, &|t: &str| {
        Ok(area.estimate_text_size(t, &style)?.0)
    })
}

/// The figure: a panel a criterion in a grid, each rod's S_i and S_Ti as bars with their
/// intervals.
fn sensitivity<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &SensitivityFigure,
) -> Result<(), DrawErr> {
    let title = format!(
        "{} — variance-based (Sobol) sensitivity indices of the criteria to the rods",
        fig.title
    );
    let legend = [
        LegendItem::new(Mark::Bar(FIRST_COLOR), "first order S_i"),
        LegendItem::new(Mark::Bar(TOTAL_COLOR), "total S_Ti"),
        LegendItem::new(Mark::Whisker, "95 % bootstrap interval"),
    ];
    let mut notes = wrap_note(root, fig.note)?;
    let absent: Vec<String> = fig
        .criteria
        .iter()
        .filter_map(|c| absent(fig.vary, c))
        .collect();
    if !absent.is_empty() {
        let mut list = absent[..absent.len().min(LISTED)].join("; ");
        if absent.len() > LISTED {
            list.push_str(&format!(" and {} more criteria", absent.len() - LISTED));
        }
        notes.extend(wrap_note(
            root,
            &format!(
                "Not drawn (not finite, e.g. a criterion with no variance; marked n/a): {list}."
            ),
        )?);
    }
    let body = frame(root, &title, &legend, &notes)?;
    let area = body.margin(4, 4, 10, 16);
    let (rows, cols) = grid(fig.criteria.len());
    let cells = area.split_evenly((rows, cols));
    let panel = Panel::new(&area, rows, cols, fig.vary.len());
    for (i, (cell, c)) in cells.iter().zip(fig.criteria).enumerate() {
        panel.draw(cell, fig.vary, c, i % cols == 0)?;
    }
    Ok(())
}

/// How the panels of one figure look: the same in every panel, so that they line up.
struct Panel {
    tick_font: u32,
    /// About how many labelled ticks the y axis gets.
    ticks: usize,
    /// The width of a bar, and its centre's offset from its rod's centre, in rod slots.
    bar: f64,
    offset: f64,
    /// The half width of an interval's caps, and the width of its line, pixels.
    cap: i32,
    stroke: u32,
}

impl Panel {
    /// Label areas, pixels.
    const X_AREA: u32 = 26;
    const Y_AREA: u32 = 54;
    const MARGIN: [u32; 2] = [4, 12];

    fn new<DB: DrawingBackend>(
        area: &DrawingArea<DB, Shift>,
        rows: usize,
        cols: usize,
        rods: usize,
    ) -> Self {
        let (w, h) = area.dim_in_pixel();
        let tick_font = if rows >= 3 { TICK_FONT } else { 14 };
        let cell_h = h / rows as u32;
        let plot_h = cell_h.saturating_sub(tick_font + 14 + Self::X_AREA + 2 * Self::MARGIN[0]);
        let plot_w =
            (w / cols as u32).saturating_sub(Self::Y_AREA + Self::MARGIN[0] + Self::MARGIN[1]);
        let slot_px = (f64::from(plot_w) / rods as f64).max(1.0);
        let bar = BAR_WIDTH.min(MAX_BAR_PIXELS / slot_px);
        let bar_px = bar * slot_px;
        Panel {
            tick_font,
            ticks: (plot_h / 40).clamp(2, 5) as usize,
            bar,
            // A gap of a tenth of a bar between the two bars of a rod.
            offset: 0.55 * bar,
            cap: (bar_px * 0.28).clamp(2.0, 8.0) as i32,
            stroke: if rows >= 3 { 1 } else { 2 },
        }
    }

    /// The panel of criterion `c` on `cell`; `left`: it is in the leftmost column and carries
    /// the y axis's description.
    fn draw<DB: DrawingBackend>(
        &self,
        cell: &DrawingArea<DB, Shift>,
        vary: &[&str],
        c: &CriterionIndices,
        left: bool,
    ) -> Result<(), DrawErr> {
        let (lo, hi) = panel_range(c);
        let y = Scale::linear(lo, hi).with_ticks(self.ticks);
        let n = vary.len();
        let caption_font = self.tick_font + 4;
        let caption = fitted(
            cell,
            c.name,
            caption_font,
            // Room on either side keeps neighbouring captions apart.
            cell.dim_in_pixel().0 * 22 / 25,
        )?;
        let x_label = |v: &f64| {
            vary.get(v.round().max(0.0) as usize)
                .map(|s| s.to_string())
                .unwrap_or_default()
        };
        let mut chart = mesh_chart(
            cell,
            Categories::new(n),
            &x_label,
            &y,
            &Axes {
                caption: Some(&caption),
                x_desc: None,
                y_desc: left.then_some("index"),
                x_area: Self::X_AREA,
                y_area: Self::Y_AREA,
                tick_font: self.tick_font,
                x_mesh: false,
                margin: Self::MARGIN,
            },
        )?;
        for (i, (value, ci)) in c.first.iter().zip(c.first_ci).enumerate() {
            self.bar(&mut chart, i as f64 - self.offset, *value, ci, FIRST_COLOR)?;
        }
        for (i, (value, ci)) in c.total.iter().zip(c.total_ci).enumerate() {
            self.bar(&mut chart, i as f64 + self.offset, *value, ci, TOTAL_COLOR)?;
        }
        // The line at 0, over the bars' feet.
        chart.draw_series(LineSeries::new(
            [(-0.5, 0.0), (n as f64 - 0.5, 0.0)],
            BLACK.stroke_width(1),
        ))?;
        let nothing = finite_values(c).next().is_none();
        let n_a_style = TextStyle::from((FONT, self.tick_font - 2).into_font())
            .color(&NOTE_COLOR)
            .pos(Pos::new(HPos::Center, VPos::Bottom));
        if nothing {
            let style = TextStyle::from((FONT, self.tick_font + 2).into_font())
                .color(&NOTE_COLOR)
                .pos(Pos::new(HPos::Center, VPos::Center));
            chart.draw_series(once(Text::new(
                "no finite index (n/a)",
                ((n as f64 - 1.0) / 2.0, (lo + hi) / 2.0),
                style,
            )))?;
            return Ok(());
        }
        for (offset, values) in [(-self.offset, c.first), (self.offset, c.total)] {
            for (i, v) in values.iter().enumerate() {
                if !v.is_finite() {
                    chart.draw_series(once(
                        EmptyElement::at((i as f64 + offset, 0.0))
                            + Text::new("n/a", (0, -3), n_a_style.clone()),
                    ))?;
                }
            }
        }
        Ok(())
    }

    /// One index as a bar from 0 at `x` (axis units), its interval `ci` as a whisker with caps
    /// over it; either absent where not finite.
    fn bar<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<DB>,
        x: f64,
        value: f64,
        ci: &[f64; 2],
        color: RGBColor,
    ) -> Result<(), DrawErr> {
        if value.is_finite() {
            chart.draw_series(once(Rectangle::new(
                [(x - self.bar / 2.0, 0.0), (x + self.bar / 2.0, value)],
                color.filled(),
            )))?;
        }
        if interval_finite(ci) {
            let style = BLACK.stroke_width(self.stroke);
            let (low, high) = (ci[0].min(ci[1]), ci[0].max(ci[1]));
            chart.draw_series(once(PathElement::new([(x, low), (x, high)], style)))?;
            for end in [low, high] {
                chart.draw_series(once(
                    EmptyElement::at((x, end))
                        + PathElement::new([(-self.cap, 0), (self.cap, 0)], style),
                ))?;
            }
        }
        Ok(())
    }
}

mod ranked;
pub use ranked::{MAX_FACTORS, RankedFigure, ranking, write_ranked_figure};

#[cfg(test)]
mod tests;
