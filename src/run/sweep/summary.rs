//! What a sweep shows: counts, the best design per criterion, the share of designs with every
//! K&C response in range, the non-dominated set over r1..r5, and the rank correlation between
//! the static longitudinal compliance and r4.
//!
//! Rows are per design and event; the summary is per design. The K&C criteria do not depend on
//! the event; r4 does, and a design's r4 is its worst over the events (the robust choice),
//! with the mean reported beside it. A design counts as ok when every one of its events is.

use std::collections::BTreeMap;

use serde::Serialize;

use super::Manifest;
use crate::run::store::Table;
use crate::search::pareto;

/// One design of a sweep, with its events folded.
#[derive(Clone, Debug, Serialize)]
pub struct DesignSummary {
    /// The sample index.
    pub index: u64,
    #[serde(rename = "design_kN_per_mm")]
    pub design_kn_per_mm: [f64; 5],
    /// r1, r2, r3, r4 (worst over events), r5.
    pub criteria: [f64; 5],
    /// r4 averaged over the events.
    pub r4_mean: f64,
    #[serde(rename = "longitudinal_compliance_mm_per_kN")]
    pub compliance_mm_per_kn: f64,
    /// Every K&C response (r1, r2, r3, r5) inside its range.
    pub kc_in_range: bool,
}

/// The best design for one criterion.
#[derive(Clone, Debug, Serialize)]
pub struct Best {
    pub criterion: String,
    pub value: f64,
    pub index: u64,
    #[serde(rename = "design_kN_per_mm")]
    pub design_kn_per_mm: [f64; 5],
}

/// Spearman's rank correlation with its 95 % confidence interval (Fisher's z with the
/// Fieller-Hartley-Pearson variance 1.06 / (n - 3)).
#[derive(Clone, Debug, Serialize)]
pub struct Correlation {
    pub rho: f64,
    pub ci95: [f64; 2],
    pub n: usize,
}

/// The summary of a results directory.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    pub sweep_file: String,
    pub rows: usize,
    pub designs: usize,
    pub events: usize,
    /// Parts present of the sweep's whole.
    pub parts_present: usize,
    pub parts: usize,
    /// Designs whose every event finished.
    pub ok: usize,
    /// Designs with a diverged event.
    pub diverged: usize,
    /// Over the ok designs: r1, r2, r3, r4 (worst over events), r4 mean, r5, compliance.
    pub best: Vec<Best>,
    /// Share of the ok designs with r1, r2, r3, r5 all within their ranges.
    pub kc_in_range_share: f64,
    /// The non-dominated set over r1..r5 (r4 the worst over events), sorted by r4.
    pub non_dominated: Vec<DesignSummary>,
    /// Longitudinal compliance against r4 (the mean over events), over the ok designs.
    pub spearman_compliance_r4: Option<Correlation>,
    /// The same, event by event (when there are several).
    pub spearman_compliance_r4_by_event: Vec<Option<Correlation>>,
}

/// Why a table could not be summarized.
#[derive(Debug, thiserror::Error)]
#[error("the results have no column {0}")]
pub struct MissingColumn(pub String);

/// The per-design view of a sweep's rows; diverged designs are counted, not returned.
pub fn designs(table: &Table, events: usize) -> Result<(Vec<DesignSummary>, usize), MissingColumn> {
    let col = |name: &str| MissingColumn(name.to_string());
    let index = table.u64s("index").ok_or_else(|| col("index"))?;
    let status = table.strs("status").ok_or_else(|| col("status"))?;
    let r4 = table.f64s("r4").ok_or_else(|| col("r4"))?;
    let compliance = table
        .f64s("longitudinal_compliance_mm_per_kN")
        .ok_or_else(|| col("longitudinal_compliance_mm_per_kN"))?;
    let residual = |r: &str| {
        let name = format!("criteria_{r}_residual");
        table.f64s(&name).ok_or_else(|| col(&name))
    };
    let in_range = |r: &str| {
        let name = format!("criteria_{r}_in_range");
        table.bools(&name).ok_or_else(|| col(&name))
    };
    let (r1, r2, r3, r5) = (
        residual("r1")?,
        residual("r2")?,
        residual("r3")?,
        residual("r5")?,
    );
    let ranges = [
        in_range("r1")?,
        in_range("r2")?,
        in_range("r3")?,
        in_range("r5")?,
    ];
    let k: Vec<&[Option<f64>]> = (1..=5)
        .map(|i| {
            let name = format!("design_kN_per_mm_{i}");
            table.f64s(&name).ok_or_else(|| col(&name))
        })
        .collect::<Result<_, _>>()?;

    // Rows of one design, in any order.
    let mut by_design: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (row, i) in index.iter().enumerate() {
        by_design
            .entry(i.unwrap_or(u64::MAX))
            .or_default()
            .push(row);
    }
    let mut out = Vec::with_capacity(by_design.len());
    let mut diverged = 0;
    for (&i, rows) in &by_design {
        let healthy = rows.len() == events
            && rows
                .iter()
                .all(|&r| status[r].as_deref() == Some("ok") && r4[r].is_some());
        if !healthy {
            diverged += 1;
            continue;
        }
        let first = rows[0];
        let r4s: Vec<f64> = rows.iter().filter_map(|&r| r4[r]).collect();
        let worst = r4s.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mean = r4s.iter().sum::<f64>() / r4s.len() as f64;
        let get = |c: &[Option<f64>]| c[first].unwrap_or(f64::NAN);
        out.push(DesignSummary {
            index: i,
            design_kn_per_mm: std::array::from_fn(|j| get(k[j])),
            criteria: [get(r1), get(r2), get(r3), worst, get(r5)],
            r4_mean: mean,
            compliance_mm_per_kn: get(compliance),
            kc_in_range: ranges.iter().all(|c| c[first] == Some(true)),
        });
    }
    Ok((out, diverged))
}

/// Summarizes `table`, the rows of the directory that `manifest` describes.
pub fn summarize(
    manifest: &Manifest,
    table: &Table,
    parts_present: usize,
) -> Result<(Summary, Vec<DesignSummary>, Vec<bool>), MissingColumn> {
    let events = manifest.sweep.events.len();
    let (designs, diverged) = designs(table, events)?;
    let names = ["r1", "r2", "r3", "r4", "r5"];
    let mut best = Vec::new();
    let mut consider = |name: &str, value: &dyn Fn(&DesignSummary) -> f64| {
        let found = designs
            .iter()
            .filter(|d| value(d).is_finite())
            .min_by(|a, b| value(a).total_cmp(&value(b)));
        if let Some(d) = found {
            best.push(Best {
                criterion: name.into(),
                value: value(d),
                index: d.index,
                design_kn_per_mm: d.design_kn_per_mm,
            });
        }
    };
    for (j, name) in names.iter().enumerate() {
        let label = if j == 3 && events > 1 {
            "r4_worst"
        } else {
            name
        };
        consider(label, &|d| d.criteria[j]);
    }
    if events > 1 {
        consider("r4_mean", &|d| d.r4_mean);
    }
    consider("longitudinal_compliance_mm_per_kN", &|d| {
        d.compliance_mm_per_kn
    });

    let points: Vec<Vec<f64>> = designs.iter().map(|d| d.criteria.to_vec()).collect();
    let members = pareto::non_dominated(&points);
    let mut flags = vec![false; designs.len()];
    for &m in &members {
        flags[m] = true;
    }
    let mut non_dominated: Vec<DesignSummary> =
        members.iter().map(|&m| designs[m].clone()).collect();
    non_dominated.sort_by(|a, b| a.criteria[3].total_cmp(&b.criteria[3]));

    let compliance: Vec<f64> = designs.iter().map(|d| d.compliance_mm_per_kn).collect();
    let r4_mean: Vec<f64> = designs.iter().map(|d| d.r4_mean).collect();
    let by_event = if events > 1 {
        by_event_correlations(table, events)
    } else {
        Vec::new()
    };
    let ok = designs.len();
    let summary = Summary {
        sweep_file: manifest.sweep_file.clone(),
        rows: table.rows(),
        designs: ok + diverged,
        events,
        parts_present,
        parts: manifest.batches,
        ok,
        diverged,
        best,
        kc_in_range_share: if ok == 0 {
            0.0
        } else {
            designs.iter().filter(|d| d.kc_in_range).count() as f64 / ok as f64
        },
        non_dominated,
        spearman_compliance_r4: spearman(&compliance, &r4_mean),
        spearman_compliance_r4_by_event: by_event,
    };
    Ok((summary, designs, flags))
}

/// Compliance against r4 over the ok rows of each event.
fn by_event_correlations(table: &Table, events: usize) -> Vec<Option<Correlation>> {
    let (Some(event), Some(r4), Some(c)) = (
        table.u64s("event"),
        table.f64s("r4"),
        table.f64s("longitudinal_compliance_mm_per_kN"),
    ) else {
        return vec![None; events];
    };
    (0..events as u64)
        .map(|e| {
            let (x, y): (Vec<f64>, Vec<f64>) = (0..table.rows())
                .filter(|&r| event[r] == Some(e))
                .filter_map(|r| Some((c[r]?, r4[r]?)))
                .unzip();
            spearman(&x, &y)
        })
        .collect()
}

/// Ranks from 1, ties given their average rank.
fn ranks(x: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let mut out = vec![0.0; x.len()];
    let mut i = 0;
    while i < order.len() {
        let mut j = i;
        while j + 1 < order.len() && x[order[j + 1]] == x[order[i]] {
            j += 1;
        }
        let rank = (i + j) as f64 / 2.0 + 1.0;
        for &o in &order[i..=j] {
            out[o] = rank;
        }
        i = j + 1;
    }
    out
}

/// Spearman's rho of `x` and `y` (Pearson's correlation of their ranks), None below 4 points
/// or when either is constant.
pub fn spearman(x: &[f64], y: &[f64]) -> Option<Correlation> {
    let n = x.len();
    if n < 4 || y.len() != n {
        return None;
    }
    let (rx, ry) = (ranks(x), ranks(y));
    let mean = (n as f64 + 1.0) / 2.0;
    let (mut sxy, mut sxx, mut syy) = (0.0, 0.0, 0.0);
    for (a, b) in rx.iter().zip(&ry) {
        sxy += (a - mean) * (b - mean);
        sxx += (a - mean) * (a - mean);
        syy += (b - mean) * (b - mean);
    }
    if sxx == 0.0 || syy == 0.0 {
        return None;
    }
    let rho = sxy / (sxx * syy).sqrt();
    let z = rho.clamp(-0.999_999_999, 0.999_999_999).atanh();
    let half = 1.96 * (1.06 / (n as f64 - 3.0)).sqrt();
    Some(Correlation {
        rho,
        ci95: [(z - half).tanh(), (z + half).tanh()],
        n,
    })
}

/// The summary as a table for people.
pub fn text(s: &Summary) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(out, "sweep {}", s.sweep_file);
    let _ = writeln!(
        out,
        "  parts {} of {}, rows {}, designs {} ({} ok, {} diverged), events {}",
        s.parts_present, s.parts, s.rows, s.designs, s.ok, s.diverged, s.events
    );
    let _ = writeln!(
        out,
        "  every K&C response in range: {:.1} % of the ok designs",
        100.0 * s.kc_in_range_share
    );
    let _ = writeln!(out, "  best design per criterion:");
    for b in &s.best {
        let k: Vec<String> = b
            .design_kn_per_mm
            .iter()
            .map(|k| format!("{k:.3}"))
            .collect();
        let _ = writeln!(
            out,
            "    {:<34} {:>12.5e}  sample {:>7}  k = [{}] kN/mm",
            b.criterion,
            b.value,
            b.index,
            k.join(", ")
        );
    }
    let _ = writeln!(
        out,
        "  non-dominated over r1..r5: {} designs (lowest r4 first)",
        s.non_dominated.len()
    );
    for d in s.non_dominated.iter().take(10) {
        let k: Vec<String> = d
            .design_kn_per_mm
            .iter()
            .map(|k| format!("{k:.3}"))
            .collect();
        let r: Vec<String> = d.criteria.iter().map(|r| format!("{r:.3e}")).collect();
        let _ = writeln!(
            out,
            "    sample {:>7}  k = [{}]  r = [{}]",
            d.index,
            k.join(", "),
            r.join(", ")
        );
    }
    if s.non_dominated.len() > 10 {
        let _ = writeln!(
            out,
            "    ... ({} more; --json lists all)",
            s.non_dominated.len() - 10
        );
    }
    match &s.spearman_compliance_r4 {
        Some(c) => {
            let _ = writeln!(
                out,
                "  Spearman rho(longitudinal compliance, r4) = {:+.3}, 95 % CI [{:+.3}, {:+.3}], n = {}",
                c.rho, c.ci95[0], c.ci95[1], c.n
            );
        }
        None => {
            let _ = writeln!(
                out,
                "  Spearman rho(longitudinal compliance, r4): too few ok designs"
            );
        }
    }
    for (e, c) in s.spearman_compliance_r4_by_event.iter().enumerate() {
        if let Some(c) = c {
            let _ = writeln!(
                out,
                "    event {e}: rho = {:+.3}, 95 % CI [{:+.3}, {:+.3}]",
                c.rho, c.ci95[0], c.ci95[1]
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_of_monotone_and_reversed_data() {
        let x: Vec<f64> = (0..50).map(f64::from).collect();
        let y: Vec<f64> = x.iter().map(|v| v.powi(3) + 1.0).collect();
        let c = spearman(&x, &y).unwrap();
        assert!((c.rho - 1.0).abs() < 1e-12);
        let rev: Vec<f64> = y.iter().rev().copied().collect();
        let c = spearman(&x, &rev).unwrap();
        assert!((c.rho + 1.0).abs() < 1e-12);
        assert!(spearman(&x[..3], &y[..3]).is_none());
        assert!(spearman(&x, &vec![1.0; 50]).is_none());
    }

    #[test]
    fn spearman_matches_the_textbook_formula_without_ties() {
        // rho = 1 - 6 sum d^2 / (n (n^2 - 1)) when no value repeats.
        let x = [3.0, 1.0, 4.0, 1.5, 5.0, 9.0, 2.0, 6.0];
        let y = [2.0, 7.0, 1.0, 8.0, 2.8, 1.8, 2.9, 0.5];
        let (rx, ry) = (ranks(&x), ranks(&y));
        let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b).powi(2)).sum();
        let n = x.len() as f64;
        let expected = 1.0 - 6.0 * d2 / (n * (n * n - 1.0));
        let c = spearman(&x, &y).unwrap();
        assert!((c.rho - expected).abs() < 1e-12, "{} vs {expected}", c.rho);
        assert!(c.ci95[0] < c.rho && c.rho < c.ci95[1]);
    }

    #[test]
    fn ties_share_their_average_rank() {
        assert_eq!(ranks(&[2.0, 1.0, 2.0, 3.0]), vec![2.5, 1.0, 2.5, 4.0]);
    }
}
