//! `silentblock modes`: modes of the linearized bump-event model at the design state.

use serde_json::json;

use super::{CliError, Inputs};
use crate::model::Design;
use crate::model::modes::{self, ENERGY_PARTS};

pub(super) fn run(inputs: &Inputs, design: &Design) -> Result<(), CliError> {
    let car = super::car(&inputs.model, design)?;
    let m = modes::analyse(&car, design).map_err(|e| CliError::Failed(e.to_string()))?;
    if inputs.json {
        let osc: Vec<_> = m
            .oscillatory
            .iter()
            .map(|x| {
                let energy: serde_json::Map<String, serde_json::Value> = ENERGY_PARTS
                    .iter()
                    .zip(x.energy)
                    .map(|((k, _), e)| (k.to_string(), json!(e)))
                    .collect();
                json!({
                    "label": x.label,
                    "frequency_hz": x.frequency_hz,
                    "damping_ratio": x.damping_ratio,
                    "kinetic_energy_share": energy,
                })
            })
            .collect();
        let real: Vec<_> = m
            .real
            .iter()
            .map(|x| json!({"label": x.label, "eigenvalue_per_s": x.eigenvalue.re}))
            .collect();
        inputs.print_json(&json!({
            "design_kN_per_mm": design.kn_per_mm(),
            "modes": osc,
            "real_modes": real,
        }));
        return Ok(());
    }
    println!(
        "{:<30} {:>10} {:>8}   kinetic energy (largest shares)",
        "mode", "f_d (Hz)", "zeta"
    );
    for x in &m.oscillatory {
        let mut parts: Vec<(usize, f64)> = x.energy.iter().copied().enumerate().collect();
        parts.sort_by(|a, b| b.1.total_cmp(&a.1));
        let top: Vec<String> = parts
            .iter()
            .take(3)
            .filter(|(_, e)| *e >= 0.05)
            .map(|(i, e)| format!("{} {:.0}%", ENERGY_PARTS[*i].0, e * 100.0))
            .collect();
        println!(
            "{:<30} {:>10.3} {:>8.4}   {}",
            x.label,
            x.frequency_hz,
            x.damping_ratio,
            top.join(", ")
        );
    }
    for x in &m.real {
        println!(
            "{:<30} real eigenvalue {:+.4e} 1/s",
            x.label, x.eigenvalue.re
        );
    }
    Ok(())
}
