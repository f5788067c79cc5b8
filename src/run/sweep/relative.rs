//! Rows relative to a reference design (`[sweep] reference_kn_per_mm`): each row's criteria
//! also divided by those of the reference evaluated on the row's own car (its design
//! factors' values, MODEL.md 2.1) and event, as `optimize` gives a design's criteria relative
//! to C0 (MODEL.md 5). A row holds, for each of the scenario's `[objectives]` criteria (default
//! r1..r5), r_i / r_i(reference), and gamma = max_i (r_i / r_i(reference) - g_i) / w_i over
//! them ([`Objectives::attainment`], optimize's gamma: with the default goals and weights the
//! largest ratio). With several events a row's gamma is its own event's; optimize's
//! aggregates the events.
//!
//! The reference is evaluated once per distinct car and event, in the same backend batch as
//! the designs that need it ([`Cache`]): a sweep without factors evaluates it once per event,
//! a factor sweep once per car.

use std::collections::HashMap;

use serde::{Deserialize, Serialize};

use crate::backend::Evaluation;
use crate::model::criteria::{self, Criteria};
use crate::model::objectives::Objectives;
use crate::model::params::{DesignSpace, KN_PER_MM, RODS};
use crate::model::{Design, Model};
use crate::run::row::Named;
use crate::run::store::schema::RELATIVE_PREFIX;
use crate::run::store::{Table, names};
use crate::scenario::ScenarioError;
use crate::scenario::table::Value;
use toml::de::DeValue;

/// The design every row is also given relative to.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reference {
    /// The scenario's `[design] baseline` C0 (the file's `"baseline"`), exactly as `optimize`
    /// takes it.
    Baseline,
    /// k1..k5 as the file gives them, kN/mm.
    KnPerMm([f64; RODS]),
}

impl Reference {
    /// The word the file names [`Reference::Baseline`] by.
    pub const BASELINE: &'static str = "baseline";

    /// Its stiffnesses k1..k5 in `space`, N/m.
    pub fn k(&self, space: &DesignSpace) -> [f64; RODS] {
        match self {
            Reference::Baseline => *Design::baseline(space).k(),
            Reference::KnPerMm(k) => k.map(|x| x * KN_PER_MM),
        }
    }

    /// The value of `[sweep] reference_kn_per_mm`: the word [`Reference::BASELINE`], or
    /// five numbers inside the design box `box_kn` (kN/mm).
    pub(crate) fn read(v: &Value<'_>, box_kn: [f64; 2]) -> Result<Self, ScenarioError> {
        if let DeValue::String(_) = v.get() {
            let rule = format!("must be {:?} or k1..k5 in kN/mm", Self::BASELINE);
            return v.choice(|w| (w == Self::BASELINE).then_some(Self::Baseline), &rule);
        }
        let items = v.items()?;
        if items.len() != RODS {
            // The numbers as given, where they are numbers.
            let value = match items.iter().map(Value::num).collect::<Result<Vec<_>, _>>() {
                Ok(x) => format!("{x:?}").replace(".0,", ",").replace(".0]", "]"),
                Err(_) => format!("an array of {} items", items.len()),
            };
            return Err(v.invalid(
                value,
                format!("must be {:?} or 5 numbers, k1..k5 in kN/mm", Self::BASELINE),
            ));
        }
        let [lo, hi] = box_kn;
        let mut k = [0.0; RODS];
        for (x, item) in k.iter_mut().zip(&items) {
            *x = item.num()?;
            if !(lo..=hi).contains(x) {
                let rule = format!("must lie in the design box {lo}..{hi} kN/mm");
                return Err(item.invalid(x.to_string(), rule));
            }
        }
        Ok(Self::KnPerMm(k))
    }

    /// The reference on the car of `design`: its stiffnesses, `design`'s factor values.
    pub fn on_car_of(&self, space: &DesignSpace, design: &Design) -> Design {
        Design::unchecked(self.k(space)).with_factors(design.factors().to_vec())
    }
}

/// The name of the largest weighted ratio among a row's relative values.
pub const GAMMA: &str = "gamma";

/// The names of a row's relative values, in order: each objective criterion's, then
/// [`GAMMA`]. In a part they are the columns `relative_<name>`.
pub fn names(objectives: &Objectives) -> Vec<String> {
    objectives
        .criteria
        .iter()
        .map(|c| c.name().to_string())
        .chain([GAMMA.to_string()])
        .collect()
}

/// The relative values of criteria `r` against the reference's `r_ref` (in [`names`]'
/// order); a ratio or gamma that is not finite is NaN, written as null.
pub fn relative(objectives: &Objectives, r: &Criteria, r_ref: &Criteria) -> Named {
    let finite = |x: f64| if x.is_finite() { x } else { f64::NAN };
    Named(
        objectives
            .criteria
            .iter()
            .map(|c| {
                (
                    c.name().to_string(),
                    finite(r[c.index()] / r_ref[c.index()]),
                )
            })
            .chain([(GAMMA.to_string(), finite(objectives.attainment(r, r_ref)))])
            .collect(),
    )
}

/// Which car a design is on: its factor values, bit by bit (none without factors: one car).
fn car(design: &Design) -> Vec<u64> {
    design.factors().iter().map(|x| x.to_bits()).collect()
}

/// The reference's criteria per car, one per event, kept from one backend batch to the next
/// for the cars the last batch used (a Saltelli design's rows of one car may straddle two
/// batches), so memory stays one batch's.
#[derive(Debug)]
pub struct Cache {
    reference: Reference,
    known: HashMap<Vec<u64>, Vec<Criteria>>,
}

impl Cache {
    pub fn new(reference: Reference) -> Self {
        Self {
            reference,
            known: HashMap::new(),
        }
    }

    /// The reference designs that `batch` needs and the cache does not hold, each car once,
    /// in the order of first use.
    pub fn missing(&self, space: &DesignSpace, batch: &[Design]) -> Vec<Design> {
        let mut seen = std::collections::HashSet::new();
        batch
            .iter()
            .filter(|d| {
                let key = car(d);
                !self.known.contains_key(&key) && seen.insert(key)
            })
            .map(|d| self.reference.on_car_of(space, d))
            .collect()
    }

    /// Records the evaluations of the reference designs `designs` ([`Cache::missing`]'s):
    /// `by_event[e][i]` is design i on event e, read with `models[e]`.
    pub fn learn(&mut self, designs: &[Design], by_event: &[&[Evaluation]], models: &[&Model]) {
        for (i, d) in designs.iter().enumerate() {
            let per_event = by_event
                .iter()
                .zip(models)
                .map(|(evals, m)| criteria::every(&evals[i], m))
                .collect();
            self.known.insert(car(d), per_event);
        }
    }

    /// The reference's criteria for each design of `batch` on each event (`out[e][i]`);
    /// afterwards the cache holds `batch`'s cars only. Every car must have been learned.
    pub fn take(&mut self, batch: &[Design], events: usize) -> Vec<Vec<Criteria>> {
        let mut out = vec![Vec::with_capacity(batch.len()); events];
        let mut kept = HashMap::new();
        for d in batch {
            let key = car(d);
            let r = match kept.get(&key) {
                Some(r) => r,
                None => {
                    let r = self
                        .known
                        .remove(&key)
                        .expect("the reference on every car of the batch was evaluated");
                    kept.entry(key).or_insert(r)
                }
            };
            for (e, per) in out.iter_mut().enumerate() {
                per.push(r[e]);
            }
        }
        self.known = kept;
        out
    }
}

/// gamma over a sweep's rows with one, event by event: what the summary says of a sweep with
/// a reference design.
#[derive(Clone, Debug, Serialize)]
pub struct GammaSummary {
    pub reference: Reference,
    /// One per event with a row that has a gamma, in event order.
    pub events: Vec<GammaOnEvent>,
}

/// gamma over the rows of one event.
#[derive(Clone, Debug, Serialize)]
pub struct GammaOnEvent {
    pub event: usize,
    /// Rows with a gamma (a row has none where its event or the reference's diverged).
    pub rows: usize,
    pub least: f64,
    pub median: f64,
    /// The 90th percentile (linear between the order statistics, as numpy's default).
    pub p90: f64,
    pub largest: f64,
    /// Share of these rows with gamma below 1: better than the reference on every criterion.
    pub below_one: f64,
    /// How many of these rows each objective criterion has the largest ratio on (which sets
    /// gamma with the default goals and weights), in objective order.
    pub largest_ratio: Vec<(String, usize)>,
}

/// The q-quantile of `sorted` (ascending, not empty), linear between order statistics.
fn quantile(sorted: &[f64], q: f64) -> f64 {
    let at = q * (sorted.len() - 1) as f64;
    let (lo, frac) = (at.floor() as usize, at.fract());
    match sorted.get(lo + 1) {
        Some(&hi) if frac > 0.0 => sorted[lo] + frac * (hi - sorted[lo]),
        _ => sorted[lo],
    }
}

/// gamma of `table`'s rows (a sweep's, `events` events, relative to `reference`); None where
/// the table has no gamma column.
pub fn summary(reference: Reference, table: &Table, events: usize) -> Option<GammaSummary> {
    let gamma = table.f64s(&format!("{RELATIVE_PREFIX}{GAMMA}"))?;
    let event = table.u64s(names::EVENT)?;
    let ratios: Vec<(&str, &[Option<f64>])> = table
        .columns
        .iter()
        .filter_map(|(name, _)| {
            let c = name.strip_prefix(RELATIVE_PREFIX)?;
            (c != GAMMA).then_some((c, table.f64s(name)?))
        })
        .collect();
    let mut out = GammaSummary {
        reference,
        events: Vec::new(),
    };
    for e in 0..events {
        let rows: Vec<usize> = (0..table.rows())
            .filter(|&r| event[r] == Some(e as u64) && gamma[r].is_some())
            .collect();
        let mut g: Vec<f64> = rows.iter().filter_map(|&r| gamma[r]).collect();
        if g.is_empty() {
            continue;
        }
        g.sort_by(f64::total_cmp);
        let mut largest_ratio: Vec<(String, usize)> =
            ratios.iter().map(|(c, _)| (c.to_string(), 0)).collect();
        for &r in &rows {
            let top = (0..ratios.len())
                .filter(|&i| ratios[i].1[r].is_some())
                .max_by(|&a, &b| ratios[a].1[r].unwrap().total_cmp(&ratios[b].1[r].unwrap()));
            if let Some(i) = top {
                largest_ratio[i].1 += 1;
            }
        }
        out.events.push(GammaOnEvent {
            event: e,
            rows: g.len(),
            least: g[0],
            median: quantile(&g, 0.5),
            p90: quantile(&g, 0.9),
            largest: g[g.len() - 1],
            below_one: g.iter().filter(|&&x| x < 1.0).count() as f64 / g.len() as f64,
            largest_ratio,
        });
    }
    Some(out)
}

/// The summary's lines on gamma; `names` are the events' (where the scenario lists them).
pub fn text(s: &GammaSummary, names: &[String]) -> String {
    use std::fmt::Write;
    let reference = match s.reference {
        Reference::Baseline => format!("{:?}, C0", Reference::BASELINE),
        Reference::KnPerMm(k) => format!("{k:?} kN/mm"),
    };
    let mut out =
        format!("  relative to the reference design ({reference}) on each row's own car:\n");
    for e in &s.events {
        let on = match (s.events.len(), names.get(e.event)) {
            (1, _) => String::new(),
            (_, Some(n)) => format!("event {} {n:?}: ", e.event),
            (_, None) => format!("event {}: ", e.event),
        };
        let by: Vec<String> = e
            .largest_ratio
            .iter()
            .filter(|(_, n)| *n > 0)
            .map(|(c, n)| format!("{c} on {n}"))
            .collect();
        let _ = writeln!(
            out,
            "    {on}gamma least {:.4}, median {:.4}, 90th percentile {:.4}, largest {:.4}; below 1 \
             on {:.1} % of {} rows; the largest ratio {}",
            e.least,
            e.median,
            e.p90,
            e.largest,
            100.0 * e.below_one,
            e.rows,
            by.join(", ")
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::{Backend, CpuBackend, NoProgress, Precision};
    use crate::model::criteria::{COUNT, CriterionId};
    use crate::run::optimize::problem::Problem;

    /// C1 of the built-in problem (README), relative to C0 by this module and by optimize's
    /// Problem: the same ratios and gamma, bit for bit.
    #[test]
    fn a_row_at_c1_has_optimize_s_gamma_for_c1() {
        let model = Model::paper();
        let objectives = Objectives::default();
        let mut cpu = CpuBackend::new(Precision::F64);
        let problem = Problem::new(model.clone(), objectives.clone(), &mut cpu).unwrap();
        let c1 = Design::unchecked([14.0, 0.9522, 3.5186, 4.8939, 2.4074].map(|k| k * KN_PER_MM));
        let space = &model.params.design;
        let reference = Reference::Baseline.on_car_of(space, &c1);
        let e = cpu
            .evaluate(&model, &[c1.clone(), reference], &NoProgress)
            .unwrap();
        let r = problem.criteria(&e[..1]).unwrap();
        let row = relative(
            &objectives,
            &criteria::every(&e[0], &model),
            &criteria::every(&e[1], &model),
        );
        let gamma = problem.gamma(&r);
        assert!((0.15..0.16).contains(&gamma), "{gamma}");
        let names: Vec<&str> = row.0.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["r1", "r2", "r3", "r4", "r5", "gamma"]);
        assert_eq!(row.0[5].1.to_bits(), gamma.to_bits());
        let ratios = problem.front_point(&r);
        for (x, (_, y)) in ratios.iter().zip(&row.0) {
            assert_eq!(x.to_bits(), y.to_bits());
        }
        // With default goals and weights, gamma is the largest ratio.
        let largest = row.0[..5].iter().map(|(_, x)| *x).fold(f64::MIN, f64::max);
        assert_eq!(largest.to_bits(), gamma.to_bits());
    }

    #[test]
    fn the_key_reads_a_word_or_five_stiffnesses_and_is_absent_from_other_manifests() {
        let parse = |extra: &str| {
            super::super::spec::parse(&format!("[sweep]\ncount = 4\n{extra}"), "s.toml")
                .unwrap()
                .spec
        };
        let s = parse("reference_kn_per_mm = \"baseline\"");
        assert_eq!(s.reference, Some(Reference::Baseline));
        let json = serde_json::to_value(&s).unwrap();
        assert_eq!(json["reference"], "baseline");
        let s = parse("reference_kn_per_mm = [1, 2, 3, 4, 5]");
        assert_eq!(
            s.reference,
            Some(Reference::KnPerMm([1.0, 2.0, 3.0, 4.0, 5.0]))
        );
        let back: crate::run::sweep::SweepSpec =
            serde_json::from_value(serde_json::to_value(&s).unwrap()).unwrap();
        assert_eq!(back, s);
        // Without the key the spec serializes as before: manifests and fingerprints unchanged.
        let s = parse("");
        assert_eq!(s.reference, None);
        assert!(serde_json::to_value(&s).unwrap().get("reference").is_none());
        // The baseline as optimize takes it, bit for bit.
        let space = DesignSpace::default();
        assert_eq!(Reference::Baseline.k(&space), space.baseline);
    }

    #[test]
    fn a_factor_sweep_may_vary_no_rod_and_then_takes_no_bounds() {
        let factor = "[[factors]]\nfield = \"tire.damping_s\"\nlo = 0.0004\nhi = 0.0007\n";
        let parse = |sweep: &str| {
            super::super::spec::parse(&format!("[sweep]\ncount = 4\n{sweep}\n{factor}"), "s.toml")
        };
        let f = parse("vary = []\nfixed_kn_per_mm = [1, 2, 3, 4, 5]").unwrap();
        assert_eq!(
            (f.spec.dims(), f.spec.dim_names()),
            (1, vec!["damping".to_string()])
        );
        let d = f.spec.design(&[0.5]);
        assert_eq!(d.kn_per_mm(), [1.0, 2.0, 3.0, 4.0, 5.0]);
        assert_eq!(d.factors().len(), 1);
        let e = parse("vary = []\nbounds_kn_per_mm = [1.0, 2.0]")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("s.toml:4:") && e.contains("bounds no rod"),
            "{e}"
        );
    }

    #[test]
    fn goals_and_weights_enter_gamma_as_in_optimize() {
        let mut o = Objectives {
            criteria: vec![CriterionId::R1, CriterionId::R4],
            ..Objectives::default()
        };
        o.goals[CriterionId::R4.index()] = -0.5;
        o.weights[CriterionId::R4.index()] = 0.5;
        let mut r = [1.0; COUNT];
        r[CriterionId::R4.index()] = 0.3;
        let r_ref = [2.0; COUNT];
        let row = relative(&o, &r, &r_ref);
        // r1: 0.5; r4: 0.15, (0.15 + 0.5) / 0.5 = 1.3.
        assert_eq!(row.0[0], ("r1".to_string(), 0.5));
        assert_eq!(row.0[1], ("r4".to_string(), 0.15));
        assert_eq!(row.0[2].0, "gamma");
        assert!((row.0[2].1 - 1.3).abs() < 1e-15, "{:?}", row.0);
        // A reference criterion of 0 gives no number, not inf.
        let row = relative(&o, &r, &[0.0; COUNT]);
        assert!(row.0.iter().all(|(_, x)| x.is_nan()), "{:?}", row.0);
    }

    #[test]
    fn the_cache_evaluates_each_car_once_and_keeps_the_last_batch_s() {
        let space = DesignSpace::default();
        let reference = Reference::KnPerMm([5.0, 8.0, 1.5, 3.0, 1.5]);
        let mut cache = Cache::new(reference);
        let on = |f: f64| Design::unchecked([1e6; RODS]).with_factors(vec![f]);
        let batch = [on(1.0), on(2.0), on(1.0), on(3.0)];
        let missing = cache.missing(&space, &batch);
        assert_eq!(missing.len(), 3);
        assert_eq!(missing[1].factors(), [2.0]);
        assert_eq!(*missing[0].k(), [5e6, 8e6, 1.5e6, 3e6, 1.5e6]);
        // One evaluation stands for every car's: the cache only files them.
        let model = Model::paper();
        let one = Evaluation::reference(&model, &missing[0]);
        let evals = vec![one.clone(); missing.len()];
        cache.learn(&missing, &[&evals], &[&model]);
        let got = cache.take(&batch, 1);
        assert_eq!((got.len(), got[0].len()), (1, 4));
        assert_eq!(got[0][0].map(f64::to_bits), got[0][2].map(f64::to_bits));
        // The next batch shares car 3.0 and brings 4.0: only that one is missing.
        let next = [on(3.0), on(4.0)];
        let missing = cache.missing(&space, &next);
        assert_eq!(missing.len(), 1);
        assert_eq!(missing[0].factors(), [4.0]);
        cache.learn(&missing, &[&[one]], &[&model]);
        assert_eq!(cache.take(&next, 1)[0].len(), 2);
        // Car 1.0 was not in the last batch: forgotten.
        assert_eq!(cache.missing(&space, &[on(1.0)]).len(), 1);
    }
}
