//! Design factors (MODEL.md 2.1, 1.4): numbers of the car that a study varies beside k, each
//! with its bounds and scale, and the place in [`Params`] it fills. A candidate's car is the
//! scenario's with its factors' values put in ([`Factor::apply`]); everything derived from the
//! car is derived again from it (`Model::car`).

use super::params::Params;

/// The numbers of a field in [`Params`] (SI): one for a scalar, three for a joint, five for a
/// per-rod list; None where the scenario does not hold them (a progression on linear
/// bushings).
pub type Access = fn(&mut Params) -> Option<&mut [f64]>;

/// Where a factor's value goes.
#[derive(Clone, Copy)]
pub struct Place {
    pub access: Access,
    /// Which of the field's numbers: None for every one (one value shared by all rods).
    pub index: Option<usize>,
    /// SI units per unit of the factor (1e-3 for mm).
    pub si: f64,
    /// A joint coordinate: the factor is an offset from the scenario's value (MODEL.md 2.1).
    pub offset: bool,
}

/// How a factor's bounds map onto u in [0, 1].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// u = (x - lo) / (hi - lo).
    Linear,
    /// u = ln(x / lo) / ln(hi / lo): positive quantities spanning a decade or more.
    Log,
}

impl Scale {
    pub const NAMES: [&'static str; 2] = ["linear", "log"];

    pub fn name(self) -> &'static str {
        match self {
            Scale::Linear => "linear",
            Scale::Log => "log",
        }
    }

    /// The value at u (clamped to [0, 1]) between `lo` and `hi` on this scale.
    pub fn at(self, lo: f64, hi: f64, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        match self {
            Scale::Linear => lo + u * (hi - lo),
            Scale::Log => lo * (hi / lo).powf(u),
        }
    }
}

/// One design factor, in its own terms (the field's user unit; a joint's offset in mm).
#[derive(Clone)]
pub struct Factor {
    /// Its name in rows and columns, e.g. `a4_y`.
    pub name: String,
    /// The field it varies, as the study names it, e.g. `vehicle.a4_mm.y`.
    pub field: String,
    /// The factor's unit as users read it, e.g. `mm`.
    pub unit: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub scale: Scale,
    /// The scenario's own value (0 for a joint's offset): C0's, inside [lo, hi].
    pub baseline: f64,
    pub place: Place,
}

impl std::fmt::Debug for Factor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Factor")
            .field("name", &self.name)
            .field("field", &self.field)
            .field("lo", &self.lo)
            .field("hi", &self.hi)
            .field("scale", &self.scale)
            .field("baseline", &self.baseline)
            .finish()
    }
}

impl PartialEq for Factor {
    /// Factors are equal when they name the same field the same way with the same bounds
    /// (the access is that field's, so it is not compared).
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.field == o.field
            && self.lo.to_bits() == o.lo.to_bits()
            && self.hi.to_bits() == o.hi.to_bits()
            && self.scale == o.scale
            && self.baseline.to_bits() == o.baseline.to_bits()
            && self.place.index == o.place.index
            && self.place.offset == o.place.offset
            && self.place.si.to_bits() == o.place.si.to_bits()
    }
}

/// Why a factor's value cannot be put into a car.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum FactorError {
    #[error("factor {name} = {value} is not a finite number")]
    NotFinite { name: String, value: f64 },
    #[error("factor {name} = {value} {unit} is outside its bounds {lo}..{hi}")]
    OutOfBounds {
        name: String,
        value: f64,
        unit: &'static str,
        lo: f64,
        hi: f64,
    },
    #[error("factor {name}: the scenario does not hold {field}")]
    Absent { name: String, field: String },
}

impl Factor {
    /// The value at the normalized variable u (clamped to [0, 1]).
    pub fn from_unit(&self, u: f64) -> f64 {
        self.scale.at(self.lo, self.hi, u)
    }

    /// The normalized variable of `x`.
    pub fn to_unit(&self, x: f64) -> f64 {
        match self.scale {
            Scale::Linear => (x - self.lo) / (self.hi - self.lo),
            Scale::Log => (x / self.lo).ln() / (self.hi / self.lo).ln(),
        }
    }

    /// Whether `x` is the scenario's own value, bit for bit: the car is then the scenario's.
    pub fn at_baseline(&self, x: f64) -> bool {
        x.to_bits() == self.baseline.to_bits()
    }

    /// Checks a value given by a user (`evaluate`, `--factor`): finite and inside the bounds.
    pub fn check(&self, x: f64) -> Result<(), FactorError> {
        if !x.is_finite() {
            return Err(FactorError::NotFinite {
                name: self.name.clone(),
                value: x,
            });
        }
        if !(self.lo..=self.hi).contains(&x) {
            return Err(FactorError::OutOfBounds {
                name: self.name.clone(),
                value: x,
                unit: self.unit,
                lo: self.lo,
                hi: self.hi,
            });
        }
        Ok(())
    }

    /// Puts `x` into `params`, a copy of the scenario's: a joint's offset moves the scenario's
    /// coordinate, any other value replaces the field's. At the baseline nothing changes, so
    /// the car is the scenario's bit for bit.
    pub fn apply(&self, params: &mut Params, x: f64) -> Result<(), FactorError> {
        if self.at_baseline(x) {
            return Ok(());
        }
        let Some(slots) = (self.place.access)(params) else {
            return Err(FactorError::Absent {
                name: self.name.clone(),
                field: self.field.clone(),
            });
        };
        let put = |s: &mut f64| {
            *s = if self.place.offset {
                *s + x * self.place.si
            } else {
                x * self.place.si
            }
        };
        match self.place.index {
            Some(i) => put(&mut slots[i]),
            None => slots.iter_mut().for_each(put),
        }
        Ok(())
    }
}

/// The scenario's parameters with every factor of `factors` at its value of `values`.
pub fn car_params(
    params: &Params,
    factors: &[Factor],
    values: &[f64],
) -> Result<Params, FactorError> {
    let mut p = params.clone();
    for (f, &x) in factors.iter().zip(values) {
        f.apply(&mut p, x)?;
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn a4_y() -> Factor {
        Factor {
            name: "a4_y".into(),
            field: "vehicle.a4_mm.y".into(),
            unit: "mm",
            lo: -5.0,
            hi: 5.0,
            scale: Scale::Linear,
            baseline: 0.0,
            place: Place {
                access: |p| Some(&mut p.vehicle.body_points[3][..]),
                index: Some(1),
                si: 1e-3,
                offset: true,
            },
        }
    }

    #[test]
    fn an_offset_moves_the_joint_and_the_baseline_changes_nothing() {
        let p = Params::default();
        let f = a4_y();
        let moved = car_params(&p, std::slice::from_ref(&f), &[4.0]).unwrap();
        let want = p.vehicle.body_points[3][1] + 4e-3;
        assert_eq!(moved.vehicle.body_points[3][1], want);
        assert_eq!(moved.vehicle.body_points[3][0], p.vehicle.body_points[3][0]);
        assert_eq!(car_params(&p, &[f], &[0.0]).unwrap(), p);
    }

    #[test]
    fn a_shared_value_fills_every_rod_and_an_absent_field_is_an_error() {
        let f = Factor {
            name: "progression".into(),
            field: "bushings.progression_mm".into(),
            unit: "mm",
            lo: 0.5,
            hi: 20.0,
            scale: Scale::Log,
            baseline: 2.0,
            place: Place {
                access: |p| p.bushings.progression.as_mut().map(|a| &mut a[..]),
                index: None,
                si: 1e-3,
                offset: false,
            },
        };
        let mut p = Params::default();
        assert!(matches!(
            f.apply(&mut p, 3.0),
            Err(FactorError::Absent { .. })
        ));
        p.bushings.progression = Some([2e-3; 5]);
        f.apply(&mut p, 3.0).unwrap();
        assert_eq!(p.bushings.progression, Some([3.0 * 1e-3; 5]));
    }

    #[test]
    fn unit_maps_round_trip_on_both_scales() {
        let mut f = a4_y();
        for scale in [Scale::Linear, Scale::Log] {
            f.scale = scale;
            (f.lo, f.hi) = if scale == Scale::Log {
                (0.5, 20.0)
            } else {
                (-5.0, 5.0)
            };
            for u in [0.0, 0.25, 0.5, 1.0] {
                assert!((f.to_unit(f.from_unit(u)) - u).abs() < 1e-12);
            }
            assert_eq!(f.from_unit(0.0), f.lo);
            assert!((f.from_unit(1.0) - f.hi).abs() < 1e-12 * f.hi.abs());
        }
        assert!(f.check(f64::NAN).is_err() && f.check(30.0).is_err() && f.check(1.0).is_ok());
    }
}
