//! The scenario file's text and values, as every reader of it words them: a byte offset's
//! line and column, a TOML value's type, a number read, a value echoed at most [`ECHO`]
//! characters long, and the name of the `[[events]]` table. A leaf: it imports nothing of
//! the scenario.

use toml::de::DeValue;

/// The top-level array of tables a study's events are read from (`[[events]]`).
pub(crate) const EVENTS: &str = "events";
/// The top-level key of a study's design factors (`[[factors]]`, MODEL.md 2.1).
pub(crate) const FACTORS: &str = "factors";

/// Most characters of a value that a message echoes.
pub(crate) const ECHO: usize = 80;

/// `text`, or its first [`ECHO`] characters and how many more there are.
pub(crate) fn clip(text: &str) -> std::borrow::Cow<'_, str> {
    match text.char_indices().nth(ECHO) {
        None => text.into(),
        Some((end, _)) => {
            let more = text[end..].chars().count();
            format!("{} ... ({more} more characters)", &text[..end]).into()
        }
    }
}

/// A TOML number (a float or an integer) as f64.
pub(crate) fn number(v: &DeValue<'_>) -> Result<f64, String> {
    match v {
        DeValue::Float(f) => {
            let text = f.as_str();
            match text.parse::<f64>() {
                // A literal too large for f64 reads as inf; only `inf` may.
                Ok(x) if x.is_infinite() && !text.contains("inf") => Err(format!(
                    "`{}` is beyond the range of a 64-bit float",
                    clip(text)
                )),
                Ok(x) => Ok(x),
                Err(_) => Err(format!("`{}` is not a number", clip(text))),
            }
        }
        DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix())
            .map(|n| n as f64)
            .map_err(|_| {
                let text = i.to_string();
                format!("`{}` is beyond the range of a 64-bit integer", clip(&text))
            }),
        other => Err(format!(
            "invalid type: {}, expected a number",
            describe(other)
        )),
    }
}

/// A value's type as serde words it: `string "316"`, `floating point `121.0``.
pub(crate) fn describe(v: &DeValue<'_>) -> String {
    match v {
        DeValue::String(s) => format!("string {}", clip(&format!("{:?}", s.as_ref()))),
        DeValue::Integer(i) => format!("integer `{i}`"),
        DeValue::Float(f) => format!("floating point `{f}`"),
        DeValue::Boolean(b) => format!("boolean `{b}`"),
        DeValue::Datetime(d) => format!("datetime `{d}`"),
        DeValue::Array(_) => "array".into(),
        DeValue::Table(_) => "table".into(),
    }
}

/// 1-based line and column (in characters) of byte offset `pos` of `text`.
pub(crate) fn line_column(text: &str, pos: usize) -> (usize, usize) {
    let pos = pos.min(text.len());
    let before = &text[..text.floor_char_boundary(pos)];
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    (line, before[line_start..].chars().count() + 1)
}
