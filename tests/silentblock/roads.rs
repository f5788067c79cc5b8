//! The checks of MODEL.md section 6 on the roads of 1.2 (pothole, ramp, and the other kinds),
//! with its tolerances: at C0, dt = 1e-4 s, lead 0.5 m, 60 km/h, 10 mm fillets.

use silentblock::model::dynamics::{Candidate, ModelT};
use silentblock::model::event::simulate;
use silentblock::model::params::RoadKind;
use silentblock::model::{Design, Model, ModelError, Params};

use crate::physics::ok;

fn pothole() -> RoadKind {
    RoadKind::of("pothole", &[0.03, 0.06, 0.28])
}

fn ramp_up() -> RoadKind {
    RoadKind::of("ramp", &[0.04, 0.08])
}

fn model(road: RoadKind, step: f64) -> Model {
    let mut p = Params::default();
    p.event.road = road;
    p.event.steps = (1.0 / step).round() as u32;
    p.event.step = step;
    Model::new(p).unwrap()
}

/// The event at C0 in f64.
fn run(m: &Model) -> silentblock::model::Outcome {
    simulate(&ModelT::<f64>::new(m), &Candidate::new(m, &c0(m)))
}

fn c0(m: &Model) -> Design {
    Design::baseline(&m.params.design)
}

#[test]
fn the_pothole_at_c0_matches_the_independent_implementation() {
    let m = model(pothole(), 1e-4);
    let o = run(&m);
    let o = ok(&o);
    // MODEL.md 1.2: r4 = 0.59585, Fz from 0 (the wheel leaves the road) to 11.68 kN, module
    // extension -20.76 .. 21.51 mm.
    assert!((o.r4 / 0.59585 - 1.0).abs() < 1e-4, "r4 = {}", o.r4);
    assert!(o.tire_fz_min.abs() < 1e-6, "Fz min = {}", o.tire_fz_min);
    assert!(
        (o.tire_fz_max - 11680.0).abs() < 5.0,
        "Fz max = {}",
        o.tire_fz_max
    );
    assert!(
        (o.module_ext_min * 1e3 + 20.76).abs() < 0.01,
        "ext min = {}",
        o.module_ext_min
    );
    assert!(
        (o.module_ext_max * 1e3 - 21.51).abs() < 0.01,
        "ext max = {}",
        o.module_ext_max
    );
}

#[test]
fn the_pothole_trace_matches_the_golden_time_history() {
    // A copy of shared/golden/c0_pothole_trace.csv (MODEL.md 1.2).
    let [ax, ext, fz] =
        crate::physics::golden_deviation("c0_pothole_trace.csv", &model(pothole(), 1e-4));
    eprintln!("pothole trace: max |a_x - golden| {ax:e} m/s^2, ext {ext:e} m, Fz {fz:e} N");
    assert!(ax < 1e-4, "max |a_x - golden| = {ax:e} m/s^2");
    assert!(ext < 1e-7, "max |ext - golden| = {ext:e} m");
    assert!(fz < 1e-1, "max |Fz - golden| = {fz:e} N");
}

#[test]
fn the_ramp_up_at_c0_matches_the_independent_implementation() {
    let m = model(ramp_up(), 1e-4);
    let o = run(&m);
    let o = ok(&o);
    // MODEL.md 1.2: r4 = 1.27976, Fz from 457.1 N, module extension down to -59.16 mm (the
    // jounce bumper engages).
    assert!((o.r4 / 1.27976 - 1.0).abs() < 1e-4, "r4 = {}", o.r4);
    assert!(
        (o.tire_fz_min - 457.1).abs() < 0.5,
        "Fz min = {}",
        o.tire_fz_min
    );
    assert!(
        (o.module_ext_min * 1e3 + 59.16).abs() < 0.01,
        "ext min = {}",
        o.module_ext_min
    );
    assert!(o.bumper_engaged);
}

#[test]
fn halving_dt_changes_r4_by_less_than_1e_minus_4_on_every_kind() {
    for kind in every_other_kind() {
        let r4 = |step: f64| {
            let m = model(kind.clone(), step);
            ok(&run(&m)).r4
        };
        let (a, b) = (r4(1e-4), r4(5e-5));
        let change = (a / b - 1.0).abs();
        eprintln!(
            "{}: r4 {a} at 1e-4 s, {b} at 5e-5 s: {change:.1e}",
            kind.name()
        );
        assert!(change < 1e-4, "{kind:?}: r4 {a} vs {b}");
    }
}

#[test]
fn a_profile_past_the_slope_rule_is_refused_naming_its_segment() {
    let mut p = Params::default();
    p.event.road = RoadKind::of("pothole", &[0.05, 0.02, 0.3]);
    let e = Model::new(p).unwrap_err();
    assert!(matches!(e, ModelError::Road(_)), "{e}");
    let text = e.to_string();
    assert!(
        text.contains("segment 1") && text.contains("-2.5000"),
        "{text}"
    );
}

/// The roads other than the paper's triangle, each once.
fn every_other_kind() -> Vec<RoadKind> {
    vec![
        pothole(),
        ramp_up(),
        RoadKind::of("ramp", &[-0.04, 0.08]),
        RoadKind::of("trapezoid", &[0.1, 0.3]),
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
fn the_lanes_and_the_kernel_run_every_road_as_the_reference_does() {
    use silentblock::backend::vector::VectorBackend;
    use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision};
    use silentblock::run::row::{ResultRow, Source};
    use silentblock::run::verify::agreement;
    use silentblock::search::sample::uniform_log;

    let mut gpu =
        crate::common::gpu("the_lanes_and_the_kernel_run_every_road_as_the_reference_does");
    for kind in every_other_kind() {
        let m = model(kind.clone(), 1e-4);
        let designs = uniform_log(&m.params.design, 24, 5);
        let reference = CpuBackend::new(Precision::F64)
            .evaluate(&m, &designs, &NoProgress)
            .unwrap();
        let lanes = VectorBackend::new(Precision::F64)
            .evaluate(&m, &designs, &NoProgress)
            .unwrap();
        for (i, (a, b)) in lanes.iter().zip(&reference).enumerate() {
            assert_eq!(
                format!("{:?}", a.dynamic),
                format!("{:?}", b.dynamic),
                "{} design {i}: the f64 lanes are the reference's, bit for bit",
                kind.name()
            );
        }
        let Some(g) = gpu.as_mut() else {
            continue;
        };
        let got = g.evaluate(&m, &designs, &NoProgress).unwrap();
        let rows = |e: &[silentblock::backend::Evaluation], precision| {
            let source = Source {
                backend: String::new(),
                precision,
            };
            ResultRow::batch(e, &m.params.design, &source)
        };
        let a = agreement(
            &rows(&got, Precision::F32),
            &rows(&reference, Precision::F64),
        );
        eprintln!(
            "{}: GPU against the reference, r4 max rel err {:.2e} over {} designs",
            kind.name(),
            a.r4_max_rel_err,
            a.compared
        );
        assert_eq!(a.compared + a.diverged, designs.len(), "{}", kind.name());
        assert!(a.passes(), "{}: {:?}", kind.name(), a.failures);
    }
}

#[test]
fn r4_on_the_pothole_is_smooth_in_k1() {
    // MODEL.md 6's scan on the triangle, here on the pothole (the wheel leaves the road in it).
    let (worst, k1) = crate::physics::k1_scan(&model(pothole(), 1e-4));
    eprintln!("pothole: largest second difference of r4 {worst:e} at k1 = {k1}");
    assert!(
        worst < 1e-5,
        "second difference {worst:e} of r4 at k1 = {k1} kN/mm"
    );
}

#[test]
fn past_a_step_the_tire_on_its_level_is_the_road_walk() {
    // Past the exit of a step up and a step down, the tire's force is the flat road's with
    // the hub lowered by the step's level: the full walk over every road piece gives the
    // same force to rounding, over hub heights from lifted off to 40 mm deflected, at rest
    // and moving.
    for rise in [0.04, -0.04] {
        let m = model(RoadKind::of("ramp", &[rise, 0.08]), 1e-4);
        let mt = ModelT::<f64>::new(&m);
        let (road, tire) = (&mt.road, &mt.tire);
        assert!(
            road.exit[0] < road.near[1],
            "the exit lies inside the run-out"
        );
        assert_eq!(road.exit[1], rise);
        let mut compared = 0;
        for px in [road.exit[0] + 1e-6, road.exit[0] + 0.05, road.exit[0] + 2.0] {
            for dz in [-0.04, -0.02, -0.005, 0.0, 0.01, 0.05] {
                for vz in [-0.5, 0.0, 0.3] {
                    let z = rise + dz;
                    let shifted = silentblock::model::dynamics::tire_force(
                        &mt,
                        0.0 - px,
                        [0.0, z],
                        [0.0, vz],
                    );
                    let flat = tire.flat_road_force(z, vz);
                    let [fx, fz] = tire.road_correction(road, [0.0, z], [0.0, vz], px, true);
                    let walk = [fx, flat + fz];
                    let scale = walk[1].abs().max(1.0);
                    assert!(
                        (shifted[1] - walk[1]).abs() <= 1e-9 * scale,
                        "rise {rise} px {px} dz {dz} vz {vz}: {shifted:?} vs {walk:?}"
                    );
                    assert!(
                        (shifted[0] - walk[0]).abs() <= 1e-9 * scale,
                        "fx {shifted:?} vs {walk:?}"
                    );
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, 54);
    }
}
