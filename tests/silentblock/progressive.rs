//! Progressive bushings (MODEL.md 4.2 and 3, version 1.3): section 6's reference values, the
//! linear limit, rest, Newton's residual and energy, in the f64 reference.

use rand::{RngExt, SeedableRng};
use silentblock::model::dynamics::{Candidate, ModelT, integrate};
use silentblock::model::event;
use silentblock::model::kc::{self, NEWTON_TOLERANCE};
use silentblock::model::modes;
use silentblock::model::params::{DEFAULT_PROGRESSION, KN_PER_MM, MM, RODS};
use silentblock::model::{Design, Model, Params};

use silentblock::backend::vector::VectorBackend;
use silentblock::backend::{Backend, CpuBackend, Evaluation, NoProgress, Precision};
use silentblock::run::bench::outcome_rel_diff;
use silentblock::run::row::{ResultRow, Source};
use silentblock::run::verify::agreement;

use super::physics::{MaxAx, energy_drift_of, ok, random_velocities};

/// The paper's car with every rod's bushings progressive at `dp` m.
fn progressive(mut p: Params, dp: f64) -> Model {
    p.bushings.progression = Some([dp; RODS]);
    Model::new(p).unwrap()
}

/// One design's bump event in the f64 reference.
fn simulate(m: &Model, d: &Design) -> silentblock::model::Outcome {
    event::simulate(&ModelT::<f64>::new(m), &Candidate::new(m, d))
}

fn uniform(k: f64) -> Design {
    Design::unchecked([k * KN_PER_MM; RODS])
}

#[test]
fn c0_matches_the_1_3_reference_values() {
    let m = progressive(Params::default(), DEFAULT_PROGRESSION);
    let c0 = Design::baseline(&m.params.design);
    // K&C at the load.
    let r = kc::evaluate(&m, &c0);
    let deg = |x: f64| x.to_degrees();
    for (what, got, want) in [
        ("eps_z M1", deg(r.r1.response), 0.15688),
        ("eps_z M2", deg(r.r2.response), 0.02921),
        ("eps_z M3", deg(r.r3.response), -0.07763),
        ("eps_x M3", deg(r.r5.response), -0.29094),
        ("q_x/f_x mm/kN", r.longitudinal_compliance * 1e6, 0.8883),
    ] {
        assert!((got - want).abs() < 1e-4, "{what}: {got} vs {want}");
    }
    // The paper's event: r4 within 1e-4 relative (linear: 0.40990).
    let o = simulate(&m, &c0);
    let r4 = ok(&o).r4;
    assert!((r4 / 0.25416 - 1.0).abs() < 1e-4, "r4 = {r4}");
    // Modes at the tangent: bounce, hop, wind-up, the first carrier rotation.
    let md = modes::analyse(&m, &c0).unwrap();
    let f = |label: &str| md.find(label).unwrap().frequency_hz;
    for (label, want) in [
        ("body bounce", 1.26),
        ("wheel hop", 14.06),
        ("carrier longitudinal (wind-up)", 16.67),
    ] {
        let got = f(label);
        assert!((got - want).abs() < 0.01, "{label}: {got} Hz vs {want}");
    }
    let rot = md
        .oscillatory
        .iter()
        .map(|x| x.frequency_hz)
        .find(|&hz| hz > 20.0)
        .unwrap();
    assert!(
        (rot - 26.54).abs() < 0.01,
        "first carrier rotation {rot} Hz"
    );
}

#[test]
fn the_soft_corner_matches_the_1_3_reference_values() {
    let m = progressive(Params::default(), DEFAULT_PROGRESSION);
    let soft = uniform(0.14);
    let s = m.statics(&soft);
    for (i, want) in [4.715, -4.137, -1.513, 3.780, -4.269].iter().enumerate() {
        let got = s.deflection[i] / MM;
        assert!((got - want).abs() < 5e-4, "rod {}: {got} mm", i + 1);
    }
    let got = kc::evaluate(&m, &soft).r1.response.to_degrees();
    assert!((got - 1.0954).abs() < 1e-4, "eps_z M1 {got} deg");
    let lin = kc::evaluate(&Model::paper(), &soft)
        .r1
        .response
        .to_degrees();
    assert!((lin - 1.8606).abs() < 1e-4, "linear eps_z M1 {lin} deg");
}

#[test]
fn a_huge_progression_equals_the_linear_model() {
    let m = progressive(Params::default(), 1e6 * MM);
    let lin = Model::paper();
    for d in [
        Design::baseline(&m.params.design),
        uniform(0.14),
        uniform(14.0),
        Design::from_kn_per_mm(&[12.0, 0.3, 7.0, 1.0, 14.0], &m.params.design).unwrap(),
    ] {
        let (a, b) = (kc::evaluate(&m, &d), kc::evaluate(&lin, &d));
        for (x, y) in [
            (a.r1.response, b.r1.response),
            (a.r2.response, b.r2.response),
            (a.r3.response, b.r3.response),
            (a.r5.response, b.r5.response),
            (a.longitudinal_compliance, b.longitudinal_compliance),
        ] {
            assert!((x - y).abs() <= 1e-9 * y.abs(), "{x} vs {y}");
        }
        let (p, l) = (simulate(&m, &d), simulate(&lin, &d));
        let (p, l) = (ok(&p), ok(&l));
        assert!((p.r4 / l.r4 - 1.0).abs() < 1e-9, "r4 {} vs {}", p.r4, l.r4);
    }
}

#[test]
fn rest_stays_at_rest_with_progression() {
    let mut p = Params::default();
    p.event.lead = 1e3;
    let m = progressive(p, DEFAULT_PROGRESSION);
    let mt = ModelT::<f64>::new(&m);
    for d in [Design::baseline(&m.params.design), uniform(0.14)] {
        let mut obs = MaxAx(0.0);
        let status = integrate(&mt, &Candidate::new(&m, &d), [0.0; 17], &mut obs);
        assert_eq!(status, Ok(()));
        assert!(obs.0 < 1e-9, "max |a_x| at rest = {:e} m/s^2", obs.0);
    }
}

#[test]
fn newton_at_the_load_meets_its_residual_across_the_box() {
    let m = progressive(Params::default(), DEFAULT_PROGRESSION);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(20);
    let mut designs: Vec<Design> = (0..2000)
        .map(|_| Design::from_unit(&[0; 5].map(|_| rng.random::<f64>()), &m.params.design))
        .collect();
    // And the box's 32 corners.
    designs.extend((0..32u32).map(|bits| {
        Design::from_unit(
            &std::array::from_fn::<f64, 5, _>(|i| f64::from((bits >> i) & 1)),
            &m.params.design,
        )
    }));
    let (mut max, mut sum, mut cases) = (0, 0u64, 0u64);
    for d in &designs {
        let s = kc::solve_at_load(&m, d).expect("Newton converges");
        for c in 0..3 {
            assert!(s.residual[c] < NEWTON_TOLERANCE, "{:e}", s.residual[c]);
            max = max.max(s.steps[c]);
            sum += u64::from(s.steps[c]);
            cases += 1;
        }
    }
    let mean = sum as f64 / cases as f64;
    println!("Newton steps per K&C case over {cases} cases: max {max}, mean {mean:.2}");
    assert!(max <= 8, "max {max} steps");
}

#[test]
fn halving_dt_moves_r4_little_with_progression() {
    let r4 = |dt: f64| {
        let mut p = Params::default();
        p.event.steps = (p.event.duration() / dt).round() as u32;
        p.event.step = dt;
        let m = progressive(p, DEFAULT_PROGRESSION);
        ok(&simulate(&m, &uniform(1.0))).r4
    };
    let (a, b) = (r4(1e-4), r4(5e-5));
    // MODEL.md 6 (1.3): 4e-5 relative at every rod 1 kN/mm.
    assert!(
        (a / b - 1.0).abs() < 1e-4,
        "r4 {a} at 1e-4 s, {b} at 5e-5 s"
    );
}

#[test]
fn energy_is_conserved_with_progression() {
    let y0 = random_velocities(3);
    let mut p = Params::default();
    p.bushings.progression = Some([0.5 * MM; RODS]);
    let drift = |dt: f64| energy_drift_of(p.clone(), &uniform(0.5), y0, dt);
    let (d1, d2) = (drift(1e-4), drift(5e-5));
    assert!(d1 < 1e-5, "energy drift {d1:e} at dt = 1e-4");
    assert!(d2 * 10.0 < d1, "drift {d1:e} -> {d2:e} on halving dt");
}

/// Designs across the whole box with progression: log-uniform ones, the soft and the stiff
/// corner, and soft rods beside stiff ones.
fn across_the_box(m: &Model, n: usize, seed: u64) -> Vec<Design> {
    let mut designs = silentblock::search::sample::uniform_log(&m.params.design, n, seed);
    designs.extend([
        uniform(0.14),
        uniform(14.0),
        Design::from_kn_per_mm(&[0.14, 14.0, 0.14, 14.0, 0.14], &m.params.design).unwrap(),
        Design::from_kn_per_mm(&[14.0, 0.14, 14.0, 0.14, 14.0], &m.params.design).unwrap(),
    ]);
    designs
}

fn rows(m: &Model, e: &[Evaluation], p: Precision) -> Vec<ResultRow> {
    let source = Source {
        backend: String::new(),
        precision: p,
    };
    ResultRow::batch(e, &m.params.design, &source)
}

#[test]
fn lanes_agree_with_the_reference_with_progression() {
    let m = progressive(Params::default(), DEFAULT_PROGRESSION);
    let designs = across_the_box(&m, 120, 13);
    let reference = CpuBackend::new(Precision::F64)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    let f64_lanes = VectorBackend::new(Precision::F64)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    for (i, (g, r)) in f64_lanes.iter().zip(&reference).enumerate() {
        assert_eq!(g.kc, r.kc, "design {i}: K&C");
        let diff = outcome_rel_diff(&g.dynamic, &r.dynamic);
        assert!(diff <= 1e-10, "design {i}: {diff:e}");
    }
    let f32_lanes = VectorBackend::new(Precision::F32)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    let a = agreement(
        &rows(&m, &f32_lanes, Precision::F32),
        &rows(&m, &reference, Precision::F64),
    );
    assert_eq!(a.compared, designs.len(), "every candidate completes");
    assert!(a.passes(), "{:?}", a.failures);
    println!(
        "f32 lanes vs reference with progression: r4 max rel {:e}",
        a.r4_max_rel_err
    );
}

#[test]
fn gpu_agrees_with_the_reference_with_progression() {
    let Some(mut g) = super::common::gpu("gpu_agrees_with_the_reference_with_progression") else {
        return;
    };
    let m = progressive(Params::default(), DEFAULT_PROGRESSION);
    let designs = across_the_box(&m, 120, 17);
    let ge = g.evaluate(&m, &designs, &NoProgress).unwrap();
    let reference = CpuBackend::new(Precision::F64)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    for (i, (g, r)) in ge.iter().zip(&reference).enumerate() {
        // The K&C rig's Newton runs on the host in f64: the reference's, bit for bit.
        assert_eq!(g.kc, r.kc, "design {i}: K&C");
    }
    let a = agreement(
        &rows(&m, &ge, Precision::F32),
        &rows(&m, &reference, Precision::F64),
    );
    assert_eq!(a.compared, designs.len(), "every candidate completes");
    assert!(a.passes(), "{:?}", a.failures);
    println!(
        "gpu vs reference with progression: r4 max rel {:e}",
        a.r4_max_rel_err
    );
    // And the kernel does follow the progression: its r4 at C0 is the progressive one.
    let c0 = Design::baseline(&m.params.design);
    let r4 = ok(&g.evaluate(&m, &[c0], &NoProgress).unwrap()[0].dynamic).r4;
    assert!((r4 / 0.25416 - 1.0).abs() < 1e-4, "gpu r4 at C0 {r4}");
}

fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-prog-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run_ok<S: AsRef<std::ffi::OsStr> + std::fmt::Debug>(args: &[S]) -> serde_json::Value {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{args:?} failed ({:?}): {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn a_progressive_sweep_reports_the_bushings_at_rest_and_a_linear_one_is_unchanged() {
    use silentblock::run::sweep;
    let d = scratch("sweep");
    let head = "[sweep]\nvary = [\"k1\", \"k2\", \"k3\", \"k4\", \"k5\"]\nsampler = \"sobol\"\ncount = 8\nseed = 3\nbatch = 4\n[event]\nduration_s = 0.1\n";
    let prog = d.join("prog.toml");
    std::fs::write(
        &prog,
        format!("{head}[bushings]\nprogression_mm = [2.0, 2.0, 3.0, 2.0, 2.0]\n"),
    )
    .unwrap();
    let lin = d.join("lin.toml");
    std::fs::write(&lin, head).unwrap();
    for (file, out) in [(&prog, "p"), (&lin, "l")] {
        let out = d.join(out);
        let args = [
            "sweep",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ];
        run_ok(&[&args[..], &["--backend", "cpu", "--json"]].concat());
    }
    let t = sweep::layout().read_dir(&d.join("p")).unwrap();
    assert_eq!(t.rows(), 8);
    // Each row's static deflections are the model's for its design.
    let mut p = Params::default();
    p.bushings.progression = Some([2.0, 2.0, 3.0, 2.0, 2.0].map(|x| x * MM));
    let m = Model::new(p).unwrap();
    for r in 0..8 {
        let k: [f64; 5] = std::array::from_fn(|i| {
            t.f64s(&format!("design_kN_per_mm_{}", i + 1)).unwrap()[r].unwrap()
        });
        let s = m.statics(&Design::unchecked(k.map(|x| x * KN_PER_MM)));
        for i in 0..5 {
            let got = t
                .f64s(&format!("bushing_static_deflection_mm_{}", i + 1))
                .unwrap()[r];
            assert_eq!(got, Some(s.deflection[i] / MM), "row {r} rod {}", i + 1);
            let tan = t
                .f64s(&format!("bushing_tangent_kN_per_mm_{}", i + 1))
                .unwrap()[r];
            assert_eq!(tan, Some(s.tangent[i] / KN_PER_MM), "row {r} rod {}", i + 1);
        }
    }
    // A linear sweep's parts have exactly the columns they always had.
    let l = sweep::layout().read_dir(&d.join("l")).unwrap();
    assert_eq!(l.rows(), 8);
    assert!(l.f64s("bushing_static_deflection_mm_1").is_none());
    assert_eq!(l.columns.len() + 10, t.columns.len());
    // The explorer offers the tangents and deflections at rest where the rows have them.
    let data = |dir: &str| std::fs::read_to_string(d.join(dir).join("_explore/data.js")).unwrap();
    assert!(data("p").contains("\"kt5\"") && data("p").contains("\"d1\""));
    assert!(!data("l").contains("\"kt1\""));
    // Resuming a finished progressive sweep reads its parts and writes nothing new.
    let out = d.join("p");
    let args = [
        "sweep",
        prog.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--resume",
    ];
    run_ok(&[&args[..], &["--backend", "cpu", "--json"]].concat());
    assert_eq!(sweep::layout().read_dir(&out).unwrap().rows(), 8);
}

#[test]
fn optimize_on_progressive_bushings_solves_the_linear_twin_and_compares_both() {
    let d = scratch("optimize");
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/progressive.toml");
    let common = [
        "--backend",
        "cpu",
        "--json",
        "--method",
        "cmaes",
        "--budget",
        "96",
    ];
    let out = d.join("prog");
    let v = run_ok(
        &[
            &["optimize", file, "--out", out.to_str().unwrap()][..],
            &common,
        ]
        .concat(),
    );
    let p = &v["progression"];
    assert_eq!(
        p["progression_mm"],
        serde_json::json!([2.0, 2.0, 2.0, 2.0, 2.0])
    );
    // The linear twin is the paper's problem: its C1 is the main job's on the same budget.
    let paper = d.join("paper");
    let main = run_ok(&[&["optimize", "--out", paper.to_str().unwrap()][..], &common].concat());
    assert_eq!(p["designs"][1]["k_kN_per_mm"], main["c1_kN_per_mm"]);
    let twin: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("linear").join("_result.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(twin["gamma"], main["gamma"]);
    // Each C1 under its own model is the run's own answer.
    assert_eq!(p["designs"][0]["k_kN_per_mm"], v["c1_kN_per_mm"]);
    let models = p["models"].as_array().unwrap();
    assert_eq!(models[0]["model"], "progressive bushings");
    // (Evaluated again from the stiffnesses in kN/mm: to rounding.)
    let near = |a: &serde_json::Value, b: &serde_json::Value| {
        let (a, b) = (a.as_f64().unwrap(), b.as_f64().unwrap());
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{a} vs {b}");
    };
    near(&models[0]["designs"][0]["gamma"], &v["gamma"]);
    near(&models[1]["designs"][1]["gamma"], &main["gamma"]);
    assert_eq!(models[1]["c0_criteria"], main["c0_criteria"]);
    assert_eq!(models[0]["c0_criteria"], v["c0_criteria"]);
    for f in ["progression.png", "progression.svg"] {
        assert!(out.join("_plots").join(f).is_file(), "{f}");
    }
    // Its parts carry the bushings at rest, the linear run's do not.
    let t = silentblock::run::optimize::layout().read_dir(&out).unwrap();
    assert!(t.f64s("bushing_tangent_kN_per_mm_5").is_some());
    let t = silentblock::run::optimize::layout()
        .read_dir(&out.join("linear"))
        .unwrap();
    assert!(t.f64s("bushing_tangent_kN_per_mm_5").is_none());
}

#[test]
fn a_killed_progressive_optimize_resumes_to_the_uninterrupted_answer() {
    let d = scratch("resume");
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/progressive.toml");
    let args = |out: &std::path::Path| {
        vec![
            "optimize".to_string(),
            file.into(),
            "--out".into(),
            out.display().to_string(),
            "--backend".into(),
            "cpu".into(),
            "--json".into(),
            "--method".into(),
            "cmaes".into(),
            "--budget".into(),
            "160".into(),
        ]
    };
    let whole = run_ok(&args(&d.join("whole")));
    let cut = d.join("cut");
    let killed = std::process::Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(args(&cut))
        .env(silentblock::run::optimize::ABORT_AT_GENERATION, "3")
        .output()
        .unwrap();
    assert!(!killed.status.success(), "the run was not killed");
    assert!(
        !cut.join("linear").exists(),
        "killed before the linear twin began"
    );
    let mut resumed_args = args(&cut);
    resumed_args.push("--resume".into());
    let resumed = run_ok(&resumed_args);
    let strip = |v: &serde_json::Value| {
        let mut p = v["progression"].clone();
        p.as_object_mut().unwrap().remove("linear_run");
        (p, v["c1_kN_per_mm"].clone(), v["gamma"].clone())
    };
    assert_eq!(strip(&resumed), strip(&whole));
}
