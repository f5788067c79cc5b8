//! The road of `[event]` (MODEL.md 4.7, 1.2) as the file's fields hold it: a kind by name,
//! the parameters of each kind (only those of the kind chosen may be given, and each of them
//! must be), and the rules of the profile they make.
//!
//! ```toml
//! [event]
//! road = "pothole"    # triangle (default) | trapezoid | ramp | pothole | profile
//! depth_mm = 30.0     # triangle: height_mm, base_mm; trapezoid: height_mm, ramp_mm, top_mm;
//! ramp_mm = 60.0      #   ramp: rise_mm (< 0 down), length_mm; pothole: depth_mm, ramp_mm,
//! floor_mm = 280.0    #   floor_mm; profile: points_mm = [[s, z], ...] from [0, 0]
//! ```
//!
//! `height_mm` and `base_mm` are the triangle's `bump_height_mm` and `bump_base_mm` under the
//! names the other kinds share; the trapezoid's height is the same field.

use super::fields::Draft;
use super::rules::Real;
use super::units::{Unit, user};
use crate::model::params::RoadKind;
use crate::model::road::Road;

/// The kinds' names in files, indexed by [`RoadDraft::kind`].
pub(crate) const NAMES: [&str; 5] = ["triangle", "trapezoid", "ramp", "pothole", "profile"];

pub(crate) const TRIANGLE: usize = 0;
pub(crate) const TRAPEZOID: usize = 1;
pub(crate) const RAMP: usize = 2;
pub(crate) const POTHOLE: usize = 3;
pub(crate) const PROFILE: usize = 4;

/// The names, for a choice field.
pub(crate) fn names() -> Vec<&'static str> {
    NAMES.to_vec()
}

/// The keys kind `kind` takes, for messages.
fn keys_of(kind: usize) -> &'static str {
    match kind {
        TRIANGLE => "height_mm and base_mm",
        TRAPEZOID => "height_mm, ramp_mm and top_mm",
        RAMP => "rise_mm and length_mm",
        POTHOLE => "depth_mm, ramp_mm and floor_mm",
        _ => "points_mm",
    }
}

/// The road's kind and the parameters the file gives, SI; None (no points) where it gives
/// none. The triangle's and the trapezoid's height and the triangle's base live in the
/// event (`bump_height`, `bump_base`).
#[derive(Clone, Debug, PartialEq, Default)]
pub(crate) struct RoadDraft {
    /// Index into [`NAMES`].
    pub kind: usize,
    pub ramp: Option<f64>,
    pub top: Option<f64>,
    pub rise: Option<f64>,
    pub length: Option<f64>,
    pub depth: Option<f64>,
    pub floor: Option<f64>,
    pub points: Vec<[f64; 2]>,
}

impl RoadDraft {
    /// The fields of `kind`.
    pub fn of(kind: &RoadKind) -> Self {
        let none = Self::default();
        match *kind {
            RoadKind::Triangle => none,
            RoadKind::Trapezoid { ramp, top } => Self {
                kind: TRAPEZOID,
                ramp: Some(ramp),
                top: Some(top),
                ..none
            },
            RoadKind::Ramp { rise, length } => Self {
                kind: RAMP,
                rise: Some(rise),
                length: Some(length),
                ..none
            },
            RoadKind::Pothole { depth, ramp, floor } => Self {
                kind: POTHOLE,
                depth: Some(depth),
                ramp: Some(ramp),
                floor: Some(floor),
                ..none
            },
            RoadKind::Profile { ref points } => Self {
                kind: PROFILE,
                points: points.clone(),
                ..none
            },
        }
    }

    /// The kind; a parameter the file left out is NaN, which only a draft that breaks its
    /// fields' rules holds.
    pub fn kind(&self) -> RoadKind {
        let x = |p: Option<f64>| p.unwrap_or(f64::NAN);
        match self.kind {
            TRAPEZOID => RoadKind::Trapezoid {
                ramp: x(self.ramp),
                top: x(self.top),
            },
            RAMP => RoadKind::Ramp {
                rise: x(self.rise),
                length: x(self.length),
            },
            POTHOLE => RoadKind::Pothole {
                depth: x(self.depth),
                ramp: x(self.ramp),
                floor: x(self.floor),
            },
            PROFILE => RoadKind::Profile {
                points: self.points.clone(),
            },
            _ => RoadKind::Triangle,
        }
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
        NAMES[kind],
        keys_of(kind)
    )
}

/// A parameter's own rule: given, and within `rule`, where the chosen kind is one of `kinds`;
/// else not given.
pub(crate) fn check_param(
    d: &Draft,
    value: Option<f64>,
    kinds: &[usize],
    rule: Real,
    unit: Unit,
) -> Result<(), String> {
    let k = d.road.kind;
    match (kinds.contains(&k), value) {
        (true, Some(x)) => rule.check(unit, x),
        (false, None) => Ok(()),
        (_, given) => Err(misplaced(k, given.is_some())),
    }
}

/// The points' own rule: at least two, each coordinate within `rule`, for a profile; none
/// for another kind.
pub(crate) fn check_points(d: &Draft, rule: Real, unit: Unit) -> Result<(), String> {
    let (k, points) = (d.road.kind, &d.road.points);
    if k != PROFILE {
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

/// The points as the file writes them, mm.
pub(crate) fn points_text(points: &[[f64; 2]]) -> String {
    let items: Vec<String> = points
        .iter()
        .map(|p| format!("[{}, {}]", user(Unit::Mm, p[0]), user(Unit::Mm, p[1])))
        .collect();
    format!("[{}]", items.join(", "))
}

/// The road of the draft's event is a profile MODEL.md 4.7 allows, where its kind is `kind`:
/// its fillets fit, every slope stays below cot of the rays' half angle, every vertex below
/// R0. The triangle's fillets have a rule of their own (`fillets_fit_on_flanks`): for it only
/// the slopes and heights are checked here.
pub(crate) fn profile_holds(d: &Draft, kind: usize) -> Result<(), String> {
    if d.road.kind != kind {
        return Ok(());
    }
    let e = &d.params.event;
    let road = if kind == TRIANGLE {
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
mod tests {
    use crate::model::params::RoadKind;
    use crate::scenario::tests::{assert_has, err, ok};
    use crate::scenario::{Scenario, to_toml};

    /// One file of each kind, and the road it gives (m).
    fn files() -> Vec<(&'static str, RoadKind)> {
        vec![
            (
                "road = \"trapezoid\"\nheight_mm = 50\nramp_mm = 100\ntop_mm = 300\n",
                RoadKind::Trapezoid {
                    ramp: 0.1,
                    top: 0.3,
                },
            ),
            (
                "road = \"ramp\"\nrise_mm = -40\nlength_mm = 80\n",
                RoadKind::Ramp {
                    rise: -0.04,
                    length: 0.08,
                },
            ),
            (
                "road = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n",
                RoadKind::Pothole {
                    depth: 0.03,
                    ramp: 0.06,
                    floor: 0.28,
                },
            ),
            (
                "road = \"profile\"\npoints_mm = [[0, 0], [100, 20], [200, 0], [300, 30], [400, 0]]\n",
                RoadKind::Profile {
                    points: vec![[0.0, 0.0], [0.1, 0.02], [0.2, 0.0], [0.3, 0.03], [0.4, 0.0]],
                },
            ),
        ]
    }

    #[test]
    fn every_kind_reads_and_writes_back() {
        for (text, kind) in files() {
            let s = ok(&format!("[event]\n{text}"));
            assert_eq!(s.params.event.road, kind, "{text}");
            let written = to_toml(&s);
            assert_eq!(ok(&written), s, "{written}");
        }
        let s = ok("[event]\nroad = \"trapezoid\"\nheight_mm = 30\nramp_mm = 100\ntop_mm = 300\n");
        assert!((s.params.event.bump_height - 0.03).abs() < 1e-15);
    }

    #[test]
    fn the_triangle_writes_nothing_new_and_its_aliases_name_its_fields() {
        let written = to_toml(&Scenario::default());
        for key in ["road", "height_mm", "ramp_mm", "points_mm", "depth_mm"] {
            assert!(
                !written.lines().any(|l| l.starts_with(&format!("{key} ="))),
                "{key} in the default file"
            );
        }
        let s = ok("[event]\nheight_mm = 40\nbase_mm = 150\n");
        assert_eq!(s.params.event.road, RoadKind::Triangle);
        assert_eq!(s.params.event.bump_height, 40.0 * 1e-3);
        assert_eq!(s, ok("[event]\nbump_height_mm = 40\nbump_base_mm = 150\n"));
        let m = err("[event]\nheight_mm = 40\nbump_height_mm = 40\n");
        assert_has(
            &m,
            &["x.toml:2:1", "height_mm and bump_height_mm name one field"],
        );
    }

    #[test]
    fn a_parameter_missing_or_of_another_kind_is_named() {
        let m = err("[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\n");
        assert_has(
            &m,
            &[
                "[event] floor_mm",
                "must be given for road = \"pothole\" (which takes depth_mm, ramp_mm and floor_mm)",
            ],
        );
        let m = err("[event]\nroad = \"ramp\"\nrise_mm = 40\nlength_mm = 80\ndepth_mm = 30\n");
        assert_has(
            &m,
            &[
                "x.toml:5:1: [event] depth_mm = 30",
                "is not a parameter of road = \"ramp\" (which takes rise_mm and length_mm)",
            ],
        );
        let m = err("[event]\ntop_mm = 300\n");
        assert_has(&m, &["is not a parameter of road = \"triangle\""]);
        let m = err("[event]\nroad = \"kerb\"\n");
        assert_has(
            &m,
            &[
                "x.toml:2:1: [event] road = \"kerb\"",
                "must be one of \"triangle\", \"trapezoid\"",
            ],
        );
        let m = err("[event]\nroad = 3\n");
        assert_has(&m, &["[event] road", "expected a string"]);
        let m = err("[event]\nroad = \"profile\"\npoints_mm = [[0, 0], [100]]\n");
        assert_has(&m, &["[event] points_mm[1]", "expected a point [s, z]"]);
        let m = err("[event]\nroad = \"profile\"\npoints_mm = [[0, 0]]\n");
        assert_has(&m, &["at least two points"]);
        let m = err("[event]\nroad = \"ramp\"\nrise_mm = nan\nlength_mm = 80\n");
        assert_has(&m, &["[event] rise_mm = nan", "finite"]);
    }

    #[test]
    fn a_road_past_the_slope_rule_is_refused_naming_its_segment() {
        // 70 x 150 mm: flanks of slope 0.93 (the old sweeps/robust.toml's fourth event).
        let m = err("[event]\nbump_height_mm = 70\nbump_base_mm = 150\n");
        assert_has(
            &m,
            &[
                "x.toml:2:1: [event] bump_height_mm, bump_base_mm",
                "segment 1 has slope 0.9333",
                "0.5774",
            ],
        );
        let m = err("[event]\nroad = \"pothole\"\ndepth_mm = 50\nramp_mm = 20\nfloor_mm = 300\n");
        assert_has(
            &m,
            &[
                "[event] road, depth_mm, ramp_mm, floor_mm",
                "segment 1",
                "-2.5000",
            ],
        );
        let m = err("[event]\nroad = \"profile\"\npoints_mm = [[0, 0], [100, 20], [90, 0]]\n");
        assert_has(&m, &["[event] road, points_mm"]);
        let m = err("[event]\nroad = \"ramp\"\nrise_mm = 400\nlength_mm = 8000\n");
        assert_has(&m, &["[event] road, rise_mm, length_mm"]);
    }
}
