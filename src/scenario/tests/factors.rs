//! `[[factors]]` (MODEL.md 2.1, 1.4): fields, names, bounds, scales, and every bad entry.

use super::super::*;
use super::{err, ok};
use crate::model::params::Scale;
use crate::model::params::{MM, Params};

fn one(text: &str) -> crate::model::params::Factor {
    let s = ok(text);
    assert_eq!(s.params.design.factors.len(), 1, "{text}");
    s.params.design.factors[0].clone()
}

#[test]
fn without_factors_the_design_is_k_and_the_file_is_as_it_was() {
    assert!(ok("").params.design.factors.is_empty());
    assert!(!to_toml(&Scenario::default()).contains("factors"));
}

#[test]
fn a_joint_coordinate_is_an_offset_in_mm_with_a_derived_name() {
    let f = one("[[factors]]\nfield = \"vehicle.a4_mm.y\"\nlo = -5\nhi = 5\n");
    assert_eq!((f.name.as_str(), f.unit, f.baseline), ("a4_y", "mm", 0.0));
    assert_eq!(f.scale, Scale::Linear);
    let mut p = Params::default();
    f.apply(&mut p, 2.0).unwrap();
    assert_eq!(
        p.vehicle.body_points[3][1],
        Params::default().vehicle.body_points[3][1] + 2.0 * MM
    );
}

#[test]
fn names_of_other_fields_drop_the_unit_and_index_a_rod() {
    let cases = [
        ("vehicle.sprung_mass_kg", "sprung_mass", 450.0),
        ("vehicle.rod_masses_kg[3]", "rod_masses_3", 1.8),
        (
            "vehicle.carrier_inertia_kg_m2.xz",
            "carrier_inertia_xz",
            0.015,
        ),
        (
            "module.damper_extension.low_n_s_per_m",
            "damper_extension_low",
            3500.0,
        ),
        ("tire.vertical_rate_n_per_mm", "vertical_rate", 280.0),
        ("bushings.loss_factor_s", "loss_factor", 5e-4),
        ("bushings.loss_factor_s[2]", "loss_factor_2", 5e-4),
    ];
    for (field, name, base) in cases {
        let (lo, hi) = (base * 0.5, base * 2.0);
        let f = one(&format!(
            "[[factors]]\nfield = {field:?}\nlo = {lo:?}\nhi = {hi:?}\nscale = \"log\"\n"
        ));
        assert_eq!(f.name, name, "{field}");
        assert_eq!(f.baseline, base, "{field}");
        assert_eq!(f.scale, Scale::Log);
    }
}

#[test]
fn factors_round_trip_through_the_written_file() {
    let s = ok(
        "[bushings]\nprogression_mm = 2.0\n\n[[factors]]\nfield = \"bushings.progression_mm[4]\"\nlo = 0.5\nhi = 20\nscale = \"log\"\n\n[[factors]]\nname = \"mass\"\nfield = \"vehicle.sprung_mass_kg\"\nlo = 400\nhi = 500\n",
    );
    let written = to_toml(&s);
    assert!(written.contains("[[factors]]"), "{written}");
    assert_eq!(ok(&written), s, "{written}");
    let names: Vec<&str> = s
        .params
        .design
        .factors
        .iter()
        .map(|f| f.name.as_str())
        .collect();
    assert_eq!(names, ["progression_4", "mass"]);
}

#[test]
fn a_per_rod_loss_factor_reads_and_damps_each_rod() {
    let s = ok("[bushings]\nloss_factor_s = [1e-4, 2e-4, 3e-4, 4e-4, 5e-4]\n");
    assert_eq!(
        s.params.bushings.loss_factor,
        [1e-4, 2e-4, 3e-4, 4e-4, 5e-4]
    );
    assert_eq!(ok(&to_toml(&s)), s);
    // One value is every rod's, written as one.
    let one = ok("[bushings]\nloss_factor_s = 5e-4\n");
    assert_eq!(one, Scenario::default());
    assert!(to_toml(&one).contains("\nloss_factor_s = 0.0005 "));
}

#[test]
fn every_bad_entry_names_file_line_field_and_rule() {
    let table = |body: &str| format!("[[factors]]\n{body}\n");
    let cases = [
        ("field = \"event.speed_km_h\"\nlo = 1\nhi = 2", "not one"),
        (
            "field = \"vehicle.a9_mm.y\"\nlo = 1\nhi = 2",
            "has no field `a9_mm.y`",
        ),
        ("field = \"tire.ray_count\"\nlo = 1\nhi = 2", "not one"),
        ("field = \"kc.load_kn\"\nlo = 1\nhi = 2", "not one"),
        (
            "field = \"vehicle.a4_mm\"\nlo = -1\nhi = 1",
            "one coordinate",
        ),
        (
            "field = \"vehicle.rod_masses_kg\"\nlo = 1\nhi = 2",
            "differ: name one rod",
        ),
        (
            "field = \"vehicle.rod_masses_kg[6]\"\nlo = 1\nhi = 2",
            "not a rod",
        ),
        (
            "field = \"vehicle.sprung_mass_kg\"\nlo = 500\nhi = 400",
            "lo < hi",
        ),
        (
            "field = \"vehicle.sprung_mass_kg\"\nlo = 460\nhi = 500",
            "inside the bounds",
        ),
        (
            "field = \"vehicle.a4_mm.y\"\nlo = -1\nhi = 1\nscale = \"log\"",
            "positive bounds",
        ),
        (
            "field = \"vehicle.a4_mm.y\"\nlo = -1\nhi = 1\nscale = \"cubic\"",
            "\"linear\" or \"log\"",
        ),
        (
            "field = \"bushings.progression_mm[2]\"\nlo = 1\nhi = 3",
            "not in the file",
        ),
        ("field = \"vehicle.sprung_mass_kg\"\nlo = 400", "missing"),
        ("lo = 1\nhi = 2", "names its field"),
        (
            "field = \"vehicle.sprung_mass_kg\"\nlo = 400\nhi = 500\nstep = 1",
            "unknown field `step`",
        ),
        (
            "field = \"vehicle.sprung_mass_kg\"\nname = \"k3\"\nlo = 400\nhi = 500",
            "rods' stiffnesses",
        ),
        (
            "field = \"vehicle.sprung_mass_kg\"\nname = \"a b\"\nlo = 400\nhi = 500",
            "letters, digits",
        ),
        (
            "field = \"vehicle.sprung_mass_kg\"\nlo = nan\nhi = 500",
            "finite",
        ),
    ];
    for (body, rule) in cases {
        let e = err(&table(body));
        assert!(e.contains("x.toml:") && e.contains(rule), "{body}:\n{e}");
        assert!(e.contains("[[factors]]"), "{body}:\n{e}");
    }
    let twice = "[[factors]]\nfield = \"vehicle.sprung_mass_kg\"\nlo = 400\nhi = 500\n[[factors]]\nfield = \"vehicle.sprung_mass_kg\"\nname = \"m\"\nlo = 400\nhi = 500\n";
    assert!(
        err(twice).contains("named by another factor"),
        "{}",
        err(twice)
    );
    // Rod 3's ends are 246 mm apart, mostly along y and x: offsets of 300 mm on each axis
    // of its carrier joint can put them together.
    let apart: String = ["x", "y", "z"]
        .map(|a| format!("[[factors]]\nfield = \"vehicle.b3_mm.{a}\"\nlo = -300\nhi = 300\n"))
        .concat();
    assert!(
        err(&apart).contains("rod 3's two ends together"),
        "{}",
        err(&apart)
    );
    let many: String = (0..65)
        .map(|i| format!("[[factors]]\nname = \"m{i}\"\nfield = \"vehicle.sprung_mass_kg\"\nlo = 400\nhi = 500\n"))
        .collect();
    assert!(err(&many).contains("at most 64"), "{}", err(&many));
}
