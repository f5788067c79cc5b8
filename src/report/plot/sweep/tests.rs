//! The sweep figures' tests: synthetic sweeps drawn to PNG and SVG.

use super::super::testing::{PNG_SIGNATURE, Rng, TempDir, file_names};
use super::*;
use std::fs;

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
        0.5 + 3.0 * (l[0] - 0.3 * l[2] + 0.5 * l[3] - 0.3 * l[1]).tanh().abs() + 0.1 * noise(rng),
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
        c0: None,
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
        c0: None,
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
        c0: None,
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
        c0: None,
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
            c0: None,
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
            c0: None,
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
            c0: None,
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
                c0: None,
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
