//! Whether values that each keep their rule give a model (`Model::new`): the tire's
//! calibration, the statics, the road and the step's stability are the model's to decide.
//! A model that cannot be built is a finding like any other, naming the keys it follows
//! from, so that the file's message is located where the rest are.

use super::fields::{Draft, Key};
use super::relations::Finding;
use super::road;
use crate::model::{Model, ModelError};

/// The keys of the tire's calibration and of the static wheel load it is calibrated under.
const CALIBRATION: [Key; 11] = [
    ("tire", "vertical_rate_n_per_mm"),
    ("tire", "unloaded_radius_mm"),
    ("tire", "ray_count"),
    ("tire", "ray_half_angle_deg"),
    ("tire", "interradial_ratio"),
    ("tire", "calibration_step_mm"),
    ("vehicle", "sprung_mass_kg"),
    ("vehicle", "wheel_mass_kg"),
    ("vehicle", "carrier_mass_kg"),
    ("vehicle", "rod_masses_kg"),
    ("vehicle", "gravity_m_s2"),
];

/// The joint centres: A1..A6, then B1..B5 and C1.
const POINTS: [Key; 12] = [
    ("vehicle", "a1_mm"),
    ("vehicle", "a2_mm"),
    ("vehicle", "a3_mm"),
    ("vehicle", "a4_mm"),
    ("vehicle", "a5_mm"),
    ("vehicle", "a6_mm"),
    ("vehicle", "b1_mm"),
    ("vehicle", "b2_mm"),
    ("vehicle", "b3_mm"),
    ("vehicle", "b4_mm"),
    ("vehicle", "b5_mm"),
    ("vehicle", "c1_mm"),
];

/// Why the draft (whose every value keeps its rule) gives no model, if it gives none.
pub(super) fn model_finding(d: &Draft) -> Option<Finding> {
    let err = Model::new(d.clone().into_scenario().params).err()?;
    Some(Finding::of(d, &keys_of(&err, d), err.to_string()))
}

/// The keys a model error follows from, the one most likely at fault first.
fn keys_of(err: &ModelError, d: &Draft) -> Vec<Key> {
    match err {
        ModelError::Calibration(_) => CALIBRATION.to_vec(),
        ModelError::SingularStatics | ModelError::NotFinite(_) => POINTS.to_vec(),
        ModelError::BadInertia => vec![("vehicle", "carrier_inertia_kg_m2")],
        ModelError::ZeroLength(j) => {
            let j = j.saturating_sub(1).min(5);
            vec![POINTS[j], POINTS[6 + j]]
        }
        ModelError::Road(_) => road::relation_keys(d),
        ModelError::Factor(_) => Vec::new(),
        ModelError::UnstableStep { .. } => {
            vec![("event", "step_s"), ("design", "bounds_kn_per_mm")]
        }
    }
}
