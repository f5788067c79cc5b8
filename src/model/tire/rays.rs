//! The tire on the road: each ray's contact where the road departs from the flat, and what
//! that changes in the hub's force against the flat road's closed form. Where a ray meets
//! the road is the road's to say (`RoadT::hit`, `RoadT::band_tangents`).

use super::TireT;
use crate::model::real::Real;
use crate::model::road::RoadT;
use crate::model::simd::{Mask, Simd};

impl<V: Simd> TireT<V> {
    /// Deflection delta_j and damped rate w_j = c_j d delta_j/dt of ray j on the road
    /// (MODEL.md 4.4). `hub` and `hub_vel` are the hub's (x, z) displacement from design and
    /// velocity; `px` the hub's x relative to the road profile's start.
    #[inline(always)]
    pub fn ray_contact(
        &self,
        road: &RoadT<V>,
        j: usize,
        hub: [V; 2],
        hub_vel: [V; 2],
        px: V,
    ) -> (V, V) {
        let sp = V::splat;
        let zero = V::lit(0.0);
        let (s, c) = (self.sin[j], self.cos[j]);
        // Where the ray meets the flat road's level, and how far it is from there to the hub.
        let x_flat = px + (hub[1] * self.tan[j] + self.h0_tan[j]);
        let rho_flat = (hub[1] + self.h0) * self.inv_cos[j];
        let flat_valid = road.off_footprint(x_flat);
        let flat = self.flat_contact(j, hub[1], hub_vel[1]);
        let flat_first = flat_valid & road.flat_first;
        if flat_first.all() {
            return flat;
        }
        // The deflection is the flat road's plus the road's lift over it.
        let (lift, normal, on_flat) = road.hit(s, c, self.tan[j], x_flat, rho_flat, flat_valid);
        let delta = (self.flat[j] - hub[1]) * self.inv_cos[j] + lift;
        let n_dot_u = normal[0] * s - normal[1] * c;
        let rate = (normal[0] * (hub_vel[0] + sp(road.speed)) + normal[1] * hub_vel[1]) / n_dot_u;
        let touches = delta.simd_gt(zero);
        let on_road = (
            V::select(touches, delta, zero),
            V::select(touches, self.ramp(delta) * rate, zero),
        );
        let use_flat = flat_first | on_flat;
        (
            V::select(use_flat, flat.0, on_road.0),
            V::select(use_flat, flat.1, on_road.1),
        )
    }

    /// The rays that can meet the road, as an index range widened by one ray each side: those
    /// whose tangent lies in [`RoadT::band_tangents`] (oz the hub's height above the flat
    /// road); every ray where the road gives none. On lanes, the union of the bands of the
    /// lanes in `near`: the ray index rises with the tangent, so where every lane's tire has
    /// the same ray spacing the lowest and highest tangent over the lanes give it exactly;
    /// with lanes of other spacings each lane's band is formed and the union taken.
    #[inline(always)]
    pub fn road_band(&self, road: &RoadT<V>, hub_z: V, px: V, near: V::Mask) -> (usize, usize) {
        let last = self.sin.len() - 1;
        let oz = hub_z + self.h0;
        let Some((lowest, highest)) = road.band_tangents(oz, px, near) else {
            return (0, last);
        };
        let spacing = self.spacing.lane(0);
        let one_spacing = !(self.spacing.simd_lt(V::splat(spacing))
            | self.spacing.simd_gt(V::splat(spacing)))
        .any();
        if one_spacing {
            return band_of(
                self.centre(),
                spacing,
                lowest.reduce_min(),
                highest.reduce_max(),
            );
        }
        std::hint::cold_path();
        (0..V::LANES)
            .filter(|&l| near.lane(l))
            .map(|l| {
                band_of(
                    self.centre(),
                    self.spacing.lane(l),
                    lowest.lane(l),
                    highest.lane(l),
                )
            })
            .fold((usize::MAX, 0), |(lo, hi), (a, b)| (lo.min(a), hi.max(b)))
    }

    /// What the road changes in the hub's force (x, z) against the flat road's
    /// ([`TireT::flat_road_force`]): over the band of rays that can meet it, and their
    /// neighbours (whose forces share those rays' deflections), each ray's force with its true
    /// contact less its force on flat road. Outside, both are the same. On lanes, over the
    /// union of the bands of the lanes in `near` (where a lane's rays outside its own band
    /// meet the flat road first, so they add exact zeros).
    #[inline(always)]
    pub fn road_correction(
        &self,
        road: &RoadT<V>,
        hub: [V; 2],
        hub_vel: [V; 2],
        px: V,
        near: V::Mask,
    ) -> [V; 2] {
        let n = self.sin.len();
        let zero = V::lit(0.0);
        let none = (zero, zero);
        let (lo, hi) = self.road_band(road, hub[1], px, near);
        let first = lo.saturating_sub(1);
        let last = (hi + 1).min(n - 1);
        let flat = |j: usize| self.flat_or_none(j, hub[1], hub_vel[1]);
        let (mut road_prev, mut flat_prev) = if first > 0 {
            (
                self.on_road(road, (lo, hi), first - 1, hub, hub_vel, px),
                flat(first - 1),
            )
        } else {
            (none, none)
        };
        let (mut road_cur, mut flat_cur) = (
            self.on_road(road, (lo, hi), first, hub, hub_vel, px),
            flat(first),
        );
        let (mut fx, mut fz) = (zero, zero);
        for j in first..=last {
            let road_next = self.on_road(road, (lo, hi), j + 1, hub, hub_vel, px);
            let flat_next = flat(j + 1);
            let d = self.ray_force(road_prev, road_cur, road_next)
                - self.ray_force(flat_prev, flat_cur, flat_next);
            fx -= d * self.sin[j];
            fz += d * self.cos[j];
            (road_prev, flat_prev) = (road_cur, flat_cur);
            (road_cur, flat_cur) = (road_next, flat_next);
        }
        [fx, fz]
    }

    /// Ray j's contact on the road inside `band`, its flat-road one outside.
    #[inline(always)]
    fn on_road(
        &self,
        road: &RoadT<V>,
        band: (usize, usize),
        j: usize,
        hub: [V; 2],
        hub_vel: [V; 2],
        px: V,
    ) -> (V, V) {
        if j >= band.0 && j <= band.1 {
            self.ray_contact(road, j, hub, hub_vel, px)
        } else {
            self.flat_or_none(j, hub[1], hub_vel[1])
        }
    }
}

/// The rays between tangents `lowest` and `highest` of a fan of `2 centre + 1` rays spaced
/// `spacing` apart, widened by one each side ([`TireT::road_band`]); lo > hi where no ray
/// lies between.
#[inline(always)]
fn band_of<T: Real>(centre: usize, spacing: T, lowest: T, highest: T) -> (usize, usize) {
    let last = 2 * centre;
    // Ray j points at angle (j - centre) spacing.
    let ray = |t: T| T::c(centre as f64) + t.atan() / spacing;
    let lo = (ray(lowest).floor() - T::one()).max(T::zero());
    let hi = (ray(highest).ceil() + T::one()).min(T::c(last as f64));
    (lo.to_usize().unwrap_or(0), hi.to_usize().unwrap_or(last))
}

#[cfg(test)]
mod tests {
    use super::super::testing::paper;
    use crate::model::road::Road;

    /// is below the road (as a height function of x), then bisect.
    fn first_hit_by_marching(g: &Road, s: f64, c: f64, px: f64, oz: f64) -> f64 {
        let below = |rho: f64| oz - rho * c <= g.height_at(px + rho * s);
        let (mut lo, mut hi) = (0.0, 0.0);
        while !below(hi) {
            lo = hi;
            hi += 2e-5;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if below(mid) { hi = mid } else { lo = mid }
        }
        0.5 * (lo + hi)
    }

    #[test]
    fn ray_lengths_over_the_flanks_and_apex_match_an_independent_intersection() {
        let (m, t, r) = paper();
        let ev = &m.params.event;
        let h0 = m.tire.h0;
        let (half, base) = (0.5 * ev.bump_base, ev.bump_base);
        let g = Road::of_event(ev).unwrap();
        let mut seen = 0;
        // Hub positions over the bump's approach, flanks and apex; every ray.
        for px in [
            -0.25, -0.1, -0.02, 0.0, 0.03, 0.07, half, 0.13, 0.18, base, 0.3,
        ] {
            for hub_z in [0.0, 0.02, 0.04] {
                let oz = hub_z + h0;
                for j in 0..t.sin.len() {
                    let (delta, _) = t.ray_contact(&r, j, [0.0, hub_z], [0.0, 0.0], px);
                    let rho = first_hit_by_marching(&g, t.sin[j], t.cos[j], px, oz);
                    let want = (t.r0 - rho).max(0.0);
                    assert!(
                        (delta - want).abs() < 1e-9,
                        "px {px}, hub_z {hub_z}, ray {j}: {delta} vs {want}"
                    );
                    seen += (want > 0.0 && px > 0.0 && px < base) as usize;
                }
            }
        }
        assert!(seen > 100, "few rays touched the bump: {seen}");
        // By hand: straight down over the rising flank, the apex and the falling flank.
        let c = t.centre();
        let down = |px: f64| t.r0 - t.ray_contact(&r, c, [0.0, 0.0], [0.0, 0.0], px).0;
        let slope = ev.bump_height / half;
        assert!((down(0.05) - (h0 - slope * 0.05)).abs() < 1e-12);
        assert!((down(0.15) - (h0 - slope * (base - 0.15))).abs() < 1e-12);
        let top = g.top();
        assert!((down(half) - (h0 - top)).abs() < 1e-12);
    }

    #[test]
    fn ray_rate_is_the_time_derivative_of_its_deflection() {
        // d delta/dt from the road's normal at the hit against a central difference in time:
        // the road moves at -v, the hub at (vx, vz). Hub and ray chosen so the hits lie on
        // the flanks and on each arc.
        let (m, t, r) = paper();
        let v = m.params.event.speed;
        let (vx, vz) = (0.3, -0.7);
        let mut arcs = 0;
        for px in [
            -0.012, 0.0, 0.02, 0.095, 0.1, 0.105, 0.15, 0.198, 0.2, 0.203,
        ] {
            for j in [t.centre() - 7, t.centre(), t.centre() + 5] {
                let at = |dt: f64| {
                    let hub = [vx * dt, 0.01 + vz * dt];
                    t.ray_contact(&r, j, hub, [vx, vz], px + (vx + v) * dt)
                };
                let (delta, w) = at(0.0);
                if delta <= 1e-3 {
                    continue; // the ramp: w = rate only past delta_s
                }
                let e = 1e-7;
                let fd = (at(e).0 - at(-e).0) / (2.0 * e);
                assert!(
                    (w - fd).abs() < 1e-5 * (1.0 + fd.abs()),
                    "px {px}, ray {j}: {w} vs {fd}"
                );
                arcs += 1;
            }
        }
        assert!(arcs > 15, "{arcs}");
    }

    #[test]
    fn road_band_correction_equals_the_general_walk() {
        // The flat road's closed form plus the correction over the band of rays that can meet
        // the bump, against every ray's contact walked in full, across the bump's approach,
        // passage and departure.
        let (m, t, r) = paper();
        let top = Road::of_event(&m.params.event).unwrap().top();
        let general = |z: f64, vz: f64, vx: f64, px: f64| {
            let w = t.contact_half_width(z, top);
            t.hub_force(w, false, |j| t.ray_contact(&r, j, [0.0, z], [vx, vz], px))
        };
        let mut touched = 0;
        for i in 0..=150 {
            let px = r.near[0] + (r.near[1] - r.near[0]) * i as f64 / 150.0;
            for (z, vz, vx) in [
                (0.0, 0.0, 0.0),
                (0.015, 0.8, -0.2),
                (-0.01, -1.5, 0.3),
                (0.03, 2.5, 0.0),
            ] {
                let want = general(z, vz, vx, px);
                let flat = t.flat_road_force(z, vz);
                let [fx, fz] = t.road_correction(&r, [0.0, z], [vx, vz], px, true);
                let scale = want[1].abs().max(1.0);
                assert!(
                    (fx - want[0]).abs() < 1e-10 * scale,
                    "px {px} z {z}: fx {fx} vs {}",
                    want[0]
                );
                assert!(
                    (flat + fz - want[1]).abs() < 1e-10 * scale,
                    "px {px} z {z}: fz {} vs {}",
                    flat + fz,
                    want[1]
                );
                touched += (fx.abs() > 1.0) as usize;
            }
        }
        assert!(touched > 100, "{touched}");
        // The band is narrow away from the bump's footprint.
        let (lo, hi) = t.road_band(&r, 0.0, -0.2, true);
        assert!(lo > t.centre() && hi - lo < 30, "{lo}..{hi}");
    }
}
