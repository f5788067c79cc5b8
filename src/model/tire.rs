//! Radial-interradial spring tire over the bump road (MODEL.md section 4.4): ray contact, ray
//! forces, and the once-per-model calibration of the ray stiffness k_r.
//!
//! Past 800 lines because the road's geometry (the triangle's flanks and fillet arcs) still
//! lives here beside the tire: it moves out, and the tire splits into rays, flat road and
//! calibration, together with the GPU's road table, whose kernel must keep its outputs bit for
//! bit. Its tests are in `tire/tests.rs`.

use super::params::{BumpEvent, Tire};
use super::real::Real;
use super::simd::{Mask, Simd};

/// Tire constants in the float type of a run. Built once per model.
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
    /// tan(theta_j) and h0 tan(theta_j), m: where ray j meets the flat road's level,
    /// relative to the hub, without h0's rounding in f32.
    pub tan: Vec<T>,
    pub h0_tan: Vec<T>,
    pub r0: T,
    pub h0: T,
    /// Ray stiffness k_r, interradial stiffness k_ir, N/m; ray damping beta_t, s.
    pub k_r: T,
    pub k_ir: T,
    pub beta_t: T,
    /// 1 / delta_s, 1/m: the contact ramp c_j = min(1, delta_j / delta_s) (MODEL.md 4.4).
    pub inv_ramp: T,
    /// The flat-road closed form (`flat_road_force`): for ring u = |j - c| = 0..centre-1, the
    /// sums over the rays |j - c| <= u of P_j and Q_j, N and N/m, where a ray past the contact
    /// ramp, with its neighbours, and not clamped carries F_j cos_j = P_j - (z + beta_t v_z) Q_j
    /// for a hub at height z moving at v_z. Computed once, in f64.
    pub cum_p: Vec<T>,
    pub cum_q: Vec<T>,
    /// Ray spacing, rad.
    pub spacing: T,
    /// Horizontal reach of the outermost rays, R0 sin(half angle), m.
    pub reach: f64,
}

/// One circular arc of the road: a rounded corner of the bump.
#[derive(Clone, Copy, Debug)]
pub struct ArcT<T> {
    /// Centre (x, z), m, relative to the bump's start and the flat road's level.
    pub centre: [T; 2],
    /// The x-range of road it covers, m.
    pub span: [T; 2],
    /// Convex (the apex: the road is the top of the circle, a ray meets it at the nearer root)
    /// or concave (a foot: the road is the bottom, the farther root).
    pub convex: bool,
}

/// The road (MODEL.md 4.4, 4.7), in coordinates relative to the bump's start and the flat
/// road's level: flat at z = 0, an isosceles bump of height h on a base b starting at x = 0,
/// its two feet and its apex rounded by arcs of radius r_f tangent to both sides. In the
/// model frame the bump's start is at `lead - v t` (`ModelT::road_position`).
#[derive(Clone, Copy, Debug)]
pub struct RoadT<T> {
    /// Forward speed v, m/s (the road moves at -v).
    pub speed: T,
    /// Slope of the rising flank, h / (b/2) (the falling flank has the opposite slope).
    pub slope: T,
    /// Base b, m.
    pub base: T,
    /// The x-ranges of the straight parts of the rising and falling flanks, m.
    pub rise_span: [T; 2],
    pub fall_span: [T; 2],
    /// Upward unit normals (x, z) of the rising and falling flanks.
    pub n_rise: [T; 2],
    pub n_fall: [T; 2],
    /// Where the road leaves the flat: x < -foot_reach and x > b + foot_reach are flat.
    pub foot_reach: T,
    /// The arcs: the foot at the start, the apex, the foot at the end.
    pub arcs: [ArcT<T>; 3],
    /// The apex's x (b/2) and the rounded apex's height, m: the road rises to it and falls
    /// after, and nowhere stands higher.
    pub apex_x: T,
    pub top: T,
    /// The fillet radius r_f's square and inverse, m^2, 1/m; `rounded` is false for r_f = 0
    /// (sharp corners, MODEL.md 1.0), where the arcs have no extent and are skipped.
    pub fillet2: T,
    pub inv_fillet: T,
    pub rounded: bool,
    /// Whether a ray whose flat-road hit lies off the bump's footprint meets nothing before
    /// it: true when the flanks are flatter than the outermost rays are steep,
    /// slope tan(half angle) < 1 (the paper's bump: 0.87), so those rays skip the bump.
    pub flat_first: bool,
    /// The hub's x relative to the bump's start between which rays can reach the bump:
    /// the bump's footprint widened by the tire's reach R0 sin(half angle), m.
    pub near: [T; 2],
}

impl<T: Real> RoadT<T> {
    /// The road of an event for a tire whose rays span +-`half_angle` and reach `reach` m
    /// ahead and behind.
    pub fn new(ev: &BumpEvent, half_angle: f64, reach: f64) -> Self {
        let g = RoadGeometry::new(ev);
        let c = |x: f64| T::c(x);
        let c2 = |v: [f64; 2]| v.map(c);
        let arc = |a: &ArcGeometry| ArcT {
            centre: c2(a.centre),
            span: c2(a.span),
            convex: a.convex,
        };
        Self {
            speed: c(ev.speed),
            slope: c(g.slope),
            base: c(ev.bump_base),
            rise_span: c2(g.rise_span),
            fall_span: c2(g.fall_span),
            n_rise: c2(g.n_rise),
            n_fall: c2(g.n_fall),
            foot_reach: c(g.foot_reach),
            arcs: g.arcs.each_ref().map(arc),
            apex_x: c(0.5 * ev.bump_base),
            top: c(g.top),
            fillet2: c(ev.fillet_radius * ev.fillet_radius),
            inv_fillet: c(if ev.fillet_radius > 0.0 {
                1.0 / ev.fillet_radius
            } else {
                0.0
            }),
            rounded: ev.fillet_radius > 0.0,
            flat_first: g.slope * half_angle.tan() < 1.0,
            near: [
                c(-g.foot_reach - reach),
                c(ev.bump_base + g.foot_reach + reach),
            ],
        }
    }
}

impl<T: Real> RoadT<T> {
    /// Whether a ray from the hub (`px` relative to the bump's start) to its flat-road level
    /// point `x_flat`, direction (s, -c), meets the falling half of the bump first (else the
    /// rising half; the apex belongs to both). The road rises to the apex and falls after, and
    /// the ray only descends: the ray meets the hub's half when it crosses the apex's vertical
    /// at or below the apex's top, else the half it lands in. That height is |x_flat - apex_x|
    /// c / |s| (the ray crosses only where the two points lie on either side, so s != 0).
    #[inline(always)]
    pub fn falls_first<V: Simd<Scalar = T>>(&self, px: V, x_flat: V, s: V, c: V) -> V::Mask {
        let zero = V::lit(0.0);
        let apex_x = V::splat(self.apex_x);
        let land = x_flat - apex_x;
        let hub = px - apex_x;
        let (land_falls, hub_falls) = (land.simd_gt(zero), hub.simd_gt(zero));
        let crosses = (land_falls ^ hub_falls)
            & (land.simd_abs() * c).simd_le(V::splat(self.top) * s.simd_abs());
        (crosses & hub_falls) | (!crosses & land_falls)
    }
}

/// One arc of [`RoadGeometry`], f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArcGeometry {
    pub centre: [f64; 2],
    pub span: [f64; 2],
    pub convex: bool,
}

/// The rounded bump's geometry in f64, computed once per model (MODEL.md 4.7). With the flank
/// angle a = atan(h / (b/2)), a foot's arc meets the flat and the flank r_f tan(a/2) from the
/// corner, the apex's arc meets each flank r_f tan(a) from the apex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadGeometry {
    pub slope: f64,
    pub rise_span: [f64; 2],
    pub fall_span: [f64; 2],
    pub n_rise: [f64; 2],
    pub n_fall: [f64; 2],
    pub foot_reach: f64,
    pub arcs: [ArcGeometry; 3],
    /// Height of the rounded apex, m.
    pub top: f64,
}

impl RoadGeometry {
    pub fn new(ev: &BumpEvent) -> Self {
        let (h, b, r) = (ev.bump_height, ev.bump_base, ev.fillet_radius);
        let half = 0.5 * b;
        let a = h.atan2(half);
        let (sin_a, cos_a) = a.sin_cos();
        let foot = r * (0.5 * a).tan();
        // The apex arc's centre lies r / cos(a) below the apex corner, on the axis.
        let apex_z = h - r / cos_a;
        Self {
            slope: h / half,
            rise_span: [foot * cos_a, half - r * sin_a],
            fall_span: [half + r * sin_a, b - foot * cos_a],
            n_rise: [-sin_a, cos_a],
            n_fall: [sin_a, cos_a],
            foot_reach: foot,
            arcs: [
                ArcGeometry {
                    centre: [-foot, r],
                    span: [-foot, foot * cos_a],
                    convex: false,
                },
                ArcGeometry {
                    centre: [half, apex_z],
                    span: [half - r * sin_a, half + r * sin_a],
                    convex: true,
                },
                ArcGeometry {
                    centre: [b + foot, r],
                    span: [b - foot * cos_a, b + foot],
                    convex: false,
                },
            ],
            top: apex_z + r,
        }
    }

    /// The road's height at x (relative to the bump's start), m: the road as a function,
    /// for tests and plots.
    pub fn height_at(&self, ev: &BumpEvent, x: f64) -> f64 {
        let r = ev.fillet_radius;
        for arc in &self.arcs {
            if r > 0.0 && x >= arc.span[0] && x <= arc.span[1] {
                let dx = x - arc.centre[0];
                let dz = (r * r - dx * dx).max(0.0).sqrt();
                return if arc.convex {
                    arc.centre[1] + dz
                } else {
                    arc.centre[1] - dz
                };
            }
        }
        if x <= 0.0 || x >= ev.bump_base {
            0.0
        } else if x <= 0.5 * ev.bump_base {
            self.slope * x
        } else {
            self.slope * (ev.bump_base - x)
        }
    }
}

/// Distance returned by a ray that hits nothing.
pub const NO_HIT: f64 = 1e30;

/// The lift of a ray over the line z = slope (x - x0): rho_flat - rho, how much nearer than
/// the flat level (met at x_flat, rho_flat from the hub) the ray (s, -c) meets the line, where
/// that hit lies within `span`; -NO_HIT where it does not. The ray meets the line's upper side
/// only where c + slope s > 0 (MODEL.md 4.7). From the flat-road hit F: the line stands
/// slope (x_flat - x0) above it, and the ray climbs back c + slope s of that per unit length.
#[inline(always)]
fn line_lift<V: Simd>(slope: V, x0: V, span: [V; 2], s: V, c: V, x_flat: V, rho_flat: V) -> V {
    let den = c + slope * s;
    let lift = slope * (x_flat - x0) / den;
    let x = x_flat - lift * s;
    let hit =
        den.simd_gt(V::lit(0.0)) & lift.simd_le(rho_flat) & x.simd_ge(span[0]) & x.simd_le(span[1]);
    V::select(hit, lift, V::lit(-NO_HIT))
}

/// The lift of a ray over an arc of radius^2 `r2` (see [`line_lift`]), or -NO_HIT: with
/// w = F - centre, the ray F - lift u meets the circle where lift = u.w +- sqrt(r^2 - (w x u)^2),
/// the larger root (nearer the hub) on a convex arc, the smaller on a concave one, within the
/// arc's span. The discriminant is formed as r^2 - (w x u)^2, which has no cancellation in f32.
#[inline(always)]
fn arc_lift<V: Simd>(arc: &ArcT<V>, r2: V, s: V, c: V, x_flat: V, rho_flat: V) -> V {
    let dx = x_flat - arc.centre[0];
    let cz = arc.centre[1];
    let along = s * dx + c * cz;
    let across = s * cz - c * dx;
    let disc = r2 - across * across;
    let root = disc.simd_sqrt();
    let lift = if arc.convex {
        along + root
    } else {
        along - root
    };
    let x = x_flat - lift * s;
    let hit = disc.simd_ge(V::lit(0.0))
        & lift.simd_le(rho_flat)
        & x.simd_ge(arc.span[0])
        & x.simd_le(arc.span[1]);
    V::select(hit, lift, V::lit(-NO_HIT))
}

impl<T: Real> ArcT<T> {
    /// The same arc in every lane.
    #[inline(always)]
    fn splat<V: Simd<Scalar = T>>(&self) -> ArcT<V> {
        ArcT {
            centre: self.centre.map(V::splat),
            span: self.span.map(V::splat),
            convex: self.convex,
        }
    }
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
        let (cum_p, cum_q) = flat_road_sums(tire, k_r, h0);
        Self {
            cum_p: cum_p.into_iter().map(T::c).collect(),
            cum_q: cum_q.into_iter().map(T::c).collect(),
            sin: th.iter().map(|t| T::c(t.sin())).collect(),
            cos: th.iter().map(|t| T::c(t.cos())).collect(),
            flat: th.iter().map(|t| T::c(r0 * t.cos() - h0)).collect(),
            inv_cos: th.iter().map(|t| T::c(1.0 / t.cos())).collect(),
            tan: th.iter().map(|t| T::c(t.tan())).collect(),
            h0_tan: th.iter().map(|t| T::c(h0 * t.tan())).collect(),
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

    /// Index of the centre ray (straight down; the ray count is odd).
    pub fn centre(&self) -> usize {
        (self.sin.len() - 1) / 2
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
    pub fn flat_road_force<V: Simd<Scalar = T>>(&self, hub_z: V, hub_vz: V) -> V {
        let s = V::splat;
        let zero = V::lit(0.0);
        let c = self.centre();
        let contact = |u: usize| self.ring_contact(u, hub_z, hub_vz);
        let damped_vz = s(self.beta_t) * hub_vz.max_num(zero);
        let mut fz = zero;
        let mut done = V::Mask::splat(false);
        let mut u = self.flat_contact_edge(hub_z.reduce_min()).min(c);
        let (mut outer, mut cur) = (contact(u + 1), contact(u));
        loop {
            if u < c {
                let closed = (outer.0 * s(self.inv_ramp)).simd_ge(V::lit(1.0))
                    & cur.0.simd_ge(damped_vz * s(self.inv_cos[c + u]));
                let now = closed & !done;
                if now.any() {
                    let linear =
                        s(self.cum_p[u]) - (hub_z + s(self.beta_t) * hub_vz) * s(self.cum_q[u]);
                    fz = V::select(now, fz + linear, fz);
                    done = done | now;
                    if done.all() {
                        break;
                    }
                }
            }
            if u == 0 {
                let f = self.ray_force(outer, cur, outer);
                fz = V::select(done, fz, fz + f * s(self.cos[c]));
                break;
            }
            let inner = contact(u - 1);
            let f = self.ray_force(inner, cur, outer);
            fz = V::select(done, fz, fz + (f + f) * s(self.cos[c + u]));
            (outer, cur) = (cur, inner);
            u -= 1;
        }
        fz
    }

    /// The first ring u = |j - centre| whose rays have no deflection on the flat road with the
    /// hub `hub_z` above its design height (the centre's count, the last ring + 1, where every
    /// ray touches): the contact test of [`TireT::flat_contact`] itself, R0 cos_j - h0 - z > 0,
    /// by bisection over its decreasing per-ray constant, so it needs no acos. The walk of
    /// [`TireT::flat_road_force`] starts there; a start further out would only add zeros.
    #[inline(always)]
    pub fn flat_contact_edge(&self, hub_z: T) -> usize {
        let c = self.centre();
        // flat[c + u] falls as u grows: find the first u with flat[c + u] - z <= 0.
        let (mut lo, mut hi) = (0, c + 1);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if self.flat[c + mid] - hub_z > T::zero() {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// The flat-road contact of ray centre + u, none past the last ray.
    #[inline(always)]
    fn ring_contact<V: Simd<Scalar = T>>(&self, u: usize, hub_z: V, hub_vz: V) -> (V, V) {
        if u <= self.centre() {
            self.flat_contact(self.centre() + u, hub_z, hub_vz)
        } else {
            (V::lit(0.0), V::lit(0.0))
        }
    }

    /// Half-width m of the rays that can touch a road whose top is `top` above the flat level,
    /// with the hub `hub_z` above its design height: rays centre-m..=centre+m are those with
    /// R0 cos(theta) >= h0 + hub_z - top, widened by one ray each side. Rays outside have
    /// exactly zero deflection. On lanes, the widest lane's (the lowest hub's).
    #[inline(always)]
    pub fn contact_half_width<V: Simd<Scalar = T>>(&self, hub_z: V, top: T) -> usize {
        let centre = self.centre();
        let kappa = ((V::splat(self.h0) + hub_z - V::splat(top)) / V::splat(self.r0))
            .simd_max(V::lit(-1.0))
            .simd_min(V::lit(1.0))
            .reduce_min();
        let m = (kappa.acos() / self.spacing).ceil() + T::one();
        if m < T::c(centre as f64) {
            m.to_usize().unwrap_or(centre)
        } else {
            centre
        }
    }

    /// Deflection delta_j and damped rate w_j = c_j d delta_j/dt of ray j on the road with the
    /// bump (MODEL.md 4.4). `hub` and `hub_vel` are the hub's (x, z) displacement from design
    /// and velocity; `px` the hub's x relative to the bump's start.
    #[inline(always)]
    pub fn ray_contact<V: Simd<Scalar = T>>(
        &self,
        road: &RoadT<T>,
        j: usize,
        hub: [V; 2],
        hub_vel: [V; 2],
        px: V,
    ) -> (V, V) {
        let sp = V::splat;
        let zero = V::lit(0.0);
        let (s, c) = (sp(self.sin[j]), sp(self.cos[j]));
        // Where the ray meets the flat road's level, and how far it is from there to the hub.
        let x_flat = px + (hub[1] * sp(self.tan[j]) + sp(self.h0_tan[j]));
        let rho_flat = (hub[1] + sp(self.h0)) * sp(self.inv_cos[j]);
        let flat_valid =
            x_flat.simd_le(sp(-road.foot_reach)) | x_flat.simd_ge(sp(road.base + road.foot_reach));
        let flat = self.flat_contact(j, hub[1], hub_vel[1]);
        let flat_first = flat_valid & V::Mask::splat(road.flat_first);
        if flat_first.all() {
            return flat;
        }
        // The bump is found as its lift: how much nearer than the flat level the ray meets
        // it, rho_flat - rho, so the deflection is the flat road's plus the lift and carries
        // no R0 - rho cancellation (which in f32 biased every bump hit by the rounding of R0
        // and h0, 1e-6 of the deflection).
        let mut lift = V::select(flat_valid, zero, V::lit(-NO_HIT));
        let mut normal = [zero, V::lit(1.0)];
        let mut on_flat = flat_valid;
        // Only the half of the bump the ray can meet first: its flank, its foot and the apex.
        let falling = road.falls_first(px, x_flat, s, c);
        let pick = |fall: T, rise: T| V::select(falling, sp(fall), sp(rise));
        let pick2 = |fall: [T; 2], rise: [T; 2]| [pick(fall[0], rise[0]), pick(fall[1], rise[1])];
        let (rise_foot, fall_foot) = (&road.arcs[0], &road.arcs[2]);
        let slope = pick(-road.slope, road.slope);
        let x0 = pick(road.base, T::zero());
        let span = pick2(road.fall_span, road.rise_span);
        let n_flank = pick2(road.n_fall, road.n_rise);
        let foot = ArcT {
            centre: pick2(fall_foot.centre, rise_foot.centre),
            span: pick2(fall_foot.span, rise_foot.span),
            convex: rise_foot.convex,
        };
        let flank = line_lift(slope, x0, span, s, c, x_flat, rho_flat);
        let nearer = flank.simd_gt(lift);
        lift = V::select(nearer, flank, lift);
        normal = [0, 1].map(|i| V::select(nearer, n_flank[i], normal[i]));
        on_flat = on_flat & !nearer;
        if road.rounded {
            for arc in [foot, road.arcs[1].splat()] {
                let l = arc_lift(&arc, sp(road.fillet2), s, c, x_flat, rho_flat);
                let nearer = l.simd_gt(lift);
                lift = V::select(nearer, l, lift);
                on_flat = on_flat & !nearer;
                // The road's upward normal at the hit, x_flat - lift u.
                let hx = x_flat - l * s - arc.centre[0];
                let hz = l * c - arc.centre[1];
                let sign = sp(if arc.convex {
                    road.inv_fillet
                } else {
                    -road.inv_fillet
                });
                normal = [
                    V::select(nearer, sign * hx, normal[0]),
                    V::select(nearer, sign * hz, normal[1]),
                ];
            }
        }
        let delta = (sp(self.flat[j]) - hub[1]) * sp(self.inv_cos[j]) + lift;
        let n_dot_u = normal[0] * s - normal[1] * c;
        let rate = (normal[0] * (hub_vel[0] + sp(road.speed)) + normal[1] * hub_vel[1]) / n_dot_u;
        let touches = delta.simd_gt(zero);
        let bump = (
            V::select(touches, delta, zero),
            V::select(touches, self.ramp(delta) * rate, zero),
        );
        let use_flat = flat_first | on_flat;
        (
            V::select(use_flat, flat.0, bump.0),
            V::select(use_flat, flat.1, bump.1),
        )
    }

    /// The contact ramp c = min(1, delta / delta_s).
    #[inline(always)]
    pub fn ramp<V: Simd<Scalar = T>>(&self, delta: V) -> V {
        (delta * V::splat(self.inv_ramp)).min_num(V::lit(1.0))
    }

    /// Deflection and damped rate of ray j on the flat road, without cancellation in f32:
    /// delta = (R0 cos - h0 - hub_z) / cos, rate -v_z / cos.
    #[inline(always)]
    pub fn flat_contact<V: Simd<Scalar = T>>(&self, j: usize, hub_z: V, hub_vz: V) -> (V, V) {
        let zero = V::lit(0.0);
        let inv_c = V::splat(self.inv_cos[j]);
        let delta = (V::splat(self.flat[j]) - hub_z) * inv_c;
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
    pub fn ray_force<V: Simd<Scalar = T>>(&self, prev: (V, V), cur: (V, V), next: (V, V)) -> V {
        let zero = V::lit(0.0);
        let (k_r, k_ir) = (V::splat(self.k_r), V::splat(self.k_ir));
        let two = V::lit(2.0);
        let spring = k_r * cur.0 + k_ir * (two * cur.0 - prev.0 - next.0);
        let damper = k_r * cur.1 + k_ir * (two * cur.1 - prev.1 - next.1);
        let f = (spring + self.ramp(cur.0) * V::splat(self.beta_t) * damper).max_num(zero);
        V::select(cur.0.simd_gt(zero), f, zero)
    }

    /// The rays that can meet the bump, as an index range widened by one ray each side: those
    /// whose flat-road level point x_flat = px + oz tan(theta_j) lies on the bump's footprint
    /// (oz the hub's height above the flat road). Every other ray meets the flat road first
    /// (`RoadT::flat_first`); where that does not hold, every ray. On lanes, the union of the
    /// bands of the lanes in `near`: the ray index rises with (x - px) / oz, so the lowest and
    /// highest of those over the lanes give it exactly.
    #[inline(always)]
    pub fn bump_band<V: Simd<Scalar = T>>(
        &self,
        road: &RoadT<T>,
        hub_z: V,
        px: V,
        near: V::Mask,
    ) -> (usize, usize) {
        let last = self.sin.len() - 1;
        let oz = hub_z + V::splat(self.h0);
        // (A hub at or below the road's level, or not a number, only in a diverging state.)
        let above = oz.simd_gt(V::lit(0.0));
        if !road.flat_first || (near & !above).any() {
            return (0, last);
        }
        let lowest = V::select(
            near,
            (V::splat(-road.foot_reach) - px) / oz,
            V::lit(f64::INFINITY),
        );
        let highest = V::select(
            near,
            (V::splat(road.base + road.foot_reach) - px) / oz,
            V::lit(f64::NEG_INFINITY),
        );
        // Ray j points at angle (j - centre) spacing; lo > hi where no ray reaches the bump.
        let centre = T::c(self.centre() as f64);
        let ray = |t: T| centre + t.atan() / self.spacing;
        let lo = (ray(lowest.reduce_min()).floor() - T::one()).max(T::zero());
        let hi = (ray(highest.reduce_max()).ceil() + T::one()).min(T::c(last as f64));
        (lo.to_usize().unwrap_or(0), hi.to_usize().unwrap_or(last))
    }

    /// What the bump changes in the hub's force (x, z) against the flat road's
    /// ([`TireT::flat_road_force`]): over the band of rays that can meet it, and their
    /// neighbours (whose forces share those rays' deflections), each ray's force with its true
    /// contact less its force on flat road. Outside, both are the same. On lanes, over the
    /// union of the bands of the lanes in `near` (where a lane's rays outside its own band
    /// meet the flat road first, so they add exact zeros).
    #[inline(always)]
    pub fn bump_correction<V: Simd<Scalar = T>>(
        &self,
        road: &RoadT<T>,
        hub: [V; 2],
        hub_vel: [V; 2],
        px: V,
        near: V::Mask,
    ) -> [V; 2] {
        let n = self.sin.len();
        let zero = V::lit(0.0);
        let none = (zero, zero);
        let (lo, hi) = self.bump_band(road, hub[1], px, near);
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
            fx -= d * V::splat(self.sin[j]);
            fz += d * V::splat(self.cos[j]);
            (road_prev, flat_prev) = (road_cur, flat_cur);
            (road_cur, flat_cur) = (road_next, flat_next);
        }
        [fx, fz]
    }

    /// Ray j's flat-road contact; none past the last ray.
    #[inline(always)]
    fn flat_or_none<V: Simd<Scalar = T>>(&self, j: usize, hub_z: V, hub_vz: V) -> (V, V) {
        if j < self.sin.len() {
            self.flat_contact(j, hub_z, hub_vz)
        } else {
            (V::lit(0.0), V::lit(0.0))
        }
    }

    /// Ray j's contact on the road with the bump inside `band`, its flat-road one outside.
    #[inline(always)]
    fn on_road<V: Simd<Scalar = T>>(
        &self,
        road: &RoadT<T>,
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

/// The sums of the flat-road closed form (`TireT::cum_p`, `cum_q`) for ray stiffness `k_r`
/// and design hub height `h0`: with A_j = R0 - h0 / cos_j and B_j = 1 / cos_j (a ray's
/// deflection is A_j - z B_j, its rate -v_z B_j),
/// P_j = cos_j ((k_r + 2 k_ir) A_j - k_ir (A_{j-1} + A_{j+1})), Q_j likewise with B.
pub fn flat_road_sums(tire: &Tire, k_r: f64, h0: f64) -> (Vec<f64>, Vec<f64>) {
    let th = ray_angles(tire);
    let centre = (th.len() - 1) / 2;
    let k_ir = tire.interradial_ratio * k_r;
    let a = |j: usize| tire.unloaded_radius - h0 / th[j].cos();
    let b = |j: usize| 1.0 / th[j].cos();
    let ring = |v: &dyn Fn(usize) -> f64, j: usize| {
        th[j].cos() * ((k_r + 2.0 * k_ir) * v(j) - k_ir * (v(j - 1) + v(j + 1)))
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

#[cfg(test)]
mod tests;
