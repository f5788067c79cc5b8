//! Goal attainment on analytic objectives with known answers, no physics.

use super::*;

/// Targets of goals and weights `objectives`, the first start at `first_start`.
fn targets(objectives: Vec<(f64, f64)>, first_start: [f64; 5]) -> Targets {
    Targets {
        objectives,
        first_start: first_start.to_vec(),
    }
}

/// Tells `g` the scores `f` of every point it asks.
fn step(g: &mut Goal, f: &impl Fn(&[f64]) -> Vec<f64>) -> Vec<(usize, Vec<f64>)> {
    let asked = AskTell::ask(g);
    let scores: Vec<Option<Score>> = asked
        .iter()
        .map(|(_, u)| Some(Score::feasible(f(u))))
        .collect();
    AskTell::tell(g, &asked, &scores).unwrap();
    asked
}

/// A goal engine over objectives `f`, run until `budget` points are told; returns the best
/// (u, gamma).
fn solve_analytic(
    f: impl Fn(&[f64]) -> Vec<f64>,
    targets: Targets,
    starts: usize,
    budget: usize,
) -> (Vec<f64>, f64, Goal) {
    let mut g = Goal::new(1, starts, 1e-6);
    g.bind(targets);
    let mut told = 0;
    while told < budget {
        told += step(&mut g, &f).len();
    }
    let (u, gamma) = g.best().unwrap();
    (u, gamma, g)
}

#[test]
fn minimax_of_two_parabolas_is_their_crossing() {
    // f1 = (u0 - 0.2)^2 + 0.1, f2 = (u0 - 0.8)^2 + 0.1; goals 0, weights 1: min over u0 of
    // max(f1, f2) is at u0 = 0.5, gamma = 0.19.
    let f = |u: &[f64]| vec![(u[0] - 0.2).powi(2) + 0.1, (u[0] - 0.8).powi(2) + 0.1];
    let (u, gamma, _) = solve_analytic(f, targets(vec![(0.0, 1.0), (0.0, 1.0)], [0.9; 5]), 2, 600);
    assert!((u[0] - 0.5).abs() < 1e-3, "{u:?}");
    assert!((gamma - 0.19).abs() < 1e-5, "{gamma}");
}

#[test]
fn goals_and_weights_move_the_answer() {
    // f1 = 1 + u0, f2 = 2 - u0: with goal g2 = 0.5 and weights 1, the minimax of
    // (1 + u0 - 0, 2 - u0 - 0.5) meets at 1 + u0 = 1.5 - u0, u0 = 0.25, gamma = 1.25.
    let f = |u: &[f64]| vec![1.0 + u[0], 2.0 - u[0]];
    let (u, gamma, _) = solve_analytic(f, targets(vec![(0.0, 1.0), (0.5, 1.0)], [0.5; 5]), 1, 300);
    assert!((u[0] - 0.25).abs() < 1e-4, "{u:?}");
    assert!((gamma - 1.25).abs() < 1e-5, "{gamma}");
    // Weight 2 on f2: (1 + u0) = (1.5 - u0) / 2 at u0 = -1/6, outside the box: u0 = 0,
    // gamma = max(1, 0.75) = 1.
    let (u, gamma, _) = solve_analytic(f, targets(vec![(0.0, 1.0), (0.5, 2.0)], [0.5; 5]), 1, 300);
    assert!(u[0] < 1e-6, "{u:?}");
    assert!((gamma - 1.0).abs() < 1e-6, "{gamma}");
}

#[test]
fn a_restored_engine_replays_to_the_same_requests() {
    let f = |u: &[f64]| {
        vec![
            (u[0] - 0.3).powi(2) + (u[1] - 0.6).powi(2) + 0.2,
            (u[0] - 0.7).powi(2) + 0.3,
        ]
    };
    let t = targets(vec![(0.0, 1.0), (0.0, 1.0)], [0.5; 5]);
    let mut a = Goal::new(1, 3, 1e-3);
    a.bind(t.clone());
    for _ in 0..6 {
        step(&mut a, &f);
    }
    let saved = serde_json::to_string(&a).unwrap();
    let mut b: Goal = serde_json::from_str(&saved).unwrap();
    b.bind(t);
    for _ in 0..5 {
        let (qa, qb) = (a.ask(), b.ask());
        assert_eq!(qa, qb);
        let o: Vec<Option<Score>> = qa
            .iter()
            .map(|(_, u)| Some(Score::feasible(f(u))))
            .collect();
        AskTell::tell(&mut a, &qa, &o).unwrap();
        AskTell::tell(&mut b, &qb, &o).unwrap();
    }
    assert_eq!(a.best(), b.best());
}

#[test]
fn a_score_of_the_wrong_length_is_refused() {
    let mut g = Goal::new(1, 1, 1e-6);
    g.bind(targets(vec![(0.0, 1.0), (0.0, 1.0)], [0.5; 5]));
    let asked = g.ask();
    let scores = vec![Some(Score::feasible(vec![1.0])); asked.len()];
    assert!(matches!(
        AskTell::tell(&mut g, &asked, &scores),
        Err(SearchError::Objectives { got: 1, .. })
    ));
}

#[test]
fn a_non_finite_objective_is_a_failed_point_never_the_best() {
    // f2 is NaN left of u0 = 0.5 (a non-finite criterion there): the answer is the feasible
    // side's minimax, u0 = 0.5 with gamma 1.5, never a NaN point whose gamma ignores f2.
    let f = |u: &[f64]| {
        let f2 = if u[0] < 0.5 { f64::NAN } else { 2.0 - u[0] };
        vec![1.0 + u[0], f2]
    };
    let (u, gamma, g) = solve_analytic(f, targets(vec![(0.0, 1.0), (0.0, 1.0)], [0.9; 5]), 2, 400);
    assert!(u[0] >= 0.5, "{u:?}");
    assert!((1.5..1.5 + 1e-3).contains(&gamma), "{gamma}");
    // Every point told a NaN is kept as failed.
    assert!(g.scored.iter().any(|(u, o)| u[0] < 0.5 && o.is_none()));
    assert!(
        g.scored
            .iter()
            .all(|(_, o)| o.iter().flatten().all(|x| x.is_finite()))
    );
}
