//! `[bushings] progression_mm` (MODEL.md 1.3): absent, one number, five, and the bad values.

use super::super::*;
use super::{PAPER, assert_has, err, ok};
use crate::model::params::{DEFAULT_PROGRESSION, MM, RODS};

#[test]
fn progression_absent_is_linear_and_left_out() {
    assert_eq!(ok("").params.bushings.progression, None);
    assert_eq!(
        ok("[bushings]\nloss_factor_s = 5e-4\n")
            .params
            .bushings
            .progression,
        None
    );
    // Linear bushings write no key: every file and fingerprint stays as it was.
    assert!(!to_toml(&Scenario::default()).contains("progression"));
    assert!(!PAPER.contains("\nprogression_mm"));
}

#[test]
fn progression_one_number_is_every_rod_s() {
    let s = ok("[bushings]\nprogression_mm = 2.0\n");
    assert_eq!(
        s.params.bushings.progression,
        Some([DEFAULT_PROGRESSION; RODS])
    );
    assert_eq!(ok("[bushings]\nprogression_mm = 2\n"), s);
    // Five equal values are one number, written as one.
    assert_eq!(ok("[bushings]\nprogression_mm = [2, 2, 2, 2, 2]\n"), s);
    let written = to_toml(&s);
    assert!(written.contains("\nprogression_mm = 2.0 "), "{written}");
    assert_eq!(ok(&written), s, "{written}");
    // Everything else is the default.
    let mut linear = s.clone();
    linear.params.bushings.progression = None;
    assert_eq!(linear, Scenario::default());
    // A huge delta_p, the linear limit, is allowed.
    let s = ok("[bushings]\nprogression_mm = 1e6\n");
    assert_eq!(s.params.bushings.progression, Some([1e6 * MM; RODS]));
    assert_eq!(ok(&to_toml(&s)), s);
}

#[test]
fn progression_per_rod_is_written_back_as_an_array() {
    let s = ok("[bushings]\nprogression_mm = [2.0, 2.0, 3.0, 2.0, 2.0]\n");
    assert_eq!(
        s.params.bushings.progression,
        Some([2.0 * MM, 2.0 * MM, 3.0 * MM, 2.0 * MM, 2.0 * MM])
    );
    let written = to_toml(&s);
    assert!(
        written.contains("\nprogression_mm = [2.0, 2.0, 3.0, 2.0, 2.0] "),
        "{written}"
    );
    assert_eq!(ok(&written), s, "{written}");
    // Awkward values read back bit for bit.
    let s = ok(
        "[bushings]\nprogression_mm = [0.6000000000000001, 5e-1, 2.7, 1e6, 4.000000000000001]\n",
    );
    let back = to_toml(&s);
    assert_eq!(ok(&back), s, "{back}");
    // Set in code, one value or five.
    let mut s = Scenario::default();
    s.params.bushings.progression = Some([1.5 * MM; RODS]);
    assert_eq!(ok(&to_toml(&s)), s);
    s.params.bushings.progression = Some([1.5 * MM, 2.5 * MM, 0.7 * MM, 12.0 * MM, 1.5 * MM]);
    assert_eq!(ok(&to_toml(&s)), s);
    validate(&s, "code").unwrap();
}

#[test]
fn bad_progressions_are_refused_naming_the_field_and_rule() {
    let at_least = "must be >= 0.5 (the tangent is k_i (1 + delta^2 / delta_p^2)";
    for (value, needles) in [
        (
            "0",
            &["x.toml:2:1: [bushings] progression_mm = 0.0: ", at_least][..],
        ),
        ("-0.0", &["[bushings] progression_mm = -0.0: ", at_least]),
        (
            "-1",
            &["x.toml:2:1: [bushings] progression_mm = -1.0: ", at_least],
        ),
        ("1e-320", &["[bushings] progression_mm = ", at_least]),
        // MODEL.md 4.2 (1.4): the floor.
        (
            "0.49",
            &["x.toml:2:1: [bushings] progression_mm = 0.49: ", at_least],
        ),
        (
            "0.001",
            &["x.toml:2:1: [bushings] progression_mm = 0.001: ", at_least],
        ),
        (
            "nan",
            &["x.toml:2:1: [bushings] progression_mm = nan: must be a finite number"],
        ),
        (
            "inf",
            &["[bushings] progression_mm = inf: must be a finite number"],
        ),
        (
            "[2, 2, -1, 2, 2]",
            &[
                "x.toml:2:1: [bushings] progression_mm = [2.0, 2.0, -1.0, 2.0, 2.0]: every component ",
                at_least,
            ],
        ),
        (
            "[2, 2, nan, 2, 2]",
            &[
                "[bushings] progression_mm = [2.0, 2.0, nan, 2.0, 2.0]: every component must be a finite number",
            ],
        ),
        (
            "[1, 2, 3, 4]",
            &[
                "x.toml:2:18: [bushings] progression_mm: invalid length 4, expected one number or an array of 5 numbers",
            ],
        ),
        (
            "[1, 2, 3, 4, 5, 6]",
            &["[bushings] progression_mm: invalid length 6"],
        ),
        ("[]", &["[bushings] progression_mm: invalid length 0"]),
        (
            "\"2\"",
            &[
                "x.toml:2:18: [bushings] progression_mm: invalid type: string \"2\", expected one number or an array of 5 numbers",
            ],
        ),
        (
            "true",
            &["[bushings] progression_mm: invalid type: boolean `true`"],
        ),
        (
            "{ a = 1 }",
            &["[bushings] progression_mm: invalid type: table"],
        ),
        (
            "[2, 2, \"a\", 2, 2]",
            &[
                "x.toml:2:25: [bushings] progression_mm[2]: invalid type: string \"a\", expected a number",
            ],
        ),
        (
            "[2, 2, 2, 2, [2]]",
            &["[bushings] progression_mm[4]: invalid type: array"],
        ),
        (
            "1e400",
            &["[bushings] progression_mm: `1e400` is beyond the range"],
        ),
    ] {
        assert_has(
            &err(&format!("[bushings]\nprogression_mm = {value}\n")),
            needles,
        );
    }
    // A misspelt key is told the field's name.
    assert_has(
        &err("[bushings]\nprogression = 2\n"),
        &[
            "unknown field `progression` in [bushings], expected one of `loss_factor_s`, `progression_mm`",
        ],
    );
    // A scenario built in code is checked by the same rule.
    let mut s = Scenario::default();
    s.params.bushings.progression = Some([2.0 * MM, 2.0 * MM, 0.0, 2.0 * MM, 2.0 * MM]);
    let e = validate(&s, "code").unwrap_err().to_string();
    assert_has(
        &e,
        &[
            "code: [bushings] progression_mm = [2.0, 2.0, 0.0, 2.0, 2.0]: every component",
            at_least,
        ],
    );
}
