//! `--compare`: a second design to draw beside the first (`kc --plot`, `simulate --plot`),
//! given as five stiffnesses or as an optimize run's results directory (its C1), and where a
//! figure goes (`--plot`: a `.png` or `.svg` file, a directory, or a prefix for both).

use std::path::{Path, PathBuf};

use clap::Args;

use super::{CliError, Inputs, parse_k};
use crate::model::{Design, Model};
use crate::report::plot;
use crate::run::optimize::report::{RESULT, RunReport};

#[derive(Args, Debug, Clone)]
pub struct CompareArg {
    /// A second design for the plot: K1,K2,K3,K4,K5 in kN/mm, or an optimize run's results
    /// directory (its C1, from _result.json).
    #[arg(long, value_name = "K1,..,K5|DIR")]
    pub compare: Option<String>,
}

/// A design and its name in a figure's legend.
#[derive(Clone)]
pub(super) struct Named {
    pub label: String,
    pub design: Design,
}

impl CompareArg {
    /// The design `--compare` names, where given.
    pub(super) fn resolve(&self, inputs: &Inputs) -> Result<Option<Named>, CliError> {
        let Some(spec) = &self.compare else {
            return Ok(None);
        };
        let space = &inputs.model.params.design;
        let dir = Path::new(spec);
        if dir.is_dir() {
            let report = RunReport::read(dir)
                .map_err(|e| CliError::Input(format!("--compare: {e}")))?
                .ok_or_else(|| {
                    CliError::Input(format!(
                        "--compare {}: no {RESULT} (the run has not finished)",
                        dir.display()
                    ))
                })?;
            let k = report.c1_kN_per_mm.ok_or_else(|| {
                CliError::Input(format!("--compare {}: {RESULT} holds no C1", dir.display()))
            })?;
            let design = Design::from_kn_per_mm(&k, space).map_err(|e| {
                CliError::Input(format!("--compare {}: C1 of {RESULT}: {e}", dir.display()))
            })?;
            return Ok(Some(Named {
                label: format!("C1 ({})", dir.display()),
                design,
            }));
        }
        let k = parse_k(spec).map_err(|e| {
            CliError::Input(format!(
                "--compare {spec:?}: neither a directory nor five stiffnesses: {e}"
            ))
        })?;
        let design = Design::from_kn_per_mm(&k.0, space)
            .map_err(|e| CliError::Input(format!("--compare: {e}")))?;
        Ok(Some(Named {
            label: label(&design, space_baseline(&inputs.model)),
            design,
        }))
    }
}

fn space_baseline(model: &Model) -> Design {
    Design::baseline(&model.params.design)
}

/// A design's name in a legend: `C0` for the baseline, else its stiffnesses.
pub(super) fn label(design: &Design, baseline: Design) -> String {
    if *design == baseline {
        return "C0".into();
    }
    let k = design.kn_per_mm().map(|v| format!("{v:.3}")).join(", ");
    format!("k = [{k}] kN/mm")
}

/// The design given by `--k` (the baseline without it) under its legend name.
pub(super) fn primary(inputs: &Inputs, design: &Design) -> Named {
    Named {
        label: label(design, space_baseline(&inputs.model)),
        design: design.clone(),
    }
}

/// The files `--plot PATH` asks for: PATH itself where it ends in `.png` or `.svg`,
/// `PATH/NAME.png` and `.svg` where it is a directory, else `PATH.png` and `PATH.svg`; a
/// bad extension is refused before any work.
pub(super) fn plot_files(path: &Path, name: &str) -> Result<Vec<PathBuf>, CliError> {
    if path.is_dir() {
        return Ok(plot::EXTENSIONS
            .iter()
            .map(|e| path.join(format!("{name}.{e}")))
            .collect());
    }
    if path.extension().is_none() {
        return Ok(plot::EXTENSIONS
            .iter()
            .map(|e| {
                let mut p = path.as_os_str().to_owned();
                p.push(format!(".{e}"));
                PathBuf::from(p)
            })
            .collect());
    }
    plot::check_extension(path).map_err(|e| CliError::Input(format!("--plot: {e}")))?;
    Ok(vec![path.to_path_buf()])
}
