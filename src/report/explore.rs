//! The explorer: a self-contained page for a results directory, `DIR/_explore/index.html`,
//! that opens from the file system with no network. Beside it `plotly.min.js` (plotly.js,
//! vendored at a pinned version under `vendor/plotly/`) and `data.js`, the rows as one
//! script (`window.SILENTBLOCK_DATA = {...};`: a page opened from `file://` cannot fetch a
//! local file, but it can load a script).
//!
//! The page draws parallel coordinates over k1..k5 and the criteria (brushing on every
//! axis, each labelled with its unit, the lines fainter as more are drawn), a scatter of any
//! two columns coloured by a third with the non-dominated rows, the baseline C0 (one per
//! event), an optimization's C1 and a `basins` run's runner-up basins marked and labelled
//! apart, the Sobol indices of a Saltelli sweep, and a table of the brushed rows with CSV and
//! a `simulate` line each. Over several events an event menu shows each design's worst over
//! them (the default), one event's rows, or every row. More than [`MAX_DRAWN`] rows are drawn
//! as an evenly strided sample; counts, the table and CSV are over every row. A
//! `?brush=COLUMN:LO:HI` query applies a brush on load, `?event=` picks the view, and
//! `<pre id="sb-status">` holds the page's state as JSON, for tests.
//!
//! [`build`] turns a sweep's or an optimization's results into an [`Explorer`]; [`write`]
//! writes the three files.

pub mod build;

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::files::atomic_write;

/// plotly.js as vendored (`vendor/plotly/README.md`: source and checksum).
pub const PLOTLY_VERSION: &str = "2.35.2";

/// plotly.js, minified, MIT licence (`vendor/plotly/LICENSE.txt`).
const PLOTLY_JS: &[u8] = include_bytes!("../../vendor/plotly/plotly-2.35.2.min.js");

/// The page: markup and style; [`SCRIPTS`] go in at [`SCRIPTS_AT`].
const PAGE: &str = include_str!("explore/page.html");

/// Where the page's scripts go in the markup.
const SCRIPTS_AT: &str = "<!-- silentblock: scripts -->";

/// The page's scripts, in order: the views of the rows and the formats, the table, the
/// scatter, then the page, which reads `data.js` and draws.
const SCRIPTS: [(&str, &str); 4] = [
    ("views.js", include_str!("explore/views.js")),
    ("table.js", include_str!("explore/table.js")),
    ("scatter.js", include_str!("explore/scatter.js")),
    ("page.js", include_str!("explore/page.js")),
];

/// plotly.js 2.35's parcoords draws the lines in focus opaque (its palette's alpha is 255,
/// blending is off and a depth test keeps one line per pixel), so 16,384 lines are a solid
/// mass. The page's copy of plotly.min.js draws them at the alpha the page sets in
/// `window.SILENTBLOCK_LINE_ALPHA` (page.js: fainter as more lines are drawn), blended over
/// one another (alpha composited as "over", so a dense bundle does not darken), with no depth
/// test but for picking. Each edit: the text, and what it becomes; each occurs once.
const PARCOORDS_ALPHA: [(&str, &str); 3] = [
    (
        "p(r.unitToColor,255)",
        "p(r.unitToColor,Math.round(255*Math.min(1,Math.max(1/255,+window.SILENTBLOCK_LINE_ALPHA||1))))",
    ),
    (
        "blend:{enable:w,func:{srcRGB:\"src alpha\",dstRGB:\"one minus src alpha\",srcAlpha:1,dstAlpha:1}",
        "blend:{enable:!T,func:{srcRGB:\"src alpha\",dstRGB:\"one minus src alpha\",srcAlpha:1,dstAlpha:\"one minus src alpha\"}",
    ),
    ("depth:{enable:!w,mask:!0", "depth:{enable:T,mask:!0"),
];

/// The page as written: the markup with its scripts.
pub fn page() -> String {
    let scripts: String = SCRIPTS
        .iter()
        .map(|(name, js)| format!("<script>\n// {name}\n{js}</script>\n"))
        .collect();
    PAGE.replacen(SCRIPTS_AT, &scripts, 1)
}

/// plotly.min.js as the page loads it: the vendored file with [`PARCOORDS_ALPHA`]'s edits.
pub fn plotly_js() -> String {
    let mut js = std::str::from_utf8(PLOTLY_JS)
        .expect("the vendored plotly.js is UTF-8")
        .to_string();
    for (from, to) in PARCOORDS_ALPHA {
        debug_assert_eq!(js.matches(from).count(), 1, "{from}");
        js = js.replacen(from, to, 1);
    }
    js
}

/// The page draws at most this many rows (lines and points); more are strided.
pub const MAX_DRAWN: usize = 20_000;

/// The folder of the page in a results directory.
pub const FOLDER: &str = "_explore";

/// What a column is to the page.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// A rod's stiffness, kN/mm: an axis of the parallel coordinates.
    K,
    /// A criterion of the registry: an axis of the parallel coordinates.
    Criterion,
    /// A design factor beside k (MODEL.md 2.1): an axis of the parallel coordinates.
    Factor,
    /// Another number (an optimization's generation and gamma, the event): in the menus only.
    Extra,
}

/// One numeric column, a value per row (null where the row has none).
#[derive(Clone, Debug, Serialize)]
pub struct Column {
    /// The name in menus, brushes (`?brush=KEY:LO:HI`) and CSV, e.g. `k1`, `r4`.
    pub key: String,
    pub unit: String,
    /// What it is, in words.
    pub what: String,
    pub role: Role,
    /// Whether a row's value is of its event (an event criterion), not of its design alone:
    /// the page folds such a column to a design's worst over the events, or shows one event's.
    pub per_event: bool,
    pub values: Vec<Option<f64>>,
}

/// A text column, as its distinct values (`levels`) and each row's index into them.
#[derive(Clone, Debug, Serialize)]
pub struct Labels {
    pub key: String,
    pub levels: Vec<String>,
    pub codes: Vec<Option<u32>>,
}

impl Labels {
    /// The column `key` of the texts `values`.
    pub fn of(key: &str, values: &[Option<String>]) -> Self {
        let mut levels: Vec<String> = Vec::new();
        let codes = values
            .iter()
            .map(|v| {
                let v = v.as_ref()?;
                let at = match levels.iter().position(|l| l == v) {
                    Some(i) => i,
                    None => {
                        levels.push(v.clone());
                        levels.len() - 1
                    }
                };
                Some(u32::try_from(at).expect("fewer than 2^32 distinct labels"))
            })
            .collect();
        Self {
            key: key.to_string(),
            levels,
            codes,
        }
    }
}

/// How a reference is marked in the scatter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mark {
    /// The baseline, a star.
    C0,
    /// The run's best design, a cross.
    C1,
    /// A runner-up basin of a `basins` run, a triangle of its own colour.
    Basin,
}

/// A design marked in the scatter (C0, C1, a runner-up basin), with its values by column key
/// where known.
#[derive(Clone, Debug, Serialize)]
pub struct Reference {
    pub name: String,
    pub mark: Mark,
    /// Where its values come from.
    pub note: String,
    /// The event its event criteria are of; None where they are over every event (C1's
    /// effective criteria, a basin's) or there is one event.
    pub event: Option<String>,
    /// Its goal-attainment factor, where the run gives it (C1, a basin).
    pub gamma: Option<f64>,
    pub k: [f64; 5],
    pub values: serde_json::Map<String, serde_json::Value>,
}

/// One output's Sobol indices per varied rod.
#[derive(Clone, Debug, Serialize)]
pub struct SensitivityEntry {
    pub name: String,
    pub vary: Vec<String>,
    pub first: Vec<f64>,
    pub first_ci: Vec<[f64; 2]>,
    pub total: Vec<f64>,
    pub total_ci: Vec<[f64; 2]>,
    /// Base points the estimate used.
    pub n: usize,
}

/// The Sobol indices of a Saltelli sweep.
#[derive(Clone, Debug, Serialize)]
pub struct Sensitivity {
    /// The design's base count N and the evaluations it took.
    pub base: usize,
    pub evaluations: usize,
    pub note: String,
    pub entries: Vec<SensitivityEntry>,
}

/// How the page writes a row's `silentblock simulate` line.
#[derive(Clone, Debug, Serialize)]
pub struct Simulate {
    /// `--scenario` of the line, where the results name their scenario file.
    pub scenario: Option<String>,
    /// Add `--event NAME` (the row's event_name): the scenario lists several `[[events]]`.
    pub event: bool,
    /// What the line leaves to the reader, if anything.
    pub note: Option<String>,
}

/// Everything the page shows, one entry per row of the results.
#[derive(Clone, Debug, Serialize)]
pub struct Explorer {
    /// `sweep` or `optimize`.
    pub kind: &'static str,
    pub title: String,
    /// The results directory, as given.
    pub source: String,
    /// What a row is.
    pub rows_note: String,
    pub rows: usize,
    /// Each row's sample index (a sweep's) or index within its generation (an optimization's).
    pub index: Vec<Option<u64>>,
    pub columns: Vec<Column>,
    /// `status`, `event_name` and, where present, a Saltelli sweep's `block`.
    pub labels: Vec<Labels>,
    /// Whether each row's design is non-dominated, 1 or 0.
    pub non_dominated: Vec<u8>,
    /// Over which criteria, and how events were folded.
    pub non_dominated_note: String,
    pub references: Vec<Reference>,
    pub simulate: Simulate,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sensitivity: Option<Sensitivity>,
    /// Anything left out, and why.
    pub notes: Vec<String>,
    /// The program's version and plotly.js's.
    pub version: String,
    pub plotly: &'static str,
    pub max_drawn: usize,
}

/// Why the page could not be written.
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct ExploreError {
    pub path: PathBuf,
    #[source]
    pub source: std::io::Error,
}

/// The page's entry point in results directory `dir`.
pub fn index_path(dir: &Path) -> PathBuf {
    dir.join(FOLDER).join("index.html")
}

/// The script that holds `e`: `window.SILENTBLOCK_DATA = {...};`.
pub fn data_js(e: &Explorer) -> String {
    let json = serde_json::to_string(e).expect("the explorer's data serializes");
    format!(
        "// silentblock explorer data: {} rows of {}\nwindow.SILENTBLOCK_DATA = {json};\n",
        e.rows, e.source
    )
}

/// Writes `dir/_explore/` (index.html, plotly.min.js, data.js) and returns the files written,
/// the page first.
pub fn write(dir: &Path, e: &Explorer) -> Result<Vec<PathBuf>, ExploreError> {
    let folder = dir.join(FOLDER);
    std::fs::create_dir_all(&folder).map_err(|source| ExploreError {
        path: folder.clone(),
        source,
    })?;
    let files = [
        ("index.html", page().into_bytes()),
        ("plotly.min.js", plotly_js().into_bytes()),
        ("data.js", data_js(e).into_bytes()),
    ];
    let mut out = Vec::new();
    for (name, bytes) in files {
        let path = folder.join(name);
        atomic_write(&path, &bytes).map_err(|source| ExploreError {
            path: path.clone(),
            source,
        })?;
        out.push(path);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_are_coded_by_first_appearance() {
        let v = [
            Some("ok".to_string()),
            None,
            Some("diverged".to_string()),
            Some("ok".to_string()),
        ];
        let l = Labels::of("status", &v);
        assert_eq!(l.levels, ["ok", "diverged"]);
        assert_eq!(l.codes, [Some(0), None, Some(1), Some(0)]);
    }

    #[test]
    fn the_vendored_plotly_is_the_pinned_version() {
        let head = std::str::from_utf8(&PLOTLY_JS[..200]).unwrap();
        assert!(
            head.contains(&format!("plotly.js v{PLOTLY_VERSION}")),
            "{head}"
        );
        let page = page();
        assert!(page.contains("id=\"sb-status\""));
        assert!(page.contains("src=\"plotly.min.js\"") && page.contains("src=\"data.js\""));
        for (name, js) in SCRIPTS {
            assert!(page.contains(js), "{name} is in the page");
        }
        assert!(!page.contains(SCRIPTS_AT));
    }

    #[test]
    fn the_parcoords_alpha_edits_each_apply_once() {
        let vendored = std::str::from_utf8(PLOTLY_JS).unwrap();
        let written = plotly_js();
        for (from, to) in PARCOORDS_ALPHA {
            assert_eq!(vendored.matches(from).count(), 1, "{from}");
            assert_eq!(written.matches(from).count(), 0, "{from}");
            assert_eq!(written.matches(to).count(), 1, "{to}");
        }
        let grown: usize = PARCOORDS_ALPHA.iter().map(|(f, t)| t.len() - f.len()).sum();
        assert_eq!(written.len(), vendored.len() + grown);
    }

    #[test]
    fn data_js_assigns_one_object_with_nulls_for_missing_values() {
        let e = Explorer {
            kind: "sweep",
            title: "t".into(),
            source: "d".into(),
            rows_note: String::new(),
            rows: 2,
            index: vec![Some(0), Some(1)],
            columns: vec![Column {
                key: "r4".into(),
                unit: "(m/s^2)^2".into(),
                what: String::new(),
                role: Role::Criterion,
                per_event: true,
                values: vec![Some(0.25), Some(f64::NAN)],
            }],
            labels: Vec::new(),
            non_dominated: vec![1, 0],
            non_dominated_note: String::new(),
            references: Vec::new(),
            simulate: Simulate {
                scenario: None,
                event: false,
                note: None,
            },
            sensitivity: None,
            notes: Vec::new(),
            version: "0".into(),
            plotly: PLOTLY_VERSION,
            max_drawn: MAX_DRAWN,
        };
        let js = data_js(&e);
        let json = js
            .split_once("window.SILENTBLOCK_DATA = ")
            .unwrap()
            .1
            .trim_end()
            .strip_suffix(';')
            .unwrap();
        let v: serde_json::Value = serde_json::from_str(json).unwrap();
        assert_eq!(v["columns"][0]["values"], serde_json::json!([0.25, null]));
        assert_eq!(v["columns"][0]["role"], "criterion");
        assert_eq!(v["columns"][0]["per_event"], true);
        assert!(v.get("sensitivity").is_none());
    }
}
