//! What frames every figure: its title, its legend strip, the notes at its foot, a figure that
//! only gives a message, and a chart whose mesh is drawn on a [`Scale`].

use plotters::coord::Shift;
use plotters::coord::ranged1d::DefaultFormatting;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::axis::{Scale, Ticked};
use super::{DrawErr, FONT};

/// The colour of notes and messages.
pub(super) const NOTE_COLOR: RGBColor = RGBColor(80, 80, 80);
/// Tick labels of a small panel, points.
pub(super) const TICK_FONT: u32 = 12;

/// A figure that only says `text` under its title.
pub(super) fn message<DB: DrawingBackend>(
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

/// Draws `title` atop `root` and returns the area below it. A long title (the caller's part
/// is free text) gets a smaller font rather than running off the figure.
fn titled<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>, DrawErr> {
    let room = root.dim_in_pixel().0.saturating_sub(20);
    let mut size = 24;
    while size > 12
        && root
            .estimate_text_size(title, &TextStyle::from((FONT, size).into_font()))?
            .0
            > room
    {
        size -= 1;
    }
    Ok(root.titled(title, (FONT, size))?)
}

/// Title, legend strip and notes (at the bottom) of a figure; returns the area for the panels.
pub(super) fn frame<DB: DrawingBackend, M: LegendMark>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &[LegendItem<M>],
    notes: &[String],
) -> Result<DrawingArea<DB, Shift>, DrawErr> {
    root.fill(&WHITE)?;
    let body = titled(root, title)?;
    let body = legend_strip(&body, legend)?;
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

/// The marks of a family of figures' legends, and how such a legend is laid out.
pub(super) trait LegendMark {
    const LAYOUT: LegendLayout;

    /// Draws the mark of an item that starts at `x`, on its row's centre line `y` (pixels).
    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: i32,
        y: i32,
    ) -> Result<(), DrawErr>;
}

/// How a legend is laid out, pixels.
pub(super) struct LegendLayout {
    /// The width of an item's mark: its text starts this far right of the item's start.
    pub(super) mark: i32,
    /// The gap between items.
    pub(super) gap: i32,
    pub(super) rows: LegendRows,
}

impl LegendLayout {
    /// The figures' usual legend: 30 px marks, 32 px between items, rows of 24 px wrapped to
    /// the width.
    pub(super) const WRAPPED: LegendLayout = LegendLayout {
        mark: 30,
        gap: 32,
        rows: LegendRows::Wrapped(24),
    };
}

pub(super) enum LegendRows {
    /// Every item in one row, in a strip of this height.
    One(u32),
    /// As many rows of this height as it takes to fit the items in the width.
    Wrapped(u32),
}

pub(super) struct LegendItem<M> {
    pub(super) mark: M,
    pub(super) text: String,
}

impl<M> LegendItem<M> {
    pub(super) fn new(mark: M, text: impl Into<String>) -> Self {
        LegendItem {
            mark,
            text: text.into(),
        }
    }
}

fn legend_style() -> TextStyle<'static> {
    TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center))
}

/// Draws the legend atop `body` and returns the area below it.
fn legend_strip<DB: DrawingBackend, M: LegendMark>(
    body: &DrawingArea<DB, Shift>,
    items: &[LegendItem<M>],
) -> Result<DrawingArea<DB, Shift>, DrawErr> {
    match M::LAYOUT.rows {
        LegendRows::One(height) => {
            let style = legend_style();
            let mut row = Vec::with_capacity(items.len());
            for item in items {
                let width = body.estimate_text_size(&item.text, &style)?.0 as i32;
                row.push((item, width + M::LAYOUT.mark));
            }
            let (strip, body) = body.split_vertically(height);
            draw_legend_row(&strip, &row)?;
            Ok(body)
        }
        LegendRows::Wrapped(height) => {
            let rows = legend_rows(body, items)?;
            let (strip, body) = body.split_vertically(4 + height * rows.len() as u32);
            let strip = strip.margin(2, 2, 0, 0);
            for (area, row) in strip.split_evenly((rows.len(), 1)).iter().zip(&rows) {
                draw_legend_row(area, row)?;
            }
            Ok(body)
        }
    }
}

/// One row of a legend: its items, each with its width (mark and text), pixels.
type LegendRow<'i, M> = Vec<(&'i LegendItem<M>, i32)>;

/// The legend's items in rows that fit the width of `area`, each item with its width (mark and
/// text).
pub(super) fn legend_rows<'i, DB: DrawingBackend, M: LegendMark>(
    area: &DrawingArea<DB, Shift>,
    items: &'i [LegendItem<M>],
) -> Result<Vec<LegendRow<'i, M>>, DrawErr> {
    let LegendLayout { mark, gap, .. } = M::LAYOUT;
    // A row that would run to the edges is hard to read: some room is kept free.
    let room = area.dim_in_pixel().0 as i32 * 92 / 100;
    let style = legend_style();
    let mut rows = Vec::new();
    let mut row = Vec::new();
    let mut used = 0;
    for item in items {
        let width = area.estimate_text_size(&item.text, &style)?.0 as i32 + mark;
        if !row.is_empty() && used + gap + width > room {
            rows.push(std::mem::take(&mut row));
            used = 0;
        }
        used += if row.is_empty() { 0 } else { gap } + width;
        row.push((item, width));
    }
    rows.push(row);
    Ok(rows)
}

/// One row of the legend, centred on `area`; each item comes with its width (mark and text).
fn draw_legend_row<DB: DrawingBackend, M: LegendMark>(
    area: &DrawingArea<DB, Shift>,
    items: &[(&LegendItem<M>, i32)],
) -> Result<(), DrawErr> {
    let LegendLayout { mark, gap, .. } = M::LAYOUT;
    let style = legend_style();
    let total: i32 =
        items.iter().map(|(_, w)| w).sum::<i32>() + gap * (items.len() as i32 - 1).max(0);
    let (w, h) = area.dim_in_pixel();
    let mut x = ((w as i32 - total) / 2).max(4);
    let y = h as i32 / 2;
    for &(item, width) in items {
        item.mark.draw(area, x, y)?;
        area.draw_text(&item.text, &style, (x + mark, y))?;
        x += width + gap;
    }
    Ok(())
}

/// How one chart's axes look, pixels and points.
pub(super) struct Axes<'a> {
    pub(super) caption: Option<&'a str>,
    pub(super) x_desc: Option<&'a str>,
    pub(super) y_desc: Option<&'a str>,
    pub(super) x_area: u32,
    pub(super) y_area: u32,
    pub(super) tick_font: u32,
    /// Grid lines across the x axis (off for bars).
    pub(super) x_mesh: bool,
    /// The margin around the chart, and the one on its right (room for the last x label).
    pub(super) margin: [u32; 2],
}

/// A chart on `area` with its mesh drawn: `x` labelled by `x_label`, `y` by its scale.
pub(super) fn mesh_chart<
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
    let [margin, margin_right] = axes.margin;
    let mut chart = builder
        .margin(margin)
        .margin_right(margin_right)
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
