//! The filter's NEES over time, averaged over seeds, with the 95 % band of a consistent filter
//! (docs/estimation.md's figure).
//!
//! `cargo run --release -p waymark --example nees_plot -- SCENARIO [SEEDS] [OUT_STEM]`
//! (defaults: 20 seeds, `out/nees`): writes `OUT_STEM.svg` and `.png`.
//!
//! Per tick, over the N seeds still running: the mean position NEES (2 degrees of freedom, the
//! full 2×2 covariance) and heading NEES (1). For a consistent filter, N times the mean is χ²
//! with 2N (or N) degrees of freedom, so the mean lies within [χ²(0.025), χ²(0.975)]/N 95 % of
//! the time; the quantiles by Wilson and Hilferty's approximation (1931).

use plotters::prelude::*;
use std::collections::BTreeMap;
use waymark::consistency::nees_2d;
use waymark::plots::axis::{chart_with, Axis};
use waymark::plots::style::{self, series_stroke, Entry, Stroke};
use waymark::RunOptions;

/// χ²_k quantile at the standard normal quantile z (Wilson-Hilferty).
fn chi2_quantile(k: f64, z: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    k * (1.0 - a + z * a.sqrt()).powi(3)
}

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let scenario =
        args.next().ok_or_else(|| anyhow::anyhow!("usage: nees_plot SCENARIO [SEEDS] [OUT_STEM]"))?;
    let seeds: u64 = args.next().map(|s| s.parse()).transpose()?.unwrap_or(20);
    let stem = args.next().unwrap_or_else(|| "out/nees".into());
    let base = waymark::load_file(std::path::Path::new(&scenario), &[])?;
    // t_us -> (sum of position NEES, sum of heading NEES, runs)
    let mut sums: BTreeMap<u64, (f64, f64, u32)> = BTreeMap::new();
    for seed in 1..=seeds {
        let mut prepared = base.clone();
        prepared.scenario.seed = seed;
        let out = waymark::run(&prepared, RunOptions { trajectory: true, ..RunOptions::default() });
        for r in &out.trajectory {
            let cov_xx = r.est_x_std_m * r.est_x_std_m;
            let cov_yy = r.est_y_std_m * r.est_y_std_m;
            let e = (r.est_x_m - r.true_x_m, r.est_y_m - r.true_y_m);
            let (Some(p), true) = (nees_2d(e, cov_xx, r.est_xy_cov_m2, cov_yy), r.est_heading_std_rad > 0.0)
            else {
                continue;
            };
            let eh = waymark_core::angle::angle_diff(r.est_heading_rad, r.true_heading_rad);
            let slot = sums.entry(r.t_us).or_default();
            slot.0 += p;
            slot.1 += (eh / r.est_heading_std_rad).powi(2);
            slot.2 += 1;
        }
    }
    let n = seeds as f64;
    let band = |dof: f64| (chi2_quantile(dof * n, -1.96) / n, chi2_quantile(dof * n, 1.96) / n);
    let points = |k: usize| -> Vec<(f64, f64)> {
        let m4 = sums
            .iter()
            .filter(|(_, s)| s.2 as u64 == seeds)
            .map(|(t, s)| (*t as f64 * 1e-6, if k == 0 { s.0 } else { s.1 } / s.2 as f64))
            .collect::<Vec<_>>();
        let range = (m4.first().map_or(0.0, |p| p.0), m4.last().map_or(1.0, |p| p.0));
        waymark::plots::decimate::m4(&m4, range, 900)
    };
    let title = format!(
        "{}: NEES over time, mean of {seeds} seeds, 95 % band of a consistent filter",
        base.scenario.name
    );
    let mut svg = String::new();
    {
        waymark::plots::register_font();
        let root = SVGBackend::with_string(&mut svg, waymark::plots::SIZE).into_drawing_area();
        root.fill(&WHITE)?;
        let root = root.titled(&title, ("sans-serif", 20))?;
        let band_stroke = Stroke::dashed(RGBColor(90, 90, 90), 1);
        let entries = [Entry::line("mean NEES", series_stroke(0)), Entry::line("95 % band", band_stroke)];
        let width = style::legend_width(&entries);
        for (k, (area, (name, dof))) in root
            .split_evenly((2, 1))
            .iter()
            .zip([("position NEES (2 dof)", 2.0), ("heading NEES (1 dof)", 1.0)])
            .enumerate()
        {
            let data = style::with_legend(area, &entries, width, 6)?;
            let curve = points(k);
            let (lo, hi) = band(dof);
            let top = curve.iter().map(|p| p.1).fold(hi, f64::max) * 1.05;
            let x = Axis::linear(
                (curve.first().map_or(0.0, |p| p.0), curve.last().map_or(1.0, |p| p.0)),
                10.0,
                "t (s)",
            );
            let y = Axis::linear((0.0, top), 5.0, name);
            let mut chart = chart_with(&data, &x, &y, y.label_area(), true)?;
            let dashed = ShapeStyle::from(band_stroke.colour).stroke_width(1);
            for level in [lo, hi] {
                chart.draw_series(DashedLineSeries::new(
                    [(x.range.0, level), (x.range.1, level)],
                    7,
                    5,
                    dashed,
                ))?;
            }
            chart.draw_series(LineSeries::new(
                curve,
                ShapeStyle::from(series_stroke(0).colour).stroke_width(2),
            ))?;
        }
        root.present()?;
    }
    if let Some(dir) = std::path::Path::new(&stem).parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(format!("{stem}.svg"), &svg)?;
    std::fs::write(
        format!("{stem}.png"),
        waymark::plots::render::png(&svg, 1.0).map_err(anyhow::Error::msg)?,
    )?;
    println!(
        "wrote {stem}.svg and .png: position band {:.2}-{:.2}, heading band {:.2}-{:.2}",
        band(2.0).0,
        band(2.0).1,
        band(1.0).0,
        band(1.0).1
    );
    Ok(())
}
