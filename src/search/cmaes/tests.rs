//! CMA-ES on test functions, against the `cmaes` crate as an oracle, and its checkpoint round trip.

use super::*;

/// Rosenbrock on x = -2 + 4u: minimum 0 at x = 1, u = 0.75.
fn rosenbrock(u: &[f64]) -> f64 {
    let x: Vec<f64> = u.iter().map(|u| -2.0 + 4.0 * u).collect();
    x.windows(2)
        .map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2))
        .sum()
}

/// Evaluations until the best value is below `target`, or None within `budget`.
fn evaluations_to(
    opt: &mut Cmaes,
    f: impl Fn(&[f64]) -> f64,
    target: f64,
    budget: u64,
) -> Option<u64> {
    while opt.evaluations() < budget {
        let pts = opt.ask();
        let vals: Vec<Option<f64>> = pts.iter().map(|u| Some(f(u))).collect();
        opt.tell(&vals).unwrap();
        if opt.best().is_some_and(|(_, b)| b < target) {
            return Some(opt.evaluations());
        }
    }
    None
}

#[test]
fn rosenbrock_5d_reaches_1e_8() {
    for seed in 1..=5 {
        let mut opt = Cmaes::new(CmaesConfig::default(), 5, seed).unwrap();
        let evals = evaluations_to(&mut opt, rosenbrock, 1e-8, 200_000);
        eprintln!(
            "Rosenbrock 5-D seed {seed}: f < 1e-8 after {evals:?} evaluations, {} restarts",
            opt.restarts()
        );
        let evals = evals.expect("reached 1e-8");
        assert!(evals < 50_000, "{evals}");
        let (x, f) = opt.best().unwrap();
        assert!(f < 1e-8);
        assert!(x.iter().all(|u| (u - 0.75).abs() < 1e-3), "{x:?}");
    }
}

fn sphere_at(centre: Vec<f64>) -> impl Fn(&[f64]) -> f64 {
    move |u: &[f64]| u.iter().zip(&centre).map(|(a, b)| (a - b).powi(2)).sum()
}

/// 5-D Rastrigin on x = -5.12 + 10.24u: many local minima, global 0 at u = 1/2.
fn rastrigin(u: &[f64]) -> f64 {
    u.iter()
        .map(|u| {
            let x = -5.12 + 10.24 * u;
            x * x - 10.0 * (std::f64::consts::TAU * x).cos() + 10.0
        })
        .sum::<f64>()
}

#[test]
fn ipop_restarts_solve_rastrigin_5d() {
    let mut solved = 0;
    let mut restarts = Vec::new();
    for seed in 1..=3 {
        let mut opt = Cmaes::new(CmaesConfig::default(), 5, seed).unwrap();
        let evals = evaluations_to(&mut opt, rastrigin, 1e-8, 300_000);
        eprintln!(
            "Rastrigin 5-D seed {seed}: {evals:?} evaluations, {} restarts, lambda {}",
            opt.restarts(),
            opt.lambda()
        );
        restarts.push(opt.restarts());
        solved += usize::from(evals.is_some());
    }
    assert!(solved >= 2, "IPOP solved {solved} of 3");
    assert!(
        restarts.iter().all(|&r| r > 0),
        "a single run does not: {restarts:?}"
    );
}

#[test]
fn restarts_double_the_population_up_to_the_cap() {
    let f = sphere_at(vec![0.3; 3]);
    let mut opt = Cmaes::new(
        CmaesConfig {
            ipop_doublings: 2,
            ..CmaesConfig::default()
        },
        3,
        7,
    )
    .unwrap();
    let first = opt.lambda();
    let mut seen = vec![first];
    while opt.restarts() < 4 && opt.evaluations() < 500_000 {
        let pts = opt.ask();
        opt.tell(&pts.iter().map(|u| Some(f(u))).collect::<Vec<_>>())
            .unwrap();
        if *seen.last().unwrap() != opt.lambda() || seen.len() < opt.restarts() as usize + 1 {
            seen.push(opt.lambda());
        }
    }
    assert_eq!(opt.restarts(), 4, "a converged run stops and restarts");
    assert_eq!(
        seen,
        vec![first, 2 * first, 4 * first, 4 * first, 4 * first]
    );
    eprintln!(
        "sphere: last stop {:?}, best {:e}",
        opt.last_stop(),
        opt.best().unwrap().1
    );
    assert!(opt.last_stop().is_some());
    // tol_fun stops a run once its values span 1e-12
    assert!(opt.best().unwrap().1 < 1e-10);
}

#[test]
fn an_optimum_outside_the_box_is_reached_on_its_faces() {
    let centre = vec![-0.2, 1.3, 0.4, -1.0, 2.0];
    let f = sphere_at(centre.clone());
    let mut opt = Cmaes::new(CmaesConfig::default(), 5, 3).unwrap();
    for _ in 0..400 {
        let pts = opt.ask();
        for p in &pts {
            assert!(p.iter().all(|x| (0.0..=1.0).contains(x)), "{p:?}");
        }
        assert!(opt.mean().iter().all(|x| (0.0..=1.0).contains(x)));
        opt.tell(&pts.iter().map(|u| Some(f(u))).collect::<Vec<_>>())
            .unwrap();
    }
    let (x, _) = opt.best().unwrap();
    assert_eq!(&x[..2], &[0.0, 1.0]);
    assert_eq!(&x[3..], &[0.0, 1.0]);
    assert!((x[2] - 0.4).abs() < 1e-6, "{x:?}");
}

#[test]
fn failures_do_not_poison_the_state() {
    let f = sphere_at(vec![0.3, 0.6, 0.45, 0.7]);
    let mut opt = Cmaes::new(CmaesConfig::default(), 4, 11).unwrap();
    let mut generation = 0u64;
    while opt.best().is_none_or(|(_, b)| b >= 1e-12) && generation < 2_000 {
        generation += 1;
        let pts = opt.ask();
        if generation == 5 {
            // a generation that fails completely changes nothing but the count
            let (mean, sigma) = (opt.mean().to_vec(), opt.sigma());
            opt.tell(&vec![None; pts.len()]).unwrap();
            assert_eq!((opt.mean(), opt.sigma()), (mean.as_slice(), sigma));
            continue;
        }
        let vals: Vec<Option<f64>> = pts
            .iter()
            .enumerate()
            .map(|(k, u)| match k % 4 {
                1 => None,
                2 if generation.is_multiple_of(2) => Some(f64::NAN),
                _ => Some(f(u)),
            })
            .collect();
        opt.tell(&vals).unwrap();
        assert!(opt.sigma().is_finite() && opt.mean().iter().all(|m| m.is_finite()));
    }
    let (_, b) = opt.best().unwrap();
    assert!(
        b < 1e-12,
        "converged with failures: {b} after {generation} generations"
    );
}

fn bits(v: &[Vec<f64>]) -> Vec<u64> {
    v.iter().flatten().map(|x| x.to_bits()).collect()
}

fn step(opt: &mut Cmaes, f: &impl Fn(&[f64]) -> f64) -> Vec<Vec<f64>> {
    let pts = opt.ask();
    opt.tell(&pts.iter().map(|u| Some(f(u))).collect::<Vec<_>>())
        .unwrap();
    pts
}

#[test]
fn json_save_and_restore_continues_bitwise() {
    let f = sphere_at(vec![0.2, 0.9, 0.5]);
    let mut a = Cmaes::new(CmaesConfig::default(), 3, 5).unwrap();
    // past a restart, with a decomposition and histories to carry
    while a.restarts() < 1 {
        step(&mut a, &f);
    }
    for _ in 0..7 {
        step(&mut a, &f);
    }
    let pending = a.ask();
    let json = serde_json::to_string(&a).unwrap();
    let mut b: Cmaes = serde_json::from_str(&json).unwrap();
    assert_eq!(serde_json::to_string(&b).unwrap(), json);
    assert_eq!(bits(&b.ask()), bits(&pending));
    for _ in 0..30 {
        assert_eq!(bits(&step(&mut a, &f)), bits(&step(&mut b, &f)));
    }
    assert_eq!(a.sigma().to_bits(), b.sigma().to_bits());
}

#[test]
fn instances_are_independent() {
    let f = sphere_at(vec![0.1, 0.2, 0.3, 0.4]);
    let mut alone = Cmaes::new(CmaesConfig::default(), 4, 1).unwrap();
    let solo: Vec<Vec<Vec<f64>>> = (0..20).map(|_| step(&mut alone, &f)).collect();
    let mut a = Cmaes::new(CmaesConfig::default(), 4, 1).unwrap();
    let mut b = Cmaes::new(CmaesConfig::default(), 4, 2).unwrap();
    for pts in &solo {
        let other = step(&mut b, &f);
        assert_eq!(&step(&mut a, &f), pts, "a run does not depend on another");
        assert_ne!(&other, pts, "seeds differ");
    }
}

#[test]
fn misuse_is_an_error_and_changes_nothing() {
    assert_eq!(
        Cmaes::new(CmaesConfig::default(), 0, 1).unwrap_err(),
        CmaesError::NoDimensions
    );
    for cfg in [
        CmaesConfig {
            sigma0: 0.0,
            ..CmaesConfig::default()
        },
        CmaesConfig {
            initial_mean: Some(vec![0.5; 2]),
            ..CmaesConfig::default()
        },
        CmaesConfig {
            initial_mean: Some(vec![1.5; 3]),
            ..CmaesConfig::default()
        },
        CmaesConfig {
            population: Some(1),
            ..CmaesConfig::default()
        },
        CmaesConfig {
            tol_x: f64::NAN,
            ..CmaesConfig::default()
        },
    ] {
        assert!(matches!(
            Cmaes::new(cfg, 3, 1),
            Err(CmaesError::InvalidSetting { .. })
        ));
    }
    let mut opt = Cmaes::new(CmaesConfig::default(), 3, 1).unwrap();
    assert_eq!(opt.tell(&[]), Err(CmaesError::NotAsked));
    let pts = opt.ask();
    assert_eq!(opt.ask(), pts);
    assert_eq!(
        opt.tell(&[Some(1.0)]),
        Err(CmaesError::WrongCount {
            expected: pts.len(),
            got: 1
        })
    );
    assert_eq!(opt.ask(), pts);
    assert_eq!(opt.evaluations(), 0);
}

/// Evaluations the `cmaes` crate's IPOP-CMA-ES needs on the same Rosenbrock (searched in
/// x = [-2,2]^5, unbounded) to reach 1e-8.
fn oracle_evaluations(seed: u64) -> usize {
    use ::cmaes::DVector;
    use ::cmaes::restart::{IPOP, RestartOptions, RestartStrategy};
    let f = |x: &DVector<f64>| {
        let u: Vec<f64> = x.iter().map(|x| (x + 2.0) / 4.0).collect();
        rosenbrock(&u)
    };
    let results = RestartOptions::new(5, -2.0..=2.0, RestartStrategy::IPOP(IPOP::default()))
        .fun_target(1e-8)
        .max_function_evals(200_000)
        .seed(seed)
        .build()
        .expect("valid restart options")
        .run(|| f);
    assert!(
        results.best.is_some_and(|b| b.value < 1e-8),
        "oracle reached the target"
    );
    results.function_evals
}

#[test]
fn rosenbrock_evaluations_match_the_cmaes_crate() {
    let median = |mut v: Vec<u64>| {
        v.sort_unstable();
        v[v.len() / 2]
    };
    let ours = median(
        (1..=5)
            .map(|s| {
                let mut opt = Cmaes::new(CmaesConfig::default(), 5, s).unwrap();
                evaluations_to(&mut opt, rosenbrock, 1e-8, 200_000).expect("reached 1e-8")
            })
            .collect(),
    );
    let theirs = median((1..=5).map(|s| oracle_evaluations(s) as u64).collect());
    eprintln!("Rosenbrock 5-D to 1e-8, median of 5 seeds: ours {ours}, cmaes crate {theirs}");
    let ratio = ours as f64 / theirs as f64;
    assert!(
        (1.0 / 3.0..=3.0).contains(&ratio),
        "ours {ours} vs {theirs}"
    );
}
