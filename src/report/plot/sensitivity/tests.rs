//! The tests of the sensitivity figure: the files written, what they say, what is refused.

use super::super::FIGURE_SIZE;
use super::super::testing::{Rng, TempDir, check_figure_files, file_names};
use super::*;
use std::fs;

const RODS: [&str; 5] = ["k1", "k2", "k3", "k4", "k5"];

const NAMES: [&str; 10] = [
    "r1",
    "r2",
    "r3",
    "r4",
    "r4 (log)",
    "r5",
    "deflection",
    "r4@bump 60",
    "r4@pothole 60",
    "r4@washboard 90",
];

const NOTE: &str = "Saltelli design, N = 4096 base points (28,672 evaluations); first order by Saltelli 2010, total by Jansen; intervals: 95 % bootstrap percentiles.";

/// The indices of one criterion, and their intervals, as owned values.
#[derive(Clone)]
struct Owned {
    first: Vec<f64>,
    first_ci: Vec<[f64; 2]>,
    total: Vec<f64>,
    total_ci: Vec<[f64; 2]>,
}

impl Owned {
    fn view<'a>(&'a self, name: &'a str) -> CriterionIndices<'a> {
        CriterionIndices {
            name,
            first: &self.first,
            first_ci: &self.first_ci,
            total: &self.total,
            total_ci: &self.total_ci,
        }
    }
}

/// Plausible indices of `rods` rods: first orders summing to under 1, totals above them, some
/// intervals past 0 (a small index estimated slightly negative).
fn synthetic(rng: &mut Rng, rods: usize) -> Owned {
    let weights: Vec<f64> = (0..rods).map(|_| rng.next().powi(2)).collect();
    let sum: f64 = weights.iter().sum::<f64>().max(1e-9);
    let first: Vec<f64> = weights.iter().map(|w| 0.85 * w / sum).collect();
    let total: Vec<f64> = first.iter().map(|s| s + 0.1 * rng.next()).collect();
    let ci = |v: f64, rng: &mut Rng| {
        let half = 0.02 + 0.05 * rng.next();
        [v - half, v + half]
    };
    Owned {
        first_ci: first.iter().map(|&v| ci(v, rng)).collect(),
        total_ci: total.iter().map(|&v| ci(v, rng)).collect(),
        first,
        total,
    }
}

/// Every file is a PNG of [`FIGURE_SIZE`] or a complete SVG.
fn check_files(paths: &[PathBuf]) {
    assert_eq!(file_names(paths), ["sensitivity.png", "sensitivity.svg"]);
    check_figure_files(paths, FIGURE_SIZE);
}

/// The SVG's text elements' contents.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let start = t.find('>')? + 1;
            let end = t.find("</text>")?;
            Some(t[start..end].trim().to_string())
        })
        .collect()
}

#[test]
fn ten_criteria_over_five_rods_write_both_files() {
    let dir = TempDir::new("sensitivity-plots", "ten");
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let owned: Vec<Owned> = NAMES.iter().map(|_| synthetic(&mut rng, 5)).collect();
    let criteria: Vec<CriterionIndices> = owned.iter().zip(NAMES).map(|(o, n)| o.view(n)).collect();
    let fig = SensitivityFigure {
        title: "sweeps/sensitivity.toml",
        vary: &RODS,
        criteria: &criteria,
        note: NOTE,
    };
    let paths = write_sensitivity_figure(&dir.0, &fig).unwrap();
    check_files(&paths);
    dir.holds_only(&paths);
    let svg = dir.svg("sensitivity.svg");
    let texts = texts(&svg);
    for name in NAMES {
        assert_eq!(
            texts.iter().filter(|t| *t == name).count(),
            1,
            "one caption {name:?}"
        );
    }
    for rod in RODS {
        assert_eq!(
            texts.iter().filter(|t| *t == rod).count(),
            NAMES.len(),
            "{rod} under every panel"
        );
    }
    for text in [
        "first order S_i",
        "total S_Ti",
        "95 % bootstrap interval",
        "sweeps/sensitivity.toml — variance-based (Sobol)",
        "N = 4096 base points (28,672 evaluations)",
    ] {
        assert!(svg.contains(text), "no {text:?}");
    }
    // Everything finite: nothing noted as absent.
    assert!(!svg.contains("Not drawn") && !svg.contains("n/a"));
    // Four rows of three columns: the axis description in the leftmost column only.
    assert_eq!(grid(NAMES.len()), (4, 3));
    assert_eq!(texts.iter().filter(|t| *t == "index").count(), 4);
}

#[test]
fn panels_fit_a_grid_of_up_to_three_columns() {
    for n in 1..=MAX_CRITERIA {
        let (rows, cols) = grid(n);
        assert!((1..=3).contains(&cols), "{n}: {cols} columns");
        assert!(
            rows * cols >= n && (rows - 1) * cols < n,
            "{n}: {rows} x {cols}"
        );
    }
    assert_eq!(grid(1), (1, 1));
    assert_eq!(grid(2), (1, 2));
    assert_eq!(grid(4), (2, 2));
    assert_eq!(grid(5), (2, 3));
    assert_eq!(grid(12), (4, 3));
}

#[test]
fn the_axis_reaches_past_0_and_1_only_for_the_data() {
    let within = Owned {
        first: vec![0.2, 0.5],
        first_ci: vec![[0.1, 0.3], [0.4, 0.6]],
        total: vec![0.3, 0.7],
        total_ci: vec![[0.2, 0.4], [0.6, 0.8]],
    };
    let (lo, hi) = panel_range(&within.view("r4"));
    assert_eq!(lo, 0.0);
    assert!((1.0..1.05).contains(&hi), "{hi}");
    let past = Owned {
        first: vec![-0.01, 0.9],
        first_ci: vec![[-0.06, 0.04], [0.8, 1.0]],
        total: vec![0.02, 1.1],
        total_ci: vec![[f64::NAN, 0.1], [1.0, 1.2]],
    };
    let (lo, hi) = panel_range(&past.view("r4"));
    assert!(lo < -0.06 && lo > -0.2, "{lo}");
    assert!(hi > 1.2 && hi < 1.3, "{hi}");
}

#[test]
fn mismatched_input_is_refused_before_writing() {
    let dir = TempDir::new("sensitivity-plots", "refuse");
    let mut rng = Rng(7);
    let good = synthetic(&mut rng, 5);
    let mut short_first = good.clone();
    short_first.first.pop();
    let mut long_total_ci = good.clone();
    long_total_ci.total_ci.push([0.0, 1.0]);
    let three = synthetic(&mut rng, 3);
    let ok = [good.view("r1")];
    let bad_first = [good.view("r1"), short_first.view("r4")];
    let bad_ci = [long_total_ci.view("r2 (log)")];
    let thirteen: Vec<CriterionIndices> = (0..13).map(|_| good.view("r")).collect();
    let base = SensitivityFigure {
        title: "t",
        vary: &RODS,
        criteria: &ok,
        note: NOTE,
    };
    let shorter = [three.view("r3")];
    let cases = [
        (
            SensitivityFigure {
                criteria: &bad_first,
                ..base
            },
            "criterion \"r4\": first has 4 values for 5 varied rods",
        ),
        (
            SensitivityFigure {
                criteria: &bad_ci,
                ..base
            },
            "criterion \"r2 (log)\": total_ci has 6 values for 5 varied rods",
        ),
        (
            SensitivityFigure {
                criteria: &shorter,
                ..base
            },
            "criterion \"r3\": first has 3 values for 5 varied rods",
        ),
        (
            SensitivityFigure {
                criteria: &[],
                ..base
            },
            "0 criteria given: 1 to 12",
        ),
        (
            SensitivityFigure {
                criteria: &thirteen,
                ..base
            },
            "13 criteria given: 1 to 12",
        ),
        (
            SensitivityFigure { vary: &[], ..base },
            "0 dimensions given: 1 to 8",
        ),
        (
            SensitivityFigure {
                vary: &["k1", "k2", "k3", "k4", "k5", "a1_x", "a1_y", "a1_z", "a2_x"],
                ..base
            },
            "9 dimensions given: 1 to 8",
        ),
    ];
    for (fig, expected) in cases {
        let err = write_sensitivity_figure(&dir.0.join("out"), &fig).unwrap_err();
        assert!(matches!(err, PlotError::Draw { .. }), "{err}");
        assert!(err.to_string().contains(expected), "{err}");
    }
    assert!(!dir.0.join("out").exists());
    // The same rods given three: drawn.
    let fig = SensitivityFigure {
        vary: &RODS[..3],
        criteria: &shorter,
        ..base
    };
    check_files(&write_sensitivity_figure(&dir.0.join("three"), &fig).unwrap());
}

#[test]
fn values_that_are_not_finite_are_drawn_as_absent() {
    let dir = TempDir::new("sensitivity-plots", "nan");
    let mut rng = Rng(42);
    let r4 = synthetic(&mut rng, 5);
    // No variance: every index NaN.
    let flat = Owned {
        first: vec![f64::NAN; 5],
        first_ci: vec![[f64::NAN; 2]; 5],
        total: vec![f64::NAN; 5],
        total_ci: vec![[f64::NAN; 2]; 5],
    };
    let mut some = synthetic(&mut rng, 5);
    some.total[2] = f64::NAN;
    some.total_ci[2] = [f64::NAN, f64::NAN];
    some.first_ci[0] = [f64::NEG_INFINITY, 0.3];
    let criteria = [r4.view("r4"), flat.view("r5"), some.view("r4@pothole 60")];
    let fig = SensitivityFigure {
        title: "t",
        vary: &RODS,
        criteria: &criteria,
        note: NOTE,
    };
    let paths = write_sensitivity_figure(&dir.0, &fig).unwrap();
    check_files(&paths);
    dir.holds_only(&paths);
    let svg = dir.svg("sensitivity.svg");
    assert!(
        svg.contains("r5 (every index); r4@pothole 60 (the S_i interval of k1; S_Ti of k3)"),
        "the note names what is not drawn"
    );
    let texts = texts(&svg);
    assert_eq!(
        texts.iter().filter(|t| *t == "n/a").count(),
        1,
        "one n/a a missing bar of a panel with indices"
    );
    assert_eq!(
        texts
            .iter()
            .filter(|t| *t == "no finite index (n/a)")
            .count(),
        1
    );
    assert!(!svg.contains("NaN"));
    assert_eq!(absent(&RODS, &r4.view("r4")), None);
}

#[test]
fn long_notes_wrap_and_long_names_are_cut_short() {
    let dir = TempDir::new("sensitivity-plots", "long");
    let mut rng = Rng(3);
    let owned = synthetic(&mut rng, 2);
    let long = "a criterion name far too long for any panel of a grid of three columns, or two";
    let criteria: Vec<CriterionIndices> = (0..7).map(|_| owned.view(long)).collect();
    let note = NOTE.repeat(3);
    let fig = SensitivityFigure {
        title: "t",
        vary: &RODS[3..],
        criteria: &criteria,
        note: &note,
    };
    let paths = write_sensitivity_figure(&dir.0, &fig).unwrap();
    check_files(&paths);
    let texts = texts(&dir.svg("sensitivity.svg"));
    let captions: Vec<&String> = texts.iter().filter(|t| t.ends_with('…')).collect();
    assert_eq!(captions.len(), 7);
    assert!(long.starts_with(captions[0].trim_end_matches('…')));
    let notes: Vec<&String> = texts.iter().filter(|t| t.contains("Saltelli")).collect();
    assert!(notes.len() >= 2, "the note is wrapped: {notes:?}");
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, FIGURE_SIZE).into_drawing_area();
    let lines = wrap_note(&root, &note).map_err(|e| e.0).unwrap();
    assert!(lines.len() >= 2);
    assert_eq!(
        lines.join(" "),
        note.split_whitespace().collect::<Vec<_>>().join(" ")
    );
    let style = TextStyle::from((FONT, NOTE_FONT).into_font());
    for line in &lines {
        let width = root
            .estimate_text_size(line, &style)
            .map_err(|e| e.to_string())
            .unwrap()
            .0;
        assert!(width <= FIGURE_SIZE.0 - 24, "{line:?}: {width} pixels");
    }
}

#[test]
fn one_rod_of_one_criterion_and_twelve_criteria_are_drawn() {
    let dir = TempDir::new("sensitivity-plots", "sizes");
    // One rod: its indices near 1, an interval past 1.
    let one = Owned {
        first: vec![0.97],
        first_ci: vec![[0.9, 1.04]],
        total: vec![1.01],
        total_ci: vec![[0.95, 1.08]],
    };
    let criteria = [one.view("r4")];
    let fig = SensitivityFigure {
        title: "t",
        vary: &RODS[1..2],
        criteria: &criteria,
        note: NOTE,
    };
    let paths = write_sensitivity_figure(&dir.0.join("one"), &fig).unwrap();
    check_files(&paths);
    let one_texts = texts(&fs::read_to_string(&paths[1]).unwrap());
    assert!(one_texts.iter().any(|t| t == "k2") && one_texts.iter().any(|t| t == "r4"));
    assert!(
        one_texts.iter().any(|t| t == "1.0"),
        "a tick at 1: {one_texts:?}"
    );
    // Twelve: a panel each, four rows of three.
    let mut rng = Rng(12);
    let names: Vec<String> = (1..=12).map(|i| format!("r4@event {i}")).collect();
    let owned: Vec<Owned> = names.iter().map(|_| synthetic(&mut rng, 5)).collect();
    let criteria: Vec<CriterionIndices> =
        owned.iter().zip(&names).map(|(o, n)| o.view(n)).collect();
    let fig = SensitivityFigure {
        criteria: &criteria,
        vary: &RODS,
        ..fig
    };
    let paths = write_sensitivity_figure(&dir.0.join("twelve"), &fig).unwrap();
    check_files(&paths);
    let texts = texts(&fs::read_to_string(&paths[1]).unwrap());
    for name in &names {
        assert_eq!(texts.iter().filter(|t| *t == name).count(), 1, "{name}");
    }
    assert_eq!(texts.iter().filter(|t| *t == "k3").count(), 12);
}
