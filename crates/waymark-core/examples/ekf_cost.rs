//! A fixed amount of filter work for instruction counting: N × (one predict with the gyro's
//! heading + one 2-D Hall update), the same work as the `ekf` criterion bench. On a shared
//! machine whose wall-clock figures move by ±30 %, `valgrind --tool=callgrind
//! target/release/examples/ekf_cost 100000` compares two versions exactly
//! (`docs/performance.md`).

use nalgebra::{Matrix2, Vector2};
use waymark_core::ekf::{Ekf, HeadingSource, ProcessNoise};
use waymark_core::geometry::Pose;
fn main() {
    let noise = ProcessNoise {
        wheel_travel_std_per_sqrt_m: 5e-4,
        gyro_noise_density_radps_per_sqrt_hz: 1.7e-4,
        gyro_bias_walk_radps_per_sqrt_s: 8.7e-5,
        wheel_scale_walk_per_sqrt_m: 1e-4,
    };
    let h = waymark_core::ekf::pose_jacobian([[-1.0, 0.0, 0.0], [0.0, -1.0, -0.0]]);
    let r = Matrix2::from_diagonal(&Vector2::new(9e-6, 9e-6));
    let mut filter = Ekf::new(Pose::new(0.0, 0.0, 0.1), 0.005, 0.01, 0.001, 0.01);
    let n: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(100000);
    for _ in 0..n {
        let heading = HeadingSource::Gyro { mean_rate_radps: std::hint::black_box(0.01) };
        filter.predict(
            &noise,
            0.47,
            std::hint::black_box(0.002),
            std::hint::black_box(0.0021),
            heading,
            0.01,
        );
        let _ = std::hint::black_box(filter.update(
            &std::hint::black_box(Vector2::new(1e-4, -2e-4)),
            &h,
            &r,
            1e9,
        ));
    }
    println!("{:?}", filter.pose());
}
