//! The tests of the per-event figures: the files written, what they say, what is refused.

use super::super::super::FIGURE_SIZE;
use super::super::super::testing::{TempDir, check_figure_files, file_names};
use super::*;
use std::fs;

/// The events of sweeps/roads.toml.
const ROADS: [&str; 13] = [
    "bump 30",
    "bump 60",
    "bump 90",
    "speed table 30",
    "speed table 50",
    "step up 30",
    "step up 60",
    "step down 60",
    "pothole 30",
    "pothole 60",
    "pothole 90",
    "washboard 60",
    "washboard 90",
];

/// C1's r4 and deflection relative to C0 on each of [`ROADS`].
fn roads() -> Vec<EventBars<'static>> {
    let r4 = [
        0.62, 0.56, 0.71, 0.83, 0.79, 0.9, 0.88, 0.94, 0.68, 0.61, 0.74, 1.04, 0.97,
    ];
    let deflection = [
        1.1, 1.18, 1.25, 1.05, 1.12, 0.98, 1.02, 1.07, 1.3, 1.42, 1.37, 0.95, 1.01,
    ];
    ROADS
        .iter()
        .zip(r4.iter().zip(deflection))
        .map(|(name, (&r4, d))| EventBars {
            name,
            relative: vec![r4, d],
        })
        .collect()
}

/// The groups of [`ROADS`] that differ in speed only, r4 from `events`.
fn groups<'a>(events: &[EventBars<'a>]) -> Vec<SpeedSeries<'a>> {
    ["bump", "speed table", "step up", "pothole", "washboard"]
        .into_iter()
        .map(|label| SpeedSeries {
            label,
            points: events
                .iter()
                .filter_map(|e| {
                    let speed = e.name.strip_prefix(label)?.trim().parse().ok()?;
                    Some((speed, e.relative[0]))
                })
                .collect(),
        })
        .collect()
}

/// Every file is a PNG of [`FIGURE_SIZE`] or a complete SVG.
fn check_files(paths: &[PathBuf]) {
    check_figure_files(paths, FIGURE_SIZE);
}

#[test]
fn thirteen_events_two_criteria_write_both_figures() {
    let dir = TempDir::new("event-plots", "roads");
    let events = roads();
    let speed = groups(&events);
    assert_eq!(speed[0].points, [(30.0, 0.62), (60.0, 0.56), (90.0, 0.71)]);
    let fig = EventFigures {
        title: "sweeps/robust_deflection.toml: goal, 13 events",
        criteria: &["r4", "deflection"],
        events: &events,
        aggregate: ("worst", &[0.882, 1.42]),
        speed: &speed,
    };
    let paths = write_event_figures(&dir.0, &fig).unwrap();
    assert_eq!(
        file_names(&paths),
        ["events.png", "events.svg", "r4_speed.png", "r4_speed.svg"]
    );
    check_files(&paths);
    dir.holds_only(&paths);
    let svg = dir.svg("events.svg");
    for text in [
        "r4(C1) / r4(C0)",
        "deflection(C1) / deflection(C0)",
        "worst 0.882",
        "worst 1.42",
        "-44 %",
        "+42 %",
        "C1&apos;s worst over the events",
        "speed table",
        "washboard",
    ] {
        // The SVG escapes the apostrophe.
        assert!(svg.contains(text), "events.svg: no {text:?}");
    }
    // 0.56 .. 1.42 is within 1.5 decades: linear from 0; every value is drawn.
    assert!(!svg.contains("(log scale)") && !svg.contains("Not drawn"));
    assert!(!svg.contains("n/a"));
    let speed_svg = dir.svg("r4_speed.svg");
    for text in [
        "bump",
        "speed table",
        "pothole",
        "washboard",
        "speed (km/h)",
        "r4(C1) / r4(C0)",
    ] {
        assert!(speed_svg.contains(text), "r4_speed.svg: no {text:?}");
    }
}

#[test]
fn one_criterion_without_speed_groups_writes_the_bars_only() {
    let dir = TempDir::new("event-plots", "one");
    let events: Vec<EventBars> = roads()
        .into_iter()
        .map(|e| EventBars {
            relative: vec![e.relative[0]],
            ..e
        })
        .collect();
    // A group with one speed, or one speed twice, draws no line.
    let speed = [
        SpeedSeries {
            label: "step down",
            points: vec![(60.0, 0.94)],
        },
        SpeedSeries {
            label: "again",
            points: vec![(60.0, 0.9), (60.0, 0.8), (f64::NAN, 0.7)],
        },
    ];
    for (name, speed) in [("none", &speed[..0]), ("single", &speed[..])] {
        let fig = EventFigures {
            title: "sweeps/robust_optimize.toml: goal",
            criteria: &["r4"],
            events: &events,
            aggregate: ("mean", &[0.77]),
            speed,
        };
        let out = dir.0.join(name);
        let paths = write_event_figures(&out, &fig).unwrap();
        assert_eq!(file_names(&paths), ["events.png", "events.svg"]);
        check_files(&paths);
        let svg = fs::read_to_string(out.join("events.svg")).unwrap();
        assert!(svg.contains("r4(C1) / r4(C0)") && svg.contains("mean 0.77"));
        assert!(!svg.contains("deflection"));
        assert!(!out.join("r4_speed.png").exists());
    }
}

#[test]
fn mismatched_input_is_refused_before_writing() {
    let dir = TempDir::new("event-plots", "refuse");
    let events = roads();
    let mut short = roads();
    short[4].relative.pop();
    let base = EventFigures {
        title: "t",
        criteria: &["r4", "deflection"],
        events: &events,
        aggregate: ("worst", &[0.9, 1.1]),
        speed: &[],
    };
    let cases = [
        (
            EventFigures {
                events: &short,
                ..base
            },
            "event \"speed table 50\" has 1 values for 2 criteria",
        ),
        (
            EventFigures {
                events: &[],
                ..base
            },
            "no events given",
        ),
        (
            EventFigures {
                criteria: &[],
                ..base
            },
            "0 event criteria given",
        ),
        (
            EventFigures {
                criteria: &["r1", "r2", "r3", "r4", "r5"],
                ..base
            },
            "5 event criteria given: 1 to 4",
        ),
        (
            EventFigures {
                aggregate: ("worst", &[0.9]),
                ..base
            },
            "the aggregate \"worst\" has 1 values for 2 criteria",
        ),
    ];
    for (fig, expected) in cases {
        let err = write_event_figures(&dir.0.join("out"), &fig).unwrap_err();
        assert!(err.to_string().contains(expected), "{err}");
    }
    assert!(!dir.0.join("out").exists());
}

#[test]
fn values_that_are_not_finite_are_drawn_as_absent() {
    let dir = TempDir::new("event-plots", "nan");
    let mut events = roads();
    events[10].relative = vec![f64::NAN, f64::INFINITY];
    events[2].relative[1] = f64::NAN;
    let speed = groups(&events);
    assert!(speed[3].points[2].1.is_nan(), "pothole 90 diverged");
    let fig = EventFigures {
        title: "t",
        criteria: &["r4", "deflection"],
        events: &events,
        aggregate: ("worst", &[f64::NAN, 1.42]),
        speed: &speed,
    };
    let paths = write_event_figures(&dir.0, &fig).unwrap();
    assert_eq!(paths.len(), 4);
    check_files(&paths);
    let svg = dir.svg("events.svg");
    assert!(
        svg.contains("pothole 90 (r4, deflection); bump 90 (deflection)")
            || svg.contains("bump 90 (deflection); pothole 90 (r4, deflection)"),
        "the note names what is not drawn"
    );
    assert_eq!(svg.matches("\nn/a\n").count(), 3, "one n/a a missing bar");
    assert!(svg.contains("No worst line where it is not finite: r4."));
    assert!(svg.contains("worst 1.42") && !svg.contains("worst NaN"));
    assert!(
        dir.svg("r4_speed.svg")
            .contains("Not drawn (not finite, e.g. a diverged event): pothole at 90 km/h.")
    );
}

#[test]
fn values_over_decades_get_a_log_axis() {
    let dir = TempDir::new("event-plots", "log");
    let events: Vec<EventBars> = ROADS
        .iter()
        .enumerate()
        .map(|(i, name)| EventBars {
            name,
            relative: vec![if i == 0 {
                0.0
            } else {
                10f64.powf(-(i as f64) / 4.0)
            }],
        })
        .collect();
    let fig = EventFigures {
        title: "t",
        criteria: &["r1"],
        events: &events,
        aggregate: ("worst", &[0.6]),
        speed: &[],
    };
    let paths = write_event_figures(&dir.0, &fig).unwrap();
    check_files(&paths);
    let svg = dir.svg("events.svg");
    assert!(svg.contains("r1(C1) / r1(C0) (log scale)"));
    assert!(svg.contains("zeros included"), "the zero is noted");
    assert!(svg.contains("-100 %") && svg.contains("-99.9 %"));
}

#[test]
fn names_fit_their_slots() {
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, FIGURE_SIZE).into_drawing_area();
    let width = |text: &str, font: u32| {
        root.estimate_text_size(text, &TextStyle::from((FONT, font).into_font()))
            .map_err(|e| e.to_string())
            .unwrap()
            .0
    };
    // Thirteen across a full-width figure: across, "speed table" over "30".
    let slot = 1000.0 / 13.0;
    let names = fit_names(&root, &ROADS, slot).map_err(|e| e.0).unwrap();
    assert!(!names.turned);
    assert_eq!(names.lines[3], ["speed table", "30"]);
    for lines in &names.lines {
        assert!(lines.len() <= 2);
        for line in lines {
            assert!(f64::from(width(line, names.font)) <= slot, "{line:?}");
        }
    }
    // Forty in the same width: turned, one line each, a long one cut short.
    let mut many: Vec<&str> = ROADS.iter().cycle().take(39).copied().collect();
    let long = "a very long event name that no figure could show in full";
    many.push(long);
    let names = fit_names(&root, &many, 1000.0 / 40.0)
        .map_err(|e| e.0)
        .unwrap();
    assert!(names.turned && names.lines.iter().all(|l| l.len() == 1));
    let cut = &names.lines[39][0];
    assert!(cut.ends_with('…') && long.starts_with(cut.trim_end_matches('…')));
    assert!(width(cut, names.font) <= MAX_TURNED);
    assert_eq!(names.lines[3][0], "speed table 30");
    assert!(names.height <= MAX_TURNED + 20);
    assert_eq!(
        wrap("bump 30", 1, &|t: &str| Ok(t.len() as u32))
            .map_err(|e| e.0)
            .unwrap(),
        None
    );
}

#[test]
fn four_criteria_over_many_events_turn_the_names() {
    let dir = TempDir::new("event-plots", "many");
    let names: Vec<String> = (0..40)
        .map(|i| {
            format!(
                "{} {}",
                ROADS[i % 13].rsplit_once(' ').unwrap().0,
                20 + 5 * i
            )
        })
        .collect();
    let events: Vec<EventBars> = names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let t = i as f64 / 39.0;
            EventBars {
                name,
                relative: vec![
                    0.5 + 0.6 * t,
                    1.3 - 0.5 * t,
                    0.8 + 0.1 * (7.0 * t).sin(),
                    1.0,
                ],
            }
        })
        .collect();
    let fig = EventFigures {
        title: "t",
        criteria: &["r1", "r4", "deflection", "r5"],
        events: &events,
        aggregate: ("mean", &[0.8, 1.05, 0.81, 1.0]),
        speed: &[],
    };
    let paths = write_event_figures(&dir.0, &fig).unwrap();
    check_files(&paths);
    let svg = dir.svg("events.svg");
    assert!(svg.contains("rotate(270"), "forty names are turned");
    assert!(svg.contains("speed table 35") && svg.contains("r5(C1) / r5(C0)"));
    assert_eq!(svg.matches("mean 1.05").count(), 1);
}
