//! Sweeps run as a user runs them: every shipped sweep file parses, a killed sweep resumes to
//! the rows of an uninterrupted one, rows do not depend on the thread count or on sharding,
//! and a Slurm job array (a real one-node cluster where `sbatch` exists) writes the same rows.

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use silentblock::run::store::Table;
use silentblock::run::sweep::{self, Manifest, spec};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_silentblock"))
}

/// A fresh directory for one test.
fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-sweep-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A sweep file of `count` designs in batches of `batch`, written into `dir`.
fn sweep_file(dir: &Path, name: &str, count: usize, batch: usize, extra: &str) -> PathBuf {
    let path = dir.join(name);
    let text = format!(
        "[sweep]\nvary = [\"k1\", \"k3\", \"k4\"]\nsampler = \"sobol\"\ncount = {count}\nseed = 3\nbatch = {batch}\n{extra}"
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(file: &Path, out: &Path, args: &[&str], threads: Option<&str>) -> Output {
    let mut cmd = bin();
    cmd.arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--backend", "cpu"])
        .args(args);
    if let Some(t) = threads {
        cmd.env("RAYON_NUM_THREADS", t);
    }
    cmd.output().expect("the binary runs")
}

fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "failed ({:?}): {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

fn rows(dir: &Path) -> Table {
    sweep::layout().read_dir(dir).unwrap()
}

fn parts(dir: &Path) -> usize {
    silentblock::run::store::parts(dir).unwrap().len()
}

/// Starts a sweep of `file` into `out` on the CPU backend and kills it with SIGKILL (no
/// chance to clean up) once it has written `at_least` parts, or after `wait`; returns the
/// parts present then.
pub(crate) fn killed_sweep(file: &Path, out: &Path, at_least: usize, wait: Duration) -> usize {
    let mut child = bin()
        .arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--backend", "cpu"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let count = || silentblock::run::store::parts(out).map_or(0, |p| p.len());
    let t0 = Instant::now();
    while count() < at_least && t0.elapsed() < wait {
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    count()
}

#[test]
fn every_shipped_sweep_file_parses() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps");
    let mut sweeps = 0;
    let mut optimizers = 0;
    for entry in std::fs::read_dir(&root).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("toml") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        if text.lines().any(|l| l.trim() == "[sweep]") {
            let f = spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
            assert!(
                f.spec.count > 0 && !f.models.is_empty(),
                "{}",
                path.display()
            );
            sweeps += 1;
        } else {
            silentblock::scenario::load(&path).unwrap_or_else(|e| panic!("{e}"));
        }
        if text.lines().any(|l| l.trim() == "[optimize]") {
            silentblock::run::optimize::spec::load(&path).unwrap_or_else(|e| panic!("{e}"));
            optimizers += 1;
        }
    }
    assert!(sweeps >= 3, "smoke, global and robust at least: {sweeps}");
    assert!(
        optimizers >= 4,
        "paper, pareto, constrained, compare: {optimizers}"
    );
    let global = spec::load(&root.join("global.toml")).unwrap();
    assert_eq!(global.spec.count, 65_536);
    assert_eq!(global.spec.sampler.name(), "sobol");
    assert_eq!(global.spec.vary.len(), 5);
    let robust = spec::load(&root.join("robust.toml")).unwrap();
    assert!(robust.spec.events.len() >= 3);
    // roads.toml: the five kinds of road, at least 12 events.
    let roads = spec::load(&root.join("roads.toml")).unwrap();
    assert!(roads.models.len() >= 12);
    let mut kinds: Vec<&str> = roads
        .models
        .iter()
        .map(|m| m.params.event.road.name())
        .collect();
    kinds.dedup();
    kinds.sort_unstable();
    kinds.dedup();
    assert_eq!(
        kinds,
        ["pothole", "profile", "ramp", "trapezoid", "triangle"]
    );
}

#[test]
fn a_sweep_runs_the_scenario_s_events_and_names_them_in_its_rows() {
    let d = dir("events");
    let events = "[[events]]\nname = \"bump\"\n\
                  [[events]]\nname = \"pothole\"\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n\
                  [[events]]\nname = \"table\"\nroad = \"trapezoid\"\nheight_mm = 40\nramp_mm = 100\ntop_mm = 200\n";
    let file = sweep_file(&d, "e.toml", 8, 4, events);
    let out = d.join("out");
    ok(&sweep(&file, &out, &[], None));
    let t = rows(&out);
    assert_eq!(t.rows(), 24);
    let names = t.strs("event_name").unwrap();
    let event = t.u64s("event").unwrap();
    let height = t.f64s("event_bump_height_mm").unwrap();
    let base = t.f64s("event_bump_base_mm").unwrap();
    for r in 0..t.rows() {
        let e = event[r].unwrap() as usize;
        assert_eq!(names[r].as_deref(), Some(["bump", "pothole", "table"][e]));
        // The bump's height and base where the road has them.
        assert_eq!(height[r].is_some(), e != 1, "row {r}");
        assert_eq!(base[r].is_some(), e == 0, "row {r}");
    }
    assert_eq!(height.iter().flatten().filter(|&&h| h == 40.0).count(), 8);
    let s = summarize(&out);
    assert_eq!(
        s["summary"]["event_names"],
        serde_json::json!(["bump", "pothole", "table"])
    );
    assert_eq!(s["summary"]["events"], 3);
    // Events in both places are refused.
    let both = sweep_file(
        &d,
        "both.toml",
        8,
        4,
        &format!("{events}[[sweep.events]]\nspeed_km_h = 30.0\n"),
    );
    let o = sweep(&both, &d.join("out2"), &[], None);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("both.toml") && err.contains("[[sweep.events]]"),
        "{err}"
    );
}

#[test]
fn malformed_sweep_file_exits_2_naming_file_line_and_field() {
    let d = dir("malformed");
    let cases = [
        ("count = -4", "[sweep] count"),
        ("count = 8\nsampler = \"halton\"", "[sweep] sampler"),
        ("count = 8\ncolour = 1", "colour"),
        (
            "count = 8\nbounds_kn_per_mm = [0.1, 14.0]",
            "[sweep] bounds_kn_per_mm",
        ),
        ("count = 8\nvary = [\"k6\"]", "[sweep] vary[0]"),
        (
            "count = 8\n[[sweep.events]]\nspeed_km_h = -5.0",
            "speed_km_h",
        ),
    ];
    for (i, (body, field)) in cases.iter().enumerate() {
        let path = d.join(format!("bad{i}.toml"));
        std::fs::write(&path, format!("[sweep]\n{body}\n")).unwrap();
        let out = d.join(format!("out{i}"));
        let o = sweep(&path, &out, &[], None);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{body}: {err}");
        let name = path.display().to_string();
        assert!(err.contains(&format!("{name}:")), "{body}: {err}");
        assert!(err.contains(field), "{body}: {err}");
        assert!(!out.exists(), "{body}: nothing is written");
    }
}

#[test]
fn killed_sweep_resumes_to_the_rows_of_an_uninterrupted_one() {
    let d = dir("resume");
    let file = sweep_file(&d, "s.toml", 480, 8, "");
    let whole = d.join("whole");
    ok(&sweep(&file, &whole, &[], None));
    assert_eq!(parts(&whole), 60);

    let cut = d.join("cut");
    let at_kill = killed_sweep(&file, &cut, 3, Duration::from_secs(60));
    assert!(
        (3..60).contains(&at_kill),
        "the run was killed mid-sweep: {at_kill} of 60 parts"
    );
    // Every part present is complete and reads back.
    assert_eq!(rows(&cut).rows(), at_kill * 8);

    // Without --resume the directory is refused, and nothing changes.
    let o = sweep(&file, &cut, &[], None);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    assert_eq!(parts(&cut), at_kill);

    let o = sweep(&file, &cut, &["--resume", "--json"], None);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["run"]["parts_skipped"].as_u64(), Some(at_kill as u64));
    assert_eq!(
        v["run"]["parts_written"].as_u64(),
        Some(60 - at_kill as u64)
    );
    assert!(rows(&cut).identical(&rows(&whole)), "resumed rows differ");
    // No temporary file is left, nor read.
    let stray: Vec<_> = std::fs::read_dir(&cut)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(stray.is_empty(), "{stray:?}");
}

#[test]
fn resume_refuses_a_changed_file_seed_or_precision() {
    let d = dir("refuse");
    let file = sweep_file(&d, "s.toml", 16, 8, "");
    let out = d.join("out");
    ok(&sweep(&file, &out, &[], None));
    let reseeded = d.join("reseeded.toml");
    std::fs::write(
        &reseeded,
        std::fs::read_to_string(&file)
            .unwrap()
            .replace("seed = 3", "seed = 4"),
    )
    .unwrap();
    let o = sweep(&reseeded, &out, &["--resume"], None);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("seed: 3 in the directory, 4 now"), "{err}");
    let changed = sweep_file(&d, "changed.toml", 16, 8, "[event]\nspeed_km_h = 50.0\n");
    let o = sweep(&changed, &out, &["--resume"], None);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("fingerprint"), "{err}");
    // Precision: the manifest of an f32 run against this f64 directory.
    let held = Manifest::read(&out).unwrap();
    let f = spec::load(&file).unwrap();
    let f32_run = Manifest::of(&f, silentblock::backend::Precision::F32);
    assert_eq!(held, Manifest::of(&f, silentblock::backend::Precision::F64));
    assert_ne!(held, f32_run);
    // Comments and layout do not change the fingerprint.
    let commented = d.join("commented.toml");
    std::fs::write(
        &commented,
        format!("# a comment\n\n{}", std::fs::read_to_string(&file).unwrap()),
    )
    .unwrap();
    let c = spec::load(&commented).unwrap();
    assert_eq!(sweep::fingerprint(&c), sweep::fingerprint(&f));
}

#[test]
fn rows_do_not_depend_on_threads_or_shards() {
    let d = dir("threads");
    let file = sweep_file(
        &d,
        "s.toml",
        40,
        8,
        "[[sweep.events]]\n[[sweep.events]]\nspeed_km_h = 30.0\nbump_height_mm = 30.0\n",
    );
    let one = d.join("one");
    let two = d.join("two");
    ok(&sweep(&file, &one, &[], Some("1")));
    ok(&sweep(&file, &two, &[], Some("2")));
    let a = rows(&one);
    assert_eq!(a.rows(), 80, "40 designs x 2 events");
    assert!(a.identical(&rows(&two)), "1 and 2 threads differ");
    let sharded = d.join("sharded");
    for i in 0..3 {
        ok(&sweep(
            &file,
            &sharded,
            &["--shard", &format!("{i}/3")],
            None,
        ));
    }
    assert!(a.identical(&rows(&sharded)), "3 shards differ from one run");
    // The second event is the slower, lower bump: other r4, same K&C.
    let r4 = a.f64s("r4").unwrap();
    let r1 = a.f64s("criteria_r1_residual").unwrap();
    assert_ne!(r4[0], r4[1]);
    assert_eq!(r1[0], r1[1]);
    let s = summarize(&one);
    assert_eq!(s["summary"]["events"], 2);
    assert_eq!(s["summary"]["designs"], 40);
    assert!(
        s["summary"]["best"]
            .as_array()
            .unwrap()
            .iter()
            .any(|b| b["criterion"] == "r4_mean")
    );
}

fn summarize(dir: &Path) -> serde_json::Value {
    let o = bin()
        .arg("summarize")
        .arg(dir)
        .arg("--json")
        .output()
        .unwrap();
    ok(&o);
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn smoke_sweep_writes_dataset_summary_and_figures() {
    let d = dir("smoke");
    let out = d.join("smoke");
    let smoke = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/smoke.toml");
    let o = sweep(&smoke, &out, &["--json", "--csv"], None);
    ok(&o);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &v["summary"];
    let designs = s["designs"].as_u64().unwrap();
    assert_eq!(designs, spec::load(&smoke).unwrap().spec.count as u64);
    assert_eq!(
        s["ok"].as_u64().unwrap() + s["diverged"].as_u64().unwrap(),
        designs
    );
    assert!(!s["non_dominated"].as_array().unwrap().is_empty());
    let rho = s["spearman_compliance_r4"]["rho"].as_f64().unwrap();
    let ci = &s["spearman_compliance_r4"]["ci95"];
    assert!(ci[0].as_f64().unwrap() <= rho && rho <= ci[1].as_f64().unwrap());
    for file in ["_manifest.json", "_summary.json", "_results.csv"] {
        assert!(out.join(file).is_file(), "{file}");
    }
    for name in [
        "scatter_matrix",
        "histograms",
        "r4_vs_compliance",
        "criteria_vs_design",
    ] {
        for ext in ["png", "svg"] {
            let p = out.join("_plots").join(format!("{name}.{ext}"));
            assert!(p.is_file(), "{}", p.display());
        }
    }
    // The CSV holds every row with the Parquet columns.
    let csv = std::fs::read_to_string(out.join("_results.csv")).unwrap();
    let table = rows(&out);
    assert_eq!(csv.lines().count(), table.rows() + 1);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let names: Vec<&str> = table.columns.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(header, names);
}

#[test]
fn grid_sweep_of_two_rods_has_a_heat_map() {
    let d = dir("grid");
    let path = d.join("grid.toml");
    std::fs::write(
        &path,
        "[sweep]\nvary = [\"k3\", \"k4\"]\nsampler = \"grid\"\npoints_per_axis = [4, 3]\nbatch = 5\n",
    )
    .unwrap();
    let out = d.join("out");
    ok(&sweep(&path, &out, &[], None));
    let t = rows(&out);
    assert_eq!(t.rows(), 12);
    assert!(out.join("_plots/heatmap.png").is_file());
    // The fixed rods keep the baseline; the grid includes its bounds.
    let k1 = t.f64s("design_kN_per_mm_1").unwrap();
    assert!(k1.iter().all(|k| *k == Some(5.0)));
    let k3 = t.f64s("design_kN_per_mm_3").unwrap();
    assert!((k3[0].unwrap() - 0.14).abs() < 1e-12 && (k3[11].unwrap() - 14.0).abs() < 1e-9);
}

/// Set to 1 (CI does) to make a missing Slurm cluster a failure instead of a skip.
const REQUIRE_SLURM: &str = "SILENTBLOCK_REQUIRE_SLURM";

#[test]
fn slurm_job_array_writes_the_rows_of_one_run() {
    let have_sbatch = Command::new("sbatch")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have_sbatch {
        if std::env::var(REQUIRE_SLURM).as_deref() == Ok("1") {
            panic!(
                "{REQUIRE_SLURM}=1 but sbatch is not available (../shared/slurm/start-local-cluster starts one)"
            );
        }
        eprintln!(
            "skipping slurm_job_array_writes_the_rows_of_one_run: no sbatch (start a cluster with ../shared/slurm/start-local-cluster; set {REQUIRE_SLURM}=1 to fail instead)"
        );
        return;
    }
    let d = dir("slurm");
    let file = sweep_file(&d, "s.toml", 56, 8, "");
    let whole = d.join("whole");
    ok(&sweep(&file, &whole, &[], None));
    let sharded = d.join("sharded");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/slurm/sweep.sbatch");
    let o = Command::new("sbatch")
        .arg("--wait")
        .arg("--array=0-3")
        .arg(format!("--chdir={}", d.display()))
        .arg(&script)
        .env("SWEEP_FILE", &file)
        .env("SWEEP_OUT", &sharded)
        .env("SWEEP_BACKEND", "cpu")
        .env("SILENTBLOCK_BIN", env!("CARGO_BIN_EXE_silentblock"))
        .output()
        .unwrap();
    let logs: String = std::fs::read_dir(&d)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("slurm-"))
        .map(|e| std::fs::read_to_string(e.path()).unwrap_or_default())
        .collect();
    assert!(
        o.status.success(),
        "sbatch: {}{}\n{logs}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    // Four tasks ran, each its own shard.
    for i in 0..4 {
        assert!(logs.contains(&format!("shard {i}/4")), "task {i}: {logs}");
    }
    assert_eq!(parts(&sharded), 7);
    assert!(
        rows(&sharded).identical(&rows(&whole)),
        "the array's rows differ"
    );
}

#[test]
fn gpu_sweep_records_f32_and_refuses_to_join_an_f64_directory() {
    if crate::common::gpu("gpu_sweep_records_f32_and_refuses_to_join_an_f64_directory").is_none() {
        return;
    }
    let d = dir("gpu");
    let file = sweep_file(&d, "s.toml", 12, 6, "");
    let out = d.join("out");
    let mut cmd = bin();
    let o = cmd
        .arg("sweep")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--backend", "gpu", "--json"])
        .output()
        .unwrap();
    ok(&o);
    assert_eq!(Manifest::read(&out).unwrap().precision.name(), "f32");
    let t = rows(&out);
    assert_eq!(t.rows(), 12);
    assert!(
        t.strs("precision")
            .unwrap()
            .iter()
            .all(|p| p.as_deref() == Some("f32"))
    );
    assert!(
        t.strs("backend").unwrap()[0]
            .as_deref()
            .unwrap()
            .starts_with("gpu")
    );
    // A CPU (f64) run may not add its rows to this f32 directory.
    let o = sweep(&file, &out, &["--resume"], None);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("precision: f32 in the directory, f64 now"),
        "{err}"
    );
}

#[test]
fn a_saltelli_sweep_writes_its_blocks_and_summarizes_sobol_indices() {
    let d = dir("saltelli");
    let path = d.join("saltelli.toml");
    // N = 16 base points over three rods: 16 x 5 = 80 designs in parts of 30.
    let text = "[event]\nduration_s = 0.2\n\
                [sweep]\nvary = [\"k1\", \"k3\", \"k4\"]\nsampler = \"saltelli\"\ncount = 16\nseed = 3\nbatch = 30\n";
    std::fs::write(&path, text).unwrap();
    let out = d.join("out");
    let o = sweep(&path, &out, &["--json"], None);
    ok(&o);
    let t = rows(&out);
    assert_eq!(t.rows(), 80);
    let index = t.u64s("index").unwrap();
    let block = t.strs("block").unwrap();
    let names = ["A", "B", "AB_k1", "AB_k3", "AB_k4"];
    for r in 0..t.rows() {
        let j = index[r].unwrap() as usize;
        assert_eq!(block[r].as_deref(), Some(names[j % 5]), "row {r}");
    }
    // AB_k3 is A with k3 from B: its k1 and k4 are A's, its k3 B's.
    let k = |i: usize| t.f64s(&format!("design_kN_per_mm_{i}")).unwrap();
    let at = |j: usize| (0..t.rows()).find(|&r| index[r] == Some(j as u64)).unwrap();
    let (a, b, ab3) = (at(10), at(11), at(13));
    assert_eq!((k(1)[ab3], k(4)[ab3]), (k(1)[a], k(4)[a]));
    assert_eq!(k(3)[ab3], k(3)[b]);
    assert_ne!(k(3)[a], k(3)[b]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let s = &v["summary"]["sensitivity"];
    for name in ["r4_log", "r4", "r1_log", "compliance_log"] {
        let e = &s[name];
        assert_eq!(
            e["vary"],
            serde_json::json!(["k1", "k3", "k4"]),
            "{name}: {s}"
        );
        assert_eq!(e["first"].as_array().unwrap().len(), 3, "{name}");
        assert_eq!(e["total_ci"].as_array().unwrap().len(), 3, "{name}");
        assert_eq!(e["n"], 16, "{name}");
        let total: Vec<f64> = e["total"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(total.iter().all(|t| *t >= 0.0), "{name}: {total:?}");
    }
    assert!(out.join("_plots/sensitivity.png").is_file());
    // A base count that is not a power of two is refused, naming the rule.
    std::fs::write(&path, text.replace("count = 16", "count = 12")).unwrap();
    let o = sweep(&path, &d.join("out2"), &[], None);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("count") && err.contains("power of two"),
        "{err}"
    );
}
