//! The non-dominated set of an NSGA-II run over its own objectives (`[optimize] objectives`),
//! read from its parts, with only the K&C-feasible designs where the study constrains the
//! K&C ranges, its knee and its C1: `_result.json`'s `front`. (The archive's front is over
//! the criteria of `[objectives]`, goal attainment's space, not over NSGA-II's.)

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::archive::{Candidate, candidates_at};
use super::rows::{self, DesignPoint};
use super::{Method, OptimizeError, OptimizeSpec, Problem};
use crate::model::criteria::CriterionId;
use crate::run::row::Named;
use crate::search::pareto;

/// How the knee is chosen, in words (the figure's notes and docs/results-directories.md say
/// the same).
pub const KNEE_RULE: &str = "the knee: of two objectives, the front's design farthest from the line through its two extremes, in objectives relative to C0";

/// How an NSGA-II run over `objectives` objectives of its own picks its C1 from the front:
/// of one, the best; of two, the knee ([`KNEE_RULE`]); of more, the design whose largest
/// objective relative to C0 is least.
pub fn c1_rule(objectives: usize) -> &'static str {
    match objectives {
        1 => "the best",
        2 => "the knee",
        _ => "the design whose largest objective relative to C0 is least",
    }
}

/// Whether `method`'s run of `spec` optimised objectives of its own, not goal attainment's
/// criteria of `problem`: NSGA-II over other objectives than `[objectives]`' criteria, or
/// constrained. Its C1 is then the front's ([`c1_rule`]) and it reports no gamma.
pub fn own_objectives(method: Method, spec: &OptimizeSpec, problem: &Problem) -> bool {
    method == Method::Nsga2 && (spec.kc_in_range || spec.objectives != problem.objectives.criteria)
}

/// The criteria a run of `method` on `spec`'s `problem` reports: the problem's and, for a run
/// over objectives of its own ([`own_objectives`]), those too.
pub fn reported(method: Method, spec: &OptimizeSpec, problem: &Problem) -> Vec<CriterionId> {
    let mut shown = problem.reported();
    if own_objectives(method, spec, problem) {
        for c in &spec.objectives {
            if !shown.contains(c) {
                shown.push(*c);
            }
        }
    }
    shown
}

/// The run's front over its own objectives.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct OwnFront {
    /// The objectives, by name, in the file's order.
    pub objectives: Vec<String>,
    /// Only designs with every K&C response within its range take part.
    pub kc_in_range: bool,
    /// The designs that took part (finished, finite and, where constrained, feasible).
    pub designs: usize,
    /// C0's objectives, registry units.
    pub c0: Vec<f64>,
    /// The non-dominated designs, by the first objective ascending.
    pub points: Vec<FrontPoint>,
    /// The knee's position in `points` (two objectives and at least one point).
    pub knee: Option<usize>,
    /// C1's position in `points` ([`c1_rule`]; none without points).
    #[serde(default)]
    pub c1: Option<usize>,
}

/// A design of the front.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct FrontPoint {
    pub generation: u64,
    pub index: u64,
    /// Its stiffnesses.
    #[serde(default)]
    pub k_kN_per_mm: [f64; 5],
    /// Its design factors by name (MODEL.md 2.1); absent for a study without them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub factors: Option<Named>,
    /// Its objectives in registry units, in the order of [`OwnFront::objectives`].
    pub values: Vec<f64>,
    /// Them relative to C0's.
    pub relative_to_c0: Vec<f64>,
}

impl OwnFront {
    /// The front of the run of `spec` on `problem` in `dir`, from its parts, with each
    /// point's candidate as the parts hold it (its first event's row), in the points' order.
    pub fn of_dir(
        dir: &Path,
        problem: &Problem,
        spec: &OptimizeSpec,
    ) -> Result<(Self, Vec<Candidate>), OptimizeError> {
        let table = super::layout().read_dir(dir)?;
        let objectives: Vec<CriterionId> = spec.objectives.clone();
        let in_dir = |m: String| OptimizeError::Rows(format!("{}: {m}", dir.display()));
        let feasible = rows::feasible_rows(&table, spec.kc_in_range).map_err(in_dir)?;
        let designs = rows::design_points(&table, &objectives, &|r| feasible[r]).map_err(in_dir)?;
        let c0: Vec<f64> = objectives.iter().map(|c| problem.c0()[c.index()]).collect();
        let mut front = Self::of_designs(&objectives, spec.kc_in_range, &designs, c0);
        let at: Vec<(u64, u64)> = front
            .points
            .iter()
            .map(|p| (p.generation, p.index))
            .collect();
        let held = candidates_at(&table, problem.model(), &at)
            .map_err(in_dir)?
            .into_iter()
            .collect::<Option<Vec<Candidate>>>()
            .ok_or_else(|| in_dir("a front design's row is missing".into()))?;
        for (p, c) in front.points.iter_mut().zip(&held) {
            p.k_kN_per_mm = c.k_kn_per_mm;
            p.factors = c.factors.clone();
        }
        Ok((front, held))
    }

    /// The front of `designs` over `objectives`, relative to `c0`'s values.
    pub fn of_designs(
        objectives: &[CriterionId],
        kc_in_range: bool,
        designs: &[DesignPoint],
        c0: Vec<f64>,
    ) -> Self {
        let points: Vec<Vec<f64>> = designs.iter().map(|d| d.point.clone()).collect();
        let mut front: Vec<FrontPoint> = pareto::non_dominated(&points)
            .into_iter()
            .map(|m| {
                let d = &designs[m];
                FrontPoint {
                    generation: d.generation,
                    index: d.index,
                    k_kN_per_mm: [f64::NAN; 5],
                    factors: None,
                    values: d.point.clone(),
                    relative_to_c0: d.point.iter().zip(&c0).map(|(v, c)| v / c).collect(),
                }
            })
            .collect();
        front.sort_by(|a, b| a.values[0].total_cmp(&b.values[0]));
        let knee = knee(&front);
        let c1 = knee.or_else(|| least_largest(&front));
        Self {
            objectives: objectives.iter().map(|c| c.name().to_string()).collect(),
            kc_in_range,
            designs: designs.len(),
            c0,
            points: front,
            knee,
            c1,
        }
    }

    /// A few lines for stdout: the front's size, its extremes and its knee.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let names = self.objectives.join(", ");
        let _ = writeln!(
            out,
            "\nfront over [{names}]: {} non-dominated of {} designs{}",
            self.points.len(),
            self.designs,
            if self.kc_in_range {
                " with every K&C response in range"
            } else {
                ""
            }
        );
        let row = |out: &mut String, label: &str, p: &FrontPoint| {
            let values: Vec<String> = self
                .objectives
                .iter()
                .zip(p.values.iter().zip(&p.relative_to_c0))
                .map(|(n, (v, r))| {
                    let (unit, scale) = CriterionId::from_name(n).map_or(("", 1.0), |c| c.shown());
                    format!("{n} {:.4e} {unit} ({r:.3} of C0)", v * scale)
                })
                .collect();
            let _ = writeln!(out, "  {label:<14}{}", values.join(", "));
        };
        if let (Some(first), Some(last)) = (self.points.first(), self.points.last()) {
            row(&mut out, &format!("lowest {}", self.objectives[0]), first);
            if let Some(k) = self.knee {
                row(&mut out, "knee (C1)", &self.points[k]);
            } else if let Some(c) = self.c1 {
                row(&mut out, "C1", &self.points[c]);
            }
            row(&mut out, &format!("highest {}", self.objectives[0]), last);
        }
        out
    }
}

/// [`KNEE_RULE`] over `front` (sorted by its first objective); None unless two objectives.
pub fn knee(front: &[FrontPoint]) -> Option<usize> {
    let (first, last) = (front.first()?, front.last()?);
    if first.relative_to_c0.len() != 2 {
        return None;
    }
    let (a, b) = (&first.relative_to_c0, &last.relative_to_c0);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let distance = |p: &FrontPoint| {
        let q = &p.relative_to_c0;
        (dy * (q[0] - a[0]) - dx * (q[1] - a[1])).abs()
    };
    (0..front.len()).max_by(|&i, &j| distance(&front[i]).total_cmp(&distance(&front[j])))
}

/// The design of `front` whose largest objective relative to C0 is least (ties: the first).
fn least_largest(front: &[FrontPoint]) -> Option<usize> {
    let largest = |p: &FrontPoint| p.relative_to_c0.iter().copied().fold(f64::NAN, f64::max);
    (0..front.len()).min_by(|&i, &j| largest(&front[i]).total_cmp(&largest(&front[j])))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn point(values: [f64; 2]) -> FrontPoint {
        FrontPoint {
            generation: 0,
            index: 0,
            k_kN_per_mm: [1.0; 5],
            factors: None,
            values: values.to_vec(),
            relative_to_c0: values.to_vec(),
        }
    }

    #[test]
    fn the_knee_is_the_point_farthest_below_the_line_through_the_extremes() {
        let front: Vec<FrontPoint> = [[0.1, 1.0], [0.2, 0.5], [0.3, 0.2], [1.0, 0.1]]
            .into_iter()
            .map(point)
            .collect();
        assert_eq!(knee(&front), Some(2));
        assert_eq!(knee(&front[..1]), Some(0));
        assert_eq!(knee(&[]), None);
        let three = FrontPoint {
            relative_to_c0: vec![1.0, 2.0, 3.0],
            ..point([1.0, 2.0])
        };
        assert_eq!(knee(&[three]), None);
    }

    #[test]
    fn the_front_keeps_the_non_dominated_designs_sorted_relative_to_c0() {
        let d = |index: u64, point: [f64; 2]| DesignPoint {
            generation: 1,
            index,
            rows: vec![index as usize],
            point: point.to_vec(),
        };
        let designs = [
            d(0, [4.0, 1.0]),
            d(1, [1.0, 4.0]),
            d(2, [4.0, 4.0]),
            d(3, [2.0, 2.0]),
        ];
        let f = OwnFront::of_designs(
            &[CriterionId::R4, CriterionId::COMPLIANCE],
            true,
            &designs,
            vec![2.0, 2.0],
        );
        let order: Vec<u64> = f.points.iter().map(|p| p.index).collect();
        assert_eq!(order, [1, 3, 0]);
        assert_eq!(f.points[1].relative_to_c0, [1.0, 1.0]);
        assert_eq!(f.designs, 4);
        assert_eq!(f.knee, Some(1));
        assert_eq!(f.objectives, ["r4", "compliance"]);
    }
}
