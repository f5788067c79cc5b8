//! The road's fields: every kind read and written back, and its keys' messages.

use crate::model::params::RoadKind;
use crate::scenario::tests::{assert_has, err, ok};
use crate::scenario::{Scenario, to_toml};

/// One file of each kind, and the road it gives (m).
fn files() -> Vec<(&'static str, RoadKind)> {
    vec![
        (
            "road = \"trapezoid\"\nheight_mm = 50\nramp_mm = 100\ntop_mm = 300\n",
            RoadKind::of("trapezoid", &[0.1, 0.3]),
        ),
        (
            "road = \"ramp\"\nrise_mm = -40\nlength_mm = 80\n",
            RoadKind::of("ramp", &[-0.04, 0.08]),
        ),
        (
            "road = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n",
            RoadKind::of("pothole", &[0.03, 0.06, 0.28]),
        ),
        (
            "road = \"profile\"\npoints_mm = [[0, 0], [100, 20], [200, 0], [300, 30], [400, 0]]\n",
            RoadKind::profile(vec![
                [0.0, 0.0],
                [0.1, 0.02],
                [0.2, 0.0],
                [0.3, 0.03],
                [0.4, 0.0],
            ]),
        ),
        (
            "road = \"sine\"\namplitude_mm = 20\nwavelength_mm = 400\ncount = 3\n",
            RoadKind::of("sine", &[0.02, 0.4, 3.0]),
        ),
    ]
}

#[test]
fn every_kind_reads_and_writes_back() {
    for (text, kind) in files() {
        let s = ok(&format!("[event]\n{text}"));
        assert_eq!(s.params.event.road, kind, "{text}");
        let written = to_toml(&s);
        assert_eq!(ok(&written), s, "{written}");
    }
    let s = ok("[event]\nroad = \"trapezoid\"\nheight_mm = 30\nramp_mm = 100\ntop_mm = 300\n");
    assert!((s.params.event.bump_height - 0.03).abs() < 1e-15);
}

#[test]
fn the_triangle_writes_nothing_new_and_its_aliases_name_its_fields() {
    let written = to_toml(&Scenario::default());
    for key in ["road", "height_mm", "ramp_mm", "points_mm", "depth_mm"] {
        assert!(
            !written.lines().any(|l| l.starts_with(&format!("{key} ="))),
            "{key} in the default file"
        );
    }
    let s = ok("[event]\nheight_mm = 40\nbase_mm = 150\n");
    assert_eq!(s.params.event.road, RoadKind::default());
    assert_eq!(s.params.event.bump_height, 40.0 * 1e-3);
    assert_eq!(s, ok("[event]\nbump_height_mm = 40\nbump_base_mm = 150\n"));
    let m = err("[event]\nheight_mm = 40\nbump_height_mm = 40\n");
    assert_has(
        &m,
        &["x.toml:2:1", "height_mm and bump_height_mm name one field"],
    );
}

#[test]
fn a_parameter_missing_or_of_another_kind_is_named() {
    let m = err("[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\n");
    assert_has(
        &m,
        &[
            "[event] floor_mm",
            "must be given for road = \"pothole\" (which takes depth_mm, ramp_mm and floor_mm)",
        ],
    );
    let m = err("[event]\nroad = \"ramp\"\nrise_mm = 40\nlength_mm = 80\ndepth_mm = 30\n");
    assert_has(
        &m,
        &[
            "x.toml:5:1: [event] depth_mm = 30",
            "is not a parameter of road = \"ramp\" (which takes rise_mm and length_mm)",
        ],
    );
    let m = err("[event]\ntop_mm = 300\n");
    assert_has(&m, &["is not a parameter of road = \"triangle\""]);
    let m = err("[event]\nroad = \"kerb\"\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [event] road = \"kerb\"",
            "must be one of \"triangle\", \"trapezoid\"",
        ],
    );
    let m = err("[event]\nroad = 3\n");
    assert_has(&m, &["[event] road", "expected a string"]);
    let m = err("[event]\nroad = \"profile\"\npoints_mm = [[0, 0], [100]]\n");
    assert_has(&m, &["[event] points_mm[1]", "expected a point [s, z]"]);
    let m = err("[event]\nroad = \"profile\"\npoints_mm = [[0, 0]]\n");
    assert_has(&m, &["at least two points"]);
    let m = err("[event]\nroad = \"ramp\"\nrise_mm = nan\nlength_mm = 80\n");
    assert_has(&m, &["[event] rise_mm = nan", "finite"]);
}

#[test]
fn a_road_past_the_slope_rule_is_refused_naming_its_segment() {
    // 70 x 150 mm: flanks of slope 0.93 (the old sweeps/robust.toml's fourth event).
    let m = err("[event]\nbump_height_mm = 70\nbump_base_mm = 150\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [event] bump_height_mm, bump_base_mm",
            "segment 1 has slope 0.9333",
            "0.5774",
        ],
    );
    // A huge height's slope in its shortest form, not 309 digits.
    let m = err("[event]\nbump_height_mm = 1e308\n");
    assert!(m.len() < 600, "{} characters: {m}", m.len());
    assert!(m.contains("slope 9.999999999999999e305 "), "{m}");
    let m = err("[event]\nroad = \"pothole\"\ndepth_mm = 50\nramp_mm = 20\nfloor_mm = 300\n");
    assert_has(
        &m,
        &[
            "[event] road, depth_mm, ramp_mm, floor_mm",
            "segment 1",
            "-2.5000",
        ],
    );
    let m = err("[event]\nroad = \"profile\"\npoints_mm = [[0, 0], [100, 20], [90, 0]]\n");
    assert_has(&m, &["[event] road, points_mm"]);
    let m = err("[event]\nroad = \"ramp\"\nrise_mm = 400\nlength_mm = 8000\n");
    assert_has(&m, &["[event] road, rise_mm, length_mm"]);
}

#[test]
fn the_sine_takes_a_whole_count_that_the_road_table_holds_and_keeps_the_slope_rule() {
    let sine = "[event]\nroad = \"sine\"\namplitude_mm = 20\nwavelength_mm = 400\n";
    let m = err(&format!("{sine}count = 2.5\n"));
    assert_has(
        &m,
        &["x.toml:5:1: [event] count = 2.5", "whole number in 1..=3"],
    );
    let m = err(&format!("{sine}count = 4\n"));
    assert_has(&m, &["x.toml:5:1: [event] count = 4", "must be in [1, 3]"]);
    let m = err(&format!("{sine}\n"));
    assert_has(
        &m,
        &[
            "[event] count",
            "must be given for road = \"sine\" (which takes amplitude_mm, wavelength_mm and count)",
        ],
    );
    // 100 mm on 400 mm: slopes of 1.
    let m = err("[event]\nroad = \"sine\"\namplitude_mm = 100\nwavelength_mm = 400\ncount = 1\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [event] road, amplitude_mm, wavelength_mm, count, fillet_radius_mm",
            "segment 1 has slope 1.0000",
        ],
    );
}

#[test]
fn a_shared_key_that_the_kind_does_not_take_is_refused_as_written() {
    let pothole = "[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\nfloor_mm = 280\n";
    for key in ["height_mm", "bump_height_mm", "base_mm", "bump_base_mm"] {
        let m = err(&format!("{pothole}{key} = 40\n"));
        assert_has(
            &m,
            &[
                &format!("x.toml:6:1: [event] {key} = 40"),
                "is not a parameter of road = \"pothole\" (which takes depth_mm, ramp_mm and floor_mm)",
            ],
        );
    }
    let m = err(
        "[event]\nroad = \"trapezoid\"\nheight_mm = 50\nramp_mm = 100\ntop_mm = 300\nbase_mm = 100\n",
    );
    assert_has(
        &m,
        &["x.toml:6:1: [event] base_mm = 100", "road = \"trapezoid\""],
    );
    let m = err(
        "[event]\nbump_base_mm = 300\nroad = \"profile\"\npoints_mm = [[0, 0], [100, 20], [200, 0]]\n",
    );
    assert_has(
        &m,
        &[
            "x.toml:2:1: [event] bump_base_mm = 300",
            "road = \"profile\"",
        ],
    );
    // The triangle and the trapezoid take theirs.
    ok("[event]\nroad = \"trapezoid\"\nbump_height_mm = 50\nramp_mm = 100\ntop_mm = 300\n");
    ok("[event]\nroad = \"triangle\"\nheight_mm = 40\nbase_mm = 200\n");
}
