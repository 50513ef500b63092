//! Plots of runs as PNG and SVG, drawn with `plotters` (pure-Rust text from the bundled DejaVu
//! Sans, so no system font is needed): the paper's Figs. 11-14 for one run, and overlays of
//! several runs for `compare`.

use crate::record::TrajectoryRow;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;
use waymark_core::angle::rad_to_deg;
use waymark_core::geometry::Point;
use waymark_core::route::Route;

const FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
const SIZE: (u32, u32) = (1000, 750);

/// A plot that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {file}: {message}")]
pub struct PlotError {
    pub file: String,
    pub message: String,
}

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

/// Registers the bundled font with plotters (done by every plot; call it before drawing your own).
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

const PALETTE: [RGBColor; 4] =
    [RGBColor(200, 30, 30), RGBColor(30, 110, 200), RGBColor(20, 150, 60), RGBColor(200, 120, 0)];

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// A figure that can be drawn on any backend.
trait Figure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB>;
}

/// The files a plot wrote.
pub type Written = Vec<PathBuf>;

/// Writes `stem.png` and `stem.svg` in `dir`, each whole: drawn to a temporary file and
/// renamed into place (so that a symlink there is replaced, never followed).
fn both(dir: &Path, stem: &str, figure: &impl Figure) -> Result<Written, PlotError> {
    register_font();
    let png = dir.join(format!("{stem}.png"));
    let png_partial = dir.join(format!(".{stem}.partial.png"));
    let fail = |file: &Path, message: String| PlotError { file: file.display().to_string(), message };
    render(BitMapBackend::new(&png_partial, SIZE).into_drawing_area(), figure).map_err(|m| fail(&png, m))?;
    std::fs::rename(&png_partial, &png).map_err(|e| fail(&png, e.to_string()))?;
    let svg = dir.join(format!("{stem}.svg"));
    let svg_partial = dir.join(format!(".{stem}.partial.svg"));
    render(SVGBackend::new(&svg_partial, SIZE).into_drawing_area(), figure).map_err(|m| fail(&svg, m))?;
    std::fs::rename(&svg_partial, &svg).map_err(|e| fail(&svg, e.to_string()))?;
    Ok(vec![png, svg])
}

fn render<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, figure: &impl Figure) -> Result<(), String> {
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    figure.draw(&root).map_err(|e| e.to_string())?;
    root.present().map_err(|e| e.to_string())
}

fn bounds(points: impl Iterator<Item = (f64, f64)>, margin: f64) -> ((f64, f64), (f64, f64)) {
    let (mut x0, mut x1, mut y0, mut y1) =
        (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in points.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return ((-1.0, 1.0), (-1.0, 1.0));
    }
    ((x0 - margin, x1 + margin), (y0 - margin, y1 + margin))
}

struct TrajectoryFigure<'a> {
    title: &'a str,
    scene: &'a Scene<'a>,
    series: &'a [Series<'a>],
    route: Vec<(f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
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
    let n = 400;
    let route: Vec<(f64, f64)> = (0..=n)
        .map(|i| scene.route.pose_at(scene.route.length_m() * i as f64 / n as f64))
        .map(|p| (p.x_m, p.y_m))
        .collect();
    let all = route
        .iter()
        .copied()
        .chain(series.iter().flat_map(|s| s.rows.iter().map(|r| (r.true_x_m, r.true_y_m))));
    let ((x0, x1), (y0, y1)) = bounds(all.chain(scene.obstacles.iter().flatten().copied()), 0.3);
    // Equal scales on both axes.
    let span = (x1 - x0).max((y1 - y0) * SIZE.0 as f64 / SIZE.1 as f64);
    let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
    let (hx, hy) = (0.5 * span, 0.5 * span * SIZE.1 as f64 / SIZE.0 as f64);
    let figure =
        TrajectoryFigure { title, scene, series, route, x: (cx - hx, cx + hx), y: (cy - hy, cy + hy) };
    both(dir, stem, &figure)
}

impl Figure for TrajectoryFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let (scene, series) = (self.scene, self.series);
        let mut chart = ChartBuilder::on(root)
            .caption(self.title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(40)
            .y_label_area_size(55)
            .build_cartesian_2d(self.x.0..self.x.1, self.y.0..self.y.1)?;
        chart.configure_mesh().x_desc("x (m)").y_desc("y (m)").label_style(("sans-serif", 15)).draw()?;
        for outline in &scene.obstacles {
            chart.draw_series(std::iter::once(Polygon::new(
                outline.clone(),
                RGBColor(120, 120, 120).mix(0.6).filled(),
            )))?;
        }
        chart
            .draw_series(LineSeries::new(self.route.iter().copied(), BLACK.stroke_width(2)))?
            .label("reference")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
        for (i, s) in series.iter().enumerate() {
            let colour = PALETTE[i % PALETTE.len()];
            let label = if series.len() == 1 { "truth".to_string() } else { format!("{} (truth)", s.label) };
            chart
                .draw_series(LineSeries::new(
                    s.rows.iter().map(|r| (r.true_x_m, r.true_y_m)),
                    colour.stroke_width(2),
                ))?
                .label(label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
            if series.len() == 1 {
                let est = PALETTE[1];
                chart
                    .draw_series(LineSeries::new(
                        s.rows.iter().map(|r| (r.est_x_m, r.est_y_m)),
                        est.stroke_width(1),
                    ))?
                    .label("estimate")
                    .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], est.stroke_width(1)));
            }
        }
        chart.draw_series(
            scene.magnets.iter().map(|(_, m)| Circle::new((m.x_m, m.y_m), 5, PALETTE[3].filled())),
        )?;
        chart.draw_series(
            scene
                .magnets
                .iter()
                .map(|(name, m)| Text::new(name.clone(), (m.x_m + 0.05, m.y_m - 0.05), ("sans-serif", 16))),
        )?;
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .draw()?;
        Ok(())
    }
}

/// A labelled curve of a time plot: (t, value) points.
type Curve = (String, Vec<(f64, f64)>);

struct PanelsFigure<'a> {
    title: &'a str,
    panels: &'a [(&'a str, Vec<Curve>)],
}

fn time_panels(
    dir: &Path,
    stem: &str,
    title: &str,
    panels: &[(&str, Vec<Curve>)],
) -> Result<Written, PlotError> {
    both(dir, stem, &PanelsFigure { title, panels })
}

impl Figure for PanelsFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let root = root.titled(self.title, ("sans-serif", 24))?;
        let areas = root.split_evenly((self.panels.len(), 1));
        for (area, (y_desc, curves)) in areas.iter().zip(self.panels) {
            let ((t0, t1), (y0, y1)) = bounds(curves.iter().flat_map(|(_, c)| c.iter().copied()), 0.0);
            let pad = ((y1 - y0) * 0.08).max(1e-4);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(35)
                .y_label_area_size(70)
                .build_cartesian_2d(t0..t1.max(t0 + 1e-3), (y0 - pad)..(y1 + pad))?;
            chart.configure_mesh().x_desc("t (s)").y_desc(*y_desc).label_style(("sans-serif", 14)).draw()?;
            labelled_lines(&mut chart, curves)?;
        }
        Ok(())
    }
}

/// One line a curve, in the palette's colours, with a legend.
fn labelled_lines<'a, DB, X, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
    curves: &[Curve],
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for (i, (label, curve)) in curves.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        chart
            .draw_series(LineSeries::new(curve.iter().copied(), colour.stroke_width(2)))?
            .label(label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
}

fn curve(rows: &[TrajectoryRow], f: impl Fn(&TrajectoryRow) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.t_s, f(r))).collect()
}

/// Position error of the truth against the reference, m.
fn tracking_error(r: &TrajectoryRow) -> f64 {
    (r.true_x_m - r.ref_x_m).hypot(r.true_y_m - r.ref_y_m)
}

/// Figs. 12-14 of one run: X and Y deviation, v and ω, position error over time.
pub fn time_plots(dir: &Path, title: &str, rows: &[TrajectoryRow]) -> Result<Written, PlotError> {
    let mut written = time_panels(
        dir,
        "deviation",
        &format!("{title}: deviation from the reference (Fig. 12)"),
        &[
            (
                "x − x_ref (m)",
                vec![
                    ("truth".into(), curve(rows, |r| r.true_x_m - r.ref_x_m)),
                    ("estimate".into(), curve(rows, |r| r.est_x_m - r.ref_x_m)),
                ],
            ),
            (
                "y − y_ref (m)",
                vec![
                    ("truth".into(), curve(rows, |r| r.true_y_m - r.ref_y_m)),
                    ("estimate".into(), curve(rows, |r| r.est_y_m - r.ref_y_m)),
                ],
            ),
        ],
    )?;
    written.extend(time_panels(
        dir,
        "velocity",
        &format!("{title}: linear and angular velocity (Fig. 13)"),
        &[
            (
                "v (m/s)",
                vec![
                    ("reference".into(), curve(rows, |r| r.ref_v_mps)),
                    ("command".into(), curve(rows, |r| r.cmd_v_mps)),
                    ("truth".into(), curve(rows, |r| r.true_v_mps)),
                ],
            ),
            (
                "ω (deg/s)",
                vec![
                    ("reference".into(), curve(rows, |r| rad_to_deg(r.ref_omega_radps))),
                    ("command".into(), curve(rows, |r| rad_to_deg(r.cmd_omega_radps))),
                    ("truth".into(), curve(rows, |r| rad_to_deg(r.true_omega_radps))),
                ],
            ),
        ],
    )?);
    written.extend(time_panels(
        dir,
        "error",
        &format!("{title}: position error over time (Fig. 14)"),
        &[
            ("|truth − reference| (m)", vec![("tracking".into(), curve(rows, tracking_error))]),
            ("|estimate − truth| (m)", vec![("estimation".into(), curve(rows, |r| r.estimation_error_m))]),
        ],
    )?);
    Ok(written)
}

/// The error plot of `compare`: each run's tracking and estimation error over time.
pub fn compare_errors(dir: &Path, title: &str, series: &[Series]) -> Result<Written, PlotError> {
    let tracking = series.iter().map(|s| (s.label.to_string(), curve(s.rows, tracking_error))).collect();
    let estimation =
        series.iter().map(|s| (s.label.to_string(), curve(s.rows, |r| r.estimation_error_m))).collect();
    time_panels(
        dir,
        "compare_error",
        &format!("{title}: position error by estimator"),
        &[("|truth − reference| (m)", tracking), ("|estimate − truth| (m)", estimation)],
    )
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

struct HistogramFigure<'a> {
    title: String,
    snapshot: &'a crate::HistogramSnapshot,
}

/// The paper's Fig. 9: primary, binary and masked polar histograms with the chosen direction.
pub fn histograms(dir: &Path, snapshot: &crate::HistogramSnapshot) -> Result<Written, PlotError> {
    let state = if snapshot.avoiding { "avoiding" } else { "following the route" };
    let title = format!("VFH+ histograms at t = {:.2} s ({state})", snapshot.t_s);
    both(dir, "histograms", &HistogramFigure { title, snapshot })
}

impl Figure for HistogramFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let s = self.snapshot;
        let root = root.titled(&self.title, ("sans-serif", 24))?;
        let areas = root.split_evenly((3, 1));
        let top = s.primary.iter().copied().fold(s.threshold_high * 1.2, f64::max);
        let as_value = |b: &bool| if *b { 1.0 } else { 0.0 };
        let panels: [(&str, Vec<f64>, f64); 3] = [
            ("primary H^p", s.primary.clone(), top),
            ("binary H^b", s.binary.iter().map(as_value).collect(), 1.2),
            ("masked H^m", s.masked.iter().map(as_value).collect(), 1.2),
        ];
        for (area, (name, values, y_max)) in areas.iter().zip(panels) {
            let mut chart = ChartBuilder::on(area)
                .margin(10)
                .x_label_area_size(35)
                .y_label_area_size(70)
                .build_cartesian_2d(0.0..360.0, 0.0..y_max)?;
            chart
                .configure_mesh()
                .x_desc("direction (deg, world frame)")
                .y_desc(name)
                .label_style(("sans-serif", 14))
                .draw()?;
            chart.draw_series(values.iter().enumerate().map(|(k, v)| {
                let x0 = k as f64 * s.sector_deg;
                Rectangle::new([(x0, 0.0), (x0 + s.sector_deg * 0.9, *v)], PALETTE[1].mix(0.7).filled())
            }))?;
            if name.starts_with("primary") {
                for (t, label) in [(s.threshold_low, "τ_low"), (s.threshold_high, "τ_high")] {
                    chart
                        .draw_series(LineSeries::new([(0.0, t), (360.0, t)], PALETTE[3].stroke_width(2)))?
                        .label(label)
                        .legend(|(x, y)| {
                            PathElement::new(vec![(x, y), (x + 20, y)], PALETTE[3].stroke_width(2))
                        });
                }
            }
            let wrap = |d: f64| d.rem_euclid(360.0);
            chart
                .draw_series(LineSeries::new(
                    [(wrap(s.heading_deg), 0.0), (wrap(s.heading_deg), y_max)],
                    BLACK.stroke_width(2),
                ))?
                .label("heading")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(2)));
            if let Some(chosen) = s.chosen_deg {
                chart
                    .draw_series(LineSeries::new(
                        [(wrap(chosen), 0.0), (wrap(chosen), y_max)],
                        PALETTE[0].stroke_width(3),
                    ))?
                    .label("chosen direction")
                    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PALETTE[0].stroke_width(3)));
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()?;
        }
        Ok(())
    }
}

/// The distributions of a sweep: the empirical CDF of the final error and of the cross-track
/// RMSE, one curve per combination (the paper's three configurations side by side).
pub fn sweep_distributions(
    dir: &Path,
    name: &str,
    curves: &[(String, &[f64], &[f64])],
) -> Result<Written, PlotError> {
    // At most 2000 points a curve (the empirical CDF at evenly spaced ranks, the last kept), so
    // that a sweep of a million runs plots in what a thousand take.
    let cdf = |values: &[f64]| -> Vec<(f64, f64)> {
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
    };
    let finals = curves.iter().map(|(label, f, _)| (label.clone(), cdf(f))).collect();
    let cross = curves.iter().map(|(label, _, c)| (label.clone(), cdf(c))).collect();
    both(
        dir,
        "distribution",
        &CdfFigure {
            title: format!("{name}: distribution over runs"),
            panels: vec![("final position error (m)", finals), ("cross-track RMSE (m)", cross)],
        },
    )
}

struct CdfFigure {
    title: String,
    panels: Vec<(&'static str, Vec<Curve>)>,
}

impl Figure for CdfFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> DrawResult<DB> {
        let root = root.titled(&self.title, ("sans-serif", 24))?;
        let areas = root.split_evenly((self.panels.len(), 1));
        for (area, (x_desc, curves)) in areas.iter().zip(&self.panels) {
            let ((x0, x1), _) = bounds(curves.iter().flat_map(|(_, c)| c.iter().copied()), 0.0);
            let x0 = x0.max(1e-5);
            let x1 = x1.max(x0 * 10.0);
            let mut chart = ChartBuilder::on(area)
                .margin(12)
                .x_label_area_size(35)
                .y_label_area_size(60)
                .build_cartesian_2d((x0..x1).log_scale(), 0.0..1.0)?;
            chart
                .configure_mesh()
                .x_desc(*x_desc)
                .y_desc("fraction of runs ≤")
                .label_style(("sans-serif", 14))
                .draw()?;
            let clamped: Vec<Curve> = curves
                .iter()
                .map(|(l, c)| (l.clone(), c.iter().map(|&(x, y)| (x.max(x0), y)).collect()))
                .collect();
            labelled_lines(&mut chart, &clamped)?;
        }
        Ok(())
    }
}
