//! The optimization loop: an ask/tell method proposes points of the unit cube, the run layer
//! maps them to designs (MODEL.md section 2), evaluates each generation as one batch on the
//! backend, scores the criteria relative to the baseline C0 and tells the scores back.
//!
//! Several independent instances (NSGA-II islands, CMA-ES-IPOP runs with their own seeds)
//! share each batch, so that a GPU evaluates thousands of candidates at once. After every
//! generation the rows go to a Parquet part and the whole state (the instances' states, their
//! random streams, the archive of the best and the non-dominated designs) to a checkpoint,
//! written atomically, so `--resume` continues a killed run to exactly the result of an
//! uninterrupted one.

pub mod goal;
pub mod spec;

use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::row::{ResultRow, Source};
use super::store::{Cell, ColType, Layout, StoreError};
use crate::backend::{Backend, BackendError, Evaluation, NoProgress, Precision};
use crate::files::{Durability, replace_file};
use crate::model::objectives::{CriterionId, Objectives};
use crate::model::{Design, Model};
use crate::search::cmaes::{Cmaes, CmaesConfig};
use crate::search::hypervolume::hypervolume;
use crate::search::nsga2::{Nsga2, Nsga2Config, Score};
use crate::search::pareto::dominates;
pub use spec::{Method, Objective, OptimizeFile, OptimizeSpec};

/// The checkpoint's name in a results directory.
pub const CHECKPOINT: &str = "_checkpoint.json";

/// The columns an optimization puts before the result row's.
pub const KEY_COLUMNS: [(&str, ColType); 3] = [
    ("generation", ColType::U64),
    ("instance", ColType::U64),
    ("gamma", ColType::F64),
];

/// The layout of an optimization's part files.
pub fn layout() -> Layout {
    Layout::new(&KEY_COLUMNS)
}

/// The problem as the run layer sees it: the model, the objectives, the baseline's criteria.
#[derive(Clone, Debug)]
pub struct Problem {
    pub model: Model,
    pub objectives: Objectives,
    /// r1..r5 at C0, the normalization of every criterion.
    pub c0: [f64; 5],
    /// Longitudinal compliance at C0, m/N.
    pub c0_compliance: f64,
}

/// Why an optimization could not run.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: not a checkpoint of this version: {message}", path.display())]
    Checkpoint { path: PathBuf, message: String },
    #[error(
        "{}: holds a run of another problem, method or precision (fingerprint {held}, now {now}); use another --out",
        dir.display()
    )]
    Refused {
        dir: PathBuf,
        held: String,
        now: String,
    },
    #[error("{}: already holds a run; --resume continues it", dir.display())]
    Exists { dir: PathBuf },
    #[error(
        "the baseline C0 has no criteria on this backend (its event diverged): nothing to normalize by"
    )]
    Baseline,
    #[error("{0}")]
    Search(String),
    #[error(transparent)]
    Store(#[from] StoreError),
    #[error(transparent)]
    Backend(#[from] BackendError),
}

impl Problem {
    /// The problem of `model` and `objectives`, its baseline evaluated on `backend`.
    pub fn new(
        model: Model,
        objectives: Objectives,
        backend: &mut dyn Backend,
    ) -> Result<Self, OptimizeError> {
        let c0 = Design::baseline(&model.params.design);
        let e = backend.evaluate(&model, &[c0], &NoProgress)?;
        let r = e[0].criteria().ok_or(OptimizeError::Baseline)?;
        Ok(Self {
            c0: r,
            c0_compliance: e[0].kc.longitudinal_compliance,
            model,
            objectives,
        })
    }

    /// The design at unit-cube point `u` (log scale over the design box).
    pub fn design(&self, u: &[f64]) -> Design {
        let u: [f64; 5] = std::array::from_fn(|i| u[i]);
        Design::from_unit(&u, &self.model.params.design)
    }

    /// r_i / r_i(C0) for all five criteria.
    pub fn relative(&self, r: &[f64; 5]) -> [f64; 5] {
        std::array::from_fn(|i| r[i] / self.c0[i])
    }

    /// The goal-attainment factor of criteria `r`.
    pub fn gamma(&self, r: &[f64; 5]) -> f64 {
        self.objectives.attainment(r, &self.c0)
    }

    /// The chosen criteria relative to C0: the space of the archive's front and hypervolume.
    pub fn front_point(&self, r: &[f64; 5]) -> Vec<f64> {
        self.objectives
            .criteria
            .iter()
            .map(|c| r[c.index()] / self.c0[c.index()])
            .collect()
    }
}

/// One evaluated candidate as the loop keeps it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Its position in its generation's batch (the row's `index`).
    pub index: u64,
    #[serde(rename = "k_kN_per_mm")]
    pub k_kn_per_mm: [f64; 5],
    /// r1..r5.
    pub criteria: [f64; 5],
    pub gamma: f64,
    pub generation: u64,
    pub instance: u64,
}

/// The best design and the non-dominated designs of everything evaluated. The checkpoint
/// holds the front as references to its rows (generation, index); a resumed run reads the
/// rows back from the parts, which hold the same numbers bit for bit.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Archive {
    pub best: Option<Candidate>,
    /// Non-dominated over the chosen criteria relative to C0, without copies.
    #[serde(skip)]
    pub front: Vec<Candidate>,
    /// (generation, index) of each front member, in front order.
    front_rows: Vec<(u64, u64)>,
    /// The front's hypervolume, when it is known for the front as it is.
    pub hypervolume: Option<f64>,
}

impl Archive {
    fn add(&mut self, problem: &Problem, new: Vec<Candidate>) {
        for c in &new {
            if self.best.as_ref().is_none_or(|b| c.gamma < b.gamma) {
                self.best = Some(c.clone());
            }
        }
        // Incremental: a newcomer joins unless a member (or an earlier newcomer) dominates or
        // equals it, and the members it dominates leave; the old members are mutually
        // non-dominated already.
        let mut points: Vec<Vec<f64>> = self
            .front
            .iter()
            .map(|c| problem.front_point(&c.criteria))
            .collect();
        let mut changed = false;
        for c in new {
            let p = problem.front_point(&c.criteria);
            if points.iter().any(|q| q == &p || dominates(q, &p)) {
                continue;
            }
            let mut k = 0;
            while k < points.len() {
                if dominates(&p, &points[k]) {
                    points.swap_remove(k);
                    self.front.swap_remove(k);
                } else {
                    k += 1;
                }
            }
            points.push(p);
            self.front.push(c);
            changed = true;
        }
        if changed {
            self.hypervolume = None;
        }
    }

    /// Fills the front from `table`, the rows of the parts, after a restore.
    fn restore_front(&mut self, table: &super::store::Table) -> Result<(), String> {
        let need: std::collections::HashMap<(u64, u64), usize> = self
            .front_rows
            .iter()
            .enumerate()
            .map(|(n, r)| (*r, n))
            .collect();
        let col = |name: &str| table.f64s(name).ok_or(format!("no column {name}"));
        let generation = table.u64s("generation").ok_or("no column generation")?;
        let index = table.u64s("index").ok_or("no column index")?;
        let instance = table.u64s("instance").ok_or("no column instance")?;
        let gamma = col("gamma")?;
        let r = [
            col("criteria_r1_residual")?,
            col("criteria_r2_residual")?,
            col("criteria_r3_residual")?,
            col("r4")?,
            col("criteria_r5_residual")?,
        ];
        let k: Vec<&[Option<f64>]> = (1..=5)
            .map(|i| col(&format!("design_kN_per_mm_{i}")))
            .collect::<Result<_, _>>()?;
        let mut front: Vec<Option<Candidate>> = vec![None; self.front_rows.len()];
        for row in 0..table.rows() {
            let (Some(g), Some(i)) = (generation[row], index[row]) else {
                continue;
            };
            if let Some(&n) = need.get(&(g, i)) {
                let value = |c: &[Option<f64>]| c[row].unwrap_or(f64::NAN);
                front[n] = Some(Candidate {
                    index: i,
                    k_kn_per_mm: std::array::from_fn(|j| value(k[j])),
                    criteria: std::array::from_fn(|j| value(r[j])),
                    gamma: value(gamma),
                    generation: g,
                    instance: instance[row].unwrap_or(0),
                });
            }
        }
        self.front = front
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .ok_or("a front member's row is missing from the parts")?;
        Ok(())
    }

    /// Hypervolume of the front's normalized criteria against C0 = (1, .., 1), computed
    /// when the front changed.
    pub fn hypervolume(&mut self, problem: &Problem) -> f64 {
        if let Some(h) = self.hypervolume {
            return h;
        }
        let points: Vec<Vec<f64>> = self
            .front
            .iter()
            .map(|c| problem.front_point(&c.criteria))
            .collect();
        let reference = vec![1.0; problem.objectives.criteria.len()];
        let h = hypervolume(&points, &reference).unwrap_or(f64::NAN);
        self.hypervolume = Some(h);
        h
    }
}

/// The instances of one method.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Engine {
    Cmaes(Vec<Cmaes>),
    Nsga2(Vec<Nsga2>),
    Goal(goal::Goal),
}

/// A seed for instance `i` of a run seeded `seed` (SplitMix64 of both).
pub fn instance_seed(seed: u64, i: usize) -> u64 {
    let mut z = seed.wrapping_add((i as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15));
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Engine {
    fn new(method: Method, spec: &OptimizeSpec, instances: usize) -> Result<Self, OptimizeError> {
        let err = |e: &dyn std::fmt::Display| OptimizeError::Search(e.to_string());
        Ok(match method {
            Method::Cmaes => Engine::Cmaes(
                (0..instances)
                    .map(|i| {
                        Cmaes::new(CmaesConfig::default(), 5, instance_seed(spec.seed, i))
                            .map_err(|e| err(&e))
                    })
                    .collect::<Result<_, _>>()?,
            ),
            Method::Nsga2 => {
                let config = Nsga2Config {
                    population: spec.population,
                    ..Nsga2Config::default()
                };
                Engine::Nsga2(
                    (0..instances)
                        .map(|i| {
                            Nsga2::new(config.clone(), 5, instance_seed(spec.seed, i))
                                .map_err(|e| err(&e))
                        })
                        .collect::<Result<_, _>>()?,
                )
            }
            Method::Goal => Engine::Goal(goal::Goal::new(spec, instances)),
        })
    }

    /// Every instance's next points, with the instance of each.
    fn ask(&mut self) -> Vec<(usize, Vec<f64>)> {
        let tag = |i: usize, pts: Vec<Vec<f64>>| pts.into_iter().map(move |p| (i, p));
        match self {
            Engine::Cmaes(v) => v
                .iter_mut()
                .enumerate()
                .flat_map(|(i, o)| tag(i, o.ask()))
                .collect(),
            Engine::Nsga2(v) => v
                .iter_mut()
                .enumerate()
                .flat_map(|(i, o)| tag(i, o.ask()))
                .collect(),
            Engine::Goal(g) => g.ask(),
        }
    }

    /// Tells each instance its points' outcomes (in ask order).
    fn tell(
        &mut self,
        problem: &Problem,
        spec: &OptimizeSpec,
        asked: &[(usize, Vec<f64>)],
        evals: &[Evaluation],
    ) -> Result<(), OptimizeError> {
        let err = |e: &dyn std::fmt::Display| OptimizeError::Search(e.to_string());
        match self {
            Engine::Cmaes(v) => {
                for (i, o) in v.iter_mut().enumerate() {
                    let values: Vec<Option<f64>> = asked
                        .iter()
                        .zip(evals)
                        .filter(|((j, _), _)| *j == i)
                        .map(|(_, e)| e.criteria().map(|r| problem.gamma(&r)))
                        .collect();
                    o.tell(&values).map_err(|e| err(&e))?;
                }
            }
            Engine::Nsga2(v) => {
                for (i, o) in v.iter_mut().enumerate() {
                    let scores: Vec<Option<Score>> = asked
                        .iter()
                        .zip(evals)
                        .filter(|((j, _), _)| *j == i)
                        .map(|(_, e)| nsga2_score(problem, spec, e))
                        .collect();
                    o.tell(&scores).map_err(|e| err(&e))?;
                }
            }
            Engine::Goal(g) => g.tell(asked, evals)?,
        }
        Ok(())
    }

    fn finished(&self) -> bool {
        match self {
            Engine::Goal(g) => g.finished(),
            _ => false,
        }
    }
}

/// NSGA-II's score of one evaluation: the objectives relative to C0 and the K&C ranges'
/// total violation in degrees (when constrained); None for a diverged event.
fn nsga2_score(problem: &Problem, spec: &OptimizeSpec, e: &Evaluation) -> Option<Score> {
    let r = e.criteria()?;
    let objectives = spec
        .objectives
        .iter()
        .map(|o| match o.criterion() {
            Some(c) => r[c.index()] / problem.c0[c.index()],
            None => e.kc.longitudinal_compliance / problem.c0_compliance,
        })
        .collect();
    let violation = if spec.kc_in_range {
        [&e.kc.r1, &e.kc.r2, &e.kc.r3, &e.kc.r5]
            .iter()
            .map(|c| {
                let [lo, hi] = c.range;
                (lo - c.response).max(c.response - hi).max(0.0).to_degrees()
            })
            .sum()
    } else {
        0.0
    };
    Some(Score {
        objectives,
        violation,
    })
}

/// One generation, as the progress line and the convergence plot see it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GenerationRecord {
    pub generation: u64,
    pub evaluations: u64,
    pub batch: usize,
    pub best_gamma: f64,
    pub hypervolume: f64,
    /// Wall seconds since the start (summed over resumed sessions).
    pub seconds: f64,
    /// Seconds of this generation inside the backend.
    pub evaluate_seconds: f64,
    /// Seconds of this generation in the optimizers' own work: ask, tell, the archive's
    /// non-dominated update and the checkpoint.
    pub optimizer_seconds: f64,
    /// Seconds of this generation in reporting and storing results: the rows, their Parquet
    /// part and the hypervolume of the progress line.
    #[serde(default)]
    pub report_seconds: f64,
}

/// Everything a run needs to go on: written after every generation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    pub fingerprint: String,
    pub method: Method,
    pub instances: usize,
    pub budget: u64,
    pub generation: u64,
    pub evaluations: u64,
    pub engine: Engine,
    pub archive: Archive,
    pub history: Vec<GenerationRecord>,
}

/// How a run is done.
#[derive(Clone, Debug)]
pub struct RunOptions {
    pub out: PathBuf,
    pub resume: bool,
    /// Overrides `[optimize] budget`.
    pub budget: Option<u64>,
    /// Overrides `[optimize] instances`.
    pub instances: Option<usize>,
}

/// The instances side by side of `method` (CMA-ES runs, NSGA-II islands, SLSQP starts): the
/// file's `starts` (goal) or `instances`, else a few on the CPU and on a GPU enough to fill a
/// batch of a few thousand candidates.
pub fn default_instances(method: Method, spec: &OptimizeSpec, precision: Precision) -> usize {
    let gpu = precision == Precision::F32;
    match (method, spec.starts, spec.instances) {
        (Method::Goal, Some(starts), _) => starts,
        (_, _, n) if n > 0 => n,
        // A small generation is evaluated in tens of milliseconds on the CPU, against which
        // the optimizer's own work would not be small: a few runs side by side give each
        // batch some 32 to 100 events. On a GPU, enough for a batch of thousands.
        (Method::Cmaes, _, _) => {
            if gpu {
                256
            } else {
                4
            }
        }
        (Method::Nsga2, _, _) => {
            if gpu {
                32
            } else {
                1
            }
        }
        (Method::Goal, None, _) => {
            if gpu {
                64
            } else {
                8
            }
        }
    }
}

/// Evaluations per instance when a file sets no budget: the default run's budget grows with
/// the instances that fill a GPU's batch (CPU CMA-ES: 4 x 1500 = 6000; a GPU: 256 x 1500).
pub const BUDGET_PER_INSTANCE: u64 = 1500;

/// The budget of a run: the file's, else [`BUDGET_PER_INSTANCE`] per instance.
pub fn default_budget(spec: &OptimizeSpec, instances: usize) -> u64 {
    spec.budget
        .unwrap_or(BUDGET_PER_INSTANCE * instances as u64)
}

/// The fingerprint of a run: FNV-1a 64 over the scenario, the spec, the method, the
/// instances, the budget and the precision.
pub fn fingerprint(
    file: &OptimizeFile,
    method: Method,
    instances: usize,
    budget: u64,
    precision: Precision,
) -> String {
    let text = format!(
        "{}\n{}\n{}\n{instances}\n{budget}\n{}",
        crate::scenario::to_toml(&file.scenario),
        serde_json::to_string(&file.spec).expect("a spec serializes"),
        method.name(),
        precision.name()
    );
    super::fingerprint_of(&text)
}

/// What a finished run found.
#[derive(Clone, Debug, Serialize)]
pub struct RunResult {
    pub method: Method,
    pub evaluations: u64,
    pub generations: u64,
    pub instances: usize,
    pub archive: Archive,
    pub history: Vec<GenerationRecord>,
    pub resumed_at: Option<u64>,
}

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
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| OptimizeError::Io { path, source }
    };
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let spec = &file.spec;
    let instances = options
        .instances
        .unwrap_or_else(|| default_instances(method, spec, backend.precision()));
    let budget = options
        .budget
        .unwrap_or_else(|| default_budget(spec, instances));
    let print = fingerprint(file, method, instances, budget, backend.precision());
    let path = dir.join(CHECKPOINT);
    let mut state = if path.exists() {
        if !options.resume {
            return Err(OptimizeError::Exists { dir: dir.clone() });
        }
        let text = std::fs::read_to_string(&path).map_err(io(&path))?;
        let c: Checkpoint = serde_json::from_str(&text).map_err(|e| OptimizeError::Checkpoint {
            path: path.clone(),
            message: e.to_string(),
        })?;
        if c.fingerprint != print {
            return Err(OptimizeError::Refused {
                dir: dir.clone(),
                held: c.fingerprint,
                now: print,
            });
        }
        let mut c = c;
        // Parts past the checkpoint (written, then killed before the checkpoint) are
        // rewritten by this run; the front's rows are in the parts up to it.
        let table = layout().read_dir(dir)?;
        c.archive
            .restore_front(&table)
            .map_err(|message| OptimizeError::Checkpoint {
                path: path.clone(),
                message,
            })?;
        c
    } else {
        Checkpoint {
            fingerprint: print,
            method,
            instances,
            budget,
            generation: 0,
            evaluations: 0,
            engine: Engine::new(method, spec, instances)?,
            archive: Archive::default(),
            history: Vec::new(),
        }
    };
    if let Engine::Goal(g) = &mut state.engine {
        g.bind(problem);
    }
    let resumed_at = (state.generation > 0).then_some(state.generation);
    let seconds_before = state.history.last().map_or(0.0, |h| h.seconds);
    let source = Source::of(backend);
    let layout = layout();
    let space = &problem.model.params.design;
    let (mut eval_spent, mut hv_spent) = (0.0, 0.0);
    let mut last_hv = state.history.last().map_or(0.0, |h| h.hypervolume);
    while state.evaluations < budget && !state.engine.finished() {
        let t = Instant::now();
        let asked = state.engine.ask();
        if asked.is_empty() {
            break;
        }
        let designs: Vec<Design> = asked.iter().map(|(_, u)| problem.design(u)).collect();
        let ask_seconds = t.elapsed().as_secs_f64();
        let te = Instant::now();
        let evals = backend.evaluate(&problem.model, &designs, &NoProgress)?;
        let evaluate_seconds = te.elapsed().as_secs_f64();
        let to = Instant::now();
        state.engine.tell(problem, spec, &asked, &evals)?;
        let generation = state.generation + 1;
        let gammas: Vec<Option<f64>> = evals
            .iter()
            .map(|e| e.criteria().map(|r| problem.gamma(&r)))
            .collect();
        let mut candidates = Vec::new();
        for (n, ((instance, _), e)) in asked.iter().zip(&evals).enumerate() {
            if let (Some(r), Some(g)) = (e.criteria(), gammas[n]) {
                candidates.push(Candidate {
                    index: n as u64,
                    k_kn_per_mm: e.design.kn_per_mm(),
                    criteria: r,
                    gamma: g,
                    generation,
                    instance: *instance as u64,
                });
            }
        }
        state.archive.add(problem, candidates);
        state.evaluations += evals.len() as u64;
        state.generation = generation;
        let tell_seconds = to.elapsed().as_secs_f64();
        let tr = Instant::now();
        let rows: Vec<_> = asked
            .iter()
            .zip(&evals)
            .enumerate()
            .map(|(n, ((instance, _), e))| {
                let keys = vec![
                    Cell::U64(Some(generation)),
                    Cell::U64(Some(*instance as u64)),
                    Cell::F64(gammas[n]),
                ];
                (keys, ResultRow::new(n as u64, e, space, &source))
            })
            .collect();
        // The hypervolume is reporting, and in 5-D its cost grows with the front: it is
        // recomputed only while its total stays under 0.5 % of the evaluation time (and at the
        // end); between, the line shows the last value computed.
        let finishing = state.evaluations >= budget;
        eval_spent += evaluate_seconds;
        let hv = if state.archive.hypervolume.is_none()
            && (finishing || hv_spent <= 0.005 * eval_spent)
        {
            let th = Instant::now();
            let h = state.archive.hypervolume(problem);
            hv_spent += th.elapsed().as_secs_f64();
            last_hv = h;
            h
        } else {
            state.archive.hypervolume.unwrap_or(last_hv)
        };
        let part = dir.join(format!("part-{generation:06}.parquet"));
        let table = layout.table(&rows).map_err(|message| StoreError::Format {
            path: part.clone(),
            message,
        })?;
        // Every generation is renamed into place (safe against a killed process); the flush to
        // disk, which costs more than a small generation's evaluation, is left to the kernel
        // except for the last one.
        let durability = if state.evaluations >= budget {
            Durability::Synced
        } else {
            Durability::Renamed
        };
        layout.write_part_with(
            &part,
            &table,
            &[("silentblock.method".into(), method.name().into())],
            durability,
        )?;
        let record = GenerationRecord {
            generation,
            evaluations: state.evaluations,
            batch: evals.len(),
            best_gamma: state.archive.best.as_ref().map_or(f64::NAN, |b| b.gamma),
            hypervolume: hv,
            seconds: seconds_before + t0.elapsed().as_secs_f64(),
            evaluate_seconds,
            // Filled in below, once the checkpoint is written.
            optimizer_seconds: 0.0,
            report_seconds: tr.elapsed().as_secs_f64(),
        };
        let tc = Instant::now();
        state.history.push(record);
        state.archive.front_rows = state
            .archive
            .front
            .iter()
            .map(|c| (c.generation, c.index))
            .collect();
        let text = serde_json::to_string(&state).expect("a checkpoint serializes");
        replace_file(&path, text.as_bytes(), durability).map_err(io(&path))?;
        let last = state.history.last_mut().expect("pushed");
        last.optimizer_seconds = ask_seconds + tell_seconds + tc.elapsed().as_secs_f64();
        line(last);
    }
    Ok(RunResult {
        method,
        evaluations: state.evaluations,
        generations: state.generation,
        instances,
        archive: state.archive,
        history: state.history,
        resumed_at,
    })
}

/// The criteria by name, for reports.
pub fn named(r: &[f64; 5]) -> serde_json::Map<String, serde_json::Value> {
    CriterionId::ALL
        .iter()
        .map(|c| (c.name().to_string(), serde_json::json!(r[c.index()])))
        .collect()
}
