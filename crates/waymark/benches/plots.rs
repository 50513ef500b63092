//! The cost of plotting a long run: one hour at dt_s = 0.01 (360,001 rows) streamed through the
//! plots' decimation (what `waymark run` keeps as it goes) and drawn as the four run plots, SVG
//! and PNG. Budget (issue #12): under 5 s.

use criterion::{criterion_group, criterion_main, Criterion};
use std::time::Duration;
use waymark::plots::decimate::RowKeeper;
use waymark::plots::marks::Timeline;
use waymark::plots::{self, Scene, Series};
use waymark::record::TrajectoryRow;
use waymark_core::geometry::Pose;
use waymark_core::route::{Route, SegmentSpec};

const ROWS: u64 = 360_001;
const DT_US: u64 = 10_000;

/// A row of a robot going round a 10 m square of 0.5 m arcs at 0.5 m/s, with small wiggles.
fn row(k: u64) -> TrajectoryRow {
    let t = k as f64 * 1e-2;
    let wiggle = 0.003 * (t * 1.7).sin();
    let (x, y) = ((t * 0.05).cos() * 5.0, (t * 0.05).sin() * 5.0);
    TrajectoryRow {
        t_s: t,
        t_us: k * DT_US,
        mode: if (t as u64 / 300) % 5 == 4 { "avoiding_steering" } else { "tracking" },
        true_x_m: x + wiggle,
        true_y_m: y,
        est_x_m: x + 0.5 * wiggle,
        est_y_m: y + 0.001,
        ref_x_m: x,
        ref_y_m: y,
        route_x_m: x,
        route_y_m: y,
        ref_v_mps: 0.25,
        cmd_v_mps: 0.25 + wiggle,
        true_v_mps: 0.25 + 0.9 * wiggle,
        ref_omega_radps: 0.05,
        cmd_omega_radps: 0.05 + wiggle,
        true_omega_radps: 0.05,
        estimation_error_m: wiggle.abs(),
        cross_track_m: wiggle,
        ..Default::default()
    }
}

fn one_hour(c: &mut Criterion) {
    let route = Route::new(
        Pose::new(5.0, 0.0, std::f64::consts::FRAC_PI_2),
        &[SegmentSpec::Arc { radius_m: 5.0, turn_rad: 6.2 }],
    )
    .expect("a route");
    let scene = Scene { route: &route, magnets: Vec::new(), obstacles: Vec::new() };
    let dir = std::env::temp_dir().join(format!("waymark-bench-plots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a folder");
    let mut group = c.benchmark_group("plots");
    group.sample_size(10).measurement_time(Duration::from_secs(30));
    group.bench_function("one hour at dt 0.01: decimate 360k rows, draw 4 plots", |b| {
        b.iter(|| {
            let mut keeper = RowKeeper::new(&plots::PLOTTED, 2_000);
            let mut timeline = Timeline::default();
            let mut path_rows = Vec::new();
            for k in 0..ROWS {
                let r = row(k);
                keeper.push(&r);
                timeline.observe_row(&r);
                if k % 18 == 0 {
                    path_rows.push(r);
                }
            }
            let mut rows = keeper.finish();
            rows.extend(path_rows);
            rows.sort_by_key(|r| r.t_us);
            rows.dedup_by_key(|r| r.t_us);
            let timeline = timeline.finish();
            let series = [Series { label: "run", rows: &rows }];
            plots::trajectory(&dir, "trajectory", "one hour", &scene, &series).expect("drawn");
            plots::time_plots(&dir, "one hour", &rows, &timeline).expect("drawn");
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, one_hour);
criterion_main!(benches);
