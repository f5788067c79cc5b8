//! The figure of a study with progressive bushings (MODEL.md 1.3): the C1 found with
//! progression beside the C1 of the linear model, under each model relative to that model's
//! own C0, one panel a model.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::{DrawErr, Figure, PlotError, write_checked};
use super::criteria::{BarSet, relative_bars};
use super::{C1_COLOR, REFERENCE_COLOR, method_color};

/// One model's panel: its name and each design's criteria relative to the model's C0 (in the
/// order of [`ProgressionFigure::designs`], each in the order of its criteria).
#[derive(Clone, Debug, PartialEq)]
pub struct ModelPanel<'a> {
    pub model: &'a str,
    pub relative: Vec<Vec<f64>>,
}

/// What the figure shows.
#[derive(Clone, Copy, Debug)]
pub struct ProgressionFigure<'a> {
    /// Heads each panel, e.g. "sweeps/progressive.toml: cmaes".
    pub title: &'a str,
    /// The criteria, e.g. ["r1", "r2", "r3", "r4", "r5"].
    pub criteria: &'a [&'a str],
    /// The designs' legend names, e.g. ["C1 with progression", "C1 of the linear model"].
    pub designs: &'a [&'a str],
    /// One panel per model, the study's own first.
    pub panels: &'a [ModelPanel<'a>],
}

/// The figure's file name (`progression.png`, `progression.svg`).
pub const PROGRESSION_FIGURE: &str = "progression";

/// Writes progression.{png,svg} into `dir` (created if missing) and returns the paths
/// written; input whose lengths do not fit together is refused before anything is written.
pub fn write_progression_figure(
    dir: &Path,
    fig: &ProgressionFigure,
) -> Result<Vec<PathBuf>, PlotError> {
    write_checked(dir, check(fig), [(PROGRESSION_FIGURE, Plot { fig })])
}

/// Why `fig` cannot be drawn, if it cannot.
fn check(fig: &ProgressionFigure) -> Result<(), String> {
    if fig.criteria.is_empty() || fig.designs.is_empty() || fig.panels.is_empty() {
        return Err("the progression figure needs criteria, designs and a model".into());
    }
    for p in fig.panels {
        if p.relative.len() != fig.designs.len() {
            return Err(format!(
                "model {:?} has {} designs for {} names",
                p.model,
                p.relative.len(),
                fig.designs.len()
            ));
        }
        if let Some(r) = p.relative.iter().find(|r| r.len() != fig.criteria.len()) {
            return Err(format!(
                "model {:?} has {} values for {} criteria",
                p.model,
                r.len(),
                fig.criteria.len()
            ));
        }
    }
    Ok(())
}

/// A design's colour: the study's C1 as every C1, the linear model's as the reference.
fn color(i: usize) -> RGBColor {
    match i {
        0 => C1_COLOR,
        1 => REFERENCE_COLOR,
        _ => method_color(i),
    }
}

struct Plot<'a> {
    fig: &'a ProgressionFigure<'a>,
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let fig = self.fig;
        let areas = root.split_evenly((1, fig.panels.len()));
        for (i, (area, panel)) in areas.iter().zip(fig.panels).enumerate() {
            let sets: Vec<BarSet> = fig
                .designs
                .iter()
                .zip(&panel.relative)
                .enumerate()
                .map(|(i, (name, values))| (*name, values.as_slice(), color(i)))
                .collect();
            // Each panel relative to its own model's C0 (the axis says so); the study heads
            // the first.
            let title = if i == 0 {
                format!("{}: under {}", fig.title, panel.model)
            } else {
                format!("under {}", panel.model)
            };
            relative_bars(area, &title, fig.criteria, &sets)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::super::super::FIGURE_SIZE;
    use super::super::super::testing::{TempDir, check_figure_files, file_names};
    use super::*;

    #[test]
    fn the_progression_figure_is_written_and_bad_input_refused() {
        let dir = TempDir::new("progression", "figure");
        let criteria = ["r1", "r2", "r3", "r4", "r5"];
        let designs = ["C1 with progression", "C1 of the linear model"];
        let panels = [
            ModelPanel {
                model: "progressive bushings",
                relative: vec![
                    vec![0.2, 0.2, 0.1, 0.2, 0.05],
                    vec![0.3, 0.5, 0.1, 0.32, 0.02],
                ],
            },
            ModelPanel {
                model: "linear bushings",
                relative: vec![
                    vec![0.25, 0.3, 0.1, 0.4, 0.1],
                    vec![0.15, 0.15, 0.06, 0.15, 0.02],
                ],
            },
        ];
        let fig = ProgressionFigure {
            title: "test",
            criteria: &criteria,
            designs: &designs,
            panels: &panels,
        };
        let written = write_progression_figure(&dir.0, &fig).unwrap();
        assert_eq!(file_names(&written), ["progression.png", "progression.svg"]);
        check_figure_files(&written, FIGURE_SIZE);
        dir.holds_only(&written);
        // Both panels, each design's bars labelled.
        let svg = dir.svg("progression.svg");
        assert!(
            svg.contains("under progressive bushings") && svg.contains("under linear bushings")
        );
        assert!(svg.contains("C1 of the linear model") && svg.contains("-68 %"));
        let short = [ModelPanel {
            model: "m",
            relative: vec![vec![0.2; 4], vec![0.3; 5]],
        }];
        let bad = ProgressionFigure {
            panels: &short,
            ..fig
        };
        let other = dir.0.join("bad");
        let e = write_progression_figure(&other, &bad).unwrap_err();
        assert!(e.to_string().contains("4 values for 5 criteria"), "{e}");
        assert!(!other.exists(), "nothing is written for bad input");
    }
}
