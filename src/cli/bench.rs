//! `silentblock bench`: throughput in candidates per second, ratios measured in one run.

use super::{CliError, Inputs, bars};
use crate::backend::{Backend, BackendChoice, GpuBackend};
use crate::run::bench::{
    GpuVsCpu, SLICE, ThreadScaling, VectorScaling, cpu_thread_scaling, cpu_vector_scaling,
    gpu_vs_cpu,
};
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
    let json = |v: &dyn erased::Json| inputs.print_json(&v.json());
    if model.progressive() {
        return progression(inputs, &designs, choice, rounds);
    }
    if !inputs.events.is_empty() {
        return events(inputs, &designs, choice, rounds);
    }
    if matches!(choice, BackendChoice::Cpu | BackendChoice::CpuF32) {
        eprintln!(
            "backend: cpu, vector (f64 and f32 lanes) against the scalar reference, {} threads",
            rayon::current_num_threads()
        );
        let s = cpu_vector_scaling(model, &designs, rounds, &bars).map_err(fail)?;
        if inputs.json {
            json(&s);
        } else {
            print_vector(&s, n, rounds);
        }
        return Ok(());
    }
    let Some(policy) = choice.adapter_policy() else {
        eprintln!(
            "backend: cpu (rayon, f64, {} threads)",
            rayon::current_num_threads()
        );
        let s = cpu_thread_scaling(model, &designs, rounds, &bars).map_err(fail)?;
        if inputs.json {
            json(&s);
        } else {
            print_threads(&s, n, rounds);
        }
        return Ok(());
    };
    let mut gpu = GpuBackend::new(policy).map_err(|e| CliError::Failed(format!("bench: {e}")))?;
    eprintln!(
        "backend: {} against cpu (rayon, f64, {} threads)",
        gpu.describe(),
        rayon::current_num_threads()
    );
    let g = gpu_vs_cpu(model, &designs, &mut gpu, &bars).map_err(fail)?;
    if inputs.json {
        json(&g);
    } else {
        print_gpu(&g, n);
    }
    Ok(())
}

/// The vector backend's rates against the reference's, for people.
fn print_vector(s: &VectorScaling, n: usize, rounds: usize) {
    println!(
        "cpu, {n} designs, {rounds} rounds, lanes in {}; rates and ratios: the median \
         over slices of {SLICE} designs, which every path runs in turn",
        s.isa
    );
    println!(
        "reference f64, 1 thread     {:>10.1} candidates/s",
        s.reference_candidates_per_s_1_thread
    );
    println!(
        "vector f64x{}, 1 thread      {:>10.1} candidates/s   x{:.2} the reference",
        s.lanes_f64, s.vector_f64_candidates_per_s_1_thread, s.vector_f64_ratio
    );
    println!(
        "vector f32x{}, 1 thread      {:>10.1} candidates/s   x{:.2} the reference",
        s.lanes_f32, s.vector_f32_candidates_per_s_1_thread, s.vector_f32_ratio
    );
    println!(
        "vector f64x{}, {} threads     {:>10.1} candidates/s   x{:.3} one thread",
        s.lanes_f64, s.scaling.threads, s.scaling.candidates_per_s_all_threads, s.scaling.ratio
    );
    println!(
        "vector f64 equals the reference for {} of {n} designs (largest relative \
         difference {:.1e}); f32 lanes {} verify's tolerances",
        s.vector_f64_bitwise_equal,
        s.vector_f64_max_rel_diff,
        if s.vector_f32_agrees {
            "within"
        } else {
            "OUTSIDE"
        }
    );
}

/// The reference's rate on one thread and on all, for people.
fn print_threads(s: &ThreadScaling, n: usize, rounds: usize) {
    println!(
        "cpu f64 reference, {n} designs, {rounds} rounds; rates and ratio: the median \
         over slices of {SLICE} designs, which both run in turn"
    );
    println!(
        "1 thread     {:>12.1} candidates/s",
        s.candidates_per_s_1_thread
    );
    println!(
        "{} threads    {:>12.1} candidates/s",
        s.threads, s.candidates_per_s_all_threads
    );
    println!("ratio        {:>12.3}", s.ratio);
}

/// The GPU's rate against the CPU reference's, and their agreement, for people.
fn print_gpu(g: &GpuVsCpu, n: usize) {
    println!("{n} designs, full bump event and K&C each");
    println!(
        "gpu  {:>12.1} candidates/s   {}",
        g.gpu_candidates_per_s, g.device
    );
    println!(
        "cpu  {:>12.1} candidates/s   f64 reference, {} threads",
        g.cpu_candidates_per_s, g.cpu_threads
    );
    println!("ratio gpu/cpu {:.3}", g.ratio);
    let b = &g.gpu_batch;
    println!(
        "gpu batch {:.3} s, {} pairs, {} car records ({} ray tables), {} submissions: cars \
         derived {:.3} s, tables and pairs uploaded {:.3} s ({:.2} % of the batch)",
        b.total_s,
        b.pairs,
        b.records,
        b.ray_tables,
        b.submissions,
        b.cars_s,
        b.upload_s,
        100.0 * (b.cars_s + b.upload_s) / b.total_s.max(1e-12)
    );
    println!(
        "agreement: r4 max rel err {:.2e}, K&C max abs err {:.2e} deg ({})",
        g.r4_max_rel_err,
        g.kc_max_abs_err_deg,
        if g.agree {
            "within tolerance"
        } else {
            "OUTSIDE tolerance"
        }
    );
}

mod erased {
    /// Anything the command prints as its one JSON object.
    pub trait Json {
        fn json(&self) -> serde_json::Value;
    }
    impl<T: serde::Serialize> Json for T {
        fn json(&self) -> serde_json::Value {
            serde_json::to_value(self).expect("serializes")
        }
    }
}

/// `bench` with a scenario that lists `[[events]]`: the pairs of designs x events as one
/// batch against one batch per event and against the first event alone, on one backend.
fn events(
    inputs: &Inputs,
    designs: &[crate::model::Design],
    choice: BackendChoice,
    rounds: usize,
) -> Result<(), CliError> {
    use crate::run::bench::events_throughput;
    let mut backend = select(choice)?;
    let models: Vec<&crate::model::Model> = inputs.events.iter().map(|e| &e.model).collect();
    eprintln!(
        "backend: {}, {} events, {} threads",
        backend.describe(),
        models.len(),
        rayon::current_num_threads()
    );
    let s = events_throughput(&models, designs, rounds, backend.as_mut(), &bars)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    if inputs.json {
        inputs.print_json(&serde_json::to_value(&s).expect("a report serializes"));
        return Ok(());
    }
    println!(
        "{}: {} events, {} pairs in slices of {} designs x {} events = {} pairs, {rounds} rounds; \
         rates and ratios: the median over the slices, which every path runs in turn",
        s.backend, s.events, s.pairs, s.designs_per_slice, s.events, s.pairs_per_slice
    );
    println!(
        "one batch of pairs      {:>10.1} pairs/s",
        s.pairs_per_s_one_batch
    );
    println!(
        "one batch per event     {:>10.1} pairs/s   one batch x{:.3}",
        s.pairs_per_s_by_event, s.one_batch_over_by_event
    );
    println!(
        "first event alone       {:>10.1} designs/s one batch x{:.3} per step (the events' steps x{:.3} the first's)",
        s.candidates_per_s_first_event_alone, s.one_batch_over_first_event_alone, s.steps_ratio
    );
    println!(
        "the one batch gives every pair its event's own evaluation: {}",
        if s.bitwise_equal {
            "bit for bit"
        } else {
            "NOT bit for bit"
        }
    );
    if !s.bitwise_equal {
        return Err(CliError::Failed(
            "bench: the batch of pairs differs from the events' own batches".into(),
        ));
    }
    Ok(())
}

/// With progressive bushings (MODEL.md 1.3): each event on its progressive model against its
/// linear twin, on the chosen backend.
fn progression(
    inputs: &Inputs,
    designs: &[crate::model::Design],
    choice: BackendChoice,
    rounds: usize,
) -> Result<(), CliError> {
    use crate::model::Model;
    use crate::run::bench::progression_cost;
    let mut backend = select(choice)?;
    let studied: Vec<(&str, &Model)> = if inputs.events.is_empty() {
        vec![("event", &inputs.model)]
    } else {
        inputs
            .events
            .iter()
            .map(|e| (e.name.as_str(), &e.model))
            .collect()
    };
    let twins: Vec<Model> = studied
        .iter()
        .map(|(_, m)| {
            let mut p = m.params.clone();
            p.bushings.progression = None;
            Model::new(p).map_err(|e| CliError::Failed(format!("bench: the linear twin: {e}")))
        })
        .collect::<Result<_, _>>()?;
    let events: Vec<(&str, &Model, &Model)> = studied
        .iter()
        .zip(&twins)
        .map(|(&(n, m), t)| (n, m, t))
        .collect();
    eprintln!(
        "backend: {}, progressive bushings against linear ones on {} events, {} threads",
        backend.describe(),
        events.len(),
        rayon::current_num_threads()
    );
    let rows = progression_cost(&events, designs, rounds, backend.as_mut(), &bars)
        .map_err(|e| CliError::Failed(e.to_string()))?;
    if inputs.json {
        let v = serde_json::json!({ "backend": backend.describe(), "designs": designs.len(), "rounds": rounds, "events": rows });
        inputs.print_json(&v);
        return Ok(());
    }
    println!(
        "{}: {} designs, {rounds} rounds; rates and ratios: the median over slices of {SLICE} \
         designs, which both models run in turn",
        backend.describe(),
        designs.len()
    );
    println!(
        "{:<24} {:>14} {:>14} {:>12} {:>16}",
        "event", "linear /s", "progressive /s", "time ratio", "K&C Newton share"
    );
    for r in &rows {
        println!(
            "{:<24} {:>14.1} {:>14.1} {:>11.3}x {:>15.2}%",
            r.event,
            r.linear_candidates_per_s,
            r.progressive_candidates_per_s,
            r.progressive_over_linear,
            100.0 * r.kc_newton_share
        );
    }
    println!(
        "(the share: the K&C rig's Newton at the load alone, f64 on every thread, over the \
         progressive evaluation, which includes it)"
    );
    Ok(())
}

/// The backend of `choice` for a bench.
fn select(choice: BackendChoice) -> Result<Box<dyn crate::backend::Backend>, CliError> {
    crate::backend::select(choice).map_err(|e| CliError::Failed(format!("bench: {e}")))
}
