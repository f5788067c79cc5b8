//! The dynamics' damper, spring and extension functions against their definitions.

use super::*;

fn paper() -> ModelT<f64> {
    ModelT::new(&Model::paper())
}

#[test]
fn damper_inverse_inverts_each_branch_of_the_damper() {
    // The damper force D(v) of MODEL.md 4.3, written out: 3500 N s/m up to 0.13 m/s in
    // extension, then 1200; 1300 up to 0.13 m/s in compression, then 500.
    let d = |v: f64| {
        if v >= 0.0 {
            if v <= 0.13 {
                3500.0 * v
            } else {
                3500.0 * 0.13 + 1200.0 * (v - 0.13)
            }
        } else if v >= -0.13 {
            1300.0 * v
        } else {
            -1300.0 * 0.13 + 500.0 * (v + 0.13)
        }
    };
    let m = paper();
    for v in [0.0, 0.05, 0.13, 0.2, 1.5, -0.05, -0.13, -0.4, -2.0] {
        let back = damper_rate(&m, d(v));
        assert!((back - v).abs() < 1e-12, "v {v}: {back}");
    }
}

#[test]
fn spring_path_force_in_each_branch() {
    // MODEL.md 4.3: F = F_sp0 + k_c x, plus k_b1 (x - g_b) + k_b2 (x - g_b)^2 past the
    // 50 mm bumper gap, minus k_rb (-x - g_r) past the 70 mm rebound gap.
    let m = paper();
    let f0 = m.spring_preload;
    let cases = [
        (0.0, f0),
        (0.03, f0 + 32e3 * 0.03),
        (-0.05, f0 - 32e3 * 0.05),
        (0.06, f0 + 32e3 * 0.06 + 100e3 * 0.01 + 20e6 * 0.01 * 0.01),
        (-0.08, f0 - 32e3 * 0.08 - 200e3 * 0.01),
    ];
    for (x, want) in cases {
        let got = spring_force(&m, x);
        assert!(
            (got - want).abs() < 1e-9 * want.abs(),
            "x {x}: {got} vs {want}"
        );
    }
}

#[test]
fn extension_without_cancellation_equals_the_length_change() {
    let d0 = V3::<f64>::from_f64([0.1, -0.4, 0.05]);
    for disp in [[1e-3, 2e-4, -3e-4], [0.02, -0.01, 0.03], [-0.05, 0.0, 0.01]] {
        let d = d0 + V3::<f64>::from_f64(disp);
        let want = d.norm() - d0.norm();
        let got = extension(d0, V3::<f64>::from_f64(disp), d.norm(), d0.norm());
        assert!((got - want).abs() < 1e-15, "{got} vs {want}");
    }
}
