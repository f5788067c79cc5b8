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

    /// The aggregate of ratios `q` of weights `p` (one each, in the same order, at least one).
    /// One ratio is returned unchanged.
    pub fn of(self, q: &[f64], p: &[f64]) -> f64 {
        if q.len() == 1 {
            return q[0];
        }
        match self {
            Self::Mean => q.iter().zip(p).map(|(q, p)| p * q).sum::<f64>() / p.iter().sum::<f64>(),
            Self::Worst => q.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }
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
    /// registry).
    pub fn attainment(&self, r: &Criteria, r0: &Criteria) -> f64 {
        self.criteria
            .iter()
            .map(|c| {
                let i = c.index();
                (r[i] / r0[i] - self.goals[i]) / self.weights[i]
            })
            .fold(f64::NEG_INFINITY, f64::max)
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
}
