//! The paper's method, for comparison: gradient-based goal attainment. Each start solves
//!
//!   min over (u, t) of t  subject to  r_i(u) / r_i(C0) - w_i t <= g_i  (the chosen i),
//!
//! with u in [0,1]^5 (log stiffness, MODEL.md section 2), by SLSQP (the `slsqp` crate, a
//! translation of NLopt's). Gradients are forward differences of step h in u (backward at
//! the upper bound): the point and its five neighbours are one batch.
//!
//! SLSQP owns its loop and calls back, so each start runs on its own thread and asks the main
//! loop for the points it needs; the main loop gathers one request of every start into one
//! batch (starts side by side, like islands), and starts a new random start when one ends,
//! until the budget is spent. The first start is C0. Resumption replays: the checkpoint holds
//! every point evaluated with its criteria, and restarted threads are answered from it, bit
//! for bit, until they need a point not in it, which is where the killed run stopped.

use std::collections::HashMap;
use std::sync::mpsc::{Receiver, Sender, channel};

use serde::{Deserialize, Serialize};

use super::{OptimizeError, Problem, instance_seed};
use crate::backend::Evaluation;
use crate::search::stream::Stream;

#[cfg(test)]
mod tests;

/// A criteria vector as SLSQP sees it: None for a failed evaluation.
type Outcome = Option<[f64; 5]>;

/// The bits of a point, as a cache key (the exact point, not a rounding of it).
fn key(u: &[f64]) -> Vec<u64> {
    u.iter().map(|x| x.to_bits()).collect()
}

/// What a start's thread says.
enum FromStart {
    /// These points, please (none of them cached).
    Need(Vec<Vec<f64>>),
    /// SLSQP returned.
    Done,
}

/// A running start: its thread's channels.
struct Live {
    id: usize,
    from: Receiver<FromStart>,
    to: Sender<Vec<Outcome>>,
    /// The request being evaluated.
    pending: Option<Vec<Vec<f64>>>,
}

/// The goal-attainment engine; only `cache`, `started` and the settings are its state, the
/// threads are rebuilt from them.
#[derive(Serialize, Deserialize)]
pub struct Goal {
    seed: u64,
    parallel: usize,
    fd_step: f64,
    /// Starts launched so far (start k's point is C0 for k = 0, else drawn from its seed).
    started: usize,
    /// Starts that returned, by id.
    done: Vec<usize>,
    /// Every point evaluated, with its outcome, in evaluation order.
    evaluated: Vec<(Vec<f64>, Outcome)>,
    #[serde(skip)]
    live: Vec<Live>,
    #[serde(skip)]
    problem: Option<SolveSettings>,
}

impl Clone for Goal {
    fn clone(&self) -> Self {
        Self {
            seed: self.seed,
            parallel: self.parallel,
            fd_step: self.fd_step,
            started: self.started,
            done: self.done.clone(),
            evaluated: self.evaluated.clone(),
            live: Vec::new(),
            problem: self.problem.clone(),
        }
    }
}

impl std::fmt::Debug for Goal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Goal")
            .field("started", &self.started)
            .field("done", &self.done)
            .field("evaluated", &self.evaluated.len())
            .finish()
    }
}

/// What a start's thread needs of the problem.
#[derive(Clone, Debug)]
struct SolveSettings {
    /// (index, goal, weight) of each chosen criterion.
    criteria: Vec<(usize, f64, f64)>,
    c0: [f64; 5],
    c0_u: [f64; 5],
}

impl SolveSettings {
    fn gamma(&self, r: &[f64; 5]) -> f64 {
        self.criteria
            .iter()
            .map(|&(i, g, w)| (r[i] / self.c0[i] - g) / w)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// The most SLSQP iterations one start may take; the budget usually ends a run first.
const MAX_EVALS_PER_START: usize = 200;

impl Goal {
    /// An engine running `parallel` starts side by side.
    pub fn new(spec: &super::OptimizeSpec, parallel: usize) -> Self {
        Self {
            seed: spec.seed,
            parallel: parallel.max(1),
            fd_step: spec.fd_step,
            started: 0,
            done: Vec::new(),
            evaluated: Vec::new(),
            live: Vec::new(),
            problem: None,
        }
    }

    /// Whether every start returned and no new one may begin (never: starts go on until the
    /// budget ends the run).
    pub fn finished(&self) -> bool {
        false
    }

    fn settings(problem: &Problem) -> SolveSettings {
        let o = &problem.objectives;
        SolveSettings {
            criteria: o
                .criteria
                .iter()
                .map(|c| (c.index(), o.goals[c.index()], o.weights[c.index()]))
                .collect(),
            c0: problem.c0,
            c0_u: crate::model::Design::baseline(&problem.model.params.design)
                .to_unit(&problem.model.params.design),
        }
    }

    fn start_point(&self, id: usize, s: &SolveSettings) -> Vec<f64> {
        if id == 0 {
            return s.c0_u.iter().map(|u| u.clamp(0.0, 1.0)).collect();
        }
        let mut rng = Stream::new(instance_seed(self.seed, id));
        (0..5).map(|_| rng.uniform()).collect()
    }

    fn launch(&mut self, id: usize, settings: &SolveSettings) {
        let (to_main, from) = channel();
        let (to, from_main) = channel();
        let cache: HashMap<Vec<u64>, Outcome> =
            self.evaluated.iter().map(|(u, o)| (key(u), *o)).collect();
        let x0 = self.start_point(id, settings);
        let s = settings.clone();
        let h = self.fd_step;
        std::thread::spawn(move || solve(x0, s, h, cache, to_main, from_main));
        self.live.push(Live {
            id,
            from,
            to,
            pending: None,
        });
    }

    /// Brings the threads back after a restore, and keeps `parallel` starts running.
    fn ensure_running(&mut self) {
        let Some(settings) = self.problem.clone() else {
            return;
        };
        if self.live.is_empty() {
            // After a restore: every start that had begun and not returned runs again
            // (replaying from the cache).
            for id in 0..self.started {
                if !self.done.contains(&id) {
                    self.launch(id, &settings);
                }
            }
        }
        while self.live.len() < self.parallel {
            let id = self.started;
            self.started += 1;
            self.launch(id, &settings);
        }
    }

    /// The points every running start needs next, with its start id as the instance.
    pub fn ask(&mut self) -> Vec<(usize, Vec<f64>)> {
        let mut out = Vec::new();
        loop {
            self.ensure_running();
            let mut ended = Vec::new();
            for (n, live) in self.live.iter_mut().enumerate() {
                if live.pending.is_some() {
                    continue;
                }
                match live.from.recv() {
                    Ok(FromStart::Need(points)) => live.pending = Some(points),
                    Ok(FromStart::Done) | Err(_) => ended.push(n),
                }
            }
            for &n in ended.iter().rev() {
                let l = self.live.remove(n);
                self.done.push(l.id);
            }
            if ended.is_empty() || self.problem.is_none() {
                break;
            }
            // New starts replace the ended ones before the batch goes out.
        }
        for live in &self.live {
            if let Some(p) = &live.pending {
                out.extend(p.iter().map(|u| (live.id, u.clone())));
            }
        }
        out
    }

    /// Answers every start's request with the evaluations' criteria.
    pub fn tell(
        &mut self,
        asked: &[(usize, Vec<f64>)],
        evals: &[Evaluation],
    ) -> Result<(), OptimizeError> {
        let outcomes: Vec<Outcome> = evals.iter().map(Evaluation::criteria).collect();
        self.tell_outcomes(asked, &outcomes)
    }

    /// Answers every start's request: `outcomes[k]` is the criteria r1..r5 of `asked[k]`.
    pub fn tell_outcomes(
        &mut self,
        asked: &[(usize, Vec<f64>)],
        outcomes: &[Outcome],
    ) -> Result<(), OptimizeError> {
        let mut at = 0;
        for live in &mut self.live {
            let Some(points) = live.pending.take() else {
                continue;
            };
            let answers: Vec<Outcome> = (0..points.len())
                .map(|k| {
                    debug_assert_eq!(asked[at + k].1, points[k]);
                    outcomes[at + k]
                })
                .collect();
            for (u, o) in points.iter().zip(&answers) {
                self.evaluated.push((u.clone(), *o));
            }
            at += points.len();
            // A thread that ended meanwhile is found by the next ask.
            let _ = live.to.send(answers);
        }
        if at != outcomes.len() {
            return Err(OptimizeError::Search(format!(
                "goal attainment: {} outcomes for {at} points asked",
                outcomes.len()
            )));
        }
        Ok(())
    }

    /// Gives the engine the problem (needed before the first ask, and after a restore).
    pub fn bind(&mut self, problem: &Problem) {
        if self.problem.is_none() {
            self.problem = Some(Self::settings(problem));
        }
    }

    /// The best point told so far and its gamma, under the bound problem.
    pub fn best(&self) -> Option<(Vec<f64>, f64)> {
        let s = self.problem.as_ref()?;
        self.evaluated
            .iter()
            .filter_map(|(u, o)| o.map(|r| (u, s.gamma(&r))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(u, g)| (u.clone(), g))
    }
}

/// Evaluations as one start's thread sees them: the cache first, else a request to the main
/// loop.
struct Oracle {
    cache: HashMap<Vec<u64>, Outcome>,
    to_main: Sender<FromStart>,
    from_main: Receiver<Vec<Outcome>>,
    /// The main loop went away (budget spent): answer everything as failed so SLSQP ends.
    closed: bool,
}

impl Oracle {
    fn get(&mut self, points: &[Vec<f64>]) -> Vec<Outcome> {
        let missing: Vec<Vec<f64>> = points
            .iter()
            .filter(|u| !self.cache.contains_key(&key(u)))
            .cloned()
            .collect();
        let mut unique: Vec<Vec<f64>> = Vec::new();
        for u in missing {
            if !unique.contains(&u) {
                unique.push(u);
            }
        }
        if !unique.is_empty() && !self.closed {
            let got = self
                .to_main
                .send(FromStart::Need(unique.clone()))
                .ok()
                .and_then(|()| self.from_main.recv().ok());
            match got {
                Some(answers) => {
                    for (u, a) in unique.iter().zip(answers) {
                        self.cache.insert(key(u), a);
                    }
                }
                None => self.closed = true,
            }
        }
        points
            .iter()
            .map(|u| self.cache.get(&key(u)).copied().flatten())
            .collect()
    }
}

/// A failed evaluation's normalized criterion: far outside any goal, so SLSQP steps back.
const FAILED: f64 = 1e3;

/// One start: SLSQP from `x0`, its evaluations through the main loop.
fn solve(
    x0: Vec<f64>,
    s: SolveSettings,
    h: f64,
    cache: HashMap<Vec<u64>, Outcome>,
    to_main: Sender<FromStart>,
    from_main: Receiver<Vec<Outcome>>,
) {
    let oracle = std::cell::RefCell::new(Oracle {
        cache,
        to_main: to_main.clone(),
        from_main,
        closed: false,
    });
    // The normalized chosen criteria at u, and their forward-difference Jacobian if asked.
    let criteria = |u: &[f64], jacobian: bool| -> (Vec<f64>, Vec<[f64; 5]>) {
        let mut points = vec![u.to_vec()];
        let mut steps = [0.0; 5];
        if jacobian {
            for j in 0..5 {
                let mut p = u.to_vec();
                steps[j] = if u[j] + h <= 1.0 { h } else { -h };
                p[j] += steps[j];
                points.push(p);
            }
        }
        let got = oracle.borrow_mut().get(&points);
        let norm = |o: &Outcome| -> Vec<f64> {
            s.criteria
                .iter()
                .map(|&(i, _, _)| o.map_or(FAILED, |r| r[i] / s.c0[i]))
                .collect()
        };
        let f = norm(&got[0]);
        let mut jac = vec![[0.0; 5]; s.criteria.len()];
        if jacobian {
            for j in 0..5 {
                let fj = norm(&got[1 + j]);
                for (m, row) in jac.iter_mut().enumerate() {
                    row[j] = (fj[m] - f[m]) / steps[j];
                }
            }
        }
        (f, jac)
    };
    // t starts at gamma(x0), so the start is feasible.
    let (f0, _) = criteria(&x0, false);
    let t0 = s
        .criteria
        .iter()
        .zip(&f0)
        .map(|(&(_, g, w), fi)| (fi - g) / w)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut x = x0.clone();
    x.push(t0);
    let objective = |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
        if let Some(g) = grad {
            g.fill(0.0);
            g[5] = 1.0;
        }
        x[5]
    };
    type Constraint<'a> = dyn Fn(&[f64], Option<&mut [f64]>, &mut ()) -> f64 + 'a;
    let constraints: Vec<Box<Constraint>> = s
        .criteria
        .iter()
        .enumerate()
        .map(|(m, &(_, g, w))| {
            let criteria = &criteria;
            Box::new(
                move |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
                    let u = &x[..5];
                    let (f, jac) = criteria(u, grad.is_some());
                    if let Some(gr) = grad {
                        gr[..5].copy_from_slice(&jac[m]);
                        gr[5] = -w;
                    }
                    f[m] - w * x[5] - g
                },
            ) as Box<dyn Fn(&[f64], Option<&mut [f64]>, &mut ()) -> f64 + '_>
        })
        .collect();
    let cons: Vec<&Constraint> = constraints.iter().map(|c| c.as_ref()).collect();
    let mut bounds = vec![(0.0, 1.0); 5];
    bounds.push((-1e6, 1e6));
    let tol = slsqp::StopTols {
        ftol_rel: 1e-6,
        xtol_abs: vec![1e-5; 6],
        ..slsqp::StopTols::default()
    };
    let _ = slsqp::minimize(
        objective,
        &x,
        &bounds,
        &cons,
        (),
        MAX_EVALS_PER_START,
        Some(tol),
    );
    let _ = to_main.send(FromStart::Done);
}
