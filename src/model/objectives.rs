//! The multi-criteria problem of MODEL.md section 5: which criteria are minimized, their goals
//! g_i and weights w_i, and the goal-attainment scalarization built from them.

pub use super::criteria::{COUNT, Criteria, CriterionId};

/// Which criteria are minimized, with the goals and weights of goal attainment (MODEL.md
/// section 5). Goals are relative to the baseline: g_i = 0 asks every criterion to reach its
/// value at C0, g_i = -0.5 to halve it.
#[derive(Clone, Debug, PartialEq)]
pub struct Objectives {
    /// The criteria minimized, each once, in file order. Default r1..r5.
    pub criteria: Vec<CriterionId>,
    /// Goal g_i per criterion of the registry (indexed by [`CriterionId::index`]), relative
    /// to C0. Default 0.
    pub goals: Criteria,
    /// Weight w_i > 0 per criterion. Default 1.
    pub weights: Criteria,
    /// How an event criterion's per-event ratios make one objective over a study's events
    /// (MODEL.md 5.2). Default the mean.
    pub aggregate: Aggregate,
}

/// The aggregate of an event criterion's per-event ratios q_e = c_e(k) / c_e(C0) over a
/// study's events (MODEL.md 5.2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Aggregate {
    /// sum_e p_e q_e / sum_e p_e, p_e the events' shares.
    #[default]
    Mean,
    /// max_e q_e.
    Worst,
}

impl Aggregate {
    /// The names of the file's `aggregate`, in [`Aggregate::index`] order.
    pub const NAMES: [&'static str; 2] = ["mean", "worst"];

    /// Its position in [`Aggregate::NAMES`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The aggregate at position `i` of [`Aggregate::NAMES`].
    pub fn of_index(i: usize) -> Self {
        if i == 1 { Self::Worst } else { Self::Mean }
    }

    /// Its name in files and reports.
    pub fn name(self) -> &'static str {
        Self::NAMES[self.index()]
    }

    /// The aggregate of ratios `q` of weights `p` (one each, in the same order, at least one;
    /// the weights finite and positive). One ratio is returned unchanged; a NaN ratio makes
    /// the aggregate NaN, never a number that ignores it.
    pub fn of(self, q: &[f64], p: &[f64]) -> f64 {
        if q.len() == 1 {
            return q[0];
        }
        match self {
            Self::Mean => weighted_mean(q, p),
            Self::Worst => worst(q.iter().copied()),
        }
    }
}

/// The largest of `values`, NaN if any is NaN (`f64::max` would drop it); -inf for none.
pub fn worst(values: impl IntoIterator<Item = f64>) -> f64 {
    values.into_iter().fold(f64::NEG_INFINITY, |a, b| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.max(b)
        }
    })
}

/// sum_e p_e q_e / sum_e p_e for finite positive weights `p`, whatever their size: the
/// weights are first scaled by the power of two that brings the largest into [1, 2), so no
/// product or sum of them overflows (1e308 + 1e308) and the largest cannot underflow
/// (5e-324 * 0.4 = 0). A power of two scales exactly, so where the plain formula neither
/// overflows nor underflows the mean is the plain formula's to the bit.
fn weighted_mean(q: &[f64], p: &[f64]) -> f64 {
    let top = p.iter().copied().fold(0.0, f64::max);
    let e = exponent(top);
    // 2^-e in two factors, each within f64's normal range (-e is in [-1023, 1074]).
    let (a, b) = (-e / 2, -e - (-e / 2));
    let scaled = |p: f64| p * pow2(a) * pow2(b);
    let total: f64 = p.iter().map(|&p| scaled(p)).sum();
    q.iter().zip(p).map(|(q, &p)| scaled(p) * q).sum::<f64>() / total
}

/// The exponent e of finite `x > 0`'s leading bit, 2^e <= x < 2^(e+1) (subnormals too).
fn exponent(x: f64) -> i32 {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    if biased == 0 {
        // x = m 2^-1074 with m < 2^52: the leading bit of m.
        (63 - bits.leading_zeros() as i32) - 1074
    } else {
        biased - 1023
    }
}

/// 2^n, for n in [-1022, 1023].
fn pow2(n: i32) -> f64 {
    f64::from_bits(((n + 1023) as u64) << 52)
}

impl Default for Objectives {
    fn default() -> Self {
        Self {
            criteria: CriterionId::defaults(),
            goals: [0.0; COUNT],
            weights: [1.0; COUNT],
            aggregate: Aggregate::Mean,
        }
    }
}

impl Objectives {
    /// The goal-attainment factor gamma = max_i (r_i / r_i(C0) - g_i) / w_i over the chosen
    /// criteria, for criteria `r` and their baseline values `r0` (both per criterion of the
    /// registry); NaN where any term is NaN.
    pub fn attainment(&self, r: &Criteria, r0: &Criteria) -> f64 {
        worst(self.criteria.iter().map(|c| {
            let i = c.index();
            (r[i] / r0[i] - self.goals[i]) / self.weights[i]
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn attainment_is_the_worst_weighted_shortfall() {
        let mut o = Objectives::default();
        let widen =
            |r: [f64; 5]| -> Criteria { std::array::from_fn(|i| r.get(i).copied().unwrap_or(1.0)) };
        let r0 = widen([2.0, 1.0, 4.0, 0.5, 1.0]);
        // r / r0 = [0.5, 2.0, 0.25, 1.0, 1.5]: the worst is r2.
        let r = widen([1.0, 2.0, 1.0, 0.5, 1.5]);
        assert_eq!(o.attainment(&r, &r0), 2.0);
        // Goal -0.5 and weight 0.5 on r5: (1.5 + 0.5) / 0.5 = 4.
        o.goals[4] = -0.5;
        o.weights[4] = 0.5;
        assert_eq!(o.attainment(&r, &r0), 4.0);
        // Only r1 and r3 chosen.
        o.criteria = vec![CriterionId::R1, CriterionId::R3];
        assert_eq!(o.attainment(&r, &r0), 0.5);
    }

    #[test]
    fn the_mean_holds_for_any_finite_positive_shares() {
        let q = [2.43, 1.77];
        let mean = Aggregate::Mean;
        // 1e308 + 1e308 overflows the plain formula (NaN); equal shares of any size give the
        // plain mean of the ratios.
        assert_eq!(mean.of(&q, &[1e308, 1e308]), 2.1);
        assert_eq!(mean.of(&q, &[f64::MAX, f64::MAX]), 2.1);
        // 5e-324 * q underflows the plain formula (0.5 whatever q).
        assert_eq!(mean.of(&q, &[5e-324, 5e-324]), 2.1);
        let q = [0.3, 0.488];
        assert_eq!(mean.of(&q, &[5e-324, 5e-324]), (0.3 + 0.488) / 2.0);
        // Uneven shares at both ends of the range: 1 : 3.
        let (plain, got) = ((0.3 + 3.0 * 0.488) / 4.0, mean.of(&q, &[1e-320, 3e-320]));
        assert!((got - plain).abs() <= 1e-15, "{got} {plain}");
        let got = mean.of(&q, &[4e307, 1.2e308]);
        assert!((got - plain).abs() <= 1e-15, "{got} {plain}");
        // A share far below the others weighs nothing, without underflow to NaN.
        assert_eq!(mean.of(&q, &[1.0, 5e-324]), 0.3);
    }

    #[test]
    fn the_mean_is_the_plain_formula_where_that_does_not_overflow() {
        let mut rng = 0x2545_f491_4f6c_dd1d_u64;
        let mut next = || {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        for n in 2..8 {
            for _ in 0..200 {
                let q: Vec<f64> = (0..n).map(|_| 3.0 * next()).collect();
                let p: Vec<f64> = (0..n).map(|_| 1e-3 + 1e3 * next()).collect();
                let plain =
                    q.iter().zip(&p).map(|(q, p)| p * q).sum::<f64>() / p.iter().sum::<f64>();
                assert_eq!(Aggregate::Mean.of(&q, &p).to_bits(), plain.to_bits());
            }
        }
    }

    #[test]
    fn a_nan_ratio_or_term_is_never_dropped() {
        for a in [Aggregate::Mean, Aggregate::Worst] {
            assert!(a.of(&[f64::NAN, 2.0], &[1.0, 1.0]).is_nan(), "{a:?}");
            assert!(a.of(&[2.0, f64::NAN], &[1.0, 1.0]).is_nan(), "{a:?}");
        }
        assert_eq!(worst([1.0, 3.0, 2.0]), 3.0);
        assert_eq!(worst([]), f64::NEG_INFINITY);
        let o = Objectives::default();
        let mut r = [1.0; COUNT];
        r[CriterionId::R4.index()] = f64::NAN;
        assert!(o.attainment(&r, &[1.0; COUNT]).is_nan());
        // 0 / 0 at C0.
        let mut r0 = [1.0; COUNT];
        r0[CriterionId::R2.index()] = 0.0;
        let mut r = [1.0; COUNT];
        r[CriterionId::R2.index()] = 0.0;
        assert!(o.attainment(&r, &r0).is_nan());
    }

    #[test]
    fn exponent_and_pow2_bracket_every_positive_double() {
        for x in [
            5e-324,
            1e-320,
            2.2e-308,
            0.3,
            1.0,
            1.5,
            2.0,
            1e308,
            f64::MAX,
        ] {
            let e = exponent(x);
            // 2^e <= x < 2^(e+1): scaling by 2^-e lands in [1, 2).
            let y = x * pow2(-e / 2) * pow2(-e - (-e / 2));
            assert!((1.0..2.0).contains(&y), "{x}: e = {e}, y = {y}");
        }
        assert_eq!(pow2(0), 1.0);
        assert_eq!(pow2(-1022), f64::MIN_POSITIVE);
        assert_eq!(pow2(1023), 2f64.powi(1023));
    }
}
