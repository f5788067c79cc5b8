//! The tire against MODEL.md 4.4: calibration, flat-road closed form, ray walk and the bump band.

use super::*;
use crate::model::Model;

fn paper() -> (Model, TireT<f64>, RoadT<f64>) {
    let m = Model::paper();
    let t = TireT::<f64>::new(&m.params.tire, m.tire.k_r, m.tire.h0);
    let r = RoadT::<f64>::new(&m.params.event, m.params.tire.ray_half_angle, t.reach);
    (m, t, r)
}

#[test]
fn rounded_bump_has_the_dimensions_of_model_md() {
    // MODEL.md 4.7: the apex stands 48.8 mm high; each foot's arc spans 4.5 mm of road,
    // from 2.4 mm before the corner; the apex's arc spans 8.9 mm.
    let ev = BumpEvent::default();
    let g = RoadGeometry::new(&ev);
    assert!((g.top * 1e3 - 48.8).abs() < 0.05, "top {} mm", g.top * 1e3);
    let [foot, apex, end] = g.arcs;
    assert!((foot.span[0] * 1e3 + 2.4).abs() < 0.05);
    assert!(((foot.span[1] - foot.span[0]) * 1e3 - 4.5).abs() < 0.05);
    assert!(((apex.span[1] - apex.span[0]) * 1e3 - 8.9).abs() < 0.05);
    assert!(((end.span[1] - end.span[0]) * 1e3 - 4.5).abs() < 0.05);
    // The road is continuous with a continuous slope: each arc meets its straight
    // neighbours at the same height and slope (checked as a function of x).
    let h = |x: f64| g.height_at(&ev, x);
    for x in [
        foot.span[0],
        foot.span[1],
        apex.span[0],
        apex.span[1],
        end.span[0],
        end.span[1],
    ] {
        let e = 1e-9;
        assert!((h(x - e) - h(x + e)).abs() < 1e-8, "height jumps at {x}");
        let slope = |x: f64| (h(x + 1e-7) - h(x - 1e-7)) / 2e-7;
        assert!(
            (slope(x - 1e-6) - slope(x + 1e-6)).abs() < 1e-3,
            "slope jumps at {x}"
        );
    }
}

/// The first hit of ray j from (px, oz) found independently: march along the ray until it
/// is below the road (as a height function of x), then bisect.
fn first_hit_by_marching(ev: &BumpEvent, s: f64, c: f64, px: f64, oz: f64) -> f64 {
    let g = RoadGeometry::new(ev);
    let below = |rho: f64| oz - rho * c <= g.height_at(ev, px + rho * s);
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
    let mut seen = 0;
    // Hub positions over the bump's approach, flanks and apex; every ray.
    for px in [
        -0.25, -0.1, -0.02, 0.0, 0.03, 0.07, half, 0.13, 0.18, base, 0.3,
    ] {
        for hub_z in [0.0, 0.02, 0.04] {
            let oz = hub_z + h0;
            for j in 0..t.sin.len() {
                let (delta, _) = t.ray_contact(&r, j, [0.0, hub_z], [0.0, 0.0], px);
                let rho = first_hit_by_marching(ev, t.sin[j], t.cos[j], px, oz);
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
    let top = RoadGeometry::new(ev).top;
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

#[test]
fn bump_band_correction_equals_the_general_walk() {
    // The flat road's closed form plus the correction over the band of rays that can meet
    // the bump, against every ray's contact walked in full, across the bump's approach,
    // passage and departure.
    let (m, t, r) = paper();
    let general = |z: f64, vz: f64, vx: f64, px: f64| {
        let w = t.contact_half_width(z, r.top);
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
            let [fx, fz] = t.bump_correction(&r, [0.0, z], [vx, vz], px, true);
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
    let (lo, hi) = t.bump_band(&r, 0.0, -0.2, true);
    assert!(lo > t.centre() && hi - lo < 30, "{lo}..{hi}");
    let _ = m;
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
