//! `silentblock kc`: the K&C table of one design.

use serde_json::json;

use super::{CliError, Inputs, deg};
use crate::model::Design;
use crate::model::kc::{self, CriterionResult};

pub(super) fn run(inputs: &Inputs, design: &Design) -> Result<(), CliError> {
    let r = kc::evaluate(&inputs.model, design);
    let rows = [
        ("r1", "braking compliance steer (eps_z, M1)", &r.r1),
        ("r2", "driving compliance steer (eps_z, M2)", &r.r2),
        ("r3", "lateral compliance steer (eps_z, M3)", &r.r3),
        ("r5", "lateral compliance camber (eps_x, M3)", &r.r5),
    ];
    let lc = r.longitudinal_compliance * 1e6;
    if inputs.json {
        let crit = |c: &CriterionResult| {
            json!({
                "response_deg": c.response.to_degrees(),
                "range_deg": [c.range[0].to_degrees(), c.range[1].to_degrees()],
                "in_range": c.in_range,
                "residual": c.residual,
            })
        };
        let criteria: serde_json::Map<String, serde_json::Value> = rows
            .iter()
            .map(|(k, _, c)| (k.to_string(), crit(c)))
            .collect();
        inputs.print_json(&json!({
            "design_kN_per_mm": design.kn_per_mm(),
            "criteria": criteria,
            "longitudinal_compliance_mm_per_kN": lc,
        }));
        return Ok(());
    }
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
    println!("longitudinal compliance q_x/f_x (M2): {lc:.4} mm/kN");
    Ok(())
}
