//! Sweeps relative to a reference design (`[sweep] reference_kn_per_mm`) as a user runs them:
//! row by row, each ratio is, bit for bit, that of two sweeps without the key (one at the
//! design, one at the reference) over the same cars, on the CPU reference and on the GPU,
//! and gamma is the largest; the reference is evaluated once per distinct car and event; a
//! bad value exits 2 naming the file, the key and the value; a killed run resumes to the rows
//! of an uninterrupted one, and a changed reference is refused.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use silentblock::model::criteria::CriterionId;
use silentblock::run::store::Table;
use silentblock::run::sweep;

use crate::sweep::killed_sweep;

/// The built-in problem's C1 (README) and C0, kN/mm.
const C1: &str = "[14.0, 0.9522, 3.5186, 4.8939, 2.4074]";
const C0: &str = "[5.0, 8.0, 1.5, 3.0, 1.5]";

/// Two of the assumed data (MODEL.md 4.3, 4.4) as design factors.
const FACTORS: &str = "[[factors]]\nfield = \"tire.vertical_rate_n_per_mm\"\nlo = 224.0\nhi = 336.0\n\
                       [[factors]]\nfield = \"module.coil_rate_n_per_mm\"\nlo = 25.6\nhi = 38.4\n";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "silentblock-relative-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sweep file in `d`: a 0.25 s event at 60 and at 40 km/h, `sweep` as the `[sweep]`
/// table's keys, then `factors`.
fn file(d: &Path, name: &str, sweep: &str, factors: &str) -> PathBuf {
    let path = d.join(name);
    let text = format!(
        "[event]\nduration_s = 0.25\n[sweep]\n{sweep}\n\
         [[sweep.events]]\n[[sweep.events]]\nspeed_km_h = 40.0\n{factors}"
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn run(file: &Path, out: &Path, backend: &str, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--backend", backend])
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: Output) -> Output {
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn rows(d: &Path) -> Table {
    sweep::layout().read_dir(d).unwrap()
}

fn column<'a>(t: &'a Table, name: &str) -> &'a [Option<f64>] {
    t.f64s(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// The sweep of C1 relative to C0 on `backend`, and the two sweeps without the key at C1 and
/// at C0: every ratio and gamma, row by row.
fn ratios_are_those_of_two_sweeps(backend: &str, tag: &str) {
    let d = dir(tag);
    let keys = "vary = []\nsampler = \"sobol\"\ncount = 12\nseed = 4\nbatch = 5\n";
    let with = file(
        &d,
        "with.toml",
        &format!("{keys}fixed_kn_per_mm = {C1}\nreference_kn_per_mm = \"baseline\""),
        FACTORS,
    );
    let at_c1 = file(
        &d,
        "c1.toml",
        &format!("{keys}fixed_kn_per_mm = {C1}"),
        FACTORS,
    );
    let at_c0 = file(
        &d,
        "c0.toml",
        &format!("{keys}fixed_kn_per_mm = {C0}"),
        FACTORS,
    );
    let o = ok(run(&with, &d.join("with"), backend, &["--json"]));
    for (f, out) in [(&at_c1, "c1"), (&at_c0, "c0")] {
        ok(run(f, &d.join(out), backend, &[]));
    }
    let (t, a, b) = (
        rows(&d.join("with")),
        rows(&d.join("c1")),
        rows(&d.join("c0")),
    );
    assert_eq!(t.rows(), 24);
    // The same cars in every sweep, row by row.
    for f in ["factor_vertical_rate", "factor_coil_rate"] {
        assert_eq!(column(&t, f), column(&b, f), "{f}");
        assert_eq!(column(&a, f), column(&b, f), "{f}");
    }
    let gamma = column(&t, "relative_gamma");
    let mut finite = 0;
    for (r, g) in gamma.iter().enumerate() {
        let mut got = Vec::new();
        for c in CriterionId::defaults() {
            let col = c.entry().column;
            let expected = match (column(&a, col)[r], column(&b, col)[r]) {
                (Some(x), Some(y)) => Some(x / y).filter(|q| q.is_finite()),
                _ => None,
            };
            let ratio = column(&t, &format!("relative_{c}"))[r];
            assert_eq!(
                ratio.map(f64::to_bits),
                expected.map(f64::to_bits),
                "row {r}, {c}: {ratio:?} against {expected:?}"
            );
            got.push(ratio);
        }
        // gamma: the largest ratio (the default goals and weights), none where one is none.
        let largest = got
            .into_iter()
            .collect::<Option<Vec<f64>>>()
            .map(|q| q.into_iter().fold(f64::NEG_INFINITY, f64::max));
        assert_eq!(g.map(f64::to_bits), largest.map(f64::to_bits), "row {r}");
        finite += g.is_some() as usize;
    }
    assert!(finite > 20, "{finite} rows with a gamma");
    // One reference evaluation per car and event: 12 cars, 2 events.
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["reference_evaluations"], 24, "{}", v["run"]);
    // gamma in the summary and in the CSV.
    let g = &v["summary"]["relative"]["events"];
    assert_eq!(g.as_array().map(Vec::len), Some(2), "{g}");
    assert!(g[0]["median"].as_f64().unwrap() < 1.0, "{g}");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn relative_rows_are_the_ratios_of_two_sweeps_on_the_same_cars() {
    ratios_are_those_of_two_sweeps("cpu-reference", "cpu");
}

#[test]
fn relative_rows_are_the_ratios_of_two_sweeps_on_the_gpu() {
    if crate::common::gpu("relative_rows_are_the_ratios_of_two_sweeps_on_the_gpu").is_none() {
        return;
    }
    ratios_are_those_of_two_sweeps("gpu", "gpu");
}

/// A sweep without factors evaluates the reference once per event; a Saltelli design of one
/// rod and two factors once per distinct car (A, B and each factor's AB: the rod's AB is on
/// A's car), and gives gamma's indices first.
#[test]
fn the_reference_is_evaluated_once_per_distinct_car_and_event() {
    let d = dir("once");
    let plain = file(
        &d,
        "plain.toml",
        "vary = [\"k1\", \"k3\"]\nsampler = \"sobol\"\ncount = 12\nbatch = 5\n\
         reference_kn_per_mm = [2.0, 8.0, 1.5, 3.0, 1.5]",
        "",
    );
    let o = ok(run(&plain, &d.join("plain"), "cpu", &["--json", "--csv"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["reference_evaluations"], 2, "{}", v["run"]);
    let csv = std::fs::read_to_string(d.join("plain/_results.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.ends_with(
            ",precision,relative_r1,relative_r2,relative_r3,relative_r4,relative_r5,relative_gamma"
        ),
        "{header}"
    );
    let saltelli = file(
        &d,
        "saltelli.toml",
        "vary = [\"k2\"]\nsampler = \"saltelli\"\ncount = 8\nbatch = 7\n\
         reference_kn_per_mm = \"baseline\"",
        FACTORS,
    );
    let o = ok(run(&saltelli, &d.join("saltelli"), "cpu", &["--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    // 8 base points x (3 + 2) rows, 4 cars each, on 2 events.
    assert_eq!(v["run"]["candidates"], 80);
    assert_eq!(v["run"]["reference_evaluations"], 64, "{}", v["run"]);
    let s = v["summary"]["sensitivity"].as_object().unwrap();
    let names: Vec<&String> = s.keys().take(4).collect();
    assert_eq!(
        names,
        [
            "gamma@event 0_log",
            "gamma@event 0",
            "gamma@event 1_log",
            "gamma@event 1"
        ],
        "{:?}",
        s.keys().collect::<Vec<_>>()
    );
    let e = &s["gamma@event 0_log"];
    assert_eq!(
        e["vary"],
        serde_json::json!(["k2", "vertical_rate", "coil_rate"])
    );
    let text = String::from_utf8(
        ok(Command::new(env!("CARGO_BIN_EXE_silentblock"))
            .args(["summarize"])
            .arg(d.join("saltelli"))
            .output()
            .unwrap())
        .stdout,
    )
    .unwrap();
    assert!(
        text.contains("relative to the reference design (\"baseline\", C0)")
            && text.contains("gamma@event 0_log"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_bad_reference_exits_2_naming_the_file_the_key_and_the_value() {
    let d = dir("bad");
    let cases = [
        ("[5.0, 8.0, 1.5]", "[5, 8, 1.5]", "5 numbers"),
        (
            "[5.0, 8.0, 1.5, 3.0, nan]",
            "reference_kn_per_mm[4] = NaN",
            "finite",
        ),
        (
            "[5.0, 8.0, 1.5, 3.0, 20.0]",
            "reference_kn_per_mm[4] = 20",
            "design box",
        ),
        ("\"c0\"", "reference_kn_per_mm = \"c0\"", "\"baseline\""),
        ("1.5", "floating point `1.5`", "array"),
    ];
    for (i, (value, named, rule)) in cases.iter().enumerate() {
        let f = file(
            &d,
            &format!("bad{i}.toml"),
            &format!("vary = [\"k1\"]\ncount = 4\nreference_kn_per_mm = {value}"),
            "",
        );
        let out = d.join(format!("out{i}"));
        let o = run(&f, &out, "cpu", &[]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{value}: {stderr}");
        let at = format!("{}:6:", f.display());
        assert!(
            stderr.contains(&at)
                && stderr.contains("[sweep] reference_kn_per_mm")
                && stderr.contains(named)
                && stderr.contains(rule),
            "{value}: {stderr}"
        );
        assert!(!out.exists(), "{value}: the results directory was created");
    }
    // vary = [] needs factors to sample.
    let f = file(&d, "none.toml", "vary = []\ncount = 4", "");
    let o = run(&f, &d.join("none"), "cpu", &[]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("[sweep] vary = []") && stderr.contains("[[factors]]"),
        "{stderr}"
    );
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_killed_relative_sweep_resumes_to_the_uninterrupted_rows_and_refuses_another_reference() {
    let d = dir("resume");
    let keys = "vary = [\"k2\", \"k4\"]\nsampler = \"sobol\"\ncount = 240\nseed = 6\nbatch = 8\n";
    let f = file(
        &d,
        "r.toml",
        &format!("{keys}reference_kn_per_mm = {C0}"),
        FACTORS,
    );
    let whole = d.join("whole");
    ok(run(&f, &whole, "cpu", &[]));
    let all = rows(&whole);
    assert_eq!(all.rows(), 480);
    assert!(all.f64s("relative_gamma").is_some());

    let cut = d.join("cut");
    let at_kill = killed_sweep(&f, &cut, 3, Duration::from_secs(120));
    assert!(
        (3..30).contains(&at_kill),
        "killed mid-sweep: {at_kill} of 30 parts"
    );
    let o = ok(run(&f, &cut, "cpu", &["--resume", "--json"]));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["parts_skipped"].as_u64(), Some(at_kill as u64));
    assert!(rows(&cut).identical(&all), "resumed rows differ");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(whole.join(sweep::MANIFEST)).unwrap())
            .unwrap();
    assert_eq!(
        manifest["sweep"]["reference"]["kn_per_mm"],
        serde_json::json!([5.0, 8.0, 1.5, 3.0, 1.5]),
        "{manifest}"
    );

    // Another reference, or none, into the same directory is another sweep.
    for other in [format!("reference_kn_per_mm = {C1}"), String::new()] {
        let g = file(&d, "other.toml", &format!("{keys}{other}"), FACTORS);
        let o = run(&g, &whole, "cpu", &["--resume"]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{other}: {stderr}");
        assert!(
            stderr.contains("holds another sweep") && stderr.contains("reference_kn_per_mm:"),
            "{other}: {stderr}"
        );
    }
    let _ = std::fs::remove_dir_all(&d);
}

/// The explorer of a sweep with a reference has an axis per relative value, gamma among them,
/// beside the criteria and of each row's event, with the rows' values.
#[test]
fn the_explorer_has_an_axis_per_relative_value() {
    let d = dir("explore");
    let keys = format!(
        "vary = []\nfixed_kn_per_mm = {C1}\nreference_kn_per_mm = \"baseline\"\nsampler = \"sobol\"\n\
         count = 8\nseed = 2\n"
    );
    let f = file(&d, "s.toml", &keys, FACTORS);
    let out = d.join("out");
    ok(run(&f, &out, "cpu", &[]));
    let page = crate::explore::explore(&out);
    let data = crate::explore::data(&out);
    let columns = data["columns"].as_array().expect("columns");
    // k1..k5 are held at C1 (`vary = []`): no axis of theirs in the page, a note naming them
    // with their values; the factors and the relative values are axes.
    if let Some(exe) = crate::explore::browser("the_explorer_has_an_axis_per_relative_value") {
        let (dom, s) = crate::explore::loaded(&exe, &d, &format!("file://{}", page.display()));
        let strings = crate::explore::strings;
        assert_eq!(strings(&s["held"]), ["k1", "k2", "k3", "k4", "k5"], "{s}");
        let axes = strings(&s["axes"]);
        assert!(!axes.iter().any(|a| a.starts_with('k')), "{axes:?}");
        assert!(
            axes.iter().any(|a| a == "relative_gamma") && axes.iter().any(|a| a == "r4"),
            "{axes:?}"
        );
        let factors = columns.iter().filter(|c| c["role"] == "factor").count();
        assert!(factors > 0 && axes.len() > factors, "{axes:?}");
        assert!(
            dom.contains("held at one value, so not drawn as axes (in the table): k1 = 14 kN/mm"),
            "the note names k1 at its 14 kN/mm"
        );
    }
    let table = rows(&out);
    for name in ["relative_r1", "relative_r4", "relative_gamma"] {
        let c = columns
            .iter()
            .find(|c| c["key"] == name)
            .unwrap_or_else(|| panic!("no axis {name}"));
        assert_eq!(c["role"], "criterion", "{name}");
        assert_eq!(c["per_event"], true, "{name}");
        let values: Vec<Option<f64>> = c["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64())
            .collect();
        assert_eq!(values.len(), 16, "{name}: 8 designs on 2 events");
        let mut want = column(&table, name).to_vec();
        let mut got = values;
        let key = |v: &Option<f64>| v.map(f64::to_bits);
        want.sort_by_key(key);
        got.sort_by_key(key);
        assert_eq!(got, want, "{name}");
    }
    // Without the key, none.
    let plain = file(
        &d,
        "p.toml",
        "vary = []\nsampler = \"sobol\"\ncount = 8\n",
        FACTORS,
    );
    let out = d.join("plain");
    ok(run(&plain, &out, "cpu", &[]));
    crate::explore::explore(&out);
    let data = crate::explore::data(&out);
    let keys: Vec<&str> = data["columns"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|c| c["key"].as_str())
        .collect();
    assert!(!keys.iter().any(|k| k.starts_with("relative_")), "{keys:?}");
    let _ = std::fs::remove_dir_all(&d);
}
