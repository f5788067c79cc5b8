//! The physics of `shared/MODEL.md`: K&C model H2, bump-event model H1, and what they share.
//!
//! [`Model`] holds everything that is the same for every candidate (geometry, mass properties,
//! the calibrated tire, the static preloads), computed once per scenario. Candidates differ
//! only by their [`Design`].

pub mod brake;
pub mod bushing;
pub mod criteria;
pub mod design;
pub mod dynamics;
pub mod evaluation;
pub mod event;
pub mod kc;
pub mod lanes;
pub mod loads;
pub mod modes;
pub mod objectives;
pub mod outcome;
pub mod params;
pub mod real;
pub mod road;
pub mod simd;
pub mod tire;

pub use design::{Design, DesignError};
pub use evaluation::Evaluation;
pub use outcome::{CarFault, Divergence, DivergenceReason, EventOutputs, Outcome};
pub use params::Params;

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};
use params::{MODULE, RODS};
use tire::{CalibrationError, TireCalibration, TireT};

/// One line element (rod 1..5 or the module): its two joint centres in the design position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Element {
    /// Carrier-side point P_j (B_j or C1), m, relative to B0.
    pub carrier: [f64; 3],
    /// Body-side point A_j, m.
    pub body: [f64; 3],
    /// Design length l0 = |A_j - P_j|, m.
    pub length: f64,
    /// Unit direction n_j = (A_j - P_j)/l0.
    pub dir: [f64; 3],
    /// Unit wrench (Pluecker line) about B0, s_j = [n_j ; P_j x n_j].
    pub wrench: [f64; 6],
}

/// Mass properties of the two bodies (MODEL.md section 4.1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MassProperties {
    /// Body mass m_A = m_a + sum m_i/2, kg.
    pub body: f64,
    /// Carrier composite mass m_C, kg.
    pub carrier: f64,
    /// Carrier centre of mass c in the carrier frame, m, relative to B0.
    pub centre: [f64; 3],
    /// Carrier inertia about B0 in its own frame, kg m^2.
    pub inertia_b0: [[f64; 3]; 3],
    /// Carrier inertia about its centre of mass, kg m^2.
    pub inertia_cm: [[f64; 3]; 3],
    /// Inverse of `inertia_cm`.
    pub inertia_cm_inv: [[f64; 3]; 3],
}

/// Why a parameter set gives no model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    #[error(
        "{0}; it follows from [tire] vertical_rate_n_per_mm, unloaded_radius_mm, ray_count, ray_half_angle_deg, interradial_ratio and calibration_step_mm, under the static wheel load of [vehicle] sprung_mass_kg, wheel_mass_kg, carrier_mass_kg, rod_masses_kg and gravity_m_s2"
    )]
    Calibration(#[from] CalibrationError),
    #[error("the element lines give no static equilibrium (their 6x6 wrench matrix is singular)")]
    SingularStatics,
    #[error("the carrier's inertia about its centre of mass is not positive definite")]
    BadInertia,
    #[error("element {0} has zero length")]
    ZeroLength(usize),
    #[error("[event] road: {0}")]
    Road(#[from] road::RoadError),
    #[error(transparent)]
    Factor(#[from] params::FactorError),
    #[error(transparent)]
    NotFinite(#[from] modes::NotFinite),
    #[error(
        "[event] step_s = {step:e}: RK4 is unstable for the stiffest design in the box (every k = {k_max} kN/mm): its fastest mode, {what}, has |lambda| = {lambda:.3e} 1/s, so step_s must be at most {limit:.3e} s (|lambda| step_s <= {RK4_STABLE_STEP})"
    )]
    UnstableStep {
        step: f64,
        k_max: f64,
        what: String,
        lambda: f64,
        limit: f64,
    },
}

impl ModelError {
    /// The fault of a candidate's car that this error is (MODEL.md 2.1).
    pub fn car_fault(&self) -> CarFault {
        match self {
            Self::ZeroLength(j) => CarFault::ZeroLength {
                element: j.saturating_sub(1),
            },
            Self::SingularStatics => CarFault::SingularStatics,
            Self::BadInertia => CarFault::Inertia,
            Self::Calibration(_) => CarFault::Tire,
            Self::Road(_) => CarFault::Road,
            _ => CarFault::Other,
        }
    }
}

/// Largest |lambda| dt classic RK4 is given: its stability region holds the left half disc
/// of radius 2.5 (it reaches -2.79 on the real axis and +-2.83 on the imaginary one).
pub const RK4_STABLE_STEP: f64 = 2.5;

/// Everything candidates share, computed once per scenario.
#[derive(Clone, Debug)]
pub struct Model {
    pub params: Params,
    /// Rods 1..5 then the module.
    pub elements: [Element; 6],
    pub mass: MassProperties,
    pub tire: TireCalibration,
    /// Static tensions T_j0 of the six elements, N (the module's is -F_sp0).
    pub preload: [f64; 6],
    /// Wheel spin rate omega_s = v / r_w, rad/s.
    pub spin_rate: f64,
    /// The K&C rig in the dual basis of the element lines, for the f32 solve (the kernel's
    /// and its CPU mirror's), built once here.
    pub basis: kc::DualBasis,
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// |r|^2 I - r r^T: the inertia of a unit point mass at r.
fn point_inertia(r: [f64; 3]) -> Matrix3<f64> {
    let v = Vector3::from(r);
    Matrix3::identity() * v.norm_squared() - v * v.transpose()
}

fn to_rows(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    [0, 1, 2].map(|i| [0, 1, 2].map(|j| m[(i, j)]))
}

impl Model {
    /// The model of a scenario, with RK4's stability at its step checked over the design box.
    pub fn new(params: Params) -> Result<Self, ModelError> {
        let model = Self::derive(params)?;
        model.check_step()?;
        Ok(model)
    }

    /// The car of `design` on this model's event (MODEL.md 2.1): this model where every
    /// factor is at the scenario's value (bit for bit), else the scenario with the design's
    /// factors put in and everything derived from the car derived again (mass properties,
    /// preloads, the tire's calibration, l0 and n, the K&C rig). An error is a car with no
    /// solution, which flags its candidate only.
    pub fn car(&self, design: &Design) -> Result<std::borrow::Cow<'_, Model>, ModelError> {
        let space = &self.params.design;
        let mut values = design.factor_values(space).zip(&space.factors);
        if values.all(|(x, f)| f.at_baseline(x)) {
            return Ok(std::borrow::Cow::Borrowed(self));
        }
        let values: Vec<f64> = design.factor_values(space).collect();
        let mut params = params::car_params(&self.params, &space.factors, &values)?;
        // The car is fixed: its own design is k alone, so asking it for a car again gives it.
        params.design.factors.clear();
        Ok(std::borrow::Cow::Owned(Self::derive(params)?))
    }

    /// Everything derived from `params`, without the step's check (a candidate's car whose
    /// step is unstable diverges in its own row).
    fn derive(params: Params) -> Result<Self, ModelError> {
        let v = &params.vehicle;
        let mut elements = [Element {
            carrier: [0.0; 3],
            body: [0.0; 3],
            length: 0.0,
            dir: [0.0; 3],
            wrench: [0.0; 6],
        }; 6];
        for (j, el) in elements.iter_mut().enumerate() {
            let (p, a) = (v.carrier_points[j], v.body_points[j]);
            let d = [a[0] - p[0], a[1] - p[1], a[2] - p[2]];
            let l = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if l <= 0.0 {
                return Err(ModelError::ZeroLength(j + 1));
            }
            let n = d.map(|c| c / l);
            let m = cross(p, n);
            *el = Element {
                carrier: p,
                body: a,
                length: l,
                dir: n,
                wrench: [n[0], n[1], n[2], m[0], m[1], m[2]],
            };
        }

        road::Road::of_event(&params.event)?
            .check(params.tire.ray_half_angle, params.tire.unloaded_radius)?;
        let mass = mass_properties(&params)?;
        let load = (mass.body + mass.carrier) * v.gravity;
        let tire = tire::calibrate(&params.tire, load)?;
        let preload = preloads(&params, &elements, &mass, &tire)?;
        let spin_rate = params.event.speed / v.moment_arm;
        // The lines are independent: the statics above solved by the same matrix.
        let basis = kc::DualBasis::new(&elements, &params, tire.vertical_rate)
            .ok_or(ModelError::SingularStatics)?;
        Ok(Self {
            params,
            elements,
            mass,
            tire,
            preload,
            spin_rate,
            basis,
        })
    }

    /// RK4 at the scenario's step must be stable for every design in the box, or every
    /// candidate would diverge: checked on the stiffest corner, by the fastest eigenvalue of
    /// the model linearized at rest and by the damper stroke's rate on the damper's steepest
    /// branch, k_tm / c_min (at rest the Jacobian sees only the branches at zero speed).
    fn check_step(&self) -> Result<(), ModelError> {
        let k_max = self.params.design.bounds[1];
        let stiffest = Design::unchecked([k_max; RODS]);
        let modes = modes::analyse(self, &stiffest)?;
        let (mut lambda, mut what) = modes.fastest().map_or((0.0, String::new()), |m| {
            (m.eigenvalue.norm(), m.label.to_string())
        });
        let md = &self.params.module;
        let c_min = [md.damper_extension, md.damper_compression]
            .iter()
            .flat_map(|b| [b.low, b.high])
            .fold(f64::INFINITY, f64::min);
        let damper = md.top_mount_rate / c_min;
        if damper > lambda {
            (lambda, what) = (damper, "the damper stroke on its steepest branch".into());
        }
        let step = self.params.event.step;
        if lambda * step > RK4_STABLE_STEP {
            return Err(ModelError::UnstableStep {
                step,
                k_max: k_max / params::KN_PER_MM,
                what,
                lambda,
                limit: RK4_STABLE_STEP / lambda,
            });
        }
        Ok(())
    }

    /// The paper's car and bump.
    pub fn paper() -> Self {
        Self::new(Params::default()).expect("the built-in parameters give a model")
    }

    /// Spring preload F_sp0 of the module's spring path, N (compression positive).
    pub fn spring_preload(&self) -> f64 {
        -self.preload[MODULE]
    }

    /// Whether its study asks for brake_band (MODEL.md 5.1), computed with the K&C.
    pub fn computes_brake_band(&self) -> bool {
        self.params.kc.brake_band
    }

    /// Rod damping coefficients c_i = beta_b,i k_i, N s/m.
    pub fn rod_damping(&self, d: &Design) -> [f64; RODS] {
        let beta = &self.params.bushings.loss_factor;
        std::array::from_fn(|i| beta[i] * d.k()[i])
    }
}

fn mass_properties(p: &Params) -> Result<MassProperties, ModelError> {
    let v = &p.vehicle;
    let half: f64 = v.rod_masses.iter().sum::<f64>() / 2.0;
    let body = v.sprung_mass + half;
    let carrier = v.carrier_mass + v.wheel_mass + half;
    let mut moment = Vector3::from(v.carrier_cg) * v.carrier_mass;
    for (i, m) in v.rod_masses.iter().enumerate() {
        moment += Vector3::from(v.carrier_points[i]) * (m / 2.0);
    }
    let centre = moment / carrier;
    let [ixx, iyy, izz, ixy, ixz, iyz] = v.carrier_inertia;
    let i_cg = Matrix3::new(ixx, -ixy, -ixz, -ixy, iyy, -iyz, -ixz, -iyz, izz);
    let iw = v.wheel_inertia_xx_zz;
    let mut i_b0 = i_cg
        + point_inertia(v.carrier_cg) * v.carrier_mass
        + Matrix3::from_diagonal(&Vector3::new(iw, 0.0, iw));
    for (i, m) in v.rod_masses.iter().enumerate() {
        i_b0 += point_inertia(v.carrier_points[i]) * (m / 2.0);
    }
    let c = [centre.x, centre.y, centre.z];
    let i_cm = i_b0 - point_inertia(c) * carrier;
    let inv = i_cm.cholesky().ok_or(ModelError::BadInertia)?.inverse();
    Ok(MassProperties {
        body,
        carrier,
        centre: c,
        inertia_b0: to_rows(&i_b0),
        inertia_cm: to_rows(&i_cm),
        inertia_cm_inv: to_rows(&inv),
    })
}

/// Static element tensions: sum_j T_j0 s_j + tire wrench + carrier gravity wrench = 0, with the
/// tire force as the dynamic tire computes it at the design state, so rest is exact.
fn preloads(
    p: &Params,
    elements: &[Element; 6],
    mass: &MassProperties,
    cal: &TireCalibration,
) -> Result<[f64; 6], ModelError> {
    let tire = TireT::<f64>::new(&p.tire, cal.k_r, cal.h0);
    let hub = [0.0, tire.flat_road_force(0.0, 0.0)];
    let s = Matrix6::from_fn(|i, j| elements[j].wrench[i]);
    let g = mass.carrier * p.vehicle.gravity;
    let gm = cross(mass.centre, [0.0, 0.0, -g]);
    let w = Vector6::new(hub[0], 0.0, hub[1] - g, gm[0], gm[1], gm[2]);
    let t = s.lu().solve(&(-w)).ok_or(ModelError::SingularStatics)?;
    Ok([t[0], t[1], t[2], t[3], t[4], t[5]])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rod_lengths_and_masses_match_model_md() {
        let m = Model::paper();
        let l: Vec<f64> = m.elements.iter().map(|e| e.length * 1e3).collect();
        for (got, want) in l.iter().zip([444.5, 314.0, 246.0, 246.5, 297.5, 472.1]) {
            assert!((got - want).abs() < 0.06, "{got} vs {want}");
        }
        assert!((m.mass.body - 454.9).abs() < 1e-9);
        assert!((m.mass.carrier - 38.9).abs() < 1e-9);
    }

    #[test]
    fn tire_calibration_matches_model_md() {
        let m = Model::paper();
        assert!((m.tire.k_r - 5.98e3).abs() < 0.01e3, "k_r = {}", m.tire.k_r);
        assert!((m.tire.static_deflection - 26.0e-3).abs() < 0.1e-3);
        assert!((m.tire.h0 - 0.290).abs() < 0.1e-3);
        assert!((m.tire.load - 4844.2).abs() < 0.1);
        let t = TireT::<f64>::new(&m.params.tire, m.tire.k_r, m.tire.h0);
        for (d_mm, f_kn) in [
            (5.0, 0.41),
            (10.0, 1.16),
            (20.0, 3.27),
            (30.0, 6.01),
            (40.0, 9.26),
        ] {
            let f = t.flat_force(d_mm * 1e-3) / 1e3;
            assert!((f - f_kn).abs() < 0.006, "{d_mm} mm: {f} kN vs {f_kn}");
        }
    }

    #[test]
    fn preloads_balance_the_body_too() {
        let m = Model::paper();
        let (mut fx, mut fz) = (0.0, 0.0);
        for (e, t) in m.elements.iter().zip(m.preload) {
            fx -= t * e.dir[0];
            fz -= t * e.dir[2];
        }
        let g = m.mass.body * m.params.vehicle.gravity;
        assert!(fx.abs() < 1e-9, "{fx}");
        assert!((fz - g).abs() < 1e-9, "{fz} vs {g}");
        // The spring carries most of the body's weight.
        assert!(m.spring_preload() > 0.5 * g, "{}", m.spring_preload());
    }
}
