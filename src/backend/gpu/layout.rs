//! Every struct that crosses to the GPU, `#[repr(C)]` and bytemuck `Pod`, with explicit
//! padding, and the one place where host types are converted into them. The WGSL side is in
//! `shaders/bump.wgsl`; a test reads that file with naga and compares every offset.

use bytemuck::{Pod, Zeroable};

use crate::model::dynamics::{ModelT, N_STATE};
use crate::model::event::Stats;
use crate::model::kc;
use crate::model::outcome::{Divergence, Welford};
use crate::model::params::{MAX_RAYS, RODS};
use crate::model::road::{ROAD_ARCS, ROAD_SEGMENTS, RoadT};
use crate::model::{Design, Model, Outcome};

/// Rays the uniform holds: the scenario's limit, rounded up to an even count.
pub const RAY_SLOTS: usize = MAX_RAYS + 1;
/// Invocations per workgroup of both entry points (`@workgroup_size` in the WGSL).
pub const WORKGROUP_SIZE: u32 = 64;

/// One line element: carrier point and design length, design vector and preload.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuElement {
    /// xyz: P_j (m); w: l0 (m).
    pub carrier: [f32; 4],
    /// xyz: d0 = A_j - P_j (m); w: preload T_j0 (N; 0 for the module).
    pub d0: [f32; 4],
}

/// Everything that is the same for all candidates of a batch, the car (uniform buffer,
/// binding 0); what differs between its events is in [`GpuEvent`]. Every field is read by
/// the kernel.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuParams {
    pub elements: [GpuElement; 6],
    /// Rows of the carrier inertia about B0 and of the inverse inertia about the centre of
    /// mass, carrier frame (xyz used).
    pub inertia_b0: [[f32; 4]; 3],
    pub inertia_cm_inv: [[f32; 4]; 3],
    /// xyz: carrier centre of mass c; w: 0.
    pub centre: [f32; 4],
    /// 1 / delta_p^2 of rods 1..4, then rod 5 in the second's x, 1/m^2 (zeros when linear).
    pub inv_progression2: [[f32; 4]; 2],
    /// K&C rig in the dual basis (`model::kc::DualBasis`), six numbers as two vec4 each:
    /// the three load cases, the tire support b, and the rows of T giving q_x, eps_x, eps_z.
    pub kc_loads: [[f32; 4]; 6],
    pub kc_support: [[f32; 4]; 2],
    pub kc_rows: [[f32; 4]; 6],
    pub coil_rate: f32,
    pub spring_preload: f32,
    pub bumper_gap: f32,
    pub bumper_k1: f32,
    pub bumper_k2: f32,
    pub rebound_gap: f32,
    pub rebound_rate: f32,
    pub top_mount_rate: f32,
    pub ext_knee: f32,
    pub ext_low: f32,
    pub ext_high: f32,
    pub comp_knee: f32,
    pub comp_low: f32,
    pub comp_high: f32,
    pub body_mass: f32,
    pub carrier_mass: f32,
    pub gravity: f32,
    pub r0: f32,
    pub h0: f32,
    pub k_r: f32,
    pub k_ir: f32,
    pub beta_t: f32,
    pub inv_ramp: f32,
    pub spacing: f32,
    pub limit_extension: f32,
    pub limit_rotation: f32,
    pub limit_vertical: f32,
    /// Tangent vertical tire stiffness k_tz for the K&C rig, N/m.
    pub vertical_rate: f32,
    pub ray_count: u32,
    /// 1 where the rods' bushings are progressive (MODEL.md 1.3), 0 for the linear model.
    pub progressive: u32,
    pub _pad1: u32,
    pub _pad2: u32,
    /// Per ray: sin, cos, R0 cos - h0, 1 / cos.
    pub rays: [[f32; 4]; RAY_SLOTS],
    /// Per ray: tan, h0 tan (where it meets the flat road's level); for ray c + u, the
    /// flat-road sums `TireT::cum_p[u]`, `cum_q[u]` (0 elsewhere).
    pub rays_flat: [[f32; 4]; RAY_SLOTS],
}

/// What differs between the events of one batch (storage, binding 6, one per event): the
/// road table, the time step, the steps, and the wheel's spin momentum I_yy v / r_w.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuEvent {
    pub road: GpuRoad,
    pub dt: f32,
    pub spin_momentum: f32,
    pub steps: u32,
    pub _pad: u32,
}

impl GpuEvent {
    /// `model`'s event, from the same constants as `ModelT<f32>`; `None` where its road does
    /// not fit the table.
    pub fn new(model: &Model) -> Option<Self> {
        let m = ModelT::<f32>::new(model);
        Some(Self {
            road: GpuRoad::new(&m.road)?,
            dt: m.dt,
            spin_momentum: m.spin_momentum,
            steps: m.steps,
            _pad: 0,
        })
    }
}

/// One straight segment of the road table (`model::road::SegmentT`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuSegment {
    /// slope, anchor x, anchor z (m), 0.
    pub line: [f32; 4],
    /// x-span lo, hi (m), upward normal x, z.
    pub span_normal: [f32; 4],
}

/// One fillet arc of the road table (`model::road::ArcT`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuArc {
    /// Centre x, z, x-span lo, hi, m.
    pub arc: [f32; 4],
    /// 1 for a convex arc (a crest), 0 for a concave one (a foot).
    pub convex: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// The road as a table (`model::road::RoadT`): its first `segment_count` segments and
/// `arc_count` arcs, relative to the profile's start and the flat road's level. The kernel
/// loops over them; nothing in it knows the road's shape.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuRoad {
    pub segments: [GpuSegment; ROAD_SEGMENTS],
    pub arcs: [GpuArc; ROAD_ARCS],
    /// Where the road leaves the flat (x lo, hi), m.
    pub footprint: [f32; 2],
    /// The hub's x between which rays can reach the road (lo, hi), m.
    pub near: [f32; 2],
    pub speed: f32,
    pub fillet2: f32,
    pub inv_fillet: f32,
    /// 1 where a flat-road hit off the footprint is always the first (`RoadT::flat_first`).
    pub flat_first: u32,
    pub segment_count: u32,
    pub arc_count: u32,
    /// A step's exit (`RoadT::exit`): the hub's x past which the road is its level after the
    /// last vertex, and that level, m.
    pub exit_x: f32,
    pub exit_level: f32,
}

impl GpuRoad {
    /// The table of `road`; `None` where it holds more segments or arcs than the table.
    pub fn new(road: &RoadT<f32>) -> Option<Self> {
        if road.segments.len() > ROAD_SEGMENTS || road.arcs.len() > ROAD_ARCS {
            return None;
        }
        let mut segments = [GpuSegment::default(); ROAD_SEGMENTS];
        for (g, s) in segments.iter_mut().zip(&road.segments) {
            *g = GpuSegment {
                line: [s.slope, s.anchor[0], s.anchor[1], 0.0],
                span_normal: [s.span[0], s.span[1], s.normal[0], s.normal[1]],
            };
        }
        let mut arcs = [GpuArc::default(); ROAD_ARCS];
        for (g, a) in arcs.iter_mut().zip(&road.arcs) {
            *g = GpuArc {
                arc: [a.centre[0], a.centre[1], a.span[0], a.span[1]],
                convex: a.convex as u32,
                ..GpuArc::default()
            };
        }
        Some(Self {
            segments,
            arcs,
            footprint: road.footprint,
            near: road.near,
            speed: road.speed,
            fillet2: road.fillet2,
            inv_fillet: road.inv_fillet,
            flat_first: road.flat_first as u32,
            segment_count: road.segments.len() as u32,
            arc_count: road.arcs.len() as u32,
            exit_x: road.exit[0],
            exit_level: road.exit[1],
        })
    }
}

/// Per-submission range (uniform buffer, binding 1): samples first_step..end_step of
/// candidates 0..count of the current sub-batch, whose step table holds `stride` entries
/// per event (end_step - first_step), event by event.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuChunk {
    pub first_step: u32,
    pub end_step: u32,
    pub count: u32,
    pub stride: u32,
}

/// One step of a chunk (storage, binding 5, written per submission): the bump's start at
/// the step's three RK4 stage times, each `ModelT::road_position` (f64 rounded once), so the
/// kernel does no time or position arithmetic that f32 or a compiler could round otherwise.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuStep {
    pub road: f32,
    pub road_half: f32,
    pub road_next: f32,
    pub _pad: f32,
}

impl GpuStep {
    /// The steps first..end of `model`'s event.
    pub fn chunk(model: &Model, first: u32, end: u32) -> Vec<Self> {
        let ev = &model.params.event;
        let at = |n: f64| ev.road_position(n) as f32;
        (first..end)
            .map(|n| {
                let n = n as f64;
                Self {
                    road: at(n),
                    road_half: at(n + 0.5),
                    road_next: at(n + 1.0),
                    _pad: 0.0,
                }
            })
            .collect()
    }
}

/// Per-candidate constants (storage, binding 2): one (design, event) pair.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuDesign {
    /// Rod stiffness, N/m.
    pub k: [f32; RODS],
    /// Rod damping, N s/m.
    pub c: [f32; RODS],
    /// Static deflection of each rod's bushings, m (0 for linear bushings, which do not read it).
    pub delta0: [f32; RODS],
    /// The pair's event: its index in the batch's [`GpuEvent`] table.
    pub event: u32,
}

/// Blocked Welford accumulator (mirrors `model::outcome::Welford`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuWelford {
    pub n: f32,
    pub mean: f32,
    pub m2: f32,
    pub block_n: f32,
    pub block_mean: f32,
    pub block_m2: f32,
}

/// Per-candidate integration state and output accumulators (storage, binding 3), carried
/// from one submission to the next.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuState {
    /// The state as base + increments since the last fold (`dynamics::FOLD_STEPS`).
    pub y: [f32; N_STATE],
    pub y_acc: [f32; N_STATE],
    pub a_x: GpuWelford,
    pub a_z: GpuWelford,
    pub fz: GpuWelford,
    pub peak_a_x: f32,
    pub fz_min: f32,
    pub fz_max: f32,
    pub ext_min: f32,
    pub ext_max: f32,
    pub peak_tension: [f32; RODS],
    pub peak_deflection: [f32; RODS],
    pub bumper: u32,
    pub rebound: u32,
    /// 0 running or finished ok, else the divergence code (`DivergenceReason::code`).
    pub status: u32,
    pub diverged_step: u32,
}

/// K&C responses of one candidate (storage, binding 4), rad and m/N.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuKc {
    pub eps_z_brake: f32,
    pub eps_z_drive: f32,
    pub eps_z_corner: f32,
    pub eps_x_corner: f32,
    /// q_x in the driving case, m.
    pub q_x_drive: f32,
    pub _pad: [u32; 3],
}

const _: () = {
    assert!(std::mem::size_of::<GpuElement>() == 32);
    assert!(std::mem::offset_of!(GpuParams, rays) % 16 == 0);
    assert!(
        std::mem::size_of::<GpuParams>() == std::mem::offset_of!(GpuParams, rays) + 32 * RAY_SLOTS
    );
    assert!(std::mem::size_of::<GpuSegment>() == 32);
    assert!(std::mem::size_of::<GpuArc>() == 32);
    assert!(std::mem::offset_of!(GpuRoad, footprint) == 32 * (ROAD_SEGMENTS + ROAD_ARCS));
    assert!(std::mem::size_of::<GpuRoad>() == 32 * (ROAD_SEGMENTS + ROAD_ARCS) + 48);
    assert!(std::mem::size_of::<GpuEvent>() == std::mem::size_of::<GpuRoad>() + 16);
    assert!(std::mem::size_of::<GpuChunk>() == 16);
    assert!(std::mem::size_of::<GpuDesign>() == 64);
    assert!(std::mem::size_of::<GpuStep>() == 16);
    assert!(std::mem::size_of::<GpuWelford>() == 24);
    assert!(std::mem::size_of::<GpuState>() == 284);
    assert!(std::mem::size_of::<GpuKc>() == 32);
};

fn v4(v: [f64; 3], w: f64) -> [f32; 4] {
    [v[0] as f32, v[1] as f32, v[2] as f32, w as f32]
}

fn rows(m: [[f64; 3]; 3]) -> [[f32; 4]; 3] {
    m.map(|r| v4(r, 0.0))
}

/// Six numbers as two vec4 (the last two lanes zero).
fn six(v: &[f64; 6]) -> [[f32; 4]; 2] {
    [
        [v[0] as f32, v[1] as f32, v[2] as f32, v[3] as f32],
        [v[4] as f32, v[5] as f32, 0.0, 0.0],
    ]
}

fn six_x3(v: &[[f64; 6]; 3]) -> [[f32; 4]; 6] {
    let [a, b, c] = [six(&v[0]), six(&v[1]), six(&v[2])];
    [a[0], a[1], b[0], b[1], c[0], c[1]]
}

impl GpuParams {
    /// Converts a model's car; the same constants as `ModelT<f32>`, so the kernel and the
    /// CPU's f32 path start from identical numbers. Its event is [`GpuEvent::new`]'s.
    pub fn new(model: &Model, basis: &kc::DualBasis) -> Self {
        let m = ModelT::<f32>::new(model);
        let mut elements = [GpuElement::default(); 6];
        for (j, g) in elements.iter_mut().enumerate() {
            *g = GpuElement {
                carrier: [m.carrier[j].x, m.carrier[j].y, m.carrier[j].z, m.l0[j]],
                d0: [
                    m.d0[j].x,
                    m.d0[j].y,
                    m.d0[j].z,
                    if j < RODS { m.preload[j] } else { 0.0 },
                ],
            };
        }
        let t = &m.tire;
        let mut rays = [[0f32; 4]; RAY_SLOTS];
        let mut rays_flat = [[0f32; 4]; RAY_SLOTS];
        let centre = t.centre();
        for j in 0..t.sin.len() {
            rays[j] = [t.sin[j], t.cos[j], t.flat[j], t.inv_cos[j]];
            let sums = j
                .checked_sub(centre)
                .filter(|&u| u < t.cum_p.len())
                .map_or([0.0; 2], |u| [t.cum_p[u], t.cum_q[u]]);
            rays_flat[j] = [t.tan[j], t.h0_tan[j], sums[0], sums[1]];
        }
        Self {
            elements,
            inertia_b0: rows(model.mass.inertia_b0),
            inertia_cm_inv: rows(model.mass.inertia_cm_inv),
            centre: v4(model.mass.centre, 0.0),
            inv_progression2: [
                [0, 1, 2, 3].map(|i| m.inv_progression2[i]),
                [m.inv_progression2[4], 0.0, 0.0, 0.0],
            ],
            kc_loads: six_x3(&basis.loads),
            kc_support: six(&basis.support),
            kc_rows: six_x3(&basis.rows),
            coil_rate: m.coil_rate,
            spring_preload: m.spring_preload,
            bumper_gap: m.bumper_gap,
            bumper_k1: m.bumper_k1,
            bumper_k2: m.bumper_k2,
            rebound_gap: m.rebound_gap,
            rebound_rate: m.rebound_rate,
            top_mount_rate: m.top_mount_rate,
            ext_knee: m.extension.knee,
            ext_low: m.extension.low,
            ext_high: m.extension.high,
            comp_knee: m.compression.knee,
            comp_low: m.compression.low,
            comp_high: m.compression.high,
            body_mass: m.body_mass,
            carrier_mass: m.carrier_mass,
            gravity: m.gravity,
            r0: t.r0,
            h0: t.h0,
            k_r: t.k_r,
            k_ir: t.k_ir,
            beta_t: t.beta_t,
            inv_ramp: t.inv_ramp,
            spacing: t.spacing,
            limit_extension: m.limit_extension,
            limit_rotation: m.limit_rotation,
            limit_vertical: m.limit_vertical,
            vertical_rate: model.tire.vertical_rate as f32,
            ray_count: t.sin.len() as u32,
            progressive: u32::from(m.progressive),
            _pad1: 0,
            _pad2: 0,
            rays,
            rays_flat,
        }
    }
}

impl GpuDesign {
    /// Design `d` of `model` on the batch's event `event`.
    pub fn new(model: &Model, d: &Design, event: u32) -> Self {
        let c = model.rod_damping(d);
        Self {
            k: d.k().map(|k| k as f32),
            c: c.map(|c| c as f32),
            delta0: model.static_deflection(d).map(|x| x as f32),
            event,
        }
    }
}

impl GpuWelford {
    fn host(&self) -> Welford<f32> {
        Welford {
            n: self.n,
            mean: self.mean,
            m2: self.m2,
            block_n: self.block_n,
            block_mean: self.block_mean,
            block_m2: self.block_m2,
        }
    }
}

impl GpuState {
    /// The state every candidate starts from: the design position, empty statistics.
    pub fn initial() -> Self {
        Self {
            fz_min: f32::INFINITY,
            fz_max: f32::NEG_INFINITY,
            ext_min: f32::INFINITY,
            ext_max: f32::NEG_INFINITY,
            ..Self::default()
        }
    }

    /// Samples this candidate has taken.
    pub fn samples(&self) -> u64 {
        self.a_x.host().count() as u64
    }

    /// The outcome, finished exactly as the CPU finishes its statistics.
    pub fn outcome(&self, model: &Model) -> Outcome {
        if self.status != 0 {
            return Outcome::Diverged(Divergence::from_code(self.diverged_step, self.status));
        }
        let m = &model.params.module;
        let mut s = Stats::<f32>::new(m.bumper_gap as f32, m.rebound_gap as f32);
        s.a_x = self.a_x.host();
        s.a_z = self.a_z.host();
        s.fz = self.fz.host();
        s.peak_a_x = self.peak_a_x;
        s.fz_min = self.fz_min;
        s.fz_max = self.fz_max;
        s.ext_min = self.ext_min;
        s.ext_max = self.ext_max;
        s.bumper = self.bumper != 0;
        s.rebound = self.rebound != 0;
        s.peak_tension = self.peak_tension;
        s.peak_deflection = self.peak_deflection;
        Outcome::Ok(s.finish())
    }
}

impl GpuKc {
    /// The K&C criteria from the kernel's responses.
    pub fn result(&self, model: &Model) -> kc::KcResult {
        kc::from_dual(
            model,
            &[
                self.eps_z_brake,
                self.eps_z_drive,
                self.eps_z_corner,
                self.eps_x_corner,
                self.q_x_drive,
            ],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::mem::{offset_of, size_of};

    /// (member name, byte offset) of a WGSL struct, and its span, read by naga.
    fn wgsl_struct(module: &naga::Module, name: &str) -> (Vec<(String, u32)>, u32) {
        for (_, ty) in module.types.iter() {
            if ty.name.as_deref() == Some(name)
                && let naga::TypeInner::Struct { members, span } = &ty.inner
            {
                let m = members
                    .iter()
                    .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
                    .collect();
                return (m, *span);
            }
        }
        panic!("struct {name} not in the shader");
    }

    macro_rules! check_layout {
        ($module:expr, $wgsl:literal, $rust:ty, [$($field:ident),+ $(,)?]) => {{
            let (members, span) = wgsl_struct($module, $wgsl);
            let rust: Vec<(String, u32)> = vec![
                $((stringify!($field).to_string(), offset_of!($rust, $field) as u32)),+
            ];
            assert_eq!(members, rust, "member offsets of {}", $wgsl);
            assert_eq!(span as usize, size_of::<$rust>(), "size of {}", $wgsl);
        }};
    }

    #[test]
    fn wgsl_structs_match_the_host_layout() {
        let module = naga::front::wgsl::parse_str(crate::backend::gpu::context::SHADER)
            .unwrap_or_else(|e| {
                panic!("{}", e.emit_to_string(crate::backend::gpu::context::SHADER))
            });
        check_layout!(&module, "Element", GpuElement, [carrier, d0]);
        check_layout!(
            &module,
            "Params",
            GpuParams,
            [
                elements,
                inertia_b0,
                inertia_cm_inv,
                centre,
                inv_progression2,
                kc_loads,
                kc_support,
                kc_rows,
                coil_rate,
                spring_preload,
                bumper_gap,
                bumper_k1,
                bumper_k2,
                rebound_gap,
                rebound_rate,
                top_mount_rate,
                ext_knee,
                ext_low,
                ext_high,
                comp_knee,
                comp_low,
                comp_high,
                body_mass,
                carrier_mass,
                gravity,
                r0,
                h0,
                k_r,
                k_ir,
                beta_t,
                inv_ramp,
                spacing,
                limit_extension,
                limit_rotation,
                limit_vertical,
                vertical_rate,
                ray_count,
                progressive,
                _pad1,
                _pad2,
                rays,
                rays_flat,
            ]
        );
        check_layout!(&module, "Segment", GpuSegment, [line, span_normal]);
        check_layout!(&module, "Arc", GpuArc, [arc, convex, _pad0, _pad1, _pad2]);
        check_layout!(
            &module,
            "Road",
            GpuRoad,
            [
                segments,
                arcs,
                footprint,
                near,
                speed,
                fillet2,
                inv_fillet,
                flat_first,
                segment_count,
                arc_count,
                exit_x,
                exit_level,
            ]
        );
        check_layout!(
            &module,
            "Event",
            GpuEvent,
            [road, dt, spin_momentum, steps, _pad]
        );
        check_layout!(&module, "Step", GpuStep, [road, road_half, road_next, _pad]);
        check_layout!(
            &module,
            "Chunk",
            GpuChunk,
            [first_step, end_step, count, stride]
        );
        check_layout!(&module, "Design", GpuDesign, [k, c, delta0, event]);
        check_layout!(
            &module,
            "Welford",
            GpuWelford,
            [n, mean, m2, block_n, block_mean, block_m2]
        );
        check_layout!(
            &module,
            "CandidateState",
            GpuState,
            [
                y,
                y_acc,
                a_x,
                a_z,
                fz,
                peak_a_x,
                fz_min,
                fz_max,
                ext_min,
                ext_max,
                peak_tension,
                peak_deflection,
                bumper,
                rebound,
                status,
                diverged_step,
            ]
        );
        check_layout!(
            &module,
            "KcOut",
            GpuKc,
            [
                eps_z_brake,
                eps_z_drive,
                eps_z_corner,
                eps_x_corner,
                q_x_drive,
                _pad,
            ]
        );
    }

    #[test]
    fn shader_validates() {
        let module = naga::front::wgsl::parse_str(crate::backend::gpu::context::SHADER).unwrap();
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .expect("bump.wgsl validates");
    }
}
