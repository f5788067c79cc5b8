//! Exact hypervolume of a set of score vectors (minimizing) against a reference point, by WFG.

use thiserror::Error;

use super::pareto::non_dominated;

/// Why a hypervolume could not be computed.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum HypervolumeError {
    /// A point's length differs from the reference point's.
    #[error("point {index} has {got} objectives, the reference point has {expected}")]
    DimensionMismatch {
        /// Index of the offending point.
        index: usize,
        /// Length of the reference point.
        expected: usize,
        /// Length of the point.
        got: usize,
    },
    /// The reference point is empty.
    #[error("the reference point has no objectives")]
    NoObjectives,
}

/// Volume of the union of the boxes [p, reference] over `points`: the region that some point
/// dominates and that dominates the reference (minimization).
///
/// Only points strictly better than the reference in every objective contribute; the others
/// (including any with a NaN) add nothing. The value is exact up to floating-point rounding
/// for any number of objectives; the cost grows quickly with it, and 5 objectives with a few
/// hundred non-dominated points take milliseconds.
///
/// Method: WFG (While, Bradstreet, Barone 2012) with the points sorted worst-first in the last
/// objective, so that each point's limit set (its intersections with the later points) shares
/// that point's last coordinate and the exclusive volume is a slab of a (d-1)-dimensional
/// hypervolume. Two objectives are done by a sweep.
pub fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> Result<f64, HypervolumeError> {
    let d = reference.len();
    if d == 0 {
        return Err(HypervolumeError::NoObjectives);
    }
    if let Some((index, p)) = points.iter().enumerate().find(|(_, p)| p.len() != d) {
        return Err(HypervolumeError::DimensionMismatch {
            index,
            expected: d,
            got: p.len(),
        });
    }
    let inside: Vec<Vec<f64>> = points
        .iter()
        .filter(|p| p.iter().zip(reference).all(|(x, r)| x < r))
        .cloned()
        .collect();
    Ok(wfg(prune(inside), reference))
}

/// The non-dominated points of `points` with duplicates removed (a copy adds no volume).
fn prune(points: Vec<Vec<f64>>) -> Vec<Vec<f64>> {
    let mut nd: Vec<Vec<f64>> = non_dominated(&points)
        .into_iter()
        .map(|i| points[i].clone())
        .collect();
    nd.sort_by(|a, b| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    nd.dedup();
    nd
}

/// Hypervolume of mutually non-dominated, distinct points, all strictly inside `r`.
fn wfg(mut pts: Vec<Vec<f64>>, r: &[f64]) -> f64 {
    let d = r.len();
    match pts.len() {
        0 => return 0.0,
        1 => return pts[0].iter().zip(r).map(|(x, r)| r - x).product(),
        _ => {}
    }
    if d == 1 {
        return r[0] - pts.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min);
    }
    if d == 2 {
        // non-dominated and distinct: ascending in the first objective means descending in
        // the second, so the union is a staircase
        pts.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let mut vol = 0.0;
        for (k, p) in pts.iter().enumerate() {
            let next_x = pts.get(k + 1).map_or(r[0], |q| q[0]);
            vol += (next_x - p[0]) * (r[1] - p[1]);
        }
        return vol;
    }
    let last = d - 1;
    pts.sort_by(|a, b| b[last].total_cmp(&a[last]));
    let r_low = &r[..last];
    let mut vol = 0.0;
    for k in 0..pts.len() {
        let p = &pts[k];
        let height = r[last] - p[last];
        let base: f64 = p[..last].iter().zip(r_low).map(|(x, r)| r - x).product();
        // the later points all lie at or below p in the last objective, so p's box meets
        // theirs in boxes whose last side is p's: a (d-1)-dimensional problem
        let limit: Vec<Vec<f64>> = pts[k + 1..]
            .iter()
            .map(|q| p[..last].iter().zip(q).map(|(a, b)| a.max(*b)).collect())
            .collect();
        let covered = wfg(prune(limit), r_low);
        vol += height * (base - covered);
    }
    vol
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Union volume by the grid of all coordinates: each cell of that grid lies wholly inside
    /// or wholly outside every box, so summing the covered cells is exact.
    fn brute(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let inside: Vec<&Vec<f64>> = points
            .iter()
            .filter(|p| p.iter().zip(r).all(|(x, r)| x < r))
            .collect();
        let d = r.len();
        let axes: Vec<Vec<f64>> = (0..d)
            .map(|j| {
                let mut a: Vec<f64> = inside.iter().map(|p| p[j]).collect();
                a.push(r[j]);
                a.sort_by(f64::total_cmp);
                a.dedup();
                a
            })
            .collect();
        let cells: Vec<usize> = axes.iter().map(|a| a.len() - 1).collect();
        let total: usize = cells.iter().product();
        let mut vol = 0.0;
        let mut idx = vec![0usize; d];
        for _ in 0..total {
            let lo: Vec<f64> = (0..d).map(|j| axes[j][idx[j]]).collect();
            if inside
                .iter()
                .any(|p| p.iter().zip(&lo).all(|(x, l)| x <= l))
            {
                vol += (0..d)
                    .map(|j| axes[j][idx[j] + 1] - axes[j][idx[j]])
                    .product::<f64>();
            }
            for j in 0..d {
                idx[j] += 1;
                if idx[j] < cells[j] {
                    break;
                }
                idx[j] = 0;
            }
        }
        vol
    }

    fn random_front(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
        // points near the simplex sum = 1, jittered so some dominate others; a few beyond the
        // reference point 1 so the filter is exercised
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..n)
            .map(|_| {
                let mut p: Vec<f64> = (0..d).map(|_| rng.random::<f64>()).collect();
                let s: f64 = p.iter().sum::<f64>() / (0.7 + 0.5 * rng.random::<f64>());
                p.iter_mut().for_each(|x| *x /= s);
                p
            })
            .collect()
    }

    #[test]
    fn matches_the_grid_count_in_2_to_5_dimensions() {
        for (d, n, trials) in [(2, 40, 10), (3, 25, 10), (4, 12, 8), (5, 8, 6)] {
            for t in 0..trials {
                let pts = random_front(n, d, 100 * d as u64 + t);
                let r = vec![1.0; d];
                let exact = brute(&pts, &r);
                let hv = hypervolume(&pts, &r).unwrap();
                assert!(exact > 0.0);
                assert!(
                    (hv - exact).abs() <= 1e-12 * exact.max(1.0),
                    "d={d} trial {t}: wfg {hv} grid {exact}"
                );
            }
        }
    }

    #[test]
    fn integer_points_with_ties_and_duplicates() {
        // ties in every coordinate and exact copies, where the sorts' tie handling matters
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for d in 2..=5 {
            for _ in 0..5 {
                let pts: Vec<Vec<f64>> = (0..10)
                    .map(|_| {
                        (0..d)
                            .map(|_| (rng.random::<f64>() * 4.0).floor())
                            .collect()
                    })
                    .collect();
                let r = vec![4.0; d];
                assert_eq!(hypervolume(&pts, &r).unwrap(), brute(&pts, &r), "d={d}");
            }
        }
    }

    #[test]
    fn known_values() {
        assert_eq!(hypervolume(&[vec![0.25, 0.5]], &[1.0, 1.0]).unwrap(), 0.375);
        assert_eq!(
            hypervolume(&[vec![0.5; 5]], &[1.0; 5]).unwrap(),
            0.5f64.powi(5)
        );
        // two boxes in 3-D by inclusion-exclusion: 0.5 + 0.5 - 0.25
        let two = [vec![0.0, 0.0, 0.5], vec![0.0, 0.5, 0.0]];
        assert_eq!(hypervolume(&two, &[1.0; 3]).unwrap(), 0.75);
        // on the reference point, beyond it, or NaN: nothing
        let none = [vec![1.0, 0.0], vec![2.0, -1.0], vec![f64::NAN, 0.0]];
        assert_eq!(hypervolume(&none, &[1.0, 1.0]).unwrap(), 0.0);
        assert_eq!(hypervolume(&[], &[1.0, 1.0]).unwrap(), 0.0);
        // ZDT1's front f2 = 1 - sqrt(f1) against (1,1): 2/3, approached from below by a
        // staircase of 1001 points (error about half the spacing)
        let zdt1: Vec<Vec<f64>> = (0..=1000)
            .map(|i| {
                let f1 = i as f64 / 1000.0;
                vec![f1, 1.0 - f1.sqrt()]
            })
            .collect();
        let hv = hypervolume(&zdt1, &[1.0, 1.0]).unwrap();
        assert!(hv < 2.0 / 3.0 && hv > 2.0 / 3.0 - 1e-3, "{hv}");
    }

    #[test]
    fn dominated_points_add_nothing() {
        let pts = random_front(30, 4, 9);
        let r = [1.2; 4];
        let hv = hypervolume(&pts, &r).unwrap();
        let mut more = pts.clone();
        more.extend(
            pts.iter()
                .map(|p| p.iter().map(|x| x + 0.01).collect::<Vec<_>>()),
        );
        more.extend(pts.iter().cloned());
        assert_eq!(hypervolume(&more, &r).unwrap(), hv);
    }

    #[test]
    fn errors() {
        assert_eq!(
            hypervolume(&[vec![0.0, 0.0], vec![0.0]], &[1.0, 1.0]),
            Err(HypervolumeError::DimensionMismatch {
                index: 1,
                expected: 2,
                got: 1
            })
        );
        assert_eq!(hypervolume(&[], &[]), Err(HypervolumeError::NoObjectives));
    }

    #[test]
    fn five_objectives_with_a_few_hundred_points_is_quick() {
        // points on the positive unit sphere: all mutually non-dominated
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let pts: Vec<Vec<f64>> = (0..300)
            .map(|_| {
                let p: Vec<f64> = (0..5).map(|_| rng.random::<f64>() + 1e-3).collect();
                let n = p.iter().map(|x| x * x).sum::<f64>().sqrt();
                p.iter().map(|x| x / n).collect()
            })
            .collect();
        let t = std::time::Instant::now();
        let hv = hypervolume(&pts, &[1.0; 5]).unwrap();
        let secs = t.elapsed().as_secs_f64();
        eprintln!("hypervolume of 300 points in 5-D: {hv} in {secs} s");
        // every dominated box lies outside the unit ball, so the volume is below the cube's
        // less the ball's positive orthant (the 5-ball is 8 pi^2 / 15)
        let orthant_ball = 8.0 * std::f64::consts::PI.powi(2) / 15.0 / 32.0;
        assert!(hv > 0.0 && hv < 1.0 - orthant_ball, "{hv}");
        assert!(secs < 2.0, "took {secs} s");
    }
}
