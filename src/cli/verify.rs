//! `silentblock verify`: the GPU kernel (f32) against the CPU reference (f64) and against the
//! same code on the CPU in f32, which separates rounding from translation errors; on the
//! scenario's one event or on each event of its `[[events]]`.

use serde_json::json;

use super::{CliError, Inputs, bars};
use crate::backend::{
    AdapterPolicy, Backend, BackendChoice, CpuBackend, GpuBackend, Precision, VectorBackend,
};
use crate::model::{Design, Model};
use crate::run::row::{CriteriaRow, ResultRow, Source};
use crate::run::verify::{Agreement, KC_ABS_TOL_DEG, R4, R4_REL_TOL, agreement, verify};
use crate::search::sample::uniform_log;

/// The backend under test, opened once for every event.
enum Tested {
    Gpu(Box<GpuBackend>, String),
    Lanes(VectorBackend, Precision),
}

/// One event's comparison: its JSON object, its agreement and what failed where it fails.
struct Checked {
    json: serde_json::Value,
    agreement: Agreement,
    what: String,
}

/// Compares the backend of `choice` with the reference on `n` random designs of the scenario's
/// box, on the file's one event or on each event of its `[[events]]`; fails where any event
/// fails.
pub(super) fn run(
    inputs: &Inputs,
    n: usize,
    seed: u64,
    choice: BackendChoice,
) -> Result<(), CliError> {
    let mut designs = uniform_log(&inputs.model.params.design, n, seed);
    if inputs.model.progressive() {
        // Progression is strongest at the box's corners (the soft one's bushings sit 4 to
        // 5 mm deep at rest): they are checked beside the random designs.
        designs.extend(corners(&inputs.model.params.design));
    }
    let mut tested = match choice {
        BackendChoice::Cpu => lanes_backend(Precision::F64),
        BackendChoice::CpuF32 => lanes_backend(Precision::F32),
        BackendChoice::CpuReference => {
            return Err(CliError::Input(
                "--backend cpu-reference: the reference is what verify compares against; \
                 give gpu, cpu or cpu-f32"
                    .into(),
            ));
        }
        BackendChoice::Gpu | BackendChoice::Auto => {
            let gpu = GpuBackend::new(AdapterPolicy::AnyAdapter)
                .map_err(|e| CliError::Failed(format!("verify needs a GPU adapter: {e}")))?;
            let device = gpu.ctx.describe();
            eprintln!("backend: {}", gpu.describe());
            Tested::Gpu(Box::new(gpu), device)
        }
    };
    if inputs.events.is_empty() {
        let c = check(inputs, &inputs.model, &designs, seed, &mut tested)?;
        if inputs.json {
            inputs.print_json(&c.json);
        }
        return verdict(&c.agreement, &c.what);
    }
    let mut objects = Vec::new();
    let mut failed = Vec::new();
    for (i, e) in inputs.events.iter().enumerate() {
        if !inputs.json {
            if i > 0 {
                println!();
            }
            println!("event {:?} ({} of {})", e.name, i + 1, inputs.events.len());
        }
        let c = check(inputs, &e.model, &designs, seed, &mut tested)?;
        let mut object = serde_json::Map::new();
        object.insert("name".into(), json!(e.name));
        if let serde_json::Value::Object(fields) = c.json {
            object.extend(fields);
        }
        objects.push(serde_json::Value::Object(object));
        if let Err(CliError::Failed(why)) = verdict(&c.agreement, &c.what) {
            failed.push(format!("event {:?}: {why}", e.name));
        }
    }
    if inputs.json {
        inputs.print_json(&json!({
            "n": n,
            "seed": seed,
            "events": objects,
            "failed_events": failed.len(),
            "pass": failed.is_empty(),
        }));
    } else {
        println!();
        println!(
            "{} of {} events pass",
            inputs.events.len() - failed.len(),
            inputs.events.len()
        );
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(CliError::Failed(failed.join("\n")))
    }
}

/// The 2^5 corners of the design box, every rod at its lower or its upper bound.
fn corners(space: &crate::model::params::DesignSpace) -> Vec<Design> {
    (0..CORNERS)
        .map(|bits| Design::unchecked(std::array::from_fn(|i| space.bounds[(bits >> i) & 1])))
        .collect()
}

/// What the `n` designs of `model` are, for the tables' heads: random ones (seed `seed`)
/// and, with progression, the box's corners past them.
fn described(model: &Model, n: usize, seed: u64) -> String {
    if model.progressive() {
        format!(
            "{} random designs (seed {seed}) and the box's {CORNERS} corners",
            n - CORNERS
        )
    } else {
        format!("{n} random designs (seed {seed})")
    }
}

/// The design box's corners.
const CORNERS: usize = 1 << 5;

fn lanes_backend(precision: Precision) -> Tested {
    let vector = VectorBackend::new(precision);
    eprintln!("backend: {} in {}", vector.describe(), vector.pack());
    Tested::Lanes(vector, precision)
}

/// One event's comparison on `tested`; prints its table unless `--json`.
fn check(
    inputs: &Inputs,
    model: &Model,
    designs: &[Design],
    seed: u64,
    tested: &mut Tested,
) -> Result<Checked, CliError> {
    match tested {
        Tested::Gpu(gpu, device) => kernel(inputs, model, designs, seed, gpu, device),
        Tested::Lanes(vector, precision) => lanes(inputs, model, designs, seed, vector, *precision),
    }
}

/// `verify --backend gpu`: the kernel against the reference and against the CPU's f32.
fn kernel(
    inputs: &Inputs,
    model: &Model,
    designs: &[Design],
    seed: u64,
    gpu: &mut GpuBackend,
    device: &str,
) -> Result<Checked, CliError> {
    let n = designs.len();
    let v = verify(model, designs, gpu, &bars).map_err(|e| CliError::Failed(e.to_string()))?;
    let a = &v.gpu_vs_cpu_f64;
    let pass = a.passes();
    let mut object = serde_json::Value::Null;
    if inputs.json {
        let brief = |a: &Agreement| {
            json!({
                "r4_max_rel_err": a.r4_max_rel_err,
                "r4_p99_rel_err": a.r4_p99_rel_err,
                "kc_max_abs_err_deg": a.kc_max(),
                "status_mismatches": a.status_mismatches,
                "outputs": a.outputs,
            })
        };
        let worst = a.worst_r4.map(|i| {
            json!({
                "index": i,
                "gpu": v.gpu[i].to_json(),
                "cpu_f64": v.cpu_f64[i].to_json(),
                "cpu_f32": v.cpu_f32[i].to_json(),
            })
        });
        object = json!({
            "device": device,
            "n": n,
            "seed": seed,
            "compared": a.compared,
            "r4_max_rel_err": a.r4_max_rel_err,
            "r4_p99_rel_err": a.r4_p99_rel_err,
            "kc_max_abs_err_deg": a.kc_max(),
            (kc_by_criterion_key()): a.kc_max_abs_err_deg,
            "outputs": a.outputs,
            "status_mismatches": a.status_mismatches,
            "diverged": a.diverged,
            "worst_r4": worst,
            "gpu_vs_cpu_f32": brief(&v.gpu_vs_cpu_f32),
            "cpu_f32_vs_cpu_f64": brief(&v.cpu_f32_vs_cpu_f64),
            "tolerance": {(format!("{R4}_rel")): R4_REL_TOL, "kc_abs_deg": KC_ABS_TOL_DEG},
            "failures": a.failures,
            "failure_messages": a.failures.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
            "pass": pass,
        });
    } else {
        println!(
            "{} across the box, device {device}",
            described(model, n, seed)
        );
        println!(
            "{:<34} {:>14} {:>14} {:>14} {:>14}",
            "output (gpu f32 vs cpu f64)", "max err", "p99 err", "vs cpu f32", "f32 vs f64"
        );
        for (k, o) in a.outputs.iter().enumerate() {
            let other = |b: &Agreement| b.outputs.get(k).map_or(f64::NAN, |x| x.max);
            println!(
                "{:<34} {:>14.3e} {:>14.3e} {:>14.3e} {:>14.3e}",
                o.name,
                o.max,
                o.p99,
                other(&v.gpu_vs_cpu_f32),
                other(&v.cpu_f32_vs_cpu_f64)
            );
        }
        print_verdict(a, n);
    }
    Ok(Checked {
        json: object,
        agreement: v.gpu_vs_cpu_f64,
        what: "verification failed".into(),
    })
}

/// `verify --backend cpu|cpu-f32`: the vector backend's lanes against the scalar reference,
/// with the same tolerances and failures as the GPU's check.
fn lanes(
    inputs: &Inputs,
    model: &Model,
    designs: &[Design],
    seed: u64,
    vector: &mut VectorBackend,
    precision: Precision,
) -> Result<Checked, CliError> {
    let n = designs.len();
    let space = &model.params.design;
    let run = |b: &mut dyn Backend, label: &str| {
        b.evaluate(model, designs, &*bars(label))
            .map(|e| ResultRow::batch(&e, space, &Source::of(b)))
            .map_err(|e| CliError::Failed(e.to_string()))
    };
    let test = run(vector, &format!("vector {}", precision.name()))?;
    let reference = run(&mut CpuBackend::new(Precision::F64), "reference f64")?;
    let a = agreement(&test, &reference);
    let pass = a.passes();
    let what = format!("cpu {} lanes vs cpu f64 reference", vector.pack());
    let mut object = serde_json::Value::Null;
    if inputs.json {
        object = json!({
            "backend": vector.describe(),
            "pack": vector.pack(),
            "n": n,
            "seed": seed,
            "compared": a.compared,
            "r4_max_rel_err": a.r4_max_rel_err,
            "r4_p99_rel_err": a.r4_p99_rel_err,
            "kc_max_abs_err_deg": a.kc_max(),
            "outputs": a.outputs,
            "status_mismatches": a.status_mismatches,
            "diverged": a.diverged,
            "tolerance": {(format!("{R4}_rel")): R4_REL_TOL, "kc_abs_deg": KC_ABS_TOL_DEG},
            "failure_messages": a.failures.iter().map(|f| f.to_string()).collect::<Vec<_>>(),
            "pass": pass,
        });
    } else {
        println!("{} across the box: {what}", described(model, n, seed));
        println!("{:<34} {:>14} {:>14}", "output", "max err", "p99 err");
        for o in &a.outputs {
            println!("{:<34} {:>14.3e} {:>14.3e}", o.name, o.max, o.p99);
        }
        print_verdict(&a, n);
    }
    Ok(Checked {
        json: object,
        agreement: a,
        what: format!("verification failed ({what})"),
    })
}

/// The key of the K&C angles' errors, one per criterion: `kc_max_abs_err_deg_r1_r2_r3_r5`.
fn kc_by_criterion_key() -> String {
    let names: Vec<&str> = CriteriaRow::criteria().map(|c| c.name()).collect();
    format!("kc_max_abs_err_deg_{}", names.join("_"))
}

/// The tolerances, the counts, each failure and PASS or FAIL, after a comparison's table.
fn print_verdict(a: &Agreement, n: usize) {
    println!(
        "tolerances: {R4} {R4_REL_TOL:e} relative, K&C angles {KC_ABS_TOL_DEG:e} deg (others \
         relative, reported only)"
    );
    println!(
        "compared {} of {n}; diverged in both {}; no car in both {}; status mismatches {}",
        a.compared, a.diverged, a.no_car, a.status_mismatches
    );
    for f in &a.failures {
        println!("FAIL: {f}");
    }
    println!("{}", if a.passes() { "PASS" } else { "FAIL" });
}

/// Ok where the comparison passes, else the failure with every reason after `what`.
fn verdict(a: &Agreement, what: &str) -> Result<(), CliError> {
    if a.passes() {
        Ok(())
    } else {
        let why: Vec<String> = a.failures.iter().map(|f| f.to_string()).collect();
        Err(CliError::Failed(format!("{what}: {}", why.join("; "))))
    }
}
