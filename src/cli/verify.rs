//! `silentblock verify`: the GPU kernel (f32) against the CPU reference (f64) and against the
//! same code on the CPU in f32, which separates rounding from translation errors.

use serde_json::json;

use super::{Bar, CliError, Inputs};
use crate::backend::gpu::{AdapterPolicy, GpuBackend};
use crate::backend::{Backend, CpuBackend, Precision};
use crate::run::verify::{Agreement, KC_ABS_TOL_DEG, R4_REL_TOL, agreement};
use crate::search::sample::uniform_log;

pub(super) fn run(inputs: &Inputs, n: usize, seed: u64) -> Result<(), CliError> {
    let model = &inputs.model;
    let designs = uniform_log(&model.params.design, n, seed);
    let mut gpu = GpuBackend::new(AdapterPolicy::AnyAdapter)
        .map_err(|e| CliError::Failed(format!("verify needs a GPU adapter: {e}")))?;
    let device = gpu.ctx.describe();
    eprintln!("backend: {}", gpu.describe());
    let fail = |e: crate::backend::BackendError| CliError::Failed(e.to_string());
    let g = gpu
        .evaluate(model, &designs, &Bar::new("gpu f32"))
        .map_err(fail)?;
    let c64 = CpuBackend::new(Precision::F64)
        .evaluate(model, &designs, &Bar::new("cpu f64"))
        .map_err(fail)?;
    let c32 = CpuBackend::new(Precision::F32)
        .evaluate(model, &designs, &Bar::new("cpu f32"))
        .map_err(fail)?;
    let vs64 = agreement(&g, &c64);
    let vs32 = agreement(&g, &c32);
    let f32_vs_64 = agreement(&c32, &c64);
    let pass = vs64.passes();
    if inputs.json {
        let brief = |a: &Agreement| {
            json!({
                "r4_max_rel_err": a.r4_max_rel_err,
                "r4_p99_rel_err": a.r4_p99_rel_err,
                "kc_max_abs_err_deg": a.kc_max(),
                "status_mismatches": a.status_mismatches,
            })
        };
        inputs.print_json(&json!({
            "device": device,
            "n": n,
            "seed": seed,
            "r4_max_rel_err": vs64.r4_max_rel_err,
            "r4_p99_rel_err": vs64.r4_p99_rel_err,
            "kc_max_abs_err_deg": vs64.kc_max(),
            "kc_max_abs_err_deg_r1_r2_r3_r5": vs64.kc_max_abs_err_deg,
            "outputs": vs64.outputs,
            "status_mismatches": vs64.status_mismatches,
            "diverged": n - vs64.compared - vs64.status_mismatches,
            "gpu_vs_cpu_f32": brief(&vs32),
            "cpu_f32_vs_cpu_f64": brief(&f32_vs_64),
            "tolerance": {"r4_rel": R4_REL_TOL, "kc_abs_deg": KC_ABS_TOL_DEG},
            "pass": pass,
        }));
    } else {
        println!("{n} random designs (seed {seed}) across the box, device {device}");
        println!(
            "{:<28} {:>14} {:>14}",
            "gpu f32 vs cpu f64", "max rel err", "p99 rel err"
        );
        println!(
            "{:<28} {:>14.3e} {:>14.3e}   (tolerance {R4_REL_TOL:e})",
            "r4", vs64.r4_max_rel_err, vs64.r4_p99_rel_err
        );
        for o in &vs64.outputs {
            println!("{:<28} {:>14.3e} {:>14.3e}", o.name, o.max, o.p99);
        }
        println!(
            "K&C angles max abs err (deg): r1 {:.2e}, r2 {:.2e}, r3 {:.2e}, r5 {:.2e} (tolerance {KC_ABS_TOL_DEG:e})",
            vs64.kc_max_abs_err_deg[0],
            vs64.kc_max_abs_err_deg[1],
            vs64.kc_max_abs_err_deg[2],
            vs64.kc_max_abs_err_deg[3]
        );
        println!(
            "gpu f32 vs cpu f32: r4 max {:.3e}, p99 {:.3e}; cpu f32 vs cpu f64: r4 max {:.3e}, p99 {:.3e}",
            vs32.r4_max_rel_err,
            vs32.r4_p99_rel_err,
            f32_vs_64.r4_max_rel_err,
            f32_vs_64.r4_p99_rel_err
        );
        println!(
            "status mismatches: {}; {}",
            vs64.status_mismatches,
            if pass { "PASS" } else { "FAIL" }
        );
    }
    if pass {
        Ok(())
    } else {
        Err(CliError::Failed(format!(
            "verification failed: r4 max rel err {:.3e} (tolerance {R4_REL_TOL:e}), K&C max abs err {:.3e} deg (tolerance {KC_ABS_TOL_DEG:e}), {} status mismatches",
            vs64.r4_max_rel_err,
            vs64.kc_max(),
            vs64.status_mismatches
        )))
    }
}
