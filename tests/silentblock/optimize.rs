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
    // The same study asked again answers with the same object; another one is refused.
    let again = |budget: &str| {
        optimize_cmd(
            &d.join("out"),
            &["--method", "nsga2", "--budget", budget],
            None,
        )
        .output()
        .unwrap()
    };
    assert_eq!(ok(&again("200")), v);
    assert_eq!(again("220").status.code(), Some(2));
}

/// Runs `method` whole, then killed and resumed, and compares. The kill is the test hook
/// [`optimize::ABORT_AT_GENERATION`]: the process aborts (no destructor, no flush) right
/// after generation `abort_at`'s part is written and before its checkpoint, the case where
/// the resumed run must rewrite a part past the checkpoint.
fn kill_and_resume(method: &str, budget: &str, abort_at: u64) {
    kill_and_resume_with(method, &["--method", method, "--budget", budget], abort_at);
}

/// [`kill_and_resume`] of the run `args` (a study file, a method, a budget), named `name`;
/// returns the uninterrupted run's directory.
pub(super) fn kill_and_resume_with(name: &str, args: &[&str], abort_at: u64) -> PathBuf {
    let method = name;
    let d = dir(&format!("resume-{name}"));
    let whole = ok(&optimize_cmd(&d.join("whole"), args, None).output().unwrap());
    let total = whole["generations"].as_u64().unwrap();
    assert!(abort_at > 1 && abort_at < total, "{abort_at} of {total}");
    let cut = d.join("cut");
    let killed = optimize_cmd(&cut, args, None)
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
    let resumed = ok(&optimize_cmd(&cut, &[args, &["--resume"]].concat(), None)
        .output()
        .unwrap());
    assert_eq!(resumed["resumed_at_generation"].as_u64(), Some(at));
    assert_eq!(result(&resumed), result(&whole), "{method}");
    assert!(
        rows(&cut).identical(&rows(&d.join("whole"))),
        "{method}: rows differ"
    );
    d.join("whole")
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

/// Killed in its polishes (generation 1 is the screen), a basins run resumes to the same
/// basins, C1 and hypervolume: its last generation, ended by the method and not the
/// budget, computes the hypervolume however long the generations took.
#[test]
fn killed_basins_run_resumes_to_the_uninterrupted_result() {
    let whole = kill_and_resume_with("basins", &["--method", "basins", "--budget", "2000"], 6);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("_result.json")).unwrap())
            .unwrap();
    let evaluations = v["evaluations"].as_u64().unwrap();
    assert!(evaluations < 2000, "ended by the budget: {evaluations}");
    assert!(v["basins"].as_array().is_some_and(|b| !b.is_empty()));
}

/// The run of `args` gives the same result and rows on one thread and on two.
fn same_on_one_and_two_threads(name: &str, args: &[&str]) {
    let d = dir(name);
    let a = ok(&optimize_cmd(&d.join("one"), args, Some("1"))
        .output()
        .unwrap());
    let b = ok(&optimize_cmd(&d.join("two"), args, Some("2"))
        .output()
        .unwrap());
    assert_eq!(result(&a), result(&b));
    assert!(rows(&d.join("one")).identical(&rows(&d.join("two"))));
}

#[test]
fn one_and_two_threads_give_the_same_basins() {
    same_on_one_and_two_threads("threads-basins", &["--method", "basins", "--budget", "600"]);
}

#[test]
fn one_and_two_threads_give_the_same_result() {
    same_on_one_and_two_threads("threads", &["--method", "cmaes", "--budget", "96"]);
}

/// The problem of a scenario file as `silentblock optimize` builds it: its `[[events]]` (each
/// with its share), or `[event]` alone.
fn problem_of(text: &str, backend: &mut dyn silentblock::backend::Backend) -> optimize::Problem {
    let file = optimize::spec::parse(text, "robust.toml").unwrap();
    let s = &file.scenario;
    let model = |p| silentblock::model::Model::new(p).unwrap();
    let events = if s.lists_events() {
        s.events
            .iter()
            .map(|e| {
                (
                    e.name.clone(),
                    e.share,
                    model(s.with_event(&e.event).params),
                )
            })
            .collect()
    } else {
        vec![("event".to_string(), 1.0, model(s.params.clone()))]
    };
    optimize::Problem::of_events(events, s.objectives.clone(), backend).unwrap()
}

/// A few designs across the box.
fn some_designs(p: &optimize::Problem) -> Vec<silentblock::model::Design> {
    [
        [0.1, 0.9, 0.3, 0.6, 0.2],
        [0.5; 5],
        [0.8, 0.2, 0.7, 0.4, 0.95],
    ]
    .iter()
    .map(|u| p.design(u))
    .collect()
}

#[test]
fn one_listed_event_is_the_unlisted_problem() {
    let mut b = silentblock::backend::CpuBackend::new(silentblock::backend::Precision::F64);
    let plain = problem_of("[optimize]\nmethod = \"cmaes\"\n", &mut b);
    // The paper's event, listed, with a share and the worst case: one event changes nothing.
    let listed = problem_of(
        "[objectives]\naggregate = \"worst\"\n[optimize]\nmethod = \"cmaes\"\n\
         [[events]]\nname = \"paper\"\nshare = 3.0\n",
        &mut b,
    );
    assert_eq!(listed.events.len(), 1);
    // Bit for bit: a criterion the study does not ask for (brake_band) is NaN in both.
    let bits = |xs: &[f64]| xs.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    assert_eq!(bits(plain.c0()), bits(listed.c0()));
    let designs = some_designs(&plain);
    let a = plain.evaluate(&mut b, &designs).unwrap();
    let c = listed.evaluate(&mut b, &designs).unwrap();
    for (a, c) in a.iter().zip(&c) {
        let (ra, rc) = (a.criteria.unwrap(), c.criteria.unwrap());
        assert_eq!(bits(&ra), bits(&rc));
        assert_eq!(plain.gamma(&ra), listed.gamma(&rc));
        assert_eq!(plain.front_point(&ra), listed.front_point(&rc));
        // And the criteria are the event's own.
        assert_eq!(
            bits(&ra),
            bits(&a.per_event[0].criteria(plain.model()).unwrap())
        );
    }
}

#[test]
fn mean_and_worst_over_two_events_by_hand() {
    use silentblock::backend::{Backend, NoProgress};
    use silentblock::model::objectives::CriterionId;
    let events = "[[events]]\nname = \"bump\"\nshare = 3.0\n\
                  [[events]]\nname = \"pothole\"\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n";
    let mut b = silentblock::backend::CpuBackend::new(silentblock::backend::Precision::F64);
    let head = "[objectives]\ncriteria = [\"r1\", \"r4\", \"deflection\"]\n";
    let mean = problem_of(
        &format!("{head}[optimize]\nmethod = \"cmaes\"\n{events}"),
        &mut b,
    );
    let worst = problem_of(
        &format!("{head}aggregate = \"worst\"\n[optimize]\nmethod = \"cmaes\"\n{events}"),
        &mut b,
    );
    let designs = some_designs(&mean);
    let got_mean = mean.evaluate(&mut b, &designs).unwrap();
    let got_worst = worst.evaluate(&mut b, &designs).unwrap();
    // By hand: each event's criteria from its own evaluation, C0's on each event.
    let c0 = silentblock::model::Design::baseline(&mean.model().params.design);
    let per_event: Vec<_> = mean
        .events
        .iter()
        .map(|ev| {
            let at_c0 = b
                .evaluate(&ev.model, std::slice::from_ref(&c0), &NoProgress)
                .unwrap()[0]
                .criteria(&ev.model)
                .unwrap();
            let rs: Vec<_> = b
                .evaluate(&ev.model, &designs, &NoProgress)
                .unwrap()
                .iter()
                .map(|e| e.criteria(&ev.model).unwrap())
                .collect();
            (at_c0, rs)
        })
        .collect();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    for n in 0..designs.len() {
        let m = mean.relative(&got_mean[n].criteria.unwrap());
        let w = worst.relative(&got_worst[n].criteria.unwrap());
        for c in [CriterionId::R4, CriterionId::DEFLECTION] {
            let i = c.index();
            let q: Vec<f64> = per_event.iter().map(|(c0, rs)| rs[n][i] / c0[i]).collect();
            let by_hand_mean = (3.0 * q[0] + 1.0 * q[1]) / 4.0;
            let by_hand_worst = q[0].max(q[1]);
            assert!(
                close(m[i], by_hand_mean),
                "{c} mean {} vs {by_hand_mean}",
                m[i]
            );
            assert!(
                close(w[i], by_hand_worst),
                "{c} worst {} vs {by_hand_worst}",
                w[i]
            );
        }
        // r1 does not depend on the event: its ratio on the first event, in both.
        let i = CriterionId::R1.index();
        let q = per_event[0].1[n][i] / per_event[0].0[i];
        assert_eq!(m[i], q);
        assert_eq!(w[i], q);
        // gamma is the largest of the chosen aggregated ratios (goals 0, weights 1).
        let g = [CriterionId::R1, CriterionId::R4, CriterionId::DEFLECTION]
            .iter()
            .map(|c| w[c.index()])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(close(worst.gamma(&got_worst[n].criteria.unwrap()), g));
    }
}

#[test]
fn a_bad_aggregate_is_refused_naming_file_line_and_field() {
    let e = optimize::spec::parse(
        "[objectives]\ncriteria = [\"r4\"]\naggregate = \"median\"\n",
        "robust.toml",
    )
    .unwrap_err()
    .to_string();
    for needle in ["robust.toml", ":3", "aggregate", "\"median\"", "\"worst\""] {
        assert!(e.contains(needle), "`{needle}` not in: {e}");
    }
    // Written only away from its default, and read back.
    use silentblock::model::objectives::Aggregate;
    use silentblock::scenario::{Scenario, parse, to_toml};
    assert!(!to_toml(&Scenario::default()).contains("aggregate"));
    let s = parse("[objectives]\naggregate = \"worst\"\n", "worst.toml").unwrap();
    assert_eq!(s.objectives.aggregate, Aggregate::Worst);
    let text = to_toml(&s);
    assert!(text.contains("aggregate = \"worst\""), "{text}");
    assert_eq!(parse(&text, "again.toml").unwrap(), s);
}

#[test]
fn killed_run_over_events_resumes_to_the_uninterrupted_result() {
    let d = dir("resume-events");
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/robust_optimize.toml");
    let args = [file, "--method", "goal", "--budget", "48"];
    let whole = ok(&optimize_cmd(&d.join("whole"), &args, None)
        .output()
        .unwrap());
    let events = whole["per_event"].as_array().unwrap().len();
    assert_eq!(events, 13);
    // A row per design and event, the events in file order under each design.
    let t = rows(&d.join("whole"));
    assert_eq!(t.rows(), 48 * events);
    let event = t.u64s("event").unwrap();
    assert!((0..t.rows()).all(|r| event[r] == Some((r % events) as u64)));
    let names = t.strs("event_name").unwrap();
    assert_eq!(names[0].as_deref(), Some("bump 30"));
    assert_eq!(names[12].as_deref(), Some("washboard 90"));
    let cut = d.join("cut");
    let killed = optimize_cmd(&cut, &args, None)
        .env(optimize::ABORT_AT_GENERATION, "3")
        .output()
        .unwrap();
    assert!(!killed.status.success(), "the run was not killed");
    let resumed = ok(
        &optimize_cmd(&cut, &[&args[..], &["--resume"]].concat(), None)
            .output()
            .unwrap(),
    );
    assert_eq!(resumed["resumed_at_generation"].as_u64(), Some(2));
    assert_eq!(result(&resumed), result(&whole));
    assert_eq!(resumed["per_event"], whole["per_event"]);
    assert_eq!(resumed["hypervolume"], whole["hypervolume"]);
}
