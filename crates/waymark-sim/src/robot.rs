//! The true robot: two motors with an acceleration limit and a first-order lag, wheels whose
//! true diameters differ from the nominal ones, random slip, and exact arc motion.
//!
//! Inputs: wheel ground-speed commands (m/s, on the nominal wheel: a motor controller turns them
//! into wheel rates ω = v/r_nominal). Each wheel's rate follows its command as
//! ω' = ω_c + (ω − ω_c)·e^(−Δt/τ), its change limited to a_max·Δt/r_nominal. A wheel turns by
//! Δφ = (ω + ω')Δt/2 and moves the ground by d = Δφ·r_true plus a slip
//! slip_std·√(d_ref·|d|)·g, g ~ N(0, 1) each tick: a random walk in distance, whose variance
//! per metre driven (slip_std²·d_ref) does not depend on the tick. slip_std is the ratio of the
//! slip over a travel of d_ref = [`SLIP_REFERENCE_TRAVEL_M`] (2 mm, one sample of the paper's
//! run: 0.2 m/s at 100 Hz, so that its figures keep their meaning).
//! The pose moves along the exact arc of the two travels ([`integrate_arc`]).

use crate::noise::{Source, Stream};
use waymark_core::geometry::Pose;
use waymark_core::kinematics::{body_motion, integrate_arc, WheelSpeeds};

/// The travel over which `slip_std` is the slip's ratio, m (module docs).
pub const SLIP_REFERENCE_TRAVEL_M: f64 = 0.002;

/// The motors' and wheels' truth.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorModel {
    pub wheel_base_m: f64,
    pub wheel_diameter_m: f64,
    /// True diameter = nominal × (1 + e), left and right.
    pub diameter_error: [f64; 2],
    pub slip_std: f64,
    pub max_wheel_accel_mps2: f64,
    pub motor_time_constant_s: f64,
}

/// The robot as it truly is.
#[derive(Clone, Debug)]
pub struct TrueRobot {
    model: MotorModel,
    pose: Pose,
    /// Wheel rates, rad/s.
    wheel_rate_radps: [f64; 2],
    /// Total wheel rotation since the start, rad (what the encoders count).
    wheel_angle_rad: [f64; 2],
    /// Ground speed and yaw rate over the last tick.
    v_mps: f64,
    omega_radps: f64,
    driven_m: f64,
    slip: [Stream; 2],
    /// A slip std that replaces the model's (a fault: a wet patch, a spill).
    slip_override: Option<f64>,
}

impl TrueRobot {
    pub fn new(model: MotorModel, pose: Pose, seed: u64) -> Self {
        Self {
            model,
            pose,
            wheel_rate_radps: [0.0; 2],
            wheel_angle_rad: [0.0; 2],
            v_mps: 0.0,
            omega_radps: 0.0,
            driven_m: 0.0,
            slip: [Stream::new(seed, Source::SlipLeft), Stream::new(seed, Source::SlipRight)],
            slip_override: None,
        }
    }

    pub fn pose(&self) -> Pose {
        self.pose
    }

    pub fn model(&self) -> &MotorModel {
        &self.model
    }

    /// Forward speed and yaw rate over the last tick.
    pub fn twist(&self) -> (f64, f64) {
        (self.v_mps, self.omega_radps)
    }

    pub fn wheel_angles_rad(&self) -> [f64; 2] {
        self.wheel_angle_rad
    }

    /// Distance the robot's centre has driven, m.
    pub fn driven_m(&self) -> f64 {
        self.driven_m
    }

    /// Sets a slip std that replaces the model's until cleared with `None`.
    pub fn set_slip_override(&mut self, slip_std: Option<f64>) {
        self.slip_override = slip_std;
    }

    /// Advances the robot by `dt_s` under the wheel command `command`.
    pub fn step(&mut self, command: WheelSpeeds, dt_s: f64) {
        let m = self.model;
        let slip_std = self.slip_override.unwrap_or(m.slip_std);
        let nominal_radius = 0.5 * m.wheel_diameter_m;
        let decay = libm::exp(-dt_s / m.motor_time_constant_s);
        let max_change = m.max_wheel_accel_mps2 * dt_s / nominal_radius;
        let targets = [command.left_mps / nominal_radius, command.right_mps / nominal_radius];
        let mut travel = [0.0; 2];
        for wheel in 0..2 {
            let rate = self.wheel_rate_radps[wheel];
            let lagged = targets[wheel] + (rate - targets[wheel]) * decay;
            let next = rate + (lagged - rate).clamp(-max_change, max_change);
            let turned = 0.5 * (rate + next) * dt_s;
            self.wheel_rate_radps[wheel] = next;
            self.wheel_angle_rad[wheel] += turned;
            let true_radius = nominal_radius * (1.0 + m.diameter_error[wheel]);
            let rolled = turned * true_radius;
            let slip_m = libm::sqrt(SLIP_REFERENCE_TRAVEL_M * libm::fabs(rolled));
            travel[wheel] = rolled + slip_m * self.slip[wheel].gaussian(slip_std);
        }
        let (ds, dtheta) = body_motion(m.wheel_base_m, travel[0], travel[1]);
        self.pose = integrate_arc(self.pose, ds, dtheta);
        self.v_mps = ds / dt_s;
        self.omega_radps = dtheta / dt_s;
        self.driven_m += libm::fabs(ds);
    }

    /// Stops the wheels at once (the bumper's emergency stop).
    pub fn halt(&mut self) {
        self.wheel_rate_radps = [0.0; 2];
        self.v_mps = 0.0;
        self.omega_radps = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model(error: [f64; 2]) -> MotorModel {
        MotorModel {
            wheel_base_m: 0.47,
            wheel_diameter_m: 0.15,
            diameter_error: error,
            slip_std: 0.0,
            max_wheel_accel_mps2: 1.0,
            motor_time_constant_s: 0.05,
        }
    }

    #[test]
    fn lag_reaches_command_with_time_constant() {
        let mut robot = TrueRobot::new(model([0.0; 2]), Pose::default(), 1);
        let cmd = WheelSpeeds { left_mps: 0.02, right_mps: 0.02 };
        // 0.02 m/s is reached well inside the 1 m/s² limit: pure lag, 1 − e^(−t/τ) after t.
        for _ in 0..5 {
            robot.step(cmd, 0.01);
        }
        let expected = 0.02 * (1.0 - (-0.05f64 / 0.05).exp());
        let rate = robot.wheel_rate_radps[0] * 0.075;
        assert!((rate - expected).abs() < 1e-12, "{rate} vs {expected}");
    }

    #[test]
    fn acceleration_limit_holds() {
        let mut robot = TrueRobot::new(model([0.0; 2]), Pose::default(), 1);
        robot.step(WheelSpeeds { left_mps: 1.0, right_mps: 1.0 }, 0.01);
        assert!((robot.wheel_rate_radps[0] * 0.075 - 0.01).abs() < 1e-12);
    }

    /// The spread of the x each of 500 seeds reaches after the same command over 2 s, with
    /// slip std s, against one with no slip.
    fn slip_spread(dt_s: f64, slip_std: f64) -> (f64, f64) {
        let cmd = WheelSpeeds { left_mps: 0.5, right_mps: 0.5 };
        let ticks = libm::round(2.0 / dt_s) as usize;
        let mut exact = TrueRobot::new(model([0.0; 2]), Pose::default(), 1);
        for _ in 0..ticks {
            exact.step(cmd, dt_s);
        }
        let mut sum_sq = 0.0;
        for seed in 0..500 {
            let mut robot = TrueRobot::new(MotorModel { slip_std, ..model([0.0; 2]) }, Pose::default(), seed);
            for _ in 0..ticks {
                robot.step(cmd, dt_s);
            }
            sum_sq += (robot.pose().x_m - exact.pose().x_m).powi(2);
        }
        (libm::sqrt(sum_sq / 500.0), exact.pose().x_m)
    }

    #[test]
    fn slip_is_a_random_walk_per_metre_whatever_the_tick() {
        // Each wheel's slip over a distance d has variance s²·d_ref·d; x is the mean of the two
        // wheels' travels, so its variance is half that: σ = s·√(d_ref·d/2).
        for dt_s in [0.01, 0.002] {
            let (spread, distance) = slip_spread(dt_s, 0.05);
            let expected = 0.05 * (SLIP_REFERENCE_TRAVEL_M * distance / 2.0).sqrt();
            // 500 samples: the std's estimate is within ±10 % of the truth with ≥ 99.9 % odds.
            assert!((spread / expected - 1.0).abs() < 0.1, "dt {dt_s}: {spread} vs {expected}");
        }
    }

    #[test]
    fn unequal_diameters_curve_a_straight_command() {
        // Right wheel 1 % larger: the robot curves left with curvature (Δr/r)·… by geometry:
        // travels l = s, r = 1.01 s  → dθ = 0.01 s / L.
        let mut robot = TrueRobot::new(model([0.0, 0.01]), Pose::default(), 1);
        for _ in 0..300 {
            robot.step(WheelSpeeds { left_mps: 0.2, right_mps: 0.2 }, 0.01);
        }
        let left_travel = robot.wheel_angles_rad()[0] * 0.075;
        let expected_heading = 0.01 * left_travel / 0.47;
        assert!((robot.pose().heading_rad - expected_heading).abs() < 1e-12);
    }
}
