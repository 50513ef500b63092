//! Where the robot truly starts: the route's start with an error drawn per seed, as a robot
//! placed by hand (or left by its last mission) is never exactly on it.
//!
//! Inputs: the nominal start pose (m, rad; world frame, REP-103), the placement's standard
//! deviations (position per axis along and across the start heading, m; heading, rad) and the
//! run's seed. Output: the true start pose, nominal + (along, lateral, heading) errors drawn
//! from independent normals of one stream of their own, so that no other noise source moves.
//! With both deviations 0 the start is the nominal one exactly.
//!
//! Why it matters beyond the placement itself: a Hall bar sampling at a fixed rate crosses the
//! magnets at a sampling phase set by where the robot started, and a robot keeping its speed
//! over evenly spaced magnets keeps that phase at every magnet. Seeds that all start on the
//! nominal pose share one phase; an along-track error of a few millimetres samples it.

use crate::noise::{Source, Stream};
use waymark_core::geometry::Pose;

/// The placement's error (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Placement {
    /// σ of the start position along and across the start heading, m.
    pub position_std_m: f64,
    /// σ of the start heading, rad.
    pub heading_std_rad: f64,
}

impl Placement {
    /// The true start for `seed` (module docs).
    pub fn start(&self, nominal: Pose, seed: u64) -> Pose {
        let mut stream = Stream::new(seed, Source::Placement);
        let along_m = stream.gaussian(self.position_std_m);
        let lateral_m = stream.gaussian(self.position_std_m);
        let heading_rad = stream.gaussian(self.heading_std_rad);
        let (sin, cos) = libm::sincos(nominal.heading_rad);
        Pose::new(
            nominal.x_m + along_m * cos - lateral_m * sin,
            nominal.y_m + along_m * sin + lateral_m * cos,
            waymark_core::angle::wrap_angle(nominal.heading_rad + heading_rad),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_error_is_the_nominal_start_exactly() {
        let nominal = Pose::new(1.0, -2.0, 0.7);
        assert_eq!(Placement::default().start(nominal, 42), nominal);
    }

    #[test]
    fn the_errors_have_their_deviations_in_the_start_heading_frame_and_repeat_per_seed() {
        let placement = Placement { position_std_m: 0.003, heading_std_rad: 0.002 };
        // Facing +y: an along-track error moves y, a lateral one −x.
        let nominal = Pose::new(0.0, 0.0, core::f64::consts::FRAC_PI_2);
        let n = 20_000u64;
        let (mut sx, mut sy, mut sh, mut sxy) = (0.0, 0.0, 0.0, 0.0);
        for seed in 0..n {
            let p = placement.start(nominal, seed);
            sx += p.x_m * p.x_m;
            sy += p.y_m * p.y_m;
            sxy += p.x_m * p.y_m;
            sh += (p.heading_rad - nominal.heading_rad).powi(2);
        }
        let sd = |s: f64| (s / n as f64).sqrt();
        // Sample deviations within 3 % (20,000 draws: their own σ is 0.5 %); no correlation.
        assert!((sd(sx) / 0.003 - 1.0).abs() < 0.03, "{}", sd(sx));
        assert!((sd(sy) / 0.003 - 1.0).abs() < 0.03, "{}", sd(sy));
        assert!((sd(sh) / 0.002 - 1.0).abs() < 0.03, "{}", sd(sh));
        assert!((sxy / n as f64).abs() < 0.03 * 0.003 * 0.003);
        assert_eq!(placement.start(nominal, 7), placement.start(nominal, 7));
        assert_ne!(placement.start(nominal, 7), placement.start(nominal, 8));
    }
}
