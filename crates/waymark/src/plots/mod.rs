//! Plots of runs as SVG and PNG: the paper's Figs. 9 and 11-14 for one run, overlays of
//! several runs for `compare`, and distributions over a sweep's runs.
//!
//! Each figure is drawn once, with `plotters`, as SVG; the PNG is that SVG rendered by `resvg`
//! ([`render`]), so both show the same thing, anti-aliased, in the bundled DejaVu Sans. Legends
//! sit beside the data ([`style`]); axes fit the data and tick at 1-2-5 steps ([`axis`]); long
//! runs are decimated per pixel column ([`decimate`]); the time plots mark avoidance and magnet
//! crossings ([`marks`]).

pub mod axis;
pub mod bars;
pub mod decimate;
mod distribution;
mod histograms;
pub mod marks;
pub mod render;
pub mod style;
mod time;
mod trajectory;

pub use distribution::sweep_distributions;
pub use histograms::histograms;
pub use time::{compare_errors, time_plots, PLOTTED};
pub use trajectory::{outline, route_points, trajectory, Outline, Scene, Series};

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// Every figure's size, px.
pub const SIZE: (u32, u32) = (1000, 750);

/// A plot that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {file}: {message}")]
pub struct PlotError {
    pub file: String,
    pub message: String,
}

/// Registers the bundled font with plotters, which measures text with it (done by every plot;
/// call it before drawing your own).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, render::FONT);
    });
}

type DrawResult<DB> = style::DrawResult<DB>;

/// A figure that can be drawn on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// The files a plot wrote.
pub type Written = Vec<PathBuf>;

/// The figure as SVG text.
fn svg_of(figure: &impl Figure) -> Result<String, String> {
    register_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        figure.draw(&root).map_err(|e| e.to_string())?;
        root.present().map_err(|e| e.to_string())?;
    }
    Ok(svg)
}

/// Writes `stem.svg` and `stem.png` (the SVG rendered) in `dir`, each whole: written to a
/// temporary file and renamed into place (so that a symlink there is replaced, never followed).
fn both(dir: &Path, stem: &str, figure: &impl Figure) -> Result<Written, PlotError> {
    let svg_path = dir.join(format!("{stem}.svg"));
    let png_path = dir.join(format!("{stem}.png"));
    let fail = |file: &Path, message: String| PlotError { file: file.display().to_string(), message };
    let svg = svg_of(figure).map_err(|m| fail(&svg_path, m))?;
    let png = render::png(&svg, 1.0).map_err(|m| fail(&png_path, m))?;
    for (path, bytes) in [(&svg_path, svg.as_bytes()), (&png_path, png.as_slice())] {
        let partial = dir.join(format!(".{}.partial", stem_name(path)));
        std::fs::write(&partial, bytes)
            .and_then(|()| std::fs::rename(&partial, path))
            .map_err(|e| fail(path, e.to_string()))?;
    }
    Ok(vec![png_path, svg_path])
}

fn stem_name(path: &Path) -> String {
    path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()
}
