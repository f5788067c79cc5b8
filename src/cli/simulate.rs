//! `silentblock simulate`: one bump event, its outputs, and optionally its trace and plot.

use std::path::Path;

use serde_json::json;

use super::{CliError, Inputs, open_backend};
use crate::backend::{BackendChoice, NoProgress};
use crate::model::dynamics::simulate_traced;
use crate::model::{Design, Outcome, Status};
use crate::report::{plot, trace};

pub(super) fn run(
    inputs: &Inputs,
    design: &Design,
    choice: BackendChoice,
    trace_path: Option<&Path>,
    plot_path: Option<&Path>,
) -> Result<(), CliError> {
    // Reject a bad plot extension before any work.
    if let Some(p) = plot_path {
        plot::check_extension(p).map_err(|e| CliError::Input(format!("--plot: {e}")))?;
    }
    let model = &inputs.model;
    let mut backend = open_backend(choice)?;
    let device = backend.describe();
    let eval = backend
        .evaluate(model, std::slice::from_ref(design), &NoProgress)
        .map_err(|e| CliError::Failed(e.to_string()))?
        .remove(0);
    let out = eval.dynamic;
    if trace_path.is_some() || plot_path.is_some() {
        // Traces come from the f64 CPU reference whatever the backend.
        let (_, tr) = simulate_traced(model, design, 1);
        if let Some(p) = trace_path {
            trace::write_trace_csv(p, &tr)
                .map_err(|e| CliError::Failed(format!("--trace {}: {e}", p.display())))?;
            eprintln!("trace (CPU f64 reference): {}", p.display());
        }
        if let Some(p) = plot_path {
            let k = design.kn_per_mm().map(|v| format!("{v:.2}")).join(", ");
            let title = format!("bump event, k = [{k}] kN/mm, r4 = {:.4} (m/s²)²", out.r4);
            plot::plot_event(p, &tr, &title)
                .map_err(|e| CliError::Failed(format!("--plot: {e}")))?;
            eprintln!("plot: {}", p.display());
        }
    }
    if inputs.json {
        inputs.print_json(&outcome_json(design, &out, &device));
    } else {
        print_table(design, &out);
    }
    Ok(())
}

/// The outputs of one event as JSON, units in the names.
pub(crate) fn outcome_json(design: &Design, o: &Outcome, device: &str) -> serde_json::Value {
    let step = match o.status {
        Status::Diverged { step } => Some(step),
        Status::Ok => None,
    };
    json!({
        "design_kN_per_mm": design.kn_per_mm(),
        "backend": device,
        "status": o.status.word(),
        "diverged_at_step": step,
        "r4": o.r4,
        "var_a_z_m2_per_s4": o.var_a_z,
        "peak_abs_a_x_m_per_s2": o.peak_abs_a_x,
        "tire_fz_min_N": o.tire_fz_min,
        "tire_fz_max_N": o.tire_fz_max,
        "tire_fz_std_N": o.tire_fz_std,
        "module_extension_min_mm": o.module_ext_min * 1e3,
        "module_extension_max_mm": o.module_ext_max * 1e3,
        "bumper_engaged": o.bumper_engaged,
        "rebound_engaged": o.rebound_engaged,
        "rod_peak_tension_N": o.rod_peak_tension,
    })
}

fn print_table(design: &Design, o: &Outcome) {
    let k = design.kn_per_mm().map(|v| format!("{v:.3}")).join(", ");
    println!("design k = [{k}] kN/mm");
    match o.status {
        Status::Ok => println!("status: ok"),
        Status::Diverged { step } => {
            println!("status: diverged at step {step}");
            return;
        }
    }
    println!("r4 = var(a_x)                   {:>12.6} (m/s^2)^2", o.r4);
    println!(
        "var(a_z)                        {:>12.6} (m/s^2)^2",
        o.var_a_z
    );
    println!(
        "peak |a_x|                      {:>12.4} m/s^2",
        o.peak_abs_a_x
    );
    println!(
        "tire vertical force             {:>12.1} .. {:.1} N (std {:.1} N)",
        o.tire_fz_min, o.tire_fz_max, o.tire_fz_std
    );
    println!(
        "module extension                {:>12.2} .. {:.2} mm",
        o.module_ext_min * 1e3,
        o.module_ext_max * 1e3
    );
    println!(
        "jounce bumper / rebound spring  {:>12} / {}",
        if o.bumper_engaged { "engaged" } else { "free" },
        if o.rebound_engaged { "engaged" } else { "free" }
    );
    println!(
        "peak |T_i| rods 1..5            {} N",
        o.rod_peak_tension.map(|t| format!("{t:.0}")).join(", ")
    );
}
