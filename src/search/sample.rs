//! Seeded samplers of the unit cube [0,1]^d (Sobol, Latin hypercube, grid, random), and the
//! uniform draw, mapped by the caller, that verification and benchmarks use.
//!
//! Samplers know no physics: they return points of the unit cube, and the run layer maps a
//! point onto designs (MODEL.md section 2: log scale by default). The same sampler, count and
//! seed give the same points on any machine and any thread count (all draws are sequential).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A map from the unit cube onto what a caller samples. The run layer maps a design space's
/// cube onto designs (MODEL.md section 2: u = ln(k/lo)/ln(hi/lo)).
pub trait FromUnitCube {
    /// What a point of the cube becomes.
    type Point;
    /// The dimension d of the cube.
    fn dims(&self) -> usize;
    /// The point at `u` in [0,1]^d.
    fn point(&self, u: &[f64]) -> Self::Point;
}

/// `n` points drawn uniformly in [0,1]^d, each mapped by `map` (for a design space: uniform in
/// log stiffness, so each decade is equally likely). The same seed gives the same points on
/// any machine.
pub fn uniform_log<M: FromUnitCube + ?Sized>(map: &M, n: usize, seed: u64) -> Vec<M::Point> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let u: Vec<f64> = (0..map.dims()).map(|_| rng.random::<f64>()).collect();
            map.point(&u)
        })
        .collect()
}

/// How the points of a sweep are placed in the unit cube.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sampler {
    /// Owen-scrambled Sobol sequence (`sobol_burley`): low discrepancy, seeded scramble. Past
    /// [`SOBOL_MAX`] points, further blocks of [`SOBOL_MAX`] are independent scrambles
    /// (replicated randomized QMC), each a full net of its own.
    Sobol,
    /// Latin hypercube: each of the n strata of every axis holds exactly one point, placed
    /// uniformly inside it; the strata are paired across axes by random permutations.
    Lhs,
    /// A full factorial grid: `points_per_axis[j]` evenly spaced values on axis j, bounds
    /// included (one point: the middle), last axis fastest.
    Grid,
    /// Independent uniform points (ChaCha8).
    Random,
    /// The Saltelli design of variance-based sensitivity analysis: N base points of one
    /// scrambled Sobol sequence of dimension 2d give the matrices A (its first d coordinates)
    /// and B (its last d), and each base point runs as d + 2 designs in a row: A, B, then
    /// A with coordinate i taken from B (AB_i) for each i ([`saltelli_block`]). `count` is
    /// N (d + 2); the estimators are in `search::sensitivity`.
    Saltelli,
}

/// Points of one Sobol scramble (`sobol_burley`'s sequence length, 2^16).
pub const SOBOL_MAX: usize = 1 << 16;

impl Sampler {
    /// Every sampler, by its name in sweep files.
    pub const ALL: [Sampler; 5] = [
        Sampler::Sobol,
        Sampler::Lhs,
        Sampler::Grid,
        Sampler::Random,
        Sampler::Saltelli,
    ];

    /// Its name in sweep files.
    pub fn name(self) -> &'static str {
        match self {
            Sampler::Sobol => "sobol",
            Sampler::Lhs => "lhs",
            Sampler::Grid => "grid",
            Sampler::Random => "random",
            Sampler::Saltelli => "saltelli",
        }
    }

    /// The sampler called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// `count` points of [0,1]^`dims` (for a grid, `count` must be the product of
/// `points_per_axis`, one entry per axis). Deterministic in (sampler, dims, count, seed).
pub fn points(
    sampler: Sampler,
    dims: usize,
    count: usize,
    seed: u64,
    points_per_axis: &[usize],
) -> Vec<Vec<f64>> {
    match sampler {
        Sampler::Sobol => sobol(dims, count, seed),
        Sampler::Saltelli => (0..count).map(|j| saltelli_point(dims, j, seed)).collect(),
        Sampler::Lhs => lhs(dims, count, seed),
        Sampler::Grid => grid(points_per_axis),
        Sampler::Random => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            (0..count)
                .map(|_| (0..dims).map(|_| rng.random::<f64>()).collect())
                .collect()
        }
    }
}

/// Points `range` of [`points`] (the same points), computed alone where the sampler can
/// address a point by its index (Sobol, grid, random), so that a shard of a huge sweep never
/// holds the whole sweep; a Latin hypercube, whose strata are permutations over every point,
/// is generated whole and sliced.
pub fn points_in(
    sampler: Sampler,
    dims: usize,
    count: usize,
    seed: u64,
    points_per_axis: &[usize],
    range: std::ops::Range<usize>,
) -> Vec<Vec<f64>> {
    let range = range.start.min(count)..range.end.min(count);
    match sampler {
        Sampler::Sobol => range.map(|i| sobol_point(dims, i, seed)).collect(),
        Sampler::Saltelli => range.map(|j| saltelli_point(dims, j, seed)).collect(),
        Sampler::Grid => range.map(|i| grid_point(points_per_axis, i)).collect(),
        Sampler::Random => {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            // Each coordinate is one u64 of the stream: two of its 32-bit words.
            rng.set_word_pos(2 * (range.start as u128) * dims as u128);
            range
                .map(|_| (0..dims).map(|_| rng.random::<f64>()).collect())
                .collect()
        }
        Sampler::Lhs => lhs(dims, count, seed).drain(range).collect(),
    }
}

/// Owen-scrambled Sobol points; block b of [`SOBOL_MAX`] points uses its own scramble seed.
fn sobol(dims: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    assert!(
        dims <= sobol_burley::NUM_DIMENSIONS as usize,
        "too many dimensions"
    );
    (0..count).map(|i| sobol_point(dims, i, seed)).collect()
}

/// Sobol point `i`.
fn sobol_point(dims: usize, i: usize, seed: u64) -> Vec<f64> {
    let block = (i / SOBOL_MAX) as u64;
    let s = fold_seed(seed ^ block.wrapping_mul(0x9e37_79b9_7f4a_7c15));
    let index = (i % SOBOL_MAX) as u32;
    (0..dims as u32)
        .map(|d| f64::from(sobol_burley::sample(index, d, s)))
        .collect()
}

/// Which matrix design `j` of a Saltelli design over `dims` coordinates is of: its base point
/// j / (dims + 2) and its block, 0 for A, 1 for B, 2 + i for AB_i.
pub fn saltelli_block(dims: usize, j: usize) -> (usize, usize) {
    (j / (dims + 2), j % (dims + 2))
}

/// Design `j` of the Saltelli design over `dims` coordinates ([`Sampler::Saltelli`]).
fn saltelli_point(dims: usize, j: usize, seed: u64) -> Vec<f64> {
    let (base, block) = saltelli_block(dims, j);
    let x = sobol_point(2 * dims, base, seed);
    let (a, b) = x.split_at(dims);
    match block {
        0 => a.to_vec(),
        1 => b.to_vec(),
        k => {
            let mut p = a.to_vec();
            p[k - 2] = b[k - 2];
            p
        }
    }
}

/// A 64-bit seed as the 32-bit scramble seed `sobol_burley` takes.
fn fold_seed(seed: u64) -> u32 {
    let mixed = seed.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    ((mixed >> 32) ^ mixed) as u32
}

fn lhs(dims: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = vec![vec![0.0; dims]; count];
    let n = count as f64;
    for d in 0..dims {
        let mut strata: Vec<usize> = (0..count).collect();
        // Fisher-Yates, drawn here rather than by a library shuffle so the sequence of draws
        // is fixed by this code alone.
        for i in (1..count).rev() {
            let j = rng.random_range(0..=i);
            strata.swap(i, j);
        }
        for (point, &s) in out.iter_mut().zip(&strata) {
            point[d] = (s as f64 + rng.random::<f64>()) / n;
        }
    }
    out
}

fn grid(points_per_axis: &[usize]) -> Vec<Vec<f64>> {
    let count: usize = points_per_axis.iter().product();
    (0..count).map(|i| grid_point(points_per_axis, i)).collect()
}

/// Grid point `i`, the last axis fastest.
fn grid_point(points_per_axis: &[usize], mut i: usize) -> Vec<f64> {
    let value = |j: usize, n: usize| {
        if n == 1 {
            0.5
        } else {
            j as f64 / (n - 1) as f64
        }
    };
    let mut p = vec![0.0; points_per_axis.len()];
    for (axis, &n) in points_per_axis.iter().enumerate().rev() {
        p[axis] = value(i % n, n);
        i /= n;
    }
    p
}

/// The L2-star discrepancy of points in [0,1]^d (Warnock's formula, O(n^2 d)): how far the
/// points are from uniform; lower is better.
pub fn l2_star_discrepancy(points: &[Vec<f64>]) -> f64 {
    let n = points.len() as f64;
    let d = points.first().map_or(0, Vec::len) as i32;
    let single: f64 = points
        .iter()
        .map(|p| p.iter().map(|x| (1.0 - x * x) / 2.0).product::<f64>())
        .sum();
    let mut pair = 0.0;
    for a in points {
        for b in points {
            pair += a
                .iter()
                .zip(b)
                .map(|(x, y)| 1.0 - x.max(*y))
                .product::<f64>();
        }
    }
    (3f64.powi(-d) - 2.0 / n * single + pair / (n * n)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_in_a_range_are_those_of_the_whole() {
        for sampler in Sampler::ALL {
            let (dims, count, ppa) = (3, 300, [10, 6, 5]);
            let whole = points(sampler, dims, count, 9, &ppa);
            for range in [0..300, 0..1, 7..8, 64..128, 250..300, 299..300] {
                let part = points_in(sampler, dims, count, 9, &ppa, range.clone());
                let bits = |v: &[Vec<f64>]| -> Vec<Vec<u64>> {
                    v.iter()
                        .map(|p| p.iter().map(|x| x.to_bits()).collect())
                        .collect()
                };
                assert_eq!(
                    bits(&part),
                    bits(&whole[range.clone()]),
                    "{sampler:?} {range:?}"
                );
            }
        }
        // Past one Sobol scramble too.
        let whole = points(Sampler::Sobol, 2, SOBOL_MAX + 10, 4, &[]);
        let part = points_in(
            Sampler::Sobol,
            2,
            SOBOL_MAX + 10,
            4,
            &[],
            SOBOL_MAX - 2..SOBOL_MAX + 3,
        );
        assert_eq!(part, whole[SOBOL_MAX - 2..SOBOL_MAX + 3]);
    }

    /// The unit cube of the given dimension, mapped onto itself.
    struct Cube(usize);

    impl FromUnitCube for Cube {
        type Point = Vec<f64>;
        fn dims(&self) -> usize {
            self.0
        }
        fn point(&self, u: &[f64]) -> Vec<f64> {
            u.to_vec()
        }
    }

    #[test]
    fn uniform_is_seeded_and_in_the_unit_cube() {
        let a = uniform_log(&Cube(5), 100, 7);
        assert_eq!(a, uniform_log(&Cube(5), 100, 7));
        assert_ne!(a, uniform_log(&Cube(5), 100, 8));
        in_unit_cube(&a, 5);
    }

    fn in_unit_cube(points: &[Vec<f64>], dims: usize) {
        for p in points {
            assert_eq!(p.len(), dims);
            assert!(p.iter().all(|x| (0.0..=1.0).contains(x)), "{p:?}");
        }
    }

    #[test]
    fn every_sampler_is_seeded_and_in_the_unit_cube() {
        for sampler in Sampler::ALL {
            let a = points(sampler, 3, 64, 5, &[4, 4, 4]);
            assert_eq!(a.len(), 64, "{sampler:?}");
            in_unit_cube(&a, 3);
            assert_eq!(a, points(sampler, 3, 64, 5, &[4, 4, 4]), "{sampler:?}");
            if sampler != Sampler::Grid {
                assert_ne!(a, points(sampler, 3, 64, 6, &[4, 4, 4]), "{sampler:?}");
            }
            assert_eq!(Sampler::from_name(sampler.name()), Some(sampler));
        }
        assert_eq!(Sampler::from_name("halton"), None);
    }

    #[test]
    fn sobol_beats_random_on_discrepancy() {
        for dims in [2, 5] {
            let sobol = points(Sampler::Sobol, dims, 1024, 3, &[]);
            let random = points(Sampler::Random, dims, 1024, 3, &[]);
            let (ds, dr) = (l2_star_discrepancy(&sobol), l2_star_discrepancy(&random));
            assert!(ds < 0.5 * dr, "{dims}-D: sobol {ds:.3e} vs random {dr:.3e}");
        }
    }

    #[test]
    fn sobol_past_one_scramble_stays_distinct() {
        let p = sobol(2, SOBOL_MAX + 8, 1);
        in_unit_cube(&p, 2);
        // The second block is a new scramble, not a copy of the first.
        assert_ne!(p[0], p[SOBOL_MAX]);
        assert_ne!(p[1], p[SOBOL_MAX + 1]);
    }

    #[test]
    fn lhs_hits_each_stratum_once() {
        let n = 97;
        let p = points(Sampler::Lhs, 4, n, 11, &[]);
        for d in 0..4 {
            let mut hits = vec![0; n];
            for q in &p {
                hits[(q[d] * n as f64).floor() as usize] += 1;
            }
            assert!(hits.iter().all(|&h| h == 1), "axis {d}: {hits:?}");
        }
    }

    #[test]
    fn grid_counts_and_bounds() {
        let p = grid(&[3, 1, 4]);
        assert_eq!(p.len(), 12);
        assert_eq!(p[0], vec![0.0, 0.5, 0.0]);
        assert_eq!(p[1], vec![0.0, 0.5, 1.0 / 3.0]);
        assert_eq!(p[11], vec![1.0, 0.5, 1.0]);
        let mut distinct: Vec<Vec<u64>> = p
            .iter()
            .map(|q| q.iter().map(|x| x.to_bits()).collect())
            .collect();
        distinct.sort();
        distinct.dedup();
        assert_eq!(distinct.len(), 12);
    }

    #[test]
    fn discrepancy_of_known_sets() {
        // One point at the origin corner of [0,1]: D^2 = 1/3 - (1 - 0)/1 + 1 = 1/3.
        let d = l2_star_discrepancy(&[vec![0.0]]);
        assert!((d - (1.0f64 / 3.0).sqrt()).abs() < 1e-12, "{d}");
        // The centred point of [0,1]: 1/3 - 2 (1 - 1/4)/2 + 1/2 = 1/12.
        let d = l2_star_discrepancy(&[vec![0.5]]);
        assert!((d - (1.0f64 / 12.0).sqrt()).abs() < 1e-12, "{d}");
    }
}
