//! The archive of a run: the best design by gamma and the non-dominated designs of
//! everything evaluated, kept up to date a generation at a time.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use super::Problem;
use crate::model::objectives::{Criteria, CriterionId};
use crate::model::params::{KN_PER_MM, RODS};
use crate::model::{Design, Model};
use crate::run::row::Named;
use crate::run::store::schema::FACTOR_PREFIX;
use crate::run::store::{MissingColumn, Table, names};
use crate::search::hypervolume::hypervolume;
use crate::search::pareto::dominates;

/// One evaluated candidate as the loop keeps it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Its position in its generation's batch (the row's `index`).
    pub index: u64,
    #[serde(rename = "k_kN_per_mm")]
    pub k_kn_per_mm: [f64; RODS],
    /// The design factors' values by name (MODEL.md 2.1); absent for a study without them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub factors: Option<Named>,
    /// Every criterion of the registry.
    pub criteria: Criteria,
    pub gamma: f64,
    pub generation: u64,
    pub instance: u64,
}

impl Candidate {
    /// Its design, from its stiffnesses as the rows hold them (the product that
    /// `Design::from_kn_per_mm` forms, without its box check: a kept candidate was in the
    /// box when it was evaluated).
    pub fn design(&self) -> Design {
        let values = self
            .factors
            .iter()
            .flat_map(|f| f.0.iter().map(|(_, x)| *x));
        Design::unchecked(self.k_kn_per_mm.map(|k| k * KN_PER_MM)).with_factors(values.collect())
    }
}

/// The best design and the non-dominated designs of everything evaluated. The checkpoint
/// holds the front as references to its rows (generation, index); a resumed run reads the
/// rows back from the parts, which hold the same numbers bit for bit.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Archive {
    pub best: Option<Candidate>,
    /// Non-dominated over the chosen criteria relative to C0, without copies.
    #[serde(skip)]
    pub front: Vec<Candidate>,
    /// (generation, index) of each front member, in front order.
    front_rows: Vec<(u64, u64)>,
    /// The front's hypervolume, when it is known for the front as it is.
    pub hypervolume: Option<f64>,
}

impl Archive {
    /// Adds a generation's candidates, the front over the chosen criteria relative to C0.
    pub fn add(&mut self, problem: &Problem, new: Vec<Candidate>) {
        self.add_by(new, |r| problem.front_point(r));
    }

    /// Adds `new`, the front over `point` of each candidate's criteria.
    fn add_by(&mut self, new: Vec<Candidate>, point: impl Fn(&Criteria) -> Vec<f64>) {
        for c in &new {
            if self.best.as_ref().is_none_or(|b| c.gamma < b.gamma) {
                self.best = Some(c.clone());
            }
        }
        // Incremental: a newcomer joins unless a member (or an earlier newcomer) dominates or
        // equals it, and the members it dominates leave; the old members are mutually
        // non-dominated already.
        let mut points: Vec<Vec<f64>> = self.front.iter().map(|c| point(&c.criteria)).collect();
        let mut changed = false;
        for c in new {
            let p = point(&c.criteria);
            if points.iter().any(|q| q == &p || dominates(q, &p)) {
                continue;
            }
            let mut k = 0;
            while k < points.len() {
                if dominates(&p, &points[k]) {
                    points.swap_remove(k);
                    self.front.swap_remove(k);
                } else {
                    k += 1;
                }
            }
            points.push(p);
            self.front.push(c);
            changed = true;
        }
        if changed {
            self.hypervolume = None;
            self.front_rows = self.front.iter().map(|c| (c.generation, c.index)).collect();
        }
    }

    /// Fills the front from `table`, the rows of the parts (the first event's), after a
    /// restore.
    pub fn restore_front(&mut self, table: &Table, model: &Model) -> Result<(), String> {
        self.front = candidates_at(table, model, &self.front_rows)?
            .into_iter()
            .collect::<Option<Vec<_>>>()
            .ok_or("a front member's row is missing from the parts")?;
        Ok(())
    }

    /// Hypervolume of the front's normalized criteria against C0 = (1, .., 1), computed
    /// when the front changed.
    pub fn hypervolume(&mut self, problem: &Problem) -> f64 {
        if let Some(h) = self.hypervolume {
            return h;
        }
        let points: Vec<Vec<f64>> = self
            .front
            .iter()
            .map(|c| problem.front_point(&c.criteria))
            .collect();
        let reference = vec![1.0; problem.objectives.criteria.len()];
        let h = hypervolume(&points, &reference).unwrap_or(f64::NAN);
        self.hypervolume = Some(h);
        h
    }
}

/// The candidates (generation, index) `wanted` as the rows of `table` (the parts of a run of
/// `model`'s study) hold them on the first event, in `wanted`'s order; None for one that no
/// row holds.
pub fn candidates_at(
    table: &Table,
    model: &Model,
    wanted: &[(u64, u64)],
) -> Result<Vec<Option<Candidate>>, String> {
    let need: HashMap<(u64, u64), usize> =
        wanted.iter().enumerate().map(|(n, r)| (*r, n)).collect();
    let missing = |e: MissingColumn| e.to_string();
    let col = |name: &str| table.require_f64s(name).map_err(missing);
    let generation = table.require_u64s(names::GENERATION).map_err(missing)?;
    let index = table.require_u64s(names::INDEX).map_err(missing)?;
    let instance = table.require_u64s(names::INSTANCE).map_err(missing)?;
    let event = table.u64s(names::EVENT);
    let gamma = col(names::GAMMA)?;
    // A criterion the run does not compute (brake_band where it does not ask for it) has
    // no column: NaN, as in its evaluations.
    let none = vec![None; table.rows()];
    let r: Vec<&[Option<f64>]> = CriterionId::ALL
        .iter()
        .map(|c| match c.computed(model) {
            true => col(c.entry().column),
            false => Ok(none.as_slice()),
        })
        .collect::<Result<_, _>>()?;
    let k: Vec<&[Option<f64>]> = (1..=RODS)
        .map(|i| col(&names::design_k(i)))
        .collect::<Result<_, _>>()?;
    let factor_names: Vec<String> = model
        .params
        .design
        .factors
        .iter()
        .map(|f| f.name.clone())
        .collect();
    let factors: Vec<&[Option<f64>]> = factor_names
        .iter()
        .map(|n| col(&format!("{FACTOR_PREFIX}{n}")))
        .collect::<Result<_, _>>()?;
    let mut out: Vec<Option<Candidate>> = vec![None; wanted.len()];
    for row in 0..table.rows() {
        let (Some(g), Some(i)) = (generation[row], index[row]) else {
            continue;
        };
        if event.is_some_and(|e| e[row] != Some(0)) {
            continue;
        }
        if let Some(&n) = need.get(&(g, i)) {
            let value = |c: &[Option<f64>]| c[row].unwrap_or(f64::NAN);
            out[n] = Some(Candidate {
                index: i,
                k_kn_per_mm: std::array::from_fn(|j| value(k[j])),
                factors: (!factors.is_empty()).then(|| {
                    Named(
                        factor_names
                            .iter()
                            .cloned()
                            .zip(factors.iter().map(|c| value(c)))
                            .collect(),
                    )
                }),
                criteria: std::array::from_fn(|j| {
                    CriterionId::ALL[j].from_column(value(r[j]), model)
                }),
                gamma: value(gamma),
                generation: g,
                instance: instance[row].unwrap_or(0),
            });
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::store::Values;
    use crate::search::stream::Stream;

    /// The model of a study that asks for brake_band, so that every criterion has a column.
    fn model() -> Model {
        let mut p = crate::model::Params::default();
        p.kc.brake_band = true;
        Model::new(p).unwrap()
    }

    /// The front over r1..r3: the criteria the tests choose.
    fn point(r: &Criteria) -> Vec<f64> {
        r[..3].to_vec()
    }

    /// `n` candidates of generation `generation`, criteria drawn from a few levels so that
    /// ties and copies happen.
    fn candidates(rng: &mut Stream, generation: u64, n: usize) -> Vec<Candidate> {
        (0..n)
            .map(|i| Candidate {
                index: i as u64,
                k_kn_per_mm: std::array::from_fn(|_| rng.uniform()),
                factors: None,
                // r1..r5 from a few levels; the others (whose columns are scaled) 0, so that
                // the parts hold them exactly.
                criteria: std::array::from_fn(|j| {
                    if j < 5 {
                        rng.below(6) as f64 / 5.0
                    } else {
                        0.0
                    }
                }),
                gamma: rng.uniform(),
                generation,
                instance: rng.below(3) as u64,
            })
            .collect()
    }

    /// The front by brute force: every candidate nothing dominates, the first of copies.
    fn brute_front(all: &[Candidate]) -> Vec<(u64, u64)> {
        let p: Vec<Vec<f64>> = all.iter().map(|c| point(&c.criteria)).collect();
        let mut rows: Vec<(u64, u64)> = (0..all.len())
            .filter(|&k| {
                !p.iter().any(|q| dominates(q, &p[k])) && !p[..k].iter().any(|q| q == &p[k])
            })
            .map(|k| (all[k].generation, all[k].index))
            .collect();
        rows.sort();
        rows
    }

    fn rows_of(front: &[Candidate]) -> Vec<(u64, u64)> {
        let mut rows: Vec<(u64, u64)> = front.iter().map(|c| (c.generation, c.index)).collect();
        rows.sort();
        rows
    }

    /// The parts' rows of `all`, as `restore_front` reads them.
    fn table(all: &[Candidate]) -> Table {
        let f = |get: &dyn Fn(&Candidate) -> f64| {
            Values::F64(all.iter().map(|c| Some(get(c))).collect())
        };
        let u = |get: &dyn Fn(&Candidate) -> u64| {
            Values::U64(all.iter().map(|c| Some(get(c))).collect())
        };
        let mut columns = vec![
            (names::GENERATION.to_string(), u(&|c| c.generation)),
            (names::INDEX.to_string(), u(&|c| c.index)),
            (names::INSTANCE.to_string(), u(&|c| c.instance)),
            (names::GAMMA.to_string(), f(&|c| c.gamma)),
        ];
        for c in CriterionId::ALL {
            // r1..r5 are their columns' numbers, the others 0 in the tests' candidates.
            columns.push((c.entry().column.to_string(), f(&|k| k.criteria[c.index()])));
        }
        for j in 0..5 {
            columns.push((names::design_k(j + 1), f(&|c| c.k_kn_per_mm[j])));
        }
        Table { columns }
    }

    #[test]
    fn the_incremental_front_is_the_brute_force_front() {
        for seed in 0..20 {
            let mut rng = Stream::new(seed);
            let mut archive = Archive::default();
            let mut all = Vec::new();
            for generation in 1..=8 {
                let n = 1 + rng.below(40);
                let new = candidates(&mut rng, generation, n);
                all.extend(new.iter().cloned());
                archive.add_by(new, point);
                assert_eq!(rows_of(&archive.front), brute_front(&all), "seed {seed}");
                let best = all.iter().map(|c| c.gamma).fold(f64::INFINITY, f64::min);
                assert_eq!(archive.best.as_ref().map(|b| b.gamma), Some(best));
            }
        }
    }

    #[test]
    fn a_criterion_the_run_does_not_compute_is_restored_as_nan_without_its_column() {
        let mut rng = Stream::new(7);
        let mut archive = Archive::default();
        let all = candidates(&mut rng, 1, 30);
        archive.add_by(all.clone(), point);
        let mut t = table(&all);
        let brake = CriterionId::BRAKE_BAND;
        t.columns.retain(|(name, _)| name != brake.entry().column);
        let mut back: Archive =
            serde_json::from_str(&serde_json::to_string(&archive).unwrap()).unwrap();
        let linear = Model::new(crate::model::Params::default()).unwrap();
        back.restore_front(&t, &linear).unwrap();
        assert!(!back.front.is_empty());
        for (a, b) in back.front.iter().zip(&archive.front) {
            assert!(a.criteria[brake.index()].is_nan());
            assert_eq!(a.criteria[..5], b.criteria[..5]);
        }
        // Where the run computes it, its column is required.
        let err = back.restore_front(&t, &model()).unwrap_err();
        assert!(err.contains(brake.entry().column), "{err}");
    }

    #[test]
    fn a_restored_front_is_the_front_it_was() {
        for seed in 0..10 {
            let mut rng = Stream::new(100 + seed);
            let mut archive = Archive::default();
            let mut all = Vec::new();
            for generation in 1..=5 {
                let new = candidates(&mut rng, generation, 30);
                all.extend(new.iter().cloned());
                archive.add_by(new, point);
            }
            let saved = serde_json::to_string(&archive).unwrap();
            let mut back: Archive = serde_json::from_str(&saved).unwrap();
            assert!(back.front.is_empty());
            back.restore_front(&table(&all), &model()).unwrap();
            assert_eq!(back, archive, "seed {seed}");
            // It goes on as the one that was never saved.
            let new = candidates(&mut rng, 6, 30);
            archive.add_by(new.clone(), point);
            back.add_by(new, point);
            assert_eq!(back, archive, "seed {seed}");
        }
    }

    #[test]
    fn a_front_row_missing_from_the_parts_is_an_error() {
        let mut rng = Stream::new(7);
        let mut archive = Archive::default();
        let all = candidates(&mut rng, 1, 20);
        archive.add_by(all.clone(), point);
        let mut back: Archive =
            serde_json::from_str(&serde_json::to_string(&archive).unwrap()).unwrap();
        assert!(back.restore_front(&table(&all[..0]), &model()).is_err());
    }
}
