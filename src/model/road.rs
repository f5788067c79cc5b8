//! The road (MODEL.md 4.7): a profile of straight segments whose vertices are rounded by
//! fillet arcs, held as data; where a ray from the hub meets it first, and the road's upward
//! normal there; and the band of rays that can meet it at all. The paper's triangle is one
//! constructor ([`Road::bump`]); the tire asks the road and knows no triangle.

pub mod kinds;
mod profile;

pub use profile::RoadError;

use super::params::BumpEvent;
use super::real::Real;
use super::simd::{Mask, Simd};

/// Straight segments a road may hold (the GPU's table size; the WGSL mirrors it).
pub const ROAD_SEGMENTS: usize = 8;
/// Fillet arcs a road may hold: one per vertex of a profile of `ROAD_SEGMENTS` segments.
pub const ROAD_ARCS: usize = ROAD_SEGMENTS + 1;
/// Distance returned by a ray that hits nothing (the WGSL mirrors it).
pub const NO_HIT: f64 = 1e30;

/// One straight part of the road: the line z = slope (x - anchor x) + anchor z over the
/// x-range `span`, f64, relative to the profile's start and the flat road's level.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    pub slope: f64,
    /// A point (x, z) of the line, m. The paper's flanks are anchored where they meet the
    /// flat road's level, so their anchor's height is zero.
    pub anchor: [f64; 2],
    /// The x-range of road it covers, m.
    pub span: [f64; 2],
    /// Upward unit normal (x, z).
    pub normal: [f64; 2],
}

/// One circular arc of radius r_f that rounds a vertex of the road, f64.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arc {
    /// Centre (x, z), m.
    pub centre: [f64; 2],
    /// The x-range of road it covers, m.
    pub span: [f64; 2],
    /// Convex (a crest: the road is the top of the circle, a ray meets it at the nearer root)
    /// or concave (a foot: the road is the bottom, the farther root).
    pub convex: bool,
}

/// A road profile in f64, computed once per model (MODEL.md 4.7): flat at z = 0 outside its
/// footprint, its segments and arcs within. Coordinates are relative to the profile's start
/// and the flat road's level; in the model frame the start is at `lead - v t`
/// (`ModelT::road_position`).
#[derive(Clone, Debug, PartialEq)]
pub struct Road {
    /// The polyline's vertices (x, z), m, the first at (0, 0).
    pub vertices: Vec<[f64; 2]>,
    /// The fillet radius r_f, m; 0 gives sharp corners (MODEL.md 1.0) and no arcs.
    pub fillet_radius: f64,
    pub segments: Vec<Segment>,
    pub arcs: Vec<Arc>,
    /// Tangent lengths of the first and the last vertex's arcs along the flat road, m: the
    /// road leaves the flat `lead[0]` before the first vertex and joins it `lead[1]` after the
    /// last.
    pub lead: [f64; 2],
    /// A road that ends off the flat (a step): where its level after the last vertex begins
    /// (the last arc's end, or the last vertex) and that level, m; None where the road ends
    /// at the flat road's level.
    pub exit: Option<[f64; 2]>,
}

impl Road {
    /// The paper's isosceles triangle ("the bump"): height h on a base b starting at x = 0,
    /// its two feet and its apex rounded by arcs of radius r_f tangent to both sides. With the
    /// flank angle a = atan(h / (b/2)), a foot's arc meets the flat and the flank r_f tan(a/2)
    /// from the corner, the apex's arc meets each flank r_f tan(a) from the apex.
    pub fn bump(h: f64, b: f64, r: f64) -> Self {
        let half = 0.5 * b;
        let a = h.atan2(half);
        let (sin_a, cos_a) = a.sin_cos();
        let foot = r * (0.5 * a).tan();
        let slope = h / half;
        // The apex arc's centre lies r / cos(a) below the apex corner, on the axis.
        let apex_z = h - r / cos_a;
        let arcs = if r > 0.0 {
            vec![
                Arc {
                    centre: [-foot, r],
                    span: [-foot, foot * cos_a],
                    convex: false,
                },
                Arc {
                    centre: [half, apex_z],
                    span: [half - r * sin_a, half + r * sin_a],
                    convex: true,
                },
                Arc {
                    centre: [b + foot, r],
                    span: [b - foot * cos_a, b + foot],
                    convex: false,
                },
            ]
        } else {
            Vec::new()
        };
        Self {
            vertices: vec![[0.0, 0.0], [half, h], [b, 0.0]],
            fillet_radius: r,
            segments: vec![
                Segment {
                    slope,
                    anchor: [0.0, 0.0],
                    span: [foot * cos_a, half - r * sin_a],
                    normal: [-sin_a, cos_a],
                },
                Segment {
                    slope: -slope,
                    anchor: [b, 0.0],
                    span: [half + r * sin_a, b - foot * cos_a],
                    normal: [sin_a, cos_a],
                },
            ],
            arcs,
            lead: [foot, foot],
            exit: None,
        }
    }

    /// The road of an event: the paper's triangle by [`Road::bump`] (its numbers as they
    /// always were), every other kind by [`Road::profile`], its level after the last vertex
    /// running on past where the event ends (the road's travel v T, and a metre).
    pub fn of_event(ev: &BumpEvent) -> Result<Self, RoadError> {
        if ev.road.is_triangle() {
            let road = Self::bump(ev.bump_height, ev.bump_base, ev.fillet_radius);
            // The bump's own rules of the general profile: its fillets' room.
            Self::profile(&road.vertices, ev.fillet_radius, 0.0)?;
            return Ok(road);
        }
        Self::profile(
            &ev.road.vertices([ev.bump_height, ev.bump_base]),
            ev.fillet_radius,
            ev.speed * ev.duration() + 1.0,
        )
    }

    /// The x-range where the road leaves the flat, m.
    pub fn footprint(&self) -> [f64; 2] {
        let last = self.vertices.last().map_or(0.0, |v| v[0]);
        [self.vertices[0][0] - self.lead[0], last + self.lead[1]]
    }

    /// The steepest segment's |slope|.
    pub fn steepest(&self) -> f64 {
        self.segments.iter().fold(0.0, |m, s| s.slope.abs().max(m))
    }

    /// The road's height at x, m: the road as a function, for tests and plots.
    pub fn height_at(&self, x: f64) -> f64 {
        let r = self.fillet_radius;
        for arc in &self.arcs {
            if x >= arc.span[0] && x <= arc.span[1] {
                let dx = x - arc.centre[0];
                let dz = (r * r - dx * dx).max(0.0).sqrt();
                return if arc.convex {
                    arc.centre[1] + dz
                } else {
                    arc.centre[1] - dz
                };
            }
        }
        for s in &self.segments {
            if x >= s.span[0] && x <= s.span[1] {
                return s.slope * (x - s.anchor[0]) + s.anchor[1];
            }
        }
        // Flat at 0 before the profile, at the last vertex's height after it.
        match self.vertices.last() {
            Some(v) if x > v[0] => v[1],
            _ => 0.0,
        }
    }

    /// The highest point of the road, m: a crest's arc top or a segment's end.
    pub fn top(&self) -> f64 {
        let ends = self
            .segments
            .iter()
            .flat_map(|s| s.span.map(|x| self.height_at(x)));
        let crests = self
            .arcs
            .iter()
            .filter(|a| a.convex)
            .map(|a| a.centre[1] + self.fillet_radius);
        ends.chain(crests).fold(0.0, f64::max)
    }
}

/// A segment in the float type of a run.
#[derive(Clone, Copy, Debug)]
pub struct SegmentT<T> {
    pub slope: T,
    pub anchor: [T; 2],
    pub span: [T; 2],
    pub normal: [T; 2],
    /// The lowest and highest road over its span, m (see [`Reach`]).
    pub heights: [T; 2],
}

/// An arc in the float type of a run (see [`Arc`]).
#[derive(Clone, Copy, Debug)]
pub struct ArcT<T> {
    pub centre: [T; 2],
    pub span: [T; 2],
    pub convex: bool,
    /// The circle's lowest and highest point, m: bounds of either root (see [`Reach`]).
    pub heights: [T; 2],
}

/// Whether a ray can meet a piece of road at all, decided before its hit is computed. A ray
/// meets height z at x = x_flat - z tan(theta), so its hits on a piece whose road lies
/// between heights z0 and z1 lie between x_flat - z0 tan and x_flat - z1 tan; a piece whose
/// span that range misses by more than [`REACH_MARGIN`] gives no hit, and skipping it changes
/// no bit of the result. The margin is many roundings of the hit's x in f32.
struct Reach;

/// The slack of [`Reach`]'s test, m: 0.1 mm, against hit positions computed to about 1e-7 m.
const REACH_MARGIN: f64 = 1e-4;

impl Reach {
    /// Whether, in any lane, the ray of tangent `tan` meeting the flat level at `x_flat` can
    /// hit road between `heights` within `span`.
    #[inline(always)]
    fn any<V: Simd>(tan: V, x_flat: V, span: [V::Scalar; 2], heights: [V::Scalar; 2]) -> bool
    where
        V::Scalar: Real,
    {
        let m = V::Scalar::c(REACH_MARGIN);
        let (lo, hi) = (V::splat(span[0] - m), V::splat(span[1] + m));
        let a = x_flat - tan * V::splat(heights[0]);
        let b = x_flat - tan * V::splat(heights[1]);
        ((a.simd_ge(lo) | b.simd_ge(lo)) & (a.simd_le(hi) | b.simd_le(hi))).any()
    }
}

/// The road of an event in the float type of a run, for a tire of a given ray fan. Built
/// once per model; on a pack of lanes (`RoadT<V>`) the road is the event's, one for all
/// lanes, and what the tire's fan decides of it (`flat_first`, `near`, `exit`) each lane's
/// car's.
#[derive(Clone, Debug)]
pub struct RoadT<V: Simd> {
    /// Forward speed v, m/s (the road moves at -v).
    pub speed: V::Scalar,
    pub segments: Vec<SegmentT<V::Scalar>>,
    /// Empty for sharp corners (r_f = 0).
    pub arcs: Vec<ArcT<V::Scalar>>,
    /// Where the road leaves the flat: x <= footprint[0] and x >= footprint[1] are flat.
    /// Each end is formed in T from the vertex and its arc's tangent length, each rounded
    /// once.
    pub footprint: [V::Scalar; 2],
    /// The fillet radius r_f's square and signed inverse for the arcs' normals, m^2, 1/m.
    pub fillet2: V::Scalar,
    pub inv_fillet: V::Scalar,
    /// Whether a ray whose flat-road hit lies off the footprint meets nothing before it: true
    /// when every segment is flatter than the outermost rays are steep,
    /// |slope| tan(half angle) < 1 (the paper's bump: 0.87), so those rays skip the road.
    pub flat_first: V::Mask,
    /// The hub's x relative to the profile's start between which rays can reach the road:
    /// the footprint widened by the tire's reach R0 sin(half angle), m.
    pub near: [V; 2],
    /// A road that ends off the flat: the hub's x past which every ray reaches only its level
    /// after the last vertex (where that level begins, plus the reach), and the level, m;
    /// [`NO_EXIT`] and 0 for a road that ends at the flat road's level.
    pub exit: [V; 2],
}

/// `RoadT::exit`'s x for a road without an exit level: past every hub position.
pub const NO_EXIT: f64 = 1e30;

impl<V: Simd> RoadT<V> {
    /// The road `r` in every lane.
    pub fn splat(r: &RoadT<V::Scalar>) -> Self {
        Self {
            speed: r.speed,
            segments: r.segments.clone(),
            arcs: r.arcs.clone(),
            footprint: r.footprint,
            fillet2: r.fillet2,
            inv_fillet: r.inv_fillet,
            flat_first: V::Mask::splat(r.flat_first),
            near: r.near.map(V::splat),
            exit: r.exit.map(V::splat),
        }
    }

    /// Puts the tire's part of road `r` (the same event's) into lane `i`.
    pub fn set_lane(&mut self, i: usize, r: &RoadT<V::Scalar>) {
        self.flat_first.set_lane(i, r.flat_first);
        for (v, &x) in self
            .near
            .iter_mut()
            .chain(&mut self.exit)
            .zip(r.near.iter().chain(&r.exit))
        {
            v.set_lane(i, x);
        }
    }
}

impl<T: Real> RoadT<T> {
    /// The road of an event for a tire whose rays span +-`half_angle` and reach `reach` m
    /// ahead and behind.
    pub fn new(ev: &BumpEvent, half_angle: f64, reach: f64) -> Self {
        let road = Road::of_event(ev).expect("a model's road passed Road::of_event (Model::new)");
        Self::of_road(&road, ev.speed, half_angle, reach)
    }

    /// `road` crossed at `speed`, for the tire of [`RoadT::new`].
    pub fn of_road(road: &Road, speed: f64, half_angle: f64, reach: f64) -> Self {
        let c = |x: f64| T::c(x);
        let c2 = |v: [f64; 2]| v.map(c);
        let r = road.fillet_radius;
        let last = road.vertices.last().map_or(0.0, |v| v[0]);
        let [lo, hi] = road.footprint();
        Self {
            speed: c(speed),
            segments: road
                .segments
                .iter()
                .map(|s| {
                    let z = s.span.map(|x| s.slope * (x - s.anchor[0]) + s.anchor[1]);
                    SegmentT {
                        slope: c(s.slope),
                        anchor: c2(s.anchor),
                        span: c2(s.span),
                        normal: c2(s.normal),
                        heights: [c(z[0].min(z[1])), c(z[0].max(z[1]))],
                    }
                })
                .collect(),
            arcs: road
                .arcs
                .iter()
                .map(|a| ArcT {
                    centre: c2(a.centre),
                    span: c2(a.span),
                    convex: a.convex,
                    heights: [c(a.centre[1] - r), c(a.centre[1] + r)],
                })
                .collect(),
            footprint: [
                c(road.vertices[0][0]) - c(road.lead[0]),
                c(last) + c(road.lead[1]),
            ],
            fillet2: c(r * r),
            inv_fillet: c(if r > 0.0 { 1.0 / r } else { 0.0 }),
            flat_first: road.steepest() * half_angle.tan() < 1.0,
            near: [c(lo - reach), c(hi + reach)],
            exit: road
                .exit
                .map_or([c(NO_EXIT), c(0.0)], |[x, z]| [c(x + reach), c(z)]),
        }
    }
}

impl<V: Simd> RoadT<V> {
    /// Whether the flat-road level point x_flat lies off the footprint (the ray meets the
    /// flat road there, unless the road stands in its way).
    #[inline(always)]
    pub fn off_footprint(&self, x_flat: V) -> V::Mask {
        x_flat.simd_le(V::splat(self.footprint[0])) | x_flat.simd_ge(V::splat(self.footprint[1]))
    }

    /// Where the ray (s, -c) from the hub, meeting the flat road's level at `x_flat`,
    /// `rho_flat` from the hub, meets the road first: its lift (how much nearer than the flat
    /// level, rho_flat - rho), the road's upward normal there, and whether that is the flat
    /// road. `flat_valid`: the flat-level point is off the footprint, so the flat road is a
    /// candidate. The first hit is the largest lift among the flat road, every segment and
    /// every arc (a candidate wins only by a strictly larger lift, segments before arcs); a
    /// piece no lane's ray can reach (`tan`, the ray's tan(theta): [`Reach`]) is skipped.
    /// Found as a lift, the deflection carries no R0 - rho cancellation (which in f32 biased
    /// every hit by the rounding of R0 and h0, 1e-6 of the deflection).
    #[inline(always)]
    pub fn hit(
        &self,
        s: V,
        c: V,
        tan: V,
        x_flat: V,
        rho_flat: V,
        flat_valid: V::Mask,
    ) -> (V, [V; 2], V::Mask) {
        let sp = V::splat;
        let zero = V::lit(0.0);
        let mut lift = V::select(flat_valid, zero, V::lit(-NO_HIT));
        let mut normal = [zero, V::lit(1.0)];
        let mut on_flat = flat_valid;
        for seg in &self.segments {
            if !Reach::any(tan, x_flat, seg.span, seg.heights) {
                continue;
            }
            let l = line_lift(&seg.splat(), s, c, x_flat, rho_flat);
            let nearer = l.simd_gt(lift);
            lift = V::select(nearer, l, lift);
            // Written out: an array map here was left uninlined by the compiler in some builds
            // (4 M more instructions a lane event).
            normal = [
                V::select(nearer, sp(seg.normal[0]), normal[0]),
                V::select(nearer, sp(seg.normal[1]), normal[1]),
            ];
            on_flat = on_flat & !nearer;
        }
        for arc in &self.arcs {
            if !Reach::any(tan, x_flat, arc.span, arc.heights) {
                continue;
            }
            let arc = arc.splat::<V>();
            let l = arc_lift(&arc, sp(self.fillet2), s, c, x_flat, rho_flat);
            let nearer = l.simd_gt(lift);
            lift = V::select(nearer, l, lift);
            on_flat = on_flat & !nearer;
            // The road's upward normal at the hit, x_flat - lift u.
            let hx = x_flat - l * s - arc.centre[0];
            let hz = l * c - arc.centre[1];
            let sign = sp(if arc.convex {
                self.inv_fillet
            } else {
                -self.inv_fillet
            });
            normal = [
                V::select(nearer, sign * hx, normal[0]),
                V::select(nearer, sign * hz, normal[1]),
            ];
        }
        (lift, normal, on_flat)
    }

    /// The range of tan(theta) of the rays that can meet the road, from a hub `oz` above the
    /// flat road at `px`: those whose flat-road level point px + oz tan(theta) lies on the
    /// footprint. Every other ray meets the flat road first (`flat_first`); where that does
    /// not hold, or a lane in `near` has its hub at or below the road's level (or not a
    /// number, only in a diverging state), None: every ray. On lanes, each lane's range, a
    /// lane not in `near` given an empty one (+inf, -inf); lo > hi where no ray reaches the
    /// road.
    #[inline(always)]
    pub fn band_tangents(&self, oz: V, px: V, near: V::Mask) -> Option<(V, V)> {
        let above = oz.simd_gt(V::lit(0.0));
        if !self.flat_first.all() || (near & !above).any() {
            return None;
        }
        let lowest = V::select(
            near,
            (V::splat(self.footprint[0]) - px) / oz,
            V::lit(f64::INFINITY),
        );
        let highest = V::select(
            near,
            (V::splat(self.footprint[1]) - px) / oz,
            V::lit(f64::NEG_INFINITY),
        );
        Some((lowest, highest))
    }
}

impl<T: Real> SegmentT<T> {
    /// The same segment in every lane.
    #[inline(always)]
    fn splat<V: Simd<Scalar = T>>(&self) -> SegmentT<V> {
        SegmentT {
            slope: V::splat(self.slope),
            anchor: self.anchor.map(V::splat),
            span: self.span.map(V::splat),
            normal: self.normal.map(V::splat),
            heights: self.heights.map(V::splat),
        }
    }
}

impl<T: Real> ArcT<T> {
    /// The same arc in every lane.
    #[inline(always)]
    fn splat<V: Simd<Scalar = T>>(&self) -> ArcT<V> {
        ArcT {
            centre: self.centre.map(V::splat),
            span: self.span.map(V::splat),
            convex: self.convex,
            heights: self.heights.map(V::splat),
        }
    }
}

/// The lift of a ray over a segment's line: rho_flat - rho, how much nearer than the flat
/// level (met at x_flat, rho_flat from the hub) the ray (s, -c) meets the line, where that
/// hit lies within the span; -NO_HIT where it does not. The ray meets the line's upper side
/// only where c + slope s > 0 (MODEL.md 4.7). From the flat-road hit F: the line stands
/// slope (x_flat - x0) + z0 above it, and the ray climbs back c + slope s of that per unit
/// length.
#[inline(always)]
fn line_lift<V: Simd>(seg: &SegmentT<V>, s: V, c: V, x_flat: V, rho_flat: V) -> V {
    let den = c + seg.slope * s;
    let lift = (seg.slope * (x_flat - seg.anchor[0]) + seg.anchor[1]) / den;
    let x = x_flat - lift * s;
    let hit = den.simd_gt(V::lit(0.0))
        & lift.simd_le(rho_flat)
        & x.simd_ge(seg.span[0])
        & x.simd_le(seg.span[1]);
    V::select(hit, lift, V::lit(-NO_HIT))
}

/// The lift of a ray over an arc of radius^2 `r2` (see [`line_lift`]), or -NO_HIT: with
/// w = F - centre, the ray F - lift u meets the circle where lift = u.w +- sqrt(r^2 - (w x u)^2),
/// the larger root (nearer the hub) on a convex arc, the smaller on a concave one, within the
/// arc's span. The discriminant is formed as r^2 - (w x u)^2, which has no cancellation in f32.
#[inline(always)]
fn arc_lift<V: Simd>(arc: &ArcT<V>, r2: V, s: V, c: V, x_flat: V, rho_flat: V) -> V {
    let dx = x_flat - arc.centre[0];
    let cz = arc.centre[1];
    let along = s * dx + c * cz;
    let across = s * cz - c * dx;
    let disc = r2 - across * across;
    let root = disc.simd_sqrt();
    let lift = if arc.convex {
        along + root
    } else {
        along - root
    };
    let x = x_flat - lift * s;
    let hit = disc.simd_ge(V::lit(0.0))
        & lift.simd_le(rho_flat)
        & x.simd_ge(arc.span[0])
        & x.simd_le(arc.span[1]);
    V::select(hit, lift, V::lit(-NO_HIT))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rounded_bump_has_the_dimensions_of_model_md() {
        // MODEL.md 4.7: the apex stands 48.8 mm high; each foot's arc spans 4.5 mm of road,
        // from 2.4 mm before the corner; the apex's arc spans 8.9 mm.
        let g = Road::of_event(&BumpEvent::default()).unwrap();
        let top = g.top();
        assert!((top * 1e3 - 48.8).abs() < 0.05, "top {} mm", top * 1e3);
        let [foot, apex, end] = [g.arcs[0], g.arcs[1], g.arcs[2]];
        assert!((foot.span[0] * 1e3 + 2.4).abs() < 0.05);
        assert!(((foot.span[1] - foot.span[0]) * 1e3 - 4.5).abs() < 0.05);
        assert!(((apex.span[1] - apex.span[0]) * 1e3 - 8.9).abs() < 0.05);
        assert!(((end.span[1] - end.span[0]) * 1e3 - 4.5).abs() < 0.05);
        // The road is continuous with a continuous slope: each arc meets its straight
        // neighbours at the same height and slope (checked as a function of x).
        let h = |x: f64| g.height_at(x);
        for x in [
            foot.span[0],
            foot.span[1],
            apex.span[0],
            apex.span[1],
            end.span[0],
            end.span[1],
        ] {
            assert_smooth_at(&h, x);
        }
    }

    /// The height `h` and its slope continuous at `x` (a piece's end).
    pub(super) fn assert_smooth_at(h: &dyn Fn(f64) -> f64, x: f64) {
        let e = 1e-9;
        assert!((h(x - e) - h(x + e)).abs() < 1e-8, "height jumps at {x}");
        let slope = |x: f64| (h(x + 1e-7) - h(x - 1e-7)) / 2e-7;
        assert!(
            (slope(x - 1e-6) - slope(x + 1e-6)).abs() < 1e-3,
            "slope jumps at {x}"
        );
    }

    #[test]
    fn sharp_bump_is_the_triangle_itself() {
        // r_f = 0 (MODEL.md 1.0): no arcs, the flanks meet at the apex h high.
        let g = Road::bump(0.05, 0.2, 0.0);
        assert!(g.arcs.is_empty());
        assert_eq!(g.footprint(), [0.0, 0.2]);
        assert!((g.top() - 0.05).abs() < 1e-15);
        assert!((g.height_at(0.05) - 0.025).abs() < 1e-15);
        assert!((g.height_at(0.15) - 0.025).abs() < 1e-15);
        assert_eq!(g.height_at(-0.01), 0.0);
        assert_eq!(g.height_at(0.21), 0.0);
    }

    /// Every piece a ray cannot reach by [`Reach`] gives no hit, over rays of every angle from
    /// hubs before, over and past the bump, in f64 and in f32: skipping it changes nothing.
    fn unreachable_pieces_give_no_hit<T: Real>() {
        let road = RoadT::<T>::new(&BumpEvent::default(), 0.9, 0.3);
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        let mut uniform = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut skipped, mut hits) = (0, 0);
        for _ in 0..20_000 {
            let theta = (uniform() - 0.5) * 1.8;
            let oz = 0.24 + 0.1 * uniform();
            let px = -0.4 + 1.0 * uniform();
            let (s, c) = (T::c(theta.sin()), T::c(theta.cos()));
            let tan = T::c(theta.tan());
            let x_flat = T::c(px) + T::c(oz) * tan;
            let rho_flat = T::c(oz) / c;
            for seg in &road.segments {
                let l = line_lift(seg, s, c, x_flat, rho_flat);
                if !Reach::any(tan, x_flat, seg.span, seg.heights) {
                    skipped += 1;
                    assert_eq!(l, T::c(-NO_HIT), "segment {seg:?} hit at {theta} {px}");
                } else if l > T::c(-NO_HIT) {
                    hits += 1;
                }
            }
            for arc in &road.arcs {
                let l = arc_lift(arc, road.fillet2, s, c, x_flat, rho_flat);
                if !Reach::any(tan, x_flat, arc.span, arc.heights) {
                    skipped += 1;
                    assert_eq!(l, T::c(-NO_HIT), "arc {arc:?} hit at {theta} {px}");
                } else if l > T::c(-NO_HIT) {
                    hits += 1;
                }
            }
        }
        assert!(
            skipped > 50_000 && hits > 2_000,
            "{skipped} skipped, {hits} hits"
        );
    }

    #[test]
    fn pieces_out_of_a_rays_reach_give_no_hit_f64() {
        unreachable_pieces_give_no_hit::<f64>();
    }

    #[test]
    fn pieces_out_of_a_rays_reach_give_no_hit_f32() {
        unreachable_pieces_give_no_hit::<f32>();
    }
}
