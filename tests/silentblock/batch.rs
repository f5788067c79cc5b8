//! The CPU batch: thread-count independence and isolation of diverging candidates.

use silentblock::backend::cpu::simulate_batch;
use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision};
use silentblock::model::{Design, Model, Outcome, Status};
use silentblock::search::sample::uniform_log;

/// Every number of an outcome as bits, so equality means bitwise equality.
pub fn bits(o: &Outcome) -> Vec<u64> {
    let mut v: Vec<u64> = o
        .dynamic_outputs()
        .iter()
        .map(|(_, x)| x.to_bits())
        .collect();
    v.extend(o.rod_peak_tension.iter().map(|x| x.to_bits()));
    v.push(o.bumper_engaged as u64);
    v.push(o.rebound_engaged as u64);
    v
}

fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn cpu_batch_is_bitwise_identical_on_one_and_two_threads() {
    let m = Model::paper();
    let designs = uniform_log(&m.params.design, 12, 11);
    let one = in_pool(1, || simulate_batch::<f64>(&m, &designs, &NoProgress));
    let two = in_pool(2, || simulate_batch::<f64>(&m, &designs, &NoProgress));
    assert_eq!(one.len(), 12);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(a.status, Status::Ok);
        assert_eq!(bits(a), bits(b));
    }
    // The f32 path too.
    let one = in_pool(1, || simulate_batch::<f32>(&m, &designs[..4], &NoProgress));
    let two = in_pool(2, || simulate_batch::<f32>(&m, &designs[..4], &NoProgress));
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(bits(a), bits(b));
    }
}

/// A healthy batch with two bad candidates slotted in: an absurdly stiff rod (10^12 N/m, far
/// outside the box, so RK4 at dt = 1e-4 s is unstable) and a NaN stiffness.
pub fn batch_with_bad_candidates(m: &Model) -> (Vec<Design>, [usize; 2]) {
    let mut designs = uniform_log(&m.params.design, 6, 21);
    let mut stiff = *designs[0].k();
    stiff[2] = 1e12;
    designs.insert(2, Design::unchecked(stiff));
    let mut nan = *designs[1].k();
    nan[4] = f64::NAN;
    designs.insert(5, Design::unchecked(nan));
    (designs, [2, 5])
}

/// The one test body of diverging candidates, run against every backend: each bad candidate
/// is flagged diverged (NaN outputs), the NaN one at its first sample, and every healthy
/// neighbour is bitwise what the same backend gives for it alone.
pub fn check_bad_candidates_are_isolated(backend: &mut dyn Backend, m: &Model) {
    let (designs, bad) = batch_with_bad_candidates(m);
    let out = backend.evaluate(m, &designs, &NoProgress).unwrap();
    for (i, e) in out.iter().enumerate() {
        if bad.contains(&i) {
            assert!(
                matches!(e.dynamic.status, Status::Diverged { .. }),
                "{}: candidate {i}: {:?}",
                backend.describe(),
                e.dynamic.status
            );
            assert!(e.dynamic.r4.is_nan());
        } else {
            assert_eq!(e.dynamic.status, Status::Ok);
            let alone = backend.evaluate(m, &designs[i..=i], &NoProgress).unwrap();
            assert_eq!(bits(&e.dynamic), bits(&alone[0].dynamic), "candidate {i}");
        }
    }
    assert_eq!(out[5].dynamic.status, Status::Diverged { step: 0 });
    // The stiff one within a few steps.
    assert!(matches!(out[2].dynamic.status, Status::Diverged { step } if step < 100));
}

#[test]
fn diverging_candidates_are_flagged_and_leave_their_neighbours_unchanged() {
    let m = Model::paper();
    check_bad_candidates_are_isolated(&mut CpuBackend::new(Precision::F64), &m);
}
