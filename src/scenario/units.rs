//! The user units of scenario files and their exact conversion to SI.
//!
//! Conversions are written as in the `Default` impls of `model::params` (`x * MM`,
//! `x.to_radians()`, `x / 3.6`), so a file that spells the defaults out parses to them
//! bit-for-bit, and the value written for an SI value is one that converts back to it exactly.

use crate::model::params::{KN_PER_MM, MM, N_PER_MM};

/// kN to N (the K&C load).
const KN: f64 = 1e3;

/// A user unit. The SI units a file uses as they are are named too, so that a key's suffix can
/// be checked against its unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Unit {
    /// A ratio, count or name: no unit, no suffix.
    One,
    Kg,
    S,
    KgM2,
    MPerS2,
    MPerS,
    NSPerM,
    Mm,
    NPerMm,
    NPerMm2,
    KnPerMm,
    Kn,
    KmH,
    Deg,
}

impl Unit {
    /// Every unit.
    #[cfg(test)]
    pub const ALL: [Unit; 14] = [
        Unit::One,
        Unit::Kg,
        Unit::S,
        Unit::KgM2,
        Unit::MPerS2,
        Unit::MPerS,
        Unit::NSPerM,
        Unit::Mm,
        Unit::NPerMm,
        Unit::NPerMm2,
        Unit::KnPerMm,
        Unit::Kn,
        Unit::KmH,
        Unit::Deg,
    ];

    /// How a key in this unit ends (`coil_rate_n_per_mm`), or `None` for [`Unit::One`].
    pub fn suffix(self) -> Option<&'static str> {
        Some(match self {
            Unit::One => return None,
            Unit::Kg => "_kg",
            Unit::S => "_s",
            Unit::KgM2 => "_kg_m2",
            Unit::MPerS2 => "_m_s2",
            Unit::MPerS => "_m_s",
            Unit::NSPerM => "_n_s_per_m",
            Unit::Mm => "_mm",
            Unit::NPerMm => "_n_per_mm",
            Unit::NPerMm2 => "_n_per_mm2",
            Unit::KnPerMm => "_kn_per_mm",
            Unit::Kn => "_kn",
            Unit::KmH => "_km_h",
            Unit::Deg => "_deg",
        })
    }

    pub fn to_si(self, x: f64) -> f64 {
        match self {
            Unit::One
            | Unit::Kg
            | Unit::S
            | Unit::KgM2
            | Unit::MPerS2
            | Unit::MPerS
            | Unit::NSPerM => x,
            Unit::Mm => x * MM,
            Unit::NPerMm => x * N_PER_MM,
            Unit::NPerMm2 => x * N_PER_MM / MM,
            Unit::KnPerMm => x * KN_PER_MM,
            Unit::Kn => x * KN,
            Unit::KmH => x / 3.6,
            Unit::Deg => x.to_radians(),
        }
    }

    fn approx_user_value(self, p: f64) -> f64 {
        match self {
            Unit::One
            | Unit::Kg
            | Unit::S
            | Unit::KgM2
            | Unit::MPerS2
            | Unit::MPerS
            | Unit::NSPerM => p,
            Unit::Mm => p / MM,
            Unit::NPerMm => p / N_PER_MM,
            Unit::NPerMm2 => p * MM / N_PER_MM,
            Unit::KnPerMm => p / KN_PER_MM,
            Unit::Kn => p / KN,
            Unit::KmH => p * 3.6,
            Unit::Deg => p.to_degrees(),
        }
    }

    /// The user value that converts back to exactly `p`, the shortest such if several do
    /// (searched among the neighbours of the approximate inverse); `None` when no user value
    /// near it converts to `p` (an SI value that no scenario file produces).
    pub fn exact_user_value(self, p: f64) -> Option<f64> {
        let x0 = self.approx_user_value(p);
        if !x0.is_finite() {
            return (self.to_si(x0) == p).then_some(x0);
        }
        let mut best: Option<(usize, f64)> = None;
        let mut consider = |x: f64| {
            if self.to_si(x) == p {
                let len = format!("{x:?}").len();
                if best.is_none_or(|(l, _)| len < l) {
                    best = Some((len, x));
                }
            }
        };
        consider(x0);
        let (mut up, mut down) = (x0, x0);
        for _ in 0..16 {
            up = up.next_up();
            down = down.next_down();
            consider(up);
            consider(down);
        }
        best.map(|(_, x)| x)
    }

    /// `p` in user units: exact when a user value gives `p`, else the nearest.
    pub fn user_value(self, p: f64) -> f64 {
        self.exact_user_value(p)
            .unwrap_or_else(|| self.approx_user_value(p))
    }
}

/// A number as TOML writes it (the shortest text that reads back to the same f64).
pub(crate) fn num(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf".into() } else { "-inf".into() }
    } else {
        format!("{x:?}")
    }
}

/// SI value `p` written in `unit`.
pub(crate) fn user(unit: Unit, p: f64) -> String {
    num(unit.user_value(p))
}

/// SI values `p` written in `unit`, as a TOML array.
pub(crate) fn user_array(unit: Unit, p: &[f64]) -> String {
    let items: Vec<String> = p.iter().map(|&x| user(unit, x)).collect();
    format!("[{}]", items.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn user_values_invert_exactly() {
        // For every unit, the written user value of an SI value that some user value gives
        // converts back to that SI value exactly.
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = (state >> 11) as f64 / (1u64 << 53) as f64 * 2000.0 - 1000.0;
            for u in Unit::ALL {
                let p = u.to_si(x);
                let text = user(u, p);
                let y: f64 = text.parse().unwrap();
                assert_eq!(u.to_si(y), p, "{u:?} {x:?} -> {text}");
            }
        }
    }

    #[test]
    fn special_values_are_written_as_toml_reads_them() {
        assert_eq!(num(f64::NAN), "nan");
        assert_eq!(num(f64::NEG_INFINITY), "-inf");
        assert_eq!(num(-0.0), "-0.0");
        assert_eq!(user(Unit::Deg, f64::INFINITY), "inf");
        assert_eq!(user_array(Unit::Mm, &[0.001, -0.0]), "[1.0, -0.0]");
    }
}
