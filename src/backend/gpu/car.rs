//! The batch's cars on the device (MODEL.md 2.1): one record per distinct car in a storage
//! table (`cars`, binding 0), its tire's rays in another (`rays`, binding 7), both derived on
//! the host in f64 from the candidate's own car and rounded once to f32, as `ModelT<f32>`
//! rounds them, so the kernel and the CPU's f32 path start from identical numbers. A pair
//! (design, event) names its car's record (`GpuDesign::car`); candidates that share a car
//! share it, and a study without factors has one record per event's car.

use bytemuck::{Pod, Zeroable};
use rayon::prelude::*;

use super::layout::GpuReach;
use crate::backend::cars::Cars;
use crate::model::Model;
use crate::model::dynamics::ModelT;
use crate::model::params::RODS;

/// One line element: carrier point and design length, design vector and preload.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuElement {
    /// xyz: P_j (m); w: l0 (m).
    pub carrier: [f32; 4],
    /// xyz: d0 = A_j - P_j (m); w: preload T_j0 (N; 0 for the module).
    pub d0: [f32; 4],
}

/// What of a car the event reads (copied into the kernel's private `C` once per
/// invocation). Every field is read by the kernel.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuCarBody {
    pub elements: [GpuElement; 6],
    /// Rows of the carrier inertia about B0 and of the inverse inertia about the centre of
    /// mass, carrier frame (xyz used).
    pub inertia_b0: [[f32; 4]; 3],
    pub inertia_cm_inv: [[f32; 4]; 3],
    /// xyz: carrier centre of mass c; w: 0.
    pub centre: [f32; 4],
    /// 1 / delta_p^2 of rods 1..4, then rod 5 in the second's x, 1/m^2 (zeros when linear).
    pub inv_progression2: [[f32; 4]; 2],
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
    pub ray_count: u32,
    /// 1 where the rods' bushings are progressive (MODEL.md 1.3), 0 for the linear model.
    pub progressive: u32,
    /// The car's first ray in the batch's ray table.
    pub rays_at: u32,
    pub _pad0: u32,
    pub _pad1: u32,
}

/// The car's K&C rig in the dual basis (`model::kc::DualBasis`), six numbers as two vec4
/// each: the three load cases, the tire support b, and the rows of T giving q_x, eps_x,
/// eps_z; and the tangent vertical tire stiffness k_tz, N/m.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuCarKc {
    pub kc_loads: [[f32; 4]; 6],
    pub kc_support: [[f32; 4]; 2],
    pub kc_rows: [[f32; 4]; 6],
    pub vertical_rate: f32,
    pub _pad0: u32,
    pub _pad1: u32,
    pub _pad2: u32,
}

/// One record of the car table (storage, binding 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub struct GpuCar {
    pub body: GpuCarBody,
    pub kc: GpuCarKc,
}

/// One ray of a car's tire (storage, binding 7).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
pub struct GpuRay {
    /// sin, cos, R0 cos - h0, 1 / cos.
    pub ray: [f32; 4],
    /// tan, h0 tan (where it meets the flat road's level); for ray c + u, the flat-road sums
    /// `TireT::cum_p[u]`, `cum_q[u]` (0 elsewhere).
    pub flat: [f32; 4],
}

const _: () = {
    assert!(std::mem::size_of::<GpuElement>() == 32);
    assert!(std::mem::size_of::<GpuCarBody>() == 464);
    assert!(std::mem::size_of::<GpuCarKc>() == 240);
    assert!(std::mem::size_of::<GpuCar>() == 704);
    assert!(std::mem::size_of::<GpuRay>() == 32);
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

/// The tire's rays of `m`.
fn rays_of(m: &ModelT<f32>) -> Vec<GpuRay> {
    let t = &m.tire;
    let centre = t.centre();
    (0..t.sin.len())
        .map(|j| {
            let sums = j
                .checked_sub(centre)
                .filter(|&u| u < t.cum_p.len())
                .map_or([0.0; 2], |u| [t.cum_p[u], t.cum_q[u]]);
            GpuRay {
                ray: [t.sin[j], t.cos[j], t.flat[j], t.inv_cos[j]],
                flat: [t.tan[j], t.h0_tan[j], sums[0], sums[1]],
            }
        })
        .collect()
}

impl GpuCar {
    /// The record of `model`'s car, whose f32 constants are `m` (`ModelT::new(model)`), its
    /// rays from `rays_at` of the ray table.
    pub fn new(model: &Model, m: &ModelT<f32>, rays_at: u32) -> Self {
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
        let basis = &model.basis;
        let body = GpuCarBody {
            elements,
            inertia_b0: rows(model.mass.inertia_b0),
            inertia_cm_inv: rows(model.mass.inertia_cm_inv),
            centre: v4(model.mass.centre, 0.0),
            inv_progression2: [
                [0, 1, 2, 3].map(|i| m.inv_progression2[i]),
                [m.inv_progression2[4], 0.0, 0.0, 0.0],
            ],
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
            ray_count: t.sin.len() as u32,
            progressive: u32::from(m.progressive),
            rays_at,
            _pad0: 0,
            _pad1: 0,
        };
        let kc = GpuCarKc {
            kc_loads: six_x3(&basis.loads),
            kc_support: six(&basis.support),
            kc_rows: six_x3(&basis.rows),
            vertical_rate: model.tire.vertical_rate as f32,
            _pad0: 0,
            _pad1: 0,
            _pad2: 0,
        };
        Self { body, kc }
    }
}

/// One distinct car on one event, as the device takes it: its record (`rays_at` 0) and rays
/// with their bytes' hash, and the reach of the event on it.
struct Derived {
    car: GpuCar,
    rays: Vec<GpuRay>,
    rays_hash: u64,
    reach: GpuReach,
}

impl Derived {
    fn new(model: &Model) -> Self {
        let m = ModelT::<f32>::new(model);
        let rays = rays_of(&m);
        let mut h = std::hash::DefaultHasher::new();
        std::hash::Hasher::write(&mut h, bytemuck::cast_slice::<GpuRay, u8>(&rays));
        Self {
            car: GpuCar::new(model, &m, 0),
            rays_hash: std::hash::Hasher::finish(&h),
            rays,
            reach: GpuReach::new(&m),
        }
    }
}

/// The same bytes (0.0 is not -0.0, NaN is itself).
fn same_rays(a: &[GpuRay], b: &[GpuRay]) -> bool {
    bytemuck::cast_slice::<GpuRay, u8>(a) == bytemuck::cast_slice::<GpuRay, u8>(b)
}

/// The distinct cars of a batch: their records, and for each event and each distinct car of
/// the batch's designs ([`Cars::of`]) its record and reach, None where the car has no
/// solution (its pairs are flagged on the host, never dispatched). A car's record is shared
/// by every event whose constants for it are the same bytes, and a ray table by every record
/// whose tire's are: the cars of a study whose factors leave the tire and the wheel load
/// alone (the joints, the module) share one, which a sub-batch then holds once (on lavapipe
/// in the uniform ray table, `RAY_UNIFORM_SLOTS`).
pub struct CarTable {
    /// Each record with its ray table's index in `ray_sets` (`rays_at` set when a
    /// sub-batch's table is built).
    records: Vec<(GpuCar, u32)>,
    /// The distinct ray tables.
    ray_sets: Vec<Vec<GpuRay>>,
    /// `[e][c]`: the record and the reach of distinct car `c` on event `e`.
    pub of: Vec<Vec<Option<(u32, GpuReach)>>>,
}

impl CarTable {
    /// The table of `cars` (one per event, of the same designs), each distinct car derived
    /// once per event on the host (in parallel).
    pub fn new(cars: &[Cars]) -> Self {
        let distinct = cars.first().map_or(0, |c| c.cars.len());
        let derived: Vec<Vec<Option<Derived>>> = (0..distinct)
            .into_par_iter()
            .map(|c| {
                cars.iter()
                    .map(|cs| cs.cars[c].as_deref().ok().map(Derived::new))
                    .collect()
            })
            .collect();
        let mut records: Vec<(GpuCar, u32)> = Vec::new();
        let mut ray_sets: Vec<Vec<GpuRay>> = Vec::new();
        // The ray tables by their bytes' hash.
        let mut sets_by_hash: std::collections::HashMap<u64, Vec<u32>> = Default::default();
        let mut of = vec![vec![None; distinct]; cars.len()];
        for (c, per_event) in derived.into_iter().enumerate() {
            // This car's records so far, shared with a later event of the same bytes.
            let first = records.len();
            for (e, d) in per_event.into_iter().enumerate() {
                let Some(d) = d else { continue };
                let same_hash = sets_by_hash.entry(d.rays_hash).or_default();
                let set = match same_hash
                    .iter()
                    .find(|&&s| same_rays(&ray_sets[s as usize], &d.rays))
                {
                    Some(&s) => s,
                    None => {
                        ray_sets.push(d.rays);
                        same_hash.push((ray_sets.len() - 1) as u32);
                        (ray_sets.len() - 1) as u32
                    }
                };
                let own = records[first..].iter().position(|(car, s)| {
                    *s == set && bytemuck::bytes_of(car) == bytemuck::bytes_of(&d.car)
                });
                let index = match own {
                    Some(i) => first + i,
                    None => {
                        records.push((d.car, set));
                        records.len() - 1
                    }
                };
                of[e][c] = Some((index as u32, d.reach));
            }
        }
        Self {
            records,
            ray_sets,
            of,
        }
    }

    /// Records in the table.
    pub fn len(&self) -> usize {
        self.records.len()
    }

    /// Whether the table holds no record (every car without a solution).
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    /// Distinct ray tables of the records.
    pub fn ray_sets(&self) -> usize {
        self.ray_sets.len()
    }

    /// The ray table of record `r` (its index among [`CarTable::ray_sets`]).
    pub fn ray_set(&self, r: u32) -> u32 {
        self.records[r as usize].1
    }

    /// Rays of ray table `s`.
    pub fn set_rays(&self, s: u32) -> usize {
        self.ray_sets[s as usize].len()
    }

    /// The device's tables for the records `used` (in that order, distinct): the records with
    /// their `rays_at` into the ray table, and the rays, each ray table the records use once.
    pub fn upload(&self, used: &[u32]) -> (Vec<GpuCar>, Vec<GpuRay>) {
        let mut cars = Vec::with_capacity(used.len());
        let mut rays = Vec::new();
        let mut at = vec![u32::MAX; self.ray_sets.len()];
        for &r in used {
            let (car, set) = &self.records[r as usize];
            let s = *set as usize;
            if at[s] == u32::MAX {
                at[s] = rays.len() as u32;
                rays.extend_from_slice(&self.ray_sets[s]);
            }
            let mut car = *car;
            car.body.rays_at = at[s];
            cars.push(car);
        }
        (cars, rays)
    }
}
