//! `silentblock evaluate` as an optimizer drives it: JSON lines piped in, one answer line out
//! for each.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Output, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use serde_json::Value;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_silentblock"))
}

/// Runs `evaluate` with `args`, writes `input` to its stdin and closes it; the whole output.
pub(crate) fn evaluate(args: &[&str], input: &str) -> Output {
    let mut child = bin()
        .arg("evaluate")
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary runs");
    let mut stdin = child.stdin.take().unwrap();
    let input = input.to_string();
    // A writer thread, so a large answer can never block the child while the input is written.
    let writer = std::thread::spawn(move || stdin.write_all(input.as_bytes()));
    let out = child.wait_with_output().unwrap();
    writer.join().unwrap().unwrap();
    out
}

/// The answer lines of a run that must exit 0, each parsed.
fn answers(args: &[&str], input: &str) -> Vec<Value> {
    let out = evaluate(args, input);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{args:?}: {:?}: {err}", out.status);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap_or_else(|e| panic!("{e}: not JSON: {l}")))
        .collect()
}

/// The row of `simulate --json --backend cpu --k k`.
fn simulate(k: &str) -> Value {
    let out = bin()
        .args(["simulate", "--json", "--backend", "cpu", "--k", k])
        .output()
        .unwrap();
    assert!(out.status.success());
    serde_json::from_slice(&out.stdout).unwrap()
}

fn error_of(v: &Value) -> &str {
    v["error"]
        .as_str()
        .unwrap_or_else(|| panic!("not an error: {v}"))
}

#[test]
fn a_stream_with_bad_lines_is_answered_in_order_one_line_each() {
    let input = [
        "[[5,8,1.5,3,1.5]]",
        "[[5,8,1.5,3",
        "",
        "[[5,8,1.5,3]]",
        "   ",
        "[[5,8,1.5,3,1.5],[5,8,1.5,15,1.5]]",
        "[[5,8,\"x\",3,1.5]]",
        "[5,8,1.5,3,1.5]",
        "{\"k\": [5,8,1.5,3,1.5]}",
        "[]",
        "[[1,1,1,1,1]]",
    ]
    .join("\n");
    let a = answers(&["--backend", "cpu"], &input);
    // Eleven lines, two of them blank: nine answers.
    assert_eq!(a.len(), 9, "{a:?}");
    assert_eq!(a[0].as_array().unwrap().len(), 1);
    assert_eq!(a[0][0]["design_kN_per_mm"][1].as_f64(), Some(8.0));
    let e = error_of(&a[1]);
    assert!(e.starts_with("line 2: not JSON"), "{e}");
    // Line numbers count the blank lines too, so they point into the input.
    let e = error_of(&a[2]);
    assert!(e.contains("line 4: design 1: expected 5"), "{e}");
    assert!(e.contains("got 4"), "{e}");
    assert_eq!(
        error_of(&a[3]),
        "line 6: design 2: k4 = 15 kN/mm is outside the design box 0.14..14 kN/mm"
    );
    assert_eq!(
        error_of(&a[4]),
        "line 7: design 1: k3 = \"x\" is not a number"
    );
    let e = error_of(&a[5]);
    assert!(
        e.contains("line 8: design 1: expected an array of 5"),
        "{e}"
    );
    assert!(e.contains("got a number"), "{e}");
    let e = error_of(&a[6]);
    assert!(e.contains("line 9: expected an array of designs"), "{e}");
    assert!(e.contains("got an object"), "{e}");
    assert_eq!(a[7], Value::Array(vec![]));
    // Serving went on after the errors.
    assert_eq!(a[8][0]["design_kN_per_mm"][0].as_f64(), Some(1.0));
    assert_eq!(a[8][0]["status"], "ok");
}

#[test]
fn rows_are_those_of_simulate_and_indexed_by_position() {
    let a = answers(&["--backend", "cpu"], "[[5,8,1.5,3,1.5],[1,2,0.5,3,10]]\n");
    assert_eq!(a.len(), 1);
    let rows = a[0].as_array().unwrap();
    assert_eq!(rows.len(), 2);
    for (i, k) in ["5,8,1.5,3,1.5", "1,2,0.5,3,10"].iter().enumerate() {
        let mut row = rows[i].clone();
        assert_eq!(row["index"], i as u64);
        let sim = simulate(k);
        assert_eq!(row["r4"], sim["r4"], "{k}");
        assert_eq!(row["criteria"], sim["criteria"], "{k}");
        assert!(row["r4"].as_f64().unwrap() > 0.0);
        // And every other field, but the position in the batch.
        row["index"] = sim["index"].clone();
        assert_eq!(row, sim, "{k}");
    }
}

#[test]
fn json_flag_and_stderr_change_nothing_on_stdout() {
    let input = "[[5,8,1.5,3,1.5]]\n[[5,8,1.5,3,99]]\n";
    let plain = evaluate(&["--backend", "cpu"], input);
    let json = evaluate(&["--backend", "cpu", "--json"], input);
    assert!(plain.status.success() && json.status.success());
    assert_eq!(plain.stdout, json.stdout);
    // The backend line goes to stderr, as for the other commands.
    let err = String::from_utf8_lossy(&plain.stderr);
    assert!(err.contains("backend: cpu"), "{err}");
    assert_eq!(String::from_utf8(plain.stdout).unwrap().lines().count(), 2);
}

#[test]
fn closed_stdin_exits_0_and_a_bad_scenario_2() {
    let out = evaluate(&["--backend", "cpu"], "");
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty());
    // Blank lines alone: no answer at all.
    let out = evaluate(&["--backend", "cpu"], "\n\n  \r\n");
    assert_eq!(out.status.code(), Some(0));
    assert!(out.stdout.is_empty());
    let out = bin()
        .args(["--scenario", "/no/such/file.toml", "evaluate"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
}

#[test]
fn each_answer_comes_before_the_next_line_is_sent() {
    // An optimizer writes a generation, then blocks on its answer: the answer must be flushed
    // while stdin is still open.
    let mut child = bin()
        .args(["evaluate", "--backend", "cpu"])
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let stdout = BufReader::new(child.stdout.take().unwrap());
    let (tx, rx) = mpsc::channel();
    let reader = std::thread::spawn(move || {
        for line in stdout.lines() {
            if tx.send(line.unwrap()).is_err() {
                break;
            }
        }
    });
    let timeout = Duration::from_secs(60);
    for (line, want) in [("[[5,8,1.5,3,1.5]]", "rows"), ("[[0,1,1,1,1]]", "error")] {
        writeln!(stdin, "{line}").unwrap();
        stdin.flush().unwrap();
        let got = rx
            .recv_timeout(timeout)
            .expect("an answer while stdin is open");
        let v: Value = serde_json::from_str(&got).unwrap();
        assert_eq!(v.is_array(), want == "rows", "{line}: {got}");
    }
    drop(stdin);
    assert!(child.wait().unwrap().success());
    reader.join().unwrap();
}

#[test]
fn gpu_rows_are_f32_and_close_to_the_cpu() {
    let Some(_g) = super::common::gpu("gpu_rows_are_f32_and_close_to_the_cpu") else {
        return;
    };
    let line = "[[5,8,1.5,3,1.5],[1,2,0.5,3,10]]\n";
    let gpu = answers(&["--backend", "gpu"], line);
    let cpu = answers(&["--backend", "cpu"], line);
    for i in 0..2 {
        let (g, c) = (&gpu[0][i], &cpu[0][i]);
        assert_eq!(g["precision"], "f32");
        assert_eq!(g["index"], i as u64);
        let (rg, rc) = (g["r4"].as_f64().unwrap(), c["r4"].as_f64().unwrap());
        assert!((rg / rc - 1.0).abs() < 1e-4, "r4 {rg} against {rc}");
    }
}
