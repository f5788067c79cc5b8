// silentblock kernel: the bump event (MODEL.md section 4) and the K&C rig (section 3), one
// candidate per invocation, in f32. It follows src/model/dynamics.rs, src/model/road.rs and
// src/model/tire/ function by function; the structs match src/backend/gpu/layout.rs (checked
// by a naga test).
//
// The module is the concatenation of layout.wgsl, kinematics.wgsl, tire.wgsl, rhs.wgsl and
// this file (src/backend/gpu/context.rs SHADER), one concern each; this one holds the
// statistics and the entry points.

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
