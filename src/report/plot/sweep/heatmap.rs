//! The heat map of a two-rod grid sweep: the grid inferred from the designs, and every
//! criterion and the compliance over it, one panel each with its colour bar.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::axis::{LOG_DECADES, Scale, Ticked, thousands};
use super::super::frame::{LegendItem, TICK_FONT, frame};
use super::super::{DrawErr, FONT};
use super::{Mark, PanelAxes, PlotPoint, Quantity, Sweep, panel_chart, panel_grid};

/// The colour of a cell without a design.
const GREY: RGBColor = RGBColor(200, 200, 200);

/// Two designs closer than this (relative) sit on the same grid line.
const SAME_GRID_VALUE: f64 = 1e-9;

/// The cells of a 2-variable grid sweep.
#[derive(Debug)]
pub(super) struct Grid {
    /// The varied rods (0-based) along x and y.
    rods: [usize; 2],
    /// The grid size the caller gave.
    size: [usize; 2],
    /// The distinct stiffnesses along x and y (kN/mm), ascending.
    values: [Vec<f64>; 2],
    /// The design in each cell, row by row (y) and x within a row; `None`: no design there.
    cells: Vec<Option<usize>>,
    /// Designs that landed on a cell already taken (the first one is shown).
    shared: usize,
    /// Grid points per drawn block along x and y: 1 up to [`MAX_CELLS`] points an axis.
    block: [usize; 2],
}

/// Most blocks a heat map draws along an axis: a panel is about 250 pixels wide, and an SVG
/// of six panels of 256 × 256 cells would run to tens of MB.
const MAX_CELLS: usize = 100;

impl Grid {
    /// Places each design in the cell given by the rank of its stiffnesses among the distinct
    /// values of each axis. Refuses a sweep with more distinct values on an axis than the grid has
    /// points, since it is not that grid.
    pub(super) fn build(
        points: &[PlotPoint],
        rods: [usize; 2],
        size: [usize; 2],
    ) -> Result<Grid, String> {
        let values = rods.map(|rod| {
            let mut v: Vec<f64> = points
                .iter()
                .map(|p| p.design_kn_per_mm[rod])
                .filter(|v| v.is_finite())
                .collect();
            v.sort_by(f64::total_cmp);
            v.dedup_by(|b, a| (*b - *a).abs() <= SAME_GRID_VALUE * a.abs().max(b.abs()));
            v
        });
        for axis in 0..2 {
            if values[axis].len() > size[axis] {
                return Err(format!(
                    "the grid has {} points along k{} but the designs take {} distinct values of it",
                    size[axis],
                    rods[axis] + 1,
                    values[axis].len()
                ));
            }
        }
        let rank = |axis: usize, v: f64| -> Option<usize> {
            if !v.is_finite() {
                return None;
            }
            let line = &values[axis];
            let tol = SAME_GRID_VALUE * v.abs();
            Some(line.partition_point(|&d| d < v - tol).min(line.len() - 1))
        };
        let nx = values[0].len();
        let mut cells = vec![None; nx * values[1].len()];
        let mut shared = 0;
        for (i, p) in points.iter().enumerate() {
            let (Some(x), Some(y)) = (
                rank(0, p.design_kn_per_mm[rods[0]]),
                rank(1, p.design_kn_per_mm[rods[1]]),
            ) else {
                continue;
            };
            let cell = &mut cells[y * nx + x];
            if cell.is_none() {
                *cell = Some(i);
            } else {
                shared += 1;
            }
        }
        let block = [0, 1].map(|axis| values[axis].len().div_ceil(MAX_CELLS).max(1));
        Ok(Grid {
            rods,
            size,
            values,
            cells,
            shared,
            block,
        })
    }

    /// Cell edges along `axis`, in log10 of the stiffness: midway between neighbouring grid
    /// values, the outer cells as wide as their neighbours.
    fn edges(&self, axis: usize) -> Vec<f64> {
        let c: Vec<f64> = self.values[axis].iter().map(|v| v.log10()).collect();
        match c.len() {
            0 => vec![-0.5, 0.5],
            1 => vec![c[0] - 0.05, c[0] + 0.05],
            n => {
                let mut e = Vec::with_capacity(n + 1);
                e.push(c[0] - (c[1] - c[0]) / 2.0);
                e.extend(c.windows(2).map(|w| (w[0] + w[1]) / 2.0));
                e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
                e
            }
        }
    }

    /// What the heat map's notes say about the grid.
    fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        let empty = self.cells.iter().filter(|c| c.is_none()).count();
        let planned = self.size[0] * self.size[1];
        notes.push(format!(
            "{} × {} grid: {} of {} grid points have no design (diverged)",
            self.size[0],
            self.size[1],
            thousands(empty + planned - self.cells.len()),
            thousands(planned)
        ));
        for axis in 0..2 {
            if self.values[axis].len() < self.size[axis] {
                notes.push(format!(
                    "k{}: only {} of its {} grid values have a design (whole lines diverged, left out)",
                    self.rods[axis] + 1,
                    self.values[axis].len(),
                    self.size[axis]
                ));
            }
        }
        if self.block != [1, 1] {
            let n = [0, 1].map(|axis| self.values[axis].len().div_ceil(self.block[axis]));
            notes.push(format!(
                "Drawn in {} × {} blocks of {} × {} grid points, each coloured by the median of its designs (grey where most of its points have none).",
                n[0], n[1], self.block[0], self.block[1]
            ));
        }
        if self.shared > 0 {
            notes.push(format!(
                "{} designs fell on a cell already taken; the first is shown",
                thousands(self.shared)
            ));
        }
        notes
    }
}

/// Colour levels of a heat map: few enough that a cell's band can be read off the colour bar,
/// and that runs of equal cells merge into one rectangle (which keeps the SVG small).
const LEVELS: usize = 32;

/// The colour level of `v` on `scale` (its data range), `None` where it is not finite.
fn level(scale: &Scale, v: f64) -> Option<usize> {
    let a = scale.axis(v)?;
    let span = scale.data_hi - scale.data_lo;
    let t = if span > 0.0 {
        (a - scale.data_lo) / span
    } else {
        0.5
    };
    Some(((t * LEVELS as f64) as usize).min(LEVELS - 1))
}

/// Viridis, from dark purple (lowest level) to yellow (highest).
fn level_color(level: usize) -> RGBColor {
    ViridisRGB::get_color((level as f64 + 0.5) / LEVELS as f64)
}

/// The ring that marks the lowest value of a heat map panel: white with black edges, so that
/// it shows on every colour of the map (and on the legend's white).
pub(super) fn ring<C: Clone>(at: C) -> [Circle<C, i32>; 2] {
    [
        Circle::new(at.clone(), 6, BLACK.stroke_width(4)),
        Circle::new(at, 6, WHITE.stroke_width(2)),
    ]
}

/// Every criterion and the compliance over the two varied stiffnesses, one panel each with its
/// own colour bar (log where the values span decades).
pub(super) fn heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    grid: &Grid,
    title: &str,
) -> Result<(), DrawErr> {
    let mut quantities = s.drawn();
    quantities.push(Quantity::Compliance);
    let legend = [
        LegendItem::new(Mark::Square(GREY), "no design (diverged)"),
        LegendItem::new(Mark::Ring, "lowest value of the panel"),
    ];
    let mut notes = grid.notes();
    notes.push(format!(
        "Each panel has its own colour scale, log where its values span more than {LOG_DECADES} decades."
    ));
    notes.extend(s.clamp_notes(&quantities));
    let body = frame(root, title, &legend, &notes)?;
    let cells = body.split_evenly(panel_grid(quantities.len()));
    for (cell, &q) in cells.iter().zip(&quantities) {
        heat_panel(cell, s, grid, q)?;
    }
    Ok(())
}

/// One heat map: `q` over the grid, a ring at its lowest value, and its colour bar.
fn heat_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Sweep,
    grid: &Grid,
    q: Quantity,
) -> Result<(), DrawErr> {
    // The map and its colour bar share this, so that their plot areas line up.
    const X_AREA: u32 = 40;
    let area = area.margin(0, 10, 0, 0).titled(&q.label(), (FONT, 16))?;
    let (w, _) = area.dim_in_pixel();
    let (map_area, bar_area) = area.split_horizontally(w.saturating_sub(74));
    let [xe, ye] = [grid.edges(0), grid.edges(1)];
    let [kx, ky] = grid.rods.map(Quantity::Stiffness);
    let (x_desc, y_desc) = (kx.label(), ky.label());
    let mut chart = panel_chart(
        &map_area,
        &PanelAxes {
            x: &s.scale(kx).spanning(xe[0], xe[xe.len() - 1]),
            y: &s.scale(ky).spanning(ye[0], ye[ye.len() - 1]),
            x_desc: Some(&x_desc),
            y_desc: Some(&y_desc),
            x_area: X_AREA,
            y_area: 62,
            tick_font: TICK_FONT,
        },
    )?;
    let colors = s.scale(q);
    let value = |p: usize| Some(q.of(&s.fig.points[p])).filter(|v| v.is_finite());
    let [nx, ny] = [grid.values[0].len(), grid.values[1].len()];
    let [bx, by] = grid.block;
    // The median of the designs in block (i, j), none where most of its grid points have no
    // design; a block of one cell is that cell's design.
    let block_level = |i: usize, j: usize| -> Option<usize> {
        let block: Vec<usize> = (j * by..((j + 1) * by).min(ny))
            .flat_map(|y| (i * bx..((i + 1) * bx).min(nx)).map(move |x| y * nx + x))
            .collect();
        let mut v: Vec<f64> = block
            .iter()
            .filter_map(|&c| grid.cells[c].and_then(value))
            .collect();
        if v.is_empty() || 2 * v.len() < block.len() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        level(colors, v[(v.len() - 1) / 2])
    };
    let mut rects = Vec::new();
    let (cols, rows) = (nx.div_ceil(bx), ny.div_ceil(by));
    for j in 0..rows {
        let (y0, y1) = (ye[j * by], ye[((j + 1) * by).min(ny)]);
        let mut i = 0;
        // Runs of equal colour along a row are one rectangle.
        while i < cols {
            let k = block_level(i, j);
            let mut end = i + 1;
            while end < cols && block_level(end, j) == k {
                end += 1;
            }
            let fill = k.map_or(GREY, level_color).filled();
            rects.push(Rectangle::new(
                [(xe[i * bx], y0), (xe[(end * bx).min(nx)], y1)],
                fill,
            ));
            i = end;
        }
    }
    chart.draw_series(rects)?;
    let lowest = grid
        .cells
        .iter()
        .filter_map(|&c| c.and_then(|p| Some((p, value(p)?))))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    if let Some((p, _)) = lowest {
        let k = s.fig.points[p].design_kn_per_mm;
        chart.draw_series(ring((k[grid.rods[0]].log10(), k[grid.rods[1]].log10())))?;
    }

    // The colour bar: the levels against the quantity's scale, ticks on the right.
    let (lo, hi) = (colors.data_lo, colors.data_hi);
    let bar_scale = colors.spanning(lo, hi);
    let mut bar = ChartBuilder::on(&bar_area)
        .margin(4)
        .margin_left(6)
        .x_label_area_size(X_AREA)
        .right_y_label_area_size(50)
        .build_cartesian_2d(Ticked::bare(0.0..1.0), bar_scale.coord())?;
    let y_label = |a: &f64| bar_scale.label(*a);
    // Tick marks right before the labels would read as minus signs.
    bar.configure_mesh()
        .disable_x_mesh()
        .disable_y_mesh()
        .set_all_tick_mark_size(0)
        .y_label_formatter(&y_label)
        .label_style((FONT, TICK_FONT))
        .draw()?;
    let step = (hi - lo) / LEVELS as f64;
    bar.draw_series((0..LEVELS).map(|l| {
        let y0 = lo + step * l as f64;
        Rectangle::new([(0.0, y0), (1.0, y0 + step)], level_color(l).filled())
    }))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::tests::grid_sweep;
    use super::*;

    #[test]
    fn grid_cells_come_from_the_ranks() {
        let points = grid_sweep(5);
        let grid = Grid::build(&points, [1, 3], [5, 5]).unwrap();
        assert_eq!(grid.values[0].len(), 5);
        assert_eq!(grid.shared, 0);
        // The designs come row by row with (i + 5 j) % 13 == 5 missing: cells 5, 18 are empty.
        let empty: Vec<usize> = (0..25).filter(|&c| grid.cells[c].is_none()).collect();
        assert_eq!(empty, vec![5, 18]);
        for (c, cell) in grid.cells.iter().enumerate() {
            if let Some(p) = *cell {
                let k = points[p].design_kn_per_mm;
                assert_eq!(k[1], grid.values[0][c % 5]);
                assert_eq!(k[3], grid.values[1][c / 5]);
            }
        }
        let edges = grid.edges(0);
        assert_eq!(edges.len(), 6);
        assert!((edges[0] - (0.14f64.log10() - 0.25)).abs() < 1e-12);
        // A whole missing line is noted; more distinct values than the grid is refused.
        let no_first_column: Vec<PlotPoint> = points
            .iter()
            .copied()
            .filter(|p| p.design_kn_per_mm[1] > 0.15)
            .collect();
        let partial = Grid::build(&no_first_column, [1, 3], [5, 5]).unwrap();
        assert!(
            partial
                .notes()
                .iter()
                .any(|n| n.contains("only 4 of its 5"))
        );
        let err = Grid::build(&points, [1, 3], [4, 5]).unwrap_err();
        assert!(err.contains("5 distinct values"), "{err}");
    }
}
