//! The figures of a design sweep (scatter plots, histograms, heat maps of the criteria), PNG and SVG.

use std::fs;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::plot::{BLUE, DrawErr, FONT, Figure, PlotError, RED, range, render};

/// One evaluated design as the sweep figures see it (diverged designs are never passed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotPoint {
    /// r1, r2, r3, r4, r5: deg², deg², deg², (m/s²)², deg²; finite, >= 0 (may be 0 or tiny).
    pub criteria: [f64; 5],
    /// Static longitudinal compliance, mm/kN (> 0).
    pub compliance_mm_per_kn: f64,
    /// k1..k5, kN/mm.
    pub design_kn_per_mm: [f64; 5],
    /// Member of the non-dominated set over r1..r5.
    pub non_dominated: bool,
}

/// What the sweep figures show.
#[derive(Clone, Copy, Debug)]
pub struct SweepFigures<'a> {
    /// Heads every figure, e.g. "sweeps/global.toml: 65,536 designs".
    pub title: &'a str,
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
    /// r1..r5 (0-based).
    Criterion(usize),
    Compliance,
    /// k1..k5 (0-based).
    Stiffness(usize),
}

const CRITERIA: [Quantity; 5] = [
    Quantity::Criterion(0),
    Quantity::Criterion(1),
    Quantity::Criterion(2),
    Quantity::Criterion(3),
    Quantity::Criterion(4),
];

impl Quantity {
    fn of(self, p: &PlotPoint) -> f64 {
        match self {
            Quantity::Criterion(i) => p.criteria[i],
            Quantity::Compliance => p.compliance_mm_per_kn,
            Quantity::Stiffness(i) => p.design_kn_per_mm[i],
        }
    }

    fn name(self) -> String {
        match self {
            Quantity::Criterion(i) => format!("r{}", i + 1),
            Quantity::Compliance => "compliance".to_string(),
            Quantity::Stiffness(i) => format!("k{}", i + 1),
        }
    }

    /// Axis label with units.
    fn label(self) -> String {
        match self {
            Quantity::Criterion(3) => "r4 ((m/s²)²)".to_string(),
            Quantity::Criterion(i) => format!("r{} (deg²)", i + 1),
            Quantity::Compliance => "longitudinal compliance (mm/kN)".to_string(),
            Quantity::Stiffness(i) => format!("k{} (kN/mm)", i + 1),
        }
    }
}

/// A quantity spanning more than this many decades gets a log axis.
const LOG_DECADES: f64 = 2.0;
/// A log axis reaches at most this many decades below the largest value; smaller values and
/// zeros are raised to a floor there, so that a stray 1e-30 does not flatten the rest.
const MAX_LOG_DECADES: f64 = 10.0;

/// One axis (or colour scale): linear, or log10 of the value.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Scale {
    pub(super) log: bool,
    /// The drawn range, in axis units (the value, or its log10 on a log axis).
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// The range of the data alone, in axis units (what histogram bins and colours span).
    data_lo: f64,
    data_hi: f64,
    /// Log axis only: finite values below this (zeros too) are drawn at it.
    pub(super) floor: f64,
    /// How many values were raised to `floor`.
    pub(super) clamped: usize,
    /// About how many labelled ticks the axis gets.
    ticks: usize,
}

/// Labelled ticks of an axis in a small panel (see [`Scale::with_ticks`] for a large one).
const TICKS: usize = 4;

impl Scale {
    /// Fits the finite `values`: a log axis if they span more than [`LOG_DECADES`] (or
    /// `force_log`) and some are positive, else linear; `pad` widens the drawn range by that
    /// fraction of the span on each side.
    pub(super) fn fit(values: impl Iterator<Item = f64>, force_log: bool, pad: f64) -> Scale {
        let finite: Vec<f64> = values.filter(|v| v.is_finite()).collect();
        let max = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min_pos = finite
            .iter()
            .copied()
            .filter(|&v| v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let log = max > 0.0 && (force_log || (max / min_pos).log10() > LOG_DECADES);
        if !log {
            let data = range(finite.iter().copied(), false, 0.0);
            let drawn = range(finite.iter().copied(), false, pad);
            return Scale::linear_with_data(drawn, data);
        }
        let lowest = min_pos.max(max * 10f64.powf(-MAX_LOG_DECADES));
        // At least a decade of room below the smallest value keeps the clamped designs apart
        // from it; a power of ten reads well in the note.
        let floor = if finite.iter().any(|&v| v < lowest) {
            10f64.powf((lowest.log10() - 1.0).floor())
        } else {
            lowest
        };
        let clamped = finite.iter().filter(|&&v| v < floor).count();
        let ends = [floor.log10(), max.log10()];
        let data = range(ends.into_iter(), false, 0.0);
        let drawn = range(ends.into_iter(), false, pad);
        Scale {
            log: true,
            lo: drawn.start,
            hi: drawn.end,
            data_lo: data.start,
            data_hi: data.end,
            floor,
            clamped,
            ticks: TICKS,
        }
    }

    pub(super) fn linear(lo: f64, hi: f64) -> Scale {
        Scale::linear_with_data(lo..hi, lo..hi)
    }

    fn linear_with_data(drawn: std::ops::Range<f64>, data: std::ops::Range<f64>) -> Scale {
        Scale {
            log: false,
            lo: drawn.start,
            hi: drawn.end,
            data_lo: data.start,
            data_hi: data.end,
            floor: f64::NEG_INFINITY,
            clamped: 0,
            ticks: TICKS,
        }
    }

    /// The same scale drawn over `lo..hi` (axis units) instead.
    fn spanning(&self, lo: f64, hi: f64) -> Scale {
        Scale {
            lo,
            hi,
            ..self.clone()
        }
    }

    /// The same scale with about `ticks` labelled ticks.
    pub(super) fn with_ticks(&self, ticks: usize) -> Scale {
        Scale {
            ticks,
            ..self.clone()
        }
    }

    /// The step of a linear axis's ticks.
    fn linear_step(&self) -> f64 {
        nice_step((self.hi - self.lo) / self.ticks as f64)
    }

    /// Where `v` goes on this axis; `None` for a value that is not finite.
    pub(super) fn axis(&self, v: f64) -> Option<f64> {
        if !v.is_finite() {
            None
        } else if self.log {
            Some(v.max(self.floor).log10())
        } else {
            Some(v)
        }
    }

    /// See [`Scale::fine`].
    const FINE_LOG_DECADES: f64 = 2.5;

    /// Whether this is a log axis labelled at 1, 2 and 5 in each decade: one of at most
    /// [`Self::FINE_LOG_DECADES`] decades between 0.01 and 10⁴, where those labels are short plain
    /// numbers. Other log axes are labelled at powers of ten.
    fn fine(&self) -> bool {
        self.log && self.hi - self.lo <= Self::FINE_LOG_DECADES && self.lo >= -2.0 && self.hi <= 4.0
    }

    /// Labelled ticks and the extra (light) grid lines, in axis units.
    fn ticks(&self) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = (self.lo, self.hi);
        if !self.log {
            let step = self.linear_step();
            return (multiples(lo, hi, step), multiples(lo, hi, step / 2.0));
        }
        let decades = hi - lo;
        let (first, last) = (lo.floor() as i32, hi.ceil() as i32);
        let inside = |a: f64| a >= lo - 1e-9 && a <= hi + 1e-9;
        let mut major = Vec::new();
        let mut minor = Vec::new();
        if self.fine() {
            for e in first..=last {
                for m in 1..=9 {
                    let a = f64::from(e) + f64::from(m).log10();
                    if inside(a) {
                        if matches!(m, 1 | 2 | 5) {
                            major.push(a);
                        } else {
                            minor.push(a);
                        }
                    }
                }
            }
        } else {
            let step = (decades / (self.ticks + 1) as f64).ceil().max(1.0) as i32;
            for e in first..=last {
                let a = f64::from(e);
                if e.rem_euclid(step) == 0 && inside(a) {
                    major.push(a);
                } else if step > 1 && inside(a) {
                    minor.push(a);
                }
                // Beyond four decades, lines at 2..9 times each power would crowd the grid.
                if step == 1 && decades <= 4.0 {
                    minor.extend(
                        (2..=9)
                            .map(|m| a + f64::from(m).log10())
                            .filter(|&a| inside(a)),
                    );
                }
            }
        }
        if major.len() < 2 {
            // Less than a 1-2-5 interval: ordinary ticks of the value itself.
            let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
            let step = nice_step((b - a) / self.ticks as f64);
            major = multiples(a, b, step)
                .into_iter()
                .filter(|&v| v > 0.0)
                .map(f64::log10)
                .collect();
            minor.clear();
        }
        (major, minor)
    }

    /// The text of a tick at `a` (axis units).
    pub(super) fn label(&self, a: f64) -> String {
        if !self.log {
            return fmt_linear(a, self.linear_step());
        }
        if !self.fine() && (a - a.round()).abs() < 1e-9 {
            format!("10{}", superscript(a.round() as i32))
        } else {
            fmt_value(10f64.powf(a))
        }
    }

    /// The plotters axis: this range with these ticks.
    pub(super) fn coord(&self) -> Ticked {
        let (major, minor) = self.ticks();
        Ticked {
            linear: (self.lo..self.hi).into(),
            major,
            minor,
        }
    }

    /// Says which values a log axis raised to its floor, if any.
    fn clamp_note(&self, q: Quantity) -> Option<String> {
        (self.log && self.clamped > 0).then(|| {
            let floor = fmt_value(self.floor);
            format!(
                "{}: {} values below {floor} (zeros included) are drawn at {floor} on the log axis",
                q.name(),
                thousands(self.clamped),
            )
        })
    }
}

/// A linear plotters axis (in a [`Scale`]'s axis units) with the scale's own ticks: labelled ones
/// and the light grid lines between them.
pub(super) struct Ticked {
    linear: RangedCoordf64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ticked {
    /// An axis over `range` with no ticks at all.
    fn bare(range: std::ops::Range<f64>) -> Ticked {
        Ticked {
            linear: range.into(),
            major: Vec::new(),
            minor: Vec::new(),
        }
    }
}

impl Ranged for Ticked {
    // The labels come from `Scale::label` through the mesh's formatter.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.linear.range()
    }
}

/// 1, 2 or 5 times a power of ten, the nearest to `raw`.
fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(raw.log10().floor());
    let f = raw / e;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    m * e
}

/// The multiples of `step` within `lo..=hi` (at most a few hundred).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(step > 0.0 && lo.is_finite() && hi.is_finite()) || (hi - lo) / step > 500.0 {
        return Vec::new();
    }
    let tol = 1e-9 * step;
    let first = ((lo - tol) / step).ceil() as i64;
    let last = ((hi + tol) / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick of a linear axis whose ticks are `step` apart.
fn fmt_linear(v: f64, step: f64) -> String {
    let big = v.abs().max(step);
    if step >= 1e-3 && big < 1e5 {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        let s = format!("{v:.decimals$}");
        // "-0.00" would be a negative zero
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            return s.trim_start_matches('-').to_string();
        }
        s
    } else {
        fmt_value(v)
    }
}

/// A value in three significant digits: plain between 0.001 and 9999, else as `m·10ⁿ`.
pub(super) fn fmt_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mut e = v.abs().log10().floor() as i32;
    if (-3..=3).contains(&e) {
        let decimals = (2 - e).max(0) as usize;
        return trim_zeros(format!("{v:.decimals$}"));
    }
    let mut m = v / 10f64.powi(e);
    if (m.abs() * 100.0).round() >= 1000.0 {
        m /= 10.0;
        e += 1;
    }
    let m = trim_zeros(format!("{m:.2}"));
    match m.as_str() {
        "1" => format!("10{}", superscript(e)),
        "-1" => format!("-10{}", superscript(e)),
        _ => format!("{m}·10{}", superscript(e)),
    }
}

fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `n` with thousands separators: 65536 -> "65,536".
pub(super) fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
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

/// Two designs closer than this (relative) sit on the same grid line.
const SAME_GRID_VALUE: f64 = 1e-9;

/// The cells of a 2-variable grid sweep.
#[derive(Debug)]
struct Grid {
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
    fn build(points: &[PlotPoint], rods: [usize; 2], size: [usize; 2]) -> Result<Grid, String> {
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

/// The designs and everything fitted to them once, shared by all the figures.
struct Sweep<'a> {
    fig: &'a SweepFigures<'a>,
    /// Axes of r1..r5, fitted to all the designs.
    criteria: [Scale; 5],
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
            criteria: CRITERIA.map(|q| fit(q, false)),
            compliance: fit(Quantity::Compliance, false),
            stiffness: [0, 1, 2, 3, 4].map(|i| fit(Quantity::Stiffness(i), true)),
            non_dominated: points.iter().filter(|p| p.non_dominated).count(),
            grid,
        }
    }

    fn scale(&self, q: Quantity) -> &Scale {
        match q {
            Quantity::Criterion(i) => &self.criteria[i],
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
    fn dot_legend(&self, shown: &Shown) -> Vec<LegendItem> {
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
            LegendItem::dot(BLUE, designs),
            LegendItem::dot(
                RED,
                format!(
                    "non-dominated over r1..r5 ({}, all shown)",
                    thousands(self.non_dominated)
                ),
            ),
        ]
    }

    fn clamp_notes(&self, quantities: &[Quantity]) -> Vec<String> {
        quantities
            .iter()
            .filter_map(|&q| self.scale(q).clamp_note(q))
            .collect()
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
            Kind::ScatterMatrix => {
                let (shown, title) = dots(10);
                scatter_matrix(root, s, &shown, &title)
            }
            Kind::Histograms => histograms(root, s, &s.title(kind, None)),
            Kind::R4VsCompliance => {
                let (shown, title) = dots(1);
                r4_vs_compliance(root, s, &shown, &title)
            }
            Kind::CriteriaVsDesign if s.fig.varied.is_empty() => {
                message(root, &s.title(kind, None), "no rod varies in this sweep")
            }
            Kind::CriteriaVsDesign => {
                let (shown, title) = dots(5 * s.fig.varied.len());
                criteria_vs_design(root, s, &shown, &title)
            }
            Kind::Heatmap => match &s.grid {
                Some(grid) => heatmap(root, s, grid, &s.title(kind, None)),
                None => message(root, &s.title(kind, None), "not a grid sweep"),
            },
        }
    }
}

const GREY: RGBColor = RGBColor(200, 200, 200);
const NOTE_COLOR: RGBColor = RGBColor(80, 80, 80);
const TICK_FONT: u32 = 12;

#[derive(Clone, Copy)]
enum Marker {
    Dot,
    Square,
    /// See [`ring`] (the item's colour is not used).
    Ring,
}

struct LegendItem {
    marker: Marker,
    color: RGBColor,
    text: String,
}

impl LegendItem {
    fn dot(color: RGBColor, text: String) -> Self {
        LegendItem {
            marker: Marker::Dot,
            color,
            text,
        }
    }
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

/// Draws `title` atop `root` and returns the area below it. A long title (the caller's part
/// is free text) gets a smaller font rather than running off the figure.
pub(super) fn titled<DB: DrawingBackend>(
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
fn frame<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    legend: &[LegendItem],
    notes: &[String],
) -> Result<DrawingArea<DB, Shift>, DrawErr> {
    root.fill(&WHITE)?;
    let body = titled(root, title)?;
    let (strip, body) = body.split_vertically(26);
    draw_legend(&strip, legend)?;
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

/// The legend's items in one centred row.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    items: &[LegendItem],
) -> Result<(), DrawErr> {
    const MARK: i32 = 18;
    const GAP: i32 = 36;
    let style = TextStyle::from((FONT, 15).into_font()).pos(Pos::new(HPos::Left, VPos::Center));
    let mut widths = Vec::with_capacity(items.len());
    for item in items {
        widths.push(area.estimate_text_size(&item.text, &style)?.0 as i32);
    }
    let total: i32 = widths.iter().map(|w| w + MARK).sum::<i32>() + GAP * (items.len() as i32 - 1);
    let (w, h) = area.dim_in_pixel();
    let mut x = ((w as i32 - total) / 2).max(4);
    let y = h as i32 / 2;
    for (item, width) in items.iter().zip(widths) {
        let fill = item.color.filled();
        match item.marker {
            Marker::Dot => area.draw(&Circle::new((x + 6, y), 5, fill))?,
            Marker::Square => area.draw(&Rectangle::new([(x, y - 6), (x + 12, y + 6)], fill))?,
            Marker::Ring => {
                for circle in ring((x + 6, y)) {
                    area.draw(&circle)?;
                }
            }
        }
        area.draw_text(&item.text, &style, (x + MARK, y))?;
        x += MARK + width + GAP;
    }
    Ok(())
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
    let mut chart = ChartBuilder::on(area)
        .margin(4)
        .margin_right(14)
        .x_label_area_size(axes.x_area)
        .y_label_area_size(axes.y_area)
        .build_cartesian_2d(axes.x.coord(), axes.y.coord())?;
    let x_label = |a: &f64| axes.x.label(*a);
    let y_label = |a: &f64| axes.y.label(*a);
    let mut mesh = chart.configure_mesh();
    mesh.x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style((FONT, axes.tick_font))
        .axis_desc_style((FONT, axes.tick_font + 2))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240));
    if let Some(desc) = axes.x_desc {
        mesh.x_desc(desc);
    }
    if let Some(desc) = axes.y_desc {
        mesh.y_desc(desc);
    }
    mesh.draw()?;
    Ok(chart)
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

/// r(i+1) against r(j+1) for every pair, as a lower triangle: rows r2..r5, columns r1..r4.
fn scatter_matrix<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    shown: &Shown,
    title: &str,
) -> Result<(), DrawErr> {
    let body = frame(root, title, &s.dot_legend(shown), &s.clamp_notes(&CRITERIA))?;
    let cells = body.split_evenly((4, 4));
    for row in 0..4 {
        for col in 0..=row {
            let (x, y) = (CRITERIA[col], CRITERIA[row + 1]);
            let (x_desc, y_desc) = (x.label(), y.label());
            let mut chart = panel_chart(
                &cells[row * 4 + col],
                &PanelAxes {
                    x: s.scale(x),
                    y: s.scale(y),
                    x_desc: Some(&x_desc),
                    y_desc: Some(&y_desc),
                    x_area: 40,
                    y_area: 64,
                    tick_font: TICK_FONT,
                },
            )?;
            dots(&mut chart, s, shown, [x, y], 1.5)?;
        }
    }
    Ok(())
}

/// Bins of one histogram.
const BINS: usize = 40;

/// Every criterion and the compliance: counts of all designs, the non-dominated ones over them.
fn histograms<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    title: &str,
) -> Result<(), DrawErr> {
    let total = s.fig.points.len();
    let legend = [
        LegendItem {
            marker: Marker::Square,
            color: BLUE,
            text: format!("all designs ({})", thousands(total)),
        },
        LegendItem {
            marker: Marker::Square,
            color: RED,
            text: format!("non-dominated over r1..r5 ({})", thousands(s.non_dominated)),
        },
    ];
    let mut quantities = CRITERIA.to_vec();
    quantities.push(Quantity::Compliance);
    let mut notes = s.clamp_notes(&quantities);
    notes.push(format!(
        "{BINS} bins, evenly spaced on each axis (in log10 of the value on a log axis)"
    ));
    let body = frame(root, title, &legend, &notes)?;
    let cells = body.split_evenly((2, 3));
    for (cell, &q) in cells.iter().zip(&quantities) {
        histogram(cell, s, q)?;
    }
    Ok(())
}

/// One histogram: `q` of all designs in [`BINS`] bins over its data range, the non-dominated
/// designs' counts over them.
fn histogram<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Sweep,
    q: Quantity,
) -> Result<(), DrawErr> {
    let scale = s.scale(q);
    let (lo, hi) = (scale.data_lo, scale.data_hi);
    let width = (hi - lo) / BINS as f64;
    let mut counts = [[0usize; BINS]; 2];
    for p in s.fig.points {
        if let Some(a) = scale.axis(q.of(p)) {
            let bin = (((a - lo) / width) as usize).min(BINS - 1);
            counts[0][bin] += 1;
            if p.non_dominated {
                counts[1][bin] += 1;
            }
        }
    }
    let top = counts[0].iter().copied().max().unwrap_or(0).max(1) as f64;
    let x_desc = q.label();
    let mut chart = panel_chart(
        area,
        &PanelAxes {
            x: &scale.spanning(lo - 0.02 * (hi - lo), hi + 0.02 * (hi - lo)),
            y: &Scale::linear(0.0, top * 1.08),
            x_desc: Some(&x_desc),
            y_desc: Some("designs"),
            x_area: 40,
            y_area: 56,
            tick_font: TICK_FONT,
        },
    )?;
    let fills = [BLUE.mix(0.6).filled(), RED.mix(0.85).filled()];
    for (bins, fill) in counts.iter().zip(fills) {
        chart.draw_series(
            bins.iter()
                .enumerate()
                .filter(|(_, n)| **n > 0)
                .map(|(b, &n)| {
                    let x0 = lo + width * b as f64;
                    Rectangle::new([(x0, 0.0), (x0 + width, n as f64)], fill)
                }),
        )?;
    }
    Ok(())
}

/// The bump criterion against the static longitudinal compliance, one large panel.
fn r4_vs_compliance<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    shown: &Shown,
    title: &str,
) -> Result<(), DrawErr> {
    let (x, y) = (Quantity::Compliance, Quantity::Criterion(3));
    let body = frame(root, title, &s.dot_legend(shown), &s.clamp_notes(&[x, y]))?;
    let (x_desc, y_desc) = (x.label(), y.label());
    let area = body.margin(6, 6, 10, 16);
    let mut chart = panel_chart(
        &area,
        &PanelAxes {
            x: &s.scale(x).with_ticks(8),
            y: &s.scale(y).with_ticks(8),
            x_desc: Some(&x_desc),
            y_desc: Some(&y_desc),
            x_area: 56,
            y_area: 72,
            tick_font: 16,
        },
    )?;
    dots(&mut chart, s, shown, [x, y], 2.5)
}

/// Each criterion (rows) against each varied stiffness (columns).
fn criteria_vs_design<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    shown: &Shown,
    title: &str,
) -> Result<(), DrawErr> {
    let varied = s.varied();
    let body = frame(root, title, &s.dot_legend(shown), &s.clamp_notes(&CRITERIA))?;
    let cells = body.split_evenly((5, varied.len()));
    for (row, &y) in CRITERIA.iter().enumerate() {
        for (col, &x) in varied.iter().enumerate() {
            // Only the outer panels carry the descriptions; the sizes stay shared.
            let x_desc = (row == 4).then(|| x.label());
            let y_desc = (col == 0).then(|| y.label());
            let mut chart = panel_chart(
                &cells[row * varied.len() + col],
                &PanelAxes {
                    x: s.scale(x),
                    y: s.scale(y),
                    x_desc: x_desc.as_deref(),
                    y_desc: y_desc.as_deref(),
                    x_area: 38,
                    y_area: 64,
                    tick_font: TICK_FONT,
                },
            )?;
            dots(&mut chart, s, shown, [x, y], 1.0)?;
        }
    }
    Ok(())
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
fn ring<C: Clone>(at: C) -> [Circle<C, i32>; 2] {
    [
        Circle::new(at.clone(), 6, BLACK.stroke_width(4)),
        Circle::new(at, 6, WHITE.stroke_width(2)),
    ]
}

/// Every criterion and the compliance over the two varied stiffnesses, one panel each with its
/// own colour bar (log where the values span decades).
fn heatmap<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    s: &Sweep,
    grid: &Grid,
    title: &str,
) -> Result<(), DrawErr> {
    let mut quantities = CRITERIA.to_vec();
    quantities.push(Quantity::Compliance);
    let legend = [
        LegendItem {
            marker: Marker::Square,
            color: GREY,
            text: "no design (diverged)".to_string(),
        },
        LegendItem {
            marker: Marker::Ring,
            color: WHITE,
            text: "lowest value of the panel".to_string(),
        },
    ];
    let mut notes = grid.notes();
    notes.push(format!(
        "Each panel has its own colour scale, log where its values span more than {LOG_DECADES} decades."
    ));
    notes.extend(s.clamp_notes(&quantities));
    let body = frame(root, title, &legend, &notes)?;
    let cells = body.split_evenly((2, 3));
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
    use super::*;
    use std::time::Instant;

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

    /// A fresh, empty directory under the system temp dir, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!(
                "silentblock-sweep-plots-{}-{}",
                name,
                std::process::id()
            ));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            if std::env::var_os("SWEEP_PLOTS_KEEP").is_none() {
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

    /// A design with criteria that depend on the stiffnesses over several decades, like the
    /// real ones, and a few exact zeros; `non_dominated` is set by [`mark_front`].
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
        PlotPoint {
            criteria,
            compliance_mm_per_kn: 1.0 / k[0] + 0.5 / k[2] + 0.3 / k[3] + 0.02 * rng.next(),
            design_kn_per_mm: k,
            non_dominated: false,
        }
    }

    /// Marks the best 2% of the designs by a weighted sum of the log criteria as the
    /// "non-dominated" ones: a stand-in for the real front (quadratic to find), clustered in
    /// the good corners as that is.
    fn mark_front(points: &mut [PlotPoint]) {
        let score = |p: &PlotPoint| -> f64 {
            p.criteria.iter().map(|c| c.max(1e-9).log10()).sum::<f64>()
                + 4.0 * p.criteria[3].log10()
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
    fn grid_sweep(n: usize) -> Vec<PlotPoint> {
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

    fn names(paths: &[PathBuf]) -> Vec<String> {
        paths
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect()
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
        let dir = TempDir::new("random");
        let points = random_sweep(2000);
        let fig = SweepFigures {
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
        assert_eq!(names(&paths), expected);
        check_files(&paths, "r4 ((m/s²)²)");
        let svg = |name: &str| fs::read_to_string(dir.0.join(name)).unwrap();
        assert!(svg("r4_vs_compliance.svg").contains("longitudinal compliance (mm/kN)"));
        assert!(svg("criteria_vs_design.svg").contains("k3 (kN/mm)"));
        assert!(svg("histograms.svg").contains("r4 ((m/s²)²)"));
        // 2,000 designs fit the budget: nothing is subsampled.
        assert!(!svg("scatter_matrix.svg").contains("designs shown"));
        // The zeros of r1 sit on its log axis's floor, and a note says so.
        assert!(svg("scatter_matrix.svg").contains("zeros included"));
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
    fn grid_sweep_writes_the_heat_map() {
        let dir = TempDir::new("grid");
        let points = grid_sweep(40);
        let fig = SweepFigures {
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

    #[test]
    fn bad_requests_are_refused_before_writing() {
        let dir = TempDir::new("refuse");
        let points = grid_sweep(4);
        let cases = [
            (&[1, 5][..], None, "varied rod index 5"),
            (&[1, 3, 1][..], None, "k2 is listed twice"),
            (&[1][..], Some([4, 4]), "needs two varied rods"),
            (&[1, 3][..], Some([3, 4]), "distinct values"),
        ];
        for (varied, grid, expected) in cases {
            let fig = SweepFigures {
                title: "bad",
                points: &points,
                varied,
                grid,
            };
            let err = write_sweep_figures(&dir.0.join("out"), &fig).unwrap_err();
            assert!(err.to_string().contains(expected), "{err}");
        }
        assert!(!dir.0.join("out").exists());
    }

    #[test]
    fn no_designs_say_so() {
        let dir = TempDir::new("empty");
        for grid in [None, Some([8, 8])] {
            let fig = SweepFigures {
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
        let dir = TempDir::new("odd");
        let mut points = grid_sweep(6);
        points[0].criteria = [f64::NAN, f64::INFINITY, -1.0, f64::NEG_INFINITY, 0.0];
        points[1].compliance_mm_per_kn = f64::NAN;
        points[2].design_kn_per_mm[1] = f64::INFINITY;
        for (varied, grid) in [
            (&[1usize, 3][..], Some([6, 6])),
            (&[3][..], None),
            (&[][..], None),
        ] {
            for n in [1, 2, points.len()] {
                let fig = SweepFigures {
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

    #[test]
    fn log_axes_where_the_data_spans_decades() {
        let fit = |v: &[f64]| Scale::fit(v.iter().copied(), false, 0.0);
        let linear = fit(&[0.5, 1.0, 30.0]);
        assert!(!linear.log);
        assert_eq!((linear.lo, linear.hi), (0.5, 30.0));
        let log = fit(&[1e-6, 1e-3, 10.0]);
        assert!(log.log);
        assert!((log.lo + 6.0).abs() < 1e-12 && (log.hi - 1.0).abs() < 1e-12);
        assert_eq!(log.clamped, 0);
        // Zeros go a decade below the smallest positive value, counted for the note.
        let zeros = fit(&[0.0, 0.0, 1e-6, 10.0]);
        assert!(zeros.log && zeros.clamped == 2);
        assert!((zeros.floor - 1e-7).abs() < 1e-20);
        assert_eq!(zeros.axis(0.0), Some(zeros.floor.log10()));
        assert!(
            zeros
                .clamp_note(Quantity::Criterion(0))
                .unwrap()
                .contains("2 values below 10⁻⁷")
        );
        // Zeros alone do not make a log axis; nor does non-finite input break anything.
        assert!(!fit(&[0.0, 1.0, 3.0]).log);
        assert!(!fit(&[0.0, 0.0]).log);
        let junk = fit(&[f64::NAN, f64::INFINITY, 1e-9, 1.0]);
        assert!(junk.log && junk.axis(f64::NAN).is_none());
        // A stray tiny value is clamped rather than stretching the axis.
        let tiny = fit(&[1e-30, 1e-3, 1.0]);
        assert!(tiny.lo >= -MAX_LOG_DECADES - 1.0 - 1e-9 && tiny.clamped == 1);
        // Stiffness axes are log even within two decades, labelled 1-2-5.
        let k = Scale::fit([0.14, 14.0].into_iter(), true, 0.0);
        assert!(k.log);
        let labels: Vec<String> = k.ticks().0.iter().map(|&a| k.label(a)).collect();
        assert_eq!(labels, ["0.2", "0.5", "1", "2", "5", "10"]);
        let wide: Vec<String> = log.ticks().0.iter().map(|&a| log.label(a)).collect();
        // Seven decades: every other power of ten is labelled, the rest are light lines.
        assert_eq!(wide, ["10⁻⁶", "10⁻⁴", "10⁻²", "10⁰"]);
        let lin: Vec<String> = linear.ticks().0.iter().map(|&a| linear.label(a)).collect();
        assert_eq!(lin, ["5", "10", "15", "20", "25", "30"]);
    }

    #[test]
    fn number_formats() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(65_536), "65,536");
        assert_eq!(thousands(1_234_567), "1,234,567");
        assert_eq!(fmt_value(0.2000000001), "0.2");
        assert_eq!(fmt_value(2e-6), "2·10⁻⁶");
        assert_eq!(fmt_value(1e-7), "10⁻⁷");
        assert_eq!(fmt_value(12345.0), "1.23·10⁴");
        assert_eq!(fmt_value(9.999e-5), "10⁻⁴");
        assert_eq!(fmt_linear(-0.0001, 0.5), "0.0");
        assert_eq!(fmt_linear(2.5, 0.5), "2.5");
        assert_eq!(nice_step(0.3), 0.2);
        assert_eq!(nice_step(0.4), 0.5);
        assert_eq!(nice_step(8.0), 10.0);
        assert_eq!(nice_step(0.0), 1.0);
    }

    /// The size the figures are drawn for: 65,536 designs, random and on a 256 × 256 grid.
    /// Prints the time taken and the file sizes (run with `--nocapture`).
    #[test]
    fn figures_of_65536_designs() {
        let dir = TempDir::new("big");
        let random = random_sweep(65_536);
        let grid = grid_sweep(256);
        for (name, points, varied, size) in [
            ("random", &random, &[0usize, 1, 2, 3, 4][..], None),
            ("grid", &grid, &[1, 3][..], Some([256, 256])),
        ] {
            let out = dir.0.join(name);
            let title = format!("synthetic {name}: {} designs", thousands(points.len()));
            let fig = SweepFigures {
                title: &title,
                points,
                varied,
                grid: size,
            };
            let start = Instant::now();
            let paths = write_sweep_figures(&out, &fig).unwrap();
            let elapsed = start.elapsed();
            let sizes: Vec<String> = paths
                .iter()
                .map(|p| {
                    let kib = fs::metadata(p).unwrap().len() / 1024;
                    format!("{} {kib} KiB", p.file_name().unwrap().to_string_lossy())
                })
                .collect();
            println!(
                "{name}: {} designs, {} files in {:.2} s: {}",
                points.len(),
                paths.len(),
                elapsed.as_secs_f64(),
                sizes.join(", ")
            );
        }
    }
}
