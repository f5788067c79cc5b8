//! Ask/tell CMA-ES (Hansen's (mu/mu_w, lambda) with rank-one and rank-mu updates and CSA) over the unit cube, with IPOP restarts.
//!
//! The optimizer sees points of [0,1]^d and one scalar to minimize per point. Each `ask`
//! returns a generation of `lambda` points; `tell` gives back one value (or a failure) per
//! point, in order. The whole state, random stream included, serializes with serde, and a
//! restored optimizer continues bitwise identically. Instances share nothing, so several
//! (with different seeds) can run side by side.
//!
//! The box is kept by repair: a sampled point is clamped to [0,1]^d, and the clamped point is
//! the one asked, evaluated and used in the update (its step from the mean enters the
//! evolution paths and the covariance). The mean, a weighted average of told points, so stays
//! in the box, and an optimum on a face is reached exactly.
//!
//! A failed evaluation (`None`, NaN or infinite) ranks below every successful one, ties kept
//! in asking order; a generation with no success at all updates nothing.
//!
//! Restarts (IPOP, Auger and Hansen 2005): when a run stops on one of the criteria of
//! [`StopReason`], a new run starts from a uniform random mean with the initial step size and
//! twice the population, up to [`CmaesConfig::ipop_doublings`] doublings.

use nalgebra::{DMatrix, DVector, SymmetricEigen};
use serde::{Deserialize, Serialize};

use super::ask_tell::{AskTell, Score};
pub use super::error::CmaesError;
use super::error::SearchError;
use super::stream::Stream;

/// Settings of CMA-ES. Lengths are in unit-cube coordinates.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CmaesConfig {
    /// Initial step size of every run (default 0.3, about a third of the box).
    pub sigma0: f64,
    /// Mean of the first run; `None` (default) is the cube's centre. Restarts draw theirs
    /// uniformly.
    pub initial_mean: Option<Vec<f64>>,
    /// Population of the first run; `None` (default) is 4 + floor(3 ln d).
    pub population: Option<usize>,
    /// How many restarts double the population (default 9); later restarts keep the size.
    pub ipop_doublings: u32,
    /// A run stops when every coordinate's standard deviation and evolution-path step are
    /// below this (default 1e-12).
    pub tol_x: f64,
    /// A run stops when the values of the last generations and of the current one span less
    /// than this (default 1e-12).
    pub tol_fun: f64,
    /// A run stops when the covariance's condition number exceeds this (default 1e14).
    pub max_condition: f64,
}

impl Default for CmaesConfig {
    fn default() -> Self {
        CmaesConfig {
            sigma0: 0.3,
            initial_mean: None,
            population: None,
            ipop_doublings: 9,
            tol_x: 1e-12,
            tol_fun: 1e-12,
            max_condition: 1e14,
        }
    }
}

/// Why a run ended and a restart began (Hansen's termination criteria).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum StopReason {
    /// All standard deviations and path steps below `tol_x`.
    TolX,
    /// Recent and current values span less than `tol_fun`.
    TolFun,
    /// Covariance condition number above `max_condition`.
    Condition,
    /// A step of a tenth of a standard deviation along a principal axis leaves the mean as is.
    NoEffectAxis,
    /// A step of a fifth of a standard deviation along a coordinate leaves the mean as is.
    NoEffectCoordinate,
    /// The median and best values of the last generations no longer improve.
    Stagnation,
    /// The run's generation limit, 100 + 150 (d+3)^2 / sqrt(lambda), was reached.
    MaxIterations,
    /// The state became non-finite (it should not; the run is dropped rather than trusted).
    Numerical,
}

/// One CMA-ES run: its strategy parameters and its state.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Run {
    lambda: usize,
    weights: Vec<f64>,
    mueff: f64,
    cc: f64,
    cs: f64,
    c1: f64,
    cmu: f64,
    damps: f64,
    chi_n: f64,
    mean: Vec<f64>,
    sigma: f64,
    /// Covariance, column-major d x d.
    c: Vec<f64>,
    /// Its eigenvectors (columns, column-major) and the square roots of its eigenvalues, as
    /// of the last decomposition.
    b: Vec<f64>,
    d: Vec<f64>,
    pc: Vec<f64>,
    ps: Vec<f64>,
    generation: u64,
    evaluations: u64,
    evaluations_at_eigen: u64,
    /// Best value of each generation (the tol_fun window).
    recent_best: Vec<f64>,
    /// Best and median value of every generation (the stagnation window), at most
    /// `HISTORY` long.
    best_history: Vec<f64>,
    median_history: Vec<f64>,
}

/// Longest stagnation window kept, in generations (Hansen's 20,000).
const HISTORY: usize = 20_000;

impl Run {
    fn new(n: usize, lambda: usize, mean: Vec<f64>, sigma: f64) -> Self {
        let nf = n as f64;
        let mu = lambda / 2;
        let raw: Vec<f64> = (1..=mu)
            .map(|i| ((lambda as f64 + 1.0) / 2.0).ln() - (i as f64).ln())
            .collect();
        let sum: f64 = raw.iter().sum();
        let weights: Vec<f64> = raw.iter().map(|w| w / sum).collect();
        let mueff = 1.0 / weights.iter().map(|w| w * w).sum::<f64>();
        let cc = (4.0 + mueff / nf) / (nf + 4.0 + 2.0 * mueff / nf);
        let cs = (mueff + 2.0) / (nf + mueff + 5.0);
        let c1 = 2.0 / ((nf + 1.3).powi(2) + mueff);
        let cmu = (1.0 - c1).min(2.0 * (mueff - 2.0 + 1.0 / mueff) / ((nf + 2.0).powi(2) + mueff));
        let damps = 1.0 + 2.0 * (((mueff - 1.0) / (nf + 1.0)).sqrt() - 1.0).max(0.0) + cs;
        let chi_n = nf.sqrt() * (1.0 - 1.0 / (4.0 * nf) + 1.0 / (21.0 * nf * nf));
        let identity: Vec<f64> = DMatrix::<f64>::identity(n, n).as_slice().to_vec();
        Run {
            lambda,
            weights,
            mueff,
            cc,
            cs,
            c1,
            cmu,
            damps,
            chi_n,
            mean,
            sigma,
            c: identity.clone(),
            b: identity,
            d: vec![1.0; n],
            pc: vec![0.0; n],
            ps: vec![0.0; n],
            generation: 0,
            evaluations: 0,
            evaluations_at_eigen: 0,
            recent_best: Vec::new(),
            best_history: Vec::new(),
            median_history: Vec::new(),
        }
    }

    fn dims(&self) -> usize {
        self.mean.len()
    }

    fn b_matrix(&self) -> DMatrix<f64> {
        let n = self.dims();
        DMatrix::from_column_slice(n, n, &self.b)
    }

    /// m + sigma B D z for a standard normal z, clamped to the box.
    fn sample(&self, rng: &mut Stream) -> Vec<f64> {
        let n = self.dims();
        let b = self.b_matrix();
        let dz = DVector::from_iterator(n, self.d.iter().map(|d| d * rng.normal()));
        let y = b * dz;
        (0..n)
            .map(|i| (self.mean[i] + self.sigma * y[i]).clamp(0.0, 1.0))
            .collect()
    }

    /// The update from a generation's points, best first (`ranked`), and the generation's
    /// successful values in ascending order. Returns why the run should end, if it should.
    fn update(
        &mut self,
        ranked: &[&Vec<f64>],
        values: &[f64],
        cfg: &CmaesConfig,
    ) -> Option<StopReason> {
        let n = self.dims();
        let old = DVector::from_column_slice(&self.mean);
        let mu = self.weights.len();
        let steps: Vec<DVector<f64>> = ranked[..mu]
            .iter()
            .map(|x| (DVector::from_column_slice(x) - &old) / self.sigma)
            .collect();
        let yw = steps
            .iter()
            .zip(&self.weights)
            .fold(DVector::zeros(n), |acc, (y, w)| acc + y * *w);
        let mean = &old + &yw * self.sigma;
        self.mean = mean.iter().map(|m| m.clamp(0.0, 1.0)).collect();

        // C^(-1/2) y_w from the last decomposition
        let b = self.b_matrix();
        let inv_d = DVector::from_iterator(n, self.d.iter().map(|d| 1.0 / d));
        let cinv_yw = &b * (b.transpose() * &yw).component_mul(&inv_d);
        let ps = DVector::from_column_slice(&self.ps) * (1.0 - self.cs)
            + cinv_yw * (self.cs * (2.0 - self.cs) * self.mueff).sqrt();
        self.generation += 1;
        let ps_norm = ps.norm();
        let decay = 1.0 - (1.0 - self.cs).powf(2.0 * self.generation as f64);
        // stall the rank-one update while the step-size path is long (sigma about to grow)
        let hsig = ps_norm / decay.sqrt() / self.chi_n < 1.4 + 2.0 / (n as f64 + 1.0);
        let hsig_f = if hsig { 1.0 } else { 0.0 };
        let pc = DVector::from_column_slice(&self.pc) * (1.0 - self.cc)
            + &yw * (hsig_f * (self.cc * (2.0 - self.cc) * self.mueff).sqrt());

        let mut c = DMatrix::from_column_slice(n, n, &self.c);
        let old_c = c.clone();
        c *= 1.0 - self.c1 - self.cmu;
        c += (&pc * pc.transpose() + &old_c * ((1.0 - hsig_f) * self.cc * (2.0 - self.cc)))
            * self.c1;
        for (y, w) in steps.iter().zip(&self.weights) {
            c += (y * y.transpose()) * (self.cmu * w);
        }
        self.sigma *= ((self.cs / self.damps) * (ps_norm / self.chi_n - 1.0)).exp();
        self.c = c.as_slice().to_vec();
        self.ps = ps.as_slice().to_vec();
        self.pc = pc.as_slice().to_vec();

        // values of a flat generation carry no ranking: widen the search
        let k = (0.7 * self.lambda as f64).ceil() as usize;
        if values.len() >= k && values[0] == values[k - 1] {
            self.sigma *= (0.2 + self.cs / self.damps).exp();
        }

        let lazy = self.lambda as f64 / (self.c1 + self.cmu) / n as f64 / 10.0;
        if (self.evaluations - self.evaluations_at_eigen) as f64 > lazy && !self.decompose() {
            return Some(StopReason::Numerical);
        }
        self.record(values);
        self.stop(values, cfg)
    }

    /// Refreshes B and D from C; false when C is no longer a finite positive-definite matrix.
    fn decompose(&mut self) -> bool {
        let n = self.dims();
        let mut c = DMatrix::from_column_slice(n, n, &self.c);
        c = (&c + c.transpose()) * 0.5;
        if c.iter().any(|x| !x.is_finite()) {
            return false;
        }
        let eig = SymmetricEigen::new(c.clone());
        if !eig.eigenvalues.iter().all(|&e| e > 0.0 && e.is_finite()) {
            return false;
        }
        self.c = c.as_slice().to_vec();
        self.b = eig.eigenvectors.as_slice().to_vec();
        self.d = eig.eigenvalues.iter().map(|e| e.sqrt()).collect();
        self.evaluations_at_eigen = self.evaluations;
        true
    }

    fn record(&mut self, values: &[f64]) {
        if values.is_empty() {
            return;
        }
        let median = values[values.len() / 2];
        self.recent_best.push(values[0]);
        let window = 10 + (30.0 * self.dims() as f64 / self.lambda as f64).ceil() as usize;
        if self.recent_best.len() > window {
            self.recent_best.remove(0);
        }
        self.best_history.push(values[0]);
        self.median_history.push(median);
        if self.best_history.len() > HISTORY {
            self.best_history.remove(0);
            self.median_history.remove(0);
        }
    }

    fn stop(&self, values: &[f64], cfg: &CmaesConfig) -> Option<StopReason> {
        let n = self.dims();
        let nf = n as f64;
        let finite = self.sigma.is_finite()
            && self.sigma > 0.0
            && self
                .mean
                .iter()
                .chain(&self.c)
                .chain(&self.pc)
                .all(|x| x.is_finite());
        if !finite {
            return Some(StopReason::Numerical);
        }
        let diag: Vec<f64> = (0..n).map(|i| self.c[i * n + i]).collect();
        if (0..n).all(|i| {
            self.sigma * diag[i].sqrt() < cfg.tol_x && self.sigma * self.pc[i].abs() < cfg.tol_x
        }) {
            return Some(StopReason::TolX);
        }
        let window = 10 + (30.0 * nf / self.lambda as f64).ceil() as usize;
        if self.recent_best.len() >= window && !values.is_empty() {
            let (lo, hi) = self
                .recent_best
                .iter()
                .chain(values)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            if hi - lo < cfg.tol_fun {
                return Some(StopReason::TolFun);
            }
        }
        let (dmin, dmax) = self.d.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
        if (dmax / dmin).powi(2) > cfg.max_condition {
            return Some(StopReason::Condition);
        }
        let axis = (self.generation as usize) % n;
        let unchanged = (0..n).all(|i| {
            let step = 0.1 * self.sigma * self.d[axis] * self.b[axis * n + i];
            self.mean[i] + step == self.mean[i]
        });
        if unchanged {
            return Some(StopReason::NoEffectAxis);
        }
        if (0..n).any(|i| self.mean[i] + 0.2 * self.sigma * diag[i].sqrt() == self.mean[i]) {
            return Some(StopReason::NoEffectCoordinate);
        }
        let span = ((120.0 + 30.0 * nf / self.lambda as f64).ceil() as usize)
            .max(self.generation as usize / 5)
            .min(HISTORY);
        if self.best_history.len() >= span && span >= 40 {
            let median = |v: &[f64]| {
                let mut v = v.to_vec();
                v.sort_by(f64::total_cmp);
                v[v.len() / 2]
            };
            let tail = |h: &[f64]| h[h.len() - span..].to_vec();
            let (b, m) = (tail(&self.best_history), tail(&self.median_history));
            if median(&b[span - 20..]) >= median(&b[..20])
                && median(&m[span - 20..]) >= median(&m[..20])
            {
                return Some(StopReason::Stagnation);
            }
        }
        let max_gen = 100.0 + 150.0 * (nf + 3.0).powi(2) / (self.lambda as f64).sqrt();
        if self.generation as f64 >= max_gen {
            return Some(StopReason::MaxIterations);
        }
        None
    }
}

/// Ask/tell CMA-ES with IPOP restarts on [0,1]^d. See the module documentation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Cmaes {
    config: CmaesConfig,
    rng: Stream,
    run: Run,
    restarts: u32,
    last_stop: Option<StopReason>,
    /// Points asked and not yet told; asked again unchanged until told.
    pending: Option<Vec<Vec<f64>>>,
    evaluations: u64,
    best: Option<(Vec<f64>, f64)>,
}

impl Cmaes {
    /// An optimizer over [0,1]^`dims` whose draws all come from `seed`.
    pub fn new(config: CmaesConfig, dims: usize, seed: u64) -> Result<Self, CmaesError> {
        if dims == 0 {
            return Err(CmaesError::NoDimensions);
        }
        let invalid = |name, why: &str| {
            Err(CmaesError::InvalidSetting {
                name,
                why: why.to_string(),
            })
        };
        if !(config.sigma0.is_finite() && config.sigma0 > 0.0) {
            return invalid("sigma0", "must be finite and positive");
        }
        if let Some(m) = &config.initial_mean {
            if m.len() != dims {
                return invalid("initial_mean", "length differs from dims");
            }
            if !m.iter().all(|x| (0.0..=1.0).contains(x)) {
                return invalid("initial_mean", "must lie in [0,1]");
            }
        }
        if config.population.is_some_and(|p| p < 2) {
            return invalid("population", "must be at least 2");
        }
        for (name, t) in [
            ("tol_x", config.tol_x),
            ("tol_fun", config.tol_fun),
            ("max_condition", config.max_condition),
        ] {
            if t.is_nan() || t < 0.0 {
                return invalid(name, "must be non-negative");
            }
        }
        let lambda = config
            .population
            .unwrap_or(4 + (3.0 * (dims as f64).ln()).floor() as usize);
        let mean = config.initial_mean.clone().unwrap_or(vec![0.5; dims]);
        let run = Run::new(dims, lambda, mean, config.sigma0);
        Ok(Cmaes {
            config,
            rng: Stream::new(seed),
            run,
            restarts: 0,
            last_stop: None,
            pending: None,
            evaluations: 0,
            best: None,
        })
    }

    /// The settings.
    pub fn config(&self) -> &CmaesConfig {
        &self.config
    }

    /// Dimension of the unit cube searched.
    pub fn dims(&self) -> usize {
        self.run.dims()
    }

    /// Points per generation of the current run.
    pub fn lambda(&self) -> usize {
        self.run.lambda
    }

    /// Mean of the current run's distribution.
    pub fn mean(&self) -> &[f64] {
        &self.run.mean
    }

    /// Step size of the current run.
    pub fn sigma(&self) -> f64 {
        self.run.sigma
    }

    /// Restarts so far.
    pub fn restarts(&self) -> u32 {
        self.restarts
    }

    /// Why the last run ended, if one has.
    pub fn last_stop(&self) -> Option<StopReason> {
        self.last_stop
    }

    /// Values told so far (failures included).
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// The best point told so far and its value, over all runs.
    pub fn best(&self) -> Option<(&[f64], f64)> {
        self.best.as_ref().map(|(x, f)| (x.as_slice(), *f))
    }

    /// The next generation to evaluate: `lambda()` points of [0,1]^d. Asking again before
    /// `tell` returns the same points and draws nothing.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(p) = &self.pending {
            return p.clone();
        }
        let points: Vec<Vec<f64>> = (0..self.run.lambda)
            .map(|_| self.run.sample(&mut self.rng))
            .collect();
        self.pending = Some(points.clone());
        points
    }

    /// Values of the points of the last `ask`, in order, to minimize; `None`, NaN and
    /// infinities are failures. On error nothing changes and the same points stay pending.
    pub fn tell(&mut self, values: &[Option<f64>]) -> Result<(), CmaesError> {
        let points = self.pending.as_ref().ok_or(CmaesError::NotAsked)?;
        if values.len() != points.len() {
            return Err(CmaesError::WrongCount {
                expected: points.len(),
                got: values.len(),
            });
        }
        let points = self.pending.take().unwrap_or_default();
        let value = |k: usize| values[k].filter(|v| v.is_finite());
        let mut order: Vec<usize> = (0..points.len()).collect();
        // successes by value, then failures, each in asking order
        order.sort_by(|&a, &b| match (value(a), value(b)) {
            (Some(x), Some(y)) => x.total_cmp(&y).then(a.cmp(&b)),
            (Some(_), None) => std::cmp::Ordering::Less,
            (None, Some(_)) => std::cmp::Ordering::Greater,
            (None, None) => a.cmp(&b),
        });
        let successes: Vec<f64> = order.iter().filter_map(|&k| value(k)).collect();
        self.evaluations += values.len() as u64;
        self.run.evaluations += values.len() as u64;
        if let Some(&f) = successes.first() {
            if self.best.as_ref().is_none_or(|(_, b)| f < *b) {
                self.best = Some((points[order[0]].clone(), f));
            }
        } else {
            return Ok(());
        }
        let ranked: Vec<&Vec<f64>> = order.iter().map(|&k| &points[k]).collect();
        if let Some(reason) = self.run.update(&ranked, &successes, &self.config) {
            self.restart(reason);
        }
        Ok(())
    }

    /// A new run: uniform random mean, initial step size, population doubled (IPOP).
    fn restart(&mut self, reason: StopReason) {
        let n = self.dims();
        self.last_stop = Some(reason);
        let lambda = if self.restarts < self.config.ipop_doublings {
            self.run.lambda * 2
        } else {
            self.run.lambda
        };
        self.restarts += 1;
        let mean: Vec<f64> = (0..n).map(|_| self.rng.uniform()).collect();
        self.run = Run::new(n, lambda, mean, self.config.sigma0);
    }
}

/// One run as an [`AskTell`] optimizer: its points are instance 0's, and each score's single
/// objective is the value minimized (a failure: `None`).
impl AskTell for Cmaes {
    fn ask(&mut self) -> Vec<(usize, Vec<f64>)> {
        Cmaes::ask(self).into_iter().map(|p| (0, p)).collect()
    }

    fn tell(
        &mut self,
        _asked: &[(usize, Vec<f64>)],
        scores: &[Option<Score>],
    ) -> Result<(), SearchError> {
        let values = scores
            .iter()
            .enumerate()
            .map(|(index, s)| match s {
                None => Ok(None),
                Some(s) if s.objectives.len() == 1 => Ok(Some(s.objectives[0])),
                Some(s) => Err(SearchError::Objectives {
                    method: "cma-es",
                    index,
                    expected: 1,
                    got: s.objectives.len(),
                }),
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Cmaes::tell(self, &values)?)
    }
}

#[cfg(test)]
mod tests;
