//! The docs run as written: every command of README.md and docs/*.md (each line of a fenced
//! `sh` block, and each inline `silentblock ...` or `cargo run --release -- ...` that is not a
//! synopsis) is parsed by the command line's own parser, every input file it names must
//! exist, and the cheap ones run against the built binary in a scratch directory that holds
//! the checkout's `sweeps/` and `examples/`, each in the order the doc gives them (so
//! `summarize results/smoke` reads what `sweep sweeps/smoke.toml` wrote).

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use clap::Parser;
use silentblock::cli::Cli;

/// One command of a doc: where it stands and its words.
#[derive(Debug)]
struct DocCommand {
    at: String,
    words: Vec<String>,
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// README.md and docs/*.md, in that order.
fn docs() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(root().join("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    files.sort();
    files.insert(0, root().join("README.md"));
    files
}

/// `line` split into words as a POSIX shell would, for the quoting the docs use (single and
/// double quotes, no escapes inside them); a `#` that starts a word starts a comment.
fn words(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut word: Option<String> = None;
    let mut quote: Option<char> = None;
    for ch in line.chars() {
        match (quote, ch) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), c) => word.get_or_insert_with(String::new).push(c),
            (None, '\'' | '"') => {
                quote = Some(ch);
                word.get_or_insert_with(String::new);
            }
            (None, '#') if word.is_none() => break,
            (None, c) if c.is_whitespace() => out.extend(word.take()),
            (None, c) => word.get_or_insert_with(String::new).push(c),
        }
    }
    out.extend(word);
    out
}

/// The commands of one doc's text: each line of its `sh` blocks (a trailing `\` joins the
/// next), and each inline code span (it may run over a line break) that starts a command
/// (silentblock's, or Python's or pip's, whose files are checked) and is not a synopsis (no `[`, `|` or upper-case placeholder such as DIR).
fn commands_of(name: &str, text: &str) -> Vec<DocCommand> {
    let mut out = Vec::new();
    let mut in_sh = false;
    let mut fence = false;
    let mut pending = String::new();
    let mut start = 0;
    // The prose, fenced lines blanked (so a line keeps its number).
    let mut prose = String::new();
    for (i, line) in text.lines().enumerate() {
        if let Some(info) = line.trim_start().strip_prefix("```") {
            in_sh = !fence && info.trim() == "sh";
            fence = !fence;
            prose.push('\n');
            continue;
        }
        if !fence {
            prose.push_str(line);
        }
        prose.push('\n');
        if !in_sh {
            continue;
        }
        if pending.is_empty() {
            start = i + 1;
        }
        let (body, more) = match line.trim_end().strip_suffix('\\') {
            Some(b) => (b, true),
            None => (line, false),
        };
        pending.push_str(body);
        pending.push(' ');
        if !more {
            let w = words(&pending);
            if !w.is_empty() {
                out.push(DocCommand {
                    at: format!("{name}:{start}"),
                    words: w,
                });
            }
            pending.clear();
        }
    }
    out.extend(inline(name, &prose));
    out
}

/// The inline commands of a doc's prose.
fn inline(name: &str, prose: &str) -> Vec<DocCommand> {
    let mut out = Vec::new();
    let mut offset = 0;
    for (i, span) in prose.split('`').enumerate() {
        let at = offset;
        offset += span.len() + 1;
        if i % 2 == 0 {
            continue;
        }
        let span = span.replace('\n', " ");
        let command = [
            "silentblock ",
            "cargo run --release -- ",
            "python ",
            "pip install ",
        ]
        .iter()
        .any(|p| span.starts_with(p));
        let synopsis = span.contains(['[', '|', '<'])
            || words(&span)
                .iter()
                .any(|w| w.len() > 1 && w.chars().all(|c| c.is_ascii_uppercase() || c == '_'));
        if command && !synopsis {
            let line = prose[..at].matches('\n').count() + 1;
            out.push(DocCommand {
                at: format!("{name}:{line}"),
                words: words(&span),
            });
        }
    }
    out
}

/// Every command of the docs.
fn all_commands() -> Vec<DocCommand> {
    docs()
        .iter()
        .flat_map(|p| {
            let text = std::fs::read_to_string(p).unwrap();
            let name = p.strip_prefix(root()).unwrap().display().to_string();
            commands_of(&name, &text)
        })
        .collect()
}

/// What a doc's command is.
#[derive(Debug, PartialEq)]
enum Kind {
    /// silentblock's own arguments (after `silentblock` or `cargo run --release --`).
    Silentblock(Vec<String>),
    /// `cargo test ...`: what CI itself runs.
    CargoTest,
    /// Something that needs more than this checkout (Python with pandas or pymoo, Slurm,
    /// pip): only the files it names are checked.
    Outside,
}

/// The command after any leading `VAR=value` words.
fn kind(words: &[String]) -> Result<Kind, String> {
    let w: Vec<&str> = words
        .iter()
        .map(String::as_str)
        .skip_while(|w| w.contains('=') && !w.starts_with('-'))
        .collect();
    match w.as_slice() {
        ["cargo", "run", "--release", "--", args @ ..] | ["silentblock", args @ ..] => Ok(
            Kind::Silentblock(args.iter().map(|s| s.to_string()).collect()),
        ),
        ["cargo", "test", ..] => Ok(Kind::CargoTest),
        ["python3" | "python" | "sbatch" | "pip", ..] => Ok(Kind::Outside),
        _ => Err(format!("{w:?}: no rule checks this command")),
    }
}

/// Flags whose value a command writes, not reads.
const OUTPUTS: [&str; 3] = ["--out", "--trace", "--plot"];

/// The files a command reads that the checkout must hold: words that name a file of
/// `sweeps/` or `examples/` or end in `.toml`, `.sbatch` or `.py`, but not an output's value.
fn inputs(words: &[String]) -> Vec<String> {
    let mut out = Vec::new();
    let mut after_output = false;
    for w in words {
        let value = w.split_once('=').map_or(w.as_str(), |(_, v)| v);
        let named = value.starts_with("sweeps/")
            || value.starts_with("examples/")
            || [".toml", ".sbatch", ".py"]
                .iter()
                .any(|e| value.ends_with(e));
        if named && !after_output && !value.contains(' ') {
            out.push(value.to_string());
        }
        after_output = OUTPUTS.contains(&w.as_str());
    }
    out
}

/// Whether a silentblock command is cheap enough to run here (a second or so), in `work`
/// where earlier commands have run: the K&C table, modes, one event per road, the 128-design
/// smoke sweep, and summarize or explore of a directory an earlier command wrote.
fn cheap(args: &[String], work: &Path) -> bool {
    let a: Vec<&str> = args.iter().map(String::as_str).collect();
    match a.as_slice() {
        ["kc" | "modes" | "simulate", ..] => true,
        ["sweep", "sweeps/smoke.toml", rest @ ..] => !rest.contains(&"--resume"),
        ["summarize" | "explore", dir, ..] => work.join(dir).is_dir(),
        _ => false,
    }
}

/// A scratch directory holding the checkout's sweeps/ and examples/ (linked).
fn workdir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("silentblock-docs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for sub in ["sweeps", "examples"] {
        std::os::unix::fs::symlink(root().join(sub), d.join(sub)).unwrap();
    }
    d
}

/// Checks one doc command (and runs it where cheap); returns whether it ran.
fn check(c: &DocCommand, work: &Path) -> Result<bool, String> {
    let kind = kind(&c.words)?;
    for f in inputs(&c.words) {
        if !root().join(&f).exists() {
            return Err(format!("names {f}, which the checkout does not hold"));
        }
    }
    let Kind::Silentblock(args) = kind else {
        return Ok(false);
    };
    let argv = std::iter::once("silentblock".to_string()).chain(args.iter().cloned());
    Cli::try_parse_from(argv).map_err(|e| format!("does not parse: {e}"))?;
    if !cheap(&args, work) {
        return Ok(false);
    }
    let out = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .args(&args)
        .current_dir(work)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| format!("does not start: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "exits {:?}: {}",
            out.status.code(),
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(true)
}

#[test]
fn every_command_of_the_docs_parses_and_the_cheap_ones_run() {
    let commands = all_commands();
    let work = workdir();
    let mut failures = Vec::new();
    let mut ran = Vec::new();
    for c in &commands {
        match check(c, &work) {
            Ok(true) => ran.push(c.words.join(" ")),
            Ok(false) => {}
            Err(e) => failures.push(format!("{}: `{}` {e}", c.at, c.words.join(" "))),
        }
    }
    eprintln!(
        "docs: {} commands checked, {} run: {ran:#?}",
        commands.len(),
        ran.len()
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // The walk finds the docs' commands and runs some: the README's sweep, summarize of it.
    assert!(commands.len() >= 20, "{} commands", commands.len());
    let pymoo = commands
        .iter()
        .filter(|c| inputs(&c.words) == ["examples/pymoo_nsga2.py"]);
    assert_eq!(pymoo.count(), 2, "the pymoo example's two mentions");
    assert!(
        ran.iter().any(|r| r.contains("sweep sweeps/smoke.toml")),
        "{ran:?}"
    );
    assert!(work.join("results/smoke/_summary.json").is_file() || ran.len() >= 4);
    std::fs::remove_dir_all(&work).unwrap();
}

#[test]
fn the_walk_reads_blocks_continuations_comments_and_inline_commands() {
    let text = "intro `silentblock kc --json` and `silentblock explore DIR` and `silentblock \
                sweep FILE [--csv]`\nand `silentblock simulate\n--json` over a break\n\n```sh\ncargo run --release -- sweep sweeps/smoke.toml   \
                # a comment\nA=1 B=2 \\\n    sbatch --array=0-3 x.sbatch\npython3 -c 'print(\"# no\")'\n\
                ```\n\n```toml\n[x]\n```\n";
    let c = commands_of("doc.md", text);
    let w: Vec<String> = c.iter().map(|c| c.words.join(" ")).collect();
    assert_eq!(
        w,
        [
            "cargo run --release -- sweep sweeps/smoke.toml",
            "A=1 B=2 sbatch --array=0-3 x.sbatch",
            "python3 -c print(\"# no\")",
            "silentblock kc --json",
            "silentblock simulate --json",
        ]
    );
    assert_eq!(c[1].at, "doc.md:7");
    assert_eq!(c[4].at, "doc.md:2");
    assert_eq!(inputs(&c[1].words), ["x.sbatch"]);
    assert_eq!(
        kind(&c[0].words).unwrap(),
        Kind::Silentblock(vec!["sweep".into(), "sweeps/smoke.toml".into()])
    );
    assert_eq!(kind(&c[1].words).unwrap(), Kind::Outside);
    assert!(kind(&["rm".to_string(), "-rf".to_string()]).is_err());
    // Outputs are not inputs; a flag that does not exist does not parse.
    let plot = words("silentblock simulate --plot sweeps/x.svg --scenario sweeps/paper.toml");
    assert_eq!(inputs(&plot), ["sweeps/paper.toml"]);
    let bad = DocCommand {
        at: "x".into(),
        words: words("silentblock kc --no-such-flag"),
    };
    assert!(
        check(&bad, Path::new("/nonexistent"))
            .unwrap_err()
            .contains("does not parse")
    );
    let missing = DocCommand {
        at: "x".into(),
        words: words("silentblock sweep sweeps/no-such.toml"),
    };
    assert!(
        check(&missing, Path::new("/nonexistent"))
            .unwrap_err()
            .contains("sweeps/no-such.toml")
    );
}
