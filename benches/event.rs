//! One bump event on one core (f64 reference and f32), the same event on SIMD lanes (a pack of
//! candidates per instruction: f64x4 and f32x8 on AVX2, one lane on the baseline), and 1000
//! K&C evaluations; throughput in candidates per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use silentblock::backend::Precision;
use silentblock::backend::vector::{Isa, Lanes, lanes, run};
use silentblock::model::dynamics::{Candidate, ModelT};
use silentblock::model::event::simulate;
use silentblock::model::kc;
use silentblock::model::{Design, Model};
use silentblock::search::sample::uniform_log;

fn bump_event(c: &mut Criterion) {
    let m = Model::paper();
    let d = Design::baseline(&m.params.design);
    let mut g = c.benchmark_group("bump_event");
    g.throughput(Throughput::Elements(1));
    g.sample_size(20);
    let m64 = ModelT::<f64>::new(&m);
    let c64 = Candidate::<f64>::new(&m, &d);
    g.bench_function("f64", |b| b.iter(|| simulate(&m64, &c64)));
    let m32 = ModelT::<f32>::new(&m);
    let c32 = Candidate::<f32>::new(&m, &d);
    g.bench_function("f32", |b| b.iter(|| simulate(&m32, &c32)));
    g.finish();
}

/// One pack of random designs on one core: the event of `lanes` candidates at once.
fn pack<T: Lanes>(
    g: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    isa: Isa,
    name: &str,
    lanes: usize,
) {
    let m = Model::paper();
    let designs = uniform_log(&m.params.design, lanes, 1);
    let mt = ModelT::<T>::new(&m);
    let cands: Vec<_> = designs.iter().map(|d| Candidate::<T>::new(&m, d)).collect();
    g.throughput(Throughput::Elements(lanes as u64));
    g.bench_function(format!("{name}x{lanes}/{}", isa.name()), |b| {
        b.iter(|| {
            run::<T>(isa, &mt, &cands, &mut |_, o| {
                std::hint::black_box(o);
            })
        })
    });
}

fn bump_event_lanes(c: &mut Criterion) {
    let mut g = c.benchmark_group("bump_event_lanes");
    g.sample_size(20);
    let mut isas = vec![Isa::Baseline];
    if Isa::detect() == Isa::Avx2 {
        isas.push(Isa::Avx2);
    }
    for isa in isas {
        pack::<f64>(&mut g, isa, "f64", lanes(Precision::F64, isa));
        pack::<f32>(&mut g, isa, "f32", lanes(Precision::F32, isa));
    }
    g.finish();
}

fn kc_1000(c: &mut Criterion) {
    let m = Model::paper();
    let designs = uniform_log(&m.params.design, 1000, 1);
    let basis = m.basis.clone();
    let mut g = c.benchmark_group("kc_1000");
    g.throughput(Throughput::Elements(1000));
    g.bench_function("cholesky_f64", |b| {
        b.iter(|| {
            designs
                .iter()
                .map(|d| kc::evaluate(&m, d).r1.residual)
                .sum::<f64>()
        })
    });
    g.bench_function("dual_basis_f64", |b| {
        b.iter(|| {
            designs
                .iter()
                .map(|d| basis.solve::<f64>(d.k())[0])
                .sum::<f64>()
        })
    });
    g.finish();
}

criterion_group!(benches, bump_event, bump_event_lanes, kc_1000);
criterion_main!(benches);
