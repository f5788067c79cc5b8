//! The once-per-model calibration of the ray stiffness k_r (MODEL.md 4.4): the flat-road
//! tangent vertical stiffness at the static wheel load is the target.

use super::TireT;
use crate::model::params::Tire;
use crate::model::real::Real;

impl<T: Real> TireT<T> {
    /// Flat-road vertical force with the hub lowered by `deflection` from the unloaded
    /// touch-down height, at rest.
    pub fn flat_force(&self, deflection: T) -> T {
        let hub_height = self.r0 - deflection;
        let c = &self.cos;
        let r0 = self.r0;
        self.hub_force(self.centre(), true, |j| {
            let d = r0 - hub_height / c[j];
            if d > T::zero() {
                (d, T::zero())
            } else {
                (T::zero(), T::zero())
            }
        })[1]
    }
}

/// Result of the tire calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TireCalibration {
    /// Ray stiffness k_r, N/m.
    pub k_r: f64,
    /// Static deflection delta_0 under the wheel load, m.
    pub static_deflection: f64,
    /// Design hub height above the flat road h0 = R0 - delta_0, m.
    pub h0: f64,
    /// Achieved tangent vertical stiffness at the static load, N/m.
    pub vertical_rate: f64,
    /// Static wheel load W, N.
    pub load: f64,
}

/// Why the tire could not be calibrated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "tire calibration failed: no static deflection gives a tangent vertical rate of {target} N/m under {load} N with this ray layout"
)]
pub struct CalibrationError {
    pub target: f64,
    pub load: f64,
}

/// Finds k_r and delta_0 such that the flat-road force at delta_0 is the wheel load and the
/// central-difference tangent stiffness there is the target.
pub fn calibrate(tire: &Tire, load: f64) -> Result<TireCalibration, CalibrationError> {
    let unit = TireT::<f64>::new(tire, 1.0, tire.unloaded_radius);
    let h = tire.calibration_step;
    let f = |d: f64| unit.flat_force(d);
    // k_tz(d) = load * f'(d) / f(d), which falls as the contact grows.
    let rate = |d: f64| load * (f(d + h) - f(d - h)) / (2.0 * h * f(d));
    let err = CalibrationError {
        target: tire.vertical_rate,
        load,
    };
    let (mut lo, mut hi) = (1.5 * h, 0.5 * tire.unloaded_radius);
    let g = |d: f64| rate(d) - tire.vertical_rate;
    if !(g(lo) > 0.0 && g(hi) < 0.0) {
        return Err(err);
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-15 {
            break;
        }
    }
    let d0 = 0.5 * (lo + hi);
    let k_r = load / f(d0);
    Ok(TireCalibration {
        k_r,
        static_deflection: d0,
        h0: tire.unloaded_radius - d0,
        vertical_rate: rate(d0),
        load,
    })
}
