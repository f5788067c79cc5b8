//! Global goal attainment by screen, cluster and polish: one batch screens the whole cube
//! (an Owen-scrambled Sobol design), the best of it is clustered into distinct basins, and
//! the best few basins are polished by SLSQP goal attainment ([`Goal`]) from their best
//! screened point, side by side. What is reported is every polished basin's optimum (two
//! polishes that end at one point are one basin), best first: the best is the answer, the
//! others say how far the next different design is.
//!
//! The basins are the screen's topographical minima (Törn and Viitanen, 1994): a kept point
//! better than each of its nearest screened points. It has no radius in u to tune: the
//! scale is the screen's own.
//!
//! Vectors and scores only: the objectives of a score are goal attainment's f_m, and the
//! goals and weights are bound as [`Targets`], as for [`Goal`]; the dimension d is the
//! bound first start's.

use serde::{Deserialize, Serialize};

use super::ask_tell::{AskTell, Score, SearchError};
use super::goal::{Goal, Targets};
use super::sample::{Sampler, points_in};

#[cfg(test)]
mod tests;

/// Two polished points closer than this (a share of the cube's diagonal) are in one basin:
/// the worse one's polish stops, and the two count as one basin.
pub const SAME_BASIN: f64 = 0.05;

/// What a screen-and-polish run does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BasinsConfig {
    /// Points of the screen, one batch.
    pub screen: usize,
    /// The best screened points that are clustered.
    pub keep: usize,
    /// Basins polished at most (the best by their best screened point).
    pub polish: usize,
    /// Polishes side by side.
    pub parallel: usize,
    /// The polish's forward-difference step in u.
    pub fd_step: f64,
    /// The screen's scramble and the polish's seed.
    pub seed: u64,
    /// The share of each coordinate's range, at either end, that the screen puts on the
    /// bound ([`on_faces`]): its points lie on the cube's faces, edges and corners as well
    /// as inside (0: all inside).
    #[serde(default)]
    pub faces: f64,
    /// A polish whose basin's best gamma has improved by no more than [`STALLED`] of it in
    /// its last `stall` evaluations has converged and is stopped there (0: SLSQP's own
    /// tolerances end each polish).
    #[serde(default)]
    pub stall: usize,
    /// The starts at least: where the screen's best `keep` hold fewer minima, the best of
    /// them not within two [`SAME_BASIN`] of a start are starts too (0: the minima only).
    #[serde(default)]
    pub starts: usize,
}

/// The relative improvement of a basin's best gamma below which a polish evaluation counts
/// as stalled ([`BasinsConfig::stall`]).
pub const STALLED: f64 = 1e-6;

/// One basin: its best point so far and what was spent in it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Basin {
    /// The best point found in it.
    pub best: Vec<f64>,
    /// Its objectives (the f_m of the targets).
    pub objectives: Vec<f64>,
    /// Its goal-attainment factor.
    pub gamma: f64,
    /// Screened points the clustering put in it.
    pub screened: usize,
    /// Evaluations of its polish (0: not polished).
    pub polished: usize,
    /// The better basin its polish came to and stopped in, if it did.
    #[serde(default)]
    pub joined: Option<usize>,
    /// The polish's evaluations since its best gamma last improved by more than
    /// [`STALLED`] of it.
    #[serde(default)]
    pub stalled: usize,
}

impl Basin {
    /// Evaluations spent in the basin: its screened points and its polish.
    pub fn evaluations(&self) -> usize {
        self.screened + self.polished
    }
}

/// The screen-and-polish engine: before the screen is told, its points are asked; after,
/// the polish of the best basins runs until each returned.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Basins {
    config: BasinsConfig,
    /// The screen's clusters, best first; empty until the screen is told.
    basins: Vec<Basin>,
    /// The polish, once the screen is told (its start k is basin k).
    polish: Option<Goal>,
    #[serde(skip)]
    targets: Option<Targets>,
}

impl Basins {
    /// A fresh run of `config`.
    pub fn new(config: BasinsConfig) -> Self {
        Basins {
            config,
            basins: Vec::new(),
            polish: None,
            targets: None,
        }
    }

    /// Gives the engine its goals, weights and dimension (needed before the first ask, and
    /// after a restore).
    pub fn bind(&mut self, targets: Targets) {
        if let Some(p) = &mut self.polish {
            p.bind(targets.clone());
        }
        self.targets.get_or_insert(targets);
    }

    /// The screen's points: deterministic in the dimension, the screen's size and the seed.
    pub fn screen_points(&self, dims: usize) -> Vec<Vec<f64>> {
        let n = self.config.screen;
        let mut points = points_in(Sampler::Sobol, dims, n, self.config.seed, &[], 0..n);
        for u in &mut points {
            on_faces(u, self.config.faces);
        }
        points
    }

    /// The distinct polished basins, best first (polishes that ended within
    /// [`SAME_BASIN`] of a better one's optimum are merged into it); before the polish,
    /// none.
    pub fn found(&self) -> Vec<Basin> {
        let mut own = self.basins.clone();
        for (k, b) in self.basins.iter().enumerate() {
            if let Some(j) = b.joined {
                let into = self.root(j);
                own[into].screened += b.screened;
                own[into].polished += b.polished;
                own[k].polished = 0;
            }
        }
        merge_same(own.into_iter().filter(|b| b.polished > 0).collect())
    }

    /// The basin that basin `k`'s polish ended in (itself, unless it joined another).
    fn root(&self, mut k: usize) -> usize {
        while let Some(j) = self.basins[k].joined {
            k = j;
        }
        k
    }

    /// The screen's clusters (polished or not), best first.
    pub fn clusters(&self) -> &[Basin] {
        &self.basins
    }

    fn gamma(&self, f: &[f64]) -> f64 {
        self.targets.as_ref().map_or(f64::NAN, |t| t.gamma(f))
    }

    /// The screen told: its clusters, and the polish of the best of them.
    fn tell_screen(&mut self, asked: &[(usize, Vec<f64>)], f: Vec<Option<Vec<f64>>>) {
        let points: Vec<(Vec<f64>, Vec<f64>, f64)> = asked
            .iter()
            .zip(f)
            .filter_map(|((_, u), f)| f.map(|f| (u.clone(), f.clone(), self.gamma(&f))))
            .filter(|(_, _, g)| g.is_finite())
            .collect();
        self.basins = cluster(points, self.config.keep, self.config.starts);
        let starts = self
            .basins
            .iter()
            .take(self.config.polish)
            .map(|b| (b.best.clone(), b.objectives.clone()))
            .collect();
        let c = &self.config;
        let mut polish = Goal::from_starts(c.seed, c.parallel, c.fd_step, starts);
        if let Some(t) = &self.targets {
            polish.bind(t.clone());
        }
        self.polish = Some(polish);
    }

    /// A polish generation told: each point counts in its basin, and improves its best.
    fn tell_polish(&mut self, asked: &[(usize, Vec<f64>)], f: &[Option<Vec<f64>>]) {
        for ((k, u), f) in asked.iter().zip(f) {
            let gamma = f.as_ref().map_or(f64::NAN, |f| self.gamma(f));
            let b = &mut self.basins[*k];
            b.polished += 1;
            if gamma < b.gamma - STALLED * b.gamma.abs() {
                b.stalled = 0;
            } else {
                b.stalled += 1;
            }
            if gamma < b.gamma {
                (b.best, b.objectives, b.gamma) = (u.clone(), f.clone().unwrap_or_default(), gamma);
            }
        }
        self.stop_repeats();
        self.stop_stalled();
    }

    /// Stops each polish that stalled for [`BasinsConfig::stall`] evaluations: it has
    /// converged (SLSQP, asked for a tighter tolerance than the screen can use, would go on
    /// evaluating the same gamma), and its evaluations go to the next start.
    fn stop_stalled(&mut self) {
        let stall = self.config.stall;
        if stall == 0 {
            return;
        }
        let Some(polish) = &mut self.polish else {
            return;
        };
        for (k, b) in self.basins.iter().enumerate() {
            if b.polished > 0 && b.joined.is_none() && b.stalled >= stall {
                polish.stop(k);
            }
        }
    }

    /// Stops each polish that came within [`SAME_BASIN`] of a better basin's polished best:
    /// it is in that basin, and its evaluations go to the next start.
    fn stop_repeats(&mut self) {
        let Some(polish) = &mut self.polish else {
            return;
        };
        let own = |b: &Basin| b.polished > 0 && b.joined.is_none();
        for k in 0..self.basins.len() {
            let b = &self.basins[k];
            if !own(b) {
                continue;
            }
            let better = self.basins.iter().position(|o| {
                own(o) && o.gamma < b.gamma && distance(&o.best, &b.best) < SAME_BASIN
            });
            if let Some(j) = better {
                polish.stop(k);
                self.basins[k].joined = Some(j);
            }
        }
    }
}

/// The objectives of each score, None where it failed or is not finite.
fn objectives(scores: &[Option<Score>]) -> Vec<Option<Vec<f64>>> {
    scores
        .iter()
        .map(|s| {
            s.as_ref()
                .filter(|s| s.objectives.iter().all(|f| f.is_finite()))
                .map(|s| s.objectives.clone())
        })
        .collect()
}

impl AskTell for Basins {
    /// The screen (one batch, instance 0), then the polish's points, each tagged with its
    /// basin.
    fn ask(&mut self) -> Vec<(usize, Vec<f64>)> {
        match (&mut self.polish, &self.targets) {
            (Some(p), _) => p.ask(),
            (None, Some(t)) => self
                .screen_points(t.first_start.len())
                .into_iter()
                .map(|u| (0, u))
                .collect(),
            (None, None) => Vec::new(),
        }
    }

    fn tell(
        &mut self,
        asked: &[(usize, Vec<f64>)],
        scores: &[Option<Score>],
    ) -> Result<(), SearchError> {
        if asked.len() != scores.len() {
            return Err(SearchError::WrongCount {
                method: "basins",
                asked: asked.len(),
                got: scores.len(),
            });
        }
        match &mut self.polish {
            Some(p) => {
                AskTell::tell(p, asked, scores)?;
                self.tell_polish(asked, &objectives(scores));
                // The polishes' next requests heard now: the state told the last answer
                // is finished, and its checkpoint says so.
                if let Some(p) = &mut self.polish {
                    p.settle();
                }
            }
            None => self.tell_screen(asked, objectives(scores)),
        }
        Ok(())
    }

    /// Once every polished basin's SLSQP returned.
    fn finished(&self) -> bool {
        self.polish.as_ref().is_some_and(Goal::finished)
    }
}

/// Maps a point of the cube onto the cube with its faces: each coordinate's outer `share`
/// of the range at either end goes onto that bound, the rest is stretched over the range.
/// A screen of n points then puts about n (2 share)^j (1 - 2 share)^(d - j) on the faces of
/// dimension d - j, where an optimum with bounds active lies.
pub fn on_faces(u: &mut [f64], share: f64) {
    if share > 0.0 {
        for x in u {
            *x = ((*x - share) / (1.0 - 2.0 * share)).clamp(0.0, 1.0);
        }
    }
}

/// The Euclidean distance between `a` and `b` as a share of the cube's diagonal.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    let d2: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    (d2 / a.len().max(1) as f64).sqrt()
}

/// The basins of a screen `points` (u, objectives, gamma), best first: the topographical
/// minima (Törn and Viitanen, 1994) among its best `keep` points, each a point that is
/// better than every one of its [`neighbours`] nearest screened points and not within two
/// [`SAME_BASIN`] of a better one; where those are fewer than `starts`, the best kept points
/// not within two [`SAME_BASIN`] of one are basins too (SLSQP from two starts of one basin
/// of the screen may end in two of the function's). Each kept point counts in the nearest
/// basin.
pub fn cluster(
    mut points: Vec<(Vec<f64>, Vec<f64>, f64)>,
    keep: usize,
    starts: usize,
) -> Vec<Basin> {
    // Stable: equal gammas keep the screen's order, and an earlier point is the better.
    points.sort_by(|a, b| a.2.total_cmp(&b.2));
    let kept = keep.clamp(1, points.len().max(1)).min(points.len());
    let k = points.first().map_or(0, |p| neighbours(p.0.len()));
    let minimum = |i: usize| -> bool {
        let mut near: Vec<(f64, usize)> = (0..points.len())
            .filter(|&j| j != i)
            .map(|j| (distance(&points[i].0, &points[j].0), j))
            .collect();
        let k = k.min(near.len());
        if k > 0 {
            near.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        }
        near[..k].iter().all(|&(_, j)| j > i)
    };
    // A minimum within two SAME_BASIN of a better one is that one's basin (a ridge of
    // the sample, not a basin of the function).
    let apart = |roots: &[usize], i: usize| {
        roots
            .iter()
            .all(|&r| distance(&points[r].0, &points[i].0) >= 2.0 * SAME_BASIN)
    };
    let mut roots: Vec<usize> = Vec::new();
    for i in (0..kept).filter(|&i| minimum(i)) {
        if apart(&roots, i) {
            roots.push(i);
        }
    }
    // Too few minima: the best kept points apart from every start join them.
    for i in 0..kept {
        if roots.len() >= starts {
            break;
        }
        if apart(&roots, i) {
            roots.push(i);
        }
    }
    // Best first (the points are in gamma order).
    roots.sort_unstable();
    let mut basins: Vec<Basin> = roots
        .iter()
        .map(|&i| Basin {
            best: points[i].0.clone(),
            objectives: points[i].1.clone(),
            gamma: points[i].2,
            screened: 0,
            polished: 0,
            joined: None,
            stalled: 0,
        })
        .collect();
    for p in &points[..kept] {
        let nearest = (0..basins.len())
            .min_by(|&a, &b| {
                distance(&p.0, &basins[a].best).total_cmp(&distance(&p.0, &basins[b].best))
            })
            .expect("the best kept point is a minimum");
        basins[nearest].screened += 1;
    }
    basins
}

/// The neighbours a topographical minimum is better than, in `dims` dimensions: 2d, at
/// least 8.
pub fn neighbours(dims: usize) -> usize {
    (2 * dims).max(8)
}

/// `basins` best first, each that ended within [`SAME_BASIN`] of a better one merged into
/// it (its evaluations added).
fn merge_same(mut basins: Vec<Basin>) -> Vec<Basin> {
    basins.sort_by(|a, b| a.gamma.total_cmp(&b.gamma));
    let mut out: Vec<Basin> = Vec::new();
    for b in basins {
        match out
            .iter_mut()
            .find(|o| distance(&o.best, &b.best) < SAME_BASIN)
        {
            Some(o) => {
                o.screened += b.screened;
                o.polished += b.polished;
            }
            None => out.push(b),
        }
    }
    out
}
