//! The figures and trace an engineer asks the command line for: `kc --plot` (the K&C chart),
//! `simulate --compare --plot` (two designs on one event, with the road and the gaps), the
//! trace's columns, and plot titles that name the event.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use silentblock::report::trace::read_trace_csv;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn ok(args: &[&str]) -> Output {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-figures-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A PNG's width and height (its IHDR), after checking its signature and that it holds more
/// than a blank canvas would.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert_eq!(bytes[..8], [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A]);
    assert!(
        bytes.len() > 20_000,
        "{}: {} bytes",
        path.display(),
        bytes.len()
    );
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

fn svg(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(text.contains("<svg") && text.trim_end().ends_with("</svg>"));
    text
}

const C1: &str = "14,0.95,3.53,4.87,2.42";

/// A finished optimize run's directory as `--compare` reads it: its `_result.json` with C1.
fn results_dir(name: &str) -> PathBuf {
    let d = dir(name);
    std::fs::write(
        d.join("_result.json"),
        r#"{"method": "cmaes", "objectives": ["gamma"], "evaluations": 6000, "gamma": 0.15,
            "c1_kN_per_mm": [14.0, 0.95, 3.53, 4.87, 2.42], "criteria": null,
            "relative_to_c0": null}"#,
    )
    .unwrap();
    d
}

#[test]
fn kc_plot_charts_c0_and_the_design_against_the_ranges() {
    let d = dir("kc");
    // A directory: kc.png and kc.svg in it.
    ok(&["kc", "--k", C1, "--plot", s(&d)]);
    assert_eq!(png_size(&d.join("kc.png")), (1200, 800));
    let text = svg(&d.join("kc.svg"));
    for needle in [
        "recommended range",
        "C0",
        "k = [14.000, 0.950, 3.530, 4.870, 2.420] kN/mm",
        "+0.1542° out",
        "+0.0255° in",
        "0.9359 mm/kN",
        "r5 lateral compliance camber",
    ] {
        assert!(text.contains(needle), "{needle}");
    }
    // A prefix: PREFIX.png and PREFIX.svg; a results directory's C1 as the second design.
    let run_dir = results_dir("kc-run");
    let prefix = d.join("chart");
    ok(&["kc", "--compare", s(&run_dir), "--plot", s(&prefix)]);
    png_size(&d.join("chart.png"));
    let text = svg(&d.join("chart.svg"));
    assert!(text.contains(&format!("C1 ({})", run_dir.display())));
    assert!(text.contains("-0.1300° out"), "C1's r1");
    // One file by its extension, and the table still printed.
    let out = ok(&["kc", "--plot", s(&d.join("one.svg"))]);
    assert!(String::from_utf8_lossy(&out.stdout).contains("longitudinal compliance"));
    assert!(d.join("one.svg").is_file() && !d.join("one.png").exists());
    // A file in a folder that does not exist yet: the folder is made, as for a directory.
    ok(&["kc", "--plot", s(&d.join("new/deeper/one.png"))]);
    assert!(png_size(&d.join("new/deeper/one.png")).0 > 0);
}

#[test]
fn simulate_compare_overlays_two_designs_with_the_road_and_the_gaps() {
    let d = dir("overlay");
    let run_dir = results_dir("overlay-run");
    let prefix = d.join("c0-c1");
    ok(&[
        "simulate",
        "--backend",
        "cpu",
        "--compare",
        s(&run_dir),
        "--plot",
        s(&prefix),
    ]);
    assert_eq!(png_size(&d.join("c0-c1.png")), (1200, 800));
    let text = svg(&d.join("c0-c1.svg"));
    for needle in [
        "triangle road at 60 km/h: C0 against C1",
        "C0, r4 = 0.4099",
        "road under the hub",
        "jounce bumper gap 50 mm",
        "rebound spring gap 70 mm",
        "compliance steer",
    ] {
        assert!(text.contains(needle), "{needle}");
    }
}

#[test]
fn compare_is_refused_without_a_plot_or_with_a_bad_design() {
    for (args, needle) in [
        (vec!["simulate", "--compare", C1], "give --plot too"),
        (vec!["kc", "--compare", C1], "give --plot too"),
        (
            vec![
                "simulate",
                "--compare",
                "no/such/dir",
                "--plot",
                "/tmp/x.svg",
            ],
            "neither a directory nor five stiffnesses",
        ),
        (
            vec!["kc", "--compare", "1,2,3", "--plot", "/tmp/x.svg"],
            "expected 5",
        ),
        (vec!["kc", "--plot", "/tmp/x.jpg"], "x.jpg"),
    ] {
        let out = run(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let empty = dir("unfinished");
    let out = run(&["kc", "--compare", s(&empty), "--plot", "/tmp/x.svg"]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no _result.json"));
}

/// The column of `name` in a trace.
fn column(header: &str, rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    let j = header
        .split(',')
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name} in {header}"));
    rows.iter().map(|r| r[j]).collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

#[test]
fn the_trace_holds_steer_camber_rod_forces_and_deflections_in_mm_kn_deg() {
    let d = dir("trace");
    let csv = d.join("c0.csv");
    let out = ok(&["simulate", "--backend", "cpu", "--json", "--trace", s(&csv)]);
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let header = text.lines().next().unwrap();
    let rows = read_trace_csv(&text).unwrap();
    assert_eq!(rows.len(), 10_001);
    let col = |name: &str| column(header, &rows, name);
    // Lengths in mm: the module's travel as the row gives it.
    let ext = col("module_extension_mm");
    let min = ext.iter().copied().fold(f64::INFINITY, f64::min);
    assert!((min - v["module_extension_min_mm"].as_f64().unwrap()).abs() < 1e-9);
    // The road under the hub: the triangle's rounded apex, 48.8 mm (MODEL.md 4.7).
    let road = col("road_mm");
    assert_eq!(road[0], 0.0);
    assert!((max_abs(&road) - 48.8).abs() < 0.1, "{}", max_abs(&road));
    // Rod i's deflection: zero at rest, its peak the row's, in mm.
    for i in 1..=5 {
        let e = col(&format!("rod{i}_deflection_mm"));
        assert_eq!(e[0], 0.0);
        let peak = v["bushing_deflection_peak_mm"][i - 1].as_f64().unwrap();
        assert!((max_abs(&e) - peak).abs() < 1e-9, "rod {i}");
        let f = col(&format!("rod{i}_force_kN"));
        let peak = v["rod_peak_tension_N"][i - 1].as_f64().unwrap() / 1e3;
        assert!((max_abs(&f) - peak).abs() < 1e-9, "rod {i}");
        assert!(
            f[0].abs() > 0.1 && f[0].abs() < 5.0,
            "rod {i} preload {} kN",
            f[0]
        );
    }
    // Compliance steer and camber: at rest at t = 0, tenths of a degree over the bump.
    for name in ["steer_eps_z_deg", "camber_eps_x_deg"] {
        let a = col(name);
        assert_eq!(a[0], 0.0, "{name}");
        assert!(
            max_abs(&a) > 0.01 && max_abs(&a) < 2.0,
            "{name}: {}",
            max_abs(&a)
        );
    }
}

#[test]
fn the_plot_title_names_the_road() {
    let d = dir("titles");
    let pothole = d.join("pothole.toml");
    std::fs::write(
        &pothole,
        "[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n",
    )
    .unwrap();
    let plot = d.join("pothole.svg");
    ok(&[
        "simulate",
        "--scenario",
        s(&pothole),
        "--backend",
        "cpu",
        "--plot",
        s(&plot),
    ]);
    let text = svg(&plot);
    assert!(text.contains("pothole road at 60 km/h, k = [5.00"), "title");
    assert!(!text.contains("bump event"));
}

#[test]
fn a_sweep_marks_c0_and_draws_each_event_of_several() {
    let d = dir("events");
    let file = d.join("two.toml");
    std::fs::write(
        &file,
        "[sweep]\nvary = [\"k1\", \"k2\", \"k3\", \"k4\", \"k5\"]\nbounds_kn_per_mm = [0.14, 14.0]\n\
         scale = \"log\"\nsampler = \"sobol\"\ncount = 64\nseed = 1\nbatch = 32\n\n\
         [[events]]\nname = \"paper\"\n\n[[events]]\nname = \"pothole at 60\"\nroad = \"pothole\"\n\
         depth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n",
    )
    .unwrap();
    let out = d.join("out");
    ok(&["sweep", s(&file), "--out", s(&out), "--backend", "cpu"]);
    let plots = out.join("_plots");
    for f in [
        "scatter_matrix",
        "histograms",
        "r4_vs_compliance",
        "criteria_vs_design",
    ] {
        assert!(
            svg(&plots.join(format!("{f}.svg"))).contains("C0, the baseline"),
            "{f}"
        );
    }
    for (dir, title) in [
        ("0-paper", "event 0 of 2 (&quot;paper&quot;), 64 designs"),
        (
            "1-pothole-at-60",
            "event 1 of 2 (&quot;pothole at 60&quot;), 64 designs",
        ),
    ] {
        let at = plots.join("events").join(dir);
        for f in ["r4_vs_compliance", "histograms"] {
            assert_eq!(png_size(&at.join(format!("{f}.png"))), (1200, 800));
            let text = svg(&at.join(format!("{f}.svg")));
            assert!(text.contains(title), "{dir}/{f}: {title}");
            assert!(text.contains("C0, the baseline"), "{dir}/{f}");
        }
    }
    // A sweep of one event draws no per-event figures.
    let one = d.join("one.toml");
    std::fs::write(
        &one,
        "[sweep]\nvary = [\"k1\", \"k2\"]\nbounds_kn_per_mm = [0.14, 14.0]\nsampler = \"sobol\"\n\
         count = 16\nseed = 1\nbatch = 16\n",
    )
    .unwrap();
    let out1 = d.join("out1");
    ok(&["sweep", s(&one), "--out", s(&out1), "--backend", "cpu"]);
    assert!(!out1.join("_plots/events").exists());
    assert!(svg(&out1.join("_plots/r4_vs_compliance.svg")).contains("C0, the baseline"));
}
