//! What a candidate's own car costs on the host (MODEL.md 2.1): `Model::car` for designs whose
//! factors are off the scenario's values, per car, on one thread. Two studies: the joint
//! tolerances (`sweeps/tolerances.toml`: 39 joint coordinates, the tire and the load as the
//! scenario's) and the assumed data (`sweeps/assumed_data.toml`: the module's and the tire's
//! values, so the tire is calibrated again for every car). Every GPU batch of distinct cars
//! derives them before it is dispatched, so this is the host's part of such a batch.

use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use silentblock::model::{Design, Model};

/// Cars derived per measured iteration.
const CARS: usize = 64;

/// `CARS` designs spread over the study's unit cube (a fixed low-discrepancy walk).
fn designs(model: &Model) -> Vec<Design> {
    let space = &model.params.design;
    let dims = 5 + space.factors.len();
    (0..CARS)
        .map(|i| {
            let u: Vec<f64> = (0..dims)
                .map(|d| ((i + 1) as f64 * (0.618_033_988_75 + 0.1 * d as f64)).fract())
                .collect();
            Design::from_unit(&u, space)
        })
        .collect()
}

fn cars(c: &mut Criterion) {
    let mut g = c.benchmark_group("car_derivation");
    g.sample_size(20);
    g.throughput(Throughput::Elements(CARS as u64));
    for study in ["tolerances", "assumed_data"] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("sweeps/{study}.toml"));
        let scenario = silentblock::scenario::load(&path).expect("the study's file loads");
        let model = Model::new(scenario.params).expect("the study's car has a solution");
        let designs = designs(&model);
        g.bench_function(study, |b| {
            b.iter(|| designs.iter().filter(|d| model.car(d).is_ok()).count())
        });
    }
    g.finish();
}

criterion_group!(benches, cars);
criterion_main!(benches);
