//! Figures as PNG or SVG (chosen by the file's extension): the time history of one bump event
//! (like the paper's Fig. 6).
//!
//! Files are never left half-written: SVG is rendered into a string and written with
//! [`atomic_write`]; PNG is rendered to a temporary sibling file and renamed into place.

use std::fs;
use std::ops::Range;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::*;

use crate::files::{atomic_write, temp_sibling};
use crate::model::event::Trace;

/// Pixel size of every figure.
pub const FIGURE_SIZE: (u32, u32) = (1200, 800);

/// The extensions [`plot_event`] accepts (case-insensitive).
pub const EXTENSIONS: [&str; 2] = ["png", "svg"];

/// Why a figure could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: unsupported plot file extension (expected .png or .svg)", path.display())]
    UnsupportedExtension { path: PathBuf },
    /// A plotters error (backend, font or text rendering), or a panic inside plotters.
    #[error("{}: drawing failed: {message}", path.display())]
    Draw { path: PathBuf, message: String },
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Checks that `path` names a format the plots can be written in (png or svg), so a command
/// can reject a bad path before it starts any work.
pub fn check_extension(path: &Path) -> Result<(), PlotError> {
    Format::of(path).map(|_| ())
}

/// The bump event of one design: body longitudinal acceleration a_x (top) and module extension
/// s in mm (bottom) against time, sharing the time axis; `title` is the caption.
pub fn plot_event(path: &Path, trace: &Trace, title: &str) -> Result<(), PlotError> {
    let ext_mm: Vec<f64> = trace.module_ext.iter().map(|s| s * 1000.0).collect();
    let figure = EventFigure {
        title,
        t: &trace.t,
        a_x: &trace.a_x,
        ext_mm: &ext_mm,
    };
    render(path, &figure)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Format {
    Png,
    Svg,
}

impl Format {
    fn of(path: &Path) -> Result<Self, PlotError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("png") => Ok(Format::Png),
            Some("svg") => Ok(Format::Svg),
            _ => Err(PlotError::UnsupportedExtension {
                path: path.to_path_buf(),
            }),
        }
    }
}

/// A plotters error, or a panic message, as text.
pub(super) struct DrawErr(pub(super) String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawErr {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawErr(e.to_string())
    }
}

/// Something drawable on any backend.
pub(super) trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr>;
}

/// The one place that picks the backend: checks the extension before drawing anything, then
/// renders `figure` and puts the file in place atomically.
pub(super) fn render(path: &Path, figure: &impl Figure) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    let draw_err = |DrawErr(message)| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let io_err = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    match format {
        Format::Svg => {
            let mut svg = String::new();
            guarded(|| {
                let root = SVGBackend::with_string(&mut svg, FIGURE_SIZE).into_drawing_area();
                figure.draw(&root)?;
                root.present()?;
                Ok(())
            })
            .map_err(draw_err)?;
            atomic_write(path, svg.as_bytes()).map_err(io_err)
        }
        Format::Png => {
            // The image encoder picks the format from the extension: keep `.png` last.
            let tmp = temp_sibling(path, ".png").map_err(io_err)?;
            let drawn = guarded(|| {
                let root = BitMapBackend::new(&tmp, FIGURE_SIZE).into_drawing_area();
                figure.draw(&root)?;
                root.present()?;
                Ok(())
            });
            // The backend is dropped by now (a failed one may have saved a partial image).
            let result = drawn
                .map_err(draw_err)
                .and_then(|()| fs::rename(&tmp, path).map_err(io_err));
            if result.is_err() {
                let _ = fs::remove_file(&tmp);
            }
            result
        }
    }
}

/// Runs `draw`, turning a panic inside plotters (e.g. in font handling) into an error.
fn guarded(draw: impl FnOnce() -> Result<(), DrawErr>) -> Result<(), DrawErr> {
    match catch_unwind(AssertUnwindSafe(draw)) {
        Ok(result) => result,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(DrawErr(format!("panic in plotters: {message}")))
        }
    }
}

pub(super) const FONT: &str = "sans-serif";
pub(super) const BLUE: RGBColor = RGBColor(31, 119, 180);
pub(super) const RED: RGBColor = RGBColor(214, 39, 40);
struct EventFigure<'a> {
    title: &'a str,
    t: &'a [f64],
    a_x: &'a [f64],
    ext_mm: &'a [f64],
}

impl Figure for EventFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr> {
        root.fill(&WHITE)?;
        let body = root.titled(self.title, (FONT, 30))?;
        let panels = body.split_evenly((2, 1));
        let t_range = range(self.t.iter().copied(), false, 0.0);
        let a_x = [Line {
            points: finite_runs(self.t, self.a_x),
            color: BLUE,
        }];
        panel(
            &panels[0],
            &Axes {
                caption: "body longitudinal acceleration a_x (m/s²)",
                x_label: "",
                y_label: "a_x (m/s²)",
                x_range: t_range.clone(),
                zero_line: true,
            },
            &a_x,
        )?;
        let ext = [Line {
            points: finite_runs(self.t, self.ext_mm),
            color: RED,
        }];
        panel(
            &panels[1],
            &Axes {
                caption: "module extension s (mm)",
                x_label: "t (s)",
                y_label: "s (mm)",
                x_range: t_range,
                zero_line: true,
            },
            &ext,
        )
    }
}

/// One polyline, as runs of finite points (a non-finite sample breaks the line).
struct Line {
    points: Vec<Vec<(f64, f64)>>,
    color: RGBColor,
}

struct Axes<'a> {
    caption: &'a str,
    x_label: &'a str,
    y_label: &'a str,
    x_range: Range<f64>,
    zero_line: bool,
}

/// One chart on `area`: caption, labelled axes, light grid, optional zero line.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    axes: &Axes,
    lines: &[Line],
) -> Result<(), DrawErr> {
    let y_range = range(
        lines
            .iter()
            .flat_map(|l| l.points.iter().flatten().map(|p| p.1)),
        axes.zero_line,
        0.05,
    );
    let mut chart = ChartBuilder::on(area)
        .caption(axes.caption, (FONT, 22))
        .margin(10)
        .margin_right(30)
        .x_label_area_size(if axes.x_label.is_empty() { 30 } else { 55 })
        .y_label_area_size(90)
        .build_cartesian_2d(axes.x_range.clone(), y_range)?;
    let mut mesh = chart.configure_mesh();
    mesh.y_desc(axes.y_label)
        .label_style((FONT, 16))
        .axis_desc_style((FONT, 18))
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240));
    if !axes.x_label.is_empty() {
        mesh.x_desc(axes.x_label);
    }
    mesh.draw()?;
    if axes.zero_line {
        let (x0, x1) = (axes.x_range.start, axes.x_range.end);
        chart.draw_series(LineSeries::new(
            [(x0, 0.0), (x1, 0.0)],
            BLACK.mix(0.55).stroke_width(1),
        ))?;
    }
    for line in lines {
        for run in &line.points {
            chart.draw_series(LineSeries::new(
                run.iter().copied(),
                line.color.stroke_width(2),
            ))?;
        }
    }
    Ok(())
}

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

/// `(x, y)` pairs split into runs of finite points.
fn finite_runs(x: &[f64], y: &[f64]) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for (&a, &b) in x.iter().zip(y) {
        if a.is_finite() && b.is_finite() {
            run.push((a, b));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::event::simulate_traced;
    use crate::model::{Design, Model};

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

    /// A fresh, empty directory under the system temp dir, removed on drop.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!(
                "silentblock-plot-{}-{}",
                name,
                std::process::id()
            ));
            let _ = fs::remove_dir_all(&dir);
            fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
        fn files(&self) -> Vec<String> {
            let mut names: Vec<String> = fs::read_dir(&self.0)
                .unwrap()
                .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
                .collect();
            names.sort();
            names
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = fs::remove_dir_all(&self.0);
        }
    }

    fn event_trace() -> Trace {
        let model = Model::paper();
        let design = Design::baseline(&model.params.design);
        simulate_traced(&model, &design, 10).1
    }

    #[test]
    fn event_png_and_svg() {
        let dir = TempDir::new("event");
        let trace = event_trace();
        assert!(trace.t.len() > 100);
        let png = dir.0.join("event.png");
        plot_event(&png, &trace, "C0: bump event").unwrap();
        let bytes = fs::read(&png).unwrap();
        assert!(bytes.len() > 1000);
        assert_eq!(bytes[..8], PNG_SIGNATURE);
        let svg = dir.0.join("event.SVG");
        plot_event(&svg, &trace, "C0: bump event").unwrap();
        let text = fs::read_to_string(&svg).unwrap();
        assert!(text.contains("<svg"));
        assert!(text.contains("module extension s (mm)"));
        assert!(text.trim_end().ends_with("</svg>"));
        // Overwriting works and leaves no temporary file behind.
        plot_event(&png, &trace, "again").unwrap();
        assert_eq!(dir.files(), vec!["event.SVG", "event.png"]);
    }

    #[test]
    fn other_extensions_are_rejected_before_drawing() {
        let dir = TempDir::new("reject");
        let trace = event_trace();
        for name in ["x.jpg", "x", "x.png.bak"] {
            let path = dir.0.join(name);
            let err = plot_event(&path, &trace, "t").unwrap_err();
            assert!(matches!(err, PlotError::UnsupportedExtension { .. }));
            let message = err.to_string();
            assert!(message.contains(name), "{message}");
            assert!(message.contains(".png") && message.contains(".svg"));
        }
        assert!(dir.files().is_empty());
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
        let runs = finite_runs(&[0.0, 1.0, 2.0, 3.0], &[1.0, f64::NAN, 2.0, 3.0]);
        assert_eq!(runs, vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]);
    }

    #[test]
    fn format_is_case_insensitive() {
        assert_eq!(Format::of(Path::new("a/b.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::of(Path::new("b.Svg")).unwrap(), Format::Svg);
        assert!(Format::of(Path::new("b.pdf")).is_err());
        assert_eq!(EXTENSIONS, ["png", "svg"]);
    }
}
