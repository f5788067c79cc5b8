//! The criteria registry (MODEL.md 5 and 5.1; STYLE.md rule 13): every criterion a study may
//! minimize, written once with its id, name, unit, the result column it reads, where it is
//! computed and how its value follows from an [`Evaluation`]. Everything else (the scenario's
//! `[objectives]` keys, the optimize spec's objectives, the reports) iterates over
//! [`REGISTRY`].
//!
//! A new criterion is one entry in the `registry!` call below.

use std::fmt;

use crate::model::{Evaluation, Model};

/// Where a criterion is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Source {
    /// The static K&C rig (MODEL.md 3): independent of the event.
    Kc,
    /// The bump event (MODEL.md 4.7).
    Event,
    /// The event's outputs combined with the model (e.g. a ratio to a static load): the only
    /// criteria whose value cannot be read from their column without the model.
    Derived,
}

/// One criterion of the registry.
pub struct Entry {
    /// The name in files and output, e.g. `r1`, `comfort`.
    pub id: &'static str,
    /// What it measures, in words.
    pub what: &'static str,
    /// Unit of its value.
    pub unit: &'static str,
    /// The result row's column it reads.
    pub column: &'static str,
    /// Where it is computed.
    pub source: Source,
    /// Its definition, one line.
    pub doc: &'static str,
    /// Among MODEL.md 5's default criteria (r1..r5).
    pub default: bool,
    /// The paper's optimum relative to C0 (its Fig. 8), where it gives one.
    pub paper: Option<f64>,
    /// Its goal's key in `[objectives]`: `<id>_goal`.
    pub goal_key: &'static str,
    /// Its weight's key in `[objectives]`: `<id>_weight`.
    pub weight_key: &'static str,
    /// Its value of an evaluation of `model`; NaN where the evaluation has none.
    value: fn(&Evaluation, &Model) -> f64,
    /// Its value from the number in its column (in the column's unit) for the model; None
    /// only where it needs the model (a [`Source::Derived`] criterion) and none is given.
    from_column: fn(f64, Option<&Model>) -> Option<f64>,
    /// Whether `model`'s evaluations compute it: always, but for a criterion computed only
    /// where a study asks for it (brake_band, MODEL.md 5.1).
    computed: fn(&Model) -> bool,
}

/// One criterion: an index into [`REGISTRY`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct CriterionId(u8);

/// A value per criterion of the registry, indexed by [`CriterionId::index`].
pub type Criteria = [f64; COUNT];

/// The event's output, NaN for a diverged event.
fn event(e: &Evaluation, f: fn(&crate::model::EventOutputs) -> f64) -> f64 {
    e.dynamic.outputs().map_or(f64::NAN, f)
}

fn same(x: f64, _: Option<&Model>) -> Option<f64> {
    Some(x)
}

fn always(_: &Model) -> bool {
    true
}

/// A number of the evaluation's brake_band, NaN where it was not computed.
fn brake(e: &Evaluation, f: fn(&crate::model::brake::BrakeBand) -> f64) -> f64 {
    e.kc.brake.as_ref().map_or(f64::NAN, f)
}

macro_rules! registry {
    ($($konst:ident = { id: $id:literal, $($field:ident: $value:expr),* $(,)? }),* $(,)?) => {
        #[allow(non_camel_case_types, clippy::upper_case_acronyms)]
        enum Slot { $($konst),* }

        impl CriterionId {
            $(
                #[doc = concat!("`", $id, "`.")]
                pub const $konst: CriterionId = CriterionId(Slot::$konst as u8);
            )*
        }

        /// How many criteria the registry holds.
        pub const COUNT: usize = [$($id),*].len();

        /// Every criterion, in the order of the criteria vector.
        pub static REGISTRY: [Entry; COUNT] = [$(
            Entry {
                id: $id,
                goal_key: concat!($id, "_goal"),
                weight_key: concat!($id, "_weight"),
                $($field: $value),*
            }
        ),*];
    };
}

registry! {
    R1 = {
        id: "r1", paper: Some(0.2), what: "braking compliance steer (eps_z, M1)", unit: "deg^2",
        column: "criteria_r1_residual", source: Source::Kc, default: true,
        doc: "residual of eps_z in M1 against its K&C range",
        value: |e, _| e.kc.r1.residual, from_column: same, computed: always,
    },
    R2 = {
        id: "r2", paper: Some(0.3), what: "driving compliance steer (eps_z, M2)", unit: "deg^2",
        column: "criteria_r2_residual", source: Source::Kc, default: true,
        doc: "residual of eps_z in M2 against its K&C range",
        value: |e, _| e.kc.r2.residual, from_column: same, computed: always,
    },
    R3 = {
        id: "r3", paper: Some(0.7), what: "lateral compliance steer (eps_z, M3)", unit: "deg^2",
        column: "criteria_r3_residual", source: Source::Kc, default: true,
        doc: "residual of eps_z in M3 against its K&C range",
        value: |e, _| e.kc.r3.residual, from_column: same, computed: always,
    },
    R4 = {
        id: "r4", paper: Some(0.8), what: "variance of the body's longitudinal acceleration over the bump",
        unit: "(m/s^2)^2", column: "r4", source: Source::Event, default: true,
        doc: "population variance of a_x over every step of the event",
        value: |e, _| event(e, |o| o.r4), from_column: same, computed: always,
    },
    R5 = {
        id: "r5", paper: Some(1.1), what: "lateral compliance camber (eps_x, M3)", unit: "deg^2",
        column: "criteria_r5_residual", source: Source::Kc, default: true,
        doc: "residual of eps_x in M3 against its K&C range",
        value: |e, _| e.kc.r5.residual, from_column: same, computed: always,
    },
    COMFORT = {
        id: "comfort", paper: None, what: "variance of the body's vertical acceleration over the bump",
        unit: "(m/s^2)^2", column: "var_a_z_m2_per_s4", source: Source::Event, default: false,
        doc: "population variance of a_z over every step of the event (ride comfort)",
        value: |e, _| event(e, |o| o.var_a_z), from_column: same, computed: always,
    },
    ROAD_HOLDING = {
        id: "road_holding", paper: None, what: "tire vertical force spread over the static wheel load",
        unit: "-", column: "tire_fz_std_N", source: Source::Derived, default: false,
        doc: "standard deviation of the tire's vertical force over the event, divided by W",
        value: |e, m| event(e, |o| o.tire_fz_std) / m.tire.load,
        from_column: |x, m| m.map(|m| x / m.tire.load), computed: always,
    },
    COMPLIANCE = {
        id: "compliance", paper: None, what: "longitudinal compliance", unit: "m/N",
        column: "longitudinal_compliance_mm_per_kN", source: Source::Kc, default: false,
        doc: "q_x / f_x in the driving case M2",
        value: |e, _| e.kc.longitudinal_compliance,
        // The column is in mm/kN (1 mm/kN = 1e-6 m/N), written as m/N * 1e6; read back as
        // column / 1e6, which is the value to within one rounding, not always to the bit.
        from_column: |x, _| Some(x / 1e6), computed: always,
    },
    DEFLECTION = {
        id: "deflection", paper: None, what: "largest bushing deflection over the bump",
        unit: "mm", column: "deflection_mm", source: Source::Event, default: false,
        doc: "max over rods i of max_t |e_i(t)|, e_i the rod's extension beyond its static \
              length (bushing durability; a softer bushing deflects more)",
        value: |e, _| event(e, |o| o.peak_deflection() * 1e3), from_column: same,
        computed: always,
    },
    BRAKE_BAND = {
        id: "brake_band", paper: None,
        what: "carrier's fore-aft vibration under a braking force modulated over ABS's band",
        unit: "(m/s)/kN", column: "brake_band_m_s_per_kN", source: Source::Kc, default: false,
        doc: "RMS over 5-20 Hz of the carrier's fore-aft velocity relative to the body per kN of \
              harmonic braking force, H1 linearized at rest (MODEL.md 5.1)",
        value: |e, _| brake(e, |b| b.band), from_column: same,
        computed: Model::computes_brake_band,
    },
}

impl CriterionId {
    /// Every criterion, in the order of the criteria vector.
    pub const ALL: [CriterionId; COUNT] = {
        let mut all = [CriterionId(0); COUNT];
        let mut i = 0;
        while i < COUNT {
            all[i] = CriterionId(i as u8);
            i += 1;
        }
        all
    };

    /// MODEL.md 5's default criteria, r1..r5, in order.
    pub fn defaults() -> Vec<CriterionId> {
        Self::ALL
            .into_iter()
            .filter(|c| c.entry().default)
            .collect()
    }

    /// Its registry entry.
    pub fn entry(self) -> &'static Entry {
        &REGISTRY[self.index()]
    }

    /// The name used in files and output, e.g. `r1`, `comfort`.
    pub fn name(self) -> &'static str {
        self.entry().id
    }

    /// The criterion called `name`.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|c| c.name() == name)
    }

    /// Position in the criteria vector.
    pub fn index(self) -> usize {
        self.0 as usize
    }

    /// What the criterion measures, in words.
    pub fn describe(self) -> &'static str {
        self.entry().what
    }

    /// Its value of evaluation `e` of `model`; NaN where `e` has none (a diverged event).
    pub fn value(self, e: &Evaluation, model: &Model) -> f64 {
        (self.entry().value)(e, model)
    }

    /// Its value from `x`, the number in its column, for `model`.
    pub fn from_column(self, x: f64, model: &Model) -> f64 {
        (self.entry().from_column)(x, Some(model))
            .expect("a criterion's column and the model give its value")
    }

    /// The unit it is shown in, and the factor from the registry's unit to it: the
    /// longitudinal compliance in mm/kN (as its column, the CLI and the figures give it), the
    /// others in the registry's unit.
    pub fn shown(self) -> (&'static str, f64) {
        if self == Self::COMPLIANCE {
            ("mm/kN", 1e6)
        } else {
            (self.entry().unit, 1.0)
        }
    }

    /// Its value from `x`, the number in its column, where that needs no model; None for a
    /// criterion that [needs the model](CriterionId::needs_model).
    pub fn from_column_alone(self, x: f64) -> Option<f64> {
        (self.entry().from_column)(x, None)
    }

    /// Whether `model`'s evaluations compute it (every criterion but one computed only where
    /// the study asks for it: brake_band).
    pub fn computed(self, model: &Model) -> bool {
        (self.entry().computed)(model)
    }

    /// Whether its value needs the model besides its column (a [`Source::Derived`] criterion,
    /// e.g. road_holding: the static wheel load W).
    pub fn needs_model(self) -> bool {
        self.entry().source == Source::Derived
    }
}

/// Every criterion of evaluation `e` of `model`; None for a candidate whose event diverged or
/// whose K&C solve failed (any criterion `model` computes not finite), so a failed candidate
/// never enters an optimizer or a statistic as a number. A criterion `model` does not compute
/// is NaN.
pub fn of(e: &Evaluation, model: &Model) -> Option<Criteria> {
    let r = every(e, model);
    finite(&r, model).then_some(r)
}

/// Every criterion of evaluation `e` of `model` as it is: NaN where the evaluation has none
/// (a diverged event, a car without a solution) or `model` does not compute it.
pub fn every(e: &Evaluation, model: &Model) -> Criteria {
    std::array::from_fn(|i| CriterionId::ALL[i].value(e, model))
}

/// Whether every criterion of `r` that `model` computes is finite.
pub fn finite(r: &Criteria, model: &Model) -> bool {
    CriterionId::ALL
        .into_iter()
        .all(|c| !c.computed(model) || r[c.index()].is_finite())
}

impl fmt::Display for CriterionId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl serde::Serialize for CriterionId {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> serde::Deserialize<'de> for CriterionId {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let name = String::deserialize(d)?;
        Self::from_name(&name)
            .ok_or_else(|| serde::de::Error::custom(format!("no criterion {name:?}")))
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
            assert_eq!(c.entry().goal_key, format!("{}_goal", c.name()));
            assert_eq!(c.entry().weight_key, format!("{}_weight", c.name()));
        }
        assert_eq!(CriterionId::from_name("r6"), None);
        assert_eq!(CriterionId::R4.to_string(), "r4");
        assert_eq!(CriterionId::COMFORT.to_string(), "comfort");
        let json = serde_json::to_string(&CriterionId::ROAD_HOLDING).unwrap();
        assert_eq!(json, "\"road_holding\"");
        assert_eq!(
            serde_json::from_str::<CriterionId>(&json).unwrap(),
            CriterionId::ROAD_HOLDING
        );
    }

    #[test]
    fn the_defaults_are_r1_to_r5() {
        let names: Vec<_> = CriterionId::defaults().iter().map(|c| c.name()).collect();
        assert_eq!(names, ["r1", "r2", "r3", "r4", "r5"]);
    }

    #[test]
    fn every_criterion_has_a_distinct_id_and_column() {
        for (i, a) in REGISTRY.iter().enumerate() {
            for b in &REGISTRY[..i] {
                assert_ne!(a.id, b.id);
                assert_ne!(a.column, b.column);
            }
        }
    }

    #[test]
    fn only_a_derived_criterion_needs_the_model_to_read_its_column() {
        let m = Model::new(crate::model::Params::default()).unwrap();
        for c in CriterionId::ALL {
            let x = 0.25;
            match c.from_column_alone(x) {
                None => assert!(c.needs_model(), "{c}"),
                Some(v) => {
                    assert!(!c.needs_model(), "{c}");
                    assert_eq!(v.to_bits(), c.from_column(x, &m).to_bits(), "{c}");
                }
            }
        }
        assert!(CriterionId::ROAD_HOLDING.needs_model());
    }

    /// The baseline's evaluation by the f64 reference, with its model (of a study that asks
    /// for brake_band, so that every criterion is computed).
    fn baseline() -> (Evaluation, Model) {
        let mut params = crate::model::Params::default();
        params.kc.brake_band = true;
        let model = Model::new(params).unwrap();
        let c0 = crate::model::Design::baseline(&model.params.design);
        (Evaluation::reference(&model, &c0), model)
    }

    #[test]
    fn the_added_criteria_read_the_evaluation() {
        let (e, m) = baseline();
        let o = e.dynamic.outputs().unwrap();
        let r = of(&e, &m).unwrap();
        assert_eq!(r[CriterionId::R4.index()], o.r4);
        assert_eq!(r[CriterionId::R1.index()], e.kc.r1.residual);
        // comfort: the variance of a_z; road_holding: std of F_z over W; compliance: q_x/f_x.
        assert_eq!(r[CriterionId::COMFORT.index()], o.var_a_z);
        assert_eq!(
            r[CriterionId::ROAD_HOLDING.index()],
            o.tire_fz_std / m.tire.load
        );
        assert_eq!(
            r[CriterionId::COMPLIANCE.index()],
            e.kc.longitudinal_compliance
        );
        // deflection: the largest rod's peak |e_i|, in mm.
        let peak = o.rod_peak_deflection.iter().copied().fold(0.0, f64::max);
        assert_eq!(r[CriterionId::DEFLECTION.index()], peak * 1e3);
        // brake_band: the RMS over ABS's band, computed because the study asks for it.
        assert_eq!(r[CriterionId::BRAKE_BAND.index()], e.kc.brake.unwrap().band);
        assert!(r.iter().all(|x| x.is_finite() && *x > 0.0), "{r:?}");
    }

    #[test]
    fn a_criterion_not_asked_for_is_nan_and_fails_nothing() {
        let m = Model::paper();
        let e = Evaluation::reference(&m, &crate::model::Design::baseline(&m.params.design));
        assert!(!CriterionId::BRAKE_BAND.computed(&m));
        assert!(
            CriterionId::ALL
                .into_iter()
                .filter(|c| c.computed(&m))
                .count()
                == COUNT - 1
        );
        let r = of(&e, &m).expect("the other criteria are finite");
        assert!(r[CriterionId::BRAKE_BAND.index()].is_nan());
        // Where it is asked for, a NaN of it fails the candidate.
        let (mut e, m) = baseline();
        e.kc.brake = Some(crate::model::brake::BrakeBand::NAN);
        assert_eq!(of(&e, &m), None);
    }

    #[test]
    fn goal_attainment_reaches_the_added_criteria() {
        use crate::model::objectives::Objectives;
        let (e, m) = baseline();
        let r0 = of(&e, &m).unwrap();
        for c in [
            CriterionId::COMFORT,
            CriterionId::ROAD_HOLDING,
            CriterionId::COMPLIANCE,
            CriterionId::DEFLECTION,
            CriterionId::BRAKE_BAND,
        ] {
            let mut o = Objectives {
                criteria: vec![CriterionId::R4, c],
                ..Objectives::default()
            };
            let mut r = r0;
            r[c.index()] *= 3.0;
            // r / r0 = 3 on c, 1 on r4: c is the worst.
            assert!((o.attainment(&r, &r0) - 3.0).abs() < 1e-12, "{c}");
            o.goals[c.index()] = 1.0;
            o.weights[c.index()] = 0.5;
            assert!((o.attainment(&r, &r0) - 4.0).abs() < 1e-12, "{c}");
        }
    }
}
