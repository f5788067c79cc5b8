//! The design factors ranked by their total Sobol indices, PNG and SVG: a table of cells, a
//! row per factor (a joint coordinate, a mass, ...), sorted by its largest total index over
//! the criteria, a column per criterion, each cell shaded by S_Ti and carrying its value. It
//! answers which tolerances matter, and for what.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::super::frame::{LegendItem, NOTE_COLOR, frame};
use super::super::{DrawErr, FONT, Figure, PlotError, write_checked};
use super::{Mark, wrap_note};

/// The figure's file name, without its extension.
const FIGURE_NAME: &str = "sensitivity_factors";

/// Most factors drawn (the rows), and most criteria (the columns).
pub const MAX_FACTORS: usize = 40;
const MAX_CRITERIA: usize = 12;

/// The shade of a cell of index 1 (0 is white).
const FULL: RGBColor = RGBColor(200, 30, 30);

/// What the ranked figure shows.
#[derive(Clone, Copy, Debug)]
pub struct RankedFigure<'a> {
    /// Heads the figure, e.g. "sweeps/tolerances.toml".
    pub title: &'a str,
    /// The design factors' names, in the study's order.
    pub factors: &'a [&'a str],
    /// The criteria's names and, for each, the total index of every factor (same order).
    pub criteria: &'a [(&'a str, Vec<f64>)],
    /// At the figure's foot: the design, the estimator and what is left out.
    pub note: &'a str,
}

/// Writes sensitivity_factors.{png,svg} into `dir` and returns the paths; input whose
/// lengths do not fit together (0 or more than [`MAX_FACTORS`] factors, 0 or more than 12
/// criteria, an index list of another length) is refused before anything is written.
pub fn write_ranked_figure(dir: &Path, fig: &RankedFigure) -> Result<Vec<PathBuf>, PlotError> {
    write_checked(dir, check(fig), [(FIGURE_NAME, Plot(fig))])
}

/// Why `fig` cannot be drawn, if it cannot.
fn check(fig: &RankedFigure) -> Result<(), String> {
    let n = fig.factors.len();
    if !(1..=MAX_FACTORS).contains(&n) {
        return Err(format!(
            "{n} factors given: 1 to {MAX_FACTORS} can be drawn"
        ));
    }
    if !(1..=MAX_CRITERIA).contains(&fig.criteria.len()) {
        return Err(format!(
            "{} criteria given: 1 to {MAX_CRITERIA} can be drawn",
            fig.criteria.len()
        ));
    }
    match fig.criteria.iter().find(|(_, t)| t.len() != n) {
        Some((name, t)) => Err(format!(
            "criterion {name:?} has {} total indices for {n} factors",
            t.len()
        )),
        None => Ok(()),
    }
}

/// The factors' order: by their largest finite total index over the criteria, largest first
/// (ties and factors with none in the study's order).
pub fn ranking(fig: &RankedFigure) -> Vec<usize> {
    let top = |i: usize| {
        fig.criteria
            .iter()
            .map(|(_, t)| t[i])
            .filter(|x| x.is_finite())
            .fold(f64::NEG_INFINITY, f64::max)
    };
    let mut order: Vec<usize> = (0..fig.factors.len()).collect();
    order.sort_by(|&a, &b| top(b).total_cmp(&top(a)));
    order
}

/// A cell's shade for index `v`: white at 0 to [`FULL`] at 1 and above; grey where not
/// finite.
fn shade(v: f64) -> RGBColor {
    if !v.is_finite() {
        return RGBColor(225, 225, 225);
    }
    let t = v.clamp(0.0, 1.0).sqrt();
    let mix = |full: u8| (255.0 + t * (f64::from(full) - 255.0)).round() as u8;
    RGBColor(mix(FULL.0), mix(FULL.1), mix(FULL.2))
}

struct Plot<'a>(&'a RankedFigure<'a>);

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        table(root, self.0)
    }
}

/// The figure: the title, the cells, the note.
fn table<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &RankedFigure,
) -> Result<(), DrawErr> {
    let title = format!(
        "{} — total Sobol indices S_Ti of the design factors, largest first",
        fig.title
    );
    let legend = [
        LegendItem::new(Mark::Bar(shade(0.05)), "S_Ti 0.05"),
        LegendItem::new(Mark::Bar(shade(0.25)), "0.25"),
        LegendItem::new(Mark::Bar(shade(1.0)), "1"),
    ];
    let notes = wrap_note(root, fig.note)?;
    let body = frame(root, &title, &legend, &notes)?;
    let (w, h) = body.dim_in_pixel();
    let order = ranking(fig);
    let rows = order.len() as u32;
    let cols = fig.criteria.len() as u32;
    const LABEL_W: u32 = 150;
    const HEAD_H: u32 = 24;
    let cell_w = (w.saturating_sub(LABEL_W + 20) / cols).min(130);
    let cell_h = (h.saturating_sub(HEAD_H + 6) / rows).clamp(6, 28);
    let font = (cell_h * 3 / 4).clamp(8, 14);
    let x0 = LABEL_W as i32 + 10;
    let text = |size: u32, h: HPos| {
        TextStyle::from((FONT, size).into_font()).pos(Pos::new(h, VPos::Center))
    };
    for (c, (name, _)) in fig.criteria.iter().enumerate() {
        let x = x0 + (c as u32 * cell_w + cell_w / 2) as i32;
        body.draw(&Text::new(
            name.to_string(),
            (x, (HEAD_H / 2) as i32),
            text(font.max(12), HPos::Center),
        ))?;
    }
    for (r, &i) in order.iter().enumerate() {
        let y = (HEAD_H + r as u32 * cell_h) as i32;
        body.draw(&Text::new(
            fig.factors[i].to_string(),
            (x0 - 8, y + cell_h as i32 / 2),
            text(font, HPos::Right),
        ))?;
        for (c, (_, total)) in fig.criteria.iter().enumerate() {
            let x = x0 + (c as u32 * cell_w) as i32;
            let v = total[i];
            body.draw(&Rectangle::new(
                [(x, y), (x + cell_w as i32 - 1, y + cell_h as i32 - 1)],
                shade(v).filled(),
            ))?;
            let label = if v.is_finite() {
                format!("{v:.2}")
            } else {
                "n/a".into()
            };
            let color = if v.is_finite() && v > 0.45 {
                WHITE
            } else {
                NOTE_COLOR
            };
            body.draw(&Text::new(
                label,
                (x + cell_w as i32 / 2, y + cell_h as i32 / 2),
                text(font.saturating_sub(1).max(8), HPos::Center).color(&color),
            ))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig<'a>(factors: &'a [&'a str], criteria: &'a [(&'a str, Vec<f64>)]) -> RankedFigure<'a> {
        RankedFigure {
            title: "t.toml",
            factors,
            criteria,
            note: "a note",
        }
    }

    #[test]
    fn factors_rank_by_their_largest_total_index_over_the_criteria() {
        let criteria = [
            ("r1", vec![0.1, 0.0, f64::NAN, 0.3]),
            ("r4", vec![0.05, 0.6, f64::NAN, 0.2]),
        ];
        let f = fig(&["a1_x", "a1_y", "a1_z", "b4_x"], &criteria);
        assert_eq!(ranking(&f), [1, 3, 0, 2]);
    }

    #[test]
    fn the_figure_is_written_with_every_factor_sorted_and_wrong_lengths_refused() {
        let dir = std::env::temp_dir().join(format!("silentblock-ranked-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let names: Vec<String> = (0..39).map(|i| format!("j{i}_x")).collect();
        let factors: Vec<&str> = names.iter().map(String::as_str).collect();
        let criteria: Vec<(&str, Vec<f64>)> = ["r1", "r2", "r4", "compliance"]
            .into_iter()
            .enumerate()
            .map(|(c, n)| {
                (
                    n,
                    (0..39).map(|i| ((i * 7 + c) % 39) as f64 / 40.0).collect(),
                )
            })
            .collect();
        let paths = write_ranked_figure(&dir, &fig(&factors, &criteria)).unwrap();
        assert_eq!(paths.len(), 2);
        let svg = std::fs::read_to_string(dir.join("sensitivity_factors.svg")).unwrap();
        // Every factor's label, the largest first.
        let at = |s: &str| {
            svg.find(&format!("\n{s}\n"))
                .unwrap_or_else(|| panic!("{s}"))
        };
        let order = ranking(&fig(&factors, &criteria));
        assert!(
            order
                .windows(2)
                .all(|w| at(factors[w[0]]) < at(factors[w[1]]))
        );
        assert!(svg.contains("compliance") && svg.contains("largest first"));
        let bad = [("r1", vec![0.1])];
        assert!(write_ranked_figure(&dir.join("bad"), &fig(&factors, &bad)).is_err());
        assert!(!dir.join("bad").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
