//! Sealed JSON: a state file that always reads back to exactly what was written, and is
//! refused when anything else wrote it.
//!
//! - **Every number exactly**: JSON has no NaN or infinity, and serde_json writes them as
//!   `null`, which then does not read back as a number. Here the value goes through CBOR's
//!   data model (ciborium), which keeps every f64, and non-finite numbers are written as the
//!   tagged object `{"non_finite": "NaN" | "inf" | "-inf"}`; finite ones as serde_json writes
//!   them, which round-trips every bit.
//! - **Sealed**: the file is `{"format": F, "checksum": C, "state": S}` with C the FNV-1a 64 of
//!   the text of S as written, so an edited, truncated or foreign file is refused by name
//!   rather than taken as it is.

use ciborium::value::{Integer, Value as Cbor};
use serde::Serialize;
use serde::de::DeserializeOwned;
use serde_json::Value as Json;
use serde_json::value::RawValue;

/// The key of the tagged object that stands for a non-finite number.
const NON_FINITE: &str = "non_finite";

/// Why a sealed file did not read back.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum SealError {
    #[error("not a sealed state file: {0}")]
    NotSealed(String),
    #[error("its format is {found}, this program reads {expected}")]
    Format { found: String, expected: String },
    #[error(
        "its checksum does not match its content (written {written}, content {content}): it was edited or damaged after it was written"
    )]
    Checksum { written: String, content: String },
    #[error("its state does not read: {0}")]
    State(String),
}

#[derive(serde::Deserialize)]
struct Envelope<'a> {
    format: String,
    checksum: String,
    #[serde(borrow)]
    state: &'a RawValue,
}

/// `value` as the text of a sealed file of `format`.
pub fn seal<T: Serialize>(format: &str, value: &T) -> Result<String, String> {
    let cbor = Cbor::serialized(value).map_err(|e| e.to_string())?;
    let state = serde_json::to_string(&to_json(cbor)?).map_err(|e| e.to_string())?;
    let checksum = super::fingerprint_of(&state);
    let format = serde_json::to_string(format).map_err(|e| e.to_string())?;
    Ok(format!(
        "{{\"format\":{format},\"checksum\":\"{checksum}\",\"state\":{state}}}"
    ))
}

/// The value of the sealed file `text`, which must be of `format` and unaltered.
pub fn open<T: DeserializeOwned>(format: &str, text: &str) -> Result<T, SealError> {
    let envelope: Envelope =
        serde_json::from_str(text).map_err(|e| SealError::NotSealed(e.to_string()))?;
    if envelope.format != format {
        return Err(SealError::Format {
            found: envelope.format,
            expected: format.into(),
        });
    }
    let content = super::fingerprint_of(envelope.state.get());
    if content != envelope.checksum {
        return Err(SealError::Checksum {
            written: envelope.checksum,
            content,
        });
    }
    let json: Json =
        serde_json::from_str(envelope.state.get()).map_err(|e| SealError::State(e.to_string()))?;
    from_json(json)
        .deserialized()
        .map_err(|e| SealError::State(e.to_string()))
}

fn to_json(v: Cbor) -> Result<Json, String> {
    Ok(match v {
        Cbor::Null => Json::Null,
        Cbor::Bool(b) => Json::Bool(b),
        Cbor::Integer(i) => {
            let i = i128::from(i);
            if let Ok(u) = u64::try_from(i) {
                Json::from(u)
            } else if let Ok(s) = i64::try_from(i) {
                Json::from(s)
            } else {
                return Err(format!("the integer {i} does not fit 64 bits"));
            }
        }
        Cbor::Float(x) if x.is_finite() => Json::from(x),
        Cbor::Float(x) => {
            let tag = if x.is_nan() {
                "NaN"
            } else if x > 0.0 {
                "inf"
            } else {
                "-inf"
            };
            serde_json::json!({ NON_FINITE: tag })
        }
        Cbor::Text(s) => Json::String(s),
        Cbor::Bytes(b) => Json::Array(b.into_iter().map(Json::from).collect()),
        Cbor::Array(items) => {
            Json::Array(items.into_iter().map(to_json).collect::<Result<_, _>>()?)
        }
        Cbor::Map(entries) => {
            let mut map = serde_json::Map::new();
            for (k, v) in entries {
                let Cbor::Text(k) = k else {
                    return Err(format!("a map key that is not text: {k:?}"));
                };
                map.insert(k, to_json(v)?);
            }
            Json::Object(map)
        }
        Cbor::Tag(_, inner) => to_json(*inner)?,
        other => return Err(format!("a value JSON cannot hold: {other:?}")),
    })
}

fn from_json(v: Json) -> Cbor {
    match v {
        Json::Null => Cbor::Null,
        Json::Bool(b) => Cbor::Bool(b),
        Json::Number(n) => {
            if let Some(u) = n.as_u64() {
                Cbor::Integer(Integer::from(u))
            } else if let Some(i) = n.as_i64() {
                Cbor::Integer(Integer::from(i))
            } else {
                Cbor::Float(n.as_f64().unwrap_or(f64::NAN))
            }
        }
        Json::String(s) => Cbor::Text(s),
        Json::Array(items) => Cbor::Array(items.into_iter().map(from_json).collect()),
        Json::Object(map) => {
            if map.len() == 1
                && let Some(Json::String(tag)) = map.get(NON_FINITE)
            {
                match tag.as_str() {
                    "NaN" => return Cbor::Float(f64::NAN),
                    "inf" => return Cbor::Float(f64::INFINITY),
                    "-inf" => return Cbor::Float(f64::NEG_INFINITY),
                    _ => {}
                }
            }
            Cbor::Map(
                map.into_iter()
                    .map(|(k, v)| (Cbor::Text(k), from_json(v)))
                    .collect(),
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Deserialize;

    #[derive(Debug, Serialize, Deserialize)]
    enum Engine {
        Unit,
        Tuple(Vec<f64>, u64),
        Named { best: Option<(Vec<f64>, f64)> },
    }

    #[derive(Debug, Serialize, Deserialize)]
    struct State {
        gamma: f64,
        history: Vec<f64>,
        engines: Vec<Engine>,
        rows: Vec<(u64, u64)>,
        big: u64,
        negative: i64,
        name: String,
        none: Option<f64>,
    }

    fn state() -> State {
        let mut x: u64 = 0x9e37_79b9_7f4a_7c15;
        let mut history = vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            1e-320,
            0.1,
        ];
        for _ in 0..2000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let f = f64::from_bits(x);
            if f.is_finite() {
                history.push(f);
            }
        }
        State {
            gamma: f64::NAN,
            history,
            engines: vec![
                Engine::Unit,
                Engine::Tuple(vec![f64::INFINITY, 2.0], 7),
                Engine::Named {
                    best: Some((vec![0.5], f64::NEG_INFINITY)),
                },
                Engine::Named { best: None },
            ],
            rows: vec![(1, 2), (3, 4)],
            big: u64::MAX,
            negative: i64::MIN,
            name: "non_finite".into(),
            none: None,
        }
    }

    #[test]
    fn every_number_reads_back_to_the_bit() {
        let s = state();
        let text = seal("test/1", &s).unwrap();
        let back: State = open("test/1", &text).unwrap();
        assert!(back.gamma.is_nan());
        assert_eq!(back.history.len(), s.history.len());
        for (a, b) in s.history.iter().zip(&back.history) {
            assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{a} {b}"
            );
        }
        assert_eq!(format!("{:?}", back.engines), format!("{:?}", s.engines));
        assert_eq!(back.rows, s.rows);
        assert_eq!((back.big, back.negative), (u64::MAX, i64::MIN));
        assert_eq!(back.name, "non_finite");
        assert_eq!(back.none, None);
        // The file is JSON any reader takes, the non-finite numbers tagged.
        let v: Json = serde_json::from_str(&text).unwrap();
        assert_eq!(
            v["state"]["gamma"],
            serde_json::json!({ "non_finite": "NaN" })
        );
    }

    #[test]
    fn an_edited_or_foreign_file_is_refused() {
        let text = seal("test/1", &state()).unwrap();
        let edited = text.replacen("\"big\":18446744073709551615", "\"big\":1", 1);
        assert_ne!(edited, text);
        assert!(matches!(
            open::<State>("test/1", &edited),
            Err(SealError::Checksum { .. })
        ));
        assert!(matches!(
            open::<State>("test/2", &text),
            Err(SealError::Format { .. })
        ));
        assert!(matches!(
            open::<State>("test/1", &text[..text.len() / 2]),
            Err(SealError::NotSealed(_))
        ));
        assert!(matches!(
            open::<State>("test/1", "{\"generation\": 3}"),
            Err(SealError::NotSealed(_))
        ));
    }
}
