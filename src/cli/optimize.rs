//! `silentblock optimize [FILE]`: the paper's problem (or a file's) solved by a screen and
//! SLSQP polishes (basins), CMA-ES-IPOP, NSGA-II or the paper's gradient-based goal
//! attainment; C1 and its criteria relative to C0
//! (the paper's Figs. 7 and 8), the figures, and with several methods a comparison; over a
//! study's `[[events]]` (MODEL.md 5.2) also C1's criteria on each event; the explorer page of
//! its rows (`_explore/`).

use std::path::{Path, PathBuf};

use serde_json::json;

use super::progress::GenerationBar;
use super::{CliError, open_backend};
use crate::backend::BackendChoice;
use crate::model::Design;
use crate::model::objectives::{Criteria, CriterionId};
use crate::report;
use crate::run::optimize::front::{self, c1_rule, own_objectives};
use crate::run::optimize::study::{self, Lines, Solved};
use crate::run::optimize::{
    Comparison, GenerationRecord, Method, OptimizeFile, Problem, RunOptions, RunResult,
    default_budget, spec,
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
    pub overwrite: bool,
    /// A line per generation instead of the updating bar.
    pub verbose: bool,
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
    let problem = Problem::of_file(&file, backend.as_mut())?;
    let base = a.out.map_or_else(|| default_out(a.file), Path::to_path_buf);
    let compare = methods.len() > 1;
    // Held through every method's run, so that no other run enters the emptied directory.
    let _lock = if a.overwrite {
        Some(super::overwrite::emptied(&base)?)
    } else {
        None
    };
    let mut solved = Vec::new();
    for &method in &methods {
        let options = RunOptions {
            out: if compare {
                base.join(method.name())
            } else {
                base.clone()
            },
            resume: a.resume,
            budget: a.budget,
            instances: None,
        };
        let events = problem.events.len();
        let instances = method.default_instances(&file.spec, backend.precision());
        let bar = GenerationBar::new(
            method.name(),
            a.budget
                .unwrap_or_else(|| default_budget(&file.spec, instances)),
            method == Method::Nsga2,
            !a.verbose && !a.json,
        );
        let s = {
            let lines = Lines {
                main: &mut generation_line(method.name().to_string(), events, a.verbose, &bar),
                twin_dir: &mut |dir| {
                    bar.restart(
                    format!("{} (linear)", method.name()),
                    &format!(
                        "the same problem with linear bushings (the model without progression), into {}",
                        dir.display()
                    ),
                )
                },
                twin: &mut generation_line(
                    format!("{} (linear)", method.name()),
                    events,
                    a.verbose,
                    &bar,
                ),
            };
            study::solve(&file, &problem, method, backend.as_mut(), &options, lines)?
        };
        drop(bar);
        if s.result.answered {
            eprintln!(
                "{}: this study finished there already ({} evaluations); its result follows (--overwrite runs it anew)",
                s.out.display(),
                s.result.evaluations
            );
        } else {
            report::optimize::write(&file, &problem, &s)?;
        }
        solved.push(s);
    }
    if compare {
        compared(&base, &file, &problem, &solved, a.json)
    } else {
        let s = &solved[0];
        if a.json {
            println!(
                "{}",
                serde_json::to_string(&s.report).expect("a report serializes")
            );
        } else {
            print!("{}", fig8_text(&problem, &s.result, &file));
            if let Some(f) = &s.report.front {
                print!("{}", f.text());
            }
            if let Some(b) = &s.report.basins {
                print!("{}", crate::run::optimize::report::BasinReport::text(b));
            }
            print!(
                "{}",
                per_event_text(&problem, &s.result, s.per_event.as_deref())
            );
            if let Some(p) = &s.report.progression {
                print!("{}", p.text());
            }
            println!("results in {}", s.out.display());
        }
        Ok(())
    }
}

/// The directory results go to when `--out` is not given: `results/optimize-<file stem>`.
fn default_out(file: Option<&Path>) -> PathBuf {
    let stem = file
        .and_then(|p| p.file_stem())
        .map_or("paper".into(), |s| s.to_string_lossy().into_owned());
    Path::new("results").join(format!("optimize-{stem}"))
}

/// Several methods' runs of one problem side by side: `_comparison.json` and the figures of
/// the best in `base` (each method's directory is locked by its run; the comparison's own
/// files go into the directory above them), printed.
fn compared(
    base: &Path,
    file: &OptimizeFile,
    problem: &Problem,
    solved: &[Solved],
    json: bool,
) -> Result<(), CliError> {
    let _lock = crate::run::lock::DirLock::acquire(base, crate::run::lock::Access::Alone)?;
    let table = Comparison::of(solved.iter().map(|s| &s.result));
    table.write(base)?;
    let all: Vec<RunResult> = solved.iter().map(|s| s.result.clone()).collect();
    let best = solved
        .iter()
        .min_by(|a, b| a.result.best_gamma().total_cmp(&b.result.best_gamma()))
        .expect("at least one method");
    // An NSGA-II run over objectives of its own: the front figure draws its front.
    let own = solved.iter().find_map(|s| {
        let m = s.result.method;
        let f = s.report.front.as_ref()?;
        own_objectives(m, &file.spec, problem).then_some((Some(m.name()), f))
    });
    report::optimize::figures(base, file, problem, &all, own)?;
    if json {
        println!("{}", json!({ "comparison": table, "best": best.report }));
    } else {
        print!("{}", table.text());
        print!("{}", fig8_text(problem, &best.result, file));
        for s in solved {
            if let Some(f) = &s.report.front {
                print!("\n{}:{}", s.result.method.name(), f.text());
            }
        }
        print!(
            "{}",
            per_event_text(problem, &best.result, best.per_event.as_deref())
        );
        println!("results in {}", base.display());
    }
    Ok(())
}

/// After each generation of method `name`'s run over `events` events: with `verbose` a line
/// printed, else `bar` updated.
fn generation_line(
    name: String,
    events: usize,
    verbose: bool,
    bar: &GenerationBar,
) -> impl FnMut(&GenerationRecord) {
    move |r: &GenerationRecord| {
        if !verbose {
            return bar.update(r);
        }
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

/// C1 against C0 in the shape of the paper's Figs. 7 and 8.
fn fig8_text(problem: &Problem, r: &RunResult, file: &OptimizeFile) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let Some(b) = &r.archive.best else {
        let _ = writeln!(out, "{}: no candidate finished its event", r.method.name());
        return out;
    };
    let c0 = Design::baseline(&problem.model().params.design).kn_per_mm();
    // An NSGA-II run over objectives of its own reports no gamma: its C1 is its front's.
    let own = own_objectives(r.method, &file.spec, problem);
    let objectives: Vec<CriterionId> = match own {
        true => file.spec.objectives.clone(),
        false => problem.objectives.criteria.clone(),
    };
    let found = match own {
        true => format!(
            "{} of its front over [{}]{}",
            c1_rule(objectives.len()),
            objectives
                .iter()
                .map(|c| c.name())
                .collect::<Vec<_>>()
                .join(", "),
            match file.spec.kc_in_range {
                true => " with every K&C response in range",
                false => "",
            }
        ),
        false => format!("gamma = {:+.4}", b.gamma),
    };
    let _ = writeln!(
        out,
        "C1 by {} after {} evaluations ({} generations): {found}",
        r.method.name(),
        r.evaluations,
        r.generations,
    );
    let _ = writeln!(out, "\nstiffness (kN/mm)   C0        C1");
    for (i, (a, c)) in c0.iter().zip(&b.k_kn_per_mm).enumerate() {
        let _ = writeln!(out, "  k{}             {:>8.3}  {:>8.3}", i + 1, a, c);
    }
    let space = &problem.model().params.design;
    if let Some(values) = &b.factors {
        let width = space
            .factors
            .iter()
            .map(|f| f.name.len() + f.unit.len() + 3)
            .max()
            .unwrap_or(0);
        let _ = writeln!(
            out,
            "
{:<width$}  C0        C1",
            "design factor"
        );
        for (f, (_, x)) in space.factors.iter().zip(&values.0) {
            let label = format!("{} ({})", f.name, f.unit);
            let _ = writeln!(out, "  {label:<width$}{:>8.4}  {:>8.4}", f.baseline, x);
        }
    }
    // The paper's column where gamma, the paper's goal attainment, was the objective.
    let paper = file.scenario == Scenario::default() && r.method != Method::Nsga2;
    let rel = problem.relative(&b.criteria);
    let reported = front::reported(r.method, &file.spec, problem);
    let width = reported
        .iter()
        .map(|c| c.name().len() + c.shown().0.len() + 3)
        .max()
        .unwrap_or(2);
    let _ = writeln!(
        out,
        "\n  {:<width$}   {:>12} {:>12}  {:>7}  {:>8}{}",
        "criterion",
        "C0",
        "C1",
        "C1/C0",
        "change",
        if paper { "    paper" } else { "" }
    );
    for &c in &reported {
        let i = c.index();
        let chosen = objectives.contains(&c);
        let (unit, scale) = c.shown();
        let _ = writeln!(
            out,
            "  {:<width$}{}  {:>12.4e} {:>12.4e}  {:>7.3}  {:>+6.0} %{}",
            format!("{} ({unit})", c.name()),
            if chosen { " " } else { "*" },
            problem.c0()[i] * scale,
            b.criteria[i] * scale,
            rel[i],
            100.0 * (rel[i] - 1.0),
            match c.entry().paper {
                Some(p) if paper => format!("  {:>+5.0} %", 100.0 * (p - 1.0)),
                _ => String::new(),
            }
        );
    }
    if reported.len() > objectives.len() {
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
    let shown = report::optimize::event_criteria(problem);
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
