// The kernel's constants, structs, bindings and per-invocation copies (shaders/bump.wgsl
// says how the files make one module); the structs match src/backend/gpu/layout.rs
// (checked by a naga test).

const N_STATE: u32 = 17u;
const RODS: u32 = 5u;
const MODULE: u32 = 5u;
const NO_HIT: f32 = 1e30;
// The road table's size (road.rs ROAD_SEGMENTS, ROAD_ARCS).
const ROAD_SEGMENTS: u32 = 8u;
const ROAD_ARCS: u32 = 9u;
// Steps between the folds of the state's increments into the state (dynamics.rs FOLD_STEPS).
const FOLD_STEPS: u32 = 32u;

// State layout (dynamics.rs).
const X_A: u32 = 0u;
const Z_A: u32 = 1u;
const VX_A: u32 = 2u;
const VZ_A: u32 = 3u;
const Q: u32 = 4u;
const THETA: u32 = 7u;
const V_B: u32 = 10u;
const OMEGA: u32 = 13u;
const S_D: u32 = 16u;

struct Element {
    carrier: vec4<f32>,
    d0: vec4<f32>,
}

// One straight segment of the road (layout.rs GpuSegment): line = (slope, anchor x, anchor z,
// 0), span_normal = (span lo, hi, upward normal x, z).
struct Segment {
    line: vec4<f32>,
    span_normal: vec4<f32>,
}

// One fillet arc of the road (layout.rs GpuArc): arc = (centre x, z, span lo, hi).
struct Arc {
    arc: vec4<f32>,
    convex: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// The road as a table (layout.rs GpuRoad): the first segment_count segments and arc_count arcs.
struct Road {
    segments: array<Segment, ROAD_SEGMENTS>,
    arcs: array<Arc, ROAD_ARCS>,
    footprint: vec2<f32>,
    speed: f32,
    fillet2: f32,
    inv_fillet: f32,
    segment_count: u32,
    arc_count: u32,
    // The level of a step's exit (road.rs RoadT::exit; its x, which the tire's reach moves, is
    // the pair's: `Reach`).
    exit_level: f32,
}

// The car's numbers that the event reads (layout.rs GpuCarBody): one distinct car of the batch,
// copied from `cars` into C once per invocation (`load_car`).
struct CarBody {
    elements: array<Element, 6>,
    inertia_b0: array<vec4<f32>, 3>,
    inertia_cm_inv: array<vec4<f32>, 3>,
    centre: vec4<f32>,
    // 1 / delta_p^2 of rods 1..4, rod 5 in [1].x (zeros when the bushings are linear).
    inv_progression2: array<vec4<f32>, 2>,
    coil_rate: f32,
    spring_preload: f32,
    bumper_gap: f32,
    bumper_k1: f32,
    bumper_k2: f32,
    rebound_gap: f32,
    rebound_rate: f32,
    top_mount_rate: f32,
    ext_knee: f32,
    ext_low: f32,
    ext_high: f32,
    comp_knee: f32,
    comp_low: f32,
    comp_high: f32,
    body_mass: f32,
    carrier_mass: f32,
    gravity: f32,
    r0: f32,
    h0: f32,
    k_r: f32,
    k_ir: f32,
    beta_t: f32,
    inv_ramp: f32,
    spacing: f32,
    limit_extension: f32,
    limit_rotation: f32,
    limit_vertical: f32,
    ray_count: u32,
    // 1: the rods' bushings are progressive (MODEL.md 1.3); 0: the linear model's forces.
    progressive: u32,
    // The car's first ray in `rays`.
    rays_at: u32,
    _pad0: u32,
    _pad1: u32,
}

// The car's K&C rig in the dual basis (layout.rs GpuCarKc), read by kc_main.
struct CarKc {
    kc_loads: array<vec4<f32>, 6>,
    kc_support: array<vec4<f32>, 2>,
    kc_rows: array<vec4<f32>, 6>,
    vertical_rate: f32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// One distinct car of the batch (layout.rs GpuCar); a candidate reads its own (`Design::car`).
struct Car {
    body: CarBody,
    kc: CarKc,
}

// One ray of a car's tire (layout.rs GpuRay): ray = (sin, cos, R0 cos - h0, 1 / cos); flat =
// (tan, h0 tan, and for ray c + u the flat-road sums cum_p[u], cum_q[u], 0 elsewhere).
struct Ray {
    ray: vec4<f32>,
    flat: vec4<f32>,
}

// What differs between the events of one batch (layout.rs GpuEvent): the road, the time
// step and the steps.
struct Event {
    road: Road,
    dt: f32,
    steps: u32,
    _pad0: u32,
    _pad1: u32,
}

// stride: the step table's entries per event in this submission (end_step - first_step).
// mode (layout.rs ChunkMode): 0 on a hardware GPU; on a software adapter 1 where the host
// budgeted every step as a flat-road step (a pair stops before a step that could reach the
// road, and reports it in `control`), 2 where it budgeted every step as reaching the road.
struct Chunk {
    first_step: u32,
    end_step: u32,
    count: u32,
    stride: u32,
    mode: u32,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
}

// The road profile's start at a step's three RK4 stage times (layout.rs GpuStep).
struct Step {
    road: f32,
    road_half: f32,
    road_next: f32,
    _pad: f32,
}

// What of a pair's event depends on its car (layout.rs GpuReach): the hub's x between which
// rays can reach the road, the step's exit x, whether a flat-road hit off the footprint is
// always the first (the tire's reach and half-angle), and the wheel's spin momentum.
struct Reach {
    near: array<f32, 2>,
    exit_x: f32,
    flat_first: u32,
    spin_momentum: f32,
}

// One (design, event) pair: the design's rods, its bushings' static deflections (read by a
// progressive model only), the index of its event in `events` and of its car in `cars`.
struct Design {
    k: array<f32, 5>,
    c: array<f32, 5>,
    delta0: array<f32, 5>,
    event: u32,
    car: u32,
    reach: Reach,
}

struct Welford {
    n: f32,
    mean: f32,
    m2: f32,
    block_n: f32,
    block_mean: f32,
    block_m2: f32,
}

struct CandidateState {
    y: array<f32, 17>,
    y_acc: array<f32, 17>,
    a_x: Welford,
    a_z: Welford,
    fz: Welford,
    peak_a_x: f32,
    fz_min: f32,
    fz_max: f32,
    ext_min: f32,
    ext_max: f32,
    peak_tension: array<f32, 5>,
    peak_deflection: array<f32, 5>,
    bumper: u32,
    rebound: u32,
    status: u32,
    diverged_step: u32,
    // The next step to integrate (a pair can stop before a chunk's end: `Chunk::mode`).
    next_step: u32,
}

struct KcOut {
    eps_z_brake: f32,
    eps_z_drive: f32,
    eps_z_corner: f32,
    eps_x_corner: f32,
    q_x_drive: f32,
    _pad: array<u32, 3>,
}

// The batch's distinct cars; a candidate's is copied into C (`load_car`).
@group(0) @binding(0) var<storage, read> cars: array<Car>;
@group(0) @binding(1) var<uniform> chunk: Chunk;
@group(0) @binding(2) var<storage, read> designs: array<Design>;
@group(0) @binding(3) var<storage, read_write> states: array<CandidateState>;
@group(0) @binding(4) var<storage, read_write> kc_out: array<KcOut>;
// The chunk's road positions, written by the host per submission in f64 rounded once
// (dynamics.rs road_position): the kernel does no time or position arithmetic.
@group(0) @binding(5) var<storage, read> step_table: array<Step>;
// The batch's events; a candidate reads its own (`Design::event`), kept in EV.
@group(0) @binding(6) var<uniform> events: array<Event, BATCH_EVENTS>;
// Events `events` holds (buffers.rs MAX_BATCH_EVENTS): 64 of 592 bytes, within the 64 KiB
// uniform binding every device has. A uniform table, because the road's segments and arcs
// are read at a per-lane event for every ray near the road (see `rays_uniform`).
const BATCH_EVENTS: u32 = 64u;
// The rays of the batch's cars, each car's from its `rays_at`: in `rays_uniform` where they
// fit (RAYS_UNIFORM), else in `rays`. A SIMD CPU driver (llvmpipe) reads a uniform buffer at
// a per-lane index as one gather, a storage buffer as a loop over the lanes.
@group(0) @binding(7) var<storage, read> rays: array<Ray>;
@group(0) @binding(8) var<uniform> rays_uniform: array<Ray, RAY_UNIFORM_SLOTS>;
// What a submission on a software adapter tells the host (layout.rs GpuControl): the first
// step a pair stopped before (mode 1; u32 max for none), and whether a pair's last step
// could reach the road (mode 2; 0 or 1).
@group(0) @binding(9) var<storage, read_write> control: array<atomic<u32>, 2>;
// Rays `rays_uniform` holds (layout.rs RAY_UNIFORM_SLOTS: 64 KiB, every device's least).
const RAY_UNIFORM_SLOTS: u32 = 2048u;
// Whether this pipeline reads the rays from `rays_uniform`; fixed when it is made.
override RAYS_UNIFORM: bool = true;
var<private> EV: u32;

// The scalars of the candidate's event that every right-hand side reads, copied from
// `events` once per invocation (`load_event`). A storage read at a per-lane index inside the
// step loop costs a SIMD CPU driver (llvmpipe) a loop over the lanes at every read; a private
// copy is a register.
struct EventScalars {
    footprint: vec2<f32>,
    near: vec2<f32>,
    speed: f32,
    fillet2: f32,
    inv_fillet: f32,
    flat_first: u32,
    segment_count: u32,
    arc_count: u32,
    exit_x: f32,
    exit_level: f32,
    spin_momentum: f32,
}
var<private> EVR: EventScalars;

// The event's scalars of the pair `cand`: its event's, and those its car moves.
fn load_event(cand: ptr<function, Design>) {
    let e = (*cand).event;
    EVR = EventScalars(
        events[e].road.footprint,
        vec2<f32>((*cand).reach.near[0], (*cand).reach.near[1]),
        events[e].road.speed,
        events[e].road.fillet2,
        events[e].road.inv_fillet,
        (*cand).reach.flat_first,
        events[e].road.segment_count,
        events[e].road.arc_count,
        (*cand).reach.exit_x,
        events[e].road.exit_level,
        (*cand).reach.spin_momentum,
    );
}

// The candidate's car, read from `cars` once per invocation for the same reason as
// `load_event`: the car is read at every right-hand side and every ray.
var<private> C: CarBody;

fn load_car(car: u32) {
    C = cars[car].body;
}

// Ray j of the candidate's car: sin, cos, R0 cos - h0, 1 / cos.
fn ray_of(j: u32) -> vec4<f32> {
    if (RAYS_UNIFORM) {
        return rays_uniform[C.rays_at + j].ray;
    }
    return rays[C.rays_at + j].ray;
}

// Ray j's tan, h0 tan and flat-road sums (`Ray::flat`).
fn flat_of(j: u32) -> vec4<f32> {
    if (RAYS_UNIFORM) {
        return rays_uniform[C.rays_at + j].flat;
    }
    return rays[C.rays_at + j].flat;
}
