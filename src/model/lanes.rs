//! Bump events of many candidates on the lanes of one [`Simd`] pack: the same right-hand side,
//! RK4 step ([`rk4_step`]) and statistics as [`integrate`](super::dynamics::integrate) and
//! [`simulate`](super::event::simulate), one candidate per lane.
//!
//! Each lane runs its own candidate on its own clock. A lane whose candidate diverges or
//! reaches the end is given the next candidate of the queue at once, starting from the design
//! state, so a diverging candidate costs its lane only the steps it ran and never poisons its
//! lane-mates (it leaves its lane in the step it is found). When the queue is empty a free
//! lane reruns a running lane's candidate from the start, whose results are never read: its
//! arithmetic is a real candidate's, so it takes no slower paths than its lane-mates.
//!
//! Each candidate brings its car (MODEL.md 2.1): a lane given a candidate is given its car's
//! constants too (`ModelT::set_lane`), so the lanes of a pack may hold as many cars as lanes.

use super::dynamics::{
    Aux, Candidate, DIVERGENCE_TESTS, FOLD_STEPS, ModelT, N_STATE, Rk4, Sampler, StepPlan,
    divergence_tests, first_failure, rk4_step,
};
use super::event::Stats;
use super::outcome::{Divergence, Outcome};
use super::real::Real;
use super::simd::{Mask, Simd};

/// What each lane holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Slot {
    /// Candidate `i` of the batch.
    Runs(usize),
    /// Nothing to read: a copy of another lane's candidate.
    Free,
}

/// One candidate of a batch on one event: its constants and its car's.
#[derive(Clone, Copy, Debug)]
pub struct Job<'a, T: Real> {
    /// The candidate's car on the event (every job of a batch has the same event).
    pub car: &'a ModelT<T>,
    pub cand: Candidate<T>,
}

/// Runs the bump event of every candidate of `jobs` on the lanes of `V` and passes each
/// candidate's outcome to `finished` (its index in `jobs`, in the order they end). Every lane's
/// arithmetic is the scalar [`simulate`](super::event::simulate)'s on the lane's car, so the
/// outcomes are the same bit for bit. Returns how many samples the pack took (each is one
/// right-hand side and, but for the last, one RK4 step): with lanes refilled at once, a batch
/// of at most `LANES` healthy candidates takes steps + 1, one more per refill round.
#[inline(always)]
pub fn simulate_lanes<V: Simd>(
    jobs: &[Job<'_, V::Scalar>],
    finished: impl FnMut(usize, Outcome),
) -> u64 {
    let Some(first) = jobs.first() else {
        return 0;
    };
    let lanes = V::LANES;
    let m = first.car;
    let mut at = Scheduler {
        jobs,
        finished,
        model: ModelT::<V>::splat(m),
        cars: vec![m; lanes],
        cand: Candidate::<V>::splat(&first.cand),
        slots: vec![Slot::Free; lanes],
        steps: vec![0u32; lanes],
        queued: 0,
        live: jobs.len().min(lanes),
        lockstep: true,
        stats: Stats::<V>::new(m.bumper_gap, m.rebound_gap),
        ended: V::Mask::splat(false),
    };
    for l in 0..jobs.len().min(lanes) {
        at.give(l, l);
        at.slots[l] = Slot::Runs(l);
        at.queued = l + 1;
    }
    let mut rk = Rk4::new(&at.model, [V::lit(0.0); N_STATE]);
    let mut aux = Aux::<V>::default();
    let mut samples = 0u64;
    loop {
        samples += 1;
        let road_x = at.road(0.0);
        if !rk4_step(road_x, &mut rk, &mut aux, &mut at) {
            return samples;
        }
        for (l, s) in at.steps.iter_mut().enumerate() {
            if at.ended.lane(l) {
                // Refilled: it starts at the design state in the next sample.
                for x in [&mut rk.y, &mut rk.base, &mut rk.acc] {
                    for v in x.iter_mut() {
                        v.set_lane(l, <V::Scalar as Real>::c(0.0));
                    }
                }
            } else {
                *s += 1;
            }
        }
    }
}

/// The lanes' scheduler: which candidate each lane runs and at which step, and their
/// statistics.
struct Scheduler<'a, V: Simd, F> {
    jobs: &'a [Job<'a, V::Scalar>],
    finished: F,
    /// Each lane's car, and the car each lane holds.
    model: ModelT<V>,
    cars: Vec<&'a ModelT<V::Scalar>>,
    cand: Candidate<V>,
    slots: Vec<Slot>,
    steps: Vec<u32>,
    /// Jobs of `jobs` given to a lane so far, and those still running.
    queued: usize,
    live: usize,
    /// Whether every lane is at the same step (until a lane is refilled mid-batch): then the
    /// clock's values are the same for all and are formed once.
    lockstep: bool,
    stats: Stats<V>,
    /// Lanes whose candidate ended at this sample, diverged or at the last step.
    ended: V::Mask,
}

impl<V: Simd, F: FnMut(usize, Outcome)> Scheduler<'_, V, F> {
    /// The bump's start at each lane's step plus `frac`.
    #[inline(always)]
    fn road(&self, frac: f64) -> V {
        let m = &self.model;
        if self.lockstep {
            V::splat(m.road_position(self.steps[0] as f64 + frac))
        } else {
            V::from_fn(|l| m.road_position(self.steps[l] as f64 + frac))
        }
    }

    /// Gives lane `l` job `j`'s candidate and car, and fresh statistics for that car.
    fn give(&mut self, l: usize, j: usize) {
        let job = &self.jobs[j];
        self.cand.set_lane(l, &job.cand);
        if !std::ptr::eq(self.cars[l], job.car) {
            self.model.set_lane(l, job.car);
            self.cars[l] = job.car;
        }
        let fresh = Stats::<V::Scalar>::new(job.car.bumper_gap, job.car.rebound_gap);
        self.stats.set_lane(l, &fresh);
    }
}

impl<V: Simd, F: FnMut(usize, Outcome)> Sampler<V> for Scheduler<'_, V, F> {
    #[inline(always)]
    fn model(&self) -> &ModelT<V> {
        &self.model
    }

    #[inline(always)]
    fn candidate(&self) -> &Candidate<V> {
        &self.cand
    }

    #[inline(always)]
    fn sample(&mut self, rk: &mut Rk4<V>, aux: &Aux<V>) -> Option<StepPlan<V>> {
        let (lanes, steps) = (V::LANES, self.model.steps);
        let y = &rk.y;
        let tests: [V::Mask; DIVERGENCE_TESTS] = divergence_tests(&self.model, y, aux);
        self.stats.push(aux);
        let mut bad = V::Mask::splat(false);
        for t in &tests {
            bad = bad | *t;
        }
        let mut ended = V::Mask::splat(false);
        // Whether a lane is at its last step.
        let at_end = if self.lockstep {
            self.steps[0] >= steps
        } else {
            self.steps.iter().any(|&s| s >= steps)
        };
        // (Most samples end nothing: then no lane is looked at.)
        let lanes_to_check = if at_end || bad.any() {
            std::hint::cold_path();
            lanes
        } else {
            0
        };
        for l in 0..lanes_to_check {
            let diverged = bad.lane(l);
            if !diverged && self.steps[l] < steps {
                continue;
            }
            ended.set_lane(l, true);
            if let Slot::Runs(i) = self.slots[l] {
                let out = if diverged {
                    Outcome::Diverged(Divergence::from_code(
                        self.steps[l],
                        first_failure(&tests, l),
                    ))
                } else {
                    Outcome::Ok(self.stats.lane(l).finish())
                };
                (self.finished)(i, out);
                self.slots[l] = Slot::Free;
                self.live -= 1;
            }
        }
        self.ended = ended;
        if ended.any() {
            std::hint::cold_path();
            // Ended lanes restart at step 0: in step with the rest only if all restart.
            self.lockstep = ended.all();
            // Refill from the queue; with none left, copy a running lane's candidate.
            for l in 0..lanes {
                if !ended.lane(l) {
                    continue;
                }
                if self.queued < self.jobs.len() {
                    self.give(l, self.queued);
                    self.slots[l] = Slot::Runs(self.queued);
                    self.queued += 1;
                    self.live += 1;
                } else if let Some(donor) = self.slots.iter().position(|s| *s != Slot::Free) {
                    let Slot::Runs(i) = self.slots[donor] else {
                        unreachable!("a running lane")
                    };
                    self.give(l, i);
                }
                self.steps[l] = 0;
                for x in [&mut rk.y, &mut rk.base, &mut rk.acc, &mut rk.ks[0]] {
                    for v in x.iter_mut() {
                        v.set_lane(l, <V::Scalar as Real>::c(0.0));
                    }
                }
            }
            if self.live == 0 {
                return None;
            }
        }
        // The fold of `integrate`, on each lane's own clock.
        let folds = |s: u32| (s + 1).is_multiple_of(FOLD_STEPS);
        let mut fold = V::Mask::splat(self.lockstep && folds(self.steps[0]));
        if !self.lockstep {
            for (l, &s) in self.steps.iter().enumerate() {
                fold.set_lane(l, folds(s));
            }
        }
        Some(StepPlan {
            road_half: self.road(0.5),
            road_next: self.road(1.0),
            fold,
        })
    }
}
