//! Every struct that crosses to the GPU, `#[repr(C)]` and bytemuck `Pod`, with explicit
//! padding, and the one place where host types are converted into them. The WGSL side is in
//! `shaders/bump.wgsl`; a test reads that file with naga and compares every offset.

use bytemuck::{Pod, Zeroable};

use crate::model::dynamics::{ModelT, N_STATE};
use crate::model::kc;
use crate::model::outcome::{Stats, Welford};
use crate::model::params::RODS;
use crate::model::{Design, Model, Outcome, Status};

/// Most rays the uniform holds.
pub const MAX_RAYS: usize = 256;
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

/// Everything that is the same for all candidates (uniform buffer, binding 0).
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
    pub damper_on: f32,
    pub comp_knee: f32,
    pub comp_low: f32,
    pub comp_high: f32,
    pub beta_b: f32,
    pub body_mass: f32,
    pub carrier_mass: f32,
    pub spin_momentum: f32,
    pub gravity: f32,
    pub r0: f32,
    pub h0: f32,
    pub k_r: f32,
    pub k_ir: f32,
    pub beta_t: f32,
    pub half_angle: f32,
    pub spacing: f32,
    pub reach: f32,
    pub speed: f32,
    pub bump_height: f32,
    pub half_base: f32,
    pub lead: f32,
    pub n_rise_x: f32,
    pub n_rise_z: f32,
    pub n_fall_x: f32,
    pub n_fall_z: f32,
    pub dt: f32,
    pub limit_extension: f32,
    pub limit_rotation: f32,
    pub limit_vertical: f32,
    pub tire_on: f32,
    /// Tangent vertical tire stiffness k_tz for the K&C rig, N/m.
    pub vertical_rate: f32,
    pub steps: u32,
    pub ray_count: u32,
    /// Per ray: sin, cos, R0 cos - h0, 1 / cos.
    pub rays: [[f32; 4]; MAX_RAYS],
}

/// Per-submission range (uniform buffer, binding 1): samples first_step..end_step of
/// candidates 0..count of the current sub-batch.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuChunk {
    pub first_step: u32,
    pub end_step: u32,
    pub count: u32,
    pub _pad: u32,
}

/// The clock of one step of a chunk (storage, binding 5, written per submission): t(n),
/// t(n + 1/2), t(n + 1), each `dynamics::time`, so the kernel does no time arithmetic that a
/// compiler could reassociate.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuClock {
    pub t: f32,
    pub t_half: f32,
    pub t_next: f32,
    pub _pad: f32,
}

impl GpuClock {
    /// The clock of steps first..end.
    pub fn chunk(dt: f64, first: u32, end: u32) -> Vec<Self> {
        use crate::model::dynamics::time;
        (first..end)
            .map(|n| Self {
                t: time(dt, n as f64),
                t_half: time(dt, n as f64 + 0.5),
                t_next: time(dt, (n + 1) as f64),
                _pad: 0.0,
            })
            .collect()
    }
}

/// Per-candidate constants (storage, binding 2).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuDesign {
    /// Rod stiffness, N/m.
    pub k: [f32; RODS],
    /// Rod damping, N s/m.
    pub c: [f32; RODS],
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
    pub y: [f32; N_STATE],
    pub a_x: GpuWelford,
    pub a_z: GpuWelford,
    pub fz: GpuWelford,
    pub peak_a_x: f32,
    pub fz_min: f32,
    pub fz_max: f32,
    pub ext_min: f32,
    pub ext_max: f32,
    pub peak_tension: [f32; RODS],
    pub bumper: u32,
    pub rebound: u32,
    /// 0 running or finished ok, 1 diverged.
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
    assert!(std::mem::size_of::<GpuParams>() == 192 + 112 + 224 + 44 * 4 + 16 * MAX_RAYS);
    assert!(std::mem::offset_of!(GpuParams, rays) % 16 == 0);
    assert!(std::mem::size_of::<GpuChunk>() == 16);
    assert!(std::mem::size_of::<GpuDesign>() == 40);
    assert!(std::mem::size_of::<GpuClock>() == 16);
    assert!(std::mem::size_of::<GpuWelford>() == 24);
    assert!(std::mem::size_of::<GpuState>() == 196);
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
    /// Converts a model; the same constants as `ModelT<f32>`, so the kernel and the CPU's f32
    /// path start from identical numbers.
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
        let mut rays = [[0f32; 4]; MAX_RAYS];
        for (j, r) in rays.iter_mut().enumerate().take(t.sin.len()) {
            *r = [t.sin[j], t.cos[j], t.flat[j], t.inv_cos[j]];
        }
        Self {
            elements,
            inertia_b0: rows(model.mass.inertia_b0),
            inertia_cm_inv: rows(model.mass.inertia_cm_inv),
            centre: v4(model.mass.centre, 0.0),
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
            damper_on: m.damper_on,
            comp_knee: m.compression.knee,
            comp_low: m.compression.low,
            comp_high: m.compression.high,
            beta_b: m.beta_b,
            body_mass: m.body_mass,
            carrier_mass: m.carrier_mass,
            spin_momentum: m.spin_momentum,
            gravity: m.gravity,
            r0: t.r0,
            h0: t.h0,
            k_r: t.k_r,
            k_ir: t.k_ir,
            beta_t: t.beta_t,
            half_angle: t.half_angle,
            spacing: t.spacing,
            reach: t.reach,
            speed: m.road.speed,
            bump_height: m.road.height,
            half_base: m.road.half_base,
            lead: m.road.lead,
            n_rise_x: m.road.n_rise[0],
            n_rise_z: m.road.n_rise[1],
            n_fall_x: m.road.n_fall[0],
            n_fall_z: m.road.n_fall[1],
            dt: m.dt,
            limit_extension: m.limit_extension,
            limit_rotation: m.limit_rotation,
            limit_vertical: m.limit_vertical,
            tire_on: t.on,
            vertical_rate: model.tire.vertical_rate as f32,
            steps: m.steps,
            ray_count: t.sin.len() as u32,
            rays,
        }
    }
}

impl GpuDesign {
    pub fn new(model: &Model, d: &Design) -> Self {
        let c = model.rod_damping(d);
        Self {
            k: d.k().map(|k| k as f32),
            c: c.map(|c| c as f32),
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
            return Outcome::diverged(self.diverged_step);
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
        let out = s.finish();
        debug_assert_eq!(out.status, Status::Ok);
        out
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
        let module = naga::front::wgsl::parse_str(crate::backend::gpu::SHADER)
            .unwrap_or_else(|e| panic!("{}", e.emit_to_string(crate::backend::gpu::SHADER)));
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
                damper_on,
                comp_knee,
                comp_low,
                comp_high,
                beta_b,
                body_mass,
                carrier_mass,
                spin_momentum,
                gravity,
                r0,
                h0,
                k_r,
                k_ir,
                beta_t,
                half_angle,
                spacing,
                reach,
                speed,
                bump_height,
                half_base,
                lead,
                n_rise_x,
                n_rise_z,
                n_fall_x,
                n_fall_z,
                dt,
                limit_extension,
                limit_rotation,
                limit_vertical,
                tire_on,
                vertical_rate,
                steps,
                ray_count,
                rays,
            ]
        );
        check_layout!(&module, "Clock", GpuClock, [t, t_half, t_next, _pad]);
        check_layout!(
            &module,
            "Chunk",
            GpuChunk,
            [first_step, end_step, count, _pad]
        );
        check_layout!(&module, "Design", GpuDesign, [k, c]);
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
                a_x,
                a_z,
                fz,
                peak_a_x,
                fz_min,
                fz_max,
                ext_min,
                ext_max,
                peak_tension,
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
        let module = naga::front::wgsl::parse_str(crate::backend::gpu::SHADER).unwrap();
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .expect("bump.wgsl validates");
    }
}
