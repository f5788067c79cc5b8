//! A study's design factors (MODEL.md 2.1, 1.4): `[[factors]]` tables, each a number of the
//! car that becomes a design variable beside k.
//!
//! ```toml
//! [[factors]]
//! name = "a4_y"               # optional: derived from the field, vehicle.a4_mm.y -> a4_y
//! field = "vehicle.a4_mm.y"   # section.key; .x/.y/.z a joint's coordinate, [i] rod i (1..5)
//! lo = -5.0                   # in the field's unit; a joint's as an offset in mm
//! hi = 5.0
//! scale = "linear"            # or "log" (positive bounds only)
//! ```
//!
//! Which fields may be factors is the field table's (`fields.rs`, `.factor(..)`): every
//! number of `[vehicle]` and `[module]`, the tire's radius, half-angle, interradial ratio,
//! damping and vertical rate, and the bushings' loss factor and progression (one value for
//! every rod, or `[i]` for rod i).

use toml::de::{DeTable, DeValue};

use super::draft::{Draft, Field, Kind, Section};
use super::error::{ScenarioError, Violation};
use super::fields;
use super::parse::tables_of;
use super::units::{Unit, num};
use super::value::{FACTORS, describe, line_column, number};
use crate::model::params::{Factor, Place, Scale};
use crate::model::params::{MM, RODS};

/// The most factors a study may have (the design vector stays small enough for every
/// optimizer and for the kernel's record).
pub const MAX_FACTORS: usize = 64;

/// The keys of a `[[factors]]` table.
const KEYS: [&str; 5] = ["name", "field", "lo", "hi", "scale"];

/// The joints' coordinates.
const AXES: [&str; 3] = ["x", "y", "z"];

/// What a factor's `field` names.
struct Target {
    section: &'static Section,
    field: &'static Field,
    /// Which number of the field: a joint's coordinate (0..3) or a rod (0..5); None: the
    /// field's one number, or every rod's.
    index: Option<usize>,
    /// A joint coordinate, varied as an offset from the file's value.
    offset: bool,
    /// The default name: the key without its unit, then the coordinate or the rod.
    name: String,
}

/// The key of `field` without its unit's suffix, dots as underscores: `a4_mm` -> `a4`,
/// `damper_extension.knee_m_s` -> `damper_extension_knee`.
fn bare(field: &Field) -> String {
    let suffix = field.unit.suffix();
    let parts: Vec<&str> = field
        .key
        .split('.')
        .map(|p| suffix.and_then(|s| p.strip_suffix(s)).unwrap_or(p))
        .collect();
    parts.join("_")
}

/// The field that `path` (`section.key`, `.x` for a joint's coordinate, `[i]` for a rod)
/// names, or why it names none that can be a factor.
fn resolve(path: &str) -> Result<Target, String> {
    let not_factor = |what: &str| {
        format!(
            "{what}; a design factor is a number of [vehicle], [module], [tire] or [bushings] (MODEL.md 2.1), e.g. \"vehicle.a4_mm.y\", \"module.coil_rate_n_per_mm\", \"bushings.progression_mm[2]\""
        )
    };
    let Some((section_name, rest)) = path.split_once('.') else {
        return Err(not_factor("not section.key"));
    };
    let Some(section) = fields::section(section_name) else {
        return Err(not_factor(&format!("no section [{section_name}]")));
    };
    let (key, rod) = match rest.strip_suffix(']').and_then(|r| r.rsplit_once('[')) {
        Some((key, i)) => match i.parse::<usize>() {
            Ok(i) if (1..=RODS).contains(&i) => (key, Some(i - 1)),
            _ => return Err(format!("[{i}] is not a rod: rods are 1..{RODS}")),
        },
        None => (rest, None),
    };
    let find = |k: &str| section.fields.iter().find(|f| f.key == k);
    let (field, axis) = match (find(key), key.rsplit_once('.')) {
        (Some(f), _) => (f, None),
        (None, Some((stem, a))) if AXES.contains(&a) && find(stem).is_some() => (
            find(stem).expect("found"),
            AXES.iter().position(|x| *x == a),
        ),
        _ => {
            return Err(not_factor(&format!(
                "[{section_name}] has no field `{key}`"
            )));
        }
    };
    if field.factor.is_none() {
        return Err(not_factor(&format!(
            "[{section_name}] {} is not one",
            field.key
        )));
    }
    let joint = matches!(field.kind, Kind::Nums { .. }) && field.unit == Unit::Mm;
    let per_rod = matches!(field.kind, Kind::PerRod { .. })
        || (matches!(field.kind, Kind::Nums { .. }) && !joint);
    let index = match (joint, per_rod, axis, rod) {
        (true, _, Some(a), None) => Some(a),
        (true, _, _, _) => {
            return Err(format!(
                "a joint's factor names one coordinate: \"{section_name}.{}.x\", .y or .z",
                field.key
            ));
        }
        (false, true, None, r) => r,
        (false, false, None, None) => None,
        _ => {
            return Err(format!(
                "[{section_name}] {} is one number: no index",
                field.key
            ));
        }
    };
    let mut name = bare(field);
    match (axis, rod) {
        (Some(a), _) => name = format!("{name}_{}", AXES[a]),
        (None, Some(r)) => name = format!("{name}_{}", r + 1),
        _ => {}
    }
    Ok(Target {
        section,
        field,
        index,
        offset: joint,
        name,
    })
}

/// How users read a unit, after a number.
fn unit_name(u: Unit) -> &'static str {
    match u {
        Unit::One => "",
        Unit::Kg => "kg",
        Unit::S => "s",
        Unit::KgM2 => "kg m^2",
        Unit::MPerS2 => "m/s^2",
        Unit::MPerS => "m/s",
        Unit::NSPerM => "N s/m",
        Unit::Mm => "mm",
        Unit::NPerMm => "N/mm",
        Unit::NPerMm2 => "N/mm^2",
        Unit::KnPerMm => "kN/mm",
        Unit::Kn => "kN",
        Unit::KmH => "km/h",
        Unit::Deg => "deg",
    }
}

/// The scenario's value of a target in the factor's own terms (0 for an offset); None where
/// the rods' values differ and the factor names no rod, or the field is absent.
fn baseline(t: &Target, d: &Draft) -> Result<f64, String> {
    if t.offset {
        return Ok(0.0);
    }
    let mut params = d.params.clone();
    let access = t.field.factor.expect("a factor's field");
    let Some(slots) = access(&mut params) else {
        return Err(format!(
            "[{}] {} is not in the file: a factor of it needs the file to set it (progressive bushings)",
            t.section.name, t.field.key
        ));
    };
    let si = match t.index {
        Some(i) => slots[i],
        None if slots.iter().all(|x| x.to_bits() == slots[0].to_bits()) => slots[0],
        None => {
            return Err(format!(
                "the rods' values of [{}] {} differ: name one rod, e.g. \"{}.{}[1]\"",
                t.section.name, t.field.key, t.section.name, t.field.key
            ));
        }
    };
    Ok(t.field.unit.user_value(si))
}

/// One table's numbers and words as read, before the rules.
struct Entry {
    table: usize,
    name: Option<(String, usize)>,
    field: (String, usize),
    lo: (f64, usize),
    hi: (f64, usize),
    scale: Scale,
}

/// The `[[factors]]` of the file whose tree is `root`, over `main`, the draft of the rest of
/// the file; every rule broken is one violation, all of them in one error.
pub(super) fn read(
    text: &str,
    origin: &str,
    root: &DeTable<'_>,
    main: &Draft,
) -> Result<Vec<Factor>, ScenarioError> {
    let Some((array_pos, items)) = tables_of(root, FACTORS, text, origin)? else {
        return Ok(Vec::new());
    };
    let type_error = |pos: usize, field: String, message: String| ScenarioError::Type {
        origin: origin.into(),
        location: Some(line_column(text, pos)),
        field,
        message,
    };
    let mut entries = Vec::new();
    for (i, &(item_pos, t)) in items.iter().enumerate() {
        let label = format!("[[factors]] #{}", i + 1);
        for (k, _) in t.iter() {
            if !KEYS.contains(&k.get_ref().as_ref()) {
                return Err(ScenarioError::UnknownField {
                    origin: origin.into(),
                    location: Some(line_column(text, k.span().start)),
                    table: label,
                    name: k.get_ref().to_string(),
                    expected: format!(
                        "expected one of {}",
                        KEYS.map(|k| format!("`{k}`")).join(", ")
                    ),
                });
            }
        }
        let word = |key: &str| -> Result<Option<(String, usize)>, ScenarioError> {
            let Some(v) = t.get(key) else { return Ok(None) };
            match v.get_ref() {
                DeValue::String(s) => Ok(Some((s.to_string(), v.span().start))),
                other => Err(type_error(
                    v.span().start,
                    format!("{label} {key}"),
                    format!("invalid type: {}, expected a string", describe(other)),
                )),
            }
        };
        let bound = |key: &str| -> Result<(f64, usize), ScenarioError> {
            let Some(v) = t.get(key) else {
                return Err(type_error(
                    item_pos,
                    format!("{label} {key}"),
                    "missing: every factor gives lo and hi".into(),
                ));
            };
            let x = number(v.get_ref())
                .map_err(|m| type_error(v.span().start, format!("{label} {key}"), m))?;
            Ok((x, v.span().start))
        };
        let Some(field) = word("field")? else {
            return Err(type_error(
                item_pos,
                format!("{label} field"),
                "missing: every factor names its field, e.g. field = \"vehicle.a4_mm.y\"".into(),
            ));
        };
        let scale = match word("scale")? {
            None => Scale::Linear,
            Some((s, pos)) => match Scale::NAMES.iter().position(|n| *n == s) {
                Some(0) => Scale::Linear,
                Some(_) => Scale::Log,
                None => {
                    return Err(type_error(
                        pos,
                        format!("{label} scale"),
                        format!("invalid value {s:?}, expected \"linear\" or \"log\""),
                    ));
                }
            },
        };
        entries.push(Entry {
            table: item_pos,
            name: word("name")?,
            field,
            lo: bound("lo")?,
            hi: bound("hi")?,
            scale,
        });
    }
    let at = |pos: usize| Some(line_column(text, pos));
    let mut violations = Vec::new();
    let mut out: Vec<Factor> = Vec::new();
    if entries.len() > MAX_FACTORS {
        violations.push(Violation {
            field: "[[factors]]".into(),
            value: format!("{} factors", entries.len()),
            rule: format!("at most {MAX_FACTORS}"),
            location: at(array_pos),
        });
    }
    for (i, e) in entries.iter().enumerate() {
        let label = format!("[[factors]] #{}", i + 1);
        let mut bad = |key: &str, value: String, rule: String, pos: usize| {
            violations.push(Violation {
                field: format!("{label} {key}"),
                value,
                rule,
                location: at(pos),
            })
        };
        let target = match resolve(&e.field.0) {
            Ok(t) => t,
            Err(rule) => {
                bad("field", format!("{:?}", e.field.0), rule, e.field.1);
                continue;
            }
        };
        let name = e.name.clone().map_or(target.name.clone(), |(n, _)| n);
        let name_pos = e.name.as_ref().map_or(e.table, |(_, p)| *p);
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            bad(
                "name",
                format!("{name:?}"),
                "letters, digits and _ only".into(),
                name_pos,
            );
        }
        if (1..=RODS).any(|r| name == format!("k{r}")) {
            bad(
                "name",
                format!("{name:?}"),
                "k1 .. k5 are the rods' stiffnesses".into(),
                name_pos,
            );
        }
        if out.iter().any(|f| f.name == name) {
            bad(
                "name",
                format!("{name:?}"),
                "must differ from every other factor's".into(),
                name_pos,
            );
        }
        if out.iter().any(|f| f.field == e.field.0) {
            bad(
                "field",
                format!("{:?}", e.field.0),
                "named by another factor already".into(),
                e.field.1,
            );
        }
        let (lo, hi) = (e.lo.0, e.hi.0);
        if !lo.is_finite() || !hi.is_finite() {
            bad(
                "lo",
                format!("{}, hi = {}", num(lo), num(hi)),
                "finite numbers".into(),
                e.lo.1,
            );
            continue;
        }
        if lo >= hi {
            bad(
                "lo",
                format!("{}, hi = {}", num(lo), num(hi)),
                "lo < hi".into(),
                e.lo.1,
            );
        }
        if e.scale == Scale::Log && lo <= 0.0 {
            bad(
                "lo",
                num(lo),
                "a log scale needs positive bounds".into(),
                e.lo.1,
            );
        }
        let base = match baseline(&target, main) {
            Ok(b) => b,
            Err(rule) => {
                bad("field", format!("{:?}", e.field.0), rule, e.field.1);
                continue;
            }
        };
        if lo < hi && !(lo..=hi).contains(&base) {
            bad(
                "lo",
                format!("{}, hi = {}", num(lo), num(hi)),
                format!(
                    "the file's value {} {} (C0's) lies inside the bounds",
                    num(base),
                    if target.offset {
                        "mm offset"
                    } else {
                        unit_name(target.field.unit)
                    }
                ),
                e.lo.1,
            );
        }
        out.push(Factor {
            name,
            field: e.field.0.clone(),
            unit: if target.offset {
                "mm"
            } else {
                unit_name(target.field.unit)
            },
            lo,
            hi,
            scale: e.scale,
            baseline: base,
            place: Place {
                access: target.field.factor.expect("a factor's field"),
                index: target.index,
                si: if target.offset {
                    MM
                } else {
                    target.field.unit.to_si(1.0)
                },
                offset: target.offset,
            },
        });
    }
    violations.extend(joints_apart(&out, main, &entries, text));
    if violations.is_empty() {
        Ok(out)
    } else {
        Err(ScenarioError::Invalid {
            origin: origin.into(),
            violations,
        })
    }
}

/// Elements whose two ends the joints' offsets could put together: over the box of every
/// joint factor's bounds, the ends' distance along each axis can reach zero on all three.
fn joints_apart(factors: &[Factor], main: &Draft, entries: &[Entry], text: &str) -> Vec<Violation> {
    let v = &main.params.vehicle;
    // Per element, per end (0 carrier, 1 body), per axis: the offsets' range, m.
    let mut range = [[[(0.0f64, 0.0f64); 3]; 2]; 6];
    let mut named: Vec<Vec<usize>> = vec![Vec::new(); 6];
    for (i, f) in factors.iter().enumerate() {
        let (Some((j, end)), Some(axis), true) =
            (joint_end(&f.field), f.place.index, f.place.offset)
        else {
            continue;
        };
        let r = &mut range[j][end][axis];
        r.0 += f.lo * MM;
        r.1 += f.hi * MM;
        named[j].push(i);
    }
    let mut out = Vec::new();
    for j in 0..6 {
        if named[j].is_empty() {
            continue;
        }
        let meet = (0..3).all(|a| {
            let d = v.body_points[j][a] - v.carrier_points[j][a];
            let lo = d + range[j][1][a].0 - range[j][0][a].1;
            let hi = d + range[j][1][a].1 - range[j][0][a].0;
            lo <= 0.0 && hi >= 0.0
        });
        if meet {
            let i = named[j][0];
            let what = if j < RODS {
                format!("rod {}", j + 1)
            } else {
                "the module".into()
            };
            out.push(Violation {
                field: format!("[[factors]] #{} field", i + 1),
                value: format!("{:?}", factors[i].field),
                rule: format!(
                    "the joints' offsets within their bounds can put {what}'s two ends together"
                ),
                location: Some(line_column(text, entries[i].field.1)),
            });
        }
    }
    out
}

/// The element and end (0 carrier, 1 body) of a joint's field `vehicle.a4_mm.y`; None for
/// Bcg and every other field.
fn joint_end(path: &str) -> Option<(usize, usize)> {
    let key = path.strip_prefix("vehicle.")?.split('.').next()?;
    let n: usize = key.get(1..)?.strip_suffix("_mm")?.parse().ok()?;
    match (key.as_bytes()[0], n) {
        (b'a', 1..=6) => Some((n - 1, 1)),
        (b'b', 1..=5) => Some((n - 1, 0)),
        (b'c', 1) => Some((5, 0)),
        _ => None,
    }
}

/// The `[[factors]]` tables of `factors`, as a file writes them.
pub(super) fn to_toml(factors: &[Factor]) -> String {
    let mut out = String::new();
    for f in factors {
        out.push_str(&format!(
            "\n[[factors]]\nname = {:?}\nfield = {:?}\nlo = {}\nhi = {}\nscale = {:?}\n",
            f.name,
            f.field,
            num(f.lo),
            num(f.hi),
            f.scale.name()
        ));
    }
    out
}
