//! One evaluated candidate as one result row: the single serde type behind every `--json`
//! output and every results file (CSV and Parquet columns are its flattened fields).
//!
//! JSON of a row (units in the names; a diverged candidate has `null` for every dynamic
//! number, and an event that was not run, as in `silentblock kc`, has no dynamic fields):
//!
//! ```text
//! { "index": 0, "design_kN_per_mm": [5, 8, 1.5, 3, 1.5], "design_u": [..5],
//!   "criteria": { "r1": { "response_deg", "range_deg": [lo, hi], "in_range", "residual" },
//!                 "r2": .., "r3": .., "r5": .. },
//!   "longitudinal_compliance_mm_per_kN",
//!   "bushing_static_deflection_mm": [..5], "bushing_tangent_kN_per_mm": [..5],
//!       (progressive bushings only, MODEL.md 1.3: each rod's deflection and tangent at rest)
//!   "brake_band_m_s_per_kN", "brake_peak_m_s_per_kN", "brake_peak_hz",
//!       (only where the study asks for brake_band, MODEL.md 5.1)
//!   "status": "ok" | "diverged", "diverged_at_step", "diverged_reason",
//!   "r4", "var_a_z_m2_per_s4", "peak_abs_a_x_m_per_s2", "tire_fz_min_N", "tire_fz_max_N",
//!   "tire_fz_std_N", "module_extension_min_mm", "module_extension_max_mm",
//!   "bumper_engaged", "rebound_engaged", "rod_peak_tension_N": [..5],
//!   "bushing_deflection_peak_mm": [..5], "deflection_mm",
//!   "backend", "precision": "f64" | "f32",
//!   "relative": { "r1", .., "r5", "gamma" } }
//!       (only a sweep with a reference design: `run::sweep::relative`)
//! ```

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::backend::{Evaluation, Precision};
use crate::model::criteria::CriterionId;
use crate::model::kc::{CriterionResult, KcResult};
use crate::model::params::DesignSpace;
use crate::model::{Design, Outcome};

/// One K&C criterion: response, recommended range, whether it is inside, residual.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CriterionRow {
    pub response_deg: f64,
    pub range_deg: [f64; 2],
    pub in_range: bool,
    /// (target - response)^2, deg^2 (paper eq. 3).
    pub residual: f64,
}

impl From<&CriterionResult> for CriterionRow {
    fn from(c: &CriterionResult) -> Self {
        Self {
            response_deg: c.response.to_degrees(),
            range_deg: c.range.map(f64::to_degrees),
            in_range: c.in_range,
            residual: c.residual,
        }
    }
}

/// The four K&C criteria (MODEL.md section 3), each a field named by its registry id.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CriteriaRow {
    pub r1: CriterionRow,
    pub r2: CriterionRow,
    pub r3: CriterionRow,
    pub r5: CriterionRow,
}

impl CriteriaRow {
    /// Where criterion `c` is in the row; None for a criterion without a K&C range.
    fn field(c: CriterionId) -> Option<fn(&CriteriaRow) -> &CriterionRow> {
        match c {
            CriterionId::R1 => Some(|r| &r.r1),
            CriterionId::R2 => Some(|r| &r.r2),
            CriterionId::R3 => Some(|r| &r.r3),
            CriterionId::R5 => Some(|r| &r.r5),
            _ => None,
        }
    }

    /// The criteria that are K&C responses against a recommended range (r1, r2, r3, r5), in
    /// registry order: those the row holds a [`CriterionRow`] for.
    pub fn criteria() -> impl Iterator<Item = CriterionId> {
        CriterionId::ALL
            .into_iter()
            .filter(|&c| Self::field(c).is_some())
    }

    /// Criterion `c`'s response, range and residual; None for a criterion not among
    /// [`CriteriaRow::criteria`].
    pub fn get(&self, c: CriterionId) -> Option<&CriterionRow> {
        Self::field(c).map(|f| f(self))
    }

    /// The result column of `field` (a [`CriterionRow`] field: `response_deg`, `in_range`,
    /// `residual`) of criterion `c`, e.g. `criteria_r1_in_range`.
    pub fn column(c: CriterionId, field: &str) -> String {
        format!("criteria_{c}_{field}")
    }
}

/// Whether the bump event finished: stored as its lower-case name, `ok` or `diverged`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Status {
    Ok,
    Diverged,
    /// The candidate's car has no solution (a design factor's value, MODEL.md 2.1).
    #[serde(rename = "no_car")]
    NoCar,
}

impl Status {
    /// The status of an event's outcome.
    pub fn of(o: &Outcome) -> Self {
        match o {
            _ if o.is_ok() => Status::Ok,
            _ if o.car_fault().is_some() => Status::NoCar,
            _ => Status::Diverged,
        }
    }

    /// Its name, as stored (the `status` column's strings).
    pub fn name(self) -> &'static str {
        match self {
            Status::Ok => "ok",
            Status::Diverged => "diverged",
            Status::NoCar => "no_car",
        }
    }

    /// Whether a stored `status` cell says ok.
    pub fn is_ok_cell(cell: Option<&str>) -> bool {
        cell == Some(Status::Ok.name())
    }
}

/// The bump event's status and outputs (MODEL.md 4.7); every number None when it diverged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DynamicRow {
    pub status: Status,
    /// The first bad sample of a diverged event.
    pub diverged_at_step: Option<u32>,
    /// Which state or limit it crossed, in words.
    pub diverged_reason: Option<String>,
    /// r4 = var(a_x), (m/s^2)^2.
    pub r4: Option<f64>,
    pub var_a_z_m2_per_s4: Option<f64>,
    pub peak_abs_a_x_m_per_s2: Option<f64>,
    #[serde(rename = "tire_fz_min_N")]
    pub tire_fz_min_n: Option<f64>,
    #[serde(rename = "tire_fz_max_N")]
    pub tire_fz_max_n: Option<f64>,
    #[serde(rename = "tire_fz_std_N")]
    pub tire_fz_std_n: Option<f64>,
    pub module_extension_min_mm: Option<f64>,
    pub module_extension_max_mm: Option<f64>,
    pub bumper_engaged: Option<bool>,
    pub rebound_engaged: Option<bool>,
    #[serde(rename = "rod_peak_tension_N")]
    pub rod_peak_tension_n: Option<[f64; 5]>,
    /// Peak deflection of each rod's bushings, max_t |e_i(t)|, mm.
    pub bushing_deflection_peak_mm: Option<[f64; 5]>,
    /// The largest of them: the `deflection` criterion, mm.
    pub deflection_mm: Option<f64>,
}

impl From<&Outcome> for DynamicRow {
    fn from(o: &Outcome) -> Self {
        let out = o.outputs();
        let num = |f: fn(&crate::model::EventOutputs) -> f64| out.map(f);
        Self {
            status: Status::of(o),
            diverged_at_step: o.divergence().map(|d| d.step),
            diverged_reason: o.divergence().map(|d| d.describe()),
            r4: num(|e| e.r4),
            var_a_z_m2_per_s4: num(|e| e.var_a_z),
            peak_abs_a_x_m_per_s2: num(|e| e.peak_abs_a_x),
            tire_fz_min_n: num(|e| e.tire_fz_min),
            tire_fz_max_n: num(|e| e.tire_fz_max),
            tire_fz_std_n: num(|e| e.tire_fz_std),
            module_extension_min_mm: num(|e| e.module_ext_min * 1e3),
            module_extension_max_mm: num(|e| e.module_ext_max * 1e3),
            bumper_engaged: out.map(|e| e.bumper_engaged),
            rebound_engaged: out.map(|e| e.rebound_engaged),
            rod_peak_tension_n: out.map(|e| e.rod_peak_tension),
            bushing_deflection_peak_mm: out.map(|e| e.rod_peak_deflection.map(|x| x * 1e3)),
            deflection_mm: num(|e| e.peak_deflection() * 1e3),
        }
    }
}

/// What progressive bushings do to a design at rest (MODEL.md 4.2, 1.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BushingRow {
    /// Each rod's static deflection delta_i0 from the unloaded bushing under its preload, mm.
    pub bushing_static_deflection_mm: [f64; 5],
    /// Each rod's tangent stiffness at that deflection, kN/mm.
    #[serde(rename = "bushing_tangent_kN_per_mm")]
    pub bushing_tangent_kn_per_mm: [f64; 5],
}

impl From<&crate::model::bushing::Statics> for BushingRow {
    fn from(s: &crate::model::bushing::Statics) -> Self {
        use crate::model::params::{KN_PER_MM, MM};
        Self {
            bushing_static_deflection_mm: s.deflection.map(|x| x / MM),
            bushing_tangent_kn_per_mm: s.tangent.map(|x| x / KN_PER_MM),
        }
    }
}

/// The column-name prefixes of [`BushingRow`]: the columns only a progressive study's parts
/// have.
pub const BUSHING_COLUMNS: [&str; 2] = [
    "bushing_static_deflection_mm_",
    "bushing_tangent_kN_per_mm_",
];

/// brake_band (MODEL.md 5.1): the carrier's fore-aft velocity relative to the body per kN of
/// harmonic braking force, its RMS over 5-20 Hz and its peak on that grid. Like the K&C, it
/// depends on the car, not on the event.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BrakeRow {
    #[serde(rename = "brake_band_m_s_per_kN")]
    pub brake_band_m_s_per_kn: f64,
    #[serde(rename = "brake_peak_m_s_per_kN")]
    pub brake_peak_m_s_per_kn: f64,
    pub brake_peak_hz: f64,
}

impl From<&crate::model::brake::BrakeBand> for BrakeRow {
    fn from(b: &crate::model::brake::BrakeBand) -> Self {
        Self {
            brake_band_m_s_per_kn: b.band,
            brake_peak_m_s_per_kn: b.peak,
            brake_peak_hz: b.peak_hz,
        }
    }
}

/// The columns of [`BrakeRow`]: only a study that asks for brake_band has them.
pub const BRAKE_COLUMNS: [&str; 3] = [
    "brake_band_m_s_per_kN",
    "brake_peak_m_s_per_kN",
    "brake_peak_hz",
];

/// Numbers by name, in order; a JSON object in rows: a design's factor values
/// ([`Named::factors_of`]), a row's values relative to a sweep's reference design.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Named(pub Vec<(String, f64)>);

impl Named {
    /// The factor values of `design`, by name in the study's order; None where the study has
    /// no factors.
    pub fn factors_of(design: &Design, space: &DesignSpace) -> Option<Self> {
        (!space.factors.is_empty()).then(|| {
            Self(
                space
                    .factors
                    .iter()
                    .map(|f| f.name.clone())
                    .zip(design.factor_values(space))
                    .collect(),
            )
        })
    }
}

impl Serialize for Named {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeMap;
        let mut m = s.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Named {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = Named;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a map of names to numbers")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut a: A,
            ) -> Result<Self::Value, A::Error> {
                let mut out = Vec::new();
                while let Some((k, v)) = a.next_entry::<String, f64>()? {
                    out.push((k, v));
                }
                Ok(Named(out))
            }
        }
        d.deserialize_map(Visit)
    }
}

/// One evaluated candidate.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultRow {
    /// The candidate's position in its batch (a sweep's sample index).
    pub index: u64,
    /// k1..k5, kN/mm.
    #[serde(rename = "design_kN_per_mm")]
    pub design_kn_per_mm: [f64; 5],
    /// The normalized logarithmic design variable u in [0,1]^5 (MODEL.md section 2).
    pub design_u: [f64; 5],
    /// The design factors' values in their own terms (MODEL.md 2.1), by name in file order;
    /// absent for a study without factors. In a part they are the columns `factor_<name>`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub factors: Option<Named>,
    pub criteria: CriteriaRow,
    /// q_x / f_x in the driving case, mm/kN.
    #[serde(rename = "longitudinal_compliance_mm_per_kN")]
    pub longitudinal_compliance_mm_per_kn: f64,
    /// The bushings at rest; present for progressive bushings only (MODEL.md 1.3), so the
    /// rows and columns of a linear study are those they always were.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub bushings: Option<BushingRow>,
    /// brake_band; present only where the study asks for it (MODEL.md 5.1), so the rows and
    /// columns of a study without it are those they always were.
    #[serde(flatten, default, skip_serializing_if = "Option::is_none")]
    pub brake: Option<BrakeRow>,
    /// The bump event; absent where it was not run.
    #[serde(flatten)]
    pub dynamic: Option<DynamicRow>,
    /// What evaluated it, e.g. `cpu (rayon, f64)`.
    pub backend: String,
    pub precision: Precision,
    /// The criteria relative to a sweep's reference design on the row's own car and event
    /// (`[sweep] reference_kn_per_mm`, `run::sweep::relative`): each objective criterion's
    /// ratio, then gamma, by name; absent without one. In a part they are the columns
    /// `relative_<name>`, after the factors'.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative: Option<Named>,
}

/// Where a row's numbers came from.
#[derive(Clone, Debug)]
pub struct Source {
    pub backend: String,
    pub precision: Precision,
}

impl Source {
    /// The source of rows that `backend` evaluated.
    pub fn of(backend: &dyn crate::backend::Backend) -> Self {
        Self {
            backend: backend.describe(),
            precision: backend.precision(),
        }
    }
}

impl ResultRow {
    /// The row of a K&C evaluation alone (no bump event).
    pub fn kc_only(
        index: u64,
        design: &Design,
        kc: &KcResult,
        space: &DesignSpace,
        source: &Source,
    ) -> Self {
        Self {
            index,
            design_kn_per_mm: design.kn_per_mm(),
            design_u: {
                let u = design.to_unit(space);
                std::array::from_fn(|i| u[i])
            },
            factors: Named::factors_of(design, space),
            criteria: CriteriaRow {
                r1: (&kc.r1).into(),
                r2: (&kc.r2).into(),
                r3: (&kc.r3).into(),
                r5: (&kc.r5).into(),
            },
            longitudinal_compliance_mm_per_kn: kc.longitudinal_compliance * 1e6,
            bushings: kc.bushings.as_ref().map(BushingRow::from),
            brake: kc.brake.as_ref().map(BrakeRow::from),
            dynamic: None,
            backend: source.backend.clone(),
            precision: source.precision,
            relative: None,
        }
    }

    /// The row of a full evaluation.
    pub fn new(index: u64, e: &Evaluation, space: &DesignSpace, source: &Source) -> Self {
        Self {
            dynamic: Some((&e.dynamic).into()),
            ..Self::kc_only(index, &e.design, &e.kc, space, source)
        }
    }

    /// The rows of a batch, indexed from 0.
    pub fn batch(evals: &[Evaluation], space: &DesignSpace, source: &Source) -> Vec<Self> {
        evals
            .iter()
            .enumerate()
            .map(|(i, e)| Self::new(i as u64, e, space, source))
            .collect()
    }

    /// The row as one JSON object.
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self).expect("a row serializes")
    }

    /// Every field as a flat column: nested objects joined with `_`
    /// (`criteria_r1_response_deg`), arrays numbered from 1 (`design_kN_per_mm_1`), in field
    /// order. The columns of CSV and Parquet results.
    pub fn columns(&self) -> Vec<(String, Value)> {
        let mut out = Vec::new();
        flatten("", &self.to_json(), &mut out);
        out
    }

    /// The numeric outputs of the row (not its inputs: index, design, ranges), by column
    /// name, in column order; None where the row has no such number (a diverged event, or
    /// NaN, which JSON writes as null). What verification compares, so an output is compared
    /// as soon as it is a field.
    /// The bushings' columns are left out of a row without them (linear bushings), and
    /// brake_band's of a row without it.
    pub fn outputs(&self) -> Vec<(&'static str, Option<f64>)> {
        let columns: std::collections::HashMap<String, Value> =
            self.columns().into_iter().collect();
        numeric_outputs()
            .iter()
            .filter(|name| self.bushings.is_some() || !is_bushing_column(name))
            .filter(|name| self.brake.is_some() || !is_brake_column(name))
            .map(|name| (name.as_str(), columns.get(name).and_then(Value::as_f64)))
            .collect()
    }
}

/// Whether `name` is a column of [`BushingRow`].
pub fn is_bushing_column(name: &str) -> bool {
    BUSHING_COLUMNS.iter().any(|p| name.starts_with(p))
}

/// Whether `name` is a column of [`BrakeRow`].
pub fn is_brake_column(name: &str) -> bool {
    BRAKE_COLUMNS.contains(&name)
}

/// The names of the numeric output columns, read off a row whose every field is filled.
fn numeric_outputs() -> &'static [String] {
    static NAMES: std::sync::OnceLock<Vec<String>> = std::sync::OnceLock::new();
    NAMES.get_or_init(|| {
        full_row_template()
            .columns()
            .into_iter()
            .filter(|(name, v)| {
                v.is_number()
                    && name != "index"
                    && name != "diverged_at_step"
                    && !name.starts_with("design_")
                    && !name.contains("range_deg")
            })
            .map(|(name, _)| name)
            .collect()
    })
}

/// A row with every field filled, the dynamic ones included (which no real row has: an event
/// either diverged or has outputs): the template that column names and types are read from.
/// Whole numbers are integers in its JSON, every other number a fraction.
pub(crate) fn full_row_template() -> ResultRow {
    let c = CriterionRow {
        response_deg: 0.5,
        range_deg: [0.5, 0.5],
        in_range: false,
        residual: 0.5,
    };
    let x = Some(0.5);
    ResultRow {
        index: 1,
        design_kn_per_mm: [0.5; 5],
        design_u: [0.5; 5],
        // In a part the factors are columns of their own, not the row's.
        factors: None,
        criteria: CriteriaRow {
            r1: c.clone(),
            r2: c.clone(),
            r3: c.clone(),
            r5: c,
        },
        longitudinal_compliance_mm_per_kn: 0.5,
        bushings: Some(BushingRow {
            bushing_static_deflection_mm: [0.5; 5],
            bushing_tangent_kn_per_mm: [0.5; 5],
        }),
        brake: Some(BrakeRow {
            brake_band_m_s_per_kn: 0.5,
            brake_peak_m_s_per_kn: 0.5,
            brake_peak_hz: 0.5,
        }),
        dynamic: Some(DynamicRow {
            status: Status::Ok,
            diverged_at_step: Some(1),
            diverged_reason: Some(String::new()),
            r4: x,
            var_a_z_m2_per_s4: x,
            peak_abs_a_x_m_per_s2: x,
            tire_fz_min_n: x,
            tire_fz_max_n: x,
            tire_fz_std_n: x,
            module_extension_min_mm: x,
            module_extension_max_mm: x,
            bumper_engaged: Some(false),
            rebound_engaged: Some(false),
            rod_peak_tension_n: Some([0.5; 5]),
            bushing_deflection_peak_mm: Some([0.5; 5]),
            deflection_mm: x,
        }),
        backend: String::new(),
        precision: Precision::F64,
        // In a part the relative values are columns of their own, like the factors.
        relative: None,
    }
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}_{k}")
        }
    };
    match v {
        Value::Object(map) => {
            for (k, x) in map {
                flatten(&join(k), x, out);
            }
        }
        Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                flatten(&join(&(i + 1).to_string()), x, out);
            }
        }
        _ => out.push((prefix.to_string(), v.clone())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::{Divergence, EventOutputs, Model};

    fn source() -> Source {
        Source {
            backend: "cpu".into(),
            precision: Precision::F64,
        }
    }

    fn c0_kc() -> (Model, Design, KcResult) {
        let m = Model::paper();
        let d = Design::baseline(&m.params.design);
        let kc = crate::model::kc::evaluate(&m, &d);
        (m, d, kc)
    }

    #[test]
    fn kc_only_row_has_the_kc_schema_and_no_event() {
        let (m, d, kc) = c0_kc();
        let v = ResultRow::kc_only(3, &d, &kc, &m.params.design, &source()).to_json();
        for key in [
            "design_kN_per_mm",
            "criteria",
            "longitudinal_compliance_mm_per_kN",
        ] {
            assert!(v.get(key).is_some(), "{key}");
        }
        for key in ["response_deg", "range_deg", "in_range", "residual"] {
            assert!(v["criteria"]["r5"].get(key).is_some(), "{key}");
        }
        assert_eq!(v["index"], 3);
        assert!(v.get("status").is_none() && v.get("r4").is_none());
        assert_eq!(v["precision"], "f64");
    }

    #[test]
    fn the_k_and_c_criteria_are_the_row_s_fields_and_read_their_residual() {
        let names: Vec<&str> = CriteriaRow::criteria().map(|c| c.name()).collect();
        assert_eq!(names, ["r1", "r2", "r3", "r5"]);
        let columns: Vec<String> = full_row_template()
            .columns()
            .into_iter()
            .map(|(name, _)| name)
            .collect();
        let residuals: Vec<&String> = columns
            .iter()
            .filter(|n| n.starts_with("criteria_") && n.ends_with("_residual"))
            .collect();
        assert_eq!(residuals.len(), names.len(), "{residuals:?}");
        let (m, design, kc) = c0_kc();
        let e = Evaluation {
            design,
            kc,
            dynamic: Outcome::Diverged(Divergence::from_code(41, 22)),
        };
        let row = ResultRow::new(0, &e, &m.params.design, &source());
        for c in CriteriaRow::criteria() {
            assert_eq!(CriteriaRow::column(c, "residual"), c.entry().column, "{c}");
            for field in ["response_deg", "in_range", "range_deg_1"] {
                let name = CriteriaRow::column(c, field);
                assert!(columns.contains(&name), "{name}");
            }
            assert_eq!(
                row.criteria.get(c).unwrap().residual,
                c.value(&e, &m),
                "{c}"
            );
        }
        assert!(row.criteria.get(CriterionId::R4).is_none());
        assert!(row.criteria.get(CriterionId::COMPLIANCE).is_none());
    }

    #[test]
    fn a_diverged_row_has_no_dynamic_numbers() {
        let (m, d, kc) = c0_kc();
        let e = Evaluation {
            design: d,
            kc,
            dynamic: Outcome::Diverged(Divergence::from_code(41, 22)),
        };
        let row = ResultRow::new(0, &e, &m.params.design, &source());
        let v = row.to_json();
        assert_eq!(v["status"], "diverged");
        assert_eq!(row.dynamic.as_ref().unwrap().status, Status::Diverged);
        // The names on disk are the enum's, both ways.
        for s in [Status::Ok, Status::Diverged] {
            assert_eq!(serde_json::to_value(s).unwrap(), s.name());
            assert_eq!(
                serde_json::from_value::<Status>(s.name().into()).unwrap(),
                s
            );
        }
        assert!(Status::is_ok_cell(Some("ok")) && !Status::is_ok_cell(Some("diverged")));
        assert_eq!(v["diverged_at_step"], 41);
        assert_eq!(v["diverged_reason"], "rod 3 extension past its limit");
        assert!(v["r4"].is_null() && v["rod_peak_tension_N"].is_null());
        assert!(v["bushing_deflection_peak_mm"].is_null() && v["deflection_mm"].is_null());
        assert!(row.outputs().iter().any(|(n, x)| *n == "r4" && x.is_none()));
        // And it reads back.
        let back: ResultRow = serde_json::from_value(v).unwrap();
        assert_eq!(back, row);
    }

    #[test]
    fn columns_are_the_flattened_fields_and_outputs_exclude_the_inputs() {
        let (m, d, kc) = c0_kc();
        let out = EventOutputs {
            r4: 0.41,
            var_a_z: 0.55,
            peak_abs_a_x: 2.0,
            tire_fz_min: 184.0,
            tire_fz_max: 9691.0,
            tire_fz_std: 919.0,
            module_ext_min: -0.023,
            module_ext_max: 0.0097,
            bumper_engaged: false,
            rebound_engaged: true,
            rod_peak_tension: [1.0, 2.0, 3.0, 4.0, 5.0],
            rod_peak_deflection: [1e-3, 2e-3, 5e-3, 4e-3, 3e-3],
        };
        let e = Evaluation {
            design: d,
            kc,
            dynamic: Outcome::Ok(out),
        };
        let row = ResultRow::new(7, &e, &m.params.design, &source());
        let cols = row.columns();
        let names: Vec<&str> = cols.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names[0], "index");
        assert!(names.contains(&"design_kN_per_mm_5"));
        assert!(names.contains(&"criteria_r3_range_deg_2"));
        assert!(names.contains(&"module_extension_min_mm"));
        assert_eq!(names.last(), Some(&"precision"));
        let outputs = row.outputs();
        let get = |n: &str| outputs.iter().find(|(k, _)| *k == n).map(|(_, v)| *v);
        assert_eq!(get("r4"), Some(Some(0.41)));
        assert_eq!(get("rod_peak_tension_N_4"), Some(Some(4.0)));
        let mm = |n: &str| get(n).flatten().unwrap_or_else(|| panic!("{n}"));
        assert!((mm("bushing_deflection_peak_mm_2") - 2.0).abs() < 1e-12);
        assert!(
            (mm("deflection_mm") - 5.0).abs() < 1e-12,
            "the largest rod's"
        );
        let ext = get("module_extension_min_mm").flatten().unwrap();
        assert!((ext + 23.0).abs() < 1e-9, "{ext}");
        assert!(get("criteria_r1_response_deg").is_some());
        for input in [
            "index",
            "design_u_1",
            "criteria_r1_range_deg_1",
            "rebound_engaged",
        ] {
            assert_eq!(get(input), None, "{input} is not an output");
        }
    }

    /// Each criterion's column holds the criterion (in the column's unit): read back by the
    /// registry's `from_column`, it is the criterion's value.
    #[test]
    fn every_criterion_round_trips_through_its_column() {
        use crate::model::criteria;
        // A study that asks for brake_band, so that every criterion has its column.
        let mut p = crate::model::Params::default();
        p.kc.brake_band = true;
        let m = Model::new(p).unwrap();
        let e = Evaluation::reference(&m, &Design::baseline(&m.params.design));
        let r = criteria::of(&e, &m).unwrap();
        let columns = ResultRow::new(0, &e, &m.params.design, &source()).columns();
        for c in CriterionId::ALL {
            let x = columns
                .iter()
                .find(|(name, _)| name == c.entry().column)
                .and_then(|(_, v)| v.as_f64())
                .unwrap_or_else(|| panic!("no column {}", c.entry().column));
            let back = c.from_column(x, &m);
            assert!((back - r[c.index()]).abs() <= 1e-15 * back.abs(), "{c}");
        }
    }
}
