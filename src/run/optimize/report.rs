//! A finished run's report, `_result.json`: what `optimize --json` prints and what the
//! explorer reads, written and read through one type, [`RunReport`] (with a progressive
//! study's [`ProgressionReport`]).

use std::path::Path;

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::ser::{SerializeMap, Serializer};
use serde::{Deserialize, Serialize};

use super::{OptimizeError, Problem, RunResult};
use crate::files::atomic_write;
use crate::model::Design;
use crate::model::objectives::{Criteria, CriterionId};

/// The file a run's report goes to, in its results directory.
pub const RESULT: &str = "_result.json";

/// Criteria by name, in the order given (a value that is not finite is written as null and
/// read back as NaN).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Named(pub Vec<(CriterionId, f64)>);

impl Named {
    /// Criteria `shown` of `r`.
    pub fn of(r: &Criteria, shown: &[CriterionId]) -> Self {
        Self(shown.iter().map(|&c| (c, r[c.index()])).collect())
    }

    /// The value of `c`, where named.
    pub fn get(&self, c: CriterionId) -> Option<f64> {
        self.0.iter().find(|(n, _)| *n == c).map(|(_, v)| *v)
    }

    /// The criteria named, in registry order.
    pub fn ids(&self) -> Vec<CriterionId> {
        CriterionId::ALL
            .into_iter()
            .filter(|c| self.get(*c).is_some())
            .collect()
    }
}

impl Serialize for Named {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (c, v) in &self.0 {
            m.serialize_entry(c.name(), v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Named {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Named;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("criteria by name")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Named, A::Error> {
                let mut out = Vec::new();
                while let Some(name) = map.next_key::<String>()? {
                    let c = CriterionId::from_name(&name).ok_or_else(|| {
                        de::Error::custom(format!("{name:?} is no criterion of the registry"))
                    })?;
                    let v: Option<f64> = map.next_value()?;
                    out.push((c, v.unwrap_or(f64::NAN)));
                }
                Ok(Named(out))
            }
        }
        d.deserialize_map(V)
    }
}

/// The one JSON object of a run: method, evaluations, gamma, C1, its criteria and them
/// relative to C0; over several events also the aggregate and C1's criteria on each event
/// relative to C0's (`per_event`); with progressive bushings the comparison with the linear
/// model (`progression`). Over several events the criteria are the effective ones (an event
/// criterion as its aggregate ratio times its value at C0 on the first event); the parts
/// hold a row per design and event, with the event's own criteria.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct RunReport {
    pub method: String,
    pub objectives: Vec<String>,
    pub evaluations: u64,
    pub gamma: Option<f64>,
    pub c1_kN_per_mm: Option<[f64; 5]>,
    /// C1's design factors by name (MODEL.md 2.1); absent for a study without them.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub c1_factors: Option<crate::run::row::Named>,
    pub criteria: Option<Named>,
    pub relative_to_c0: Option<Named>,
    /// Where the run found a C1.
    #[serde(flatten)]
    pub found: Option<Found>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub aggregate: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rows: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub per_event: Option<Vec<EventReport>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub progression: Option<ProgressionReport>,
    /// An NSGA-II run's front over its own objectives, with its knee.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub front: Option<super::front::OwnFront>,
    /// A `basins` run's distinct local optima, best first (the first is C1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub basins: Option<Vec<BasinReport>>,
}

/// One local optimum of a `basins` run: its gamma, its design, its chosen criteria relative
/// to C0 (an event criterion's worst or mean ratio over the events, as in gamma) and the
/// evaluations spent in it (its screened points and its polish).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct BasinReport {
    pub gamma: f64,
    pub k_kN_per_mm: [f64; 5],
    pub relative_to_c0: Named,
    pub evaluations: usize,
}

impl BasinReport {
    /// The report of basin `b` of `problem` (its objectives are goal attainment's
    /// constraint values, [`Problem::goal_point`]).
    pub fn of(problem: &Problem, b: &crate::search::basins::Basin) -> Self {
        let mut at = 0;
        let mut named = Vec::new();
        for &c in &problem.objectives.criteria {
            let n = match problem.per_event_constraints(c) {
                true => problem.events.len(),
                false => 1,
            };
            let values = b.objectives.get(at..at + n).unwrap_or(&[]);
            named.push((c, values.iter().copied().fold(f64::NAN, f64::max)));
            at += n;
        }
        BasinReport {
            gamma: b.gamma,
            k_kN_per_mm: problem.design(&b.best).kn_per_mm(),
            relative_to_c0: Named(named),
            evaluations: b.evaluations(),
        }
    }

    /// The text table's lines: how many basins, and each runner-up's gamma, design and
    /// evaluations.
    pub fn text(basins: &[BasinReport]) -> String {
        use std::fmt::Write;
        let mut out = format!("\nbest of {} basins found\n", basins.len());
        let _ = writeln!(
            out,
            "  basin  gamma      off C1   evaluations  k1..k5 (kN/mm)"
        );
        let best = basins.first().map_or(f64::NAN, |b| b.gamma);
        for (n, b) in basins.iter().enumerate() {
            let k: Vec<String> = b.k_kN_per_mm.iter().map(|k| format!("{k:.3}")).collect();
            let _ = writeln!(
                out,
                "  {:<5}  {:+.5}  {:>+6.2} %  {:>11}  {}",
                if n == 0 {
                    "C1".to_string()
                } else {
                    format!("B{}", n + 1)
                },
                b.gamma,
                100.0 * (b.gamma - best) / best.abs(),
                b.evaluations,
                k.join(" ")
            );
        }
        out
    }
}

/// The fields of a report whose run found a C1.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct Found {
    pub c0_kN_per_mm: [f64; 5],
    pub c0_criteria: Named,
    pub generations: u64,
    pub instances: usize,
    pub non_dominated: usize,
    pub hypervolume: Option<f64>,
    pub seconds: Option<f64>,
    pub resumed_at_generation: Option<u64>,
}

/// C1 on one event of several, relative to C0 on it.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EventReport {
    pub event: String,
    pub share: f64,
    pub relative_to_c0: Option<Named>,
}

/// A progressive study's two C1s (its own and its linear twin's) under both models:
/// `_result.json`'s `progression` ([`super::progression::compare`]).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct ProgressionReport {
    pub progression_mm: Option<[f64; 5]>,
    pub linear_run: String,
    /// The two C1s in the order of `progression::DESIGNS`, with their bushings at rest.
    pub designs: Vec<DesignStatics>,
    /// The two models in the order of `progression::MODELS`.
    pub models: Vec<ModelComparison>,
    pub c0_kN_per_mm: [f64; 5],
}

/// A C1 and its bushings at rest under the progressive model.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[allow(non_snake_case)]
pub struct DesignStatics {
    pub name: String,
    pub k_kN_per_mm: [f64; 5],
    pub bushing_static_deflection_mm: [f64; 5],
    pub bushing_tangent_kN_per_mm: [f64; 5],
}

/// Both C1s under one model, relative to its C0.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ModelComparison {
    pub model: String,
    pub c0_criteria: Named,
    pub designs: Vec<DesignUnder>,
}

/// One C1 under one model.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct DesignUnder {
    pub name: String,
    pub gamma: Option<f64>,
    pub criteria: Named,
    pub relative_to_c0: Named,
}

impl RunReport {
    /// The report of run `r` of `problem`, `per_event` C1's criteria on each event relative
    /// to C0's (over several events; None without a C1).
    pub fn of(problem: &Problem, r: &RunResult, per_event: Option<&[Criteria]>) -> Self {
        let reported = problem.reported();
        let best = r.archive.best.as_ref();
        let mut out = Self {
            method: r.method.name().to_string(),
            objectives: problem
                .objectives
                .criteria
                .iter()
                .map(|c| c.name().to_string())
                .collect(),
            evaluations: r.evaluations,
            gamma: best.map(|b| b.gamma),
            c1_kN_per_mm: best.map(|b| b.k_kn_per_mm),
            c1_factors: best.and_then(|b| b.factors.clone()),
            criteria: best.map(|b| Named::of(&b.criteria, &reported)),
            relative_to_c0: best.map(|b| Named::of(&problem.relative(&b.criteria), &reported)),
            found: best.map(|_| Found {
                c0_kN_per_mm: Design::baseline(&problem.model().params.design).kn_per_mm(),
                c0_criteria: Named::of(problem.c0(), &reported),
                generations: r.generations,
                instances: r.instances,
                non_dominated: r.archive.front.len(),
                hypervolume: r.history.last().map(|h| h.hypervolume),
                seconds: r.history.last().map(|h| h.seconds),
                resumed_at_generation: r.resumed_at,
            }),
            aggregate: None,
            rows: None,
            per_event: None,
            progression: None,
            front: None,
            basins: (r.method == super::Method::Basins).then(|| {
                r.basins
                    .iter()
                    .map(|b| BasinReport::of(problem, b))
                    .collect()
            }),
        };
        if problem.events.len() > 1 {
            out.aggregate = Some(problem.objectives.aggregate.name().into());
            out.rows = Some(format!(
                "the parts hold a row per design and event (columns event, event_name), each \
                 with the event's own criteria and the design's gamma over all {} events",
                problem.events.len()
            ));
            out.per_event = Some(
                problem
                    .events
                    .iter()
                    .enumerate()
                    .map(|(n, ev)| EventReport {
                        event: ev.name.clone(),
                        share: ev.share,
                        relative_to_c0: per_event.map(|p| Named::of(&p[n], &reported)),
                    })
                    .collect(),
            );
        }
        out
    }

    /// The run's objectives that the registry names.
    pub fn objective_ids(&self) -> Vec<CriterionId> {
        self.objectives
            .iter()
            .filter_map(|n| CriterionId::from_name(n))
            .collect()
    }

    /// Writes the report to `dir/_result.json`, atomically.
    pub fn write(&self, dir: &Path) -> Result<(), OptimizeError> {
        let text = serde_json::to_string_pretty(self).expect("a report serializes");
        atomic_write(&dir.join(RESULT), text.as_bytes()).map_err(|source| OptimizeError::Io {
            path: dir.to_path_buf(),
            source,
        })
    }

    /// The report in `dir/_result.json`; None where the run has not finished (no file).
    pub fn read(dir: &Path) -> Result<Option<Self>, OptimizeError> {
        let path = dir.join(RESULT);
        if !path.is_file() {
            return Ok(None);
        }
        let refused = |message: String| OptimizeError::ResultFile {
            path: path.clone(),
            message,
        };
        let text = std::fs::read_to_string(&path).map_err(|e| refused(e.to_string()))?;
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|e| refused(format!("not the JSON of a run's result: {e}")))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn named_criteria_round_trip_in_their_order_with_null_for_nan() {
        let n = Named(vec![
            (CriterionId::R4, 0.25),
            (CriterionId::R1, f64::NAN),
            (CriterionId::R2, 1.5),
        ]);
        let text = serde_json::to_string(&n).unwrap();
        assert_eq!(text, r#"{"r4":0.25,"r1":null,"r2":1.5}"#);
        let back: Named = serde_json::from_str(&text).unwrap();
        assert_eq!(back.0.len(), 3);
        assert_eq!(back.0[0], (CriterionId::R4, 0.25));
        assert!(back.get(CriterionId::R1).unwrap().is_nan());
        assert_eq!(
            back.ids(),
            vec![CriterionId::R1, CriterionId::R2, CriterionId::R4]
        );
    }

    /// An empty directory of this test's own.
    fn scratch(name: &str) -> std::path::PathBuf {
        let d =
            std::env::temp_dir().join(format!("silentblock-report-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    fn report(found: bool) -> RunReport {
        let named = Named(vec![(CriterionId::R1, 0.5), (CriterionId::R4, f64::NAN)]);
        RunReport {
            method: "cmaes".into(),
            objectives: vec!["r1".into(), "r4".into()],
            evaluations: 96,
            gamma: found.then_some(0.25),
            c1_kN_per_mm: found.then_some([1.0, 2.0, 3.0, 4.0, 5.0]),
            c1_factors: None,
            criteria: found.then(|| named.clone()),
            relative_to_c0: found.then(|| named.clone()),
            found: found.then(|| Found {
                c0_kN_per_mm: [5.0, 8.0, 1.5, 3.0, 1.5],
                c0_criteria: named.clone(),
                generations: 3,
                instances: 4,
                non_dominated: 2,
                hypervolume: Some(0.125),
                seconds: None,
                resumed_at_generation: Some(2),
            }),
            aggregate: Some("worst".into()),
            rows: Some("rows".into()),
            per_event: Some(vec![EventReport {
                event: "bump".into(),
                share: 1.0,
                relative_to_c0: found.then(|| named.clone()),
            }]),
            progression: None,
            front: None,
            basins: None,
        }
    }

    #[test]
    fn a_report_reads_back_to_the_same_bytes_with_or_without_a_c1() {
        for found in [true, false] {
            let dir = scratch(&format!("round-{found}"));
            report(found).write(&dir).unwrap();
            let text = std::fs::read_to_string(dir.join(RESULT)).unwrap();
            let back = RunReport::read(&dir).unwrap().unwrap();
            assert_eq!(back.found.is_some(), found);
            assert_eq!(serde_json::to_string_pretty(&back).unwrap(), text);
            let keys: Vec<String> = serde_json::from_str::<serde_json::Value>(&text)
                .unwrap()
                .as_object()
                .unwrap()
                .keys()
                .cloned()
                .collect();
            let seen = if found { 18 } else { 10 };
            assert_eq!(keys.len(), seen, "{keys:?}");
            assert_eq!(keys[0], "method");
            assert_eq!(keys[seen - 1], "per_event");
        }
        assert!(RunReport::read(&scratch("none")).unwrap().is_none());
    }

    #[test]
    fn the_basins_text_counts_them_and_gives_each_runner_up_off_c1() {
        let basin = |gamma: f64, evaluations: usize| BasinReport {
            gamma,
            k_kN_per_mm: [14.0, 1.3, 8.74, 14.0, 14.0],
            relative_to_c0: Named(vec![(CriterionId::R4, gamma)]),
            evaluations,
        };
        let text = BasinReport::text(&[basin(0.8, 300), basin(0.88, 120)]);
        assert!(text.contains("best of 2 basins found"), "{text}");
        let lines: Vec<&str> = text.lines().filter(|l| l.contains("14.000")).collect();
        assert_eq!(lines.len(), 2, "{text}");
        assert!(lines[0].trim_start().starts_with("C1") && lines[0].contains("+0.00 %"));
        assert!(lines[1].trim_start().starts_with("B2") && lines[1].contains("+10.00 %"));
        assert!(lines[1].contains(" 120 ") && lines[1].contains("1.300 8.740"));
        // The report's JSON carries them as written.
        let mut r = report(true);
        r.basins = Some(vec![basin(0.8, 300)]);
        let dir = scratch("basins");
        r.write(&dir).unwrap();
        let back = RunReport::read(&dir).unwrap().unwrap();
        let b = &back.basins.unwrap()[0];
        assert_eq!((b.gamma, b.evaluations), (0.8, 300));
        assert_eq!(b.relative_to_c0.get(CriterionId::R4), Some(0.8));
    }

    #[test]
    fn a_result_file_that_is_not_a_report_is_refused_by_path() {
        let dir = scratch("bad");
        std::fs::write(dir.join(RESULT), "{\"method\": 3}").unwrap();
        let e = RunReport::read(&dir).unwrap_err();
        assert!(e.is_input());
        assert!(
            e.to_string().contains("not the JSON of a run's result"),
            "{e}"
        );
    }

    #[test]
    fn a_name_outside_the_registry_is_refused_by_name() {
        let e = serde_json::from_str::<Named>(r#"{"r9": 1.0}"#).unwrap_err();
        assert!(e.to_string().contains("\"r9\" is no criterion"), "{e}");
    }
}
