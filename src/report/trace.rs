//! Event traces as CSV: one row per sample of a [`Trace`], and a generic reader for numeric
//! CSV files (the golden trace in `tests/golden/`).

use std::fmt::Write as _;
use std::path::Path;

use crate::files::atomic_write;
use crate::model::event::Trace;
use crate::model::params::RODS;

/// The header line of [`trace_csv`] (without the newline): every column's unit in its name;
/// lengths in mm, rod forces in kN, the carrier's rotation (compliance steer eps_z and camber
/// eps_x) in deg; the tire's forces in N as they always were.
pub const TRACE_HEADER: &str = "t_s,a_x_m_s2,a_z_m_s2,module_extension_mm,tire_fx_N,tire_fz_N,\
road_mm,steer_eps_z_deg,camber_eps_x_deg,\
rod1_force_kN,rod2_force_kN,rod3_force_kN,rod4_force_kN,rod5_force_kN,\
rod1_deflection_mm,rod2_deflection_mm,rod3_deflection_mm,rod4_deflection_mm,rod5_deflection_mm";

/// The values of sample `i` in the order of [`TRACE_HEADER`] (NaN where the trace lacks one).
fn sample(trace: &Trace, i: usize) -> Vec<f64> {
    let at = |v: &[f64]| v.get(i).copied().unwrap_or(f64::NAN);
    let theta = trace.theta.get(i).copied().unwrap_or([f64::NAN; 3]);
    let tension = trace
        .rod_tension
        .get(i)
        .copied()
        .unwrap_or([f64::NAN; RODS]);
    let ext = trace.rod_ext.get(i).copied().unwrap_or([f64::NAN; RODS]);
    let mut row = vec![
        at(&trace.t),
        at(&trace.a_x),
        at(&trace.a_z),
        at(&trace.module_ext) * 1e3,
        at(&trace.tire_fx),
        at(&trace.tire_fz),
        at(&trace.road) * 1e3,
        theta[2].to_degrees(),
        theta[0].to_degrees(),
    ];
    row.extend(tension.map(|t| t / 1e3));
    row.extend(ext.map(|e| e * 1e3));
    row
}

/// The trace as CSV: [`TRACE_HEADER`], then one row per sample. Every number is printed as the
/// shortest text that parses back to the same f64 (NaN / inf as `NaN` / `inf`).
pub fn trace_csv(trace: &Trace) -> String {
    let mut out = String::with_capacity(256 * (trace.t.len() + 1));
    out.push_str(TRACE_HEADER);
    out.push('\n');
    for i in 0..trace.t.len() {
        for (j, v) in sample(trace, i).into_iter().enumerate() {
            if j > 0 {
                out.push(',');
            }
            push_number(&mut out, v);
        }
        out.push('\n');
    }
    out
}

/// Appends the shortest text that parses back to exactly `v`: plain (`{}`) for moderate
/// magnitudes, scientific (`{:e}`) for tiny or huge ones, which `{}` would spell out in full.
fn push_number(out: &mut String, v: f64) {
    let a = v.abs();
    // Writing to a String cannot fail.
    let _ = if a != 0.0 && a.is_finite() && !(1e-4..1e15).contains(&a) {
        write!(out, "{v:e}")
    } else {
        write!(out, "{v}")
    };
}

/// Writes [`trace_csv`] to `path` atomically.
pub fn write_trace_csv(path: &Path, trace: &Trace) -> std::io::Result<()> {
    atomic_write(path, trace_csv(trace).as_bytes())
}

/// Reads a numeric CSV: the first line is a header (skipped, but it fixes the column count),
/// every other non-blank line is comma-separated floats. Errors name the 1-based line.
pub fn read_trace_csv(text: &str) -> Result<Vec<Vec<f64>>, String> {
    let mut lines = text.lines().enumerate();
    let columns = match lines.next() {
        Some((_, header)) if !header.trim().is_empty() => header.split(',').count(),
        _ => return Err("line 1: missing header".to_string()),
    };
    let mut rows = Vec::new();
    for (i, line) in lines {
        let line = line.trim();
        if line.is_empty() {
            continue;
        }
        let lineno = i + 1;
        let row = line
            .split(',')
            .map(|field| {
                let field = field.trim();
                field
                    .parse::<f64>()
                    .map_err(|e| format!("line {lineno}: {field:?} is not a number ({e})"))
            })
            .collect::<Result<Vec<f64>, String>>()?;
        if row.len() != columns {
            return Err(format!(
                "line {lineno}: {} fields, the header has {columns}",
                row.len()
            ));
        }
        rows.push(row);
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small_trace() -> Trace {
        Trace {
            every: 1,
            t: vec![0.0, 0.001, 0.002],
            a_x: vec![0.0, -1.25e-3, 0.1 + 0.2],
            a_z: vec![0.5, 1.0 / 3.0, f64::NAN],
            module_ext: vec![0.0, 1e-20, -2.5e-3],
            tire_fx: vec![1.0, -7.497483252689561e-16, 3e300],
            tire_fz: vec![4844.178, 4844.0, 4843.5],
            road: vec![0.0, 0.0125, 0.05],
            hub_x: vec![0.0; 3],
            theta: vec![
                [0.0; 3],
                [1e-3, 0.0, -2e-3],
                [0.0, 0.5, std::f64::consts::PI],
            ],
            rod_tension: vec![[0.0; RODS], [1500.0, -250.0, 0.0, 0.0, 0.0], [0.0; RODS]],
            rod_ext: vec![[0.0; RODS], [1e-3, -2.5e-4, 0.0, 0.0, 0.0], [0.0; RODS]],
        }
    }

    #[test]
    fn csv_header_rows_and_round_trip() {
        let trace = small_trace();
        let csv = trace_csv(&trace);
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some(TRACE_HEADER));
        let names: Vec<&str> = TRACE_HEADER.split(',').collect();
        assert_eq!(names.len(), 19);
        assert_eq!(
            names[..9],
            [
                "t_s",
                "a_x_m_s2",
                "a_z_m_s2",
                "module_extension_mm",
                "tire_fx_N",
                "tire_fz_N",
                "road_mm",
                "steer_eps_z_deg",
                "camber_eps_x_deg"
            ]
        );
        assert_eq!(names[9], "rod1_force_kN");
        assert_eq!(names[18], "rod5_deflection_mm");
        assert_eq!(
            lines.next(),
            Some("0,0,0.5,0,1,4844.178,0,0,0,0,0,0,0,0,0,0,0,0,0")
        );
        assert_eq!(
            lines.next(),
            Some(
                "0.001,-0.00125,0.3333333333333333,9.999999999999999e-18,-7.497483252689561e-16,4844,12.5,\
                 -0.11459155902616465,0.057295779513082325,1.5,-0.25,0,0,0,1,-0.25,0,0,0"
            )
        );
        assert_eq!(
            lines.next(),
            Some("0.002,0.30000000000000004,NaN,-2.5,3e300,4843.5,50,180,0,0,0,0,0,0,0,0,0,0,0")
        );
        assert_eq!(lines.next(), None);
        let rows = read_trace_csv(&csv).unwrap();
        assert_eq!(rows.len(), 3);
        for (i, row) in rows.iter().enumerate() {
            assert_eq!(row.len(), 19);
            for (a, b) in row.iter().zip(sample(&trace, i)) {
                assert!(a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()));
            }
        }
    }

    #[test]
    fn a_trace_without_the_road_writes_nan_there() {
        let mut trace = small_trace();
        trace.road.clear();
        let rows = read_trace_csv(&trace_csv(&trace)).unwrap();
        assert!(rows.iter().all(|r| r[6].is_nan() && r[3].is_finite()));
    }

    #[test]
    fn write_trace_csv_writes_the_csv() {
        let dir =
            std::env::temp_dir().join(format!("silentblock-trace-csv-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("trace.csv");
        let trace = small_trace();
        write_trace_csv(&path, &trace).unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), trace_csv(&trace));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn reads_the_golden_trace() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden/c0_trace.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.starts_with("t_s,a_x_m_s2,module_extension_m,tire_Fz_N"));
        let rows = read_trace_csv(&text).unwrap();
        assert_eq!(rows.len(), 1001);
        assert!(rows.iter().all(|r| r.len() == 4));
        assert_eq!(rows[0][0], 0.0);
        assert_eq!(rows[1][0], 0.001);
        assert_eq!(rows[0][3], 4844.178);
    }

    #[test]
    fn malformed_rows_name_their_line() {
        let err = read_trace_csv("a,b\n1,2\n3,x\n").unwrap_err();
        assert!(err.starts_with("line 3:"), "{err}");
        let err = read_trace_csv("a,b\n1,2\n\n3\n").unwrap_err();
        assert!(err.starts_with("line 4:"), "{err}");
        assert!(read_trace_csv("").is_err());
        assert_eq!(read_trace_csv("a,b\n").unwrap(), Vec::<Vec<f64>>::new());
        assert_eq!(
            read_trace_csv("a,b\r\n1,-2e-3\r\n").unwrap(),
            vec![vec![1.0, -2e-3]]
        );
    }
}
