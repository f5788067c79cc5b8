// Small linear algebra, the carrier's rotation and the module's spring and damper
// (src/model/dynamics.rs, dynamics/rotation.rs).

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
