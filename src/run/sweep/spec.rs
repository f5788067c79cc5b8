//! Sweep files: a scenario file plus a `[sweep]` table that says which rods vary, over what
//! bounds and scale, how they are sampled, and on which bump events every design is run.
//!
//! ```toml
//! [sweep]
//! vary = ["k1", "k2", "k3", "k4", "k5"]  # the design variables sampled (default: all five;
//!                                        #   [] where [[factors]] are: the factors alone)
//! bounds_kn_per_mm = [0.14, 14.0]        # one pair for all, or one pair per variable
//! fixed_kn_per_mm = [5, 8, 1.5, 3, 1.5]  # the rods not varied (default: [design] baseline)
//! scale = "log"                          # "log" (default) or "linear"
//! sampler = "sobol"                      # "sobol", "lhs", "grid", "random" or "saltelli"
//! count = 4096                           # designs (grid: the product of points_per_axis;
//!                                        #   saltelli: N, a power of two, for N (d + 2) designs)
//! points_per_axis = 9                    # grid only: one count for all, or one per variable
//! seed = 1
//! batch = 1024                           # designs per part file
//! reference_kn_per_mm = "baseline"       # every row also relative to this design on its own
//!                                        #   car and event: k1..k5, or "baseline" (C0); none
//! [[sweep.events]]                       # each design runs on every event (default: [event])
//! speed_km_h = 40.0                      # each key defaults to [event]'s
//! bump_height_mm = 30.0
//! bump_base_mm = 200.0
//! ```
//!
//! Every key is one line of `FIELDS` or `EVENT_FIELDS` (the scenario's table machinery,
//! `scenario::table`); errors name the file, line and column, the field and its value, like
//! the scenario's.

use serde::{Deserialize, Serialize};
use toml::de::{DeTable, DeValue};

use crate::model::params::{KN_PER_MM, RODS};
use crate::model::{Design, Model};
use crate::scenario::table::{self, Field, MAX_WHOLE, Reader, Value, field, whole};
use crate::scenario::{self, Scenario, ScenarioError, Unit};
use crate::search::sample::Sampler;

use super::events;
pub use super::events::{EventSpec, event_keys, event_scenario};
use super::relative::Reference;

/// The name of the sweep's table in a sweep file.
pub const TABLE: &str = "sweep";

/// The most samples one sweep may hold (their points are generated in memory).
pub const MAX_COUNT: usize = 1 << 24;

/// The keys of `[sweep]` with what each holds, in file order.
pub fn keys() -> Vec<(&'static str, &'static str)> {
    table::keys(FIELDS)
}

use Unit::{KnPerMm, One};

/// The fields of `[sweep]`, in file order.
#[rustfmt::skip]
const FIELDS: &[Field<Draft>] = &[
    field("vary", One, "the rods sampled, e.g. [\"k1\", \"k3\"]; default all five; [] samples the [[factors]] alone", read_vary),
    field("bounds_kn_per_mm", KnPerMm, "[lo, hi] for every varied rod, or one [lo, hi] per varied rod; default [design] bounds", read_bounds),
    field("fixed_kn_per_mm", KnPerMm, "k1..k5 of the rods not varied; default [design] baseline", read_fixed),
    field("scale", One, "\"log\" (default) or \"linear\" between the bounds", |v, d| { d.scale = v.choice(Scale::from_name, "must be \"log\" or \"linear\"")?; Ok(()) }),
    field("sampler", One, "\"sobol\" (default), \"lhs\", \"grid\", \"random\" or \"saltelli\"", |v, d| { d.sampler = v.choice(Sampler::from_name, &format!("must be {}", table::quoted_or(&Sampler::ALL.map(Sampler::name))))?; Ok(()) }),
    field("count", One, "number of designs; for a grid the product of points_per_axis; for saltelli the base count N, a power of two (N (d + 2) designs)", |v, d| { d.count = Some((v.pos(), v.whole(1)?)); Ok(()) }),
    field("points_per_axis", One, "grid only: one count for all axes or one per varied rod", read_per_axis),
    whole("seed", 0..=MAX_WHOLE, "seed of the sampler (whole number in 0..=2^63 - 1); default 1", |d, n| d.seed = n),
    whole("batch", 1..=MAX_WHOLE, "designs per part file (a unit of resumption); default 1024", |d, n| d.batch = n.min(MAX_COUNT as u64) as usize),
    field("events", One, "[[sweep.events]] tables: the bump events every design runs on", read_events),
    field("reference_kn_per_mm", KnPerMm, "k1..k5 of a design every row is also given relative to, on the row's own car and event, or \"baseline\" ([design] baseline C0); default none", read_reference),
];

/// The rods' names in `vary`.
const ROD_NAMES: [&str; RODS] = ["k1", "k2", "k3", "k4", "k5"];

/// `[sweep]` as its fields fill it, before the checks that relate them (in the file's units).
struct Draft {
    /// The scenario's design box and event: the limits of `fixed_kn_per_mm`, the defaults of
    /// an event's keys.
    box_kn: [f64; 2],
    own_event: EventSpec,
    /// The scenario's design factors: with any, `vary` may be empty.
    factors: usize,
    vary: Vec<usize>,
    /// Where the key's value starts, the pairs, and whether one pair per rod was given.
    bounds: Option<(usize, Vec<[f64; 2]>, bool)>,
    fixed: [f64; RODS],
    scale: Scale,
    sampler: Sampler,
    count: Option<(usize, u64)>,
    /// Where the key's value starts, the counts, and whether one count per rod was given.
    per_axis: Option<(usize, Vec<usize>, bool)>,
    seed: u64,
    batch: usize,
    events: Vec<EventSpec>,
    reference: Option<Reference>,
}

impl Draft {
    /// Every key's default for `scenario`.
    fn of(scenario: &Scenario) -> Self {
        let space = &scenario.params.design;
        Self {
            box_kn: space.bounds.map(|b| b / KN_PER_MM),
            own_event: EventSpec::of(&scenario.params.event),
            factors: space.factors.len(),
            vary: (0..RODS).collect(),
            bounds: None,
            fixed: space.baseline.map(|k| k / KN_PER_MM),
            scale: Scale::Log,
            sampler: Sampler::Sobol,
            count: None,
            per_axis: None,
            seed: 1,
            batch: 1024,
            events: Vec::new(),
            reference: None,
        }
    }
}

fn read_vary(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    let rod = |w: &str| ROD_NAMES.iter().position(|k| *k == w);
    d.vary = v.names(
        rod,
        "must be one of \"k1\" .. \"k5\"",
        "each rod at most once",
    )?;
    if d.vary.is_empty() && d.factors == 0 {
        return Err(v.invalid(
            "[]".into(),
            "names at least one rod (or the study has [[factors]], sampled alone)",
        ));
    }
    Ok(())
}

fn read_bounds(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    let nested = v
        .array()?
        .first()
        .is_some_and(|i| matches!(i.get_ref(), DeValue::Array(_)));
    let pairs = if nested {
        v.items()?.iter().map(pair).collect::<Result<_, _>>()?
    } else {
        vec![pair(v)?]
    };
    d.bounds = Some((v.pos(), pairs, nested));
    Ok(())
}

fn pair(v: &Value<'_>) -> Result<[f64; 2], ScenarioError> {
    let items = v.items()?;
    if items.len() != 2 {
        return Err(v.type_error("a pair [lo, hi]"));
    }
    Ok([items[0].num()?, items[1].num()?])
}

fn read_fixed(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    let items = v.items()?;
    if items.len() != RODS {
        return Err(v.type_error("an array of 5 numbers (k1..k5)"));
    }
    let [lo, hi] = d.box_kn;
    for (i, item) in items.iter().enumerate() {
        let x = item.num()?;
        if !(lo..=hi).contains(&x) {
            let rule = format!("must lie in the design box {lo}..{hi} kN/mm");
            return Err(item.invalid(x.to_string(), rule));
        }
        d.fixed[i] = x;
    }
    Ok(())
}

fn read_reference(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    d.reference = Some(Reference::read(v, d.box_kn)?);
    Ok(())
}

fn read_per_axis(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    let each = matches!(v.get(), DeValue::Array(_));
    let list = if each {
        v.items()?
            .iter()
            .map(|item| item.whole(1).map(|n| n as usize))
            .collect::<Result<_, _>>()?
    } else {
        vec![v.whole(1)? as usize]
    };
    d.per_axis = Some((v.pos(), list, each));
    Ok(())
}

fn read_events(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    d.events = events::read(v, &d.own_event)?;
    Ok(())
}

/// How a varied rod's stiffness follows its unit-cube coordinate u.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// k = lo (hi/lo)^u: each decade equally likely (MODEL.md section 2).
    Log,
    /// k = lo + u (hi - lo).
    Linear,
}

impl Scale {
    /// The scale a file names `"log"` or `"linear"`.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "log" => Some(Scale::Log),
            "linear" => Some(Scale::Linear),
            _ => None,
        }
    }
}

/// A checked `[sweep]` table, in the file's units (kN/mm), as the manifest records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SweepSpec {
    /// Varied rods, 0-based, in file order.
    pub vary: Vec<usize>,
    /// [lo, hi] per varied rod, kN/mm.
    pub bounds_kn_per_mm: Vec<[f64; 2]>,
    /// k1..k5, kN/mm; the varied entries are ignored.
    pub fixed_kn_per_mm: [f64; RODS],
    pub scale: Scale,
    pub sampler: Sampler,
    pub count: usize,
    /// Grid only: points per varied rod.
    pub points_per_axis: Vec<usize>,
    pub seed: u64,
    pub batch: usize,
    /// At least one.
    pub events: Vec<EventSpec>,
    /// The design every row is also given relative to (`relative`); absent from the manifests
    /// of sweeps without one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// The scenario's design factors (MODEL.md 2.1), sampled after the varied rods; absent
    /// from the manifests of sweeps without factors.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub factors: Vec<FactorDim>,
}

/// A design factor as a sweep samples it: the scenario's `[[factors]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FactorDim {
    pub name: String,
    pub field: String,
    pub unit: String,
    pub lo: f64,
    pub hi: f64,
    pub scale: crate::model::params::Scale,
    /// The scenario's value (C0's), in the factor's terms.
    pub baseline: f64,
}

impl From<&crate::model::params::Factor> for FactorDim {
    fn from(f: &crate::model::params::Factor) -> Self {
        Self {
            name: f.name.clone(),
            field: f.field.clone(),
            unit: f.unit.to_string(),
            lo: f.lo,
            hi: f.hi,
            scale: f.scale,
            baseline: f.baseline,
        }
    }
}

/// A sweep file: its scenario, its sweep, and one model per event.
#[derive(Clone, Debug)]
pub struct SweepFile {
    /// Where it came from (names errors and the manifest).
    pub origin: String,
    pub scenario: Scenario,
    pub spec: SweepSpec,
    /// The scenario's model with each event's speed and bump, in event order.
    pub models: Vec<Model>,
}

/// Reads a sweep file.
pub fn load(path: &std::path::Path) -> Result<SweepFile, ScenarioError> {
    let (text, origin) = scenario::read_file(path)?;
    parse(&text, &origin)
}

/// Parses a sweep file's text; `origin` heads every message.
pub fn parse(text: &str, origin: &str) -> Result<SweepFile, ScenarioError> {
    // Every command's tables are allowed: an [optimize] is the optimizer's, skipped here.
    let scenario = scenario::parse(text, origin)?;
    let tree = scenario::tree(text, origin)?;
    let Some((table_pos, table)) = table::find(tree.get_ref(), TABLE, text, origin)? else {
        return Err(ScenarioError::Type {
            origin: origin.into(),
            location: None,
            field: format!("[{TABLE}]"),
            message: "a sweep file needs a [sweep] table (see sweeps/smoke.toml)".into(),
        });
    };
    let reader = Reader {
        text,
        origin,
        table_pos,
    };
    let mut spec = reader.spec(table, &scenario)?;
    let models = if scenario.lists_events() {
        let (events, models) = reader.listed_events(&scenario, table)?;
        spec.events = events;
        models
    } else {
        spec.events
            .iter()
            .enumerate()
            .map(|(i, e)| reader.event_model(&scenario, e, i, table))
            .collect::<Result<Vec<_>, _>>()?
    };
    Ok(SweepFile {
        origin: origin.into(),
        scenario,
        spec,
        models,
    })
}

impl SweepSpec {
    /// The number of unit-cube dimensions sampled.
    pub fn dims(&self) -> usize {
        self.vary.len() + self.factors.len()
    }

    /// The names of the sampled dimensions: the varied rods' (`k2`), then the factors'.
    pub fn dim_names(&self) -> Vec<String> {
        self.vary
            .iter()
            .map(|i| format!("k{}", i + 1))
            .chain(self.factors.iter().map(|f| f.name.clone()))
            .collect()
    }

    /// The design at unit-cube point `u` (one coordinate per varied rod, then one per
    /// factor, in [0,1]).
    pub fn design(&self, u: &[f64]) -> Design {
        let rods = self.vary.len();
        let factors = self
            .factors
            .iter()
            .zip(&u[rods.min(u.len())..])
            .map(|(f, &x)| f.scale.at(f.lo, f.hi, x))
            .collect();
        self.rods_design(u).with_factors(factors)
    }

    /// The stiffnesses at `u`'s first coordinates, one per varied rod.
    fn rods_design(&self, u: &[f64]) -> Design {
        let mut k = self.fixed_kn_per_mm.map(|x| x * KN_PER_MM);
        for ((&rod, &[lo, hi]), &x) in self.vary.iter().zip(&self.bounds_kn_per_mm).zip(u) {
            let x = x.clamp(0.0, 1.0);
            let value = match self.scale {
                Scale::Log => lo * (hi / lo).powf(x),
                Scale::Linear => lo + x * (hi - lo),
            };
            k[rod] = value * KN_PER_MM;
        }
        Design::unchecked(k)
    }

    /// Number of part files (batches).
    pub fn batches(&self) -> usize {
        self.count.div_ceil(self.batch)
    }

    /// Sample indices of batch `b`.
    pub fn batch_range(&self, b: usize) -> std::ops::Range<usize> {
        b * self.batch..((b + 1) * self.batch).min(self.count)
    }
}

impl Reader<'_> {
    fn spec(&self, table: &DeTable<'_>, scenario: &Scenario) -> Result<SweepSpec, ScenarioError> {
        let mut d = Draft::of(scenario);
        self.fields(&format!("[{TABLE}]"), FIELDS, table, &mut d)?;
        let Draft {
            box_kn,
            own_event,
            vary,
            bounds,
            fixed,
            scale,
            sampler,
            count,
            per_axis,
            seed,
            batch,
            mut events,
            reference,
            factors: _,
        } = d;

        let bounds_kn_per_mm = self.bounds(bounds, box_kn, vary.len())?;
        // The sampled dimensions: the varied rods, then the scenario's design factors.
        let dims = vary.len() + scenario.params.design.factors.len();
        let points_per_axis = self.points_per_axis(sampler, per_axis, dims)?;
        let count = self.count(table, sampler, count, &points_per_axis, dims)?;
        if events.is_empty() {
            events.push(own_event);
        }
        Ok(SweepSpec {
            factors: scenario
                .params
                .design
                .factors
                .iter()
                .map(FactorDim::from)
                .collect(),
            vary,
            bounds_kn_per_mm,
            fixed_kn_per_mm: fixed,
            scale,
            sampler,
            count,
            points_per_axis,
            seed,
            batch,
            events,
            reference,
        })
    }

    /// `bounds_kn_per_mm` as given (where its value starts, the pairs, one per rod or not)
    /// checked against the design box `box_kn`, one pair per varied rod (`rods`).
    fn bounds(
        &self,
        bounds: Option<(usize, Vec<[f64; 2]>, bool)>,
        box_kn: [f64; 2],
        rods: usize,
    ) -> Result<Vec<[f64; 2]>, ScenarioError> {
        let f = |k: &str| format!("[{TABLE}] {k}");
        Ok(match bounds {
            None => vec![box_kn; rods],
            Some((pos, pairs, _)) if rods == 0 => {
                return Err(self.invalid(
                    pos,
                    &f("bounds_kn_per_mm"),
                    format!("{pairs:?}"),
                    "bounds no rod: vary = [] samples the factors alone; leave it out".into(),
                ));
            }
            Some((pos, pairs, nested)) => {
                let field = f("bounds_kn_per_mm");
                if nested && pairs.len() != rods {
                    return Err(self.invalid(
                        pos,
                        &field,
                        format!("{} pairs", pairs.len()),
                        format!(
                            "one [lo, hi] pair per varied rod ({}) or a single pair",
                            rods
                        ),
                    ));
                }
                let pairs = if nested { pairs } else { vec![pairs[0]; rods] };
                for p in &pairs {
                    if !(p[0] < p[1] && p[0] >= box_kn[0] && p[1] <= box_kn[1]) {
                        return Err(self.invalid(
                            pos,
                            &field,
                            format!("[{}, {}]", p[0], p[1]),
                            format!(
                                "needs lo < hi inside the design box {}..{} kN/mm",
                                box_kn[0], box_kn[1]
                            ),
                        ));
                    }
                }
                pairs
            }
        })
    }

    /// `points_per_axis` as given, one count per varied rod (`rods`); only the grid takes it.
    fn points_per_axis(
        &self,
        sampler: Sampler,
        per_axis: Option<(usize, Vec<usize>, bool)>,
        rods: usize,
    ) -> Result<Vec<usize>, ScenarioError> {
        let f = |k: &str| format!("[{TABLE}] {k}");
        Ok(match (sampler, per_axis) {
            (Sampler::Grid, None) => {
                return Err(self.invalid(
                    0,
                    &f("points_per_axis"),
                    "(not set)".into(),
                    "the grid sampler needs points_per_axis".into(),
                ));
            }
            (Sampler::Grid, Some((pos, list, each))) => {
                if each && list.len() != rods {
                    return Err(self.invalid(
                        pos,
                        &f("points_per_axis"),
                        format!("{} entries", list.len()),
                        format!("one count per sampled dimension (the varied rods, then the factors: {}) or a single count", rods),
                    ));
                }
                if each { list } else { vec![list[0]; rods] }
            }
            (_, Some((pos, list, _))) => {
                return Err(self.invalid(
                    pos,
                    &f("points_per_axis"),
                    format!("{list:?}"),
                    format!(
                        "applies to the grid sampler only (this sweep's is {:?})",
                        sampler.name()
                    ),
                ));
            }
            (_, None) => Vec::new(),
        })
    }

    /// The number of designs: `count` as given, a grid's product of `points_per_axis`, a
    /// Saltelli design's N (d + 2) over `rods` varied rods.
    fn count(
        &self,
        table: &DeTable<'_>,
        sampler: Sampler,
        count: Option<(usize, u64)>,
        points_per_axis: &[usize],
        rods: usize,
    ) -> Result<usize, ScenarioError> {
        let f = |k: &str| format!("[{TABLE}] {k}");
        Ok(match (sampler, count) {
            (Sampler::Grid, given) => {
                let n = points_per_axis
                    .iter()
                    .try_fold(1usize, |acc, &p| acc.checked_mul(p))
                    .filter(|&n| n <= MAX_COUNT);
                let Some(n) = n else {
                    return Err(self.invalid(
                        per_axis_pos(table).unwrap_or(self.table_pos),
                        &f("points_per_axis"),
                        format!("{points_per_axis:?}"),
                        format!("gives more than {MAX_COUNT} designs"),
                    ));
                };
                if let Some((pos, c)) = given
                    && c != n as u64
                {
                    return Err(self.invalid(
                        pos,
                        &f("count"),
                        c.to_string(),
                        format!("must equal the product of points_per_axis ({n}), or be left out"),
                    ));
                }
                n
            }
            (_, None) => {
                return Err(self.invalid(
                    self.table_pos,
                    &f("count"),
                    "(not set)".into(),
                    "the number of designs is required".into(),
                ));
            }
            (Sampler::Saltelli, Some((pos, c))) => {
                let designs = (c as u128) * (rods as u128 + 2);
                if !c.is_power_of_two() || c < 2 {
                    return Err(self.invalid(
                        pos,
                        &f("count"),
                        c.to_string(),
                        "the saltelli sampler's base count N must be a power of two, at least 2"
                            .into(),
                    ));
                }
                if designs > MAX_COUNT as u128 {
                    return Err(self.invalid(
                        pos,
                        &f("count"),
                        c.to_string(),
                        format!(
                            "gives N (d + 2) = {designs} designs over {} rods: at most {MAX_COUNT}",
                            rods
                        ),
                    ));
                }
                designs as usize
            }
            (_, Some((pos, c))) => {
                if c > MAX_COUNT as u64 {
                    return Err(self.invalid(
                        pos,
                        &f("count"),
                        c.to_string(),
                        format!("must be at most {MAX_COUNT}"),
                    ));
                }
                c as usize
            }
        })
    }
}

fn per_axis_pos(table: &DeTable<'_>) -> Option<usize> {
    table.get("points_per_axis").map(|v| v.span().start)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_tables_are_well_formed() {
        table::check_fields(FIELDS);
        assert_eq!(keys().len(), FIELDS.len());
        assert_eq!(event_keys()[0].0, "speed_km_h");
    }

    fn err(text: &str) -> String {
        parse(text, "s.toml").unwrap_err().to_string()
    }

    #[test]
    fn an_event_s_speed_is_kept_as_the_file_gives_it() {
        let text =
            "[event]\nspeed_km_h = 60\n[[events]]\nspeed_km_h = 30\n[[events]]\nspeed_km_h = 90\n";
        let s = crate::scenario::parse(text, "x.toml").unwrap();
        assert_eq!(EventSpec::of(&s.params.event).speed_km_h, 60.0);
        assert_eq!(EventSpec::of(&s.events[0].event).speed_km_h, 30.0);
        assert_eq!(EventSpec::of(&s.events[1].event).speed_km_h, 90.0);
    }

    #[test]
    fn every_sampler_is_named_in_the_docs_and_the_rule() {
        let doc = keys().into_iter().find(|(k, _)| *k == "sampler").unwrap().1;
        let header = include_str!("spec.rs")
            .lines()
            .find(|l| l.starts_with("//! sampler ="))
            .unwrap();
        let m = err("[sweep]\nvary = [\"k1\"]\nsampler = \"halton\"\ncount = 8\n");
        for s in Sampler::ALL {
            let quoted = format!("{:?}", s.name());
            for (what, text) in [("doc", doc), ("header", header), ("message", m.as_str())] {
                assert!(
                    text.contains(&quoted),
                    "{what} does not name {quoted}: {text}"
                );
            }
        }
    }

    #[test]
    fn defaults_and_a_full_table() {
        let f = parse("[sweep]\ncount = 10\n", "s.toml").unwrap();
        let s = &f.spec;
        assert_eq!(s.vary, vec![0, 1, 2, 3, 4]);
        assert_eq!(s.bounds_kn_per_mm, vec![[0.14, 14.0]; 5]);
        assert_eq!(
            (s.sampler, s.scale, s.seed, s.batch),
            (Sampler::Sobol, Scale::Log, 1, 1024)
        );
        assert_eq!(s.events.len(), 1);
        assert_eq!(f.models.len(), 1);
        // One event that equals [event] gives the scenario's own model, bit for bit.
        assert_eq!(f.models[0].params, f.scenario.params);

        let f = parse(
            "[event]\nspeed_km_h = 50.0\n[sweep]\nvary = [\"k4\", \"k2\"]\n\
             bounds_kn_per_mm = [[1.0, 2.0], [3.0, 4.0]]\nfixed_kn_per_mm = [1, 2, 3, 4, 5]\n\
             scale = \"linear\"\nsampler = \"grid\"\npoints_per_axis = [3, 2]\nbatch = 4\n\
             [[sweep.events]]\n[[sweep.events]]\nbump_height_mm = 20.0\n",
            "s.toml",
        )
        .unwrap();
        let s = &f.spec;
        assert_eq!(s.vary, vec![3, 1]);
        assert_eq!(s.count, 6);
        assert_eq!(s.batches(), 2);
        assert_eq!(s.batch_range(1), 4..6);
        assert_eq!(s.events.len(), 2);
        assert_eq!(s.events[1].speed_km_h, s.events[0].speed_km_h);
        assert_eq!(s.events[1].bump_height_mm, 20.0);
        assert_eq!(f.models[1].params.event.bump_height, 0.02);
        assert_eq!(f.models[0].params.event.speed, 50.0 / 3.6);
        // Linear scale between each variable's own bounds; fixed rods as given.
        let d = s.design(&[0.5, 1.0]).kn_per_mm();
        assert!(
            (d[3] - 1.5).abs() < 1e-12 && (d[1] - 4.0).abs() < 1e-12,
            "{d:?}"
        );
        assert_eq!((d[0], d[2], d[4]), (1.0, 3.0, 5.0));
    }

    #[test]
    fn log_scale_is_the_model_md_map() {
        let f = parse("[sweep]\ncount = 1\n", "s.toml").unwrap();
        let u = [0.1, 0.2, 0.3, 0.4, 0.5];
        let space = &f.scenario.params.design;
        let a = f.spec.design(&u);
        let b = Design::from_unit(&u, space);
        for (x, y) in a.k().iter().zip(b.k()) {
            assert!((x - y).abs() <= 1e-12 * y, "{x} {y}");
        }
    }

    #[test]
    fn errors_name_line_field_and_value() {
        let e = err("[sweep]\ncount = 8\nsampler = \"halton\"\n");
        assert!(
            e.contains("s.toml:3:") && e.contains("[sweep] sampler") && e.contains("halton"),
            "{e}"
        );
        let e = err("[sweep]\ncount = 8\nbatch = 0\n");
        assert!(
            e.contains("s.toml:3:") && e.contains("[sweep] batch = 0") && e.contains(">= 1"),
            "{e}"
        );
        let e = err("[sweep]\ncount = 8\ncolour = 1\n");
        assert!(
            e.contains("s.toml:3:") && e.contains("unknown field `colour`") && e.contains("`vary`"),
            "{e}"
        );
        let e = err("[sweep]\nsampler = \"lhs\"\n");
        assert!(e.contains("s.toml:1:") && e.contains("count"), "{e}");
        let e = err("[sweep]\ncount = 8\nvary = [\"k2\", \"k2\"]\n");
        assert!(e.contains("vary[1]") && e.contains("at most once"), "{e}");
        let e = err("[sweep]\ncount = 8\nvary = []\n");
        assert!(e.contains("at least one"), "{e}");
        let e = err("[sweep]\ncount = 8\nbounds_kn_per_mm = [2.0, 1.0]\n");
        assert!(e.contains("lo < hi"), "{e}");
        let e =
            err("[sweep]\ncount = 8\nvary = [\"k1\", \"k2\"]\nbounds_kn_per_mm = [[1.0, 2.0]]\n");
        assert!(e.contains("one [lo, hi] pair per varied rod"), "{e}");
        let e = err("[sweep]\ncount = 8\nfixed_kn_per_mm = [1, 2, 3, 4, nan]\n");
        assert!(
            e.contains("fixed_kn_per_mm[4]") && e.contains("finite"),
            "{e}"
        );
        let e = err("[sweep]\ncount = 8\nfixed_kn_per_mm = [1, 2, 3]\n");
        assert!(e.contains("5 numbers"), "{e}");
        let e = err("[sweep]\nsampler = \"grid\"\n");
        assert!(e.contains("points_per_axis"), "{e}");
        let e = err("[sweep]\nsampler = \"grid\"\npoints_per_axis = 3\ncount = 10\n");
        assert!(e.contains("product of points_per_axis (243)"), "{e}");
        let e = err("[sweep]\ncount = 8\npoints_per_axis = 3\n");
        assert!(e.contains("grid sampler only"), "{e}");
        let e = err("[sweep]\ncount = 8\nscale = \"cubic\"\n");
        assert!(e.contains("[sweep] scale"), "{e}");
        let e = err("[sweep]\ncount = 8\n[[sweep.events]]\nspeed_kmh = 3.0\n");
        assert!(
            e.contains("s.toml:4:")
                && e.contains("[[sweep.events]] #1")
                && e.contains("`speed_km_h`"),
            "{e}"
        );
        let e =
            err("[sweep]\ncount = 8\n[[sweep.events]]\n[[sweep.events]]\nbump_height_mm = 400.0\n");
        assert!(
            e.contains("[[sweep.events]] #2") && e.contains("bump_height_mm"),
            "{e}"
        );
        let e = err("[sweep]\ncount = 99999999999\n");
        assert!(e.contains("at most"), "{e}");
        let e = err("[vehicle]\ncount = 8\n");
        assert!(e.contains("count") && e.contains("[vehicle]"), "{e}");
        let e = err("[event]\nspeed_km_h = 60.0\n");
        assert!(e.contains("needs a [sweep] table"), "{e}");
        // Scenario errors keep their own locations.
        let e = err("[tire]\nray_count = 4\n[sweep]\ncount = 8\n");
        assert!(e.contains("s.toml:2:") && e.contains("ray_count"), "{e}");
    }
}
