//! Goal attainment on analytic criteria with known answers, no physics.

use super::*;

/// A goal engine over criteria r1..r5 given by `f`, with `criteria` chosen, C0's values `c0`,
/// run until `budget` points are told; returns the best (u, gamma).
fn solve_analytic(
    f: impl Fn(&[f64]) -> [f64; 5],
    criteria: Vec<(usize, f64, f64)>,
    c0: [f64; 5],
    c0_u: [f64; 5],
    starts: usize,
    budget: usize,
) -> (Vec<f64>, f64, Goal) {
    let spec = crate::run::optimize::OptimizeSpec {
        fd_step: 1e-6,
        ..crate::run::optimize::spec::defaults(&crate::scenario::Scenario::default())
    };
    let mut g = Goal::new(&spec, starts);
    g.problem = Some(SolveSettings { criteria, c0, c0_u });
    let mut told = 0;
    while told < budget {
        let asked = g.ask();
        let outcomes: Vec<Outcome> = asked.iter().map(|(_, u)| Some(f(u))).collect();
        told += asked.len();
        g.tell_outcomes(&asked, &outcomes).unwrap();
    }
    let (u, gamma) = g.best().unwrap();
    (u, gamma, g)
}

#[test]
fn minimax_of_two_parabolas_is_their_crossing() {
    // r1 = (u0 - 0.2)^2 + 0.1, r2 = (u0 - 0.8)^2 + 0.1, others flat; c0 = 1, goals 0,
    // weights 1: min over u0 of max(r1, r2) is at u0 = 0.5, gamma = 0.19.
    let f = |u: &[f64]| {
        [
            (u[0] - 0.2).powi(2) + 0.1,
            (u[0] - 0.8).powi(2) + 0.1,
            1.0,
            1.0,
            1.0,
        ]
    };
    let (u, gamma, _) = solve_analytic(
        f,
        vec![(0, 0.0, 1.0), (1, 0.0, 1.0)],
        [1.0; 5],
        [0.9; 5],
        2,
        600,
    );
    assert!((u[0] - 0.5).abs() < 1e-3, "{u:?}");
    assert!((gamma - 0.19).abs() < 1e-5, "{gamma}");
}

#[test]
fn goals_and_weights_move_the_answer() {
    // r1 = 1 + u0, r2 = 2 - u0 (c0 = 1): with goal g2 = 0.5 and weights 1, the minimax of
    // (1 + u0 - 0, 2 - u0 - 0.5) meets at 1 + u0 = 1.5 - u0, u0 = 0.25, gamma = 1.25.
    let f = |u: &[f64]| [1.0 + u[0], 2.0 - u[0], 1.0, 1.0, 1.0];
    let (u, gamma, _) = solve_analytic(
        f,
        vec![(0, 0.0, 1.0), (1, 0.5, 1.0)],
        [1.0; 5],
        [0.5; 5],
        1,
        300,
    );
    assert!((u[0] - 0.25).abs() < 1e-4, "{u:?}");
    assert!((gamma - 1.25).abs() < 1e-5, "{gamma}");
    // Weight 2 on r2: (1 + u0) = (1.5 - u0) / 2 at u0 = -1/6, outside the box: u0 = 0,
    // gamma = max(1, 0.75) = 1.
    let (u, gamma, _) = solve_analytic(
        f,
        vec![(0, 0.0, 1.0), (1, 0.5, 2.0)],
        [1.0; 5],
        [0.5; 5],
        1,
        300,
    );
    assert!(u[0] < 1e-6, "{u:?}");
    assert!((gamma - 1.0).abs() < 1e-6, "{gamma}");
}

#[test]
fn a_restored_engine_replays_to_the_same_requests() {
    let f = |u: &[f64]| {
        [
            (u[0] - 0.3).powi(2) + (u[1] - 0.6).powi(2) + 0.2,
            (u[0] - 0.7).powi(2) + 0.3,
            1.0,
            1.0,
            1.0,
        ]
    };
    let settings = SolveSettings {
        criteria: vec![(0, 0.0, 1.0), (1, 0.0, 1.0)],
        c0: [1.0; 5],
        c0_u: [0.5; 5],
    };
    let spec = crate::run::optimize::spec::defaults(&crate::scenario::Scenario::default());
    let mut a = Goal::new(&spec, 3);
    a.problem = Some(settings.clone());
    for _ in 0..6 {
        let asked = a.ask();
        let o: Vec<Outcome> = asked.iter().map(|(_, u)| Some(f(u))).collect();
        a.tell_outcomes(&asked, &o).unwrap();
    }
    let saved = serde_json::to_string(&a).unwrap();
    let mut b: Goal = serde_json::from_str(&saved).unwrap();
    b.problem = Some(settings);
    for _ in 0..5 {
        let (qa, qb) = (a.ask(), b.ask());
        assert_eq!(qa, qb);
        let o: Vec<Outcome> = qa.iter().map(|(_, u)| Some(f(u))).collect();
        a.tell_outcomes(&qa, &o).unwrap();
        b.tell_outcomes(&qb, &o).unwrap();
    }
    assert_eq!(a.best(), b.best());
}
