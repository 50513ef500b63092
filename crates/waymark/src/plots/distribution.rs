//! The distributions of a sweep: the empirical CDF of the final error and of the cross-track
//! RMSE, one curve per combination. The x axis is logarithmic when the values span more than a
//! factor of 20, linear otherwise, in mm or m for their size.

use super::axis::{chart, Axis};
use super::style::{self, length_unit, series_stroke, Entry};
use super::time::draw_line;
use super::{both, DrawResult, Figure, PlotError, Written};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A labelled curve: (value, fraction of runs ≤ value) points.
type Curve = (String, Vec<(f64, f64)>);

/// The empirical CDF of `values` at no more than 2,000 evenly spaced ranks (the last kept), so
/// that a sweep of a million runs plots in what a thousand take.
pub fn cdf(values: &[f64]) -> Vec<(f64, f64)> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let stride = n.div_ceil(2000).max(1);
    let mut points: Vec<(f64, f64)> =
        (0..n).step_by(stride).map(|i| (v[i], (i as f64 + 1.0) / n as f64)).collect();
    if n > 0 && (n - 1) % stride != 0 {
        points.push((v[n - 1], 1.0));
    }
    points
}

/// The words every label shares (moved to the title), and what is left of each label.
pub fn split_common(labels: &[String]) -> (Vec<String>, Vec<String>) {
    let words: Vec<Vec<&str>> = labels.iter().map(|l| l.split_whitespace().collect()).collect();
    let common: Vec<String> = match words.split_first() {
        Some((first, rest)) if !rest.is_empty() => {
            first.iter().filter(|w| rest.iter().all(|r| r.contains(w))).map(|w| w.to_string()).collect()
        }
        _ => Vec::new(),
    };
    let left = words
        .iter()
        .zip(labels)
        .map(|(ws, label)| {
            let kept: Vec<&str> = ws.iter().copied().filter(|w| !common.iter().any(|c| c == w)).collect();
            if kept.is_empty() {
                label.clone()
            } else {
                kept.join(" ")
            }
        })
        .collect();
    (common, left)
}

/// The distribution plot of a sweep.
pub fn sweep_distributions(
    dir: &Path,
    name: &str,
    curves: &[(String, &[f64], &[f64])],
) -> Result<Written, PlotError> {
    let labels: Vec<String> = curves.iter().map(|(l, _, _)| l.clone()).collect();
    let (common, labels) = split_common(&labels);
    let finals = curves.iter().zip(&labels).map(|((_, f, _), label)| (label.clone(), cdf(f))).collect();
    let cross = curves.iter().zip(&labels).map(|((_, _, c), label)| (label.clone(), cdf(c))).collect();
    let shared = if common.is_empty() { String::new() } else { format!(" ({})", common.join(" ")) };
    both(
        dir,
        "distribution",
        &CdfFigure {
            title: format!("{name}{shared}: distribution over runs"),
            panels: vec![("final position error", finals), ("cross-track RMSE", cross)],
        },
    )
}

struct CdfFigure {
    title: String,
    panels: Vec<(&'static str, Vec<Curve>)>,
}

impl Figure for CdfFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let root = root.titled(&self.title, ("sans-serif", 22))?;
        let entries: Vec<Entry> = self.panels[0]
            .1
            .iter()
            .enumerate()
            .map(|(i, (l, _))| Entry::line(l.clone(), series_stroke(i)))
            .collect();
        let data = style::with_legend(&root, &entries, style::legend_width(&entries), 10)?;
        for (area, (quantity, curves)) in data.split_evenly((self.panels.len(), 1)).iter().zip(&self.panels) {
            draw_panel(area, quantity, curves)?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    quantity: &str,
    curves: &[Curve],
) -> DrawResult<DB> {
    let values = || curves.iter().flat_map(|(_, c)| c.iter().map(|p| p.0));
    let unit = length_unit(style::max_abs(values()));
    let positive =
        values().filter(|v| *v > 0.0).fold((f64::INFINITY, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let title = format!("{quantity} ({})", unit.name);
    let x = if positive.0.is_finite() && positive.1 / positive.0 > 20.0 {
        Axis::log10((positive.0 * unit.per_m, positive.1 * unit.per_m), format!("{title}, log scale"))
    } else {
        Axis::linear(style::fit(values().map(|v| v * unit.per_m), 0.04), 8.0, title)
    };
    let y = Axis::linear((0.0, 1.02), 5.0, "fraction of runs ≤");
    let mut chart = chart(area, &x, &y)?;
    for (i, (_, c)) in curves.iter().enumerate() {
        let points = c.iter().map(|&(v, f)| (x.at(v * unit.per_m).max(x.range.0), f)).collect();
        draw_line(&mut chart, points, series_stroke(i))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_words_all_labels_share_go_to_the_title() {
        let labels = ["hall k1=1 k2=2", "hall k1=1 k2=3"].map(String::from);
        let (common, left) = super::split_common(&labels);
        assert_eq!(common, vec!["hall", "k1=1"]);
        assert_eq!(left, vec!["k2=2", "k2=3"]);
        let one = [String::from("hall")];
        assert_eq!(super::split_common(&one), (vec![], vec!["hall".to_string()]));
    }

    #[test]
    fn the_cdf_rises_by_one_over_n_at_each_sorted_value() {
        let points = super::cdf(&[3.0, 1.0, f64::NAN, 2.0]);
        assert_eq!(points, vec![(1.0, 1.0 / 3.0), (2.0, 2.0 / 3.0), (3.0, 1.0)]);
    }
}
