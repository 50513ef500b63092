//! Figs. 12-14, quantities over time: deviation from the reference, velocities, errors. The
//! avoidance intervals are shaded and the magnet crossings drawn as vertical lines. While the
//! robot avoids, its reference is paused, so the tracking errors are measured against the
//! route there (the point the cross-track metric projects the truth on), not the paused point.

use super::axis::{chart_with, Axis, Chart};
use super::decimate::{m4, Channel};
use super::marks::{is_avoiding, Timeline};
use super::style::{self, length_unit, max_abs, series_stroke, Entry, Stroke, Swatch};
use super::{both, DrawResult, Figure, PlotError, Series, Written};
use crate::record::TrajectoryRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use waymark_core::angle::rad_to_deg;

const AVOIDING: RGBColor = RGBColor(230, 159, 0);
const ACCEPTED: Stroke = Stroke::solid(RGBColor(90, 90, 90), 1);
const REJECTED: Stroke = Stroke::dashed(RGBColor(170, 0, 0), 1);

/// The point the row's tracking errors are measured against: the reference, or while avoiding
/// (the reference paused) the route point nearest the truth.
fn reference_point(r: &TrajectoryRow) -> (f64, f64) {
    if is_avoiding(r) {
        (r.route_x_m, r.route_y_m)
    } else {
        (r.ref_x_m, r.ref_y_m)
    }
}

fn true_dx(r: &TrajectoryRow) -> f64 {
    r.true_x_m - reference_point(r).0
}
fn true_dy(r: &TrajectoryRow) -> f64 {
    r.true_y_m - reference_point(r).1
}
fn est_dx(r: &TrajectoryRow) -> f64 {
    r.est_x_m - reference_point(r).0
}
fn est_dy(r: &TrajectoryRow) -> f64 {
    r.est_y_m - reference_point(r).1
}
/// Position error of the truth against the reference (the route while avoiding), m.
fn tracking_error(r: &TrajectoryRow) -> f64 {
    true_dx(r).hypot(true_dy(r))
}
fn estimation_error(r: &TrajectoryRow) -> f64 {
    r.estimation_error_m
}
fn ref_omega(r: &TrajectoryRow) -> f64 {
    rad_to_deg(r.ref_omega_radps)
}
fn cmd_omega(r: &TrajectoryRow) -> f64 {
    rad_to_deg(r.cmd_omega_radps)
}
fn true_omega(r: &TrajectoryRow) -> f64 {
    rad_to_deg(r.true_omega_radps)
}

/// Every quantity the time plots draw (what a [`super::decimate::RowKeeper`] must keep).
pub static PLOTTED: [Channel; 12] = [
    true_dx,
    true_dy,
    est_dx,
    est_dy,
    |r| r.ref_v_mps,
    |r| r.cmd_v_mps,
    |r| r.true_v_mps,
    ref_omega,
    cmd_omega,
    true_omega,
    tracking_error,
    estimation_error,
];

/// What a panel's values are measured in.
#[derive(Clone, Copy)]
enum Unit {
    /// Metres, drawn in mm or m for their size.
    Length,
    Fixed(&'static str),
}

struct Curve {
    label: String,
    stroke: Stroke,
    points: Vec<(f64, f64)>,
}

struct Panel {
    quantity: &'static str,
    unit: Unit,
    curves: Vec<Curve>,
    /// A log y axis (errors that differ by orders of magnitude), values floored at 0.1 mm.
    log: bool,
}

/// The smallest error a log panel shows, m.
const LOG_FLOOR_M: f64 = 1e-4;

fn curve(label: &str, i: usize, rows: &[TrajectoryRow], f: Channel) -> Curve {
    Curve {
        label: label.into(),
        stroke: series_stroke(i),
        points: rows.iter().map(|r| (r.t_s, f(r))).collect(),
    }
}

struct TimeFigure<'a> {
    title: String,
    panels: Vec<Panel>,
    timeline: &'a Timeline,
}

fn mark_entries(timeline: &Timeline) -> Vec<Entry> {
    let mut entries = Vec::new();
    if !timeline.avoiding.is_empty() {
        entries.push(Entry { label: "avoiding".into(), swatch: Swatch::Band(AVOIDING) });
    }
    if timeline.crossings.iter().any(|c| c.accepted) {
        entries.push(Entry::line("magnet fix", ACCEPTED));
    }
    if timeline.crossings.iter().any(|c| !c.accepted) {
        entries.push(Entry::line("magnet rejected", REJECTED));
    }
    entries
}

impl Figure for TimeFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let root = root.titled(&self.title, ("sans-serif", 22))?;
        let marks = mark_entries(self.timeline);
        let legends: Vec<Vec<Entry>> = self
            .panels
            .iter()
            .map(|p| {
                p.curves.iter().map(|c| Entry::line(c.label.clone(), c.stroke)).chain(marks.clone()).collect()
            })
            .collect();
        let width = legends.iter().map(|l| style::legend_width(l)).max().unwrap_or(0);
        let t_range = style::fit(
            self.panels.iter().flat_map(|p| p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.0))),
            0.0,
        );
        let x = Axis::linear(t_range, 10.0, "t (s)");
        let scaled: Vec<Scaled> = self.panels.iter().map(Scaled::of).collect();
        let y_area = scaled.iter().map(|s| s.axis.label_area()).max().unwrap_or(0);
        for ((area, panel), legend) in
            root.split_evenly((self.panels.len(), 1)).iter().zip(&scaled).zip(&legends)
        {
            let data = style::with_legend(area, legend, width, 6)?;
            let mut chart = chart_with(&data, &x, &panel.axis, y_area, true)?;
            draw_marks(&mut chart, self.timeline, panel.axis.range)?;
            let columns = chart.plotting_area().dim_in_pixel().0 as usize;
            for (c, points) in panel.curves.iter().zip(&panel.points) {
                draw_line(&mut chart, m4(points, t_range, columns), c.stroke)?;
            }
        }
        Ok(())
    }
}

/// A panel's curves in the unit it is drawn in, and its y axis.
struct Scaled<'a> {
    curves: &'a [Curve],
    points: Vec<Vec<(f64, f64)>>,
    axis: Axis,
}

impl<'a> Scaled<'a> {
    fn of(panel: &'a Panel) -> Self {
        let values = || panel.curves.iter().flat_map(|c| c.points.iter().map(|p| p.1));
        let (scale, unit) = match panel.unit {
            Unit::Length => {
                let unit = length_unit(max_abs(values()));
                (unit.per_m, unit.name)
            }
            Unit::Fixed(name) => (1.0, name),
        };
        let points: Vec<Vec<(f64, f64)>> =
            panel.curves.iter().map(|c| c.points.iter().map(|&(t, v)| (t, v * scale)).collect()).collect();
        let title = format!("{} ({unit})", panel.quantity);
        if panel.log {
            let floor = LOG_FLOOR_M * scale;
            let highest =
                points.iter().flatten().map(|p| p.1).filter(|v| v.is_finite()).fold(floor * 10.0, f64::max);
            let axis = Axis::log10((floor, highest), format!("{title}, log scale"));
            let points =
                points.iter().map(|c| c.iter().map(|&(t, v)| (t, axis.at(v.max(floor)))).collect()).collect();
            return Self { curves: &panel.curves, points, axis };
        }
        let y_range = style::fit(points.iter().flatten().map(|p| p.1), 0.06);
        let axis = Axis::linear(y_range, 5.0, title);
        Self { curves: &panel.curves, points, axis }
    }
}

fn draw_marks<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    timeline: &Timeline,
    (lo, hi): (f64, f64),
) -> DrawResult<DB> {
    chart.draw_series(
        timeline
            .avoiding
            .iter()
            .map(|&(a, b)| Rectangle::new([(a, lo), (b, hi)], AVOIDING.mix(0.2).filled())),
    )?;
    for c in &timeline.crossings {
        draw_line(chart, vec![(c.t_s, lo), (c.t_s, hi)], if c.accepted { ACCEPTED } else { REJECTED })?;
    }
    Ok(())
}

/// A polyline in `stroke`'s look, broken where a value is not finite.
pub(super) fn draw_line<DB, X, Y>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<X, Y>>,
    points: Vec<(f64, f64)>,
    stroke: Stroke,
) -> DrawResult<DB>
where
    DB: DrawingBackend,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    let style = ShapeStyle::from(stroke.colour).stroke_width(stroke.width);
    for piece in points.split(|p| !p.0.is_finite() || !p.1.is_finite()).filter(|p| p.len() > 1) {
        if stroke.dashed {
            chart.draw_series(DashedLineSeries::new(piece.iter().copied(), 7, 5, style))?;
        } else {
            chart.draw_series(LineSeries::new(piece.iter().copied(), style))?;
        }
    }
    Ok(())
}

/// Figs. 12-14 of one run: X and Y deviation, v and ω, position error over time.
pub fn time_plots(
    dir: &Path,
    title: &str,
    rows: &[TrajectoryRow],
    timeline: &Timeline,
) -> Result<Written, PlotError> {
    let figure = |title: String, panels: Vec<Panel>| TimeFigure { title, panels, timeline };
    let deviation = figure(
        format!("{title}: deviation from the reference (Fig. 12)"),
        vec![
            Panel {
                quantity: "x − x_ref",
                unit: Unit::Length,
                curves: vec![curve("truth", 0, rows, true_dx), curve("estimate", 1, rows, est_dx)],
                log: false,
            },
            Panel {
                quantity: "y − y_ref",
                unit: Unit::Length,
                curves: vec![curve("truth", 0, rows, true_dy), curve("estimate", 1, rows, est_dy)],
                log: false,
            },
        ],
    );
    let velocity = figure(
        format!("{title}: linear and angular velocity (Fig. 13)"),
        vec![
            Panel {
                quantity: "v",
                unit: Unit::Fixed("m/s"),
                curves: vec![
                    curve("reference", 2, rows, |r| r.ref_v_mps),
                    curve("command", 1, rows, |r| r.cmd_v_mps),
                    curve("truth", 0, rows, |r| r.true_v_mps),
                ],
                log: false,
            },
            Panel {
                quantity: "ω",
                unit: Unit::Fixed("deg/s"),
                curves: vec![
                    curve("reference", 2, rows, ref_omega),
                    curve("command", 1, rows, cmd_omega),
                    curve("truth", 0, rows, true_omega),
                ],
                log: false,
            },
        ],
    );
    let error = figure(
        format!("{title}: position error over time (Fig. 14)"),
        vec![
            Panel {
                quantity: "|truth − reference|",
                unit: Unit::Length,
                curves: vec![curve("tracking (to the route while avoiding)", 0, rows, tracking_error)],
                log: false,
            },
            Panel {
                quantity: "|estimate − truth|",
                unit: Unit::Length,
                curves: vec![curve("estimation", 1, rows, estimation_error)],
                log: false,
            },
        ],
    );
    let mut written = both(dir, "deviation", &deviation)?;
    written.extend(both(dir, "velocity", &velocity)?);
    written.extend(both(dir, "error", &error)?);
    Ok(written)
}

/// The error plot of `compare`: each run's tracking and estimation error over time.
pub fn compare_errors(dir: &Path, title: &str, series: &[Series]) -> Result<Written, PlotError> {
    let per_run = |f: Channel| series.iter().enumerate().map(|(i, s)| curve(s.label, i, s.rows, f)).collect();
    let none = Timeline::default();
    let figure = TimeFigure {
        title: format!("{title}: position error by estimator"),
        panels: vec![
            Panel {
                quantity: "|truth − reference|",
                unit: Unit::Length,
                curves: per_run(tracking_error),
                log: true,
            },
            Panel {
                quantity: "|estimate − truth|",
                unit: Unit::Length,
                curves: per_run(estimation_error),
                log: true,
            },
        ],
        timeline: &none,
    };
    both(dir, "compare_error", &figure)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn while_avoiding_the_tracking_error_is_measured_against_the_route() {
        let mut row =
            TrajectoryRow { mode: "avoiding_steering", true_x_m: 3.0, true_y_m: 0.4, ..Default::default() };
        (row.ref_x_m, row.ref_y_m) = (1.0, 0.0); // paused
        (row.route_x_m, row.route_y_m) = (3.0, 0.0);
        assert!((tracking_error(&row) - 0.4).abs() < 1e-12);
        row.mode = "tracking";
        assert!((tracking_error(&row) - 2.0f64.hypot(0.4)).abs() < 1e-12);
    }
}
