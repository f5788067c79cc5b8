//! The WGSL kernel on a real adapter (lavapipe in CI): agreement with the CPU reference, odd
//! batch shapes, split submissions, diverging candidates.

use silentblock::backend::gpu::GpuError;
use silentblock::backend::{Backend, BackendError, CpuBackend, Evaluation, NoProgress, Precision};
use silentblock::model::kc::DualBasis;
use silentblock::model::{Design, Model, Params};
use silentblock::run::row::{ResultRow, Source};
use silentblock::run::verify::{Agreement, agreement};
use silentblock::search::sample::uniform_log;

/// The agreement of two backends' evaluations of the same designs, through their rows.
pub fn agree(m: &Model, test: &[Evaluation], reference: &[Evaluation]) -> Agreement {
    let rows = |e: &[Evaluation], p: Precision| {
        let source = Source {
            backend: String::new(),
            precision: p,
        };
        ResultRow::batch(e, &m.params.design, &source)
    };
    agreement(
        &rows(test, Precision::F32),
        &rows(reference, Precision::F64),
    )
}

use super::batch::check_bad_candidates_are_isolated;
use super::common::gpu;

fn bits(e: &Evaluation) -> Vec<u64> {
    let mut v = super::batch::bits(&e.dynamic);
    v.push(e.kc.r1.response.to_bits());
    v.push(e.kc.r5.response.to_bits());
    v
}

/// A shorter event (0.1 s, through the bump) for the tests of batch shapes.
fn short_model() -> Model {
    let mut p = Params::default();
    p.event.steps = 1000;
    Model::new(p).unwrap()
}

#[test]
fn gpu_agrees_with_the_cpu_reference_on_200_random_designs() {
    let Some(mut g) = gpu("gpu_agrees_with_the_cpu_reference_on_200_random_designs") else {
        return;
    };
    let m = Model::paper();
    let designs = uniform_log(&m.params.design, 200, 2024);
    let ge = g.evaluate(&m, &designs, &NoProgress).unwrap();
    let c64 = CpuBackend::new(Precision::F64)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    let c32 = CpuBackend::new(Precision::F32)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    let a = agree(&m, &ge, &c64);
    assert_eq!(a.compared, 200, "every candidate completes");
    assert!(a.passes(), "{:?}", a.failures);
    // The targets of MODEL.md 1.1 with margin (the full check is `verify --n 4096`).
    assert!(a.r4_max_rel_err < 3e-5, "r4 max rel {:e}", a.r4_max_rel_err);
    // Against the same code in f32 the kernel differs by rounding only.
    let b = agree(&m, &ge, &c32);
    assert!(
        b.r4_max_rel_err < 1e-5,
        "gpu vs cpu f32: {:e}",
        b.r4_max_rel_err
    );
    check_kc_against_the_f32_mirror(&m, &designs, &ge, &c32, is_lavapipe(&g.ctx.info));
    for o in &a.outputs {
        // The tire's minimum force comes near zero for designs that almost lift the wheel
        // (milli-newtons absolute); every other output 1e-4.
        let tol = if o.name == "tire_fz_min_N" {
            1e-3
        } else {
            1e-4
        };
        assert!(o.max < tol, "{}: max err {:e}", o.name, o.max);
    }
}

/// Whether the adapter is Mesa's lavapipe (llvmpipe), whose kernel K&C is the CPU's f32
/// mirror's bit for bit: it rounds every operation as IEEE does, contracts nothing into a
/// fused multiply-add and divides correctly rounded.
fn is_lavapipe(info: &wgpu::AdapterInfo) -> bool {
    info.name.contains("llvmpipe") || info.driver.contains("llvmpipe")
}

/// Unit roundoff of f32, 2^-24.
const U32: f64 = f32::EPSILON as f64 / 2.0;

/// The most the kernel's K&C responses [r1, r2, r3, r5] (rad) may differ from the CPU's f32
/// mirror of the same dual-basis solve (`kc::DualBasis::solve`, the kernel's `kc_main`) for
/// rod stiffnesses `k`, N/m. Both start from the same f32 inputs.
///
/// Each computed response v = sum_r t_r x_r, x_r = l_r / d_r - beta (b.x) b_r / d_r,
/// beta = k_t / (1 + k_t b.(b/d)), is within gamma S of the exact one, where S is the same
/// expression evaluated on absolute values (a sum can cancel; S bounds what its rounding can
/// leave) and gamma sums the relative error bounds of the roundings along the longest chain of
/// operations (first order). On the CPU every operation is correctly rounded, <= u; on a GPU
/// add, subtract and multiply are too, a multiply-add contracted into an FMA rounds once
/// instead of twice, and WGSL allows a division 2.5 ulp, <= 5 u. The longest chain is the
/// beta term: b/d, its products and their sum of six give b.(b/d) (11 u on the GPU, 7 u on
/// the CPU); k_t *, 1 + and k_t / give beta (18 u, 10 u); l/d, b * and a sum of six give b.x
/// (11 u, 7 u); * beta, * b/d with its own division, the subtraction, * t and a sum of six
/// (14 u, 10 u): 43 u on the GPU, 27 u on the CPU, so the two differ by at most 70 u S, taken
/// as 80 u S for the second-order terms. Without cancellation S is |v| and that is 40 to 80
/// ulp of the angle; a translation error (a wrong index or sign) is orders of magnitude
/// larger.
fn kc_f32_bound(basis: &DualBasis, k: &[f64; 5]) -> [f64; 4] {
    let diag = [k[0], k[1], k[2], k[3], k[4], basis.coil_rate];
    let b = basis.support.map(f64::abs);
    let b_over_d: Vec<f64> = (0..6).map(|r| b[r] / diag[r]).collect();
    let bdb: f64 = (0..6).map(|r| b[r] * b_over_d[r]).sum();
    let kt = basis.vertical_rate;
    let beta = kt / (1.0 + kt * bdb);
    let mut s = [[0.0; 3]; 3];
    for (case, load) in basis.loads.iter().enumerate() {
        let x0: Vec<f64> = (0..6).map(|r| load[r].abs() / diag[r]).collect();
        let by: f64 = (0..6).map(|r| b[r] * x0[r]).sum();
        let x: Vec<f64> = (0..6).map(|r| x0[r] + beta * by * b_over_d[r]).collect();
        for (row, t) in basis.rows.iter().enumerate() {
            s[case][row] = (0..6).map(|r| t[r].abs() * x[r]).sum();
        }
    }
    // rows: 0 q_x, 1 eps_x, 2 eps_z; r1, r2, r3 are eps_z of the three cases, r5 eps_x of
    // the third.
    [s[0][2], s[1][2], s[2][2], s[2][1]].map(|s| 80.0 * U32 * s)
}

/// The kernel's K&C responses against the CPU's f32 mirror: within what f32 rounding allows
/// ([`kc_f32_bound`]), and on lavapipe bit for bit.
fn check_kc_against_the_f32_mirror(
    m: &Model,
    designs: &[Design],
    gpu: &[Evaluation],
    cpu: &[Evaluation],
    bit_for_bit: bool,
) {
    let basis = m.basis.clone();
    let responses = |e: &Evaluation| [e.kc.r1, e.kc.r2, e.kc.r3, e.kc.r5].map(|c| c.response);
    for (i, ((d, g), c)) in designs.iter().zip(gpu).zip(cpu).enumerate() {
        let k = d.k().map(|k| k as f32 as f64);
        let bound = kc_f32_bound(&basis, &k);
        for (a, ((x, y), tol)) in responses(g).iter().zip(responses(c)).zip(bound).enumerate() {
            if bit_for_bit {
                assert_eq!(
                    x.to_bits(),
                    y.to_bits(),
                    "design {i} angle {a}: {x:e} vs {y:e} rad"
                );
            }
            assert!(
                (x - y).abs() <= tol,
                "design {i} angle {a}: {x:e} vs {y:e} rad, beyond the f32 bound {tol:e}"
            );
        }
    }
}

#[test]
fn gpu_batch_shapes_empty_one_and_not_a_multiple_of_the_workgroup() {
    let Some(mut g) = gpu("gpu_batch_shapes_empty_one_and_not_a_multiple_of_the_workgroup") else {
        return;
    };
    let m = short_model();
    assert!(g.evaluate(&m, &[], &NoProgress).unwrap().is_empty());
    let designs = uniform_log(&m.params.design, 67, 9);
    let all = g.evaluate(&m, &designs, &NoProgress).unwrap();
    assert_eq!(all.len(), 67);
    let one = g.evaluate(&m, &designs[66..], &NoProgress).unwrap();
    assert_eq!(one.len(), 1);
    // The last candidate of a partial workgroup is the same alone.
    assert_eq!(bits(&one[0]), bits(&all[66]));
    let cpu = CpuBackend::new(Precision::F64)
        .evaluate(&m, &designs, &NoProgress)
        .unwrap();
    assert!(agree(&m, &all, &cpu).passes());
}

#[test]
fn gpu_batch_split_across_submissions_and_sub_batches_is_unchanged() {
    let Some(mut g) = gpu("gpu_batch_split_across_submissions_and_sub_batches_is_unchanged") else {
        return;
    };
    let m = short_model();
    let designs = uniform_log(&m.params.design, 40, 4);
    let whole = g.evaluate(&m, &designs, &NoProgress).unwrap();
    g.options.steps_per_submit = Some(7);
    g.options.max_batch = Some(16);
    assert_eq!(g.batch_limit(), 16);
    let split = g.evaluate(&m, &designs, &NoProgress).unwrap();
    for (a, b) in whole.iter().zip(&split) {
        assert_eq!(bits(a), bits(b));
    }
}

#[test]
fn gpu_flags_diverging_candidates_and_leaves_their_neighbours_unchanged() {
    let Some(mut g) = gpu("gpu_flags_diverging_candidates_and_leaves_their_neighbours_unchanged")
    else {
        return;
    };
    check_bad_candidates_are_isolated(&mut *g, &short_model());
}

/// Regression: the kernel's clock was step * dt in f32 (biased 2.5e-8 low, and a split
/// product was factored back by the driver's compiler) and it formed the road's position
/// lead - v t in f32, which moved this design's r4 by 1.3e-4 from f64. The host now writes
/// the road's position at each stage of each step, from f64.
#[test]
fn gpu_road_position_tracks_f64_through_a_touchdown() {
    let Some(mut g) = gpu("gpu_road_position_tracks_f64_through_a_touchdown") else {
        return;
    };
    let m = Model::paper();
    let d = [super::physics::touchdown_sensitive_design(&m)];
    let a = g.evaluate(&m, &d, &NoProgress).unwrap();
    let b = CpuBackend::new(Precision::F64)
        .evaluate(&m, &d, &NoProgress)
        .unwrap();
    let r4 = |e: &Evaluation| super::physics::ok(&e.dynamic).r4;
    let rel = (r4(&a[0]) - r4(&b[0])).abs() / r4(&b[0]);
    assert!(rel < 1e-5, "gpu r4 off by {rel:e}");
}

/// Regression: llvmpipe leaves a loop silently once an invocation has run 65535 loop
/// iterations in one dispatch, so a long chunk came back with ~215 of 301 samples. The backend
/// caps chunks on software adapters and checks every candidate's sample count.
#[test]
fn a_kernel_run_cut_short_by_the_device_is_an_error_not_a_result() {
    let Some(mut g) = gpu("a_kernel_run_cut_short_by_the_device_is_an_error_not_a_result") else {
        return;
    };
    if !g.ctx.is_software() {
        eprintln!("skipping: the loop limiter is llvmpipe's; this adapter is hardware");
        return;
    }
    let m = short_model();
    let designs = [Design::baseline(&m.params.design)];
    g.options.ignore_software_limit = true;
    g.options.steps_per_submit = Some(1000);
    match g.evaluate(&m, &designs, &NoProgress) {
        Err(BackendError::Gpu(GpuError::Incomplete { got, want, .. })) => {
            assert_eq!(want, 1001);
            assert!(got < want);
        }
        other => panic!(
            "expected an incomplete run, got {:?}",
            other.map(|v| v.len())
        ),
    }
    // With the cap (the default) the same run is complete.
    g.options.ignore_software_limit = false;
    let ok = g.evaluate(&m, &designs, &NoProgress).unwrap();
    assert!(ok[0].dynamic.is_ok());
}

/// On a software adapter each chunk is budgeted by where the pairs are (schedule.rs): chunks
/// of flat-road steps, in which a pair stops before a step that could reach the road, then
/// chunks of steps that reach it until no pair's last step did. Pairs stopped and resumed so
/// give the bits of a run in short chunks within the worst-case budget, in far fewer
/// submissions (the paper's event: 133, where 5-step chunks take 2,001).
#[test]
fn chunks_budgeted_by_where_the_road_is_give_the_bits_of_worst_case_chunks() {
    let Some(mut g) =
        gpu("chunks_budgeted_by_where_the_road_is_give_the_bits_of_worst_case_chunks")
    else {
        return;
    };
    if !g.ctx.is_software() {
        eprintln!("skipping: chunks are budgeted on software adapters only; this one is hardware");
        return;
    }
    let m = Model::paper();
    let mut designs = uniform_log(&m.params.design, 20, 17);
    designs.push(Design::baseline(&m.params.design));
    let budgeted = g.evaluate(&m, &designs, &NoProgress).unwrap();
    let budgeted_submissions = g.last_batch.submissions;
    // Every chunk 5 steps, below the budget of steps that reach the road, unbudgeted.
    g.options.ignore_software_limit = true;
    g.options.steps_per_submit = Some(5);
    let short = g.evaluate(&m, &designs, &NoProgress).unwrap();
    let short_submissions = g.last_batch.submissions;
    assert_eq!(short_submissions, 10_001usize.div_ceil(5));
    for (i, (a, b)) in budgeted.iter().zip(&short).enumerate() {
        assert!(a.dynamic.is_ok(), "design {i}: {:?}", a.dynamic);
        assert_eq!(bits(a), bits(b), "design {i}");
    }
    assert!(
        budgeted_submissions * 8 < short_submissions,
        "{budgeted_submissions} budgeted submissions against {short_submissions}"
    );
}
