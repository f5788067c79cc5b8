//! Progress on stderr as a good command line gives it: one line that updates in place (an
//! indicatif bar), hidden when stderr is not a terminal or the output is JSON; `optimize
//! --verbose` prints a line per generation instead.

use std::io::IsTerminal;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use crate::run::optimize::GenerationRecord;

/// A bar on stderr of `template`, shown only where stderr is a terminal and `shown`.
pub(super) fn bar(template: &str, shown: bool) -> ProgressBar {
    let pb = if shown && std::io::stderr().is_terminal() {
        ProgressBar::new(1)
    } else {
        ProgressBar::hidden()
    };
    pb.set_style(
        ProgressStyle::with_template(template)
            .expect("valid template")
            .progress_chars("=> "),
    );
    pb
}

/// An optimize run's one updating line: generation, evaluations of the budget, the best
/// gamma (or NSGA-II's hypervolume), ETA.
pub(super) struct GenerationBar {
    pb: ProgressBar,
    hypervolume: bool,
}

impl GenerationBar {
    /// The bar of run `name` of `budget` evaluations; `hypervolume`: report it, not gamma.
    pub fn new(name: &str, budget: u64, hypervolume: bool, shown: bool) -> Self {
        let pb = bar(
            "{prefix} [{bar:30}] {pos}/{len} evaluations, {msg}, {elapsed} eta {eta}",
            shown,
        );
        pb.set_prefix(name.to_string());
        pb.set_length(budget.max(1));
        pb.set_message("generation 0");
        Self { pb, hypervolume }
    }

    /// The line after generation `r`.
    pub fn update(&self, r: &GenerationRecord) {
        if self.pb.position() == 0 {
            // Drawn from the first generation on (a run asked again draws nothing); a resumed
            // run's rate counts from here. The elapsed time and the ETA move between updates.
            self.pb.reset_eta();
            self.pb.enable_steady_tick(Duration::from_millis(250));
        }
        self.pb.set_position(r.evaluations);
        self.pb.set_message(if self.hypervolume {
            format!(
                "generation {}, hypervolume {:.5}",
                r.generation, r.hypervolume
            )
        } else {
            format!(
                "generation {}, best gamma {:+.5}",
                r.generation, r.best_gamma
            )
        });
    }

    /// The same bar for the next run of `name` (a progressive study's linear twin), after
    /// `line` is printed above it.
    pub fn restart(&self, name: String, line: &str) {
        self.pb.suspend(|| eprintln!("{line}"));
        self.pb.set_prefix(name);
        self.pb.set_position(0);
        self.pb.set_message("generation 0");
    }
}

impl Drop for GenerationBar {
    fn drop(&mut self) {
        self.pb.finish_and_clear();
    }
}
