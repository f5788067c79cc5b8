//! The figure of a `basins` run's distinct local optima (`basins.{png,svg}`, written beside
//! the run's other figures): each basin's chosen criteria relative to C0 as bars beside C1's,
//! so that a design almost as good, and where it differs, is seen at once.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::{DrawErr, Figure, PlotError, write_checked};
use super::criteria::{BarSet, relative_bars};
use super::{C1_COLOR, MAX_CRITERIA, method_color};
use crate::run::optimize::report::BasinReport;

/// The figure's name: `basins.png` and `basins.svg`.
pub const BASINS_FIGURE: &str = "basins";

/// Most basins drawn: C1 and the best runner-ups (the others are named in the notes).
pub const MAX_BASINS: usize = 6;

/// Writes `basins` (best first, the first is C1) of the run titled `title` into `dir` as
/// [`BASINS_FIGURE`]`.{png,svg}`, and returns the paths written; none where the run found
/// no basin. Basins whose criteria differ in number are refused before anything is written.
pub fn write_basins_figure(
    dir: &Path,
    title: &str,
    basins: &[BasinReport],
) -> Result<Vec<PathBuf>, PlotError> {
    if basins.is_empty() {
        return Ok(Vec::new());
    }
    let plot = Plot { title, basins };
    write_checked(dir, plot.check(), [(BASINS_FIGURE, plot)])
}

struct Plot<'a> {
    title: &'a str,
    basins: &'a [BasinReport],
}

impl Plot<'_> {
    /// Why the basins cannot be drawn, if they cannot.
    fn check(&self) -> Result<(), String> {
        let n = self.basins[0].relative_to_c0.0.len();
        if !(1..=MAX_CRITERIA).contains(&n) {
            return Err(format!(
                "{n} criteria given: 1 to {MAX_CRITERIA} can be drawn"
            ));
        }
        match self
            .basins
            .iter()
            .position(|b| b.relative_to_c0.0.len() != n)
        {
            Some(k) => Err(format!(
                "basin {} has {} criteria, C1 {n}",
                k + 1,
                self.basins[k].relative_to_c0.0.len()
            )),
            None => Ok(()),
        }
    }

    /// Each drawn basin's legend name: C1, then B2, B3... with their gamma off C1's.
    fn labels(&self) -> Vec<String> {
        let best = self.basins[0].gamma;
        self.basins
            .iter()
            .take(MAX_BASINS)
            .enumerate()
            .map(|(k, b)| match k {
                0 => format!("C1 (gamma {:.4})", b.gamma),
                _ => format!(
                    "B{} (gamma {:.4}, {:+.1} % off C1)",
                    k + 1,
                    b.gamma,
                    100.0 * (b.gamma - best) / best.abs()
                ),
            })
            .collect()
    }
}

impl Figure for Plot<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        let names: Vec<&str> = self.basins[0]
            .relative_to_c0
            .0
            .iter()
            .map(|(c, _)| c.name())
            .collect();
        let values: Vec<Vec<f64>> = self
            .basins
            .iter()
            .take(MAX_BASINS)
            .map(|b| b.relative_to_c0.0.iter().map(|(_, v)| *v).collect())
            .collect();
        let labels = self.labels();
        let sets: Vec<BarSet> = labels
            .iter()
            .zip(&values)
            .enumerate()
            .map(|(k, (label, v))| {
                let color = if k == 0 {
                    C1_COLOR
                } else {
                    method_color(k - 1)
                };
                (label.as_str(), v.as_slice(), color)
            })
            .collect();
        let left_out = self.basins.len().saturating_sub(MAX_BASINS);
        let title = format!(
            "{} — the {} basins found, criteria relative to C0{}",
            self.title,
            self.basins.len(),
            match left_out {
                0 => String::new(),
                n => format!(" (the best {MAX_BASINS} drawn, {n} left out)"),
            }
        );
        relative_bars(root, &title, &names, &sets)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::objectives::CriterionId;
    use crate::run::optimize::report::Named;

    fn basin(gamma: f64, r: [f64; 2]) -> BasinReport {
        BasinReport {
            gamma,
            k_kN_per_mm: [1.0; 5],
            relative_to_c0: Named(vec![(CriterionId::R1, r[0]), (CriterionId::R4, r[1])]),
            evaluations: 10,
        }
    }

    #[test]
    fn each_basin_is_a_set_of_bars_named_by_its_gamma_off_c1() {
        let dir = std::env::temp_dir().join(format!("sb-basins-fig-{}", std::process::id()));
        let basins = vec![basin(0.5, [0.5, 0.4]), basin(0.6, [0.3, 0.6])];
        let written = write_basins_figure(&dir, "study", &basins).unwrap();
        assert_eq!(
            written,
            vec![dir.join("basins.png"), dir.join("basins.svg")]
        );
        let svg = std::fs::read_to_string(dir.join("basins.svg")).unwrap();
        for text in [
            "C1 (gamma 0.5000)",
            "B2 (gamma 0.6000, +20.0 % off C1)",
            "r4",
            "-70 %",
        ] {
            assert!(svg.contains(text), "no {text:?}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
        assert!(write_basins_figure(&dir, "study", &[]).unwrap().is_empty());
        assert!(!dir.exists(), "nothing written for no basins");
    }

    #[test]
    fn basins_of_unequal_criteria_are_refused_before_anything_is_written() {
        let dir = std::env::temp_dir().join(format!("sb-basins-bad-{}", std::process::id()));
        let mut odd = basin(0.6, [0.3, 0.6]);
        odd.relative_to_c0.0.pop();
        let e = write_basins_figure(&dir, "study", &[basin(0.5, [0.5, 0.4]), odd]).unwrap_err();
        assert!(
            e.to_string().contains("basin 2 has 1 criteria, C1 2"),
            "{e}"
        );
        assert!(!dir.exists());
    }
}
