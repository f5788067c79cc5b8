//! The optimizers' registry: each method is one file of `methods/` (its engine's state, how
//! it starts, its instances by backend, what it is told of an evaluation) and one line of the
//! `methods!` call below. [`Method`] (its names in files, on the command line and in the
//! checkpoint), [`Method::ALL`], the `[optimize] method` rule and the engine's dispatch derive
//! from that line; the loop sees only [`AskTell`].

use serde::{Deserialize, Serialize};

use super::problem::Evaluated;
use super::{OptimizeError, OptimizeFile, OptimizeSpec, Problem};
use crate::backend::Precision;
use crate::scenario::table;
use crate::search::basins::Basin;
use crate::search::{AskTell, Score};

/// What a method's file implements for its engine's state (the instances side by side, with
/// their random streams, serde for the checkpoint).
pub trait Optimizer: AskTell + Clone + Sized {
    /// What the method does, one line (the CLI's help for its name).
    const DOC: &'static str;

    /// `instances` instances over the unit cube of `dims` dimensions (five k and the
    /// study's design factors), seeded from the spec's seed.
    fn new(spec: &OptimizeSpec, instances: usize, dims: usize) -> Result<Self, OptimizeError>;

    /// The instances side by side when neither the command line nor the file says, on a GPU
    /// (`gpu`) or the CPU.
    fn default_instances(spec: &OptimizeSpec, gpu: bool) -> usize;

    /// What the method is told of design evaluation `e`; None for a diverged event.
    fn score(problem: &Problem, spec: &OptimizeSpec, e: &Evaluated) -> Option<Score>;

    /// Refuses a file the method cannot run (checked before anything is written).
    fn check(_file: &OptimizeFile) -> Result<(), OptimizeError> {
        Ok(())
    }

    /// Takes what of the problem the state keeps out of the checkpoint: called before the
    /// first ask, and after a restore.
    fn bind(&mut self, _problem: &Problem) {}

    /// The size of the first generation of a fresh state of `instances` instances over `dims`
    /// dimensions: what a budget must cover at least (by default asked on a copy).
    fn first_batch(&self, _instances: usize, _dims: usize) -> usize {
        self.clone().ask().len()
    }

    /// The distinct local optima the method found, best first, where it finds them (none by
    /// default).
    fn basins(&self) -> Vec<Basin> {
        Vec::new()
    }
}

/// The instances side by side: the file's `instances` when it sets them, else `cpu` on the
/// CPU and `gpu` on a GPU.
pub fn by_backend(spec: &OptimizeSpec, gpu: bool, on_cpu: usize, on_gpu: usize) -> usize {
    match spec.instances {
        n if n > 0 => n,
        _ if gpu => on_gpu,
        _ => on_cpu,
    }
}

/// The registry: `Variant = "name" in module`, one line a method (`methods/module.rs` holds
/// its `State`, which implements [`Optimizer`]). The variant names the engine's state in the
/// checkpoint, the name the method in files, on the command line and in `_result.json`.
macro_rules! methods {
    ($($variant:ident = $name:literal in $module:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// A search method.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
        pub enum Method {
            $(#[doc = concat!("`", $name, "`: see `methods/", stringify!($module), ".rs`.")]
            #[serde(rename = $name)]
            $variant),*
        }

        impl Method {
            /// Every method, in the registry's order.
            pub const ALL: [Method; [$($name),*].len()] = [$(Method::$variant),*];

            /// The name in files, on the command line and in the outputs.
            pub fn name(self) -> &'static str {
                match self { $(Method::$variant => $name),* }
            }

            /// What the method does, one line.
            pub fn doc(self) -> &'static str {
                match self { $(Method::$variant => <$module::State as Optimizer>::DOC),* }
            }

            /// The instances side by side of the method by default on a backend of
            /// `precision` (f32: a GPU).
            pub fn default_instances(self, spec: &OptimizeSpec, precision: Precision) -> usize {
                let gpu = precision == Precision::F32;
                match self {
                    $(Method::$variant => <$module::State as Optimizer>::default_instances(spec, gpu)),*
                }
            }

            /// What the method is told of design evaluation `e`; None for a diverged event.
            pub fn score(self, problem: &Problem, spec: &OptimizeSpec, e: &Evaluated) -> Option<Score> {
                match self {
                    $(Method::$variant => <$module::State as Optimizer>::score(problem, spec, e)),*
                }
            }

            /// Refuses a file the method cannot run.
            pub fn check(self, file: &OptimizeFile) -> Result<(), OptimizeError> {
                match self { $(Method::$variant => <$module::State as Optimizer>::check(file)),* }
            }
        }

        /// The instances of one method: its state, tagged by the variant in the checkpoint.
        #[derive(Clone, Debug, Serialize, Deserialize)]
        pub enum Engine {
            $($variant($module::State)),*
        }

        impl Engine {
            /// `instances` instances of `method` over `dims` dimensions, seeded from the
            /// spec's seed.
            pub fn new(method: Method, spec: &OptimizeSpec, instances: usize, dims: usize) -> Result<Self, OptimizeError> {
                Ok(match method {
                    $(Method::$variant => Engine::$variant(<$module::State as Optimizer>::new(spec, instances, dims)?)),*
                })
            }

            /// Gives the engine what of the problem it keeps out of the checkpoint: needed
            /// before the first ask, and after a restore.
            pub fn bind(&mut self, problem: &Problem) {
                match self { $(Engine::$variant(o) => Optimizer::bind(o, problem)),* }
            }

            /// The method as an ask/tell optimizer.
            pub fn optimizer(&mut self) -> &mut dyn AskTell {
                match self { $(Engine::$variant(o) => o),* }
            }

            /// The size of the first generation of a fresh engine of `instances` instances
            /// over `dims` dimensions.
            pub fn first_batch(&self, instances: usize, dims: usize) -> usize {
                match self { $(Engine::$variant(o) => Optimizer::first_batch(o, instances, dims)),* }
            }

            /// The distinct local optima the method found, best first (none for most).
            pub fn basins(&self) -> Vec<Basin> {
                match self { $(Engine::$variant(o) => Optimizer::basins(o)),* }
            }

            /// Whether the method has nothing more to ask.
            pub fn finished(&self) -> bool {
                match self { $(Engine::$variant(o) => o.finished()),* }
            }
        }
    };
}

methods! {
    Cmaes = "cmaes" in cmaes,
    Nsga2 = "nsga2" in nsga2,
    Goal = "goal" in goal,
    Basins = "basins" in basins,
}

impl Method {
    pub fn from_name(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == s)
    }

    /// Every method's name, quoted, as a rule lists them: `"cmaes", "nsga2" or "goal"`.
    pub fn names() -> String {
        table::quoted_or(&Self::ALL.map(Method::name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::criteria::COUNT;
    use crate::model::objectives::Objectives;
    use crate::model::params::RODS;
    use crate::model::{Model, Params};
    use crate::run::optimize::problem::ProblemEvent;
    use crate::run::optimize::{checkpoint, spec};
    use crate::run::sealed;

    /// A problem of the default model with every criterion 1 at C0 (nothing is evaluated).
    fn problem() -> Problem {
        Problem {
            objectives: Objectives::default(),
            events: vec![ProblemEvent {
                name: "event".into(),
                share: 1.0,
                model: Model::new(Params::default()).unwrap(),
                c0: [1.0; COUNT],
            }],
        }
    }

    /// Every method of the registry starts from the file's defaults, asks its first
    /// generation in the unit cube of the rods (no more points than `first_batch` says, so a
    /// budget that covers it covers the first generation), and its state survives the checkpoint: sealed and opened
    /// again it asks the same points, bit for bit.
    #[test]
    fn every_method_starts_asks_in_the_cube_and_its_state_round_trips() {
        let file = spec::parse("", "o.toml").unwrap();
        let problem = problem();
        for m in Method::ALL {
            let instances = m.default_instances(&file.spec, Precision::F64);
            assert!(instances > 0, "{}", m.name());
            m.check(&file).unwrap();
            let mut engine = Engine::new(m, &file.spec, instances, RODS).unwrap();
            engine.bind(&problem);
            let asked = engine.optimizer().ask();
            let first = engine.first_batch(instances, RODS);
            assert!(
                !asked.is_empty() && asked.len() <= first,
                "{}: {first}",
                m.name()
            );
            for (i, u) in &asked {
                assert!(*i < instances && u.len() == RODS, "{}: {i} {u:?}", m.name());
                assert!(
                    u.iter().all(|x| (0.0..=1.0).contains(x)),
                    "{}: {u:?}",
                    m.name()
                );
            }
            let text = sealed::seal(checkpoint::FORMAT, &engine).unwrap();
            let mut back: Engine = sealed::open(checkpoint::FORMAT, &text).unwrap();
            back.bind(&problem);
            let again = back.optimizer().ask();
            let bits = |a: &[(usize, Vec<f64>)]| -> Vec<(usize, Vec<u64>)> {
                a.iter()
                    .map(|(i, u)| (*i, u.iter().map(|x| x.to_bits()).collect()))
                    .collect()
            };
            assert_eq!(bits(&again), bits(&asked), "{}", m.name());
        }
    }

    #[test]
    fn every_method_has_a_distinct_name_a_doc_and_reads_back_by_name() {
        for (i, m) in Method::ALL.into_iter().enumerate() {
            assert_eq!(Method::from_name(m.name()), Some(m));
            assert!(!m.doc().is_empty(), "{} has no doc", m.name());
            let json = serde_json::to_string(&m).unwrap();
            assert_eq!(json, format!("{:?}", m.name()));
            assert_eq!(serde_json::from_str::<Method>(&json).unwrap(), m);
            assert!(Method::ALL[..i].iter().all(|o| o.name() != m.name()));
        }
    }
}
