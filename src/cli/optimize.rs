//! `silentblock optimize [FILE]`: the paper's problem (or a file's) solved by CMA-ES-IPOP,
//! NSGA-II or the paper's gradient-based goal attainment; C1 and its criteria relative to C0
//! (the paper's Figs. 7 and 8), the figures, and with several methods a comparison; over a
//! study's `[[events]]` (MODEL.md 5.2) also C1's criteria on each event; the explorer page of
//! its rows (`_explore/`).

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use super::{CliError, open_backend};
use crate::backend::BackendChoice;
use crate::files::atomic_write;
use crate::model::Design;
use crate::model::criteria::Source;
use crate::model::objectives::{Criteria, CriterionId};
use crate::run::optimize::{
    self, GenerationRecord, Method, OptimizeError, OptimizeFile, Problem, RunOptions, RunResult,
    spec,
};
use crate::scenario::Scenario;

/// `sweeps/paper.toml`: the paper's car, bump and problem, the main job's default.
pub const PAPER_TOML: &str = include_str!("../../sweeps/paper.toml");

/// What `optimize` was asked.
pub(super) struct OptimizeArgs<'a> {
    pub file: Option<&'a Path>,
    pub method: Option<Method>,
    pub out: Option<&'a Path>,
    pub backend: BackendChoice,
    pub budget: Option<u64>,
    pub resume: bool,
    pub json: bool,
}

pub(super) fn run(a: &OptimizeArgs) -> Result<(), CliError> {
    let file = match a.file {
        Some(p) => spec::load(p).map_err(|e| CliError::Input(e.to_string()))?,
        // The paper's problem: sweeps/paper.toml, built in.
        None => spec::parse(PAPER_TOML, "sweeps/paper.toml (built in)")
            .map_err(|e| CliError::Failed(e.to_string()))?,
    };
    if a.budget == Some(0) {
        return Err(CliError::Input("--budget: must be at least 1".into()));
    }
    let methods = match a.method {
        Some(m) => vec![m],
        None => file.spec.methods.clone(),
    };
    let mut backend = open_backend(a.backend)?;
    let problem = problem_of(&file, backend.as_mut())?;
    let stem = a
        .file
        .and_then(|p| p.file_stem())
        .map_or("paper".into(), |s| s.to_string_lossy().into_owned());
    let base = a.out.map_or_else(
        || Path::new("results").join(format!("optimize-{stem}")),
        Path::to_path_buf,
    );
    let compare = methods.len() > 1;
    let mut results = Vec::new();
    for &method in &methods {
        let out = if compare {
            base.join(method.name())
        } else {
            base.clone()
        };
        let options = RunOptions {
            out: out.clone(),
            resume: a.resume,
            budget: a.budget,
            instances: None,
        };
        let mut line = generation_line(method.name().to_string(), problem.events.len());
        let result = optimize::run(
            &file,
            &problem,
            method,
            backend.as_mut(),
            &options,
            &mut line,
        )
        .map_err(optimize_error)?;
        if result.archive.best.is_none() {
            return Err(CliError::Failed(format!(
                "{}: none of the {} candidates of {} generations finished its event with finite criteria, so there is no C1 (the checkpoint and the parts hold them)",
                out.display(),
                result.evaluations,
                result.generations
            )));
        }
        let per_event = per_event(&problem, &result, backend.as_mut()).map_err(fail)?;
        let mut report = report(&problem, &result, per_event.as_deref());
        if file.scenario.params.bushings.progression.is_some() {
            let mut twin_line =
                generation_line(format!("{} (linear)", method.name()), problem.events.len());
            let p = super::progression::run(
                &out,
                &file,
                &problem,
                method,
                &result,
                backend.as_mut(),
                &options,
                &mut twin_line,
            )?;
            report["progression"] = p;
        }
        let text = serde_json::to_string_pretty(&report).expect("a report serializes");
        atomic_write(&out.join("_result.json"), text.as_bytes())
            .map_err(|e| CliError::Failed(format!("{}: {e}", out.display())))?;
        figures(&out, &file, &problem, std::slice::from_ref(&result))?;
        if let Some(p) = &per_event {
            event_figures(&out, &file, &problem, &result, p)?;
        }
        super::explore::optimize_dir(&out)?;
        results.push((out, result, report, per_event));
    }
    if compare {
        // Every method's directory is locked by its run; the comparison's own files go into
        // the directory above them.
        let _lock = crate::run::lock::DirLock::acquire(&base, crate::run::lock::Access::Alone)
            .map_err(|e| CliError::Input(e.to_string()))?;
        let table = comparison(&results);
        let text = serde_json::to_string_pretty(&table).expect("a table serializes");
        atomic_write(&base.join("_comparison.json"), text.as_bytes())
            .map_err(|e| CliError::Failed(format!("{}: {e}", base.display())))?;
        let all: Vec<RunResult> = results.iter().map(|(_, r, _, _)| r.clone()).collect();
        let best = results
            .iter()
            .min_by(|a, b| gamma_of(&a.1).total_cmp(&gamma_of(&b.1)))
            .expect("at least one method");
        figures(&base, &file, &problem, &all)?;
        if a.json {
            println!("{}", json!({ "comparison": table, "best": best.2 }));
        } else {
            print!("{}", comparison_text(&table));
            print!("{}", fig8_text(&problem, &best.1, &file));
            print!("{}", per_event_text(&problem, &best.1, best.3.as_deref()));
            println!("results in {}", base.display());
        }
    } else {
        let (out, result, report, per_event) = &results[0];
        if a.json {
            println!("{report}");
        } else {
            print!("{}", fig8_text(&problem, result, &file));
            print!("{}", per_event_text(&problem, result, per_event.as_deref()));
            if let Some(p) = report.get("progression") {
                print!("{}", super::progression::text(p));
            }
            println!("results in {}", out.display());
        }
    }
    Ok(())
}

/// The line printed after each generation of method `name`'s run over `events` events.
fn generation_line(name: String, events: usize) -> impl FnMut(&GenerationRecord) {
    move |r: &GenerationRecord| {
        // With several events a batch is its designs times the events, as the backend sees it.
        let batch = if events > 1 {
            format!("batch {:>5} x {events} events", r.batch)
        } else {
            format!("batch {:>5}", r.batch)
        };
        eprintln!(
            "{name} gen {:>4}: {:>7} evaluations ({batch}), best gamma {:+.5}, hypervolume {:.5}, {:.1} s",
            r.generation, r.evaluations, r.best_gamma, r.hypervolume, r.seconds
        );
    }
}

/// The problem of `file`: its events' models and objectives, C0 evaluated on `backend`.
pub(super) fn problem_of(
    file: &OptimizeFile,
    backend: &mut dyn crate::backend::Backend,
) -> Result<Problem, CliError> {
    let events = file
        .scenario
        .event_models()
        .map_err(|e| CliError::Input(format!("{}: {e}", file.origin)))?
        .into_iter()
        .map(|(e, m)| (e.name, e.share, m))
        .collect();
    Problem::of_events(events, file.scenario.objectives.clone(), backend).map_err(fail)
}

fn fail(e: OptimizeError) -> CliError {
    CliError::Failed(e.to_string())
}

fn optimize_error(e: OptimizeError) -> CliError {
    if e.is_input() {
        CliError::Input(e.to_string())
    } else {
        CliError::Failed(e.to_string())
    }
}

/// A method's run: its directory, result, report and C1 by event.
type RunOutcome = (PathBuf, RunResult, Value, Option<Vec<Criteria>>);

fn gamma_of(r: &RunResult) -> f64 {
    r.archive.best.as_ref().map_or(f64::INFINITY, |b| b.gamma)
}

/// With several events, C1's criteria on each event relative to C0's on it (C1 evaluated
/// again on every event from its stiffnesses); None with one event or no C1.
fn per_event(
    problem: &Problem,
    r: &RunResult,
    backend: &mut dyn crate::backend::Backend,
) -> Result<Option<Vec<Criteria>>, OptimizeError> {
    let Some(b) = r.archive.best.as_ref().filter(|_| problem.events.len() > 1) else {
        return Ok(None);
    };
    let e = problem.evaluate(backend, &[b.design()])?;
    Ok(problem.per_event_relative(&e[0].per_event))
}

/// The criteria that depend on the event among those reported.
fn event_criteria(problem: &Problem) -> Vec<CriterionId> {
    problem
        .reported()
        .into_iter()
        .filter(|c| c.entry().source != Source::Kc)
        .collect()
}

/// The one JSON object of a run: method, evaluations, gamma, C1, its criteria and them
/// relative to C0; over several events also the events, the aggregate, and C1's criteria on
/// each event relative to C0's (`per_event`). There the criteria are the effective ones (an
/// event criterion as its aggregate ratio times its value at C0 on the first event); the
/// parts hold a row per design and event, with the event's own criteria.
pub(super) fn report(problem: &Problem, r: &RunResult, per_event: Option<&[Criteria]>) -> Value {
    let mut out = report_of_one(problem, r);
    if problem.events.len() > 1 {
        let map = out.as_object_mut().expect("a report is an object");
        map.insert(
            "aggregate".into(),
            problem.objectives.aggregate.name().into(),
        );
        map.insert(
            "rows".into(),
            format!(
                "the parts hold a row per design and event (columns event, event_name), each with the event's own criteria and the design's gamma over all {} events",
                problem.events.len()
            )
            .into(),
        );
        let events: Vec<Value> = problem
            .events
            .iter()
            .enumerate()
            .map(|(n, ev)| {
                json!({
                    "event": ev.name,
                    "share": ev.share,
                    "relative_to_c0": per_event
                        .map(|p| optimize::named(&p[n], &problem.reported())),
                })
            })
            .collect();
        map.insert("per_event".into(), events.into());
    }
    out
}

/// The report's fields of every run.
fn report_of_one(problem: &Problem, r: &RunResult) -> Value {
    let objectives: Vec<&str> = problem
        .objectives
        .criteria
        .iter()
        .map(|c| c.name())
        .collect();
    match &r.archive.best {
        None => json!({
            "method": r.method.name(),
            "objectives": objectives,
            "evaluations": r.evaluations,
            "gamma": null,
            "c1_kN_per_mm": null,
            "criteria": null,
            "relative_to_c0": null,
        }),
        Some(b) => json!({
            "method": r.method.name(),
            "objectives": objectives,
            "evaluations": r.evaluations,
            "gamma": b.gamma,
            "c1_kN_per_mm": b.k_kn_per_mm,
            "criteria": optimize::named(&b.criteria, &problem.reported()),
            "relative_to_c0": optimize::named(&problem.relative(&b.criteria), &problem.reported()),
            "c0_kN_per_mm": Design::baseline(&problem.model().params.design).kn_per_mm(),
            "c0_criteria": optimize::named(problem.c0(), &problem.reported()),
            "generations": r.generations,
            "instances": r.instances,
            "non_dominated": r.archive.front.len(),
            "hypervolume": r.history.last().map(|h| h.hypervolume),
            "seconds": r.history.last().map(|h| h.seconds),
            "resumed_at_generation": r.resumed_at,
        }),
    }
}

/// C1 against C0 in the shape of the paper's Figs. 7 and 8.
fn fig8_text(problem: &Problem, r: &RunResult, file: &OptimizeFile) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let Some(b) = &r.archive.best else {
        let _ = writeln!(out, "{}: no candidate finished its event", r.method.name());
        return out;
    };
    let c0 = Design::baseline(&problem.model().params.design).kn_per_mm();
    let _ = writeln!(
        out,
        "C1 by {} after {} evaluations ({} generations): gamma = {:+.4}",
        r.method.name(),
        r.evaluations,
        r.generations,
        b.gamma
    );
    let _ = writeln!(out, "\nstiffness (kN/mm)   C0        C1");
    for (i, (a, c)) in c0.iter().zip(&b.k_kn_per_mm).enumerate() {
        let _ = writeln!(out, "  k{}             {:>8.3}  {:>8.3}", i + 1, a, c);
    }
    let paper = file.scenario == Scenario::default();
    let _ = writeln!(
        out,
        "\ncriterion            C0           C1        C1/C0   change{}",
        if paper { "   paper" } else { "" }
    );
    let rel = problem.relative(&b.criteria);
    let reported = problem.reported();
    let width = reported.iter().map(|c| c.name().len()).max().unwrap_or(2);
    for c in reported {
        let i = c.index();
        let chosen = problem.objectives.criteria.contains(&c);
        let _ = writeln!(
            out,
            "  {:<width$}{}  {:>12.4e} {:>12.4e}  {:>7.3}  {:>+6.0} %{}",
            c.name(),
            if chosen { " " } else { "*" },
            problem.c0()[i],
            b.criteria[i],
            rel[i],
            100.0 * (rel[i] - 1.0),
            match c.entry().paper {
                Some(p) if paper => format!("  {:>+5.0} %", 100.0 * (p - 1.0)),
                _ => String::new(),
            }
        );
    }
    if problem.reported().len() > problem.objectives.criteria.len() {
        let _ = writeln!(out, "  (* not among the criteria minimized)");
    }
    if problem.events.len() > 1 {
        let _ = writeln!(
            out,
            "  (over {} events: C0 on the first event, {:?}; an event criterion's C1 is its {} ratio to C0 over the events times that C0)",
            problem.events.len(),
            problem.events[0].name,
            problem.objectives.aggregate.name()
        );
    }
    out
}

/// Over several events, a table of C1's event criteria relative to C0 on each event and
/// their aggregate; empty with one event.
fn per_event_text(problem: &Problem, r: &RunResult, per_event: Option<&[Criteria]>) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let (Some(b), Some(p)) = (&r.archive.best, per_event) else {
        return out;
    };
    let shown = event_criteria(problem);
    let width = problem
        .events
        .iter()
        .map(|e| e.name.len())
        .max()
        .unwrap_or(5)
        .max(12);
    let _ = write!(out, "\n  {:<width$}  share", "C1/C0 by event");
    for c in &shown {
        let _ = write!(out, " {:>12}", c.name());
    }
    let _ = writeln!(out);
    for (ev, q) in problem.events.iter().zip(p) {
        let _ = write!(out, "  {:<width$}  {:>5.2}", ev.name, ev.share);
        for c in &shown {
            let _ = write!(out, " {:>12.3}", q[c.index()]);
        }
        let _ = writeln!(out);
    }
    let rel = problem.relative(&b.criteria);
    let _ = write!(
        out,
        "  {:<width$}       ",
        problem.objectives.aggregate.name()
    );
    for c in &shown {
        let _ = write!(out, " {:>12.3}", rel[c.index()]);
    }
    let _ = writeln!(out);
    out
}

/// The methods side by side: evaluations and wall time to come within 1 % of the best gamma
/// any method found.
fn comparison(results: &[RunOutcome]) -> Value {
    let best = results
        .iter()
        .map(|(_, r, _, _)| gamma_of(r))
        .fold(f64::INFINITY, f64::min);
    // Within 1 % of the best: gamma <= best + 0.01 |best|.
    let target = best + 0.01 * best.abs();
    let rows: Vec<Value> = results
        .iter()
        .map(|(_, r, _, _)| {
            let reached = r.history.iter().find(|h| h.best_gamma <= target);
            let share = |part: fn(&GenerationRecord) -> f64| {
                let e: f64 = r.history.iter().map(|h| h.evaluate_seconds).sum();
                let o: f64 = r.history.iter().map(part).sum();
                if e > 0.0 { o / e } else { f64::NAN }
            };
            json!({
                "method": r.method.name(),
                "evaluations": r.evaluations,
                "best_gamma": gamma_of(r),
                "seconds": r.history.last().map(|h| h.seconds),
                "evaluations_to_1_percent": reached.map(|h| h.evaluations),
                "seconds_to_1_percent": reached.map(|h| h.seconds),
                "optimizer_share_of_evaluation_time": share(|h| h.optimizer_seconds),
                "report_share_of_evaluation_time": share(|h| h.report_seconds),
                "mean_batch": r.evaluations as f64 / r.generations.max(1) as f64,
            })
        })
        .collect();
    json!({ "best_gamma": best, "target_gamma": target, "methods": rows })
}

fn comparison_text(t: &Value) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "method  evaluations  best gamma   to within 1 % of {:+.4}: evaluations, seconds",
        t["best_gamma"].as_f64().unwrap_or(f64::NAN)
    );
    for m in t["methods"].as_array().into_iter().flatten() {
        let opt = |v: &Value| {
            v.as_f64()
                .map_or("never".to_string(), |x| format!("{x:.1}"))
        };
        let _ = writeln!(
            out,
            "{:<7} {:>11}  {:>+10.5}   {:>10} {:>10}",
            m["method"].as_str().unwrap_or(""),
            m["evaluations"],
            m["best_gamma"].as_f64().unwrap_or(f64::NAN),
            m["evaluations_to_1_percent"]
                .as_u64()
                .map_or("never".to_string(), |x| x.to_string()),
            opt(&m["seconds_to_1_percent"]),
        );
    }
    out.push('\n');
    out
}

/// The run's figures in `dir/_plots`: C0 against C1 (Fig. 7), the criteria relative to C0
/// (Fig. 8), the non-dominated front, convergence.
fn figures(
    dir: &Path,
    file: &OptimizeFile,
    problem: &Problem,
    results: &[RunResult],
) -> Result<(), CliError> {
    use crate::report::plot::optimize::{Convergence, OptimizeFigures, write_optimize_figures};
    let Some(best) = results
        .iter()
        .filter_map(|r| r.archive.best.as_ref().map(|b| (r, b)))
        .min_by(|a, b| a.1.gamma.total_cmp(&b.1.gamma))
    else {
        return Ok(());
    };
    let (run, b) = best;
    let names: Vec<&str> = problem
        .objectives
        .criteria
        .iter()
        .map(|c| c.name())
        .collect();
    let c1_point = problem.front_point(&b.criteria);
    let paper: Vec<f64> = problem
        .objectives
        .criteria
        .iter()
        .map(|c| c.entry().paper.unwrap_or(f64::NAN))
        .collect();
    let front: Vec<Vec<f64>> = run
        .archive
        .front
        .iter()
        .map(|c| problem.front_point(&c.criteria))
        .collect();
    let convergence: Vec<Convergence> = results
        .iter()
        .map(|r| Convergence {
            method: r.method.name().to_string(),
            evaluations: r.history.iter().map(|h| h.evaluations).collect(),
            best_gamma: r.history.iter().map(|h| h.best_gamma).collect(),
            hypervolume: r.history.iter().map(|h| h.hypervolume).collect(),
            seconds: r.history.iter().map(|h| h.seconds).collect(),
        })
        .collect();
    let space = &problem.model().params.design;
    let title = format!("{}: C1 by {}", file.origin, run.method.name());
    let fig = OptimizeFigures {
        title: &title,
        c0_kn_per_mm: Design::baseline(space).kn_per_mm(),
        c1_kn_per_mm: b.k_kn_per_mm,
        bounds_kn_per_mm: space.bounds.map(|x| x / crate::model::params::KN_PER_MM),
        criteria: &names,
        c1_relative: &c1_point,
        reference: (file.scenario == Scenario::default())
            .then_some(("paper (its own model)", paper.as_slice())),
        front: &front,
        c1_point: &c1_point,
        convergence: &convergence,
    };
    write_optimize_figures(&dir.join("_plots"), &fig)
        .map(|_| ())
        .map_err(|e| CliError::Failed(e.to_string()))
}

/// Over several events, `_plots/events.{png,svg}` (C1's event criteria relative to C0 on each
/// event, and their aggregate) and, where events differ in speed only,
/// `_plots/r4_speed.{png,svg}` (C1's r4 relative to C0 against speed).
fn event_figures(
    dir: &Path,
    file: &OptimizeFile,
    problem: &Problem,
    run: &RunResult,
    per_event: &[Criteria],
) -> Result<(), CliError> {
    use crate::report::plot::optimize::{
        EventBars, EventFigures, SpeedSeries, write_event_figures,
    };
    let Some(b) = &run.archive.best else {
        return Ok(());
    };
    let shown = event_criteria(problem);
    let names: Vec<&str> = shown.iter().map(|c| c.name()).collect();
    let events: Vec<EventBars> = problem
        .events
        .iter()
        .zip(per_event)
        .map(|(ev, q)| EventBars {
            name: &ev.name,
            relative: shown.iter().map(|c| q[c.index()]).collect(),
        })
        .collect();
    let rel = problem.relative(&b.criteria);
    let aggregate: Vec<f64> = shown.iter().map(|c| rel[c.index()]).collect();
    let groups = speed_groups(problem);
    let labels: Vec<String> = groups.iter().map(|g| group_label(problem, g)).collect();
    let speed: Vec<SpeedSeries> = groups
        .iter()
        .zip(&labels)
        .map(|(g, label)| SpeedSeries {
            label,
            points: g
                .iter()
                .map(|&e| {
                    let kmh = problem.events[e].model.params.event.speed * 3.6;
                    (kmh, per_event[e][CriterionId::R4.index()])
                })
                .collect(),
        })
        .collect();
    let title = format!("{}: C1 by {} on each event", file.origin, run.method.name());
    let fig = EventFigures {
        title: &title,
        criteria: &names,
        events: &events,
        aggregate: (problem.objectives.aggregate.name(), &aggregate),
        speed: &speed,
    };
    write_event_figures(&dir.join("_plots"), &fig)
        .map(|_| ())
        .map_err(|e| CliError::Failed(e.to_string()))
}

/// The problem's events in groups that differ in speed only (every other parameter equal),
/// in file order, each of two events or more.
fn speed_groups(problem: &Problem) -> Vec<Vec<usize>> {
    let without_speed = |e: usize| {
        let mut p = problem.events[e].model.params.clone();
        p.event.speed = 0.0;
        p
    };
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for e in 0..problem.events.len() {
        let key = without_speed(e);
        match groups.iter_mut().find(|g| without_speed(g[0]) == key) {
            Some(g) => g.push(e),
            None => groups.push(vec![e]),
        }
    }
    groups.retain(|g| g.len() > 1);
    groups
}

/// A speed group's legend: its first event's name without a trailing speed ("pothole 30"
/// gives "pothole"), else its road's kind.
fn group_label(problem: &Problem, group: &[usize]) -> String {
    let ev = &problem.events[group[0]];
    let name = ev
        .name
        .trim_end_matches(|c: char| c.is_ascii_digit() || c == '.' || c == ' ');
    if name.is_empty() {
        ev.model.params.event.road.name().to_string()
    } else {
        name.to_string()
    }
}
