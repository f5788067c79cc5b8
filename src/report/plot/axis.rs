//! Axes: linear or log scales fitted to data, their ticks and labels, and the number formats
//! (superscripts, thousands separators) that every figure's text uses.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// The axis range of the finite `values` (0 included if `include_zero`), widened by `pad` of
/// its span on each side; a degenerate range is widened so that it has a span.
pub(super) fn range(values: impl Iterator<Item = f64>, include_zero: bool, pad: f64) -> Range<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if include_zero {
        lo = lo.min(0.0);
        hi = hi.max(0.0);
    }
    if lo > hi {
        return 0.0..1.0;
    }
    let span = hi - lo;
    let scale = lo.abs().max(hi.abs());
    if span <= 1e-9 * scale || span == 0.0 {
        let half = if scale > 0.0 { 0.05 * scale } else { 1.0 };
        return (lo - half)..(hi + half);
    }
    (lo - pad * span)..(hi + pad * span)
}

/// A quantity spanning more than this many decades gets a log axis (unless it is forced).
pub(super) const LOG_DECADES: f64 = 2.0;
/// A log axis reaches at most this many decades below the largest value; smaller values and
/// zeros are raised to a floor there, so that a stray 1e-30 does not flatten the rest.
const MAX_LOG_DECADES: f64 = 10.0;

/// One axis (or colour scale): linear, or log10 of the value.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Scale {
    pub(super) log: bool,
    /// The drawn range, in axis units (the value, or its log10 on a log axis).
    pub(super) lo: f64,
    pub(super) hi: f64,
    /// The range of the data alone, in axis units (what histogram bins and colours span).
    pub(super) data_lo: f64,
    pub(super) data_hi: f64,
    /// Log axis only: finite values below this (zeros too) are drawn at it.
    pub(super) floor: f64,
    /// How many values were raised to `floor`.
    pub(super) clamped: usize,
    /// About how many labelled ticks the axis gets.
    ticks: usize,
}

/// Labelled ticks of an axis in a small panel (see [`Scale::with_ticks`] for a large one).
const TICKS: usize = 4;

impl Scale {
    /// Fits the finite `values`: a log axis if they span more than [`LOG_DECADES`] (or
    /// `force_log`) and some are positive, else linear; `pad` widens the drawn range by that
    /// fraction of the span on each side.
    pub(super) fn fit(values: impl Iterator<Item = f64>, force_log: bool, pad: f64) -> Scale {
        let finite: Vec<f64> = values.filter(|v| v.is_finite()).collect();
        let max = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let min_pos = finite
            .iter()
            .copied()
            .filter(|&v| v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let log = max > 0.0 && (force_log || (max / min_pos).log10() > LOG_DECADES);
        if !log {
            let data = range(finite.iter().copied(), false, 0.0);
            let drawn = range(finite.iter().copied(), false, pad);
            return Scale::linear_with_data(drawn, data);
        }
        let lowest = min_pos.max(max * 10f64.powf(-MAX_LOG_DECADES));
        // At least a decade of room below the smallest value keeps the clamped designs apart
        // from it; a power of ten reads well in the note.
        let floor = if finite.iter().any(|&v| v < lowest) {
            10f64.powf((lowest.log10() - 1.0).floor())
        } else {
            lowest
        };
        let clamped = finite.iter().filter(|&&v| v < floor).count();
        let ends = [floor.log10(), max.log10()];
        let data = range(ends.into_iter(), false, 0.0);
        let drawn = range(ends.into_iter(), false, pad);
        Scale {
            log: true,
            lo: drawn.start,
            hi: drawn.end,
            data_lo: data.start,
            data_hi: data.end,
            floor,
            clamped,
            ticks: TICKS,
        }
    }

    pub(super) fn linear(lo: f64, hi: f64) -> Scale {
        Scale::linear_with_data(lo..hi, lo..hi)
    }

    fn linear_with_data(drawn: Range<f64>, data: Range<f64>) -> Scale {
        Scale {
            log: false,
            lo: drawn.start,
            hi: drawn.end,
            data_lo: data.start,
            data_hi: data.end,
            floor: f64::NEG_INFINITY,
            clamped: 0,
            ticks: TICKS,
        }
    }

    /// The same scale drawn over `lo..hi` (axis units) instead.
    pub(super) fn spanning(&self, lo: f64, hi: f64) -> Scale {
        Scale {
            lo,
            hi,
            ..self.clone()
        }
    }

    /// The same scale with about `ticks` labelled ticks.
    pub(super) fn with_ticks(&self, ticks: usize) -> Scale {
        Scale {
            ticks,
            ..self.clone()
        }
    }

    /// The step of a linear axis's ticks.
    fn linear_step(&self) -> f64 {
        nice_step((self.hi - self.lo) / self.ticks as f64)
    }

    /// Where `v` goes on this axis; `None` for a value that is not finite.
    pub(super) fn axis(&self, v: f64) -> Option<f64> {
        if !v.is_finite() {
            None
        } else if self.log {
            Some(v.max(self.floor).log10())
        } else {
            Some(v)
        }
    }

    /// See [`Scale::fine`].
    const FINE_LOG_DECADES: f64 = 2.5;

    /// Whether this is a log axis labelled at 1, 2 and 5 in each decade: one of at most
    /// [`Self::FINE_LOG_DECADES`] decades between 0.01 and 10⁴, where those labels are short plain
    /// numbers. Other log axes are labelled at powers of ten.
    fn fine(&self) -> bool {
        self.log && self.hi - self.lo <= Self::FINE_LOG_DECADES && self.lo >= -2.0 && self.hi <= 4.0
    }

    /// Labelled ticks and the extra (light) grid lines, in axis units.
    fn ticks(&self) -> (Vec<f64>, Vec<f64>) {
        let (lo, hi) = (self.lo, self.hi);
        if !self.log {
            let step = self.linear_step();
            return (multiples(lo, hi, step), multiples(lo, hi, step / 2.0));
        }
        let decades = hi - lo;
        let (first, last) = (lo.floor() as i32, hi.ceil() as i32);
        let inside = |a: f64| a >= lo - 1e-9 && a <= hi + 1e-9;
        let mut major = Vec::new();
        let mut minor = Vec::new();
        if self.fine() {
            for e in first..=last {
                for m in 1..=9 {
                    let a = f64::from(e) + f64::from(m).log10();
                    if inside(a) {
                        if matches!(m, 1 | 2 | 5) {
                            major.push(a);
                        } else {
                            minor.push(a);
                        }
                    }
                }
            }
        } else {
            let step = (decades / (self.ticks + 1) as f64).ceil().max(1.0) as i32;
            for e in first..=last {
                let a = f64::from(e);
                if e.rem_euclid(step) == 0 && inside(a) {
                    major.push(a);
                } else if step > 1 && inside(a) {
                    minor.push(a);
                }
                // Beyond four decades, lines at 2..9 times each power would crowd the grid.
                if step == 1 && decades <= 4.0 {
                    minor.extend(
                        (2..=9)
                            .map(|m| a + f64::from(m).log10())
                            .filter(|&a| inside(a)),
                    );
                }
            }
        }
        if major.len() < 2 {
            // Less than a 1-2-5 interval: ordinary ticks of the value itself.
            let (a, b) = (10f64.powf(lo), 10f64.powf(hi));
            let step = nice_step((b - a) / self.ticks as f64);
            major = multiples(a, b, step)
                .into_iter()
                .filter(|&v| v > 0.0)
                .map(f64::log10)
                .collect();
            minor.clear();
        }
        (major, minor)
    }

    /// The text of a tick at `a` (axis units).
    pub(super) fn label(&self, a: f64) -> String {
        if !self.log {
            return fmt_linear(a, self.linear_step());
        }
        if !self.fine() && (a - a.round()).abs() < 1e-9 {
            format!("10{}", superscript(a.round() as i32))
        } else {
            fmt_value(10f64.powf(a))
        }
    }

    /// The plotters axis: this range with these ticks.
    pub(super) fn coord(&self) -> Ticked {
        let (major, minor) = self.ticks();
        Ticked {
            linear: (self.lo..self.hi).into(),
            major,
            minor,
        }
    }

    /// Says which values of `name` a log axis raised to its floor, if any.
    pub(super) fn clamp_note(&self, name: &str) -> Option<String> {
        (self.log && self.clamped > 0).then(|| {
            let floor = fmt_value(self.floor);
            format!(
                "{name}: {} values below {floor} (zeros included) are drawn at {floor} on the log axis",
                thousands(self.clamped),
            )
        })
    }
}

/// A linear plotters axis (in a [`Scale`]'s axis units) with the scale's own ticks: labelled ones
/// and the light grid lines between them.
pub(super) struct Ticked {
    linear: RangedCoordf64,
    major: Vec<f64>,
    minor: Vec<f64>,
}

impl Ticked {
    /// An axis over `range` with no ticks at all.
    pub(super) fn bare(range: Range<f64>) -> Ticked {
        Ticked {
            linear: range.into(),
            major: Vec::new(),
            minor: Vec::new(),
        }
    }
}

impl Ranged for Ticked {
    // The labels come from `Scale::label` through the mesh's formatter.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.minor.clone()
        } else {
            self.major.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.linear.range()
    }
}

/// 1, 2 or 5 times a power of ten, the nearest to `raw`.
fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let e = 10f64.powf(raw.log10().floor());
    let f = raw / e;
    let m = if f < 1.5 {
        1.0
    } else if f < 3.5 {
        2.0
    } else if f < 7.5 {
        5.0
    } else {
        10.0
    };
    m * e
}

/// The multiples of `step` within `lo..=hi` (at most a few hundred).
fn multiples(lo: f64, hi: f64, step: f64) -> Vec<f64> {
    if !(step > 0.0 && lo.is_finite() && hi.is_finite()) || (hi - lo) / step > 500.0 {
        return Vec::new();
    }
    let tol = 1e-9 * step;
    let first = ((lo - tol) / step).ceil() as i64;
    let last = ((hi + tol) / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// A tick of a linear axis whose ticks are `step` apart.
fn fmt_linear(v: f64, step: f64) -> String {
    let big = v.abs().max(step);
    if step >= 1e-3 && big < 1e5 {
        let decimals = (-step.log10().floor()).max(0.0) as usize;
        let s = format!("{v:.decimals$}");
        // "-0.00" would be a negative zero
        if s.trim_start_matches('-')
            .chars()
            .all(|c| c == '0' || c == '.')
        {
            return s.trim_start_matches('-').to_string();
        }
        s
    } else {
        fmt_value(v)
    }
}

/// A value in three significant digits: plain between 0.001 and 9999, else as `m·10ⁿ`.
pub(super) fn fmt_value(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mut e = v.abs().log10().floor() as i32;
    if (-3..=3).contains(&e) {
        let decimals = (2 - e).max(0) as usize;
        return trim_zeros(format!("{v:.decimals$}"));
    }
    let mut m = v / 10f64.powi(e);
    if (m.abs() * 100.0).round() >= 1000.0 {
        m /= 10.0;
        e += 1;
    }
    let m = trim_zeros(format!("{m:.2}"));
    match m.as_str() {
        "1" => format!("10{}", superscript(e)),
        "-1" => format!("-10{}", superscript(e)),
        _ => format!("{m}·10{}", superscript(e)),
    }
}

fn trim_zeros(s: String) -> String {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// A unit as the registry writes it (`(m/s^2)^2`) with its powers as superscripts
/// (`(m/s²)²`).
pub(super) fn unit(text: &str) -> String {
    let mut out = String::new();
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c != '^' {
            out.push(c);
            continue;
        }
        let mut power = String::new();
        if chars.peek() == Some(&'-') {
            power.push('-');
            chars.next();
        }
        while let Some(&d) = chars.peek() {
            if !d.is_ascii_digit() {
                break;
            }
            power.push(d);
            chars.next();
        }
        match power.parse::<i32>() {
            Ok(n) => out.push_str(&superscript(n)),
            Err(_) => {
                out.push('^');
                out.push_str(&power);
            }
        }
    }
    out
}

fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// `n` with thousands separators: 65536 -> "65,536".
pub(super) fn thousands(n: usize) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A category axis: slot `i` of `n` centred at `i` (the range is -0.5..n-0.5), labelled at the
/// centres.
pub(super) struct Categories {
    linear: RangedCoordf64,
    n: usize,
}

impl Categories {
    pub(super) fn new(n: usize) -> Self {
        Categories {
            linear: (-0.5..n as f64 - 0.5).into(),
            n,
        }
    }
}

impl Ranged for Categories {
    // The names come through the mesh's formatter.
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.linear.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            Vec::new()
        } else {
            (0..self.n).map(|i| i as f64).collect()
        }
    }

    fn range(&self) -> Range<f64> {
        self.linear.range()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_get_superscript_powers() {
        assert_eq!(unit("(m/s^2)^2"), "(m/s²)²");
        assert_eq!(unit("deg^2"), "deg²");
        assert_eq!(unit("s^-1"), "s⁻¹");
        assert_eq!(unit("m/N"), "m/N");
        assert_eq!(unit("a^b"), "a^b");
    }

    #[test]
    fn ranges() {
        assert_eq!(range([1.0, 3.0].into_iter(), false, 0.0), 1.0..3.0);
        assert_eq!(range([1.0, 3.0].into_iter(), true, 0.0), 0.0..3.0);
        assert_eq!(range(std::iter::empty(), false, 0.1), 0.0..1.0);
        let r = range([2.0, 2.0, f64::NAN].into_iter(), false, 0.05);
        assert!(r.start < 2.0 && r.end > 2.0);
        let r = range([0.0].into_iter(), true, 0.05);
        assert!(r.start < 0.0 && r.end > 0.0);
    }

    #[test]
    fn log_axes_where_the_data_spans_decades() {
        let fit = |v: &[f64]| Scale::fit(v.iter().copied(), false, 0.0);
        let linear = fit(&[0.5, 1.0, 30.0]);
        assert!(!linear.log);
        assert_eq!((linear.lo, linear.hi), (0.5, 30.0));
        let log = fit(&[1e-6, 1e-3, 10.0]);
        assert!(log.log);
        assert!((log.lo + 6.0).abs() < 1e-12 && (log.hi - 1.0).abs() < 1e-12);
        assert_eq!(log.clamped, 0);
        // Zeros go a decade below the smallest positive value, counted for the note.
        let zeros = fit(&[0.0, 0.0, 1e-6, 10.0]);
        assert!(zeros.log && zeros.clamped == 2);
        assert!((zeros.floor - 1e-7).abs() < 1e-20);
        assert_eq!(zeros.axis(0.0), Some(zeros.floor.log10()));
        assert!(
            zeros
                .clamp_note("r1")
                .unwrap()
                .contains("2 values below 10⁻⁷")
        );
        // Zeros alone do not make a log axis; nor does non-finite input break anything.
        assert!(!fit(&[0.0, 1.0, 3.0]).log);
        assert!(!fit(&[0.0, 0.0]).log);
        let junk = fit(&[f64::NAN, f64::INFINITY, 1e-9, 1.0]);
        assert!(junk.log && junk.axis(f64::NAN).is_none());
        // A stray tiny value is clamped rather than stretching the axis.
        let tiny = fit(&[1e-30, 1e-3, 1.0]);
        assert!(tiny.lo >= -MAX_LOG_DECADES - 1.0 - 1e-9 && tiny.clamped == 1);
        // Stiffness axes are log even within two decades, labelled 1-2-5.
        let k = Scale::fit([0.14, 14.0].into_iter(), true, 0.0);
        assert!(k.log);
        let labels: Vec<String> = k.ticks().0.iter().map(|&a| k.label(a)).collect();
        assert_eq!(labels, ["0.2", "0.5", "1", "2", "5", "10"]);
        let wide: Vec<String> = log.ticks().0.iter().map(|&a| log.label(a)).collect();
        // Seven decades: every other power of ten is labelled, the rest are light lines.
        assert_eq!(wide, ["10⁻⁶", "10⁻⁴", "10⁻²", "10⁰"]);
        let lin: Vec<String> = linear.ticks().0.iter().map(|&a| linear.label(a)).collect();
        assert_eq!(lin, ["5", "10", "15", "20", "25", "30"]);
    }

    #[test]
    fn number_formats() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(65_536), "65,536");
        assert_eq!(thousands(1_234_567), "1,234,567");
        assert_eq!(fmt_value(0.2000000001), "0.2");
        assert_eq!(fmt_value(2e-6), "2·10⁻⁶");
        assert_eq!(fmt_value(1e-7), "10⁻⁷");
        assert_eq!(fmt_value(12345.0), "1.23·10⁴");
        assert_eq!(fmt_value(9.999e-5), "10⁻⁴");
        assert_eq!(fmt_linear(-0.0001, 0.5), "0.0");
        assert_eq!(fmt_linear(2.5, 0.5), "2.5");
        assert_eq!(nice_step(0.3), 0.2);
        assert_eq!(nice_step(0.4), 0.5);
        assert_eq!(nice_step(8.0), 10.0);
        assert_eq!(nice_step(0.0), 1.0);
    }
}
