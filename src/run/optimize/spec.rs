//! The `[optimize]` table of a scenario file: which method searches, on what budget, with what
//! objectives and constraints. The criteria, goals and weights come from `[objectives]`.
//!
//! ```toml
//! [optimize]
//! method = "basins"           # "basins" (screen + SLSQP polishes), "cmaes" (CMA-ES-IPOP), "nsga2", "goal" (SLSQP)
//! methods = ["goal", "cmaes", "nsga2"]   # instead of method: compare them on one budget
//! budget = 6000               # evaluations; left out: 1500 per instance
//! seed = 1
//! instances = 0               # side by side per batch; 0 = by backend (CMA-ES 4 CPU, 256 GPU;
//!                             # NSGA-II islands 1 CPU, 32 GPU)
//! population = 100            # NSGA-II, per instance
//! objectives = ["r1", "r2", "r3", "r4", "r5"]   # NSGA-II: any criteria; default [objectives]
//! constraints = ["kc_in_range"]                 # NSGA-II: every K&C response within its range
//! starts = 8                  # goal: SLSQP starts side by side; default 8 CPU, 64 GPU
//! fd_step = 1e-3              # goal: finite-difference step in u
//! ```

use serde::{Deserialize, Serialize};
use toml::de::DeTable;

use super::{MAX_BUDGET, MAX_INSTANCES, Method};
use crate::model::objectives::CriterionId;
use crate::scenario::table::{self, Field, MAX_WHOLE, Reader, Value, field, whole};
use crate::scenario::{self, Scenario, ScenarioError, Unit};

/// The table's name.
pub const TABLE: &str = "optimize";

/// The keys of `[optimize]`, with what each holds.
pub fn keys() -> Vec<(&'static str, &'static str)> {
    table::keys(FIELDS)
}

use Unit::One;

/// The fields of `[optimize]`, in file order (the scenario's table machinery,
/// `scenario::table`): a new key is one line here.
#[rustfmt::skip]
const FIELDS: &[Field<Draft>] = &[
    field("method", One, "\"basins\" (default), \"cmaes\", \"nsga2\" or \"goal\"", |v, d| read_methods(v, d, "method")),
    field("methods", One, "several methods compared on one budget, e.g. [\"goal\", \"cmaes\", \"nsga2\"]", |v, d| read_methods(v, d, "methods")),
    whole("budget", 1..=MAX_BUDGET, "evaluations per method, a cap (whole number in 1..=2^40); default 1500 per instance", |d, n| d.spec.budget = Some(n)),
    whole("seed", 0..=MAX_WHOLE, "seed of every random draw (whole number in 0..=2^63 - 1); default 1", |d, n| d.spec.seed = n),
    whole("instances", 0..=MAX_INSTANCES, "independent instances per batch (0..=4096); 0 (default) picks by backend", |d, n| d.spec.instances = n as usize),
    field("population", One, "NSGA-II population per instance; default 100", read_population),
    field("objectives", One, "NSGA-II objectives: criteria by name, as in [objectives] criteria; default [objectives]", read_objectives),
    field("constraints", One, "NSGA-II constraints: \"kc_in_range\"", read_constraints),
    whole("starts", 1..=MAX_INSTANCES, "goal: SLSQP starts side by side; default 8 on the CPU, 64 on a GPU", |d, n| d.spec.starts = Some(n as usize)),
    field("fd_step", One, "goal: forward-difference step in the unit variable u; default 1e-3", read_fd_step),
];

/// `[optimize]` as its fields fill it.
struct Draft {
    spec: OptimizeSpec,
    /// Which of `method` and `methods` the file sets.
    method_set: Option<&'static str>,
}

/// `method` (one name) or `methods` (a list of names), whichever `key` is.
fn read_methods(v: &Value<'_>, d: &mut Draft, key: &'static str) -> Result<(), ScenarioError> {
    let words: Vec<(usize, &str)> = if key == "method" {
        vec![(v.pos(), v.word()?)]
    } else {
        v.items()?
            .iter()
            .map(|item| item.word().map(|w| (item.pos(), w)))
            .collect::<Result<_, _>>()?
    };
    if let Some(other) = d.method_set.replace(key) {
        return Err(v.invalid(
            "(set)".into(),
            format!("give either `method` or `methods`, not both (`{other}` is set)"),
        ));
    }
    let mut methods = Vec::new();
    for (p, w) in words {
        let rule = match Method::from_name(w) {
            None => format!("must be {}", Method::names()),
            Some(m) if methods.contains(&m) => "each method at most once".into(),
            Some(m) => {
                methods.push(m);
                continue;
            }
        };
        return Err(v.reader.invalid(p, &v.field, format!("{w:?}"), rule));
    }
    if methods.is_empty() {
        return Err(v.invalid("[]".into(), "names at least one method"));
    }
    d.spec.methods = methods;
    Ok(())
}

fn read_population(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    let n = v.whole(4)?;
    if n % 2 != 0 || n > 100_000 {
        return Err(v.invalid(n.to_string(), "must be even and in 4..=100000"));
    }
    d.spec.population = n as usize;
    Ok(())
}

fn read_objectives(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    let unknown = format!("must be one of {}", criterion_names());
    let list = v.names(
        Objective::from_name,
        &unknown,
        "each objective at most once",
    )?;
    if list.len() < 2 {
        let value = format!("{} objective(s)", list.len());
        return Err(v.invalid(value, "NSGA-II needs at least two"));
    }
    d.spec.objectives = list;
    Ok(())
}

fn read_constraints(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    d.spec.kc_in_range = false;
    for item in v.items()? {
        match item.word()? {
            "kc_in_range" => d.spec.kc_in_range = true,
            w => {
                let rule = "the one constraint known is \"kc_in_range\"";
                return Err(item.invalid(format!("{w:?}"), rule));
            }
        }
    }
    Ok(())
}

fn read_fd_step(v: &Value<'_>, d: &mut Draft) -> Result<(), ScenarioError> {
    let h = v.num()?;
    if !(1e-8..=0.1).contains(&h) {
        return Err(v.invalid(h.to_string(), "must be in 1e-8..=0.1"));
    }
    d.spec.fd_step = h;
    Ok(())
}

/// An NSGA-II objective: any criterion of the registry (`model::criteria`), by its name.
pub type Objective = CriterionId;

/// The registry's criteria, quoted: `"r1", "r2", ..`.
fn criterion_names() -> String {
    let names: Vec<String> = CriterionId::ALL
        .iter()
        .map(|c| format!("{:?}", c.name()))
        .collect();
    names.join(", ")
}

/// A checked `[optimize]` table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct OptimizeSpec {
    /// One method, or several to compare.
    pub methods: Vec<Method>,
    /// Evaluations; None: [`super::BUDGET_PER_INSTANCE`] per instance.
    pub budget: Option<u64>,
    pub seed: u64,
    /// 0: by backend.
    pub instances: usize,
    pub population: usize,
    pub objectives: Vec<Objective>,
    /// Every K&C response within its range, as a constraint.
    pub kc_in_range: bool,
    /// Goal: SLSQP starts side by side; None: by backend.
    pub starts: Option<usize>,
    pub fd_step: f64,
}

/// A file with a scenario and an `[optimize]` table (absent: every default).
#[derive(Clone, Debug)]
pub struct OptimizeFile {
    pub origin: String,
    pub scenario: Scenario,
    pub spec: OptimizeSpec,
}

/// The defaults for `scenario` (its `[objectives]` criteria as NSGA-II's objectives).
pub fn defaults(scenario: &Scenario) -> OptimizeSpec {
    OptimizeSpec {
        methods: vec![Method::Basins],
        budget: None,
        seed: 1,
        instances: 0,
        population: 100,
        objectives: scenario.objectives.criteria.clone(),
        kc_in_range: false,
        starts: None,
        fd_step: 1e-3,
    }
}

/// Reads a file: its scenario (other extension tables, such as `[sweep]`, are allowed and
/// ignored) and its `[optimize]` table.
pub fn load(path: &std::path::Path) -> Result<OptimizeFile, ScenarioError> {
    let (text, origin) = scenario::read_file(path)?;
    parse(&text, &origin)
}

/// Parses a file's text; `origin` heads every message.
pub fn parse(text: &str, origin: &str) -> Result<OptimizeFile, ScenarioError> {
    let scenario = scenario::parse(text, origin)?;
    let tree = scenario::tree(text, origin)?;
    let mut spec = defaults(&scenario);
    if let Some((table_pos, t)) = table::find(tree.get_ref(), TABLE, text, origin)? {
        let reader = Reader {
            text,
            origin,
            table_pos,
        };
        reader.optimize(t, &mut spec)?;
    }
    let mut scenario = scenario;
    // brake_band is computed where the study names it, among NSGA-II's objectives too.
    scenario.params.kc.brake_band |= spec.objectives.contains(&Objective::BRAKE_BAND);
    Ok(OptimizeFile {
        origin: origin.into(),
        scenario,
        spec,
    })
}

impl Reader<'_> {
    fn optimize(&self, t: &DeTable<'_>, spec: &mut OptimizeSpec) -> Result<(), ScenarioError> {
        let mut d = Draft {
            spec: spec.clone(),
            method_set: None,
        };
        self.fields(&format!("[{TABLE}]"), FIELDS, t, &mut d)?;
        *spec = d.spec;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_field_table_is_well_formed() {
        table::check_fields(FIELDS);
        assert_eq!(keys()[0], ("method", FIELDS[0].doc));
    }

    #[test]
    fn every_method_is_named_in_the_docs_and_the_rule() {
        assert_eq!(
            Method::names(),
            "\"cmaes\", \"nsga2\", \"goal\" or \"basins\""
        );
        let header = include_str!("spec.rs")
            .lines()
            .find(|l| l.starts_with("//! method ="))
            .unwrap();
        let m = parse("[optimize]\nmethod = \"pso\"\n", "o.toml")
            .unwrap_err()
            .to_string();
        for method in Method::ALL {
            let quoted = format!("{:?}", method.name());
            for (what, text) in [
                ("doc", FIELDS[0].doc),
                ("header", header),
                ("message", m.as_str()),
            ] {
                assert!(
                    text.contains(&quoted),
                    "{what} does not name {quoted}: {text}"
                );
            }
        }
    }

    #[test]
    fn the_added_criteria_are_objectives() {
        let f = parse(
            "[objectives]\ncriteria = [\"comfort\", \"road_holding\"]\n\
             [optimize]\nmethod = \"nsga2\"\nobjectives = [\"comfort\", \"road_holding\", \"compliance\"]\n",
            "o.toml",
        )
        .unwrap();
        assert_eq!(
            f.spec.objectives,
            [
                Objective::COMFORT,
                Objective::ROAD_HOLDING,
                Objective::COMPLIANCE
            ]
        );
        // They serialize by name, as the fingerprint reads them.
        let json = serde_json::to_string(&f.spec.objectives).unwrap();
        assert_eq!(json, "[\"comfort\",\"road_holding\",\"compliance\"]");
        // Without a list, NSGA-II's objectives are [objectives] criteria.
        let g = parse("[objectives]\ncriteria = [\"r4\", \"comfort\"]\n", "o.toml").unwrap();
        assert_eq!(g.spec.objectives, [Objective::R4, Objective::COMFORT]);
        let e = parse("[optimize]\nobjectives = [\"r4\", \"r9\"]\n", "o.toml")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("\"comfort\", \"road_holding\", \"compliance\""),
            "{e}"
        );
    }

    #[test]
    fn defaults_without_a_table_and_errors_with_locations() {
        let f = parse("", "o.toml").unwrap();
        assert_eq!(f.spec.methods, vec![Method::Basins]);
        assert_eq!(f.spec.objectives.len(), 5);
        let f = parse(
            "[optimize]\nmethods = [\"goal\", \"nsga2\"]\nobjectives = [\"r4\", \"compliance\"]\nconstraints = [\"kc_in_range\"]\nbudget = 50\n",
            "o.toml",
        )
        .unwrap();
        assert_eq!(f.spec.methods, vec![Method::Goal, Method::Nsga2]);
        assert_eq!(
            f.spec.objectives,
            vec![Objective::R4, Objective::COMPLIANCE]
        );
        assert!(f.spec.kc_in_range);
        assert_eq!(f.spec.budget, Some(50));
        let err = |t: &str| parse(t, "o.toml").unwrap_err().to_string();
        let e = err("[optimize]\nmethod = \"sgd\"\n");
        assert!(
            e.contains("o.toml:2:") && e.contains("[optimize] method") && e.contains("sgd"),
            "{e}"
        );
        let e = err("[optimize]\nmethod = \"goal\"\nmethods = [\"goal\"]\n");
        assert!(e.contains("not both"), "{e}");
        let e = err("[optimize]\nbudget = 0\n");
        assert!(e.contains("[optimize] budget = 0"), "{e}");
        let e = err("[optimize]\nobjectives = [\"r4\"]\n");
        assert!(e.contains("at least two"), "{e}");
        let e = err("[optimize]\nconstraints = [\"r4_small\"]\n");
        assert!(e.contains("kc_in_range"), "{e}");
        let e = err("[optimize]\nfd_step = 1.0\n");
        assert!(e.contains("fd_step"), "{e}");
        let e = err("[optimize]\npopulation = 7\n");
        assert!(e.contains("even"), "{e}");
        let e = err("[optimize]\nbugdet = 3\n");
        assert!(
            e.contains("unknown field `bugdet`") && e.contains("`budget`"),
            "{e}"
        );
    }
}
