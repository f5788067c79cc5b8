//! The figures of a robust run (one optimized over several events), PNG and SVG: C1's event
//! criteria relative to C0 on each event as bars, one panel a criterion, the run's aggregate
//! over the events as a line across them; and C1's r4 relative to C0 against speed for the
//! events that differ in speed only.

use std::iter::once;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::super::axis::{Scale, Ticked, fmt_value};
use super::super::frame::{Axes, LegendItem, frame, mesh_chart};
use super::super::text::{ellipsis, wrap};
use super::super::{DrawErr, FONT, Figure, PlotError, write_checked};
use super::bars::{Categories, guide, label_at};
use super::criteria::change_label;
use super::speed::{self, SpeedSeries, speeds};
use super::{C1_COLOR, LISTED, MARGIN, Mark, REFERENCE_COLOR, spans_decades};

/// One event of a robust run as the per-event figures show it.
#[derive(Clone, Debug, PartialEq)]
pub struct EventBars<'a> {
    pub name: &'a str,
    /// C1's criteria relative to C0's on this event, in the order of `EventFigures::criteria`.
    pub relative: Vec<f64>,
}

/// What the per-event figures of a robust run show.
#[derive(Clone, Copy, Debug)]
pub struct EventFigures<'a> {
    /// Heads every figure, e.g. "sweeps/robust_optimize.toml: goal, 13 events".
    pub title: &'a str,
    /// Event criteria shown, e.g. ["r4", "deflection"] (1..=4).
    pub criteria: &'a [&'a str],
    pub events: &'a [EventBars<'a>],
    /// The aggregate's name ("mean" or "worst") and its value per criterion (same order).
    pub aggregate: (&'a str, &'a [f64]),
    /// Groups for r4 against speed; figure skipped when none has 2+ points (at distinct
    /// finite speeds).
    pub speed: &'a [SpeedSeries<'a>],
}

/// Most event criteria drawn: one panel each.
const MAX_EVENT_CRITERIA: usize = 4;

/// The line of the run's aggregate over the events, and its label.
const AGGREGATE_COLOR: RGBColor = REFERENCE_COLOR;
const AGGREGATE_TEXT: RGBColor = RGBColor(190, 85, 0);

/// Writes events.{png,svg} (and r4_speed.{png,svg} when a series has 2+ points) into `dir`
/// and returns the paths written; input whose lengths do not fit together (a `relative` of
/// another length than `criteria`, no events, 0 or >4 criteria, an aggregate of the wrong
/// length) is refused with PlotError before anything is written. `dir` is created if missing;
/// a value that is not finite (a diverged event) is drawn as absent, and a note says so.
pub fn write_event_figures(dir: &Path, fig: &EventFigures) -> Result<Vec<PathBuf>, PlotError> {
    let mut kinds = vec![Kind::Events];
    if fig.speed.iter().any(|s| speeds(s) >= 2) {
        kinds.push(Kind::Speed);
    }
    write_checked(
        dir,
        check(fig),
        kinds
            .into_iter()
            .map(|kind| (kind.name(), Plot { fig, kind })),
    )
}

/// Why `fig` cannot be drawn, if it cannot.
fn check(fig: &EventFigures) -> Result<(), String> {
    let n = fig.criteria.len();
    if !(1..=MAX_EVENT_CRITERIA).contains(&n) {
        return Err(format!(
            "{n} event criteria given: 1 to {MAX_EVENT_CRITERIA} can be drawn"
        ));
    }
    if fig.events.is_empty() {
        return Err("no events given: the per-event figures need one".to_string());
    }
    if let Some(e) = fig.events.iter().find(|e| e.relative.len() != n) {
        return Err(format!(
            "event {:?} has {} values for {n} criteria",
            e.name,
            e.relative.len()
        ));
    }
    let (name, values) = fig.aggregate;
    if values.len() != n {
        return Err(format!(
            "the aggregate {name:?} has {} values for {n} criteria",
            values.len()
        ));
    }
    Ok(())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Events,
    Speed,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Events => "events",
            Kind::Speed => "r4_speed",
        }
    }

    fn caption(self) -> &'static str {
        match self {
            Kind::Events => "event criteria of C1 relative to C0 on each event",
            Kind::Speed => "r4 of C1 relative to C0 against speed",
        }
    }
}

/// One figure of one run.
struct Plot<'a> {
    fig: &'a EventFigures<'a>,
    kind: Kind,
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let title = format!("{} — {}", self.fig.title, self.kind.caption());
        match self.kind {
            Kind::Events => events(root, self.fig, &title),
            Kind::Speed => speed::draw(root, self.fig.speed, &title),
        }
    }
}

/// The gap between the axis and the events' names, pixels.
const NAME_GAP: i32 = 9;
/// The widest a turned name may be before it is cut short, pixels.
const MAX_TURNED: u32 = 170;

/// How the events' names sit under the bars: in at most two lines across their slot, or
/// turned to read upwards where a word does not fit the slot.
#[derive(Debug)]
struct Names {
    /// Each event's name as the lines drawn.
    lines: Vec<Vec<String>>,
    font: u32,
    turned: bool,
    /// The height they take below the axis, pixels.
    height: u32,
}

fn line_height(font: u32) -> u32 {
    font + 3
}

/// `text` as one line no wider than `room`, or as its last word under the rest; `None` where
/// neither fits.
fn last_word_under(
    text: &str,
    room: u32,
    width: &dyn Fn(&str) -> Result<u32, DrawErr>,
) -> Result<Option<Vec<String>>, DrawErr> {
    let text = text.trim();
    if width(text)? <= room {
        return Ok(Some(vec![text.to_string()]));
    }
    let Some((head, last)) = text.rsplit_once(char::is_whitespace) else {
        return Ok(None);
    };
    let (head, last) = (head.trim_end(), last.trim());
    Ok((width(head)? <= room && width(last)? <= room)
        .then(|| vec![head.to_string(), last.to_string()]))
}

/// The events' names laid out under slots `slot` pixels wide: across in 15 to 11 points
/// where every name fits in two lines (its speed, the last word, under the rest where it can
/// be, else the words filled in as they fit), else turned (and cut short past
/// [`MAX_TURNED`]).
fn fit_names<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    names: &[&str],
    slot: f64,
) -> Result<Names, DrawErr> {
    let width = |font: u32| {
        move |text: &str| -> Result<u32, DrawErr> {
            Ok(area
                .estimate_text_size(text, &TextStyle::from((FONT, font).into_font()))?
                .0)
        }
    };
    let room = (slot * 0.92).max(1.0) as u32;
    for layout in [last_word_under, wrap] {
        'font: for font in (11..=15).rev() {
            let mut all = Vec::with_capacity(names.len());
            for name in names {
                match layout(name, room, &width(font))? {
                    Some(lines) if lines.len() <= 2 => all.push(lines),
                    _ => continue 'font,
                }
            }
            let rows = all.iter().map(Vec::len).max().unwrap_or(1) as u32;
            return Ok(Names {
                lines: all,
                font,
                turned: false,
                height: rows * line_height(font) + NAME_GAP as u32,
            });
        }
    }
    let font = ((slot * 0.75) as u32).clamp(8, 13);
    let measure = width(font);
    let mut lines = Vec::with_capacity(names.len());
    let mut longest = 0;
    for name in names {
        let text = ellipsis(name, MAX_TURNED, &measure)?;
        longest = longest.max(measure(&text)?);
        lines.push(vec![text]);
    }
    Ok(Names {
        lines,
        font,
        turned: true,
        height: longest + NAME_GAP as u32 + 4,
    })
}

/// One panel's axis: its values, C0's 1 and the aggregate on it, log where they span decades
/// (as in the criteria figure), with the fraction `headroom` of its height free above the
/// highest for its label; and the level the bars rise from.
fn bar_scale(values: &[f64], headroom: f64) -> (Scale, f64) {
    let all = || {
        values
            .iter()
            .copied()
            .chain([1.0])
            .filter(|v| v.is_finite())
    };
    let top = |lo: f64, hi: f64| hi + (hi - lo) * headroom / (1.0 - headroom);
    if spans_decades(all()) {
        let min_pos = all().filter(|v| *v > 0.0).fold(1.0f64, f64::min);
        let y = Scale::fit(all().chain([min_pos / 2.0]), true, 0.0);
        let y = y.spanning(y.lo, top(y.lo, y.hi));
        let bottom = y.lo;
        (y, bottom)
    } else {
        let max = all().fold(1.0f64, f64::max);
        let min = all().fold(0.0f64, f64::min);
        let lo = if min < 0.0 {
            min - 0.08 * (max - min)
        } else {
            0.0
        };
        (Scale::linear(lo, top(lo, max)), 0.0)
    }
}

/// The largest font, 15 points down to 9, in which every text of `texts` fits `room` pixels.
fn fitting_font<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    texts: &[String],
    room: f64,
) -> Result<u32, DrawErr> {
    for font in (10..=15).rev() {
        let style = TextStyle::from((FONT, font).into_font());
        let mut widest = 0;
        for text in texts {
            widest = widest.max(area.estimate_text_size(text, &style)?.0);
        }
        if f64::from(widest) <= room {
            return Ok(font);
        }
    }
    Ok(9)
}

/// The events figure's notes: how to read it, what is not drawn, where a log axis clamps.
/// What criterion `c`'s panel draws: C1 relative to C0 on each event, then the aggregate.
fn panel_values(fig: &EventFigures, c: usize) -> Vec<f64> {
    let (_, agg) = fig.aggregate;
    fig.events
        .iter()
        .map(|e| e.relative[c])
        .chain([agg[c]])
        .collect()
}

fn notes(fig: &EventFigures) -> Vec<String> {
    let (agg_name, agg) = fig.aggregate;
    let n_e = fig.events.len();
    let mut notes = vec![format!(
        "Each bar is labelled with its change from C0 (bars below the black dashed line are better than C0); the orange line is the run's {agg_name} over the {n_e} events."
    )];
    let absent: Vec<String> = fig
        .events
        .iter()
        .filter_map(|e| {
            let which: Vec<&str> = fig
                .criteria
                .iter()
                .zip(&e.relative)
                .filter(|(_, v)| !v.is_finite())
                .map(|(c, _)| *c)
                .collect();
            (!which.is_empty()).then(|| format!("{} ({})", e.name, which.join(", ")))
        })
        .collect();
    if !absent.is_empty() {
        let mut list = absent[..absent.len().min(LISTED)].join("; ");
        if absent.len() > LISTED {
            list.push_str(&format!(" and {} more events", absent.len() - LISTED));
        }
        notes.push(format!(
            "Not drawn (not finite, e.g. a diverged event; labelled n/a): {list}."
        ));
    }
    let no_line: Vec<&str> = fig
        .criteria
        .iter()
        .zip(agg)
        .filter(|(_, v)| !v.is_finite())
        .map(|(c, _)| *c)
        .collect();
    if !no_line.is_empty() {
        notes.push(format!(
            "No {agg_name} line where it is not finite: {}.",
            no_line.join(", ")
        ));
    }
    // Which values a log axis raises to its floor does not hang on the room above the bars.
    notes.extend(
        fig.criteria
            .iter()
            .enumerate()
            .filter_map(|(c, name)| bar_scale(&panel_values(fig, c), 0.0).0.clamp_note(name)),
    );
    notes
}

/// The event criteria as bars per event, one panel a criterion stacked, the events' names
/// under the lowest; C0's 1 and the run's aggregate as dashed lines across.
fn events<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &EventFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let (agg_name, _) = fig.aggregate;
    let legend = [
        LegendItem::new(Mark::Bar(C1_COLOR), "C1 relative to C0 on the event"),
        LegendItem::new(Mark::Dashed(BLACK), "C0 = 1 (baseline)"),
        LegendItem::new(
            Mark::Dashed(AGGREGATE_COLOR),
            format!("C1's {agg_name} over the events, relative to C0"),
        ),
    ];
    let notes = notes(fig);
    let body = frame(root, title, &legend, &notes)?;
    let area = body.margin(4, 4, 10, 16);
    let lay = layout(&area, fig)?;
    let n_c = fig.criteria.len();
    let mut panels = Vec::with_capacity(n_c);
    let mut rest = area;
    for _ in 1..n_c {
        let (panel, below) = rest.split_vertically(lay.panel_h);
        panels.push(panel);
        rest = below;
    }
    panels.push(rest);
    for (c, area) in panels.iter().enumerate() {
        panel(area, fig, &lay, c)?;
    }
    Ok(())
}

/// What the events figure's panels share: fonts, the room beside and under the plots, the
/// events' names, each panel's height, the aggregate's labels and each panel's axis.
struct Layout {
    tick_font: u32,
    y_area: u32,
    /// The room right of the plots, for the aggregate's labels.
    right: u32,
    names: Names,
    /// The room under the lowest panel (its names and description) and under the others.
    names_area: u32,
    upper_x_area: u32,
    panel_h: u32,
    label_font: u32,
    agg_labels: Vec<String>,
    agg_style: TextStyle<'static>,
    scales: Vec<(Scale, f64)>,
}

/// The figure's measures in `area`: the right margin fits the aggregate's labels, the names
/// fit their slots, the bars' labels their width, and each panel's axis leaves room above
/// its highest bar for its label.
fn layout<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &EventFigures,
) -> Result<Layout, DrawErr> {
    let (agg_name, agg) = fig.aggregate;
    let n_c = fig.criteria.len();
    let n_e = fig.events.len();
    let (w, h) = area.dim_in_pixel();
    // Three or four panels are low: smaller ticks.
    let tick_font = if n_c >= 3 { 13 } else { 15 };
    let y_area = 70;
    let agg_labels: Vec<String> = agg
        .iter()
        .map(|&v| format!("{agg_name} {}", fmt_value(v)))
        .collect();
    let agg_font = 14;
    let agg_style = TextStyle::from((FONT, agg_font).into_font());
    let mut right = MARGIN[1];
    for (label, v) in agg_labels.iter().zip(agg) {
        if v.is_finite() {
            right = right.max(area.estimate_text_size(label, &agg_style)?.0 + 14);
        }
    }
    let plot_w = f64::from(w.saturating_sub(y_area + MARGIN[0] + right).max(1));
    let slot = plot_w / n_e as f64;
    let names: Vec<&str> = fig.events.iter().map(|e| e.name).collect();
    let names = fit_names(area, &names, slot)?;
    let desc_font = tick_font + 2;
    let names_area = names.height + desc_font + 10;
    let caption_h = tick_font + 4 + 10;
    let upper_x_area = 6;
    let panel_h = h.saturating_sub(names_area.saturating_sub(upper_x_area)) / n_c as u32;
    let bar_labels: Vec<String> = fig
        .events
        .iter()
        .flat_map(|e| e.relative.iter().map(|&v| change_label(v)))
        .collect();
    let label_font = fitting_font(area, &bar_labels, slot * 0.96)?;
    let plot_h = f64::from(
        panel_h
            .saturating_sub(caption_h + upper_x_area + 2 * MARGIN[0])
            .max(20),
    );
    let headroom = (f64::from(label_font + 8) / plot_h).clamp(0.08, 0.45);
    let scales = (0..n_c)
        .map(|c| bar_scale(&panel_values(fig, c), headroom))
        .collect();
    Ok(Layout {
        tick_font,
        y_area,
        right,
        names,
        names_area,
        upper_x_area,
        panel_h,
        label_font,
        agg_labels,
        agg_style,
        scales,
    })
}

/// Criterion `c`'s panel in `area`: a bar an event, C0's 1 and the aggregate dashed across
/// (the aggregate labelled at the right), each bar's change from C0 over it, and under the
/// last panel the events' names.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    fig: &EventFigures,
    lay: &Layout,
    c: usize,
) -> Result<(), DrawErr> {
    let (_, agg) = fig.aggregate;
    let n_e = fig.events.len();
    let last = c + 1 == fig.criteria.len();
    let criterion = fig.criteria[c];
    let (y, bottom) = &lay.scales[c];
    let caption = format!(
        "{criterion}(C1) / {criterion}(C0){}",
        if y.log { " (log scale)" } else { "" }
    );
    let blank = |_: &f64| String::new();
    let mut chart = mesh_chart(
        area,
        Categories::new(n_e),
        &blank,
        y,
        &Axes {
            caption: Some(&caption),
            x_desc: last.then_some("event"),
            y_desc: Some("C1 / C0"),
            x_area: if last {
                lay.names_area
            } else {
                lay.upper_x_area
            },
            y_area: lay.y_area,
            tick_font: lay.tick_font,
            x_mesh: false,
            margin: [MARGIN[0], lay.right],
        },
    )?;
    for (i, e) in fig.events.iter().enumerate() {
        let x = i as f64;
        if let Some(top) = y.axis(e.relative[c]) {
            chart.draw_series(once(Rectangle::new(
                [(x - 0.3, *bottom), (x + 0.3, top)],
                C1_COLOR.filled(),
            )))?;
        }
    }
    if let Some(one) = y.axis(1.0) {
        guide(&mut chart, n_e, one, BLACK.stroke_width(2))?;
    }
    if let Some(level) = y.axis(agg[c]) {
        guide(&mut chart, n_e, level, AGGREGATE_COLOR.stroke_width(2))?;
        let style = lay
            .agg_style
            .clone()
            .color(&AGGREGATE_TEXT)
            .pos(Pos::new(HPos::Left, VPos::Center));
        chart.draw_series(once(
            EmptyElement::at((n_e as f64 - 0.5, level))
                + Text::new(lay.agg_labels[c].clone(), (6, 0), style),
        ))?;
    }
    // Last, so that the dashed lines pass behind the labels.
    for (i, e) in fig.events.iter().enumerate() {
        let v = e.relative[c];
        // A bar below the axis (a negative value), or none, is labelled at the axis.
        let at = y.axis(v).unwrap_or(*bottom).max(*bottom);
        grounded_label(&mut chart, (i as f64, at), change_label(v), lay.label_font)?;
    }
    if last {
        draw_names(&mut chart, &lay.names, y.lo)?;
    }
    Ok(())
}

/// A bar's label as the criteria figure writes it (`text` in `size` points, centred just
/// above the point `at`), on a white ground that keeps it legible over a dashed line.
fn grounded_label<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<Categories, Ticked>>,
    at: (f64, f64),
    text: String,
    size: u32,
) -> Result<(), DrawErr> {
    let style = TextStyle::from((FONT, size).into_font()).pos(Pos::new(HPos::Center, VPos::Bottom));
    let (w, h) = chart.plotting_area().estimate_text_size(&text, &style)?;
    let (half, h) = (w as i32 / 2 + 2, h as i32);
    chart.draw_series(once(
        EmptyElement::at(at)
            + Rectangle::new([(-half, -4 - h), (half, -2)], WHITE.mix(0.85).filled()),
    ))?;
    label_at(chart, at, text, size)
}

/// The events' names under the chart's axis (at `lo`, axis units), one a slot.
fn draw_names<DB: DrawingBackend>(
    chart: &mut ChartContext<DB, Cartesian2d<Categories, Ticked>>,
    names: &Names,
    lo: f64,
) -> Result<(), DrawErr> {
    let font = (FONT, names.font).into_font();
    for (i, lines) in names.lines.iter().enumerate() {
        let at = (i as f64, lo);
        if names.turned {
            let style = TextStyle::from(font.clone().transform(FontTransform::Rotate270))
                .pos(Pos::new(HPos::Right, VPos::Center));
            chart.draw_series(once(
                EmptyElement::at(at) + Text::new(lines[0].clone(), (0, NAME_GAP), style),
            ))?;
        } else {
            let style = TextStyle::from(font.clone()).pos(Pos::new(HPos::Center, VPos::Top));
            for (l, line) in lines.iter().enumerate() {
                let dy = NAME_GAP + (l as u32 * line_height(names.font)) as i32;
                chart.draw_series(once(
                    EmptyElement::at(at) + Text::new(line.clone(), (0, dy), style.clone()),
                ))?;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests;
