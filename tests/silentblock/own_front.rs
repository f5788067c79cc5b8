//! An NSGA-II run reports what it optimised: `sweeps/constrained.toml` at a small budget
//! stores its objectives (r4, compliance), the front over them of the K&C-feasible designs
//! and its knee in `_result.json`, prints them without the paper's gamma column, and draws
//! them in `_plots/front.png` and `.svg`.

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
    let header = text.lines().find(|l| l.starts_with("criterion ")).unwrap();
    assert!(!header.contains("paper"), "{header}");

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
