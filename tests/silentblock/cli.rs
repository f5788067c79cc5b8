//! The command line, run as a user runs it: JSON outputs, exit codes, files written.

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> Value {
    let out = run(args);
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_str(stdout.trim()).unwrap_or_else(|e| panic!("{args:?}: {e}: {stdout}"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("silentblock-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn kc_json_at_c0_matches_model_md() {
    let v = json(&["kc", "--json"]);
    let r = |k: &str| v["criteria"][k]["response_deg"].as_f64().unwrap();
    assert!((r("r1") - 0.1542).abs() < 5e-5);
    assert!((r("r2") - 0.0255).abs() < 5e-5);
    assert!((r("r3") + 0.0837).abs() < 5e-5);
    assert!((r("r5") + 0.3110).abs() < 5e-5);
    assert_eq!(v["criteria"]["r2"]["in_range"], true);
    assert_eq!(v["criteria"]["r1"]["in_range"], false);
    assert_eq!(v["criteria"]["r1"]["range_deg"][0].as_f64(), Some(-0.1));
    let lc = v["longitudinal_compliance_mm_per_kN"].as_f64().unwrap();
    assert!((lc - 0.936).abs() < 5e-4);
    assert_eq!(v["design_kN_per_mm"][1].as_f64(), Some(8.0));
}

#[test]
fn simulate_json_trace_and_plot() {
    let csv = tmp("c0.csv");
    let svg = tmp("c0.svg");
    let v = json(&[
        "simulate",
        "--json",
        "--backend",
        "cpu",
        "--trace",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(v["status"], "ok");
    assert!((v["r4"].as_f64().unwrap() / 0.40990 - 1.0).abs() < 1e-4);
    assert!(v["backend"].as_str().unwrap().starts_with("cpu"));
    assert_eq!(v["precision"], "f64");
    assert_eq!(v["rod_peak_tension_N"].as_array().unwrap().len(), 5);
    assert_eq!(v["bushing_deflection_peak_mm"].as_array().unwrap().len(), 5);
    assert!(v["deflection_mm"].as_f64().unwrap() > 0.0);
    // The result row: the K&C criteria too, and the normalized design.
    assert_eq!(v["criteria"]["r2"]["in_range"], true);
    assert_eq!(v["design_u"].as_array().unwrap().len(), 5);
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(
        text.starts_with("t_s,a_x_m_s2,a_z_m_s2,module_extension_mm,tire_fx_N,tire_fz_N,road_mm")
    );
    assert_eq!(text.lines().count(), 10_002);
    assert!(std::fs::read_to_string(&svg).unwrap().contains("<svg"));
}

#[test]
fn modes_json_shows_bounce_and_wheel_hop() {
    let v = json(&["modes", "--json"]);
    let modes = v["modes"].as_array().unwrap();
    let f = |label: &str| {
        modes
            .iter()
            .find(|m| m["label"] == label)
            .unwrap_or_else(|| panic!("no {label}"))["frequency_hz"]
            .as_f64()
            .unwrap()
    };
    assert!((f("body bounce") - 1.3).abs() < 0.05);
    assert!((f("wheel hop") - 14.0).abs() < 0.1);
}

#[test]
fn bench_cpu_json_has_both_rates() {
    let v = json(&["bench", "--backend", "cpu", "--n", "4", "--json"]);
    assert_eq!(v["backend"], "cpu");
    assert_eq!(v["n"], 4);
    let one = v["candidates_per_s_1_thread"].as_f64().unwrap();
    let all = v["candidates_per_s_all_threads"].as_f64().unwrap();
    assert!(one > 0.0 && all > 0.0);
    assert!(v["ratio"].as_f64().unwrap() > 0.0);
    // The vector backend against the reference, measured in the same run.
    let reference = v["reference_candidates_per_s_1_thread"].as_f64().unwrap();
    for p in ["f64", "f32"] {
        let rate = v[format!("vector_{p}_candidates_per_s_1_thread")]
            .as_f64()
            .unwrap();
        // The ratio is the median of the ratios on each slice, the rates the medians of the
        // rates: two estimates of one speed-up from the same slices.
        let ratio = v[format!("vector_{p}_ratio")].as_f64().unwrap();
        let of_rates = rate / reference;
        assert!(ratio.is_finite() && ratio > 0.0, "{p}: {v}");
        assert!(ratio / of_rates < 2.0 && of_rates / ratio < 2.0, "{p}: {v}");
    }
    assert_eq!(
        one,
        v["vector_f64_candidates_per_s_1_thread"].as_f64().unwrap()
    );
    assert_eq!(v["vector_f64_bitwise_equal"], 4);
    assert_eq!(v["vector_f32_agrees"], true);
}

#[test]
fn verify_the_f32_lanes_against_the_reference() {
    let v = json(&["verify", "--backend", "cpu-f32", "--n", "16", "--json"]);
    assert_eq!(v["pass"], true, "{v}");
    assert_eq!(v["compared"], 16);
    assert!(v["r4_max_rel_err"].as_f64().unwrap() < 1e-4);
    // The reference can't be verified against itself.
    let out = run(&["verify", "--backend", "cpu-reference", "--n", "4"]);
    assert_eq!(out.status.code(), Some(2));
}

/// Runs a command that must be refused as bad input: exit code 2, a message naming `needles`,
/// nothing on stdout.
fn refused(args: &[&str], needles: &[&str]) {
    let out = run(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
    for n in needles {
        assert!(err.contains(n), "{args:?}: `{n}` not in: {err}");
    }
}

#[test]
fn bad_input_is_refused_with_exit_code_2() {
    refused(&["kc", "--k", "1,2,3"], &["expected 5", "got 3"]);
    refused(&["kc", "--k", "1,2,x,3,4"], &["`x` is not a number"]);
    refused(
        &["kc", "--k", "1,2,NaN,3,4"],
        &["k3", "NaN", "not a finite"],
    );
    refused(&["kc", "--k", "5,8,1.5,3,30"], &["k5 = 30", "0.14..14"]);
    refused(
        &["kc", "--k", "5,8,0.1,3,3"],
        &["k3 = 0.1", "outside the design box"],
    );
    refused(
        &["--scenario", "/no/such/file.toml", "kc"],
        &["/no/such/file.toml"],
    );
    let bad = tmp("bad.toml");
    std::fs::write(&bad, "[module]\ncoil_rat_n_per_mm = 40\n").unwrap();
    refused(
        &["--scenario", bad.to_str().unwrap(), "kc"],
        &["bad.toml:2", "coil_rat_n_per_mm"],
    );
    std::fs::write(&bad, "[tire]\nray_count = 120\n").unwrap();
    refused(
        &["--scenario", bad.to_str().unwrap(), "simulate"],
        &["ray_count", "120"],
    );
    refused(&["simulate", "--plot", "/tmp/x.jpg"], &["x.jpg"]);
}

#[test]
fn the_paper_scenario_file_gives_the_built_in_results() {
    let paper = concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/paper.toml");
    assert_eq!(
        json(&["kc", "--json"]),
        json(&["--scenario", paper, "kc", "--json"])
    );
}

#[test]
fn verify_passes_on_the_gpu() {
    let Some(_g) = super::common::gpu("verify_passes_on_the_gpu") else {
        return;
    };
    let v = json(&["verify", "--n", "24", "--json"]);
    assert_eq!(v["pass"], true, "{v}");
    assert_eq!(v["n"], 24);
    assert_eq!(v["compared"], 24);
    assert!(v["r4_max_rel_err"].as_f64().unwrap() < 1e-4);
    assert!(v["kc_max_abs_err_deg"].as_f64().unwrap() < 1e-5);
    assert!(v["device"].as_str().is_some());
    // The worst candidate's three result rows.
    assert_eq!(v["worst_r4"]["gpu"]["precision"], "f32");
    assert_eq!(v["worst_r4"]["cpu_f64"]["precision"], "f64");
}

#[test]
fn verify_of_nothing_fails() {
    let Some(_g) = super::common::gpu("verify_of_nothing_fails") else {
        return;
    };
    let out = run(&["verify", "--n", "0", "--json"]);
    assert_eq!(out.status.code(), Some(1));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pass"], false);
    assert_eq!(v["failures"][0]["kind"], "nothing_compared");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("nothing was compared"), "{err}");
}

#[test]
fn simulate_runs_the_road_its_scenario_names() {
    let pothole = tmp("pothole.toml");
    std::fs::write(
        &pothole,
        "[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n",
    )
    .unwrap();
    let p = pothole.to_str().unwrap();
    let v = json(&[
        "simulate",
        "--scenario",
        p,
        "--backend",
        "cpu-reference",
        "--json",
    ]);
    // MODEL.md 6: the pothole at C0, r4 = 0.59585.
    let r4 = v["r4"].as_f64().unwrap();
    assert!((r4 / 0.59585 - 1.0).abs() < 1e-4, "r4 = {r4}");
    let steep = tmp("steep.toml");
    std::fs::write(&steep, "[event]\nbump_height_mm = 70\nbump_base_mm = 150\n").unwrap();
    let s = steep.to_str().unwrap();
    refused(
        &["simulate", "--scenario", s],
        &[
            "steep.toml:2:1",
            "bump_height_mm",
            "segment 1 has slope 0.9333",
        ],
    );
}

/// A scenario of three events: the paper's bump, a pothole, the bump at 30 km/h.
const EVENTS: &str = "[[events]]\nname = \"paper\"\n\n\
    [[events]]\nname = \"pothole\"\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n\n\
    [[events]]\nname = \"slow\"\nspeed_km_h = 30\n";

#[test]
fn simulate_and_evaluate_run_every_event_of_the_file() {
    let path = tmp("events.toml");
    std::fs::write(&path, EVENTS).unwrap();
    let p = path.to_str().unwrap();
    let out = run(&["simulate", "--scenario", p, "--backend", "cpu", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // One JSON object on stdout, its `events` a row per event in file order.
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert_eq!(stdout.lines().count(), 1, "{stdout}");
    let v: Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(v.as_object().map(|m| m.len()), Some(1), "{v}");
    let rows = v["events"].as_array().unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["event_name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["paper", "pothole", "slow"]);
    let r4: Vec<f64> = rows.iter().map(|r| r["r4"].as_f64().unwrap()).collect();
    // MODEL.md 6: the paper's event 0.40990, the pothole 0.59585 (at C0).
    assert!((r4[0] / 0.40990 - 1.0).abs() < 1e-4, "{r4:?}");
    assert!((r4[1] / 0.59585 - 1.0).abs() < 1e-4, "{r4:?}");
    assert!((r4[2] - r4[0]).abs() > 1e-3, "{r4:?}");
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["event"], i);
    }
    // --event picks one; --trace needs one.
    let one = json(&["simulate", "--scenario", p, "--event", "pothole", "--json"]);
    assert_eq!(one["event"], 1);
    assert_eq!(one["r4"].as_f64().unwrap(), r4[1]);
    // A file of one event: its row, as with --event.
    let single = tmp("one-event.toml");
    std::fs::write(&single, "[[events]]\nname = \"paper\"\n").unwrap();
    let one = json(&["simulate", "--scenario", single.to_str().unwrap(), "--json"]);
    assert_eq!(
        (&one["event"], &one["event_name"]),
        (&0.into(), &"paper".into())
    );
    assert_eq!(one["r4"].as_f64().unwrap(), r4[0]);
    refused(
        &[
            "simulate",
            "--scenario",
            p,
            "--trace",
            tmp("t.csv").to_str().unwrap(),
        ],
        &["--trace and --plot draw one event", "\"slow\""],
    );
    refused(
        &["simulate", "--scenario", p, "--event", "kerb"],
        &["no such event"],
    );
    // evaluate: design by design, events in file order.
    let out = crate::evaluate::evaluate(
        &["--scenario", p, "--backend", "cpu"],
        "[[5,8,1.5,3,1.5],[1,1,1,1,1]]\n",
    );
    let answer: Value = serde_json::from_slice(&out.stdout).unwrap();
    let got: Vec<(u64, u64)> = answer
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r["index"].as_u64().unwrap(), r["event"].as_u64().unwrap()))
        .collect();
    assert_eq!(got, [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]);
    assert_eq!(answer[1]["r4"].as_f64().unwrap(), r4[1]);
}

#[test]
fn bench_over_a_list_of_events_times_the_pairs_three_ways() {
    let path = tmp("events-bench.toml");
    // Short events: the bench runs three paths on every slice.
    std::fs::write(&path, format!("[event]\nduration_s = 0.1\n{EVENTS}")).unwrap();
    let v = json(&[
        "bench",
        "--scenario",
        path.to_str().unwrap(),
        "--n",
        "48",
        "--rounds",
        "1",
        "--backend",
        "cpu",
        "--json",
    ]);
    assert_eq!(v["events"], 3, "{v}");
    // 128 / 3 designs a slice: one slice of 42 designs, 126 pairs.
    assert_eq!(v["designs_per_slice"], 42, "{v}");
    assert_eq!(v["pairs"], 126, "{v}");
    assert_eq!(v["bitwise_equal"], true, "{v}");
    for key in [
        "pairs_per_s_one_batch",
        "pairs_per_s_by_event",
        "candidates_per_s_first_event_alone",
        "one_batch_over_by_event",
    ] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}: {v}");
    }
}

/// The paper's bump, a pothole and a ramp, for verify.
const ROADS: &str = "[[events]]\nname = \"paper\"\n\n\
    [[events]]\nname = \"pothole\"\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n\n\
    [[events]]\nname = \"ramp\"\nroad = \"ramp\"\nrise_mm = 40\nlength_mm = 80\n";

/// Checks `verify --json` over ROADS: every event passes and is reported by name.
fn assert_three_events_pass(v: &Value) {
    assert_eq!(v["pass"], true, "{v}");
    let events = v["events"].as_array().unwrap();
    let names: Vec<&str> = events.iter().map(|e| e["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["paper", "pothole", "ramp"]);
    for e in events {
        assert_eq!(e["pass"], true, "{e}");
        assert_eq!(e["compared"], 16, "{e}");
        assert!(e["r4_max_rel_err"].as_f64().unwrap() < 1e-4, "{e}");
    }
}

#[test]
fn verify_runs_every_listed_event() {
    let path = tmp("events-verify.toml");
    std::fs::write(&path, ROADS).unwrap();
    let p = path.to_str().unwrap();
    let args = [
        "verify",
        "--scenario",
        p,
        "--n",
        "16",
        "--json",
        "--backend",
    ];
    assert_three_events_pass(&json(&[&args[..], &["cpu"]].concat()));

    let out = run(&[&args[..], &["gpu"]].concat());
    let err = String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(1)
        && err.contains("needs a GPU adapter")
        && std::env::var("SILENTBLOCK_REQUIRE_GPU").as_deref() != Ok("1")
    {
        eprintln!("skipping verify --backend gpu over events: no GPU adapter: {err}");
        return;
    }
    assert!(out.status.success(), "{err}");
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_three_events_pass(&v);
    // The three roads differ, so the kernel's r4 errors do too (the events are not the one
    // event thrice; the f64 lanes equal the reference exactly, so only the GPU shows it).
    let r4: Vec<f64> = v["events"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["r4_max_rel_err"].as_f64().unwrap())
        .collect();
    assert!(r4[0] != r4[1] || r4[1] != r4[2], "{r4:?}");
}

#[test]
fn optimize_over_a_list_of_events_writes_per_event_results() {
    let opt = tmp("events-optimize.toml");
    std::fs::write(
        &opt,
        format!("[objectives]\naggregate = \"worst\"\n\n[optimize]\nmethod = \"cmaes\"\ninstances = 1\nbudget = 16\n{EVENTS}"),
    )
    .unwrap();
    let out = tmp("events-optimize-out");
    let _ = std::fs::remove_dir_all(&out);
    let o = run(&[
        "optimize",
        opt.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
        "--json",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let written: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_result.json")).unwrap()).unwrap();
    assert_eq!(v, written);
    assert_eq!(v["aggregate"], "worst");
    let per: Vec<&Value> = v["per_event"].as_array().unwrap().iter().collect();
    let names: Vec<&str> = per.iter().map(|e| e["event"].as_str().unwrap()).collect();
    assert_eq!(names, ["paper", "pothole", "slow"]);
    // The aggregate of r4 is the worst of its per-event ratios; K&C ratios are every event's.
    let q: Vec<f64> = per
        .iter()
        .map(|e| e["relative_to_c0"]["r4"].as_f64().unwrap())
        .collect();
    let worst = q.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let a = v["relative_to_c0"]["r4"].as_f64().unwrap();
    assert!((a - worst).abs() < 1e-9 * worst, "{a} vs {q:?}");
    for e in &per {
        let (r1, a1) = (
            e["relative_to_c0"]["r1"].as_f64().unwrap(),
            v["relative_to_c0"]["r1"].as_f64().unwrap(),
        );
        assert!((r1 - a1).abs() < 1e-9 * a1, "{r1} vs {a1}");
    }
    assert!(
        v["rows"]
            .as_str()
            .unwrap()
            .contains("a row per design and event")
    );
    // The parts: every design on each of the three events, and the figures by event.
    let t = silentblock::run::optimize::layout().read_dir(&out).unwrap();
    assert_eq!(t.rows(), 3 * v["evaluations"].as_u64().unwrap() as usize);
    for f in ["events.png", "events.svg", "r4_speed.png"] {
        assert!(out.join("_plots").join(f).is_file(), "{f}");
    }
}

/// One study file serves every command: the paper's file plus a [sweep] sweeps, a sweep file
/// plus an [optimize] optimizes, and kc reads either; a typo of a section is refused at its
/// line, listing every known table and the nearest.
#[test]
fn one_study_file_for_every_command() {
    let paper =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/paper.toml")).unwrap();
    let sweep_table =
        "\n[sweep]\nvary = [\"k1\"]\nsampler = \"sobol\"\ncount = 8\nseed = 1\nbatch = 8\n";
    let study = tmp("study.toml");
    std::fs::write(&study, format!("{paper}{sweep_table}")).unwrap();
    let study = study.to_str().unwrap();
    let v = json(&[
        "sweep",
        study,
        "--out",
        tmp("study-sweep").to_str().unwrap(),
        "--backend",
        "cpu",
        "--json",
    ]);
    assert_eq!(v["summary"]["designs"], 8);
    let v = json(&[
        "optimize",
        study,
        "--out",
        tmp("study-optimize").to_str().unwrap(),
        "--backend",
        "cpu",
        "--budget",
        "600",
        "--json",
    ]);
    // paper.toml's method: its screen of 512, then polishes until the budget.
    assert_eq!(v["method"], "basins");
    assert_eq!(v["evaluations"], 600);
    assert!(json(&["kc", "--scenario", study, "--json"])["criteria"]["r1"].is_object());
    // A sweep file with an [optimize] optimizes by it.
    let other = tmp("sweep-optimize.toml");
    std::fs::write(
        &other,
        format!("{sweep_table}\n[optimize]\nmethod = \"nsga2\"\n"),
    )
    .unwrap();
    let other = other.to_str().unwrap();
    let v = json(&[
        "sweep",
        other,
        "--out",
        tmp("other-sweep").to_str().unwrap(),
        "--backend",
        "cpu",
        "--json",
    ]);
    assert_eq!(v["summary"]["designs"], 8);
    let v = json(&[
        "optimize",
        other,
        "--out",
        tmp("other-optimize").to_str().unwrap(),
        "--backend",
        "cpu",
        "--budget",
        "200",
        "--json",
    ]);
    assert_eq!(v["method"], "nsga2");
    // [optimise]: located at its line, every known table listed, the nearest suggested.
    let typo = tmp("typo.toml");
    std::fs::write(
        &typo,
        format!("{sweep_table}\n[optimise]\nmethod = \"nsga2\"\n"),
    )
    .unwrap();
    let typo = typo.to_str().unwrap();
    let line = format!("typo.toml:{}:", sweep_table.lines().count() + 2);
    for args in [
        &["sweep", typo, "--out", tmp("typo-out").to_str().unwrap()][..],
        &["optimize", typo, "--out", tmp("typo-out").to_str().unwrap()],
        &["kc", "--scenario", typo],
    ] {
        refused(
            args,
            &[
                &line,
                "unknown section [optimise] (did you mean [optimize]?)",
                "[vehicle]",
                "[objectives]",
                "[[events]]",
                "[sweep]",
                "[optimize]",
            ],
        );
    }
    assert!(!tmp("typo-out").exists());
}

/// A successful run prints no line labelled `error:`, the display probe of the default
/// backend's Vulkan loader included where XDG_RUNTIME_DIR is unset.
#[test]
fn a_successful_run_prints_no_error_line() {
    for args in [&["simulate"][..], &["evaluate", "--help"], &["kc"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_silentblock"))
            .args(args)
            .env_remove("XDG_RUNTIME_DIR")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{args:?}: {err}");
        assert!(
            !err.lines().any(|l| l.starts_with("error:")),
            "{args:?}: {err}"
        );
    }
}

/// optimize prints a line per generation only with --verbose (else one updating line, hidden
/// where stderr is not a terminal).
#[test]
fn generation_lines_only_with_verbose() {
    for verbose in [false, true] {
        let out = tmp(&format!("verbose-{verbose}"));
        let _ = std::fs::remove_dir_all(&out);
        let mut args = vec![
            "optimize",
            "--out",
            out.to_str().unwrap(),
            "--backend",
            "cpu",
        ];
        args.extend(["--method", "cmaes", "--budget", "96", "--json"]);
        if verbose {
            args.push("--verbose");
        }
        let o = run(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        let lines = err.lines().filter(|l| l.starts_with("cmaes gen ")).count() as u64;
        let want = if verbose {
            v["generations"].as_u64().unwrap()
        } else {
            0
        };
        assert!(want > 1 || !verbose);
        assert_eq!(lines, want, "{err}");
    }
}
