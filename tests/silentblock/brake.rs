//! brake_band (MODEL.md 5.1) as a user meets it: the rows of a study that names it carry its
//! three fields on every backend, at MODEL.md 6's values, the same on every event; a study
//! without it has none; a study with it among NSGA-II's objectives resumes after a kill to
//! the uninterrupted result; `frf` draws C0 and an optimize run's C1.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const FIELDS: [&str; 3] = [
    "brake_band_m_s_per_kN",
    "brake_peak_m_s_per_kN",
    "brake_peak_hz",
];

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-brake-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn file(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn ok(o: &Output) -> Value {
    assert!(
        o.status.success(),
        "failed ({:?}): {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The rows `evaluate` answers for C0 and every rod at 1 kN/mm on `backend`.
fn evaluate(scenario: &Path, backend: &str) -> Vec<Value> {
    let out = crate::evaluate::evaluate(
        &[
            "--scenario",
            scenario.to_str().unwrap(),
            "--backend",
            backend,
        ],
        "[[5,8,1.5,3,1.5],[1,1,1,1,1]]\n",
    );
    let line = String::from_utf8(out.stdout).unwrap();
    serde_json::from_str::<Value>(line.lines().next().unwrap())
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

fn rel(a: &Value, b: f64) -> f64 {
    (a.as_f64().unwrap() - b).abs() / b
}

#[test]
fn evaluate_rows_carry_brake_band_where_the_study_names_it() {
    let d = scratch("evaluate");
    let named = file(
        &d,
        "abs.toml",
        "[objectives]\ncriteria = [\"r4\", \"brake_band\"]\n",
    );
    let plain = file(&d, "plain.toml", "[objectives]\ncriteria = [\"r4\"]\n");
    for backend in ["cpu-reference", "cpu", "cpu-f32"] {
        let rows = evaluate(&named, backend);
        // MODEL.md 6, within 1e-4 relative.
        assert!(
            rel(&rows[0][FIELDS[0]], 0.61852) < 1e-4,
            "{backend}: {}",
            rows[0]
        );
        assert!(rel(&rows[0][FIELDS[1]], 2.11681) < 1e-4, "{backend}");
        assert_eq!(rows[0][FIELDS[2]], 15.8, "{backend}");
        assert!(rel(&rows[1][FIELDS[0]], 1.00976) < 1e-4, "{backend}");
        assert!(rel(&rows[1][FIELDS[1]], 4.86278) < 1e-4, "{backend}");
        assert_eq!(rows[1][FIELDS[2]], 11.3, "{backend}");
        // On the host in f64 on every backend: the same numbers.
        let reference = evaluate(&named, "cpu-reference");
        for f in FIELDS {
            assert_eq!(rows[0][f], reference[0][f], "{backend} {f}");
        }
        for row in evaluate(&plain, backend) {
            for f in FIELDS {
                assert!(row.get(f).is_none(), "{backend}: {f} without the criterion");
            }
        }
    }
}

#[test]
fn every_event_of_a_study_carries_the_same_brake_band() {
    let d = scratch("events");
    let s = file(
        &d,
        "events.toml",
        "[objectives]\ncriteria = [\"r4\", \"brake_band\"]\n\
         [[events]]\nname = \"bump\"\n[[events]]\nname = \"slow\"\nspeed_km_h = 30.0\n",
    );
    let rows = evaluate(&s, "cpu");
    assert_eq!(rows.len(), 4, "two designs on two events");
    for pair in rows.chunks(2) {
        assert_ne!(pair[0]["r4"], pair[1]["r4"]);
        for f in FIELDS {
            assert!(pair[0][f].is_f64(), "{f}");
            assert_eq!(pair[0][f], pair[1][f], "{f}: computed once per design");
        }
    }
    // With the first event's model: the paper's 60 km/h.
    assert!(rel(&rows[0][FIELDS[0]], 0.61852) < 1e-4, "{}", rows[0]);
}

#[test]
fn a_study_with_brake_band_among_nsga2s_objectives_resumes_after_a_kill() {
    let d = scratch("resume");
    let study = file(
        &d,
        "front.toml",
        "[optimize]\nmethod = \"nsga2\"\nobjectives = [\"r4\", \"compliance\", \"brake_band\"]\n\
         population = 20\nseed = 3\n",
    );
    let study = study.display().to_string();
    let whole =
        super::optimize::kill_and_resume_with("brake-nsga2", &[&study, "--budget", "120"], 3);
    let t = silentblock::run::optimize::layout()
        .read_dir(&whole)
        .unwrap();
    assert_eq!(t.rows(), 120);
    for f in FIELDS {
        let v = t.f64s(f).unwrap_or_else(|| panic!("no column {f}"));
        assert!(v.iter().all(|x| x.is_some_and(f64::is_finite)), "{f}");
    }
}

#[test]
fn frf_shows_c0_and_an_optimize_runs_c1() {
    let d = scratch("frf");
    let run = d.join("run");
    let opt = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .arg("optimize")
        .arg("--out")
        .arg(&run)
        .args([
            "--backend",
            "cpu",
            "--json",
            "--method",
            "nsga2",
            "--budget",
            "200",
        ])
        .output()
        .unwrap();
    let c1 = ok(&opt)["c1_kN_per_mm"].clone();
    let plots = d.join("plots");
    std::fs::create_dir_all(&plots).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(["--json", "frf", "--compare"])
        .arg(&run)
        .arg("--plot")
        .arg(&plots)
        .output()
        .unwrap();
    let v = ok(&out);
    let f = v["frequencies_hz"].as_array().unwrap();
    assert_eq!(
        (f.len(), &f[0], &f[390]),
        (391, &Value::from(1.0), &Value::from(40.0))
    );
    let designs = v["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 2);
    assert_eq!(designs[0]["label"], "C0");
    assert!(rel(&designs[0]["brake_band_m_s_per_kN"], 0.61852) < 1e-4);
    assert_eq!(designs[1]["design_kN_per_mm"], c1);
    // The curve's largest value at C0 is the wind-up resonance, near 15.8 Hz.
    let v0: Vec<f64> = designs[0]["v_m_s_per_kN"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let top = (0..v0.len())
        .max_by(|&a, &b| v0[a].total_cmp(&v0[b]))
        .unwrap();
    assert!((f[top].as_f64().unwrap() - 15.8).abs() < 0.15, "{}", f[top]);
    for name in ["frf.png", "frf.svg"] {
        assert!(
            std::fs::metadata(plots.join(name)).unwrap().len() > 1000,
            "{name}"
        );
    }
}
