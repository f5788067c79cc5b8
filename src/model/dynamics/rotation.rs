//! The carrier's exact rotation (MODEL.md 4.1): R - I for a rotation vector and the
//! rotation vector's rate for a world-frame angular velocity, with the series forms near 0
//! (the kernel's `sinc`, `rotation_minus_identity`, `rotation_rate`).

use crate::model::real::{M3, Real, V3};
use crate::model::simd::{Simd, branch};

/// The series' quotients x^2/6, x^2/20, x^2/42, x^2/72 of [`sinc`].
#[inline(always)]
fn sinc_quotients<V: Simd>(x2: V) -> [V; 4] {
    [6.0, 20.0, 42.0, 72.0].map(|d| x2 / V::lit(d))
}

/// sin(x)/x, from its series below `T::SINC_SERIES_BELOW` (the kernel's `sinc`), given the
/// series' quotients `q` of x ([`sinc_quotients`]).
#[inline(always)]
fn sinc<V: Simd>(x: V, q: [V; 4]) -> V {
    let small = x.simd_lt(V::lit(V::Scalar::SINC_SERIES_BELOW));
    let one = V::lit(1.0);
    branch!(
        V,
        small,
        one - q[0] * (one - q[1] * (one - q[2] * (one - q[3]))),
        x.simd_sin() / x
    )
}

/// [`sinc`] of x and of x/2, bit for bit, with the four divisions of one series: x/2 is exact,
/// so (x/2)^2 = x^2/4 and each quotient of the half angle is the full angle's times 1/4, also
/// exactly (scaling by a power of two commutes with rounding; only below 1e-150 rad, where
/// every term vanishes against 1, could an underflow tell the two apart). On the carrier's
/// small angles this halves the divisions at the head of every right-hand side's longest chain.
#[inline(always)]
pub fn sinc_and_half<V: Simd>(x: V) -> (V, V) {
    let q = sinc_quotients(x * x);
    let quarter = V::lit(0.25);
    let half = x * V::lit(0.5);
    (sinc(x, q), sinc(half, q.map(|v| v * quarter)))
}

/// R - I for the rotation vector theta, R = exp([theta]x), without cancellation:
/// R - I = a [theta]x + b [theta]x^2, a = sin|t|/|t|, b = (1 - cos|t|)/|t|^2 = sinc(|t|/2)^2 / 2.
#[inline(always)]
pub fn rotation_minus_identity<V: Simd>(th: V3<V>) -> M3<V> {
    let t = th.norm2().simd_sqrt();
    let (a, h) = sinc_and_half(t);
    let b = V::lit(0.5) * h * h;
    let (x, y, z) = (th.x, th.y, th.z);
    M3 {
        r: [
            V3::new(-b * (y * y + z * z), -a * z + b * x * y, a * y + b * x * z),
            V3::new(a * z + b * x * y, -b * (x * x + z * z), -a * x + b * y * z),
            V3::new(-a * y + b * x * z, a * x + b * y * z, -b * (x * x + y * y)),
        ],
    }
}

/// d theta / dt for a world-frame angular velocity omega (exact rotation-vector kinematics);
/// the factor (1 - (t/2) cot(t/2)) / t^2 from its series below `T::RATE_SERIES_BELOW` (the
/// kernel's `rotation_rate`).
#[inline(always)]
pub fn rotation_rate<V: Simd>(th: V3<V>, omega: V3<V>) -> V3<V> {
    let t2 = th.norm2();
    let c = V::lit;
    let f = branch!(
        V,
        t2.simd_lt(c(V::Scalar::RATE_SERIES_BELOW)),
        c(1.0 / 12.0)
            + t2 * (c(1.0 / 720.0)
                + t2 * (c(1.0 / 30240.0) + t2 * (c(1.0 / 1209600.0) + t2 / c(47900160.0)))),
        {
            let h = t2.simd_sqrt() * c(0.5);
            (c(1.0) - h * h.simd_cos() / h.simd_sin()) / t2
        }
    );
    omega - th.cross(omega).scale(c(0.5)) + th.cross(th.cross(omega)).scale(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix3, Rotation3, Vector3};

    fn v3(a: [f64; 3]) -> V3<f64> {
        V3::new(a[0], a[1], a[2])
    }

    #[test]
    fn rotation_minus_identity_matches_rodrigues() {
        for th in [
            [1e-7, -2e-7, 3e-8],
            [1e-3, 2e-4, -5e-4],
            [0.2, -0.1, 0.05],
            [0.7, 0.4, -0.3],
            [-1.5, 1.2, 0.9],
        ] {
            let want =
                Rotation3::from_scaled_axis(Vector3::from(th)).into_inner() - Matrix3::identity();
            let got = rotation_minus_identity(v3(th));
            let got32 = rotation_minus_identity(V3::new(th[0] as f32, th[1] as f32, th[2] as f32));
            let scale = Vector3::from(th).norm();
            for i in 0..3 {
                let (r, r32) = (got.r[i].to_f64(), got32.r[i].to_f64());
                for j in 0..3 {
                    let w = want[(i, j)];
                    assert!((r[j] - w).abs() < 1e-15 + 1e-15 * scale, "{th:?} ({i},{j})");
                    assert!(
                        (r32[j] - w).abs() < 3e-7 * scale.max(1e-3),
                        "f32 {th:?} ({i},{j})"
                    );
                }
            }
        }
    }

    #[test]
    fn rotation_rate_is_the_derivative_of_the_rotation_vector() {
        // theta(t) with R(theta(t)) = exp(t [omega]) R(theta0) for a world-frame omega;
        // theta-dot by a central difference of nalgebra's logarithm.
        let omega = [0.3, -1.1, 0.7];
        for th in [
            [1e-4, 0.0, -2e-4],
            [0.05, 0.02, -0.03],
            [0.6, -0.4, 0.2],
            [1.3, 0.9, -1.0],
        ] {
            let r0 = Rotation3::from_scaled_axis(Vector3::from(th));
            let at =
                |h: f64| (Rotation3::from_scaled_axis(Vector3::from(omega) * h) * r0).scaled_axis();
            // nalgebra's logarithm goes through acos, good to about 1e-16 / |theta| absolute:
            // a step of 1e-4 keeps that and the difference's own error near 1e-9.
            let h = 1e-4;
            let fd = (at(h) - at(-h)) / (2.0 * h);
            for (got, tol) in [
                (rotation_rate(v3(th), v3(omega)).to_f64(), 2e-8),
                (
                    rotation_rate(
                        V3::new(th[0] as f32, th[1] as f32, th[2] as f32),
                        V3::new(omega[0] as f32, omega[1] as f32, omega[2] as f32),
                    )
                    .to_f64(),
                    2e-6,
                ),
            ] {
                for k in 0..3 {
                    assert!((got[k] - fd[k]).abs() < tol, "{th:?}: {got:?} vs {fd:?}");
                }
            }
        }
    }
}
