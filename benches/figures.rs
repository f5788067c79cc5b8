//! The sweep figures at the size of a full sweep, throughput in designs per second: 65,536
//! designs (random over five rods, and a 256 x 256 grid over two). Writing the Parquet part of
//! such a sweep is `benches/store.rs`.
//!
//! The designs are synthetic: criteria that depend on the stiffnesses over several decades
//! like the real ones, a few exact zeros, every 13th grid design missing (diverged), and the
//! best 2 % marked non-dominated.

use std::fs;
use std::path::PathBuf;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use silentblock::model::criteria::{COUNT, CriterionId};
use silentblock::report::plot::sweep::{PlotPoint, SweepFigures, write_sweep_figures};

/// Designs of a full sweep.
const N: usize = 65_536;

/// A fresh directory under the system temp dir, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!(
            "silentblock-bench-figures-{name}-{}",
            std::process::id()
        ));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = fs::remove_dir_all(&self.0);
    }
}

/// Deterministic uniform numbers in [0, 1) (xorshift64*).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A design with criteria that vary over decades with the stiffnesses k (kN/mm).
fn synthetic(k: [f64; 5], rng: &mut Rng) -> PlotPoint {
    let l = k.map(|k| (k / 1.4).ln());
    let noise = |rng: &mut Rng| rng.next() - 0.5;
    let mut r = [
        10f64.powf(-3.0 + 1.5 * l[0] - 0.8 * l[2] + 0.6 * l[1] + noise(rng)),
        10f64.powf(-2.0 + (l[1] - l[3]).abs() + noise(rng)),
        10f64.powf(-4.0 + 2.0 * l[4].abs() + 0.5 * l[3].abs() + noise(rng)),
        0.5 + 3.0 * (l[0] - 0.3 * l[2] + 0.5 * l[3] - 0.3 * l[1]).tanh().abs() + 0.1 * noise(rng),
        10f64.powf(-5.0 + 1.5 * (l[1] + l[4]) + noise(rng)),
    ];
    if rng.next() < 0.01 {
        r[0] = 0.0;
    }
    let mut criteria = [f64::NAN; COUNT];
    for (c, v) in CriterionId::defaults().into_iter().zip(r) {
        criteria[c.index()] = v;
    }
    PlotPoint {
        criteria,
        compliance_mm_per_kn: 1.0 / k[0] + 0.5 / k[2] + 0.3 / k[3] + 0.02 * rng.next(),
        design_kn_per_mm: k,
        non_dominated: false,
    }
}

/// Marks the best 2 % by a weighted sum of the log criteria as non-dominated: a stand-in for
/// the real front, clustered in the good corners as that is.
fn mark_front(points: &mut [PlotPoint]) {
    let score = |p: &PlotPoint| -> f64 {
        let r = |c: CriterionId| p.criteria[c.index()];
        let logs: f64 = CriterionId::defaults()
            .into_iter()
            .map(|c| r(c).max(1e-9).log10())
            .sum();
        logs + 4.0 * r(CriterionId::R4).log10()
    };
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| score(&points[a]).total_cmp(&score(&points[b])));
    for &i in &order[..points.len() / 50] {
        points[i].non_dominated = true;
    }
}

fn random_sweep(n: usize) -> Vec<PlotPoint> {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let mut points: Vec<PlotPoint> = (0..n)
        .map(|_| {
            let k = [0; 5].map(|_| 0.14 * 100f64.powf(rng.next()));
            synthetic(k, &mut rng)
        })
        .collect();
    mark_front(&mut points);
    points
}

/// A grid of n x n over k2 and k4 (the others at 1.4 kN/mm), every 13th design missing.
fn grid_sweep(n: usize) -> Vec<PlotPoint> {
    let mut rng = Rng(7);
    let at = |i: usize| 0.14 * 100f64.powf(i as f64 / (n - 1) as f64);
    let mut points = Vec::new();
    for j in 0..n {
        for i in 0..n {
            if (i + n * j) % 13 == 5 {
                continue;
            }
            points.push(synthetic([1.4, at(i), 1.4, at(j), 1.4], &mut rng));
        }
    }
    mark_front(&mut points);
    points
}

fn sweep_figures(c: &mut Criterion) {
    let mut g = c.benchmark_group("sweep_figures");
    g.sample_size(10);
    let dir = TempDir::new("figures");
    let random = random_sweep(N);
    let grid = grid_sweep(256);
    for (name, points, varied, size) in [
        ("random", &random, &[0usize, 1, 2, 3, 4][..], None),
        ("grid", &grid, &[1, 3][..], Some([256, 256])),
    ] {
        let out = dir.0.join(name);
        let title = format!("synthetic {name}: {} designs", points.len());
        let fig = SweepFigures {
            c0: None,
            title: &title,
            criteria: &CriterionId::defaults(),
            points,
            varied,
            grid: size,
        };
        g.throughput(Throughput::Elements(points.len() as u64));
        g.bench_function(format!("{name}/{}", points.len()), |b| {
            b.iter(|| write_sweep_figures(&out, &fig).unwrap())
        });
    }
}

criterion_group!(benches, sweep_figures);
criterion_main!(benches);
