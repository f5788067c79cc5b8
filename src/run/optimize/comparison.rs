//! `_comparison.json`: several methods' runs of one problem side by side (the evaluations
//! and the wall time each took to come within 1 % of the best gamma any of them found),
//! written and read by one type, [`Comparison`].

use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize};

use super::{GenerationRecord, Method, OptimizeError, RunResult};
use crate::files::atomic_write;

/// The comparison's name in the directory above the methods' own.
pub const COMPARISON: &str = "_comparison.json";

/// The methods side by side. A number that is not finite (no method found a C1) is written
/// as null and read back as NaN.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The best gamma of any method.
    #[serde(deserialize_with = "nan_if_null")]
    pub best_gamma: f64,
    /// Within 1 % of the best: best + 0.01 |best|.
    #[serde(deserialize_with = "nan_if_null")]
    pub target_gamma: f64,
    pub methods: Vec<MethodRow>,
}

/// One method's run in the comparison.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MethodRow {
    pub method: Method,
    pub evaluations: u64,
    #[serde(deserialize_with = "nan_if_null")]
    pub best_gamma: f64,
    /// Wall seconds of the whole run; None without a generation.
    pub seconds: Option<f64>,
    /// The evaluations and seconds at the first generation within 1 % of the best; None
    /// where the run never came within it.
    pub evaluations_to_1_percent: Option<u64>,
    pub seconds_to_1_percent: Option<f64>,
    /// The optimizers' own seconds, and reporting's, over the backend's.
    #[serde(deserialize_with = "nan_if_null")]
    pub optimizer_share_of_evaluation_time: f64,
    #[serde(deserialize_with = "nan_if_null")]
    pub report_share_of_evaluation_time: f64,
    /// Evaluations per generation.
    pub mean_batch: f64,
}

/// A number, null as NaN.
fn nan_if_null<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

impl Comparison {
    /// The comparison of `runs` (one per method, in order).
    pub fn of<'a>(runs: impl IntoIterator<Item = &'a RunResult> + Clone) -> Self {
        let best = runs
            .clone()
            .into_iter()
            .map(RunResult::best_gamma_found)
            .fold(f64::INFINITY, f64::min);
        let target = best + 0.01 * best.abs();
        Self {
            best_gamma: best,
            target_gamma: target,
            methods: runs.into_iter().map(|r| MethodRow::of(r, target)).collect(),
        }
    }

    /// Writes the comparison into `dir` (atomically).
    pub fn write(&self, dir: &Path) -> Result<(), OptimizeError> {
        let text = serde_json::to_string_pretty(self).expect("a comparison serializes");
        atomic_write(&dir.join(COMPARISON), text.as_bytes()).map_err(|source| OptimizeError::Io {
            path: dir.to_path_buf(),
            source,
        })
    }

    /// The comparison in `dir`.
    pub fn read(dir: &Path) -> Result<Self, OptimizeError> {
        let path = dir.join(COMPARISON);
        let refused = |message: String| OptimizeError::ResultFile {
            path: path.clone(),
            message,
        };
        let text = std::fs::read_to_string(&path).map_err(|e| refused(e.to_string()))?;
        serde_json::from_str(&text)
            .map_err(|e| refused(format!("not the JSON of a comparison of methods: {e}")))
    }

    /// The table printed: each method's evaluations, best gamma, and when it came within 1 %
    /// of the best.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "method  evaluations  best gamma   to within 1 % of {:+.4}: evaluations, seconds",
            self.best_gamma
        );
        let never = || "never".to_string();
        for m in &self.methods {
            let _ = writeln!(
                out,
                "{:<7} {}  {:>+10.5}   {:>10} {:>10}",
                m.method.name(),
                m.evaluations,
                m.best_gamma,
                m.evaluations_to_1_percent
                    .map_or_else(never, |x| x.to_string()),
                m.seconds_to_1_percent
                    .map_or_else(never, |x| format!("{x:.1}")),
            );
        }
        out.push('\n');
        out
    }
}

impl MethodRow {
    /// Run `r`'s row against the target gamma `target`.
    fn of(r: &RunResult, target: f64) -> Self {
        let reached = r.history.iter().find(|h| h.best_gamma <= target);
        let share = |part: fn(&GenerationRecord) -> f64| {
            let e: f64 = r.history.iter().map(|h| h.evaluate_seconds).sum();
            let o: f64 = r.history.iter().map(part).sum();
            if e > 0.0 { o / e } else { f64::NAN }
        };
        Self {
            method: r.method,
            evaluations: r.evaluations,
            best_gamma: r.best_gamma_found(),
            seconds: r.history.last().map(|h| h.seconds),
            evaluations_to_1_percent: reached.map(|h| h.evaluations),
            seconds_to_1_percent: reached.map(|h| h.seconds),
            optimizer_share_of_evaluation_time: share(|h| h.optimizer_seconds),
            report_share_of_evaluation_time: share(|h| h.report_seconds),
            mean_batch: r.evaluations as f64 / r.generations.max(1) as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::run::optimize::{Archive, Candidate};

    /// A run of `method` whose best gamma went down the generations as `gammas`, 100
    /// evaluations and 1 s each (half of it in the backend).
    fn run(method: Method, gammas: &[f64]) -> RunResult {
        let history: Vec<GenerationRecord> = gammas
            .iter()
            .enumerate()
            .map(|(i, &g)| GenerationRecord {
                generation: i as u64 + 1,
                evaluations: 100 * (i as u64 + 1),
                batch: 100,
                best_gamma: g,
                hypervolume: 0.0,
                seconds: i as f64 + 1.0,
                evaluate_seconds: 0.5,
                optimizer_seconds: 0.25,
                report_seconds: 0.0,
            })
            .collect();
        let mut archive = Archive::default();
        archive.best = gammas.last().map(|&gamma| Candidate {
            index: 0,
            k_kn_per_mm: [1.0; crate::model::params::RODS],
            factors: None,
            criteria: [1.0; crate::model::criteria::COUNT],
            gamma,
            generation: gammas.len() as u64,
            instance: 0,
        });
        RunResult {
            method,
            evaluations: 100 * gammas.len() as u64,
            generations: gammas.len() as u64,
            instances: 1,
            archive,
            history,
            resumed_at: None,
            basins: Vec::new(),
            answered: false,
            lock: None,
        }
    }

    #[test]
    fn the_methods_side_by_side_round_trip_through_their_file() {
        let runs = [
            run(Method::Goal, &[0.5, 0.201, 0.2]),
            run(Method::Cmaes, &[0.9, 0.4]),
        ];
        let c = Comparison::of(&runs);
        assert_eq!(c.best_gamma, 0.2);
        assert_eq!(c.target_gamma, 0.2 + 0.01 * 0.2);
        let goal = &c.methods[0];
        assert_eq!(goal.method, Method::Goal);
        assert_eq!(goal.evaluations_to_1_percent, Some(200));
        assert_eq!(goal.seconds_to_1_percent, Some(2.0));
        assert_eq!(goal.optimizer_share_of_evaluation_time, 0.5);
        assert_eq!(goal.mean_batch, 100.0);
        assert_eq!(c.methods[1].evaluations_to_1_percent, None);
        let dir = std::env::temp_dir().join(format!("silentblock-cmp-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        c.write(&dir).unwrap();
        let text = std::fs::read_to_string(dir.join(COMPARISON)).unwrap();
        assert!(
            text.starts_with("{\n  \"best_gamma\": 0.2,\n  \"target_gamma\""),
            "{text}"
        );
        assert!(text.contains("\"method\": \"goal\""), "{text}");
        assert!(
            text.contains("\"report_share_of_evaluation_time\": 0.0"),
            "{text}"
        );
        assert_eq!(Comparison::read(&dir).unwrap(), c);
        assert!(
            c.text()
                .contains("cmaes   200    +0.40000        never      never\n"),
            "{}",
            c.text()
        );
        // No history at all: the shares are null, and read back as NaN.
        let empty = Comparison::of(&[run(Method::Nsga2, &[])]);
        empty.write(&dir).unwrap();
        let back = Comparison::read(&dir).unwrap();
        assert!(
            back.best_gamma.is_nan() && back.methods[0].report_share_of_evaluation_time.is_nan()
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
