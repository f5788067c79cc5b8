//! The CPU batch: thread-count independence and isolation of diverging candidates.

use silentblock::backend::cpu::simulate_batch;
use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision};
use silentblock::model::{Design, DivergenceReason, Model, Outcome};
use silentblock::search::sample::uniform_log;

/// Every number of an outcome as bits, so equality means bitwise equality (a diverged one:
/// its step and reason).
pub fn bits(o: &Outcome) -> Vec<u64> {
    match o {
        Outcome::Ok(e) => {
            let mut v: Vec<u64> = e.numbers().iter().map(|(_, x)| x.to_bits()).collect();
            v.push(e.bumper_engaged as u64);
            v.push(e.rebound_engaged as u64);
            v
        }
        Outcome::Diverged(d) => vec![
            u64::MAX,
            d.step as u64,
            d.reason.map_or(0, |r| r.code()) as u64,
        ],
    }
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
        assert!(a.is_ok());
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
/// is flagged diverged with no outputs, and no criteria, the NaN one at its first sample with
/// its reason (a non-finite state), and every healthy neighbour is bitwise what the same
/// backend gives for it alone.
pub fn check_bad_candidates_are_isolated(backend: &mut dyn Backend, m: &Model) {
    let (designs, bad) = batch_with_bad_candidates(m);
    let out = backend.evaluate(m, &designs, &NoProgress).unwrap();
    for (i, e) in out.iter().enumerate() {
        if bad.contains(&i) {
            assert!(
                e.dynamic.divergence().is_some(),
                "{}: candidate {i}: {:?}",
                backend.describe(),
                e.dynamic
            );
            assert!(e.dynamic.outputs().is_none() && e.criteria(m).is_none());
        } else {
            assert!(e.dynamic.is_ok(), "candidate {i}: {:?}", e.dynamic);
            assert!(e.criteria(m).is_some());
            let alone = backend.evaluate(m, &designs[i..=i], &NoProgress).unwrap();
            assert_eq!(bits(&e.dynamic), bits(&alone[0].dynamic), "candidate {i}");
        }
    }
    let nan = out[5].dynamic.divergence().unwrap();
    assert_eq!(nan.step, 0);
    // k5 = NaN makes the rod's tension, so the carrier's acceleration, NaN at once: the first
    // state it reaches is the velocity after one step, but at step 0 the state is finite and
    // the acceleration a_x of the body already is not.
    assert_eq!(nan.reason, Some(DivergenceReason::Acceleration), "{nan:?}");
    // The stiff one within a few steps, with a reason.
    let stiff = out[2].dynamic.divergence().unwrap();
    assert!(stiff.step < 100 && stiff.reason.is_some(), "{stiff:?}");
}

#[test]
fn diverging_candidates_are_flagged_and_leave_their_neighbours_unchanged() {
    let m = Model::paper();
    check_bad_candidates_are_isolated(&mut CpuBackend::new(Precision::F64), &m);
}
