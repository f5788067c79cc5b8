//! `silentblock optimize` run as a user runs it: the result object, a run killed between a
//! generation's part and its checkpoint resumes to exactly the uninterrupted result, results
//! do not depend on the thread count, and no evaluated design leaves the box.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use silentblock::run::optimize;

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-opt-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn optimize_cmd(out: &Path, args: &[&str], threads: Option<&str>) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_silentblock"));
    c.arg("optimize")
        .arg("--out")
        .arg(out)
        .args(["--backend", "cpu", "--json"])
        .args(args);
    if let Some(t) = threads {
        c.env("RAYON_NUM_THREADS", t);
    }
    c
}

fn ok(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "failed ({:?}): {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The result without what depends on wall time or on having been resumed.
fn result(v: &Value) -> Value {
    let mut v = v.clone();
    let m = v.as_object_mut().unwrap();
    m.remove("seconds");
    m.remove("resumed_at_generation");
    v
}

fn rows(dir: &Path) -> silentblock::run::store::Table {
    optimize::layout().read_dir(dir).unwrap()
}

fn generation_of(dir: &Path) -> u64 {
    std::fs::read_to_string(dir.join(optimize::CHECKPOINT))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .and_then(|v| v["state"]["generation"].as_u64())
        .unwrap_or(0)
}

#[test]
fn the_result_object_and_the_box() {
    let d = dir("object");
    let v = ok(&optimize_cmd(
        &d.join("out"),
        &["--method", "nsga2", "--budget", "200"],
        None,
    )
    .output()
    .unwrap());
    assert_eq!(v["method"], "nsga2");
    assert_eq!(v["evaluations"], 200);
    assert!(v["gamma"].is_f64());
    assert_eq!(v["c1_kN_per_mm"].as_array().unwrap().len(), 5);
    for r in ["r1", "r2", "r3", "r4", "r5"] {
        let c = v["criteria"][r].as_f64().unwrap();
        let rel = v["relative_to_c0"][r].as_f64().unwrap();
        let c0 = v["c0_criteria"][r].as_f64().unwrap();
        assert!((rel - c / c0).abs() <= 1e-12 * rel.abs().max(1.0), "{r}");
    }
    // gamma is the worst of the relative criteria (goals 0, weights 1).
    let worst = ["r1", "r2", "r3", "r4", "r5"]
        .iter()
        .map(|r| v["relative_to_c0"][r].as_f64().unwrap())
        .fold(f64::NEG_INFINITY, f64::max);
    assert!((v["gamma"].as_f64().unwrap() - worst).abs() < 1e-12);
    // Every evaluated design is inside the box, and every one is stored.
    let t = rows(&d.join("out"));
    assert_eq!(t.rows(), 200);
    for i in 1..=5 {
        for k in t.f64s(&format!("design_kN_per_mm_{i}")).unwrap() {
            let k = k.unwrap();
            assert!((0.14 - 1e-12..=14.0 + 1e-9).contains(&k), "k{i} = {k}");
        }
    }
    for name in ["stiffness", "criteria", "front", "convergence"] {
        assert!(
            d.join("out/_plots").join(format!("{name}.png")).is_file(),
            "{name}"
        );
    }
    // A second run into the same directory is refused without --resume.
    let o = optimize_cmd(
        &d.join("out"),
        &["--method", "nsga2", "--budget", "200"],
        None,
    )
    .output()
    .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// Runs `method` whole, then killed and resumed, and compares. The kill is the test hook
/// [`optimize::ABORT_AT_GENERATION`]: the process aborts (no destructor, no flush) right
/// after generation `abort_at`'s part is written and before its checkpoint, the case where
/// the resumed run must rewrite a part past the checkpoint.
fn kill_and_resume(method: &str, budget: &str, abort_at: u64) {
    let d = dir(&format!("resume-{method}"));
    let args = ["--method", method, "--budget", budget];
    let whole = ok(&optimize_cmd(&d.join("whole"), &args, None)
        .output()
        .unwrap());
    let total = whole["generations"].as_u64().unwrap();
    assert!(abort_at > 1 && abort_at < total, "{abort_at} of {total}");
    let cut = d.join("cut");
    let killed = optimize_cmd(&cut, &args, None)
        .env(optimize::ABORT_AT_GENERATION, abort_at.to_string())
        .output()
        .unwrap();
    assert!(!killed.status.success(), "{method}: the run was not killed");
    #[cfg(unix)]
    {
        use std::os::unix::process::ExitStatusExt;
        assert_eq!(killed.status.signal(), Some(6), "{method}: not by SIGABRT");
    }
    let at = generation_of(&cut);
    assert_eq!(at, abort_at - 1, "{method}: the checkpoint's generation");
    assert!(
        cut.join(format!("part-{abort_at:06}.parquet")).is_file(),
        "{method}: the part past the checkpoint"
    );
    let resumed = ok(
        &optimize_cmd(&cut, &[&args[..], &["--resume"]].concat(), None)
            .output()
            .unwrap(),
    );
    assert_eq!(resumed["resumed_at_generation"].as_u64(), Some(at));
    assert_eq!(result(&resumed), result(&whole), "{method}");
    assert!(
        rows(&cut).identical(&rows(&d.join("whole"))),
        "{method}: rows differ"
    );
}

#[test]
fn killed_cmaes_run_resumes_to_the_uninterrupted_result() {
    kill_and_resume("cmaes", "640", 4);
}

#[test]
fn killed_nsga2_run_resumes_to_the_uninterrupted_result() {
    kill_and_resume("nsga2", "600", 3);
}

#[test]
fn killed_goal_attainment_run_resumes_by_replay() {
    kill_and_resume("goal", "600", 3);
}

#[test]
fn one_and_two_threads_give_the_same_result() {
    let d = dir("threads");
    let args = ["--method", "cmaes", "--budget", "96"];
    let a = ok(&optimize_cmd(&d.join("one"), &args, Some("1"))
        .output()
        .unwrap());
    let b = ok(&optimize_cmd(&d.join("two"), &args, Some("2"))
        .output()
        .unwrap());
    assert_eq!(result(&a), result(&b));
    assert!(rows(&d.join("one")).identical(&rows(&d.join("two"))));
}
