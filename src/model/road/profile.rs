//! Road profiles beyond the paper's triangle (MODEL.md 1.2, section 4.7): the kinds of road
//! an event may cross, each a polyline of vertices whose every vertex (the first and the
//! last included) is rounded by a fillet arc, and the rules a profile must keep for the
//! tire's rays to meet it continuously.

use super::{Arc, Road, Segment};
#[cfg(test)]
use crate::model::params::RoadKind;

/// A slope as a message gives it: four decimals, or past 1e6 its shortest exponent form
/// (a 1e308 mm bump's slope is no 309-digit number).
fn slope_text(slope: f64) -> String {
    if slope.abs() < 1e6 {
        format!("{slope:.4}")
    } else {
        format!("{slope:e}")
    }
}

/// Why a profile cannot be crossed by the model's tire. Indices count from 1, as a reader
/// counts the vertices and segments of a file.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum RoadError {
    #[error("a profile needs at least two vertices, the first at (0, 0); got {0}")]
    TooFew(usize),
    #[error("the first vertex is ({0:?} mm, {1:?} mm); a profile starts at (0, 0)")]
    Start(f64, f64),
    #[error("vertex {index} at s = {s_mm:?} mm does not lie past the one before (s must increase)")]
    NotIncreasing { index: usize, s_mm: f64 },
    #[error("vertex {index} is not a finite point")]
    NotFinite { index: usize },
    #[error(
        "segment {index} has slope {} (|slope| must be below cot(ray half angle) = {limit:.4}, so that every ray meets the road from above)",
        slope_text(*.slope)
    )]
    TooSteep {
        index: usize,
        slope: f64,
        limit: f64,
    },
    #[error(
        "vertex {index}'s fillet needs {tangent_mm:.3} mm of each side, more than half of segment {segment} ({half_mm:.3} mm)"
    )]
    FilletTooLong {
        index: usize,
        segment: usize,
        tangent_mm: f64,
        half_mm: f64,
    },
    #[error(
        "vertex {index} stands {z_mm:?} mm from the flat road; heights and depths stay below the tire's radius R0 = {r0_mm:?} mm"
    )]
    TooHigh { index: usize, z_mm: f64, r0_mm: f64 },
    #[error(
        "the profile has {segments} segments and {arcs} fillets; a road holds at most {max_segments} and {max_arcs}"
    )]
    TooLarge {
        segments: usize,
        arcs: usize,
        max_segments: usize,
        max_arcs: usize,
    },
}

fn unit(d: [f64; 2]) -> [f64; 2] {
    let n = d[0].hypot(d[1]);
    [d[0] / n, d[1] / n]
}

impl Road {
    /// The road of `vertices` (s, z), m, flat at 0 before the first and flat at the last one's
    /// height after it, every vertex rounded by an arc of radius `r` tangent to both sides
    /// (none where a vertex does not turn). Where the last vertex is off the flat level (a
    /// ramp), the level after it is one more segment, `runout` m long, so that the tire asks
    /// the road, not the flat road, while it stands there. Checks the geometry (vertices, the
    /// fillets' room, the table's size); [`Road::check`] checks the tire's rules.
    pub fn profile(vertices: &[[f64; 2]], r: f64, runout: f64) -> Result<Self, RoadError> {
        let n = vertices.len();
        if n < 2 {
            return Err(RoadError::TooFew(n));
        }
        for (i, v) in vertices.iter().enumerate() {
            if !(v[0].is_finite() && v[1].is_finite()) {
                return Err(RoadError::NotFinite { index: i + 1 });
            }
        }
        if vertices[0] != [0.0, 0.0] {
            return Err(RoadError::Start(vertices[0][0] * 1e3, vertices[0][1] * 1e3));
        }
        for i in 1..n {
            if vertices[i][0] <= vertices[i - 1][0] {
                return Err(RoadError::NotIncreasing {
                    index: i + 1,
                    s_mm: vertices[i][0] * 1e3,
                });
            }
        }
        let level = vertices[n - 1][1];
        let exit = level != 0.0;
        // The directions in and out of every vertex: the flat before the first, the flat (at
        // the last one's height) after the last.
        let dirs: Vec<[f64; 2]> = (0..=n)
            .map(|i| match i {
                0 => [1.0, 0.0],
                i if i == n => [1.0, 0.0],
                i => unit([
                    vertices[i][0] - vertices[i - 1][0],
                    vertices[i][1] - vertices[i - 1][1],
                ]),
            })
            .collect();
        let length = |seg: usize| {
            let (a, b) = (vertices[seg], vertices[seg + 1]);
            (b[0] - a[0]).hypot(b[1] - a[1])
        };
        // Each vertex's tangent length and arc.
        let mut tangent = vec![0.0; n];
        let mut arcs = Vec::new();
        let mut arc_of = vec![None; n];
        for i in 0..n {
            let (d_in, d_out) = (dirs[i], dirs[i + 1]);
            let cross = d_in[0] * d_out[1] - d_in[1] * d_out[0];
            let dot = d_in[0] * d_out[0] + d_in[1] * d_out[1];
            let turn = cross.atan2(dot);
            if r <= 0.0 || turn == 0.0 {
                continue;
            }
            let t = r * (0.5 * turn.abs()).tan();
            // Segment i - 1 comes in (from vertex i - 1), segment i goes out; the flat road
            // before the first and after the last has room for any fillet.
            for seg in [i.checked_sub(1), (i + 1 < n).then_some(i)]
                .into_iter()
                .flatten()
            {
                if t > 0.5 * length(seg) {
                    return Err(RoadError::FilletTooLong {
                        index: i + 1,
                        segment: seg + 1,
                        tangent_mm: t * 1e3,
                        half_mm: 0.5 * length(seg) * 1e3,
                    });
                }
            }
            let v = vertices[i];
            let t_in = [v[0] - t * d_in[0], v[1] - t * d_in[1]];
            let t_out = [v[0] + t * d_out[0], v[1] + t * d_out[1]];
            // A left turn (the slope rises) is a foot: its centre lies left of the way in.
            let convex = cross < 0.0;
            let side = if convex { -r } else { r };
            let centre = [t_in[0] - side * d_in[1], t_in[1] + side * d_in[0]];
            tangent[i] = t;
            arc_of[i] = Some(arcs.len());
            arcs.push(Arc {
                centre,
                span: [t_in[0], t_out[0]],
                convex,
            });
        }
        let mut segments: Vec<Segment> = (0..n - 1)
            .map(|i| {
                let (a, b) = (vertices[i], vertices[i + 1]);
                let slope = (b[1] - a[1]) / (b[0] - a[0]);
                let d = dirs[i + 1];
                let lo = arc_of[i].map_or(a[0], |k| arcs[k].span[1]);
                let hi = arc_of[i + 1].map_or(b[0], |k| arcs[k].span[0]);
                Segment {
                    slope,
                    anchor: a,
                    span: [lo, hi],
                    normal: [-d[1], d[0]],
                }
            })
            .collect();
        let last = vertices[n - 1];
        let mut lead = [tangent[0], tangent[n - 1]];
        let mut exit_at = None;
        if exit {
            let lo = arc_of[n - 1].map_or(last[0], |k| arcs[k].span[1]);
            exit_at = Some([lo, last[1]]);
            let end = last[0] + tangent[n - 1] + runout;
            segments.push(Segment {
                slope: 0.0,
                anchor: last,
                span: [lo, end],
                normal: [0.0, 1.0],
            });
            lead[1] = end - last[0];
        }
        if segments.len() > super::ROAD_SEGMENTS || arcs.len() > super::ROAD_ARCS {
            return Err(RoadError::TooLarge {
                segments: segments.len(),
                arcs: arcs.len(),
                max_segments: super::ROAD_SEGMENTS,
                max_arcs: super::ROAD_ARCS,
            });
        }
        Ok(Self {
            vertices: vertices.to_vec(),
            fillet_radius: r,
            segments,
            arcs,
            lead,
            exit: exit_at,
        })
    }

    /// The tire's rules (MODEL.md 4.7): every segment's |slope| below cot(`half_angle`), the
    /// rays' half angle, and every vertex nearer the flat road than the tire's radius `r0`.
    pub fn check(&self, half_angle: f64, r0: f64) -> Result<(), RoadError> {
        let limit = 1.0 / half_angle.tan();
        for (i, s) in self.segments.iter().enumerate() {
            if s.slope.is_nan() || s.slope.abs() >= limit {
                return Err(RoadError::TooSteep {
                    index: i + 1,
                    slope: s.slope,
                    limit,
                });
            }
        }
        for (i, v) in self.vertices.iter().enumerate() {
            if v[1].is_nan() || v[1].abs() >= r0 {
                return Err(RoadError::TooHigh {
                    index: i + 1,
                    z_mm: v[1] * 1e3,
                    r0_mm: r0 * 1e3,
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 0.01;

    #[test]
    fn the_general_profile_of_the_triangle_is_the_bump() {
        let general = Road::profile(&RoadKind::default().vertices([0.05, 0.2]), R, 1.0).unwrap();
        let bump = Road::bump(0.05, 0.2, R);
        let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-15, "{a} vs {b}");
        assert_eq!(general.segments.len(), bump.segments.len());
        assert_eq!(general.arcs.len(), bump.arcs.len());
        for (g, b) in general.segments.iter().zip(&bump.segments) {
            close(g.slope, b.slope);
            for k in 0..2 {
                close(g.span[k], b.span[k]);
                close(g.normal[k], b.normal[k]);
                close(
                    g.slope * (0.1 - g.anchor[0]) + g.anchor[1],
                    b.slope * (0.1 - b.anchor[0]) + b.anchor[1],
                );
            }
        }
        for (g, b) in general.arcs.iter().zip(&bump.arcs) {
            assert_eq!(g.convex, b.convex);
            for k in 0..2 {
                close(g.centre[k], b.centre[k]);
                close(g.span[k], b.span[k]);
            }
        }
        for k in 0..2 {
            close(general.lead[k], bump.lead[k]);
        }
    }

    /// The road is continuous with a continuous slope at every piece's end.
    fn assert_smooth(road: &Road) {
        let h = |x: f64| road.height_at(x);
        let ends = road
            .segments
            .iter()
            .flat_map(|s| s.span)
            .chain(road.arcs.iter().flat_map(|a| a.span));
        for x in ends {
            crate::model::road::tests::assert_smooth_at(&h, x);
        }
    }

    fn kinds() -> Vec<RoadKind> {
        vec![
            RoadKind::of("trapezoid", &[0.1, 0.3]),
            RoadKind::of("ramp", &[0.04, 0.08]),
            RoadKind::of("ramp", &[-0.04, 0.08]),
            RoadKind::of("pothole", &[0.03, 0.06, 0.28]),
            RoadKind::profile(vec![
                [0.0, 0.0],
                [0.1, 0.02],
                [0.2, 0.0],
                [0.3, 0.03],
                [0.4, 0.0],
            ]),
            RoadKind::of("sine", &[0.02, 0.4, 3.0]),
        ]
    }

    #[test]
    fn every_kind_is_smooth_and_keeps_the_rules() {
        for kind in kinds() {
            let road = Road::profile(&kind.vertices([0.05, 0.2]), R, 2.0).unwrap();
            road.check(60f64.to_radians(), 0.316).unwrap();
            assert_smooth(&road);
            let last = *road.vertices.last().unwrap();
            // Flat before the profile and at the last vertex's height after it.
            assert_eq!(road.height_at(-0.1), 0.0);
            assert!(
                (road.height_at(last[0] + 0.5) - last[1]).abs() < 1e-15,
                "{kind:?}"
            );
        }
    }

    #[test]
    fn the_pothole_has_its_floor_and_its_rounded_edges() {
        let kind = RoadKind::of("pothole", &[0.03, 0.06, 0.28]);
        let road = Road::profile(&kind.vertices([0.0; 2]), R, 1.0).unwrap();
        assert_eq!(road.arcs.len(), 4);
        assert_eq!(road.segments.len(), 3);
        assert_eq!(road.arcs.iter().filter(|a| a.convex).count(), 2);
        assert!((road.height_at(0.2) + 0.03).abs() < 1e-15);
        assert_eq!(road.footprint()[1], 0.4 + road.lead[1]);
    }

    #[test]
    fn bad_profiles_are_refused_naming_the_segment_or_vertex() {
        let half = 60f64.to_radians();
        // The 70 x 150 mm triangle: flanks of slope 0.93.
        let steep = Road::profile(&RoadKind::default().vertices([0.07, 0.15]), R, 1.0).unwrap();
        let e = steep.check(half, 0.316).unwrap_err();
        assert!(matches!(e, RoadError::TooSteep { index: 1, .. }), "{e}");
        assert!(e.to_string().contains("0.9333"), "{e}");
        let e = Road::profile(&[[0.0, 0.0], [0.002, 0.0005], [0.3, 0.0]], R, 1.0).unwrap_err();
        assert!(
            matches!(
                e,
                RoadError::FilletTooLong {
                    index: 1,
                    segment: 1,
                    ..
                }
            ),
            "{e}"
        );
        let e = Road::profile(&[[0.0, 0.0], [0.2, 0.01], [0.2, 0.0]], R, 1.0).unwrap_err();
        assert!(
            matches!(e, RoadError::NotIncreasing { index: 3, .. }),
            "{e}"
        );
        let e = Road::profile(&[[0.0, 0.0]], R, 1.0).unwrap_err();
        assert_eq!(e, RoadError::TooFew(1));
        let e = Road::profile(&[[0.01, 0.0], [0.2, 0.0]], R, 1.0).unwrap_err();
        assert!(matches!(e, RoadError::Start(..)), "{e}");
        let deep = Road::profile(&[[0.0, 0.0], [0.6, -0.33], [1.2, 0.0]], R, 1.0).unwrap();
        let e = deep.check(half, 0.316).unwrap_err();
        assert!(matches!(e, RoadError::TooHigh { index: 2, .. }), "{e}");
        let many: Vec<[f64; 2]> = (0..10)
            .map(|i| [0.1 * i as f64, 0.01 * (i % 2) as f64])
            .collect();
        let e = Road::profile(&many, R, 1.0).unwrap_err();
        assert!(matches!(e, RoadError::TooLarge { .. }), "{e}");
    }
}
