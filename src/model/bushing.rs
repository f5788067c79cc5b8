//! The rod bushings' characteristic (MODEL.md 4.2): linear by default, or progressive (1.3),
//! F(delta) = k (delta + delta^3 / (3 delta_p^2)) with delta the deflection from the unloaded
//! bushing. k stays the design variable, the small-deflection rate.
//!
//! Everything here is f64 and per design: the static deflection and the tangent at rest are
//! found once per candidate on the host, and the dynamics (`dynamics::element`, the kernel's
//! `element`) add only the increment G(e) of [`Bushing::increment`].

use super::params::RODS;
use super::{Design, Model};

/// Residual of the static deflection's Newton, relative to the preload: F(delta_0) = T_0 to
/// this (f64 rounding leaves about 1e-16).
const STATIC_TOLERANCE: f64 = 1e-14;
/// Most Newton steps for the static deflection; from T_0 / k it takes at most a handful.
const STATIC_MAX_STEPS: usize = 60;

/// One rod's bushing characteristic.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bushing {
    /// Small-deflection rate k_i, N/m.
    pub k: f64,
    /// 1 / delta_p^2, 1/m^2; 0 for a linear bushing.
    pub inv_progression2: f64,
}

impl Bushing {
    /// Force at deflection `delta` from the unloaded bushing, N.
    pub fn force(&self, delta: f64) -> f64 {
        self.k * delta * (1.0 + delta * delta * self.inv_progression2 / 3.0)
    }

    /// Tangent dF/d delta at `delta`, N/m.
    pub fn tangent(&self, delta: f64) -> f64 {
        self.k * (1.0 + delta * delta * self.inv_progression2)
    }

    /// The force's increment over the rest deflection `delta0` for an extension `e` beyond it,
    /// F(delta0 + e) - F(delta0), without cancellation:
    /// k e (1 + (delta0^2 + delta0 e + e^2 / 3) / delta_p^2). The dynamics compute the same
    /// expression in their float type.
    pub fn increment(&self, delta0: f64, e: f64) -> f64 {
        let grow = (delta0 * delta0 + delta0 * e + e * e / 3.0) * self.inv_progression2;
        self.k * e * (1.0 + grow)
    }

    /// The deflection that carries `preload` N, by Newton from preload / k (F is odd, convex
    /// on the preload's side, so Newton from the linear deflection, which lies beyond the
    /// root, converges monotonically). Exactly preload / k for a linear bushing.
    pub fn static_deflection(&self, preload: f64) -> f64 {
        let mut delta = preload / self.k;
        if self.inv_progression2 == 0.0 || preload == 0.0 {
            return delta;
        }
        for _ in 0..STATIC_MAX_STEPS {
            let r = self.force(delta) - preload;
            if r.abs() <= STATIC_TOLERANCE * preload.abs() {
                break;
            }
            delta -= r / self.tangent(delta);
        }
        delta
    }
}

/// What the bushings do to one design at rest: each rod's static deflection and tangent.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Statics {
    /// Deflection delta_i0 that carries the preload T_i0, m (T_i0 / k_i when linear).
    pub deflection: [f64; RODS],
    /// Tangent at that deflection, N/m (k_i when linear).
    pub tangent: [f64; RODS],
}

impl Model {
    /// Whether the rods' bushings are progressive (MODEL.md 1.3).
    pub fn progressive(&self) -> bool {
        self.params.bushings.progression.is_some()
    }

    /// 1 / delta_p^2 of each rod, 1/m^2; zeros when the bushings are linear.
    pub fn inv_progression2(&self) -> [f64; RODS] {
        self.params
            .bushings
            .progression
            .map_or([0.0; RODS], |p| p.map(|dp| 1.0 / (dp * dp)))
    }

    /// The bushing characteristics of design `d`.
    pub fn bushings(&self, d: &Design) -> [Bushing; RODS] {
        let ip2 = self.inv_progression2();
        let k = d.k();
        [0, 1, 2, 3, 4].map(|i| Bushing {
            k: k[i],
            inv_progression2: ip2[i],
        })
    }

    /// The static deflections the dynamics read: [`Model::statics`]'s for progressive
    /// bushings; zeros for linear ones, whose forces do not read them.
    pub fn static_deflection(&self, d: &Design) -> [f64; RODS] {
        if self.progressive() {
            self.statics(d).deflection
        } else {
            [0.0; RODS]
        }
    }

    /// Static deflections and tangents at rest of design `d`.
    pub fn statics(&self, d: &Design) -> Statics {
        let b = self.bushings(d);
        let deflection = [0, 1, 2, 3, 4].map(|i| b[i].static_deflection(self.preload[i]));
        let tangent = [0, 1, 2, 3, 4].map(|i| b[i].tangent(deflection[i]));
        Statics {
            deflection,
            tangent,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::{DEFAULT_PROGRESSION, KN_PER_MM, MM, Params};

    pub(crate) fn progressive(dp: f64) -> Model {
        let mut p = Params::default();
        p.bushings.progression = Some([dp; RODS]);
        Model::new(p).expect("a progressive model")
    }

    #[test]
    fn static_deflections_and_tangents_match_model_md_1_3() {
        let m = progressive(DEFAULT_PROGRESSION);
        let c0 = Design::baseline(&m.params.design);
        let s = m.statics(&c0);
        let want_d = [0.372, -0.175, -0.168, 0.382, -0.935];
        let want_t = [5.173, 8.061, 1.511, 3.109, 1.828];
        for i in 0..RODS {
            let (d, t) = (s.deflection[i] / MM, s.tangent[i] / KN_PER_MM);
            assert!((d - want_d[i]).abs() < 6e-4, "rod {}: {d} mm", i + 1);
            assert!((t - want_t[i]).abs() < 6e-4, "rod {}: {t} kN/mm", i + 1);
        }
        let soft = Design::unchecked([0.14 * KN_PER_MM; RODS]);
        let want = [4.715, -4.137, -1.513, 3.780, -4.269];
        for (i, w) in want.iter().enumerate() {
            let d = m.statics(&soft).deflection[i] / MM;
            assert!((d - w).abs() < 6e-4, "soft rod {}: {d} mm", i + 1);
        }
    }

    #[test]
    fn static_deflection_carries_the_preload_and_is_linear_without_progression() {
        let m = progressive(DEFAULT_PROGRESSION);
        for k in [0.14, 1.0, 5.0, 14.0] {
            let d = Design::unchecked([k * KN_PER_MM; RODS]);
            for (b, t0) in m.bushings(&d).iter().zip(m.preload) {
                let delta = b.static_deflection(t0);
                assert!((b.force(delta) - t0).abs() <= 1e-12 * t0.abs(), "k {k}");
                let lin = Bushing {
                    inv_progression2: 0.0,
                    ..*b
                };
                assert_eq!(lin.static_deflection(t0), t0 / b.k);
                assert_eq!(lin.increment(1e-3, 2e-3), b.k * 2e-3);
            }
        }
    }

    #[test]
    fn increment_is_the_difference_of_forces() {
        let b = Bushing {
            k: 2.0 * KN_PER_MM,
            inv_progression2: 1.0 / (DEFAULT_PROGRESSION * DEFAULT_PROGRESSION),
        };
        for (d0, e) in [
            (0.3e-3, 0.1e-3),
            (-0.9e-3, 2e-3),
            (4e-3, -5e-3),
            (0.0, 1e-6),
        ] {
            let diff = b.force(d0 + e) - b.force(d0);
            let g = b.increment(d0, e);
            assert!(
                (g - diff).abs() <= 1e-9 * diff.abs().max(1.0),
                "{g} vs {diff}"
            );
        }
    }
}
