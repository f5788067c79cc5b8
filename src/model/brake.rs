//! brake_band (MODEL.md 5.1, 1.4): the carrier's fore-aft vibration under a modulated braking
//! force, the paper's outlook on cooperation with ABS. H1 linearized at rest on flat road (the
//! Jacobian that `modes` takes, [`super::modes::rest_jacobian`]), driven by M1's braking wrench
//! per newton on the carrier; the response V(f) is the carrier's fore-aft velocity at B0
//! relative to the body's, in (m/s)/kN, and the criterion its RMS over ABS's band by the
//! trapezoid rule. With progressive bushings the Jacobian at rest is at the tangents.

use nalgebra::{Complex, DMatrix, DVector};

use super::dynamics::{N_STATE, OMEGA, V_B, VX_A};
use super::modes::{NotFinite, rest_jacobian};
use super::{Design, Model};

/// ABS's band, Hz (MODEL.md 5.1: about 5-20 Hz).
pub const BAND_HZ: [f64; 2] = [5.0, 20.0];
/// The grid's step, Hz: 5.0, 5.1, .., 20.0.
pub const GRID_STEP_HZ: f64 = 0.1;
/// Points of the band's grid.
pub const BAND_POINTS: usize = 151;

/// One design's brake_band and the peak of |V| on the band's grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BrakeBand {
    /// RMS of |V| over the band, (m/s)/kN.
    pub band: f64,
    /// The largest |V| on the grid, (m/s)/kN.
    pub peak: f64,
    /// Its frequency, Hz.
    pub peak_hz: f64,
}

impl BrakeBand {
    /// Every number NaN: a design whose linearization is not finite.
    pub const NAN: Self = Self {
        band: f64::NAN,
        peak: f64::NAN,
        peak_hz: f64::NAN,
    };
}

/// H1 linearized at rest with M1's braking wrench as its input: dy/dt = J y + b u.
#[derive(Clone, Debug)]
pub struct Linearized {
    jacobian: DMatrix<f64>,
    input: DVector<f64>,
}

impl Linearized {
    /// The linearization of `design` at rest; an error where its Jacobian is not finite.
    pub fn at_rest(model: &Model, design: &Design) -> Result<Self, NotFinite> {
        Ok(Self {
            jacobian: rest_jacobian(model, design)?,
            input: braking_input(model),
        })
    }

    /// The Jacobian at rest.
    pub fn jacobian(&self) -> &DMatrix<f64> {
        &self.jacobian
    }

    /// |V(f)|, (m/s)/kN: X = (i 2 pi f I - J)^-1 b, V = X_vBx - X_vxA, times 1000. NaN where
    /// the system is singular at `f_hz`.
    pub fn response(&self, f_hz: f64) -> f64 {
        let w = Complex::new(0.0, 2.0 * std::f64::consts::PI * f_hz);
        let a = DMatrix::from_fn(N_STATE, N_STATE, |i, j| {
            let d = if i == j { w } else { Complex::new(0.0, 0.0) };
            d - Complex::new(self.jacobian[(i, j)], 0.0)
        });
        let b = self.input.map(|x| Complex::new(x, 0.0));
        a.lu()
            .solve(&b)
            .map_or(f64::NAN, |x| (x[V_B] - x[VX_A]).norm() * 1e3)
    }

    /// |V| at every frequency of `grid_hz`.
    pub fn curve(&self, grid_hz: &[f64]) -> Vec<f64> {
        grid_hz.iter().map(|&f| self.response(f)).collect()
    }

    /// brake_band and the peak on the band's grid.
    pub fn band(&self) -> BrakeBand {
        let grid = band_grid();
        let v = self.curve(&grid);
        of_curve(&grid, &v)
    }
}

/// brake_band of `design` (MODEL.md 5.1); every number NaN where the linearization is not
/// finite.
pub fn evaluate(model: &Model, design: &Design) -> BrakeBand {
    Linearized::at_rest(model, design).map_or(BrakeBand::NAN, |l| l.band())
}

/// brake_band of `design` where `model`'s study asks for it ([`Model::computes_brake_band`]).
pub fn asked(model: &Model, design: &Design) -> Option<BrakeBand> {
    model.computes_brake_band().then(|| evaluate(model, design))
}

/// brake_band of every design of a batch where `model`'s study asks for it, once per design
/// on the CPU in f64 (rayon); None where it does not.
pub fn batch(model: &Model, designs: &[Design]) -> Option<Vec<BrakeBand>> {
    use rayon::prelude::*;
    model
        .computes_brake_band()
        .then(|| designs.par_iter().map(|d| evaluate(model, d)).collect())
}

/// The grid from `lo` to `hi` Hz (multiples of [`GRID_STEP_HZ`]) in steps of it, each point
/// its index over 10 (never accumulated), both ends included.
pub fn grid(lo: f64, hi: f64) -> Vec<f64> {
    let tenths = |f: f64| (f / GRID_STEP_HZ).round() as i64;
    (tenths(lo)..=tenths(hi)).map(|i| i as f64 / 10.0).collect()
}

/// The band's grid, 5.0, 5.1, .., 20.0 Hz.
pub fn band_grid() -> Vec<f64> {
    let g = grid(BAND_HZ[0], BAND_HZ[1]);
    debug_assert_eq!(g.len(), BAND_POINTS);
    g
}

/// The RMS of `v` over `grid_hz` by the trapezoid rule, and its peak: sqrt(sum_j (v_j^2 +
/// v_j+1^2) / 2 (f_j+1 - f_j) / (f_n - f_0)). A NaN anywhere gives NaN.
pub fn of_curve(grid_hz: &[f64], v: &[f64]) -> BrakeBand {
    let mut area = 0.0;
    for j in 1..v.len() {
        area += (v[j - 1] * v[j - 1] + v[j] * v[j]) / 2.0 * (grid_hz[j] - grid_hz[j - 1]);
    }
    let span = grid_hz[grid_hz.len() - 1] - grid_hz[0];
    let (at, peak) = v
        .iter()
        .copied()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |b, (i, x)| {
            if x.is_nan() || b.1.is_nan() || x > b.1 {
                (i, x)
            } else {
                b
            }
        });
    if peak.is_nan() {
        return BrakeBand::NAN;
    }
    BrakeBand {
        band: (area / span).sqrt(),
        peak,
        peak_hz: grid_hz[at],
    }
}

/// b = f(y0; w) - f(y0; 0): the change of the state rates when M1's braking wrench per newton
/// of ground force, w = (-1, 0, 0, 0, +r_w, 0) N, N m about B0, acts on the carrier at rest.
/// At rest (R = I, omega = 0) the rates are linear in the carrier's wrench and only its
/// accelerations move, by the Newton-Euler solve of `dynamics::rhs`: alpha = I_cm^-1 (m - c x
/// f), a_B = f / m_C + c x alpha.
fn braking_input(model: &Model) -> DVector<f64> {
    let load = model.params.kc.load;
    let w = super::loads::load_cases(&model.params)[0].map(|x| x / load);
    let (f, m) = ([w[0], w[1], w[2]], [w[3], w[4], w[5]]);
    let c = model.mass.centre;
    let cf = cross(c, f);
    let rhs = [m[0] - cf[0], m[1] - cf[1], m[2] - cf[2]];
    let inv = model.mass.inertia_cm_inv;
    let alpha: [f64; 3] = std::array::from_fn(|i| (0..3).map(|j| inv[i][j] * rhs[j]).sum());
    let ca = cross(c, alpha);
    let mut b = DVector::zeros(N_STATE);
    for i in 0..3 {
        b[V_B + i] = f[i] / model.mass.carrier + ca[i];
        b[OMEGA + i] = alpha[i];
    }
    b
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::KN_PER_MM;

    fn rel(a: f64, b: f64) -> f64 {
        (a - b).abs() / b.abs()
    }

    /// MODEL.md 6: at C0 0.61852 (m/s)/kN, peak 2.11681 at 15.8 Hz; every rod at 1 kN/mm
    /// 1.00976, peak 4.86278 at 11.3 Hz; within 1e-4 relative.
    #[test]
    fn model_md_6_values() {
        let m = Model::paper();
        let c0 = evaluate(&m, &Design::baseline(&m.params.design));
        let one = evaluate(&m, &Design::unchecked([KN_PER_MM; 5]));
        for (got, want) in [
            (c0.band, 0.61852),
            (c0.peak, 2.11681),
            (one.band, 1.00976),
            (one.peak, 4.86278),
        ] {
            assert!(rel(got, want) < 1e-4, "{got} vs {want}");
        }
        assert_eq!((c0.peak_hz, one.peak_hz), (15.8, 11.3));
    }

    #[test]
    fn the_grid_is_151_points_by_tenths() {
        let g = band_grid();
        assert_eq!(g.len(), BAND_POINTS);
        assert_eq!((g[0], g[1], g[150]), (5.0, 5.1, 20.0));
        assert_eq!(g[73], 12.3);
        // The trapezoid RMS of a constant is the constant; of a NaN, NaN.
        let b = of_curve(&g, &vec![2.0; g.len()]);
        assert!((b.band - 2.0).abs() < 1e-15 && b.peak == 2.0 && b.peak_hz == 5.0);
        let mut v = vec![1.0; g.len()];
        v[3] = f64::NAN;
        assert!(of_curve(&g, &v).band.is_nan());
    }

    /// The input is the change of the state rates under the braking wrench: the right-hand
    /// side's own Newton-Euler solve, seen by differencing it with a force added on the
    /// carrier. A fore-aft force -1 N at B0 with +r_w N m about y is the contact patch's
    /// -1 N at r_w below B0, so it moves the carrier alone.
    #[test]
    fn the_input_moves_only_the_carrier_rates() {
        let m = Model::paper();
        let b = braking_input(&m);
        for i in 0..N_STATE {
            let carrier = (V_B..V_B + 3).contains(&i) || (OMEGA..OMEGA + 3).contains(&i);
            assert!(carrier || b[i] == 0.0, "state {i}: {}", b[i]);
        }
        // The same accelerations from Newton-Euler about B0 with the inertia about B0:
        // [m_C I, -m_C [c]x; m_C [c]x, I_0] [a_B; alpha] = w.
        let c = m.mass.centre;
        let mc = m.mass.carrier;
        let cx = nalgebra::Matrix3::new(0.0, -c[2], c[1], c[2], 0.0, -c[0], -c[1], c[0], 0.0);
        let mut mass = nalgebra::Matrix6::zeros();
        mass.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(nalgebra::Matrix3::identity() * mc));
        mass.fixed_view_mut::<3, 3>(0, 3).copy_from(&(-cx * mc));
        mass.fixed_view_mut::<3, 3>(3, 0).copy_from(&(cx * mc));
        let i0 = m.mass.inertia_b0;
        mass.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&nalgebra::Matrix3::from_fn(|i, j| i0[i][j]));
        let w = nalgebra::Vector6::new(-1.0, 0.0, 0.0, 0.0, m.params.vehicle.moment_arm, 0.0);
        let acc = mass.lu().solve(&w).unwrap();
        for i in 0..3 {
            assert!((acc[i] - b[V_B + i]).abs() < 1e-12, "a_B {i}: {acc} vs {b}");
            assert!(
                (acc[3 + i] - b[OMEGA + i]).abs() < 1e-12,
                "alpha {i}: {acc} vs {b}"
            );
        }
        // Braking decelerates the carrier.
        assert!(b[V_B] < 0.0, "{}", b[V_B]);
    }

    /// The curve's peak at C0 is the carrier's fore-aft wind-up mode that `modes` reports
    /// (the mode its classifier names for the carrier's fore-aft motion), within 0.1 Hz.
    #[test]
    fn the_peak_at_c0_is_the_wind_up_mode() {
        use crate::model::modes::{ENERGY_PARTS, analyse};
        let m = Model::paper();
        let c0 = Design::baseline(&m.params.design);
        let fore_aft = ENERGY_PARTS
            .iter()
            .find(|(k, _)| *k == "carrier_x")
            .unwrap()
            .1;
        let modes = analyse(&m, &c0).unwrap();
        let wind_up = modes.find(fore_aft).expect("modes names the wind-up mode");
        // On a fine grid, not the band's 0.1 Hz one.
        let l = Linearized::at_rest(&m, &c0).unwrap();
        let fine: Vec<f64> = (0..=3000).map(|i| 5.0 + i as f64 * 0.005).collect();
        let v = l.curve(&fine);
        let peak = of_curve(&fine, &v).peak_hz;
        assert!(
            (peak - wind_up.frequency_hz).abs() < 0.1,
            "peak at {peak} Hz, wind-up at {} Hz",
            wind_up.frequency_hz
        );
        assert!(
            (wind_up.frequency_hz - 15.8).abs() < 0.05,
            "{}",
            wind_up.frequency_hz
        );
        assert_eq!(evaluate(&m, &c0).peak_hz, 15.8);
    }

    /// brake_band is smooth in the design: along k4 = 2.5 .. 3.5 kN/mm in steps of 0.005
    /// (the other rods at C0), its second differences stay below 1e-5 relative. (The curve's
    /// own curvature gives at most 2.7e-6 here; at steps of 0.01 it gives 1.1e-5 at k4 = 2.5,
    /// falling smoothly to 5e-6 at 3.5: a jump or a kink of 1e-5 would stand out of either.)
    #[test]
    fn smooth_in_k4() {
        let m = Model::paper();
        let base = Design::baseline(&m.params.design);
        let values: Vec<f64> = (0..=200)
            .map(|i| {
                let mut k = *base.k();
                k[3] = (2.5 + 0.005 * i as f64) * KN_PER_MM;
                evaluate(&m, &Design::unchecked(k)).band
            })
            .collect();
        let worst = values
            .windows(3)
            .map(|w| (w[0] - 2.0 * w[1] + w[2]).abs() / w[1])
            .fold(0.0, f64::max);
        eprintln!("worst second difference {worst:e}");
        assert!(worst < 1e-5, "{worst:e}");
    }

    /// With progressive bushings the Jacobian at rest is at the tangents: stiffer than the
    /// linear rods at C0 (rod 5's tangent 1.83 against 1.5 kN/mm), so the wind-up mode and
    /// the peak move up (MODEL.md 4.2: 15.8 to 16.7 Hz).
    #[test]
    fn progressive_bushings_linearize_at_the_tangents() {
        let mut p = crate::model::Params::default();
        p.bushings.progression = Some([2e-3; 5]);
        let m = Model::new(p).unwrap();
        let b = evaluate(&m, &Design::baseline(&m.params.design));
        assert!((b.peak_hz - 16.7).abs() < 0.15, "{b:?}");
        assert!(b.band.is_finite() && b.band > 0.0);
    }
}
