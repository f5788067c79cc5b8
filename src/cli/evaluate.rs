//! `silentblock evaluate`: JSON lines of designs on stdin, a line of result rows for each on stdout.

use std::io::{BufRead, Write};

use serde_json::Value;

use super::{CliError, Inputs, open_backend};
use crate::backend::{Backend, BackendChoice, NoProgress};
use crate::model::Design;
use crate::run::row::{ResultRow, Source};

/// The long help of `silentblock evaluate`: the protocol, which a client is written against.
pub(super) const HELP: &str = "\
Evaluates designs for an external optimizer (pymoo, Optuna, scipy) that keeps this process
open as a subprocess and talks JSON lines to it.

Each line on stdin is one JSON array of designs, each design an array of the five rod
stiffnesses k1..k5 in kN/mm, e.g.

    [[5,8,1.5,3,1.5],[1,1,1,1,1]]

and is evaluated as one batch on the backend (a whole generation per line keeps a GPU busy).
Each line is answered by exactly one line on stdout, flushed at once: a JSON array of result
rows (the rows of `simulate --json`), in the order of the designs, `index` being the
position in the line from 0; `[]` is answered by `[]`. With a --scenario that lists
[[events]], the answer holds every design's row on every event, design by design and the
events in file order, each row with `event` (its index) and `event_name`.

A bad line (longer than 16 MiB, not JSON, not an array of arrays, not five numbers, a stiffness outside the
design box) is answered by one line {\"error\": \"line L: design D: ...\"} (L and D count from
1) and nothing of it is evaluated; the process keeps serving. Empty (blank) lines get no
answer. A diverged event is no error: its row has status \"diverged\" and null outputs.

Stdout holds nothing but answer lines; the backend line and errors go to stderr. Exit code
0 when stdin closes, 1 when the backend fails (device lost), 2 for a bad --scenario.
Every answer is JSON: --json changes nothing.";

/// The longest line read, bytes (16 MiB: some 200,000 designs); a longer one is answered by
/// an error and skipped without being held in memory.
pub const MAX_LINE: usize = 16 << 20;

/// The most characters of a bad value echoed back in an error.
const ECHO: usize = 60;

pub(super) fn run(inputs: &Inputs, choice: BackendChoice) -> Result<(), CliError> {
    let mut backend = open_backend(choice)?;
    let source = Source::of(&*backend);
    let mut stdin = std::io::stdin().lock();
    let mut stdout = std::io::stdout().lock();
    let mut buf = Vec::new();
    let mut line_no = 0usize;
    loop {
        buf.clear();
        // Bytes, not `lines()`: a line that is not UTF-8 is one bad line, not the end.
        let (n, whole) = read_line(&mut stdin, &mut buf, MAX_LINE)
            .map_err(|e| CliError::Failed(format!("stdin: {e}")))?;
        if n == 0 {
            return Ok(());
        }
        line_no += 1;
        let answer = match std::str::from_utf8(&buf) {
            _ if !whole => Some(error(
                line_no,
                &format!("longer than {MAX_LINE} bytes ({n} bytes): split the batch"),
            )),
            Err(_) => Some(error(line_no, "not UTF-8 text")),
            Ok(text) if text.trim().is_empty() => None,
            Ok(text) => Some(answer(
                &mut *backend,
                inputs,
                &source,
                line_no,
                text.trim(),
            )?),
        };
        if let Some(a) = answer {
            // The client waits for this line before it sends the next: flush every one.
            writeln!(stdout, "{a}")
                .and_then(|()| stdout.flush())
                .map_err(|e| CliError::Failed(format!("stdout: {e}")))?;
        }
    }
}

/// Reads one line (through its newline) into `buf`, holding at most `cap` bytes: the bytes
/// consumed, and whether the line fit (when it did not, the rest of it is read and dropped).
fn read_line(
    input: &mut impl BufRead,
    buf: &mut Vec<u8>,
    cap: usize,
) -> std::io::Result<(usize, bool)> {
    let mut consumed = 0;
    let mut whole = true;
    loop {
        let chunk = input.fill_buf()?;
        if chunk.is_empty() {
            return Ok((consumed, whole));
        }
        let (take, done) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (chunk.len(), false),
        };
        if whole && buf.len() + take <= cap {
            buf.extend_from_slice(&chunk[..take]);
        } else {
            whole = false;
            buf.clear();
        }
        input.consume(take);
        consumed += take;
        if done {
            return Ok((consumed, whole));
        }
    }
}

/// `text` as an error message quotes it: at most [`ECHO`] characters.
fn echo(text: &str) -> String {
    match text.char_indices().nth(ECHO) {
        None => text.to_string(),
        Some((at, _)) => format!("{}... ({} bytes)", &text[..at], text.len()),
    }
}

/// The answer to one non-empty line: its rows, or an error object; Err only when the backend
/// failed, which ends the process.
fn answer(
    backend: &mut dyn Backend,
    inputs: &Inputs,
    source: &Source,
    line_no: usize,
    text: &str,
) -> Result<Value, CliError> {
    let designs = match parse_line(text, inputs) {
        Ok(d) => d,
        Err(msg) => return Ok(error(line_no, &msg)),
    };
    let space = &inputs.model.params.design;
    let failed = |e: crate::backend::BackendError| CliError::Failed(format!("line {line_no}: {e}"));
    if inputs.events.is_empty() {
        let evals = backend
            .evaluate(&inputs.model, &designs, &NoProgress)
            .map_err(failed)?;
        let rows = ResultRow::batch(&evals, space, source);
        return Ok(Value::Array(rows.iter().map(ResultRow::to_json).collect()));
    }
    // Every design on every event of the file, as one batch of pairs; answered design by
    // design, events in file order.
    let models: Vec<&crate::model::Model> = inputs.events.iter().map(|e| &e.model).collect();
    let per_event: Vec<Vec<ResultRow>> = backend
        .evaluate_events(&models, &designs, &NoProgress)
        .map_err(failed)?
        .iter()
        .map(|evals| ResultRow::batch(evals, space, source))
        .collect();
    let mut out = Vec::with_capacity(designs.len() * per_event.len());
    for j in 0..designs.len() {
        for (i, (rows, e)) in per_event.iter().zip(&inputs.events).enumerate() {
            let mut row = rows[j].to_json();
            if let Some(map) = row.as_object_mut() {
                map.insert("event".into(), i.into());
                map.insert("event_name".into(), e.name.clone().into());
            }
            out.push(row);
        }
    }
    Ok(Value::Array(out))
}

fn error(line_no: usize, msg: &str) -> Value {
    serde_json::json!({ "error": format!("line {line_no}: {msg}") })
}

/// The designs of one line, every one validated against the box; the first problem otherwise.
fn parse_line(text: &str, inputs: &Inputs) -> Result<Vec<Design>, String> {
    let v: Value =
        serde_json::from_str(text).map_err(|e| format!("not JSON: {}", echo(&e.to_string())))?;
    let Value::Array(items) = v else {
        return Err(format!(
            "expected an array of designs (arrays of 5 stiffnesses in kN/mm), got {}",
            kind(&v)
        ));
    };
    let space = &inputs.model.params.design;
    items
        .iter()
        .enumerate()
        .map(|(i, item)| {
            let at = |msg: String| format!("design {}: {msg}", i + 1);
            let Value::Array(ks) = item else {
                return Err(at(format!(
                    "expected an array of 5 stiffnesses in kN/mm, got {}",
                    kind(item)
                )));
            };
            let k = ks
                .iter()
                .enumerate()
                .map(|(j, x)| {
                    // JSON has no NaN or infinity, so a number here is finite; anything else
                    // (a string, null) is named rather than read as a number.
                    x.as_f64().ok_or_else(|| {
                        at(format!(
                            "k{} = {} is not a number",
                            j + 1,
                            echo(&x.to_string())
                        ))
                    })
                })
                .collect::<Result<Vec<f64>, String>>()?;
            Design::from_kn_per_mm(&k, space).map_err(|e| at(e.to_string()))
        })
        .collect()
}

/// A JSON value's kind, for messages.
fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_past_the_cap_is_dropped_not_held() {
        let input = format!("{}\n[[1,1,1,1,1]]\nlast", "x".repeat(100));
        let mut r = std::io::BufReader::with_capacity(16, input.as_bytes());
        let mut buf = Vec::new();
        assert_eq!(read_line(&mut r, &mut buf, 50).unwrap(), (101, false));
        assert!(buf.len() <= 50);
        buf.clear();
        assert_eq!(read_line(&mut r, &mut buf, 50).unwrap(), (14, true));
        assert_eq!(buf, b"[[1,1,1,1,1]]\n");
        buf.clear();
        assert_eq!(read_line(&mut r, &mut buf, 50).unwrap(), (4, true));
        assert_eq!(buf, b"last");
        buf.clear();
        assert_eq!(read_line(&mut r, &mut buf, 50).unwrap(), (0, true));
    }

    #[test]
    fn echoes_are_short() {
        assert_eq!(echo("abc"), "abc");
        let long = "y".repeat(10_000_000);
        let e = echo(&long);
        assert!(e.len() < 100, "{}", e.len());
        assert!(e.ends_with("(10000000 bytes)"), "{e}");
    }
}
