//! Sweeps over design factors as a user runs them: a sweep killed with SIGKILL resumes to the
//! rows of an uninterrupted one, factor columns included, and a Saltelli sweep with factors
//! ranks them in `_plots/sensitivity_factors.{png,svg}`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use silentblock::run::store::Table;
use silentblock::run::sweep;

use crate::sweep::killed_sweep;

/// Three joint coordinates of rod 4, beside k1, k3 and k4.
const FACTORS: &str = "[[factors]]\nfield = \"vehicle.a4_mm.y\"\nlo = -3.0\nhi = 3.0\n\
                       [[factors]]\nfield = \"vehicle.b4_mm.x\"\nlo = -3.0\nhi = 3.0\n\
                       [[factors]]\nfield = \"vehicle.a4_mm.z\"\nlo = -2.0\nhi = 2.0\n";

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "silentblock-factor-sweep-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn file(d: &Path, sampler: &str, count: usize, batch: usize) -> PathBuf {
    let path = d.join("f.toml");
    let text = format!(
        "[event]\nduration_s = 0.25\n\
         [sweep]\nvary = [\"k1\", \"k3\", \"k4\"]\nsampler = \"{sampler}\"\ncount = {count}\n\
         seed = 5\nbatch = {batch}\n{FACTORS}"
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(file: &Path, out: &Path, args: &[&str]) -> Output {
    let o = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--backend", "cpu"])
        .args(args)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    o
}

fn rows(d: &Path) -> Table {
    sweep::layout().read_dir(d).unwrap()
}

#[test]
fn a_killed_factor_sweep_resumes_to_the_rows_of_an_uninterrupted_one() {
    let d = dir("resume");
    let f = file(&d, "sobol", 320, 8);
    let whole = d.join("whole");
    sweep(&f, &whole, &[]);
    let all = rows(&whole);
    assert_eq!(all.rows(), 320);
    let a4_y = all.f64s("factor_a4_y").expect("a column per factor");
    let spread = a4_y
        .iter()
        .flatten()
        .fold((f64::MAX, f64::MIN), |(lo, hi), x| (lo.min(*x), hi.max(*x)));
    assert!(
        spread.0 >= -3.0 && spread.1 <= 3.0 && spread.1 - spread.0 > 5.0,
        "{spread:?}"
    );

    let cut = d.join("cut");
    let at_kill = killed_sweep(&f, &cut, 3, Duration::from_secs(120));
    assert!(
        (3..40).contains(&at_kill),
        "killed mid-sweep: {at_kill} of 40 parts"
    );
    assert_eq!(rows(&cut).rows(), at_kill * 8);

    let o = sweep(&f, &cut, &["--resume", "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["parts_skipped"].as_u64(), Some(at_kill as u64));
    assert!(rows(&cut).identical(&all), "resumed rows differ");
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_saltelli_sweep_with_factors_ranks_them_by_total_index() {
    let d = dir("ranked");
    let f = file(&d, "saltelli", 16, 64);
    let out = d.join("out");
    let o = sweep(&f, &out, &["--json"]);
    // 16 base points over 3 rods and 3 factors: 16 x (6 + 2) designs.
    assert_eq!(rows(&out).rows(), 128);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let e = &v["summary"]["sensitivity"]["r4_log"];
    assert_eq!(
        e["vary"],
        serde_json::json!(["k1", "k3", "k4", "a4_y", "b4_x", "a4_z"])
    );
    let plots = out.join("_plots");
    assert!(
        std::fs::metadata(plots.join("sensitivity_factors.png"))
            .unwrap()
            .len()
            > 0
    );
    let svg = std::fs::read_to_string(plots.join("sensitivity_factors.svg")).unwrap();
    // Each factor is a row, the rods are not.
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    for name in ["a4_y", "b4_x", "a4_z"] {
        assert!(texts.contains(&name), "{name}");
    }
    assert!(!texts.contains(&"k1"));
    assert!(svg.contains("r4_log") && svg.contains("largest first"));
    // A sweep without factors has no such figure.
    let plain = d.join("plain.toml");
    let text = std::fs::read_to_string(&f).unwrap();
    std::fs::write(&plain, &text[..text.find("[[factors]]").unwrap()]).unwrap();
    let out2 = d.join("out2");
    sweep(&plain, &out2, &[]);
    assert!(out2.join("_plots/sensitivity.png").is_file());
    assert!(!out2.join("_plots/sensitivity_factors.png").exists());
    let _ = std::fs::remove_dir_all(&d);
}
