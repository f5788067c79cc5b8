//! A closed stdout ends every command quietly (exit 0, or SIGPIPE's 141 as `cat` and ripgrep
//! end), never a panic ("failed printing to stdout: Broken pipe", exit 101) nor exit 1: run
//! as `silentblock CMD | head -c 1`, and with the pipe's reader gone before the command
//! writes anything (so every write fails, not only those past the pipe's buffer).

use std::io::Write;
use std::os::unix::process::ExitStatusExt;
use std::path::PathBuf;
use std::process::{Child, Command, ExitStatus, Stdio};

const SIGPIPE: i32 = 13;

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("silentblock-pipes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn silentblock(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_silentblock"));
    c.args(args).stdin(Stdio::piped()).stderr(Stdio::piped());
    c
}

/// Feeds `evaluate` one request line, then closes its stdin.
fn feed(child: &mut Child) {
    if let Some(mut stdin) = child.stdin.take() {
        let _ = stdin.write_all(b"[[5,8,1.5,3,1.5],[1,1,1,1,1]]\n");
    }
}

/// The command's end with its stdout's reader closed before it starts.
fn closed_reader(args: &[&str]) -> (ExitStatus, String) {
    let mut child = silentblock(args).stdout(Stdio::piped()).spawn().unwrap();
    drop(child.stdout.take());
    feed(&mut child);
    let out = child.wait_with_output().unwrap();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The command's end piped into `head -c 1`.
fn into_head(args: &[&str]) -> (ExitStatus, String) {
    let mut head = Command::new("head")
        .args(["-c", "1"])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .spawn()
        .expect("head runs");
    let pipe = head.stdin.take().unwrap();
    let mut child = silentblock(args).stdout(pipe).spawn().unwrap();
    feed(&mut child);
    let out = child.wait_with_output().unwrap();
    head.wait().unwrap();
    (
        out.status,
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn assert_quiet(how: &str, args: &[&str], (status, stderr): (ExitStatus, String)) {
    assert!(
        status.success() || status.signal() == Some(SIGPIPE),
        "{how} {args:?}: {status:?}\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{how} {args:?}: {stderr}");
}

#[test]
fn a_closed_stdout_ends_every_command_quietly() {
    let sweep = tmp("sweep");
    let optimize = tmp("optimize");
    let (s, o) = (sweep.to_str().unwrap(), optimize.to_str().unwrap());
    // The sweep's directory for summarize and explore, made with stdout open.
    let made = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(["sweep", "sweeps/smoke.toml", "--backend", "cpu", "--out", s])
        .output()
        .unwrap();
    assert!(
        made.status.success(),
        "{}",
        String::from_utf8_lossy(&made.stderr)
    );
    let commands: Vec<Vec<&str>> = vec![
        vec!["--help"],
        vec!["kc"],
        vec!["kc", "--json"],
        vec!["simulate", "--backend", "cpu"],
        vec!["simulate", "--backend", "cpu", "--json"],
        vec!["modes"],
        vec!["verify", "--backend", "cpu", "--n", "4"],
        vec!["bench", "--backend", "cpu-reference", "--n", "4"],
        vec!["evaluate", "--backend", "cpu"],
        vec!["summarize", s],
        vec!["explore", s],
    ];
    for args in &commands {
        assert_quiet("closed", args, closed_reader(args));
        assert_quiet("head -c 1", args, into_head(args));
    }
    // The commands that write a results directory, each into a fresh one.
    for (how, run) in [
        (
            "closed",
            closed_reader as fn(&[&str]) -> (ExitStatus, String),
        ),
        ("head -c 1", into_head),
    ] {
        let _ = std::fs::remove_dir_all(&optimize);
        let args = [
            "optimize",
            "--method",
            "cmaes",
            "--backend",
            "cpu",
            "--budget",
            "64",
            "--out",
            o,
        ];
        assert_quiet(how, &args, run(&args));
        let dir = tmp(&format!("sweep-{}", how.len()));
        let _ = std::fs::remove_dir_all(&dir);
        let d = dir.to_str().unwrap();
        let args = ["sweep", "sweeps/smoke.toml", "--backend", "cpu", "--out", d];
        assert_quiet(how, &args, run(&args));
    }
    let _ = std::fs::remove_dir_all(tmp(""));
}
