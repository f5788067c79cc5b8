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
    // Finished once the last answer is told, before another ask (a checkpoint of that
    // state is a finished run's).
    while !b.finished() {
        let asked = b.ask();
        assert!(!asked.is_empty(), "asked nothing before it finished: {b:?}");
        let scores: Vec<Option<Score>> = asked
            .iter()
            .map(|(_, u)| Some(Score::feasible(vec![f(u)])))
            .collect();
        b.tell(&asked, &scores).unwrap();
        told += asked.len();
        assert!(told < 100_000, "no end");
    }
    assert!(b.ask().is_empty(), "a finished run asks nothing");
    b
}

fn config(screen: usize, keep: usize, polish: usize, seed: u64) -> BasinsConfig {
    with_faces(screen, keep, polish, seed, 0.0)
}

fn with_faces(screen: usize, keep: usize, polish: usize, seed: u64, faces: f64) -> BasinsConfig {
    BasinsConfig {
        screen,
        keep,
        polish,
        parallel: 4,
        fd_step: 1e-7,
        seed,
        faces,
        stall: 0,
        starts: 0,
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
    lowest_of(&WELLS, u)
}

/// The lowest of the paraboloids `ws` at `u`.
fn lowest_of(ws: &[([f64; 5], f64, f64)], u: &[f64]) -> f64 {
    ws.iter()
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

/// The two shallower [`WELLS`] (0.1 and 0.2) and a deeper one whose centre is outside the
/// cube, past the face where u1, u4 and u5 are 1, its depth such that its least value on the
/// cube is 0: the best minimum is on that face, at [`FACE_MINIMUM`], as the robust studies'
/// best basin is.
fn face_wells(u: &[f64]) -> f64 {
    const CENTRE: [f64; 5] = [1.2, 0.5, 0.85, 1.25, 1.2];
    const WIDTH: f64 = 0.16;
    let r2 = |p: &[f64]| -> f64 { p.iter().zip(CENTRE).map(|(x, c)| (x - c).powi(2)).sum() };
    let depth = -r2(&FACE_MINIMUM) / (2.0 * WIDTH * WIDTH);
    let face = depth + r2(u) / (2.0 * WIDTH * WIDTH);
    face.min(lowest_of(&WELLS[1..], u))
}

/// Where [`face_wells`] is least on the cube (0).
const FACE_MINIMUM: [f64; 5] = [1.0, 0.5, 0.85, 1.0, 1.0];

#[test]
fn a_minimum_on_a_face_of_the_cube_is_the_answer_for_every_seed_which_an_inner_screen_misses() {
    // The run layer's CPU screen: 512 points, the best quarter clustered, 8 polished, 4
    // side by side.
    let lands = |seed: u64, faces: f64| -> bool {
        let b = run(with_faces(512, 128, 8, seed, faces), 5, face_wells);
        // Near the face's minimum, and below the other wells' 0.1 and 0.2.
        let best = &b.found()[0];
        distance(&best.best, &FACE_MINIMUM) < 1e-2 && best.gamma.abs() < 1e-3
    };
    for seed in 1..=10 {
        assert!(
            lands(seed, 0.15),
            "seed {seed}: {:?}",
            run(with_faces(512, 128, 8, seed, 0.15), 5, face_wells).found()
        );
    }
    // A screen of the cube's inside alone (every coordinate strictly between the bounds)
    // finds it for some seeds only.
    let inner: Vec<u64> = (1..=10).filter(|&s| !lands(s, 0.0)).collect();
    assert!(
        !inner.is_empty(),
        "the inner screen found the face's minimum for every seed"
    );
}

#[test]
fn on_faces_puts_the_outer_shares_on_the_bounds_and_stretches_the_rest() {
    let mut u = vec![0.0, 0.1, 0.15, 0.5, 0.85, 0.9, 1.0];
    on_faces(&mut u, 0.15);
    let want = [0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0];
    assert!(
        u.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12),
        "{u:?}"
    );
    let mut v = vec![0.3, 0.7];
    on_faces(&mut v, 0.0);
    assert_eq!(v, vec![0.3, 0.7]);
    let mut w = vec![0.325];
    on_faces(&mut w, 0.15);
    assert!((w[0] - 0.25).abs() < 1e-12, "{w:?}");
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

/// Two dips on a line of 2-D points (u, objectives, gamma), the second shallower: 0.3 at 0,
/// 0.7 at 0.5.
fn two_dips() -> Vec<(Vec<f64>, Vec<f64>, f64)> {
    let p = |x: f64, g: f64| (vec![x, 0.5], vec![g], g);
    vec![
        p(0.1, 3.0),
        p(0.2, 1.0),
        p(0.3, 0.0),
        p(0.4, 1.5),
        p(0.5, 2.5),
        p(0.6, 2.0),
        p(0.7, 0.5),
        p(0.8, 0.8),
        p(0.9, 4.0),
    ]
}

#[test]
fn a_topographical_minimum_is_better_than_its_nearest_neighbours() {
    // The best 5 of the two dips are kept.
    let points = two_dips();
    // 8 neighbours (2 d = 4, at least 8), of 9 points: 0.3 is better than every other,
    // 0.7 is not (0.3 is better, and its neighbour).
    let basins = cluster(points, 5, 0);
    let at: Vec<(f64, f64, usize)> = basins
        .iter()
        .map(|b| (b.best[0], b.gamma, b.screened))
        .collect();
    assert_eq!(at, vec![(0.3, 0.0, 5)]);
}

#[test]
fn too_few_minima_are_joined_by_the_best_kept_points_away_from_every_start() {
    // The two dips: one minimum (0.3) among the best 5 (0.3, 0.7, 0.8, 0.2,
    // 0.4); asked for 3 starts, the best kept points not within two SAME_BASIN (0.1 of the
    // diagonal: 0.141 in x) of a start join it: 0.7, then 0.8 is too near 0.7 and 0.2 and
    // 0.4 too near 0.3, so 3 starts are not reached and 2 are given, best first.
    let points = two_dips;
    let at = |basins: Vec<Basin>| -> Vec<(f64, f64, usize)> {
        basins
            .iter()
            .map(|b| (b.best[0], b.gamma, b.screened))
            .collect()
    };
    assert_eq!(
        at(cluster(points(), 5, 3)),
        vec![(0.3, 0.0, 3), (0.7, 0.5, 2)]
    );
    // Asked for one, the minimum alone; keeping all 9, the third start is 0.5 (2.5), not
    // 0.6 (2.0), which is within 0.141 of 0.7.
    assert_eq!(at(cluster(points(), 5, 1)), vec![(0.3, 0.0, 5)]);
    let all = at(cluster(points(), 9, 3));
    assert_eq!(
        all.iter().map(|a| a.0).collect::<Vec<_>>(),
        vec![0.3, 0.7, 0.5]
    );
}

/// A well whose floor is flat to the fourth power, and rippled a little: SLSQP, its Hessian
/// estimate vanishing there and the ripple in its differences, creeps on with gains far
/// below a millionth of the floor's value, as it does on the robust studies' gamma.
fn flat_floor(u: &[f64]) -> f64 {
    let r2: f64 = u.iter().map(|x| (x - 0.6).powi(2)).sum();
    let ripple: f64 = u.iter().map(|x| (3e3 * x).sin()).sum::<f64>();
    0.5 + 4.0 * r2 * r2 + 1e-9 * ripple
}

#[test]
fn a_polish_that_stalls_is_stopped_there_for_fewer_evaluations_and_the_same_answer() {
    let spent = |b: &Basins| -> usize { b.found().iter().map(|f| f.polished).sum() };
    let mut fewer = 0;
    for seed in 1..=5 {
        let long = run(config(128, 32, 2, seed), 3, flat_floor);
        let mut c = config(128, 32, 2, seed);
        c.stall = 18;
        let short = run(c, 3, flat_floor);
        let (a, b) = (&long.found()[0], &short.found()[0]);
        // The same floor, to a millionth of its value, and never more evaluations.
        assert!(
            (a.gamma - b.gamma).abs() < 1e-6 * a.gamma,
            "seed {seed}: {a:?} {b:?}"
        );
        assert!(distance(&b.best, &[0.6; 3]) < 0.05, "seed {seed}: {b:?}");
        assert!(spent(&short) <= spent(&long), "seed {seed}");
        if spent(&short) < spent(&long) {
            fewer += 1;
        }
    }
    assert!(fewer > 0, "no polish stalled long enough to be stopped");
}
