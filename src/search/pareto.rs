//! Pareto dominance, the non-dominated subset, non-dominated sorting and crowding distance (all minimizing).
//!
//! Points are score vectors of equal length. They must not contain NaN: a NaN compares as
//! neither better nor worse, which breaks the transitivity the fast algorithms rely on
//! (the optimizers turn a NaN score into a failed evaluation before it gets here).
//! Identical points never dominate each other, so every copy of a duplicated point is kept
//! and copies always share a front.

use std::cmp::Ordering;

/// True when `a` is no worse than `b` in every objective and strictly better in at least one.
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    debug_assert_eq!(a.len(), b.len());
    let mut strictly = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        if x < y {
            strictly = true;
        }
    }
    strictly
}

/// Lexicographic order of two points (first objective first), on `f64::total_cmp`.
fn lex(a: &[f64], b: &[f64]) -> Ordering {
    for (x, y) in a.iter().zip(b) {
        match x.total_cmp(y) {
            Ordering::Equal => {}
            o => return o,
        }
    }
    Ordering::Equal
}

/// Indices of `points` in lexicographic order, ties (identical points) by index.
///
/// Whatever dominates a point precedes it in this order, which is what lets the scans
/// below look only backwards.
fn lex_order(points: &[Vec<f64>]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&i, &j| lex(&points[i], &points[j]).then(i.cmp(&j)));
    order
}

/// Indices (ascending) of the points that no other point dominates. All copies of a
/// duplicated non-dominated point are kept.
///
/// One pass in lexicographic order: a point is checked against the front found so far only,
/// since anything dominating it is dominated by (or is) a front member that came earlier.
/// Cost O(n log n + n·|front|·d); 65,536 random points in 5-D take milliseconds.
pub fn non_dominated(points: &[Vec<f64>]) -> Vec<usize> {
    let mut front: Vec<usize> = Vec::new();
    for i in lex_order(points) {
        let p = &points[i];
        if !front.iter().any(|&f| dominates(&points[f], p)) {
            front.push(i);
        }
    }
    front.sort_unstable();
    front
}

/// Non-dominated sorting: `fronts[0]` is the non-dominated set, `fronts[1]` what is
/// non-dominated once `fronts[0]` is removed, and so on. Every index appears exactly once;
/// indices within a front are ascending.
///
/// Efficient non-dominated sort with sequential search: points are visited in lexicographic
/// order and each joins the first front none of whose members dominates it. All of a point's
/// dominators precede it, so that front is its rank. Cost O(n log n + n·(checks)), at worst
/// O(n²·d), much less when fronts are few.
pub fn fronts(points: &[Vec<f64>]) -> Vec<Vec<usize>> {
    let mut fronts: Vec<Vec<usize>> = Vec::new();
    for i in lex_order(points) {
        let p = &points[i];
        let k = fronts
            .iter()
            .position(|f| !f.iter().any(|&q| dominates(&points[q], p)));
        match k {
            Some(k) => fronts[k].push(i),
            None => fronts.push(vec![i]),
        }
    }
    for f in &mut fronts {
        f.sort_unstable();
    }
    fronts
}

/// Crowding distance (Deb et al. 2002) of the members of one front, `out[k]` for `front[k]`.
///
/// For each objective the members are ordered by value; the two extremes get infinity, an
/// inner member the gap between its neighbours divided by the objective's range over the
/// front. Objectives with zero range add nothing. Fronts of one or two members are all
/// extremes (infinite). Ties in value are ordered by index, so the result is deterministic.
pub fn crowding_distance(points: &[Vec<f64>], front: &[usize]) -> Vec<f64> {
    let n = front.len();
    let mut dist = vec![0.0; n];
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let m = points[front[0]].len();
    let mut order: Vec<usize> = (0..n).collect();
    let column = |obj: usize| -> Vec<f64> { front.iter().map(|&i| points[i][obj]).collect() };
    for col in (0..m).map(column) {
        let val = |k: usize| col[k];
        order.sort_by(|&a, &b| val(a).total_cmp(&val(b)).then(front[a].cmp(&front[b])));
        let lo = val(order[0]);
        let hi = val(order[n - 1]);
        dist[order[0]] = f64::INFINITY;
        dist[order[n - 1]] = f64::INFINITY;
        let range = hi - lo;
        if range <= 0.0 || !range.is_finite() {
            continue;
        }
        for w in order.windows(3) {
            dist[w[1]] += (val(w[2]) - val(w[0])) / range;
        }
    }
    dist
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// `n` points in `d` dimensions; `levels` > 0 rounds coordinates to that many values so
    /// that ties and exact duplicates occur.
    fn random_points(n: usize, d: usize, levels: u32, seed: u64) -> Vec<Vec<f64>> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                (0..d)
                    .map(|_| {
                        let u = rng.random::<f64>();
                        if levels > 0 {
                            (u * levels as f64).floor()
                        } else {
                            u
                        }
                    })
                    .collect()
            })
            .collect()
    }

    fn brute_non_dominated(points: &[Vec<f64>]) -> Vec<usize> {
        (0..points.len())
            .filter(|&i| !points.iter().any(|q| dominates(q, &points[i])))
            .collect()
    }

    fn brute_ranks(points: &[Vec<f64>]) -> Vec<usize> {
        // rank = length of the longest chain of dominators above the point
        let n = points.len();
        let mut rank = vec![usize::MAX; n];
        let mut left: Vec<usize> = (0..n).collect();
        let mut r = 0;
        while !left.is_empty() {
            let (now, later): (Vec<usize>, Vec<usize>) = left
                .iter()
                .partition(|&&i| !left.iter().any(|&j| dominates(&points[j], &points[i])));
            for &i in &now {
                rank[i] = r;
            }
            left = later;
            r += 1;
        }
        rank
    }

    #[test]
    fn dominance_basics() {
        assert!(dominates(&[1.0, 2.0], &[1.0, 3.0]));
        assert!(!dominates(&[1.0, 3.0], &[1.0, 2.0]));
        assert!(
            !dominates(&[1.0, 2.0], &[1.0, 2.0]),
            "equal points do not dominate"
        );
        assert!(!dominates(&[0.0, 3.0], &[1.0, 2.0]), "incomparable");
        assert!(dominates(&[-1.0], &[0.0]));
    }

    #[test]
    fn non_dominated_matches_brute_force() {
        for (seed, d, levels) in [
            (1, 2, 0),
            (2, 3, 0),
            (3, 5, 0),
            (4, 2, 6),
            (5, 3, 4),
            (6, 5, 3),
        ] {
            let pts = random_points(600, d, levels, seed);
            assert_eq!(
                non_dominated(&pts),
                brute_non_dominated(&pts),
                "d={d} levels={levels}"
            );
        }
    }

    #[test]
    fn duplicates_are_all_kept() {
        let pts = vec![
            vec![1.0, 1.0],
            vec![0.0, 2.0],
            vec![1.0, 1.0],
            vec![2.0, 2.0],
            vec![0.0, 2.0],
        ];
        assert_eq!(non_dominated(&pts), vec![0, 1, 2, 4]);
        assert_eq!(fronts(&pts), vec![vec![0, 1, 2, 4], vec![3]]);
    }

    #[test]
    fn fronts_match_brute_force_ranks() {
        for (seed, d, levels) in [(7, 2, 0), (8, 3, 0), (9, 5, 0), (10, 2, 5), (11, 4, 3)] {
            let pts = random_points(400, d, levels, seed);
            let fr = fronts(&pts);
            let ranks = brute_ranks(&pts);
            let mut seen = vec![false; pts.len()];
            for (r, f) in fr.iter().enumerate() {
                assert!(f.windows(2).all(|w| w[0] < w[1]));
                for &i in f {
                    assert_eq!(ranks[i], r, "point {i} d={d}");
                    assert!(!seen[i]);
                    seen[i] = true;
                }
            }
            assert!(seen.iter().all(|&s| s));
            assert_eq!(fr[0], non_dominated(&pts));
        }
    }

    #[test]
    fn non_dominated_is_fast_on_65536_points_in_5d() {
        let pts = random_points(65_536, 5, 0, 12);
        let t = std::time::Instant::now();
        let nd = non_dominated(&pts);
        let secs = t.elapsed().as_secs_f64();
        // spot-check the answer on a sample against the definition
        let sample: Vec<usize> = (0..pts.len()).step_by(97).collect();
        let is_nd: std::collections::HashSet<usize> = nd.iter().copied().collect();
        for &i in &sample {
            let brute = !pts.iter().any(|q| dominates(q, &pts[i]));
            assert_eq!(is_nd.contains(&i), brute, "point {i}");
        }
        assert!(
            nd.len() > 100,
            "a 5-D random cloud has a large front, got {}",
            nd.len()
        );
        assert!(secs < 2.0, "took {secs} s");
    }

    #[test]
    fn crowding_distance_by_hand() {
        // a front of four points on a line from (0,3) to (3,0)
        let pts = vec![
            vec![0.0, 3.0],
            vec![2.0, 1.0],
            vec![1.0, 2.0],
            vec![3.0, 0.0],
        ];
        let cd = crowding_distance(&pts, &[0, 1, 2, 3]);
        assert!(cd[0].is_infinite() && cd[3].is_infinite());
        // each inner point: (2/3) per objective
        assert!((cd[1] - 4.0 / 3.0).abs() < 1e-12, "{}", cd[1]);
        assert!((cd[2] - 4.0 / 3.0).abs() < 1e-12, "{}", cd[2]);
        // an uneven spacing gives the crowded point less
        let pts = vec![
            vec![0.0, 4.0],
            vec![0.5, 3.5],
            vec![1.0, 3.0],
            vec![4.0, 0.0],
        ];
        let cd = crowding_distance(&pts, &[0, 1, 2, 3]);
        // point 1: (1/4 + 1/4); point 2: (3.5/4 + 3.5/4)
        assert!(
            (cd[1] - 0.5).abs() < 1e-12 && (cd[2] - 1.75).abs() < 1e-12,
            "{cd:?}"
        );
        assert_eq!(crowding_distance(&pts, &[1, 2]), vec![f64::INFINITY; 2]);
    }
}
