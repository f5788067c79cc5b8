//! One bump event from the design state to its outputs (MODEL.md 4.7): the statistics that
//! observe every sample, and the optional time history.

use super::dynamics::{Aux, Candidate, ModelT, N_STATE, Observer, Q, State, THETA, integrate};
use super::outcome::{EventOutputs, Outcome, Welford};
use super::params::{MODULE, RODS};
use super::real::Real;
use super::road::Road;
use super::simd::{Mask, Simd};
use super::{Design, Model};

/// Accumulates the outputs of 4.7 sample by sample, one candidate per lane.
#[derive(Clone, Copy, Debug)]
pub struct Stats<V: Simd> {
    pub a_x: Welford<V>,
    pub a_z: Welford<V>,
    pub fz: Welford<V>,
    pub peak_a_x: V,
    pub fz_min: V,
    pub fz_max: V,
    pub ext_min: V,
    pub ext_max: V,
    pub bumper: V::Mask,
    pub rebound: V::Mask,
    pub peak_tension: [V; RODS],
    /// Peak |e_i| of each rod, m.
    pub peak_deflection: [V; RODS],
    /// Module compression past which the bumper / extension past which the rebound spring acts.
    bumper_gap: V,
    rebound_gap: V,
}

impl<V: Simd> Stats<V> {
    pub fn new(bumper_gap: V::Scalar, rebound_gap: V::Scalar) -> Self {
        let zero = V::lit(0.0);
        Self {
            a_x: Welford::default(),
            a_z: Welford::default(),
            fz: Welford::default(),
            peak_a_x: zero,
            fz_min: V::lit(f64::INFINITY),
            fz_max: V::lit(f64::NEG_INFINITY),
            ext_min: V::lit(f64::INFINITY),
            ext_max: V::lit(f64::NEG_INFINITY),
            bumper: V::Mask::splat(false),
            rebound: V::Mask::splat(false),
            peak_tension: [zero; RODS],
            peak_deflection: [zero; RODS],
            bumper_gap: V::splat(bumper_gap),
            rebound_gap: V::splat(rebound_gap),
        }
    }

    /// Takes one sample.
    #[inline(always)]
    pub fn push(&mut self, aux: &Aux<V>) {
        self.a_x.push(aux.a_x);
        self.a_z.push(aux.a_z);
        let fz = aux.tire[1];
        self.fz.push(fz);
        self.peak_a_x = self.peak_a_x.simd_max(aux.a_x.simd_abs());
        self.fz_min = self.fz_min.simd_min(fz);
        self.fz_max = self.fz_max.simd_max(fz);
        let e = aux.ext[MODULE];
        self.ext_min = self.ext_min.simd_min(e);
        self.ext_max = self.ext_max.simd_max(e);
        self.bumper = self.bumper | (-e).simd_gt(self.bumper_gap);
        self.rebound = self.rebound | e.simd_gt(self.rebound_gap);
        for i in 0..RODS {
            self.peak_tension[i] = self.peak_tension[i].simd_max(aux.tension[i].simd_abs());
            self.peak_deflection[i] = self.peak_deflection[i].simd_max(aux.ext[i].simd_abs());
        }
    }

    /// The statistics of lane `i`.
    pub fn lane(&self, i: usize) -> Stats<V::Scalar> {
        Stats {
            a_x: self.a_x.lane(i),
            a_z: self.a_z.lane(i),
            fz: self.fz.lane(i),
            peak_a_x: self.peak_a_x.lane(i),
            fz_min: self.fz_min.lane(i),
            fz_max: self.fz_max.lane(i),
            ext_min: self.ext_min.lane(i),
            ext_max: self.ext_max.lane(i),
            bumper: self.bumper.lane(i),
            rebound: self.rebound.lane(i),
            peak_tension: self.peak_tension.map(|t| t.lane(i)),
            peak_deflection: self.peak_deflection.map(|e| e.lane(i)),
            bumper_gap: self.bumper_gap.lane(i),
            rebound_gap: self.rebound_gap.lane(i),
        }
    }

    /// Puts `s` into lane `i`.
    pub fn set_lane(&mut self, i: usize, s: &Stats<V::Scalar>) {
        self.a_x.set_lane(i, &s.a_x);
        self.a_z.set_lane(i, &s.a_z);
        self.fz.set_lane(i, &s.fz);
        self.peak_a_x.set_lane(i, s.peak_a_x);
        self.fz_min.set_lane(i, s.fz_min);
        self.fz_max.set_lane(i, s.fz_max);
        self.ext_min.set_lane(i, s.ext_min);
        self.ext_max.set_lane(i, s.ext_max);
        self.bumper.set_lane(i, s.bumper);
        self.rebound.set_lane(i, s.rebound);
        for (t, &v) in self.peak_tension.iter_mut().zip(&s.peak_tension) {
            t.set_lane(i, v);
        }
        for (e, &v) in self.peak_deflection.iter_mut().zip(&s.peak_deflection) {
            e.set_lane(i, v);
        }
        self.bumper_gap.set_lane(i, s.bumper_gap);
        self.rebound_gap.set_lane(i, s.rebound_gap);
    }
}

impl<T: Real> Stats<T> {
    pub fn finish(&self) -> EventOutputs {
        EventOutputs {
            r4: self.a_x.variance().f64(),
            var_a_z: self.a_z.variance().f64(),
            peak_abs_a_x: self.peak_a_x.f64(),
            tire_fz_min: self.fz_min.f64(),
            tire_fz_max: self.fz_max.f64(),
            tire_fz_std: self.fz.variance().max(T::zero()).sqrt().f64(),
            module_ext_min: self.ext_min.f64(),
            module_ext_max: self.ext_max.f64(),
            bumper_engaged: self.bumper,
            rebound_engaged: self.rebound,
            rod_peak_tension: self.peak_tension.map(|t| t.f64()),
            rod_peak_deflection: self.peak_deflection.map(|e| e.f64()),
        }
    }
}

impl<T: Real> Observer<T> for Stats<T> {
    #[inline(always)]
    fn sample(&mut self, _step: u32, _t: T, _y: &[T; N_STATE], aux: &Aux<T>) {
        self.push(aux);
    }
}

/// Runs one bump event from the design state and returns its outcome.
pub fn simulate<T: Real>(m: &ModelT<T>, cand: &Candidate<T>) -> Outcome {
    simulate_observed(m, cand, &mut ())
}

/// Runs one bump event, passing every sample to `extra` besides the statistics.
pub fn simulate_observed<T: Real, O: Observer<T>>(
    m: &ModelT<T>,
    cand: &Candidate<T>,
    extra: &mut O,
) -> Outcome {
    struct Both<'a, T: Real, O> {
        stats: Stats<T>,
        extra: &'a mut O,
    }
    impl<T: Real, O: Observer<T>> Observer<T> for Both<'_, T, O> {
        #[inline(always)]
        fn sample(&mut self, step: u32, t: T, y: &State<T>, aux: &Aux<T>) {
            self.stats.sample(step, t, y, aux);
            self.extra.sample(step, t, y, aux);
        }
    }
    let mut both = Both {
        stats: Stats::new(m.bumper_gap, m.rebound_gap),
        extra,
    };
    match integrate(m, cand, [T::zero(); N_STATE], &mut both) {
        Ok(()) => Outcome::Ok(both.stats.finish()),
        Err(d) => Outcome::Diverged(d),
    }
}

/// A sampled time history of one event (MODEL.md 4.7: a_x, module stroke, tire forces; and
/// the road under the hub, the carrier's rotation, the rods' tensions and extensions), SI units.
#[derive(Clone, Debug, Default)]
pub struct Trace {
    /// Keep every `every`-th step.
    pub every: u32,
    pub t: Vec<f64>,
    pub a_x: Vec<f64>,
    pub a_z: Vec<f64>,
    pub module_ext: Vec<f64>,
    pub tire_fx: Vec<f64>,
    pub tire_fz: Vec<f64>,
    /// The road's height under the hub, m (filled in by [`simulate_traced`], which knows the
    /// road; empty otherwise).
    pub road: Vec<f64>,
    /// The hub's (carrier B0's) longitudinal displacement q_x, m.
    pub hub_x: Vec<f64>,
    /// The carrier's rotation vector theta (eps_x camber, eps_y, eps_z steer), rad.
    pub theta: Vec<[f64; 3]>,
    /// Tension T_i of each rod, N.
    pub rod_tension: Vec<[f64; RODS]>,
    /// Extension e_i of each rod beyond its static length (its bushings' deflection), m.
    pub rod_ext: Vec<[f64; RODS]>,
}

impl Trace {
    pub fn every(every: u32) -> Self {
        Self {
            every: every.max(1),
            ..Default::default()
        }
    }
}

impl<T: Real> Observer<T> for Trace {
    fn sample(&mut self, step: u32, t: T, y: &State<T>, aux: &Aux<T>) {
        if step.is_multiple_of(self.every) {
            self.t.push(t.f64());
            self.hub_x.push(y[Q].f64());
            self.theta
                .push([y[THETA].f64(), y[THETA + 1].f64(), y[THETA + 2].f64()]);
            self.rod_tension
                .push(std::array::from_fn(|i| aux.tension[i].f64()));
            self.rod_ext.push(std::array::from_fn(|i| aux.ext[i].f64()));
            self.a_x.push(aux.a_x.f64());
            self.a_z.push(aux.a_z.f64());
            self.module_ext.push(aux.ext[MODULE].f64());
            self.tire_fx.push(aux.tire[0].f64());
            self.tire_fz.push(aux.tire[1].f64());
        }
    }
}

/// One design's bump event in f64 (the reference) with its trace.
pub fn simulate_traced(model: &Model, design: &Design, every: u32) -> (Outcome, Trace) {
    let m = ModelT::<f64>::new(model);
    let c = Candidate::new(model, design);
    let mut trace = Trace::every(every);
    let out = simulate_observed(&m, &c, &mut trace);
    let ev = &model.params.event;
    let road = Road::of_event(ev).expect("a model's road passed Road::of_event (Model::new)");
    trace.road = (0..trace.t.len())
        .map(|i| {
            let step = (i as u64 * u64::from(trace.every)) as f64;
            road.height_at(trace.hub_x[i] - ev.road_position(step))
        })
        .collect();
    (out, trace)
}
