//! The scenario format end to end: text in, scenario or error out, and back to text.

use std::path::Path;

use toml::de::DeTable;

use super::fields::{self, Draft};
use super::parse::key_span;
use super::units::Unit;
use super::*;
use crate::model::objectives::CriterionId;
use crate::model::params::{Criterion, KN_PER_MM, MAX_RAYS, MAX_STEPS, N_PER_MM};

pub(super) const PAPER: &str = include_str!("../../sweeps/paper.toml");

/// The message of a text that must be rejected.
pub(super) fn err(text: &str) -> String {
    match parse(text, "x.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

pub(super) fn ok(text: &str) -> Scenario {
    parse(text, "x.toml").unwrap_or_else(|e| panic!("rejected:\n{text}\n{e}"))
}

pub(super) fn assert_has(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(message.contains(part), "`{part}` not in: {message}");
    }
}

mod factors;
mod located;
mod messages;
mod progression;

#[test]
fn paper_is_default() {
    // Bit-exact: every conversion is written as in the Default impls of params.rs.
    assert_eq!(parse(PAPER, "paper.toml").unwrap(), Scenario::default());
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("sweeps/paper.toml");
    assert_eq!(load(&path).unwrap(), Scenario::default());
}

#[test]
fn paper_and_to_toml_hold_every_field() {
    // paper.toml spells the whole case out, and to_toml writes every field of the table but
    // the goals and weights of the criteria beyond MODEL.md 5's, left at their defaults.
    let paper = DeTable::parse(PAPER).unwrap();
    let written = to_toml(&Scenario::default());
    let back = DeTable::parse(&written).unwrap();
    for (s, f) in fields::all() {
        let key = (s.name, f.key);
        if f.omitted(&Draft::default()) {
            assert!(key_span(back.get_ref(), key).is_none(), "{key:?}");
            continue;
        }
        assert!(
            key_span(paper.get_ref(), key).is_some(),
            "{key:?} missing from paper.toml"
        );
        assert!(
            key_span(back.get_ref(), key).is_some(),
            "to_toml leaves out {key:?}:\n{written}"
        );
    }
    // ... and nothing else: paper.toml has no key that the table lacks (it parses), and every
    // key to_toml writes is in paper.toml.
    for (section, table) in back.get_ref().iter() {
        for (key, _) in table.get_ref().as_table().unwrap().iter() {
            assert!(
                paper.get_ref()[section.get_ref().as_ref()]
                    .get_ref()
                    .as_table()
                    .unwrap()
                    .contains_key(key.get_ref().as_ref()),
                "[{}] {} is not in paper.toml",
                section.get_ref(),
                key.get_ref()
            );
        }
    }
}

#[test]
fn empty_is_default() {
    assert_eq!(ok(""), Scenario::default());
    let only_headers = "# nothing\n[vehicle]\n[module]\n[tire]\n[kc]\n[design]\n[objectives]\n";
    assert_eq!(ok(only_headers), Scenario::default());
    validate(&Scenario::default(), "default").unwrap();
}

#[test]
fn round_trip_default() {
    let text = to_toml(&Scenario::default());
    assert_eq!(parse(&text, "out.toml").unwrap(), Scenario::default());
}

#[test]
fn round_trip_overrides() {
    // Awkward user values, read from a file and written back.
    let text = "\
[vehicle]
a1_mm = [-103.25, -490.6000001, 0.1]
bcg_mm = [1e-3, 0.30000000000000004, -7]
rod_masses_kg = [0, 3.3, 1.7, 1, 1]
carrier_inertia_kg_m2 = { xy = -0.02 }
moment_arm_mm = 303.3333333333333
[module]
coil_rate_n_per_mm = 27.7
bumper_k2_n_per_mm2 = 13.37
damper_compression = { knee_m_s = 0.0777 }
[tire]
ray_half_angle_deg = 47.3
ray_count = 61
contact_ramp_mm = 0.7
[event]
speed_km_h = 33.3
step_s = 5e-5
duration_s = 0.35
fillet_radius_mm = 7.77
[kc]
load_kn = 2.5
r1_range_deg = [-0.123, 0.0456]
r3_target_deg = -0.0333
[design]
baseline_kn_per_mm = [0.2, 13.9, 1.11, 7.77, 0.14]
bounds_kn_per_mm = [0.1, 20]
[objectives]
criteria = [\"r4\", \"r1\"]
r4_goal = -0.3333
r1_weight = 0.1
";
    let s = ok(text);
    assert_eq!(s.params.event.steps, 7000);
    assert_eq!(s.params.tire.ray_count, 61);
    assert_eq!(s.objectives.criteria, [CriterionId::R4, CriterionId::R1]);
    let back = to_toml(&s);
    assert_eq!(parse(&back, "out.toml").unwrap(), s, "{back}");
}

#[test]
fn round_trip_values_set_in_code() {
    // A middle of a range that no degree value converts to exactly is left to the default.
    let mut s = Scenario::default();
    let p = &mut s.params;
    p.kc.r2 = Criterion::mid(0.01, 0.17);
    p.module.top_mount_rate = 1234.5 * N_PER_MM;
    p.event.step = 2e-4;
    p.event.steps = 2500;
    p.design.baseline[2] = 2.0 / 3.0 * KN_PER_MM;
    p.tire.contact_ramp = 1.0 / 3.0 * 1e-3;
    s.objectives.goals[3] = 0.1 + 0.2;
    s.objectives.criteria = vec![CriterionId::R5];
    let back = to_toml(&s);
    let mid = s.params.kc.r2.target;
    if Unit::Deg.exact_user_value(mid).is_none() {
        assert!(back.contains("# r2_target_deg"), "{back}");
    }
    assert_eq!(parse(&back, "out.toml").unwrap(), s, "{back}");
}

#[test]
fn override_changes_only_that_field() {
    let s = ok("[module]\ncoil_rate_n_per_mm = 40");
    let mut expected = Scenario::default();
    expected.params.module.coil_rate = 40e3;
    assert_eq!(s, expected);

    let p = ok("[kc]\nr5_range_deg = [-0.4, 0.2]\n").params;
    assert_eq!(p.kc.r5.range, [(-0.4f64).to_radians(), 0.2f64.to_radians()]);
    assert_eq!(
        p.kc.r5.target,
        0.5 * ((-0.4f64).to_radians() + 0.2f64.to_radians())
    );
    assert_eq!(p.kc.r1, Scenario::default().params.kc.r1);
    // A target the file sets is kept, whatever the range.
    let p = ok("[kc]\nr5_target_deg = -0.1\nr5_range_deg = [-0.4, 0.2]\n").params;
    assert_eq!(p.kc.r5.target, (-0.1f64).to_radians());

    let p = ok("[event]\nstep_s = 5e-5\n").params;
    assert_eq!((p.event.step, p.event.steps), (5e-5, 20_000));
    let p = ok("[event]\nduration_s = 0.3\n").params;
    assert_eq!((p.event.step, p.event.steps), (1e-4, 3000));
}

#[test]
fn new_fields_reach_their_targets() {
    let s = ok("[tire]\ncontact_ramp_mm = 2.5\n[event]\nfillet_radius_mm = 0\n");
    assert_eq!(s.params.tire.contact_ramp, 2.5e-3);
    assert_eq!(s.params.event.fillet_radius, 0.0);
    let o =
        ok("[objectives]\ncriteria = [\"r3\", \"r5\"]\nr5_goal = -0.5\nr3_weight = 2\n").objectives;
    assert_eq!(o.criteria, [CriterionId::R3, CriterionId::R5]);
    assert_eq!(o.goals[..5], [0.0, 0.0, 0.0, 0.0, -0.5]);
    assert_eq!(o.weights[..5], [1.0, 1.0, 2.0, 1.0, 1.0]);
}

#[test]
fn inline_tables_may_be_dotted_keys() {
    let a = ok("[module]\ndamper_extension = { knee_m_s = 0.2 }\n");
    let b = ok("[module]\ndamper_extension.knee_m_s = 0.2\n");
    assert_eq!(a, b);
    assert_eq!(a.params.module.damper_extension.knee, 0.2);
    let m = err("[module]\ndamper_extension.knee_m_s = 0\n");
    assert_has(
        &m,
        &[
            "x.toml:2:",
            "[module] damper_extension.knee_m_s = 0.0",
            "[0.001, 10]",
        ],
    );
}

#[test]
fn unknown_field_rejected_with_line() {
    let m = err("[tire]\nray_count = 121\n\n[module]\ncoil_rat_n_per_mm = 40\n");
    assert_has(
        &m,
        &[
            "x.toml:5:1:",
            "unknown field `coil_rat_n_per_mm` in [module]",
            "expected one of `coil_rate_n_per_mm`, `bumper_gap_mm`",
            "`damper_extension`, `damper_compression`",
        ],
    );
    let m = err("[module]\ndamper_extension = { knee_m_s = 0.1, lo = 3 }\n");
    assert_has(
        &m,
        &[
            "x.toml:2:",
            "unknown field `lo` in [module] damper_extension",
            "`knee_m_s`, `low_n_s_per_m`, `high_n_s_per_m`",
        ],
    );
    let m = err("coil_rate_n_per_mm = 40\n");
    assert_has(&m, &["x.toml:1:1:", "`coil_rate_n_per_mm`", "top-level"]);
    // The first unknown key of the text is the one reported, whatever the names' order.
    let m = err("[tire]\nzz = 1\naa = 2\n");
    assert_has(&m, &["x.toml:2:1:", "`zz`"]);
}

#[test]
fn unknown_section_rejected() {
    let m = err("[module]\ncoil_rate_n_per_mm = 40\n[limits]\nextension = 1\n");
    assert_has(
        &m,
        &[
            "x.toml:3:",
            "unknown section [limits]",
            "[vehicle]",
            "[objectives]",
        ],
    );
    let m = err("[vehicle.extra]\nx = 1\n");
    assert_has(&m, &["x.toml:1:", "unknown field `extra` in [vehicle]"]);
    let m = err("[[vehicle]]\nsprung_mass_kg = 1\n");
    assert_has(&m, &["x.toml:1:", "[vehicle]", "expected a table"]);
}

#[test]
fn wrong_type_rejected() {
    let m = err("[tire]\nunloaded_radius_mm = \"316\"\n");
    assert_has(
        &m,
        &[
            "x.toml:2:",
            "[tire] unloaded_radius_mm",
            "invalid type: string",
        ],
    );
    let m = err("[vehicle]\nsprung_mass_kg = 450\na1_mm = [1, 2, 3, 4]\n");
    assert_has(
        &m,
        &[
            "x.toml:3:",
            "[vehicle] a1_mm",
            "invalid length 4",
            "3 numbers",
        ],
    );
    let m = err("[tire]\nray_count = 121.0\n");
    assert_has(
        &m,
        &[
            "x.toml:2:",
            "[tire] ray_count",
            "invalid type: floating point",
        ],
    );
    let m = err("[kc]\nr1_range_deg = [-0.1, \"0\"]\n");
    assert_has(&m, &["x.toml:2:", "[kc] r1_range_deg[1]"]);
    let m = err("vehicle = 3\n");
    assert_has(&m, &["x.toml:1:", "[vehicle]", "expected a table"]);
    let m = err("[module]\ndamper_extension = 3\n");
    assert_has(
        &m,
        &["x.toml:2:", "[module] damper_extension", "expected a table"],
    );
    let m = err("[module\ncoil_rate_n_per_mm = 40\n");
    assert_has(&m, &["x.toml:1:"]);
    let m = err("[event]\nspeed_km_h = 1e400\n");
    assert_has(&m, &["x.toml:2:", "[event] speed_km_h", "64-bit float"]);
    let m = err("[objectives]\ncriteria = \"r1\"\n");
    assert_has(&m, &["[objectives] criteria", "invalid type: string"]);
    let m = err("[objectives]\ncriteria = [\"r1\", 2]\n");
    assert_has(&m, &["[objectives] criteria[1]", "invalid type: integer"]);
    // An integer is a number.
    assert_eq!(ok("[vehicle]\nsprung_mass_kg = 450\n"), Scenario::default());
}

#[test]
fn nan_and_inf_rejected_naming_the_field() {
    let m = err("[tire]\nray_count = 121\nunloaded_radius_mm = nan\n");
    assert_has(
        &m,
        &["x.toml:3:1:", "[tire] unloaded_radius_mm = nan", "finite"],
    );
    let m = err("[vehicle]\nb2_mm = [0, -inf, 0]\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1:",
            "[vehicle] b2_mm = [0.0, -inf, 0.0]",
            "finite",
        ],
    );
    let m = err("[module]\ndamper_extension = { high_n_s_per_m = inf }\n");
    assert_has(
        &m,
        &[
            "x.toml:2:",
            "[module] damper_extension.high_n_s_per_m = inf",
        ],
    );
    let m = err("[event]\nduration_s = nan\n");
    assert_has(&m, &["x.toml:2:1:", "[event] duration_s = nan", "finite"]);
    let m = err("[objectives]\nr2_goal = -inf\n");
    assert_has(
        &m,
        &["x.toml:2:1:", "[objectives] r2_goal = -inf", "finite"],
    );
}

#[test]
fn ray_count_rule() {
    let m = err("[tire]\nray_count = 120\n");
    assert_has(&m, &["x.toml:2:1:", "[tire] ray_count = 120", "odd"]);
    for bad in [1, MAX_RAYS + 2, 0] {
        err(&format!("[tire]\nray_count = {bad}\n"));
    }
    for good in [3, MAX_RAYS] {
        let s = ok(&format!("[tire]\nray_count = {good}\n"));
        assert_eq!(s.params.tire.ray_count, good);
    }
    // A negative count is a violation like any other, not a type error.
    let m = err("[tire]\nray_count = -121\ndamping_s = -1\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [tire] ray_count = -121: must be odd",
            "x.toml:3:1:",
        ],
    );
    let m = err("[tire]\nray_half_angle_deg = 80.5\n");
    assert_has(&m, &["[tire] ray_half_angle_deg = 80.5", "[1, 80]"]);
    // 80 deg is the rule's limit; the paper's bump (flank slope 0.5) then breaks the road's
    // slope rule (|slope| < cot 80 deg = 0.176, MODEL.md 4.7), a lower bump keeps it.
    ok("[tire]\nray_half_angle_deg = 80\n[event]\nbump_height_mm = 15\n");
    let m = err("[tire]\nray_half_angle_deg = 80\n");
    assert_has(
        &m,
        &["segment 1 has slope 0.5000", "cot(ray half angle) = 0.1763"],
    );
}

#[test]
fn duration_not_multiple_of_step_rejected() {
    let m = err("[event]\nstep_s = 1e-4\nduration_s = 1.00005\n");
    assert_has(&m, &["x.toml:3:1:", "duration_s", "step_s", "whole number"]);
    let m = err("[event]\nstep_s = 3e-4\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1:",
            "duration_s",
            "step_s",
            "1.0 (default, not set in the file)",
        ],
    );
    let m = err("[event]\nstep_s = 1e-9\nduration_s = 1\n");
    assert_has(&m, &["steps", "at most"]);
    let m = err("[event]\nstep_s = 0\n");
    assert_has(&m, &["x.toml:2:1:", "[event] step_s = 0.0", "> 0"]);
    // The most steps an event may have is params::MAX_STEPS.
    let max = f64::from(MAX_STEPS);
    let s = ok(&format!(
        "[event]\nstep_s = 1e-6\nduration_s = {:?}\n",
        max * 1e-6
    ));
    assert_eq!(s.params.event.steps, MAX_STEPS);
    err(&format!(
        "[event]\nstep_s = 1e-6\nduration_s = {:?}\n",
        (max + 1.0) * 1e-6
    ));
}

#[test]
fn baseline_out_of_bounds_rejected() {
    let m = err("[design]\nbaseline_kn_per_mm = [5, 8, 20, 3, 1.5]\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1:",
            "[design] baseline_kn_per_mm",
            "k3 = 20.0",
            "[0.14, 14.0]",
        ],
    );
    // Narrower bounds make the default baseline fall outside: located at the bounds, the
    // baseline named as the default.
    let m = err("[design]\nbounds_kn_per_mm = [0.14, 6]\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [design] baseline_kn_per_mm, bounds_kn_per_mm",
            "[5.0, 8.0, 1.5, 3.0, 1.5] (default, not set in the file), [0.14, 6.0]",
            "k2 = 8.0",
        ],
    );
    let m = err("[design]\nbounds_kn_per_mm = [14, 0.14]\n");
    assert_has(&m, &["x.toml:2:1:", "[design] bounds_kn_per_mm", "lo < hi"]);
}

#[test]
fn other_rules() {
    let m = err("[vehicle]\nwheel_mass_kg = 0\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1:",
            "[vehicle] wheel_mass_kg = 0.0",
            "[0.001, 1000]",
        ],
    );
    let m = err("[vehicle]\nrod_masses_kg = [3, 3, -1, 1, 1]\n");
    assert_has(
        &m,
        &[
            "[vehicle] rod_masses_kg",
            "every component must be 0 or in [0.001, 1000]",
        ],
    );
    let m = err("[vehicle]\ncarrier_inertia_kg_m2 = { xy = 1 }\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1:",
            "[vehicle] carrier_inertia_kg_m2 = { xx = 0.25, yy = 0.3",
            "positive definite",
        ],
    );
    let m = err("[vehicle]\nc1_mm = [-96.0, -52.9, 156.5]\n");
    assert_has(&m, &["x.toml:2:1:", "a6_mm, c1_mm", "coincide"]);
    let m = err("[kc]\nr2_range_deg = [0.2, 0.1]\n");
    assert_has(
        &m,
        &["x.toml:2:1:", "[kc] r2_range_deg = [0.2, 0.1]", "lo < hi"],
    );
    let m = err("[module]\ndamper_compression = { knee_m_s = 0 }\n");
    assert_has(
        &m,
        &["x.toml:2:", "[module] damper_compression.knee_m_s = 0.0"],
    );
    // Every violation is listed, one line each.
    let m = err("[tire]\nray_count = 4\ndamping_s = -1\n[kc]\nload_kn = 0\n");
    assert_eq!(m.lines().count(), 3, "{m}");
    assert_has(
        &m,
        &["x.toml:2:1:", "x.toml:3:1:", "x.toml:5:1:", "[kc] load_kn"],
    );
}

#[test]
fn moment_arm_of_negative_zero_rejected() {
    // Found by review: `moment_arm_mm = -0` passed the rule `Finite`, and the spin rate
    // v / r_w = -inf made `silentblock modes` run forever.
    // (TOML's integer -0 is 0, its float -0.0 keeps the sign: v / r_w is inf or -inf.)
    let m = err("[vehicle]\nmoment_arm_mm = -0\n");
    assert_has(&m, &["x.toml:2:1:", "[vehicle] moment_arm_mm = 0.0", "> 0"]);
    let m = err("[vehicle]\nmoment_arm_mm = -0.0\n");
    assert_has(
        &m,
        &["x.toml:2:1:", "[vehicle] moment_arm_mm = -0.0", "> 0"],
    );
    // Nor may a tiny positive one, which spins the wheel at v / r_w = inf.
    for r_w in ["1e-300", "1e-30", "157", "316.1", "400"] {
        let m = err(&format!("[vehicle]\nmoment_arm_mm = {r_w}\n"));
        assert_has(
            &m,
            &[
                "x.toml:2:1:",
                "moment_arm_mm, [tire] unloaded_radius_mm",
                "half",
            ],
        );
    }
    // (5e-324 mm is 0 m.)
    assert_has(
        &err("[vehicle]\nmoment_arm_mm = 5e-324\n"),
        &["= 0.0: must be > 0"],
    );
    ok("[vehicle]\nmoment_arm_mm = 158\n");
    ok("[vehicle]\nmoment_arm_mm = 316\n");
}

#[test]
fn rules_the_physics_needs() {
    for (text, needles) in [
        (
            "[vehicle]\ngravity_m_s2 = 0\n",
            &["gravity_m_s2 = 0.0", "[0.1, 100]"][..],
        ),
        (
            "[vehicle]\ngravity_m_s2 = 1e30\n",
            &["gravity_m_s2 = 1e30", "100"],
        ),
        (
            "[vehicle]\nsprung_mass_kg = 1e30\n",
            &["sprung_mass_kg", "10000"],
        ),
        ("[vehicle]\na3_mm = [1e30, 0, 0]\n", &["a3_mm", "10000"]),
        (
            "[event]\nspeed_km_h = 0\n",
            &["speed_km_h = 0.0", "[0.1, 500]", "must roll"],
        ),
        (
            "[event]\nspeed_km_h = 1e30\n",
            &["speed_km_h = 1e30", "500"],
        ),
        ("[event]\nlead_mm = -1\n", &["lead_mm = -1.0", ">= 0"]),
        (
            "[event]\nbump_base_mm = 0\n",
            &["bump_base_mm = 0.0", "[1, 100000]"],
        ),
        (
            "[event]\nbump_height_mm = 316\n",
            &["bump_height_mm, [tire] unloaded_radius_mm", "wall"],
        ),
        (
            "[tire]\nunloaded_radius_mm = 40\n",
            &[
                "x.toml:2:1:",
                "[event] bump_height_mm, [tire] unloaded_radius_mm = 50.0 (default, not set in the file), 40.0",
            ],
        ),
        (
            "[event]\nfillet_radius_mm = 200\n",
            &["fillet_radius_mm, bump_height_mm, bump_base_mm", "fit"],
        ),
        (
            "[event]\nfillet_radius_mm = -1\n",
            &["fillet_radius_mm = -1.0", ">= 0"],
        ),
        (
            "[event]\nlead_mm = 1e30\n",
            &["lead_mm, speed_km_h, duration_s", "within the event"],
        ),
        ("[event]\nspeed_km_h = 1e-30\n", &["[0.1, 500]"]),
        (
            "[tire]\ncontact_ramp_mm = 0\n",
            &["contact_ramp_mm = 0.0", "[0.001, 100]"],
        ),
        (
            "[tire]\ncalibration_step_mm = 200\n",
            &["calibration_step_mm, unloaded_radius_mm", "third"],
        ),
        (
            "[module]\ndamper_extension = { low_n_s_per_m = 0 }\n",
            &["low_n_s_per_m = 0.0", "[1, 1000000]"],
        ),
        (
            "[design]\nbounds_kn_per_mm = [0.14, 1e30]\n",
            &["bounds_kn_per_mm", "1000"],
        ),
        (
            "[objectives]\nr3_weight = 0\n",
            &["x.toml:2:1: [objectives] r3_weight = 0.0: must be in [0.000001, 1000000]"],
        ),
    ] {
        assert_has(&err(text), needles);
    }
    // Limits are inclusive where a bound is sensible (0 rod mass, sharp corners, no lead)...
    ok("[vehicle]\nrod_masses_kg = [0, 0, 0, 0, 0]\n[event]\nfillet_radius_mm = 0\nlead_mm = 0\n");
    // ... but not for a flat road, whose r4 of 0 the criteria could not be relative to.
    assert_has(
        &err("[event]\nbump_height_mm = 0\n"),
        &[
            "x.toml:2:1: [event] bump_height_mm = 0.0: must be >= 0.01",
            "r4 is 0",
        ],
    );
}

#[test]
fn criteria_must_be_known_distinct_and_some() {
    let m = err("[objectives]\ncriteria = [\"r1\", \"r6\"]\n");
    assert_has(
        &m,
        &[
            "x.toml:2:1: [objectives] criteria = [\"r1\", \"r6\"]",
            "\"r5\"",
        ],
    );
    let m = err("[objectives]\ncriteria = [\"r2\", \"r2\"]\n");
    assert_has(
        &m,
        &["[objectives] criteria = [\"r2\", \"r2\"]", "none twice"],
    );
    let m = err("[objectives]\ncriteria = []\n");
    assert_has(&m, &["[objectives] criteria = []", "at least one"]);
}

#[test]
fn validate_checks_scenarios_built_in_code() {
    let mut s = Scenario::default();
    s.params.event.steps = 0;
    s.params.vehicle.moment_arm = -0.0;
    s.objectives.criteria.clear();
    let e = validate(&s, "code").unwrap_err().to_string();
    assert_eq!(e.lines().count(), 3, "{e}");
    assert_has(
        &e,
        &[
            "code: [vehicle] moment_arm_mm = -0.0",
            "code: [event] duration_s = 0.0",
            "criteria = []",
        ],
    );
    assert!(!e.contains("not set in the file"), "{e}");
    // The draft's duration is steps * step, and back.
    let d = Draft::of(&Scenario::default());
    assert_eq!(d.duration, 1.0);
    assert_eq!(d.into_scenario(), Scenario::default());
}

#[test]
fn load_names_the_path() {
    let m = load(Path::new("no/such/scenario.toml"))
        .unwrap_err()
        .to_string();
    assert_has(&m, &["no/such/scenario.toml", "cannot read"]);
}

#[test]
fn values_no_car_has_are_refused() {
    // Each once passed the rules: a subnormal is > 0, and the physics then divides by it.
    let cases = [
        (
            "[vehicle]\nsprung_mass_kg = 1e-320",
            "sprung_mass_kg",
            "[1, 10000]",
        ),
        (
            "[vehicle]\nwheel_mass_kg = 1e-320",
            "wheel_mass_kg",
            "[0.001, 1000]",
        ),
        (
            "[vehicle]\nrod_masses_kg = [1e-320, 1, 1, 1, 1]",
            "rod_masses_kg",
            "0 or in [0.001, 1000]",
        ),
        ("[kc]\nload_kn = 1e-320", "load_kn", "[0.001, 100]"),
        (
            "[module]\ndamper_extension = { knee_m_s = 1e-320, low_n_s_per_m = 3500.0, high_n_s_per_m = 1200.0 }",
            "knee_m_s",
            "[0.001, 10]",
        ),
        (
            "[module]\ntop_mount_rate_n_per_mm = 1e-320",
            "top_mount_rate_n_per_mm",
            "0 or in [0.001, 1000000]",
        ),
        (
            "[design]\nbounds_kn_per_mm = [1e-320, 14]",
            "bounds_kn_per_mm",
            "[0.001, 1000]",
        ),
        (
            "[objectives]\nr4_weight = 1e-320",
            "r4_weight",
            "[0.000001, 1000000]",
        ),
        ("[objectives]\nr4_goal = -1e300", "r4_goal", "[-1000, 1000]"),
    ];
    for (body, field, rule) in cases {
        let m = err(&format!("{body}\n"));
        assert_has(&m, &["x.toml:", field, rule]);
    }
    // 0 stays the off switch of a spring, and a massless rod stays allowed.
    ok("[module]\nrebound_rate_n_per_mm = 0\n[vehicle]\nrod_masses_kg = [0, 0, 0, 0, 0]\n");
}

#[test]
fn added_criteria_are_chosen_given_goals_and_weights_and_written_back() {
    // comfort, road_holding, compliance and deflection come from the registry alone: their keys are
    // `<id>_goal` and `<id>_weight`, written back only when set.
    let text = "[objectives]\ncriteria = [\"comfort\", \"road_holding\", \"compliance\", \
                \"deflection\"]\ncomfort_goal = -0.2\nroad_holding_weight = 2\n\
                compliance_goal = 0.1\ndeflection_weight = 0.5\n";
    let s = ok(text);
    let o = &s.objectives;
    assert_eq!(
        o.criteria,
        [
            CriterionId::COMFORT,
            CriterionId::ROAD_HOLDING,
            CriterionId::COMPLIANCE,
            CriterionId::DEFLECTION
        ]
    );
    assert_eq!(o.weights[CriterionId::DEFLECTION.index()], 0.5);
    assert_eq!(o.goals[CriterionId::COMFORT.index()], -0.2);
    assert_eq!(o.weights[CriterionId::ROAD_HOLDING.index()], 2.0);
    assert_eq!(o.goals[CriterionId::COMPLIANCE.index()], 0.1);
    let written = to_toml(&s);
    for key in [
        "comfort_goal",
        "road_holding_weight",
        "compliance_goal",
        "deflection_weight",
    ] {
        assert!(
            written.contains(&format!("\n{key} = ")),
            "{key}:\n{written}"
        );
    }
    assert!(!written.contains("comfort_weight"), "{written}");
    assert_eq!(ok(&written), s);
    // The defaults stay MODEL.md 5's r1..r5, and the default file names none of the others.
    assert_eq!(
        Scenario::default().objectives.criteria,
        CriterionId::defaults()
    );
    assert!(!to_toml(&Scenario::default()).contains("comfort"));
    let m = err("[objectives]\ncomfort_weight = 0\n");
    assert!(
        m.contains("[objectives] comfort_weight = 0.0: must be in"),
        "{m}"
    );
}
