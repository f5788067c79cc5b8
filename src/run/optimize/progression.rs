//! A study with progressive bushings (MODEL.md 1.3) against its linear twin: the same problem
//! solved again with linear bushings (the model the paper optimized), into `DIR/linear/`, and
//! both C1s evaluated under both models, each relative to that model's own C0: the report's
//! `progression` ([`ProgressionReport`]) and its table.

use std::path::{Path, PathBuf};

use super::report::{
    DesignStatics, DesignUnder, ModelComparison, Named, ProgressionReport, RunReport,
};
use super::{
    GenerationRecord, Method, OptimizeError, OptimizeFile, Problem, RunOptions, RunResult,
};
use crate::backend::Backend;
use crate::model::params::{KN_PER_MM, MM};
use crate::model::{Design, criteria};

/// The designs compared, in order: the study's C1 and the linear model's.
pub const DESIGNS: [&str; 2] = ["C1 with progression", "C1 of the linear model"];
/// The models, in order: the study's and its linear twin.
pub const MODELS: [&str; 2] = ["progressive bushings", "linear bushings"];

/// What [`compare`] found: the report and, for the figure, each model's two C1s as their
/// chosen criteria relative to that model's C0 ([`Problem::front_point`]).
#[derive(Clone, Debug)]
pub struct Compared {
    pub report: ProgressionReport,
    /// One per model, each one point per design.
    pub panels: Vec<Vec<Vec<f64>>>,
}

/// The study of `file` with linear bushings: the same car, events, objectives and method.
pub fn linear_twin(file: &OptimizeFile) -> OptimizeFile {
    let mut twin = file.clone();
    twin.scenario.params.bushings.progression = None;
    twin.origin = format!("{} (linear bushings)", file.origin);
    twin
}

/// Whether a design factor of `file` is a bushing's progression (MODEL.md 2.1).
pub fn varies_progression(file: &OptimizeFile) -> bool {
    let space = &file.scenario.params.design;
    space
        .factors
        .iter()
        .any(|f| f.field.starts_with("bushings.progression_mm"))
}

/// The directory of the linear twin's run beside the study's in `out`.
pub fn twin_dir(out: &Path) -> PathBuf {
    out.join("linear")
}

/// Solves the linear twin of `file` with `method` into `out/linear/` (resumable like any run,
/// its own `_result.json` written), then evaluates `result`'s C1 and the twin's under both
/// models.
#[allow(clippy::too_many_arguments)]
pub fn compare(
    out: &Path,
    file: &OptimizeFile,
    problem: &Problem,
    method: Method,
    result: &RunResult,
    backend: &mut dyn Backend,
    options: &RunOptions,
    line: &mut dyn FnMut(&GenerationRecord),
) -> Result<Compared, OptimizeError> {
    let twin = linear_twin(file);
    let twin_problem = Problem::of_file(&twin, backend)?;
    let dir = twin_dir(out);
    let twin_options = RunOptions {
        out: dir.clone(),
        ..options.clone()
    };
    let twin_result = super::run(&twin, &twin_problem, method, backend, &twin_options, line)?;
    RunReport::of(&twin_problem, &twin_result, None).write(&dir)?;
    let designs = [best(out, result)?, best(out, &twin_result)?];
    let mut models = Vec::new();
    let mut panels = Vec::new();
    for (model, p) in MODELS.iter().zip([problem, &twin_problem]) {
        let (m, panel) =
            under(model, p, &designs, backend).map_err(|e| OptimizeError::Comparing {
                dir: out.to_path_buf(),
                source: Box::new(e),
            })?;
        models.push(m);
        panels.push(panel);
    }
    let report = ProgressionReport {
        progression_mm: file
            .scenario
            .params
            .bushings
            .progression
            .map(|p| p.map(|x| x / MM)),
        linear_run: dir.display().to_string(),
        designs: DESIGNS
            .iter()
            .zip(&designs)
            .map(|(name, d)| statics(name, problem, d))
            .collect(),
        models,
        c0_kN_per_mm: Design::baseline(&problem.model().params.design).kn_per_mm(),
    };
    Ok(Compared { report, panels })
}

/// The C1 of run `r` whose report goes into `out`.
fn best(out: &Path, r: &RunResult) -> Result<Design, OptimizeError> {
    r.archive
        .best
        .as_ref()
        .map(|b| b.design())
        .ok_or_else(|| OptimizeError::NoC1 {
            dir: out.to_path_buf(),
            evaluations: r.evaluations,
            generations: r.generations,
        })
}

/// `designs` under `model`'s problem `p`: the comparison's entry and the figure's panel.
fn under(
    model: &str,
    p: &Problem,
    designs: &[Design],
    backend: &mut dyn Backend,
) -> Result<(ModelComparison, Vec<Vec<f64>>), OptimizeError> {
    let reported = p.reported();
    let evaluated = p.evaluate(backend, designs)?;
    let mut rows = Vec::new();
    let mut panel = Vec::new();
    for (name, e) in DESIGNS.iter().zip(&evaluated) {
        let r = e.criteria.unwrap_or([f64::NAN; criteria::COUNT]);
        panel.push(p.front_point(&r));
        rows.push(DesignUnder {
            name: (*name).into(),
            gamma: e.criteria.map(|r| p.gamma(&r)),
            criteria: Named::of(&r, &reported),
            relative_to_c0: Named::of(&p.relative(&r), &reported),
        });
    }
    let comparison = ModelComparison {
        model: model.into(),
        c0_criteria: Named::of(p.c0(), &reported),
        designs: rows,
    };
    Ok((comparison, panel))
}

/// Design `d` named `name` with its bushings at rest under `problem`'s model.
fn statics(name: &str, problem: &Problem, d: &Design) -> DesignStatics {
    let s = problem.model().statics(d);
    DesignStatics {
        name: name.into(),
        k_kN_per_mm: d.kn_per_mm(),
        bushing_static_deflection_mm: s.deflection.map(|x| x / MM),
        bushing_tangent_kN_per_mm: s.tangent.map(|x| x / KN_PER_MM),
    }
}

impl ProgressionReport {
    /// The table: each C1's stiffnesses, and its criteria relative to C0 under each model.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let dp = self
            .progression_mm
            .map(|a| {
                let v: Vec<String> = a.iter().map(|x| format!("{x}")).collect();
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
            self.linear_run
        );
        let _ = writeln!(
            out,
            "\nstiffness (kN/mm)   {:>22}  {:>22}",
            DESIGNS[0], DESIGNS[1]
        );
        let k = |i: usize| self.designs.get(i).map(|d| d.k_kN_per_mm.to_vec());
        let (a, b) = (k(0).unwrap_or_default(), k(1).unwrap_or_default());
        for (r, (x, y)) in a.iter().zip(&b).enumerate() {
            let _ = writeln!(out, "  k{}                {x:>22.3}  {y:>22.3}", r + 1);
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
        let design = |m: usize, d: usize| self.models.get(m).and_then(|v| v.designs.get(d));
        let names: Vec<_> = design(0, 0)
            .map(|d| d.relative_to_c0.0.iter().map(|(c, _)| *c).collect())
            .unwrap_or_default();
        let cell = |m: usize, d: usize, c| {
            design(m, d)
                .and_then(|d| d.relative_to_c0.get(c))
                .unwrap_or(f64::NAN)
        };
        for c in names {
            let _ = writeln!(
                out,
                "  {:<30}  {:>12.3} {:>12.3}  {:>12.3} {:>12.3}",
                c.name(),
                cell(0, 0, c),
                cell(0, 1, c),
                cell(1, 0, c),
                cell(1, 1, c)
            );
        }
        let gamma = |m: usize, d: usize| design(m, d).and_then(|d| d.gamma).unwrap_or(f64::NAN);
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
}
