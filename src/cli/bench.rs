//! `silentblock bench`: throughput in candidates per second, ratios measured in one run.

use serde_json::json;

use super::{Bar, CliError, Inputs};
use crate::backend::gpu::{AdapterPolicy, GpuBackend};
use crate::backend::{Backend, BackendChoice, CpuBackend, NoProgress, Precision};
use crate::run::timed;
use crate::run::verify::agreement;
use crate::search::sample::uniform_log;

pub(super) fn run(
    inputs: &Inputs,
    n: usize,
    seed: u64,
    choice: BackendChoice,
    rounds: usize,
) -> Result<(), CliError> {
    if n == 0 {
        return Err(CliError::Input("--n: must be at least 1".into()));
    }
    if rounds == 0 {
        return Err(CliError::Input("--rounds: must be at least 1".into()));
    }
    let model = &inputs.model;
    let designs = uniform_log(&model.params.design, n, seed);
    let fail = |e: crate::backend::BackendError| CliError::Failed(e.to_string());
    let mut cpu = CpuBackend::new(Precision::F64);
    let threads = rayon::current_num_threads();
    if choice == BackendChoice::Cpu {
        eprintln!("backend: {}", cpu.describe());
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .map_err(|e| CliError::Failed(e.to_string()))?;
        // Rounds alternate so that load from elsewhere on a shared machine hits both alike;
        // the best round of each counts.
        let (mut one, mut all) = (0.0f64, 0.0f64);
        for round in 1..=rounds {
            let label = format!("1 thread {round}/{rounds}");
            let r = pool
                .install(|| timed(&mut cpu, model, &designs, &Bar::new(&label)))
                .map_err(fail)?;
            one = one.max(r.candidates_per_s);
            let label = format!("{threads} threads {round}/{rounds}");
            let r = timed(&mut cpu, model, &designs, &Bar::new(&label)).map_err(fail)?;
            all = all.max(r.candidates_per_s);
        }
        let ratio = all / one;
        if inputs.json {
            inputs.print_json(&json!({
                "backend": "cpu",
                "n": n,
                "threads": threads,
                "candidates_per_s_1_thread": one,
                "candidates_per_s_all_threads": all,
                "rounds": rounds,
                "ratio": ratio,
            }));
        } else {
            println!("cpu f64 reference, {n} designs, best of {rounds} alternating rounds");
            println!("1 thread     {one:>12.1} candidates/s");
            println!("{threads} threads    {all:>12.1} candidates/s");
            println!("ratio        {ratio:>12.3}");
        }
        return Ok(());
    }
    let policy = if choice == BackendChoice::Auto {
        AdapterPolicy::HardwareOnly
    } else {
        AdapterPolicy::AnyAdapter
    };
    let mut gpu = GpuBackend::new(policy).map_err(|e| CliError::Failed(format!("bench: {e}")))?;
    let device = gpu.ctx.describe();
    eprintln!("backend: {} against {}", gpu.describe(), cpu.describe());
    // Warm the buffers and the chunk size on one design before timing.
    gpu.evaluate(model, &designs[..1], &NoProgress)
        .map_err(fail)?;
    let g = timed(&mut gpu, model, &designs, &Bar::new("gpu")).map_err(fail)?;
    let c = timed(&mut cpu, model, &designs, &Bar::new("cpu")).map_err(fail)?;
    let ratio = g.candidates_per_s / c.candidates_per_s;
    let agree = agreement(&g.evaluations, &c.evaluations);
    if inputs.json {
        inputs.print_json(&json!({
            "device": device,
            "device_type": format!("{:?}", gpu.ctx.info.device_type),
            "n": n,
            "gpu_candidates_per_s": g.candidates_per_s,
            "cpu_candidates_per_s": c.candidates_per_s,
            "ratio": ratio,
            "cpu_threads": threads,
            "r4_max_rel_err": agree.r4_max_rel_err,
            "kc_max_abs_err_deg": agree.kc_max(),
            "agree": agree.passes(),
        }));
    } else {
        println!("{n} designs, full bump event and K&C each");
        println!("gpu  {:>12.1} candidates/s   {device}", g.candidates_per_s);
        println!(
            "cpu  {:>12.1} candidates/s   f64 reference, {threads} threads",
            c.candidates_per_s
        );
        println!("ratio gpu/cpu {ratio:.3}");
        println!(
            "agreement: r4 max rel err {:.2e}, K&C max abs err {:.2e} deg ({})",
            agree.r4_max_rel_err,
            agree.kc_max(),
            if agree.passes() {
                "within tolerance"
            } else {
                "OUTSIDE tolerance"
            }
        );
    }
    Ok(())
}
