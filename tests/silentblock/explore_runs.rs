//! The explorer of optimize runs: a constrained NSGA-II run's front flags are `_result.json`'s
//! front (only K&C-feasible designs), and a `basins` run's runner-up basins are marked beside
//! C1, each with its gamma (screenshot: target/test-artifacts/explore-basins.png).

use std::collections::BTreeSet;
use std::path::Path;

use serde_json::Value;

use super::explore::{bin, browser, data, dir, explore, loaded, ok, screenshot};

/// `optimize FILE` (its text `study`) into `d/out`, on the CPU; the directory.
fn optimize(d: &Path, study: &str) -> std::path::PathBuf {
    let file = d.join("study.toml");
    std::fs::write(&file, study).unwrap();
    let out = d.join("out");
    ok(&bin()
        .arg("optimize")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--backend", "cpu"])
        .output()
        .unwrap());
    out
}

fn result(out: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(out.join("_result.json")).unwrap()).unwrap()
}

#[test]
fn a_constrained_run_flags_the_front_of_its_feasible_designs_only() {
    let d = dir("constrained");
    let out = optimize(
        &d,
        "[event]\nduration_s = 0.2\n[optimize]\nmethod = \"nsga2\"\n\
         objectives = [\"r4\", \"compliance\"]\nconstraints = [\"kc_in_range\"]\n\
         population = 20\nbudget = 300\nseed = 1\n",
    );
    explore(&out);
    let e = data(&out);
    let generation = e["columns"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["key"] == "generation")
        .unwrap()["values"]
        .clone();
    let flagged: BTreeSet<(u64, u64)> = (0..e["rows"].as_u64().unwrap() as usize)
        .filter(|&r| e["non_dominated"][r] == 1)
        .map(|r| {
            (
                generation[r].as_f64().unwrap() as u64,
                e["index"][r].as_u64().unwrap(),
            )
        })
        .collect();
    let report = result(&out);
    assert_eq!(report["front"]["kc_in_range"], true);
    let front: BTreeSet<(u64, u64)> = report["front"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            (
                p["generation"].as_u64().unwrap(),
                p["index"].as_u64().unwrap(),
            )
        })
        .collect();
    assert!(!front.is_empty());
    assert_eq!(flagged, front);
    let note = e["non_dominated_note"].as_str().unwrap();
    assert!(note.contains("every K&C response in range"), "{note}");
}

#[test]
fn a_basins_run_marks_its_runner_up_basins_with_their_gamma() {
    let d = dir("basins");
    let out = optimize(
        &d,
        "[event]\nduration_s = 0.2\n[optimize]\nmethod = \"basins\"\nbudget = 700\nseed = 1\n",
    );
    explore(&out);
    let report = result(&out);
    let basins = report["basins"].as_array().unwrap();
    assert!(basins.len() >= 2, "{basins:?}");
    let e = data(&out);
    let refs = e["references"].as_array().unwrap();
    let names: Vec<&str> = refs.iter().map(|r| r["name"].as_str().unwrap()).collect();
    let mut expected = vec!["C0".to_string(), "C1".to_string()];
    expected.extend((2..=basins.len()).map(|n| format!("B{n}")));
    assert_eq!(names, expected);
    let c0 = &report["c0_criteria"];
    for (b, r) in basins.iter().skip(1).zip(&refs[2..]) {
        assert_eq!(r["mark"], "basin");
        assert_eq!(r["gamma"], b["gamma"]);
        assert_eq!(r["k"], b["k_kN_per_mm"]);
        // Its criteria: its ratios to C0 times C0's.
        let r4 = b["relative_to_c0"]["r4"].as_f64().unwrap() * c0["r4"].as_f64().unwrap();
        let shown = r["values"]["r4"].as_f64().unwrap();
        assert!((shown / r4 - 1.0).abs() < 1e-12, "{shown} against {r4}");
    }
    assert_eq!(refs[1]["mark"], "c1");
    assert_eq!(refs[1]["gamma"], report["gamma"]);

    let Some(exe) = browser("a_basins_run_marks_its_runner_up_basins_with_their_gamma") else {
        return;
    };
    // r1 against r4: every reference has both, so each is marked and labelled.
    let url = format!(
        "file://{}?x=r1&y=r4",
        out.join("_explore/index.html").display()
    );
    let (_, s) = loaded(&exe, &d, &url);
    let texts: Vec<&str> = s["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["text"].as_str().unwrap())
        .collect();
    assert_eq!(texts, names, "{s}");
    let legend: Vec<&str> = s["legend"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_str().unwrap())
        .collect();
    for b in basins.iter().skip(1).map(|b| b["gamma"].as_f64().unwrap()) {
        let gamma = format!("gamma {b:.5}");
        assert!(
            legend.iter().any(|l| l.contains(&gamma)),
            "{gamma} in {legend:?}"
        );
    }
    screenshot(&exe, &d, &url, "explore-basins");
}
