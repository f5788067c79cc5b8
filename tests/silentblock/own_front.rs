//! An NSGA-II run reports what it optimised: `sweeps/constrained.toml` at a small budget
//! stores its objectives (r4, compliance), the front over them of the K&C-feasible designs
//! and its knee in `_result.json`, prints them without the paper's gamma column, and draws
//! them in `_plots/front.png` and `.svg`. Its C1 is the knee: the headline, the criteria
//! table (compliance in mm/kN) and `_result.json`'s C1 are the knee's, with no gamma.

use std::process::Command;

use serde_json::Value;
use silentblock::run::optimize;
use silentblock::run::row::CriteriaRow;
use silentblock::run::store::names;

#[test]
fn a_constrained_nsga2_run_reports_its_own_front_and_knee() {
    let out = std::env::temp_dir().join(format!("silentblock-own-front-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let run = |json: bool| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_silentblock"));
        c.args(["optimize", "sweeps/constrained.toml", "--backend", "cpu"])
            .args(["--budget", "300", "--out"])
            .arg(&out);
        if json {
            c.arg("--json");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let text = run(false);
    assert!(text.contains("front over [r4, compliance]: "), "{text}");
    assert!(text.contains("  knee "), "{text}");
    let header = text
        .lines()
        .find(|l| l.starts_with("  criterion "))
        .unwrap();
    assert!(!header.contains("paper"), "{header}");
    let headline = text.lines().find(|l| l.starts_with("C1 by nsga2")).unwrap();
    assert!(
        headline.ends_with(
            ": the knee of its front over [r4, compliance] with every K&C response in range"
        ),
        "{headline}"
    );
    assert!(!text.contains("gamma"), "{text}");
    // Asked again, the finished run prints the same.
    assert_eq!(run(false), text);

    // Asked again, the finished run answers from its _result.json.
    let report: Value = serde_json::from_str(&run(true)).unwrap();
    assert_eq!(
        report["objectives"],
        serde_json::json!(["r4", "compliance"])
    );
    let front = &report["front"];
    assert_eq!(front["objectives"], report["objectives"]);
    assert_eq!(front["kc_in_range"], true);
    let c0: Vec<f64> = serde_json::from_value(front["c0"].clone()).unwrap();
    let points = front["points"].as_array().unwrap();
    assert!(!points.is_empty() && points.len() <= front["designs"].as_u64().unwrap() as usize);
    let values: Vec<Vec<f64>> = points
        .iter()
        .map(|p| serde_json::from_value(p["values"].clone()).unwrap())
        .collect();
    let relative: Vec<Vec<f64>> = points
        .iter()
        .map(|p| serde_json::from_value(p["relative_to_c0"].clone()).unwrap())
        .collect();
    for (i, (a, q)) in values.iter().zip(&relative).enumerate() {
        assert_eq!(q, &vec![a[0] / c0[0], a[1] / c0[1]]);
        for b in &values[i + 1..] {
            let dominates = |x: &[f64], y: &[f64]| x[0] <= y[0] && x[1] <= y[1] && x != y;
            assert!(!dominates(a, b) && !dominates(b, a), "{a:?} {b:?}");
        }
    }
    assert!(values.windows(2).all(|w| w[0][0] <= w[1][0]));

    // Every point of the front is a design of the parts with its K&C responses in range.
    let table = optimize::layout().read_dir(&out).unwrap();
    let generation = table.require_u64s(names::GENERATION).unwrap();
    let index = table.require_u64s(names::INDEX).unwrap();
    for p in points {
        let key = (p["generation"].as_u64(), p["index"].as_u64());
        let row = (0..table.rows())
            .find(|&r| (generation[r], index[r]) == key)
            .unwrap_or_else(|| panic!("{key:?} is no design of the parts"));
        for c in CriteriaRow::criteria() {
            let in_range = table
                .require_bools(&CriteriaRow::column(c, "in_range"))
                .unwrap();
            assert_eq!(in_range[row], Some(true), "{c} of {key:?}");
        }
    }

    // The knee: farthest from the line through the two extremes, relative to C0.
    let (a, b) = (&relative[0], &relative[relative.len() - 1]);
    let distance =
        |q: &Vec<f64>| ((b[1] - a[1]) * (q[0] - a[0]) - (b[0] - a[0]) * (q[1] - a[1])).abs();
    let knee = front["knee"].as_u64().unwrap() as usize;
    assert!(
        relative
            .iter()
            .all(|q| distance(q) <= distance(&relative[knee]))
    );

    // C1 is the knee, evaluated again: its stiffnesses, objectives and no gamma.
    assert_eq!(front["c1"].as_u64(), Some(knee as u64));
    assert!(report["gamma"].is_null(), "{}", report["gamma"]);
    assert_eq!(report["c1_kN_per_mm"], points[knee]["k_kN_per_mm"]);
    let c1 = |name: &str| report["criteria"][name].as_f64().unwrap();
    assert_eq!(c1("r4"), values[knee][0]);
    let compliance = c1("compliance");
    assert!((compliance - values[knee][1]).abs() <= 1e-12 * compliance);
    // The table gives C1's compliance in mm/kN.
    let row = text
        .lines()
        .find(|l| l.trim_start().starts_with("compliance (mm/kN)"))
        .unwrap_or_else(|| panic!("no compliance row: {text}"));
    let shown: Vec<f64> = row
        .split_whitespace()
        .skip(2)
        .take(2)
        .map(|x| x.parse().unwrap())
        .collect();
    assert!((shown[1] / (compliance * 1e6) - 1.0).abs() < 1e-4, "{row}");
    assert!((shown[0] / (c0[1] * 1e6) - 1.0).abs() < 1e-4, "{row}");

    let plots = out.join("_plots");
    assert!(std::fs::metadata(plots.join("front.png")).unwrap().len() > 0);
    let svg = std::fs::read_to_string(plots.join("front.svg")).unwrap();
    for label in [
        "knee point",
        "r4 / r4(C0)",
        "compliance / compliance(C0)",
        "recommended range",
    ] {
        assert!(svg.contains(label), "{label}");
    }
    let criteria = std::fs::read_to_string(plots.join("criteria.svg")).unwrap();
    assert!(!criteria.contains("paper"));
    let _ = std::fs::remove_dir_all(&out);
}
