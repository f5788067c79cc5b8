//! The explorer page in a real browser: a small sweep, `silentblock explore DIR`, then
//! headless Chromium opens the page from the file system with a brush on r4 in its URL; the
//! page's own status (`<pre id="sb-status">`) must report no errors, every row drawn, and
//! the brushed rows this test computes from the Parquet rows. A screenshot is decoded and
//! must not be blank (kept as target/test-artifacts/explore.png). Without a Chromium binary
//! the browser tests skip, unless SILENTBLOCK_REQUIRE_BROWSER=1 (CI sets it).

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;
use silentblock::run::{optimize, sweep};

/// Set to 1 (CI does) to make a missing Chromium a failure instead of a skip.
const REQUIRE_BROWSER: &str = "SILENTBLOCK_REQUIRE_BROWSER";

/// The names a Chromium binary goes by.
const BROWSERS: [&str; 4] = [
    "chromium",
    "chromium-browser",
    "google-chrome",
    "google-chrome-stable",
];

pub(crate) fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_silentblock"))
}

pub(crate) fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-explore-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub(crate) fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "failed ({:?}): {}",
        o.status,
        String::from_utf8_lossy(&o.stderr)
    );
}

/// The first Chromium on PATH; None, with a message, where there is none and
/// SILENTBLOCK_REQUIRE_BROWSER is not 1.
pub(crate) fn browser(test: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let found = BROWSERS.iter().find_map(|name| {
        std::env::split_paths(&path)
            .map(|d| d.join(name))
            .find(|p| p.is_file())
    });
    if found.is_none() {
        if std::env::var(REQUIRE_BROWSER).as_deref() == Ok("1") {
            panic!("{REQUIRE_BROWSER}=1 but no browser found on PATH (tried {BROWSERS:?})");
        }
        eprintln!(
            "skipping {test}: no Chromium on PATH (tried {BROWSERS:?}; apt-get install chromium; set {REQUIRE_BROWSER}=1 to fail instead)"
        );
    }
    found
}

/// Runs headless Chromium on `url` with `args` (its own profile in `profile`), at most two
/// minutes; returns stdout (written to a file beside the profile: a pipe left unread would
/// stall it).
pub(crate) fn chromium(exe: &Path, profile: &Path, args: &[String], url: &str) -> String {
    std::fs::create_dir_all(profile).unwrap();
    let (stdout, stderr) = (profile.join("stdout.txt"), profile.join("stderr.txt"));
    let mut child = Command::new(exe)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--enable-unsafe-swiftshader",
            "--use-gl=swiftshader",
            "--no-first-run",
            "--virtual-time-budget=60000",
        ])
        .arg(format!(
            "--user-data-dir={}",
            profile.join("chromium").display()
        ))
        .args(args)
        .arg(url)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&stdout).unwrap())
        .stderr(std::fs::File::create(&stderr).unwrap())
        .spawn()
        .expect("the browser starts");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > Duration::from_secs(120) {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{} did not finish within 120 s on {url}", exe.display());
        }
        std::thread::sleep(Duration::from_millis(100));
    };
    assert!(
        status.success(),
        "{} failed on {url}: {}",
        exe.display(),
        std::fs::read_to_string(&stderr).unwrap_or_default()
    );
    std::fs::read_to_string(&stdout).unwrap()
}

/// The page's status object, from the DOM Chromium dumped.
pub(crate) fn status(dom: &str) -> Value {
    let start = dom
        .find("<pre id=\"sb-status\">")
        .unwrap_or_else(|| panic!("no sb-status in the page:\n{}", &dom[..dom.len().min(2000)]))
        + "<pre id=\"sb-status\">".len();
    let end = start + dom[start..].find("</pre>").expect("sb-status closes");
    let text = dom[start..end]
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&amp;", "&");
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("sb-status is not JSON ({e}): {text}"))
}

/// The strings of a JSON array of the page's status (`axes`, `held`).
pub(crate) fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .unwrap_or_else(|| panic!("not an array: {v}"))
        .iter()
        .map(|x| {
            x.as_str()
                .unwrap_or_else(|| panic!("not a string: {x}"))
                .to_string()
        })
        .collect()
}

/// The page at `url` loaded in headless Chromium (profile in `d`): its DOM and its status,
/// which must report no errors and a finished load.
pub(crate) fn loaded(exe: &Path, d: &Path, url: &str) -> (String, Value) {
    let dom = chromium(exe, &d.join("profile"), &["--dump-dom".into()], url);
    let s = status(&dom);
    assert_eq!(s["errors"], serde_json::json!([]), "{s}");
    assert_eq!(s["ready"], true, "{s}");
    (dom, s)
}

/// `silentblock explore DIR`: the page it prints.
pub(crate) fn explore(out: &Path) -> PathBuf {
    let o = bin().arg("explore").arg(out).output().unwrap();
    ok(&o);
    let page = PathBuf::from(String::from_utf8_lossy(&o.stdout).trim());
    assert_eq!(page, out.join("_explore/index.html"));
    for f in ["index.html", "plotly.min.js", "data.js"] {
        assert!(out.join("_explore").join(f).is_file(), "{f}");
    }
    page
}

/// The data the page reads, from data.js.
pub(crate) fn data(out: &Path) -> Value {
    let js = std::fs::read_to_string(out.join("_explore/data.js")).unwrap();
    let json = js
        .split_once("window.SILENTBLOCK_DATA = ")
        .expect("data.js assigns the data")
        .1
        .trim_end()
        .strip_suffix(';')
        .unwrap();
    serde_json::from_str(json).unwrap()
}

/// LO and HI of a brush on `values` that holds about the middle half of them, each halfway
/// between two neighbouring values, so no value lies near a bound.
pub(crate) fn middle_half(values: &[f64]) -> (f64, f64) {
    let mut v: Vec<f64> = values.to_vec();
    v.sort_by(f64::total_cmp);
    v.dedup();
    assert!(v.len() >= 8, "too few distinct values: {}", v.len());
    let (a, b) = (v.len() / 4, 3 * v.len() / 4);
    ((v[a - 1] + v[a]) / 2.0, (v[b] + v[b + 1]) / 2.0)
}

#[test]
fn explorer_page_brushes_the_rows_it_should_in_headless_chromium() {
    let d = dir("sweep");
    let file = d.join("s.toml");
    std::fs::write(
        &file,
        "[event]\nduration_s = 0.2\n[sweep]\nvary = [\"k1\", \"k2\", \"k3\", \"k4\", \"k5\"]\n\
         sampler = \"sobol\"\ncount = 64\nseed = 3\nbatch = 32\n",
    )
    .unwrap();
    let out = d.join("out");
    let o = bin()
        .arg("sweep")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--backend", "cpu", "--json"])
        .output()
        .unwrap();
    ok(&o);
    // The sweep's summary writes the page too.
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let files: Vec<&str> = v["files"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Value::as_str)
        .collect();
    assert!(
        files.iter().any(|f| f.ends_with("_explore/index.html")),
        "{files:?}"
    );
    let page = explore(&out);

    // The data: every row, k and criteria, the summary's non-dominated set, C0.
    let table = sweep::layout().read_dir(&out).unwrap();
    let n = table.rows();
    assert_eq!(n, 64);
    let e = data(&out);
    assert_eq!(e["rows"], n);
    let keys: Vec<&str> = e["columns"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["key"].as_str().unwrap())
        .collect();
    for k in ["k1", "k2", "k3", "k4", "k5", "r1", "r2", "r3", "r4", "r5"] {
        assert!(keys.contains(&k), "{k} in {keys:?}");
    }
    let nd = e["non_dominated"].as_array().unwrap();
    let members = nd.iter().filter(|f| f.as_u64() == Some(1)).count();
    assert_eq!(
        members,
        v["summary"]["non_dominated"].as_array().unwrap().len()
    );
    assert_eq!(e["references"][0]["name"], "C0");
    assert_eq!(
        e["references"][0]["k"],
        serde_json::json!([5.0, 8.0, 1.5, 3.0, 1.5])
    );
    // The compliance in mm/kN, as the CLI, the store and the figures give it (C0: 0.936).
    let compliance = e["columns"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["key"] == "compliance")
        .expect("the compliance column");
    assert_eq!(compliance["unit"], "mm/kN");
    let stored = table.f64s("longitudinal_compliance_mm_per_kN").unwrap();
    for (v, x) in compliance["values"].as_array().unwrap().iter().zip(stored) {
        let (v, x) = (v.as_f64().unwrap(), x.unwrap());
        assert!((v / x - 1.0).abs() < 1e-12, "{v} against the store's {x}");
    }
    let c0 = e["references"][0]["values"]["compliance"].as_f64().unwrap();
    assert!((c0 - 0.936).abs() < 5e-4, "C0's compliance {c0}");

    let Some(exe) = browser("explorer_page_brushes_the_rows_it_should_in_headless_chromium") else {
        return;
    };
    let index = table.u64s("index").unwrap();
    let r4: Vec<f64> = table
        .f64s("r4")
        .unwrap()
        .iter()
        .map(|x| x.unwrap())
        .collect();
    let (lo, hi) = middle_half(&r4);
    let expected: Vec<u64> = (0..n)
        .filter(|&r| lo <= r4[r] && r4[r] <= hi)
        .map(|r| index[r].unwrap())
        .collect();
    assert!(!expected.is_empty() && expected.len() < n);

    let url = format!("file://{}?brush=r4:{lo}:{hi}", page.display());
    let (_, s) = loaded(&exe, &d, &url);
    assert_eq!(s["rows"], n, "{s}");
    assert_eq!(s["drawn"], n, "every row is drawn below 20,000: {s}");
    // The sweep varies every k: each is an axis, none held.
    assert_eq!(s["held"], serde_json::json!([]), "{s}");
    assert_eq!(
        strings(&s["axes"])[..5],
        ["k1", "k2", "k3", "k4", "k5"],
        "{s}"
    );
    assert_eq!(s["brushed"], expected.len(), "{s}");
    assert_eq!(
        s["claim"],
        format!("{n} rows, {n} drawn, {} brushed", expected.len()),
        "{s}"
    );
    let got: Vec<u64> = s["brushed_indices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect();
    assert_eq!(got, expected);
    assert!(
        s["restyle_events"].as_u64().unwrap() >= 1,
        "the brush reached the page's plotly_restyle handler: {s}"
    );

    // A screenshot: the page's size, and far from blank.
    let shot = screenshot(&exe, &d, &url, "explore");
    let (width, height, pixels) = decode_rgb(&shot);
    assert_eq!((width, height), (1400, 1100));
    let background = pixels.iter().filter(|p| **p == [255, 255, 255]).count();
    let mut colours: Vec<[u8; 3]> = pixels.clone();
    colours.sort_unstable();
    colours.dedup();
    let inked = 1.0 - background as f64 / pixels.len() as f64;
    assert!(
        inked > 0.05 && colours.len() > 200,
        "the screenshot looks blank: {:.1} % not white, {} colours ({})",
        100.0 * inked,
        colours.len(),
        shot.display()
    );
}

/// A screenshot of the page at `url` (1400 x 1100), kept as target/test-artifacts/NAME.png.
pub(crate) fn screenshot(exe: &Path, d: &Path, url: &str, name: &str) -> PathBuf {
    let artifacts = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/test-artifacts");
    std::fs::create_dir_all(&artifacts).unwrap();
    let shot = artifacts.join(format!("{name}.png"));
    let _ = std::fs::remove_file(&shot);
    chromium(
        exe,
        &d.join("profile"),
        &[
            format!("--screenshot={}", shot.display()),
            "--window-size=1400,1100".into(),
            "--hide-scrollbars".into(),
        ],
        url,
    );
    shot
}

/// Width, height and RGB pixels of a PNG.
pub(crate) fn decode_rgb(path: &Path) -> (u32, u32, Vec<[u8; 3]>) {
    let decoder = png::Decoder::new(std::fs::File::open(path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{}", path.display());
    let channels = match info.color_type {
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        other => panic!("{}: colour type {other:?}", path.display()),
    };
    let pixels = buf[..info.buffer_size()]
        .chunks_exact(channels)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (info.width, info.height, pixels)
}

#[test]
fn an_optimize_run_is_explored_with_its_c0_and_c1() {
    let d = dir("optimize");
    let out = d.join("out");
    ok(&bin()
        .arg("optimize")
        .arg("--out")
        .arg(&out)
        .args(["--backend", "cpu", "--method", "nsga2", "--budget", "200"])
        .output()
        .unwrap());
    // Written at the end of the run, and again on demand.
    assert!(out.join("_explore/index.html").is_file());
    let page = explore(&out);
    let table = optimize::layout().read_dir(&out).unwrap();
    let e = data(&out);
    assert_eq!(e["kind"], "optimize");
    assert_eq!(e["rows"], table.rows());
    let names: Vec<&str> = e["references"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["C0", "C1"]);
    let result: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("_result.json")).unwrap()).unwrap();
    assert_eq!(e["references"][1]["k"], result["c1_kN_per_mm"]);
    assert_eq!(
        result["objectives"],
        serde_json::json!(["r1", "r2", "r3", "r4", "r5"])
    );
    // The non-dominated rows: none dominates another over r1..r5, and C1's row is among them
    // (its gamma is the least, so nothing dominates it).
    let nd = e["non_dominated"].as_array().unwrap();
    let columns = e["columns"].as_array().unwrap();
    let col = |k: &str| -> Vec<f64> {
        columns.iter().find(|c| c["key"] == k).unwrap()["values"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap_or(f64::NAN))
            .collect()
    };
    let crit: Vec<Vec<f64>> = ["r1", "r2", "r3", "r4", "r5"].map(col).to_vec();
    let front: Vec<usize> = (0..nd.len()).filter(|&r| nd[r] == 1).collect();
    assert!(!front.is_empty());
    for &a in &front {
        for &b in &front {
            let pa: Vec<f64> = crit.iter().map(|c| c[a]).collect();
            let pb: Vec<f64> = crit.iter().map(|c| c[b]).collect();
            assert!(!silentblock::search::pareto::dominates(&pa, &pb));
        }
    }
    let k1 = col("k1");
    let c1 = result["c1_kN_per_mm"][0].as_f64().unwrap();
    assert!(front.iter().any(|&r| k1[r] == c1), "C1 is non-dominated");

    let Some(exe) = browser("an_optimize_run_is_explored_with_its_c0_and_c1") else {
        return;
    };
    let (_, s) = loaded(&exe, &d, &format!("file://{}", page.display()));
    assert_eq!(s["drawn"], table.rows(), "{s}");
    assert_eq!(s["brushed"], table.rows(), "no brush: every row: {s}");
}

#[test]
fn explore_refuses_a_directory_that_holds_no_results() {
    let d = dir("refused");
    for path in [d.clone(), d.join("missing")] {
        let o = bin().arg("explore").arg(&path).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(&path.display().to_string()), "{err}");
    }
}

/// A sweep with no parts yet (here a shard that owns no batch): the page says "no rows" and
/// finishes loading.
#[test]
fn an_empty_sweep_is_a_page_that_says_no_rows() {
    let d = dir("empty");
    let file = d.join("s.toml");
    std::fs::write(
        &file,
        "[sweep]\nvary = [\"k1\", \"k2\"]\nsampler = \"sobol\"\ncount = 8\nseed = 1\nbatch = 8\n",
    )
    .unwrap();
    let out = d.join("out");
    let o = bin()
        .arg("sweep")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--backend", "cpu", "--shard", "1/2"])
        .output()
        .unwrap();
    ok(&o);
    let page = explore(&out);
    assert_eq!(data(&out)["rows"], 0);
    let Some(exe) = browser("an_empty_sweep_is_a_page_that_says_no_rows") else {
        return;
    };
    let (dom, s) = loaded(&exe, &d, &format!("file://{}", page.display()));
    assert_eq!(s["rows"], 0, "{s}");
    assert!(dom.contains("no rows"), "{}", &dom[..dom.len().min(3000)]);
}
