// The state, the elements' forces, the right-hand side and the divergence check
// (src/model/dynamics.rs).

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
