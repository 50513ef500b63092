//! Fig. 11: the route, the truth and the estimate on the floor, with magnets, obstacles, start
//! and goal, at equal scales on both axes (one metre is as long across as up).

use super::axis::{chart_with, Axis};
use super::decimate;
use super::style::{self, series_stroke, Entry, Stroke, Swatch, COLOURS, GREY};
use super::{both, DrawResult, Figure, PlotError, Written};
use crate::record::TrajectoryRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use waymark_core::geometry::Point;
use waymark_core::route::Route;

/// An obstacle outline to draw, as a closed polygon.
pub type Outline = Vec<(f64, f64)>;

/// One run to draw: its label and rows.
pub struct Series<'a> {
    pub label: &'a str,
    pub rows: &'a [TrajectoryRow],
}

/// What the trajectory plot shows besides the runs.
pub struct Scene<'a> {
    pub route: &'a Route,
    pub magnets: Vec<(String, Point)>,
    pub obstacles: Vec<Outline>,
}

impl<'a> Scene<'a> {
    /// The scene of a prepared scenario: its route, its named magnets, its obstacles' outlines.
    pub fn of(prepared: &'a crate::Prepared) -> Self {
        let magnets = prepared
            .scenario
            .map
            .magnets
            .iter()
            .zip(&prepared.magnets)
            .map(|(m, p)| (m.name.clone(), *p))
            .collect();
        let obstacles = prepared.world.obstacles().iter().map(outline).collect();
        Scene { route: &prepared.route, magnets, obstacles }
    }
}

const START: RGBColor = RGBColor(0, 158, 115);
const GOAL: RGBColor = RGBColor(0, 0, 0);
const MAGNET: RGBColor = RGBColor(230, 159, 0);

/// The route sampled every centimetre or so (at most 4,000 points).
pub fn route_points(route: &Route) -> Vec<(f64, f64)> {
    let n = ((route.length_m() / 0.01).ceil() as usize).clamp(2, 4000);
    (0..=n).map(|i| route.pose_at(route.length_m() * i as f64 / n as f64)).map(|p| (p.x_m, p.y_m)).collect()
}

struct TrajectoryFigure<'a> {
    title: &'a str,
    scene: &'a Scene<'a>,
    series: &'a [Series<'a>],
    route: Vec<(f64, f64)>,
}

/// Fig. 11: reference, truth and estimate on the floor, with the magnets and obstacles.
/// With one series, truth and estimate of it; with several, the truth of each.
pub fn trajectory(
    dir: &Path,
    stem: &str,
    title: &str,
    scene: &Scene,
    series: &[Series],
) -> Result<Written, PlotError> {
    let figure = TrajectoryFigure { title, scene, series, route: route_points(scene.route) };
    both(dir, stem, &figure)
}

/// Ranges holding `data` that give one metre the same number of pixels on both axes of a
/// plotting area `px` wide and high.
pub fn equal_aspect(x: (f64, f64), y: (f64, f64), px: (u32, u32)) -> ((f64, f64), (f64, f64)) {
    let (w, h) = (px.0.max(1) as f64, px.1.max(1) as f64);
    let per_px = ((x.1 - x.0) / w).max((y.1 - y.0) / h);
    let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
    ((cx - 0.5 * per_px * w, cx + 0.5 * per_px * w), (cy - 0.5 * per_px * h, cy + 0.5 * per_px * h))
}

impl TrajectoryFigure<'_> {
    fn entries(&self) -> Vec<Entry> {
        let mut entries = vec![Entry::line("route (reference path)", Stroke::solid(BLACK, 2))];
        for (i, s) in self.series.iter().enumerate() {
            let label =
                if self.series.len() == 1 { "truth".to_string() } else { format!("{} (truth)", s.label) };
            entries.push(Entry::line(label, series_stroke(i)));
        }
        if self.series.len() == 1 {
            entries.push(Entry::line("estimate", Stroke::dashed(COLOURS[1], 2)));
        }
        if !self.scene.magnets.is_empty() {
            entries.push(Entry { label: "magnet".into(), swatch: Swatch::Marker(MAGNET) });
        }
        if !self.scene.obstacles.is_empty() {
            entries.push(Entry { label: "obstacle".into(), swatch: Swatch::Band(GREY) });
        }
        entries.push(Entry { label: "start".into(), swatch: Swatch::Marker(START) });
        entries.push(Entry { label: "goal".into(), swatch: Swatch::Ring(GOAL) });
        entries
    }

    /// The data's extent, 0.3 m around everything drawn.
    fn extent(&self) -> ((f64, f64), (f64, f64)) {
        let runs = self.series.iter().flat_map(|s| s.rows.iter().map(|r| (r.true_x_m, r.true_y_m)));
        let points: Vec<(f64, f64)> = self
            .route
            .iter()
            .copied()
            .chain(runs)
            .chain(self.scene.obstacles.iter().flatten().copied())
            .chain(self.scene.magnets.iter().map(|(_, m)| (m.x_m, m.y_m)))
            .collect();
        let x = style::fit(points.iter().map(|p| p.0), 0.0);
        let y = style::fit(points.iter().map(|p| p.1), 0.0);
        ((x.0 - 0.3, x.1 + 0.3), (y.0 - 0.3, y.1 + 0.3))
    }
}

/// The plotting area's size on `area` with a y label area of `y_area` px.
fn plotting_px<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    y_area: u32,
) -> Result<(u32, u32), DrawingAreaErrorKind<DB::ErrorType>> {
    let probe = chart_with(
        area,
        &Axis::linear((0.0, 1.0), 5.0, ""),
        &Axis::linear((0.0, 1.0), 5.0, ""),
        y_area,
        false,
    )?;
    Ok(probe.plotting_area().dim_in_pixel())
}

/// The axes of the trajectory plot on `data`, at equal scales.
fn axes<DB: DrawingBackend>(
    data: &DrawingArea<DB, Shift>,
    extent: ((f64, f64), (f64, f64)),
) -> Result<(Axis, Axis, u32), DrawingAreaErrorKind<DB::ErrorType>> {
    let y_area = Axis::linear(extent.1, 8.0, "y (m)").label_area() + 8;
    let px = plotting_px(data, y_area)?;
    let (x, y) = equal_aspect(extent.0, extent.1, px);
    let ticks = |span: f64, px: u32| (px as f64 / 90.0).max(2.0).min(span / style::nice_step(span, 12.0));
    Ok((
        Axis::linear(x, ticks(x.1 - x.0, px.0), "x (m)"),
        Axis::linear(y, ticks(y.1 - y.0, px.1), "y (m)"),
        y_area,
    ))
}

impl Figure for TrajectoryFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let root = root.titled(self.title, ("sans-serif", 22))?;
        let entries = self.entries();
        let data = style::with_legend(&root, &entries, style::legend_width(&entries), 10)?;
        let (x, y, y_area) = axes(&data, self.extent())?;
        let mut chart = chart_with(&data, &x, &y, y_area, true)?;
        let per_px = (x.range.1 - x.range.0) / chart.plotting_area().dim_in_pixel().0.max(1) as f64;
        for outline in &self.scene.obstacles {
            chart.draw_series(std::iter::once(Polygon::new(outline.clone(), GREY.mix(0.5).filled())))?;
        }
        chart.draw_series(LineSeries::new(self.route.iter().copied(), BLACK.stroke_width(2)))?;
        for (i, s) in self.series.iter().enumerate() {
            let truth = decimate::path(s.rows.iter().map(|r| (r.true_x_m, r.true_y_m)), 0.5 * per_px);
            super::time::draw_line(&mut chart, truth, series_stroke(i))?;
            if self.series.len() == 1 {
                let estimate = decimate::path(s.rows.iter().map(|r| (r.est_x_m, r.est_y_m)), 0.5 * per_px);
                super::time::draw_line(&mut chart, estimate, Stroke::dashed(COLOURS[1], 2))?;
            }
        }
        let magnets = &self.scene.magnets;
        chart.draw_series(magnets.iter().map(|(_, m)| Circle::new((m.x_m, m.y_m), 5, MAGNET.filled())))?;
        chart.draw_series(magnets.iter().map(|(name, m)| {
            Text::new(name.clone(), (m.x_m + 3.0 * per_px, m.y_m - 6.0 * per_px), ("sans-serif", 15))
        }))?;
        let (start, goal) = (self.scene.route.start_pose(), self.scene.route.end_pose());
        chart.draw_series(std::iter::once(Circle::new((start.x_m, start.y_m), 7, START.filled())))?;
        chart.draw_series(std::iter::once(Circle::new((goal.x_m, goal.y_m), 8, GOAL.stroke_width(3))))?;
        Ok(())
    }
}

/// The outline of an obstacle, for the trajectory plot.
pub fn outline(o: &waymark_sim::world::Obstacle) -> Outline {
    match o.corners() {
        Some(corners) => corners.iter().map(|p| (p.x_m, p.y_m)).collect(),
        None => {
            let (c, r) = (o.centre(), o.bounding_radius_m());
            (0..48)
                .map(|k| k as f64 * std::f64::consts::TAU / 48.0)
                .map(|a| (c.x_m + r * a.cos(), c.y_m + r * a.sin()))
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equal_aspect_gives_both_axes_the_same_metres_per_pixel_and_holds_the_data() {
        let ((x0, x1), (y0, y1)) = equal_aspect((0.0, 10.0), (-1.0, 1.0), (800, 600));
        assert!(((x1 - x0) / 800.0 - (y1 - y0) / 600.0).abs() < 1e-12);
        assert!(x0 <= 0.0 && x1 >= 10.0 && y0 <= -1.0 && y1 >= 1.0);
        let ((x0, x1), (y0, y1)) = equal_aspect((0.0, 1.0), (0.0, 9.0), (800, 600));
        assert!(((x1 - x0) / 800.0 - (y1 - y0) / 600.0).abs() < 1e-12);
        assert_eq!((y0, y1), (0.0, 9.0));
    }

    #[test]
    fn the_drawn_plotting_area_has_equal_scales() {
        // The same layout the figure uses, on a real backend: metres per pixel equal on both axes.
        super::super::register_font();
        let mut svg = String::new();
        let root = SVGBackend::with_string(&mut svg, super::super::SIZE).into_drawing_area();
        let entries = [Entry::line("truth", series_stroke(0))];
        let data = style::with_legend(&root, &entries, style::legend_width(&entries), 10).expect("legend");
        let (x, y, y_area) = axes(&data, ((-0.5, 12.3), (-0.4, 2.1))).expect("axes");
        let chart = chart_with(&data, &x, &y, y_area, false).expect("chart");
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let (mx, my) = ((x.range.1 - x.range.0) / w as f64, (y.range.1 - y.range.0) / h as f64);
        assert!((mx / my - 1.0).abs() < 1e-9, "{mx} vs {my} m/px");
    }
}
