//! Ask/tell NSGA-II (Deb et al. 2002) over the unit cube, with constrained domination.
//!
//! The optimizer sees points of [0,1]^d and score vectors only. Each `ask` returns a whole
//! generation; `tell` gives back one score (or a failure) per point, in order. Survivors keep
//! their scores: a parent is never asked again. The whole state, random stream included,
//! serializes with serde, and a restored optimizer continues bitwise identically.
//!
//! The box is kept by repair: SBX and polynomial mutation are the plain (unbounded) operators
//! on a unit range and each coordinate they move is clamped to [0,1]. The clamped point is
//! the one `ask` returns, stores and ranks. Clamping puts children exactly on a face, so an
//! optimum at a bound (a stiffness at its limit) is reached, which the bounded variants of
//! the operators only approach (on ZDT1, whose optimum has 29 coordinates at 0, the bounded
//! variants reached hypervolume 0.640 at 10,000 evaluations, repair 0.658).

use serde::{Deserialize, Serialize};

use super::ask_tell::AskTell;
pub use super::ask_tell::Score;
pub use super::error::Nsga2Error;
use super::error::SearchError;
use super::pareto::{crowding_distance, dominates, fronts, non_dominated};
use super::stream::Stream;

/// Settings of NSGA-II.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Nsga2Config {
    /// Points per generation and survivors kept (default 100).
    pub population: usize,
    /// Probability that a pair of parents is recombined by SBX (default 0.9); otherwise the
    /// children start as copies of the parents.
    pub crossover_probability: f64,
    /// SBX distribution index (default 15): larger keeps children nearer their parents.
    pub eta_c: f64,
    /// Polynomial-mutation distribution index (default 20).
    pub eta_m: f64,
    /// Per-coordinate mutation probability; `None` (default) means 1/d.
    pub mutation_probability: Option<f64>,
}

impl Default for Nsga2Config {
    fn default() -> Self {
        Nsga2Config {
            population: 100,
            crossover_probability: 0.9,
            eta_c: 15.0,
            eta_m: 20.0,
            mutation_probability: None,
        }
    }
}

/// A member of the population: its point and its evaluation (`None` for a failed one).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Member {
    /// The point in [0,1]^d.
    pub point: Vec<f64>,
    /// Its score; `None` when the evaluation failed, which ranks below every infeasible score.
    pub score: Option<Score>,
}

/// Ask/tell NSGA-II on [0,1]^d. See the module documentation.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Nsga2 {
    config: Nsga2Config,
    dims: usize,
    rng: Stream,
    population: Vec<Member>,
    /// Points asked and not yet told; asked again unchanged until told.
    pending: Option<Vec<Vec<f64>>>,
    objectives: Option<usize>,
    generation: u64,
    evaluations: u64,
}

impl Nsga2 {
    /// An optimizer over [0,1]^`dims` whose draws all come from `seed`.
    pub fn new(config: Nsga2Config, dims: usize, seed: u64) -> Result<Self, Nsga2Error> {
        if dims == 0 {
            return Err(Nsga2Error::NoDimensions);
        }
        if config.population < 2 {
            return Err(Nsga2Error::PopulationTooSmall(config.population));
        }
        let probability = |name, p: f64| {
            if (0.0..=1.0).contains(&p) {
                Ok(())
            } else {
                Err(Nsga2Error::InvalidSetting { name, value: p })
            }
        };
        probability("crossover_probability", config.crossover_probability)?;
        if let Some(p) = config.mutation_probability {
            probability("mutation_probability", p)?;
        }
        for (name, eta) in [("eta_c", config.eta_c), ("eta_m", config.eta_m)] {
            if !(eta.is_finite() && eta >= 0.0) {
                return Err(Nsga2Error::InvalidSetting { name, value: eta });
            }
        }
        Ok(Nsga2 {
            config,
            dims,
            rng: Stream::new(seed),
            population: Vec::new(),
            pending: None,
            objectives: None,
            generation: 0,
            evaluations: 0,
        })
    }

    /// The settings.
    pub fn config(&self) -> &Nsga2Config {
        &self.config
    }

    /// Dimension of the unit cube searched.
    pub fn dims(&self) -> usize {
        self.dims
    }

    /// Generations told so far (the random initial one included).
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Scores told so far.
    pub fn evaluations(&self) -> u64 {
        self.evaluations
    }

    /// The current population (the survivors of the last `tell`).
    pub fn population(&self) -> &[Member] {
        &self.population
    }

    /// The feasible members of the population that no other feasible member dominates (all
    /// copies of a duplicated point). Empty while no feasible score has been told.
    pub fn front(&self) -> Vec<&Member> {
        let feasible: Vec<&Member> = self
            .population
            .iter()
            .filter(|m| m.score.as_ref().is_some_and(|s| s.violation == 0.0))
            .collect();
        let objectives: Vec<Vec<f64>> = feasible
            .iter()
            .map(|m| {
                m.score
                    .as_ref()
                    .map(|s| s.objectives.clone())
                    .unwrap_or_default()
            })
            .collect();
        non_dominated(&objectives)
            .into_iter()
            .map(|i| feasible[i])
            .collect()
    }

    /// The next generation to evaluate: `config.population` points of [0,1]^d. The first is
    /// uniform random; later ones are children of the population. Asking again before `tell`
    /// returns the same points and draws nothing.
    pub fn ask(&mut self) -> Vec<Vec<f64>> {
        if let Some(p) = &self.pending {
            return p.clone();
        }
        let points = if self.population.is_empty() {
            let (n, d) = (self.config.population, self.dims);
            (0..n)
                .map(|_| (0..d).map(|_| self.rng.uniform()).collect())
                .collect()
        } else {
            self.offspring()
        };
        self.pending = Some(points.clone());
        points
    }

    /// Scores of the points of the last `ask`, in order; `None` marks a failed evaluation.
    ///
    /// A score with a NaN or infinite objective or violation counts as failed; a negative
    /// violation as 0. On error nothing changes and the same points stay pending.
    pub fn tell(&mut self, scores: &[Option<Score>]) -> Result<(), Nsga2Error> {
        let pending = self.pending.as_ref().ok_or(Nsga2Error::NotAsked)?;
        if scores.len() != pending.len() {
            return Err(Nsga2Error::WrongCount {
                expected: pending.len(),
                got: scores.len(),
            });
        }
        let mut m = self.objectives;
        for (index, s) in scores.iter().enumerate() {
            if let Some(s) = s {
                let expected = *m.get_or_insert(s.objectives.len());
                if s.objectives.len() != expected || expected == 0 {
                    return Err(Nsga2Error::ObjectiveCount {
                        index,
                        expected: expected.max(1),
                        got: s.objectives.len(),
                    });
                }
            }
        }
        self.objectives = m;
        let pending = self.pending.take().unwrap_or_default();
        let mut all = std::mem::take(&mut self.population);
        all.extend(pending.into_iter().zip(scores).map(|(point, s)| Member {
            point,
            score: s.as_ref().and_then(sanitize),
        }));
        self.population = survivors(all, self.config.population);
        self.generation += 1;
        self.evaluations += scores.len() as u64;
        Ok(())
    }

    /// Children of the population: binary tournaments, SBX, polynomial mutation.
    fn offspring(&mut self) -> Vec<Vec<f64>> {
        let (rank, crowd) = rank_and_crowding(&self.population);
        let n = self.config.population;
        let pm = self
            .config
            .mutation_probability
            .unwrap_or(1.0 / self.dims as f64);
        let mut children = Vec::with_capacity(n + 1);
        while children.len() < n {
            let a = self.tournament(&rank, &crowd);
            let b = self.tournament(&rank, &crowd);
            let mut c1 = self.population[a].point.clone();
            let mut c2 = self.population[b].point.clone();
            if self.rng.uniform() < self.config.crossover_probability {
                self.sbx(&mut c1, &mut c2);
            }
            self.mutate(&mut c1, pm);
            self.mutate(&mut c2, pm);
            children.push(c1);
            children.push(c2);
        }
        children.truncate(n);
        children
    }

    /// Index of the better of two members drawn at random: lower rank, then larger crowding
    /// distance, then the first drawn.
    fn tournament(&mut self, rank: &[usize], crowd: &[f64]) -> usize {
        let n = self.population.len();
        let i = self.rng.below(n);
        let j = self.rng.below(n);
        if rank[j] < rank[i] || (rank[j] == rank[i] && crowd[j] > crowd[i]) {
            j
        } else {
            i
        }
    }

    /// Simulated binary crossover, each coordinate with probability 1/2, the children's
    /// values swapped with probability 1/2. The children are clamped to [0,1] (repair).
    fn sbx(&mut self, c1: &mut [f64], c2: &mut [f64]) {
        let power = 1.0 / (self.config.eta_c + 1.0);
        for k in 0..c1.len() {
            if self.rng.uniform() >= 0.5 {
                continue;
            }
            let (y1, y2) = if c1[k] < c2[k] {
                (c1[k], c2[k])
            } else {
                (c2[k], c1[k])
            };
            if y2 - y1 <= 1e-14 {
                continue;
            }
            let u = self.rng.uniform();
            let beta = if u <= 0.5 {
                (2.0 * u).powf(power)
            } else {
                (0.5 / (1.0 - u)).powf(power)
            };
            let lo = (0.5 * ((y1 + y2) - beta * (y2 - y1))).clamp(0.0, 1.0);
            let hi = (0.5 * ((y1 + y2) + beta * (y2 - y1))).clamp(0.0, 1.0);
            if self.rng.uniform() < 0.5 {
                c1[k] = hi;
                c2[k] = lo;
            } else {
                c1[k] = lo;
                c2[k] = hi;
            }
        }
    }

    /// Polynomial mutation on a unit range, each coordinate with probability `pm`, the
    /// result clamped to [0,1] (repair).
    fn mutate(&mut self, c: &mut [f64], pm: f64) {
        let power = 1.0 / (self.config.eta_m + 1.0);
        for x in c.iter_mut() {
            if self.rng.uniform() >= pm {
                continue;
            }
            let u = self.rng.uniform();
            let delta = if u < 0.5 {
                (2.0 * u).powf(power) - 1.0
            } else {
                1.0 - (2.0 * (1.0 - u)).powf(power)
            };
            *x = (*x + delta).clamp(0.0, 1.0);
        }
    }
}

/// The score as ranked: `None` for anything not a finite evaluation.
fn sanitize(s: &Score) -> Option<Score> {
    let finite = s.objectives.iter().all(|x| x.is_finite()) && s.violation.is_finite();
    finite.then(|| Score {
        objectives: s.objectives.clone(),
        violation: s.violation.max(0.0),
    })
}

/// Fronts under constrained domination (Deb 2002): feasible members by Pareto rank first,
/// then infeasible ones by violation (equal violations share a front), then failures.
fn constrained_fronts(members: &[Member]) -> Vec<Vec<usize>> {
    let mut feasible = Vec::new();
    let mut infeasible = Vec::new();
    let mut failed = Vec::new();
    for (i, m) in members.iter().enumerate() {
        match &m.score {
            Some(s) if s.violation == 0.0 => feasible.push(i),
            Some(_) => infeasible.push(i),
            None => failed.push(i),
        }
    }
    let objectives: Vec<Vec<f64>> = feasible
        .iter()
        .map(|&i| objectives_of(&members[i]).to_vec())
        .collect();
    let mut out: Vec<Vec<usize>> = fronts(&objectives)
        .into_iter()
        .map(|f| f.into_iter().map(|k| feasible[k]).collect())
        .collect();
    let violation = |i: usize| {
        members[i]
            .score
            .as_ref()
            .map_or(f64::INFINITY, |s| s.violation)
    };
    infeasible.sort_by(|&a, &b| violation(a).total_cmp(&violation(b)).then(a.cmp(&b)));
    for group in infeasible.chunk_by(|&a, &b| violation(a) == violation(b)) {
        out.push(group.to_vec());
    }
    if !failed.is_empty() {
        out.push(failed);
    }
    out
}

fn objectives_of(m: &Member) -> &[f64] {
    m.score.as_ref().map_or(&[], |s| &s.objectives)
}

/// Crowding distances of a front's members in objective space; zero for failures, which
/// have no objectives.
fn front_crowding(members: &[Member], front: &[usize]) -> Vec<f64> {
    if members[front[0]].score.is_none() {
        return vec![0.0; front.len()];
    }
    let objectives: Vec<Vec<f64>> = front
        .iter()
        .map(|&i| objectives_of(&members[i]).to_vec())
        .collect();
    let local: Vec<usize> = (0..front.len()).collect();
    crowding_distance(&objectives, &local)
}

/// Per member: its front's rank and its crowding distance within that front.
fn rank_and_crowding(members: &[Member]) -> (Vec<usize>, Vec<f64>) {
    let mut rank = vec![0; members.len()];
    let mut crowd = vec![0.0; members.len()];
    for (r, f) in constrained_fronts(members).iter().enumerate() {
        for (&i, c) in f.iter().zip(front_crowding(members, f)) {
            rank[i] = r;
            crowd[i] = c;
        }
    }
    (rank, crowd)
}

/// The `n` best of `all`: whole fronts in rank order, the last one cut by crowding distance
/// (largest first, ties by position, parents before children).
fn survivors(all: Vec<Member>, n: usize) -> Vec<Member> {
    let mut keep: Vec<usize> = Vec::with_capacity(n);
    for f in constrained_fronts(&all) {
        if keep.len() + f.len() <= n {
            keep.extend(&f);
            continue;
        }
        let crowd = front_crowding(&all, &f);
        let mut order: Vec<usize> = (0..f.len()).collect();
        order.sort_by(|&a, &b| crowd[b].total_cmp(&crowd[a]).then(f[a].cmp(&f[b])));
        keep.extend(order.iter().take(n - keep.len()).map(|&k| f[k]));
        break;
    }
    keep.sort_unstable();
    let mut all: Vec<Option<Member>> = all.into_iter().map(Some).collect();
    keep.iter().filter_map(|&i| all[i].take()).collect()
}

/// Constrained domination of Deb 2002 between two evaluations (`None` = failed): a feasible
/// score beats an infeasible one, a smaller violation a larger one, a failure nothing.
pub fn constrained_dominates(a: Option<&Score>, b: Option<&Score>) -> bool {
    match (a, b) {
        (None, _) => false,
        (Some(_), None) => true,
        (Some(a), Some(b)) => match (a.violation > 0.0, b.violation > 0.0) {
            (false, false) => dominates(&a.objectives, &b.objectives),
            (false, true) => true,
            (true, false) => false,
            (true, true) => a.violation < b.violation,
        },
    }
}

/// One island as an [`AskTell`] optimizer: its points are instance 0's.
impl AskTell for Nsga2 {
    fn ask(&mut self) -> Vec<(usize, Vec<f64>)> {
        Nsga2::ask(self).into_iter().map(|p| (0, p)).collect()
    }

    fn tell(
        &mut self,
        _asked: &[(usize, Vec<f64>)],
        scores: &[Option<Score>],
    ) -> Result<(), SearchError> {
        Ok(Nsga2::tell(self, scores)?)
    }
}

#[cfg(test)]
mod tests {
    use super::super::hypervolume::hypervolume;
    use super::*;

    fn zdt1(u: &[f64]) -> Vec<f64> {
        let g = 1.0 + 9.0 * u[1..].iter().sum::<f64>() / (u.len() - 1) as f64;
        vec![u[0], g * (1.0 - (u[0] / g).sqrt())]
    }

    /// Runs NSGA-II on ZDT1 for `evaluations` and returns the front's hypervolume vs (1,1).
    fn zdt1_hypervolume(dims: usize, evaluations: u64, seed: u64) -> f64 {
        let mut opt = Nsga2::new(Nsga2Config::default(), dims, seed).unwrap();
        while opt.evaluations() < evaluations {
            let pts = opt.ask();
            let scores: Vec<Option<Score>> =
                pts.iter().map(|u| Some(Score::feasible(zdt1(u)))).collect();
            opt.tell(&scores).unwrap();
        }
        let front: Vec<Vec<f64>> = opt
            .front()
            .iter()
            .map(|m| objectives_of(m).to_vec())
            .collect();
        hypervolume(&front, &[1.0, 1.0]).unwrap()
    }

    #[test]
    fn zdt1_30_variables_reaches_hypervolume_065_in_10000_evaluations() {
        for seed in [1, 2, 3] {
            let hv = zdt1_hypervolume(30, 10_000, seed);
            eprintln!("ZDT1 seed {seed}: hypervolume {hv:.4} after 10,000 evaluations");
            assert!(hv >= 0.65, "seed {seed}: {hv}");
        }
    }

    #[test]
    fn points_stay_in_the_box_even_at_its_faces() {
        // objectives that drive every coordinate to a face: the first half to 0, the rest to 1
        let d = 6;
        let mut opt = Nsga2::new(Nsga2Config::default(), d, 4).unwrap();
        let mut at_face = 0;
        for _ in 0..60 {
            let pts = opt.ask();
            for p in &pts {
                assert_eq!(p.len(), d);
                assert!(p.iter().all(|x| (0.0..=1.0).contains(x)), "{p:?}");
                at_face += p.iter().filter(|&&x| x == 0.0 || x == 1.0).count();
            }
            let scores: Vec<Option<Score>> = pts
                .iter()
                .map(|u| {
                    let a: f64 = u[..d / 2].iter().sum();
                    let b: f64 = u[d / 2..].iter().map(|x| 1.0 - x).sum();
                    Some(Score::feasible(vec![a + 0.1 * b, b + 0.1 * a]))
                })
                .collect();
            opt.tell(&scores).unwrap();
        }
        assert!(at_face > 0, "repair puts points on the faces");
        let best: f64 = opt
            .front()
            .iter()
            .map(|m| objectives_of(m).iter().sum::<f64>())
            .fold(f64::INFINITY, f64::min);
        assert!(best < 0.05, "converged towards the faces: {best}");
    }

    fn run_a_few(opt: &mut Nsga2, gens: usize) {
        for _ in 0..gens {
            let pts = opt.ask();
            let scores: Vec<Option<Score>> = pts
                .iter()
                .enumerate()
                .map(|(k, u)| {
                    // every 7th fails, every 5th is infeasible, to carry all kinds of state
                    (k % 7 != 3).then(|| Score {
                        objectives: zdt1(u),
                        violation: if k % 5 == 1 { u[1] } else { 0.0 },
                    })
                })
                .collect();
            opt.tell(&scores).unwrap();
        }
    }

    #[test]
    fn json_save_and_restore_continues_bitwise() {
        let mut a = Nsga2::new(Nsga2Config::default(), 12, 9).unwrap();
        run_a_few(&mut a, 5);
        let pending = a.ask(); // saved with a pending batch too
        let json = serde_json::to_string(&a).unwrap();
        let mut b: Nsga2 = serde_json::from_str(&json).unwrap();
        assert_eq!(serde_json::to_string(&b).unwrap(), json);
        let bits =
            |v: &[Vec<f64>]| -> Vec<u64> { v.iter().flatten().map(|x| x.to_bits()).collect() };
        assert_eq!(bits(&b.ask()), bits(&pending));
        run_a_few(&mut a, 4);
        run_a_few(&mut b, 4);
        assert_eq!(bits(&a.ask()), bits(&b.ask()));
        assert_eq!(a.population(), b.population());
        // and a different seed gives a different run
        let mut c = Nsga2::new(Nsga2Config::default(), 12, 10).unwrap();
        assert_ne!(
            bits(&c.ask()),
            bits(&Nsga2::new(Nsga2Config::default(), 12, 9).unwrap().ask())
        );
    }

    #[test]
    fn failures_and_infeasible_points_rank_last() {
        let mut opt = Nsga2::new(
            Nsga2Config {
                population: 6,
                ..Nsga2Config::default()
            },
            2,
            1,
        )
        .unwrap();
        let pts = opt.ask();
        let told = vec![
            None,
            Some(Score {
                objectives: vec![0.0, 0.0],
                violation: 2.0,
            }),
            Some(Score::feasible(vec![1.0, 2.0])),
            Some(Score {
                objectives: vec![f64::NAN, 0.0],
                violation: 0.0,
            }),
            Some(Score {
                objectives: vec![0.0, 0.0],
                violation: 1.0,
            }),
            Some(Score::feasible(vec![2.0, 1.0])),
        ];
        opt.tell(&told).unwrap();
        let (rank, _) = rank_and_crowding(opt.population());
        // feasible front, violation 1, violation 2, failures (the NaN one included)
        assert_eq!(rank, vec![3, 2, 0, 3, 1, 0]);
        assert_eq!(opt.front().len(), 2);
        assert!(
            opt.front()
                .iter()
                .all(|m| m.point == pts[2] || m.point == pts[5])
        );
        // the next generation: children of these, with everyone failing, is survivable
        let kids = opt.ask();
        opt.tell(&vec![None; kids.len()]).unwrap();
        assert_eq!(opt.population().len(), 6);
        assert_eq!(
            opt.front().len(),
            2,
            "failed children do not displace the front"
        );
        assert!(constrained_dominates(told[5].as_ref(), told[4].as_ref()));
        assert!(constrained_dominates(told[4].as_ref(), told[1].as_ref()));
        assert!(constrained_dominates(told[1].as_ref(), None));
        assert!(!constrained_dominates(None, None));
        assert!(!constrained_dominates(told[2].as_ref(), told[5].as_ref()));
    }

    #[test]
    fn survivors_keep_their_points_and_scores() {
        let mut opt = Nsga2::new(Nsga2Config::default(), 5, 3).unwrap();
        let mut told: Vec<(Vec<f64>, Score)> = Vec::new();
        for _ in 0..10 {
            let pts = opt.ask();
            let scores: Vec<Option<Score>> =
                pts.iter().map(|u| Some(Score::feasible(zdt1(u)))).collect();
            told.extend(pts.iter().cloned().zip(scores.iter().flatten().cloned()));
            opt.tell(&scores).unwrap();
        }
        assert_eq!(opt.evaluations(), 1000);
        for m in opt.population() {
            let s = m.score.as_ref().unwrap();
            assert!(told.iter().any(|(p, t)| p == &m.point && t == s));
        }
    }

    #[test]
    fn misuse_is_an_error_and_changes_nothing() {
        assert_eq!(
            Nsga2::new(Nsga2Config::default(), 0, 1).unwrap_err(),
            Nsga2Error::NoDimensions
        );
        assert!(matches!(
            Nsga2::new(
                Nsga2Config {
                    eta_c: f64::NAN,
                    ..Nsga2Config::default()
                },
                3,
                1
            ),
            Err(Nsga2Error::InvalidSetting { name: "eta_c", .. })
        ));
        let mut opt = Nsga2::new(Nsga2Config::default(), 3, 1).unwrap();
        assert_eq!(opt.tell(&[]), Err(Nsga2Error::NotAsked));
        let pts = opt.ask();
        assert_eq!(opt.ask(), pts, "asking twice gives the same batch");
        assert_eq!(
            opt.tell(&[None]),
            Err(Nsga2Error::WrongCount {
                expected: 100,
                got: 1
            })
        );
        let mut scores = vec![Some(Score::feasible(vec![1.0, 2.0])); 100];
        scores[7] = Some(Score::feasible(vec![1.0]));
        assert_eq!(
            opt.tell(&scores),
            Err(Nsga2Error::ObjectiveCount {
                index: 7,
                expected: 2,
                got: 1
            })
        );
        assert_eq!(opt.ask(), pts);
        assert_eq!(opt.evaluations(), 0);
    }

    /// moors's NSGA-II on ZDT1 (30 variables) for 100 + 99 x 100 = 10,000 new points: SBX 15,
    /// Gaussian mutation (per gene 1/30, sigma 0.1, the best of the settings tried), clamp
    /// repair. moors re-evaluates the parents each generation; those calls are not counted.
    fn moors_zdt1_hypervolume(seed: u64) -> f64 {
        use moors::{
            NoConstraints, NoDuplicatesCleaner,
            algorithms::Nsga2Builder,
            operators::{
                GaussianMutation, RandomSamplingFloat, RepairOperator, SimulatedBinaryCrossover,
            },
        };
        use ndarray::{Array2, ArrayViewMut1};

        #[derive(Debug)]
        struct Clamp;
        impl RepairOperator for Clamp {
            fn repair(&self, mut x: ArrayViewMut1<f64>) {
                x.mapv_inplace(|g| g.clamp(0.0, 1.0));
            }
        }
        fn fitness(pop: &Array2<f64>) -> Array2<f64> {
            let mut out = Array2::zeros((pop.nrows(), 2));
            for (i, row) in pop.outer_iter().enumerate() {
                let f = zdt1(row.as_slice().expect("rows are contiguous"));
                out[[i, 0]] = f[0];
                out[[i, 1]] = f[1];
            }
            out
        }
        let mut alg = Nsga2Builder::default()
            .fitness_fn(fitness)
            .constraints_fn(NoConstraints)
            .sampler(RandomSamplingFloat::new(0.0, 1.0))
            .crossover(SimulatedBinaryCrossover::new(15.0))
            .mutation(GaussianMutation::new(1.0 / 30.0, 0.1))
            .repair(Clamp)
            .duplicates_cleaner(NoDuplicatesCleaner)
            .num_vars(30)
            .population_size(100)
            .num_offsprings(100)
            .num_iterations(99)
            .crossover_rate(0.9)
            .mutation_rate(1.0)
            .keep_infeasible(false)
            .verbose(false)
            .seed(seed)
            .build()
            .expect("moors NSGA-II builds");
        alg.run().expect("moors NSGA-II runs");
        let best = alg.population.expect("moors has a population").best();
        let front: Vec<Vec<f64>> = best.fitness.outer_iter().map(|r| r.to_vec()).collect();
        hypervolume(&front, &[1.0, 1.0]).unwrap()
    }

    fn median(mut v: Vec<f64>) -> f64 {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    }

    #[test]
    fn zdt1_hypervolume_is_close_to_moors_at_equal_evaluations() {
        let ours = median((1..=3).map(|s| zdt1_hypervolume(30, 10_000, s)).collect());
        let theirs = median((1..=3).map(moors_zdt1_hypervolume).collect());
        eprintln!(
            "ZDT1 at 10,000 evaluations, median of 3 seeds: ours {ours:.4}, moors {theirs:.4}"
        );
        assert!(theirs > 0.6, "the oracle ran: {theirs}");
        assert!(ours >= theirs - 0.02, "ours {ours} vs moors {theirs}");
    }
}
