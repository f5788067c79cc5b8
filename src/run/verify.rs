//! Agreement of two batches of evaluations of the same designs (GPU f32 against CPU f64, or
//! against CPU f32), against the tolerances of MODEL.md section 6.

use crate::backend::Evaluation;

/// r4 may differ from the f64 reference by this much, relative (MODEL.md section 6).
pub const R4_REL_TOL: f64 = 1e-4;
/// Each K&C angle may differ by this much, degrees (MODEL.md section 6).
pub const KC_ABS_TOL_DEG: f64 = 1e-5;

/// Error statistics of one output over a batch.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ErrorStats {
    pub name: String,
    pub max: f64,
    pub p99: f64,
}

/// How two batches of evaluations of the same designs agree.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Agreement {
    pub n: usize,
    /// Candidates both runs completed (the others are excluded from the statistics).
    pub compared: usize,
    /// Candidates whose status differs between the runs (one diverged, the other not).
    pub status_mismatches: usize,
    pub r4_max_rel_err: f64,
    pub r4_p99_rel_err: f64,
    /// Relative errors of the other dynamic outputs, each scaled by max(|ref|, 1e-3 of the
    /// batch's largest |ref|) so outputs that cross zero do not blow up.
    pub outputs: Vec<ErrorStats>,
    /// Max absolute error of each K&C angle, degrees: r1, r2, r3, r5.
    pub kc_max_abs_err_deg: [f64; 4],
    /// Index of the candidate with the largest r4 error.
    pub worst_r4: Option<usize>,
}

fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let idx = ((v.len() - 1) as f64 * q).round() as usize;
    v[idx]
}

/// Compares `test` against `reference`, candidate by candidate (same designs, same order).
pub fn agreement(test: &[Evaluation], reference: &[Evaluation]) -> Agreement {
    assert_eq!(test.len(), reference.len(), "batches of different sizes");
    let both: Vec<(&Evaluation, &Evaluation)> = test
        .iter()
        .zip(reference)
        .filter(|(a, b)| a.dynamic.status.is_ok() && b.dynamic.status.is_ok())
        .collect();
    let mismatches = test
        .iter()
        .zip(reference)
        .filter(|(a, b)| a.dynamic.status.is_ok() != b.dynamic.status.is_ok())
        .count();
    let mut r4: Vec<f64> = both
        .iter()
        .map(|(a, b)| ((a.dynamic.r4 - b.dynamic.r4) / b.dynamic.r4).abs())
        .collect();
    let worst_r4 = r4
        .iter()
        .enumerate()
        .max_by(|x, y| x.1.total_cmp(y.1))
        .map(|(i, _)| i);
    let r4_max = r4.iter().copied().fold(0.0, f64::max);
    let r4_p99 = percentile(&mut r4, 0.99);

    let out = |e: &Evaluation, k: usize| e.dynamic.dynamic_outputs()[k].1;
    let names = crate::model::Outcome::diverged(0)
        .dynamic_outputs()
        .map(|(n, _)| n);
    let mut outputs = Vec::new();
    for (k, name) in names.iter().enumerate().skip(1) {
        let refs: Vec<f64> = both.iter().map(|(_, b)| out(b, k)).collect();
        let scale = refs.iter().fold(0.0f64, |m, v| m.max(v.abs())) * 1e-3;
        let mut errs: Vec<f64> = both
            .iter()
            .map(|(a, b)| {
                let (x, y) = (out(a, k), out(b, k));
                (x - y).abs() / y.abs().max(scale).max(f64::MIN_POSITIVE)
            })
            .collect();
        outputs.push(ErrorStats {
            name: name.to_string(),
            max: errs.iter().copied().fold(0.0, f64::max),
            p99: percentile(&mut errs, 0.99),
        });
    }

    let mut kc = [0.0f64; 4];
    for (a, b) in test.iter().zip(reference) {
        let pairs = [
            (a.kc.r1.response, b.kc.r1.response),
            (a.kc.r2.response, b.kc.r2.response),
            (a.kc.r3.response, b.kc.r3.response),
            (a.kc.r5.response, b.kc.r5.response),
        ];
        for (m, (x, y)) in kc.iter_mut().zip(pairs) {
            let e = (x - y).abs().to_degrees();
            // NaN (a failed solve) counts as an infinite error.
            *m = m.max(if e.is_nan() { f64::INFINITY } else { e });
        }
    }
    Agreement {
        n: test.len(),
        compared: both.len(),
        status_mismatches: mismatches,
        r4_max_rel_err: r4_max,
        r4_p99_rel_err: r4_p99,
        outputs,
        kc_max_abs_err_deg: kc,
        worst_r4,
    }
}

impl Agreement {
    /// The largest K&C angle error, degrees.
    pub fn kc_max(&self) -> f64 {
        self.kc_max_abs_err_deg.iter().copied().fold(0.0, f64::max)
    }

    /// Whether MODEL.md section 6's tolerances hold: r4 within 1e-4 relative and each K&C
    /// angle within 1e-5 deg for every candidate, and no candidate diverged in one run only.
    pub fn passes(&self) -> bool {
        self.status_mismatches == 0
            && self.r4_max_rel_err <= R4_REL_TOL
            && self.kc_max() <= KC_ABS_TOL_DEG
    }
}
