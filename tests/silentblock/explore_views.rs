//! The explorer of a sweep over three events, in headless Chromium: the event menu's views
//! (each design's worst over the events, the default; one event's rows; every row) brush the
//! rows this test computes from the Parquet rows; the baselines' labels (C0 per event) do not
//! overlap; and the parallel coordinates' lines are drawn translucent, fainter as more are
//! drawn. Screenshots: target/test-artifacts/explore-events-*.png.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;
use silentblock::run::store::names;
use silentblock::run::sweep;

use super::explore::{bin, browser, data, dir, explore, loaded, middle_half, ok, screenshot};

const EVENTS: [&str; 3] = ["bump 60", "bump 30", "bump 90"];

/// A 32-design sweep over three bump speeds, explored: its directory and page.
fn three_event_sweep(d: &Path) -> (PathBuf, PathBuf) {
    let file = d.join("s.toml");
    let mut text = String::from(
        "[event]\nduration_s = 0.2\n[sweep]\nvary = [\"k1\", \"k2\", \"k3\", \"k4\", \"k5\"]\n\
         sampler = \"sobol\"\ncount = 32\nseed = 5\nbatch = 32\n",
    );
    for (name, speed) in EVENTS.iter().zip([60.0, 30.0, 90.0]) {
        text += &format!("[[events]]\nname = \"{name}\"\nspeed_km_h = {speed}\n");
    }
    std::fs::write(&file, text).unwrap();
    let out = d.join("out");
    ok(&bin()
        .current_dir(d)
        .arg("sweep")
        .arg(&file)
        .arg("--out")
        .arg(&out)
        .args(["--backend", "cpu"])
        .output()
        .unwrap());
    let page = explore(&out);
    (out, page)
}

/// The sample indices brushed by `lo..=hi` on `r4` of each design, `designs` in the order of
/// their first row.
fn inside(designs: &[(u64, f64)], lo: f64, hi: f64) -> Vec<u64> {
    designs
        .iter()
        .filter(|(_, v)| lo <= *v && *v <= hi)
        .map(|(i, _)| *i)
        .collect()
}

fn indices(s: &Value) -> Vec<u64> {
    s["brushed_indices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_u64().unwrap())
        .collect()
}

/// The label boxes of the page's status: (text, left, top, right, bottom).
fn labels(s: &Value) -> Vec<(String, [f64; 4])> {
    s["labels"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| {
            let f = |k: &str| b[k].as_f64().unwrap();
            (
                b["text"].as_str().unwrap().to_string(),
                [f("left"), f("top"), f("right"), f("bottom")],
            )
        })
        .collect()
}

#[test]
fn a_multi_event_page_shows_each_event_or_the_worst_and_labels_c0_apart() {
    let d = dir("events");
    let (out, page) = three_event_sweep(&d);
    let table = sweep::layout().read_dir(&out).unwrap();
    let (index, names) = (
        table.u64s("index").unwrap(),
        table.strs("event_name").unwrap(),
    );
    let r4 = table.f64s("r4").unwrap();
    assert_eq!(table.rows(), 96);
    // Each design's r4 on each event, and its worst, designs in the order of their first row.
    let mut order: Vec<u64> = Vec::new();
    let mut by: BTreeMap<u64, Vec<(String, f64)>> = BTreeMap::new();
    for r in 0..table.rows() {
        let i = index[r].unwrap();
        if !by.contains_key(&i) {
            order.push(i);
        }
        by.entry(i)
            .or_default()
            .push((names[r].clone().unwrap(), r4[r].unwrap()));
    }
    let worst: Vec<(u64, f64)> = order
        .iter()
        .map(|i| (*i, by[i].iter().map(|(_, v)| *v).fold(f64::MIN, f64::max)))
        .collect();
    let event = |name: &str| -> Vec<(u64, f64)> {
        (0..table.rows())
            .filter(|&r| names[r].as_deref() == Some(name))
            .map(|r| (index[r].unwrap(), r4[r].unwrap()))
            .collect()
    };
    // Every per-event criterion is marked so, the K&C ones not.
    let e = data(&out);
    let per_event = |k: &str| {
        e["columns"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["key"] == k)
            .unwrap()["per_event"]
            .clone()
    };
    assert_eq!(per_event("r4"), true);
    assert_eq!(per_event("r1"), false);
    assert_eq!(per_event("k1"), false);

    let Some(exe) = browser("a_multi_event_page_shows_each_event_or_the_worst_and_labels_c0_apart")
    else {
        return;
    };
    let url = |query: &str| format!("file://{}?{query}", page.display());
    for (view, designs) in [("worst", worst.clone()), ("bump 30", event("bump 30"))] {
        let values: Vec<f64> = designs.iter().map(|(_, v)| *v).collect();
        let (lo, hi) = middle_half(&values);
        let expected = inside(&designs, lo, hi);
        assert!(!expected.is_empty() && expected.len() < designs.len());
        let query = format!("event={}&brush=r4:{lo}:{hi}", view.replace(' ', "%20"));
        let (_, s) = loaded(&exe, &d, &url(&query));
        assert_eq!(s["view"], view, "{s}");
        assert_eq!(s["view_rows"], 32, "{s}");
        assert_eq!(indices(&s), expected, "{view}: {s}");
        // One C0 in the view: the event's, or the baseline's worst over the events.
        let texts: Vec<String> = labels(&s).into_iter().map(|(t, _)| t).collect();
        let c0 = if view == "worst" { "C0" } else { "C0 bump 30" };
        assert_eq!(texts, [c0], "{s}");
    }
    // The default view is the worst; an event that is none is an error named.
    let (_, s) = loaded(&exe, &d, &url(""));
    assert_eq!(s["view"], "worst", "{s}");
    let dom = super::explore::chromium(
        &exe,
        &d.join("profile"),
        &["--dump-dom".into()],
        &url("event=bump%2045"),
    );
    let s = super::explore::status(&dom);
    assert!(
        s["errors"][0].as_str().unwrap().contains("?event=bump 45"),
        "{s}"
    );

    // Every row: each event's C0 labelled, no two labels overlapping.
    let (_, s) = loaded(&exe, &d, &url("event=all"));
    assert_eq!(s["view_rows"], 96, "{s}");
    let boxes = labels(&s);
    let mut texts: Vec<&str> = boxes.iter().map(|(t, _)| t.as_str()).collect();
    texts.sort_unstable();
    assert_eq!(texts, ["C0 bump 30", "C0 bump 60", "C0 bump 90"], "{s}");
    for (i, (a, p)) in boxes.iter().enumerate() {
        assert!(p[2] > p[0] && p[3] > p[1], "{a}: {p:?}");
        for (b, q) in &boxes[i + 1..] {
            let apart = p[2] <= q[0] || q[2] <= p[0] || p[3] <= q[1] || q[3] <= p[1];
            assert!(apart, "{a} {p:?} overlaps {b} {q:?}");
        }
    }
    screenshot(&exe, &d, &url("event=all"), "explore-events-all");
    screenshot(&exe, &d, &url("event=bump%2030"), "explore-events-bump30");
}

#[test]
fn the_lines_are_translucent_and_fainter_as_more_are_drawn() {
    let d = dir("alpha");
    let (out, page) = three_event_sweep(&d);
    let Some(exe) = browser("the_lines_are_translucent_and_fainter_as_more_are_drawn") else {
        return;
    };
    let table = sweep::layout().read_dir(&out).unwrap();
    let k1: Vec<f64> = table
        .f64s(&names::design_k(1))
        .unwrap()
        .iter()
        .map(|x| x.unwrap())
        .collect();
    let url = |query: &str| format!("file://{}?{query}", page.display());
    // 96 lines (every row), 32 (a view of one event), and a brush on 96 that keeps fewer.
    let (_, all) = loaded(&exe, &d, &url("event=all"));
    let (_, one) = loaded(&exe, &d, &url("event=bump%2060"));
    let (lo, hi) = middle_half(&k1);
    let (_, brushed) = loaded(&exe, &d, &url(&format!("event=all&brush=k1:{lo}:{hi}")));
    let alpha = |s: &Value| s["line_alpha"].as_f64().unwrap();
    let focus = |s: &Value| s["focus_lines"].as_u64().unwrap();
    assert_eq!((focus(&all), focus(&one)), (96, 32), "{all} {one}");
    assert!(focus(&brushed) < 96 && focus(&brushed) > 32, "{brushed}");
    assert!(
        alpha(&all) < alpha(&brushed) && alpha(&brushed) < alpha(&one),
        "{all} {brushed} {one}"
    );
    assert!(alpha(&all) < 0.7, "{all}");
    // What the lines drew: translucent pixels, not an opaque mass.
    let p = &all["focus_pixels"];
    let (inked, opaque) = (p["inked"].as_u64().unwrap(), p["opaque"].as_u64().unwrap());
    assert!(inked > 10_000, "{p}");
    assert!((opaque as f64) < 0.25 * inked as f64, "{p}");
    assert!(p["median_alpha"].as_u64().unwrap() < 230, "{p}");
}

/// A sweep of the joints alone (`vary = []`, 24 joint coordinates), explored at 1400 px: k1..k5
/// are held at C1 and drawn as no axis (the page names them and their values), the 24 factors
/// and the criteria are, and with an axis to every 35 px or so their labels are tilted, each
/// on one line.
#[test]
fn a_factor_study_draws_its_factors_and_not_its_held_k() {
    let Some(exe) = browser("a_factor_study_draws_its_factors_and_not_its_held_k") else {
        return;
    };
    let d = dir("explore-factors");
    let mut text = String::from(
        "[event]\nduration_s = 0.1\n[sweep]\nvary = []\n\
         fixed_kn_per_mm = [14.0, 0.9522, 3.5186, 4.8939, 2.4074]\n\
         sampler = \"sobol\"\ncount = 16\nseed = 3\n",
    );
    let joints = ["a1", "a2", "a3", "a4", "a5", "a6", "b1", "b2"];
    for j in joints {
        for c in ["x", "y", "z"] {
            text += &format!("[[factors]]\nfield = \"vehicle.{j}_mm.{c}\"\nlo = -1.0\nhi = 1.0\n");
        }
    }
    std::fs::write(d.join("s.toml"), text).unwrap();
    let out = d.join("out");
    ok(&bin()
        .current_dir(&d)
        .args(["sweep", "s.toml", "--out"])
        .arg(&out)
        .args(["--backend", "cpu"])
        .output()
        .unwrap());
    let page = explore(&out);
    let view = |name: &str| {
        let dom = super::explore::chromium(
            &exe,
            &d.join(name),
            &["--dump-dom".into(), "--window-size=1400,1100".into()],
            &format!("file://{}", page.display()),
        );
        let s = super::explore::status(&dom);
        assert_eq!(s["errors"], serde_json::json!([]), "{s}");
        (dom, s)
    };
    let (dom, s) = view("profile");
    let strings = super::explore::strings;
    assert_eq!(strings(&s["held"]), ["k1", "k2", "k3", "k4", "k5"], "{s}");
    let axes = strings(&s["axes"]);
    assert!(
        !axes.iter().any(|a| a.len() == 2 && a.starts_with('k')),
        "{axes:?}"
    );
    for j in joints {
        assert!(axes.contains(&format!("{j}_y")), "{j}_y: {axes:?}");
    }
    assert!(axes.contains(&"r4".to_string()), "{axes:?}");
    assert_eq!(
        s["labels_tilted"],
        true,
        "{} axes at 1400 px: {s}",
        axes.len()
    );
    assert!(
        dom.contains("k2 = 0.9522 kN/mm"),
        "the note gives each held k"
    );
    // One line per label where tilted: every axis title is the key and its unit on one line,
    // rotated.
    let titles: Vec<&str> = dom
        .split("<text class=\"axis-title\"")
        .skip(1)
        .map(|t| &t[..t.find('>').unwrap()])
        .collect();
    assert_eq!(titles.len(), axes.len(), "an axis title per axis");
    assert!(
        titles
            .iter()
            .all(|t| !t.contains("&lt;br") && t.contains("rotate(-35)")),
        "{titles:?}"
    );
    assert!(
        titles
            .iter()
            .any(|t| t.contains("data-unformatted=\"a4_y (mm)\"")),
        "{titles:?}"
    );
    // Their extents in three digits and an SI prefix, which fit the axes' spacing.
    let extents: Vec<&str> = dom
        .split("axis-extent-text\"")
        .skip(1)
        .map(|t| {
            let t = &t[t.find('>').unwrap() + 1..];
            &t[..t.find('<').unwrap()]
        })
        .collect();
    assert_eq!(extents.len(), 2 * axes.len(), "{extents:?}");
    assert!(
        extents.iter().all(|e| e.chars().count() <= 6),
        "{extents:?}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
