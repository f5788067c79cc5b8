//! The road of `[event]` (MODEL.md 4.7, 1.2) as the file's fields hold it, derived from the
//! model's table of kinds (`model::road::kinds::KINDS`): a kind by name, the parameters of
//! each kind (only those of the kind chosen may be given, and each of them must be), and the
//! rules of the profile they make. The keys, their fields, rules, docs and messages all come
//! from the table; nothing here names a kind.
//!
//! ```toml
//! [event]
//! road = "pothole"    # triangle (default) | trapezoid | ramp | pothole | profile | sine
//! depth_mm = 30.0     # triangle: height_mm, base_mm; trapezoid: height_mm, ramp_mm, top_mm;
//! ramp_mm = 60.0      #   ramp: rise_mm (< 0 down), length_mm; pothole: depth_mm, ramp_mm,
//! floor_mm = 280.0    #   floor_mm; profile: points_mm = [[s, z], ...] from [0, 0];
//!                     #   sine: amplitude_mm, wavelength_mm, count
//! ```
//!
//! `height_mm` and `base_mm` are the triangle's `bump_height_mm` and `bump_base_mm` under the
//! names the other kinds share; the trapezoid's height is the same field.

use super::draft::{Draft, Field, Key, Kind, event_field, field_key, keys, shared_place};
use super::rules::{BUMP_BASE, BUMP_HEIGHT, ROAD_POINT, Real};
use super::units::{Unit, user};
use crate::model::road::kinds::{Class, KINDS, TRIANGLE};
use crate::model::road::{ROAD_SEGMENTS, Road};

/// The kinds' names in files, indexed by [`RoadDraft::kind`], for a choice field.
pub(crate) fn names() -> Vec<&'static str> {
    KINDS.iter().map(|k| k.name).collect()
}

/// `a, b and c`.
fn and_list(items: &[&str]) -> String {
    match items {
        [] => String::new(),
        [one] => one.to_string(),
        [rest @ .., last] => format!("{} and {last}", rest.join(", ")),
    }
}

/// The keys kind `kind` takes, for messages.
fn keys_of(kind: usize) -> String {
    let keys: Vec<&str> = KINDS[kind].params.iter().map(|p| p.key).collect();
    and_list(&keys)
}

/// The fields of the road in `[event]`: the aliases of the shared fields, then one per own
/// key (a profile's points as an array of points).
pub(crate) fn fields() -> Vec<Field> {
    let mut out: Vec<Field> = Vec::new();
    for (i, kind) in KINDS.iter().enumerate() {
        for p in kind.params {
            let aliases = p.aliases.iter().map(|a| (*a, p.key));
            let shared = event_field(p.place).map(|of| (p.key, of));
            for (key, of) in shared.into_iter().chain(aliases) {
                if !out.iter().any(|f| f.key == key) {
                    let doc = leak(format!("{} of a {}", p.doc, KINDS[i].name));
                    out.push(Field {
                        factor: None,
                        key,
                        unit: unit_of(p.class),
                        doc,
                        kind: Kind::Alias { of },
                    });
                }
            }
        }
    }
    for (slot, k) in keys().iter().enumerate() {
        let names: Vec<&str> = k.kinds.iter().map(|&i| KINDS[i].name).collect();
        let first = KINDS[k.kinds[0]].params.iter().find(|p| p.key == k.key);
        let doc = leak(format!(
            "{}: {}",
            names.join(", "),
            first.map_or("", |p| p.doc)
        ));
        let kind = match k.class {
            Class::Points => Kind::Points {
                rule: ROAD_POINT,
                get: |d| &d.road.points,
                set: |d| &mut d.road.points,
            },
            _ => Kind::RoadParam { slot },
        };
        out.push(Field {
            factor: None,
            key: k.key,
            unit: unit_of(k.class),
            doc,
            kind,
        });
    }
    out
}

/// The doc of the `road` field: the kinds by name.
pub(crate) fn choice_doc() -> &'static str {
    let names: Vec<String> = KINDS
        .iter()
        .enumerate()
        .map(|(i, k)| match i {
            TRIANGLE => format!("{} (the paper's bump)", k.name),
            _ => k.name.to_string(),
        })
        .collect();
    let list = match names.as_slice() {
        [rest @ .., last] if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
        _ => names.join(""),
    };
    leak(format!("the road's kind: {list} (MODEL.md 4.7, 1.2)"))
}

/// A text that lives as long as the format (the table is built once).
fn leak(s: String) -> &'static str {
    Box::leak(s.into_boxed_str())
}

fn unit_of(class: Class) -> Unit {
    match class {
        Class::Count { .. } => Unit::One,
        _ => Unit::Mm,
    }
}

/// What a road key breaks where the chosen kind `kind` takes it and it is missing (`given`
/// false), or does not take it and it is given.
fn misplaced(kind: usize, given: bool) -> String {
    let what = if given {
        "is not a parameter of"
    } else {
        "must be given for"
    };
    format!(
        "{what} road = {:?} (which takes {})",
        KINDS[kind].name,
        keys_of(kind)
    )
}

/// The rule of a class of values, in the file's unit.
fn rule_of(class: Class) -> Real {
    match class {
        Class::Length => BUMP_BASE,
        Class::Height => BUMP_HEIGHT,
        Class::Rise => Real::FINITE,
        Class::Count { max } => Real::FINITE.at_least(1.0).at_most(max as f64),
        Class::Points => ROAD_POINT,
    }
}

/// A parameter's own rule: given, and within its class's rule, where the chosen kind takes
/// it; else not given.
pub(crate) fn check_param(d: &Draft, slot: usize, unit: Unit) -> Result<(), String> {
    let (k, key) = (d.road.kind, &keys()[slot]);
    match (key.kinds.contains(&k), d.road.values[slot]) {
        (true, Some(x)) => check_value(key.class, unit, x),
        (false, None) => Ok(()),
        (_, given) => Err(misplaced(k, given.is_some())),
    }
}

fn check_value(class: Class, unit: Unit, x: f64) -> Result<(), String> {
    rule_of(class).check(unit, x)?;
    match class {
        Class::Count { max } if x.fract() != 0.0 => Err(format!(
            "must be a whole number in 1..={max} (the road table holds {ROAD_SEGMENTS} segments)"
        )),
        _ => Ok(()),
    }
}

/// The points' own rule: at least two, each coordinate within `rule`, for a kind that takes
/// them; none for another kind.
pub(crate) fn check_points(d: &Draft, rule: Real, unit: Unit) -> Result<(), String> {
    let (k, points) = (d.road.kind, &d.road.points);
    if !KINDS[k].takes_points() {
        return match points.is_empty() {
            true => Ok(()),
            false => Err(misplaced(k, true)),
        };
    }
    if points.len() < 2 {
        return Err("must hold at least two points [s, z], the first [0, 0]".into());
    }
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    rule.check_all(unit, &flat)
}

/// Whether `key` is an event field that the kinds share and the draft's kind does not take.
pub(crate) fn unshared(d: &Draft, key: &str) -> bool {
    shared_place(key).is_some_and(|place| !KINDS[d.road.kind].shares(place))
}

/// The event's shared keys that the file gives but the chosen kind does not take
/// (`height_mm` on a pothole), each as the file writes it, with what must hold.
pub(crate) fn shared_misplaced(d: &Draft) -> Vec<(Key, String)> {
    d.road
        .given
        .iter()
        .filter(|key| unshared(d, key))
        .map(|&key| (("event", key), misplaced(d.road.kind, true)))
        .collect()
}

/// The points as the file writes them, mm.
pub(crate) fn points_text(points: &[[f64; 2]]) -> String {
    let items: Vec<String> = points
        .iter()
        .map(|p| format!("[{}, {}]", user(Unit::Mm, p[0]), user(Unit::Mm, p[1])))
        .collect();
    format!("[{}]", items.join(", "))
}

/// The keys the road's rule involves: the triangle's height and base and the rays' half
/// angle (its fillets have a rule of their own); for another kind its name, its parameters
/// and the fillet radius.
pub(crate) fn relation_keys(d: &Draft) -> Vec<Key> {
    if d.road.kind == TRIANGLE {
        return vec![
            ("event", "bump_height_mm"),
            ("event", "bump_base_mm"),
            ("tire", "ray_half_angle_deg"),
        ];
    }
    let params = KINDS[d.road.kind]
        .params
        .iter()
        .map(|p| ("event", field_key(p)));
    std::iter::once(("event", "road"))
        .chain(params)
        .chain(std::iter::once(("event", "fillet_radius_mm")))
        .collect()
}

/// The road of the draft's event is a profile MODEL.md 4.7 allows: its fillets fit, every
/// slope stays below cot of the rays' half angle, every vertex below R0. The triangle's
/// fillets have a rule of their own (`fillets_fit_on_flanks`): for it only the slopes and
/// heights are checked here.
pub(crate) fn profile_holds(d: &Draft) -> Result<(), String> {
    let e = &d.params.event;
    let road = if d.road.kind == TRIANGLE {
        Road::bump(e.bump_height, e.bump_base, e.fillet_radius)
    } else {
        let mut e = e.clone();
        e.road = d.road.kind();
        Road::of_event(&e).map_err(|err| err.to_string())?
    };
    let t = &d.params.tire;
    road.check(t.ray_half_angle, t.unloaded_radius)
        .map_err(|err| err.to_string())
}

#[cfg(test)]
mod tests;
