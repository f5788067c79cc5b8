//! The scenario format as one table: every field once, with its key, unit, rule, doc and the
//! place it fills. Parsing, checking, error locations and writing are all derived from it.
//!
//! A new field is one line in its section's list, e.g.
//!
//! ```text
//! num("contact_ramp_mm", Mm, CONTACT_RAMP, "delta_s, ...", at!(params.tire.contact_ramp)),
//! ```
//!
//! and a new section one line in [`sections`] plus its list. The road's fields of `[event]`
//! are derived from the model's table of road kinds (`road::fields`). A dotted key
//! (`damper_extension.knee_m_s`) is a field of an inline table, written back as one.

use std::sync::LazyLock;

pub(crate) use super::draft::{Draft, Field, Key, Kind, Part, Section};
use super::draft::{Get, Set};
use super::road;
use super::rules::{self, Real, Whole};
use super::units::{Unit, user, user_array};
use crate::model::criteria::{COUNT, REGISTRY};
use crate::model::objectives::{Aggregate, CriterionId};
use crate::model::params::{Params, RODS};

impl Field {
    /// One line: what the value is. A criterion's goal and weight say it from the registry.
    pub fn doc(&self) -> std::borrow::Cow<'static, str> {
        match &self.kind {
            Kind::PerCriterion {
                part, criterion, ..
            } => {
                let (i, c) = (criterion.index() + 1, criterion.name());
                match (part, i) {
                    (Part::Goal, 1) => {
                        format!("goal g_1, relative to C0 (0: reach C0's {c}, -0.5: halve it)")
                    }
                    (Part::Goal, _) => format!("goal g_{i}"),
                    (Part::Weight, 1) => "weight w_1 of goal attainment".to_string(),
                    (Part::Weight, _) => format!("weight w_{i}"),
                }
                .into()
            }
            _ => self.doc.into(),
        }
    }

    /// Whether the file leaves the field out: the goal or weight of a criterion outside
    /// MODEL.md 5's defaults, at its default, so that files and fingerprints of studies
    /// that use none of the added criteria stay as they were; a road's parameter that it
    /// does not take.
    pub fn omitted(&self, d: &Draft) -> bool {
        match &self.kind {
            Kind::Choice { get, .. } => get(d) == get(&Draft::default()),
            // The bump's height or base on a road that does not take it.
            Kind::Num { .. } => road::unshared(d, self.key),
            Kind::RoadParam { slot } => d.road.values[*slot].is_none(),
            Kind::PerRod { get, .. } => get(d).is_none(),
            Kind::Points { get, .. } => get(d).is_empty(),
            Kind::Alias { .. } => true,
            Kind::PerCriterion {
                part, criterion, ..
            } => {
                !criterion.entry().default
                    && part.get(d, *criterion) == part.get(&Draft::default(), *criterion)
            }
            _ => false,
        }
    }

    /// The key's first part: the inline table of a dotted key, else the key.
    pub fn head(&self) -> &'static str {
        self.key.split('.').next().unwrap_or(self.key)
    }

    /// The value as the file writes it, in user units.
    pub fn text(&self, d: &Draft) -> String {
        match &self.kind {
            Kind::Num { get, .. } => user(self.unit, *get(d)),
            Kind::PerCriterion {
                part, criterion, ..
            } => user(self.unit, *part.get(d, *criterion)),
            Kind::Nums { get, .. } => user_array(self.unit, get(d)),
            Kind::Whole { get, .. } => get(d).to_string(),
            Kind::Choice { choices, get, .. } => format!("{:?}", choices()[*get(d)]),
            Kind::RoadParam { slot } => match d.road.values[*slot] {
                Some(x) => user(self.unit, x),
                None => "none".into(),
            },
            Kind::PerRod { get, .. } => match get(d) {
                Some(xs) if same(&xs) => user(self.unit, xs[0]),
                Some(xs) => user_array(self.unit, &xs),
                None => "none".into(),
            },
            Kind::Points { get, .. } => road::points_text(get(d)),
            Kind::Alias { of } => text_of(d, (section_of(self), of)),
            Kind::Names { choices, get, .. } => {
                let choices = choices();
                let items: Vec<String> = get(d)
                    .iter()
                    .map(|&i| format!("{:?}", choices[i]))
                    .collect();
                format!("[{}]", items.join(", "))
            }
        }
    }

    /// Whether [`Field::text`] reads back to exactly the value held.
    pub fn is_exact(&self, d: &Draft) -> bool {
        match &self.kind {
            Kind::Num { get, .. } => self.unit.exact_user_value(*get(d)).is_some(),
            Kind::PerCriterion {
                part, criterion, ..
            } => self
                .unit
                .exact_user_value(*part.get(d, *criterion))
                .is_some(),
            Kind::Nums { get, .. } => get(d)
                .iter()
                .all(|&x| self.unit.exact_user_value(x).is_some()),
            Kind::RoadParam { slot } => {
                d.road.values[*slot].is_none_or(|x| self.unit.exact_user_value(x).is_some())
            }
            Kind::Points { get, .. } => get(d)
                .iter()
                .flatten()
                .all(|&x| self.unit.exact_user_value(x).is_some()),
            Kind::PerRod { get, .. } => get(d)
                .iter()
                .flatten()
                .all(|&x| self.unit.exact_user_value(x).is_some()),
            Kind::Whole { .. } | Kind::Names { .. } | Kind::Choice { .. } | Kind::Alias { .. } => {
                true
            }
        }
    }

    /// The field's own rule.
    pub fn check(&self, d: &Draft) -> Result<(), String> {
        match &self.kind {
            Kind::Num { rule, get, .. } => rule.check(self.unit, *get(d)),
            Kind::PerCriterion {
                rule,
                part,
                criterion,
            } => rule.check(self.unit, *part.get(d, *criterion)),
            Kind::Nums { rule, get, .. } => rule.check_all(self.unit, get(d)),
            Kind::Whole { rule, get, .. } => rule.check(*get(d)),
            Kind::Names { choices, get, .. } => rules::check_names(&choices(), &get(d)),
            Kind::Choice { .. } | Kind::Alias { .. } => Ok(()),
            Kind::RoadParam { slot } => road::check_param(d, *slot, self.unit),
            Kind::Points { rule, .. } => road::check_points(d, *rule, self.unit),
            // As written: one number, or every component of the array.
            Kind::PerRod { rule, get, .. } => match get(d) {
                Some(xs) if same(&xs) => rule.check(self.unit, xs[0]),
                Some(xs) => rule.check_all(self.unit, &xs),
                None => Ok(()),
            },
        }
    }
}

/// Whether every rod's value is the same (bit for bit: the one number written reads back to
/// all of them).
fn same(xs: &[f64; RODS]) -> bool {
    xs.iter().all(|x| x.to_bits() == xs[0].to_bits())
}

/// The name of the section that holds `field`.
fn section_of(field: &Field) -> &'static str {
    all()
        .find(|(_, f)| std::ptr::eq(*f, field))
        .map_or("", |(s, _)| s.name)
}

/// Every field with its section, in file order.
pub(crate) fn all() -> impl Iterator<Item = (&'static Section, &'static Field)> {
    sections()
        .iter()
        .flat_map(|s| s.fields.iter().map(move |f| (s, f)))
}

/// The section called `name`.
pub(crate) fn section(name: &str) -> Option<&'static Section> {
    sections().iter().find(|s| s.name == name)
}

/// The fields that `key` names: the field itself, or every field of the inline table it
/// heads.
pub(crate) fn under(key: Key) -> impl Iterator<Item = (&'static Section, &'static Field)> {
    let (section, name) = key;
    all().filter(move |(s, f)| {
        s.name == section
            && (f.key == name || f.key.strip_prefix(name).is_some_and(|r| r.starts_with('.')))
    })
}

/// The value that `key` names as the file writes it: a field's value, or an inline table.
pub(crate) fn text_of(d: &Draft, key: Key) -> String {
    let members: Vec<_> = under(key).map(|(_, f)| f).collect();
    match members.as_slice() {
        [f] if f.key == key.1 => f.text(d),
        _ => inline_table(d, key.1, &members),
    }
}

/// `{ knee_m_s = 0.13, low_n_s_per_m = 3500.0 }`: the fields of the inline table `head`.
pub(crate) fn inline_table(d: &Draft, head: &str, members: &[&Field]) -> String {
    let items: Vec<String> = members
        .iter()
        .map(|f| {
            let leaf = f
                .key
                .strip_prefix(head)
                .unwrap_or(f.key)
                .trim_start_matches('.');
            format!("{leaf} = {}", f.text(d))
        })
        .collect();
    format!("{{ {} }}", items.join(", "))
}

// ------------------------------------------------------------------------------------------
// The table

use Unit::{Deg, Kg, KgM2, KmH, Kn, KnPerMm, MPerS, MPerS2, Mm, NPerMm, NPerMm2, NSPerM, One, S};
use rules::{
    ANGLE, BODY_MASS, BUMP_BASE, BUMP_HEIGHT, CALIBRATION_STEP, CARRIER_INERTIA,
    CARRIER_INERTIA_AXIS, CONTACT_RAMP, DAMPING, GAP, GOAL, GRAVITY, HALF_ANGLE, INTERRADIAL, KNEE,
    LOAD, LOSS, MOMENT_ARM, PART_MASS, POINT, PROGRESSION, QUADRATIC_RATE, RADIUS, RATE, RAYS,
    ROD_MASS, SPEED, STIFFNESS, TIRE_RATE, TRAIL, WEIGHT, WHEEL_INERTIA,
};

const POSITIVE: Real = Real::POSITIVE;
const NON_NEGATIVE: Real = Real::NON_NEGATIVE;

/// The place of a field in [`Draft`]: `at!(params.tire.ray_count)`.
macro_rules! at {
    ($($path:tt)+) => {
        (|d: &Draft| &d.$($path)+, |d: &mut Draft| &mut d.$($path)+)
    };
}

/// Where a design factor of a field goes in the car: `to!(vehicle.sprung_mass)`.
macro_rules! to {
    ($($path:tt)+) => {
        |p: &mut Params| Some(Slots::slots(&mut p.$($path)+))
    };
}

/// A field's numbers as a slice: one, or the array's.
trait Slots {
    fn slots(&mut self) -> &mut [f64];
}

impl Slots for f64 {
    fn slots(&mut self) -> &mut [f64] {
        std::slice::from_mut(self)
    }
}

impl<const N: usize> Slots for [f64; N] {
    fn slots(&mut self) -> &mut [f64] {
        self
    }
}

const fn num(
    key: &'static str,
    unit: Unit,
    rule: Real,
    doc: &'static str,
    at: (Get<f64>, Set<f64>),
) -> Field {
    Field {
        factor: None,
        key,
        unit,
        doc,
        kind: Kind::Num {
            rule,
            get: at.0,
            set: at.1,
        },
    }
}

const fn nums(
    key: &'static str,
    unit: Unit,
    rule: Real,
    doc: &'static str,
    at: (Get<[f64]>, Set<[f64]>),
) -> Field {
    Field {
        factor: None,
        key,
        unit,
        doc,
        kind: Kind::Nums {
            rule,
            get: at.0,
            set: at.1,
        },
    }
}

const fn whole(
    key: &'static str,
    rule: Whole,
    doc: &'static str,
    at: (Get<usize>, Set<usize>),
) -> Field {
    Field {
        factor: None,
        key,
        unit: One,
        doc,
        kind: Kind::Whole {
            rule,
            get: at.0,
            set: at.1,
        },
    }
}

/// The names of the criteria of the registry, `r1` .. `r5`, `comfort`, ..
fn criterion_names() -> Vec<&'static str> {
    CriterionId::ALL.map(CriterionId::name).to_vec()
}

/// The sections, in file order. `Params::limits` (the divergence guards) is not part of the
/// format and keeps its default.
pub(crate) fn sections() -> &'static [Section] {
    static SECTIONS: LazyLock<Vec<Section>> = LazyLock::new(|| {
        let head = EVENT_HEAD.iter().cloned().map(|mut f| {
            if f.key == "road" {
                f.doc = road::choice_doc();
            }
            f
        });
        let event: Vec<Field> = head
            .chain(road::fields())
            .chain(EVENT_TAIL.iter().cloned())
            .collect();
        section_list(Box::leak(event.into_boxed_slice()))
    });
    &SECTIONS
}

#[rustfmt::skip]
fn section_list(event: &'static [Field]) -> Vec<Section> { vec![
    Section { name: "vehicle", doc: "Joint centres (mm, ISO 8855 axes, origin at the wheel centre B0), masses and inertias (MODEL.md 1)", fields: VEHICLE },
    Section { name: "module", doc: "Spring-damper module C1-A6 (MODEL.md 4.3)", fields: MODULE },
    Section { name: "tire", doc: "Radial-interradial spring tire (MODEL.md 4.4)", fields: TIRE },
    Section { name: "bushings", doc: "Rod bushing damping c_i = beta_b k_i (MODEL.md 2)", fields: BUSHINGS },
    Section { name: "event", doc: "The road test: a triangular bump crossed at constant speed (MODEL.md 4.7)", fields: event },
    Section { name: "kc", doc: "Elastokinematic criteria (MODEL.md 3); a target left out is the middle of its range", fields: KC },
    Section { name: "design", doc: "Rod stiffnesses k_1 .. k_5 (MODEL.md 2)", fields: DESIGN },
    Section { name: "objectives", doc: "The criteria minimized, and the goals and weights of goal attainment (MODEL.md 5)", fields: OBJECTIVES },
] }

#[rustfmt::skip]
const VEHICLE: &[Field] = &[
    nums("a1_mm", Mm, POINT, "A1, rod 1, body side", at!(params.vehicle.body_points[0])).factor(to!(vehicle.body_points[0])),
    nums("a2_mm", Mm, POINT, "A2, rod 2, body side", at!(params.vehicle.body_points[1])).factor(to!(vehicle.body_points[1])),
    nums("a3_mm", Mm, POINT, "A3, rod 3, body side", at!(params.vehicle.body_points[2])).factor(to!(vehicle.body_points[2])),
    nums("a4_mm", Mm, POINT, "A4, rod 4, body side", at!(params.vehicle.body_points[3])).factor(to!(vehicle.body_points[3])),
    nums("a5_mm", Mm, POINT, "A5, rod 5, body side", at!(params.vehicle.body_points[4])).factor(to!(vehicle.body_points[4])),
    nums("a6_mm", Mm, POINT, "A6, spring-damper module, body side (top mount)", at!(params.vehicle.body_points[5])).factor(to!(vehicle.body_points[5])),
    nums("b1_mm", Mm, POINT, "B1, rod 1, carrier side", at!(params.vehicle.carrier_points[0])).factor(to!(vehicle.carrier_points[0])),
    nums("b2_mm", Mm, POINT, "B2, rod 2, carrier side", at!(params.vehicle.carrier_points[1])).factor(to!(vehicle.carrier_points[1])),
    nums("b3_mm", Mm, POINT, "B3, rod 3, carrier side", at!(params.vehicle.carrier_points[2])).factor(to!(vehicle.carrier_points[2])),
    nums("b4_mm", Mm, POINT, "B4, rod 4, carrier side", at!(params.vehicle.carrier_points[3])).factor(to!(vehicle.carrier_points[3])),
    nums("b5_mm", Mm, POINT, "B5, rod 5, carrier side", at!(params.vehicle.carrier_points[4])).factor(to!(vehicle.carrier_points[4])),
    nums("c1_mm", Mm, POINT, "C1, spring-damper module, carrier side", at!(params.vehicle.carrier_points[5])).factor(to!(vehicle.carrier_points[5])),
    nums("bcg_mm", Mm, POINT, "Bcg, wheel-carrier centre of gravity", at!(params.vehicle.carrier_cg)).factor(to!(vehicle.carrier_cg)),
    num("sprung_mass_kg", Kg, BODY_MASS, "m_a, quarter body", at!(params.vehicle.sprung_mass)).factor(to!(vehicle.sprung_mass)),
    num("wheel_mass_kg", Kg, PART_MASS, "m_w, tire and rim, at B0", at!(params.vehicle.wheel_mass)).factor(to!(vehicle.wheel_mass)),
    num("carrier_mass_kg", Kg, PART_MASS, "m_b, wheel carrier, at Bcg", at!(params.vehicle.carrier_mass)).factor(to!(vehicle.carrier_mass)),
    nums("rod_masses_kg", Kg, ROD_MASS, "m_1 .. m_5, each split half to each end", at!(params.vehicle.rod_masses)).factor(to!(vehicle.rod_masses)),
    num("wheel_inertia_xx_zz_kg_m2", KgM2, WHEEL_INERTIA, "wheel I_xx = I_zz", at!(params.vehicle.wheel_inertia_xx_zz)).factor(to!(vehicle.wheel_inertia_xx_zz)),
    num("wheel_inertia_yy_kg_m2", KgM2, WHEEL_INERTIA, "wheel spin inertia (gyroscopic moment only, MODEL.md 4.6)", at!(params.vehicle.wheel_inertia_yy)).factor(to!(vehicle.wheel_inertia_yy)),
    num("carrier_inertia_kg_m2.xx", KgM2, CARRIER_INERTIA_AXIS, "carrier I_xx about Bcg", at!(params.vehicle.carrier_inertia[0])).factor(to!(vehicle.carrier_inertia[0])),
    num("carrier_inertia_kg_m2.yy", KgM2, CARRIER_INERTIA_AXIS, "I_yy", at!(params.vehicle.carrier_inertia[1])).factor(to!(vehicle.carrier_inertia[1])),
    num("carrier_inertia_kg_m2.zz", KgM2, CARRIER_INERTIA_AXIS, "I_zz", at!(params.vehicle.carrier_inertia[2])).factor(to!(vehicle.carrier_inertia[2])),
    num("carrier_inertia_kg_m2.xy", KgM2, CARRIER_INERTIA, "I_xy", at!(params.vehicle.carrier_inertia[3])).factor(to!(vehicle.carrier_inertia[3])),
    num("carrier_inertia_kg_m2.xz", KgM2, CARRIER_INERTIA, "I_xz", at!(params.vehicle.carrier_inertia[4])).factor(to!(vehicle.carrier_inertia[4])),
    num("carrier_inertia_kg_m2.yz", KgM2, CARRIER_INERTIA, "I_yz; the tensor is [[xx,-xy,-xz],[-xy,yy,-yz],[-xz,-yz,zz]]", at!(params.vehicle.carrier_inertia[5])).factor(to!(vehicle.carrier_inertia[5])),
    num("moment_arm_mm", Mm, MOMENT_ARM, "r_w, moment arm of the contact forces", at!(params.vehicle.moment_arm)).factor(to!(vehicle.moment_arm)),
    num("pneumatic_trail_mm", Mm, TRAIL, "t, pneumatic trail", at!(params.vehicle.pneumatic_trail)).factor(to!(vehicle.pneumatic_trail)),
    num("gravity_m_s2", MPerS2, GRAVITY, "g", at!(params.vehicle.gravity)).factor(to!(vehicle.gravity)),
];

#[rustfmt::skip]
const MODULE: &[Field] = &[
    num("coil_rate_n_per_mm", NPerMm, RATE, "k_c, coil spring (1.3 Hz ride with the tire below)", at!(params.module.coil_rate)).factor(to!(module.coil_rate)),
    num("bumper_gap_mm", Mm, GAP, "g_b, jounce bumper gap in compression", at!(params.module.bumper_gap)).factor(to!(module.bumper_gap)),
    num("bumper_k1_n_per_mm", NPerMm, RATE, "k_b1, jounce bumper linear rate", at!(params.module.bumper_k1)).factor(to!(module.bumper_k1)),
    num("bumper_k2_n_per_mm2", NPerMm2, QUADRATIC_RATE, "k_b2, jounce bumper quadratic rate", at!(params.module.bumper_k2)).factor(to!(module.bumper_k2)),
    num("rebound_gap_mm", Mm, GAP, "g_r, rebound spring gap in extension", at!(params.module.rebound_gap)).factor(to!(module.rebound_gap)),
    num("rebound_rate_n_per_mm", NPerMm, RATE, "k_rb, rebound spring rate", at!(params.module.rebound_rate)).factor(to!(module.rebound_rate)),
    num("top_mount_rate_n_per_mm", NPerMm, RATE, "k_tm, top-mount bushing in series with the damper", at!(params.module.top_mount_rate)).factor(to!(module.top_mount_rate)),
    num("damper_extension.knee_m_s", MPerS, KNEE, "knee speed of the damper in extension", at!(params.module.damper_extension.knee)).factor(to!(module.damper_extension.knee)),
    num("damper_extension.low_n_s_per_m", NSPerM, DAMPING, "slope below the knee", at!(params.module.damper_extension.low)).factor(to!(module.damper_extension.low)),
    num("damper_extension.high_n_s_per_m", NSPerM, DAMPING, "slope beyond the knee", at!(params.module.damper_extension.high)).factor(to!(module.damper_extension.high)),
    num("damper_compression.knee_m_s", MPerS, KNEE, "knee speed of the damper in compression", at!(params.module.damper_compression.knee)).factor(to!(module.damper_compression.knee)),
    num("damper_compression.low_n_s_per_m", NSPerM, DAMPING, "slope below the knee", at!(params.module.damper_compression.low)).factor(to!(module.damper_compression.low)),
    num("damper_compression.high_n_s_per_m", NSPerM, DAMPING, "slope beyond the knee", at!(params.module.damper_compression.high)).factor(to!(module.damper_compression.high)),
];

#[rustfmt::skip]
const TIRE: &[Field] = &[
    num("unloaded_radius_mm", Mm, RADIUS, "R0 (205/55 R16)", at!(params.tire.unloaded_radius)).factor(to!(tire.unloaded_radius)),
    num("ray_half_angle_deg", Deg, HALF_ANGLE, "rays span -half .. +half about straight down", at!(params.tire.ray_half_angle)).factor(to!(tire.ray_half_angle)),
    whole("ray_count", RAYS, "number of rays (121: 1 deg spacing)", at!(params.tire.ray_count)),
    num("interradial_ratio", One, INTERRADIAL, "k_ir / k_r", at!(params.tire.interradial_ratio)).factor(to!(tire.interradial_ratio)),
    num("damping_s", S, LOSS, "beta_t, stiffness-proportional ray damping", at!(params.tire.damping)).factor(to!(tire.damping)),
    num("vertical_rate_n_per_mm", NPerMm, TIRE_RATE, "k_tz, flat-road tangent vertical stiffness at the static load", at!(params.tire.vertical_rate)).factor(to!(tire.vertical_rate)),
    num("calibration_step_mm", Mm, CALIBRATION_STEP, "half-width of the central difference that defines k_tz", at!(params.tire.calibration_step)),
    num("contact_ramp_mm", Mm, CONTACT_RAMP, "delta_s, damping ramp over the first deflection of a ray (MODEL.md 4.4, 1.1)", at!(params.tire.contact_ramp)),
];

#[rustfmt::skip]
const BUSHINGS: &[Field] = &[
    Field { factor: None, key: "loss_factor_s", unit: S, doc: "beta_b, rod damping c_i = beta_b k_i", kind: Kind::PerRod { rule: LOSS, get: |d| Some(d.params.bushings.loss_factor), set: |d, xs| d.params.bushings.loss_factor = xs } }.factor(to!(bushings.loss_factor)),
    Field { factor: None, key: "progression_mm", unit: Mm, doc: "delta_p, progression of the bushings: the tangent k_i (1 + delta^2/delta_p^2) doubles at delta_p (MODEL.md 4.2, 1.3); one value for every rod or one per rod; absent: linear", kind: Kind::PerRod { rule: PROGRESSION, get: |d| d.params.bushings.progression, set: |d, xs| d.params.bushings.progression = Some(xs) } }.factor(|p| p.bushings.progression.as_mut().map(|a| &mut a[..])),
];

/// `[event]`'s fields before the road's (which `road::fields` derives from the kinds' table).
#[rustfmt::skip]
const EVENT_HEAD: &[Field] = &[
    num("speed_km_h", KmH, SPEED, "v, forward speed", at!(params.event.speed)),
    Field { factor: None, key: "road", unit: One, doc: "", kind: Kind::Choice { choices: road::names, get: |d| &d.road.kind, set: |d| &mut d.road.kind } },
    num("bump_height_mm", Mm, BUMP_HEIGHT, "height of the isosceles triangular bump", at!(params.event.bump_height)),
    num("bump_base_mm", Mm, BUMP_BASE, "length of the bump's base", at!(params.event.bump_base)),
];

/// `[event]`'s fields after the road's.
#[rustfmt::skip]
const EVENT_TAIL: &[Field] = &[
    num("fillet_radius_mm", Mm, NON_NEGATIVE, "r_f, arcs rounding the bump's feet and apex; 0: sharp corners (MODEL.md 4.7, 1.1)", at!(params.event.fillet_radius)),
    num("lead_mm", Mm, NON_NEGATIVE, "distance of the bump's start ahead of the hub at t = 0", at!(params.event.lead)),
    num("step_s", S, POSITIVE, "dt, fixed RK4 step", at!(params.event.step)),
    num("duration_s", S, POSITIVE, "T, a whole number of steps", at!(duration)),
];

#[rustfmt::skip]
const KC: &[Field] = &[
    num("load_kn", Kn, LOAD, "magnitude of the load increment of each case", at!(params.kc.load)),
    nums("r1_range_deg", Deg, ANGLE, "braking compliance steer, eps_z in M1: recommended [lo, hi]", at!(params.kc.r1.range)),
    num("r1_target_deg", Deg, ANGLE, "its target", at!(params.kc.r1.target)),
    nums("r2_range_deg", Deg, ANGLE, "driving compliance steer, eps_z in M2", at!(params.kc.r2.range)),
    num("r2_target_deg", Deg, ANGLE, "its target", at!(params.kc.r2.target)),
    nums("r3_range_deg", Deg, ANGLE, "lateral compliance steer, eps_z in M3", at!(params.kc.r3.range)),
    num("r3_target_deg", Deg, ANGLE, "its target", at!(params.kc.r3.target)),
    nums("r5_range_deg", Deg, ANGLE, "lateral compliance camber, eps_x in M3", at!(params.kc.r5.range)),
    num("r5_target_deg", Deg, ANGLE, "its target", at!(params.kc.r5.target)),
];

#[rustfmt::skip]
const DESIGN: &[Field] = &[
    nums("baseline_kn_per_mm", KnPerMm, STIFFNESS, "C0, the design evaluated when none is given", at!(params.design.baseline)),
    nums("bounds_kn_per_mm", KnPerMm, STIFFNESS, "[lo, hi] of every k_i", at!(params.design.bounds)),
];

/// `[objectives]`: the criteria, then every criterion's goal, then every criterion's weight,
/// in registry order; the keys (`r1_goal`, `comfort_weight`, ..) are the registry's.
const OBJECTIVES: &[Field] = &objective_fields();

const fn objective_fields() -> [Field; 2 + 2 * COUNT] {
    let mut out = [CRITERIA; 2 + 2 * COUNT];
    let mut i = 0;
    while i < COUNT {
        let criterion = CriterionId::ALL[i];
        let entry = &REGISTRY[i];
        out[1 + i] = per_criterion(entry.goal_key, GOAL, Part::Goal, criterion);
        out[1 + COUNT + i] = per_criterion(entry.weight_key, WEIGHT, Part::Weight, criterion);
        i += 1;
    }
    out[1 + 2 * COUNT] = AGGREGATE;
    out
}

#[rustfmt::skip]
const AGGREGATE: Field =
    Field { factor: None, key: "aggregate", unit: One, doc: "an event criterion over the [[events]]: \"mean\" (by share) or \"worst\" of its ratios to C0 (MODEL.md 5.2)", kind: Kind::Choice {
        choices: || Aggregate::NAMES.to_vec(),
        get: |d| &d.aggregate,
        set: |d| &mut d.aggregate,
    } };

const fn per_criterion(key: &'static str, rule: Real, part: Part, criterion: CriterionId) -> Field {
    Field {
        factor: None,
        key,
        unit: One,
        doc: "",
        kind: Kind::PerCriterion {
            rule,
            part,
            criterion,
        },
    }
}

#[rustfmt::skip]
const CRITERIA: Field =
    Field { factor: None, key: "criteria", unit: One, doc: "the criteria minimized, each once", kind: Kind::Names {
        choices: criterion_names,
        get: |d| d.objectives.criteria.iter().map(|c| c.index()).collect(),
        set: |d, names| d.objectives.criteria = names.into_iter().map(|i| CriterionId::ALL[i]).collect(),
    } };

#[cfg(test)]
mod tests;
