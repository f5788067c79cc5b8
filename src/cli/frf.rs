//! `silentblock frf`: the brake-vibration response |V(f)| of a design over 1..40 Hz (MODEL.md
//! 5.1), the carrier's fore-aft velocity at B0 relative to the body per kN of harmonic braking
//! force, H1 linearized at rest; with brake_band (the RMS over ABS's band, 5-20 Hz), the peak
//! on that band's grid and the modes. C0 always, the design of --k where it is another, and
//! --compare's (five stiffnesses or an optimize run's directory: its C1); as a table, as JSON,
//! and with --plot as a figure (PNG and SVG) with the band shaded and the modes marked.

use std::path::PathBuf;

use clap::Args;
use serde_json::json;

use super::compare::{CompareArg, Named, plot_files, primary};
use super::{CliError, Inputs};
use crate::model::brake::{self, BAND_HZ, BrakeBand, Linearized};
use crate::model::modes;
use crate::model::{Design, Model};
use crate::report::plot::{FrfCurve, plot_frf};

/// The curve's range, Hz.
pub const CURVE_HZ: [f64; 2] = [1.0, 40.0];

/// `frf`'s figure and second design.
#[derive(Args, Debug, Clone)]
pub struct FrfArg {
    /// Draw |V(f)| of C0, the design (--k) and --compare's: a .png or .svg file, a directory
    /// (frf.png and frf.svg in it) or a prefix (PREFIX.png and PREFIX.svg).
    #[arg(long, value_name = "FILE.png|FILE.svg|DIR|PREFIX")]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub compare: CompareArg,
}

/// One design's response: its curve on the grid, brake_band, its modes.
struct Response {
    named: Named,
    curve: Vec<f64>,
    band: BrakeBand,
    /// (label, damped frequency in Hz, damping ratio) of each oscillatory mode.
    modes: Vec<(&'static str, f64, f64)>,
}

fn respond(model: &Model, named: Named) -> Result<Response, CliError> {
    let car = super::car(model, &named.design)?;
    let model: &Model = &car;
    let failed = |e: modes::NotFinite| CliError::Failed(format!("{}: {e}", named.label));
    let linear = Linearized::at_rest(model, &named.design).map_err(failed)?;
    let modes = modes::analyse(model, &named.design).map_err(failed)?;
    Ok(Response {
        curve: linear.curve(&brake::grid(CURVE_HZ[0], CURVE_HZ[1])),
        band: linear.band(),
        modes: modes
            .oscillatory
            .iter()
            .map(|m| (m.label, m.frequency_hz, m.damping_ratio))
            .collect(),
        named,
    })
}

pub(super) fn run(inputs: &Inputs, design: &Design, arg: &FrfArg) -> Result<(), CliError> {
    // Reject a bad plot path or a bad second design before any work.
    let plots = match &arg.plot {
        Some(p) => plot_files(p, "frf")?,
        None => Vec::new(),
    };
    let baseline = Design::baseline(&inputs.model.params.design);
    let mut designs = vec![primary(inputs, &baseline)];
    if *design != baseline {
        designs.push(primary(inputs, design));
    }
    designs.extend(arg.compare.resolve(inputs)?);
    let responses = designs
        .into_iter()
        .map(|d| respond(&inputs.model, d))
        .collect::<Result<Vec<_>, _>>()?;
    let grid = brake::grid(CURVE_HZ[0], CURVE_HZ[1]);
    for p in &plots {
        draw(&grid, &responses, p)?;
    }
    if inputs.json {
        inputs.print_json(&to_json(&grid, &responses));
    } else {
        print_table(&grid, &responses);
    }
    Ok(())
}

fn to_json(grid: &[f64], responses: &[Response]) -> serde_json::Value {
    let designs: Vec<_> = responses
        .iter()
        .map(|r| {
            let modes: Vec<_> = r
                .modes
                .iter()
                .map(|(label, f, zeta)| {
                    json!({"label": label, "frequency_hz": f, "damping_ratio": zeta})
                })
                .collect();
            json!({
                "label": r.named.label,
                "design_kN_per_mm": r.named.design.kn_per_mm(),
                "brake_band_m_s_per_kN": r.band.band,
                "brake_peak_m_s_per_kN": r.band.peak,
                "brake_peak_hz": r.band.peak_hz,
                "modes": modes,
                "v_m_s_per_kN": r.curve,
            })
        })
        .collect();
    json!({
        "band_hz": BAND_HZ,
        "frequencies_hz": grid,
        "designs": designs,
    })
}

fn print_table(grid: &[f64], responses: &[Response]) {
    for (i, r) in responses.iter().enumerate() {
        let k = r
            .named
            .design
            .kn_per_mm()
            .map(|v| format!("{v:.3}"))
            .join(", ");
        println!("[{}] {}: k = [{k}] kN/mm", i + 1, r.named.label);
        println!(
            "    brake_band {:.5} (m/s)/kN over {}-{} Hz, its peak on the band {:.5} at {:.1} Hz",
            r.band.band, BAND_HZ[0], BAND_HZ[1], r.band.peak, r.band.peak_hz
        );
        let modes: Vec<String> = r
            .modes
            .iter()
            .filter(|m| m.1 <= CURVE_HZ[1])
            .map(|(label, f, zeta)| format!("{label} {f:.2} Hz (zeta {zeta:.3})"))
            .collect();
        println!("    modes: {}", modes.join(", "));
    }
    let head: Vec<String> = (1..=responses.len())
        .map(|i| format!("{:>12}", format!("|V| [{i}]")))
        .collect();
    println!("{:>7} {}   ((m/s)/kN)", "f (Hz)", head.join(" "));
    for (j, f) in grid.iter().enumerate() {
        let v: Vec<String> = responses
            .iter()
            .map(|r| format!("{:>12.5}", r.curve[j]))
            .collect();
        println!("{f:>7.1} {}", v.join(" "));
    }
}

fn draw(grid: &[f64], responses: &[Response], path: &std::path::Path) -> Result<(), CliError> {
    let curves: Vec<FrfCurve> = responses
        .iter()
        .map(|r| FrfCurve {
            label: format!(
                "{}: brake_band {:.3}, band peak {:.2} at {:.1} Hz",
                r.named.label, r.band.band, r.band.peak, r.band.peak_hz
            ),
            v: r.curve.clone(),
            modes_hz: r.modes.iter().map(|m| m.1).collect(),
        })
        .collect();
    let notes = vec![
        "H1 linearized at rest on flat road (MODEL.md 5.1); input: the M1 braking wrench, \
         f_x = -1 kN at the contact patch; modes: the damped frequencies of the same Jacobian"
            .to_string(),
    ];
    plot_frf(
        path,
        grid,
        &curves,
        BAND_HZ,
        "Brake vibration: the carrier's fore-aft response to a modulated braking force",
        &notes,
    )
    .map_err(|e| CliError::Failed(format!("--plot: {e}")))?;
    eprintln!("plot: {}", path.display());
    Ok(())
}
