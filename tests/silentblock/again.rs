//! A finished run asked again answers again: the same `optimize` or `sweep` into its finished
//! directory prints the same result and exits 0 without computing anything; another study
//! there is refused naming `--out` and `--overwrite`, an unfinished run still asks for
//! `--resume`, and `--overwrite` removes this program's files only.

use super::results_dir::{dir, ok, optimize, refused, stderr, sweep, sweep_file};

#[test]
fn an_optimize_run_asked_twice_answers_twice() {
    let d = dir("again-optimize");
    let out = d.join("out");
    let first = optimize(&out, &["--budget", "96"]);
    ok(&first);
    let parts = std::fs::read_dir(&out).unwrap().count();
    let result = std::fs::read(out.join("_result.json")).unwrap();
    let second = optimize(&out, &["--budget", "96"]);
    ok(&second);
    assert_eq!(second.stdout, first.stdout);
    assert!(
        stderr(&second).contains("finished there already"),
        "{}",
        stderr(&second)
    );
    assert!(!stderr(&second).contains("error:"), "{}", stderr(&second));
    // Nothing computed, nothing written.
    assert_eq!(std::fs::read_dir(&out).unwrap().count(), parts);
    assert_eq!(std::fs::read(out.join("_result.json")).unwrap(), result);
}

#[test]
fn another_optimize_study_is_refused_and_overwrite_keeps_foreign_files() {
    let d = dir("again-optimize-other");
    let out = d.join("out");
    ok(&optimize(&out, &["--budget", "96"]));
    refused(
        &optimize(&out, &["--budget", "128"]),
        &[
            "another study",
            "budget 96 there, 128 now",
            "--out",
            "--overwrite",
        ],
    );
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    let o = optimize(&out, &["--budget", "128", "--overwrite"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["evaluations"], 128);
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
    // The new run's parts only: none of the old run's left beside them.
    ok(&optimize(&out, &["--budget", "128", "--resume"]));
}

#[test]
fn an_unfinished_optimize_run_still_asks_for_resume() {
    let d = dir("again-optimize-unfinished");
    let out = d.join("out");
    ok(&optimize(&out, &["--budget", "96"]));
    // Killed before its report: the checkpoint is there, _result.json is not.
    std::fs::remove_file(out.join("_result.json")).unwrap();
    refused(
        &optimize(&out, &["--budget", "96"]),
        &["unfinished", "--resume"],
    );
    ok(&optimize(&out, &["--budget", "96", "--resume"]));
}

#[test]
fn a_sweep_asked_twice_answers_twice_and_overwrite_keeps_foreign_files() {
    let d = dir("again-sweep");
    let a = sweep_file(&d, "a.toml", 32, 8, 1);
    let b = sweep_file(&d, "b.toml", 32, 8, 2);
    let out = d.join("out");
    let first = sweep(&a, &out, &[]);
    ok(&first);
    let part = std::fs::read(out.join("part-000000.parquet")).unwrap();
    let second = sweep(&a, &out, &[]);
    ok(&second);
    assert_eq!(second.stdout, first.stdout);
    assert!(
        stderr(&second).contains("finished there already"),
        "{}",
        stderr(&second)
    );
    assert_eq!(
        std::fs::read(out.join("part-000000.parquet")).unwrap(),
        part
    );
    refused(
        &sweep(&b, &out, &[]),
        &["another sweep", "--out", "--overwrite"],
    );
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    ok(&sweep(&b, &out, &["--overwrite"]));
    assert_eq!(std::fs::read(out.join("notes.txt")).unwrap(), b"mine");
    assert_ne!(
        std::fs::read(out.join("part-000000.parquet")).unwrap(),
        part
    );
    // An unfinished sweep still asks for --resume.
    std::fs::remove_file(out.join("part-000003.parquet")).unwrap();
    refused(
        &sweep(&b, &out, &[]),
        &["3 of this run's 4 parts", "--resume"],
    );
    ok(&sweep(&b, &out, &["--resume"]));
}
