//! The paper's Fig. 9: VFH+'s primary, binary and masked polar histograms at one tick, with the
//! two thresholds, the target direction, the heading and the chosen direction each in its own
//! colour and style. Bars taller than the primary panel are cut at its top and marked.

use super::axis::{chart_with, Axis};
use super::style::{self, Entry, Stroke, Swatch, COLOURS};
use super::time::draw_line;
use super::{both, DrawResult, Figure, PlotError, Written};
use crate::HistogramSnapshot;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

const BARS: RGBColor = RGBColor(86, 180, 233);
const LOW: Stroke = Stroke::dashed(COLOURS[2], 2);
const HIGH: Stroke = Stroke::solid(COLOURS[1], 2);
const HEADING: Stroke = Stroke::dashed(BLACK, 2);
const TARGET: Stroke = Stroke::solid(COLOURS[3], 3);
const CHOSEN: Stroke = Stroke::solid(COLOURS[0], 3);
const CLIPPED: RGBColor = RGBColor(170, 0, 0);

struct HistogramFigure<'a> {
    title: String,
    snapshot: &'a HistogramSnapshot,
}

/// Fig. 9 of a run (`run_title` names its scenario and seed).
pub fn histograms(dir: &Path, run_title: &str, snapshot: &HistogramSnapshot) -> Result<Written, PlotError> {
    let state = if snapshot.avoiding { "avoiding" } else { "following the route" };
    let title = format!("{run_title}: VFH+ histograms at t = {:.2} s ({state})", snapshot.t_s);
    both(dir, "histograms", &HistogramFigure { title, snapshot })
}

/// The primary panel's top: the data's if it is within twice the high threshold, else twice
/// the high threshold (taller bars cut there).
pub fn primary_top(primary: &[f64], threshold_high: f64) -> f64 {
    let highest = primary.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max);
    let cap = 2.0 * threshold_high;
    if highest <= cap {
        1.08 * highest.max(threshold_high)
    } else {
        cap
    }
}

impl HistogramFigure<'_> {
    fn entries(&self, clipped: bool) -> Vec<Entry> {
        let s = self.snapshot;
        let mut entries = vec![
            Entry { label: "sector value".into(), swatch: Swatch::Band(BARS) },
            Entry::line("τ_low", LOW),
            Entry::line("τ_high", HIGH),
            Entry::line("heading", HEADING),
        ];
        if s.target_deg.is_some() {
            entries.push(Entry::line("target", TARGET));
        }
        if s.chosen_deg.is_some() {
            entries.push(Entry::line("chosen direction", CHOSEN));
        }
        if clipped {
            entries.push(Entry { label: "bar cut at the top".into(), swatch: Swatch::Marker(CLIPPED) });
        }
        entries
    }
}

impl Figure for HistogramFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let s = self.snapshot;
        let root = root.titled(&self.title, ("sans-serif", 20))?;
        let top = primary_top(&s.primary, s.threshold_high);
        let clipped = s.primary.iter().any(|v| *v > top);
        let entries = self.entries(clipped);
        let data = style::with_legend(&root, &entries, style::legend_width(&entries), 10)?;
        let as_value = |b: &bool| if *b { 1.0 } else { 0.0 };
        let panels: [(&str, Vec<f64>, f64); 3] = [
            ("primary H^p", s.primary.clone(), top),
            ("binary H^b (1 = blocked)", s.binary.iter().map(as_value).collect(), 1.2),
            ("masked H^m (1 = blocked)", s.masked.iter().map(as_value).collect(), 1.2),
        ];
        let wrap = |d: f64| d.rem_euclid(360.0);
        let x = Axis::stepped((0.0, 360.0), 45.0, "direction (deg, world frame, counter-clockwise from +x)");
        let ys: Vec<Axis> =
            panels.iter().map(|(name, _, y_max)| Axis::linear((0.0, *y_max), 4.0, *name)).collect();
        let y_area = ys.iter().map(Axis::label_area).max().unwrap_or(0);
        for ((area, (name, values, y_max)), y) in data.split_evenly((3, 1)).iter().zip(panels).zip(&ys) {
            let mut chart = chart_with(area, &x, y, y_area, true)?;
            chart.draw_series(values.iter().enumerate().map(|(k, v)| {
                let x0 = k as f64 * s.sector_deg;
                Rectangle::new([(x0, 0.0), (x0 + s.sector_deg * 0.9, v.min(y_max))], BARS.mix(0.8).filled())
            }))?;
            chart.draw_series(values.iter().enumerate().filter(|(_, v)| **v > y_max).map(|(k, _)| {
                TriangleMarker::new(((k as f64 + 0.45) * s.sector_deg, y_max * 0.97), 5, CLIPPED.filled())
            }))?;
            if name.starts_with("primary") {
                draw_line(&mut chart, vec![(0.0, s.threshold_low), (360.0, s.threshold_low)], LOW)?;
                draw_line(&mut chart, vec![(0.0, s.threshold_high), (360.0, s.threshold_high)], HIGH)?;
            }
            let directions = [(Some(s.heading_deg), HEADING), (s.target_deg, TARGET), (s.chosen_deg, CHOSEN)];
            for (direction, stroke) in directions {
                if let Some(d) = direction {
                    draw_line(&mut chart, vec![(wrap(d), 0.0), (wrap(d), y_max)], stroke)?;
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::primary_top;

    #[test]
    fn the_primary_panel_holds_its_bars_unless_they_dwarf_the_thresholds() {
        assert!((primary_top(&[100.0, 1500.0], 2000.0) - 2160.0).abs() < 1e-9);
        assert!((primary_top(&[100.0, 3000.0], 2000.0) - 3240.0).abs() < 1e-9);
        assert_eq!(primary_top(&[100.0, 90_000.0], 2000.0), 4000.0);
    }
}
