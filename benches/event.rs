//! One bump event on one core (f64 reference and f32), and 1000 K&C evaluations; throughput
//! in candidates per second.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use silentblock::model::dynamics::{Candidate, ModelT};
use silentblock::model::event::simulate;
use silentblock::model::kc::{self, DualBasis};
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

fn kc_1000(c: &mut Criterion) {
    let m = Model::paper();
    let designs = uniform_log(&m.params.design, 1000, 1);
    let basis = DualBasis::new(&m).unwrap();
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

criterion_group!(benches, bump_event, kc_1000);
criterion_main!(benches);
