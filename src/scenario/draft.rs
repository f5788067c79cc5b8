//! The draft of a scenario as the field table fills it ([`Draft`], its road's [`RoadDraft`])
//! and the table's types ([`Section`], [`Field`], [`Kind`]): the leaf that the table
//! (`fields`), the road's fields (`road`) and the relations all build on.

use std::sync::LazyLock;

use super::Scenario;
use super::rules::{self, Real, Whole};
use super::units::Unit;
use crate::model::criteria::CriterionId;
use crate::model::objectives::{Aggregate, Objectives};
use crate::model::params::{Params, RODS, RoadKind};
use crate::model::road::kinds::{Class, KINDS, Param, Place, TRIANGLE};

/// A field's place: its section and its (dotted) key.
pub(crate) type Key = (&'static str, &'static str);

/// A scenario as the fields of its file see it: a [`Scenario`] with the event's duration, s,
/// which `BumpEvent` holds as a step count (found from duration and step once both are
/// checked).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Draft {
    pub params: Params,
    pub objectives: Objectives,
    pub duration: f64,
    /// The event's road as its fields give it (`params.event.road` once checked).
    pub road: RoadDraft,
    /// `[objectives] aggregate` as its index in `Aggregate::NAMES`.
    pub aggregate: usize,
}

impl Draft {
    pub fn of(s: &Scenario) -> Self {
        Self {
            params: s.params.clone(),
            objectives: s.objectives.clone(),
            duration: s.params.event.duration(),
            road: RoadDraft::of(&s.params.event.road),
            aggregate: s.objectives.aggregate.index(),
        }
    }

    /// The scenario, its step count from the duration; call once [`super::relations::check`] passes.
    pub fn into_scenario(mut self) -> Scenario {
        let e = &mut self.params.event;
        e.steps = rules::steps_of(self.duration, e.step).unwrap_or(e.steps);
        e.road = self.road.kind();
        self.objectives.aggregate = Aggregate::of_index(self.aggregate);
        self.params.kc.brake_band = self.objectives.criteria.contains(&CriterionId::BRAKE_BAND);
        Scenario {
            params: self.params,
            objectives: self.objectives,
            events: Vec::new(),
        }
    }
}

impl Default for Draft {
    fn default() -> Self {
        Self::of(&Scenario::default())
    }
}

/// One section of the file.
pub(crate) struct Section {
    pub name: &'static str,
    /// One line: what the section holds.
    pub doc: &'static str,
    /// Its fields, in file order.
    pub fields: &'static [Field],
}

/// One field of the file.
#[derive(Clone)]
pub(crate) struct Field {
    /// Key in its section, ending in the unit's suffix; dotted for a field of an inline table.
    pub key: &'static str,
    pub unit: Unit,
    /// One line: what the value is (see [`Field::doc`]).
    pub doc: &'static str,
    pub kind: Kind,
    /// Where a design factor (MODEL.md 2.1) of this field goes in the car; None: not a
    /// factor (the event, K&C, design and objectives, and whole numbers).
    pub factor: Option<Access>,
}

impl Field {
    /// The same field, a design factor whose values go to `access`.
    pub const fn factor(self, access: Access) -> Self {
        Self {
            factor: Some(access),
            ..self
        }
    }
}

pub(crate) use crate::model::params::Access;

pub(crate) type Get<T> = fn(&Draft) -> &T;
pub(crate) type Set<T> = fn(&mut Draft) -> &mut T;

/// What a field holds, its rule, and where it lives in [`Draft`] (SI values).
#[derive(Clone)]
pub(crate) enum Kind {
    /// A number.
    Num {
        rule: Real,
        get: Get<f64>,
        set: Set<f64>,
    },
    /// An array of numbers, as long as its target.
    Nums {
        rule: Real,
        get: Get<[f64]>,
        set: Set<[f64]>,
    },
    /// A whole number.
    Whole {
        rule: Whole,
        get: Get<usize>,
        set: Set<usize>,
    },
    /// The goal or the weight of one criterion of the registry (`model::criteria`).
    PerCriterion {
        rule: Real,
        part: Part,
        criterion: CriterionId,
    },
    /// One name from `choices`, held as its index; left out of the file at its default.
    Choice {
        choices: fn() -> Vec<&'static str>,
        get: Get<usize>,
        set: Set<usize>,
    },
    /// A parameter of the road's kinds, `road::keys()[slot]`: given, within its rule, where
    /// the road is of a kind that takes it, else not given (None, and left out).
    RoadParam { slot: usize },
    /// The vertices [s, z] of a profile road, each coordinate within `rule`; empty (and left
    /// out) for another kind.
    Points {
        rule: Real,
        get: Get<Vec<[f64; 2]>>,
        set: Set<Vec<[f64; 2]>>,
    },
    /// A number per rod, given as one for every rod or as an array of one per rod, each
    /// within `rule`; where the field may be absent, not given: None (and left out).
    PerRod {
        rule: Real,
        get: fn(&Draft) -> Option<[f64; RODS]>,
        set: fn(&mut Draft, [f64; RODS]),
    },
    /// Another name of the field `of` of the same section, read into its place; never
    /// written, and refused beside it.
    Alias { of: &'static str },
    /// A list of names from `choices`, at least one, none twice; held as indices into them.
    Names {
        choices: fn() -> Vec<&'static str>,
        get: fn(&Draft) -> Vec<usize>,
        set: fn(&mut Draft, Vec<usize>),
    },
}

/// Which number of a criterion a [`Kind::PerCriterion`] field holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Part {
    /// Its goal g_i.
    Goal,
    /// Its weight w_i.
    Weight,
}

impl Part {
    /// The part's number of `criterion` in `d`.
    pub fn get(self, d: &Draft, criterion: CriterionId) -> &f64 {
        let o = &d.objectives;
        match self {
            Part::Goal => &o.goals[criterion.index()],
            Part::Weight => &o.weights[criterion.index()],
        }
    }

    /// The part's number of `criterion` in `d`, to set.
    pub fn set(self, d: &mut Draft, criterion: CriterionId) -> &mut f64 {
        let o = &mut d.objectives;
        match self {
            Part::Goal => &mut o.goals[criterion.index()],
            Part::Weight => &mut o.weights[criterion.index()],
        }
    }
}

/// One own key of the road (a parameter of one or more kinds), each once.
pub(crate) struct RoadKey {
    pub key: &'static str,
    pub class: Class,
    /// The kinds that take it, indices into `KINDS`.
    pub kinds: Vec<usize>,
}

/// Every own key of every kind, each once, in the table's order: [`RoadDraft::values`] holds
/// one value per key.
pub(crate) fn keys() -> &'static [RoadKey] {
    static KEYS: LazyLock<Vec<RoadKey>> = LazyLock::new(|| {
        let mut out: Vec<RoadKey> = Vec::new();
        for (i, kind) in KINDS.iter().enumerate() {
            for p in kind.params.iter().filter(|p| p.place == Place::Own) {
                match out.iter_mut().find(|k| k.key == p.key) {
                    Some(k) => k.kinds.push(i),
                    None => out.push(RoadKey {
                        key: p.key,
                        class: p.class,
                        kinds: vec![i],
                    }),
                }
            }
        }
        out
    });
    &KEYS
}

/// The event's field that a shared parameter is.
pub(crate) fn event_field(place: Place) -> Option<&'static str> {
    match place {
        Place::Own => None,
        Place::Height => Some("bump_height_mm"),
        Place::Base => Some("bump_base_mm"),
    }
}

/// The field a parameter's value is in (the event's, for a shared one).
pub(crate) fn field_key(p: &Param) -> &'static str {
    event_field(p.place).unwrap_or(p.key)
}

/// The place of the event's field that `key` (a field or an alias of one) names, if the
/// kinds share it.
pub(crate) fn shared_place(key: &str) -> Option<Place> {
    KINDS
        .iter()
        .flat_map(|k| k.params)
        .find(|p| p.place != Place::Own && (p.key == key || field_key(p) == key))
        .map(|p| p.place)
}

/// The road's kind and the parameters the file gives, SI; None (no points) where it gives
/// none. The values the kinds share with the event (the triangle's and the trapezoid's
/// height, the triangle's base) live in the event (`bump_height`, `bump_base`).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct RoadDraft {
    /// Index into `KINDS`.
    pub kind: usize,
    /// One per [`keys`].
    pub values: Vec<Option<f64>>,
    pub points: Vec<[f64; 2]>,
    /// The event's shared keys that the file gives for this road, as it writes them
    /// (`height_mm`, `bump_base_mm`): refused where the kind does not take them.
    pub given: Vec<&'static str>,
}

impl Default for RoadDraft {
    fn default() -> Self {
        Self {
            kind: TRIANGLE,
            values: vec![None; keys().len()],
            points: Vec::new(),
            given: Vec::new(),
        }
    }
}

impl RoadDraft {
    /// The fields of `road`.
    pub fn of(road: &RoadKind) -> Self {
        let mut out = Self {
            kind: road.index,
            points: road.points.clone(),
            ..Self::default()
        };
        for (p, &x) in road.kind().own().zip(&road.values) {
            out.values[slot(p.key)] = Some(x);
        }
        out
    }

    /// The road; a parameter the file left out is NaN, which only a draft that breaks its
    /// fields' rules holds.
    pub fn kind(&self) -> RoadKind {
        let kind = &KINDS[self.kind];
        RoadKind {
            index: self.kind,
            values: kind
                .own()
                .map(|p| self.values[slot(p.key)].unwrap_or(f64::NAN))
                .collect(),
            points: self.points.clone(),
        }
    }

    /// Notes that the file gives the event's field `key` (or an alias of it), where the
    /// kinds share it.
    pub fn note_given(&mut self, key: &'static str) {
        if shared_place(key).is_some() {
            self.given.push(key);
        }
    }
}

/// The index of own key `key` in [`keys`].
pub(crate) fn slot(key: &str) -> usize {
    keys()
        .iter()
        .position(|k| k.key == key)
        .expect("a kind's own key is one of keys()")
}
