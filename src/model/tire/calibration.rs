//! The once-per-model calibration of the ray stiffness k_r (MODEL.md 4.4): the flat-road
//! tangent vertical stiffness at the static wheel load is the target.

use std::cell::RefCell;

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
        let deflection = |j: usize| r0 - hub_height / c[j];
        // A ray's deflection falls from the centre outward (its cosine does, and division and
        // subtraction are monotone), so the rays in contact are the rings before the first
        // without. The rings from there on carry no force (`ray_force` is zero for a ray out
        // of contact, whatever its neighbours), and adding their +0 changes no sum: the walk
        // stops at that ring, which gives the whole fan's force bit for bit. (Most of the
        // calibration's bisection has a third of the rays in contact.) The ring is found by
        // bisection on that monotone test: the first ring of 0..centre out of contact, else
        // the centre.
        let centre = self.centre();
        let (mut edge, mut out) = (0, centre);
        while edge < out {
            let mid = (edge + out) / 2;
            if deflection(centre + mid) > T::zero() {
                edge = mid + 1;
            } else {
                out = mid;
            }
        }
        self.hub_force(edge, true, |j| {
            let d = deflection(j);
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
/// central-difference tangent stiffness there is the target. A batch of cars that differ
/// elsewhere (the joints, the module) shares its tire and load: the last calibration made on
/// this thread is given again for the same tire and load, bit for bit the same.
pub fn calibrate(tire: &Tire, load: f64) -> Result<TireCalibration, CalibrationError> {
    /// The tire and the load's bits of a calibration, and the calibration.
    type Last = Option<((Tire, u64), Result<TireCalibration, CalibrationError>)>;
    thread_local! {
        static LAST: RefCell<Last> = const { RefCell::new(None) };
    }
    super::again(&LAST, (tire.clone(), load.to_bits()), || bisect(tire, load))
}

/// The calibration itself: a bisection on the static deflection.
fn bisect(tire: &Tire, load: f64) -> Result<TireCalibration, CalibrationError> {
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

#[cfg(test)]
mod tests {
    use super::super::testing::paper;
    use super::*;

    /// The whole fan's walk of `flat_force`, as it was before it stopped at the contact edge.
    fn whole_fan<T: Real>(t: &TireT<T>, deflection: T) -> T {
        let hub_height = t.r0 - deflection;
        t.hub_force(t.centre(), true, |j| {
            let d = t.r0 - hub_height / t.cos[j];
            if d > T::zero() {
                (d, T::zero())
            } else {
                (T::zero(), T::zero())
            }
        })[1]
    }

    #[test]
    fn the_walk_to_the_contact_edge_gives_the_whole_fans_force() {
        let (m, t, _) = paper();
        let unit = TireT::<f64>::new(&m.params.tire, 1.0, m.params.tire.unloaded_radius);
        let t32 = TireT::<f32>::new(&m.params.tire, m.tire.k_r, m.tire.h0);
        let mut edges = std::collections::BTreeSet::new();
        // From lifted off to the hub at the road (every ray in contact), and past it.
        for i in 0..=4000 {
            let d = -0.01 + 0.34 * i as f64 / 4000.0;
            for tire in [&t, &unit] {
                assert_eq!(
                    tire.flat_force(d).to_bits(),
                    whole_fan(tire, d).to_bits(),
                    "deflection {d}"
                );
            }
            let d32 = d as f32;
            assert_eq!(
                t32.flat_force(d32).to_bits(),
                whole_fan(&t32, d32).to_bits()
            );
            let hub_height = t.r0 - d;
            edges.insert(
                (0..=t.centre()).find(|&u| t.r0 - hub_height / t.cos[t.centre() + u] <= 0.0),
            );
        }
        // No contact, every width of contact and the whole fan were met.
        assert!(edges.contains(&Some(0)) && edges.contains(&None) && edges.len() > 50);
    }

    #[test]
    fn a_calibration_given_again_is_the_one_made_for_that_tire_and_load() {
        let m = crate::model::Model::paper();
        let a = m.params.tire.clone();
        let mut b = a.clone();
        b.vertical_rate *= 1.1;
        // A tire whose rate no deflection gives: an error, given again as the same error.
        let mut bad = a.clone();
        bad.vertical_rate = 1.0;
        let load = m.tire.load;
        for (tire, load) in [
            (&a, load),
            (&b, load),
            (&a, load),
            (&a, 1.05 * load),
            (&bad, load),
            (&bad, load),
            (&b, load),
        ] {
            let cal = calibrate(tire, load);
            assert_eq!(cal, bisect(tire, load));
            assert_eq!(cal.is_ok(), !std::ptr::eq(tire, &bad));
        }
        assert_eq!(calibrate(&a, load).unwrap(), m.tire);
        assert_ne!(calibrate(&b, load).unwrap().k_r, m.tire.k_r);
    }

    #[test]
    fn a_ray_fan_given_again_is_the_one_of_that_count_and_half_angle() {
        let a = crate::model::Model::paper().params.tire;
        let mut wide = a.clone();
        wide.ray_half_angle *= 1.1;
        let mut fine = a.clone();
        fine.ray_count = 241;
        for tire in [&a, &wide, &wide, &a, &fine, &a] {
            let fan = super::super::RayFan::of(tire);
            assert_eq!(*fan, super::super::RayFan::new(tire));
            assert_eq!(fan.cos.len(), tire.ray_count);
        }
    }
}
