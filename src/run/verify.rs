//! Agreement of two batches of result rows of the same designs (GPU f32 against CPU f64, or
//! against CPU f32), against the tolerances of MODEL.md section 6, and the three-way
//! verification of the kernel. Verification cannot pass vacuously: a batch in which nothing
//! was compared, a candidate ok in one run and diverged in the other, and a non-finite output
//! of an ok candidate are each a failure of its own.

use std::fmt;

use serde::Serialize;

use super::row::{CriteriaRow, ResultRow, Source};
use crate::backend::{Backend, BackendError, CpuBackend, Precision, Progress};
use crate::model::criteria::CriterionId;
use crate::model::{Design, Model};

/// r4 may differ from the f64 reference by this much, relative (MODEL.md section 6).
pub const R4_REL_TOL: f64 = 1e-4;
/// Each K&C angle may differ by this much, degrees (MODEL.md section 6).
pub const KC_ABS_TOL_DEG: f64 = 1e-5;

/// The criterion whose relative tolerance is [`R4_REL_TOL`]: the bump event's.
pub const R4: CriterionId = CriterionId::R4;

/// The row outputs of the K&C angles (absolute errors in degrees): the response of each K&C
/// criterion with a range (r1, r2, r3, r5), in registry order.
pub fn kc_angles() -> Vec<String> {
    CriteriaRow::criteria()
        .map(|c| CriteriaRow::column(c, "response_deg"))
        .collect()
}

/// Error statistics of one output over the compared candidates.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorStats {
    /// The row's column name.
    pub name: String,
    /// Largest and 99th-percentile error: absolute degrees for the K&C angles, else relative
    /// (r4 to the reference itself; the others to max(|ref|, 1e-3 of the batch's largest
    /// |ref|), so outputs that cross zero do not blow up).
    pub max: f64,
    pub p99: f64,
    /// Index of the candidate with the largest error.
    pub worst: Option<usize>,
}

/// Why two batches do not agree.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Failure {
    /// No candidate finished in both runs (an empty batch, or every one diverged).
    NothingCompared { n: usize },
    /// Candidates that finished in one run and diverged in the other.
    StatusMismatch {
        count: usize,
        first: usize,
        test: String,
        reference: String,
    },
    /// An output of candidates with status ok that is not a finite number (the first such
    /// candidate, and how many).
    NonFinite {
        index: usize,
        run: &'static str,
        output: String,
        count: usize,
    },
    /// An output beyond its tolerance.
    Tolerance {
        output: String,
        max: f64,
        tolerance: f64,
        index: usize,
    },
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Failure::NothingCompared { n } => write!(
                f,
                "nothing was compared: none of the {n} candidates finished in both runs"
            ),
            Failure::StatusMismatch {
                count,
                first,
                test,
                reference,
            } => write!(
                f,
                "{count} candidates finished in one run and diverged in the other (first: \
                 candidate {first}, {test} against {reference})"
            ),
            Failure::NonFinite {
                index,
                run,
                output,
                count,
            } => write!(
                f,
                "{output} is not a finite number for {count} candidates with status ok (first: \
                 candidate {index} in the {run} run)"
            ),
            Failure::Tolerance {
                output,
                max,
                tolerance,
                index,
            } => write!(
                f,
                "{output}: max error {max:.3e} beyond the tolerance {tolerance:e} (candidate \
                 {index})"
            ),
        }
    }
}

/// How two batches of rows of the same designs agree.
#[derive(Clone, Debug, Serialize)]
pub struct Agreement {
    pub n: usize,
    /// Candidates both runs finished (only they enter the dynamic statistics).
    pub compared: usize,
    /// Candidates diverged in both runs.
    pub diverged: usize,
    /// Candidates whose car has no solution in both runs (neither their event nor their K&C
    /// is compared).
    pub no_car: usize,
    /// Candidates whose status differs between the runs.
    pub status_mismatches: usize,
    pub r4_max_rel_err: f64,
    pub r4_p99_rel_err: f64,
    /// Index of the candidate with the largest r4 error.
    pub worst_r4: Option<usize>,
    /// Max absolute error of each K&C angle over every candidate, degrees, in the order of
    /// [`kc_angles`].
    pub kc_max_abs_err_deg: Vec<f64>,
    /// Every numeric output of the row.
    pub outputs: Vec<ErrorStats>,
    /// Empty when the batches agree.
    pub failures: Vec<Failure>,
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let idx = ((v.len() - 1) as f64 * q).round() as usize;
    v[idx]
}

fn is_ok(r: &ResultRow) -> bool {
    r.dynamic
        .as_ref()
        .is_some_and(|d| d.status == crate::run::row::Status::Ok)
}

/// Whether the row's car has a solution (a design factor's value can leave it none, MODEL.md
/// 2.1: then nothing of the row is computed).
fn has_car(r: &ResultRow) -> bool {
    r.dynamic
        .as_ref()
        .is_none_or(|d| d.status != crate::run::row::Status::NoCar)
}

fn status(r: &ResultRow) -> String {
    match &r.dynamic {
        None => "no event".into(),
        Some(d) => match (&d.diverged_at_step, &d.diverged_reason) {
            (Some(step), Some(why)) => format!("diverged at step {step}: {why}"),
            _ => d.status.name().into(),
        },
    }
}

/// A row's outputs by name.
type Outputs = Vec<(&'static str, Option<f64>)>;

/// Output `k` (named `name`) of `rows` compared, test against reference in `outputs_of`: its
/// errors (absolute where it is an `angle`, relative for `r4`, else relative to the larger of
/// the reference and a thousandth of the reference's largest) and the first row where either
/// run's value is not finite.
fn compare_output(
    name: &str,
    k: usize,
    rows: &[usize],
    outputs_of: &[(Outputs, Outputs)],
    angle: bool,
    r4: bool,
) -> (ErrorStats, Option<Failure>) {
    let mut values = Vec::with_capacity(rows.len());
    let mut bad: Option<Failure> = None;
    for &i in rows {
        let (a, b) = (outputs_of[i].0[k].1, outputs_of[i].1[k].1);
        let finite = |v: Option<f64>| v.is_some_and(f64::is_finite);
        let run = match (finite(a), finite(b)) {
            (true, true) => None,
            (false, _) => Some("test"),
            (true, false) => Some("reference"),
        };
        if let Some(run) = run {
            match &mut bad {
                Some(Failure::NonFinite { count, .. }) => *count += 1,
                _ => {
                    bad = Some(Failure::NonFinite {
                        index: i,
                        run,
                        output: name.to_string(),
                        count: 1,
                    })
                }
            }
        }
        if let (Some(a), Some(b)) = (a, b) {
            values.push((i, a, b));
        }
    }
    let scale = values.iter().fold(0.0f64, |m, (_, _, b)| m.max(b.abs())) * 1e-3;
    let mut errs: Vec<(usize, f64)> = values
        .iter()
        .map(|&(i, a, b)| {
            let e = if angle {
                (a - b).abs()
            } else if r4 {
                if a == b { 0.0 } else { (a - b).abs() / b.abs() }
            } else {
                (a - b).abs() / b.abs().max(scale).max(f64::MIN_POSITIVE)
            };
            // A NaN error (inf against inf) counts as infinite.
            (i, if e.is_nan() { f64::INFINITY } else { e })
        })
        .collect();
    let worst = errs
        .iter()
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .map(|&(i, _)| i);
    let max = errs.iter().map(|e| e.1).fold(0.0, f64::max);
    let mut just: Vec<f64> = errs.drain(..).map(|e| e.1).collect();
    let stats = ErrorStats {
        name: name.to_string(),
        max,
        p99: percentile(&mut just, 0.99),
        worst,
    };
    (stats, bad)
}

/// Compares `test` against `reference`, candidate by candidate (same designs, same order).
pub fn agreement(test: &[ResultRow], reference: &[ResultRow]) -> Agreement {
    assert_eq!(test.len(), reference.len(), "batches of different sizes");
    let n = test.len();
    let mut failures = Vec::new();
    let pairs: Vec<(usize, &ResultRow, &ResultRow)> = test
        .iter()
        .zip(reference)
        .enumerate()
        .map(|(i, (a, b))| (i, a, b))
        .collect();
    let compared: Vec<usize> = pairs
        .iter()
        .filter(|(_, a, b)| is_ok(a) && is_ok(b))
        .map(|(i, _, _)| *i)
        .collect();
    let mismatched: Vec<usize> = pairs
        .iter()
        .filter(|(_, a, b)| is_ok(a) != is_ok(b) || has_car(a) != has_car(b))
        .map(|(i, _, _)| *i)
        .collect();
    // Candidates whose car has a solution in both runs: their K&C outputs are compared.
    let with_car: Vec<usize> = pairs
        .iter()
        .filter(|(_, a, b)| has_car(a) && has_car(b))
        .map(|(i, _, _)| *i)
        .collect();
    let no_car = pairs
        .iter()
        .filter(|(_, a, b)| !has_car(a) && !has_car(b))
        .count();
    let diverged = n - compared.len() - mismatched.len() - no_car;
    if compared.is_empty() {
        failures.push(Failure::NothingCompared { n });
    }
    if let Some(&first) = mismatched.first() {
        failures.push(Failure::StatusMismatch {
            count: mismatched.len(),
            first,
            test: status(&test[first]),
            reference: status(&reference[first]),
        });
    }

    let outputs_of: Vec<(Outputs, Outputs)> = pairs
        .iter()
        .map(|(_, a, b)| (a.outputs(), b.outputs()))
        .collect();
    let names: Vec<&str> = outputs_of
        .first()
        .map(|(a, _)| a.iter().map(|(name, _)| *name).collect())
        .unwrap_or_default();
    let angles = kc_angles();
    let r4_column = R4.entry().column;
    let is_angle = |name: &str| angles.iter().any(|a| a == name);
    let is_kc = |name: &str| name.starts_with("criteria_") || name.starts_with("longitudinal_");
    let mut stats = Vec::new();
    for (k, &name) in names.iter().enumerate() {
        // K&C outputs do not depend on the event: every candidate with a car is compared.
        let rows: Vec<usize> = if is_kc(name) {
            with_car.clone()
        } else {
            compared.clone()
        };
        let (stat, bad) = compare_output(
            name,
            k,
            &rows,
            &outputs_of,
            is_angle(name),
            name == r4_column,
        );
        failures.extend(bad);
        stats.push(stat);
    }
    let find = |name: &str| stats.iter().find(|s| s.name == name);
    let r4 = find(r4_column);
    let (r4_max, r4_p99, worst_r4) = r4.map_or((0.0, 0.0, None), |s| (s.max, s.p99, s.worst));
    let kc = angles
        .iter()
        .map(|a| find(a).map_or(0.0, |s| s.max))
        .collect();
    for s in &stats {
        let tolerance = if s.name == r4_column {
            R4_REL_TOL
        } else if is_angle(&s.name) {
            KC_ABS_TOL_DEG
        } else {
            continue;
        };
        if s.max > tolerance {
            failures.push(Failure::Tolerance {
                output: s.name.clone(),
                max: s.max,
                tolerance,
                index: s.worst.unwrap_or(0),
            });
        }
    }
    Agreement {
        n,
        compared: compared.len(),
        diverged,
        no_car,
        status_mismatches: mismatched.len(),
        r4_max_rel_err: r4_max,
        r4_p99_rel_err: r4_p99,
        worst_r4,
        kc_max_abs_err_deg: kc,
        outputs: stats,
        failures,
    }
}

impl Agreement {
    /// The largest K&C angle error, degrees.
    pub fn kc_max(&self) -> f64 {
        self.kc_max_abs_err_deg.iter().copied().fold(0.0, f64::max)
    }

    /// Whether MODEL.md section 6's tolerances hold for a batch that compared something: r4
    /// within 1e-4 relative and each K&C angle within 1e-5 deg for every candidate, no
    /// candidate diverged in one run only, every output of an ok candidate finite.
    pub fn passes(&self) -> bool {
        self.failures.is_empty()
    }
}

/// The kernel's three-way verification on one batch of designs.
#[derive(Clone, Debug, Serialize)]
pub struct Verification {
    /// The GPU's rows, and those of the CPU in f64 (the reference) and in f32 (the kernel's
    /// mirror), candidate by candidate.
    #[serde(skip)]
    pub gpu: Vec<ResultRow>,
    #[serde(skip)]
    pub cpu_f64: Vec<ResultRow>,
    #[serde(skip)]
    pub cpu_f32: Vec<ResultRow>,
    /// GPU against the reference: what passes or fails.
    pub gpu_vs_cpu_f64: Agreement,
    /// GPU against the same code in f32 on the CPU: translation errors only.
    pub gpu_vs_cpu_f32: Agreement,
    /// The CPU's f32 against its f64: rounding only.
    pub cpu_f32_vs_cpu_f64: Agreement,
}

/// Evaluates `designs` on `gpu`, on the CPU in f64 and on the CPU in f32, and compares them.
/// `progress` gives a progress sink for each of the three runs by name.
pub fn verify(
    model: &Model,
    designs: &[Design],
    gpu: &mut dyn Backend,
    progress: &dyn Fn(&str) -> Box<dyn Progress>,
) -> Result<Verification, BackendError> {
    let space = &model.params.design;
    let run = |b: &mut dyn Backend, label: &str| -> Result<Vec<ResultRow>, BackendError> {
        let evals = b.evaluate(model, designs, &*progress(label))?;
        let source = Source::of(b);
        Ok(ResultRow::batch(&evals, space, &source))
    };
    let g = run(gpu, "gpu f32")?;
    let c64 = run(&mut CpuBackend::new(Precision::F64), "cpu f64")?;
    let c32 = run(&mut CpuBackend::new(Precision::F32), "cpu f32")?;
    Ok(Verification {
        gpu_vs_cpu_f64: agreement(&g, &c64),
        gpu_vs_cpu_f32: agreement(&g, &c32),
        cpu_f32_vs_cpu_f64: agreement(&c32, &c64),
        gpu: g,
        cpu_f64: c64,
        cpu_f32: c32,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::backend::Evaluation;
    use crate::model::kc::{CriterionResult, KcResult};
    use crate::model::params::DesignSpace;
    use crate::model::{Divergence, EventOutputs, Outcome};

    fn eval(r4: f64, angle_deg: f64, ok: bool) -> Evaluation {
        let c = CriterionResult {
            response: angle_deg.to_radians(),
            range: [-0.1f64.to_radians(), 0.0],
            in_range: false,
            residual: 0.01,
        };
        let out = EventOutputs {
            r4,
            var_a_z: 0.5,
            peak_abs_a_x: 2.0,
            tire_fz_min: 180.0,
            tire_fz_max: 9700.0,
            tire_fz_std: 900.0,
            module_ext_min: -0.023,
            module_ext_max: 0.01,
            bumper_engaged: false,
            rebound_engaged: false,
            rod_peak_tension: [3000.0; 5],
            rod_peak_deflection: [0.002; 5],
        };
        Evaluation {
            design: Design::baseline(&DesignSpace::default()),
            kc: KcResult {
                r1: c,
                r2: c,
                r3: c,
                r5: c,
                longitudinal_compliance: 0.9e-6,
                bushings: None,
                brake: None,
            },
            dynamic: if ok {
                Outcome::Ok(out)
            } else {
                Outcome::Diverged(Divergence::from_code(12, 30))
            },
        }
    }

    fn rows(e: &[Evaluation]) -> Vec<ResultRow> {
        let source = Source {
            backend: "test".into(),
            precision: Precision::F64,
        };
        ResultRow::batch(e, &DesignSpace::default(), &source)
    }

    fn kinds(a: &Agreement) -> Vec<String> {
        a.failures
            .iter()
            .map(|f| {
                let v = serde_json::to_value(f).unwrap();
                v["kind"].as_str().unwrap().to_string()
            })
            .collect()
    }

    #[test]
    fn agreeing_batches_pass() {
        let a = rows(&[eval(0.4, 0.15, true), eval(0.2, -0.05, true)]);
        let b = rows(&[
            eval(0.4 * (1.0 + 5e-5), 0.15 + 5e-6, true),
            eval(0.2, -0.05, true),
        ]);
        let ag = agreement(&a, &b);
        assert!(ag.passes(), "{:?}", ag.failures);
        assert_eq!(ag.compared, 2);
        assert!((ag.r4_max_rel_err - 5e-5).abs() < 1e-8);
        assert_eq!(ag.worst_r4, Some(0));
        // Every numeric output of the row is compared, K&C angles in degrees.
        assert!(ag.outputs.iter().any(|o| o.name == "rod_peak_tension_N_5"));
        assert!((ag.kc_max() - 5e-6).abs() < 1e-9);
    }

    #[test]
    fn bushing_deflections_are_compared_like_the_tensions() {
        let with = |f: &dyn Fn(&mut [f64; 5])| {
            let mut e = eval(0.4, 0.15, true);
            if let Outcome::Ok(o) = &mut e.dynamic {
                f(&mut o.rod_peak_deflection);
            }
            e
        };
        let reference = rows(&[with(&|_| {}), with(&|e| e[3] = 2.2e-7)]);
        // Rod 2 off by 3e-5 relative; rod 4 near zero in the second candidate, measured
        // against 1e-3 of the column's largest (2 mm), not against its own size.
        let test = rows(&[with(&|e| e[1] *= 1.0 + 3e-5), with(&|e| e[3] = 2e-7)]);
        let ag = agreement(&test, &reference);
        assert!(ag.passes(), "{:?}", ag.failures);
        let err = |name: &str| {
            ag.outputs
                .iter()
                .find(|o| o.name == name)
                .unwrap_or_else(|| panic!("{name} is not compared"))
                .max
        };
        assert!((err("bushing_deflection_peak_mm_2") - 3e-5).abs() < 1e-9);
        assert!((err("deflection_mm") - 3e-5).abs() < 1e-9);
        assert!((err("bushing_deflection_peak_mm_4") - 1e-2).abs() < 1e-9);
        assert_eq!(err("bushing_deflection_peak_mm_5"), 0.0);
        // Not finite in an ok candidate: a failure naming the column, and the criterion's
        // column is not finite either.
        let nan = rows(&[with(&|e| e[4] = f64::NAN), with(&|_| {})]);
        let ag = agreement(&nan, &reference);
        assert_eq!(kinds(&ag), ["non_finite", "non_finite"]);
        let text: Vec<String> = ag.failures.iter().map(|f| f.to_string()).collect();
        assert!(text[0].contains("bushing_deflection_peak_mm_5"), "{text:?}");
        assert!(text[1].contains("deflection_mm"), "{text:?}");
    }

    #[test]
    fn a_nan_output_of_an_ok_candidate_fails() {
        // f64::max drops NaN: folding with it let such a candidate pass.
        let good = rows(&[eval(0.4, 0.15, true), eval(0.2, 0.1, true)]);
        let nan = rows(&[eval(f64::NAN, 0.15, true), eval(0.2, 0.1, true)]);
        let ag = agreement(&nan, &good);
        assert!(!ag.passes());
        assert_eq!(kinds(&ag), ["non_finite"]);
        let text = ag.failures[0].to_string();
        assert!(
            text.contains("r4") && text.contains("candidate 0"),
            "{text}"
        );
        // In any output, and in the reference too.
        let mut e = eval(0.4, 0.15, true);
        if let Outcome::Ok(o) = &mut e.dynamic {
            o.rod_peak_tension[3] = f64::INFINITY;
        }
        let ag = agreement(&good[..1], &rows(&[e]));
        assert_eq!(kinds(&ag), ["non_finite"]);
        assert!(ag.failures[0].to_string().contains("rod_peak_tension_N_4"));
        let ag = agreement(&rows(&[eval(0.4, f64::NAN, true)]), &good[..1]);
        assert!(kinds(&ag).contains(&"non_finite".to_string()));
    }

    #[test]
    fn ok_on_one_side_and_diverged_on_the_other_fails() {
        let a = rows(&[eval(0.4, 0.15, true), eval(0.2, 0.1, true)]);
        let b = rows(&[eval(0.4, 0.15, true), eval(0.2, 0.1, false)]);
        let ag = agreement(&a, &b);
        assert_eq!(kinds(&ag), ["status_mismatch"]);
        assert_eq!(ag.status_mismatches, 1);
        let text = ag.failures[0].to_string();
        assert!(
            text.contains("candidate 1") && text.contains("carrier rotation"),
            "{text}"
        );
    }

    /// A car without a solution in both runs (a design factor's value) is counted, not
    /// compared: its K&C outputs are null by design. In one run only, it is a mismatch.
    #[test]
    fn a_car_without_a_solution_in_both_runs_is_counted_not_compared() {
        let mut none = eval(0.4, f64::NAN, true);
        none.dynamic = Outcome::no_car(crate::model::outcome::CarFault::Tire);
        let a = rows(&[eval(0.4, 0.15, true), none.clone()]);
        let ag = agreement(&a, &a.clone());
        assert!(ag.passes(), "{:?}", kinds(&ag));
        assert_eq!((ag.compared, ag.no_car, ag.diverged), (1, 1, 0));
        let b = rows(&[eval(0.4, 0.15, true), eval(0.2, 0.1, false)]);
        let ag = agreement(&a, &b);
        assert_eq!(ag.status_mismatches, 1);
        assert!(kinds(&ag).contains(&"status_mismatch".to_string()));
    }

    #[test]
    fn the_angles_are_the_responses_of_the_k_and_c_criteria_with_a_range() {
        assert_eq!(
            kc_angles(),
            [
                "criteria_r1_response_deg",
                "criteria_r2_response_deg",
                "criteria_r3_response_deg",
                "criteria_r5_response_deg",
            ]
        );
        assert_eq!(R4.entry().column, "r4");
        // One error per angle, compared or not.
        assert_eq!(agreement(&[], &[]).kc_max_abs_err_deg, [0.0; 4]);
    }

    #[test]
    fn nothing_compared_fails() {
        let ag = agreement(&[], &[]);
        assert_eq!(kinds(&ag), ["nothing_compared"]);
        let d = rows(&[eval(0.4, 0.15, false), eval(0.2, 0.1, false)]);
        let ag = agreement(&d, &d);
        assert_eq!(kinds(&ag), ["nothing_compared"]);
        assert_eq!(ag.diverged, 2);
    }

    #[test]
    fn errors_beyond_the_tolerances_fail() {
        let a = rows(&[eval(0.4, 0.15, true)]);
        let r4 = rows(&[eval(0.4 * (1.0 + 2e-4), 0.15, true)]);
        assert_eq!(kinds(&agreement(&r4, &a)), ["tolerance"]);
        let kc = rows(&[eval(0.4, 0.15 + 2e-5, true)]);
        let ag = agreement(&kc, &a);
        // All four angles (they are equal in this batch).
        assert_eq!(kinds(&ag), ["tolerance"; 4]);
        assert!(
            ag.failures[0]
                .to_string()
                .contains("criteria_r1_response_deg")
        );
    }
}
