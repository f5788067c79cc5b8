//! What one bump event gives: the dynamic criterion r4, the extra outputs of MODEL.md 4.7, a
//! status, and the compensated online statistics they are accumulated with.

use super::dynamics::{Aux, N_STATE, Observer};
use super::params::{MODULE, RODS};
use super::real::Real;

/// How a candidate's event ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    Ok,
    /// A non-finite state or a state past `params::Limits` at this step (0-based).
    Diverged {
        step: u32,
    },
}

impl Status {
    pub fn word(&self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Diverged { .. } => "diverged",
        }
    }
    pub fn is_ok(&self) -> bool {
        matches!(self, Status::Ok)
    }
}

/// The outputs of one bump event. All NaN (and flags false) for a diverged candidate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub status: Status,
    /// r4: population variance of the body's longitudinal acceleration a_x over every step,
    /// (m/s^2)^2.
    pub r4: f64,
    /// Population variance of the body's vertical acceleration, (m/s^2)^2 (ride comfort).
    pub var_a_z: f64,
    /// Peak |a_x|, m/s^2.
    pub peak_abs_a_x: f64,
    /// Tire vertical force min, max, standard deviation, N (road holding).
    pub tire_fz_min: f64,
    pub tire_fz_max: f64,
    pub tire_fz_std: f64,
    /// Module extension min and max, m.
    pub module_ext_min: f64,
    pub module_ext_max: f64,
    /// Whether the jounce bumper / rebound spring engaged at any sample.
    pub bumper_engaged: bool,
    pub rebound_engaged: bool,
    /// Peak |T_i| of each rod, preload included, N (durability).
    pub rod_peak_tension: [f64; RODS],
}

impl Outcome {
    pub fn diverged(step: u32) -> Self {
        Self {
            status: Status::Diverged { step },
            r4: f64::NAN,
            var_a_z: f64::NAN,
            peak_abs_a_x: f64::NAN,
            tire_fz_min: f64::NAN,
            tire_fz_max: f64::NAN,
            tire_fz_std: f64::NAN,
            module_ext_min: f64::NAN,
            module_ext_max: f64::NAN,
            bumper_engaged: false,
            rebound_engaged: false,
            rod_peak_tension: [f64::NAN; RODS],
        }
    }

    /// The dynamic outputs that verification compares, with their names.
    pub fn dynamic_outputs(&self) -> [(&'static str, f64); 8] {
        [
            ("r4", self.r4),
            ("var_a_z", self.var_a_z),
            ("peak_abs_a_x", self.peak_abs_a_x),
            ("tire_fz_min", self.tire_fz_min),
            ("tire_fz_max", self.tire_fz_max),
            ("tire_fz_std", self.tire_fz_std),
            ("module_ext_min", self.module_ext_min),
            ("module_ext_max", self.module_ext_max),
        ]
    }
}

/// Samples per block of [`Welford`]: about the square root of an event's 10,001 samples,
/// which balances the rounding inside blocks against that of the merges.
pub const WELFORD_BLOCK: u32 = 100;

/// Population mean and variance, accumulated online: Welford's update inside blocks of
/// `WELFORD_BLOCK` samples, each full block merged into the total by Chan's formula. This keeps
/// an f32 variance of 10,001 samples to a few 1e-6 without compensated sums, whose cancellation
/// identities a GPU driver's optimizer may fold away (llvmpipe does: its Kahan terms came out 0).
#[derive(Clone, Copy, Debug, Default)]
pub struct Welford<T> {
    pub n: T,
    pub mean: T,
    pub m2: T,
    pub block_n: T,
    pub block_mean: T,
    pub block_m2: T,
}

impl<T: Real> Welford<T> {
    #[inline(always)]
    pub fn push(&mut self, x: T) {
        self.block_n += T::one();
        let delta = x - self.block_mean;
        self.block_mean += delta / self.block_n;
        self.block_m2 += delta * (x - self.block_mean);
        if self.block_n >= T::c(WELFORD_BLOCK as f64) {
            self.merge_block();
        }
    }

    /// Chan's pairwise merge of the block into the total.
    #[inline(always)]
    pub fn merge_block(&mut self) {
        if self.block_n > T::zero() {
            let n = self.n + self.block_n;
            let delta = self.block_mean - self.mean;
            self.mean += delta * (self.block_n / n);
            self.m2 += self.block_m2 + delta * delta * (self.n * self.block_n / n);
            self.n = n;
            self.block_n = T::zero();
            self.block_mean = T::zero();
            self.block_m2 = T::zero();
        }
    }

    /// Samples pushed so far.
    pub fn count(&self) -> T {
        self.n + self.block_n
    }

    pub fn variance(&self) -> T {
        let mut w = *self;
        w.merge_block();
        w.m2 / w.n
    }
}

/// Accumulates the outputs of 4.7 sample by sample.
#[derive(Clone, Copy, Debug)]
pub struct Stats<T> {
    pub a_x: Welford<T>,
    pub a_z: Welford<T>,
    pub fz: Welford<T>,
    pub peak_a_x: T,
    pub fz_min: T,
    pub fz_max: T,
    pub ext_min: T,
    pub ext_max: T,
    pub bumper: bool,
    pub rebound: bool,
    pub peak_tension: [T; RODS],
    /// Module compression past which the bumper / extension past which the rebound spring acts.
    bumper_gap: T,
    rebound_gap: T,
}

impl<T: Real> Stats<T> {
    pub fn new(bumper_gap: T, rebound_gap: T) -> Self {
        Self {
            a_x: Welford::default(),
            a_z: Welford::default(),
            fz: Welford::default(),
            peak_a_x: T::zero(),
            fz_min: T::infinity(),
            fz_max: T::neg_infinity(),
            ext_min: T::infinity(),
            ext_max: T::neg_infinity(),
            bumper: false,
            rebound: false,
            peak_tension: [T::zero(); RODS],
            bumper_gap,
            rebound_gap,
        }
    }

    pub fn finish(&self) -> Outcome {
        Outcome {
            status: Status::Ok,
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
        }
    }
}

impl<T: Real> Observer<T> for Stats<T> {
    #[inline(always)]
    fn sample(&mut self, _step: u32, _t: T, _y: &[T; N_STATE], aux: &Aux<T>) {
        self.a_x.push(aux.a_x);
        self.a_z.push(aux.a_z);
        let fz = aux.tire[1];
        self.fz.push(fz);
        self.peak_a_x = self.peak_a_x.max(aux.a_x.abs());
        self.fz_min = self.fz_min.min(fz);
        self.fz_max = self.fz_max.max(fz);
        let e = aux.ext[MODULE];
        self.ext_min = self.ext_min.min(e);
        self.ext_max = self.ext_max.max(e);
        self.bumper |= -e > self.bumper_gap;
        self.rebound |= e > self.rebound_gap;
        for i in 0..RODS {
            self.peak_tension[i] = self.peak_tension[i].max(aux.tension[i].abs());
        }
    }
}
