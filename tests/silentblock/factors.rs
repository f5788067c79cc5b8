//! Design factors (MODEL.md 2.1, 1.4): the reference cases of MODEL.md 6, a factor at its
//! scenario value changing nothing on any backend, a car with no solution flagged alone, and
//! `--factor` on the command line.

use std::process::Command;

use silentblock::backend::{Backend, CpuBackend, Evaluation, NoProgress, Precision, VectorBackend};
use silentblock::model::{Design, Model};
use silentblock::scenario;
use silentblock::search::sample::uniform_log;

use crate::batch::bits;

fn model(text: &str) -> Model {
    let s = scenario::parse(text, "f.toml").unwrap_or_else(|e| panic!("{e}"));
    Model::new(s.params).unwrap()
}

pub(crate) fn factor(field: &str, lo: f64, hi: f64, scale: &str) -> String {
    format!("[[factors]]\nfield = {field:?}\nlo = {lo:?}\nhi = {hi:?}\nscale = {scale:?}\n")
}

/// Every number of an evaluation, bit for bit (NaN included).
fn eval_bits(e: &Evaluation) -> Vec<u64> {
    let kc = &e.kc;
    let mut v: Vec<u64> = [kc.r1, kc.r2, kc.r3, kc.r5]
        .iter()
        .flat_map(|c| [c.response, c.residual])
        .chain([kc.longitudinal_compliance])
        .map(f64::to_bits)
        .collect();
    v.extend(bits(&e.dynamic));
    v
}

fn design(m: &Model, values: &[f64]) -> Design {
    Design::from_kn_per_mm(values, &m.params.design).unwrap()
}

#[test]
fn the_reference_cases_of_model_md_6_land_within_1e_4() {
    // A2 moved 5 mm up.
    let m = model(&factor("vehicle.a2_mm.z", -10.0, 10.0, "linear"));
    let e = CpuBackend::new(Precision::F64)
        .evaluate(
            &m,
            &[design(&m, &[5.0, 8.0, 1.5, 3.0, 1.5, 5.0])],
            &NoProgress,
        )
        .unwrap()
        .remove(0);
    let o = e.dynamic.outputs().expect("ok");
    let deg = f64::to_degrees;
    for (got, want) in [
        (deg(e.kc.r1.response), 0.15069),
        (deg(e.kc.r2.response), 0.02675),
        (deg(e.kc.r3.response), -0.08304),
        (deg(e.kc.r5.response), -0.31107),
        (e.kc.longitudinal_compliance * 1e6, 0.9427),
        (o.r4, 0.40036),
        (o.tire_fz_min / 1e3, 0.1891),
        (o.tire_fz_max / 1e3, 9.689),
    ] {
        assert!((got - want).abs() < 1e-4, "{got} vs {want}");
    }
    // delta_p = 1..5 mm on rods 1..5, each rod's progression a factor.
    let text = "[bushings]\nprogression_mm = 2.0\n".to_string()
        + &(1..=5)
            .map(|i| factor(&format!("bushings.progression_mm[{i}]"), 0.5, 20.0, "log"))
            .collect::<String>();
    let m = model(&text);
    let d = design(&m, &[5.0, 8.0, 1.5, 3.0, 1.5, 1.0, 2.0, 3.0, 4.0, 5.0]);
    let e = CpuBackend::new(Precision::F64)
        .evaluate(&m, &[d], &NoProgress)
        .unwrap()
        .remove(0);
    for (got, want) in [
        (deg(e.kc.r1.response), 0.15158),
        (deg(e.kc.r5.response), -0.30399),
        (e.kc.longitudinal_compliance * 1e6, 0.9242),
        (e.dynamic.outputs().expect("ok").r4, 0.36097),
    ] {
        assert!((got - want).abs() < 1e-4, "{got} vs {want}");
    }
}

/// A study of factors over joints, masses, the module, the tire and the bushings.
fn varied() -> String {
    [
        factor("vehicle.a4_mm.y", -4.0, 4.0, "linear"),
        factor("vehicle.b4_mm.x", -3.0, 3.0, "linear"),
        factor("vehicle.sprung_mass_kg", 400.0, 500.0, "linear"),
        factor("vehicle.carrier_mass_kg", 15.0, 22.0, "linear"),
        factor("module.coil_rate_n_per_mm", 25.0, 40.0, "log"),
        factor(
            "module.damper_compression.low_n_s_per_m",
            1000.0,
            3000.0,
            "log",
        ),
        factor("tire.vertical_rate_n_per_mm", 220.0, 340.0, "log"),
        factor("tire.unloaded_radius_mm", 300.0, 330.0, "linear"),
        factor("bushings.loss_factor_s[2]", 1e-4, 2e-3, "log"),
    ]
    .concat()
}

#[test]
fn a_factor_at_its_scenario_value_changes_nothing_on_any_backend() {
    let plain = model("");
    let with = model(&varied());
    let ks = uniform_log(&plain.params.design, 13, 5);
    let at_c0: Vec<Design> = ks
        .iter()
        .map(|d| {
            d.clone()
                .with_factors(Design::baseline(&with.params.design).factors().to_vec())
        })
        .collect();
    let mut backends: Vec<Box<dyn Backend>> = vec![
        Box::new(CpuBackend::new(Precision::F64)),
        Box::new(CpuBackend::new(Precision::F32)),
        Box::new(VectorBackend::new(Precision::F64)),
        Box::new(VectorBackend::new(Precision::F32)),
    ];
    for b in &mut backends {
        let want = b.evaluate(&plain, &ks, &NoProgress).unwrap();
        let got = b.evaluate(&with, &at_c0, &NoProgress).unwrap();
        for (w, g) in want.iter().zip(&got) {
            assert_eq!(eval_bits(w), eval_bits(g), "{}", b.describe());
        }
    }
    if let Some(mut g) =
        crate::common::gpu("a_factor_at_its_scenario_value_changes_nothing_on_any_backend")
    {
        let want = g.evaluate(&plain, &ks, &NoProgress).unwrap();
        let got = g.evaluate(&with, &at_c0, &NoProgress).unwrap();
        for (w, e) in want.iter().zip(&got) {
            assert_eq!(eval_bits(w), eval_bits(e), "gpu");
        }
    }
}

#[test]
fn every_backend_gives_each_candidate_its_own_car() {
    // Random cars: each candidate's outputs are those of a study whose file holds its car.
    let with = model(&varied());
    let designs = uniform_log(&with.params.design, 9, 17);
    let reference = CpuBackend::new(Precision::F64)
        .evaluate(&with, &designs, &NoProgress)
        .unwrap();
    let lanes = VectorBackend::new(Precision::F64)
        .evaluate(&with, &designs, &NoProgress)
        .unwrap();
    for (d, (r, l)) in designs.iter().zip(reference.iter().zip(&lanes)) {
        assert!(r.dynamic.is_ok(), "{d:?}");
        assert_eq!(eval_bits(r), eval_bits(l), "lanes: {d:?}");
        let car = with.car(d).unwrap();
        let alone = CpuBackend::new(Precision::F64)
            .evaluate(&car, &[Design::unchecked(*d.k())], &NoProgress)
            .unwrap()
            .remove(0);
        assert_eq!(eval_bits(r), eval_bits(&alone), "{d:?}");
    }
    // The cars differ: no two candidates share r4.
    let mut r4: Vec<u64> = reference
        .iter()
        .map(|e| e.dynamic.outputs().unwrap().r4.to_bits())
        .collect();
    r4.sort();
    r4.dedup();
    assert_eq!(r4.len(), designs.len());
}

#[test]
fn a_car_without_solution_is_flagged_in_its_own_row_alone() {
    // I_xy = 3 kg m^2 makes the carrier's inertia indefinite (about its centre of mass,
    // with the wheel's and the rods' shares, I_xx and I_yy are about 1 kg m^2 each).
    let m = model(&factor(
        "vehicle.carrier_inertia_kg_m2.xy",
        -3.0,
        3.0,
        "linear",
    ));
    let c0 = [5.0, 8.0, 1.5, 3.0, 1.5];
    let designs: Vec<Design> = [0.0, 3.0, 0.05]
        .iter()
        .map(|&xy| design(&m, &[&c0[..], &[xy]].concat()))
        .collect();
    let mut backends: Vec<Box<dyn Backend>> = vec![
        Box::new(CpuBackend::new(Precision::F64)),
        Box::new(VectorBackend::new(Precision::F64)),
        Box::new(VectorBackend::new(Precision::F32)),
    ];
    for b in &mut backends {
        let evals = b.evaluate(&m, &designs, &NoProgress).unwrap();
        assert!(
            evals[0].dynamic.is_ok() && evals[2].dynamic.is_ok(),
            "{}",
            b.describe()
        );
        assert_eq!(evals[1].dynamic.status_word(), "no_car", "{}", b.describe());
        assert!(evals[1].criteria(&m).is_none());
        let why = evals[1].dynamic.divergence().unwrap().describe();
        assert!(
            why.contains("carrier inertia not positive definite"),
            "{why}"
        );
    }
}

#[test]
fn the_command_line_takes_factors_by_name() {
    let dir = std::env::temp_dir().join(format!("silentblock-factors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("a2.toml");
    std::fs::write(&file, factor("vehicle.a2_mm.z", -10.0, 10.0, "linear")).unwrap();
    let run = |args: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_silentblock"))
            .args(args)
            .arg("--scenario")
            .arg(&file)
            .output()
            .unwrap()
    };
    let out = run(&["kc", "--json", "--factor", "a2_z=5"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let row: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(row["factors"]["a2_z"], 5.0);
    let r2 = row["criteria"]["r2"]["response_deg"].as_f64().unwrap();
    assert!((r2 - 0.02675).abs() < 1e-4, "{r2}");
    for (args, says) in [
        (
            vec!["kc", "--factor", "a2_q=5"],
            "no factor \"a2_q\" (its [[factors]]: a2_z)",
        ),
        (
            vec!["simulate", "--factor", "a2_z=50"],
            "outside its bounds -10..10",
        ),
        (vec!["modes", "--factor", "a2_z"], "not NAME=VALUE"),
    ] {
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_killed_factor_optimize_resumes_to_the_uninterrupted_result() {
    let dir =
        std::env::temp_dir().join(format!("silentblock-factor-resume-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let study = dir.join("study.toml");
    let text = "[optimize]\nmethod = \"cmaes\"\nseed = 3\n\n".to_string()
        + &factor("vehicle.a4_mm.y", -4.0, 4.0, "linear")
        + &factor("bushings.loss_factor_s[2]", 1e-4, 2e-3, "log");
    std::fs::write(&study, text).unwrap();
    let study = study.display().to_string();
    let whole =
        crate::optimize::kill_and_resume_with("factors-cmaes", &[&study, "--budget", "160"], 3);
    let result: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join("_result.json")).unwrap())
            .unwrap();
    let c1 = result["c1_factors"].as_object().expect("C1's factors");
    assert_eq!(c1.keys().collect::<Vec<_>>(), ["a4_y", "loss_factor_2"]);
    let a4_y = c1["a4_y"].as_f64().unwrap();
    assert!((-4.0..=4.0).contains(&a4_y), "{a4_y}");
    std::fs::remove_dir_all(&dir).unwrap();
}
