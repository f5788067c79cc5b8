//! What one bump event gives: the dynamic criterion r4 and the other outputs of MODEL.md 4.7,
//! or the divergence that ended it; and the blocked online statistics the outputs are
//! accumulated with.

use super::params::RODS;
use super::real::Real;
use super::simd::{Mask, Simd};

/// The outputs of one bump event that ran to its end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventOutputs {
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
    /// Peak deflection of each rod's bushings, max_t |e_i(t)| (the rod's extension beyond its
    /// static length), m (durability).
    pub rod_peak_deflection: [f64; RODS],
}

impl EventOutputs {
    /// The largest bushing deflection, max over rods of [`rod_peak_deflection`], m; NaN
    /// where any rod's is (`f64::max` would drop it).
    ///
    /// [`rod_peak_deflection`]: EventOutputs::rod_peak_deflection
    pub fn peak_deflection(&self) -> f64 {
        self.rod_peak_deflection
            .iter()
            .fold(0.0, |m, &e| if e > m || e.is_nan() { e } else { m })
    }

    /// Every number among the outputs, with its name: what verification compares.
    pub fn numbers(&self) -> [(&'static str, f64); 18] {
        let t = self.rod_peak_tension;
        let e = self.rod_peak_deflection;
        [
            ("r4", self.r4),
            ("var_a_z", self.var_a_z),
            ("peak_abs_a_x", self.peak_abs_a_x),
            ("tire_fz_min", self.tire_fz_min),
            ("tire_fz_max", self.tire_fz_max),
            ("tire_fz_std", self.tire_fz_std),
            ("module_ext_min", self.module_ext_min),
            ("module_ext_max", self.module_ext_max),
            ("rod1_peak_tension", t[0]),
            ("rod2_peak_tension", t[1]),
            ("rod3_peak_tension", t[2]),
            ("rod4_peak_tension", t[3]),
            ("rod5_peak_tension", t[4]),
            ("rod1_peak_deflection", e[0]),
            ("rod2_peak_deflection", e[1]),
            ("rod3_peak_deflection", e[2]),
            ("rod4_peak_deflection", e[3]),
            ("rod5_peak_deflection", e[4]),
        ]
    }
}

/// Which state or limit a diverged event crossed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DivergenceReason {
    /// State `state` (0-based, in the layout of `dynamics`) is not finite.
    NonFinite { state: usize },
    /// The body's longitudinal acceleration is not finite.
    Acceleration,
    /// Element `element` (0-based: rods 0..5, the module 5) is past the extension limit.
    Extension { element: usize },
    /// The carrier's rotation is past its limit.
    Rotation,
    /// The body's vertical travel is past its limit.
    BodyTravel,
    /// The carrier's vertical travel is past its limit.
    CarrierTravel,
    /// The candidate's car has no solution (MODEL.md 2.1): no event ran.
    Car(CarFault),
}

/// Why a candidate's car has no solution (a design factor's value made it so).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CarFault {
    /// Element `element` (0-based: rods 0..5, the module 5) has zero length.
    ZeroLength { element: usize },
    /// The element lines give no static equilibrium.
    SingularStatics,
    /// The carrier's inertia about its centre of mass is not positive definite.
    Inertia,
    /// The tire cannot be calibrated to its vertical rate at the static load.
    Tire,
    /// The road cannot be run with this tire.
    Road,
    /// The car's linearized model is not finite, or a factor's value could not be put in.
    Other,
}

const CAR_FAULTS: [CarFault; 6] = [
    CarFault::SingularStatics,
    CarFault::Inertia,
    CarFault::Tire,
    CarFault::Road,
    CarFault::Other,
    CarFault::ZeroLength { element: 0 },
];

impl CarFault {
    fn code(self) -> u32 {
        match self {
            Self::ZeroLength { element } => 5 + element as u32,
            other => CAR_FAULTS.iter().position(|f| *f == other).unwrap_or(4) as u32,
        }
    }

    fn from_code(c: u32) -> Option<Self> {
        match c {
            0..5 => Some(CAR_FAULTS[c as usize]),
            5..11 => Some(Self::ZeroLength {
                element: (c - 5) as usize,
            }),
            _ => None,
        }
    }

    pub fn describe(self) -> String {
        match self {
            Self::ZeroLength { element } if element < RODS => {
                format!("rod {} has zero length", element + 1)
            }
            Self::ZeroLength { .. } => "the module has zero length".into(),
            Self::SingularStatics => "no static equilibrium (singular element lines)".into(),
            Self::Inertia => "carrier inertia not positive definite".into(),
            Self::Tire => "tire cannot be calibrated at the static load".into(),
            Self::Road => "road cannot be run with this tire".into(),
            Self::Other => "car not finite".into(),
        }
    }
}

/// Names of the 17 states, in the layout of `dynamics`.
pub const STATE_NAMES: [&str; 17] = [
    "X_a", "Z_a", "dX_a/dt", "dZ_a/dt", "q_x", "q_y", "q_z", "theta_x", "theta_y", "theta_z",
    "v_Bx", "v_By", "v_Bz", "omega_x", "omega_y", "omega_z", "s_d",
];

const CODE_ACCELERATION: u32 = 18;
const CODE_EXTENSION: u32 = 20;
const CODE_ROTATION: u32 = 30;
const CODE_BODY_TRAVEL: u32 = 31;
const CODE_CARRIER_TRAVEL: u32 = 32;
const CODE_CAR: u32 = 40;

impl DivergenceReason {
    /// The reason as the code the kernel writes (never 0, which means "not diverged").
    pub fn code(self) -> u32 {
        match self {
            Self::NonFinite { state } => 1 + state as u32,
            Self::Acceleration => CODE_ACCELERATION,
            Self::Extension { element } => CODE_EXTENSION + element as u32,
            Self::Rotation => CODE_ROTATION,
            Self::BodyTravel => CODE_BODY_TRAVEL,
            Self::CarrierTravel => CODE_CARRIER_TRAVEL,
            Self::Car(f) => CODE_CAR + f.code(),
        }
    }

    /// The reason of a code; None for 0 and for codes no reason has.
    pub fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            1..=17 => Self::NonFinite {
                state: code as usize - 1,
            },
            CODE_ACCELERATION => Self::Acceleration,
            c if (CODE_EXTENSION..CODE_EXTENSION + 6).contains(&c) => Self::Extension {
                element: (c - CODE_EXTENSION) as usize,
            },
            CODE_ROTATION => Self::Rotation,
            CODE_BODY_TRAVEL => Self::BodyTravel,
            CODE_CARRIER_TRAVEL => Self::CarrierTravel,
            c if c >= CODE_CAR => Self::Car(CarFault::from_code(c - CODE_CAR)?),
            _ => return None,
        })
    }

    /// The reason in words, e.g. `rod 3 extension past its limit`.
    pub fn describe(&self) -> String {
        match *self {
            Self::NonFinite { state } => format!("state {} not finite", STATE_NAMES[state]),
            Self::Acceleration => "body acceleration a_x not finite".into(),
            Self::Extension { element } if element < RODS => {
                format!("rod {} extension past its limit", element + 1)
            }
            Self::Extension { .. } => "module extension past its limit".into(),
            Self::Rotation => "carrier rotation past its limit".into(),
            Self::BodyTravel => "body vertical travel past its limit".into(),
            Self::CarrierTravel => "carrier vertical travel past its limit".into(),
            Self::Car(f) => format!("car has no solution: {}", f.describe()),
        }
    }
}

/// Where and why an event diverged.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Divergence {
    /// The first bad sample (0-based step).
    pub step: u32,
    /// What it crossed; None only for a code from a device that no reason has.
    pub reason: Option<DivergenceReason>,
}

impl Divergence {
    pub fn from_code(step: u32, code: u32) -> Self {
        Self {
            step,
            reason: DivergenceReason::from_code(code),
        }
    }

    /// The reason in words.
    pub fn describe(&self) -> String {
        self.reason
            .map_or_else(|| "unknown reason".into(), |r| r.describe())
    }
}

/// How one candidate's event ended: its outputs, or where it diverged. A diverged event has
/// no numbers, so none can be used by accident.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    Ok(EventOutputs),
    Diverged(Divergence),
}

impl Outcome {
    /// The outputs of an event that ran to its end.
    pub fn outputs(&self) -> Option<&EventOutputs> {
        match self {
            Self::Ok(o) => Some(o),
            Self::Diverged(_) => None,
        }
    }

    pub fn divergence(&self) -> Option<&Divergence> {
        match self {
            Self::Ok(_) => None,
            Self::Diverged(d) => Some(d),
        }
    }

    pub fn is_ok(&self) -> bool {
        matches!(self, Self::Ok(_))
    }

    /// `ok`, `diverged`, or `no_car` where the candidate's car has no solution.
    pub fn status_word(&self) -> &'static str {
        match self {
            Self::Ok(_) => "ok",
            _ if self.car_fault().is_some() => "no_car",
            _ => "diverged",
        }
    }

    /// Why the candidate's car has no solution, where that ended it (MODEL.md 2.1).
    pub fn car_fault(&self) -> Option<CarFault> {
        match self.divergence()?.reason? {
            DivergenceReason::Car(f) => Some(f),
            _ => None,
        }
    }

    /// The outcome of a candidate whose car has no solution: no event ran.
    pub fn no_car(fault: CarFault) -> Self {
        Self::Diverged(Divergence {
            step: 0,
            reason: Some(DivergenceReason::Car(fault)),
        })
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

impl<V: Simd> Welford<V> {
    #[inline(always)]
    pub fn push(&mut self, x: V) {
        self.block_n += V::lit(1.0);
        let delta = x - self.block_mean;
        self.block_mean += delta / self.block_n;
        self.block_m2 += delta * (x - self.block_mean);
        let full = self.block_n.simd_ge(V::lit(WELFORD_BLOCK as f64));
        if full.any() {
            self.merge_where(full);
        }
    }

    /// Chan's pairwise merge of the block into the total, in the lanes of `lanes`.
    #[inline(always)]
    pub fn merge_where(&mut self, lanes: V::Mask) {
        let zero = V::lit(0.0);
        let n = self.n + self.block_n;
        let delta = self.block_mean - self.mean;
        let mean = self.mean + delta * (self.block_n / n);
        let m2 = self.m2 + (self.block_m2 + delta * delta * (self.n * self.block_n / n));
        self.mean = V::select(lanes, mean, self.mean);
        self.m2 = V::select(lanes, m2, self.m2);
        self.n = V::select(lanes, n, self.n);
        self.block_n = V::select(lanes, zero, self.block_n);
        self.block_mean = V::select(lanes, zero, self.block_mean);
        self.block_m2 = V::select(lanes, zero, self.block_m2);
    }

    /// The accumulator of lane `i`.
    pub fn lane(&self, i: usize) -> Welford<V::Scalar> {
        Welford {
            n: self.n.lane(i),
            mean: self.mean.lane(i),
            m2: self.m2.lane(i),
            block_n: self.block_n.lane(i),
            block_mean: self.block_mean.lane(i),
            block_m2: self.block_m2.lane(i),
        }
    }

    /// Puts `w` into lane `i`.
    pub fn set_lane(&mut self, i: usize, w: &Welford<V::Scalar>) {
        self.n.set_lane(i, w.n);
        self.mean.set_lane(i, w.mean);
        self.m2.set_lane(i, w.m2);
        self.block_n.set_lane(i, w.block_n);
        self.block_mean.set_lane(i, w.block_mean);
        self.block_m2.set_lane(i, w.block_m2);
    }
}

impl<T: Real> Welford<T> {
    /// Merges the block into the total, if it holds any sample.
    #[inline(always)]
    pub fn merge_block(&mut self) {
        self.merge_where(self.block_n > T::zero());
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Population variance by the two-pass formula, in f64.
    fn two_pass(x: &[f64]) -> f64 {
        let mean = x.iter().sum::<f64>() / x.len() as f64;
        x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / x.len() as f64
    }

    #[test]
    fn blocked_welford_equals_the_two_pass_variance() {
        // 10,001 samples like a_x over an event: a decaying 16 Hz ring on an offset.
        let x: Vec<f64> = (0..=10_000)
            .map(|n| {
                let t = n as f64 * 1e-4;
                0.3 + 2.0 * (-4.0 * t).exp() * (2.0 * std::f64::consts::PI * 15.8 * t).sin()
            })
            .collect();
        let want = two_pass(&x);
        let mut w64 = Welford::<f64>::default();
        let mut w32 = Welford::<f32>::default();
        for &v in &x {
            w64.push(v);
            w32.push(v as f32);
        }
        assert_eq!(w64.count(), 10_001.0);
        assert!(
            (w64.variance() - want).abs() < 1e-13 * want,
            "{}",
            w64.variance()
        );
        // In f32 against the f64 variance of the same f32 samples: a few 1e-6.
        let x32: Vec<f64> = x.iter().map(|&v| v as f32 as f64).collect();
        let want32 = two_pass(&x32);
        let rel = (w32.variance() as f64 - want32).abs() / want32;
        assert!(rel < 5e-6, "f32 blocked Welford off by {rel:e}");
        // A count that is not a multiple of the block: merged at the end.
        let mut w = Welford::<f64>::default();
        for &v in &x[..257] {
            w.push(v);
        }
        assert!((w.variance() - two_pass(&x[..257])).abs() < 1e-13 * want);
    }

    #[test]
    fn divergence_codes_round_trip() {
        let reasons = (0..17)
            .map(|state| DivergenceReason::NonFinite { state })
            .chain((0..6).map(|element| DivergenceReason::Extension { element }))
            .chain([
                DivergenceReason::Acceleration,
                DivergenceReason::Rotation,
                DivergenceReason::BodyTravel,
                DivergenceReason::CarrierTravel,
            ])
            .chain(CAR_FAULTS[..5].iter().map(|&f| DivergenceReason::Car(f)))
            .chain((0..6).map(|element| DivergenceReason::Car(CarFault::ZeroLength { element })));
        let mut codes = std::collections::HashSet::new();
        for r in reasons {
            let code = r.code();
            assert_ne!(code, 0);
            assert!(codes.insert(code), "code {code} used twice");
            assert_eq!(DivergenceReason::from_code(code), Some(r));
        }
        assert_eq!(DivergenceReason::from_code(0), None);
        assert_eq!(DivergenceReason::from_code(99), None);
        assert_eq!(DivergenceReason::from_code(39), None);
        assert_eq!(
            DivergenceReason::Extension { element: 2 }.describe(),
            "rod 3 extension past its limit"
        );
    }
}
