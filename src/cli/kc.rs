//! `silentblock kc`: the K&C table of one design.

use super::{CliError, Inputs, deg};
use crate::backend::Precision;
use crate::model::Design;
use crate::model::kc;
use crate::run::row::{ResultRow, Source};

pub(super) fn run(inputs: &Inputs, design: &Design) -> Result<(), CliError> {
    let r = kc::evaluate(&inputs.model, design);
    if inputs.json {
        let source = Source {
            backend: "cpu (f64 Cholesky)".into(),
            precision: Precision::F64,
        };
        let row = ResultRow::kc_only(0, design, &r, &inputs.model.params.design, &source);
        inputs.print_json(&row.to_json());
        return Ok(());
    }
    let rows = [
        ("r1", "braking compliance steer (eps_z, M1)", &r.r1),
        ("r2", "driving compliance steer (eps_z, M2)", &r.r2),
        ("r3", "lateral compliance steer (eps_z, M3)", &r.r3),
        ("r5", "lateral compliance camber (eps_x, M3)", &r.r5),
    ];
    let k = design.kn_per_mm();
    println!(
        "design k = [{}] kN/mm, per {} kN load",
        k.map(|v| format!("{v:.3}")).join(", "),
        inputs.model.params.kc.load / 1e3
    );
    println!(
        "{:<3} {:<40} {:>10} {:>20} {:>8} {:>12}",
        "", "criterion", "resp (deg)", "range (deg)", "in range", "residual"
    );
    for (key, name, c) in rows {
        println!(
            "{:<3} {:<40} {:>10} {:>20} {:>8} {:>12.4e}",
            key,
            name,
            deg(c.response),
            format!("{} .. {}", deg(c.range[0]), deg(c.range[1])),
            if c.in_range { "yes" } else { "no" },
            c.residual
        );
    }
    println!(
        "longitudinal compliance q_x/f_x (M2): {:.4} mm/kN",
        r.longitudinal_compliance * 1e6
    );
    Ok(())
}
