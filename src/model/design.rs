//! A candidate: the five rods' axial stiffnesses, validated against the design box.

use super::params::{DesignSpace, KN_PER_MM, RODS};

/// Five rod stiffnesses k_1..k_5, N/m, each inside the design box.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Design {
    k: [f64; RODS],
}

/// Why a stiffness vector is not a design.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    #[error("expected {expected} stiffnesses (k1..k5), got {got}")]
    Count { expected: usize, got: usize },
    #[error("k{index} = {value} kN/mm is not a finite number")]
    NotFinite { index: usize, value: f64 },
    #[error("k{index} = {value} kN/mm is outside the design box {lo}..{hi} kN/mm")]
    OutOfBounds {
        index: usize,
        value: f64,
        lo: f64,
        hi: f64,
    },
}

impl Design {
    /// Validates stiffnesses given in kN/mm (the user-facing unit) against the design box.
    pub fn from_kn_per_mm(k: &[f64], space: &DesignSpace) -> Result<Self, DesignError> {
        if k.len() != RODS {
            return Err(DesignError::Count {
                expected: RODS,
                got: k.len(),
            });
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
        Ok(Self { k: out })
    }

    /// A design from N/m values without checking the box: for values that were in it when they
    /// were formed (a sweep's sampled point, an optimizer's kept candidate), and for tests that
    /// need a candidate the box would reject (NaN, absurd stiffness) to prove such candidates
    /// are flagged, not fatal.
    pub fn unchecked(k_n_per_m: [f64; RODS]) -> Self {
        Self { k: k_n_per_m }
    }

    /// The baseline of a design space (C0 by default).
    pub fn baseline(space: &DesignSpace) -> Self {
        Self { k: space.baseline }
    }

    /// Maps the normalized logarithmic variable u in [0,1]^5 onto the box:
    /// k = lo (hi/lo)^u (MODEL.md section 2).
    pub fn from_unit(u: &[f64; RODS], space: &DesignSpace) -> Self {
        let [lo, hi] = space.bounds;
        Self {
            k: u.map(|ui| lo * (hi / lo).powf(ui.clamp(0.0, 1.0))),
        }
    }

    /// The normalized logarithmic variable of this design.
    pub fn to_unit(&self, space: &DesignSpace) -> [f64; RODS] {
        let [lo, hi] = space.bounds;
        self.k.map(|k| (k / lo).ln() / (hi / lo).ln())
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
            Err(DesignError::Count { got: 4, .. })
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
