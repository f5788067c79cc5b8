//! The results store on a part of 65,536 rows (a sweep's largest batch): building the table
//! from result rows, and writing it as a Parquet part; throughput in rows per second.
//!
//! The rows are those of six real evaluations, a diverged one among them, repeated.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision};
use silentblock::files::Durability;
use silentblock::model::{Design, Model};
use silentblock::run::row::{ResultRow, Source};
use silentblock::run::store::{Cell, ColType, Layout};
use silentblock::search::sample::uniform_log;

const ROWS: usize = 65_536;

/// `ROWS` rows (two key cells, then the result row).
fn rows() -> Vec<(Vec<Cell>, ResultRow)> {
    let model = Model::paper();
    let space = &model.params.design;
    let mut designs = uniform_log(space, 5, 2);
    // Absurdly stiff: RK4 at dt blows up, so the row has nulls.
    designs.push(Design::unchecked([1e13; 5]));
    let mut cpu = CpuBackend::new(Precision::F64);
    let evals = cpu.evaluate(&model, &designs, &NoProgress).unwrap();
    let source = Source::of(&cpu);
    (0..ROWS)
        .map(|i| {
            let e = &evals[i % evals.len()];
            let keys = vec![Cell::U64(Some(i as u64 % 7)), Cell::F64(Some(i as f64))];
            (keys, ResultRow::new(i as u64, e, space, &source))
        })
        .collect()
}

fn store(c: &mut Criterion) {
    let layout = Layout::new(&[("event", ColType::U64), ("gamma", ColType::F64)]);
    let rows = rows();
    let mut g = c.benchmark_group("store_65536_rows");
    g.throughput(Throughput::Elements(ROWS as u64));
    g.sample_size(10);
    g.bench_function("table", |b| b.iter(|| layout.table(&rows).unwrap()));
    let table = layout.table(&rows).unwrap();
    let dir = std::env::temp_dir().join(format!("silentblock-bench-store-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("part-000000.parquet");
    g.bench_function("write_part", |b| {
        b.iter(|| {
            layout
                .write_part_with(&path, &table, &[], Durability::Renamed)
                .unwrap()
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, store);
criterion_main!(benches);
