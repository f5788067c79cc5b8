//! Scenario files fuzzed through the binary: seeded mutations of `sweeps/paper.toml` (lines
//! deleted, duplicated, truncated; numbers and strings replaced by 0, -0, negatives, huge,
//! tiny, nan, inf, a string, an array, an inline table), each run with `kc`, `modes`,
//! `simulate` and `bench` on the CPU. Every run must end within a time limit with exit code 0
//! (and one JSON object), 1 or 2 (naming the file), never by a signal, never with a panic.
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

fn env_or<T: std::str::FromStr>(name: &str, default: T) -> T {
    match std::env::var(name) {
        Ok(v) => v
            .parse()
            .unwrap_or_else(|_| panic!("{name}={v} is not a number")),
        Err(_) => default,
    }
}

/// Runs `silentblock --scenario file args` and says what is wrong with how it ended, if
/// anything.
fn run(file: &Path, args: &[&str], limit: Duration, dir: &Path) -> Result<i32, String> {
    let (out_path, err_path) = (dir.join("stdout"), dir.join("stderr"));
    // Files, not pipes: a child that fills a pipe nobody reads would look like a hang.
    let mut child = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .arg("--scenario")
        .arg(file)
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
    let tail = |s: &str| {
        let lines: Vec<&str> = s.lines().collect();
        lines[lines.len().saturating_sub(6)..].join("\n")
    };
    let Some(code) = status.code() else {
        return Err(format!(
            "ended by a signal ({status}); stderr:\n{}",
            tail(&stderr)
        ));
    };
    if stderr.contains("panicked") {
        return Err(format!(
            "panicked (exit {code}); stderr:\n{}",
            tail(&stderr)
        ));
    }
    match code {
        0 => {
            let stdout = std::fs::read_to_string(&out_path).unwrap_or_default();
            serde_json::from_str::<serde_json::Value>(stdout.trim())
                .map_err(|e| format!("exit 0 without one JSON object on stdout ({e})"))?;
        }
        1 => {}
        2 if !stderr.contains(&file.display().to_string()) => {
            return Err(format!(
                "exit 2 without naming the file; stderr:\n{}",
                tail(&stderr)
            ));
        }
        2 => {}
        _ => return Err(format!("exit code {code}; stderr:\n{}", tail(&stderr))),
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
    let mut failures = Vec::new();
    let mut codes = [0usize; 3];
    let started = Instant::now();
    for case in 0..cases {
        let mut lines: Vec<String> = paper.lines().map(String::from).collect();
        let edits = match rng.below(20) {
            0..=11 => 1,
            12..=16 => 2,
            _ => 3,
        };
        let mutations: Vec<Mutation> = (0..edits).map(|_| mutate(&mut lines, &mut rng)).collect();
        let file: PathBuf = dir.join(format!("case-{case}.toml"));
        std::fs::write(&file, lines.join("\n") + "\n").unwrap();
        let mut failed = false;
        for args in COMMANDS {
            match run(&file, args, limit, &dir) {
                Ok(code) => codes[code as usize] += 1,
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
        "fuzz: {cases} cases (seed {seed}) in {:.1} s; exit codes 0/1/2: {codes:?}; {} failures",
        started.elapsed().as_secs_f64(),
        failures.len()
    );
    if failures.is_empty() {
        let _ = std::fs::remove_dir_all(&dir);
    }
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
