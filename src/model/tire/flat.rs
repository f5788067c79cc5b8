//! The flat road under the tire: the hub's force in closed form over the inner rays
//! (`TireT::flat_road_force`), the edge of contact, and the sums the closed form holds.

use super::RayFan;
use super::TireT;
use crate::model::params::Tire;
use crate::model::simd::{Mask, Simd};

impl<V: Simd> TireT<V> {
    /// The hub's vertical force on flat road, N, for the hub `hub_z` above its design height
    /// moving at `hub_vz`: the symmetric walk of [`TireT::hub_force`] over the flat road, with
    /// the inner rays summed in closed form. From the edge of contact inward, each ray is
    /// evaluated until one is past the contact ramp together with its outer neighbour and
    /// cannot be clamped (its spring force alone, over k_r delta_j, exceeds what the damping
    /// can take away, k_r beta_t v_z / cos_j): from there inward every ray's force is linear in
    /// (z, v_z), whose sums `cum_p`, `cum_q` are held. A few rays are evaluated instead of all.
    ///
    /// On lanes the walk starts at the widest lane's edge (a ray past a lane's own edge has no
    /// deflection and adds an exact zero) and goes on until every lane has reached its closed
    /// form; a lane that has is left as it is.
    #[inline(always)]
    pub fn flat_road_force(&self, hub_z: V, hub_vz: V) -> V {
        let zero = V::lit(0.0);
        let c = self.centre();
        let contact = |u: usize| self.ring_contact(u, hub_z, hub_vz);
        let damped_vz = self.beta_t * hub_vz.max_num(zero);
        let mut fz = zero;
        let mut done = V::Mask::splat(false);
        let mut u = self.flat_contact_edge(hub_z).min(c);
        let (mut outer, mut cur) = (contact(u + 1), contact(u));
        loop {
            if u < c {
                let closed = (outer.0 * self.inv_ramp).simd_ge(V::lit(1.0))
                    & cur.0.simd_ge(damped_vz * self.inv_cos[c + u]);
                let now = closed & !done;
                if now.any() {
                    let linear = self.cum_p[u] - (hub_z + self.beta_t * hub_vz) * self.cum_q[u];
                    fz = V::select(now, fz + linear, fz);
                    done = done | now;
                    if done.all() {
                        break;
                    }
                }
            }
            if u == 0 {
                let f = self.ray_force(outer, cur, outer);
                fz = V::select(done, fz, fz + f * self.cos[c]);
                break;
            }
            let inner = contact(u - 1);
            let f = self.ray_force(inner, cur, outer);
            fz = V::select(done, fz, fz + (f + f) * self.cos[c + u]);
            (outer, cur) = (cur, inner);
            u -= 1;
        }
        fz
    }

    /// The first ring u = |j - centre| whose rays have no deflection on the flat road with the
    /// hub `hub_z` above its design height (the centre's count, the last ring + 1, where every
    /// ray touches): the contact test of [`TireT::flat_contact`] itself, R0 cos_j - h0 - z > 0,
    /// by bisection over its decreasing per-ray constant, so it needs no acos. The walk of
    /// [`TireT::flat_road_force`] starts there; a start further out would only add zeros. On
    /// lanes, the widest lane's: the first ring where no lane's ray touches (a ring's test
    /// falls with u in every lane, so their union does too), each lane with its own tire.
    #[inline(always)]
    pub fn flat_contact_edge(&self, hub_z: V) -> usize {
        let c = self.centre();
        let zero = V::lit(0.0);
        // flat[c + u] falls as u grows: find the first u with flat[c + u] - z <= 0.
        let (mut lo, mut hi) = (0, c + 1);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if (self.flat[c + mid] - hub_z).simd_gt(zero).any() {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The flat-road contact of ray centre + u, none past the last ray.
    #[inline(always)]
    fn ring_contact(&self, u: usize, hub_z: V, hub_vz: V) -> (V, V) {
        if u <= self.centre() {
            self.flat_contact(self.centre() + u, hub_z, hub_vz)
        } else {
            (V::lit(0.0), V::lit(0.0))
        }
    }
}

/// The sums of the flat-road closed form (`TireT::cum_p`, `cum_q`) for ray stiffness `k_r`
/// and design hub height `h0`: with A_j = R0 - h0 / cos_j and B_j = 1 / cos_j (a ray's
/// deflection is A_j - z B_j, its rate -v_z B_j),
/// P_j = cos_j ((k_r + 2 k_ir) A_j - k_ir (A_{j-1} + A_{j+1})), Q_j likewise with B.
pub fn flat_road_sums(tire: &Tire, fan: &RayFan, k_r: f64, h0: f64) -> (Vec<f64>, Vec<f64>) {
    let cos = &fan.cos;
    let centre = (cos.len() - 1) / 2;
    let k_ir = tire.interradial_ratio * k_r;
    let a = |j: usize| tire.unloaded_radius - h0 / cos[j];
    let b = |j: usize| 1.0 / cos[j];
    let ring = |v: &dyn Fn(usize) -> f64, j: usize| {
        cos[j] * ((k_r + 2.0 * k_ir) * v(j) - k_ir * (v(j - 1) + v(j + 1)))
    };
    let (mut cum_p, mut cum_q) = (Vec::with_capacity(centre), Vec::with_capacity(centre));
    for u in 0..centre {
        let j = centre + u;
        let (p, q) = (ring(&a, j), ring(&b, j));
        // Ray c - u is ray c + u mirrored; the centre ray once.
        let twice = if u == 0 { 1.0 } else { 2.0 };
        let (p0, q0) = (
            cum_p.last().copied().unwrap_or(0.0),
            cum_q.last().copied().unwrap_or(0.0),
        );
        cum_p.push(p0 + twice * p);
        cum_q.push(q0 + twice * q);
    }
    (cum_p, cum_q)
}

#[cfg(test)]
mod tests {
    use super::super::testing::paper;
    use super::*;

    #[test]
    fn the_contact_edge_is_the_first_ray_without_deflection() {
        let (_, t, _) = paper();
        let c = t.centre();
        let mut seen = std::collections::BTreeSet::new();
        for i in 0..=400 {
            // From 40 mm below the design height (every ray on a 0.316 m tire at 60 degrees
            // touches below about -0.13 m) to past touchdown.
            let z = -0.2 + 0.25 * i as f64 / 400.0;
            let u = t.flat_contact_edge(z);
            seen.insert(u);
            // Rays from the edge outward touch nothing, the one inside touches.
            for w in u..=c {
                assert_eq!(t.flat_contact(c + w, z, 0.3).0, 0.0, "z {z}: ring {w}");
            }
            if u > 0 {
                assert!(
                    t.flat_contact(c + u - 1, z, 0.3).0 > 0.0,
                    "z {z}: ring {}",
                    u - 1
                );
            }
            // The widened acos bound it replaces is never nearer the centre.
            assert!(u <= t.contact_half_width(z, 0.0) || u == c + 1, "z {z}");
        }
        // Heights from every ray touching (c + 1) to none (0) were all met.
        assert!(seen.contains(&0) && seen.contains(&(c + 1)) && seen.len() > 30);
    }

    #[test]
    fn flat_road_closed_form_equals_the_general_walk() {
        // Every hub height from deep compression to just touching, every vertical speed from
        // fast compression to a rebound fast enough to clamp the inner rays, in f64 and f32.
        let (m, t, _) = paper();
        let t32 = TireT::<f32>::new(&m.params.tire, m.tire.k_r, m.tire.h0);
        let mut band = 0;
        for i in 0..=80 {
            let z = -0.05 + 0.077 * i as f64 / 80.0;
            for vz in [-4.0, -1.0, -0.2, 0.0, 0.05, 0.4, 1.3, 3.0, 12.0] {
                let walk = |j| t.flat_contact(j, z, vz);
                let general = t.hub_force(t.centre(), false, walk)[1];
                let closed = t.flat_road_force(z, vz);
                let scale = general.abs().max(1.0);
                assert!(
                    (closed - general).abs() < 1e-11 * scale,
                    "z {z}, vz {vz}: {closed} vs {general}"
                );
                let walk32 = |j| t32.flat_contact(j, z as f32, vz as f32);
                let general32 = t32.hub_force(t32.centre(), false, walk32)[1] as f64;
                let closed32 = t32.flat_road_force(z as f32, vz as f32) as f64;
                assert!(
                    (closed32 - general).abs() < 2e-6 * scale.max(4844.0),
                    "f32 z {z}, vz {vz}"
                );
                assert!((general32 - general).abs() < 2e-6 * scale.max(4844.0));
                band += (general > 0.0) as usize;
            }
        }
        assert!(band > 400, "{band}");
    }
}
