//! The kernel on one batch of many distinct cars (MODEL.md 2.1): the car table holds each
//! distinct car once and every candidate reads its own. Over factors on the joints, the
//! masses, the module, the tire, the loss factor and the progression, the batch agrees with
//! the CPU reference (f64 and f32) within the GPU's tolerances, gives every candidate what
//! its car alone gives bit for bit (its rays read from the storage table in the batch, from
//! the uniform one alone), and flags a car with no solution in its own row.

use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision};
use silentblock::model::{Design, Evaluation, Model};
use silentblock::scenario;
use silentblock::search::sample::uniform_log;

use crate::batch::bits;
use crate::factors::factor;
use crate::gpu::agree;

/// A study of 0.25 s through the bump with sixteen factors, `head` its first lines (the
/// progression switched on, or not); the last factor, I_xy, can make the carrier's inertia
/// indefinite.
fn study(head: &str, progression: bool) -> Model {
    let mut text = format!("{head}[event]\nduration_s = 0.25\n");
    text += &[
        factor("vehicle.a4_mm.y", -4.0, 4.0, "linear"),
        factor("vehicle.b2_mm.x", -3.0, 3.0, "linear"),
        factor("vehicle.c1_mm.z", -3.0, 3.0, "linear"),
        factor("vehicle.sprung_mass_kg", 380.0, 500.0, "linear"),
        factor("vehicle.carrier_mass_kg", 15.0, 22.0, "linear"),
        factor("vehicle.wheel_inertia_yy_kg_m2", 1.0, 1.8, "linear"),
        factor("module.coil_rate_n_per_mm", 25.0, 40.0, "log"),
        factor("module.bumper_gap_mm", 20.0, 60.0, "linear"),
        factor(
            "module.damper_compression.low_n_s_per_m",
            1000.0,
            3000.0,
            "log",
        ),
        factor("tire.unloaded_radius_mm", 305.0, 325.0, "linear"),
        factor("tire.ray_half_angle_deg", 57.0, 63.0, "linear"),
        factor("tire.vertical_rate_n_per_mm", 220.0, 340.0, "log"),
        factor("tire.interradial_ratio", 0.3, 0.7, "linear"),
        factor("bushings.loss_factor_s[2]", 1e-4, 2e-3, "log"),
    ]
    .concat();
    if progression {
        text += &factor("bushings.progression_mm[4]", 0.5, 20.0, "log");
    }
    text += &factor("vehicle.carrier_inertia_kg_m2.xy", -3.0, 3.0, "linear");
    let s = scenario::parse(&text, "cars.toml").unwrap_or_else(|e| panic!("{e}"));
    Model::new(s.params).unwrap()
}

/// `n` random cars (I_xy within +-0.05 kg m^2, where the inertia stays positive definite),
/// the scenario's car among them, and one with I_xy = 3 kg m^2 (no solution) at `bad`.
fn designs(m: &Model, n: usize, bad: usize) -> Vec<Design> {
    let space = &m.params.design;
    let mut ds: Vec<Design> = uniform_log(space, n, 41)
        .into_iter()
        .map(|d| {
            let mut f = d.factors().to_vec();
            *f.last_mut().unwrap() *= 0.05 / 3.0;
            d.with_factors(f)
        })
        .collect();
    ds.insert(3, Design::baseline(space));
    let mut f = ds[0].factors().to_vec();
    *f.last_mut().unwrap() = 3.0;
    ds.insert(bad, ds[1].clone().with_factors(f));
    ds
}

#[test]
fn the_kernel_runs_a_batch_of_distinct_cars_as_each_car_alone() {
    let Some(mut g) =
        crate::common::gpu("the_kernel_runs_a_batch_of_distinct_cars_as_each_car_alone")
    else {
        return;
    };
    for (head, progression) in [("", false), ("[bushings]\nprogression_mm = 2.0\n", true)] {
        let m = study(head, progression);
        let bad = 7;
        let ds = designs(&m, 22, bad);
        let gpu = g.evaluate(&m, &ds, &NoProgress).unwrap();
        let c64 = CpuBackend::new(Precision::F64)
            .evaluate(&m, &ds, &NoProgress)
            .unwrap();
        let c32 = CpuBackend::new(Precision::F32)
            .evaluate(&m, &ds, &NoProgress)
            .unwrap();
        let what = format!("progression {progression}");
        // The cars without a solution (the indefinite inertia, and any whose tire the road
        // does not take) each in its own row, the same on every backend.
        let no_car = |e: &[Evaluation]| -> Vec<usize> {
            (0..e.len())
                .filter(|&d| e[d].dynamic.status_word() == "no_car")
                .collect()
        };
        let flagged = no_car(&gpu);
        assert!(flagged.contains(&bad), "{what}: {flagged:?}");
        assert!(flagged.len() <= 2, "{what}: {flagged:?}");
        assert_eq!(no_car(&c64), flagged, "{what}");
        assert_eq!(no_car(&c32), flagged, "{what}");
        let ok = |e: &[Evaluation]| -> Vec<Evaluation> {
            (0..e.len())
                .filter(|d| !flagged.contains(d))
                .map(|d| e[d].clone())
                .collect()
        };
        // Within the tolerances of the kernel's agreement with the reference on one car
        // (gpu.rs): every output, r4 within 3e-5 of f64 and 1e-5 of f32.
        let a = agree(&m, &ok(&gpu), &ok(&c64));
        assert_eq!(
            a.compared,
            ds.len() - flagged.len(),
            "{what}: every car completes"
        );
        assert!(a.passes(), "{what}: {:?}", a.failures);
        assert!(a.r4_max_rel_err < 3e-5, "{what}: r4 {:e}", a.r4_max_rel_err);
        for o in &a.outputs {
            let tol = if o.name == "tire_fz_min_N" {
                1e-3
            } else {
                1e-4
            };
            assert!(o.max < tol, "{what}: {}: max err {:e}", o.name, o.max);
        }
        let b = agree(&m, &ok(&gpu), &ok(&c32));
        assert!(
            b.r4_max_rel_err < 1e-5,
            "{what}: vs f32 {:e}",
            b.r4_max_rel_err
        );
        // The cars differ: no two candidates share r4.
        let mut r4: Vec<u64> = ok(&gpu)
            .iter()
            .map(|e| e.dynamic.outputs().unwrap().r4.to_bits())
            .collect();
        r4.sort();
        r4.dedup();
        assert_eq!(r4.len(), ds.len() - flagged.len(), "{what}");
        // Each candidate as its car alone, bit for bit: the batch's 22 tires do not fit the
        // uniform ray table, a car alone does.
        for (d, design) in ds.iter().enumerate().filter(|(d, _)| !flagged.contains(d)) {
            let car = m.car(design).unwrap();
            let alone = g
                .evaluate(&car, &[Design::unchecked(*design.k())], &NoProgress)
                .unwrap()
                .remove(0);
            assert_eq!(
                bits(&gpu[d].dynamic),
                bits(&alone.dynamic),
                "{what}: design {d}"
            );
            assert_eq!(
                format!("{:?}", gpu[d].kc),
                format!("{:?}", alone.kc),
                "{what}: {d}"
            );
        }
    }
}

/// Cars that differ in their joints alone share their tire's rays: the batch's table holds one
/// ray table per distinct tire (on lavapipe then the uniform one), and every candidate still
/// gets what its car alone gives, bit for bit. Here 12 cars on three tire rates: 12 records,
/// 3 ray tables.
#[test]
fn cars_of_one_tire_share_its_ray_table() {
    let Some(mut g) = crate::common::gpu("cars_of_one_tire_share_its_ray_table") else {
        return;
    };
    let text = String::from("[event]\nduration_s = 0.25\n")
        + &factor("vehicle.a4_mm.y", -4.0, 4.0, "linear")
        + &factor("vehicle.b2_mm.x", -3.0, 3.0, "linear")
        + &factor("tire.vertical_rate_n_per_mm", 220.0, 340.0, "linear");
    let s = scenario::parse(&text, "joints.toml").unwrap_or_else(|e| panic!("{e}"));
    let m = Model::new(s.params).unwrap();
    let space = &m.params.design;
    let ds: Vec<Design> = uniform_log(space, 12, 5)
        .into_iter()
        .enumerate()
        .map(|(i, d)| {
            let mut f = d.factors().to_vec();
            f[2] = [240.0, 280.0, 320.0][i % 3];
            d.with_factors(f)
        })
        .collect();
    let batch = g.evaluate(&m, &ds, &NoProgress).unwrap();
    assert_eq!(g.last_batch.records, 12);
    assert_eq!(g.last_batch.ray_tables, 3);
    for (d, design) in ds.iter().enumerate() {
        let car = m.car(design).unwrap();
        let alone = g
            .evaluate(&car, &[Design::unchecked(*design.k())], &NoProgress)
            .unwrap()
            .remove(0);
        assert_eq!(g.last_batch.ray_tables, 1);
        assert!(batch[d].dynamic.outputs().is_some(), "design {d} runs");
        assert_eq!(bits(&batch[d].dynamic), bits(&alone.dynamic), "design {d}");
        assert_eq!(
            format!("{:?}", batch[d].kc),
            format!("{:?}", alone.kc),
            "design {d}"
        );
    }
}
