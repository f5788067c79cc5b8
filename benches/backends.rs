//! The GPU backend beside the CPU ones (the scalar reference and the f64 and f32 lanes) at
//! batch sizes 256, 4096 and 65536, throughput in
//! candidates per second (each a bump event plus the K&C criteria).
//!
//! A full event is 10,000 steps; to keep a run of this bench in minutes on a software adapter
//! the event is shortened to SILENTBLOCK_BENCH_STEPS steps (default 1000: 0.1 s, through the
//! bump). SILENTBLOCK_BENCH_SIZES overrides the batch sizes; by default the CPU and software
//! adapters stop at 4096 (65536 events would take them tens of minutes per sample).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use silentblock::backend::gpu::{AdapterPolicy, GpuBackend};
use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision, VectorBackend};
use silentblock::model::{Model, Params};
use silentblock::search::sample::uniform_log;

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn sizes(big: bool) -> Vec<usize> {
    match std::env::var("SILENTBLOCK_BENCH_SIZES") {
        Ok(v) => v.split(',').filter_map(|s| s.trim().parse().ok()).collect(),
        Err(_) if big => vec![256, 4096, 65536],
        Err(_) => vec![256, 4096],
    }
}

fn backends(c: &mut Criterion) {
    let mut p = Params::default();
    p.event.steps = env_or("SILENTBLOCK_BENCH_STEPS", 1000u32);
    let m = Model::new(p).unwrap();
    let mut g = c.benchmark_group(format!("backend_{}_steps", m.params.event.steps));
    g.sample_size(10);
    match GpuBackend::new(AdapterPolicy::AnyAdapter) {
        Ok(mut gpu) => {
            eprintln!("gpu: {}", gpu.describe());
            for n in sizes(!gpu.ctx.is_software()) {
                let designs = uniform_log(&m.params.design, n, 1);
                g.throughput(Throughput::Elements(n as u64));
                g.bench_function(format!("gpu/{n}"), |b| {
                    b.iter(|| gpu.evaluate(&m, &designs, &NoProgress).unwrap())
                });
            }
        }
        Err(e) => eprintln!("no GPU adapter, GPU benches skipped: {e}"),
    }
    let mut cpus: Vec<(&str, Box<dyn Backend>)> = vec![
        (
            "cpu_reference_f64",
            Box::new(CpuBackend::new(Precision::F64)),
        ),
        ("cpu_f64x4", Box::new(VectorBackend::new(Precision::F64))),
        ("cpu_f32x8", Box::new(VectorBackend::new(Precision::F32))),
    ];
    for (name, cpu) in &mut cpus {
        for n in sizes(false) {
            let designs = uniform_log(&m.params.design, n, 1);
            g.throughput(Throughput::Elements(n as u64));
            g.bench_function(format!("{name}/{n}"), |b| {
                b.iter(|| cpu.evaluate(&m, &designs, &NoProgress).unwrap())
            });
        }
    }
    g.finish();
}

criterion_group!(benches, backends);
criterion_main!(benches);
