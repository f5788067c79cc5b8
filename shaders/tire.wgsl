// The tire on the road: the contact patch, the road table's hits and the ray walks
// (src/model/tire/, src/model/road.rs).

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
