//! Candidates with cars of their own on the SIMD lanes (MODEL.md 2.1): every lane of a pack a
//! different car, over factors of the joints, the masses, the module, the tire and the
//! progression, on a bump and on a step; the f64 lanes give the CPU reference's evaluations
//! bit for bit, the f32 lanes the f32 mirror's, and a car with no solution is flagged in its
//! own row.

use silentblock::backend::vector::{Isa, VectorBackend};
use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision};
use silentblock::model::params::{Access, Factor, Place, Scale};
use silentblock::model::params::{Params, RoadKind};
use silentblock::model::{Design, Evaluation, Model};

use crate::batch::bits;

/// A factor of `name` between `lo` and `hi` (SI units, or mm offsets of a joint) at the
/// scenario's value `baseline`, in the slot `index` (None: every slot) of `access`.
fn factor(name: &str, [lo, hi]: [f64; 2], baseline: f64, place: (Access, Option<usize>)) -> Factor {
    let joint = name.starts_with('a') || name.starts_with('p');
    Factor {
        name: name.into(),
        field: name.into(),
        unit: if joint { "mm" } else { "" },
        lo,
        hi,
        scale: Scale::Linear,
        baseline,
        place: Place {
            access: place.0,
            index: place.1,
            si: if joint { 1e-3 } else { 1.0 },
            offset: joint,
        },
    }
}

/// `x` of the scenario within +-`share` of it.
fn around(x: f64, share: f64) -> [f64; 2] {
    [x * (1.0 - share), x * (1.0 + share)]
}

/// The paper's car with progressive bushings and fifteen factors, the last the carrier's
/// inertia I_xx (which a design can make not positive definite).
fn params() -> Params {
    let mut p = Model::paper().params.clone();
    p.bushings.progression = Some([2e-3; 5]);
    p.event.steps = 3000;
    let (v, md, t) = (p.vehicle.clone(), p.module.clone(), p.tire.clone());
    p.design.factors = vec![
        factor(
            "a4_y",
            [-5.0, 5.0],
            0.0,
            (|p| Some(&mut p.vehicle.body_points[3][..]), Some(1)),
        ),
        factor(
            "p2_x",
            [-5.0, 5.0],
            0.0,
            (|p| Some(&mut p.vehicle.carrier_points[1][..]), Some(0)),
        ),
        factor(
            "a1_z",
            [-5.0, 5.0],
            0.0,
            (|p| Some(&mut p.vehicle.body_points[0][..]), Some(2)),
        ),
        factor(
            "sprung_mass",
            around(v.sprung_mass, 0.2),
            v.sprung_mass,
            (
                |p| Some(std::slice::from_mut(&mut p.vehicle.sprung_mass)),
                None,
            ),
        ),
        factor(
            "carrier_mass",
            around(v.carrier_mass, 0.2),
            v.carrier_mass,
            (
                |p| Some(std::slice::from_mut(&mut p.vehicle.carrier_mass)),
                None,
            ),
        ),
        factor(
            "gravity",
            around(v.gravity, 0.1),
            v.gravity,
            (|p| Some(std::slice::from_mut(&mut p.vehicle.gravity)), None),
        ),
        factor(
            "coil_rate",
            around(md.coil_rate, 0.2),
            md.coil_rate,
            (
                |p| Some(std::slice::from_mut(&mut p.module.coil_rate)),
                None,
            ),
        ),
        factor(
            "bumper_gap",
            around(md.bumper_gap, 0.5),
            md.bumper_gap,
            (
                |p| Some(std::slice::from_mut(&mut p.module.bumper_gap)),
                None,
            ),
        ),
        factor(
            "damper_low",
            around(md.damper_extension.low, 0.3),
            md.damper_extension.low,
            (
                |p| Some(std::slice::from_mut(&mut p.module.damper_extension.low)),
                None,
            ),
        ),
        factor(
            "radius",
            around(t.unloaded_radius, 0.05),
            t.unloaded_radius,
            (
                |p| Some(std::slice::from_mut(&mut p.tire.unloaded_radius)),
                None,
            ),
        ),
        factor(
            "half_angle",
            around(t.ray_half_angle, 0.05),
            t.ray_half_angle,
            (
                |p| Some(std::slice::from_mut(&mut p.tire.ray_half_angle)),
                None,
            ),
        ),
        factor(
            "vertical_rate",
            around(t.vertical_rate, 0.2),
            t.vertical_rate,
            (
                |p| Some(std::slice::from_mut(&mut p.tire.vertical_rate)),
                None,
            ),
        ),
        factor(
            "interradial",
            around(t.interradial_ratio, 0.2),
            t.interradial_ratio,
            (
                |p| Some(std::slice::from_mut(&mut p.tire.interradial_ratio)),
                None,
            ),
        ),
        factor(
            "progression",
            [1e-3, 5e-3],
            2e-3,
            (
                |p| p.bushings.progression.as_mut().map(|a| &mut a[..]),
                None,
            ),
        ),
        factor(
            "inertia_xx",
            around(v.carrier_inertia[0], 0.2),
            v.carrier_inertia[0],
            (|p| Some(&mut p.vehicle.carrier_inertia[..]), Some(0)),
        ),
    ];
    p
}

/// Random cars (each its own: every factor drawn), one at the scenario's values and one
/// without a solution (a negative I_xx) in between, on `model`'s factors.
fn designs(model: &Model) -> (Vec<Design>, usize) {
    let space = &model.params.design;
    let dims = 5 + space.factors.len();
    let mut state = 0x9e37_79b9_7f4a_7c15_u64;
    let mut uniform = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut designs: Vec<Design> = (0..37)
        .map(|_| {
            let u: Vec<f64> = (0..dims).map(|_| uniform()).collect();
            Design::from_unit(&u, space)
        })
        .collect();
    designs.insert(5, Design::baseline(space));
    let mut bad: Vec<f64> = designs[0].factor_values(space).collect();
    *bad.last_mut().unwrap() = -1.0;
    designs.insert(11, Design::unchecked(*designs[1].k()).with_factors(bad));
    (designs, 11)
}

/// The instruction sets this CPU can run.
fn isas() -> Vec<Isa> {
    let mut v = vec![Isa::Baseline];
    if Isa::detect() == Isa::Avx2 {
        v.push(Isa::Avx2);
    }
    v
}

/// Asserts `got` is `want` bit for bit: every output of every event, the K&C results (their
/// Debug text, so that NaN equals NaN) and the status.
fn assert_same(got: &[Vec<Evaluation>], want: &[Vec<Evaluation>], what: &str) {
    assert_eq!(got.len(), want.len());
    for (e, (g, w)) in got.iter().zip(want).enumerate() {
        assert_eq!(g.len(), w.len());
        for (d, (g, w)) in g.iter().zip(w).enumerate() {
            assert_eq!(
                bits(&g.dynamic),
                bits(&w.dynamic),
                "{what}: event {e}, design {d}"
            );
            assert_eq!(format!("{:?}", g.dynamic), format!("{:?}", w.dynamic));
            assert_eq!(
                format!("{:?}", g.kc),
                format!("{:?}", w.kc),
                "{what}: {e} {d}"
            );
            assert_eq!(g.design, w.design);
        }
    }
}

#[test]
fn lanes_of_different_cars_give_the_reference_bit_for_bit() {
    let bump = Model::new(params()).unwrap();
    let mut p = params();
    p.event.road = RoadKind::of("ramp", &[0.04, 0.08]);
    let step = Model::new(p).unwrap();
    let models = [&bump, &step];
    let (designs, bad) = designs(&bump);
    for precision in [Precision::F64, Precision::F32] {
        let want = CpuBackend::new(precision)
            .evaluate_events(&models, &designs, &NoProgress)
            .unwrap();
        for (e, evals) in want.iter().enumerate() {
            // The car without a solution in its own row; every other one ran its event.
            for (d, ev) in evals.iter().enumerate() {
                let ok = ev.dynamic.is_ok();
                assert_eq!(ok, d != bad, "{precision:?} event {e}, design {d}: {ev:?}");
            }
        }
        // Every design is its own car, and the cars differ in their outputs, so no lane could
        // pass for another.
        let cars: std::collections::BTreeSet<Vec<u64>> = designs
            .iter()
            .map(|d| d.factors().iter().map(|x| x.to_bits()).collect())
            .collect();
        assert_eq!(cars.len(), designs.len());
        let r4: std::collections::BTreeSet<u64> = want[0]
            .iter()
            .filter_map(|e| e.dynamic.outputs().map(|o| o.r4.to_bits()))
            .collect();
        assert_eq!(r4.len(), designs.len() - 1);
        for isa in isas() {
            let got = VectorBackend::with_isa(precision, isa)
                .evaluate_events(&models, &designs, &NoProgress)
                .unwrap();
            assert_same(&got, &want, &format!("{precision:?} {isa:?}"));
        }
    }
}
