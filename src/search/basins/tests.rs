//! Screen, cluster and polish on analytic functions with known basins, no physics.

use super::*;

/// Runs `config` on the one objective `f` of the cube of `dims` dimensions (goal 0, weight
/// 1: gamma is f) until it finishes; returns the engine.
fn run(config: BasinsConfig, dims: usize, f: impl Fn(&[f64]) -> f64) -> Basins {
    let mut b = Basins::new(config);
    b.bind(Targets {
        objectives: vec![(0.0, 1.0)],
        first_start: vec![0.5; dims],
    });
    let mut told = 0;
    loop {
        let asked = b.ask();
        if asked.is_empty() {
            break;
        }
        let scores: Vec<Option<Score>> = asked
            .iter()
            .map(|(_, u)| Some(Score::feasible(vec![f(u)])))
            .collect();
        b.tell(&asked, &scores).unwrap();
        told += asked.len();
        assert!(told < 100_000, "no end");
    }
    assert!(b.finished(), "asked nothing before it finished: {b:?}");
    b
}

fn config(screen: usize, keep: usize, polish: usize, seed: u64) -> BasinsConfig {
    BasinsConfig {
        screen,
        keep,
        polish,
        parallel: 4,
        fd_step: 1e-7,
        seed,
    }
}

/// Himmelblau's function over [-5, 5]^2 mapped from the unit square, over 200 (of the
/// order of one across the square, as a gamma is: SLSQP's first step, scaled by no curvature
/// yet, then stays near its start).
fn himmelblau(u: &[f64]) -> f64 {
    let (x, y) = (10.0 * u[0] - 5.0, 10.0 * u[1] - 5.0);
    ((x * x + y - 11.0).powi(2) + (x + y * y - 7.0).powi(2)) / 200.0
}

/// Himmelblau's four minima (all 0), in (x, y).
const HIMMELBLAU_MINIMA: [[f64; 2]; 4] = [
    [3.0, 2.0],
    [-2.805118, 3.131312],
    [-3.779310, -3.283186],
    [3.584428, -1.848126],
];

#[test]
fn himmelblau_gives_its_four_minima_as_four_basins_for_every_seed() {
    for seed in 1..=10 {
        let b = run(config(1024, 256, 8, seed), 2, himmelblau);
        let found = b.found();
        // The four minima are the four best basins (a polish the budget of SLSQP's own
        // tolerances ended early may add a worse one).
        assert!(found.len() >= 4, "seed {seed}: {found:?}");
        assert!(
            found[4..].iter().all(|f| f.gamma > 1e-3),
            "seed {seed}: {found:?}"
        );
        for m in HIMMELBLAU_MINIMA {
            let hit = found[..4].iter().any(|f| {
                let (x, y) = (10.0 * f.best[0] - 5.0, 10.0 * f.best[1] - 5.0);
                (x - m[0]).abs() < 1e-3 && (y - m[1]).abs() < 1e-3 && f.gamma < 1e-6
            });
            assert!(hit, "seed {seed}: {m:?} not among {found:?}");
        }
        // What each basin spent adds up to the screen's kept points and the polish.
        let screened: usize = b.clusters().iter().map(|c| c.screened).sum();
        assert_eq!(screened, 256, "seed {seed}");
        assert!(
            found
                .iter()
                .all(|f| f.polished > 0 && f.evaluations() > f.polished)
        );
    }
}

/// Three wells in 5-D (centre, depth, width), the lowest of three paraboloids: their
/// minima are the centres, of values 0, 0.1 and 0.2. The deepest is the narrowest and the
/// shallowest the broadest, which a local method from a random start finds most.
const WELLS: [([f64; 5], f64, f64); 3] = [
    ([0.85, 0.2, 0.75, 0.9, 0.85], 0.0, 0.16),
    ([0.3, 0.85, 0.2, 0.3, 0.25], 0.1, 0.18),
    ([0.2, 0.2, 0.8, 0.3, 0.7], 0.2, 0.25),
];

fn wells(u: &[f64]) -> f64 {
    WELLS
        .iter()
        .map(|(c, a, s)| {
            let r2: f64 = u.iter().zip(c).map(|(x, c)| (x - c).powi(2)).sum();
            a + r2 / (2.0 * s * s)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn three_wells_in_5d_the_deepest_is_the_answer_and_the_others_runner_ups_for_every_seed() {
    for seed in 1..=10 {
        let b = run(config(1024, 256, 8, seed), 5, wells);
        let found = b.found();
        let g: Vec<(f64, usize)> = b.clusters().iter().map(|c| (c.gamma, c.screened)).collect();
        assert!(found.len() >= 3, "seed {seed}: {found:?} {g:?}");
        for (k, (c, depth, _)) in WELLS.iter().enumerate() {
            let f = &found[k];
            assert!(
                distance(&f.best, c) < 1e-3,
                "seed {seed}: well {k}: {found:?}"
            );
            assert!(
                (f.gamma - depth).abs() < 1e-6,
                "seed {seed}: well {k}: {found:?}"
            );
        }
        assert!(found.windows(2).all(|w| w[0].gamma <= w[1].gamma));
    }
}

#[test]
fn one_answer_per_seed_and_the_state_resumes_to_it() {
    let c = config(256, 32, 4, 7);
    let a = run(c.clone(), 2, himmelblau);
    // The same run killed after every generation and restored from its serialized state.
    let targets = Targets {
        objectives: vec![(0.0, 1.0)],
        first_start: vec![0.5; 2],
    };
    let mut b = Basins::new(c);
    b.bind(targets.clone());
    loop {
        let asked = b.ask();
        if asked.is_empty() {
            break;
        }
        let scores: Vec<Option<Score>> = asked
            .iter()
            .map(|(_, u)| Some(Score::feasible(vec![himmelblau(u)])))
            .collect();
        b.tell(&asked, &scores).unwrap();
        let json = serde_json::to_string(&b).unwrap();
        b = serde_json::from_str(&json).unwrap();
        b.bind(targets.clone());
    }
    let bits = |b: &Basins| -> Vec<(Vec<u64>, u64, usize)> {
        b.found()
            .iter()
            .map(|f| {
                (
                    f.best.iter().map(|x| x.to_bits()).collect(),
                    f.gamma.to_bits(),
                    f.evaluations(),
                )
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
}

#[test]
fn a_topographical_minimum_is_better_than_its_nearest_neighbours() {
    // Two dips on a line of 2-D points, the second shallower; the best 5 are kept.
    let p = |x: f64, g: f64| (vec![x, 0.5], vec![g], g);
    let points = vec![
        p(0.1, 3.0),
        p(0.2, 1.0),
        p(0.3, 0.0),
        p(0.4, 1.5),
        p(0.5, 2.5),
        p(0.6, 2.0),
        p(0.7, 0.5),
        p(0.8, 0.8),
        p(0.9, 4.0),
    ];
    // 8 neighbours (2 d = 4, at least 8), of 9 points: 0.3 is better than every other,
    // 0.7 is not (0.3 is better, and its neighbour).
    let basins = cluster(points, 5);
    let at: Vec<(f64, f64, usize)> = basins
        .iter()
        .map(|b| (b.best[0], b.gamma, b.screened))
        .collect();
    assert_eq!(at, vec![(0.3, 0.0, 5)]);
}
