//! Budgets (issue #2): one EKF predict + update ≤ 150 ns; one tracker step.

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nalgebra::{Matrix2, Vector2};
use waymark_core::ekf::{Ekf, HeadingSource, ProcessNoise};
use waymark_core::geometry::Pose;
use waymark_core::kinematics::Twist;
use waymark_core::tracker::{track, TrackerGains};

const NOISE: ProcessNoise = ProcessNoise {
    wheel_travel_std_per_sqrt_m: 5e-4,
    gyro_noise_density_radps_per_sqrt_hz: 1.7e-4,
    gyro_bias_walk_radps_per_sqrt_s: 8.7e-5,
    wheel_scale_walk_per_sqrt_m: 1e-4,
};

/// One prediction with the gyro's heading, as the navigator makes it every 10 ms.
fn predict(filter: &mut Ekf) -> bool {
    let heading = HeadingSource::Gyro { mean_rate_radps: black_box(0.01) };
    filter.predict(&NOISE, 0.47, black_box(0.002), black_box(0.0021), heading, 0.01)
}

fn ekf(c: &mut Criterion) {
    let h = waymark_core::ekf::pose_jacobian([[-1.0, 0.0, 0.0], [0.0, -1.0, -0.0]]);
    let r = Matrix2::from_diagonal(&Vector2::new(9e-6, 9e-6));
    c.bench_function("ekf predict (gyro) + 2-D update", |b| {
        let mut filter = Ekf::new(Pose::new(0.0, 0.0, 0.1), 0.005, 0.01, 0.001, 0.01);
        b.iter(|| {
            predict(&mut filter);
            let _ = black_box(filter.update(&black_box(Vector2::new(1e-4, -2e-4)), &h, &r, 1e9));
        })
    });
    c.bench_function("ekf predict (gyro)", |b| {
        let mut filter = Ekf::new(Pose::new(0.0, 0.0, 0.1), 0.005, 0.01, 0.001, 0.01);
        b.iter(|| predict(&mut filter))
    });
}

fn tracker(c: &mut Criterion) {
    let gains = TrackerGains { k1_per_s: 1.0, k2_per_m2: 25.0, k3_per_s: 3.0 };
    c.bench_function("tracker step (Eq. 20)", |b| {
        b.iter(|| {
            track(
                &gains,
                black_box(Pose::new(1.0, 0.01, 0.02)),
                black_box(Pose::new(1.01, 0.0, 0.0)),
                black_box(Twist { v_mps: 0.2, omega_radps: 0.0 }),
            )
        })
    });
}

/// The paper's VFH+ parameters (81 × 81 grid, 33 × 33 window, 72 sectors) on the grid
/// recorded from the paper-obstacles run while the robot passes the box.
fn vfh(c: &mut Criterion) {
    use waymark_core::geometry::Point;
    use waymark_core::vfh::{Vfh, VfhConfig};
    let fixture = include_str!("fixtures/paper-obstacles-grid.txt");
    let mut lines = fixture.lines();
    let header: Vec<f64> =
        lines.next().unwrap_or_default().split_whitespace().filter_map(|v| v.parse().ok()).collect();
    let pose = Pose::new(header[0], header[1], header[2]);
    // The paper's parameters are the defaults (core's one table).
    let config = VfhConfig::default();
    let mut vfh = Vfh::new(config, Point::new(pose.x_m, pose.y_m));
    for line in lines {
        let v: Vec<i32> = line.split_whitespace().filter_map(|v| v.parse().ok()).collect();
        vfh.grid_mut().set((v[0], v[1]), v[2] as u8);
    }
    c.bench_function("vfh+ cycle (81x81 grid, 33x33 window, 72 sectors, recorded grid)", |b| {
        b.iter(|| vfh.cycle(black_box(pose), black_box(header[3]), black_box(0.3)))
    });
}

/// One A* call of the local planner on an 81 × 81 window with a wall across the way, open only
/// far to one side (the search expands most of the window), and one where no way exists.
fn planner(c: &mut Criterion) {
    use waymark_core::geometry::Point;
    use waymark_core::navigator::avoidance::planner::{Inflation, Planner};
    use waymark_core::vfh::grid::HistogramGrid;
    let from = Point::new(0.05, 0.05);
    let mut grid = HistogramGrid::new(81, 0.1, from);
    // A wall 1 m ahead from y = −4 to 3.4 m: the only way round is 3.5 m to the left.
    for j in -40..=34 {
        grid.set((10, j), 15);
    }
    let inflation = Inflation { certainty: 3, hard_m: 0.37, soft_m: 0.47 };
    let goals: Vec<(Point, u16)> = (0..=10).map(|i| (Point::new(2.05 + 0.1 * i as f64, 0.05), 0)).collect();
    let mut planner = Planner::new();
    c.bench_function("planner A* (81x81 window, wall with a far gap, 11 goals)", |b| {
        b.iter(|| {
            planner.plan(black_box(&grid), &inflation, black_box(from), goals.iter().copied()).is_some()
        })
    });
    // Closed all round: the search exhausts every reachable cell and fails.
    for j in -40..=40 {
        for cell in [(10, j), (-10, j), (j, 10), (j, -10)] {
            grid.set(cell, 15);
        }
    }
    c.bench_function("planner A* (81x81 window, boxed in: no way, exhaustive)", |b| {
        b.iter(|| {
            planner.plan(black_box(&grid), &inflation, black_box(from), goals.iter().copied()).is_some()
        })
    });
}

criterion_group!(benches, ekf, tracker, vfh, planner);
criterion_main!(benches);
