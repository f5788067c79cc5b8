//! Bump events of many candidates on the lanes of one [`Simd`] pack: the same right-hand side,
//! RK4 step and statistics as [`integrate`](super::dynamics::integrate) and
//! [`simulate`](super::event::simulate), one candidate per lane.
//!
//! Each lane runs its own candidate on its own clock. A lane whose candidate diverges or
//! reaches the end is given the next candidate of the queue at once, starting from the design
//! state, so a diverging candidate costs its lane only the steps it ran and never poisons its
//! lane-mates (it leaves its lane in the step it is found). When the queue is empty a free
//! lane reruns a running lane's candidate from the start, whose results are never read: its
//! arithmetic is a real candidate's, so it takes no slower paths than its lane-mates.

use super::dynamics::{
    Aux, Candidate, DIVERGENCE_TESTS, FOLD_STEPS, ModelT, N_STATE, State, divergence_tests,
    first_failure, rhs,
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

/// Runs the bump event of every candidate of `cands` on the lanes of `V` and passes each
/// candidate's outcome to `finished` (its index in `cands`, in the order they end). Every lane's
/// arithmetic is the scalar [`simulate`](super::event::simulate)'s, so the outcomes are the
/// same bit for bit. Returns how many samples the pack took (each is one right-hand side and,
/// but for the last, one RK4 step): with lanes refilled at once, a batch of at most `LANES`
/// healthy candidates takes steps + 1, one more per refill round.
#[inline(always)]
pub fn simulate_lanes<V: Simd>(
    m: &ModelT<V::Scalar>,
    cands: &[Candidate<V::Scalar>],
    mut finished: impl FnMut(usize, Outcome),
) -> u64 {
    let Some(first) = cands.first() else {
        return 0;
    };
    let lanes = V::LANES;
    let zero = V::lit(0.0);
    let dt = m.dt;
    let half = V::splat(dt * <V::Scalar as Real>::c(0.5));
    let sixth = V::splat(dt / <V::Scalar as Real>::c(6.0));
    let dt = V::splat(dt);
    let two = V::lit(2.0);
    let fresh = Stats::<V::Scalar>::new(m.bumper_gap, m.rebound_gap);

    let mut cand = Candidate::<V>::splat(first);
    let mut slots = vec![Slot::Free; lanes];
    let mut steps = vec![0u32; lanes];
    let mut queued = 0;
    for (l, slot) in slots.iter_mut().enumerate().take(cands.len()) {
        cand.set_lane(l, &cands[l]);
        *slot = Slot::Runs(l);
        queued = l + 1;
    }
    let mut stats = Stats::<V>::new(m.bumper_gap, m.rebound_gap);
    let mut y: State<V> = [zero; N_STATE];
    let mut base = y;
    let mut acc = y;
    let mut ks = [y; 4];
    let mut tmp = y;
    let mut aux = Aux::<V>::default();
    let mut live = cands.len().min(lanes);
    // Whether every lane is at the same step (until a lane is refilled mid-batch): then the
    // clock's values are the same for all and are formed once.
    let mut lockstep = true;
    let mut samples = 0u64;
    loop {
        samples += 1;
        let road = |steps: &[u32], lockstep: bool, frac: f64| {
            if lockstep {
                V::splat(m.road_position(steps[0] as f64 + frac))
            } else {
                V::from_fn(|l| m.road_position(steps[l] as f64 + frac))
            }
        };
        let mut ended = V::Mask::splat(false);
        let (mut road_half, mut road_next) = (zero, zero);
        // The four right-hand sides of the step in one loop, so that the pack's code holds
        // one copy of `rhs`: the first, at the sample itself, is also the sample's.
        for stage in 0..4 {
            let road_x = match stage {
                0 => {
                    tmp = y;
                    road(&steps, lockstep, 0.0)
                }
                _ => {
                    let h = if stage < 3 { half } else { dt };
                    for i in 0..N_STATE {
                        tmp[i] = y[i] + h * ks[stage - 1][i];
                    }
                    if stage < 3 { road_half } else { road_next }
                }
            };
            rhs(m, &cand, road_x, &tmp, &mut ks[stage], &mut aux);
            if stage > 0 {
                continue;
            }
            let tests: [V::Mask; DIVERGENCE_TESTS] = divergence_tests(m, &y, &aux);
            stats.push(&aux);
            let mut bad = V::Mask::splat(false);
            for t in &tests {
                bad = bad | *t;
            }
            // Lanes whose candidate ends at this sample, diverged or at the last step.
            let at_end = if lockstep {
                steps[0] >= m.steps
            } else {
                steps.iter().any(|&s| s >= m.steps)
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
                if !diverged && steps[l] < m.steps {
                    continue;
                }
                ended.set_lane(l, true);
                if let Slot::Runs(i) = slots[l] {
                    let out = if diverged {
                        Outcome::Diverged(Divergence::from_code(steps[l], first_failure(&tests, l)))
                    } else {
                        Outcome::Ok(stats.lane(l).finish())
                    };
                    finished(i, out);
                    slots[l] = Slot::Free;
                    live -= 1;
                }
            }
            if ended.any() {
                std::hint::cold_path();
                // Ended lanes restart at step 0: in step with the rest only if all restart.
                lockstep = ended.all();
                // Refill from the queue; with none left, copy a running lane's candidate.
                for l in 0..lanes {
                    if !ended.lane(l) {
                        continue;
                    }
                    if queued < cands.len() {
                        cand.set_lane(l, &cands[queued]);
                        slots[l] = Slot::Runs(queued);
                        queued += 1;
                        live += 1;
                    } else if let Some(donor) = slots.iter().position(|s| *s != Slot::Free) {
                        let Slot::Runs(i) = slots[donor] else {
                            unreachable!("a running lane")
                        };
                        cand.set_lane(l, &cands[i]);
                    }
                    steps[l] = 0;
                    stats.set_lane(l, &fresh);
                    for x in [&mut y, &mut base, &mut acc, &mut ks[0]] {
                        for v in x.iter_mut() {
                            v.set_lane(l, <V::Scalar as Real>::c(0.0));
                        }
                    }
                }
                if live == 0 {
                    return samples;
                }
            }
            (road_half, road_next) = (road(&steps, lockstep, 0.5), road(&steps, lockstep, 1.0));
        }
        let [k1, k2, k3, k4] = &ks;
        for i in 0..N_STATE {
            acc[i] += sixth * (k1[i] + two * (k2[i] + k3[i]) + k4[i]);
        }
        // The fold of `integrate`, on each lane's own clock.
        let folds = |s: u32| (s + 1).is_multiple_of(FOLD_STEPS);
        let mut fold = V::Mask::splat(lockstep && folds(steps[0]));
        if !lockstep {
            for (l, &s) in steps.iter().enumerate() {
                fold.set_lane(l, folds(s));
            }
        }
        if fold.any() {
            std::hint::cold_path();
            for i in 0..N_STATE {
                base[i] = V::select(fold, base[i] + acc[i], base[i]);
                acc[i] = V::select(fold, zero, acc[i]);
            }
        }
        for i in 0..N_STATE {
            y[i] = base[i] + acc[i];
        }
        for (l, s) in steps.iter_mut().enumerate() {
            if ended.lane(l) {
                // Refilled: it starts at the design state in the next sample.
                for x in [&mut y, &mut base, &mut acc] {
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
