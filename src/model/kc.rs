//! H2, the elastokinematic (K&C rig) model (MODEL.md section 3): the 6x6 stiffness at the
//! wheel centre, the three load cases, the compliance steer and camber criteria.

use nalgebra::{Matrix6, Vector6};

use super::brake::BrakeBand;
use super::bushing::Statics;
use super::loads;
use super::params::{Criterion, MODULE, RODS};
use super::real::Real;
use super::{Design, Element, Model, Params};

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
    /// The bushings at rest (static deflections, tangents), for progressive bushings only
    /// (MODEL.md 1.3); None for linear ones, whose rows stay as they were.
    pub bushings: Option<Statics>,
    /// brake_band (MODEL.md 5.1), where the study asks for it; None otherwise, so the rows of
    /// a study without it stay as they were.
    pub brake: Option<BrakeBand>,
}

/// The three load cases (paper Table 1) as wrenches about B0, for a load of `f` N.
pub fn load_cases(model: &Model) -> [[f64; 6]; 3] {
    loads::load_cases(&model.params)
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

/// Displacement twists of the three load cases, or None where K is singular (or, with
/// progressive bushings, where Newton does not converge): d = K^-1 w for linear bushings,
/// the twist at the load ([`solve_at_load`]) for progressive ones.
pub fn displacements(model: &Model, design: &Design) -> Option<[[f64; 6]; 3]> {
    if model.progressive() {
        return solve_at_load(model, design).map(|s| s.displacements);
    }
    let chol = stiffness(model, design).cholesky()?;
    Some(load_cases(model).map(|w| {
        let d = chol.solve(&Vector6::from(w));
        [d[0], d[1], d[2], d[3], d[4], d[5]]
    }))
}

/// Newton's residual bound on the K&C rig at the load, relative to |w| (MODEL.md 3, 1.3).
pub const NEWTON_TOLERANCE: f64 = 1e-10;
/// Most Newton steps per load case; the potential is strictly convex, so a handful do.
pub const NEWTON_MAX_STEPS: u32 = 50;

/// The K&C rig solved at the load with progressive bushings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtLoad {
    /// Displacement twists [q; eps] of the three load cases.
    pub displacements: [[f64; 6]; 3],
    /// Newton steps each case took.
    pub steps: [u32; 3],
    /// Each case's final residual |r| / |w|.
    pub residual: [f64; 3],
}

/// The twist d of each load case that balances w + sum_i G_i(-s_i.d) s_i - (k_c s_6 s_6^T +
/// k_tz s_c s_c^T) d = 0 (MODEL.md 3, 1.3), by Newton from d = 0 with the tangent stiffness,
/// to a residual below [`NEWTON_TOLERANCE`] |w|. None where a tangent is singular or Newton
/// does not converge in [`NEWTON_MAX_STEPS`]. With linear bushings it is one step of
/// [`stiffness`]'s solve.
pub fn solve_at_load(model: &Model, design: &Design) -> Option<AtLoad> {
    at_load(model, design, &model.statics(design))
}

/// [`solve_at_load`] with the design's bushings at rest, `statics`.
fn at_load(model: &Model, design: &Design, statics: &Statics) -> Option<AtLoad> {
    let bushings = model.bushings(design);
    let delta0 = statics.deflection;
    let s: [Vector6<f64>; 6] = model.elements.map(|e| Vector6::from(e.wrench));
    let sc = Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
    let fixed = s[MODULE] * s[MODULE].transpose() * model.params.module.coil_rate
        + sc * sc.transpose() * model.tire.vertical_rate;
    let mut out = AtLoad {
        displacements: [[0.0; 6]; 3],
        steps: [0; 3],
        residual: [0.0; 3],
    };
    for (case, w) in load_cases(model).iter().enumerate() {
        let w = Vector6::from(*w);
        let bound = NEWTON_TOLERANCE * w.norm();
        let mut d = Vector6::zeros();
        let residual = |d: &Vector6<f64>| {
            let mut r = w - fixed * d;
            for i in 0..RODS {
                r += s[i] * bushings[i].increment(delta0[i], -s[i].dot(d));
            }
            r
        };
        let mut r = residual(&d);
        let mut steps = 0;
        while r.norm() > bound {
            if steps == NEWTON_MAX_STEPS {
                return None;
            }
            let mut kt = fixed;
            for i in 0..RODS {
                kt += s[i] * s[i].transpose() * bushings[i].tangent(delta0[i] - s[i].dot(&d));
            }
            d += kt.cholesky()?.solve(&r);
            r = residual(&d);
            steps += 1;
        }
        out.displacements[case] = [d[0], d[1], d[2], d[3], d[4], d[5]];
        out.steps[case] = steps;
        out.residual[case] = r.norm() / w.norm();
    }
    Some(out)
}

/// The criteria of one design; NaN responses where its K is singular (never for a design in
/// the box: every rod has positive stiffness).
pub fn evaluate(model: &Model, design: &Design) -> KcResult {
    if !model.progressive() {
        let d = displacements(model, design).unwrap_or([[f64::NAN; 6]; 3]);
        return from_displacements(model, &d);
    }
    let statics = model.statics(design);
    let d = at_load(model, design, &statics).map_or([[f64::NAN; 6]; 3], |s| s.displacements);
    KcResult {
        bushings: Some(statics),
        ..from_displacements(model, &d)
    }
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
        bushings: None,
        brake: None,
    }
}

/// The K&C rig in the basis of twists dual to the element wrenches, for batch evaluation in
/// f32 (the GPU kernel): with T = W^-T, W = [s_1 .. s_5, s_6], the stiffness becomes
/// T^T K T = diag(k_1..k_5, k_c) + k_tz b b^T (b = T^T s_c), whose solve by Sherman-Morrison
/// has no cancellation. Everything here is candidate independent and computed once in f64.
#[derive(Clone, Debug, PartialEq)]
pub struct DualBasis {
    /// T^T w of the three load cases.
    pub loads: [[f64; 6]; 3],
    /// b = T^T s_c, the tire's vertical support in the dual basis.
    pub support: [f64; 6],
    /// Rows 0 (q_x), 3 (eps_x) and 5 (eps_z) of T, mapping dual coordinates to displacements.
    pub rows: [[f64; 6]; 3],
    /// Coil rate k_c and tire rate k_tz, N/m.
    pub coil_rate: f64,
    pub vertical_rate: f64,
}

/// Responses of the dual-basis solve: [eps_z brake, eps_z drive, eps_z corner, eps_x corner,
/// q_x drive].
pub type DualResponses<T> = [T; 5];

impl DualBasis {
    /// The basis of the car's element lines `elements`, its load cases of `params` and its
    /// tire's vertical rate (N/m); None where the six lines are linearly dependent. Built once,
    /// in [`Model::new`], which refuses such a car: [`Model::basis`].
    pub fn new(elements: &[Element; 6], params: &Params, vertical_rate: f64) -> Option<Self> {
        let w = Matrix6::from_fn(|i, j| elements[j].wrench[i]);
        let t = w.transpose().try_inverse()?;
        let sc = Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        let to6 = |v: Vector6<f64>| [v[0], v[1], v[2], v[3], v[4], v[5]];
        let loads = loads::load_cases(params).map(|l| to6(t.transpose() * Vector6::from(l)));
        let row = |r: usize| [0, 1, 2, 3, 4, 5].map(|c| t[(r, c)]);
        Some(Self {
            loads,
            support: to6(t.transpose() * sc),
            rows: [row(0), row(3), row(5)],
            coil_rate: params.module.coil_rate,
            vertical_rate,
        })
    }

    /// The responses for rod stiffnesses k (N/m), in any float type.
    pub fn solve<T: Real>(&self, k: &[T; RODS]) -> DualResponses<T> {
        let c = |x: f64| T::c(x);
        let diag = [k[0], k[1], k[2], k[3], k[4], c(self.coil_rate)];
        let b = self.support.map(c);
        let mut b_over_d = [T::zero(); 6];
        let mut bdb = T::zero();
        for i in 0..6 {
            b_over_d[i] = b[i] / diag[i];
            bdb += b[i] * b_over_d[i];
        }
        let kt = c(self.vertical_rate);
        let beta = kt / (T::one() + kt * bdb);
        let mut out = [[T::zero(); 3]; 3];
        for (case, load) in self.loads.iter().enumerate() {
            let mut x = [T::zero(); 6];
            let mut by = T::zero();
            for i in 0..6 {
                x[i] = c(load[i]) / diag[i];
                by += b[i] * x[i];
            }
            for i in 0..6 {
                x[i] -= beta * by * b_over_d[i];
            }
            for (r, row) in self.rows.iter().enumerate() {
                let mut v = T::zero();
                for i in 0..6 {
                    v += c(row[i]) * x[i];
                }
                out[case][r] = v;
            }
        }
        // rows: 0 q_x, 1 eps_x, 2 eps_z
        [out[0][2], out[1][2], out[2][2], out[2][1], out[1][0]]
    }
}

/// The criteria from dual-basis responses.
pub fn from_dual<T: Real>(model: &Model, r: &DualResponses<T>) -> KcResult {
    let mut d = [[0.0; 6]; 3];
    d[0][5] = r[0].f64();
    d[1][5] = r[1].f64();
    d[2][5] = r[2].f64();
    d[2][3] = r[3].f64();
    d[1][0] = r[4].f64();
    from_displacements(model, &d)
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
        assert!(
            (deg(r.r1.response) - 0.1542).abs() < 5e-5,
            "{}",
            deg(r.r1.response)
        );
        assert!(
            (deg(r.r2.response) - 0.0255).abs() < 5e-5,
            "{}",
            deg(r.r2.response)
        );
        assert!(
            (deg(r.r3.response) + 0.0837).abs() < 5e-5,
            "{}",
            deg(r.r3.response)
        );
        assert!(
            (deg(r.r5.response) + 0.3110).abs() < 5e-5,
            "{}",
            deg(r.r5.response)
        );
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

    #[test]
    fn dual_basis_solve_equals_the_cholesky_solve() {
        let m = Model::paper();
        let basis = m.basis.clone();
        for u in [
            [0.0; 5],
            [1.0; 5],
            [0.1, 0.9, 0.5, 0.3, 0.7],
            [0.95, 0.02, 0.6, 0.99, 0.01],
        ] {
            let d = Design::from_unit(&u, &m.params.design);
            let a = evaluate(&m, &d);
            let b = from_dual(&m, &basis.solve::<f64>(d.k()));
            for (x, y) in [
                (a.r1.response, b.r1.response),
                (a.r2.response, b.r2.response),
                (a.r3.response, b.r3.response),
                (a.r5.response, b.r5.response),
                (a.longitudinal_compliance, b.longitudinal_compliance),
            ] {
                assert!((x - y).abs() <= 1e-10 * x.abs().max(1e-12), "{x} vs {y}");
            }
            // And in f32 it keeps the angles to well under the GPU tolerance of 1e-5 deg.
            let k32 = d.k().map(|k| k as f32);
            let c = from_dual(&m, &basis.solve::<f32>(&k32));
            for (x, y) in [
                (a.r1.response, c.r1.response),
                (a.r2.response, c.r2.response),
                (a.r3.response, c.r3.response),
                (a.r5.response, c.r5.response),
            ] {
                assert!(
                    (x - y).abs().to_degrees() < 2e-6,
                    "{} vs {}",
                    x.to_degrees(),
                    y.to_degrees()
                );
            }
        }
    }
}
