//! Every struct that crosses to the GPU, `#[repr(C)]` and bytemuck `Pod`, with explicit
//! padding, and the one place where host types are converted into them. The WGSL side is in
//! `shaders/layout.wgsl`; a test reads the kernel with naga and compares every offset.

use bytemuck::{Pod, Zeroable};

use crate::model::dynamics::{ModelT, N_STATE};
use crate::model::event::Stats;
use crate::model::kc;
use crate::model::outcome::{Divergence, Welford};
use crate::model::params::RODS;
use crate::model::road::{ROAD_ARCS, ROAD_SEGMENTS, RoadT};
use crate::model::{Design, Model, Outcome};

/// Invocations per workgroup of both entry points (`@workgroup_size` in the WGSL).
pub const WORKGROUP_SIZE: u32 = 64;

/// What differs between the events of one batch (storage, binding 6, one per event): the
/// road table, the time step and the steps. What of an event its car moves is the pair's
/// ([`GpuReach`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuEvent {
    pub road: GpuRoad,
    pub dt: f32,
    pub steps: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

impl GpuEvent {
    /// `model`'s event, from the same constants as `ModelT<f32>`; `None` where its road does
    /// not fit the table.
    pub fn new(model: &Model) -> Option<Self> {
        let m = ModelT::<f32>::new(model);
        Some(Self {
            road: GpuRoad::new(&m.road)?,
            dt: m.dt,
            steps: m.steps,
            _pad0: 0,
            _pad1: 0,
        })
    }
}

/// What of a pair's event depends on its car (`Design::reach`): the hub's x between which
/// rays can reach the road and a step's exit x (the tire's reach), whether a flat-road hit
/// off the footprint is always the first (`RoadT::flat_first`, the rays' half-angle), and the
/// wheel's spin momentum I_yy v / r_w.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuReach {
    pub near: [f32; 2],
    pub exit_x: f32,
    pub flat_first: u32,
    pub spin_momentum: f32,
}

impl GpuReach {
    /// The reach of `m`, an event's model on one car.
    pub fn new(m: &ModelT<f32>) -> Self {
        Self {
            near: m.road.near,
            exit_x: m.road.exit[0],
            flat_first: m.road.flat_first as u32,
            spin_momentum: m.spin_momentum,
        }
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
/// loops over them; nothing in it knows the road's shape. What of it the tire moves is the
/// pair's ([`GpuReach`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuRoad {
    pub segments: [GpuSegment; ROAD_SEGMENTS],
    pub arcs: [GpuArc; ROAD_ARCS],
    /// Where the road leaves the flat (x lo, hi), m.
    pub footprint: [f32; 2],
    pub speed: f32,
    pub fillet2: f32,
    pub inv_fillet: f32,
    pub segment_count: u32,
    pub arc_count: u32,
    /// The level of a step's exit (`RoadT::exit`), the road's past the last vertex, m.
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
            speed: road.speed,
            fillet2: road.fillet2,
            inv_fillet: road.inv_fillet,
            segment_count: road.segments.len() as u32,
            arc_count: road.arcs.len() as u32,
            exit_level: road.exit[1],
        })
    }
}

/// Per-submission range (uniform buffer, binding 1): samples first_step..end_step of
/// candidates 0..count of the current sub-batch, whose step table holds `stride` entries
/// per event (end_step - first_step), event by event; `mode` a [`ChunkMode`].
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuChunk {
    pub first_step: u32,
    pub end_step: u32,
    pub count: u32,
    pub stride: u32,
    pub mode: u32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// How the host budgeted a submission's steps (`GpuChunk::mode`; schedule.rs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChunkMode {
    /// No budget: a hardware GPU.
    Free = 0,
    /// Every step as a flat-road step: a pair stops before a step that could reach the road
    /// and reports its step in [`GpuControl::stopped_at`].
    Flat = 1,
    /// Every step as one that reaches the road: a pair whose last step could reach it says
    /// so in [`GpuControl::reaching`].
    Road = 2,
}

/// What a software adapter's submission tells the host (storage, binding 9), each written
/// by atomics: the least step a pair stopped before ([`ChunkMode::Flat`]; u32::MAX for
/// none), and 1 where a pair's last step could reach the road ([`ChunkMode::Road`]).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuControl {
    pub stopped_at: u32,
    pub reaching: u32,
}

impl GpuControl {
    /// Before a submission: nothing stopped, nothing reaching.
    pub const CLEAR: Self = Self {
        stopped_at: u32::MAX,
        reaching: 0,
    };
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
    /// The pair's car: its index in the batch's car table (`super::car::GpuCar`).
    pub car: u32,
    pub reach: GpuReach,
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
    /// The next step to integrate (a pair stops short of a [`ChunkMode::Flat`] chunk's end
    /// before a step that could reach the road).
    pub next_step: u32,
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
    assert!(std::mem::size_of::<GpuSegment>() == 32);
    assert!(std::mem::size_of::<GpuArc>() == 32);
    assert!(std::mem::offset_of!(GpuRoad, footprint) == 32 * (ROAD_SEGMENTS + ROAD_ARCS));
    assert!(std::mem::size_of::<GpuRoad>() == 32 * (ROAD_SEGMENTS + ROAD_ARCS) + 32);
    assert!(std::mem::size_of::<GpuEvent>() == std::mem::size_of::<GpuRoad>() + 16);
    assert!(std::mem::size_of::<GpuChunk>() == 32);
    assert!(std::mem::size_of::<GpuControl>() == 8);
    assert!(std::mem::size_of::<GpuReach>() == 20);
    assert!(std::mem::size_of::<GpuDesign>() == 88);
    assert!(std::mem::size_of::<GpuStep>() == 16);
    assert!(std::mem::size_of::<GpuWelford>() == 24);
    assert!(std::mem::size_of::<GpuState>() == 288);
    assert!(std::mem::size_of::<GpuKc>() == 32);
};

impl GpuDesign {
    /// Design `d` on `car` (the design's car on the pair's event), of the batch's event
    /// `event` and car record `record` whose reach on that event is `reach`.
    pub fn new(car: &Model, d: &Design, event: u32, record: u32, reach: GpuReach) -> Self {
        let c = car.rod_damping(d);
        Self {
            k: d.k().map(|k| k as f32),
            c: c.map(|c| c as f32),
            delta0: car.static_deflection(d).map(|x| x as f32),
            event,
            car: record,
            reach,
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
    use super::super::car::{GpuCar, GpuCarBody, GpuCarKc, GpuElement, GpuRay};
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
            "CarBody",
            GpuCarBody,
            [
                elements,
                inertia_b0,
                inertia_cm_inv,
                centre,
                inv_progression2,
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
                ray_count,
                progressive,
                rays_at,
                _pad0,
                _pad1,
            ]
        );
        check_layout!(
            &module,
            "CarKc",
            GpuCarKc,
            [
                kc_loads,
                kc_support,
                kc_rows,
                vertical_rate,
                _pad0,
                _pad1,
                _pad2
            ]
        );
        check_layout!(&module, "Car", GpuCar, [body, kc]);
        check_layout!(&module, "Ray", GpuRay, [ray, flat]);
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
                speed,
                fillet2,
                inv_fillet,
                segment_count,
                arc_count,
                exit_level,
            ]
        );
        check_layout!(&module, "Event", GpuEvent, [road, dt, steps, _pad0, _pad1]);
        check_layout!(
            &module,
            "Reach",
            GpuReach,
            [near, exit_x, flat_first, spin_momentum]
        );
        check_layout!(&module, "Step", GpuStep, [road, road_half, road_next, _pad]);
        check_layout!(
            &module,
            "Chunk",
            GpuChunk,
            [
                first_step, end_step, count, stride, mode, _pad0, _pad1, _pad2
            ]
        );
        check_layout!(
            &module,
            "Design",
            GpuDesign,
            [k, c, delta0, event, car, reach]
        );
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
                next_step,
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
        .expect("the kernel validates");
    }
}
