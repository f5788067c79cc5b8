//! What an optimize run leaves beside its parts and `_result.json`: its figures in `_plots`
//! (C0 against C1, the criteria relative to C0, the front, convergence; over several events
//! C1 on each event; with progressive bushings the two C1s under both models) and its
//! explorer page (`_explore/`).

use std::path::{Path, PathBuf};

use super::ReportError;
use super::explore::{self, build};
use super::plot::optimize::{
    Convergence, EventBars, EventFigures, FrontOver, ModelPanel, OptimizeFigures,
    ProgressionFigure, SpeedSeries, write_event_figures, write_optimize_figures,
    write_progression_figure,
};
use crate::model::Design;
use crate::model::criteria::Source;
use crate::model::objectives::{Criteria, CriterionId};
use crate::run::optimize::front::{KNEE_RULE, OwnFront};
use crate::run::optimize::progression::{self, Compared};
use crate::run::optimize::study::Solved;
use crate::run::optimize::{OptimizeFile, Problem, RunResult, rows};
use crate::scenario::Scenario;

/// The figures and the explorer of method run `solved` of `file`'s `problem`, in its
/// directory.
pub fn write(file: &OptimizeFile, problem: &Problem, solved: &Solved) -> Result<(), ReportError> {
    let dir = &solved.out;
    figures(
        dir,
        file,
        problem,
        std::slice::from_ref(&solved.result),
        solved.report.front.as_ref().map(|f| (None, f)),
    )?;
    super::plot::optimize::write_basins_figure(
        &dir.join(super::PLOTS),
        &file.origin,
        solved.report.basins.as_deref().unwrap_or(&[]),
    )?;
    if let Some(p) = &solved.per_event {
        event_figures(dir, file, problem, &solved.result, p)?;
    }
    if let Some(c) = &solved.progression {
        progression_figure(dir, file, problem, &solved.result, c)?;
    }
    explorer(dir)?;
    Ok(())
}

/// Writes the explorer of the optimization in `dir` (its parts and, where it has finished,
/// its `_result.json`); returns the files written, the page first.
pub fn explorer(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let rows = rows::read_dir(dir)?;
    let e = build::of_optimize(&dir.display().to_string(), &rows).map_err(|message| {
        ReportError::Refused {
            dir: dir.to_path_buf(),
            message,
        }
    })?;
    Ok(explore::write(dir, &e)?)
}

/// The run's figures in `dir/_plots`: C0 against C1 (Fig. 7), the criteria relative to C0
/// (Fig. 8), the non-dominated front, convergence; of the best of `results` (several:
/// a comparison of methods, each one's convergence drawn). With `own`, an NSGA-II run's
/// front over its own objectives (and, in a comparison, the method's name), the front
/// figure draws that, its knee marked, and the paper's values (of its goal attainment) are
/// left out.
pub fn figures(
    dir: &Path,
    file: &OptimizeFile,
    problem: &Problem,
    results: &[RunResult],
    own: Option<(Option<&str>, &OwnFront)>,
) -> Result<(), ReportError> {
    let Some((run, b)) = results
        .iter()
        .filter_map(|r| r.archive.best.as_ref().map(|b| (r, b)))
        .min_by(|a, b| a.1.gamma.total_cmp(&b.1.gamma))
    else {
        return Ok(());
    };
    let names = objective_names(problem);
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
    let convergence: Vec<Convergence> = results.iter().map(convergence).collect();
    let own_names: Vec<&str> = own.map_or_else(Vec::new, |(_, o)| {
        o.objectives.iter().map(String::as_str).collect()
    });
    let own_points: Vec<Vec<f64>> = own.map_or_else(Vec::new, |(_, o)| {
        o.points.iter().map(|p| p.relative_to_c0.clone()).collect()
    });
    let space = &problem.model().params.design;
    let title = format!("{}: C1 by {}", file.origin, run.method.name());
    let fig = OptimizeFigures {
        title: &title,
        c0_kn_per_mm: Design::baseline(space).kn_per_mm(),
        c1_kn_per_mm: b.k_kn_per_mm,
        bounds_kn_per_mm: space.bounds.map(|x| x / crate::model::params::KN_PER_MM),
        criteria: &names,
        c1_relative: &c1_point,
        reference: (file.scenario == Scenario::default() && own.is_none())
            .then_some(("paper (its own model)", paper.as_slice())),
        front: &front,
        c1_point: &c1_point,
        convergence: &convergence,
        front_over: own.map(|(of, o)| FrontOver {
            criteria: &own_names,
            points: &own_points,
            knee: o.knee,
            kc_in_range: o.kc_in_range,
            knee_rule: KNEE_RULE,
            of,
        }),
    };
    write_optimize_figures(&dir.join(super::PLOTS), &fig)?;
    Ok(())
}

/// The names of the objectives' criteria.
fn objective_names(problem: &Problem) -> Vec<&'static str> {
    problem
        .objectives
        .criteria
        .iter()
        .map(|c| c.name())
        .collect()
}

/// Run `r`'s history as the convergence figure draws it.
fn convergence(r: &RunResult) -> Convergence {
    Convergence {
        method: r.method.name().to_string(),
        evaluations: r.history.iter().map(|h| h.evaluations).collect(),
        best_gamma: r.history.iter().map(|h| h.best_gamma).collect(),
        hypervolume: r.history.iter().map(|h| h.hypervolume).collect(),
        seconds: r.history.iter().map(|h| h.seconds).collect(),
    }
}

/// The criteria that depend on the event among those reported.
pub fn event_criteria(problem: &Problem) -> Vec<CriterionId> {
    problem
        .reported()
        .into_iter()
        .filter(|c| c.entry().source != Source::Kc)
        .collect()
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
) -> Result<(), ReportError> {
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
    write_event_figures(&dir.join(super::PLOTS), &fig)?;
    Ok(())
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

/// `_plots/progression.{png,svg}`: the two C1s' chosen criteria under each model.
fn progression_figure(
    dir: &Path,
    file: &OptimizeFile,
    problem: &Problem,
    run: &RunResult,
    compared: &Compared,
) -> Result<(), ReportError> {
    let panels: Vec<ModelPanel> = progression::MODELS
        .iter()
        .zip(&compared.panels)
        .map(|(model, relative)| ModelPanel {
            model,
            relative: relative.clone(),
        })
        .collect();
    let title = format!("{}: {}", file.origin, run.method.name());
    let fig = ProgressionFigure {
        title: &title,
        criteria: &objective_names(problem),
        designs: &progression::DESIGNS,
        panels: &panels,
    };
    write_progression_figure(&dir.join(super::PLOTS), &fig)?;
    Ok(())
}
