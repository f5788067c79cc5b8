//! Each rod's peak bushing deflection max_t |e_i(t)| (MODEL.md 4.7) and the `deflection`
//! criterion (5.1): against the rods' lengths recomputed from the sampled states, softer
//! bushings deflecting more, and the result row's columns.

use silentblock::backend::{Backend, CpuBackend, Evaluation, NoProgress, Precision};
use silentblock::model::criteria::{self, CriterionId};
use silentblock::model::dynamics::{Aux, Candidate, ModelT, Observer, Q, State, THETA, X_A, Z_A};
use silentblock::model::event::simulate_observed;
use silentblock::model::params::RODS;
use silentblock::model::{Design, EventOutputs, Model};
use silentblock::run::row::{ResultRow, Source};

use crate::physics::ok;

/// Per rod, the largest |e_i| over the samples twice: as the right-hand side reports it, and
/// as |d| - |d0| from the sampled state by the rotation's Rodrigues form (no shared code with
/// the element's cancellation-free extension).
struct Peaks<'a> {
    m: &'a ModelT<f64>,
    aux: [f64; RODS],
    geometric: [f64; RODS],
    samples: u32,
}

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// R p for the rotation vector `th`: p cos t + (k x p) sin t + k (k.p)(1 - cos t).
fn rotate(th: [f64; 3], p: [f64; 3]) -> [f64; 3] {
    let t = norm(th);
    if t == 0.0 {
        return p;
    }
    let k = th.map(|x| x / t);
    let cross = [
        k[1] * p[2] - k[2] * p[1],
        k[2] * p[0] - k[0] * p[2],
        k[0] * p[1] - k[1] * p[0],
    ];
    let kp = k[0] * p[0] + k[1] * p[1] + k[2] * p[2];
    let (s, c) = t.sin_cos();
    std::array::from_fn(|i| p[i] * c + cross[i] * s + k[i] * kp * (1.0 - c))
}

impl Observer<f64> for Peaks<'_> {
    fn sample(&mut self, _: u32, _: f64, y: &State<f64>, aux: &Aux<f64>) {
        self.samples += 1;
        let body = [y[X_A], 0.0, y[Z_A]];
        let q = [y[Q], y[Q + 1], y[Q + 2]];
        let th = [y[THETA], y[THETA + 1], y[THETA + 2]];
        for i in 0..RODS {
            self.aux[i] = self.aux[i].max(aux.ext[i].abs());
            let p = self.m.carrier[i];
            let p = [p.x, p.y, p.z];
            let d0 = self.m.d0[i];
            let d0 = [d0.x, d0.y, d0.z];
            // d = A - P(t): the body point moves with the body, the carrier point with q and
            // the rotation; at the design state d = d0.
            let rp = rotate(th, p);
            let d = add(add(d0, add(body, p)), add(q, rp).map(|x| -x));
            let e = norm(d) - norm(d0);
            self.geometric[i] = self.geometric[i].max(e.abs());
        }
    }
}

fn c0(m: &Model) -> Design {
    Design::baseline(&m.params.design)
}

fn soft(m: &Model) -> Design {
    Design::from_kn_per_mm(&[0.14; RODS], &m.params.design).unwrap()
}

/// The outputs of `design`'s event with the peaks of its samples.
fn run_with_peaks(m: &Model, design: &Design) -> (EventOutputs, [f64; RODS], [f64; RODS]) {
    let mt = ModelT::<f64>::new(m);
    let mut peaks = Peaks {
        m: &mt,
        aux: [0.0; RODS],
        geometric: [0.0; RODS],
        samples: 0,
    };
    let out = simulate_observed(&mt, &Candidate::new(m, design), &mut peaks);
    assert_eq!(
        peaks.samples,
        m.params.event.steps + 1,
        "every step, t = 0 included"
    );
    (*ok(&out), peaks.aux, peaks.geometric)
}

#[test]
fn c0_rod_deflections_are_the_peaks_of_the_rods_length_changes() {
    let m = Model::paper();
    let (o, aux, geometric) = run_with_peaks(&m, &c0(&m));
    let mm = o.rod_peak_deflection.map(|e| e * 1e3);
    eprintln!("C0 peak bushing deflections, mm: {mm:?}");
    for i in 0..RODS {
        let e = o.rod_peak_deflection[i];
        assert!(e.is_finite() && e > 0.0, "rod {}: {e}", i + 1);
        // The statistic is the largest |e_i| the samples carry, to the bit.
        assert_eq!(e.to_bits(), aux[i].to_bits(), "rod {}", i + 1);
        // And |e_i| is the rod's length change, to 1e-12 m (the naive |d| - |d0| loses only
        // a few ulps of the 0.3 m length).
        assert!(
            (e - geometric[i]).abs() < 1e-12,
            "rod {}: {e:e} against |d| - |d0| {:e}",
            i + 1,
            geometric[i]
        );
        // A bump 5 cm high: deflections of a fraction of a millimetre up to a few.
        assert!(mm[i] > 1e-3 && mm[i] < 20.0, "rod {}: {} mm", i + 1, mm[i]);
    }
    assert_eq!(o.peak_deflection(), aux.iter().copied().fold(0.0, f64::max));
}

#[test]
fn softer_bushings_deflect_more() {
    let m = Model::paper();
    let (base, _, _) = run_with_peaks(&m, &c0(&m));
    let (soft, aux, geometric) = run_with_peaks(&m, &soft(&m));
    eprintln!(
        "all rods 0.14 kN/mm, peak bushing deflections, mm: {:?}",
        soft.rod_peak_deflection.map(|e| e * 1e3)
    );
    for i in 0..RODS {
        assert_eq!(soft.rod_peak_deflection[i].to_bits(), aux[i].to_bits());
        assert!((soft.rod_peak_deflection[i] - geometric[i]).abs() < 1e-12);
        // Every rod at the bottom of the box deflects more than at C0.
        assert!(
            soft.rod_peak_deflection[i] > base.rod_peak_deflection[i],
            "rod {}",
            i + 1
        );
    }
    // The criterion: the largest rod's, several times C0's.
    assert!(
        soft.peak_deflection() > 2.0 * base.peak_deflection(),
        "soft {:e} m against C0 {:e} m",
        soft.peak_deflection(),
        base.peak_deflection()
    );
}

fn evaluate(m: &Model, designs: &[Design], p: Precision) -> Vec<Evaluation> {
    CpuBackend::new(p)
        .evaluate(m, designs, &NoProgress)
        .unwrap()
}

#[test]
fn the_row_holds_each_rods_peak_deflection_and_the_criterion_in_mm() {
    let m = Model::paper();
    let designs = [c0(&m), soft(&m)];
    let evals = evaluate(&m, &designs, Precision::F64);
    let source = Source {
        backend: "test".into(),
        precision: Precision::F64,
    };
    let deflection = CriterionId::from_name("deflection").unwrap();
    assert_eq!(deflection, CriterionId::DEFLECTION);
    assert_eq!(deflection.entry().unit, "mm");
    assert!(!deflection.entry().default);
    let mut criterion = Vec::new();
    for e in &evals {
        let o = e.dynamic.outputs().unwrap();
        let row = ResultRow::new(0, e, &m.params.design, &source);
        let v = row.to_json();
        let per_rod: Vec<f64> = v["bushing_deflection_peak_mm"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(per_rod.len(), RODS);
        for (mm, metres) in per_rod.iter().zip(o.rod_peak_deflection) {
            assert_eq!(*mm, metres * 1e3);
        }
        let largest = per_rod.iter().copied().fold(0.0, f64::max);
        assert_eq!(v["deflection_mm"].as_f64(), Some(largest));
        // The criterion's value is its column's number.
        let r = criteria::of(e, &m).unwrap();
        assert_eq!(r[deflection.index()], largest);
        assert_eq!(deflection.from_column(largest, &m), largest);
        // Five columns, numbered like the tensions', each compared by verify.
        let columns = row.columns();
        for n in 1..=RODS {
            let name = format!("bushing_deflection_peak_mm_{n}");
            assert!(columns.iter().any(|(c, _)| *c == name), "{name}");
            assert!(row.outputs().iter().any(|(c, _)| *c == name), "{name}");
        }
        criterion.push(largest);
    }
    assert!(criterion[1] > criterion[0], "{criterion:?}");
}

#[test]
fn f32_deflections_are_within_rounding_of_the_reference() {
    let m = Model::paper();
    let designs = silentblock::search::sample::uniform_log(&m.params.design, 16, 7);
    let a = evaluate(&m, &designs, Precision::F64);
    let b = evaluate(&m, &designs, Precision::F32);
    for (i, (x, y)) in a.iter().zip(&b).enumerate() {
        let (Some(x), Some(y)) = (x.dynamic.outputs(), y.dynamic.outputs()) else {
            continue;
        };
        for r in 0..RODS {
            let (p, q) = (x.rod_peak_deflection[r], y.rod_peak_deflection[r]);
            let floor = 1e-3 * x.peak_deflection();
            assert!(
                (p - q).abs() / p.max(floor) < 1e-4,
                "design {i} rod {}: f64 {p:e} against f32 {q:e}",
                r + 1
            );
        }
    }
}
