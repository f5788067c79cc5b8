//! Radial-interradial spring tire (MODEL.md section 4.4): the ray fan's constants and the
//! forces of rays given their contacts. Where a ray meets the road is the road's
//! (`super::road`); the tire asks it in `rays`. The flat road's closed form is in `flat`,
//! the once-per-model calibration of the ray stiffness k_r in `calibration`.

mod calibration;
mod flat;
mod rays;

pub use calibration::{CalibrationError, TireCalibration, calibrate};
pub use flat::flat_road_sums;

use std::cell::RefCell;
use std::rc::Rc;

use super::params::Tire;
use super::real::Real;
use super::simd::Simd;

/// Tire constants in the float type of a run, built once per car; on a pack of lanes
/// (`TireT<V>`), each lane's car's tire (the ray count is one for all: it is no factor).
#[derive(Clone, Debug)]
pub struct TireT<V> {
    /// sin(theta_j), cos(theta_j) per ray.
    pub sin: Vec<V>,
    pub cos: Vec<V>,
    /// R0 cos(theta_j) - h0: the flat-road deflection times cos(theta_j) with the hub at its
    /// design height. Held per ray so the flat-road deflection has no cancellation in f32.
    pub flat: Vec<V>,
    /// 1 / cos(theta_j).
    pub inv_cos: Vec<V>,
    /// tan(theta_j) and h0 tan(theta_j), m: where ray j meets the flat road's level,
    /// relative to the hub, without h0's rounding in f32.
    pub tan: Vec<V>,
    pub h0_tan: Vec<V>,
    pub r0: V,
    pub h0: V,
    /// Ray stiffness k_r, interradial stiffness k_ir, N/m; ray damping beta_t, s.
    pub k_r: V,
    pub k_ir: V,
    pub beta_t: V,
    /// 1 / delta_s, 1/m: the contact ramp c_j = min(1, delta_j / delta_s) (MODEL.md 4.4).
    pub inv_ramp: V,
    /// The flat-road closed form (`flat_road_force`): for ring u = |j - c| = 0..centre-1, the
    /// sums over the rays |j - c| <= u of P_j and Q_j, N and N/m, where a ray past the contact
    /// ramp, with its neighbours, and not clamped carries F_j cos_j = P_j - (z + beta_t v_z) Q_j
    /// for a hub at height z moving at v_z. Computed once, in f64.
    pub cum_p: Vec<V>,
    pub cum_q: Vec<V>,
    /// Ray spacing, rad.
    pub spacing: V,
    /// Horizontal reach of the outermost rays, R0 sin(half angle), m (on lanes the first
    /// lane's car's: it serves to build the road, `RoadT`, which holds each lane's own).
    pub reach: f64,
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

/// The ray fan of a tire: libm's sine, cosine and tangent of each ray's angle. Every
/// tire of one ray count and half-angle has the same fan, and a batch of cars builds many
/// tires of one fan (the calibration's, the car's, each event's), so [`RayFan::of`] keeps the
/// last fan made on its thread: the trigonometry was a third of a car's derivation.
#[derive(Debug, PartialEq)]
pub struct RayFan {
    pub sin: Vec<f64>,
    pub cos: Vec<f64>,
    pub tan: Vec<f64>,
}

impl RayFan {
    fn new(tire: &Tire) -> Self {
        let theta = ray_angles(tire);
        Self {
            sin: theta.iter().map(|t| t.sin()).collect(),
            cos: theta.iter().map(|t| t.cos()).collect(),
            tan: theta.iter().map(|t| t.tan()).collect(),
        }
    }

    /// The fan of `tire`'s ray count and half-angle, made again only where the last one made
    /// on this thread had another.
    pub fn of(tire: &Tire) -> Rc<Self> {
        /// The ray count and the half-angle's bits of a fan, and the fan.
        type Last = Option<((usize, u64), Rc<RayFan>)>;
        thread_local! {
            static LAST: RefCell<Last> = const { RefCell::new(None) };
        }
        let key = (tire.ray_count, tire.ray_half_angle.to_bits());
        again(&LAST, key, || Rc::new(Self::new(tire)))
    }
}

/// What `make` gives for `key`, made again only where the last value kept in `last` (one
/// thread's) was made for another key: a batch of cars asks for one tire's values over and
/// over, and the value for a key is always the same.
fn again<K: PartialEq, V: Clone>(
    last: &'static std::thread::LocalKey<RefCell<Option<(K, V)>>>,
    key: K,
    make: impl FnOnce() -> V,
) -> V {
    last.with_borrow_mut(|last| {
        if let Some((k, v)) = last
            && *k == key
        {
            return v.clone();
        }
        let v = make();
        *last = Some((key, v.clone()));
        v
    })
}

impl<T: Real> TireT<T> {
    /// Tire constants for a calibrated ray stiffness `k_r` and design hub height `h0`.
    pub fn new(tire: &Tire, k_r: f64, h0: f64) -> Self {
        let fan = RayFan::of(tire);
        let r0 = tire.unloaded_radius;
        let (cum_p, cum_q) = flat_road_sums(tire, &fan, k_r, h0);
        Self {
            cum_p: cum_p.into_iter().map(T::c).collect(),
            cum_q: cum_q.into_iter().map(T::c).collect(),
            sin: fan.sin.iter().map(|&s| T::c(s)).collect(),
            cos: fan.cos.iter().map(|&c| T::c(c)).collect(),
            flat: fan.cos.iter().map(|&c| T::c(r0 * c - h0)).collect(),
            inv_cos: fan.cos.iter().map(|&c| T::c(1.0 / c)).collect(),
            tan: fan.tan.iter().map(|&t| T::c(t)).collect(),
            h0_tan: fan.tan.iter().map(|&t| T::c(h0 * t)).collect(),
            r0: T::c(r0),
            h0: T::c(h0),
            k_r: T::c(k_r),
            k_ir: T::c(tire.interradial_ratio * k_r),
            beta_t: T::c(tire.damping),
            inv_ramp: T::c(1.0 / tire.contact_ramp),
            spacing: T::c(2.0 * tire.ray_half_angle / (tire.ray_count - 1) as f64),
            reach: r0 * tire.ray_half_angle.sin(),
        }
    }

    /// The tire without its rays (no force at all): for the energy check, which removes the
    /// road.
    pub fn without_rays(mut self) -> Self {
        let zero = T::zero();
        self.k_r = zero;
        self.k_ir = zero;
        self.beta_t = zero;
        self.cum_p.iter_mut().for_each(|x| *x = zero);
        self.cum_q.iter_mut().for_each(|x| *x = zero);
        self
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
        [fx, fz]
    }
}

impl<V: Simd> TireT<V> {
    /// The tire `t` in every lane.
    pub fn splat(t: &TireT<V::Scalar>) -> Self {
        let each = |x: &[V::Scalar]| x.iter().map(|&x| V::splat(x)).collect();
        Self {
            sin: each(&t.sin),
            cos: each(&t.cos),
            flat: each(&t.flat),
            inv_cos: each(&t.inv_cos),
            tan: each(&t.tan),
            h0_tan: each(&t.h0_tan),
            r0: V::splat(t.r0),
            h0: V::splat(t.h0),
            k_r: V::splat(t.k_r),
            k_ir: V::splat(t.k_ir),
            beta_t: V::splat(t.beta_t),
            inv_ramp: V::splat(t.inv_ramp),
            cum_p: each(&t.cum_p),
            cum_q: each(&t.cum_q),
            spacing: V::splat(t.spacing),
            reach: t.reach,
        }
    }

    /// Puts tire `t` into lane `i`.
    ///
    /// # Panics
    /// Where `t` has another ray count than the pack's.
    pub fn set_lane(&mut self, i: usize, t: &TireT<V::Scalar>) {
        assert_eq!(self.sin.len(), t.sin.len(), "one ray count on a pack");
        for (lanes, lane) in [
            (&mut self.sin, &t.sin),
            (&mut self.cos, &t.cos),
            (&mut self.flat, &t.flat),
            (&mut self.inv_cos, &t.inv_cos),
            (&mut self.tan, &t.tan),
            (&mut self.h0_tan, &t.h0_tan),
            (&mut self.cum_p, &t.cum_p),
            (&mut self.cum_q, &t.cum_q),
        ] {
            for (v, &x) in lanes.iter_mut().zip(lane) {
                v.set_lane(i, x);
            }
        }
        for (v, x) in [
            (&mut self.r0, t.r0),
            (&mut self.h0, t.h0),
            (&mut self.k_r, t.k_r),
            (&mut self.k_ir, t.k_ir),
            (&mut self.beta_t, t.beta_t),
            (&mut self.inv_ramp, t.inv_ramp),
            (&mut self.spacing, t.spacing),
        ] {
            v.set_lane(i, x);
        }
    }

    /// Index of the centre ray (straight down; the ray count is odd).
    pub fn centre(&self) -> usize {
        (self.sin.len() - 1) / 2
    }

    /// The contact ramp c = min(1, delta / delta_s).
    #[inline(always)]
    pub fn ramp(&self, delta: V) -> V {
        (delta * self.inv_ramp).min_num(V::lit(1.0))
    }

    /// Deflection and damped rate of ray j on the flat road, without cancellation in f32:
    /// delta = (R0 cos - h0 - hub_z) / cos, rate -v_z / cos.
    #[inline(always)]
    pub fn flat_contact(&self, j: usize, hub_z: V, hub_vz: V) -> (V, V) {
        let zero = V::lit(0.0);
        let inv_c = self.inv_cos[j];
        let delta = (self.flat[j] - hub_z) * inv_c;
        let touches = delta.simd_gt(zero);
        (
            V::select(touches, delta, zero),
            V::select(touches, -self.ramp(delta) * hub_vz * inv_c, zero),
        )
    }

    /// One ray's force from its (delta, w) and its neighbours' (one-sided; a ray out of
    /// contact carries none): the damping part, its neighbours' share included, is scaled by
    /// the ray's own ramp c_j, so the force is continuous when any of them touches down.
    #[inline(always)]
    pub fn ray_force(&self, prev: (V, V), cur: (V, V), next: (V, V)) -> V {
        let zero = V::lit(0.0);
        let (k_r, k_ir) = (self.k_r, self.k_ir);
        let two = V::lit(2.0);
        let spring = k_r * cur.0 + k_ir * (two * cur.0 - prev.0 - next.0);
        let damper = k_r * cur.1 + k_ir * (two * cur.1 - prev.1 - next.1);
        let f = (spring + self.ramp(cur.0) * self.beta_t * damper).max_num(zero);
        V::select(cur.0.simd_gt(zero), f, zero)
    }

    /// Ray j's flat-road contact; none past the last ray.
    #[inline(always)]
    fn flat_or_none(&self, j: usize, hub_z: V, hub_vz: V) -> (V, V) {
        if j < self.sin.len() {
            self.flat_contact(j, hub_z, hub_vz)
        } else {
            (V::lit(0.0), V::lit(0.0))
        }
    }
}

#[cfg(test)]
pub(crate) mod testing {
    use super::TireT;
    use crate::model::Model;
    use crate::model::road::RoadT;

    /// The paper's model, its tire and its road, in f64.
    pub fn paper() -> (Model, TireT<f64>, RoadT<f64>) {
        let m = Model::paper();
        let t = TireT::<f64>::new(&m.params.tire, m.tire.k_r, m.tire.h0);
        let r = RoadT::<f64>::new(&m.params.event, m.params.tire.ray_half_angle, t.reach);
        (m, t, r)
    }
}

#[cfg(test)]
mod tests {
    use super::testing::paper;

    #[test]
    fn symmetric_flat_walk_equals_the_general_walk() {
        let (_, t, _) = paper();
        for (hub_z, vz) in [(0.0, 0.0), (-0.01, -0.4), (0.012, 0.8), (-0.035, 1.5)] {
            let m = t.contact_half_width(hub_z, 0.0);
            let contact = |j| t.flat_contact(j, hub_z, vz);
            let fast = t.hub_force(m, true, contact);
            let general = t.hub_force(m, false, contact);
            assert_eq!(fast[0], 0.0);
            assert!(general[0].abs() < 1e-9, "{general:?}");
            assert!(
                (fast[1] - general[1]).abs() < 1e-9 * general[1].abs(),
                "{fast:?} {general:?}"
            );
            // And no ray beyond the half-width touches.
            let c = t.centre();
            assert_eq!(t.flat_contact(c + m + 1, hub_z, vz).0, 0.0);
        }
    }

    #[test]
    fn tire_force_is_continuous_when_rays_touch_down() {
        // MODEL.md 1.1: with the contact ramp, lowering the hub through a ray's touchdown
        // height at speed changes the force smoothly (in 1.0 it jumped by the ray's damping
        // force, about k_r beta_t (1 + 2 k_ir/k_r) v / cos).
        let (_, t, _) = paper();
        let vz = -0.8;
        let force = |z: f64| {
            let m = t.contact_half_width(z, 0.0);
            t.hub_force(m, true, |j| t.flat_contact(j, z, vz))[1]
        };
        let c = t.centre();
        for j in [c + 20, c + 30, c + 40] {
            // Ray j touches down where flat[j] = hub_z.
            let z = t.flat[j];
            let e = 1e-9;
            let jump = (force(z - e) - force(z + e)).abs();
            let one_1_0 = t.k_r * t.beta_t * vz.abs() * t.inv_cos[j];
            assert!(jump < 1e-3 * one_1_0, "ray {j}: force jumps by {jump} N");
        }
    }
}
