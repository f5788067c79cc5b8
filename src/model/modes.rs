//! Modes of the bump-event model linearized at the design state (MODEL.md section 6): the
//! Jacobian by central differences, its eigenvalues, and a label for each mode by where its
//! kinetic energy lies.

use nalgebra::{Complex, DMatrix, DVector};

use super::dynamics::{Aux, Candidate, ModelT, N_STATE, OMEGA, S_D, State, V_B, VX_A, VZ_A, rhs};
use super::{Design, Model};

/// One oscillatory mode (a complex pair) or a real one.
#[derive(Clone, Debug, PartialEq)]
pub struct Mode {
    pub label: &'static str,
    /// Damped frequency |Im lambda| / 2 pi, Hz (0 for a real mode).
    pub frequency_hz: f64,
    /// -Re lambda / |lambda| (NaN for lambda = 0).
    pub damping_ratio: f64,
    /// The eigenvalue, 1/s (the one with Im >= 0 of a pair).
    pub eigenvalue: Complex<f64>,
    /// Share of the mode's kinetic energy in each motion, in the order of `ENERGY_PARTS`.
    pub energy: [f64; 8],
}

/// The motions kinetic energy is split into, and the label of the mode each one names (see
/// `label_by_energy`). The carrier's fore-aft mode is MODEL.md 6's "carrier longitudinal
/// wind-up" (15.8 Hz at C0: fore-aft translation with rotation about y, what braking winds
/// up); its rotation about y alone, far stiffer, is its pitch.
pub const ENERGY_PARTS: [(&str, &str); 8] = [
    ("body_x", "body longitudinal"),
    ("body_z", "body bounce"),
    ("carrier_x", "carrier longitudinal (wind-up)"),
    ("carrier_y", "carrier lateral"),
    ("carrier_z", "wheel hop"),
    ("carrier_rot_x", "carrier rotation x (camber)"),
    ("carrier_rot_y", "carrier rotation y (pitch)"),
    ("carrier_rot_z", "carrier rotation z (steer)"),
];

/// The label of the zero pair: the body and carrier rolling fore-aft together, free.
pub const DRIFT: &str = "free longitudinal drift";

/// A mode whose motions are all named by other modes (more modes than motions).
pub const COUPLED: &str = "coupled";

/// The result of the modal analysis.
#[derive(Clone, Debug)]
pub struct Modes {
    /// Oscillatory modes, one per complex pair, by frequency.
    pub oscillatory: Vec<Mode>,
    /// Real eigenvalues (free drift, first-order damper stroke), by magnitude.
    pub real: Vec<Mode>,
}

/// Jacobian of the 17-state right-hand side at state `y`, time 0, by central differences of
/// step `h` in every state.
pub fn jacobian(model: &Model, design: &Design, y: &State<f64>, h: f64) -> DMatrix<f64> {
    let m = ModelT::<f64>::new(model);
    let c = Candidate::new(model, design);
    let road = m.road_position(0.0);
    let mut jac = DMatrix::zeros(N_STATE, N_STATE);
    let mut aux = Aux::default();
    let (mut fp, mut fm) = ([0.0; N_STATE], [0.0; N_STATE]);
    for j in 0..N_STATE {
        let (mut yp, mut ym) = (*y, *y);
        yp[j] += h;
        ym[j] -= h;
        rhs(&m, &c, road, &yp, &mut fp, &mut aux);
        rhs(&m, &c, road, &ym, &mut fm, &mut aux);
        for i in 0..N_STATE {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    jac
}

/// Kinetic-energy shares of a (complex) eigenvector, at the design orientation.
fn energy_shares(model: &Model, v: &DVector<Complex<f64>>) -> [f64; 8] {
    let mb = model.mass.body;
    let mc = model.mass.carrier;
    let c = model.mass.centre;
    let icm = model.mass.inertia_cm;
    let vb: [Complex<f64>; 3] = [v[V_B], v[V_B + 1], v[V_B + 2]];
    let w: [Complex<f64>; 3] = [v[OMEGA], v[OMEGA + 1], v[OMEGA + 2]];
    // Centre-of-mass velocity v_B + omega x c.
    let vcm = [
        vb[0] + w[1] * c[2] - w[2] * c[1],
        vb[1] + w[2] * c[0] - w[0] * c[2],
        vb[2] + w[0] * c[1] - w[1] * c[0],
    ];
    let iw: Vec<Complex<f64>> = (0..3)
        .map(|i| (0..3).map(|j| w[j] * icm[i][j]).sum())
        .collect();
    let mut e = [
        mb * v[VX_A].norm_sqr(),
        mb * v[VZ_A].norm_sqr(),
        mc * vcm[0].norm_sqr(),
        mc * vcm[1].norm_sqr(),
        mc * vcm[2].norm_sqr(),
        (w[0].conj() * iw[0]).re,
        (w[1].conj() * iw[1]).re,
        (w[2].conj() * iw[2]).re,
    ];
    let total: f64 = e.iter().map(|x| x.max(0.0)).sum();
    if total > 0.0 {
        for x in e.iter_mut() {
            *x = x.max(0.0) / total;
        }
    }
    e
}

/// Whether the damper stroke is the largest displacement-like component of a real mode.
fn is_damper_mode(v: &DVector<Complex<f64>>) -> bool {
    use super::dynamics::{Q, THETA, X_A, Z_A};
    let others = [X_A, Z_A, Q, Q + 1, Q + 2, THETA, THETA + 1, THETA + 2];
    others.iter().all(|&i| v[i].norm() < v[S_D].norm())
}

/// An eigenvector for eigenvalue `lambda` by inverse iteration.
fn eigenvector(jac: &DMatrix<f64>, lambda: Complex<f64>) -> DVector<Complex<f64>> {
    let n = jac.nrows();
    let shift = lambda + Complex::new(1e-9 * (1.0 + lambda.norm()), 1e-9 * (1.0 + lambda.norm()));
    let a = DMatrix::from_fn(n, n, |i, j| {
        Complex::new(jac[(i, j)], 0.0)
            - if i == j {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = a.lu();
    let mut x = DVector::from_fn(n, |i, _| Complex::new(1.0 + 0.1 * i as f64, 0.3));
    for _ in 0..4 {
        match lu.solve(&x) {
            Some(y) => {
                let norm = y.norm();
                x = y / Complex::new(norm, 0.0);
            }
            None => break,
        }
    }
    x
}

/// Why there are no modes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the model linearized at the design state is not finite (entry {row},{col} of its Jacobian is {value}): a parameter makes a force or rate infinite"
)]
pub struct NotFinite {
    pub row: usize,
    pub col: usize,
    pub value: f64,
}

/// The Jacobian of `design` at the design state (t = 0, flat road, at rest; step 1e-6 in
/// every state, MODEL.md 6), what the modes and brake_band (MODEL.md 5.1) linearize; an error
/// where an entry is not finite.
pub fn rest_jacobian(model: &Model, design: &Design) -> Result<DMatrix<f64>, NotFinite> {
    let jac = jacobian(model, design, &[0.0; N_STATE], 1e-6);
    if let Some((i, &value)) = jac.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        // Column-major storage.
        let (row, col) = (i % N_STATE, i / N_STATE);
        return Err(NotFinite { row, col, value });
    }
    Ok(jac)
}

/// The modes of `design` linearized at the design state (t = 0, flat road, at rest). An
/// eigen solver given a NaN does not return, so a Jacobian that is not finite is an error.
pub fn analyse(model: &Model, design: &Design) -> Result<Modes, NotFinite> {
    let jac = rest_jacobian(model, design)?;
    let eig = jac.complex_eigenvalues();
    let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
    let mut oscillatory = Vec::new();
    let mut real: Vec<Mode> = Vec::new();
    for &lambda in eig.iter() {
        // The zero pair (real, or complex by round-off) is one mode, the drift, given once.
        let drift = lambda.norm() < 1e-6 * scale;
        if drift && real.iter().any(|m| m.label == DRIFT) {
            continue;
        }
        let is_real = drift || lambda.im.abs() <= 1e-9 * scale;
        if !is_real && lambda.im < 0.0 {
            continue;
        }
        let v = eigenvector(&jac, lambda);
        let energy = energy_shares(model, &v);
        let label = if drift {
            DRIFT
        } else if !is_real {
            // Named below, once every oscillatory mode is known.
            COUPLED
        } else if is_damper_mode(&v) {
            "damper stroke (first order)"
        } else {
            "overdamped"
        };
        let mode = Mode {
            label,
            frequency_hz: lambda.im.abs() / (2.0 * std::f64::consts::PI),
            damping_ratio: if lambda.norm() > 0.0 {
                -lambda.re / lambda.norm()
            } else {
                f64::NAN
            },
            eigenvalue: if is_real {
                Complex::new(lambda.re, 0.0)
            } else {
                lambda
            },
            energy,
        };
        if is_real {
            real.push(mode);
        } else {
            oscillatory.push(mode);
        }
    }
    oscillatory.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    label_by_energy(&mut oscillatory);
    real.sort_by(|a, b| a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm()));
    Ok(Modes { oscillatory, real })
}

/// Labels each oscillatory mode by where its kinetic energy lies (MODEL.md 6), each motion
/// naming one mode only: the largest share of any motion in any mode goes first, then the
/// largest among the modes and motions left, and so on; a mode left over when every motion
/// is named is [`COUPLED`].
fn label_by_energy(modes: &mut [Mode]) {
    let mut shares: Vec<(f64, usize, usize)> = modes
        .iter()
        .enumerate()
        .flat_map(|(i, m)| m.energy.iter().enumerate().map(move |(k, &e)| (e, i, k)))
        .collect();
    shares.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)).then(a.2.cmp(&b.2)));
    let mut named = vec![false; modes.len()];
    let mut used = [false; ENERGY_PARTS.len()];
    for (_, i, k) in shares {
        if !named[i] && !used[k] {
            modes[i].label = ENERGY_PARTS[k].1;
            (named[i], used[k]) = (true, true);
        }
    }
}

impl Modes {
    /// The lowest-frequency oscillatory mode with this label.
    pub fn find(&self, label: &str) -> Option<&Mode> {
        self.oscillatory.iter().find(|m| m.label == label)
    }

    /// The mode with the largest |lambda|, 1/s.
    pub fn fastest(&self) -> Option<&Mode> {
        self.oscillatory
            .iter()
            .chain(&self.real)
            .max_by(|a, b| a.eigenvalue.norm().total_cmp(&b.eigenvalue.norm()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every mode is labelled once and the zero pair is one drift, at C0, at soft and stiff
    /// designs, and at designs across the box (one where the zero pair came out complex and
    /// was labelled "body longitudinal 0.000 Hz", another whose two modes were both "steer").
    #[test]
    fn each_mode_is_labelled_once_and_the_drift_once() {
        let m = Model::paper();
        let designs = [
            [5.0, 8.0, 1.5, 3.0, 1.5],
            [8.03, 0.14, 1.5, 14.0, 1.5],
            [0.14; 5],
            [14.0; 5],
            [14.0, 0.14, 14.0, 0.14, 14.0],
            [0.5, 2.0, 9.0, 0.3, 6.0],
        ];
        for k in designs {
            let d = Design::from_kn_per_mm(&k, &m.params.design).unwrap();
            let md = analyse(&m, &d).unwrap();
            let mut labels: Vec<&str> = md.oscillatory.iter().map(|x| x.label).collect();
            labels.sort_unstable();
            labels.dedup();
            assert_eq!(
                labels.len(),
                md.oscillatory.len(),
                "{k:?}: {:?}",
                md.oscillatory
            );
            assert!(md.oscillatory.iter().all(|x| x.frequency_hz > 0.1), "{k:?}");
            assert_eq!(
                md.real.iter().filter(|x| x.label == DRIFT).count(),
                1,
                "{k:?}"
            );
            assert_eq!(md.oscillatory.len() * 2 + md.real.len(), 17 - 1, "{k:?}");
        }
        // At C0 the names of MODEL.md 6.
        let md = analyse(&m, &Design::baseline(&m.params.design)).unwrap();
        let hz = |label: &str| md.find(label).unwrap().frequency_hz;
        assert!((hz("carrier longitudinal (wind-up)") - 15.8).abs() < 0.05);
        assert!((hz("carrier rotation z (steer)") - 25.8).abs() < 0.05);
        assert!((hz("carrier rotation x (camber)") - 48.8).abs() < 0.05);
    }
}
