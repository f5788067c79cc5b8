//! H1, the bump event (MODEL.md section 4): the 17-state right-hand side and fixed-step RK4,
//! generic over the float type. The kernel (`shaders/rhs.wgsl`, `kinematics.wgsl`) follows this module (the carrier's
//! rotation in `rotation.rs`) function by function.
//!
//! State layout: body X_a, Z_a, their rates; carrier B0 displacement q, rotation vector theta,
//! velocity v_B, world angular velocity omega; damper stroke s_d.

use super::outcome::DivergenceReason;
use super::params::{BumpEvent, MODULE, RODS};
use super::real::{M3, Real, V3};
use super::road::RoadT;
use super::simd::{Mask, Simd, branch};
use super::tire::TireT;
use super::{Design, Model};

mod rk4;
mod rotation;
pub use rk4::{FOLD_STEPS, Rk4, Sampler, StepPlan, integrate, rk4_step};
pub use rotation::{rotation_minus_identity, rotation_rate, sinc_and_half};

pub const N_STATE: usize = 17;
pub const X_A: usize = 0;
pub const Z_A: usize = 1;
pub const VX_A: usize = 2;
pub const VZ_A: usize = 3;
pub const Q: usize = 4;
pub const THETA: usize = 7;
pub const V_B: usize = 10;
pub const OMEGA: usize = 13;
pub const S_D: usize = 16;

pub type State<T> = [T; N_STATE];

/// One branch of the piecewise-linear damper in the run's float type.
#[derive(Clone, Copy, Debug)]
pub struct BranchT<T> {
    pub knee: T,
    pub low: T,
    pub high: T,
}

/// The candidate-independent constants of the bump event in the float type of a run: its
/// car's, built once per car (MODEL.md 2.1: a candidate with factors has a car of its own),
/// and its event's. On a pack of lanes (`ModelT<V>`) every constant derived from the car is
/// each lane's car's, loaded by [`ModelT::set_lane`] when a lane is given a candidate; the
/// event's (the step, the clock, the limits, the road's profile) are the pack's: a pack runs
/// one event.
#[derive(Clone, Debug)]
pub struct ModelT<V: Simd> {
    /// Carrier points P_j in the carrier frame, m.
    pub carrier: [V3<V>; 6],
    /// Design element vectors d0 = A_j - P_j and lengths l0, m.
    pub d0: [V3<V>; 6],
    pub l0: [V; 6],
    /// Rod preloads T_i0, N (the module's lives in `spring_preload`).
    pub preload: [V; RODS],
    /// Whether the rods' bushings are progressive (MODEL.md 4.2, 1.3); when not, the rods'
    /// forces are computed exactly as by the linear model. A study's cars are all or none
    /// (a factor of the progression needs it on in the file).
    pub progressive: bool,
    /// 1 / delta_p^2 of each rod, 1/m^2 (zeros when linear).
    pub inv_progression2: [V; RODS],
    pub coil_rate: V,
    pub spring_preload: V,
    pub bumper_gap: V,
    pub bumper_k1: V,
    pub bumper_k2: V,
    pub rebound_gap: V,
    pub rebound_rate: V,
    pub top_mount_rate: V,
    pub extension: BranchT<V>,
    pub compression: BranchT<V>,
    pub body_mass: V,
    pub carrier_mass: V,
    /// Carrier centre of mass c and inertia about B0, carrier frame.
    pub centre: V3<V>,
    pub inertia_b0: M3<V>,
    /// Inverse inertia about the centre of mass, carrier frame.
    pub inertia_cm_inv: M3<V>,
    /// Wheel spin angular momentum I_yy v / r_w, N m s.
    pub spin_momentum: V,
    pub gravity: V,
    pub tire: TireT<V>,
    pub road: RoadT<V>,
    pub dt: V::Scalar,
    /// The event in f64, for the clock and the road's position (`time`, `road_position`).
    pub event: BumpEvent,
    pub steps: u32,
    pub limit_extension: V::Scalar,
    pub limit_rotation: V::Scalar,
    pub limit_vertical: V::Scalar,
}

impl<V: Simd> BranchT<V> {
    fn splat(b: &BranchT<V::Scalar>) -> Self {
        Self {
            knee: V::splat(b.knee),
            low: V::splat(b.low),
            high: V::splat(b.high),
        }
    }

    fn set_lane(&mut self, i: usize, b: &BranchT<V::Scalar>) {
        self.knee.set_lane(i, b.knee);
        self.low.set_lane(i, b.low);
        self.high.set_lane(i, b.high);
    }
}

impl<V: Simd> ModelT<V> {
    /// The model `m` (its car and its event) in every lane.
    pub fn splat(m: &ModelT<V::Scalar>) -> Self {
        let s = V::splat;
        Self {
            carrier: m.carrier.map(V3::splat),
            d0: m.d0.map(V3::splat),
            l0: m.l0.map(s),
            preload: m.preload.map(s),
            progressive: m.progressive,
            inv_progression2: m.inv_progression2.map(s),
            coil_rate: s(m.coil_rate),
            spring_preload: s(m.spring_preload),
            bumper_gap: s(m.bumper_gap),
            bumper_k1: s(m.bumper_k1),
            bumper_k2: s(m.bumper_k2),
            rebound_gap: s(m.rebound_gap),
            rebound_rate: s(m.rebound_rate),
            top_mount_rate: s(m.top_mount_rate),
            extension: BranchT::splat(&m.extension),
            compression: BranchT::splat(&m.compression),
            body_mass: s(m.body_mass),
            carrier_mass: s(m.carrier_mass),
            centre: V3::splat(m.centre),
            inertia_b0: M3::splat(&m.inertia_b0),
            inertia_cm_inv: M3::splat(&m.inertia_cm_inv),
            spin_momentum: s(m.spin_momentum),
            gravity: s(m.gravity),
            tire: TireT::splat(&m.tire),
            road: RoadT::splat(&m.road),
            dt: m.dt,
            event: m.event.clone(),
            steps: m.steps,
            limit_extension: m.limit_extension,
            limit_rotation: m.limit_rotation,
            limit_vertical: m.limit_vertical,
        }
    }

    /// Puts the car of `m` into lane `i`; its event must be the pack's, whose constants stay.
    pub fn set_lane(&mut self, i: usize, m: &ModelT<V::Scalar>) {
        for j in 0..6 {
            self.carrier[j].set_lane(i, m.carrier[j]);
            self.d0[j].set_lane(i, m.d0[j]);
            self.l0[j].set_lane(i, m.l0[j]);
        }
        for r in 0..RODS {
            self.preload[r].set_lane(i, m.preload[r]);
            self.inv_progression2[r].set_lane(i, m.inv_progression2[r]);
        }
        // Linear lanes beside progressive ones would compute k e (1 + 0): the same bits.
        self.progressive |= m.progressive;
        for (v, x) in [
            (&mut self.coil_rate, m.coil_rate),
            (&mut self.spring_preload, m.spring_preload),
            (&mut self.bumper_gap, m.bumper_gap),
            (&mut self.bumper_k1, m.bumper_k1),
            (&mut self.bumper_k2, m.bumper_k2),
            (&mut self.rebound_gap, m.rebound_gap),
            (&mut self.rebound_rate, m.rebound_rate),
            (&mut self.top_mount_rate, m.top_mount_rate),
            (&mut self.body_mass, m.body_mass),
            (&mut self.carrier_mass, m.carrier_mass),
            (&mut self.spin_momentum, m.spin_momentum),
            (&mut self.gravity, m.gravity),
        ] {
            v.set_lane(i, x);
        }
        self.extension.set_lane(i, &m.extension);
        self.compression.set_lane(i, &m.compression);
        self.centre.set_lane(i, m.centre);
        self.inertia_b0.set_lane(i, &m.inertia_b0);
        self.inertia_cm_inv.set_lane(i, &m.inertia_cm_inv);
        self.tire.set_lane(i, &m.tire);
        self.road.set_lane(i, &m.road);
    }

    /// The bump's start in the model frame at (fractional) step `step`
    /// (`BumpEvent::road_position`), formed in f64 and rounded once. In f32, lead - v t would
    /// carry about 5e-8 m of rounding that a GPU's fused multiply-adds round differently
    /// again; the kernel reads these same values from a table the host writes for each chunk
    /// (`backend::gpu::layout::GpuStep`).
    #[inline(always)]
    pub fn road_position(&self, step: f64) -> V::Scalar {
        <V::Scalar as Real>::c(self.event.road_position(step))
    }
}

impl<T: Real> ModelT<T> {
    pub fn new(m: &Model) -> Self {
        let p = &m.params;
        let md = &p.module;
        let el = &m.elements;
        let branch = |b: &super::params::DamperBranch| BranchT {
            knee: T::c(b.knee),
            low: T::c(b.low),
            high: T::c(b.high),
        };
        let tire = TireT::new(&p.tire, m.tire.k_r, m.tire.h0);
        let road = RoadT::new(&p.event, p.tire.ray_half_angle, tire.reach);
        Self {
            carrier: el.map(|e| V3::from_f64(e.carrier)),
            d0: el.map(|e| {
                V3::from_f64([
                    e.body[0] - e.carrier[0],
                    e.body[1] - e.carrier[1],
                    e.body[2] - e.carrier[2],
                ])
            }),
            l0: el.map(|e| T::c(e.length)),
            preload: [0, 1, 2, 3, 4].map(|i| T::c(m.preload[i])),
            progressive: m.progressive(),
            inv_progression2: m.inv_progression2().map(T::c),
            coil_rate: T::c(md.coil_rate),
            spring_preload: T::c(m.spring_preload()),
            bumper_gap: T::c(md.bumper_gap),
            bumper_k1: T::c(md.bumper_k1),
            bumper_k2: T::c(md.bumper_k2),
            rebound_gap: T::c(md.rebound_gap),
            rebound_rate: T::c(md.rebound_rate),
            top_mount_rate: T::c(md.top_mount_rate),
            extension: branch(&md.damper_extension),
            compression: branch(&md.damper_compression),
            body_mass: T::c(m.mass.body),
            carrier_mass: T::c(m.mass.carrier),
            centre: V3::from_f64(m.mass.centre),
            inertia_b0: M3::from_f64(m.mass.inertia_b0),
            inertia_cm_inv: M3::from_f64(m.mass.inertia_cm_inv),
            spin_momentum: T::c(p.vehicle.wheel_inertia_yy * m.spin_rate),
            gravity: T::c(p.vehicle.gravity),
            tire,
            road,
            dt: T::c(p.event.step),
            event: p.event.clone(),
            steps: p.event.steps,
            limit_extension: T::c(p.limits.extension),
            limit_rotation: T::c(p.limits.rotation),
            limit_vertical: T::c(p.limits.vertical_travel),
        }
    }
}

impl<T: Real> ModelT<T> {
    /// The same model with gravity, every damper, the preloads and the road removed: a
    /// conservative system, for the energy check of MODEL.md section 6 (the gyroscopic
    /// moment stays: it does no work).
    /// The damper leaves the module with the top mount that carries its force (k_tm = 0: no
    /// force, no stroke), the road with the tire's rays (k_r = k_ir = 0: no force). Constants
    /// set to zero, so the hot loop carries no switches.
    pub fn conservative(mut self) -> Self {
        self.gravity = T::zero();
        self.top_mount_rate = T::zero();
        self.tire = self.tire.without_rays();
        self.preload = [T::zero(); RODS];
        self.spring_preload = T::zero();
        self
    }
}

/// Kinetic plus elastic energy of state `y`, J: body and carrier kinetic energy, rod springs,
/// and the module's spring path. Gravity and preloads are not included, so it is conserved
/// only by a `ModelT::conservative` model with an undamped candidate.
pub fn energy<T: Real>(m: &ModelT<T>, cand: &Candidate<T>, y: &State<T>) -> T {
    let half = T::c(0.5);
    let mut dy = [T::zero(); N_STATE];
    let mut aux = Aux::default();
    rhs(m, cand, m.road_position(0.0), y, &mut dy, &mut aux);
    let v_b = get3(y, V_B);
    let omega = get3(y, OMEGA);
    let rm = rotation_minus_identity(get3(y, THETA));
    let centre_w = m.centre + rm.mul_vec(m.centre);
    let omega_b = omega + rm.tmul_vec(omega);
    let i_omega_b = m.inertia_b0.mul_vec(omega_b);
    let i_omega = i_omega_b + rm.mul_vec(i_omega_b);
    let kinetic = half * m.body_mass * (y[VX_A] * y[VX_A] + y[VZ_A] * y[VZ_A])
        + half * m.carrier_mass * v_b.norm2()
        + m.carrier_mass * v_b.dot(omega.cross(centre_w))
        + half * omega.dot(i_omega);
    let mut elastic = T::zero();
    for i in 0..RODS {
        let e = aux.ext[i];
        elastic += half * cand.k[i] * e * e;
        if m.progressive {
            // The integral of G over 0..e beyond the linear part.
            let d0 = cand.delta0[i];
            let quartic =
                half * d0 * d0 * e * e + d0 * e * e * e / T::c(3.0) + e * e * e * e / T::c(12.0);
            elastic += cand.k[i] * quartic * m.inv_progression2[i];
        }
    }
    let x = -aux.ext[MODULE];
    elastic += half * m.coil_rate * x * x;
    let xb = x - m.bumper_gap;
    if xb > T::zero() {
        elastic += half * m.bumper_k1 * xb * xb + m.bumper_k2 * xb * xb * xb / T::c(3.0);
    }
    let xr = -x - m.rebound_gap;
    if xr > T::zero() {
        elastic += half * m.rebound_rate * xr * xr;
    }
    kinetic + elastic
}

/// Per-candidate constants: rod stiffnesses and damping, and the bushings' static
/// deflections (read only by a progressive model).
#[derive(Clone, Copy, Debug)]
pub struct Candidate<T> {
    pub k: [T; RODS],
    pub c: [T; RODS],
    /// Static deflection delta_i0 of each rod's bushings, m (`Model::static_deflection`: 0
    /// for linear bushings, which do not read it).
    pub delta0: [T; RODS],
}

impl<T: Real> Candidate<T> {
    pub fn new(model: &Model, d: &Design) -> Self {
        let c = model.rod_damping(d);
        Self {
            k: d.k().map(T::c),
            c: c.map(T::c),
            delta0: model.static_deflection(d).map(T::c),
        }
    }
}

impl<V: Simd> Candidate<V> {
    /// A pack of candidates, every lane `c`.
    pub fn splat(c: &Candidate<V::Scalar>) -> Self {
        Self {
            k: c.k.map(V::splat),
            c: c.c.map(V::splat),
            delta0: c.delta0.map(V::splat),
        }
    }

    /// Puts candidate `c` into lane `i`.
    pub fn set_lane(&mut self, i: usize, c: &Candidate<V::Scalar>) {
        for r in 0..RODS {
            self.k[r].set_lane(i, c.k[r]);
            self.c[r].set_lane(i, c.c[r]);
            self.delta0[r].set_lane(i, c.delta0[r]);
        }
    }
}

/// Quantities of one right-hand-side evaluation that the outputs are made of.
#[derive(Clone, Copy, Debug, Default)]
pub struct Aux<T> {
    /// Body accelerations, m/s^2.
    pub a_x: T,
    pub a_z: T,
    /// Hub force of the tire (x, z), N.
    pub tire: [T; 2],
    /// Element extensions e_j, m, and tensions T_j, N.
    pub ext: [T; 6],
    pub tension: [T; 6],
}

/// Receives every sample (the state at each step, t = 0 and t = T included).
pub trait Observer<T> {
    fn sample(&mut self, step: u32, t: T, y: &State<T>, aux: &Aux<T>);
}

#[inline(always)]
fn get3<T: Simd>(y: &State<T>, i: usize) -> V3<T> {
    V3::new(y[i], y[i + 1], y[i + 2])
}

#[inline(always)]
fn set3<T: Simd>(y: &mut State<T>, i: usize, v: V3<T>) {
    y[i] = v.x;
    y[i + 1] = v.y;
    y[i + 2] = v.z;
}

/// Inverse of the damper characteristic: stroke rate for a damper force (extension positive).
#[inline(always)]
pub fn damper_rate<V: Simd>(m: &ModelT<V>, force: V) -> V {
    let (ext, comp) = (&m.extension, &m.compression);
    let (knee_ext, knee_comp) = (ext.low * ext.knee, comp.low * comp.knee);
    branch!(
        V,
        force.simd_ge(V::lit(0.0)),
        branch!(
            V,
            force.simd_le(knee_ext),
            force / ext.low,
            ext.knee + (force - knee_ext) / ext.high
        ),
        branch!(
            V,
            force.simd_ge(-knee_comp),
            force / comp.low,
            -comp.knee + (force + knee_comp) / comp.high
        )
    )
}

/// Spring path force of the module for a compression x, N (compression positive).
#[inline(always)]
pub fn spring_force<V: Simd>(m: &ModelT<V>, x: V) -> V {
    let zero = V::lit(0.0);
    let f = m.spring_preload + m.coil_rate * x;
    let xb = x - m.bumper_gap;
    let f = V::select(
        xb.simd_gt(zero),
        f + (m.bumper_k1 * xb + m.bumper_k2 * xb * xb),
        f,
    );
    let xr = -x - m.rebound_gap;
    V::select(xr.simd_gt(zero), f - m.rebound_rate * xr, f)
}

/// Extension of a line element without cancellation: e = (2 d0.D + D.D) / (l + l0).
#[inline(always)]
pub fn extension<V: Simd>(d0: V3<V>, disp: V3<V>, l: V, l0: V) -> V {
    (V::lit(2.0) * d0.dot(disp) + disp.dot(disp)) / (l + l0)
}

/// The tire's hub force (x, z) with the bump's start at `road_x` (model frame), for the hub's
/// displacement and velocity.
#[inline(always)]
pub fn tire_force<V: Simd>(m: &ModelT<V>, road_x: V, hub: [V; 2], hub_vel: [V; 2]) -> [V; 2] {
    let tp = &m.tire;
    let road = &m.road;
    let px = hub[0] - road_x;
    // Past a step's exit every ray meets only the level after it: the flat road's force,
    // the hub lowered by that level (a road ending at the flat's level never gets here, and
    // hub - 0 is the hub bit for bit).
    let past = px.simd_gt(road.exit[0]);
    let near = px.simd_gt(road.near[0]) & px.simd_lt(road.near[1]) & !past;
    let hub_z = V::select(past, hub[1] - road.exit[1], hub[1]);
    let flat = tp.flat_road_force(hub_z, hub_vel[1]);
    let zero = V::lit(0.0);
    // Near the bump in a few per cent of the steps. On packs its code is marked cold, which
    // keeps it out of the hot path and leaves the register allocator the flat road's: 3 %
    // fewer instructions per pack event. On a scalar the same hint made the reference
    // execute 3 % more instructions, so there it is left out.
    let far = !near.any();
    if V::LANES > 1 {
        if far {
            return [zero, flat];
        }
        std::hint::cold_path();
    } else if far {
        return [zero, flat];
    }
    let [fx, fz] = tp.road_correction(road, hub, hub_vel, px, near);
    [V::select(near, fx, zero), V::select(near, flat + fz, flat)]
}

/// What one line element gives the carrier: its force and moment about B0, and its extension
/// and tension (and, for the module, the damper stroke rate).
#[derive(Clone, Copy, Debug)]
pub struct ElementForce<T> {
    pub force: V3<T>,
    pub moment: V3<T>,
    pub extension: T,
    pub tension: T,
    pub s_d_rate: T,
}

/// A progressive rod's force beyond its preload for an extension e past rest (MODEL.md 4.2,
/// 1.3), without cancellation: G(e) = k e (1 + (delta0^2 + delta0 e + e^2/3) / delta_p^2)
/// (`bushing::Bushing::increment`; the kernel's `rod_increment`).
#[inline(always)]
pub fn rod_increment<V: Simd>(k: V, delta0: V, inv_progression2: V, e: V) -> V {
    let grow = (delta0 * delta0 + delta0 * e + e * e / V::lit(3.0)) * inv_progression2;
    k * e * (V::lit(1.0) + grow)
}

/// Line element j (rods 0..5, the module 5) at the current state. The kernel calls its
/// `element` with constant j, so after inlining nothing is indexed dynamically.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub fn element<V: Simd>(
    m: &ModelT<V>,
    cand: &Candidate<V>,
    j: usize,
    rm: &M3<V>,
    body: V3<V>,
    q: V3<V>,
    v_body: V3<V>,
    v_b: V3<V>,
    omega: V3<V>,
    s_d: V,
) -> ElementForce<V> {
    let p = m.carrier[j];
    let d0 = m.d0[j];
    let rp = rm.mul_vec(p);
    let arm = p + rp;
    let disp = body - q - rp;
    let d = d0 + disp;
    let l = d.norm();
    let e = extension(d0, disp, l, m.l0[j]);
    let n = d / l;
    let e_rate = n.dot(v_body - v_b - omega.cross(arm));
    let (tension, s_d_rate) = if j < RODS {
        let spring = if m.progressive {
            rod_increment(cand.k[j], cand.delta0[j], m.inv_progression2[j], e)
        } else {
            cand.k[j] * e
        };
        (m.preload[j] + spring + cand.c[j] * e_rate, V::lit(0.0))
    } else {
        let top_mount = m.top_mount_rate * (e - s_d);
        (top_mount - spring_force(m, -e), damper_rate(m, top_mount))
    };
    let f = n * tension;
    ElementForce {
        force: f,
        moment: arm.cross(f),
        extension: e,
        tension,
        s_d_rate,
    }
}

/// The right-hand side dy/dt with the bump's start at `road_x`; fills `aux` with the
/// element, tire and body values.
#[inline(always)]
pub fn rhs<V: Simd>(
    m: &ModelT<V>,
    cand: &Candidate<V>,
    road_x: V,
    y: &State<V>,
    dy: &mut State<V>,
    aux: &mut Aux<V>,
) {
    let zero = V::lit(0.0);
    let q = get3(y, Q);
    let th = get3(y, THETA);
    let v_b = get3(y, V_B);
    let omega = get3(y, OMEGA);
    let body = V3::new(y[X_A], zero, y[Z_A]);
    let v_body = V3::new(y[VX_A], zero, y[VZ_A]);
    let s_d = y[S_D];

    let rm = rotation_minus_identity(th);

    // Line elements: tension T_j pulls the carrier point towards the body point.
    let mut force = V3::zero();
    let mut moment = V3::zero();
    let mut s_d_rate = zero;
    // Each element is summed as it comes, in element order: its results then need no stack
    // slots while the next is computed. Against all six first and then their sums, that was
    // 1.5 % fewer instructions per AVX2 f64 pack event (98.9 M to 97.4 M) and 0.25 % fewer
    // for the reference (97.9 M to 97.7 M), no slower; the outputs are the same bit for bit.
    macro_rules! add_element {
        ($j:literal) => {{
            let el = element(m, cand, $j, &rm, body, q, v_body, v_b, omega, s_d);
            force += el.force;
            moment += el.moment;
            aux.ext[$j] = el.extension;
            aux.tension[$j] = el.tension;
            if $j == MODULE {
                s_d_rate = el.s_d_rate;
            }
        }};
    }
    add_element!(0);
    add_element!(1);
    add_element!(2);
    add_element!(3);
    add_element!(4);
    add_element!(5);
    // The body takes -sum f; its y-forces are reactions of the rest of the car.
    aux.a_x = -force.x / m.body_mass;
    aux.a_z = -force.z / m.body_mass - m.gravity;

    let tire = tire_force(m, road_x, [q.x, q.z], [v_b.x, v_b.z]);
    aux.tire = tire;

    // Carrier: gravity at the centre of mass, tire at B0, gyroscopic moment of the wheel spin.
    let centre = m.centre;
    let centre_w = centre + rm.mul_vec(centre);
    let weight = V3::new(zero, zero, -m.carrier_mass * m.gravity);
    force += V3::new(tire[0], zero, tire[1]) + weight;
    moment += centre_w.cross(weight);
    let spin_axis = V3::new(rm.r[0].y, V::lit(1.0) + rm.r[1].y, rm.r[2].y);
    moment += -omega.cross(spin_axis * m.spin_momentum);

    // Newton-Euler about the moving B0, reduced to the 3x3 inertia about the centre of mass:
    // alpha = I_cm^-1 (M' - c x F'), a_B = F'/m + c x alpha.
    let f_eff = force - omega.cross(omega.cross(centre_w)) * m.carrier_mass;
    let omega_b = omega + rm.tmul_vec(omega); // R^T omega
    let i_omega_b = m.inertia_b0.mul_vec(omega_b);
    let i_omega = i_omega_b + rm.mul_vec(i_omega_b); // R I0 R^T omega
    let m_eff = moment - omega.cross(i_omega);
    let rhs_b = m_eff - centre_w.cross(f_eff);
    let rhs_body = rhs_b + rm.tmul_vec(rhs_b);
    let alpha_body = m.inertia_cm_inv.mul_vec(rhs_body);
    let alpha = alpha_body + rm.mul_vec(alpha_body);
    let a_b = f_eff / m.carrier_mass + centre_w.cross(alpha);

    dy[X_A] = y[VX_A];
    dy[Z_A] = y[VZ_A];
    dy[VX_A] = aux.a_x;
    dy[VZ_A] = aux.a_z;
    set3(dy, Q, v_b);
    set3(dy, THETA, rotation_rate(th, omega));
    set3(dy, V_B, a_b);
    set3(dy, OMEGA, alpha);
    dy[S_D] = s_d_rate;
}

/// How many tests [`divergence_tests`] makes.
pub const DIVERGENCE_TESTS: usize = N_STATE + 1 + 6 + 3;

/// Every test of whether a sampled state counts as diverged, in the order they are reported,
/// each true where it fails: a non-finite state (state by state), a non-finite acceleration,
/// an element past the extension limit (element by element), the rotation, the body's and the
/// carrier's vertical travel past their limits. |x| < limit fails for NaN.
#[inline(always)]
pub fn divergence_tests<V: Simd>(
    m: &ModelT<V>,
    y: &State<V>,
    aux: &Aux<V>,
) -> [V::Mask; DIVERGENCE_TESTS] {
    let outside = |x: V, limit: V::Scalar| !x.simd_abs().simd_lt(V::splat(limit));
    let mut t = [V::Mask::splat(false); DIVERGENCE_TESTS];
    for i in 0..N_STATE {
        t[i] = !y[i].simd_is_finite();
    }
    t[N_STATE] = !aux.a_x.simd_is_finite();
    for j in 0..6 {
        t[N_STATE + 1 + j] = outside(aux.ext[j], m.limit_extension);
    }
    t[N_STATE + 7] = outside(get3(y, THETA).norm(), m.limit_rotation);
    t[N_STATE + 8] = outside(y[Z_A], m.limit_vertical);
    t[N_STATE + 9] = outside(y[Q + 2], m.limit_vertical);
    t
}

/// The reason code (`DivergenceReason::code`) of test `i` of [`divergence_tests`].
pub fn divergence_code(i: usize) -> u32 {
    let reason = match i {
        i if i < N_STATE => DivergenceReason::NonFinite { state: i },
        N_STATE => DivergenceReason::Acceleration,
        i if i < N_STATE + 7 => DivergenceReason::Extension {
            element: i - N_STATE - 1,
        },
        i if i == N_STATE + 7 => DivergenceReason::Rotation,
        i if i == N_STATE + 8 => DivergenceReason::BodyTravel,
        _ => DivergenceReason::CarrierTravel,
    };
    reason.code()
}

/// The code of the first failing test in lane `lane` of a pack's [`divergence_tests`]; 0 where
/// none fails.
pub fn first_failure<M: Mask>(tests: &[M; DIVERGENCE_TESTS], lane: usize) -> u32 {
    tests
        .iter()
        .position(|t| t.lane(lane))
        .map_or(0, divergence_code)
}

/// Why a sampled state counts as diverged, as a code (0: it does not): the first failing
/// test of [`divergence_tests`] (the kernel's `divergence`).
#[inline(always)]
pub fn divergence<T: Real>(m: &ModelT<T>, y: &State<T>, aux: &Aux<T>) -> u32 {
    first_failure(&divergence_tests(m, y, aux), 0)
}

/// The time of (fractional) step `step`: step * dt, never accumulated, computed in f64 and
/// rounded once to T (f32(n) * f32(dt) would be biased: f32(1e-4) is 2.5e-8 low).
#[inline(always)]
pub fn time<T: Real>(dt: f64, step: f64) -> T {
    T::c(step * dt)
}

impl<T> Observer<T> for () {
    #[inline(always)]
    fn sample(&mut self, _: u32, _: T, _: &State<T>, _: &Aux<T>) {}
}

#[cfg(test)]
mod tests;
