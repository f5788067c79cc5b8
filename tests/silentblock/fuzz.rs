//! Scenario files fuzzed through the binary: seeded mutations of `sweeps/paper.toml` (lines
//! deleted, duplicated, truncated; numbers and strings replaced by 0, -0, negatives, huge,
//! tiny, nan, inf, a string, an array, an inline table; in a quarter of the cases a
//! `[bushings] progression_mm` line, good or bad, added too; in another quarter a `[[factors]]`
//! table, good or bad, its values replaced like the file's), each run with `kc`, `modes`,
//! `simulate` and `bench` on the CPU. Every run must end within a time limit with exit code 0
//! (and one JSON object), 1 or 2 (naming the file), never by a signal, never with a panic; a
//! refusal (exit 2) of a case with a progression line, and of an event list, names a line of
//! the file.
//!
//! A bounded number of cases runs by default; for many more:
//!
//!     SILENTBLOCK_FUZZ_CASES=2000 cargo test --release fuzz -- --nocapture
//!
//! `SILENTBLOCK_FUZZ_SEED` picks another sequence of cases, `SILENTBLOCK_FUZZ_TIMEOUT_S` the
//! limit of one run (default 60 s). A failure prints the case's mutations (line, old text, new
//! text), enough to rebuild the file by hand, and keeps the file.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Cases run by default: 2000 runs, measured at 11.7 s on a 2-core machine. With seed 1 they
/// include one (case 217) that made `modes` hang under the old `moment_arm_mm` rule.
const DEFAULT_CASES: usize = 500;
const DEFAULT_SEED: u64 = 1;
const DEFAULT_TIMEOUT_S: u64 = 60;

/// The commands each case runs (the GPU ones are covered by the GPU tests).
const COMMANDS: [&[&str]; 4] = [
    &["kc", "--json"],
    &["modes", "--json"],
    &["simulate", "--json", "--backend", "cpu"],
    &[
        "bench",
        "--backend",
        "cpu",
        "--n",
        "1",
        "--rounds",
        "1",
        "--json",
    ],
];

/// What replaces a number or string of the file.
const REPLACEMENTS: [&str; 14] = [
    "0",
    "-0",
    "-0.0",
    "NEGATIVE",
    "1e30",
    "-1e30",
    "1e-30",
    "nan",
    "inf",
    "-inf",
    "\"text\"",
    "[1, 2]",
    "{ a = 1 }",
    "[]",
];

/// Values of the `progression_mm` line that a case may add to `[bushings]` (paper.toml has
/// none: linear bushings): one for every rod or one per rod, good and bad.
const PROGRESSIONS: [&str; 25] = [
    "2.0",
    "2",
    "0.5",
    "0.001",
    "1e6",
    "[2.0, 2.0, 3.0, 2.0, 2.0]",
    "[1, 2, 3, 4, 5]",
    "0",
    "-0.0",
    "-2.0",
    "1e-30",
    "1e-320",
    "1e30",
    "nan",
    "inf",
    "-inf",
    "1e400",
    "[2, 2, 2, 2]",
    "[2, 2, 2, 2, 2, 2]",
    "[2, 2, nan, 2, 2]",
    "[2, 2, -1, 2, 2]",
    "[2, \"a\", 2, 2, 2]",
    "\"text\"",
    "true",
    "{ a = 1 }",
];

/// splitmix64: a small seeded generator, so a case is the same on every machine.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// One edit of the file: line (1-based, in the file as it was before this edit), its old
/// text and its new text (none for a deleted or duplicated line).
struct Mutation {
    what: &'static str,
    line: usize,
    old: String,
    new: Option<String>,
}

impl std::fmt::Display for Mutation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} line {}: `{}`", self.what, self.line, self.old)?;
        match &self.new {
            Some(new) => write!(f, " -> `{new}`"),
            None => Ok(()),
        }
    }
}

/// Byte ranges of the numbers and strings in a line's value (after its `=`, before a
/// comment): what the replacements aim at.
fn value_tokens(line: &str) -> Vec<(usize, usize)> {
    let trimmed = line.trim_start();
    if trimmed.starts_with('#') || trimmed.starts_with('[') {
        return Vec::new();
    }
    let Some(eq) = line.find('=') else {
        return Vec::new();
    };
    let b = line.as_bytes();
    let mut out = Vec::new();
    let mut i = eq + 1;
    while i < b.len() {
        let c = b[i];
        if c == b'#' {
            break;
        }
        if c == b'"' {
            let end = line[i + 1..].find('"').map_or(b.len(), |j| i + 2 + j);
            out.push((i, end));
            i = end;
            continue;
        }
        let starts_number = c.is_ascii_digit()
            || (matches!(c, b'-' | b'+' | b'.') && b.get(i + 1).is_some_and(u8::is_ascii_digit));
        let after_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts_number && !after_word {
            let mut end = i + 1;
            while end < b.len()
                && (b[end].is_ascii_alphanumeric() || matches!(b[end], b'.' | b'+' | b'-' | b'_'))
            {
                end += 1;
            }
            out.push((i, end));
            i = end;
            continue;
        }
        i += 1;
    }
    out
}

/// Applies one random edit to `lines`.
fn mutate(lines: &mut Vec<String>, rng: &mut Rng) -> Mutation {
    let roll = rng.below(10);
    if roll < 7 {
        let tokens: Vec<(usize, (usize, usize))> = lines
            .iter()
            .enumerate()
            .flat_map(|(n, l)| value_tokens(l).into_iter().map(move |t| (n, t)))
            .collect();
        if !tokens.is_empty() {
            let (n, (start, end)) = tokens[rng.below(tokens.len())];
            let old = lines[n].clone();
            let token = &old[start..end];
            let new_token = match REPLACEMENTS[rng.below(REPLACEMENTS.len())] {
                "NEGATIVE" => match token.strip_prefix('-') {
                    Some(rest) => rest.to_string(),
                    None => format!("-{token}"),
                },
                r => r.to_string(),
            };
            lines[n] = format!("{}{new_token}{}", &old[..start], &old[end..]);
            return Mutation {
                what: "replace",
                line: n + 1,
                old,
                new: Some(lines[n].clone()),
            };
        }
    }
    let n = rng.below(lines.len());
    let old = lines[n].clone();
    match roll {
        7 => {
            lines.remove(n);
            Mutation {
                what: "delete",
                line: n + 1,
                old,
                new: None,
            }
        }
        8 => {
            lines.insert(n, old.clone());
            Mutation {
                what: "duplicate",
                line: n + 1,
                old,
                new: None,
            }
        }
        _ => {
            let cut = old
                .char_indices()
                .map(|(i, _)| i)
                .nth(rng.below(old.chars().count().max(1)))
                .unwrap_or(0);
            lines[n] = old[..cut].to_string();
            Mutation {
                what: "truncate",
                line: n + 1,
                new: Some(lines[n].clone()),
                old,
            }
        }
    }
}

/// The `[[factors]]` tables a case may add (MODEL.md 2.1): good ones and bad ones (a field
/// that is no factor, bounds the wrong way round, a baseline outside, a log of a negative
/// bound, a progression on linear bushings, an unknown key, a joint's coordinate missing).
const FACTOR_TABLES: [&[&str]; 10] = [
    &["field = \"vehicle.a4_mm.y\"", "lo = -5.0", "hi = 5.0"],
    &[
        "name = \"m\"",
        "field = \"vehicle.sprung_mass_kg\"",
        "lo = 400.0",
        "hi = 500.0",
    ],
    &[
        "field = \"tire.vertical_rate_n_per_mm\"",
        "lo = 200.0",
        "hi = 400.0",
        "scale = \"log\"",
    ],
    &[
        "field = \"bushings.loss_factor_s[3]\"",
        "lo = 1e-4",
        "hi = 2e-3",
        "scale = \"log\"",
    ],
    &["field = \"event.speed_km_h\"", "lo = 10.0", "hi = 50.0"],
    &[
        "field = \"module.coil_rate_n_per_mm\"",
        "lo = 40.0",
        "hi = 20.0",
    ],
    &[
        "field = \"vehicle.sprung_mass_kg\"",
        "lo = 460.0",
        "hi = 500.0",
    ],
    &[
        "field = \"vehicle.b4_mm.x\"",
        "lo = -1.0",
        "hi = 1.0",
        "scale = \"log\"",
    ],
    &[
        "field = \"bushings.progression_mm[2]\"",
        "lo = 0.5",
        "hi = 20.0",
    ],
    &[
        "field = \"vehicle.a4_mm\"",
        "lo = -1.0",
        "hi = 1.0",
        "step = 2",
    ],
];

/// Appends one of [`FACTOR_TABLES`], in half the cases with one value replaced by one of
/// [`REPLACEMENTS`].
fn add_factors(lines: &mut Vec<String>, rng: &mut Rng) -> Mutation {
    let at = lines.len() + 1;
    let mut table: Vec<String> = FACTOR_TABLES[rng.below(FACTOR_TABLES.len())]
        .iter()
        .map(|l| l.to_string())
        .collect();
    if rng.below(2) == 0 {
        let i = rng.below(table.len());
        let key = table[i].split('=').next().unwrap_or("").trim().to_string();
        let value = REPLACEMENTS[rng.below(REPLACEMENTS.len())].replace("NEGATIVE", "-3.0");
        table[i] = format!("{key} = {value}");
    }
    let text = format!("[[factors]]\n{}", table.join("\n"));
    lines.extend(text.lines().map(String::from));
    Mutation {
        what: "append",
        line: at,
        old: String::new(),
        new: Some(text),
    }
}

/// Adds a `progression_mm` line with one of [`PROGRESSIONS`] below the `[bushings]` header (at
/// the end under a new one where an edit removed it).
fn add_progression(lines: &mut Vec<String>, rng: &mut Rng) -> Mutation {
    let line = format!(
        "progression_mm = {}",
        PROGRESSIONS[rng.below(PROGRESSIONS.len())]
    );
    let n = match lines.iter().position(|l| l.trim() == "[bushings]") {
        Some(header) => header + 1,
        None => {
            lines.push("[bushings]".into());
            lines.len()
        }
    };
    lines.insert(n, line.clone());
    Mutation {
        what: "insert",
        line: n + 1,
        old: String::new(),
        new: Some(line),
    }
}

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v} is not a number")),
        Err(_) => default,
    }
}

/// Runs `silentblock --scenario file args` and says what is wrong with how it ended, if
/// anything: [`run_naming`]'s rules, and exit 0 with one JSON object on stdout.
fn run(file: &Path, args: &[&str], limit: Duration, dir: &Path) -> Result<i32, String> {
    let mut all: Vec<&std::ffi::OsStr> = vec!["--scenario".as_ref(), file.as_os_str()];
    all.extend(args.iter().map(std::ffi::OsStr::new));
    let code = run_naming(&all, &[file], limit, dir)?;
    if code == 0 {
        let stdout = std::fs::read_to_string(dir.join("stdout")).unwrap_or_default();
        serde_json::from_str::<serde_json::Value>(stdout.trim())
            .map_err(|e| format!("exit 0 without one JSON object on stdout ({e})"))?;
    }
    Ok(code)
}

#[test]
fn fuzzed_scenarios_end_cleanly() {
    let cases = env_or("SILENTBLOCK_FUZZ_CASES", DEFAULT_CASES);
    let seed = env_or("SILENTBLOCK_FUZZ_SEED", DEFAULT_SEED);
    let limit = Duration::from_secs(env_or("SILENTBLOCK_FUZZ_TIMEOUT_S", DEFAULT_TIMEOUT_S));
    let paper = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/sweeps/paper.toml"))
        .expect("sweeps/paper.toml");
    let dir = std::env::temp_dir().join(format!("silentblock-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();

    let mut rng = Rng(seed);
    // Its own sequence (seeded with "bushings"), so that the other edits of each case stay
    // those of the seed.
    let mut progression_rng = Rng(seed ^ 0x6275_7368_696e_6773);
    // And the factors' ("factors").
    let mut factor_rng = Rng(seed ^ 0x0066_6163_746f_7273);
    let mut factor_codes = [0usize; 3];
    let mut failures = Vec::new();
    let mut codes = [0usize; 3];
    // The exit codes of the cases with a progression_mm line.
    let mut progression_codes = [0usize; 3];
    let started = Instant::now();
    for case in 0..cases {
        let mut lines: Vec<String> = paper.lines().map(String::from).collect();
        let edits = match rng.below(20) {
            0..=11 => 1,
            12..=16 => 2,
            _ => 3,
        };
        let mut mutations: Vec<Mutation> =
            (0..edits).map(|_| mutate(&mut lines, &mut rng)).collect();
        let progressive = progression_rng.below(4) == 0;
        if progressive {
            mutations.push(add_progression(&mut lines, &mut progression_rng));
        }
        let factored = factor_rng.below(4) == 0;
        if factored {
            mutations.push(add_factors(&mut lines, &mut factor_rng));
        }
        let file: PathBuf = dir.join(format!("case-{case}.toml"));
        std::fs::write(&file, lines.join("\n") + "\n").unwrap();
        let mut failed = false;
        for args in COMMANDS {
            let r = run(&file, args, limit, &dir).and_then(|code| {
                if code == 2 && (progressive || factored) && !located(&dir, &file) {
                    let stderr = std::fs::read_to_string(dir.join("stderr")).unwrap_or_default();
                    return Err(format!("exit 2 without a line of the file:\n{stderr}"));
                }
                Ok(code)
            });
            match r {
                Ok(code) => {
                    codes[code as usize] += 1;
                    if progressive {
                        progression_codes[code as usize] += 1;
                    }
                    if factored {
                        factor_codes[code as usize] += 1;
                    }
                }
                Err(why) => {
                    failed = true;
                    let edits: Vec<String> = mutations.iter().map(|m| format!("  {m}")).collect();
                    failures.push(format!(
                        "case {case} (seed {seed}), `silentblock --scenario {} {}`: {why}\n{}",
                        file.display(),
                        args.join(" "),
                        edits.join("\n")
                    ));
                }
            }
        }
        if !failed {
            std::fs::remove_file(&file).unwrap();
        }
    }
    eprintln!(
        "fuzz: {cases} cases (seed {seed}) in {:.1} s; exit codes 0/1/2: {codes:?} \
         ({progression_codes:?} with a progression_mm line, {factor_codes:?} with [[factors]]); {} failures",
        started.elapsed().as_secs_f64(),
        failures.len()
    );
    if failures.is_empty() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    // Among enough cases, some progression_mm lines are read and run, and some refused.
    assert!(
        cases < 100 || (progression_codes[0] > 0 && progression_codes[2] > 0),
        "{progression_codes:?}"
    );
    assert!(
        cases < 100 || (factor_codes[0] > 0 && factor_codes[2] > 0),
        "{factor_codes:?}"
    );
    assert!(
        failures.is_empty(),
        "{} of {} runs failed (files kept in {}):\n\n{}",
        failures.len(),
        cases * COMMANDS.len(),
        dir.display(),
        failures
            .iter()
            .take(20)
            .cloned()
            .collect::<Vec<_>>()
            .join("\n\n")
    );
}

#[test]
fn value_tokens_are_the_values_only() {
    let line = "a1_mm = [-103.2, -490.6, -65.6]   # rod 1, body side 2";
    let t: Vec<&str> = value_tokens(line)
        .iter()
        .map(|&(a, b)| &line[a..b])
        .collect();
    assert_eq!(t, ["-103.2", "-490.6", "-65.6"]);
    let line = "damper_extension = { knee_m_s = 0.13, low_n_s_per_m = 3500.0 }";
    let t: Vec<&str> = value_tokens(line)
        .iter()
        .map(|&(a, b)| &line[a..b])
        .collect();
    assert_eq!(t, ["0.13", "3500.0"]);
    let line = "criteria = [\"r1\", \"r2\"]   # r3";
    let t: Vec<&str> = value_tokens(line)
        .iter()
        .map(|&(a, b)| &line[a..b])
        .collect();
    assert_eq!(t, ["\"r1\"", "\"r2\""]);
    assert!(value_tokens("[vehicle]").is_empty() && value_tokens("# x = 1").is_empty());
}

#[test]
fn progression_lines_land_in_bushings() {
    let mut rng = Rng(1);
    let mut lines: Vec<String> = ["[tire]", "[bushings]", "loss_factor_s = 5e-4", "[event]"]
        .map(String::from)
        .to_vec();
    let m = add_progression(&mut lines, &mut rng);
    assert_eq!(m.line, 3);
    assert!(lines[2].starts_with("progression_mm = "), "{lines:?}");
    assert_eq!(lines.len(), 5);
    // Without the header (an edit removed it), under a new one at the end.
    let mut lines = vec!["[tire]".to_string()];
    add_progression(&mut lines, &mut rng);
    assert_eq!(lines[1], "[bushings]");
    assert!(lines[2].starts_with("progression_mm = "), "{lines:?}");
}

/// A small sweep (16 designs in parts of 8, two events, relative to a reference design) for
/// the sweep-file fuzz.
const SWEEP_BASE: &str = "\
[event]
speed_km_h = 60.0
[sweep]
vary = [\"k1\", \"k2\", \"k5\"]
bounds_kn_per_mm = [0.14, 14.0]
scale = \"log\"
sampler = \"sobol\"
count = 16
seed = 3
batch = 8
reference_kn_per_mm = [5.0, 8.0, 1.5, 3.0, 1.5]
[[sweep.events]]
speed_km_h = 40.0
[[sweep.events]]
bump_height_mm = 30.0
";

/// A small sweep over a list of events of every kind of road (8 designs, 0.2 s events) for
/// the fuzz of event lists: road kinds, their keys, names and shares mutated.
const EVENTS_BASE: &str = "\
[event]
duration_s = 0.2
[sweep]
vary = [\"k2\", \"k4\"]
sampler = \"lhs\"
count = 8
seed = 5
batch = 8
[[events]]
name = \"pothole\"
road = \"pothole\"
depth_mm = 30.0
ramp_mm = 60.0
floor_mm = 280.0
[[events]]
name = \"step\"
road = \"ramp\"
rise_mm = 40.0
length_mm = 80.0
speed_km_h = 40.0
share = 2.0
[[events]]
name = \"table\"
road = \"trapezoid\"
height_mm = 50.0
ramp_mm = 100.0
top_mm = 300.0
[[events]]
name = \"humps\"
road = \"profile\"
points_mm = [[0, 0], [100, 20], [200, 0]]
";

/// A small optimization (64 evaluations) for the optimize-file fuzz.
const OPTIMIZE_BASE: &str = "\
[objectives]
criteria = [\"r1\", \"r2\", \"r3\", \"r4\", \"r5\"]
r4_weight = 1.0
[optimize]
method = \"cmaes\"
budget = 64
seed = 2
instances = 2
population = 16
objectives = [\"r1\", \"r4\"]
fd_step = 1e-3
";

/// Runs the binary with `args` (the file and the directory in them) and says what is wrong
/// with how it ended: exit 0, 1, or 2 naming one of `names`; never a signal or a panic.
fn run_naming(
    args: &[&std::ffi::OsStr],
    names: &[&Path],
    limit: Duration,
    dir: &Path,
) -> Result<i32, String> {
    let (out_path, err_path) = (dir.join("stdout"), dir.join("stderr"));
    // Files, not pipes: a child that fills a pipe nobody reads would look like a hang.
    let mut child = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(File::create(&out_path).unwrap())
        .stderr(File::create(&err_path).unwrap())
        .spawn()
        .expect("the binary starts");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("wait on the child") {
            break status;
        }
        if start.elapsed() > limit {
            child.kill().expect("kill the child");
            child.wait().expect("reap the child");
            return Err(format!("still running after {} s: killed", limit.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(2).max(start.elapsed() / 50));
    };
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let tail: String = stderr.lines().rev().take(6).collect::<Vec<_>>().join("\n");
    let Some(code) = status.code() else {
        return Err(format!("ended by a signal ({status}); stderr:\n{tail}"));
    };
    if stderr.contains("panicked") {
        return Err(format!("panicked (exit {code}); stderr:\n{tail}"));
    }
    match code {
        0 | 1 => Ok(code),
        2 if names
            .iter()
            .any(|n| stderr.contains(&n.display().to_string())) =>
        {
            Ok(2)
        }
        2 => Err(format!("exit 2 naming none of {names:?}; stderr:\n{tail}")),
        _ => Err(format!("exit code {code}; stderr:\n{tail}")),
    }
}

/// Whether every line of a refusal's stderr that names `file` names a line of it too
/// (`file:L:C:`), and one does.
fn located(dir: &Path, file: &Path) -> bool {
    let stderr = std::fs::read_to_string(dir.join("stderr")).unwrap_or_default();
    let name = file.display().to_string();
    let number =
        |p: Option<&str>| p.is_some_and(|p| !p.is_empty() && p.bytes().all(|b| b.is_ascii_digit()));
    let at_line = |line: &str| {
        line.match_indices(&name).all(|(i, _)| {
            let mut parts = line[i + name.len()..].splitn(4, ':');
            parts.next() == Some("") && number(parts.next()) && number(parts.next())
        })
    };
    let naming: Vec<&str> = stderr.lines().filter(|l| l.contains(&name)).collect();
    !naming.is_empty() && naming.iter().all(|l| at_line(l))
}

/// Mutated copies of `base` run as `command FILE --out DIR ...`: each ends cleanly, and a
/// refused one (exit 2) writes nothing.
fn fuzz_files(
    base: &str,
    command: &[&str],
    cases: usize,
    seed: u64,
    tag: &str,
    located_lines: bool,
) {
    let limit = Duration::from_secs(env_or("SILENTBLOCK_FUZZ_TIMEOUT_S", DEFAULT_TIMEOUT_S));
    let dir = std::env::temp_dir().join(format!("silentblock-fuzz-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let mut rng = Rng(seed);
    let mut failures = Vec::new();
    let mut codes = [0usize; 3];
    // Case 0 is the base itself, which must run.
    for case in 0..=cases {
        let mut lines: Vec<String> = base.lines().map(String::from).collect();
        let edits = if case == 0 { 0 } else { 1 + rng.below(2) };
        let mutations: Vec<Mutation> = (0..edits).map(|_| mutate(&mut lines, &mut rng)).collect();
        let file = dir.join(format!("case-{case}.toml"));
        std::fs::write(&file, lines.join("\n") + "\n").unwrap();
        let out = dir.join(format!("out-{case}"));
        let mut args: Vec<&std::ffi::OsStr> = vec![
            command[0].as_ref(),
            file.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ];
        args.extend(command[1..].iter().map(|a| std::ffi::OsStr::new(*a)));
        let r = run_naming(&args, &[&file], limit, &dir).and_then(|code| {
            if code == 2 && out.exists() {
                Err("exit 2 but the results directory was created".into())
            } else if code == 2 && located_lines && !located(&dir, &file) {
                let stderr = std::fs::read_to_string(dir.join("stderr")).unwrap_or_default();
                Err(format!("exit 2 without a line of the file:\n{stderr}"))
            } else {
                Ok(code)
            }
        });
        match r {
            Ok(code) if case == 0 && code != 0 => {
                failures.push(format!("{tag}: the unmutated base exits {code}"));
            }
            Ok(code) => codes[code as usize] += 1,
            Err(why) => {
                let edits: Vec<String> = mutations.iter().map(|m| format!("  {m}")).collect();
                failures.push(format!(
                    "{tag} case {case}, {}: {why}\n{}",
                    file.display(),
                    edits.join("\n")
                ));
            }
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    eprintln!(
        "fuzz {tag}: {cases} cases; exit codes 0/1/2: {codes:?}; {} failures",
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    // Bad files are among the cases (most mutations make one).
    assert!(codes[2] > 0, "{codes:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn fuzzed_sweep_files_end_cleanly() {
    let cases = env_or("SILENTBLOCK_FUZZ_CASES", DEFAULT_CASES) / 8;
    fuzz_files(
        SWEEP_BASE,
        &["sweep", "--backend", "cpu", "--json"],
        cases,
        11,
        "sweep",
        false,
    );
}

#[test]
fn fuzzed_event_lists_end_cleanly() {
    let cases = env_or("SILENTBLOCK_FUZZ_CASES", DEFAULT_CASES) / 8;
    fuzz_files(
        EVENTS_BASE,
        &["sweep", "--backend", "cpu", "--json"],
        cases,
        13,
        "events",
        true,
    );
}

#[test]
fn fuzzed_optimize_files_end_cleanly() {
    let cases = env_or("SILENTBLOCK_FUZZ_CASES", DEFAULT_CASES) / 10;
    fuzz_files(
        OPTIMIZE_BASE,
        &["optimize", "--backend", "cpu", "--json"],
        cases,
        12,
        "optimize",
        false,
    );
}

/// One damage to a results directory: a file deleted, truncated, emptied, filled with
/// garbage, copied over another, or a part copied under a new number.
fn damage(dir: &Path, rng: &mut Rng) -> String {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    let f = files[rng.below(files.len())].clone();
    let name = f.file_name().unwrap().to_string_lossy().into_owned();
    match rng.below(6) {
        0 => {
            std::fs::remove_file(&f).unwrap();
            format!("deleted {name}")
        }
        1 => {
            let bytes = std::fs::read(&f).unwrap();
            let cut = rng.below(bytes.len().max(1));
            std::fs::write(&f, &bytes[..cut]).unwrap();
            format!("truncated {name} to {cut} bytes")
        }
        2 => {
            std::fs::write(&f, b"").unwrap();
            format!("emptied {name}")
        }
        3 => {
            let mut bytes = std::fs::read(&f).unwrap();
            if !bytes.is_empty() {
                let at = rng.below(bytes.len());
                bytes[at] ^= 0x5a;
            }
            std::fs::write(&f, &bytes).unwrap();
            format!("flipped a byte of {name}")
        }
        4 => {
            let g = files[rng.below(files.len())].clone();
            std::fs::copy(&g, &f).unwrap();
            format!(
                "copied {} over {name}",
                g.file_name().unwrap().to_string_lossy()
            )
        }
        _ => {
            let to = dir.join("part-000999.parquet");
            std::fs::copy(&f, &to).unwrap();
            format!("copied {name} to part-000999.parquet")
        }
    }
}

/// Results directories damaged at random, then resumed and summarized: every run ends
/// cleanly, naming the directory or a file in it when it refuses.
#[test]
fn fuzzed_results_directories_end_cleanly() {
    let cases = env_or("SILENTBLOCK_FUZZ_CASES", DEFAULT_CASES) / 12;
    let limit = Duration::from_secs(env_or("SILENTBLOCK_FUZZ_TIMEOUT_S", DEFAULT_TIMEOUT_S));
    let dir = std::env::temp_dir().join(format!("silentblock-fuzz-dirs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let sweep_file = dir.join("s.toml");
    std::fs::write(&sweep_file, SWEEP_BASE).unwrap();
    let opt_file = dir.join("o.toml");
    std::fs::write(&opt_file, OPTIMIZE_BASE).unwrap();
    let (sweep_good, opt_good) = (dir.join("sweep-good"), dir.join("opt-good"));
    let bin = env!("CARGO_BIN_EXE_silentblock");
    for (cmd, file, out) in [
        ("sweep", &sweep_file, &sweep_good),
        ("optimize", &opt_file, &opt_good),
    ] {
        let o = Command::new(bin)
            .args([
                cmd,
                &file.display().to_string(),
                "--out",
                &out.display().to_string(),
                "--backend",
                "cpu",
                "--json",
            ])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let mut rng = Rng(13);
    let mut failures = Vec::new();
    let mut codes = [0usize; 3];
    for case in 0..cases {
        let optimize = case % 2 == 1;
        let (good, file, cmd) = if optimize {
            (&opt_good, &opt_file, "optimize")
        } else {
            (&sweep_good, &sweep_file, "sweep")
        };
        let out = dir.join(format!("case-{case}"));
        let o = Command::new("cp")
            .arg("-r")
            .arg(good)
            .arg(&out)
            .status()
            .unwrap();
        assert!(o.success());
        let what: Vec<String> = (0..1 + rng.below(2))
            .map(|_| damage(&out, &mut rng))
            .collect();
        let runs: Vec<Vec<&std::ffi::OsStr>> = vec![
            vec![
                cmd.as_ref(),
                file.as_os_str(),
                "--out".as_ref(),
                out.as_os_str(),
                "--backend".as_ref(),
                "cpu".as_ref(),
                "--resume".as_ref(),
                "--json".as_ref(),
            ],
            vec!["summarize".as_ref(), out.as_os_str(), "--json".as_ref()],
        ];
        for args in runs.iter().take(if optimize { 1 } else { 2 }) {
            match run_naming(args, &[&out], limit, &dir) {
                Ok(code) => codes[code as usize] += 1,
                Err(why) => failures.push(format!(
                    "case {case} ({}), {args:?}: {why}",
                    what.join(", ")
                )),
            }
        }
        let _ = std::fs::remove_dir_all(&out);
    }
    eprintln!(
        "fuzz dirs: {cases} cases; exit codes 0/1/2: {codes:?}; {} failures",
        failures.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
    let _ = std::fs::remove_dir_all(&dir);
}
