//! The multi-criteria problem of MODEL.md section 5: which criteria are minimized, their goals
//! g_i and weights w_i, and the goal-attainment scalarization built from them.

use std::fmt;

/// One of the five criteria r = [r1, r2, r3, r4, r5] (paper eq. 5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CriterionId {
    /// Braking compliance steer residual, deg^2.
    R1,
    /// Driving compliance steer residual, deg^2.
    R2,
    /// Lateral compliance steer residual, deg^2.
    R3,
    /// Variance of the body's longitudinal acceleration over the bump event, (m/s^2)^2.
    R4,
    /// Lateral compliance camber residual, deg^2.
    R5,
}

impl CriterionId {
    /// Every criterion, in the order of the criteria vector.
    pub const ALL: [CriterionId; 5] = [Self::R1, Self::R2, Self::R3, Self::R4, Self::R5];

    /// The name used in files and output: `r1` .. `r5`.
    pub fn name(self) -> &'static str {
        ["r1", "r2", "r3", "r4", "r5"][self.index()]
    }

    /// The criterion called `name` (`r1` .. `r5`).
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Position in the criteria vector r = [r1, r2, r3, r4, r5].
    pub fn index(self) -> usize {
        self as usize
    }

    /// What the criterion measures, in words.
    pub fn describe(self) -> &'static str {
        match self {
            Self::R1 => "braking compliance steer",
            Self::R2 => "driving compliance steer",
            Self::R3 => "lateral compliance steer",
            Self::R4 => "variance of the body's longitudinal acceleration over the bump",
            Self::R5 => "lateral compliance camber",
        }
    }
}

impl fmt::Display for CriterionId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which criteria are minimized, with the goals and weights of goal attainment (MODEL.md
/// section 5). Goals are relative to the baseline: g_i = 0 asks every criterion to reach its
/// value at C0, g_i = -0.5 to halve it.
#[derive(Clone, Debug, PartialEq)]
pub struct Objectives {
    /// The criteria minimized, each once, in file order. Default r1..r5.
    pub criteria: Vec<CriterionId>,
    /// Goal g_i per criterion (indexed by [`CriterionId::index`]), relative to C0. Default 0.
    pub goals: [f64; 5],
    /// Weight w_i > 0 per criterion. Default 1.
    pub weights: [f64; 5],
}

impl Default for Objectives {
    fn default() -> Self {
        Self {
            criteria: CriterionId::ALL.to_vec(),
            goals: [0.0; 5],
            weights: [1.0; 5],
        }
    }
}

impl Objectives {
    /// The goal-attainment factor gamma = max_i (r_i / r_i(C0) - g_i) / w_i over the chosen
    /// criteria, for criteria `r` and their baseline values `r0` (both r1..r5).
    pub fn attainment(&self, r: &[f64; 5], r0: &[f64; 5]) -> f64 {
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
    fn names_round_trip_and_index_the_criteria_vector() {
        for (i, c) in CriterionId::ALL.into_iter().enumerate() {
            assert_eq!(c.index(), i);
            assert_eq!(CriterionId::from_name(c.name()), Some(c));
        }
        assert_eq!(CriterionId::from_name("r6"), None);
        assert_eq!(CriterionId::R4.to_string(), "r4");
    }

    #[test]
    fn attainment_is_the_worst_weighted_shortfall() {
        let mut o = Objectives::default();
        let r0 = [2.0, 1.0, 4.0, 0.5, 1.0];
        // r / r0 = [0.5, 2.0, 0.25, 1.0, 1.5]: the worst is r2.
        let r = [1.0, 2.0, 1.0, 0.5, 1.5];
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
