//! Variance-based (Sobol) sensitivity indices from a Saltelli design (`sample::Sampler::
//! Saltelli`): for the model outputs f(A), f(B) and f(AB_i) at the N base points of the design,
//!
//!   first order  S_i  = mean((f(B) - m) (f(AB_i) - f(A))) / V    (Saltelli et al. 2010)
//!   total        S_Ti = mean((f(A) - f(AB_i))^2) / 2 / V        (Jansen 1999)
//!
//! with m and V the mean and variance of f(A) and f(B) together (m leaves the estimate's
//! expectation as it is and takes off the variance an output far from zero, like a ratio
//! near 1, gives it), and 95 % intervals as the percentiles of the
//! estimates over bootstrap resamples of the base points. The estimators know no physics: the
//! tests check them on the Ishigami and Sobol G functions, whose indices are known in closed
//! form.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

/// Bootstrap resamples of the base points behind each interval.
pub const RESAMPLES: usize = 500;

/// The indices of one output over the varied inputs, with their 95 % bootstrap intervals.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Indices {
    pub first: Vec<f64>,
    pub first_ci: Vec<[f64; 2]>,
    pub total: Vec<f64>,
    pub total_ci: Vec<[f64; 2]>,
    /// Base points the estimate used (those with every output of their group finite).
    pub n: usize,
}

/// One base point's outputs: f(A), f(B), and f(AB_i) for each input i.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    pub a: f64,
    pub b: f64,
    pub ab: Vec<f64>,
}

/// The point estimates (first, total) over the groups `g` picked by `pick` (indices into
/// `groups`, repeats allowed).
fn estimate(groups: &[Group], pick: &[usize], d: usize) -> (Vec<f64>, Vec<f64>) {
    let n = pick.len() as f64;
    let mean = pick.iter().map(|&j| groups[j].a + groups[j].b).sum::<f64>() / (2.0 * n);
    let var = pick
        .iter()
        .map(|&j| (groups[j].a - mean).powi(2) + (groups[j].b - mean).powi(2))
        .sum::<f64>()
        / (2.0 * n);
    let mut first = vec![0.0; d];
    let mut total = vec![0.0; d];
    for &j in pick {
        let g = &groups[j];
        for i in 0..d {
            first[i] += (g.b - mean) * (g.ab[i] - g.a);
            total[i] += (g.a - g.ab[i]).powi(2);
        }
    }
    for i in 0..d {
        first[i] /= n * var;
        total[i] /= 2.0 * n * var;
    }
    (first, total)
}

/// The 2.5 % and 97.5 % percentiles of `v` (not empty; sorted here).
fn interval(v: &mut [f64]) -> [f64; 2] {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((q * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
    [at(0.025), at(0.975)]
}

/// The indices of the outputs `groups` (each with the same number d of AB outputs; groups
/// with a non-finite output are left out), intervals from [`RESAMPLES`] bootstrap resamples
/// seeded by `seed`. None where fewer than two groups remain or the output has no variance.
pub fn indices(groups: &[Group], seed: u64) -> Option<Indices> {
    let groups: Vec<Group> = groups
        .iter()
        .filter(|g| g.a.is_finite() && g.b.is_finite() && g.ab.iter().all(|x| x.is_finite()))
        .cloned()
        .collect();
    let n = groups.len();
    let d = groups.first()?.ab.len();
    if n < 2 || groups.iter().any(|g| g.ab.len() != d) {
        return None;
    }
    let all: Vec<usize> = (0..n).collect();
    let (first, total) = estimate(&groups, &all, d);
    if !first.iter().chain(&total).all(|x| x.is_finite()) {
        return None;
    }
    let boot: Vec<(Vec<f64>, Vec<f64>)> = (0..RESAMPLES)
        .into_par_iter()
        .map(|r| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ (r as u64).wrapping_mul(0x9e37_79b9));
            let pick: Vec<usize> = (0..n).map(|_| rng.random_range(0..n)).collect();
            estimate(&groups, &pick, d)
        })
        .collect();
    let ci = |which: usize, i: usize| {
        let mut v: Vec<f64> = boot
            .iter()
            .map(|(f, t)| if which == 0 { f[i] } else { t[i] })
            .filter(|x| x.is_finite())
            .collect();
        if v.is_empty() {
            [f64::NAN; 2]
        } else {
            interval(&mut v)
        }
    };
    Some(Indices {
        first_ci: (0..d).map(|i| ci(0, i)).collect(),
        total_ci: (0..d).map(|i| ci(1, i)).collect(),
        first,
        total,
        n,
    })
}

/// The groups of outputs `f` of a Saltelli design over `d` inputs, in sample order (d + 2
/// outputs a base point: A, B, AB_1..AB_d; a trailing incomplete group is left out).
pub fn groups(f: &[f64], d: usize) -> Vec<Group> {
    f.chunks_exact(d + 2)
        .map(|c| Group {
            a: c[0],
            b: c[1],
            ab: c[2..].to_vec(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::sample::{Sampler, points};
    use std::f64::consts::PI;

    /// The outputs of `f` on the Saltelli design of N = 2^14 base points over `d` inputs.
    fn run(d: usize, f: impl Fn(&[f64]) -> f64) -> Indices {
        let n = 1 << 14;
        let u = points(Sampler::Saltelli, d, n * (d + 2), 3, &[]);
        let y: Vec<f64> = u.iter().map(|u| f(u)).collect();
        indices(&groups(&y, d), 9).unwrap()
    }

    /// Every exact value inside its interval, each interval narrower than `width`.
    fn within(what: &str, got: &[f64], ci: &[[f64; 2]], want: &[f64], width: f64) {
        for (i, ((g, c), w)) in got.iter().zip(ci).zip(want).enumerate() {
            eprintln!(
                "{what} {i}: {g:.4} in [{:.4}, {:.4}], exact {w:.4}",
                c[0], c[1]
            );
            assert!(
                c[0] <= *w && *w <= c[1],
                "{what} {i}: exact {w} outside the interval {c:?} (estimate {g})"
            );
            assert!(
                c[1] - c[0] < width,
                "{what} {i}: interval {c:?} wider than {width}"
            );
        }
    }

    #[test]
    fn the_ishigami_function_gives_its_analytic_indices() {
        let (a, b) = (7.0, 0.1);
        let r = run(3, |u| {
            let x: Vec<f64> = u.iter().map(|u| -PI + 2.0 * PI * u).collect();
            x[0].sin() + a * x[1].sin().powi(2) + b * x[2].powi(4) * x[0].sin()
        });
        within(
            "ishigami S",
            &r.first,
            &r.first_ci,
            &[0.3139, 0.4424, 0.0],
            0.05,
        );
        within(
            "ishigami ST",
            &r.total,
            &r.total_ci,
            &[0.5576, 0.4424, 0.2437],
            0.05,
        );
        assert_eq!(r.n, 1 << 14);
    }

    #[test]
    fn the_sobol_g_function_gives_its_analytic_indices() {
        let a = [0.0, 1.0, 4.5, 9.0, 99.0, 99.0];
        let r = run(a.len(), |u| {
            u.iter()
                .zip(&a)
                .map(|(x, a)| ((4.0 * x - 2.0).abs() + a) / (1.0 + a))
                .product()
        });
        let vi: Vec<f64> = a
            .iter()
            .map(|a| 1.0 / (3.0 * (1.0 + a) * (1.0 + a)))
            .collect();
        let v = vi.iter().map(|v| 1.0 + v).product::<f64>() - 1.0;
        let first: Vec<f64> = vi.iter().map(|x| x / v).collect();
        let total: Vec<f64> = (0..a.len())
            .map(|i| {
                let rest: f64 = (0..a.len())
                    .filter(|&j| j != i)
                    .map(|j| 1.0 + vi[j])
                    .product();
                vi[i] * rest / v
            })
            .collect();
        // The G function's x1 term (a = 0) is heavy-tailed: wider intervals than Ishigami's.
        within("G S", &r.first, &r.first_ci, &first, 0.1);
        within("G ST", &r.total, &r.total_ci, &total, 0.1);
    }

    #[test]
    fn groups_with_a_non_finite_output_are_left_out_and_a_constant_has_none() {
        let mut g = groups(&[1.0, 2.0, 1.5, 3.0, 1.0, 2.5, f64::NAN, 0.0, 4.0, 1.0], 1);
        assert_eq!(g.len(), 3);
        let r = indices(&g, 1).unwrap();
        assert_eq!(r.n, 2);
        for x in &mut g {
            *x = Group {
                a: 1.0,
                b: 1.0,
                ab: vec![1.0],
            };
        }
        assert!(indices(&g, 1).is_none());
        assert!(indices(&g[..1], 1).is_none());
    }
}
