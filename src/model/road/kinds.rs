//! The kinds of road of MODEL.md 4.7 as one table: each kind its name, its parameters (the
//! key a file gives it by, its other names, what it is, the class of value it takes) and the
//! function that makes its vertices. The scenario's keys, their rules, docs and messages, and
//! the model's road are all derived from [`KINDS`]: a new kind is one entry here (and its
//! test in `tests`).

use super::ROAD_SEGMENTS;

/// What a parameter's value is; the scenario gives each class its rule (`scenario::road`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Class {
    /// A length along the road, m (mm in files).
    Length,
    /// A height or a depth, > 0, m.
    Height,
    /// A signed height, m (< 0: below the flat road).
    Rise,
    /// A whole number in 1..=max.
    Count { max: usize },
    /// The vertices [s, z] of a profile, m.
    Points,
}

/// Where a parameter's value lives: the road's own values, or a field of the event that
/// several kinds share (the paper's bump height and base).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Place {
    Own,
    /// `BumpEvent::bump_height` (`bump_height_mm` in files).
    Height,
    /// `BumpEvent::bump_base` (`bump_base_mm` in files).
    Base,
}

/// One parameter of a kind.
#[derive(Debug)]
pub struct Param {
    /// Its key in files (mm, or no unit for a count).
    pub key: &'static str,
    /// Other keys that name the same value.
    pub aliases: &'static [&'static str],
    /// One line: what it is.
    pub doc: &'static str,
    pub class: Class,
    pub place: Place,
}

/// How a kind makes its vertices (s, z), m: from its parameters' values (SI, in the order of
/// its `params`, a [`Class::Points`] parameter left out) and a profile's points.
pub type Vertices = fn(&[f64], &[[f64; 2]]) -> Vec<[f64; 2]>;

/// One kind of road.
#[derive(Debug)]
pub struct Kind {
    /// Its name in files (`road = "pothole"`).
    pub name: &'static str,
    pub params: &'static [Param],
    pub vertices: Vertices,
}

impl Kind {
    /// The parameters whose values the road holds itself ([`Place::Own`], not points).
    pub fn own(&self) -> impl Iterator<Item = &'static Param> + use<> {
        let params: &'static [Param] = self.params;
        params
            .iter()
            .filter(|p| p.place == Place::Own && p.class != Class::Points)
    }

    /// Whether the kind takes a profile's points.
    pub fn takes_points(&self) -> bool {
        self.params.iter().any(|p| p.class == Class::Points)
    }

    /// Whether the kind takes the event's field at `place`.
    pub fn shares(&self, place: Place) -> bool {
        self.params.iter().any(|p| p.place == place)
    }
}

/// Index of the paper's triangle in [`KINDS`], the default road.
pub const TRIANGLE: usize = 0;

/// Most periods of a `sine` road: its 2 n + 1 segments fit the road table.
const SINE_PERIODS: usize = (ROAD_SEGMENTS - 1) / 2;

const fn own(key: &'static str, class: Class, doc: &'static str) -> Param {
    Param {
        key,
        aliases: &[],
        doc,
        class,
        place: Place::Own,
    }
}

const HEIGHT: Param = Param {
    key: "height_mm",
    aliases: &[],
    doc: "height h",
    class: Class::Height,
    place: Place::Height,
};

/// The kinds, in the order of their keys in files. Lengths in the vertices are m.
#[rustfmt::skip]
pub static KINDS: &[Kind] = &[
    Kind {
        name: "triangle",
        params: &[HEIGHT, Param { key: "base_mm", aliases: &[], doc: "base b", class: Class::Length, place: Place::Base }],
        vertices: |v, _| vec![[0.0, 0.0], [0.5 * v[1], v[0]], [v[1], 0.0]],
    },
    Kind {
        name: "trapezoid",
        params: &[
            HEIGHT,
            own("ramp_mm", Class::Length, "length a of each sloped side"),
            own("top_mm", Class::Length, "length c of its flat top"),
        ],
        vertices: |v, _| vec![[0.0, 0.0], [v[1], v[0]], [v[1] + v[2], v[0]], [2.0 * v[1] + v[2], 0.0]],
    },
    Kind {
        name: "ramp",
        params: &[
            own("rise_mm", Class::Rise, "rise h over its length (< 0: down); the road stays at h after it"),
            own("length_mm", Class::Length, "length a"),
        ],
        vertices: |v, _| vec![[0.0, 0.0], [v[1], v[0]]],
    },
    Kind {
        name: "pothole",
        params: &[
            own("depth_mm", Class::Height, "depth d of its floor"),
            own("ramp_mm", Class::Length, "length a of each sloped side"),
            own("floor_mm", Class::Length, "length c of its floor"),
        ],
        vertices: |v, _| vec![[0.0, 0.0], [v[1], -v[0]], [v[1] + v[2], -v[0]], [2.0 * v[1] + v[2], 0.0]],
    },
    Kind {
        name: "profile",
        params: &[own("points_mm", Class::Points, "vertices [[s, z], ...], the first [0, 0], s increasing; the road stays at the last z")],
        vertices: |_, points| points.to_vec(),
    },
    Kind {
        name: "sine",
        params: &[
            own("amplitude_mm", Class::Height, "amplitude A of z = A sin(2 pi s / L)"),
            own("wavelength_mm", Class::Length, "wavelength L"),
            own("count", Class::Count { max: SINE_PERIODS }, "periods n: the polyline through the sine's crests and troughs, from (0, 0) to (n L, 0)"),
        ],
        vertices: sine,
    },
];

/// A washboard of n periods of z = A sin(2 pi s / L): the polyline through its crests and
/// troughs (s = L/4, 3L/4, ...), from (0, 0) to (n L, 0), every slope 4 A / L; the fillets
/// round each crest and trough (MODEL.md 4.7).
fn sine(v: &[f64], _: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let (a, l, n) = (v[0], v[1], v[2]);
    let turns = (2.0 * n) as usize;
    let mut out = vec![[0.0, 0.0]];
    for k in 0..turns {
        let z = if k % 2 == 0 { a } else { -a };
        out.push([(0.25 + 0.5 * k as f64) * l, z]);
    }
    out.push([n * l, 0.0]);
    out
}

/// The kind called `name`.
pub fn kind(name: &str) -> Option<usize> {
    KINDS.iter().position(|k| k.name == name)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::road::Road;

    #[test]
    fn names_and_keys_are_each_once_per_kind() {
        for (i, k) in KINDS.iter().enumerate() {
            assert_eq!(kind(k.name), Some(i));
            for (j, p) in k.params.iter().enumerate() {
                assert!(k.params[..j].iter().all(|q| q.key != p.key), "{}", p.key);
            }
        }
        assert_eq!(KINDS[TRIANGLE].name, "triangle");
    }

    #[test]
    fn the_sine_is_a_washboard_within_the_rules() {
        // 20 mm, 400 mm, the most periods the table holds: slopes 0.2 everywhere.
        let v = sine(&[0.02, 0.4, SINE_PERIODS as f64], &[]);
        assert_eq!(v.len(), 2 * SINE_PERIODS + 2);
        assert_eq!(v[1], [0.1, 0.02]);
        assert!((v[2][0] - 0.3).abs() < 1e-15 && v[2][1] == -0.02, "{v:?}");
        assert_eq!(*v.last().unwrap(), [0.4 * SINE_PERIODS as f64, 0.0]);
        let road = Road::profile(&v, 0.01, 1.0).unwrap();
        road.check(60f64.to_radians(), 0.316).unwrap();
        for s in &road.segments {
            assert!((s.slope.abs() - 0.2).abs() < 1e-12, "{}", s.slope);
        }
        assert_eq!(road.arcs.len(), 2 * SINE_PERIODS + 2);
        assert!(road.exit.is_none());
        // Below the crests: the fillets round them.
        assert!(road.top() < 0.02 && road.top() > 0.019, "{}", road.top());
        // One more period does not fit the road table.
        let v = sine(&[0.02, 0.4, SINE_PERIODS as f64 + 1.0], &[]);
        assert!(Road::profile(&v, 0.01, 1.0).is_err());
    }
}
