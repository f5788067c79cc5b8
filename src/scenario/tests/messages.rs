//! What messages echo (issue 27, 7): at most about 80 characters of a value, numbers in
//! their shortest form, a rule of its own for a road's points, and the shares' bounds.

use super::{assert_has, err, ok};

#[test]
fn a_long_value_is_echoed_in_part() {
    let mut points: Vec<String> = (0..100_000).map(|i| format!("[{i}, 0]")).collect();
    points[50_000] = "[50000, 20000]".into();
    let text = format!(
        "[event]\nroad = \"profile\"\npoints_mm = [{}]\n",
        points.join(", ")
    );
    let m = err(&text);
    assert!(
        m.len() < 600,
        "{} characters: {}",
        m.len(),
        &m[..600.min(m.len())]
    );
    assert_has(
        &m,
        &[
            "x.toml:3:1: [event] points_mm = [[0.0, 0.0], [1.0, 0.0]",
            "more characters)",
            "a road profile reaches at most 10 m from its start",
        ],
    );
    let long = "x".repeat(10_000);
    let m = err(&format!("[event]\nspeed_km_h = \"{long}\"\n"));
    assert!(m.len() < 400, "{m}");
}

#[test]
fn numbers_are_echoed_in_their_shortest_form() {
    let m = err("[event]\nduration_s = 1e300\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [event] duration_s, step_s = 1e300, 0.0001",
            "1e304 steps",
        ],
    );
    assert!(m.len() < 400, "{m}");
    let m = err("[event]\nroad = \"profile\"\npoints_mm = [[0, 0], [1e4, 0], [5e3, 0]]\n");
    assert_has(&m, &["vertex 3 at s = 5000.0 mm does not lie past"]);
    let m = err("[[events]]\nname = \"a\"\nshare = 1e308\n");
    assert_has(
        &m,
        &["x.toml:3:9: [[events]] #1 \"a\": share = 1e308: must be in [0.000001, 1000000]"],
    );
}

#[test]
fn shares_lie_within_a_million_either_way() {
    for share in ["1e308", "5e-324", "1e-7", "1.1e6", "0", "-1", "nan", "inf"] {
        let m = err(&format!(
            "[[events]]\nname = \"a\"\nshare = {share}\n[[events]]\nname = \"b\"\n"
        ));
        assert_has(
            &m,
            &["x.toml:3:9: [[events]] #1 \"a\": share = ", "must be"],
        );
        if !share.contains('n') {
            assert_has(
                &m,
                &["must be in [0.000001, 1000000] (its weight in the mean"],
            );
        }
    }
    let s = ok("[[events]]\nname = \"a\"\nshare = 1e6\n[[events]]\nname = \"b\"\nshare = 1e-6\n");
    assert_eq!((s.events[0].share, s.events[1].share), (1e6, 1e-6));
}
