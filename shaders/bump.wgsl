// silentblock kernel: the bump event (MODEL.md section 4) and the K&C rig (section 3), one
// candidate per invocation, in f32. It follows src/model/dynamics.rs, src/model/road.rs and
// src/model/tire/ function by function; the structs match src/backend/gpu/layout.rs (checked
// by a naga test).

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

// ---------------------------------------------------------------- small linear algebra

// A 3x3 matrix by rows (real.rs M3).
struct M3 {
    r0: vec3<f32>,
    r1: vec3<f32>,
    r2: vec3<f32>,
}

fn mul_vec(m: M3, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(m.r0, v), dot(m.r1, v), dot(m.r2, v));
}

// M^T v
fn tmul_vec(m: M3, v: vec3<f32>) -> vec3<f32> {
    return m.r0 * v.x + m.r1 * v.y + m.r2 * v.z;
}

fn rows_m3(rows: array<vec4<f32>, 3>) -> M3 {
    return M3(rows[0].xyz, rows[1].xyz, rows[2].xyz);
}

fn norm(v: vec3<f32>) -> f32 {
    return sqrt(dot(v, v));
}

// Inf and NaN have all exponent bits set; WGSL has no isfinite, and x != x may be folded.
fn is_finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

// ---------------------------------------------------------------- rotation (dynamics/rotation.rs)

// Where the rotation kinematics take their series (the Rust twins: Real for f32).
const SINC_SERIES_BELOW: f32 = 0.5;
const RATE_SERIES_BELOW: f32 = 1.0;

// sin(x)/x (dynamics/rotation.rs sinc); its series below SINC_SERIES_BELOW (exact in f32 there),
// because GPU sin has only an absolute error bound, which sin(x)/x would turn into a large
// relative one for small x.
fn sinc(x: f32) -> f32 {
    if (x < SINC_SERIES_BELOW) {
        let x2 = x * x;
        return 1.0 - x2 / 6.0 * (1.0 - x2 / 20.0 * (1.0 - x2 / 42.0 * (1.0 - x2 / 72.0)));
    }
    return sin(x) / x;
}

// R - I = a [theta]x + b [theta]x^2, b = sinc(|theta|/2)^2 / 2.
fn rotation_minus_identity(th: vec3<f32>) -> M3 {
    let t = sqrt(dot(th, th));
    let a = sinc(t);
    let h = sinc(t * 0.5);
    let b = 0.5 * h * h;
    let x = th.x;
    let y = th.y;
    let z = th.z;
    return M3(
        vec3<f32>(-b * (y * y + z * z), -a * z + b * x * y, a * y + b * x * z),
        vec3<f32>(a * z + b * x * y, -b * (x * x + z * z), -a * x + b * y * z),
        vec3<f32>(-a * y + b * x * z, a * x + b * y * z, -b * (x * x + y * y)),
    );
}

// d theta/dt for a world-frame omega; the factor (1 - (t/2) cot(t/2)) / t^2 as its series
// below |theta|^2 = RATE_SERIES_BELOW (exact in f32 there).
fn rotation_rate(th: vec3<f32>, omega: vec3<f32>) -> vec3<f32> {
    let t2 = dot(th, th);
    var f: f32;
    if (t2 < RATE_SERIES_BELOW) {
        f = 1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0 + t2 / 47900160.0)));
    } else {
        let h = sqrt(t2) * 0.5;
        f = (1.0 - h * cos(h) / sin(h)) / t2;
    }
    return omega - cross(th, omega) * 0.5 + cross(th, cross(th, omega)) * f;
}

// ---------------------------------------------------------------- module (dynamics.rs)

fn damper_rate(force: f32) -> f32 {
    if (force >= 0.0) {
        let f_knee = C.ext_low * C.ext_knee;
        if (force <= f_knee) {
            return force / C.ext_low;
        }
        return C.ext_knee + (force - f_knee) / C.ext_high;
    }
    let f_knee = C.comp_low * C.comp_knee;
    if (force >= -f_knee) {
        return force / C.comp_low;
    }
    return -C.comp_knee + (force + f_knee) / C.comp_high;
}

fn spring_force(x: f32) -> f32 {
    var f = C.spring_preload + C.coil_rate * x;
    let xb = x - C.bumper_gap;
    if (xb > 0.0) {
        f += C.bumper_k1 * xb + C.bumper_k2 * xb * xb;
    }
    let xr = -x - C.rebound_gap;
    if (xr > 0.0) {
        f -= C.rebound_rate * xr;
    }
    return f;
}

fn extension(d0: vec3<f32>, disp: vec3<f32>, l: f32, l0: f32) -> f32 {
    return (2.0 * dot(d0, disp) + dot(disp, disp)) / (l + l0);
}

// ---------------------------------------------------------------- tire (tire/)

fn centre_ray() -> u32 {
    return (C.ray_count - 1u) / 2u;
}

fn contact_half_width(hub_z: f32, top: f32) -> u32 {
    let centre = centre_ray();
    let kappa = clamp((C.h0 + hub_z - top) / C.r0, -1.0, 1.0);
    let m = ceil(acos(kappa) / C.spacing) + 1.0;
    if (m < f32(centre)) {
        return u32(m);
    }
    return centre;
}

// ---------------------------------------------------------------- road (road.rs)

// The lift of a ray over a segment's line z = slope (x - x0) + z0, rho_flat - rho, within its
// span (road.rs line_lift).
fn line_lift(seg: Segment, s: f32, c: f32, x_flat: f32, rho_flat: f32) -> f32 {
    let slope = seg.line.x;
    let den = c + slope * s;
    if (den > 0.0) {
        let lift = (slope * (x_flat - seg.line.y) + seg.line.z) / den;
        let x = x_flat - lift * s;
        if (lift <= rho_flat && x >= seg.span_normal.x && x <= seg.span_normal.y) {
            return lift;
        }
    }
    return -NO_HIT;
}

// The lift of a ray over an arc (centre arc.xy, span arc.zw, radius^2 fillet2): the larger
// root on a convex crest, the smaller on a concave foot (road.rs arc_lift).
fn arc_lift(arc: vec4<f32>, convex: bool, s: f32, c: f32, x_flat: f32, rho_flat: f32) -> f32 {
    let dx = x_flat - arc.x;
    let cz = arc.y;
    let along = s * dx + c * cz;
    let across = s * cz - c * dx;
    let disc = EVR.fillet2 - across * across;
    if (disc >= 0.0) {
        let root = sqrt(disc);
        // The crest's or the foot's root as a product with +-1, not a branch on the table's
        // flag: a branch lets a driver fuse the multiply-adds around it differently (lavapipe
        // did, at f32 rounding), and the kernel keeps the bits it had with a fixed triangle.
        let lift = along + select(-1.0, 1.0, convex) * root;
        let x = x_flat - lift * s;
        if (lift <= rho_flat && x >= arc.z && x <= arc.w) {
            return lift;
        }
    }
    return -NO_HIT;
}

// Runs the body of a `for (var k = once(c); k < 1u; k++)` loop once where c holds, else not.
// The bump walk is written as such a loop rather than an `if`: a SIMD CPU driver (llvmpipe)
// executes both sides of a divergent `if` for every lane, but leaves a loop at once when no
// lane runs it; on a GPU the two forms are the same.
fn once(c: bool) -> u32 {
    return select(1u, 0u, c);
}

// The contact ramp c = min(1, delta / delta_s) (tire/mod.rs ramp).
fn ramp(delta: f32) -> f32 {
    return min(delta * C.inv_ramp, 1.0);
}

// (delta_j, w_j) of ray j on flat road (tire/mod.rs flat_contact).
fn ray_flat(j: u32, hub: vec2<f32>, hub_vel: vec2<f32>) -> vec2<f32> {
    let ray = ray_of(j);
    let delta = (ray.z - hub.y) * ray.w;
    if (delta > 0.0) {
        return vec2<f32>(delta, -ramp(delta) * hub_vel.y * ray.w);
    }
    return vec2<f32>(0.0, 0.0);
}

// Where the ray meets the road first (road.rs RoadT::hit): the largest lift among the flat
// road (where `flat_valid`), every segment and every arc, as (lift, normal x, normal z), and
// whether that is the flat road. The table is indexed by the loop counter, the same for
// every lane, so a SIMD CPU driver loads it without a gather.
struct Hit {
    lift: f32,
    normal: vec2<f32>,
    on_flat: bool,
}

fn road_hit(s: f32, c: f32, x_flat: f32, rho_flat: f32, flat_valid: bool) -> Hit {
    var hit = Hit(-NO_HIT, vec2<f32>(0.0, 1.0), false);
    if (flat_valid) {
        hit.lift = 0.0;
        hit.on_flat = true;
    }
    for (var i = 0u; i < EVR.segment_count; i++) {
        let seg = events[EV].road.segments[i];
        let l = line_lift(seg, s, c, x_flat, rho_flat);
        if (l > hit.lift) {
            hit.lift = l;
            hit.normal = seg.span_normal.zw;
            hit.on_flat = false;
        }
    }
    for (var i = 0u; i < EVR.arc_count; i++) {
        let arc = events[EV].road.arcs[i];
        let convex = arc.convex != 0u;
        let l = arc_lift(arc.arc, convex, s, c, x_flat, rho_flat);
        if (l > hit.lift) {
            let hx = x_flat - l * s - arc.arc.x;
            let hz = l * c - arc.arc.y;
            // +-1/r_f as a product for the same reason as arc_lift's root.
            let sign = select(-1.0, 1.0, convex) * EVR.inv_fillet;
            hit.lift = l;
            hit.normal = vec2<f32>(sign * hx, sign * hz);
            hit.on_flat = false;
        }
    }
    return hit;
}

// ---------------------------------------------------------------- tire on the road (tire/)

// (delta_j, w_j) of ray j on the road (tire/rays.rs ray_contact, `near` true): the flat
// road's deflection plus the road's lift over it. `px` is the hub's x relative to the road
// profile's start.
fn ray_road(j: u32, hub: vec2<f32>, hub_vel: vec2<f32>, px: f32) -> vec2<f32> {
    let ray = ray_of(j);
    let flat = flat_of(j);
    let s = ray.x;
    let c = ray.y;
    let x_flat = px + (hub.y * flat.x + flat.y);
    let rho_flat = (hub.y + C.h0) * ray.w;
    let flat_valid = x_flat <= EVR.footprint.x || x_flat >= EVR.footprint.y;
    if (flat_valid && EVR.flat_first != 0u) {
        return ray_flat(j, hub, hub_vel);
    }
    let hit = road_hit(s, c, x_flat, rho_flat, flat_valid);
    if (hit.on_flat) {
        return ray_flat(j, hub, hub_vel);
    }
    let normal = hit.normal;
    let delta = (ray.z - hub.y) * ray.w + hit.lift;
    if (delta > 0.0) {
        let n_dot_u = normal.x * s - normal.y * c;
        let rate = (normal.x * (hub_vel.x + EVR.speed) + normal.y * hub_vel.y) / n_dot_u;
        return vec2<f32>(delta, ramp(delta) * rate);
    }
    return vec2<f32>(0.0, 0.0);
}

fn ray_force(prev: vec2<f32>, cur: vec2<f32>, next: vec2<f32>) -> f32 {
    if (cur.x > 0.0) {
        let spring = C.k_r * cur.x + C.k_ir * (2.0 * cur.x - prev.x - next.x);
        let damper = C.k_r * cur.y + C.k_ir * (2.0 * cur.y - prev.y - next.y);
        return max(spring + ramp(cur.x) * C.beta_t * damper, 0.0);
    }
    return 0.0;
}

// (delta_j, w_j) of ray j on flat road, zero past the last ray.
fn ray_flat_or_none(j: u32, hub: vec2<f32>, hub_vel: vec2<f32>) -> vec2<f32> {
    if (j >= C.ray_count) {
        return vec2<f32>(0.0, 0.0);
    }
    return ray_flat(j, hub, hub_vel);
}

// The hub's force on flat road (tire/flat.rs flat_road_force): from the edge of contact inward each
// ray is evaluated until one is past the contact ramp with its outer neighbour and cannot be
// clamped; the rays within are summed in closed form (rays_flat.zw).
fn walk_flat(m: u32, hub: vec2<f32>, hub_vel: vec2<f32>) -> vec2<f32> {
    let c = centre_ray();
    let damped_vz = C.beta_t * max(hub_vel.y, 0.0);
    var fz = 0.0;
    var u = m;
    var outer = ray_flat_or_none(c + u + 1u, hub, hub_vel);
    var cur = ray_flat_or_none(c + u, hub, hub_vel);
    loop {
        if (u < c && outer.x * C.inv_ramp >= 1.0 && cur.x >= damped_vz * ray_of(c + u).w) {
            let sums = flat_of(c + u);
            fz += sums.z - (hub.y + C.beta_t * hub_vel.y) * sums.w;
            break;
        }
        if (u == 0u) {
            fz += ray_force(outer, cur, outer) * ray_of(c).y;
            break;
        }
        let inner = ray_flat_or_none(c + u - 1u, hub, hub_vel);
        let f = ray_force(inner, cur, outer);
        fz += (f + f) * ray_of(c + u).y;
        outer = cur;
        cur = inner;
        u -= 1u;
    }
    return vec2<f32>(0.0, fz);
}

// The rays that can meet the road, widened by one each side (tire/rays.rs road_band, road.rs
// band_tangents): (lo, hi), lo > hi for none.
fn road_band(hub_z: f32, px: f32) -> vec2<u32> {
    let last = C.ray_count - 1u;
    let oz = hub_z + C.h0;
    if (EVR.flat_first == 0u || !(oz > 0.0)) {
        return vec2<u32>(0u, last);
    }
    let centre = f32(centre_ray());
    let lo = max(floor(centre + atan((EVR.footprint.x - px) / oz) / C.spacing) - 1.0, 0.0);
    let hi = min(ceil(centre + atan((EVR.footprint.y - px) / oz) / C.spacing) + 1.0, f32(last));
    return vec2<u32>(u32(lo), u32(hi));
}

// (delta_j, w_j) of ray j on the road: its contact within the band, else the flat road's.
fn ray_on_road(j: u32, band: vec2<u32>, hub: vec2<f32>, hub_vel: vec2<f32>, px: f32) -> vec2<f32> {
    if (j >= band.x && j <= band.y) {
        return ray_road(j, hub, hub_vel, px);
    }
    return ray_flat_or_none(j, hub, hub_vel);
}

// What the road changes in the hub's force against the flat road's (tire/rays.rs
// road_correction): over the band and its neighbours, each ray's force on the road less its
// force on flat road.
fn walk_road(hub: vec2<f32>, hub_vel: vec2<f32>, px: f32) -> vec2<f32> {
    let band = road_band(hub.y, px);
    let first = select(band.x - 1u, 0u, band.x == 0u);
    let last = min(band.y + 1u, C.ray_count - 1u);
    var road_prev = vec2<f32>(0.0, 0.0);
    var flat_prev = vec2<f32>(0.0, 0.0);
    if (first > 0u) {
        road_prev = ray_on_road(first - 1u, band, hub, hub_vel, px);
        flat_prev = ray_flat_or_none(first - 1u, hub, hub_vel);
    }
    var road_cur = ray_on_road(first, band, hub, hub_vel, px);
    var flat_cur = ray_flat_or_none(first, hub, hub_vel);
    var fx = 0.0;
    var fz = 0.0;
    for (var j = first; j <= last; j++) {
        let road_next = ray_on_road(j + 1u, band, hub, hub_vel, px);
        let flat_next = ray_flat_or_none(j + 1u, hub, hub_vel);
        let d = ray_force(road_prev, road_cur, road_next) - ray_force(flat_prev, flat_cur, flat_next);
        let ray = ray_of(j);
        fx -= d * ray.x;
        fz += d * ray.y;
        road_prev = road_cur;
        flat_prev = flat_cur;
        road_cur = road_next;
        flat_cur = flat_next;
    }
    return vec2<f32>(fx, fz);
}

// How far, m, a hub may move along x within one step from where it was at the step's start,
// for `reaches_road`: its speed against the body's frame times dt, far below (1e-4 m at
// 1 m/s and the paper's step).
const REACH_MARGIN_M: f32 = 0.01;

// Whether any right-hand side of a step could reach the road (`tire_force`'s `near`), for a
// hub at x at the step's start and the road's start at the step's stage times `road`: the
// window widened by REACH_MARGIN_M. A software adapter's chunks are budgeted by it
// (schedule.rs): the road's rays cost it far more loop iterations than the flat road.
fn reaches_road(x: f32, road: Step) -> bool {
    let first = min(min(road.road, road.road_half), road.road_next);
    let last = max(max(road.road, road.road_half), road.road_next);
    return x - first > EVR.near.x - REACH_MARGIN_M && x - last < EVR.near.y + REACH_MARGIN_M;
}

// Hub force (x, z) of the tire with the road profile's start at road_x (dynamics.rs
// tire_force): the flat road's, and with the road near what it changes.
fn tire_force(road_x: f32, hub: vec2<f32>, hub_vel: vec2<f32>) -> vec2<f32> {
    let px = hub.x - road_x;
    // Past a step's exit: the flat road's force with the hub lowered by the exit's level
    // (dynamics.rs tire_force).
    let past = px > EVR.exit_x;
    let near = px > EVR.near.x && px < EVR.near.y && !past;
    let flat_hub = select(hub, vec2<f32>(hub.x, hub.y - EVR.exit_level), past);
    var f = walk_flat(contact_half_width(flat_hub.y, 0.0), flat_hub, hub_vel);
    for (var k = once(near); k < 1u; k++) {
        f += walk_road(hub, hub_vel, px);
    }
    return f;
}

// ---------------------------------------------------------------- right-hand side

struct Aux {
    a_x: f32,
    a_z: f32,
    tire: vec2<f32>,
    ext: array<f32, 6>,
    tension: array<f32, 6>,
}

// The 17 states as vectors (dynamics.rs State): body X_a, Z_a, VX_a, VZ_a; q; theta; v_B;
// omega; s_d. Vectors instead of an array keep RK4 free of dynamic indexing.
struct St {
    body: vec4<f32>,
    q: vec3<f32>,
    th: vec3<f32>,
    vb: vec3<f32>,
    om: vec3<f32>,
    sd: f32,
}

// x + a y
fn axpy(x: St, a: f32, y: St) -> St {
    return St(x.body + a * y.body, x.q + a * y.q, x.th + a * y.th, x.vb + a * y.vb, x.om + a * y.om, x.sd + a * y.sd);
}

// x + y
fn add_states(x: St, y: St) -> St {
    return St(x.body + y.body, x.q + y.q, x.th + y.th, x.vb + y.vb, x.om + y.om, x.sd + y.sd);
}

fn zero_state() -> St {
    return St(vec4<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), 0.0);
}

// k1 + 2 (k2 + k3) + k4
fn rk4_sum(k1: St, k2: St, k3: St, k4: St) -> St {
    return St(
        k1.body + 2.0 * (k2.body + k3.body) + k4.body,
        k1.q + 2.0 * (k2.q + k3.q) + k4.q,
        k1.th + 2.0 * (k2.th + k3.th) + k4.th,
        k1.vb + 2.0 * (k2.vb + k3.vb) + k4.vb,
        k1.om + 2.0 * (k2.om + k3.om) + k4.om,
        k1.sd + 2.0 * (k2.sd + k3.sd) + k4.sd,
    );
}

fn load_state(y: array<f32, 17>) -> St {
    return St(
        vec4<f32>(y[X_A], y[Z_A], y[VX_A], y[VZ_A]),
        vec3<f32>(y[Q], y[Q + 1u], y[Q + 2u]),
        vec3<f32>(y[THETA], y[THETA + 1u], y[THETA + 2u]),
        vec3<f32>(y[V_B], y[V_B + 1u], y[V_B + 2u]),
        vec3<f32>(y[OMEGA], y[OMEGA + 1u], y[OMEGA + 2u]),
        y[S_D],
    );
}

fn store_state(y: St) -> array<f32, 17> {
    return array<f32, 17>(
        y.body.x, y.body.y, y.body.z, y.body.w,
        y.q.x, y.q.y, y.q.z,
        y.th.x, y.th.y, y.th.z,
        y.vb.x, y.vb.y, y.vb.z,
        y.om.x, y.om.y, y.om.z,
        y.sd,
    );
}

struct ElementForce {
    force: vec3<f32>,
    moment: vec3<f32>,
    extension: f32,
    tension: f32,
    s_d_rate: f32,
}

// A progressive rod's force beyond its preload for an extension e past rest (dynamics.rs
// rod_increment): k e (1 + (delta0^2 + delta0 e + e^2/3) / delta_p^2).
fn rod_increment(k: f32, delta0: f32, inv_progression2: f32, e: f32) -> f32 {
    let grow = (delta0 * delta0 + delta0 * e + e * e / 3.0) * inv_progression2;
    return k * e * (1.0 + grow);
}

fn element(
    j: u32,
    cand: ptr<function, Design>,
    rm: M3,
    body: vec3<f32>,
    q: vec3<f32>,
    v_body: vec3<f32>,
    v_b: vec3<f32>,
    omega: vec3<f32>,
    s_d: f32,
) -> ElementForce {
    let el = C.elements[j];
    let p = el.carrier.xyz;
    let rp = mul_vec(rm, p);
    let arm = p + rp;
    let disp = body - q - rp;
    let d = el.d0.xyz + disp;
    let l = norm(d);
    let e = extension(el.d0.xyz, disp, l, el.carrier.w);
    let n = d / l;
    let e_rate = dot(n, v_body - v_b - cross(omega, arm));
    var tension: f32;
    var s_d_rate = 0.0;
    if (j < RODS) {
        var spring: f32;
        if (C.progressive != 0u) {
            let ip2 = C.inv_progression2[j / 4u][j % 4u];
            spring = rod_increment((*cand).k[j], (*cand).delta0[j], ip2, e);
        } else {
            spring = (*cand).k[j] * e;
        }
        tension = el.d0.w + spring + (*cand).c[j] * e_rate;
    } else {
        let top_mount = C.top_mount_rate * (e - s_d);
        tension = top_mount - spring_force(-e);
        s_d_rate = damper_rate(top_mount);
    }
    let f = n * tension;
    return ElementForce(f, cross(arm, f), e, tension, s_d_rate);
}

fn rhs(cand: ptr<function, Design>, road_x: f32, y: St, aux: ptr<function, Aux>) -> St {
    let q = y.q;
    let th = y.th;
    let v_b = y.vb;
    let omega = y.om;
    let body = vec3<f32>(y.body.x, 0.0, y.body.y);
    let v_body = vec3<f32>(y.body.z, 0.0, y.body.w);
    let s_d = y.sd;

    let rm = rotation_minus_identity(th);

    var force = vec3<f32>(0.0);
    var moment = vec3<f32>(0.0);
    var s_d_rate = 0.0;
    for (var j = 0u; j < 6u; j++) {
        let el = element(j, cand, rm, body, q, v_body, v_b, omega, s_d);
        force += el.force;
        moment += el.moment;
        (*aux).ext[j] = el.extension;
        (*aux).tension[j] = el.tension;
        if (j == MODULE) {
            s_d_rate = el.s_d_rate;
        }
    }

    (*aux).a_x = -force.x / C.body_mass;
    (*aux).a_z = -force.z / C.body_mass - C.gravity;

    let tire = tire_force(road_x, vec2<f32>(q.x, q.z), vec2<f32>(v_b.x, v_b.z));
    (*aux).tire = tire;

    let centre = C.centre.xyz;
    let centre_w = centre + mul_vec(rm, centre);
    let weight = vec3<f32>(0.0, 0.0, -C.carrier_mass * C.gravity);
    force += vec3<f32>(tire.x, 0.0, tire.y) + weight;
    moment += cross(centre_w, weight);
    let spin_axis = vec3<f32>(rm.r0.y, 1.0 + rm.r1.y, rm.r2.y);
    moment += -cross(omega, spin_axis * EVR.spin_momentum);

    let f_eff = force - cross(omega, cross(omega, centre_w)) * C.carrier_mass;
    let omega_b = omega + tmul_vec(rm, omega);
    let i_omega_b = mul_vec(rows_m3(C.inertia_b0), omega_b);
    let i_omega = i_omega_b + mul_vec(rm, i_omega_b);
    let m_eff = moment - cross(omega, i_omega);
    let rhs_b = m_eff - cross(centre_w, f_eff);
    let rhs_body = rhs_b + tmul_vec(rm, rhs_b);
    let alpha_body = mul_vec(rows_m3(C.inertia_cm_inv), rhs_body);
    let alpha = alpha_body + mul_vec(rm, alpha_body);
    let a_b = f_eff / C.carrier_mass + cross(centre_w, alpha);

    return St(
        vec4<f32>(y.body.z, y.body.w, (*aux).a_x, (*aux).a_z),
        v_b,
        rotation_rate(th, omega),
        a_b,
        alpha,
        s_d_rate,
    );
}

// 1 + the state index of the first non-finite component of v, whose x is state `first`; 0 if
// all are finite.
fn first_nonfinite3(v: vec3<f32>, first: u32) -> u32 {
    var code = 0u;
    if (!is_finite(v.z)) {
        code = first + 3u;
    }
    if (!is_finite(v.y)) {
        code = first + 2u;
    }
    if (!is_finite(v.x)) {
        code = first + 1u;
    }
    return code;
}

// Why a sampled state counts as diverged, as a code, 0 if it does not (dynamics.rs
// divergence; outcome.rs DivergenceReason::code): the first non-finite state, a non-finite
// acceleration, an element past the extension limit, the rotation, the vertical travels.
fn divergence(y: St, aux: ptr<function, Aux>) -> u32 {
    // The first non-finite state, found without indexing the state dynamically (which makes
    // llvmpipe keep it in memory).
    var code = first_nonfinite3(y.body.xyz, 0u);
    if (code == 0u && !is_finite(y.body.w)) {
        code = 4u;
    }
    if (code == 0u) {
        code = first_nonfinite3(y.q, 4u);
    }
    if (code == 0u) {
        code = first_nonfinite3(y.th, 7u);
    }
    if (code == 0u) {
        code = first_nonfinite3(y.vb, 10u);
    }
    if (code == 0u) {
        code = first_nonfinite3(y.om, 13u);
    }
    if (code == 0u && !is_finite(y.sd)) {
        code = 17u;
    }
    if (code != 0u) {
        return code;
    }
    if (!is_finite((*aux).a_x)) {
        return 18u;
    }
    for (var j = 0u; j < 6u; j++) {
        if (!(abs((*aux).ext[j]) < C.limit_extension)) {
            return 20u + j;
        }
    }
    if (!(norm(y.th) < C.limit_rotation)) {
        return 30u;
    }
    if (!(abs(y.body.y) < C.limit_vertical)) {
        return 31u;
    }
    if (!(abs(y.q.z) < C.limit_vertical)) {
        return 32u;
    }
    return 0u;
}

// ---------------------------------------------------------------- statistics (outcome.rs)

const WELFORD_BLOCK: f32 = 100.0;

// Blocked Welford (outcome.rs): Welford inside blocks, blocks merged by Chan's formula. By
// value: naga 29's SPIR-V writer panics on a pointer to a member of a pointer argument.
fn push(w_in: Welford, x: f32) -> Welford {
    var w = w_in;
    w.block_n += 1.0;
    let delta = x - w.block_mean;
    w.block_mean += delta / w.block_n;
    w.block_m2 += delta * (x - w.block_mean);
    if (w.block_n >= WELFORD_BLOCK) {
        let n = w.n + w.block_n;
        let d = w.block_mean - w.mean;
        w.mean += d * (w.block_n / n);
        w.m2 += w.block_m2 + d * d * (w.n * w.block_n / n);
        w.n = n;
        w.block_n = 0.0;
        w.block_mean = 0.0;
        w.block_m2 = 0.0;
    }
    return w;
}

fn sample(st: ptr<function, CandidateState>, aux: ptr<function, Aux>) {
    let a_x = (*aux).a_x;
    (*st).a_x = push((*st).a_x, a_x);
    (*st).a_z = push((*st).a_z, (*aux).a_z);
    let fz = (*aux).tire.y;
    (*st).fz = push((*st).fz, fz);
    (*st).peak_a_x = max((*st).peak_a_x, abs(a_x));
    (*st).fz_min = min((*st).fz_min, fz);
    (*st).fz_max = max((*st).fz_max, fz);
    let e = (*aux).ext[MODULE];
    (*st).ext_min = min((*st).ext_min, e);
    (*st).ext_max = max((*st).ext_max, e);
    if (-e > C.bumper_gap) {
        (*st).bumper = 1u;
    }
    if (e > C.rebound_gap) {
        (*st).rebound = 1u;
    }
    for (var i = 0u; i < RODS; i++) {
        (*st).peak_tension[i] = max((*st).peak_tension[i], abs((*aux).tension[i]));
        (*st).peak_deflection[i] = max((*st).peak_deflection[i], abs((*aux).ext[i]));
    }
}

// ---------------------------------------------------------------- entry points

// Samples chunk.first_step .. chunk.end_step of the event (dynamics.rs integrate): at each
// sample the k1 evaluation gives the outputs, then one RK4 step unless it is the last sample.
@compute @workgroup_size(64)
fn bump_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= chunk.count) {
        return;
    }
    var st = states[i];
    var cand = designs[i];
    EV = cand.event;
    let steps = events[EV].steps;
    // A pair stopped short of an earlier chunk's end (mode 1) goes on from where it stopped.
    let begin = max(chunk.first_step, st.next_step);
    if (st.status != 0u || begin > steps) {
        return;
    }
    load_event(&cand);
    load_car(cand.car);
    let dt = events[EV].dt;
    // This event's rows of the step table.
    let row = EV * chunk.stride;
    let half = dt * 0.5;
    let sixth = dt / 6.0;
    // The state as base + acc (dynamics.rs integrate): increments fold into base every
    // FOLD_STEPS steps.
    var base = load_state(st.y);
    var acc = load_state(st.y_acc);
    var y = add_states(base, acc);
    var aux: Aux;
    var scratch: Aux;
    let end = min(chunk.end_step, steps + 1u);
    var next = begin;
    // Whether the last step taken could reach the road (modes 1 and 2 only).
    var reached = false;
    for (var n = begin; n < end; n++) {
        let road = step_table[row + n - chunk.first_step];
        if (chunk.mode != 0u) {
            reached = reaches_road(y.q.x, road);
            if (reached && chunk.mode == 1u) {
                atomicMin(&control[0], n);
                break;
            }
        }
        let k1 = rhs(&cand, road.road, y, &aux);
        let code = divergence(y, &aux);
        if (code != 0u) {
            st.status = code;
            st.diverged_step = n;
            break;
        }
        sample(&st, &aux);
        next = n + 1u;
        if (n == steps) {
            break;
        }
        let k2 = rhs(&cand, road.road_half, axpy(y, half, k1), &scratch);
        let k3 = rhs(&cand, road.road_half, axpy(y, half, k2), &scratch);
        let k4 = rhs(&cand, road.road_next, axpy(y, dt, k3), &scratch);
        acc = axpy(acc, sixth, rk4_sum(k1, k2, k3, k4));
        if ((n + 1u) % FOLD_STEPS == 0u) {
            base = add_states(base, acc);
            acc = zero_state();
        }
        y = add_states(base, acc);
    }
    if (chunk.mode == 2u && reached && next <= steps) {
        atomicOr(&control[1], 1u);
    }
    st.next_step = next;
    st.y = store_state(base);
    st.y_acc = store_state(acc);
    states[i] = st;
}

fn six(a: vec4<f32>, b: vec4<f32>) -> array<f32, 6> {
    return array<f32, 6>(a.x, a.y, a.z, a.w, b.x, b.y);
}

// The K&C rig in the dual basis (kc.rs DualBasis::solve): T^T K T = diag(k_1..k_5, k_c)
// + k_tz b b^T, solved by Sherman-Morrison for the three load cases.
@compute @workgroup_size(64)
fn kc_main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= chunk.count) {
        return;
    }
    let cand = designs[i];
    let kc = cars[cand.car].kc;
    var diag = array<f32, 6>(cand.k[0], cand.k[1], cand.k[2], cand.k[3], cand.k[4], cars[cand.car].body.coil_rate);
    var b = six(kc.kc_support[0], kc.kc_support[1]);
    var b_over_d: array<f32, 6>;
    var bdb = 0.0;
    for (var r = 0u; r < 6u; r++) {
        b_over_d[r] = b[r] / diag[r];
        bdb += b[r] * b_over_d[r];
    }
    let kt = kc.vertical_rate;
    let beta = kt / (1.0 + kt * bdb);
    var resp: array<f32, 9>;
    for (var case_ = 0u; case_ < 3u; case_++) {
        var load = six(kc.kc_loads[2u * case_], kc.kc_loads[2u * case_ + 1u]);
        var x: array<f32, 6>;
        var by = 0.0;
        for (var r = 0u; r < 6u; r++) {
            x[r] = load[r] / diag[r];
            by += b[r] * x[r];
        }
        for (var r = 0u; r < 6u; r++) {
            x[r] -= beta * by * b_over_d[r];
        }
        for (var row = 0u; row < 3u; row++) {
            var t = six(kc.kc_rows[2u * row], kc.kc_rows[2u * row + 1u]);
            var v = 0.0;
            for (var r = 0u; r < 6u; r++) {
                v += t[r] * x[r];
            }
            resp[case_ * 3u + row] = v;
        }
    }
    // rows: 0 q_x, 1 eps_x, 2 eps_z
    var out: KcOut;
    out.eps_z_brake = resp[2];
    out.eps_z_drive = resp[5];
    out.eps_z_corner = resp[8];
    out.eps_x_corner = resp[7];
    out.q_x_drive = resp[3];
    kc_out[i] = out;
}
