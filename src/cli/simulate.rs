//! `silentblock simulate`: one bump event (or each of the file's `[[events]]`), its outputs,
//! and optionally its trace and plot.

use std::path::Path;

use super::compare::{CompareArg, Named, plot_files, primary};
use super::{CliError, Inputs, open_backend};
use crate::backend::{BackendChoice, NoProgress};
use crate::model::event::simulate_traced;
use crate::model::{Design, EventOutputs, Model, Outcome};
use crate::report::{plot, trace};
use crate::run::row::{ResultRow, Source};

/// What `simulate` draws besides its table: the trace, the plot, a second design on it.
pub(super) struct Drawn<'a> {
    pub trace: Option<&'a Path>,
    pub plot: Option<&'a Path>,
    pub compare: &'a CompareArg,
}

pub(super) fn run(
    inputs: &Inputs,
    design: &Design,
    choice: BackendChoice,
    drawn: &Drawn,
    event: Option<&str>,
) -> Result<(), CliError> {
    let (trace_path, plot_path) = (drawn.trace, drawn.plot);
    // Reject a bad plot path or a bad second design before any work.
    let plots = match plot_path {
        Some(p) => plot_files(p, "simulate")?,
        None => Vec::new(),
    };
    let other = drawn.compare.resolve(inputs)?;
    if other.is_some() && plot_path.is_none() {
        return Err(CliError::Input(
            "--compare draws a second design on the plot: give --plot too".into(),
        ));
    }
    let chosen = events(inputs, event)?;
    if (trace_path.is_some() || plot_path.is_some()) && chosen.len() > 1 {
        return Err(CliError::Input(format!(
            "--trace and --plot draw one event: name it with --event (the file lists {})",
            names(inputs)
        )));
    }
    let mut backend = open_backend(choice)?;
    if !inputs.json {
        let k = design.kn_per_mm().map(|v| format!("{v:.3}")).join(", ");
        println!("design k = [{k}] kN/mm");
        super::print_factors(inputs, design);
    }
    let mut rows = Vec::new();
    for (index, name, model) in chosen {
        let eval = backend
            .evaluate(model, std::slice::from_ref(design), &NoProgress)
            .map_err(|e| CliError::Failed(e.to_string()))?
            .remove(0);
        if let Some(p) = trace_path {
            write_trace(&*super::car(model, design)?, design, p)?;
        }
        let label = event_label(name, model);
        for p in &plots {
            match &other {
                None => plot_one(
                    &*super::car(model, design)?,
                    design,
                    &eval.dynamic,
                    &label,
                    p,
                )?,
                Some(o) => plot_two(model, &[primary(inputs, design), o.clone()], &label, p)?,
            }
        }
        if inputs.json {
            let source = Source::of(&*backend);
            let mut row = ResultRow::new(0, &eval, &model.params.design, &source).to_json();
            if let (Some(name), Some(map)) = (name, row.as_object_mut()) {
                map.insert("event".into(), index.into());
                map.insert("event_name".into(), name.into());
            }
            rows.push(row);
            continue;
        }
        if let Some(name) = name {
            println!("\nevent {index} {name:?}");
        }
        match eval.dynamic.outputs() {
            Some(o) => {
                println!("status: ok");
                print_table(o);
            }
            None => {
                let d = eval.dynamic.divergence().expect("not ok: diverged");
                println!("status: diverged at step {} ({})", d.step, d.describe());
            }
        }
    }
    if inputs.json {
        inputs.print_json(&json_of(rows));
    }
    Ok(())
}

/// The one JSON object of `simulate --json`: the event's row, or with several events
/// `{"events": [row, ..]}`, one row per event in file order.
fn json_of(mut rows: Vec<serde_json::Value>) -> serde_json::Value {
    if rows.len() == 1 {
        rows.remove(0)
    } else {
        serde_json::json!({ "events": rows })
    }
}

/// An event to run: its index and name in the file's `[[events]]` (no name where it lists
/// none) and its model.
type Chosen<'a> = (usize, Option<&'a str>, &'a Model);

/// The events to run, each with its index and name in the file's `[[events]]` (none where
/// it lists none) and its model: every listed event, or the one `--event` names.
fn events<'a>(inputs: &'a Inputs, event: Option<&str>) -> Result<Vec<Chosen<'a>>, CliError> {
    if inputs.events.is_empty() {
        if let Some(name) = event {
            return Err(CliError::Input(format!(
                "--event {name:?}: the scenario lists no [[events]]"
            )));
        }
        return Ok(vec![(0, None, &inputs.model)]);
    }
    let all = inputs
        .events
        .iter()
        .enumerate()
        .map(|(i, e)| (i, Some(e.name.as_str()), &e.model));
    match event {
        None => Ok(all.collect()),
        Some(name) => all
            .into_iter()
            .find(|e| e.1 == Some(name))
            .map(|e| vec![e])
            .ok_or_else(|| {
                CliError::Input(format!(
                    "--event {name:?}: no such event; the file lists {}",
                    names(inputs)
                ))
            }),
    }
}

/// The names of the file's events, quoted.
fn names(inputs: &Inputs) -> String {
    let names: Vec<String> = inputs
        .events
        .iter()
        .map(|e| format!("{:?}", e.name))
        .collect();
    names.join(", ")
}

/// The trace of one event, from the f64 CPU reference whatever the backend.
fn write_trace(model: &Model, design: &Design, p: &Path) -> Result<(), CliError> {
    let (_, tr) = simulate_traced(model, design, 1);
    trace::write_trace_csv(p, &tr)
        .map_err(|e| CliError::Failed(format!("--trace {}: {e}", p.display())))?;
    eprintln!("trace (CPU f64 reference): {}", p.display());
    Ok(())
}

/// An event as a figure's title names it: its name in the file's `[[events]]` (where it
/// lists several), its road and its speed.
fn event_label(name: Option<&str>, model: &Model) -> String {
    let ev = &model.params.event;
    let road = format!("{} road at {:.0} km/h", ev.road.name(), ev.speed * 3.6);
    match name {
        Some(name) => format!("event {name:?} ({road})"),
        None => road,
    }
}

/// r4 of an outcome as a figure prints it.
fn r4_text(out: &Outcome) -> String {
    out.outputs()
        .map_or("diverged".into(), |o| format!("{:.4} (m/s²)²", o.r4))
}

/// The plot of one design on one event, from the f64 CPU reference; `out` is the backend's
/// outcome, whose r4 the title gives.
fn plot_one(
    model: &Model,
    design: &Design,
    out: &Outcome,
    event: &str,
    p: &Path,
) -> Result<(), CliError> {
    let (_, tr) = simulate_traced(model, design, 1);
    let k = design.kn_per_mm().map(|v| format!("{v:.2}")).join(", ");
    let title = format!("{event}, k = [{k}] kN/mm, r4 = {}", r4_text(out));
    plot::plot_event(p, &tr, &title).map_err(|e| CliError::Failed(format!("--plot: {e}")))?;
    eprintln!("plot: {}", p.display());
    Ok(())
}

/// The designs' traces on one event overlaid, with the road and the module's gaps.
fn plot_two(model: &Model, designs: &[Named], event: &str, p: &Path) -> Result<(), CliError> {
    let traced: Vec<_> = designs
        .iter()
        .map(|d| simulate_traced(model, &d.design, 1))
        .collect();
    let runs: Vec<plot::Run> = designs
        .iter()
        .zip(&traced)
        .map(|(d, (out, tr))| plot::Run {
            label: format!("{}, r4 = {}", d.label, r4_text(out)),
            trace: tr,
        })
        .collect();
    let md = &model.params.module;
    let gaps = plot::Gaps {
        bumper: md.bumper_gap,
        rebound: md.rebound_gap,
    };
    let names: Vec<&str> = designs.iter().map(|d| d.label.as_str()).collect();
    let title = format!("{event}: {}", names.join(" against "));
    plot::plot_overlay(p, &runs, gaps, &title)
        .map_err(|e| CliError::Failed(format!("--plot: {e}")))?;
    eprintln!("plot: {}", p.display());
    Ok(())
}

fn print_table(o: &EventOutputs) {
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
    println!(
        "peak |e_i| rods 1..5            {} mm",
        o.rod_peak_deflection
            .map(|e| format!("{:.3}", e * 1e3))
            .join(", ")
    );
}
