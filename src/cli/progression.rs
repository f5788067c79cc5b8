//! `optimize` on a study with progressive bushings (MODEL.md 1.3): the same problem solved
//! again with linear bushings (the model the paper optimized), into `DIR/linear/`, and both
//! C1s evaluated under both models, each relative to that model's own C0. The answer goes into
//! `_result.json` (`progression`), a table, and `_plots/progression.{png,svg}`.

use std::path::Path;

use serde_json::{Value, json};

use super::CliError;
use crate::backend::Backend;
use crate::files::atomic_write;
use crate::model::Design;
use crate::model::params::{KN_PER_MM, MM};
use crate::run::optimize::{
    self, GenerationRecord, Method, OptimizeFile, Problem, RunOptions, RunResult,
};

/// The designs compared, in order: the study's C1 and the linear model's.
const DESIGNS: [&str; 2] = ["C1 with progression", "C1 of the linear model"];
/// The models, in order: the study's and its linear twin.
const MODELS: [&str; 2] = ["progressive bushings", "linear bushings"];

/// The study of `file` with linear bushings: the same car, events, objectives and method.
fn linear_twin(file: &OptimizeFile) -> OptimizeFile {
    let mut twin = file.clone();
    twin.scenario.params.bushings.progression = None;
    twin.origin = format!("{} (linear bushings)", file.origin);
    twin
}

/// Solves the linear twin of `file` with `method` into `out/linear/` (resumable like any run),
/// evaluates `result`'s C1 and the twin's under both models, and returns the report's
/// `progression` object; draws `_plots/progression.{png,svg}` in `out`.
#[allow(clippy::too_many_arguments)]
pub(super) fn run(
    out: &Path,
    file: &OptimizeFile,
    problem: &Problem,
    method: Method,
    result: &RunResult,
    backend: &mut dyn Backend,
    options: &RunOptions,
    line: &mut dyn FnMut(&GenerationRecord),
) -> Result<Value, CliError> {
    let failed = |e: optimize::OptimizeError| CliError::Failed(e.to_string());
    let twin = linear_twin(file);
    let twin_problem = super::optimize::problem_of(&twin, backend)?;
    let dir = out.join("linear");
    eprintln!(
        "the same problem with linear bushings (the model without progression), into {}",
        dir.display()
    );
    let twin_options = RunOptions {
        out: dir.clone(),
        ..options.clone()
    };
    let twin_result = optimize::run(&twin, &twin_problem, method, backend, &twin_options, line)
        .map_err(failed)?;
    let twin_report = super::optimize::report(&twin_problem, &twin_result, None);
    let text = serde_json::to_string_pretty(&twin_report).expect("a report serializes");
    atomic_write(&dir.join("_result.json"), text.as_bytes())
        .map_err(|e| CliError::Failed(format!("{}: {e}", dir.display())))?;

    let best = |r: &RunResult| {
        r.archive.best.as_ref().map(|b| b.design()).ok_or_else(|| {
            CliError::Failed(format!(
                "{}: no C1 ({} candidates, none finished every event)",
                out.display(),
                r.evaluations
            ))
        })
    };
    let designs = [best(result)?, best(&twin_result)?];
    let reported = problem.reported();
    let names: Vec<&str> = problem
        .objectives
        .criteria
        .iter()
        .map(|c| c.name())
        .collect();
    let mut models = Vec::new();
    let mut panels = Vec::new();
    for (model, p) in MODELS.iter().zip([problem, &twin_problem]) {
        let evaluated = p.evaluate(backend, &designs).map_err(|e| {
            CliError::Failed(format!("{}: evaluating the two C1s: {e}", out.display()))
        })?;
        let mut rows = Vec::new();
        let mut relative = Vec::new();
        for (name, e) in DESIGNS.iter().zip(&evaluated) {
            let r = e
                .criteria
                .unwrap_or([f64::NAN; crate::model::criteria::COUNT]);
            let rel = p.relative(&r);
            relative.push(p.front_point(&r));
            rows.push(json!({
                "name": name,
                "gamma": e.criteria.map(|r| p.gamma(&r)),
                "criteria": optimize::named(&r, &reported),
                "relative_to_c0": optimize::named(&rel, &reported),
            }));
        }
        models.push(json!({
            "model": model,
            "c0_criteria": optimize::named(p.c0(), &reported),
            "designs": rows,
        }));
        panels.push(relative);
    }
    let statics: Vec<Value> = DESIGNS
        .iter()
        .zip(&designs)
        .map(|(name, d)| {
            let s = problem.model().statics(d);
            json!({
                "name": name,
                "k_kN_per_mm": d.kn_per_mm(),
                "bushing_static_deflection_mm": s.deflection.map(|x| x / MM),
                "bushing_tangent_kN_per_mm": s.tangent.map(|x| x / KN_PER_MM),
            })
        })
        .collect();
    let progression = file
        .scenario
        .params
        .bushings
        .progression
        .map(|p| p.map(|x| x / MM));
    figure(out, file, method, &names, &panels)?;
    Ok(json!({
        "progression_mm": progression,
        "linear_run": dir.display().to_string(),
        "designs": statics,
        "models": models,
        "c0_kN_per_mm": Design::baseline(&problem.model().params.design).kn_per_mm(),
    }))
}

/// `_plots/progression.{png,svg}`: the two C1s' chosen criteria under each model.
fn figure(
    out: &Path,
    file: &OptimizeFile,
    method: Method,
    names: &[&str],
    panels: &[Vec<Vec<f64>>],
) -> Result<(), CliError> {
    use crate::report::plot::optimize::{ModelPanel, ProgressionFigure, write_progression_figure};
    let panels: Vec<ModelPanel> = MODELS
        .iter()
        .zip(panels)
        .map(|(model, relative)| ModelPanel {
            model,
            relative: relative.clone(),
        })
        .collect();
    let title = format!("{}: {}", file.origin, method.name());
    let fig = ProgressionFigure {
        title: &title,
        criteria: names,
        designs: &DESIGNS,
        panels: &panels,
    };
    write_progression_figure(&out.join("_plots"), &fig)
        .map(|_| ())
        .map_err(|e| CliError::Failed(e.to_string()))
}

/// The table of a report's `progression`: each C1's criteria relative to C0 under each model.
pub(super) fn text(p: &Value) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let dp = p["progression_mm"]
        .as_array()
        .map(|a| {
            let v: Vec<String> = a
                .iter()
                .map(|x| format!("{}", x.as_f64().unwrap_or(f64::NAN)))
                .collect();
            if v.windows(2).all(|w| w[0] == w[1]) {
                v[0].clone()
            } else {
                v.join(", ")
            }
        })
        .unwrap_or_default();
    let _ = writeln!(
        out,
        "\nprogressive bushings (delta_p {dp} mm) against linear ones (MODEL.md 1.3); the linear run is in {}",
        p["linear_run"].as_str().unwrap_or("")
    );
    let _ = writeln!(
        out,
        "\nstiffness (kN/mm)   {:>22}  {:>22}",
        DESIGNS[0], DESIGNS[1]
    );
    let k = |i: usize| {
        p["designs"][i]["k_kN_per_mm"]
            .as_array()
            .cloned()
            .unwrap_or_default()
    };
    let (a, b) = (k(0), k(1));
    for (r, (x, y)) in a.iter().zip(&b).enumerate() {
        let _ = writeln!(
            out,
            "  k{}                {:>22.3}  {:>22.3}",
            r + 1,
            x.as_f64().unwrap_or(f64::NAN),
            y.as_f64().unwrap_or(f64::NAN)
        );
    }
    let _ = writeln!(
        out,
        "\neach relative to its model's C0:  {:^25}  {:^25}",
        format!("under {}", MODELS[0]),
        format!("under {}", MODELS[1])
    );
    let _ = writeln!(
        out,
        "  criterion                       {:>12} {:>12}  {:>12} {:>12}",
        "C1 progr.", "C1 linear", "C1 progr.", "C1 linear"
    );
    let models = p["models"].as_array().cloned().unwrap_or_default();
    let names: Vec<String> = models
        .first()
        .and_then(|m| m["designs"][0]["relative_to_c0"].as_object())
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    let cell = |m: usize, d: usize, name: &str| {
        models
            .get(m)
            .and_then(|v| v["designs"][d]["relative_to_c0"][name].as_f64())
            .unwrap_or(f64::NAN)
    };
    for name in names.iter().map(String::as_str) {
        let _ = writeln!(
            out,
            "  {name:<30}  {:>12.3} {:>12.3}  {:>12.3} {:>12.3}",
            cell(0, 0, name),
            cell(0, 1, name),
            cell(1, 0, name),
            cell(1, 1, name)
        );
    }
    let gamma = |m: usize, d: usize| {
        models
            .get(m)
            .and_then(|v| v["designs"][d]["gamma"].as_f64())
            .unwrap_or(f64::NAN)
    };
    let _ = writeln!(
        out,
        "  {:<30}  {:>+12.4} {:>+12.4}  {:>+12.4} {:>+12.4}",
        "gamma",
        gamma(0, 0),
        gamma(0, 1),
        gamma(1, 0),
        gamma(1, 1)
    );
    out
}
