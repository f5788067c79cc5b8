//! The loop of a run: open (or resume) the results directory, then one generation at a time
//! ask, evaluate, tell, archive, store the rows as a part, checkpoint, until the budget is
//! spent.

use std::path::Path;
use std::time::Instant;

use super::checkpoint::{self, Checkpoint, GenerationRecord};
use super::problem::Evaluated;
use super::{
    Archive, Candidate, Engine, MAX_BUDGET, MAX_INSTANCES, Method, OptimizeError, OptimizeFile,
    OptimizeSpec, Problem, RunOptions, RunResult, default_budget, fingerprint, layout,
};
use crate::backend::Backend;
use crate::files::Durability;
use crate::model::Design;
use crate::run::lock::{Access, DirLock};
use crate::run::parts;
use crate::run::row::{Named, ResultRow, Source};
use crate::run::store::{Cell, Layout, StoreError};
use crate::search::Score;

/// A test hook: with this environment variable set to N, the loop calls
/// `std::process::abort()` right after generation N's part is written and before its
/// checkpoint, so that a test kills a run at a known point (the hard case of a part past the
/// checkpoint) without racing it. Not for use outside tests.
pub const ABORT_AT_GENERATION: &str = "SILENTBLOCK_TEST_ABORT_AT_GENERATION";

/// Runs `method` on `problem` into `options.out`; `line` receives every generation's record.
pub fn run(
    file: &OptimizeFile,
    problem: &Problem,
    method: Method,
    backend: &mut dyn Backend,
    options: &RunOptions,
    line: &mut dyn FnMut(&GenerationRecord),
) -> Result<RunResult, OptimizeError> {
    let t0 = Instant::now();
    let dir = &options.out;
    let spec = &file.spec;
    let instances = options
        .instances
        .unwrap_or_else(|| method.default_instances(spec, backend.precision()));
    let budget = options
        .budget
        .unwrap_or_else(|| default_budget(spec, instances));
    let dims = file.scenario.params.design.dimension();
    let engine = Engine::new(method, spec, instances, dims)?;
    check_settings(file, options, method, &engine, instances, budget)?;
    if dir.exists() && !dir.is_dir() {
        return Err(OptimizeError::NotADirectory { path: dir.clone() });
    }
    std::fs::create_dir_all(dir).map_err(|source| OptimizeError::Io {
        path: dir.clone(),
        source,
    })?;
    let lock = DirLock::acquire(dir, Access::Alone)?;
    let print = fingerprint(file, method, instances, budget, backend.precision());
    let settings = checkpoint::Settings {
        fingerprint: print.clone(),
        method,
        instances,
        budget,
    };
    // The same study asked again of a finished run answers from it (nothing is computed).
    let answered = !options.resume && finished_already(dir, &settings)?;
    let mut state = match open(dir, options.resume || answered, &settings, problem)? {
        Some(held) => held,
        None => Checkpoint {
            fingerprint: print,
            method,
            instances,
            budget,
            generation: 0,
            evaluations: 0,
            engine,
            archive: Archive::default(),
            history: Vec::new(),
        },
    };
    if state.generation > 0 && problem.events.len() > 1 && !answered {
        refresh_front(&mut state.archive, problem, backend)?;
    }
    state.engine.bind(problem);
    let resumed_at = (state.generation > 0).then_some(state.generation);
    let mut looping = Loop {
        dir,
        problem,
        spec,
        method,
        budget,
        source: Source::of(backend),
        layout: layout()
            .with_bushings(problem.events[0].model.progressive())
            .with_brake(problem.events[0].model.computes_brake_band())
            .with_factors(&problem.factor_names()),
        t0,
        seconds_before: state.history.last().map_or(0.0, |h| h.seconds),
        hypervolume: Throttle {
            last: state.history.last().map_or(0.0, |h| h.hypervolume),
            ..Throttle::default()
        },
        abort_at: std::env::var(ABORT_AT_GENERATION)
            .ok()
            .and_then(|v| v.parse().ok()),
    };
    while !answered && state.evaluations < budget && !state.engine.finished() {
        if !looping.generation(&mut state, backend)? {
            break;
        }
        line(state.history.last().expect("a generation was recorded"));
    }
    Ok(RunResult {
        method,
        evaluations: state.evaluations,
        generations: state.generation,
        instances,
        archive: state.archive,
        history: state.history,
        resumed_at,
        basins: state.engine.basins(),
        answered,
        lock: Some(lock),
    })
}

/// Refuses what no run can do: instances or a budget out of range, a budget below one
/// generation, what the method refuses (NSGA-II with fewer than two objectives). Checked before anything is written.
fn check_settings(
    file: &OptimizeFile,
    options: &RunOptions,
    method: Method,
    engine: &Engine,
    instances: usize,
    budget: u64,
) -> Result<(), OptimizeError> {
    let (field, origin) = if options.budget.is_some() {
        ("--budget".to_string(), "the command line".to_string())
    } else {
        ("[optimize] budget".to_string(), file.origin.clone())
    };
    let setting =
        |origin: String, field: String, value: String, rule: String| OptimizeError::Setting {
            origin,
            field,
            value,
            rule,
        };
    if instances == 0 || instances as u64 > MAX_INSTANCES {
        return Err(setting(
            file.origin.clone(),
            "[optimize] instances".into(),
            instances.to_string(),
            format!("must be in 1..={MAX_INSTANCES}"),
        ));
    }
    if !(1..=MAX_BUDGET).contains(&budget) {
        return Err(setting(
            origin,
            field,
            budget.to_string(),
            format!("must be in 1..={MAX_BUDGET}"),
        ));
    }
    let first = engine.first_batch(instances, file.scenario.params.design.dimension()) as u64;
    if budget < first {
        return Err(setting(
            origin,
            field,
            budget.to_string(),
            format!(
                "is below one generation of {} ({first} evaluations: {instances} instance(s) side by side); the least budget is {first}",
                method.name()
            ),
        ));
    }
    method.check(file)
}

/// Whether `dir` holds the finished run of these `settings` (its checkpoint at the end and
/// its `_result.json` written); false where it holds none. A run of other settings is
/// refused, and so is an unfinished one (`--resume` continues it).
fn finished_already(dir: &Path, settings: &checkpoint::Settings) -> Result<bool, OptimizeError> {
    if !checkpoint::exists(dir) {
        return Ok(false);
    }
    let c = checkpoint::load(dir)?;
    if let Some(why) = settings.difference(&c) {
        return Err(OptimizeError::Another {
            dir: dir.to_path_buf(),
            why,
        });
    }
    let done = c.evaluations >= c.budget || c.engine.finished();
    if done && dir.join(super::RESULT).is_file() {
        Ok(true)
    } else {
        Err(OptimizeError::Exists {
            dir: dir.to_path_buf(),
        })
    }
}

/// The state held in `dir`, to continue (with `resume`, for the same `settings`);
/// None when it holds none. A directory with parts and no checkpoint is refused, and so is a
/// checkpoint its parts do not match; parts past the checkpoint (written, then killed before
/// it) are removed, to be written again.
fn open(
    dir: &Path,
    resume: bool,
    settings: &checkpoint::Settings,
    problem: &Problem,
) -> Result<Option<Checkpoint>, OptimizeError> {
    if !checkpoint::exists(dir) {
        let parts = parts::candidates(dir)?;
        if !parts.is_empty() {
            return Err(OptimizeError::Orphans {
                dir: dir.to_path_buf(),
                parts: parts.len(),
            });
        }
        return Ok(None);
    }
    if !resume {
        return Err(OptimizeError::Exists {
            dir: dir.to_path_buf(),
        });
    }
    let mut c = checkpoint::load(dir)?;
    settings.same_run(dir, &c)?;
    for stale in checkpoint::checked_parts(dir, &c, Some(problem.events.len()))? {
        std::fs::remove_file(&stale).map_err(|source| OptimizeError::Io {
            path: stale.clone(),
            source,
        })?;
    }
    // The front's rows are in the parts up to the checkpoint.
    let table = layout().read_dir(dir)?;
    c.archive
        .restore_front(&table, problem.model())
        .map_err(|message| OptimizeError::Checkpoint {
            path: checkpoint::path(dir),
            message,
        })?;
    Ok(Some(c))
}

/// The hypervolume is reporting, and in 5-D its cost grows with the front: it is recomputed
/// only while its total stays under 0.5 % of the evaluation time (and at the end); between,
/// the line shows the last value computed.
#[derive(Default)]
struct Throttle {
    /// Seconds in the backend this session.
    evaluate_spent: f64,
    /// Seconds computing hypervolumes this session.
    spent: f64,
    /// The last value computed.
    last: f64,
}

impl Throttle {
    /// The hypervolume to show after a generation of `evaluate_seconds`.
    fn value(
        &mut self,
        archive: &mut Archive,
        problem: &Problem,
        evaluate_seconds: f64,
        finishing: bool,
    ) -> f64 {
        self.evaluate_spent += evaluate_seconds;
        if archive.hypervolume.is_none() && (finishing || self.spent <= 0.005 * self.evaluate_spent)
        {
            let th = Instant::now();
            let h = archive.hypervolume(problem);
            self.spent += th.elapsed().as_secs_f64();
            self.last = h;
            h
        } else {
            archive.hypervolume.unwrap_or(self.last)
        }
    }
}

/// What stays the same from one generation to the next of a session.
struct Loop<'a> {
    dir: &'a Path,
    problem: &'a Problem,
    spec: &'a OptimizeSpec,
    method: Method,
    budget: u64,
    source: Source,
    layout: Layout,
    t0: Instant,
    /// Wall seconds of the sessions before this one.
    seconds_before: f64,
    hypervolume: Throttle,
    /// The test hook [`ABORT_AT_GENERATION`].
    abort_at: Option<u64>,
}

impl Loop<'_> {
    /// One generation: ask, evaluate, tell, archive, the rows as a part, the checkpoint.
    /// False when the method asked nothing.
    fn generation(
        &mut self,
        state: &mut Checkpoint,
        backend: &mut dyn Backend,
    ) -> Result<bool, OptimizeError> {
        let problem = self.problem;
        let t = Instant::now();
        let mut asked = state.engine.optimizer().ask();
        if asked.is_empty() {
            return Ok(false);
        }
        // The budget is a cap: the last generation is cut to fit, and the method, which would
        // want its whole generation told, is told nothing (the run ends with it).
        let remaining = (self.budget - state.evaluations) as usize;
        let cut = asked.len() > remaining;
        asked.truncate(remaining);
        let designs: Vec<Design> = asked.iter().map(|(_, u)| problem.design(u)).collect();
        let ask_seconds = t.elapsed().as_secs_f64();
        let te = Instant::now();
        let evaluated = problem.evaluate(backend, &designs)?;
        let evaluate_seconds = te.elapsed().as_secs_f64();
        let to = Instant::now();
        let scores: Vec<Option<Score>> = evaluated
            .iter()
            .map(|e| self.method.score(problem, self.spec, e))
            .collect();
        if !cut {
            state.engine.optimizer().tell(&asked, &scores)?;
        }
        let generation = state.generation + 1;
        let gammas: Vec<Option<f64>> = evaluated
            .iter()
            .map(|e| e.criteria.map(|r| problem.gamma(&r)))
            .collect();
        state.archive.add(
            problem,
            candidates(problem, generation, &asked, &evaluated, &gammas),
        );
        state.evaluations += designs.len() as u64;
        state.generation = generation;
        let tell_seconds = to.elapsed().as_secs_f64();
        let tr = Instant::now();
        // The last generation: the budget spent, or the method finished (a basins run
        // whose polishes all returned); its hypervolume is computed, never the throttle's
        // last, so the result is the same however long the generations took.
        let finishing = state.evaluations >= self.budget || state.engine.finished();
        let hv = self
            .hypervolume
            .value(&mut state.archive, problem, evaluate_seconds, finishing);
        // Every generation is renamed into place (safe against a killed process); the flush to
        // disk, which costs more than a small generation's evaluation, is left to the kernel
        // except for the last one.
        let durability = if finishing {
            Durability::Synced
        } else {
            Durability::Renamed
        };
        self.write_part(
            generation,
            &state.fingerprint,
            &asked,
            &evaluated,
            &gammas,
            durability,
        )?;
        let record = GenerationRecord {
            generation,
            evaluations: state.evaluations,
            batch: designs.len(),
            best_gamma: state.archive.best.as_ref().map_or(f64::NAN, |b| b.gamma),
            hypervolume: hv,
            seconds: self.seconds_before + self.t0.elapsed().as_secs_f64(),
            evaluate_seconds,
            // Filled in below, once the checkpoint is written.
            optimizer_seconds: 0.0,
            report_seconds: tr.elapsed().as_secs_f64(),
        };
        if self.abort_at == Some(generation) {
            std::process::abort();
        }
        let tc = Instant::now();
        state.history.push(record);
        checkpoint::save(self.dir, state, durability)?;
        let last = state.history.last_mut().expect("pushed");
        last.optimizer_seconds = ask_seconds + tell_seconds + tc.elapsed().as_secs_f64();
        Ok(true)
    }

    /// The rows of a generation as its Parquet part: design by design, each on every event
    /// (its own criteria there; `gamma` the design's, of its effective criteria).
    fn write_part(
        &self,
        generation: u64,
        run: &str,
        asked: &[(usize, Vec<f64>)],
        evaluated: &[Evaluated],
        gammas: &[Option<f64>],
        durability: Durability,
    ) -> Result<(), OptimizeError> {
        let space = &self.problem.model().params.design;
        let mut rows = Vec::with_capacity(evaluated.len() * self.problem.events.len());
        for (n, ((instance, _), e)) in asked.iter().zip(evaluated).enumerate() {
            for (i, (eval, ev)) in e.per_event.iter().zip(&self.problem.events).enumerate() {
                let keys = vec![
                    Cell::U64(Some(generation)),
                    Cell::U64(Some(*instance as u64)),
                    Cell::F64(gammas[n]),
                    Cell::U64(Some(i as u64)),
                    Cell::Str(Some(ev.name.clone())),
                ];
                rows.push((keys, ResultRow::new(n as u64, eval, space, &self.source)));
            }
        }
        let part = self.dir.join(format!("part-{generation:06}.parquet"));
        let table = self
            .layout
            .table(&rows)
            .map_err(|message| StoreError::Format {
                path: part.clone(),
                message,
            })?;
        self.layout.write_part_with(
            &part,
            &table,
            &[
                ("silentblock.method".into(), self.method.name().into()),
                (checkpoint::RUN_KEY.into(), run.into()),
            ],
            durability,
        )?;
        Ok(())
    }
}

/// The candidates of a generation that have criteria, as the archive keeps them (their
/// effective criteria, [`Problem::criteria`]).
fn candidates(
    problem: &Problem,
    generation: u64,
    asked: &[(usize, Vec<f64>)],
    evaluated: &[Evaluated],
    gammas: &[Option<f64>],
) -> Vec<Candidate> {
    asked
        .iter()
        .zip(evaluated)
        .enumerate()
        .filter_map(|(n, ((instance, _), e))| {
            let (r, g) = (e.criteria?, gammas[n]?);
            Some(Candidate {
                index: n as u64,
                k_kn_per_mm: e.per_event[0].design.kn_per_mm(),
                factors: Named::factors_of(&e.per_event[0].design, &problem.model().params.design),
                criteria: r,
                gamma: g,
                generation,
                instance: *instance as u64,
            })
        })
        .collect()
}

/// After a restore over several events: the parts hold each event's own criteria, so the
/// front's effective criteria are evaluated again from its designs (the best candidate is in
/// the checkpoint whole).
fn refresh_front(
    archive: &mut Archive,
    problem: &Problem,
    backend: &mut dyn Backend,
) -> Result<(), OptimizeError> {
    let designs: Vec<Design> = archive.front.iter().map(Candidate::design).collect();
    let evaluated = problem.evaluate(backend, &designs)?;
    for (c, e) in archive.front.iter_mut().zip(evaluated) {
        if let Some(r) = e.criteria {
            c.criteria = r;
        }
    }
    Ok(())
}
