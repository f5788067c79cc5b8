//! What the values of a scenario must satisfy: the rule of each field (its range, in the
//! field's user unit). The relations between fields are [`super::relations`]'s; this module
//! imports no other part of the format, so the field table and the road's fields both take
//! their rules from it.
//!
//! Every rule is what the physics needs for every command to end with a result: no accepted
//! value makes `kc`, `modes`, `simulate` or `bench` hang, panic or fail every candidate. An
//! upper bound says why a larger value is meaningless. (Whether the RK4 step is stable for a
//! stiffness is the model's to check, not the file's.)

use super::units::{Unit, num};
use crate::model::params::{MAX_RAYS, MAX_STEPS, MIN_PROGRESSION, MM};

/// Relative tolerance on `duration_s / step_s` being a whole number.
const STEP_TOLERANCE: f64 = 1e-9;
/// Closest the two ends of one line element may be, m (1 um: below that its direction is
/// noise).
pub(crate) const MIN_ELEMENT_LENGTH: f64 = 1e-6;

// ------------------------------------------------------------------------------------------
// Rules of single fields

/// The range a number must lie in, in the field's user unit (compared in SI, converted as the
/// file converts, so that a bound written in the file is itself accepted).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Real {
    /// Lower limit (-inf: none) and whether it is excluded.
    min: f64,
    min_open: bool,
    /// Upper limit (inf: none) and whether it is excluded.
    max: f64,
    max_open: bool,
    /// Whether 0 is allowed besides the range (a rate of 0 removes a spring).
    zero: bool,
    /// Why the limits are what they are ("" where they speak for themselves).
    why: &'static str,
}

impl Real {
    /// Any finite number.
    pub const FINITE: Real = Real {
        min: f64::NEG_INFINITY,
        min_open: false,
        max: f64::INFINITY,
        max_open: false,
        zero: false,
        why: "",
    };
    /// > 0.
    pub const POSITIVE: Real = Real {
        min: 0.0,
        min_open: true,
        ..Real::FINITE
    };
    /// >= 0 (-0 included).
    pub const NON_NEGATIVE: Real = Real {
        min: 0.0,
        ..Real::FINITE
    };

    /// The same rule, with `max` as an inclusive upper limit.
    pub const fn at_most(self, max: f64) -> Real {
        Real {
            max,
            max_open: false,
            ..self
        }
    }

    /// The same rule, with `min` as an inclusive lower limit.
    pub const fn at_least(self, min: f64) -> Real {
        Real {
            min,
            min_open: false,
            ..self
        }
    }

    /// The same rule, with 0 allowed besides its range: `0 or in [min, max]`.
    pub const fn or_zero(self) -> Real {
        Real { zero: true, ..self }
    }

    /// The same rule, with the reason for its limits.
    pub const fn because(self, why: &'static str) -> Real {
        Real { why, ..self }
    }

    fn holds(&self, unit: Unit, si: f64) -> bool {
        let (lo, hi) = (unit.to_si(self.min), unit.to_si(self.max));
        let above = if self.min_open { si > lo } else { si >= lo };
        let below = if self.max_open { si < hi } else { si <= hi };
        si.is_finite() && ((above && below) || (self.zero && si == 0.0))
    }

    /// What must hold, e.g. `must be in (0, 80]`.
    pub fn text(&self) -> String {
        let has_min = self.min > f64::NEG_INFINITY;
        let has_max = self.max < f64::INFINITY;
        let body = match (has_min, has_max) {
            (false, false) => "must be a finite number".to_string(),
            (true, false) => {
                let op = if self.min_open { ">" } else { ">=" };
                format!("must be {op} {}", self.min)
            }
            (false, true) => {
                let op = if self.max_open { "<" } else { "<=" };
                format!("must be {op} {}", self.max)
            }
            (true, true) => format!(
                "must be in {}{}, {}{}",
                if self.min_open { '(' } else { '[' },
                self.min,
                self.max,
                if self.max_open { ')' } else { ']' }
            ),
        };
        let body = if self.zero {
            body.replacen("must be", "must be 0 or", 1)
        } else {
            body
        };
        with_why(body, self.why)
    }

    /// Checks SI value `si` of a field in `unit`.
    pub fn check(&self, unit: Unit, si: f64) -> Result<(), String> {
        if !si.is_finite() {
            Err("must be a finite number".into())
        } else if !self.holds(unit, si) {
            Err(self.text())
        } else {
            Ok(())
        }
    }

    /// Checks every component of an array.
    pub fn check_all(&self, unit: Unit, si: &[f64]) -> Result<(), String> {
        if !si.iter().all(|x| x.is_finite()) {
            Err("every component must be a finite number".into())
        } else if !si.iter().all(|&x| self.holds(unit, x)) {
            Err(format!("every component {}", self.text()))
        } else {
            Ok(())
        }
    }
}

/// The range of a whole number.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Whole {
    pub min: usize,
    pub max: usize,
    pub odd: bool,
    pub why: &'static str,
}

impl Whole {
    /// What must hold, e.g. `must be odd and in 3..=255`.
    pub fn text(&self) -> String {
        let odd = if self.odd { "odd and " } else { "" };
        with_why(
            format!("must be {odd}in {}..={}", self.min, self.max),
            self.why,
        )
    }

    pub fn check(&self, n: usize) -> Result<(), String> {
        let ok = (self.min..=self.max).contains(&n) && (!self.odd || !n.is_multiple_of(2));
        if ok { Ok(()) } else { Err(self.text()) }
    }
}

/// What a list of names must be: at least one, each of `choices`, none twice.
pub(crate) fn names_text(choices: &[&str]) -> String {
    let list: Vec<String> = choices.iter().map(|c| format!("{c:?}")).collect();
    format!("must name at least one of {}, none twice", list.join(", "))
}

/// Checks a list of names, given as indices into its choices.
pub(crate) fn check_names(choices: &[&str], names: &[usize]) -> Result<(), String> {
    let repeated = names
        .iter()
        .enumerate()
        .any(|(i, n)| names[..i].contains(n));
    if names.is_empty() || repeated {
        Err(names_text(choices))
    } else {
        Ok(())
    }
}

fn with_why(body: String, why: &str) -> String {
    if why.is_empty() {
        body
    } else {
        format!("{body} ({why})")
    }
}

// The rules the table uses more than once, and those whose reason needs saying. Limits are
// in the field's user unit.

/// Joint coordinates, mm.
pub(crate) const POINT: Real = Real::FINITE
    .at_least(-10_000.0)
    .at_most(10_000.0)
    .because("a joint 10 m from the wheel centre is not on a quarter car");
/// Coordinates of a road profile's vertices, mm.
pub(crate) const ROAD_POINT: Real = Real::FINITE
    .at_least(-10_000.0)
    .at_most(10_000.0)
    .because("a road profile reaches at most 10 m from its start, and its heights stay below the tire's radius");
/// The sprung mass, kg.
pub(crate) const BODY_MASS: Real = Real::FINITE
    .at_least(1.0)
    .at_most(10_000.0)
    .because("a quarter car of less than a kilogram or more than 10 t is no road vehicle");
/// Wheel and carrier masses, kg: a zero leaves the carrier's 6x6 system without its mass.
pub(crate) const PART_MASS: Real = Real::FINITE
    .at_least(1e-3)
    .at_most(1_000.0)
    .because("a wheel or carrier of less than a gram or more than a tonne is no road vehicle's");
/// Rod masses, kg (a massless rod is allowed).
pub(crate) const ROD_MASS: Real = Real::FINITE
    .at_least(1e-3)
    .at_most(1_000.0)
    .or_zero()
    .because(
        "0 is a massless rod; a rod of less than a gram or more than a tonne is no road vehicle's",
    );
/// Wheel inertias, kg m^2.
pub(crate) const WHEEL_INERTIA: Real = Real::FINITE
    .at_least(1e-6)
    .at_most(100.0)
    .or_zero()
    .because(
        "below a gram at a millimetre it is 0; a wheel of 100 kg m^2 is heavier than a truck's",
    );
/// Components of the carrier's inertia tensor, kg m^2 (positive definite: a relation).
pub(crate) const CARRIER_INERTIA: Real = Real::FINITE
    .at_least(-1_000.0)
    .at_most(1_000.0)
    .because("a carrier of 1000 kg m^2 is no road vehicle's");
/// The carrier's moments of inertia about its axes, kg m^2.
pub(crate) const CARRIER_INERTIA_AXIS: Real = Real::FINITE.at_least(1e-6).at_most(1_000.0).because(
    "a carrier of less than a gram at a millimetre or of 1000 kg m^2 is no road vehicle's",
);
/// Moment arm of the contact forces, mm (its limits are a relation to the tire radius).
pub(crate) const MOMENT_ARM: Real =
    Real::POSITIVE.because("the wheel spins at v / r_w, so 0 spins it infinitely fast");
/// Pneumatic trail, mm.
pub(crate) const TRAIL: Real = Real::FINITE
    .at_least(-500.0)
    .at_most(500.0)
    .because("a trail of half a metre is longer than any tire's contact patch");
/// Gravity, m/s^2.
pub(crate) const GRAVITY: Real = Real::FINITE.at_least(0.1).at_most(100.0).because(
    "the tire is calibrated under the static load, which a vanishing g removes; 10 g is beyond any road vehicle",
);
/// Spring and bushing rates, N/mm (also kN/mm for the design box: the limit is the same rate
/// written in kN/mm).
pub(crate) const RATE: Real = Real::FINITE
    .at_least(1e-3)
    .at_most(1e6)
    .or_zero()
    .because("0 removes the spring; below 1 N/m it is 0 in effect; 1000 kN/mm is stiffer than a solid steel rod of the suspension's size");
/// The tire's vertical rate, N/mm: > 0, the calibration's target.
pub(crate) const TIRE_RATE: Real = Real::FINITE
    .at_least(1.0)
    .at_most(1e6)
    .because("a tire softer than 1 N/mm sinks a metre under a tonne; 1000 kN/mm is stiffer than a solid steel rod of the suspension's size");
/// Rod stiffnesses of the design box, kN/mm: > 0 (the optimizers' variable is ln k).
pub(crate) const STIFFNESS: Real = Real::FINITE
    .at_least(1e-3)
    .at_most(1_000.0)
    .because("a bushing softer than 1 N/mm carries no rod load; 1000 kN/mm is stiffer than a solid steel rod of the suspension's size");
/// The jounce bumper's quadratic rate, N/mm^2.
pub(crate) const QUADRATIC_RATE: Real =
    Real::FINITE.at_least(1e-6).at_most(1e4).or_zero().because(
        "0 makes the bumper linear; 50 mm into the bumper 1e4 N/mm^2 is already 1000 kN/mm",
    );
/// Free travel before the bumper or rebound spring, mm.
pub(crate) const GAP: Real = Real::NON_NEGATIVE.at_most(1_000.0).because(
    "a metre of free travel is more than any suspension has; a rate of 0 removes the stop",
);
/// Damper knee speed, m/s.
pub(crate) const KNEE: Real = Real::FINITE
    .at_least(1e-3)
    .at_most(10.0)
    .because("a knee below 1 mm/s is no damper's; no bump drives a damper at 10 m/s");
/// Damper slopes, N s/m: the stroke rate is the force divided by them.
pub(crate) const DAMPING: Real = Real::FINITE
    .at_least(1.0)
    .at_most(1e6)
    .because("the stroke rate is force / slope, so a slope below 1 N s/m strokes without limit; 1000 N s/mm is a rigid strut");
/// Stiffness-proportional damping (loss factors), s: beta omega is the loss tangent.
pub(crate) const LOSS: Real = Real::NON_NEGATIVE
    .at_most(0.1)
    .because("0.1 s is a loss tangent of 0.6 already at 1 Hz, more than any elastomer's");
/// The tire's unloaded radius, mm.
pub(crate) const RADIUS: Real = Real::FINITE
    .at_least(10.0)
    .at_most(2_000.0)
    .because("a wheel 2 cm or 4 m across is no road tire");
/// Half the angle the tire's rays span, deg.
pub(crate) const HALF_ANGLE: Real = Real::FINITE
    .at_least(1.0)
    .at_most(80.0)
    .because("rays spanning less than a degree cannot hold a contact patch; a ray near 90 deg runs along the road and never meets it");
/// The tire's ray count.
pub(crate) const RAYS: Whole = Whole {
    min: 3,
    max: MAX_RAYS,
    odd: true,
    why: "odd, so that one ray points straight down; the upper limit is the GPU kernel's",
};
/// Interradial to radial stiffness ratio.
pub(crate) const INTERRADIAL: Real = Real::NON_NEGATIVE
    .at_most(100.0)
    .because("a hundred times the radial spring makes the tread a rigid ring");
/// Depth of the contact ramp of the ray damping, mm.
pub(crate) const CONTACT_RAMP: Real = Real::FINITE.at_least(1e-3).at_most(100.0).because(
    "the damping is c_j = min(1, delta_j / delta_s): below a micrometre it is a step; 100 mm is more than the tire deflects",
);
/// Progression of the rod bushings, mm: the deflection at which their tangent doubles, at
/// least MODEL.md 4.2's floor. No upper limit: a huge delta_p is the linear limit.
pub(crate) const PROGRESSION: Real = Real::FINITE.at_least(MIN_PROGRESSION / MM).because(
    "the tangent is k_i (1 + delta^2 / delta_p^2): one that doubles within half a millimetre is a hard stop, not a rubber bushing, and RK4 at the event's step no longer converges on it (MODEL.md 4.2); leave the field out for linear bushings",
);
/// An event's share in a mean over the events.
pub(crate) const SHARE: Real = Real::FINITE.at_least(1e-6).at_most(1e6).because(
    "its weight in the mean over the events: shares a million times apart leave one event alone",
);
/// Forward speed, km/h.
pub(crate) const SPEED: Real = Real::FINITE
    .at_least(0.1)
    .at_most(500.0)
    .because("the wheel must roll, at least at 0.1 km/h; 500 km/h is beyond any road test");
/// Length of the bump's base, mm.
pub(crate) const BUMP_BASE: Real = Real::FINITE
    .at_least(1.0)
    .at_most(100_000.0)
    .because("a bump shorter than a millimetre is the road's texture; a bump 100 m long is a hill");
/// The bump's height, mm (its upper limit is a relation to the tire radius).
pub(crate) const BUMP_HEIGHT: Real = Real::FINITE.at_least(0.01).because(
    "on a flat road r4 is 0, and the criteria are relative to the baseline's; below 10 um the bump is the road's texture",
);
/// Half-width of the tire calibration's central difference, mm.
pub(crate) const CALIBRATION_STEP: Real = Real::FINITE
    .at_least(1e-4)
    .because("below 0.1 um the difference is rounding noise");
/// Goals of goal attainment, relative to C0.
pub(crate) const GOAL: Real = Real::FINITE
    .at_least(-1e3)
    .at_most(1e3)
    .because("a goal is a change relative to C0: a thousand times C0 is beyond any design");
/// Weights of goal attainment.
pub(crate) const WEIGHT: Real = Real::FINITE
    .at_least(1e-6)
    .at_most(1e6)
    .because("gamma divides by the weight: weights a million apart leave one criterion alone");
/// The K&C load, kN.
pub(crate) const LOAD: Real = Real::FINITE
    .at_least(1e-3)
    .at_most(100.0)
    .because("a load below a newton is lost in rounding; the rig is linear, and 100 kN is twenty times the wheel load");
/// K&C angles (ranges and targets), deg.
pub(crate) const ANGLE: Real = Real::FINITE
    .at_least(-90.0)
    .at_most(90.0)
    .because("a compliance angle of the small-displacement rig is far below 90 deg");

/// Number of steps of an event of `duration` at `step` (both positive and finite), or what
/// the pair breaks.
pub(crate) fn steps_of(duration: f64, step: f64) -> Result<u32, String> {
    let ratio = duration / step;
    let n = ratio.round();
    if !ratio.is_finite() || (ratio - n).abs() > STEP_TOLERANCE * ratio {
        return Err(format!(
            "duration_s must be a whole number of step_s (duration_s / step_s = {}, to \
             {STEP_TOLERANCE:e} relative)",
            num(ratio)
        ));
    }
    if n < 1.0 {
        return Err("duration_s must be at least one step_s".into());
    }
    if n > f64::from(MAX_STEPS) {
        return Err(format!(
            "{} steps: at most {MAX_STEPS} steps per event (the statistics count samples \
             exactly in f32)",
            num(n)
        ));
    }
    Ok(n as u32)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rule_texts_say_what_must_hold() {
        assert_eq!(Real::POSITIVE.text(), "must be > 0");
        assert_eq!(Real::NON_NEGATIVE.text(), "must be >= 0");
        assert_eq!(Real::FINITE.text(), "must be a finite number");
        assert_eq!(Real::FINITE.at_most(2.5).text(), "must be <= 2.5");
        assert_eq!(
            RATE.at_most(5.0).because("").text(),
            "must be 0 or in [0.001, 5]"
        );
        assert!(RATE.check(Unit::NPerMm, 0.0).is_ok());
        assert!(RATE.check(Unit::NPerMm, 1e-320).is_err());
        assert_eq!(
            HALF_ANGLE.text(),
            "must be in [1, 80] (rays spanning less than a degree cannot hold a contact patch; a ray near 90 deg runs along the road and never meets it)"
        );
        assert!(RAYS.text().starts_with("must be odd and in 3..=255"));
        assert_eq!(
            MIN_PROGRESSION / MM,
            0.5,
            "the floor reads in mm as written"
        );
        assert!(PROGRESSION.check(Unit::Mm, 0.5 * MM).is_ok());
        assert!(PROGRESSION.check(Unit::Mm, 0.49 * MM).is_err());
        assert_eq!(MAX_RAYS, 255, "the ray rule's text above assumes this");
    }

    #[test]
    fn limits_hold_in_the_fields_unit() {
        // 80 deg converted as the file converts it is allowed, a hair more is not.
        assert!(HALF_ANGLE.check(Unit::Deg, 80f64.to_radians()).is_ok());
        assert!(
            HALF_ANGLE
                .check(Unit::Deg, 80f64.to_radians().next_up())
                .is_err()
        );
        assert!(Real::POSITIVE.check(Unit::Mm, -0.0).is_err());
        assert!(Real::NON_NEGATIVE.check(Unit::Mm, -0.0).is_ok());
        assert!(Real::FINITE.check(Unit::Mm, f64::NAN).is_err());
        assert!(SPEED.check(Unit::KmH, 500.0 / 3.6).is_ok());
        let e = Real::POSITIVE.check_all(Unit::Mm, &[1.0, 0.0]).unwrap_err();
        assert_eq!(e, "every component must be > 0");
    }

    #[test]
    fn whole_numbers_and_names() {
        assert!(RAYS.check(3).is_ok() && RAYS.check(MAX_RAYS).is_ok());
        for n in [0, 1, 4, MAX_RAYS + 2] {
            assert!(RAYS.check(n).is_err(), "{n}");
        }
        let choices = ["r1", "r2"];
        assert!(check_names(&choices, &[1, 0]).is_ok());
        assert!(check_names(&choices, &[]).is_err());
        assert!(check_names(&choices, &[0, 1, 0]).is_err());
    }

    #[test]
    fn steps_of_duration_and_step() {
        assert_eq!(steps_of(1.0, 1e-4), Ok(10_000));
        assert_eq!(steps_of(0.35, 5e-5), Ok(7_000));
        assert!(steps_of(1.0, 3e-4).unwrap_err().contains("whole number"));
        assert!(steps_of(1.0, 1e-9).unwrap_err().contains("at most"));
        let max = f64::from(MAX_STEPS);
        assert_eq!(steps_of(max * 1e-4, 1e-4), Ok(MAX_STEPS));
        assert!(steps_of((max + 1.0) * 1e-4, 1e-4).is_err());
    }
}
