//! The convergence: best gamma and hypervolume against evaluations (and wall time, for
//! several methods).

use std::ops::Range;

use plotters::coord::Shift;
use plotters::prelude::*;

use super::super::DrawErr;
use super::super::axis::{Scale, fmt_value, range, thousands};
use super::super::frame::{Axes, LegendItem, frame, mesh_chart};
use super::{Convergence, MARGIN, Mark, OptimizeFigures, PAD, method_color, spans_decades};

/// The best-gamma axis and, where a few early values would flatten the rest, the value above
/// which the curves run off its top. All positive and spanning decades: log; else linear.
fn gamma_scale(values: &[f64]) -> (Scale, Option<f64>) {
    let mut finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    if finite.iter().all(|&v| v > 0.0) && spans_decades(finite.iter().copied()) {
        return (Scale::fit(finite.into_iter(), true, PAD), None);
    }
    finite.sort_by(f64::total_cmp);
    let Some((&lo, &hi)) = finite.first().zip(finite.last()) else {
        return (Scale::linear(0.0, 1.0), None);
    };
    // The top tenth of the values (the first generations) spanning three times the rest.
    let q = finite[(finite.len() - 1) * 9 / 10];
    if q > lo && hi - q > 3.0 * (q - lo) {
        let top = q + 0.5 * (q - lo);
        let r = range([lo, top].into_iter(), false, PAD);
        return (Scale::linear(r.start, top), Some(top));
    }
    let r = range(finite.into_iter(), false, PAD);
    (Scale::linear(r.start, r.end), None)
}

/// The hypervolume axis: its data range, padded but kept within [0, 1] where the data are.
fn hypervolume_scale(values: impl Iterator<Item = f64> + Clone) -> Scale {
    let r = range(values.clone(), false, PAD);
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let start = if lo >= 0.0 { r.start.max(0.0) } else { r.start };
    let end = if hi <= 1.0 { r.end.min(1.0) } else { r.end };
    if end > start {
        Scale::linear(start, end)
    } else {
        Scale::linear(r.start, r.end)
    }
}

/// A time axis or a count from 0 to a little past the largest of `values`.
fn from_zero(values: impl Iterator<Item = f64>) -> Scale {
    let max = values.filter(|v| v.is_finite()).fold(0.0f64, f64::max);
    Scale::linear(0.0, if max > 0.0 { max * 1.02 } else { 1.0 }).with_ticks(10)
}

/// `points` (axis units) as runs of line clipped to `y` (axis units): a non-finite point breaks
/// the line, a segment leaving the range is cut where it crosses the edge.
fn clipped_runs(points: &[(f64, f64)], y: Range<f64>) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: (f64, f64)| p.1 >= y.start && p.1 <= y.end;
    let mut runs: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut run: Vec<(f64, f64)> = Vec::new();
    let finite = |p: &(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let mut prev: Option<(f64, f64)> = None;
    for &p in points {
        if !finite(&p) {
            prev = None;
            if !run.is_empty() {
                runs.push(std::mem::take(&mut run));
            }
            continue;
        }
        match prev {
            None if inside(p) => run.push(p),
            None => {}
            Some(a) => {
                // The part t0..t1 of the segment a -> p that lies within the range.
                let dy = p.1 - a.1;
                let (mut t0, mut t1) = (0.0f64, 1.0f64);
                for edge in [y.start, y.end] {
                    if dy != 0.0 {
                        let t = (edge - a.1) / dy;
                        let entering = (edge == y.start) == (dy > 0.0);
                        if entering {
                            t0 = t0.max(t);
                        } else {
                            t1 = t1.min(t);
                        }
                    }
                }
                // The ends exactly, so that a run continues from the point it ended at.
                let at = |t: f64| {
                    if t <= 0.0 {
                        a
                    } else if t >= 1.0 {
                        p
                    } else {
                        (a.0 + t * (p.0 - a.0), a.1 + t * dy)
                    }
                };
                if (dy == 0.0 && !inside(a)) || t0 > t1 {
                    // Wholly outside.
                } else {
                    if t0 > 0.0 || run.is_empty() {
                        if !run.is_empty() {
                            runs.push(std::mem::take(&mut run));
                        }
                        run.push(at(t0));
                    }
                    run.push(at(t1));
                }
                if !inside(p) && !run.is_empty() {
                    runs.push(std::mem::take(&mut run));
                }
            }
        }
        prev = Some(p);
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// Best gamma and hypervolume against evaluations; with several methods, best gamma against
/// wall time too.
pub(super) fn convergence<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    fig: &OptimizeFigures,
    title: &str,
) -> Result<(), DrawErr> {
    let methods = fig.convergence;
    let legend: Vec<LegendItem<Mark>> = methods
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let text = match c.evaluations.len() {
                0 => format!("{}: no generation recorded", c.method),
                n => format!(
                    "{}: γ {}, HV {} after {} evaluations, {:.1} s",
                    c.method,
                    fmt_value(c.best_gamma[n - 1]),
                    fmt_value(c.hypervolume[n - 1]),
                    thousands(c.evaluations[n - 1] as usize),
                    c.seconds[n - 1]
                ),
            };
            LegendItem::new(Mark::Line(method_color(i)), text)
        })
        .collect();
    let gammas: Vec<f64> = methods
        .iter()
        .flat_map(|c| c.best_gamma.iter().copied())
        .collect();
    let (gamma, cap) = gamma_scale(&gammas);
    let mut notes = vec![
        "γ = max_i (r_i / r_i(C0) - g_i) / w_i of the best design so far (lower is better); hypervolume of the non-dominated set so far in r_i / r_i(C0), reference point C0 = (1, …, 1) (higher is better)."
            .to_string(),
    ];
    if let Some(top) = cap {
        notes.push(format!(
            "γ above {} (the first generations) runs off the top of the γ axes.",
            fmt_value(top)
        ));
    }
    let body = frame(root, title, &legend, &notes)?;
    let wall = methods.len() > 1;
    let panels = body.split_evenly((if wall { 3 } else { 2 }, 1));
    let evaluations = from_zero(
        methods
            .iter()
            .flat_map(|c| c.evaluations.iter().map(|&e| e as f64)),
    );
    let hv = hypervolume_scale(methods.iter().flat_map(|c| c.hypervolume.iter().copied()));
    let seconds = from_zero(methods.iter().flat_map(|c| c.seconds.iter().copied()));
    let evals_of =
        |c: &Convergence| -> Vec<f64> { c.evaluations.iter().map(|&e| e as f64).collect() };
    let gamma_desc = if gamma.log {
        "best γ (log scale)"
    } else {
        "best γ"
    };
    let mut specs: Vec<(&Scale, &Scale, &str, &str, &str, SeriesOf)> = vec![
        (
            &evaluations,
            &gamma,
            "best goal-attainment factor γ so far",
            "evaluations",
            gamma_desc,
            SeriesOf::Gamma,
        ),
        (
            &evaluations,
            &hv,
            "hypervolume of the non-dominated set so far",
            "evaluations",
            "hypervolume (fraction of C0's box)",
            SeriesOf::Hypervolume,
        ),
    ];
    if wall {
        specs.push((
            &seconds,
            &gamma,
            "best γ so far against wall time",
            "wall time (s)",
            gamma_desc,
            SeriesOf::GammaBySeconds,
        ));
    }
    for (area, (x, y, caption, x_desc, y_desc, series)) in panels.iter().zip(specs) {
        let x_label = |a: &f64| x.label(*a);
        let mut chart = mesh_chart(
            area,
            x.coord(),
            &x_label,
            y,
            &Axes {
                caption: Some(caption),
                x_desc: Some(x_desc),
                y_desc: Some(y_desc),
                x_area: 48,
                y_area: 80,
                tick_font: 14,
                x_mesh: true,
                margin: MARGIN,
            },
        )?;
        for (i, c) in methods.iter().enumerate() {
            let (xs, ys) = match series {
                SeriesOf::Gamma => (evals_of(c), &c.best_gamma),
                SeriesOf::Hypervolume => (evals_of(c), &c.hypervolume),
                SeriesOf::GammaBySeconds => (c.seconds.clone(), &c.best_gamma),
            };
            let points: Vec<(f64, f64)> = xs
                .iter()
                .zip(ys)
                .map(|(&a, &v)| (a, y.axis(v).unwrap_or(f64::NAN)))
                .collect();
            let color = method_color(i);
            for run in clipped_runs(&points, y.lo..y.hi) {
                chart.draw_series(LineSeries::new(run, color.stroke_width(2)))?;
            }
            // Few generations: each one is marked (a single one would not show otherwise).
            if points.len() <= 40 {
                chart.draw_series(
                    points
                        .iter()
                        .filter(|p| p.0.is_finite() && p.1 >= y.lo && p.1 <= y.hi)
                        .map(|&p| Circle::new(p, 3, color.filled())),
                )?;
            }
        }
    }
    Ok(())
}

/// Which series of a method a convergence panel draws.
#[derive(Clone, Copy)]
enum SeriesOf {
    Gamma,
    Hypervolume,
    GammaBySeconds,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gamma_axis() {
        // Positive over decades: log.
        let (s, cap) = gamma_scale(&[300.0, 20.0, 1.0, 0.5]);
        assert!(s.log && cap.is_none());
        // A few early values far above the rest: cut off, and said so.
        let mut values = vec![8.0];
        values.extend((0..30).map(|g| 0.9 - 0.01 * g as f64));
        let (s, cap) = gamma_scale(&values);
        let top = cap.unwrap();
        assert!(!s.log && top < 1.1 && s.hi == top && s.lo < 0.61);
        // Negative values: linear over the data.
        let (s, cap) = gamma_scale(&[1.0, 0.5, -0.2]);
        assert!(!s.log && cap.is_none() && s.lo < -0.2 && s.hi > 1.0);
        // Nothing finite.
        let (s, _) = gamma_scale(&[f64::NAN]);
        assert_eq!((s.lo, s.hi), (0.0, 1.0));
        let hv = hypervolume_scale([0.2, 0.9].into_iter());
        assert!(hv.lo > 0.1 && hv.hi > 0.9 && hv.hi <= 1.0);
        let hv = hypervolume_scale([0.0, 1.0].into_iter());
        assert_eq!((hv.lo, hv.hi), (0.0, 1.0));
    }

    #[test]
    fn lines_are_clipped_to_the_axis() {
        let runs = clipped_runs(&[(0.0, 3.0), (1.0, 1.0), (2.0, 0.5)], 0.0..2.0);
        assert_eq!(runs, vec![vec![(0.5, 2.0), (1.0, 1.0), (2.0, 0.5)]]);
        // Out and back in: two runs; a NaN breaks the line; wholly outside draws nothing.
        let runs = clipped_runs(&[(0.0, 1.0), (1.0, 3.0), (2.0, 1.0)], 0.0..2.0);
        assert_eq!(
            runs,
            vec![vec![(0.0, 1.0), (0.5, 2.0)], vec![(1.5, 2.0), (2.0, 1.0)]]
        );
        let runs = clipped_runs(
            &[(0.0, 1.0), (1.0, f64::NAN), (2.0, 1.0), (3.0, 1.5)],
            0.0..2.0,
        );
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 1.0), (3.0, 1.5)]]);
        assert!(clipped_runs(&[(0.0, 5.0), (1.0, 4.0)], 0.0..2.0).is_empty());
        // Crossing the whole range in one segment.
        let runs = clipped_runs(&[(0.0, 4.0), (4.0, -4.0)], 0.0..2.0);
        assert_eq!(runs, vec![vec![(1.0, 2.0), (2.0, 0.0)]]);
    }
}
