//! Every part proven whole before it is read, by every reader: a part's checksum is recorded
//! when it is committed, and `summarize`, `explore`, a sweep's `--resume` and an optimize
//! run's refuse a part that does not match it (exit 2, naming it), which `--resume --repair`
//! computes anew. The explorer checks an optimize directory as a resume does. I/O failures
//! are exit 1 wherever they happen. Each case is one that once passed silently or with the
//! wrong exit code.

use std::path::{Path, PathBuf};
use std::process::Output;

use silentblock::run::store::checksum;
use silentblock::run::sweep;

// The results directories' own helpers: the binary, its messages, an optimize run.
use super::results_dir::{bin, ok, optimize, stderr};

fn dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "silentblock-integrity-{}-{name}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn run(args: &[&str], dirs: &[&Path]) -> Output {
    let mut c = bin();
    c.args(args);
    for d in dirs {
        c.arg(d);
    }
    c.output().expect("the binary runs")
}

/// Asserts exit `code` with every one of `words` in the message.
fn exits(o: &Output, code: i32, words: &[&str]) -> String {
    let err = stderr(o);
    assert_eq!(o.status.code(), Some(code), "{err}");
    for w in words {
        assert!(err.contains(w), "{w:?} not in: {err}");
    }
    err
}

/// A sweep file of `count` designs in batches of 8.
fn sweep_file(d: &Path, count: usize) -> PathBuf {
    let path = d.join("s.toml");
    let text = format!(
        "[sweep]\nvary = [\"k1\", \"k2\"]\nsampler = \"sobol\"\ncount = {count}\nseed = 1\nbatch = 8\n"
    );
    std::fs::write(&path, text).unwrap();
    path
}

fn sweep(file: &Path, out: &Path, args: &[&str]) -> Output {
    sweep_on("cpu", file, out, args)
}

fn sweep_on(backend: &str, file: &Path, out: &Path, args: &[&str]) -> Output {
    let mut c = bin();
    c.arg("sweep")
        .arg(file)
        .arg("--out")
        .arg(out)
        .args(["--backend", backend, "--json"])
        .args(args);
    c.output().unwrap()
}

/// The bit flips tried: every bit of the footer's `ARROW:schema` value that a seeded draw
/// picks, and bits drawn over the whole file.
fn flips(bytes: &[u8], n: usize) -> Vec<usize> {
    let key = b"ARROW:schema";
    let at = bytes
        .windows(key.len())
        .rposition(|w| w == key)
        .expect("the footer holds the Arrow schema");
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut next = |below: usize| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % below as u64) as usize
    };
    let mut out: Vec<usize> = (0..n / 4)
        .map(|_| (at + key.len() + 8 + next(64)) * 8 + next(8))
        .collect();
    out.extend((out.len()..n).map(|_| next(bytes.len() * 8)));
    out
}

/// Single-bit flips of a part: `summarize` and `explore` refuse every one, naming the part
/// (exit 2, never 1 with a raw Arrow error, never 0 with changed rows), and `--resume
/// --repair` computes it anew, bit for bit.
#[test]
fn every_flipped_bit_of_a_part_is_refused_and_repaired() {
    let d = dir("flips");
    let f = sweep_file(&d, 16);
    let out = d.join("out");
    ok(&sweep(&f, &out, &[]));
    let part = out.join(sweep::part_name(0));
    let whole = std::fs::read(&part).unwrap();
    let (mut refused, mut repaired) = (0, 0);
    for (i, bit) in flips(&whole, 16).into_iter().enumerate() {
        let mut flipped = whole.clone();
        flipped[bit / 8] ^= 1 << (bit % 8);
        std::fs::write(&part, &flipped).unwrap();
        let at = format!("bit {bit}");
        for args in [&["summarize", "--json"][..], &["explore"]] {
            let o = run(args, &[&out]);
            assert_eq!(o.status.code(), Some(2), "{at}: {}", stderr(&o));
            assert!(stderr(&o).contains("part-000000.parquet"), "{at}");
            refused += 1;
        }
        if i % 4 == 0 {
            exits(&sweep(&f, &out, &["--resume"]), 2, &["part-000000.parquet"]);
            let o = sweep(&f, &out, &["--resume", "--repair"]);
            ok(&o);
            assert_eq!(std::fs::read(&part).unwrap(), whole, "{at}: recomputed");
            repaired += 1;
        }
    }
    std::fs::write(&part, &whole).unwrap();
    ok(&run(&["summarize", "--json"], &[&out]));
    eprintln!("bit flips: {refused} refusals, {repaired} repairs");
}

/// A part without its checksum (a directory written before checksums) cannot be proven whole:
/// refused, naming the remedy, which recomputes it.
#[test]
fn a_part_without_its_checksum_is_refused_naming_the_remedy() {
    let d = dir("nochecksum");
    let f = sweep_file(&d, 16);
    let out = d.join("out");
    ok(&sweep(&f, &out, &[]));
    let part = out.join(sweep::part_name(1));
    let whole = std::fs::read(&part).unwrap();
    std::fs::remove_file(checksum::sidecar(&part)).unwrap();
    exits(
        &run(&["summarize"], &[&out]),
        2,
        &["part-000001.parquet", "no checksum recorded", "--repair"],
    );
    ok(&sweep(&f, &out, &["--resume", "--repair"]));
    assert_eq!(std::fs::read(&part).unwrap(), whole);
    assert!(checksum::sidecar(&part).is_file());
}

/// `explore` on an optimize directory refuses what a resume refuses: a part of another run
/// (seed 2 in a run of seed 1), a missing part, a damaged one, a missing checkpoint.
#[test]
fn explore_checks_an_optimize_directory_as_resume_does() {
    let d = dir("opt");
    let (a, b) = (d.join("a"), d.join("b"));
    let seed2 = d.join("seed2.toml");
    std::fs::write(&seed2, "[optimize]\nseed = 2\n").unwrap();
    ok(&optimize(&a, &["--budget", "96"]));
    ok(&optimize(&b, &["--budget", "96", seed2.to_str().unwrap()]));
    let explore = || run(&["explore"], &[&a]);
    ok(&explore());
    let name = "part-000002.parquet";
    let (part, side) = (a.join(name), checksum::sidecar(&a.join(name)));
    let (mine, my_sum) = (std::fs::read(&part).unwrap(), std::fs::read(&side).unwrap());
    // Another run's part, with its checksum.
    std::fs::copy(b.join(name), &part).unwrap();
    std::fs::copy(checksum::sidecar(&b.join(name)), &side).unwrap();
    exits(&explore(), 2, &[name, "another run"]);
    exits(
        &optimize(&a, &["--budget", "96", "--resume"]),
        2,
        &[name, "another run"],
    );
    std::fs::write(&side, &my_sum).unwrap();
    std::fs::remove_file(&part).unwrap();
    exits(&explore(), 2, &[name, "missing"]);
    let mut flipped = mine.clone();
    flipped[mine.len() / 2] ^= 4;
    std::fs::write(&part, &flipped).unwrap();
    exits(&explore(), 2, &[name, "damaged"]);
    exits(
        &optimize(&a, &["--budget", "96", "--resume"]),
        2,
        &[name, "damaged"],
    );
    std::fs::write(&part, &mine).unwrap();
    ok(&explore());
    std::fs::remove_file(a.join("_checkpoint.json")).unwrap();
    exits(&explore(), 2, &["_checkpoint.json", "missing"]);
}

/// A lock file that cannot be created is the machine's failure (exit 1), not bad input: here
/// `_lock` is a directory, so opening it for writing fails as a full disk would.
#[test]
fn a_lock_that_cannot_be_created_is_exit_1() {
    let d = dir("lock");
    let f = sweep_file(&d, 8);
    let (s, o) = (d.join("s"), d.join("o"));
    for out in [&s, &o] {
        std::fs::create_dir_all(out.join("_lock")).unwrap();
    }
    exits(&sweep(&f, &s, &[]), 1, &["_lock"]);
    exits(&optimize(&o, &["--budget", "96"]), 1, &["_lock"]);
    exits(&run(&["summarize"], &[&s]), 1, &["_lock"]);
}

/// An f32 run's part in an f64 sweep's directory: named with each precision where it is.
#[test]
fn a_part_of_the_other_precision_names_each_precision_where_it_is() {
    let d = dir("precision");
    let f = sweep_file(&d, 16);
    let (f64s, f32s) = (d.join("f64"), d.join("f32"));
    ok(&sweep(&f, &f64s, &[]));
    ok(&sweep_on("cpu-f32", &f, &f32s, &[]));
    let part = sweep::part_name(1);
    std::fs::copy(f32s.join(&part), f64s.join(&part)).unwrap();
    std::fs::copy(
        checksum::sidecar(&f32s.join(&part)),
        checksum::sidecar(&f64s.join(&part)),
    )
    .unwrap();
    for o in [
        run(&["summarize"], &[&f64s]),
        sweep(&f, &f64s, &["--resume"]),
    ] {
        exits(
            &o,
            2,
            &[&part, "precision: f32 in the part, f64 in the directory"],
        );
    }
}

/// A resume with another budget is refused naming the budget, both values.
#[test]
fn a_resume_with_another_budget_names_both_budgets() {
    let d = dir("budget");
    let out = d.join("out");
    ok(&optimize(&out, &["--budget", "96"]));
    exits(
        &optimize(&out, &["--budget", "64", "--resume"]),
        2,
        &["budget = 64", "budget = 96", "--budget 96"],
    );
}
