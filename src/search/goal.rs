//! Gradient-based goal attainment (the paper's method, for comparison). Each start solves
//!
//!   min over (u, t) of t  subject to  f_m(u) - w_m t <= g_m  (every objective m),
//!
//! with u in [0,1]^d, by SLSQP (the `slsqp` crate, a translation of NLopt's). The objectives
//! f_m are a score's, the goals g_m and weights w_m plain numbers: the run layer makes them
//! (the chosen criteria relative to C0, MODEL.md section 2). Gradients are forward
//! differences of step h in u (backward at the upper bound): the point and its d neighbours
//! are one batch.
//!
//! SLSQP owns its loop and calls back, so each start runs on its own thread and asks the main
//! loop for the points it needs; the main loop gathers one request of every start into one
//! batch (starts side by side, like islands), and starts a new random start when one ends,
//! until the caller's budget is spent. The first start is the caller's (C0 in a run), the
//! others uniform. Resumption replays: the state holds every point evaluated with its score,
//! and restarted threads are answered from it, bit for bit, until they need a point not in
//! it, which is where the killed run stopped.

use std::collections::HashMap;
use std::sync::mpsc::{Receiver, Sender, channel};

use serde::{Deserialize, Serialize};

use super::ask_tell::{AskTell, Score, SearchError, instance_seed};
use super::stream::Stream;

#[cfg(test)]
mod tests;

/// A score's objectives as SLSQP sees them: None for a failed evaluation.
type Outcome = Option<Vec<f64>>;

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

/// The goal-attainment engine; only `scored`, `started`, `done` and the settings are its state,
/// the threads are rebuilt from them. The goals and the first start are not serialized: the
/// caller binds them again after a restore ([`Goal::bind`]).
#[derive(Serialize, Deserialize)]
pub struct Goal {
    seed: u64,
    parallel: usize,
    fd_step: f64,
    /// Starts launched so far (start k's point is C0 for k = 0, else drawn from its seed).
    started: usize,
    /// Starts that returned, by id.
    done: Vec<usize>,
    /// Every point evaluated, with its score's objectives, in evaluation order.
    scored: Vec<(Vec<f64>, Outcome)>,
    /// The caller's start points ([`Goal::from_starts`]): start k begins at `starts[k]`, and
    /// no more starts than these run. Empty: start 0 at the bound first start, the others
    /// uniform, as many as the budget allows.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    starts: Vec<Vec<f64>>,
    #[serde(skip)]
    live: Vec<Live>,
    #[serde(skip)]
    targets: Option<Targets>,
}

impl Clone for Goal {
    fn clone(&self) -> Self {
        Self {
            seed: self.seed,
            parallel: self.parallel,
            fd_step: self.fd_step,
            started: self.started,
            done: self.done.clone(),
            scored: self.scored.clone(),
            starts: self.starts.clone(),
            live: Vec::new(),
            targets: self.targets.clone(),
        }
    }
}

impl std::fmt::Debug for Goal {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Goal")
            .field("started", &self.started)
            .field("done", &self.done)
            .field("scored", &self.scored.len())
            .finish()
    }
}

/// What a start's thread needs of the problem: plain numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct Targets {
    /// (goal g_m, weight w_m) of each objective m of the scores.
    pub objectives: Vec<(f64, f64)>,
    /// The first start's point (clamped into the cube); its length is the dimension d.
    pub first_start: Vec<f64>,
}

impl Targets {
    /// The goal-attainment factor of objectives `f`: max over m of (f_m - g_m) / w_m.
    pub fn gamma(&self, f: &[f64]) -> f64 {
        self.objectives
            .iter()
            .zip(f)
            .map(|(&(g, w), fi)| (fi - g) / w)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    fn dims(&self) -> usize {
        self.first_start.len()
    }
}

/// The most SLSQP iterations one start may take; the budget usually ends a run first.
const MAX_EVALS_PER_START: usize = 200;

impl Goal {
    /// An engine running `parallel` starts side by side, start k > 0 drawn from `seed`, with
    /// finite-difference step `fd_step` in u.
    pub fn new(seed: u64, parallel: usize, fd_step: f64) -> Self {
        Self {
            seed,
            parallel: parallel.max(1),
            fd_step,
            started: 0,
            done: Vec::new(),
            scored: Vec::new(),
            starts: Vec::new(),
            live: Vec::new(),
            targets: None,
        }
    }

    /// An engine running the starts `starts` (points of the cube with their objectives,
    /// known already: none is evaluated again), `parallel` side by side in order, and no
    /// others; the goals are bound as for [`Goal::new`] (their first start unused).
    pub fn from_starts(
        seed: u64,
        parallel: usize,
        fd_step: f64,
        starts: Vec<(Vec<f64>, Vec<f64>)>,
    ) -> Self {
        let mut g = Self::new(seed, parallel, fd_step);
        for (u, f) in starts {
            g.scored.push((u.clone(), Some(f)));
            g.starts.push(u);
        }
        g
    }

    /// Whether every start returned and no new one may begin: never for [`Goal::new`]'s
    /// starts, which go on until the budget ends the run; for [`Goal::from_starts`]', once
    /// each of them returned.
    pub fn finished(&self) -> bool {
        !self.starts.is_empty() && self.done.len() >= self.starts.len()
    }

    /// Whether another start may begin.
    fn may_start(&self) -> bool {
        self.starts.is_empty() || self.started < self.starts.len()
    }

    fn start_point(&self, id: usize, s: &Targets) -> Vec<f64> {
        if let Some(u) = self.starts.get(id) {
            return u.clone();
        }
        if id == 0 {
            return s.first_start.iter().map(|u| u.clamp(0.0, 1.0)).collect();
        }
        let mut rng = Stream::new(instance_seed(self.seed, id));
        (0..s.dims()).map(|_| rng.uniform()).collect()
    }

    fn launch(&mut self, id: usize, settings: &Targets) {
        let (to_main, from) = channel();
        let (to, from_main) = channel();
        let cache: HashMap<Vec<u64>, Outcome> = self
            .scored
            .iter()
            .map(|(u, o)| (key(u), o.clone()))
            .collect();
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
        let Some(settings) = self.targets.clone() else {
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
        while self.live.len() < self.parallel && self.may_start() {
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
            if !self.settle() || self.targets.is_none() {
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

    /// Hears what every running start says next: its next request, or that it returned
    /// (it counts as done, and [`Goal::finished`] holds once the last did). Launches none;
    /// true when a start returned.
    pub fn settle(&mut self) -> bool {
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
        !ended.is_empty()
    }

    /// Answers every start's request: `outcomes[k]` is the objectives of `asked[k]`.
    fn tell_outcomes(
        &mut self,
        asked: &[(usize, Vec<f64>)],
        outcomes: &[Outcome],
    ) -> Result<(), SearchError> {
        let mut at = 0;
        for live in &mut self.live {
            let Some(points) = live.pending.take() else {
                continue;
            };
            let answers: Vec<Outcome> = (0..points.len())
                .map(|k| {
                    debug_assert_eq!(asked[at + k].1, points[k]);
                    outcomes[at + k].clone()
                })
                .collect();
            for (u, o) in points.iter().zip(&answers) {
                self.scored.push((u.clone(), o.clone()));
            }
            at += points.len();
            // A thread that ended meanwhile is found by the next ask.
            let _ = live.to.send(answers);
        }
        if at != outcomes.len() {
            return Err(SearchError::WrongCount {
                method: "goal attainment",
                asked: at,
                got: outcomes.len(),
            });
        }
        Ok(())
    }

    /// Gives the engine its goals, weights and first start (needed before the first ask, and
    /// after a restore).
    pub fn bind(&mut self, targets: Targets) {
        if self.targets.is_none() {
            self.targets = Some(targets);
        }
    }

    /// Ends start `id` where it is (between a tell and the next ask): it counts as returned,
    /// and another start may take its place.
    pub fn stop(&mut self, id: usize) {
        if let Some(n) = self.live.iter().position(|l| l.id == id) {
            // Its thread, whose channel closes, answers itself failures and returns.
            self.live.remove(n);
            self.done.push(id);
        }
    }

    /// The best point told so far and its gamma, under the bound targets.
    pub fn best(&self) -> Option<(Vec<f64>, f64)> {
        let s = self.targets.as_ref()?;
        self.scored
            .iter()
            .filter_map(|(u, o)| o.as_ref().map(|f| (u, s.gamma(f))))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(u, g)| (u.clone(), g))
    }
}

/// The starts as an [`AskTell`] optimizer: each point is tagged with its start's id, and each
/// score's objectives are the f_m of the constraints (its violation is not used).
impl AskTell for Goal {
    fn ask(&mut self) -> Vec<(usize, Vec<f64>)> {
        Goal::ask(self)
    }

    fn tell(
        &mut self,
        asked: &[(usize, Vec<f64>)],
        scores: &[Option<Score>],
    ) -> Result<(), SearchError> {
        let expected = self.targets.as_ref().map_or(0, |t| t.objectives.len());
        let outcomes = scores
            .iter()
            .enumerate()
            .map(|(index, s)| match s {
                None => Ok(None),
                // A non-finite objective is a failed evaluation: SLSQP steps back from it.
                Some(s) if s.objectives.len() == expected => Ok(s
                    .objectives
                    .iter()
                    .all(|f| f.is_finite())
                    .then(|| s.objectives.clone())),
                Some(s) => Err(SearchError::Objectives {
                    method: "goal attainment",
                    index,
                    expected,
                    got: s.objectives.len(),
                }),
            })
            .collect::<Result<Vec<_>, _>>()?;
        self.tell_outcomes(asked, &outcomes)
    }

    fn finished(&self) -> bool {
        Goal::finished(self)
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
            .map(|u| self.cache.get(&key(u)).cloned().flatten())
            .collect()
    }
}

/// A failed evaluation's objective: far outside any goal (for objectives near 1, as criteria
/// relative to C0 are), so SLSQP steps back.
const FAILED: f64 = 1e3;

/// One start: SLSQP from `x0`, its evaluations through the main loop.
fn solve(
    x0: Vec<f64>,
    s: Targets,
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
    let d = s.dims();
    // The objectives at u, and their forward-difference Jacobian if asked.
    let criteria = |u: &[f64], jacobian: bool| -> (Vec<f64>, Vec<Vec<f64>>) {
        let mut points = vec![u.to_vec()];
        let mut steps = vec![0.0; d];
        if jacobian {
            for j in 0..d {
                let mut p = u.to_vec();
                steps[j] = if u[j] + h <= 1.0 { h } else { -h };
                p[j] += steps[j];
                points.push(p);
            }
        }
        let got = oracle.borrow_mut().get(&points);
        let norm = |o: &Outcome| -> Vec<f64> {
            o.clone()
                .unwrap_or_else(|| vec![FAILED; s.objectives.len()])
        };
        let f = norm(&got[0]);
        let mut jac = vec![vec![0.0; d]; s.objectives.len()];
        if jacobian {
            for j in 0..d {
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
    let t0 = s.gamma(&f0);
    let mut x = x0.clone();
    x.push(t0);
    let objective = |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
        if let Some(g) = grad {
            g.fill(0.0);
            g[d] = 1.0;
        }
        x[d]
    };
    type Constraint<'a> = dyn Fn(&[f64], Option<&mut [f64]>, &mut ()) -> f64 + 'a;
    let constraints: Vec<Box<Constraint>> = s
        .objectives
        .iter()
        .enumerate()
        .map(|(m, &(g, w))| {
            let criteria = &criteria;
            Box::new(
                move |x: &[f64], grad: Option<&mut [f64]>, _: &mut ()| -> f64 {
                    let u = &x[..d];
                    let (f, jac) = criteria(u, grad.is_some());
                    if let Some(gr) = grad {
                        gr[..d].copy_from_slice(&jac[m]);
                        gr[d] = -w;
                    }
                    f[m] - w * x[d] - g
                },
            ) as Box<dyn Fn(&[f64], Option<&mut [f64]>, &mut ()) -> f64 + '_>
        })
        .collect();
    let cons: Vec<&Constraint> = constraints.iter().map(|c| c.as_ref()).collect();
    let mut bounds = vec![(0.0, 1.0); d];
    bounds.push((-1e6, 1e6));
    let tol = slsqp::StopTols {
        ftol_rel: 1e-6,
        xtol_abs: vec![1e-5; d + 1],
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
