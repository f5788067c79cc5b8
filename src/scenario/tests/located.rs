//! Every refusal located (issue 27, 3): the line and column of the key as the file writes it
//! (an alias included), or of its table where the key is missing; an event's automatic name
//! and a model that its values cannot build located too.

use super::{assert_has, err};

#[test]
fn a_key_given_under_an_alias_is_named_and_located_as_written() {
    let m = err("[[events]]\nname = \"low\"\nheight_mm = 0.001\n");
    assert_has(
        &m,
        &["x.toml:3:1: [[events]] #1 \"low\": [event] height_mm = 0.001: must be >= 0.01"],
    );
    assert!(!m.contains("not set in the event"), "{m}");
    let m = err("[event]\nheight_mm = 0.001\n");
    assert_has(
        &m,
        &["x.toml:2:1: [event] height_mm = 0.001: must be >= 0.01"],
    );
    // A steep triangle's slope message, in an event and in [event].
    let m = err("[[events]]\nheight_mm = 70\nbase_mm = 150\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [[events]] #1 \"event 1\": [event] height_mm, base_mm, [tire] ray_half_angle_deg = 70.0, 150.0, 60.0 (not set in the event)",
            "segment 1 has slope 0.9333",
        ],
    );
    let m = err("[event]\nbase_mm = 150\nheight_mm = 70\n");
    assert_has(&m, &["x.toml:3:1: [event] height_mm, base_mm, [tire]"]);
}

#[test]
fn a_missing_key_is_located_at_its_table() {
    let m = err("[tire]\n\n[[events]]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\n");
    assert_has(
        &m,
        &[
            "x.toml:3:",
            "[[events]] #1 \"event 1\": [event] floor_mm",
            "must be given",
        ],
    );
    let m = err("[tire]\n\n[event]\nroad = \"pothole\"\ndepth_mm = 30\nramp_mm = 60\n");
    assert_has(&m, &["x.toml:3:", "[event] floor_mm", "must be given"]);
}

#[test]
fn an_automatic_name_that_collides_is_located_at_its_event() {
    let m = err("[[events]]\nname = \"event 2\"\n\n[[events]]\nspeed_km_h = 30\n");
    assert_has(
        &m,
        &[
            "x.toml:4:",
            "[[events]] #2 \"event 2\": name",
            "must differ",
        ],
    );
}

#[test]
fn a_step_that_the_model_refuses_is_located_in_the_event_and_in_event() {
    let m = err("[[events]]\nname = \"coarse\"\nstep_s = 0.01\n");
    assert_has(
        &m,
        &[
            "x.toml:3:1: [[events]] #1 \"coarse\": [event] step_s",
            "RK4 is unstable",
        ],
    );
    let m = err("[design]\n\n[event]\nstep_s = 0.01\n");
    assert_has(&m, &["x.toml:4:1: [event] step_s", "RK4 is unstable"]);
    // Another road's model error names the road's keys.
    let m = err(
        "[[events]]\nname = \"walls\"\nroad = \"profile\"\npoints_mm = [[0, 0], [1, 0.5], [300, 0]]\n",
    );
    assert_has(
        &m,
        &["x.toml:3:1: [[events]] #1 \"walls\": [event] road, points_mm"],
    );
}
