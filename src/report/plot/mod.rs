//! Figures as PNG or SVG (chosen by the file's extension): the time history of one bump event
//! (`event`), the figures of a sweep (`sweep`) and of an optimization run (`optimize`), one
//! file a figure; what they share lies here once: the backend and the atomic write (this
//! file), the axes (`axis`), and the title, legend, notes and message of a figure (`frame`).
//!
//! Files are never left half-written: SVG is rendered into a string and written with
//! [`atomic_write`]; PNG is rendered to a temporary sibling file and renamed into place.

mod axis;
mod event;
mod frame;
mod frf;
mod kc;
pub mod optimize;
mod overlay;
pub mod sensitivity;
pub mod sweep;
#[cfg(test)]
mod testing;
mod text;

use std::fs;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::*;

use crate::files::{atomic_write, temp_sibling};

pub use event::plot_event;
pub use frf::{FrfCurve, plot_frf};
pub use kc::{KcCriterion, KcDesign, plot_kc};
pub use overlay::{Gaps, Run, plot_overlay};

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
struct DrawErr(String);

impl<E: std::error::Error + Send + Sync> From<DrawingAreaErrorKind<E>> for DrawErr {
    fn from(e: DrawingAreaErrorKind<E>) -> Self {
        DrawErr(e.to_string())
    }
}

/// Something drawable on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Result<(), DrawErr>;
}

/// Writes each figure `(name, figure)` of `figures` into `dir` (created if missing) as
/// `NAME.png` and `NAME.svg`, and returns the paths written, in order.
fn write_figures<F: Figure>(
    dir: &Path,
    figures: impl IntoIterator<Item = (&'static str, F)>,
) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut written = Vec::new();
    for (name, figure) in figures {
        for ext in ["png", "svg"] {
            let path = dir.join(format!("{name}.{ext}"));
            render(&path, &figure)?;
            written.push(path);
        }
    }
    Ok(written)
}

/// [`write_figures`] for input that `checked` (a figure's own check of its lengths and values)
/// found drawable; else its message, naming `dir`, and nothing written.
fn write_checked<F: Figure>(
    dir: &Path,
    checked: Result<(), String>,
    figures: impl IntoIterator<Item = (&'static str, F)>,
) -> Result<Vec<PathBuf>, PlotError> {
    checked.map_err(|message| PlotError::Draw {
        path: dir.to_path_buf(),
        message,
    })?;
    write_figures(dir, figures)
}

/// The one place that picks the backend: checks the extension before drawing anything, makes
/// the file's folder if it is missing, then renders `figure` and puts the file in place
/// atomically.
fn render(path: &Path, figure: &impl Figure) -> Result<(), PlotError> {
    let format = Format::of(path)?;
    let draw_err = |DrawErr(message)| PlotError::Draw {
        path: path.to_path_buf(),
        message,
    };
    let io_err = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent).map_err(io_err)?;
    }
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

/// The font of every text.
const FONT: &str = "sans-serif";
/// The first two colours of every figure (those of matplotlib's default cycle).
const BLUE: RGBColor = RGBColor(31, 119, 180);
const RED: RGBColor = RGBColor(214, 39, 40);

#[cfg(test)]
mod tests {
    use super::testing::TempDir;
    use super::*;
    use crate::model::event::simulate_traced;
    use crate::model::{Design, Model};

    #[test]
    fn other_extensions_are_rejected_before_drawing() {
        let dir = TempDir::new("plot", "reject");
        let model = Model::paper();
        let design = Design::baseline(&model.params.design);
        let trace = simulate_traced(&model, &design, 10).1;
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
    fn format_is_case_insensitive() {
        assert_eq!(Format::of(Path::new("a/b.PNG")).unwrap(), Format::Png);
        assert_eq!(Format::of(Path::new("b.Svg")).unwrap(), Format::Svg);
        assert!(Format::of(Path::new("b.pdf")).is_err());
        assert_eq!(EXTENSIONS, ["png", "svg"]);
    }
}
