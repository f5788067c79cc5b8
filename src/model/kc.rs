//! H2, the elastokinematic (K&C rig) model (MODEL.md section 3): the 6x6 stiffness at the
//! wheel centre, the three load cases, the compliance steer and camber criteria.

use nalgebra::{Matrix6, Vector6};

use super::params::{Criterion, MODULE, RODS};
use super::{Design, Model};

/// One criterion's evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CriterionResult {
    /// Response, rad per load case (1 kN by default).
    pub response: f64,
    /// Recommended range, rad.
    pub range: [f64; 2],
    pub in_range: bool,
    /// (target - response)^2 in deg^2 (paper eq. 3).
    pub residual: f64,
}

impl CriterionResult {
    fn new(response: f64, c: &Criterion) -> Self {
        let diff = (c.target - response).to_degrees();
        Self {
            response,
            range: c.range,
            in_range: response >= c.range[0] && response <= c.range[1],
            residual: diff * diff,
        }
    }
}

/// The K&C criteria of one design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KcResult {
    /// Braking compliance steer, eps_z in M1.
    pub r1: CriterionResult,
    /// Driving compliance steer, eps_z in M2.
    pub r2: CriterionResult,
    /// Lateral compliance steer, eps_z in M3.
    pub r3: CriterionResult,
    /// Lateral compliance camber, eps_x in M3.
    pub r5: CriterionResult,
    /// Longitudinal compliance q_x / f_x in M2, m/N.
    pub longitudinal_compliance: f64,
}

/// The three load cases (paper Table 1) as wrenches about B0, for a load of `f` N.
pub fn load_cases(model: &Model) -> [[f64; 6]; 3] {
    let f = model.params.kc.load;
    let rw = model.params.vehicle.moment_arm;
    let t = model.params.vehicle.pneumatic_trail;
    let (fx_brake, fx_drive, fy) = (-f, f, -f);
    [
        [fx_brake, 0.0, 0.0, 0.0, -fx_brake * rw, 0.0],
        [fx_drive, 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, fy, 0.0, fy * rw, 0.0, -fy * t],
    ]
}

/// The stiffness at B0: sum k_j s_j s_j^T + k_c s_6 s_6^T + k_tz s_c s_c^T, N/m and N m/rad.
pub fn stiffness(model: &Model, design: &Design) -> Matrix6<f64> {
    let mut k = Matrix6::zeros();
    let rate = |j: usize| {
        if j < RODS {
            design.k()[j]
        } else {
            model.params.module.coil_rate
        }
    };
    for (j, el) in model.elements.iter().enumerate() {
        let s = Vector6::from(el.wrench);
        k += s * s.transpose() * rate(j);
    }
    debug_assert_eq!(MODULE, 5);
    // Vertical support through the tire at the contact point (0, 0, -h0): p_c x e_z = 0.
    let h0 = model.tire.h0;
    let pc = [0.0, 0.0, -h0];
    let sc = Vector6::new(0.0, 0.0, 1.0, pc[1], -pc[0], 0.0);
    k += sc * sc.transpose() * model.tire.vertical_rate;
    k
}

/// Displacement twists d = K^-1 w of the three load cases, or None where K is singular.
pub fn displacements(model: &Model, design: &Design) -> Option<[[f64; 6]; 3]> {
    let chol = stiffness(model, design).cholesky()?;
    Some(load_cases(model).map(|w| {
        let d = chol.solve(&Vector6::from(w));
        [d[0], d[1], d[2], d[3], d[4], d[5]]
    }))
}

/// The criteria of one design; NaN responses where its K is singular (never for a design in
/// the box: every rod has positive stiffness).
pub fn evaluate(model: &Model, design: &Design) -> KcResult {
    let d = displacements(model, design).unwrap_or([[f64::NAN; 6]; 3]);
    from_displacements(model, &d)
}

/// The criteria from the three load cases' displacement twists [q; eps].
pub fn from_displacements(model: &Model, d: &[[f64; 6]; 3]) -> KcResult {
    let spec = &model.params.kc;
    KcResult {
        r1: CriterionResult::new(d[0][5], &spec.r1),
        r2: CriterionResult::new(d[1][5], &spec.r2),
        r3: CriterionResult::new(d[2][5], &spec.r3),
        r5: CriterionResult::new(d[2][3], &spec.r5),
        longitudinal_compliance: d[1][0] / spec.load,
    }
}

impl KcResult {
    /// Residuals [r1, r2, r3, r5], deg^2.
    pub fn residuals(&self) -> [f64; 4] {
        [
            self.r1.residual,
            self.r2.residual,
            self.r3.residual,
            self.r5.residual,
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn c0_matches_the_reference_values() {
        let m = Model::paper();
        let c0 = Design::baseline(&m.params.design);
        let r = evaluate(&m, &c0);
        let deg = |x: f64| x.to_degrees();
        assert!((deg(r.r1.response) - 0.1542).abs() < 5e-5, "{}", deg(r.r1.response));
        assert!((deg(r.r2.response) - 0.0255).abs() < 5e-5, "{}", deg(r.r2.response));
        assert!((deg(r.r3.response) + 0.0837).abs() < 5e-5, "{}", deg(r.r3.response));
        assert!((deg(r.r5.response) + 0.3110).abs() < 5e-5, "{}", deg(r.r5.response));
        assert!((r.longitudinal_compliance * 1e6 - 0.936).abs() < 5e-4);
        assert_eq!(
            [r.r1.in_range, r.r2.in_range, r.r3.in_range, r.r5.in_range],
            [false, true, false, false]
        );
    }

    #[test]
    fn stiffness_is_spd_and_solves() {
        let m = Model::paper();
        let c0 = Design::baseline(&m.params.design);
        let k = stiffness(&m, &c0);
        assert!((k - k.transpose()).abs().max() < 1e-6 * k.abs().max());
        let eig = k.symmetric_eigenvalues();
        assert!(eig.iter().all(|&e| e > 0.0), "{eig}");
        let d = displacements(&m, &c0).unwrap();
        for (w, d) in load_cases(&m).iter().zip(d) {
            let r = k * Vector6::from(d) - Vector6::from(*w);
            assert!(r.norm() < 1e-9 * Vector6::from(*w).norm(), "{r}");
        }
    }
}
