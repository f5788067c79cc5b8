//! Scenario files (TOML): the paper's car and bump overridden field by field.
//!
//! A scenario file is written in the paper's (user) units: mm, kg, N/mm, kN/mm, km/h, degrees,
//! seconds. Every field is optional; a field that is absent keeps its value of
//! [`Params::default()`]. Field names carry their unit (`coil_rate_n_per_mm`), and the
//! conversion to SI uses the constants of [`crate::model::params`] exactly as its `Default`
//! impls do, so `sweeps/paper.toml` (the paper's case written out in full) parses to a `Params`
//! bit-for-bit equal to the default.
//!
//! Sections: `[vehicle]`, `[module]`, `[tire]`, `[bushings]`, `[event]`, `[kc]`, `[design]`.
//! `Params::limits` (the divergence guards) is not part of the file format and always keeps its
//! default.
//!
//! Errors name the file, and where the text allows it the line, column and field, e.g.
//! `sweeps/x.toml:12:1: unknown field `coil_rat_n_per_mm` in [module], expected one of ...`.
//! After parsing, [`validate`] checks every value against its physical rule.

use std::fmt;
use std::path::Path;

use serde::Deserialize;
use toml::de::{DeTable, DeValue};

use crate::model::params::{Criterion, DamperBranch, KN_PER_MM, MM, N_PER_MM, Params};

/// kN to N (the K&C load).
const KN: f64 = 1e3;
/// Largest number of RK4 steps of one event.
const MAX_STEPS: f64 = 100_000_000.0;
/// Relative tolerance on `duration_s / step_s` being an integer.
const STEP_TOLERANCE: f64 = 1e-9;
/// Closest two points of one line element may be, m (1 um: below that its direction is noise).
const MIN_ELEMENT_LENGTH: f64 = 1e-6;
/// Section names, in file order.
const SECTIONS: [&str; 7] = [
    "vehicle", "module", "tire", "bushings", "event", "kc", "design",
];

// ------------------------------------------------------------------------------------------
// Errors

/// One value that breaks a rule.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    /// The field as written in TOML, e.g. `[tire] ray_count`.
    pub field: String,
    /// The offending value in user units, as TOML would write it.
    pub value: String,
    /// The rule it breaks, e.g. `must be odd`.
    pub rule: String,
    /// Line and column (1-based) of the field's key, when it was read from a text that sets it.
    pub location: Option<(usize, usize)>,
    /// Section and dotted key paths used to find `location` in the text.
    section: &'static str,
    keys: Vec<String>,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {}: {}", self.field, self.value, self.rule)
    }
}

/// Why a scenario could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("{path}: cannot read scenario file: {source}")]
    Read {
        path: String,
        #[source]
        source: std::io::Error,
    },
    /// Not valid TOML.
    #[error("{}: {message}", at(origin, *location))]
    Syntax {
        origin: String,
        location: Option<(usize, usize)>,
        message: String,
    },
    /// A section that the format does not have.
    #[error(
        "{}: unknown section [{name}], expected one of {}",
        at(origin, *location),
        SECTIONS.map(|s| format!("[{s}]")).join(", ")
    )]
    UnknownSection {
        origin: String,
        location: Option<(usize, usize)>,
        name: String,
    },
    /// A key that its section (or inline table) does not have.
    #[error("{}: unknown field `{name}` in {table}, {expected}", at(origin, *location))]
    UnknownField {
        origin: String,
        location: Option<(usize, usize)>,
        /// `[module]`, or `[module] damper_extension` for an inline table.
        table: String,
        name: String,
        /// The list of known fields, as serde words it (`expected one of ...`).
        expected: String,
    },
    /// A value of the wrong type or shape (a string for a number, 4 numbers for 3).
    #[error("{}: {field}: {message}", at(origin, *location))]
    Type {
        origin: String,
        location: Option<(usize, usize)>,
        field: String,
        message: String,
    },
    /// Values that parse but break a physical rule (one line each).
    #[error("{}", invalid_lines(origin, violations))]
    Invalid {
        origin: String,
        violations: Vec<Violation>,
    },
}

fn at(origin: &str, location: Option<(usize, usize)>) -> String {
    match location {
        Some((line, column)) => format!("{origin}:{line}:{column}"),
        None => origin.to_string(),
    }
}

fn invalid_lines(origin: &str, violations: &[Violation]) -> String {
    violations
        .iter()
        .map(|v| format!("{}: {v}", at(origin, v.location)))
        .collect::<Vec<_>>()
        .join("\n")
}

// ------------------------------------------------------------------------------------------
// Units

/// A user unit and its conversion to SI, written as in the `Default` impls of params.rs.
#[derive(Clone, Copy, Debug)]
enum Unit {
    /// Already SI (kg, s, kg m^2, m/s^2, N s/m, m/s, ratios).
    Si,
    Mm,
    NPerMm,
    NPerMm2,
    KnPerMm,
    Kn,
    KmH,
    Deg,
}

impl Unit {
    fn to_si(self, x: f64) -> f64 {
        match self {
            Unit::Si => x,
            Unit::Mm => x * MM,
            Unit::NPerMm => x * N_PER_MM,
            Unit::NPerMm2 => x * N_PER_MM / MM,
            Unit::KnPerMm => x * KN_PER_MM,
            Unit::Kn => x * KN,
            Unit::KmH => x / 3.6,
            Unit::Deg => x.to_radians(),
        }
    }

    fn approx_user_value(self, p: f64) -> f64 {
        match self {
            Unit::Si => p,
            Unit::Mm => p / MM,
            Unit::NPerMm => p / N_PER_MM,
            Unit::NPerMm2 => p * MM / N_PER_MM,
            Unit::KnPerMm => p / KN_PER_MM,
            Unit::Kn => p / KN,
            Unit::KmH => p * 3.6,
            Unit::Deg => p.to_degrees(),
        }
    }

    /// The user value that converts back to exactly `p`, the shortest such if several do
    /// (searched among the neighbours of the approximate inverse); `None` when no user value
    /// near it converts to `p` (an SI value that no scenario file produces).
    fn exact_user_value(self, p: f64) -> Option<f64> {
        let x0 = self.approx_user_value(p);
        if !x0.is_finite() {
            return (self.to_si(x0) == p).then_some(x0);
        }
        let mut best: Option<(usize, f64)> = None;
        let mut consider = |x: f64| {
            if self.to_si(x) == p {
                let len = format!("{x:?}").len();
                if best.is_none_or(|(l, _)| len < l) {
                    best = Some((len, x));
                }
            }
        };
        consider(x0);
        let (mut up, mut down) = (x0, x0);
        for _ in 0..16 {
            up = up.next_up();
            down = down.next_down();
            consider(up);
            consider(down);
        }
        best.map(|(_, x)| x)
    }

    /// `p` in user units: exact when a user value gives `p`, else the nearest.
    fn user_value(self, p: f64) -> f64 {
        self.exact_user_value(p)
            .unwrap_or_else(|| self.approx_user_value(p))
    }
}

/// A number as TOML writes it (shortest text that reads back to the same f64).
fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:?}")
    }
}

fn user(unit: Unit, p: f64) -> String {
    num(unit.user_value(p))
}

fn user_array(unit: Unit, p: &[f64]) -> String {
    let items: Vec<String> = p.iter().map(|&x| user(unit, x)).collect();
    format!("[{}]", items.join(", "))
}

// ------------------------------------------------------------------------------------------
// The file, as serde reads it

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Doc {
    vehicle: Option<VehicleIn>,
    module: Option<ModuleIn>,
    tire: Option<TireIn>,
    bushings: Option<BushingsIn>,
    event: Option<EventIn>,
    kc: Option<KcIn>,
    design: Option<DesignIn>,
}

/// A TOML array of exactly `N` numbers (serde's own `[f64; N]` would ignore extra items).
struct Arr<const N: usize>([f64; N]);

impl<'de, const N: usize> Deserialize<'de> for Arr<N> {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let items = Vec::<f64>::deserialize(d)?;
        let expected = format!("an array of {N} numbers");
        <[f64; N]>::try_from(items.as_slice())
            .map(Arr)
            .map_err(|_| serde::de::Error::invalid_length(items.len(), &expected.as_str()))
    }
}

type P3 = Option<Arr<3>>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct VehicleIn {
    a1_mm: P3,
    a2_mm: P3,
    a3_mm: P3,
    a4_mm: P3,
    a5_mm: P3,
    a6_mm: P3,
    b1_mm: P3,
    b2_mm: P3,
    b3_mm: P3,
    b4_mm: P3,
    b5_mm: P3,
    c1_mm: P3,
    bcg_mm: P3,
    sprung_mass_kg: Option<f64>,
    wheel_mass_kg: Option<f64>,
    carrier_mass_kg: Option<f64>,
    rod_masses_kg: Option<Arr<5>>,
    wheel_inertia_xx_zz_kg_m2: Option<f64>,
    wheel_inertia_yy_kg_m2: Option<f64>,
    carrier_inertia_kg_m2: Option<InertiaIn>,
    moment_arm_mm: Option<f64>,
    pneumatic_trail_mm: Option<f64>,
    gravity_m_s2: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InertiaIn {
    xx: Option<f64>,
    yy: Option<f64>,
    zz: Option<f64>,
    xy: Option<f64>,
    xz: Option<f64>,
    yz: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModuleIn {
    coil_rate_n_per_mm: Option<f64>,
    bumper_gap_mm: Option<f64>,
    bumper_k1_n_per_mm: Option<f64>,
    bumper_k2_n_per_mm2: Option<f64>,
    rebound_gap_mm: Option<f64>,
    rebound_rate_n_per_mm: Option<f64>,
    top_mount_rate_n_per_mm: Option<f64>,
    damper_extension: Option<DamperIn>,
    damper_compression: Option<DamperIn>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DamperIn {
    knee_m_s: Option<f64>,
    low_n_s_per_m: Option<f64>,
    high_n_s_per_m: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TireIn {
    unloaded_radius_mm: Option<f64>,
    ray_half_angle_deg: Option<f64>,
    ray_count: Option<usize>,
    interradial_ratio: Option<f64>,
    damping_s: Option<f64>,
    vertical_rate_n_per_mm: Option<f64>,
    calibration_step_mm: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BushingsIn {
    loss_factor_s: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EventIn {
    speed_km_h: Option<f64>,
    bump_height_mm: Option<f64>,
    bump_base_mm: Option<f64>,
    lead_mm: Option<f64>,
    step_s: Option<f64>,
    duration_s: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct KcIn {
    load_kn: Option<f64>,
    r1_range_deg: Option<Arr<2>>,
    r1_target_deg: Option<f64>,
    r2_range_deg: Option<Arr<2>>,
    r2_target_deg: Option<f64>,
    r3_range_deg: Option<Arr<2>>,
    r3_target_deg: Option<f64>,
    r5_range_deg: Option<Arr<2>>,
    r5_target_deg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DesignIn {
    baseline_kn_per_mm: Option<Arr<5>>,
    bounds_kn_per_mm: Option<Arr<2>>,
}

// ------------------------------------------------------------------------------------------
// Applying the file to the defaults

fn set(dst: &mut f64, src: Option<f64>, unit: Unit) {
    if let Some(x) = src {
        *dst = unit.to_si(x);
    }
}

fn set_n<const N: usize>(dst: &mut [f64; N], src: Option<Arr<N>>, unit: Unit) {
    if let Some(Arr(x)) = src {
        *dst = x.map(|c| unit.to_si(c));
    }
}

fn set_damper(dst: &mut DamperBranch, src: Option<DamperIn>) {
    if let Some(d) = src {
        set(&mut dst.knee, d.knee_m_s, Unit::Si);
        set(&mut dst.low, d.low_n_s_per_m, Unit::Si);
        set(&mut dst.high, d.high_n_s_per_m, Unit::Si);
    }
}

/// Range and target of a criterion; a new range without a target moves the target to its middle.
fn set_criterion(dst: &mut Criterion, range: Option<Arr<2>>, target: Option<f64>) {
    if let Some(Arr([lo, hi])) = range {
        let (lo, hi) = (lo.to_radians(), hi.to_radians());
        dst.range = [lo, hi];
        dst.target = 0.5 * (lo + hi);
    }
    set(&mut dst.target, target, Unit::Deg);
}

/// The file applied to the defaults, and the violations found in the event timing (which only
/// the file's `duration_s` and `step_s` can express).
fn apply(doc: Doc) -> (Params, Vec<Violation>) {
    let mut p = Params::default();
    let mut bad = Vec::new();
    if let Some(v) = doc.vehicle {
        let q = &mut p.vehicle;
        let body = [v.a1_mm, v.a2_mm, v.a3_mm, v.a4_mm, v.a5_mm, v.a6_mm];
        let carrier = [v.b1_mm, v.b2_mm, v.b3_mm, v.b4_mm, v.b5_mm, v.c1_mm];
        for (dst, src) in q.body_points.iter_mut().zip(body) {
            set_n(dst, src, Unit::Mm);
        }
        for (dst, src) in q.carrier_points.iter_mut().zip(carrier) {
            set_n(dst, src, Unit::Mm);
        }
        set_n(&mut q.carrier_cg, v.bcg_mm, Unit::Mm);
        set(&mut q.sprung_mass, v.sprung_mass_kg, Unit::Si);
        set(&mut q.wheel_mass, v.wheel_mass_kg, Unit::Si);
        set(&mut q.carrier_mass, v.carrier_mass_kg, Unit::Si);
        set_n(&mut q.rod_masses, v.rod_masses_kg, Unit::Si);
        set(
            &mut q.wheel_inertia_xx_zz,
            v.wheel_inertia_xx_zz_kg_m2,
            Unit::Si,
        );
        set(&mut q.wheel_inertia_yy, v.wheel_inertia_yy_kg_m2, Unit::Si);
        if let Some(i) = v.carrier_inertia_kg_m2 {
            let parts = [i.xx, i.yy, i.zz, i.xy, i.xz, i.yz];
            for (dst, src) in q.carrier_inertia.iter_mut().zip(parts) {
                set(dst, src, Unit::Si);
            }
        }
        set(&mut q.moment_arm, v.moment_arm_mm, Unit::Mm);
        set(&mut q.pneumatic_trail, v.pneumatic_trail_mm, Unit::Mm);
        set(&mut q.gravity, v.gravity_m_s2, Unit::Si);
    }
    if let Some(m) = doc.module {
        let q = &mut p.module;
        set(&mut q.coil_rate, m.coil_rate_n_per_mm, Unit::NPerMm);
        set(&mut q.bumper_gap, m.bumper_gap_mm, Unit::Mm);
        set(&mut q.bumper_k1, m.bumper_k1_n_per_mm, Unit::NPerMm);
        set(&mut q.bumper_k2, m.bumper_k2_n_per_mm2, Unit::NPerMm2);
        set(&mut q.rebound_gap, m.rebound_gap_mm, Unit::Mm);
        set(&mut q.rebound_rate, m.rebound_rate_n_per_mm, Unit::NPerMm);
        set(
            &mut q.top_mount_rate,
            m.top_mount_rate_n_per_mm,
            Unit::NPerMm,
        );
        set_damper(&mut q.damper_extension, m.damper_extension);
        set_damper(&mut q.damper_compression, m.damper_compression);
    }
    if let Some(t) = doc.tire {
        let q = &mut p.tire;
        set(&mut q.unloaded_radius, t.unloaded_radius_mm, Unit::Mm);
        set(&mut q.ray_half_angle, t.ray_half_angle_deg, Unit::Deg);
        if let Some(n) = t.ray_count {
            q.ray_count = n;
        }
        set(&mut q.interradial_ratio, t.interradial_ratio, Unit::Si);
        set(&mut q.damping, t.damping_s, Unit::Si);
        set(&mut q.vertical_rate, t.vertical_rate_n_per_mm, Unit::NPerMm);
        set(&mut q.calibration_step, t.calibration_step_mm, Unit::Mm);
    }
    if let Some(b) = doc.bushings {
        set(&mut p.bushings.loss_factor, b.loss_factor_s, Unit::Si);
    }
    if let Some(e) = doc.event {
        let q = &mut p.event;
        set(&mut q.speed, e.speed_km_h, Unit::KmH);
        set(&mut q.bump_height, e.bump_height_mm, Unit::Mm);
        set(&mut q.bump_base, e.bump_base_mm, Unit::Mm);
        set(&mut q.lead, e.lead_mm, Unit::Mm);
        if e.step_s.is_some() || e.duration_s.is_some() {
            let duration = e.duration_s.unwrap_or(q.duration());
            set(&mut q.step, e.step_s, Unit::Si);
            let mut fail = |keys: &[&str], value: String, rule: String| {
                bad.push(Violation {
                    field: format!("[event] {}", keys.join(", ")),
                    value,
                    rule,
                    location: None,
                    section: "event",
                    keys: keys.iter().map(|k| k.to_string()).collect(),
                })
            };
            if !duration.is_finite() {
                fail(
                    &["duration_s"],
                    num(duration),
                    "must be a finite number".into(),
                );
            } else if duration <= 0.0 {
                fail(&["duration_s"], num(duration), "must be > 0".into());
            } else if q.step.is_finite() && q.step > 0.0 {
                // (a bad step_s is reported by `validate` under its own name)
                match steps_of(duration, q.step) {
                    Ok(n) => q.steps = n,
                    Err(rule) => fail(
                        &["duration_s", "step_s"],
                        format!("{}, {}", num(duration), num(q.step)),
                        rule,
                    ),
                }
            }
        }
    }
    if let Some(k) = doc.kc {
        let q = &mut p.kc;
        set(&mut q.load, k.load_kn, Unit::Kn);
        set_criterion(&mut q.r1, k.r1_range_deg, k.r1_target_deg);
        set_criterion(&mut q.r2, k.r2_range_deg, k.r2_target_deg);
        set_criterion(&mut q.r3, k.r3_range_deg, k.r3_target_deg);
        set_criterion(&mut q.r5, k.r5_range_deg, k.r5_target_deg);
    }
    if let Some(d) = doc.design {
        set_n(&mut p.design.baseline, d.baseline_kn_per_mm, Unit::KnPerMm);
        set_n(&mut p.design.bounds, d.bounds_kn_per_mm, Unit::KnPerMm);
    }
    (p, bad)
}

/// Number of steps of an event of `duration` at `step` (both positive and finite), or the rule
/// that the pair breaks.
fn steps_of(duration: f64, step: f64) -> Result<u32, String> {
    let ratio = duration / step;
    let n = ratio.round();
    if !ratio.is_finite() || (ratio - n).abs() > STEP_TOLERANCE * ratio {
        return Err(format!(
            "duration_s must be a whole number of step_s (duration_s / step_s = {ratio}, to \
             {STEP_TOLERANCE:e} relative)"
        ));
    }
    if n < 1.0 {
        return Err("duration_s must be at least one step_s".into());
    }
    if n > MAX_STEPS {
        return Err(format!("{n} steps: at most {MAX_STEPS} steps per event"));
    }
    Ok(n as u32)
}

// ------------------------------------------------------------------------------------------
// Reading

/// Reads and parses a scenario file; errors name the path.
pub fn load(path: &Path) -> Result<Params, ScenarioError> {
    let origin = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: origin.clone(),
        source,
    })?;
    parse(&text, &origin)
}

/// Parses a scenario from `text`; `origin` (the file name) heads every message.
pub fn parse(text: &str, origin: &str) -> Result<Params, ScenarioError> {
    let tree = DeTable::parse(text).map_err(|e| ScenarioError::Syntax {
        origin: origin.into(),
        location: e.span().map(|s| line_column(text, s.start)),
        message: e.message().to_string(),
    })?;
    let tree = tree.get_ref();
    let doc: Doc = toml::from_str(text).map_err(|e| serde_error(&e, text, tree, origin))?;
    let (p, mut bad) = apply(doc);
    if let Err(ScenarioError::Invalid { violations, .. }) = validate(&p, origin) {
        bad.extend(violations);
    }
    if bad.is_empty() {
        return Ok(p);
    }
    for v in &mut bad {
        v.location = v
            .keys
            .iter()
            .find_map(|k| key_span(tree, v.section, k))
            .map(|start| line_column(text, start));
        if v.location.is_none() {
            v.value.push_str(" (default, not set in the file)");
        }
    }
    Err(ScenarioError::Invalid {
        origin: origin.into(),
        violations: bad,
    })
}

/// 1-based line and column (in characters) of byte offset `pos` of `text`.
fn line_column(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = &text[..text.floor_char_boundary(pos)];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}

/// One step of the path from the document root to a value.
enum Seg {
    Key(String),
    Index(usize),
}

/// Path to the innermost key or value whose span holds byte `pos`.
fn locate_in_table(table: &DeTable<'_>, pos: usize) -> Option<Vec<Seg>> {
    for (key, value) in table.iter() {
        let head = Seg::Key(key.get_ref().to_string());
        if key.span().contains(&pos) {
            return Some(vec![head]);
        }
        let inner = locate_in_value(value.get_ref(), pos);
        if inner.is_some() || value.span().contains(&pos) {
            let mut path = vec![head];
            path.extend(inner.unwrap_or_default());
            return Some(path);
        }
    }
    None
}

fn locate_in_value(value: &DeValue<'_>, pos: usize) -> Option<Vec<Seg>> {
    match value {
        DeValue::Table(t) => locate_in_table(t, pos),
        DeValue::Array(a) => a.iter().enumerate().find_map(|(i, item)| {
            let inner = locate_in_value(item.get_ref(), pos);
            (inner.is_some() || item.span().contains(&pos)).then(|| {
                let mut path = vec![Seg::Index(i)];
                path.extend(inner.unwrap_or_default());
                path
            })
        }),
        _ => None,
    }
}

/// `[section] key.sub[2]` for a path from the root.
fn field_name(path: &[Seg]) -> String {
    let mut out = String::new();
    for (i, seg) in path.iter().enumerate() {
        match (i, seg) {
            (0, Seg::Key(k)) => out.push_str(&format!("[{k}]")),
            (1, Seg::Key(k)) => out.push_str(&format!(" {k}")),
            (_, Seg::Key(k)) => out.push_str(&format!(".{k}")),
            (_, Seg::Index(j)) => out.push_str(&format!("[{j}]")),
        }
    }
    out
}

/// Start of the key `dotted` (e.g. `carrier_inertia_kg_m2.xx`) in `[section]`, if the text has it.
fn key_span(tree: &DeTable<'_>, section: &str, dotted: &str) -> Option<usize> {
    let mut table = tree.get(section)?.get_ref().as_table()?;
    let mut parts = dotted.split('.').peekable();
    while let Some(part) = parts.next() {
        let (key, value) = table.get_key_value(part)?;
        if parts.peek().is_none() {
            return Some(key.span().start);
        }
        table = value.get_ref().as_table()?;
    }
    None
}

fn serde_error(e: &toml::de::Error, text: &str, tree: &DeTable<'_>, origin: &str) -> ScenarioError {
    let pos = e.span().map(|s| s.start);
    let location = pos.map(|p| line_column(text, p));
    let path = pos
        .and_then(|p| locate_in_table(tree, p))
        .unwrap_or_default();
    let mut message = e.message().to_string();
    // serde names the internal struct of a section (`expected struct VehicleIn`).
    if let Some(i) = message.find("expected struct ") {
        message.replace_range(i.., "expected a table");
    }
    let unknown = message
        .strip_prefix("unknown field `")
        .and_then(|rest| rest.split_once('`'))
        .map(|(name, rest)| {
            let expected = rest.trim_start_matches(',').trim_start();
            (name.to_string(), expected.to_string())
        });
    match unknown {
        Some((name, _)) if path.len() <= 1 => {
            let is_table = tree
                .get(name.as_str())
                .is_some_and(|v| v.get_ref().is_table());
            if is_table {
                ScenarioError::UnknownSection {
                    origin: origin.into(),
                    location,
                    name,
                }
            } else {
                ScenarioError::Type {
                    origin: origin.into(),
                    location,
                    field: format!("`{name}`"),
                    message: format!(
                        "a top-level key is not allowed: every field belongs in one of {}",
                        SECTIONS.map(|s| format!("[{s}]")).join(", ")
                    ),
                }
            }
        }
        Some((name, expected)) => ScenarioError::UnknownField {
            origin: origin.into(),
            location,
            table: field_name(&path[..path.len() - 1]),
            name,
            expected,
        },
        None => ScenarioError::Type {
            origin: origin.into(),
            location,
            field: if path.is_empty() {
                "(document)".into()
            } else {
                field_name(&path)
            },
            message,
        },
    }
}

// ------------------------------------------------------------------------------------------
// Validation

/// What a number must satisfy (besides being finite).
#[derive(Clone, Copy)]
enum Rule {
    Finite,
    Positive,
    NonNegative,
}

/// Collects the violations of one section at a time.
struct Checker {
    section: &'static str,
    out: Vec<Violation>,
}

impl Checker {
    fn fail(&mut self, keys: &[&str], value: String, rule: String) {
        self.out.push(Violation {
            field: format!("[{}] {}", self.section, keys.join(", ")),
            value,
            rule,
            location: None,
            section: self.section,
            keys: keys.iter().map(|k| k.to_string()).collect(),
        });
    }

    /// Checks a scalar; true when it is finite and keeps `rule`.
    fn num(&mut self, key: &str, si: f64, unit: Unit, rule: Rule) -> bool {
        let (ok, text) = match rule {
            _ if !si.is_finite() => (false, "must be a finite number"),
            Rule::Finite => (true, ""),
            Rule::Positive => (si > 0.0, "must be > 0"),
            Rule::NonNegative => (si >= 0.0, "must be >= 0"),
        };
        if !ok {
            self.fail(&[key], user(unit, si), text.into());
        }
        ok
    }

    /// Checks each component of an array; true when all are finite and keep `rule`.
    fn array(&mut self, key: &str, si: &[f64], unit: Unit, rule: Rule) -> bool {
        let all = |f: fn(f64) -> bool| si.iter().all(|&x| f(x));
        let (ok, text) = match rule {
            _ if !all(f64::is_finite) => (false, "every component must be a finite number"),
            Rule::Finite => (true, ""),
            Rule::Positive => (all(|x| x > 0.0), "every component must be > 0"),
            Rule::NonNegative => (all(|x| x >= 0.0), "every component must be >= 0"),
        };
        if !ok {
            self.fail(&[key], user_array(unit, si), text.into());
        }
        ok
    }

    fn damper(&mut self, key: &str, d: &DamperBranch) {
        let f = |k: &str| format!("{key}.{k}");
        self.num(&f("knee_m_s"), d.knee, Unit::Si, Rule::Positive);
        self.num(&f("low_n_s_per_m"), d.low, Unit::Si, Rule::Positive);
        self.num(&f("high_n_s_per_m"), d.high, Unit::Si, Rule::Positive);
    }

    fn criterion(&mut self, name: &str, c: &Criterion) {
        let range = format!("{name}_range_deg");
        if self.array(&range, &c.range, Unit::Deg, Rule::Finite) && c.range[0] >= c.range[1] {
            let value = user_array(Unit::Deg, &c.range);
            self.fail(&[&range], value, "must be [lo, hi] with lo < hi".into());
        }
        self.num(
            &format!("{name}_target_deg"),
            c.target,
            Unit::Deg,
            Rule::Finite,
        );
    }
}

/// Leading principal minors of the carrier's inertia tensor about its cg (Sylvester).
fn inertia_positive_definite(i: &[f64; 6]) -> bool {
    let [xx, yy, zz, xy, xz, yz] = *i;
    // [[xx,-xy,-xz],[-xy,yy,-yz],[-xz,-yz,zz]]
    let m2 = xx * yy - xy * xy;
    let det = xx * (yy * zz - yz * yz) - xy * (xy * zz + yz * xz) - xz * (xy * yz + yy * xz);
    xx > 0.0 && m2 > 0.0 && det > 0.0
}

fn inertia_text(i: &[f64; 6]) -> String {
    format!(
        "{{ xx = {}, yy = {}, zz = {}, xy = {}, xz = {}, yz = {} }}",
        num(i[0]),
        num(i[1]),
        num(i[2]),
        num(i[3]),
        num(i[4]),
        num(i[5])
    )
}

/// Checks every value of `p` against its rule; the error lists all violations, each naming the
/// field as written in TOML, its value in user units and the rule.
pub fn validate(p: &Params, origin: &str) -> Result<(), ScenarioError> {
    use Rule::{Finite, NonNegative, Positive};
    use Unit::{Deg, KmH, Kn, KnPerMm, Mm, NPerMm, NPerMm2, Si};
    let mut c = Checker {
        section: "vehicle",
        out: Vec::new(),
    };

    let v = &p.vehicle;
    let body_keys = ["a1_mm", "a2_mm", "a3_mm", "a4_mm", "a5_mm", "a6_mm"];
    let carrier_keys = ["b1_mm", "b2_mm", "b3_mm", "b4_mm", "b5_mm", "c1_mm"];
    for j in 0..6 {
        let (a, b) = (&v.body_points[j], &v.carrier_points[j]);
        let a_ok = c.array(body_keys[j], a, Mm, Finite);
        let b_ok = c.array(carrier_keys[j], b, Mm, Finite);
        let length = (0..3).map(|i| (a[i] - b[i]).powi(2)).sum::<f64>().sqrt();
        if a_ok && b_ok && length < MIN_ELEMENT_LENGTH {
            c.fail(
                &[body_keys[j], carrier_keys[j]],
                format!("{}, {}", user_array(Mm, a), user_array(Mm, b)),
                format!(
                    "the two ends of element {} must not coincide (at least {} mm apart)",
                    j + 1,
                    num(MIN_ELEMENT_LENGTH / MM)
                ),
            );
        }
    }
    c.array("bcg_mm", &v.carrier_cg, Mm, Finite);
    c.num("sprung_mass_kg", v.sprung_mass, Si, Positive);
    c.num("wheel_mass_kg", v.wheel_mass, Si, Positive);
    c.num("carrier_mass_kg", v.carrier_mass, Si, Positive);
    c.array("rod_masses_kg", &v.rod_masses, Si, NonNegative);
    c.num(
        "wheel_inertia_xx_zz_kg_m2",
        v.wheel_inertia_xx_zz,
        Si,
        NonNegative,
    );
    c.num(
        "wheel_inertia_yy_kg_m2",
        v.wheel_inertia_yy,
        Si,
        NonNegative,
    );
    let mut inertia_finite = true;
    for (k, &x) in ["xx", "yy", "zz", "xy", "xz", "yz"]
        .iter()
        .zip(&v.carrier_inertia)
    {
        inertia_finite &= c.num(&format!("carrier_inertia_kg_m2.{k}"), x, Si, Finite);
    }
    if inertia_finite && !inertia_positive_definite(&v.carrier_inertia) {
        c.fail(
            &["carrier_inertia_kg_m2"],
            inertia_text(&v.carrier_inertia),
            "the tensor [[xx,-xy,-xz],[-xy,yy,-yz],[-xz,-yz,zz]] must be positive definite".into(),
        );
    }
    c.num("moment_arm_mm", v.moment_arm, Mm, Finite);
    c.num("pneumatic_trail_mm", v.pneumatic_trail, Mm, Finite);
    c.num("gravity_m_s2", v.gravity, Si, NonNegative);

    c.section = "module";
    let m = &p.module;
    c.num("coil_rate_n_per_mm", m.coil_rate, NPerMm, NonNegative);
    c.num("bumper_gap_mm", m.bumper_gap, Mm, NonNegative);
    c.num("bumper_k1_n_per_mm", m.bumper_k1, NPerMm, NonNegative);
    c.num("bumper_k2_n_per_mm2", m.bumper_k2, NPerMm2, NonNegative);
    c.num("rebound_gap_mm", m.rebound_gap, Mm, NonNegative);
    c.num("rebound_rate_n_per_mm", m.rebound_rate, NPerMm, NonNegative);
    c.num(
        "top_mount_rate_n_per_mm",
        m.top_mount_rate,
        NPerMm,
        NonNegative,
    );
    c.damper("damper_extension", &m.damper_extension);
    c.damper("damper_compression", &m.damper_compression);

    c.section = "tire";
    let t = &p.tire;
    c.num("unloaded_radius_mm", t.unloaded_radius, Mm, Positive);
    let half = t.ray_half_angle;
    // Compared in radians: 80 deg converted as the file converts it is allowed.
    if c.num("ray_half_angle_deg", half, Deg, Positive) && half > 80f64.to_radians() {
        c.fail(
            &["ray_half_angle_deg"],
            user(Deg, half),
            "must be in (0, 80]".into(),
        );
    }
    let n = t.ray_count;
    if n.is_multiple_of(2) || !(3..=255).contains(&n) {
        c.fail(
            &["ray_count"],
            n.to_string(),
            "must be odd and in 3..=255".into(),
        );
    }
    c.num("interradial_ratio", t.interradial_ratio, Si, NonNegative);
    c.num("damping_s", t.damping, Si, NonNegative);
    c.num("vertical_rate_n_per_mm", t.vertical_rate, NPerMm, Positive);
    c.num("calibration_step_mm", t.calibration_step, Mm, Positive);

    c.section = "bushings";
    c.num("loss_factor_s", p.bushings.loss_factor, Si, NonNegative);

    c.section = "event";
    let e = &p.event;
    c.num("speed_km_h", e.speed, KmH, Positive);
    c.num("bump_height_mm", e.bump_height, Mm, NonNegative);
    c.num("bump_base_mm", e.bump_base, Mm, Positive);
    c.num("lead_mm", e.lead, Mm, NonNegative);
    let step_ok = c.num("step_s", e.step, Si, Positive);
    if step_ok && (e.steps == 0 || f64::from(e.steps) > MAX_STEPS) {
        c.fail(
            &["duration_s", "step_s"],
            format!("{} steps", e.steps),
            format!("duration_s / step_s must be in 1..={MAX_STEPS}"),
        );
    }

    c.section = "kc";
    let k = &p.kc;
    c.num("load_kn", k.load, Kn, Positive);
    c.criterion("r1", &k.r1);
    c.criterion("r2", &k.r2);
    c.criterion("r3", &k.r3);
    c.criterion("r5", &k.r5);

    c.section = "design";
    let d = &p.design;
    let [lo, hi] = d.bounds;
    let bounds_ok = c.array("bounds_kn_per_mm", &d.bounds, KnPerMm, Positive);
    if bounds_ok && lo >= hi {
        let value = user_array(KnPerMm, &d.bounds);
        c.fail(
            &["bounds_kn_per_mm"],
            value,
            "must be [lo, hi] with 0 < lo < hi".into(),
        );
    }
    let baseline_ok = c.array("baseline_kn_per_mm", &d.baseline, KnPerMm, Positive);
    if baseline_ok && bounds_ok {
        for (i, &ki) in d.baseline.iter().enumerate() {
            if !d.contains(ki) {
                c.fail(
                    &["baseline_kn_per_mm"],
                    user_array(KnPerMm, &d.baseline),
                    format!(
                        "k{} = {} must lie within bounds_kn_per_mm {}",
                        i + 1,
                        user(KnPerMm, ki),
                        user_array(KnPerMm, &d.bounds)
                    ),
                );
            }
        }
    }

    if c.out.is_empty() {
        Ok(())
    } else {
        Err(ScenarioError::Invalid {
            origin: origin.into(),
            violations: c.out,
        })
    }
}

// ------------------------------------------------------------------------------------------
// Writing

/// Text of a scenario file, line by line.
struct Writer(String);

impl Writer {
    fn line(&mut self, line: &str) {
        self.0.push_str(line);
        self.0.push('\n');
    }

    fn section(&mut self, name: &str) {
        self.line(&format!("\n[{name}]"));
    }

    fn kv(&mut self, key: &str, value: String) {
        self.line(&format!("{key} = {value}"));
    }
}

/// The scenario file of `p`: every field, in user units and the layout of the format, such
/// that `parse(&to_toml(p), ..) == p` for every `p` that a scenario file can express (not
/// `limits`, which the format does not carry).
pub fn to_toml(p: &Params) -> String {
    use Unit::{Deg, KmH, Kn, KnPerMm, Mm, NPerMm, NPerMm2, Si};
    let mut w = Writer(String::from(
        "# silentblock scenario (user units: mm, kg, N/mm, kN/mm, km/h, deg, s)\n",
    ));
    let damper = |d: &DamperBranch| {
        format!(
            "{{ knee_m_s = {}, low_n_s_per_m = {}, high_n_s_per_m = {} }}",
            num(d.knee),
            num(d.low),
            num(d.high)
        )
    };

    let v = &p.vehicle;
    w.section("vehicle");
    for (j, pt) in v.body_points.iter().enumerate() {
        w.kv(&format!("a{}_mm", j + 1), user_array(Mm, pt));
    }
    for (j, pt) in v.carrier_points.iter().enumerate() {
        let key = if j < 5 {
            format!("b{}_mm", j + 1)
        } else {
            "c1_mm".into()
        };
        w.kv(&key, user_array(Mm, pt));
    }
    w.kv("bcg_mm", user_array(Mm, &v.carrier_cg));
    w.kv("sprung_mass_kg", num(v.sprung_mass));
    w.kv("wheel_mass_kg", num(v.wheel_mass));
    w.kv("carrier_mass_kg", num(v.carrier_mass));
    w.kv("rod_masses_kg", user_array(Si, &v.rod_masses));
    w.kv("wheel_inertia_xx_zz_kg_m2", num(v.wheel_inertia_xx_zz));
    w.kv("wheel_inertia_yy_kg_m2", num(v.wheel_inertia_yy));
    w.kv("carrier_inertia_kg_m2", inertia_text(&v.carrier_inertia));
    w.kv("moment_arm_mm", user(Mm, v.moment_arm));
    w.kv("pneumatic_trail_mm", user(Mm, v.pneumatic_trail));
    w.kv("gravity_m_s2", num(v.gravity));

    let m = &p.module;
    w.section("module");
    w.kv("coil_rate_n_per_mm", user(NPerMm, m.coil_rate));
    w.kv("bumper_gap_mm", user(Mm, m.bumper_gap));
    w.kv("bumper_k1_n_per_mm", user(NPerMm, m.bumper_k1));
    w.kv("bumper_k2_n_per_mm2", user(NPerMm2, m.bumper_k2));
    w.kv("rebound_gap_mm", user(Mm, m.rebound_gap));
    w.kv("rebound_rate_n_per_mm", user(NPerMm, m.rebound_rate));
    w.kv("top_mount_rate_n_per_mm", user(NPerMm, m.top_mount_rate));
    w.kv("damper_extension", damper(&m.damper_extension));
    w.kv("damper_compression", damper(&m.damper_compression));

    let t = &p.tire;
    w.section("tire");
    w.kv("unloaded_radius_mm", user(Mm, t.unloaded_radius));
    w.kv("ray_half_angle_deg", user(Deg, t.ray_half_angle));
    w.kv("ray_count", t.ray_count.to_string());
    w.kv("interradial_ratio", num(t.interradial_ratio));
    w.kv("damping_s", num(t.damping));
    w.kv("vertical_rate_n_per_mm", user(NPerMm, t.vertical_rate));
    w.kv("calibration_step_mm", user(Mm, t.calibration_step));

    w.section("bushings");
    w.kv("loss_factor_s", num(p.bushings.loss_factor));

    let e = &p.event;
    w.section("event");
    w.kv("speed_km_h", user(KmH, e.speed));
    w.kv("bump_height_mm", user(Mm, e.bump_height));
    w.kv("bump_base_mm", user(Mm, e.bump_base));
    w.kv("lead_mm", user(Mm, e.lead));
    w.kv("step_s", num(e.step));
    w.kv("duration_s", num(e.duration()));

    let k = &p.kc;
    w.section("kc");
    w.kv("load_kn", user(Kn, k.load));
    for (name, c) in [("r1", &k.r1), ("r2", &k.r2), ("r3", &k.r3), ("r5", &k.r5)] {
        w.kv(&format!("{name}_range_deg"), user_array(Deg, &c.range));
        let key = format!("{name}_target_deg");
        let mid = 0.5 * (c.range[0] + c.range[1]);
        if Deg.exact_user_value(c.target).is_none() && c.target == mid {
            // No degree value converts to exactly this middle; leaving the key out gives it.
            let mid = user(Deg, mid);
            w.line(&format!("# {key} = {mid} (the middle of the range)"));
        } else {
            w.kv(&key, user(Deg, c.target));
        }
    }

    let d = &p.design;
    w.section("design");
    w.kv("baseline_kn_per_mm", user_array(KnPerMm, &d.baseline));
    w.kv("bounds_kn_per_mm", user_array(KnPerMm, &d.bounds));
    w.0
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: &str = include_str!("../sweeps/paper.toml");

    /// The message of a text that must be rejected.
    fn err(text: &str) -> String {
        match parse(text, "x.toml") {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e.to_string(),
        }
    }

    fn assert_has(message: &str, parts: &[&str]) {
        for part in parts {
            assert!(message.contains(part), "`{part}` not in: {message}");
        }
    }

    #[test]
    fn paper_is_default() {
        // Bit-exact: every conversion is written as in the Default impls of params.rs.
        assert_eq!(parse(PAPER, "paper.toml").unwrap(), Params::default());
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/paper.toml");
        assert_eq!(load(&path).unwrap(), Params::default());
    }

    #[test]
    fn paper_sets_every_field() {
        // Every key that to_toml writes is in paper.toml (so it spells the whole case out).
        let tree = DeTable::parse(PAPER).unwrap();
        let written = to_toml(&Params::default());
        let mut section = "";
        for line in written.lines() {
            if let Some(name) = line.strip_prefix('[') {
                section = SECTIONS[SECTIONS
                    .iter()
                    .position(|s| name == format!("{s}]"))
                    .unwrap()];
            } else if let Some((key, _)) = line.split_once(" = ") {
                assert!(
                    key_span(tree.get_ref(), section, key).is_some(),
                    "[{section}] {key} missing from paper.toml"
                );
            }
        }
    }

    #[test]
    fn empty_is_default() {
        assert_eq!(parse("", "x.toml").unwrap(), Params::default());
        let only_headers = "# nothing\n[vehicle]\n[module]\n[tire]\n[kc]\n[design]\n";
        assert_eq!(parse(only_headers, "x.toml").unwrap(), Params::default());
        validate(&Params::default(), "default").unwrap();
    }

    #[test]
    fn round_trip_default() {
        let text = to_toml(&Params::default());
        assert_eq!(parse(&text, "out.toml").unwrap(), Params::default());
    }

    #[test]
    fn round_trip_overrides() {
        // Awkward user values, read from a file and written back.
        let text = "\
[vehicle]
a1_mm = [-103.25, -490.6000001, 0.1]
bcg_mm = [1e-3, 0.30000000000000004, -7]
rod_masses_kg = [0, 3.3, 1.7, 1, 1]
carrier_inertia_kg_m2 = { xy = -0.02 }
moment_arm_mm = 333.3333333333333
[module]
coil_rate_n_per_mm = 27.7
bumper_k2_n_per_mm2 = 13.37
damper_compression = { knee_m_s = 0.0777 }
[tire]
ray_half_angle_deg = 47.3
ray_count = 61
[event]
speed_km_h = 33.3
step_s = 5e-5
duration_s = 0.35
[kc]
load_kn = 2.5
r1_range_deg = [-0.123, 0.0456]
r3_target_deg = -0.0333
[design]
baseline_kn_per_mm = [0.2, 13.9, 1.11, 7.77, 0.14]
bounds_kn_per_mm = [0.1, 20]
";
        let p = parse(text, "in.toml").unwrap();
        assert_eq!(p.event.steps, 7000);
        assert_eq!(p.tire.ray_count, 61);
        let back = to_toml(&p);
        assert_eq!(parse(&back, "out.toml").unwrap(), p, "{back}");
    }

    #[test]
    fn round_trip_values_set_in_code() {
        // A middle of a range that no degree value converts to exactly is left to the default.
        let mut p = Params::default();
        p.kc.r2 = Criterion::mid(0.01, 0.17);
        p.module.top_mount_rate = 1234.5 * N_PER_MM;
        p.event.step = 2e-4;
        p.event.steps = 2500;
        p.design.baseline[2] = 2.0 / 3.0 * KN_PER_MM;
        let back = to_toml(&p);
        let mid = p.kc.r2.target;
        if Unit::Deg.exact_user_value(mid).is_none() {
            assert!(back.contains("# r2_target_deg"), "{back}");
        }
        assert_eq!(parse(&back, "out.toml").unwrap(), p, "{back}");
    }

    #[test]
    fn user_values_invert_exactly() {
        // For every unit, the written user value of an SI value that some user value gives
        // converts back to that SI value exactly.
        let units = [
            Unit::Si,
            Unit::Mm,
            Unit::NPerMm,
            Unit::NPerMm2,
            Unit::KnPerMm,
            Unit::Kn,
            Unit::KmH,
            Unit::Deg,
        ];
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = (state >> 11) as f64 / (1u64 << 53) as f64 * 2000.0 - 1000.0;
            for u in units {
                let p = u.to_si(x);
                let text = user(u, p);
                let y: f64 = text.parse().unwrap();
                assert_eq!(u.to_si(y), p, "{u:?} {x:?} -> {text}");
            }
        }
    }

    #[test]
    fn override_changes_only_that_field() {
        let p = parse("[module]\ncoil_rate_n_per_mm = 40", "x.toml").unwrap();
        let mut expected = Params::default();
        expected.module.coil_rate = 40e3;
        assert_eq!(p, expected);

        let p = parse("[kc]\nr5_range_deg = [-0.4, 0.2]\n", "x.toml").unwrap();
        assert_eq!(p.kc.r5.range, [(-0.4f64).to_radians(), 0.2f64.to_radians()]);
        assert_eq!(
            p.kc.r5.target,
            0.5 * ((-0.4f64).to_radians() + 0.2f64.to_radians())
        );
        assert_eq!(p.kc.r1, Params::default().kc.r1);

        let p = parse("[event]\nstep_s = 5e-5\n", "x.toml").unwrap();
        assert_eq!((p.event.step, p.event.steps), (5e-5, 20_000));
        let p = parse("[event]\nduration_s = 0.3\n", "x.toml").unwrap();
        assert_eq!((p.event.step, p.event.steps), (1e-4, 3000));
    }

    #[test]
    fn unknown_field_rejected_with_line() {
        let m = err("[tire]\nray_count = 121\n\n[module]\ncoil_rat_n_per_mm = 40\n");
        assert_has(
            &m,
            &[
                "x.toml:5:1:",
                "unknown field `coil_rat_n_per_mm` in [module]",
                "coil_rate_n_per_mm",
            ],
        );
        let m = err("[module]\ndamper_extension = { knee_m_s = 0.1, lo = 3 }\n");
        assert_has(
            &m,
            &[
                "x.toml:2:",
                "unknown field `lo` in [module] damper_extension",
            ],
        );
        let m = err("coil_rate_n_per_mm = 40\n");
        assert_has(&m, &["x.toml:1:1:", "`coil_rate_n_per_mm`", "top-level"]);
    }

    #[test]
    fn unknown_section_rejected() {
        let m = err("[module]\ncoil_rate_n_per_mm = 40\n[limits]\nextension = 1\n");
        assert_has(&m, &["x.toml:3:", "unknown section [limits]", "[vehicle]"]);
        let m = err("[vehicle.extra]\nx = 1\n");
        assert_has(&m, &["x.toml:1:", "unknown field `extra` in [vehicle]"]);
    }

    #[test]
    fn wrong_type_rejected() {
        let m = err("[tire]\nunloaded_radius_mm = \"316\"\n");
        assert_has(
            &m,
            &[
                "x.toml:2:",
                "[tire] unloaded_radius_mm",
                "invalid type: string",
            ],
        );
        let m = err("[vehicle]\nsprung_mass_kg = 450\na1_mm = [1, 2, 3, 4]\n");
        assert_has(
            &m,
            &[
                "x.toml:3:",
                "[vehicle] a1_mm",
                "invalid length 4",
                "3 numbers",
            ],
        );
        let m = err("[tire]\nray_count = 121.0\n");
        assert_has(
            &m,
            &[
                "x.toml:2:",
                "[tire] ray_count",
                "invalid type: floating point",
            ],
        );
        let m = err("[kc]\nr1_range_deg = [-0.1, \"0\"]\n");
        assert_has(&m, &["x.toml:2:", "[kc] r1_range_deg[1]"]);
        let m = err("vehicle = 3\n");
        assert_has(&m, &["x.toml:1:", "[vehicle]", "expected a table"]);
        let m = err("[module\ncoil_rate_n_per_mm = 40\n");
        assert_has(&m, &["x.toml:1:"]);
    }

    #[test]
    fn nan_and_inf_rejected_naming_the_field() {
        let m = err("[tire]\nray_count = 121\nunloaded_radius_mm = nan\n");
        assert_has(
            &m,
            &["x.toml:3:1:", "[tire] unloaded_radius_mm = nan", "finite"],
        );
        let m = err("[vehicle]\nb2_mm = [0, -inf, 0]\n");
        assert_has(
            &m,
            &[
                "x.toml:2:1:",
                "[vehicle] b2_mm = [0.0, -inf, 0.0]",
                "finite",
            ],
        );
        let m = err("[module]\ndamper_extension = { high_n_s_per_m = inf }\n");
        assert_has(
            &m,
            &[
                "x.toml:2:",
                "[module] damper_extension.high_n_s_per_m = inf",
            ],
        );
        let m = err("[event]\nduration_s = nan\n");
        assert_has(&m, &["x.toml:2:1:", "[event] duration_s = nan", "finite"]);
    }

    #[test]
    fn ray_count_rule() {
        let m = err("[tire]\nray_count = 120\n");
        assert_has(&m, &["x.toml:2:1:", "[tire] ray_count = 120", "odd"]);
        for bad in [1, 257, 0] {
            err(&format!("[tire]\nray_count = {bad}\n"));
        }
        for good in [3, 255] {
            let p = parse(&format!("[tire]\nray_count = {good}\n"), "x.toml").unwrap();
            assert_eq!(p.tire.ray_count, good);
        }
        let m = err("[tire]\nray_half_angle_deg = 80.5\n");
        assert_has(&m, &["[tire] ray_half_angle_deg = 80.5", "(0, 80]"]);
        parse("[tire]\nray_half_angle_deg = 80\n", "x.toml").unwrap();
    }

    #[test]
    fn duration_not_multiple_of_step_rejected() {
        let m = err("[event]\nstep_s = 1e-4\nduration_s = 1.00005\n");
        assert_has(&m, &["x.toml:3:1:", "duration_s", "step_s", "whole number"]);
        let m = err("[event]\nstep_s = 3e-4\n");
        assert_has(&m, &["x.toml:2:1:", "duration_s", "step_s"]);
        let m = err("[event]\nstep_s = 1e-9\nduration_s = 1\n");
        assert_has(&m, &["steps", "at most"]);
        let m = err("[event]\nstep_s = 0\n");
        assert_has(&m, &["x.toml:2:1:", "[event] step_s = 0.0", "> 0"]);
    }

    #[test]
    fn baseline_out_of_bounds_rejected() {
        let m = err("[design]\nbaseline_kn_per_mm = [5, 8, 20, 3, 1.5]\n");
        assert_has(
            &m,
            &[
                "x.toml:2:1:",
                "[design] baseline_kn_per_mm",
                "k3 = 20.0",
                "[0.14, 14.0]",
            ],
        );
        // Narrower bounds make the default baseline fall outside: named, with no line.
        let m = err("[design]\nbounds_kn_per_mm = [0.14, 6]\n");
        assert_has(
            &m,
            &[
                "x.toml: [design] baseline_kn_per_mm",
                "not set in the file",
                "k2 = 8.0",
            ],
        );
        let m = err("[design]\nbounds_kn_per_mm = [14, 0.14]\n");
        assert_has(&m, &["x.toml:2:1:", "[design] bounds_kn_per_mm", "lo < hi"]);
    }

    #[test]
    fn other_rules() {
        let m = err("[vehicle]\nwheel_mass_kg = 0\n");
        assert_has(&m, &["x.toml:2:1:", "[vehicle] wheel_mass_kg = 0.0", "> 0"]);
        let m = err("[vehicle]\nrod_masses_kg = [3, 3, -1, 1, 1]\n");
        assert_has(&m, &["[vehicle] rod_masses_kg", ">= 0"]);
        let m = err("[vehicle]\ncarrier_inertia_kg_m2 = { xy = 1 }\n");
        assert_has(
            &m,
            &[
                "x.toml:2:1:",
                "[vehicle] carrier_inertia_kg_m2",
                "positive definite",
            ],
        );
        let m = err("[vehicle]\nc1_mm = [-96.0, -52.9, 156.5]\n");
        assert_has(&m, &["x.toml:2:1:", "a6_mm, c1_mm", "coincide"]);
        let m = err("[kc]\nr2_range_deg = [0.2, 0.1]\n");
        assert_has(
            &m,
            &["x.toml:2:1:", "[kc] r2_range_deg = [0.2, 0.1]", "lo < hi"],
        );
        let m = err("[module]\ndamper_compression = { knee_m_s = 0 }\n");
        assert_has(
            &m,
            &["x.toml:2:", "[module] damper_compression.knee_m_s = 0.0"],
        );
        // Every violation is listed, one line each.
        let m = err("[tire]\nray_count = 4\ndamping_s = -1\n[kc]\nload_kn = 0\n");
        assert_eq!(m.lines().count(), 3, "{m}");
        assert_has(
            &m,
            &["x.toml:2:1:", "x.toml:3:1:", "x.toml:5:1:", "[kc] load_kn"],
        );
    }

    #[test]
    fn load_names_the_path() {
        let m = load(Path::new("no/such/scenario.toml"))
            .unwrap_err()
            .to_string();
        assert_has(&m, &["no/such/scenario.toml", "cannot read"]);
    }
}
