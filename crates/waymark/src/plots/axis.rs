//! Axes with their ticks chosen here, not by the plotting library: linear axes at 1-2-5 steps
//! over exactly the data's range, logarithmic axes at 1, 2 and 5 of each decade, each label
//! formatted for its step.

use super::style::{nice_step, tick_label, y_label_area, DrawResult, GREY, LABEL_PX};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint};
use plotters::coord::Shift;
use plotters::prelude::*;

/// A linear coordinate over [lo, hi] whose ticks are the ones given (plotters' own f64
/// coordinate chooses its ticks itself).
#[derive(Clone, Debug)]
pub struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ranged for Ticked {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, v: &f64, (from, to): (i32, i32)) -> i32 {
        let r = (v - self.lo) / (self.hi - self.lo);
        let px = from as f64 + r * (to - from) as f64;
        px.clamp(-1e6, 1e6).round() as i32
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.max_num_points() == 0 {
            Vec::new()
        } else {
            self.ticks.clone()
        }
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// One axis: its range in drawing coordinates (log10 of the value on a log axis), its ticks
/// and its title.
#[derive(Clone, Debug, PartialEq)]
pub struct Axis {
    pub range: (f64, f64),
    pub ticks: Vec<f64>,
    step: f64,
    log: bool,
    pub title: String,
}

impl Axis {
    /// A linear axis over `range` with about `n` intervals.
    pub fn linear(range: (f64, f64), n: f64, title: impl Into<String>) -> Self {
        let step = nice_step(range.1 - range.0, n);
        let first = (range.0 / step).ceil() as i64;
        let last = (range.1 / step).floor() as i64;
        let ticks = (first..=last).map(|k| k as f64 * step).collect();
        Self { range, ticks, step, log: false, title: title.into() }
    }

    /// A linear axis over `range` with ticks every `step`.
    pub fn stepped(range: (f64, f64), step: f64, title: impl Into<String>) -> Self {
        let mut axis = Self::linear(range, 1.0, title);
        let first = (range.0 / step).ceil() as i64;
        let last = (range.1 / step).floor() as i64;
        axis.ticks = (first..=last).map(|k| k as f64 * step).collect();
        axis.step = step;
        axis
    }

    /// A log axis over positive values `range` (padded by 5 % of a decade each side).
    pub fn log10(range: (f64, f64), title: impl Into<String>) -> Self {
        let lo = range.0.max(f64::MIN_POSITIVE).log10() - 0.05;
        let hi = range.1.max(range.0 * 1.01).log10() + 0.05;
        let mut ticks = Vec::new();
        for decade in lo.floor() as i32..=hi.ceil() as i32 {
            for m in [1.0f64, 2.0, 5.0] {
                let v = m.log10() + decade as f64;
                if v >= lo && v <= hi {
                    ticks.push(v);
                }
            }
        }
        if ticks.len() > 10 {
            ticks.retain(|v| (v - v.round()).abs() < 1e-9);
        }
        Self { range: (lo, hi), ticks, step: 1.0, log: true, title: title.into() }
    }

    /// Where `v` (a value of the data) is drawn.
    pub fn at(&self, v: f64) -> f64 {
        if self.log {
            v.max(f64::MIN_POSITIVE).log10()
        } else {
            v
        }
    }

    /// The label of tick `t` (a drawing coordinate).
    pub fn label(&self, t: f64) -> String {
        if self.log {
            let v = 10f64.powf(t);
            tick_label(v, 10f64.powf(t.floor() + 1e-9))
        } else {
            tick_label(t, self.step)
        }
    }

    fn coord(&self) -> Ticked {
        let hi = if self.range.1 > self.range.0 { self.range.1 } else { self.range.0 + 1.0 };
        Ticked { lo: self.range.0, hi, ticks: self.ticks.clone() }
    }

    /// The width a y axis's labels and title need, px.
    pub fn label_area(&self) -> u32 {
        if self.log {
            let widest = self.ticks.iter().map(|&t| self.label(t).chars().count() as u32).max().unwrap_or(1);
            30 + widest * 8
        } else {
            y_label_area(self.range, (self.range.1 - self.range.0) / self.step)
        }
    }
}

/// The chart type every time and distribution plot draws on.
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Ticked, Ticked>>;

/// A chart on `area` with the axes `x` and `y`, its mesh and labels drawn.
pub fn chart<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: &Axis,
    y: &Axis,
) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    chart_with(area, x, y, y.label_area(), true)
}

/// A chart on `area` with a y label area `y_area` px wide, its mesh drawn if `mesh`.
pub fn chart_with<'a, DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    x: &Axis,
    y: &Axis,
    y_area: u32,
    mesh: bool,
) -> Result<Chart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_right(20)
        .x_label_area_size(42)
        .y_label_area_size(y_area)
        .build_cartesian_2d(x.coord(), y.coord())?;
    if mesh {
        draw_mesh(&mut chart, x, y)?;
    }
    Ok(chart)
}

fn draw_mesh<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, x: &Axis, y: &Axis) -> DrawResult<DB> {
    let x_label = |v: &f64| x.label(*v);
    let y_label = |v: &f64| y.label(*v);
    chart
        .configure_mesh()
        .x_desc(x.title.as_str())
        .y_desc(y.title.as_str())
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(("sans-serif", LABEL_PX))
        .axis_desc_style(("sans-serif", LABEL_PX + 1))
        .bold_line_style(GREY.mix(0.25))
        .light_line_style(TRANSPARENT)
        .draw()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_linear_axis_ticks_inside_its_range_at_one_two_five_steps() {
        let axis = Axis::linear((-0.3, 8.2), 6.0, "x");
        assert_eq!(axis.ticks, vec![0.0, 2.0, 4.0, 6.0, 8.0]);
        assert_eq!(axis.label(4.0), "4");
    }

    #[test]
    fn a_log_axis_labels_one_two_five_of_each_decade_once_each() {
        let axis = Axis::log10((0.0021, 0.008), "e");
        let labels: Vec<String> = axis.ticks.iter().map(|&t| axis.label(t)).collect();
        assert_eq!(labels, vec!["0.002", "0.005"]);
        // The range ends near the data (5 % of a decade), not at the next decade.
        assert!(10f64.powf(axis.range.1) < 0.009, "{:?}", axis.range);
        let wide = Axis::log10((1e-4, 10.0), "e");
        assert!(wide.ticks.len() <= 10);
    }
}
