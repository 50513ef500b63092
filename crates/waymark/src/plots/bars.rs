//! Bar charts over a numeric x (a benchmark's rates by world number or by a binned quantity):
//! panels stacked one above the other, each with its series side by side at every x.

use super::axis::{chart, Axis};
use super::style::{self, series_stroke, Entry, Swatch};
use super::{both, DrawResult, Figure, PlotError, Written};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One series of bars: its label and its (x, height) pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct BarSeries {
    pub label: String,
    pub bars: Vec<(f64, f64)>,
}

/// One panel: its axes and series; the bars of one x share `group_width` (in x units).
#[derive(Clone, Debug, PartialEq)]
pub struct BarPanel {
    pub x_title: String,
    pub y_title: String,
    pub y_range: (f64, f64),
    pub group_width: f64,
    pub series: Vec<BarSeries>,
}

/// Writes `stem.svg` and `stem.png` in `dir`: the panels under one title, one legend.
pub fn bar_panels(dir: &Path, stem: &str, title: &str, panels: &[BarPanel]) -> Result<Written, PlotError> {
    both(dir, stem, &BarFigure { title: title.to_string(), panels: panels.to_vec() })
}

struct BarFigure {
    title: String,
    panels: Vec<BarPanel>,
}

impl Figure for BarFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let root = root.titled(&self.title, ("sans-serif", 22))?;
        let labels =
            self.panels.first().map(|p| p.series.iter().map(|s| s.label.clone()).collect::<Vec<_>>());
        let entries: Vec<Entry> = labels
            .unwrap_or_default()
            .into_iter()
            .enumerate()
            .map(|(i, label)| Entry { label, swatch: Swatch::Band(series_stroke(i).colour) })
            .collect();
        let data = style::with_legend(&root, &entries, style::legend_width(&entries), 10)?;
        for (area, panel) in data.split_evenly((self.panels.len().max(1), 1)).iter().zip(&self.panels) {
            draw_panel(area, panel)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &BarPanel) -> DrawResult<DB> {
    let xs = || panel.series.iter().flat_map(|s| s.bars.iter().map(|b| b.0));
    let half = 0.5 * panel.group_width;
    let lo = xs().fold(f64::INFINITY, f64::min) - half;
    let hi = xs().fold(f64::NEG_INFINITY, f64::max) + half;
    let (lo, hi) = if lo.is_finite() && hi > lo { (lo, hi) } else { (0.0, 1.0) };
    let x = Axis::linear((lo, hi), 10.0, panel.x_title.clone());
    let y = Axis::linear(panel.y_range, 5.0, panel.y_title.clone());
    let mut chart = chart(area, &x, &y)?;
    let n = panel.series.len().max(1) as f64;
    let width = panel.group_width / n;
    for (i, series) in panel.series.iter().enumerate() {
        let colour = series_stroke(i).colour;
        let left = -half + i as f64 * width;
        chart.draw_series(series.bars.iter().map(|&(bx, h)| {
            let top = h.clamp(panel.y_range.0, panel.y_range.1);
            Rectangle::new(
                [(bx + left, panel.y_range.0.max(0.0)), (bx + left + 0.9 * width, top)],
                colour.filled(),
            )
        }))?;
    }
    Ok(())
}
