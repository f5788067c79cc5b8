//! Radial-interradial spring tire over the bump road (MODEL.md section 4.4): ray contact, ray
//! forces, and the once-per-model calibration of the ray stiffness k_r.

use super::params::{BumpEvent, Tire};
use super::real::Real;

/// Tire and road constants in the float type of a run. Built once per model.
#[derive(Clone, Debug)]
pub struct TireT<T> {
    /// sin(theta_j), cos(theta_j) per ray.
    pub sin: Vec<T>,
    pub cos: Vec<T>,
    /// R0 cos(theta_j) - h0: the flat-road deflection times cos(theta_j) with the hub at its
    /// design height. Held per ray so the flat-road deflection has no cancellation in f32.
    pub flat: Vec<T>,
    /// 1 / cos(theta_j).
    pub inv_cos: Vec<T>,
    pub r0: T,
    pub h0: T,
    /// Ray stiffness k_r, interradial stiffness k_ir, N/m; ray damping beta_t, s.
    pub k_r: T,
    pub k_ir: T,
    pub beta_t: T,
    /// First ray angle (-half angle) and spacing, rad.
    pub half_angle: T,
    pub spacing: T,
    /// Horizontal reach of the outermost rays, R0 sin(half), m.
    pub reach: T,
    /// 1 with the tire on the road, 0 with it lifted off (energy check).
    pub on: T,
}

/// The road: flat at -h0 with an isosceles triangular bump moving at -v in the model frame.
#[derive(Clone, Copy, Debug)]
pub struct RoadT<T> {
    pub speed: T,
    pub height: T,
    pub half_base: T,
    pub lead: T,
    /// Upward unit normals (x, z) of the rising and falling flanks.
    pub n_rise: [T; 2],
    pub n_fall: [T; 2],
}

impl<T: Real> RoadT<T> {
    pub fn new(ev: &BumpEvent) -> Self {
        let (h, b) = (ev.bump_height, 0.5 * ev.bump_base);
        let len = (h * h + b * b).sqrt();
        Self {
            speed: T::c(ev.speed),
            height: T::c(h),
            half_base: T::c(b),
            lead: T::c(ev.lead),
            n_rise: [T::c(-h / len), T::c(b / len)],
            n_fall: [T::c(h / len), T::c(b / len)],
        }
    }
}

/// Distance returned by a ray that hits nothing.
pub const NO_HIT: f64 = 1e30;

/// Distance along the ray o + rho (s, -c) from o = (hub_x, oz) to the bump flank
/// p0 + lambda e, lambda in [0, 1], or NO_HIT. Heights are above the flat road.
#[inline(always)]
fn flank_hit<T: Real>(p0: [T; 2], e: [T; 2], s: T, c: T, hub_x: T, oz: T) -> T {
    let denom = s * e[1] + c * e[0];
    if denom.abs() > T::c(1e-12) {
        let wx = p0[0] - hub_x;
        let wz = p0[1] - oz;
        let rho = (wx * e[1] - wz * e[0]) / denom;
        let lambda = (-wx * c - wz * s) / denom;
        if rho >= T::zero() && lambda >= T::zero() && lambda <= T::one() {
            return rho;
        }
    }
    T::c(NO_HIT)
}

/// Ray angles theta_j, rad, from straight down, positive forward.
/// Symmetric about the centre ray, exactly: theta_j = (j - centre) * spacing.
pub fn ray_angles(tire: &Tire) -> Vec<f64> {
    let n = tire.ray_count;
    let centre = (n - 1) / 2;
    let spacing = 2.0 * tire.ray_half_angle / (n - 1) as f64;
    (0..n)
        .map(|j| (j as f64 - centre as f64) * spacing)
        .collect()
}

impl<T: Real> TireT<T> {
    /// Tire constants for a calibrated ray stiffness `k_r` and design hub height `h0`.
    pub fn new(tire: &Tire, k_r: f64, h0: f64) -> Self {
        let th = ray_angles(tire);
        let r0 = tire.unloaded_radius;
        Self {
            sin: th.iter().map(|t| T::c(t.sin())).collect(),
            cos: th.iter().map(|t| T::c(t.cos())).collect(),
            flat: th.iter().map(|t| T::c(r0 * t.cos() - h0)).collect(),
            inv_cos: th.iter().map(|t| T::c(1.0 / t.cos())).collect(),
            r0: T::c(r0),
            h0: T::c(h0),
            k_r: T::c(k_r),
            k_ir: T::c(tire.interradial_ratio * k_r),
            beta_t: T::c(tire.damping),
            half_angle: T::c(tire.ray_half_angle),
            spacing: T::c(2.0 * tire.ray_half_angle / (tire.ray_count - 1) as f64),
            reach: T::c(r0 * tire.ray_half_angle.sin()),
            on: T::one(),
        }
    }

    /// Index of the centre ray (straight down; the ray count is odd).
    pub fn centre(&self) -> usize {
        (self.sin.len() - 1) / 2
    }

    /// Half-width m of the rays that can touch a road whose top is `top` above the flat level,
    /// with the hub `hub_z` above its design height: rays centre-m..=centre+m are those with
    /// R0 cos(theta) >= h0 + hub_z - top, widened by one ray each side. Rays outside have
    /// exactly zero deflection.
    #[inline(always)]
    pub fn contact_half_width(&self, hub_z: T, top: T) -> usize {
        let centre = self.centre();
        let kappa = ((self.h0 + hub_z - top) / self.r0)
            .max(-T::one())
            .min(T::one());
        let m = (kappa.acos() / self.spacing).ceil() + T::one();
        if m < T::c(centre as f64) {
            m.to_usize().unwrap_or(centre)
        } else {
            centre
        }
    }

    /// Deflection delta_j and its rate for ray j. `hub` and `hub_vel` are the hub's (x, z)
    /// displacement from design and velocity; `bump_start` the bump's x now; `near` whether
    /// the bump lies under the rays' reach.
    #[inline(always)]
    pub fn ray_contact(
        &self,
        road: &RoadT<T>,
        j: usize,
        hub: [T; 2],
        hub_vel: [T; 2],
        bump_start: T,
        near: bool,
    ) -> (T, T) {
        let zero = T::zero();
        if !near {
            // Flat road only: the common case, kept short.
            return self.flat_contact(j, hub[1], hub_vel[1]);
        }
        let inv_c = self.inv_cos[j];
        let (s, c) = (self.sin[j], self.cos[j]);
        // Hub height above the flat road, and the flat-road hit.
        let oz = hub[1] + self.h0;
        let rho_flat = oz * inv_c;
        let x_flat = hub[0] + rho_flat * s;
        let bump_end = bump_start + road.half_base + road.half_base;
        let flat_valid = x_flat <= bump_start || x_flat >= bump_end;
        let mut rho = T::c(NO_HIT);
        let mut normal = [zero, T::one()];
        let mut on_flat = false;
        if flat_valid {
            rho = rho_flat;
            on_flat = true;
        }
        let rise = flank_hit(
            [bump_start, zero],
            [road.half_base, road.height],
            s,
            c,
            hub[0],
            oz,
        );
        if rise < rho {
            rho = rise;
            normal = road.n_rise;
            on_flat = false;
        }
        let fall = flank_hit(
            [bump_start + road.half_base, road.height],
            [road.half_base, -road.height],
            s,
            c,
            hub[0],
            oz,
        );
        if fall < rho {
            rho = fall;
            normal = road.n_fall;
            on_flat = false;
        }
        if on_flat {
            self.flat_contact(j, hub[1], hub_vel[1])
        } else if rho < self.r0 {
            let n_dot_u = normal[0] * s - normal[1] * c;
            let rate = (normal[0] * (hub_vel[0] + road.speed) + normal[1] * hub_vel[1]) / n_dot_u;
            (self.r0 - rho, rate)
        } else {
            (zero, zero)
        }
    }

    /// Deflection and rate of ray j on the flat road, without cancellation in f32:
    /// (R0 cos - h0 - hub_z) / cos.
    #[inline(always)]
    pub fn flat_contact(&self, j: usize, hub_z: T, hub_vz: T) -> (T, T) {
        let inv_c = self.inv_cos[j];
        let delta = (self.flat[j] - hub_z) * inv_c;
        if delta > T::zero() {
            (delta, -hub_vz * inv_c)
        } else {
            (T::zero(), T::zero())
        }
    }

    /// One ray's force from its deflection and rate and its neighbours' (one-sided; a ray out
    /// of contact carries none).
    #[inline(always)]
    pub fn ray_force(&self, prev: (T, T), cur: (T, T), next: (T, T)) -> T {
        if cur.0 > T::zero() {
            let two = T::c(2.0);
            let spring = self.k_r * cur.0 + self.k_ir * (two * cur.0 - prev.0 - next.0);
            let damper = self.k_r * cur.1 + self.k_ir * (two * cur.1 - prev.1 - next.1);
            (spring + self.beta_t * damper).max(T::zero())
        } else {
            T::zero()
        }
    }

    /// Hub force (x, z) of the rays centre-m..=centre+m, given each ray's contact by
    /// `contact(j)`; the force on the hub is -sum F_j u_j, applied at B0. The walk goes outward
    /// from the centre ray on both sides at once, so the ray index is the same for every
    /// candidate of a SIMD batch (the kernel does the same): only the trip count differs.
    /// With `symmetric` (flat road under the tire) the left rays equal the right ones exactly
    /// (the angle grid is symmetric), so only the right side is evaluated.
    #[inline(always)]
    pub fn hub_force(
        &self,
        m: usize,
        symmetric: bool,
        mut contact: impl FnMut(usize) -> (T, T),
    ) -> [T; 2] {
        let zero = (T::zero(), T::zero());
        let c = self.centre();
        let (mut fx, mut fz) = (T::zero(), T::zero());
        let mid = contact(c);
        let mut r_next = zero;
        let mut l_next = zero;
        if m >= 1 {
            r_next = contact(c + 1);
            l_next = if symmetric { r_next } else { contact(c - 1) };
        }
        let f = self.ray_force(l_next, mid, r_next);
        fx -= f * self.sin[c];
        fz += f * self.cos[c];
        let (mut r_prev, mut l_prev) = (mid, mid);
        let (mut r_cur, mut l_cur) = (r_next, l_next);
        for u in 1..=m {
            r_next = zero;
            l_next = zero;
            if u < m {
                r_next = contact(c + u + 1);
                l_next = if symmetric {
                    r_next
                } else {
                    contact(c - u - 1)
                };
            }
            let fr = self.ray_force(r_prev, r_cur, r_next);
            let fl = if symmetric {
                fr
            } else {
                self.ray_force(l_next, l_cur, l_prev)
            };
            // sin(theta_{c-u}) = -sin(theta_{c+u}), cos equal: exact on the symmetric grid.
            fx -= (fr - fl) * self.sin[c + u];
            fz += (fr + fl) * self.cos[c + u];
            (r_prev, l_prev) = (r_cur, l_cur);
            (r_cur, l_cur) = (r_next, l_next);
        }
        [fx * self.on, fz * self.on]
    }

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
