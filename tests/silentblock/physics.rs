//! The checks of MODEL.md section 6 (version 1.1) that need no GPU, with its tolerances.

use rand::{RngExt, SeedableRng};
use silentblock::model::dynamics::{
    Aux, Candidate, ModelT, OMEGA, Observer, State, V_B, VX_A, VZ_A, energy, integrate,
};
use silentblock::model::event::{simulate, simulate_traced};
use silentblock::model::modes::{self, jacobian};
use silentblock::model::{Design, EventOutputs, Model, ModelError, Outcome, Params};
use silentblock::report::trace::read_trace_csv;

/// The outputs of an event that must have finished.
pub fn ok(o: &Outcome) -> &EventOutputs {
    o.outputs()
        .unwrap_or_else(|| panic!("the event diverged: {:?}", o.divergence()))
}

fn c0(m: &Model) -> Design {
    Design::baseline(&m.params.design)
}

/// The largest |a_x| of an event.
pub struct MaxAx(pub f64);
impl Observer<f64> for MaxAx {
    fn sample(&mut self, _: u32, _: f64, _: &State<f64>, aux: &Aux<f64>) {
        self.0 = self.0.max(aux.a_x.abs());
    }
}

#[test]
fn rest_state_stays_at_rest() {
    // Flat road: the bump is moved out of the event's reach.
    let mut p = Params::default();
    p.event.lead = 1e3;
    let m = Model::new(p).unwrap();
    let mt = ModelT::<f64>::new(&m);
    let mut obs = MaxAx(0.0);
    let status = integrate(&mt, &Candidate::new(&m, &c0(&m)), [0.0; 17], &mut obs);
    assert_eq!(status, Ok(()));
    assert!(obs.0 < 1e-9, "max |a_x| at rest = {:e} m/s^2", obs.0);
}

#[test]
fn c0_matches_the_independent_implementation() {
    let m = Model::paper();
    let (o, _) = simulate_traced(&m, &c0(&m), 10);
    let o = ok(&o);
    // MODEL.md 1.1: r4 = 0.40990, within 1e-4 relative.
    assert!((o.r4 / 0.40990 - 1.0).abs() < 1e-4, "r4 = {}", o.r4);
    assert!(
        (o.peak_abs_a_x - 2.018).abs() < 0.001,
        "peak |a_x| = {}",
        o.peak_abs_a_x
    );
    assert!(
        (o.tire_fz_min - 184.4).abs() < 0.1,
        "Fz min = {}",
        o.tire_fz_min
    );
    assert!(
        (o.tire_fz_max - 9691.0).abs() < 1.0,
        "Fz max = {}",
        o.tire_fz_max
    );
    assert!(
        (o.module_ext_min * 1e3 + 23.05).abs() < 0.01,
        "ext min = {}",
        o.module_ext_min
    );
    assert!(!o.bumper_engaged && !o.rebound_engaged);
}

#[test]
fn c0_trace_matches_the_golden_time_history() {
    // A copy of shared/golden/c0_trace.csv (MODEL.md 1.1): the independent implementation's
    // trace at C0.
    let [ax, ext, fz] = golden_deviation("c0_trace.csv", &Model::paper());
    // Measured: 5e-9 m/s^2, 5e-11 m, 5e-6 N. The bounds leave room for reordered sums only.
    assert!(ax < 1e-6, "max |a_x - golden| = {ax:e} m/s^2");
    assert!(ext < 1e-8, "max |ext - golden| = {ext:e} m");
    assert!(fz < 1e-3, "max |Fz - golden| = {fz:e} N");
}

/// The largest differences |a_x|, |module extension| and |Fz| of C0's trace on `m` (every
/// 10th step) from the golden time history tests/golden/`file`, whose times it must share.
pub fn golden_deviation(file: &str, m: &Model) -> [f64; 3] {
    let path = format!("{}/tests/golden/{file}", env!("CARGO_MANIFEST_DIR"));
    let golden = read_trace_csv(&std::fs::read_to_string(path).unwrap()).unwrap();
    let (_, tr) = simulate_traced(m, &c0(m), 10);
    assert_eq!(golden.len(), tr.t.len());
    let (mut ax, mut ext, mut fz) = (0f64, 0f64, 0f64);
    for (i, g) in golden.iter().enumerate() {
        assert!((g[0] - tr.t[i]).abs() < 1e-9);
        ax = ax.max((g[1] - tr.a_x[i]).abs());
        ext = ext.max((g[2] - tr.module_ext[i]).abs());
        fz = fz.max((g[3] - tr.tire_fz[i]).abs());
    }
    [ax, ext, fz]
}

#[test]
fn modes_match_the_independent_implementation() {
    let m = Model::paper();
    let md = modes::analyse(&m, &c0(&m)).unwrap();
    let f = |label: &str| md.find(label).unwrap_or_else(|| panic!("no {label} mode"));
    let check = |label: &str, hz: f64, zeta: Option<(f64, f64)>| {
        let x = f(label);
        assert!(
            (x.frequency_hz - hz).abs() < 0.05,
            "{label}: {} Hz vs {hz}",
            x.frequency_hz
        );
        if let Some((z, tol)) = zeta {
            assert!(
                (x.damping_ratio - z).abs() < tol,
                "{label}: zeta {} vs {z}",
                x.damping_ratio
            );
        }
    };
    check("body bounce", 1.26, Some((0.22, 0.01)));
    check("wheel hop", 14.04, Some((0.34, 0.01)));
    check("carrier longitudinal (wind-up)", 15.8, Some((0.027, 0.002)));
    // The two carrier rotations of MODEL.md.
    let rot: Vec<f64> = md
        .oscillatory
        .iter()
        .filter(|x| x.frequency_hz > 20.0 && x.frequency_hz < 60.0)
        .map(|x| x.frequency_hz)
        .collect();
    assert_eq!(rot.len(), 2, "{rot:?}");
    assert!(
        (rot[0] - 25.8).abs() < 0.05 && (rot[1] - 48.8).abs() < 0.05,
        "{rot:?}"
    );
}

#[test]
fn jacobian_has_bounce_near_1_3_hz_wheel_hop_near_14_hz_and_a_drift_pair() {
    let m = Model::paper();
    let jac = jacobian(&m, &c0(&m), &[0.0; 17], 1e-6);
    let eig = jac.complex_eigenvalues();
    let md = modes::analyse(&m, &c0(&m)).unwrap();
    let bounce = md.find("body bounce").unwrap();
    let hop = md.find("wheel hop").unwrap();
    assert!((bounce.frequency_hz - 1.3).abs() < 0.15);
    assert!((hop.frequency_hz - 14.0).abs() < 1.5);
    // Told apart by kinetic energy: the bounce lives in the body, the hop in the carrier.
    assert!(bounce.energy[1] > 0.9, "{:?}", bounce.energy);
    assert!(hop.energy[4] > 0.8, "{:?}", hop.energy);
    let zero = eig.iter().filter(|l| l.norm() < 1e-3).count();
    assert_eq!(zero, 2, "free longitudinal drift gives a zero pair: {eig}");
}

/// r4 at C0 with the scenario's step divided by `div`.
fn r4_at_step_over(div: u32) -> f64 {
    let mut p = Params::default();
    p.event.step /= div as f64;
    p.event.steps *= div;
    let m = Model::new(p).unwrap();
    ok(&simulate(
        &ModelT::<f64>::new(&m),
        &Candidate::new(&m, &c0(&m)),
    ))
    .r4
}

#[test]
fn halving_dt_changes_r4_by_less_than_1e_minus_4() {
    let (a, b) = (r4_at_step_over(1), r4_at_step_over(2));
    let change = (a - b).abs() / b;
    // MODEL.md 1.1: 4e-5 (1.0, with forces jumping in time: 1.5e-4).
    assert!(change < 1e-4, "r4 {a} vs {b} at dt/2: {change:e}");
}

/// Regression: in MODEL.md 1.0 a ray's damping force jumped by about 28 N when it touched the
/// bump's flank, and its rate by about 8 m/s when its hit crossed a sharp corner of the bump.
/// RK4 jumps whenever such an instant crosses a stage time, so r4 had steps of up to 9e-5
/// relative along this scan, which f32 rounding of positions then turned into f32-vs-f64
/// errors above 1e-4. With the contact ramp and rounded corners of 1.1, r4 is smooth.
#[test]
fn r4_has_no_steps_in_k1_from_forces_jumping_at_touchdown() {
    // MODEL.md 1.1: below 1e-5 (the curve's own curvature gives 2.5e-6).
    let (worst, k1) = k1_scan(&Model::paper());
    assert!(
        worst < 1e-5,
        "second difference {worst:e} of r4 at k1 = {k1} kN/mm"
    );
}

/// MODEL.md 6's scan: r4 along k1 = 4.5 .. 5.5 kN/mm in steps of 0.01 (the other rods at
/// C0), its largest second difference relative to r4 and the k1 where it lies.
pub fn k1_scan(m: &Model) -> (f64, f64) {
    let mt = ModelT::<f64>::new(m);
    let k = |i: usize| 4.5 + 0.01 * i as f64;
    let r4: Vec<f64> = (0..=100)
        .map(|i| {
            let d = Design::from_kn_per_mm(&[k(i), 8.0, 1.5, 3.0, 1.5], &m.params.design).unwrap();
            ok(&simulate(&mt, &Candidate::new(m, &d))).r4
        })
        .collect();
    let (worst, at) = (1..100)
        .map(|i| ((r4[i - 1] - 2.0 * r4[i] + r4[i + 1]).abs() / r4[i], i))
        .fold((0.0f64, 0), |a, b| if b.0 > a.0 { b } else { a });
    (worst, k(at))
}

struct EnergyDrift<'a> {
    m: &'a ModelT<f64>,
    c: &'a Candidate<f64>,
    e0: f64,
    max_rel: f64,
}
impl Observer<f64> for EnergyDrift<'_> {
    fn sample(&mut self, _: u32, _: f64, y: &State<f64>, _: &Aux<f64>) {
        let e = energy(self.m, self.c, y);
        self.max_rel = self.max_rel.max((e - self.e0).abs() / self.e0);
    }
}

/// Largest relative energy change over 1 s of the conservative model from `y0` at step dt.
fn energy_drift(design: &Design, y0: State<f64>, dt: f64) -> f64 {
    energy_drift_of(Params::default(), design, y0, dt)
}

/// [`energy_drift`] for the car of `p`.
pub fn energy_drift_of(mut p: Params, design: &Design, y0: State<f64>, dt: f64) -> f64 {
    p.event.step = dt;
    p.event.steps = (1.0 / dt).round() as u32;
    let m = Model::new(p).unwrap();
    let mt = ModelT::<f64>::new(&m).conservative();
    let mut c = Candidate::new(&m, design);
    c.c = [0.0; 5];
    let e0 = energy(&mt, &c, &y0);
    let mut obs = EnergyDrift {
        m: &mt,
        c: &c,
        e0,
        max_rel: 0.0,
    };
    assert_eq!(integrate(&mt, &c, y0, &mut obs), Ok(()));
    obs.max_rel
}

/// Small random body and carrier velocities (seeded), the rest at the design state.
pub fn random_velocities(seed: u64) -> State<f64> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut y0 = [0.0; 17];
    for i in [VX_A, VZ_A, V_B, V_B + 1, V_B + 2] {
        y0[i] = 0.02 * (rng.random::<f64>() - 0.5);
    }
    for w in &mut y0[OMEGA..OMEGA + 3] {
        *w = 0.2 * (rng.random::<f64>() - 0.5);
    }
    y0
}

#[test]
fn energy_is_conserved_without_dissipation_and_drift_falls_with_dt() {
    let y0 = random_velocities(3);
    let m = Model::paper();
    for design in [
        c0(&m),
        Design::from_kn_per_mm(&[12.0, 0.3, 7.0, 1.0, 14.0], &m.params.design).unwrap(),
    ] {
        let d1 = energy_drift(&design, y0, 1e-4);
        let d2 = energy_drift(&design, y0, 5e-5);
        assert!(d1 < 1e-5, "energy drift {d1:e} at dt = 1e-4");
        assert!(d2 * 10.0 < d1, "drift {d1:e} -> {d2:e} on halving dt");
    }
}

#[test]
fn a_step_too_long_for_rk4_is_refused_before_any_candidate_runs() {
    // At 2 ms every candidate diverged (the damper stroke on its 500 N s/m branch is a
    // 4000 1/s mode); the model now refuses such a step, naming it and the longest that works.
    let mut p = Params::default();
    p.event.step = 2e-3;
    p.event.steps = 500;
    match Model::new(p) {
        Err(e @ ModelError::UnstableStep { limit, .. }) => {
            assert!((limit - 6.25e-4).abs() < 1e-9, "{e}");
            let text = e.to_string();
            assert!(
                text.contains("[event] step_s") && text.contains("damper"),
                "{text}"
            );
        }
        other => panic!("expected an unstable step, got {:?}", other.map(|_| ())),
    }
    // The longest step it allows runs every corner of the box without diverging.
    let mut p = Params::default();
    p.event.step = 5e-4;
    p.event.steps = 2000;
    let m = Model::new(p).unwrap();
    let corners = [[0.14; 5], [14.0; 5], [14.0, 0.14, 14.0, 0.14, 14.0]];
    for k in corners {
        let d = Design::from_kn_per_mm(&k, &m.params.design).unwrap();
        let o = simulate(&ModelT::<f64>::new(&m), &Candidate::new(&m, &d));
        assert!(o.is_ok(), "{k:?}: {:?}", o.divergence());
    }
}

/// A design whose r4 jumped by 1.3e-4 under MODEL.md 1.0 when the bump moved by 1e-7 m: a
/// ray's touchdown on the rising flank fell next to an RK4 stage time.
pub fn touchdown_sensitive_design(m: &Model) -> Design {
    Design::from_kn_per_mm(
        &[
            3.32091703714515,
            3.079575952113663,
            0.3865312036516425,
            0.1844824584989749,
            1.4582567713488852,
        ],
        &m.params.design,
    )
    .unwrap()
}

/// Regression: the f32 clock was f32(n) * f32(dt), 2.5e-8 low (f32(1e-4) is), and the road's
/// position lead - v t was formed in f32; together they moved the road by 1e-8 m at the bump
/// and this design's f32 r4 by 1.3e-4 from f64. The road's position is now formed in f64 and
/// rounded once (`ModelT::road_position`).
#[test]
fn f32_road_position_tracks_f64_through_a_touchdown() {
    let m = Model::paper();
    let d = touchdown_sensitive_design(&m);
    let a = ok(&simulate(&ModelT::<f64>::new(&m), &Candidate::new(&m, &d))).r4;
    let b = ok(&simulate(&ModelT::<f32>::new(&m), &Candidate::new(&m, &d))).r4;
    let rel = (b - a).abs() / a;
    assert!(rel < 1e-5, "f32 r4 off by {rel:e}");
}
