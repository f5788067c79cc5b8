//! A results directory holds one run, whole: a second writer is refused while the first runs,
//! every part proves whose it is before a resume or a summary trusts it, and a directory whose
//! parts no manifest vouches for is refused. Each case is one that once passed silently.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

use silentblock::run::sweep::{self, Manifest};

pub(super) fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_silentblock"))
}

/// A fresh directory for one test.
pub(super) fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-dir-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sweep file of `count` designs in batches of `batch`, seeded `seed`.
pub(super) fn sweep_file(dir: &Path, name: &str, count: usize, batch: usize, seed: u64) -> PathBuf {
    let path = dir.join(name);
    let text = format!(
        "[sweep]\nvary = [\"k1\", \"k2\"]\nsampler = \"sobol\"\ncount = {count}\nseed = {seed}\nbatch = {batch}\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep_cmd(file: &Path, out: &Path, args: &[&str]) -> Command {
    let mut c = bin();
    c.arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--backend", "cpu"])
        .args(args);
    c
}

pub(super) fn sweep(file: &Path, out: &Path, args: &[&str]) -> Output {
    sweep_cmd(file, out, args)
        .output()
        .expect("the binary runs")
}

fn summarize(out: &Path) -> Output {
    bin()
        .arg("summarize")
        .arg(out)
        .arg("--json")
        .output()
        .unwrap()
}

pub(super) fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub(super) fn ok(o: &Output) {
    assert!(o.status.success(), "failed ({:?}): {}", o.status, stderr(o));
}

/// Asserts exit 2 with every one of `words` in the message; returns it.
pub(super) fn refused(o: &Output, words: &[&str]) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    for w in words {
        assert!(err.contains(w), "{w:?} not in: {err}");
    }
    err
}

fn part(out: &Path, b: usize) -> PathBuf {
    out.join(sweep::part_name(b))
}

/// Starts both commands at once and waits for them: exactly one must succeed and the other
/// exit 2; their outputs, and the loser's message.
fn race(commands: [Command; 2]) -> (Vec<Output>, String) {
    let children: Vec<_> = commands
        .into_iter()
        .map(|mut c| {
            c.stdout(Stdio::null())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap()
        })
        .collect();
    let outs: Vec<Output> = children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    let codes: Vec<_> = outs.iter().map(|o| o.status.code()).collect();
    assert!(
        codes == [Some(0), Some(2)] || codes == [Some(2), Some(0)],
        "{codes:?}: {} / {}",
        stderr(&outs[0]),
        stderr(&outs[1])
    );
    let loser = stderr(outs.iter().find(|o| o.status.code() == Some(2)).unwrap());
    (outs, loser)
}

#[test]
fn two_sweeps_started_together_leave_one_whole_run() {
    let d = dir("together");
    let a = sweep_file(&d, "a.toml", 96, 8, 1);
    let b = sweep_file(&d, "b.toml", 96, 8, 2);
    let out = d.join("out");
    let (outs, err) = race([sweep_cmd(&a, &out, &[]), sweep_cmd(&b, &out, &[])]);
    let codes: Vec<_> = outs.iter().map(|o| o.status.code()).collect();
    // Refused by the lock (naming its holder) or, if the winner had finished, by the manifest.
    assert!(
        err.contains("in use by pid") || err.contains("holds another sweep"),
        "{err}"
    );
    // The directory is the winner's alone: its manifest, every part, and a summary of them.
    let winner = if codes[0] == Some(0) { &a } else { &b };
    let held = Manifest::read(&out).unwrap();
    assert_eq!(held.sweep_file, winner.display().to_string());
    let s = summarize(&out);
    ok(&s);
    let v: serde_json::Value = serde_json::from_slice(&s.stdout).unwrap();
    assert_eq!(v["summary"]["parts_present"], 12);
    assert_eq!(v["summary"]["designs"], 96);
}

#[test]
fn a_second_run_is_refused_while_the_first_holds_the_directory() {
    let d = dir("busy");
    let slow = sweep_file(&d, "slow.toml", 1024, 32, 1);
    let out = d.join("out");
    let mut first = sweep_cmd(&slow, &out, &[])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // The lock file's holder line is written once the lock is taken.
    let t0 = std::time::Instant::now();
    while !std::fs::read_to_string(out.join("_lock")).is_ok_and(|t| t.contains("pid")) {
        assert!(
            t0.elapsed().as_secs() < 60,
            "the first run never took the lock"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    let pid = first.id().to_string();
    let second = sweep(&slow, &out, &["--resume"]);
    let summary = summarize(&out);
    first.kill().unwrap();
    first.wait().unwrap();
    for o in [&second, &summary] {
        refused(o, &["in use by pid", &pid, "sweep"]);
    }
    // The killed run's lock died with it: the directory resumes.
    ok(&sweep(&slow, &out, &["--resume"]));
}

#[test]
fn parts_without_a_manifest_are_refused_not_remanifested() {
    let d = dir("orphans");
    let f = sweep_file(&d, "s.toml", 32, 8, 1);
    let out = d.join("out");
    ok(&sweep(&f, &out, &[]));
    std::fs::remove_file(out.join(sweep::MANIFEST)).unwrap();
    let reseeded = sweep_file(&d, "t.toml", 32, 8, 9);
    for args in [&["--resume"][..], &[]] {
        refused(
            &sweep(&reseeded, &out, args),
            &["no _manifest.json", "4 part"],
        );
    }
    assert!(
        !out.join(sweep::MANIFEST).exists(),
        "no manifest is written"
    );
    refused(&summarize(&out), &["no _manifest.json"]);
}

#[test]
fn a_part_of_another_run_of_the_same_shape_is_refused() {
    let d = dir("foreign");
    let (a, b) = (
        sweep_file(&d, "a.toml", 32, 8, 1),
        sweep_file(&d, "b.toml", 32, 8, 2),
    );
    let (out_a, out_b) = (d.join("a"), d.join("b"));
    ok(&sweep(&a, &out_a, &[]));
    ok(&sweep(&b, &out_b, &[]));
    std::fs::copy(part(&out_b, 2), part(&out_a, 2)).unwrap();
    let err = refused(
        &summarize(&out_a),
        &["part-000002.parquet", "another sweep", "seed"],
    );
    assert!(!err.contains("part-000001"), "{err}");
    refused(
        &sweep(&a, &out_a, &["--resume"]),
        &["part-000002.parquet", "--repair"],
    );
    // --repair removes it and evaluates it anew: the directory is whole again.
    let o = sweep(&a, &out_a, &["--resume", "--repair", "--json"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["parts_written"], 1);
    assert_eq!(v["run"]["parts_repaired"].as_array().unwrap().len(), 1);
    ok(&summarize(&out_a));
}

#[test]
fn a_duplicate_part_under_another_number_is_refused() {
    let d = dir("duplicate");
    let f = sweep_file(&d, "s.toml", 32, 8, 1);
    let out = d.join("out");
    ok(&sweep(&f, &out, &[]));
    // Past the sweep's batches...
    std::fs::copy(part(&out, 1), part(&out, 4)).unwrap();
    refused(
        &summarize(&out),
        &["part-000004.parquet", "outside this sweep's 4 batches"],
    );
    std::fs::remove_file(part(&out, 4)).unwrap();
    // ... and over another batch's part.
    std::fs::copy(part(&out, 1), part(&out, 3)).unwrap();
    refused(
        &summarize(&out),
        &["part-000003.parquet", "batch 1's", "a copy of another part"],
    );
}

#[test]
fn damaged_parts_are_named_on_resume_and_repaired_only_when_asked() {
    let d = dir("damaged");
    let f = sweep_file(&d, "s.toml", 48, 8, 1);
    let out = d.join("out");
    ok(&sweep(&f, &out, &[]));
    let whole = std::fs::read(part(&out, 0)).unwrap();
    std::fs::write(part(&out, 0), &whole[..whole.len() / 2]).unwrap(); // truncated
    std::fs::write(part(&out, 1), b"").unwrap(); // zero length
    std::fs::write(part(&out, 2), b"PAR1 garbage, not a parquet file").unwrap();
    let err = refused(
        &sweep(&f, &out, &["--resume"]),
        &[
            "part-000000.parquet",
            "part-000001.parquet",
            "empty file",
            "part-000002.parquet",
        ],
    );
    assert!(err.contains("3 part file(s)"), "{err}");
    refused(&summarize(&out), &["part-000000.parquet"]);
    let o = sweep(&f, &out, &["--resume", "--repair", "--json"]);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["parts_written"], 3);
    assert_eq!(
        std::fs::read(part(&out, 0)).unwrap(),
        whole,
        "recomputed bit for bit"
    );
}

#[test]
fn an_out_that_is_a_file_is_bad_input() {
    let d = dir("notdir");
    let f = sweep_file(&d, "s.toml", 8, 8, 1);
    let file = d.join("plain");
    std::fs::write(&file, b"x").unwrap();
    refused(&sweep(&f, &file, &[]), &["is not a directory"]);
    refused(&summarize(&file), &["is not a directory"]);
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
}

fn optimize_cmd(out: &Path, args: &[&str]) -> Command {
    let mut c = bin();
    c.arg("optimize")
        .arg("--out")
        .arg(out)
        .args(["--backend", "cpu", "--json", "--method", "cmaes"])
        .args(args);
    c
}

/// `optimize` on the CPU by CMA-ES into `out`, with `--json` and `args`.
pub(super) fn optimize(out: &Path, args: &[&str]) -> Output {
    optimize_cmd(out, args).output().unwrap()
}

const CHECKPOINT: &str = "_checkpoint.json";

#[test]
fn optimize_refuses_parts_without_a_checkpoint() {
    let d = dir("opt-orphans");
    let out = d.join("out");
    ok(&optimize(&out, &["--budget", "96"]));
    std::fs::remove_file(out.join(CHECKPOINT)).unwrap();
    for args in [&["--budget", "96"][..], &["--budget", "96", "--resume"]] {
        refused(&optimize(&out, args), &["part", "no _checkpoint.json"]);
    }
}

#[test]
fn two_optimize_runs_started_together_leave_one_run() {
    let d = dir("opt-together");
    let out = d.join("out");
    // Two studies (their budgets differ): the same study asked again of a finished run
    // answers again with exit 0, so a loser that came after the winner had finished would
    // not be refused.
    let (_, err) = race([
        optimize_cmd(&out, &["--budget", "480"]),
        optimize_cmd(&out, &["--budget", "488"]),
    ]);
    // Refused by the lock (naming its holder) or, if the winner had finished, as another study.
    assert!(
        err.contains("in use by pid") || err.contains("holds the run of another study"),
        "{err}"
    );
}

#[test]
fn a_resume_without_its_checkpoint_or_with_an_edited_one_is_refused() {
    let d = dir("opt-checkpoint");
    let out = d.join("out");
    ok(&optimize(&out, &["--budget", "96"]));
    let text = std::fs::read_to_string(out.join(CHECKPOINT)).unwrap();
    // A hand edit: the evaluations made huge.
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let evaluations = v["state"]["evaluations"].as_u64().unwrap();
    let edited = text.replacen(
        &format!("\"evaluations\":{evaluations}"),
        "\"evaluations\":1000000000000",
        1,
    );
    assert_ne!(edited, text);
    std::fs::write(out.join(CHECKPOINT), edited).unwrap();
    refused(
        &optimize(&out, &["--budget", "96", "--resume"]),
        &[CHECKPOINT, "checksum"],
    );
    std::fs::remove_file(out.join(CHECKPOINT)).unwrap();
    refused(
        &optimize(&out, &["--budget", "96", "--resume"]),
        &["no _checkpoint.json"],
    );
}

#[test]
fn a_missing_part_is_named_on_resume() {
    let d = dir("opt-missing");
    let out = d.join("out");
    ok(&optimize(&out, &["--budget", "96"]));
    std::fs::remove_file(out.join("part-000002.parquet")).unwrap();
    refused(
        &optimize(&out, &["--budget", "96", "--resume"]),
        &["part-000002.parquet", "missing"],
    );
    let first = out.join("part-000001.parquet");
    let bytes = std::fs::read(&first).unwrap();
    std::fs::write(&first, &bytes[..bytes.len() / 3]).unwrap();
    refused(
        &optimize(&out, &["--budget", "96", "--resume"]),
        &["part-000001.parquet"],
    );
}

#[test]
fn budgets_are_caps_and_out_of_range_settings_are_refused() {
    let d = dir("opt-budget");
    // The budget is never exceeded: the last generation is cut to fit.
    for (method, budget) in [("cmaes", "100"), ("goal", "64"), ("nsga2", "150")] {
        let out = d.join(format!("cap-{method}"));
        let o = bin()
            .args([
                "optimize",
                "--backend",
                "cpu",
                "--json",
                "--method",
                method,
                "--budget",
                budget,
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        ok(&o);
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        assert_eq!(
            v["evaluations"].as_u64().unwrap().to_string(),
            budget,
            "{method}"
        );
    }
    let file = |name: &str, body: &str| {
        let p = d.join(name);
        std::fs::write(&p, body).unwrap();
        p
    };
    let cases = [
        (
            "instances.toml",
            "[optimize]\nbudget = 64\ninstances = 1000000000\n",
            "instances",
        ),
        ("small.toml", "[optimize]\nbudget = 1\n", "budget"),
        (
            "population.toml",
            "[optimize]\nmethod = \"nsga2\"\npopulation = 100000\nbudget = 64\n",
            "budget",
        ),
        (
            "huge.toml",
            "[optimize]\nbudget = 9000000000000000000\n",
            "budget",
        ),
    ];
    for (name, body, field) in cases {
        let f = file(name, body);
        let out = d.join(format!("out-{name}"));
        let o = bin()
            .args(["optimize", "--backend", "cpu", "--json"])
            .arg(&f)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        refused(&o, &[&f.display().to_string(), field]);
        assert!(!out.exists(), "{name}: nothing is written");
    }
}

/// A backend whose every candidate diverges, after a first batch (the baseline C0) that
/// passes through.
struct DivergesAfterTheBaseline {
    inner: silentblock::backend::CpuBackend,
    batches: usize,
}

impl silentblock::backend::Backend for DivergesAfterTheBaseline {
    fn describe(&self) -> String {
        self.inner.describe()
    }

    fn precision(&self) -> silentblock::backend::Precision {
        self.inner.precision()
    }

    fn evaluate_events(
        &mut self,
        models: &[&silentblock::model::Model],
        designs: &[silentblock::model::Design],
        progress: &dyn silentblock::backend::Progress,
    ) -> Result<Vec<Vec<silentblock::backend::Evaluation>>, silentblock::backend::BackendError>
    {
        use silentblock::model::{Divergence, DivergenceReason, Outcome};
        let mut out = self.inner.evaluate_events(models, designs, progress)?;
        self.batches += 1;
        if self.batches > 1 {
            for e in out.iter_mut().flatten() {
                e.dynamic = Outcome::Diverged(Divergence {
                    step: 7,
                    reason: Some(DivergenceReason::BodyTravel),
                });
            }
        }
        Ok(out)
    }
}

#[test]
fn a_checkpoint_of_a_first_generation_that_all_diverged_reads_back() {
    use silentblock::run::optimize::{self, Method, Problem, RunOptions, checkpoint, spec};
    let d = dir("all-diverged");
    let file = spec::parse("[optimize]\nmethod = \"cmaes\"\n", "all-diverged.toml").unwrap();
    let model = silentblock::model::Model::new(file.scenario.params.clone()).unwrap();
    let mut backend = DivergesAfterTheBaseline {
        inner: silentblock::backend::CpuBackend::new(silentblock::backend::Precision::F64),
        batches: 0,
    };
    let problem = Problem::new(model, file.scenario.objectives.clone(), &mut backend).unwrap();
    let out = d.join("out");
    let mut options = RunOptions {
        out: out.clone(),
        resume: false,
        budget: Some(40),
        instances: Some(2),
    };
    let result = optimize::run(
        &file,
        &problem,
        Method::Cmaes,
        &mut backend,
        &options,
        &mut |_| {},
    )
    .unwrap();
    assert!(result.archive.best.is_none(), "no candidate succeeded");
    assert_eq!(result.evaluations, 40, "the budget is a cap: 16 + 16 + 8");
    drop(result);
    // Its best gamma is NaN, and it reads back as NaN.
    let c = checkpoint::load(&out).unwrap();
    assert!(
        c.history.iter().all(|h| h.best_gamma.is_nan()),
        "{:?}",
        c.history
    );
    let text = std::fs::read_to_string(out.join(CHECKPOINT)).unwrap();
    assert!(
        text.contains(r#""best_gamma":{"non_finite":"NaN"}"#),
        "{text}"
    );
    // The run resumes from it (and, its budget spent, ends at once).
    options.resume = true;
    let again = optimize::run(
        &file,
        &problem,
        Method::Cmaes,
        &mut backend,
        &options,
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(again.resumed_at, Some(3));
    assert_eq!(again.evaluations, 40);
}

#[test]
fn a_failed_tire_calibration_names_the_fields_it_depends_on() {
    let d = dir("calibration");
    let f = d.join("stiff-tire.toml");
    std::fs::write(&f, "[tire]\nvertical_rate_n_per_mm = 1000000\n").unwrap();
    let o = bin().arg("--scenario").arg(&f).arg("kc").output().unwrap();
    refused(
        &o,
        &[
            "stiff-tire.toml",
            "tire calibration failed",
            "[tire] vertical_rate_n_per_mm",
            "sprung_mass_kg",
        ],
    );
}

#[test]
fn the_smaller_settings_say_their_real_rules() {
    let d = dir("settings");
    // The seed's limit is TOML's: 2^63 - 1.
    let f = d.join("seed.toml");
    std::fs::write(&f, "[sweep]\ncount = 8\nseed = 18446744073709551615\n").unwrap();
    refused(&sweep(&f, &d.join("o1"), &[]), &["seed", "2^63 - 1"]);
    // NSGA-II needs two objectives, whichever table gives them.
    let f = d.join("one.toml");
    std::fs::write(
        &f,
        "[objectives]\ncriteria = [\"r4\"]\n[optimize]\nmethod = \"nsga2\"\nbudget = 200\n",
    )
    .unwrap();
    let o = bin()
        .args(["optimize", "--backend", "cpu"])
        .arg(&f)
        .arg("--out")
        .arg(d.join("o2"))
        .output()
        .unwrap();
    refused(&o, &["one.toml", "[optimize] objectives", "at least two"]);
    assert!(!d.join("o2").exists());
}
