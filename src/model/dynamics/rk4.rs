//! The integration of the bump event: one classic RK4 step with the folding of its increments,
//! written once for a scalar (the CPU reference, [`integrate`]) and for the lanes of a pack
//! (`model::lanes`). The kernel's `bump_main` loop body follows [`rk4_step`].

use super::{Aux, Candidate, ModelT, N_STATE, Observer, State, divergence, rhs, time};
use crate::model::outcome::Divergence;
use crate::model::real::Real;
use crate::model::simd::{Mask, Simd};

/// Steps between the folds of the state's increments into the state (`integrate`; the
/// kernel's `bump_main`): about the square root of the ratio of a position to its increment
/// per step. Measured on 200 random designs in f32: r4's p99 error from the integration 4.6e-6
/// without (1), 3.0e-6 at 8, 2.6e-6 at 32, 3.0e-6 at 128.
pub const FOLD_STEPS: u32 = 32;

/// The integrator's state. The state is held as `base + acc`: each step's increment goes to
/// `acc`, which is folded into `base` every [`FOLD_STEPS`] steps, so the increments are rounded
/// against their own sum rather than against the state (in f32 that halves r4's error from the
/// integration). Plain sums, with no identity a compiler could fold away.
#[derive(Clone, Copy, Debug)]
pub struct Rk4<V: Simd> {
    /// The state at the current sample, `base + acc`.
    pub y: State<V>,
    pub base: State<V>,
    pub acc: State<V>,
    /// The step's four right-hand sides; `ks[0]`, k1, is the sample's.
    pub ks: [State<V>; 4],
    /// The state a stage's right-hand side is evaluated at.
    stage_state: State<V>,
    /// dt, dt / 2, dt / 6 and 2.
    dt: V,
    half: V,
    sixth: V,
    two: V,
}

impl<V: Simd> Rk4<V> {
    /// An integration of model `m` from state `y0`.
    #[inline(always)]
    pub fn new(m: &ModelT<V>, y0: State<V>) -> Self {
        let zero = [V::lit(0.0); N_STATE];
        let dt = m.dt;
        Self {
            y: y0,
            base: y0,
            acc: zero,
            ks: [zero; 4],
            stage_state: zero,
            dt: V::splat(dt),
            half: V::splat(dt * <V::Scalar as Real>::c(0.5)),
            sixth: V::splat(dt / <V::Scalar as Real>::c(6.0)),
            two: V::lit(2.0),
        }
    }
}

/// The rest of a step, once its sample is taken: the bump's start at the step's middle and
/// end, and the lanes whose increments fold into the state after it.
#[derive(Clone, Copy, Debug)]
pub struct StepPlan<V: Simd> {
    pub road_half: V,
    pub road_next: V,
    pub fold: V::Mask,
}

/// What an integration does at each sample, between the step's first right-hand side (k1,
/// the sample's) and the other three.
pub trait Sampler<V: Simd> {
    /// The model (the candidates' cars and the event) and the candidates the right-hand
    /// sides are evaluated for.
    fn model(&self) -> &ModelT<V>;
    fn candidate(&self) -> &Candidate<V>;

    /// Takes the sample: the state `rk.y`, its right-hand side `rk.ks[0]` and `aux`. Returns
    /// how the step goes on, or None to stop before it. It may change `rk`, the model and
    /// the candidate (the lanes refill a lane there).
    fn sample(&mut self, rk: &mut Rk4<V>, aux: &Aux<V>) -> Option<StepPlan<V>>;
}

/// One sample and, unless `at` stops there, one classic RK4 step of `at`'s model from it with
/// the fold of its increment; false where `at` stopped. The bump's start is at `road_x` at the sample.
/// The four right-hand sides are evaluated in one loop, so the code holds one copy of `rhs`
/// (on packs the larger part of the event's code); `aux` holds the last one's values.
#[inline(always)]
pub fn rk4_step<V: Simd, S: Sampler<V>>(
    road_x: V,
    rk: &mut Rk4<V>,
    aux: &mut Aux<V>,
    at: &mut S,
) -> bool {
    let zero = V::lit(0.0);
    let mut plan = StepPlan {
        road_half: zero,
        road_next: zero,
        fold: V::Mask::splat(false),
    };
    for stage in 0..4 {
        let road_x = match stage {
            0 => {
                rk.stage_state = rk.y;
                road_x
            }
            _ => {
                let h = if stage < 3 { rk.half } else { rk.dt };
                for i in 0..N_STATE {
                    rk.stage_state[i] = rk.y[i] + h * rk.ks[stage - 1][i];
                }
                if stage < 3 {
                    plan.road_half
                } else {
                    plan.road_next
                }
            }
        };
        rhs(
            at.model(),
            at.candidate(),
            road_x,
            &rk.stage_state,
            &mut rk.ks[stage],
            aux,
        );
        if stage == 0 {
            match at.sample(rk, aux) {
                Some(p) => plan = p,
                None => return false,
            }
        }
    }
    let [k1, k2, k3, k4] = &rk.ks;
    for i in 0..N_STATE {
        rk.acc[i] += rk.sixth * (k1[i] + rk.two * (k2[i] + k3[i]) + k4[i]);
    }
    if plan.fold.any() {
        std::hint::cold_path();
        for i in 0..N_STATE {
            rk.base[i] = V::select(plan.fold, rk.base[i] + rk.acc[i], rk.base[i]);
            rk.acc[i] = V::select(plan.fold, zero, rk.acc[i]);
        }
    }
    for i in 0..N_STATE {
        rk.y[i] = rk.base[i] + rk.acc[i];
    }
    true
}

/// Integrates the event from state `y0` with classic RK4, sampling every step
/// (t = step * dt) into `obs`; stops at the first sample past the divergence limits.
pub fn integrate<T: Real, O: Observer<T>>(
    m: &ModelT<T>,
    cand: &Candidate<T>,
    y0: State<T>,
    obs: &mut O,
) -> Result<(), Divergence> {
    /// The scalar's sample: the divergence tests, then the observer.
    struct Samples<'a, T: Real, O> {
        m: &'a ModelT<T>,
        cand: &'a Candidate<T>,
        obs: &'a mut O,
        step: u32,
        diverged: Option<Divergence>,
    }
    impl<T: Real, O: Observer<T>> Sampler<T> for Samples<'_, T, O> {
        #[inline(always)]
        fn model(&self) -> &ModelT<T> {
            self.m
        }
        #[inline(always)]
        fn candidate(&self) -> &Candidate<T> {
            self.cand
        }
        #[inline(always)]
        fn sample(&mut self, rk: &mut Rk4<T>, aux: &Aux<T>) -> Option<StepPlan<T>> {
            let (m, n) = (self.m, self.step);
            let code = divergence(m, &rk.y, aux);
            if code != 0 {
                self.diverged = Some(Divergence::from_code(n, code));
                return None;
            }
            let step = n as f64;
            self.obs.sample(n, time(m.event.step, step), &rk.y, aux);
            if n == m.steps {
                return None;
            }
            Some(StepPlan {
                road_half: m.road_position(step + 0.5),
                road_next: m.road_position(step + 1.0),
                fold: (n + 1).is_multiple_of(FOLD_STEPS),
            })
        }
    }
    let mut rk = Rk4::new(m, y0);
    let mut aux = Aux::default();
    let mut at = Samples {
        m,
        cand,
        obs,
        step: 0,
        diverged: None,
    };
    for n in 0..=m.steps {
        at.step = n;
        if !rk4_step(m.road_position(n as f64), &mut rk, &mut aux, &mut at) {
            break;
        }
    }
    at.diverged.map_or(Ok(()), Err)
}
