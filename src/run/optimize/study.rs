//! One method's run of a study carried to its report: the run (resumable), C1 evaluated on
//! each event, with progressive bushings the comparison with the linear twin, and
//! `_result.json` written. What is drawn from it is the report layer's.

use std::path::PathBuf;

use super::archive::Candidate;
use super::front::{OwnFront, own_objectives};
use super::progression::{self, Compared};
use super::report::Named;
use super::{
    GenerationRecord, Method, OptimizeError, OptimizeFile, Problem, RunOptions, RunReport,
    RunResult,
};
use crate::backend::Backend;
use crate::model::objectives::Criteria;

/// A method's run of a study, finished and reported.
#[derive(Debug)]
pub struct Solved {
    /// Its results directory.
    pub out: PathBuf,
    pub result: RunResult,
    /// What `_result.json` holds.
    pub report: RunReport,
    /// Over several events, C1's criteria on each event relative to C0's on it.
    pub per_event: Option<Vec<Criteria>>,
    /// With progressive bushings, the two C1s under both models, for the figure.
    pub progression: Option<Compared>,
}

/// The lines printed as a run goes: after each generation of the study's run (`main`) and,
/// with progressive bushings, of its linear twin's (`twin`, told its directory first).
pub struct Lines<'a> {
    pub main: &'a mut dyn FnMut(&GenerationRecord),
    pub twin_dir: &'a mut dyn FnMut(&std::path::Path),
    pub twin: &'a mut dyn FnMut(&GenerationRecord),
}

/// Runs `method` on `problem` of `file` into `options.out`, and there writes its report.
pub fn solve(
    file: &OptimizeFile,
    problem: &Problem,
    method: Method,
    backend: &mut dyn Backend,
    options: &RunOptions,
    lines: Lines,
) -> Result<Solved, OptimizeError> {
    let out = options.out.clone();
    let mut result = super::run(file, problem, method, backend, options, lines.main)?;
    if result.archive.best.is_none() {
        return Err(OptimizeError::NoC1 {
            dir: out,
            evaluations: result.evaluations,
            generations: result.generations,
        });
    }
    // NSGA-II optimised its own objectives, not goal attainment's criteria: its front over
    // them and, where they are not goal attainment's, its C1 from that front.
    let front = match method == Method::Nsga2 {
        true => Some(OwnFront::of_dir(&out, problem, &file.spec)?),
        false => None,
    };
    let own = own_objectives(method, &file.spec, problem);
    if let Some((c1, held)) = front
        .as_ref()
        .filter(|_| own)
        .and_then(|(f, held)| Some((f.c1?, held)))
    {
        result.archive.best = Some(evaluated(problem, backend, &held[c1])?);
    }
    let per_event = per_event(problem, &result, backend)?;
    if result.answered {
        return answered(out, result, per_event);
    }
    let mut report = RunReport::of(problem, &result, per_event.as_deref());
    if let Some((f, _)) = front {
        report.objectives = file
            .spec
            .objectives
            .iter()
            .map(|c| c.name().into())
            .collect();
        report.front = Some(f);
        if own {
            // Its C1's criteria are the reported ones and its own objectives; no gamma.
            let shown = super::front::reported(method, &file.spec, problem);
            if let Some(b) = &result.archive.best {
                report.criteria = Some(Named::of(&b.criteria, &shown));
                report.relative_to_c0 = Some(Named::of(&problem.relative(&b.criteria), &shown));
            }
            report.gamma = None;
        }
    }
    // A study whose design factors vary the progression has no linear twin to compare with:
    // its design space is the progressive bushings'.
    let progression = if file.scenario.params.bushings.progression.is_some()
        && !progression::varies_progression(file)
    {
        (lines.twin_dir)(&progression::twin_dir(&out));
        let c = progression::compare(
            &out, file, problem, method, &result, backend, options, lines.twin,
        )?;
        report.progression = Some(c.report.clone());
        Some(c)
    } else {
        None
    };
    report.write(&out)?;
    Ok(Solved {
        out,
        result,
        report,
        per_event,
        progression,
    })
}

/// Candidate `c` as the rows hold it, with its criteria over every event of `problem`
/// (evaluated again: the rows hold each event's own) and its gamma.
fn evaluated(
    problem: &Problem,
    backend: &mut dyn Backend,
    c: &Candidate,
) -> Result<Candidate, OptimizeError> {
    let e = problem.evaluate(backend, &[c.design()])?;
    let criteria = e[0].criteria.ok_or_else(|| {
        OptimizeError::Rows(format!(
            "C1, design {} of generation {}, did not finish again",
            c.index, c.generation
        ))
    })?;
    Ok(Candidate {
        criteria,
        gamma: problem.gamma(&criteria),
        ..c.clone()
    })
}

/// A finished run asked again: its report as `_result.json` holds it.
fn answered(
    out: PathBuf,
    result: RunResult,
    per_event: Option<Vec<Criteria>>,
) -> Result<Solved, OptimizeError> {
    let report = RunReport::read(&out)?.ok_or_else(|| OptimizeError::ResultFile {
        path: out.join(super::RESULT),
        message: "missing".into(),
    })?;
    Ok(Solved {
        out,
        result,
        report,
        per_event,
        progression: None,
    })
}

/// With several events, C1's criteria on each event relative to C0's on it (C1 evaluated
/// again on every event from its stiffnesses); None with one event or no C1.
fn per_event(
    problem: &Problem,
    r: &RunResult,
    backend: &mut dyn Backend,
) -> Result<Option<Vec<Criteria>>, OptimizeError> {
    let Some(b) = r.archive.best.as_ref().filter(|_| problem.events.len() > 1) else {
        return Ok(None);
    };
    let e = problem.evaluate(backend, &[b.design()])?;
    Ok(problem.per_event_relative(&e[0].per_event))
}
