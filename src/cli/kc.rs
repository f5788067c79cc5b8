//! `silentblock kc`: the K&C table of one design.

use super::{CliError, Inputs, deg};
use crate::backend::Precision;
use crate::model::Design;
use crate::model::kc;
use crate::run::row::{CriteriaRow, ResultRow, Source};

pub(super) fn run(inputs: &Inputs, design: &Design) -> Result<(), CliError> {
    let r = kc::evaluate(&inputs.model, design);
    let solver = if inputs.model.progressive() {
        "cpu (f64 Newton at the load)"
    } else {
        "cpu (f64 Cholesky)"
    };
    let source = Source {
        backend: solver.into(),
        precision: Precision::F64,
    };
    let row = ResultRow::kc_only(0, design, &r, &inputs.model.params.design, &source);
    if inputs.json {
        inputs.print_json(&row.to_json());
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
    for id in CriteriaRow::criteria() {
        let c = row
            .criteria
            .get(id)
            .expect("the row holds each of its criteria");
        println!(
            "{:<3} {:<40} {:>10} {:>20} {:>8} {:>12.4e}",
            id.name(),
            id.describe(),
            deg(c.response_deg),
            format!("{} .. {}", deg(c.range_deg[0]), deg(c.range_deg[1])),
            if c.in_range { "yes" } else { "no" },
            c.residual
        );
    }
    println!(
        "longitudinal compliance q_x/f_x (M2): {:.4} mm/kN",
        row.longitudinal_compliance_mm_per_kn
    );
    if let Some(b) = &row.bushings {
        let p = inputs.model.params.bushings.progression.unwrap_or_default();
        println!("progressive bushings at rest (MODEL.md 1.3; K&C solved at the load):");
        println!(
            "    {:>8} {:>10} {:>14} {:>16}",
            "rod", "delta_p mm", "deflection mm", "tangent kN/mm"
        );
        for (i, dp) in p.iter().enumerate() {
            println!(
                "    {:>8} {:>10.3} {:>14.3} {:>16.3}",
                i + 1,
                dp * 1e3,
                b.bushing_static_deflection_mm[i],
                b.bushing_tangent_kn_per_mm[i]
            );
        }
    }
    Ok(())
}
