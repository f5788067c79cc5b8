//! A candidate: the five rods' axial stiffnesses, validated against the design box, and the
//! values of the study's design factors (MODEL.md 2.1).

use super::params::{DesignSpace, FactorError, KN_PER_MM, RODS};

/// Five rod stiffnesses k_1..k_5, N/m, each inside the design box, and the study's factors'
/// values in their own terms (file order; empty: every factor at the scenario's value).
#[derive(Clone, Debug, PartialEq)]
pub struct Design {
    k: [f64; RODS],
    factors: Vec<f64>,
}

/// Why a stiffness vector is not a design.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    #[error("expected {expected} numbers ({what}), got {got}")]
    Count {
        expected: usize,
        got: usize,
        what: String,
    },
    #[error("k{index} = {value} kN/mm is not a finite number")]
    NotFinite { index: usize, value: f64 },
    #[error("k{index} = {value} kN/mm is outside the design box {lo}..{hi} kN/mm")]
    OutOfBounds {
        index: usize,
        value: f64,
        lo: f64,
        hi: f64,
    },
    #[error(transparent)]
    Factor(#[from] FactorError),
}

impl Design {
    /// Validates stiffnesses given in kN/mm (the user-facing unit) against the design box,
    /// then the factors' values in their own terms against their bounds: `k1..k5, f1..fm`.
    pub fn from_kn_per_mm(k: &[f64], space: &DesignSpace) -> Result<Self, DesignError> {
        if k.len() != space.dimension() {
            return Err(DesignError::Count {
                expected: space.dimension(),
                got: k.len(),
                what: Self::names(space).join(", "),
            });
        }
        let (k, values) = k.split_at(RODS);
        let mut factors = Vec::with_capacity(values.len());
        for (f, &x) in space.factors.iter().zip(values) {
            f.check(x)?;
            factors.push(x);
        }
        let (lo, hi) = (space.bounds[0] / KN_PER_MM, space.bounds[1] / KN_PER_MM);
        let mut out = [0.0; RODS];
        for (i, &v) in k.iter().enumerate() {
            if !v.is_finite() {
                return Err(DesignError::NotFinite {
                    index: i + 1,
                    value: v,
                });
            }
            if !space.contains(v * KN_PER_MM) {
                return Err(DesignError::OutOfBounds {
                    index: i + 1,
                    value: v,
                    lo,
                    hi,
                });
            }
            out[i] = v * KN_PER_MM;
        }
        Ok(Self { k: out, factors })
    }

    /// The names of the design's numbers: `k1`..`k5`, then the factors'.
    pub fn names(space: &DesignSpace) -> Vec<String> {
        (1..=RODS)
            .map(|i| format!("k{i}"))
            .chain(space.factors.iter().map(|f| f.name.clone()))
            .collect()
    }

    /// A design from N/m values without checking the box: for values that were in it when they
    /// were formed (a sweep's sampled point, an optimizer's kept candidate), and for tests that
    /// need a candidate the box would reject (NaN, absurd stiffness) to prove such candidates
    /// are flagged, not fatal.
    pub fn unchecked(k_n_per_m: [f64; RODS]) -> Self {
        Self {
            k: k_n_per_m,
            factors: Vec::new(),
        }
    }

    /// The same stiffnesses with the factors' values `factors` (file order, own terms).
    pub fn with_factors(self, factors: Vec<f64>) -> Self {
        Self { factors, ..self }
    }

    /// The baseline of a design space (C0 by default): every factor at the scenario's value.
    pub fn baseline(space: &DesignSpace) -> Self {
        Self {
            k: space.baseline,
            factors: space.factors.iter().map(|f| f.baseline).collect(),
        }
    }

    /// Maps the normalized variable u in [0,1]^(5+m) onto the box: k = lo (hi/lo)^u
    /// (MODEL.md section 2), each factor by its own scale (2.1). Without factors u holds the
    /// five k only.
    pub fn from_unit(u: &[f64], space: &DesignSpace) -> Self {
        let [lo, hi] = space.bounds;
        Self {
            k: std::array::from_fn(|i| lo * (hi / lo).powf(u[i].clamp(0.0, 1.0))),
            factors: space
                .factors
                .iter()
                .zip(&u[RODS..])
                .map(|(f, &ui)| f.from_unit(ui))
                .collect(),
        }
    }

    /// The normalized variable of this design: five k, then the factors.
    pub fn to_unit(&self, space: &DesignSpace) -> Vec<f64> {
        let [lo, hi] = space.bounds;
        let k = self.k.map(|k| (k / lo).ln() / (hi / lo).ln());
        k.into_iter()
            .chain(
                space
                    .factors
                    .iter()
                    .zip(self.factor_values(space))
                    .map(|(f, x)| f.to_unit(x)),
            )
            .collect()
    }

    /// The factors' values as held (empty: every one at the scenario's value).
    pub fn factors(&self) -> &[f64] {
        &self.factors
    }

    /// Every factor's value of `space`, the scenario's where the design holds none.
    pub fn factor_values<'a>(&'a self, space: &'a DesignSpace) -> impl Iterator<Item = f64> + 'a {
        space
            .factors
            .iter()
            .enumerate()
            .map(|(i, f)| self.factors.get(i).copied().unwrap_or(f.baseline))
    }

    /// Stiffnesses, N/m.
    pub fn k(&self) -> &[f64; RODS] {
        &self.k
    }

    /// Stiffnesses, kN/mm.
    pub fn kn_per_mm(&self) -> [f64; RODS] {
        self.k.map(|k| k / KN_PER_MM)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_out_of_box_nan_and_wrong_count() {
        let s = DesignSpace::default();
        assert!(matches!(
            Design::from_kn_per_mm(&[1.0; 4], &s),
            Err(DesignError::Count {
                got: 4,
                expected: 5,
                ..
            })
        ));
        assert!(matches!(
            Design::from_kn_per_mm(&[1.0, 1.0, f64::NAN, 1.0, 1.0], &s),
            Err(DesignError::NotFinite { index: 3, .. })
        ));
        assert!(matches!(
            Design::from_kn_per_mm(&[1.0, 1.0, 1.0, 14.5, 1.0], &s),
            Err(DesignError::OutOfBounds { index: 4, .. })
        ));
        assert!(Design::from_kn_per_mm(&[0.14, 14.0, 1.0, 1.0, 1.0], &s).is_ok());
    }

    #[test]
    fn unit_map_round_trips() {
        let s = DesignSpace::default();
        let d = Design::baseline(&s);
        let back = Design::from_unit(&d.to_unit(&s), &s);
        for (a, b) in d.k().iter().zip(back.k()) {
            assert!((a - b).abs() < 1e-9 * a);
        }
    }
}
