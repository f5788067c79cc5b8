//! The figures of an optimization run (stiffnesses, criteria, non-dominated set, convergence),
//! PNG and SVG: what they show and what they share (colours, the legend's marks and C0's and
//! C1's markers), one file a figure.

mod bars;
mod basins;
mod convergence;
mod criteria;
mod events;
mod front;
mod progression;
mod speed;
mod stiffness;

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::element::ComposedElement;
use plotters::prelude::*;

pub use basins::{BASINS_FIGURE, write_basins_figure};
pub use events::{EventBars, EventFigures, write_event_figures};
pub use progression::{
    ModelPanel, PROGRESSION_FIGURE, ProgressionFigure, write_progression_figure,
};
pub use speed::SpeedSeries;

use super::frame::{LegendLayout, LegendMark, message};
use super::{BLUE, DrawErr, Figure, PlotError, RED, write_checked};

/// The notes' list of what is not drawn: at most this many events by name.
const LISTED: usize = 6;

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
    /// Where set, the front figure draws this front (an NSGA-II run's over its own
    /// objectives) in place of `front` and C1.
    pub front_over: Option<FrontOver<'a>>,
}

/// A front over objectives of its own, its knee marked.
#[derive(Clone, Copy, Debug)]
pub struct FrontOver<'a> {
    /// The objectives' names, 2 to [`MAX_CRITERIA`].
    pub criteria: &'a [&'a str],
    /// The non-dominated designs, objectives relative to C0's.
    pub points: &'a [Vec<f64>],
    /// The knee's row in `points`.
    pub knee: Option<usize>,
    /// Only designs with every K&C response in range took part.
    pub kc_in_range: bool,
    /// How the knee is chosen, for the notes.
    pub knee_rule: &'a str,
    /// The method whose front it is, where the figures are another's (a comparison's best).
    pub of: Option<&'a str>,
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
    write_checked(
        dir,
        check(fig),
        Kind::ALL.map(|kind| (kind.name(), Plot { fig, kind })),
    )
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
    if let Some(o) = &fig.front_over {
        let m = o.criteria.len();
        if !(2..=MAX_CRITERIA).contains(&m) {
            return Err(format!(
                "a front over {m} objectives: 2 to {MAX_CRITERIA} can be drawn"
            ));
        }
        if let Some(i) = o.points.iter().position(|r| r.len() != m) {
            return Err(format!(
                "row {i} of the front over its objectives has not {m} values"
            ));
        }
        if o.knee.is_some_and(|k| k >= o.points.len()) {
            return Err("the knee is no row of the front".into());
        }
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
            Kind::Stiffness => stiffness::stiffness(root, self.fig, &title),
            Kind::Criteria => criteria::criteria(root, self.fig, &title),
            Kind::Front => match &self.fig.front_over {
                Some(o) => front::front_over(
                    root,
                    o,
                    &format!(
                        "{} — non-dominated set {} (relative to C0)",
                        self.fig.title,
                        o.of.map_or("over the run's objectives".to_string(), |m| format!(
                            "of {m} over its objectives"
                        ))
                    ),
                ),
                None if self.fig.criteria.len() < 2 => {
                    message(root, &title, "one criterion only: no pairs to draw")
                }
                None => front::front(root, self.fig, &title),
            },
            Kind::Convergence if self.fig.convergence.is_empty() => {
                message(root, &title, "no convergence recorded")
            }
            Kind::Convergence => convergence::convergence(root, self.fig, &title),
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
/// The methods' colours, in the order given (repeated past six).
const METHOD_COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
];
/// Fraction of the span left free at each end of an axis.
const PAD: f64 = 0.04;
/// The margin around a chart, and the one on its right (see [`super::frame::Axes`]).
const MARGIN: [u32; 2] = [6, 16];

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

impl LegendMark for Mark {
    const LAYOUT: LegendLayout = LegendLayout::WRAPPED;

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        x: i32,
        y: i32,
    ) -> Result<(), DrawErr> {
        let c = (x + 11, y);
        match *self {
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
        Ok(())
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

/// Whether the positive finite `values` span more than [`LOG_DECADES`].
fn spans_decades(values: impl Iterator<Item = f64>) -> bool {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && *v > 0.0) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    lo < hi && (hi / lo).log10() > LOG_DECADES
}

#[cfg(test)]
mod tests {
    use std::fs;

    use super::super::frame::{LegendItem, legend_rows};
    use super::super::testing::{PNG_SIGNATURE, Rng, TempDir, file_names};
    use super::front::strided;
    use super::*;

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
            front_over: None,
        }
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
        let dir = TempDir::new("optimize-plots", "run");
        let front = synthetic_front(3000);
        let convergence = [synthetic_convergence("cmaes", 40, [2.5, 0.4, 0.55, 0.3])];
        let fig = figures(&front, &C1_RELATIVE, &convergence);
        let paths = write_optimize_figures(&dir.0, &fig).unwrap();
        let expected: Vec<String> = FIGURE_NAMES
            .iter()
            .flat_map(|n| [format!("{n}.png"), format!("{n}.svg")])
            .collect();
        assert_eq!(file_names(&paths), expected);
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
        dir.holds_only(&paths);
    }

    #[test]
    fn a_comparison_has_the_wall_time_panel() {
        let dir = TempDir::new("optimize-plots", "compare");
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
        let dir = TempDir::new("optimize-plots", "two");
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
        let dir = TempDir::new("optimize-plots", "empty");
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
        let dir = TempDir::new("optimize-plots", "refuse");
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
        let dir = TempDir::new("optimize-plots", "huge");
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
        let items: Vec<LegendItem<Mark>> = (0..3)
            .map(|i| {
                let text = format!("method {i}: γ 0.538, HV 0.212 after 1,200 evaluations, 24.0 s");
                LegendItem::new(Mark::Line(method_color(i)), text)
            })
            .collect();
        let rows = legend_rows(&root, &items).map_err(|e| e.0).unwrap();
        assert_eq!(rows.iter().map(Vec::len).collect::<Vec<_>>(), [2, 1]);
        let rows = legend_rows(&root, &items[..1]).map_err(|e| e.0).unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(
            legend_rows(&root, &items[..0])
                .map_err(|e| e.0)
                .unwrap()
                .len(),
            1
        );
    }
}
