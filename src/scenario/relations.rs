//! The relations between the scenario's fields (each names the keys it involves, so that an
//! error can point at the one the file sets), the defaults that follow another field, and the
//! check of a whole draft: every field's own rule ([`super::rules`]), then the relations.

use super::fields::{self, Draft, Key};
use super::road;
use super::rules::{MIN_ELEMENT_LENGTH, steps_of};
use super::units::{Unit, num, user, user_array};
use crate::model::params::{Criterion, MM};

// ------------------------------------------------------------------------------------------
// Relations

/// A rule that relates fields, or a default that follows another field.
pub(crate) enum Relation {
    /// `rule` must hold; it is checked once every field of `keys` keeps its own rule, and an
    /// error names `keys` (in this order: the location is that of the first the file sets).
    /// A key may name an inline table (`carrier_inertia_kg_m2`), meaning all its fields.
    Holds {
        keys: &'static [Key],
        rule: fn(&Draft) -> Result<(), String>,
    },
    /// `rule` must hold, over the keys that `keys` finds in the draft (the road's, which its
    /// kind chooses); checked as [`Relation::Holds`] is.
    Derived {
        keys: fn(&Draft) -> Vec<Key>,
        rule: fn(&Draft) -> Result<(), String>,
    },
    /// When the file sets `from` but not `key`, `apply` gives `key` its value from `from`.
    Follows {
        key: Key,
        from: Key,
        apply: fn(&mut Draft),
    },
}

use Relation::{Derived, Follows, Holds};

/// Every relation of the format.
#[rustfmt::skip]
pub(crate) static RELATIONS: &[Relation] = &[
    Holds { keys: &[("vehicle", "a1_mm"), ("vehicle", "b1_mm")], rule: |d| ends_apart(d, 0) },
    Holds { keys: &[("vehicle", "a2_mm"), ("vehicle", "b2_mm")], rule: |d| ends_apart(d, 1) },
    Holds { keys: &[("vehicle", "a3_mm"), ("vehicle", "b3_mm")], rule: |d| ends_apart(d, 2) },
    Holds { keys: &[("vehicle", "a4_mm"), ("vehicle", "b4_mm")], rule: |d| ends_apart(d, 3) },
    Holds { keys: &[("vehicle", "a5_mm"), ("vehicle", "b5_mm")], rule: |d| ends_apart(d, 4) },
    Holds { keys: &[("vehicle", "a6_mm"), ("vehicle", "c1_mm")], rule: |d| ends_apart(d, 5) },
    Holds { keys: &[("vehicle", "carrier_inertia_kg_m2")], rule: inertia_positive_definite },
    Holds {
        keys: &[("vehicle", "moment_arm_mm"), ("tire", "unloaded_radius_mm")],
        rule: moment_arm_within_tire,
    },
    Holds {
        keys: &[("tire", "calibration_step_mm"), ("tire", "unloaded_radius_mm")],
        rule: calibration_step_fits,
    },
    Holds {
        keys: &[("event", "bump_height_mm"), ("tire", "unloaded_radius_mm")],
        rule: bump_below_tire_radius,
    },
    Holds {
        keys: &[
            ("event", "fillet_radius_mm"),
            ("event", "bump_height_mm"),
            ("event", "bump_base_mm"),
        ],
        rule: fillets_fit_on_flanks,
    },
    Derived { keys: road::relation_keys, rule: road::profile_holds },
    Holds {
        keys: &[("event", "duration_s"), ("event", "step_s")],
        rule: |d| steps_of(d.duration, d.params.event.step).map(|_| ()),
    },
    Holds {
        keys: &[
            ("event", "lead_mm"),
            ("event", "speed_km_h"),
            ("event", "duration_s"),
        ],
        rule: bump_reached,
    },
    Holds { keys: &[("kc", "r1_range_deg")], rule: |d| ordered(&d.params.kc.r1.range, "lo < hi") },
    Holds { keys: &[("kc", "r2_range_deg")], rule: |d| ordered(&d.params.kc.r2.range, "lo < hi") },
    Holds { keys: &[("kc", "r3_range_deg")], rule: |d| ordered(&d.params.kc.r3.range, "lo < hi") },
    Holds { keys: &[("kc", "r5_range_deg")], rule: |d| ordered(&d.params.kc.r5.range, "lo < hi") },
    Follows { key: ("kc", "r1_target_deg"), from: ("kc", "r1_range_deg"), apply: |d| middle(&mut d.params.kc.r1) },
    Follows { key: ("kc", "r2_target_deg"), from: ("kc", "r2_range_deg"), apply: |d| middle(&mut d.params.kc.r2) },
    Follows { key: ("kc", "r3_target_deg"), from: ("kc", "r3_range_deg"), apply: |d| middle(&mut d.params.kc.r3) },
    Follows { key: ("kc", "r5_target_deg"), from: ("kc", "r5_range_deg"), apply: |d| middle(&mut d.params.kc.r5) },
    Holds {
        keys: &[("design", "bounds_kn_per_mm")],
        rule: |d| ordered(&d.params.design.bounds, "0 < lo < hi"),
    },
    Holds {
        keys: &[("design", "baseline_kn_per_mm"), ("design", "bounds_kn_per_mm")],
        rule: baseline_within_bounds,
    },
];

/// Ends A_j and P_j of line element `j` (0-based) apart.
fn ends_apart(d: &Draft, j: usize) -> Result<(), String> {
    let v = &d.params.vehicle;
    let (a, p) = (v.body_points[j], v.carrier_points[j]);
    let length = (0..3).map(|i| (a[i] - p[i]).powi(2)).sum::<f64>().sqrt();
    if length >= MIN_ELEMENT_LENGTH {
        return Ok(());
    }
    Err(format!(
        "the two ends of element {} must not coincide (at least {} mm apart)",
        j + 1,
        num(MIN_ELEMENT_LENGTH / MM)
    ))
}

/// Sylvester's criterion on the leading principal minors of the carrier's tensor about Bcg.
fn inertia_positive_definite(d: &Draft) -> Result<(), String> {
    let [xx, yy, zz, xy, xz, yz] = d.params.vehicle.carrier_inertia;
    // [[xx,-xy,-xz],[-xy,yy,-yz],[-xz,-yz,zz]]
    let m2 = xx * yy - xy * xy;
    let det = xx * (yy * zz - yz * yz) - xy * (xy * zz + yz * xz) - xz * (xy * yz + yy * xz);
    if xx > 0.0 && m2 > 0.0 && det > 0.0 {
        Ok(())
    } else {
        Err("the tensor [[xx,-xy,-xz],[-xy,yy,-yz],[-xz,-yz,zz]] must be positive definite".into())
    }
}

/// r_w is the loaded radius: between the deepest static deflection the tire calibration
/// allows (half the radius) and none. A tiny r_w (a denormal passes `> 0`) spins the wheel at
/// v / r_w = inf.
fn moment_arm_within_tire(d: &Draft) -> Result<(), String> {
    let (r_w, r0) = (d.params.vehicle.moment_arm, d.params.tire.unloaded_radius);
    if (0.5 * r0..=r0).contains(&r_w) {
        Ok(())
    } else {
        Err(
            "moment_arm_mm must lie between half of unloaded_radius_mm and all of it (the \
             contact forces act at the contact patch, whose depth below the hub is the loaded \
             radius)"
                .into(),
        )
    }
}

fn calibration_step_fits(d: &Draft) -> Result<(), String> {
    let t = &d.params.tire;
    if 3.0 * t.calibration_step < t.unloaded_radius {
        Ok(())
    } else {
        Err(
            "calibration_step_mm must be less than a third of unloaded_radius_mm (the static \
             deflection is searched from 1.5 steps up to half the radius)"
                .into(),
        )
    }
}

fn bump_below_tire_radius(d: &Draft) -> Result<(), String> {
    if d.params.event.bump_height < d.params.tire.unloaded_radius {
        Ok(())
    } else {
        Err(
            "bump_height_mm must be less than unloaded_radius_mm (a taller bump is a wall the \
             ray model cannot climb)"
                .into(),
        )
    }
}

/// The arcs of radius r_f that round the bump's feet and apex fit on its straight flanks: with
/// the slope angle a, the foot arc takes r tan(a/2) of a flank and the apex arc r tan(a).
fn fillets_fit_on_flanks(d: &Draft) -> Result<(), String> {
    let e = &d.params.event;
    let (h, half) = (e.bump_height, 0.5 * e.bump_base);
    let a = (h / half).atan();
    let taken = e.fillet_radius * ((0.5 * a).tan() + a.tan());
    let flank = h.hypot(half);
    if taken <= flank {
        return Ok(());
    }
    Err(format!(
        "the fillet arcs must fit on the bump's flanks: r (tan(a/2) + tan(a)) = {} mm must not \
         exceed the flank length sqrt(height^2 + (base/2)^2) = {} mm, a = atan(2 height / base)",
        user(Unit::Mm, taken),
        user(Unit::Mm, flank)
    ))
}

fn bump_reached(d: &Draft) -> Result<(), String> {
    let e = &d.params.event;
    let arrival = e.lead / e.speed;
    if arrival < d.duration {
        return Ok(());
    }
    Err(format!(
        "the bump must reach the wheel within the event: lead_mm / speed_km_h = {} s must be \
         less than duration_s (else the road is flat throughout and r4 measures nothing)",
        num(arrival)
    ))
}

fn ordered(range: &[f64; 2], what: &str) -> Result<(), String> {
    if range[0] < range[1] {
        Ok(())
    } else {
        Err(format!("must be [lo, hi] with {what}"))
    }
}

/// A criterion's target at the middle of its range (MODEL.md section 3).
fn middle(c: &mut Criterion) {
    c.target = 0.5 * (c.range[0] + c.range[1]);
}

fn baseline_within_bounds(d: &Draft) -> Result<(), String> {
    let design = &d.params.design;
    let outside: Vec<String> = design
        .baseline
        .iter()
        .enumerate()
        .filter(|&(_, &k)| !design.contains(k))
        .map(|(i, &k)| format!("k{} = {}", i + 1, user(Unit::KnPerMm, k)))
        .collect();
    if outside.is_empty() {
        return Ok(());
    }
    Err(format!(
        "{} must lie within bounds_kn_per_mm {}",
        outside.join(", "),
        user_array(Unit::KnPerMm, &design.bounds)
    ))
}

// ------------------------------------------------------------------------------------------
// Checking

/// A broken rule: the fields involved, their values as TOML writes them, and what must hold.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Finding {
    pub keys: Vec<Key>,
    pub values: Vec<String>,
    pub rule: String,
}

impl Finding {
    /// A finding of the current values of `keys` in `d`.
    pub(crate) fn of(d: &Draft, keys: &[Key], rule: String) -> Self {
        Self {
            keys: keys.to_vec(),
            values: keys.iter().map(|&k| fields::text_of(d, k)).collect(),
            rule,
        }
    }

    /// `[event] duration_s, step_s`, `[event] bump_height_mm, [tire] unloaded_radius_mm`.
    pub fn field(&self) -> String {
        let mut out = String::new();
        let mut section = "";
        for (i, &(s, key)) in self.keys.iter().enumerate() {
            if i > 0 {
                out.push_str(", ");
            }
            if s != section {
                out.push_str(&format!("[{s}] "));
                section = s;
            }
            out.push_str(key);
        }
        out
    }
}

/// Applies every default that follows another field: `in_file` says which keys the file sets.
pub(crate) fn follow(d: &mut Draft, in_file: impl Fn(Key) -> bool) {
    for r in RELATIONS {
        if let Follows { key, from, apply } = r
            && in_file(*from)
            && !in_file(*key)
        {
            apply(d);
        }
    }
}

/// Every rule that `d` breaks: the fields' own, then the relations whose fields keep theirs.
/// The fields of `skip` were already found bad (a value that could not be stored) and are not
/// checked again.
pub(crate) fn check(d: &Draft, skip: &[Key]) -> Vec<Finding> {
    let mut out = Vec::new();
    let mut bad: Vec<Key> = skip.to_vec();
    for (section, field) in fields::all() {
        let key = (section.name, field.key);
        if bad.contains(&key) {
            continue;
        }
        if let Err(rule) = field.check(d) {
            out.push(Finding::of(d, &[key], rule));
            bad.push(key);
        }
    }
    out.extend(
        road::shared_misplaced(d)
            .into_iter()
            .map(|(key, rule)| Finding::of(d, &[key], rule)),
    );
    for r in RELATIONS {
        let (keys, rule) = match r {
            Holds { keys, rule } => (keys.to_vec(), rule),
            Derived { keys, rule } => (keys(d), rule),
            Follows { .. } => continue,
        };
        let fields_ok = keys
            .iter()
            .all(|&k| fields::under(k).all(|(s, f)| !bad.contains(&(s.name, f.key))));
        if fields_ok && let Err(text) = rule(d) {
            out.push(Finding::of(d, &keys, text));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fillets_of_the_paper_fit_and_a_large_one_does_not() {
        let mut d = Draft::default();
        assert!(fillets_fit_on_flanks(&d).is_ok());
        // tan(a/2) + tan(a) = 0.7361 for the paper's 50 x 200 mm bump; its flank is 111.8 mm.
        d.params.event.fillet_radius = 0.150;
        assert!(fillets_fit_on_flanks(&d).is_ok());
        d.params.event.fillet_radius = 0.152;
        assert!(fillets_fit_on_flanks(&d).is_err());
        // A low bump has short flanks.
        d.params.event.bump_height = 0.001;
        d.params.event.fillet_radius = 0.010;
        assert!(fillets_fit_on_flanks(&d).is_ok());
    }
}
