//! The command line: flags are parsed into raw values, validated into a scenario, a model and
//! designs before any work starts, then each command runs and prints a table or one JSON
//! object on stdout. Exit codes: 0 done, 1 failed (verification, device), 2 bad input.

mod bench;
mod compare;
mod evaluate;
mod explore;
mod frf;
mod kc;
mod modes;
mod optimize;
mod overwrite;
mod progress;
mod simulate;
mod sweep;
mod verify;

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

use crate::backend::{self, Backend, BackendChoice, Progress};
use crate::model::params::RODS;
use crate::model::{Design, Model};
use crate::scenario;

#[derive(Parser, Debug)]
#[command(
    name = "silentblock",
    version,
    about = "Bushing stiffness design space of a 5-rod front suspension: K&C criteria, bump event, modes"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Scenario file (TOML, the format of sweeps/paper.toml); the paper's car and bump if absent.
    #[arg(long, global = true, value_name = "FILE")]
    pub scenario: Option<PathBuf>,
    /// Print one JSON object on stdout instead of a table.
    #[arg(long, global = true)]
    pub json: bool,
}

#[derive(Args, Debug, Clone)]
pub struct DesignArg {
    /// Rod stiffnesses k1..k5, kN/mm, comma separated (default: the scenario's baseline C0).
    #[arg(long, value_name = "K1,K2,K3,K4,K5", value_parser = parse_k)]
    pub k: Option<KList>,
    /// A design factor's value in its own terms (a joint's offset in mm), by the name the
    /// scenario's [[factors]] give it; repeatable; the others at the scenario's values.
    #[arg(long = "factor", value_name = "NAME=VALUE", value_parser = parse_factor)]
    pub factors: Vec<(String, f64)>,
}

/// `--factor NAME=VALUE`.
fn parse_factor(s: &str) -> Result<(String, f64), String> {
    let (name, value) = s
        .split_once('=')
        .ok_or_else(|| format!("`{s}` is not NAME=VALUE"))?;
    let x = value
        .trim()
        .parse::<f64>()
        .map_err(|_| format!("`{}` is not a number", value.trim()))?;
    Ok((name.trim().to_string(), x))
}

/// The design's factors, one line, where the scenario has any: `design factors: a4_y = 2 mm`.
pub(crate) fn print_factors(inputs: &Inputs, design: &Design) {
    let space = &inputs.model.params.design;
    if space.factors.is_empty() {
        return;
    }
    let items: Vec<String> = space
        .factors
        .iter()
        .zip(design.factor_values(space))
        .map(|(f, x)| {
            format!("{} = {x} {}", f.name, f.unit)
                .trim_end()
                .to_string()
        })
        .collect();
    println!("design factors: {}", items.join(", "));
}

/// The car of `design` on `model` (MODEL.md 2.1): `model` itself where every factor is at
/// the scenario's value.
pub(crate) fn car<'m>(
    model: &'m Model,
    design: &Design,
) -> Result<std::borrow::Cow<'m, Model>, CliError> {
    model
        .car(design)
        .map_err(|e| CliError::Input(format!("the design's car has no solution: {e}")))
}

/// The raw numbers of `--k`, checked against the design box once the scenario is known.
#[derive(Clone, Debug)]
pub struct KList(pub Vec<f64>);

/// `--backend`: which backend evaluates.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    /// A hardware GPU when there is one, else the vector CPU backend.
    Auto,
    /// A GPU adapter, software (lavapipe) accepted; an error when none exists.
    Gpu,
    /// The vector CPU backend: f64 SIMD lanes (AVX2 where the CPU has it), the reference's
    /// results.
    Cpu,
    /// The vector CPU backend in f32 lanes (the kernel's precision).
    CpuF32,
    /// The scalar CPU reference (f64), one candidate per rayon task.
    CpuReference,
}

impl From<BackendArg> for BackendChoice {
    fn from(a: BackendArg) -> Self {
        match a {
            BackendArg::Auto => BackendChoice::Auto,
            BackendArg::Gpu => BackendChoice::Gpu,
            BackendArg::Cpu => BackendChoice::Cpu,
            BackendArg::CpuF32 => BackendChoice::CpuF32,
            BackendArg::CpuReference => BackendChoice::CpuReference,
        }
    }
}

/// `--method`: the registry's names (`run::optimize::methods`), each with its doc.
impl ValueEnum for crate::run::optimize::Method {
    fn value_variants<'a>() -> &'a [Self] {
        &Self::ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()).help(self.doc()))
    }
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// K&C table: compliance steer and camber under braking, driving and cornering.
    Kc {
        #[command(flatten)]
        design: DesignArg,
        #[command(flatten)]
        chart: kc::ChartArg,
    },
    /// One bump event (every event of the file's [[events]]): r4 and the other dynamic
    /// outputs; optional trace and plot.
    Simulate {
        #[command(flatten)]
        design: DesignArg,
        #[arg(long, value_enum, default_value = "auto")]
        backend: BackendArg,
        /// Write the time history (t, a_x, a_z, module extension, tire forces) as CSV.
        #[arg(long, value_name = "FILE.csv")]
        trace: Option<PathBuf>,
        /// Plot a_x(t) and the module stroke s(t) (PNG or SVG by extension; a directory or
        /// a path without extension: both); with --compare, both designs, the road and the gaps.
        #[arg(long, value_name = "FILE.png|FILE.svg|DIR")]
        plot: Option<PathBuf>,
        #[command(flatten)]
        compare: compare::CompareArg,
        /// Only the event of this name of the file's [[events]] (needed for --trace and
        /// --plot when it lists several).
        #[arg(long, value_name = "NAME")]
        event: Option<String>,
    },
    /// Damped frequencies and damping ratios of the system linearized at the design state.
    Modes {
        #[command(flatten)]
        design: DesignArg,
    },
    /// Brake vibration (MODEL.md 5.1): |V(f)| over 1..40 Hz, brake_band and the modes of C0,
    /// the design and --compare's (an optimize run's directory: its C1); --plot draws it.
    Frf {
        #[command(flatten)]
        design: DesignArg,
        #[command(flatten)]
        frf: frf::FrfArg,
    },
    /// Designs as JSON lines on stdin, result rows as JSON lines on stdout, for an optimizer.
    #[command(long_about = evaluate::HELP)]
    Evaluate {
        #[arg(long, value_enum, default_value = "auto")]
        backend: BackendArg,
    },
    /// GPU (f32) against the CPU reference (f64) on random designs across the whole box
    /// (on every event of the file's [[events]]).
    Verify {
        /// Random designs compared (log-uniform over the design box; the box's 32 corners are
        /// added with progressive bushings).
        #[arg(long, default_value_t = 1000)]
        n: usize,
        /// Seed of the random designs.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// `gpu`: the kernel against the CPU reference and the CPU f32 mirror; `cpu` or
        /// `cpu-f32`: the vector CPU backend's lanes against the reference.
        #[arg(long, value_enum, default_value = "gpu")]
        backend: BackendArg,
    },
    /// Throughput, candidates per second: GPU against the CPU reference; `--backend cpu`: the
    /// vector CPU backend (f64 and f32 lanes) against the scalar reference on one thread, and
    /// on all threads; `--backend cpu-reference`: the reference on one thread against all.
    /// With a --scenario that lists [[events]]: the designs x events pairs on the chosen
    /// backend as one batch, against one batch per event and the first event alone.
    Bench {
        /// Designs per measured batch (random over the design box).
        #[arg(long, default_value_t = 1024)]
        n: usize,
        /// Seed of the random designs.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// `cpu`/`cpu-f32`: vector lanes against the reference; `cpu-reference`: its thread
        /// scaling; `gpu`/`auto`: GPU against CPU.
        #[arg(long, value_enum, default_value = "gpu")]
        backend: BackendArg,
        /// Rounds of the CPU measurements: each runs every path in turn on each slice of 128
        /// designs; rates and ratios are medians over the slices of all rounds.
        #[arg(long, default_value_t = 3)]
        rounds: usize,
    },
    /// A sampled design space (a sweep file: a scenario plus [sweep]) evaluated into a Parquet
    /// dataset, one part per batch; then its summary and figures.
    Sweep {
        /// The sweep file (TOML), e.g. sweeps/smoke.toml.
        file: PathBuf,
        /// Results directory (default: results/<file stem>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "auto")]
        backend: BackendArg,
        /// Continue a sweep in DIR: parts present are kept, the rest is evaluated.
        #[arg(long)]
        resume: bool,
        /// With --resume: remove every part that fails its checks (damaged, of another
        /// sweep, misplaced) and evaluate it anew, instead of refusing the directory.
        #[arg(long, requires = "resume")]
        repair: bool,
        /// Remove this program's files from DIR (the parts, manifest, checksums, summary,
        /// figures, explorer; never another file) and sweep anew.
        #[arg(long, conflicts_with_all = ["resume", "shard"])]
        overwrite: bool,
        /// Evaluate only shard I of N (batch b belongs to shard b mod N), e.g. 0/4.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
        /// Also write every row as DIR/_results.csv.
        #[arg(long)]
        csv: bool,
    },
    /// The best design C1 for the multi-criteria problem (MODEL.md section 5; default: the
    /// paper's, goal attainment by a screen of the box and SLSQP polishes of its basins), its
    /// criteria relative to C0 and its figures.
    Optimize {
        /// A scenario file with an [optimize] table (default: the paper's, sweeps/paper.toml).
        file: Option<PathBuf>,
        /// Overrides the file's method(s).
        #[arg(long, value_enum)]
        method: Option<crate::run::optimize::Method>,
        /// Results directory (default: results/optimize-<file stem>).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[arg(long, value_enum, default_value = "auto")]
        backend: BackendArg,
        /// Evaluations per method (default: the file's, else 1500 per instance).
        #[arg(long, value_name = "N")]
        budget: Option<u64>,
        /// Continue the run in DIR from its last checkpoint.
        #[arg(long)]
        resume: bool,
        /// Remove this program's files from DIR (the parts, checkpoint, checksums, reports,
        /// figures, explorer, nested runs; never another file) and run anew.
        #[arg(long, conflicts_with = "resume")]
        overwrite: bool,
        /// A line per generation on stderr (generation, evaluations, batch, best gamma,
        /// hypervolume, seconds) instead of the one updating line.
        #[arg(long)]
        verbose: bool,
    },
    /// The summary, figures and explorer page of a results directory (every shard's parts).
    Summarize {
        /// The results directory of a sweep.
        dir: PathBuf,
        /// Also write every row as DIR/_results.csv.
        #[arg(long)]
        csv: bool,
    },
    /// An explorer page of a results directory (a sweep's or an optimize run's):
    /// DIR/_explore/index.html, parallel coordinates with brushing, a scatter, the brushed
    /// rows as a table and CSV; opens from the file system, offline.
    Explore {
        /// The results directory of a sweep or of an optimize run.
        dir: PathBuf,
    },
}

/// How a command failed.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input: exit code 2.
    #[error("{0}")]
    Input(String),
    /// The work could not be done or did not pass: exit code 1.
    #[error("{0}")]
    Failed(String),
}

impl CliError {
    fn code(&self) -> u8 {
        match self {
            CliError::Input(_) => 2,
            CliError::Failed(_) => 1,
        }
    }

    /// A lower layer's error `e`: bad input where `input`, else the work's failure.
    fn of(e: impl std::fmt::Display, input: bool) -> Self {
        if input {
            CliError::Input(e.to_string())
        } else {
            CliError::Failed(e.to_string())
        }
    }
}

impl From<crate::run::optimize::OptimizeError> for CliError {
    fn from(e: crate::run::optimize::OptimizeError) -> Self {
        let input = e.is_input();
        Self::of(e, input)
    }
}

/// A lock that could not be taken: another run's directory is bad input, an I/O error a
/// failure.
impl From<crate::run::lock::LockError> for CliError {
    fn from(e: crate::run::lock::LockError) -> Self {
        let input = e.is_input();
        Self::of(e, input)
    }
}

impl From<crate::run::sweep::SweepError> for CliError {
    fn from(e: crate::run::sweep::SweepError) -> Self {
        let input = e.is_input();
        Self::of(e, input)
    }
}

impl From<crate::report::ReportError> for CliError {
    fn from(e: crate::report::ReportError) -> Self {
        let input = e.is_input();
        Self::of(e, input)
    }
}

fn parse_k(s: &str) -> Result<KList, String> {
    s.split(',')
        .map(|part| {
            let t = part.trim();
            t.parse::<f64>()
                .map_err(|_| format!("`{t}` is not a number (expected 5 stiffnesses in kN/mm)"))
        })
        .collect::<Result<Vec<f64>, String>>()
        .map(KList)
}

/// Parses the arguments, runs the command, maps errors to exit codes.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.code())
        }
    }
}

/// The validated inputs every command starts from. (The scenario's `[objectives]` are
/// validated with the file; no command of this version reads them.)
pub(crate) struct Inputs {
    pub model: Model,
    pub json: bool,
    /// The file's `[[events]]`, each with its model; empty where it lists none (`model`'s
    /// event is the one event).
    pub events: Vec<EventModel>,
}

/// One event of a file's `[[events]]` and the scenario's model on it.
pub(crate) struct EventModel {
    pub name: String,
    pub model: Model,
}

impl Inputs {
    fn new(cli: &Cli) -> Result<Self, CliError> {
        let scenario = match &cli.scenario {
            Some(path) => scenario::load(path).map_err(|e| CliError::Input(e.to_string()))?,
            None => scenario::Scenario::default(),
        };
        let origin = cli
            .scenario
            .as_ref()
            .map_or("built-in scenario".into(), |p| p.display().to_string());
        let events = if scenario.lists_events() {
            scenario
                .event_models()
                .map_err(|err| CliError::Input(format!("{origin}: {err}")))?
                .into_iter()
                .map(|(e, model)| EventModel {
                    name: e.name,
                    model,
                })
                .collect()
        } else {
            Vec::new()
        };
        let model =
            Model::new(scenario.params).map_err(|e| CliError::Input(format!("{origin}: {e}")))?;
        Ok(Self {
            model,
            json: cli.json,
            events,
        })
    }

    /// The design of `--k` and `--factor`, the baseline's where they are not given.
    pub fn design(&self, arg: &DesignArg) -> Result<Design, CliError> {
        let space = &self.model.params.design;
        let baseline = Design::baseline(space);
        let mut values: Vec<f64> = match &arg.k {
            None => baseline.kn_per_mm().to_vec(),
            Some(k) if k.0.len() != RODS => {
                return Err(CliError::Input(format!(
                    "--k: expected 5 stiffnesses (k1..k5), got {}",
                    k.0.len()
                )));
            }
            Some(k) => k.0.clone(),
        };
        values.extend(baseline.factors());
        for (name, x) in &arg.factors {
            let Some(i) = space.factors.iter().position(|f| &f.name == name) else {
                let known: Vec<&str> = space.factors.iter().map(|f| f.name.as_str()).collect();
                return Err(CliError::Input(format!(
                    "--factor {name}={x}: the scenario has no factor {name:?} (its [[factors]]: {})",
                    if known.is_empty() {
                        "none".to_string()
                    } else {
                        known.join(", ")
                    }
                )));
            };
            values[RODS + i] = *x;
        }
        if arg.k.is_none() && arg.factors.is_empty() {
            return Ok(baseline);
        }
        let d = Design::from_kn_per_mm(&values, space).map_err(|e| {
            let flag = if matches!(e, crate::model::DesignError::Factor(_)) {
                "--factor"
            } else {
                "--k"
            };
            CliError::Input(format!("{flag}: {e}"))
        })?;
        // The baseline's stiffnesses bit for bit where --k is not given.
        Ok(match &arg.k {
            None => Design::unchecked(*baseline.k()).with_factors(d.factors().to_vec()),
            Some(_) => d,
        })
    }

    /// Prints a JSON value as the one object on stdout.
    pub fn print_json(&self, v: &serde_json::Value) {
        println!("{v}");
    }
}

fn run(cli: &Cli) -> Result<(), CliError> {
    // Sweeps read their scenario from the sweep file.
    match &cli.command {
        Command::Sweep {
            file,
            out,
            backend,
            resume,
            repair,
            overwrite,
            shard,
            csv,
        } => {
            if cli.scenario.is_some() {
                return Err(CliError::Input(
                    "--scenario: a sweep file holds its own scenario; edit it there".into(),
                ));
            }
            return sweep::run(&sweep::SweepArgs {
                file,
                out: out.as_deref(),
                backend: (*backend).into(),
                resume: *resume,
                repair: *repair,
                overwrite: *overwrite,
                shard: shard.as_deref(),
                csv: *csv,
                json: cli.json,
            });
        }
        Command::Summarize { dir, csv } => return sweep::summarize(dir, *csv, cli.json),
        Command::Explore { dir } => {
            if cli.scenario.is_some() {
                return Err(CliError::Input(
                    "--scenario: explore reads its results directory alone (a sweep's names its file)".into(),
                ));
            }
            return explore::run(dir, cli.json);
        }
        Command::Optimize {
            file,
            method,
            out,
            backend,
            budget,
            resume,
            overwrite,
            verbose,
        } => {
            if cli.scenario.is_some() {
                return Err(CliError::Input(
                    "--scenario: optimize reads its scenario from FILE".into(),
                ));
            }
            return optimize::run(&optimize::OptimizeArgs {
                file: file.as_deref(),
                method: *method,
                out: out.as_deref(),
                backend: (*backend).into(),
                budget: *budget,
                resume: *resume,
                overwrite: *overwrite,
                verbose: *verbose,
                json: cli.json,
            });
        }
        _ => {}
    }
    let inputs = Inputs::new(cli)?;
    match &cli.command {
        Command::Kc { design, chart } => kc::run(&inputs, &inputs.design(design)?, chart),
        Command::Simulate {
            design,
            backend,
            trace,
            plot,
            compare,
            event,
        } => simulate::run(
            &inputs,
            &inputs.design(design)?,
            (*backend).into(),
            &simulate::Drawn {
                trace: trace.as_deref(),
                plot: plot.as_deref(),
                compare,
            },
            event.as_deref(),
        ),
        Command::Modes { design } => modes::run(&inputs, &inputs.design(design)?),
        Command::Frf { design, frf } => frf::run(&inputs, &inputs.design(design)?, frf),
        Command::Evaluate { backend } => evaluate::run(&inputs, (*backend).into()),
        Command::Verify { n, seed, backend } => verify::run(&inputs, *n, *seed, (*backend).into()),
        Command::Bench {
            n,
            seed,
            backend,
            rounds,
        } => bench::run(&inputs, *n, *seed, (*backend).into(), *rounds),
        Command::Sweep { .. }
        | Command::Summarize { .. }
        | Command::Explore { .. }
        | Command::Optimize { .. } => {
            unreachable!("handled above")
        }
    }
}

/// A progress bar on stderr (hidden when stderr is not a terminal).
pub(crate) struct Bar(indicatif::ProgressBar);

impl Bar {
    pub fn new(label: &str) -> Self {
        let pb = if std::io::stderr().is_terminal() {
            indicatif::ProgressBar::new(1)
        } else {
            indicatif::ProgressBar::hidden()
        };
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{prefix:>12} [{bar:40}] {percent:>3}% {elapsed_precise} eta {eta}",
            )
            .expect("valid template")
            .progress_chars("=> "),
        );
        pb.set_prefix(label.to_string());
        Self(pb)
    }
}

impl Progress for Bar {
    fn update(&self, done: u64, total: u64) {
        self.0.set_length(total.max(1));
        self.0.set_position(done);
    }
}

impl Drop for Bar {
    fn drop(&mut self) {
        self.0.finish_and_clear();
    }
}

/// A progress bar by label, for the run layer's timed and verified batches.
pub(crate) fn bars(label: &str) -> Box<dyn Progress> {
    Box::new(Bar::new(label))
}

/// Builds the backend a command asked for and says which one runs (stderr).
pub(crate) fn open_backend(choice: BackendChoice) -> Result<Box<dyn Backend>, CliError> {
    let b = backend::select(choice).map_err(|e| CliError::Failed(format!("--backend: {e}")))?;
    match b.threads() {
        Some(n) => eprintln!("backend: {}, {n} threads", b.describe()),
        None => eprintln!("backend: {}", b.describe()),
    }
    Ok(b)
}

/// An angle in degrees with a sign, fixed width.
pub(crate) fn deg(degrees: f64) -> String {
    format!("{degrees:+.4}")
}
