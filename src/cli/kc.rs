//! `silentblock kc`: the K&C table of one design, and optionally its chart (with C0 and a
//! second design).

use std::path::PathBuf;

use clap::Args;

use super::compare::{CompareArg, Named, plot_files, primary};
use super::{CliError, Inputs, deg};
use crate::backend::Precision;
use crate::model::objectives::CriterionId;
use crate::model::params::KcSpec;
use crate::model::{Design, kc};
use crate::report::plot::{KcCriterion, KcDesign, plot_kc};
use crate::run::row::{CriteriaRow, ResultRow, Source};

/// `kc`'s chart.
#[derive(Args, Debug, Clone)]
pub struct ChartArg {
    /// Chart the responses against the recommended ranges, C0's, the design's (--k) and
    /// --compare's: a .png or .svg file, a directory (kc.png and kc.svg in it) or a prefix
    /// (PREFIX.png and PREFIX.svg).
    #[arg(long, value_name = "FILE.png|FILE.svg|DIR|PREFIX")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub compare: CompareArg,
}

/// The K&C row of `design`, from the f64 solver.
fn row_of(inputs: &Inputs, design: &Design) -> Result<ResultRow, CliError> {
    let car = super::car(&inputs.model, design)?;
    let r = kc::KcResult {
        brake: crate::model::brake::asked(&car, design),
        ..kc::evaluate(&car, design)
    };
    let solver = if inputs.model.progressive() {
        "cpu (f64 Newton at the load)"
    } else {
        "cpu (f64 Cholesky)"
    };
    let source = Source {
        backend: solver.into(),
        precision: Precision::F64,
    };
    Ok(ResultRow::kc_only(
        0,
        design,
        &r,
        &inputs.model.params.design,
        &source,
    ))
}

pub(super) fn run(inputs: &Inputs, design: &Design, chart: &ChartArg) -> Result<(), CliError> {
    // Reject a bad plot path or a bad second design before any work.
    let plots = match &chart.plot {
        Some(p) => plot_files(p, "kc")?,
        None => Vec::new(),
    };
    let other = chart.compare.resolve(inputs)?;
    if other.is_some() && plots.is_empty() {
        return Err(CliError::Input(
            "--compare draws a second design on the chart: give --plot too".into(),
        ));
    }
    let row = row_of(inputs, design)?;
    if !plots.is_empty() {
        let baseline = Design::baseline(&inputs.model.params.design);
        let mut designs = vec![primary(inputs, &baseline)];
        if *design != baseline {
            designs.push(primary(inputs, design));
        }
        designs.extend(other);
        for p in &plots {
            draw(inputs, &designs, p)?;
        }
    }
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
    super::print_factors(inputs, design);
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

/// Criterion `id`'s target, deg (NaN for one without a K&C range).
fn target_deg(spec: &KcSpec, id: CriterionId) -> f64 {
    match id {
        CriterionId::R1 => spec.r1.target.to_degrees(),
        CriterionId::R2 => spec.r2.target.to_degrees(),
        CriterionId::R3 => spec.r3.target.to_degrees(),
        CriterionId::R5 => spec.r5.target.to_degrees(),
        _ => f64::NAN,
    }
}

/// The K&C chart of `designs` at `path`.
fn draw(inputs: &Inputs, designs: &[Named], path: &std::path::Path) -> Result<(), CliError> {
    let rows: Vec<ResultRow> = designs
        .iter()
        .map(|d| row_of(inputs, &d.design))
        .collect::<Result<_, _>>()?;
    let spec = &inputs.model.params.kc;
    let criteria: Vec<KcCriterion> = CriteriaRow::criteria()
        .map(|id| {
            let c = rows[0].criteria.get(id).expect("a K&C criterion");
            KcCriterion {
                name: id.name().into(),
                describe: id.describe().into(),
                range_deg: c.range_deg,
                target_deg: target_deg(spec, id),
            }
        })
        .collect();
    let charted: Vec<KcDesign> = designs
        .iter()
        .zip(&rows)
        .map(|(d, row)| KcDesign {
            label: d.label.clone(),
            response_deg: CriteriaRow::criteria()
                .map(|id| row.criteria.get(id).expect("a K&C criterion").response_deg)
                .collect(),
            compliance_mm_per_kn: row.longitudinal_compliance_mm_per_kn,
        })
        .collect();
    let title = format!(
        "K&C responses per {} kN load against the recommended ranges",
        spec.load / 1e3
    );
    plot_kc(path, &criteria, &charted, &title)
        .map_err(|e| CliError::Failed(format!("--plot: {e}")))?;
    eprintln!("plot: {}", path.display());
    Ok(())
}
