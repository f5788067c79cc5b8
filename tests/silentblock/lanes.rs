//! The vector CPU backend: its f64 lanes against the scalar f64 reference on every output, its
//! f32 lanes against the scalar f32 mirror and within verify's tolerances of the reference,
//! diverging candidates beside healthy ones, batches of any size, and the lane scheduling.

use silentblock::backend::vector::{Isa, Lanes, VectorBackend, lanes, run};
use silentblock::backend::{Backend, CpuBackend, NoProgress, Precision};
use silentblock::model::dynamics::{Candidate, ModelT};
use silentblock::model::{Design, Model, Outcome};
use silentblock::run::bench::outcome_rel_diff;
use silentblock::run::row::{ResultRow, Source};
use silentblock::run::verify::agreement;
use silentblock::search::sample::uniform_log;

use crate::batch::{batch_with_bad_candidates, bits, check_bad_candidates_are_isolated};

/// The instruction sets this CPU can run: the baseline (on x86-64 one lane: the scheduler
/// alone) always, AVX2 where it has it.
fn isas() -> Vec<Isa> {
    let mut v = vec![Isa::Baseline];
    if Isa::detect() == Isa::Avx2 {
        v.push(Isa::Avx2);
    } else {
        eprintln!("this CPU has no AVX2: only the baseline lanes are tested");
    }
    v
}

/// 300 random designs with an unstable and a NaN candidate slotted in between healthy ones:
/// 302 in all, a multiple of neither 4 nor 8 lanes.
fn mixed(m: &Model) -> Vec<Design> {
    let mut designs = uniform_log(&m.params.design, 300, 91);
    let (bad, _) = batch_with_bad_candidates(m);
    designs.insert(6, bad[2].clone());
    designs.insert(9, bad[5].clone());
    designs
}

#[test]
fn f64_lanes_agree_with_the_reference_on_every_output_of_every_candidate() {
    let m = Model::paper();
    let designs = mixed(&m);
    assert_eq!(designs.len(), 302);
    let reference = CpuBackend::new(Precision::F64)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    for isa in isas() {
        let got = VectorBackend::with_isa(Precision::F64, isa)
            .evaluate(&m, &designs, &NoProgress)
            .unwrap();
        assert_eq!(got.len(), designs.len());
        let mut bitwise = 0;
        let mut diverged = 0;
        for (i, (g, r)) in got.iter().zip(&reference).enumerate() {
            // (Debug text, so that the NaN design's NaN criteria compare equal.)
            assert_eq!(
                format!("{:?}", g.kc),
                format!("{:?}", r.kc),
                "{isa:?} design {i}"
            );
            let diff = outcome_rel_diff(&g.dynamic, &r.dynamic);
            assert!(
                diff <= 1e-10,
                "{isa:?} design {i}: {:?} vs {:?}",
                g.dynamic,
                r.dynamic
            );
            bitwise += (bits(&g.dynamic) == bits(&r.dynamic)) as usize;
            diverged += g.dynamic.divergence().is_some() as usize;
        }
        // Both bad candidates diverge (with the reference's step and reason: the diff above is
        // 0 only for the same divergence), the rest are healthy.
        assert_eq!(diverged, 2, "{isa:?}");
        // Every operation of a lane is the scalar's: bit for bit.
        assert_eq!(bitwise, designs.len(), "{isa:?}: {bitwise} bitwise equal");
    }
}

#[test]
fn f32_lanes_equal_the_f32_mirror_and_pass_verify_against_the_reference() {
    let m = Model::paper();
    let designs = uniform_log(&m.params.design, 101, 5);
    let space = &m.params.design;
    let rows = |b: &mut dyn Backend| {
        let e = b.evaluate(&m, &designs, &NoProgress).unwrap();
        (ResultRow::batch(&e, space, &Source::of(b)), e)
    };
    let (reference, _) = rows(&mut CpuBackend::new(Precision::F64));
    let (_, mirror) = rows(&mut CpuBackend::new(Precision::F32));
    for isa in isas() {
        let (lanes, evals) = rows(&mut VectorBackend::with_isa(Precision::F32, isa));
        let a = agreement(&lanes, &reference);
        assert!(a.passes(), "{isa:?}: {:?}", a.failures);
        assert_eq!(a.compared, designs.len());
        for (i, (e, w)) in evals.iter().zip(&mirror).enumerate() {
            assert_eq!(bits(&e.dynamic), bits(&w.dynamic), "{isa:?} design {i}");
            assert_eq!(e.kc, w.kc, "{isa:?} design {i}: K&C");
        }
    }
}

#[test]
fn bad_candidates_leave_their_lane_mates_unchanged() {
    let m = Model::paper();
    for isa in isas() {
        for p in [Precision::F64, Precision::F32] {
            check_bad_candidates_are_isolated(&mut VectorBackend::with_isa(p, isa), &m);
        }
    }
}

#[test]
fn batches_smaller_than_a_pack_and_of_any_size_work() {
    let mut m = Model::paper();
    m.params.event.steps = 2000;
    let designs = uniform_log(&m.params.design, 11, 17);
    for n in [1, 3, 5, 9, 11] {
        let d = &designs[..n];
        let want = CpuBackend::new(Precision::F64)
            .evaluate(&m, d, &NoProgress)
            .unwrap();
        let want32 = CpuBackend::new(Precision::F32)
            .evaluate(&m, d, &NoProgress)
            .unwrap();
        for isa in isas() {
            let got = VectorBackend::with_isa(Precision::F64, isa)
                .evaluate(&m, d, &NoProgress)
                .unwrap();
            let got32 = VectorBackend::with_isa(Precision::F32, isa)
                .evaluate(&m, d, &NoProgress)
                .unwrap();
            assert_eq!(got.len(), n);
            for i in 0..n {
                assert_eq!(bits(&got[i].dynamic), bits(&want[i].dynamic), "{n} {isa:?}");
                assert_eq!(
                    bits(&got32[i].dynamic),
                    bits(&want32[i].dynamic),
                    "{n} {isa:?}"
                );
            }
        }
    }
    assert!(
        VectorBackend::new(Precision::F64)
            .evaluate(&m, &[], &NoProgress)
            .unwrap()
            .is_empty()
    );
}

/// The samples a pack takes for `designs`, and the outcomes.
fn scheduled<T: Lanes>(isa: Isa, model: &Model, designs: &[Design]) -> (u64, Vec<Outcome>) {
    let m = ModelT::<T>::new(model);
    let cands: Vec<_> = designs.iter().map(|d| Candidate::new(model, d)).collect();
    let mut out = vec![None; cands.len()];
    let samples = run::<T>(isa, &m, &cands, &mut |i, o| {
        assert!(out[i].is_none(), "candidate {i} finished twice");
        out[i] = Some(o);
    });
    (samples, out.into_iter().map(Option::unwrap).collect())
}

#[test]
fn a_diverging_candidate_hands_its_lane_to_the_next_at_once() {
    let mut m = Model::paper();
    m.params.event.steps = 1000;
    let steps = m.params.event.steps as u64;
    for isa in isas() {
        let n = lanes(Precision::F64, isa);
        // A full pack: a NaN candidate (diverges at its first sample) and n - 1 healthy ones,
        // then one more healthy one that takes the NaN's lane at once.
        let mut designs = uniform_log(&m.params.design, n, 3);
        let mut nan = *designs[0].k();
        nan[1] = f64::NAN;
        designs.insert(0, Design::unchecked(nan));
        let (samples, out) = scheduled::<f64>(isa, &m, &designs);
        assert!(out[0].divergence().is_some());
        assert!(out[1..].iter().all(|o| o.is_ok()));
        // The last starts in the second sample and ends one after the others; without the
        // refill it would wait for them: 2 (steps + 1).
        assert_eq!(samples, steps + 2, "{isa:?}");
        // A pack of healthy ones: steps + 1.
        let (samples, _) = scheduled::<f64>(isa, &m, &designs[1..]);
        assert_eq!(samples, steps + 1, "{isa:?}");
        // Two packs and one more: three rounds.
        let more = uniform_log(&m.params.design, 2 * n + 1, 4);
        let (samples, _) = scheduled::<f64>(isa, &m, &more);
        assert_eq!(samples, 3 * (steps + 1), "{isa:?}");
    }
}
