//! From a checked [`Scenario`] to the configurations of core and simulator: degrees become
//! radians, the route and its profile are built, and the estimator gets only what it may know
//! (nominal geometry and its own noise model, never the simulator's error keys).

use super::{RouteSpec, Scenario};
use waymark_core::angle::deg_to_rad;
use waymark_core::ekf::ProcessNoise;
use waymark_core::geometry::{Point, Pose};
use waymark_core::hall::BarGeometry;
use waymark_core::kinematics::DiffDrive;
use waymark_core::navigator::{EstimatorConfig, EstimatorMode, NavigatorConfig};
use waymark_core::profile::{ProfileError, SpeedProfile};
use waymark_core::route::{Route, RouteError, SegmentSpec, MAX_SEGMENTS};
use waymark_core::tracker::TrackerGains;
use waymark_sim::hall_bar::HallBarModel;
use waymark_sim::imu::GyroModel;
use waymark_sim::MotorModel;

pub fn build_route(r: &RouteSpec) -> Result<Route, String> {
    let specs: Vec<SegmentSpec> = r
        .segments
        .iter()
        .map(|s| match (s.line_m, s.arc_radius_m, s.turn_deg) {
            (Some(length_m), _, _) => SegmentSpec::Line { length_m },
            (_, Some(radius_m), Some(turn)) => SegmentSpec::Arc {
                radius_m,
                turn_rad: deg_to_rad(turn),
            },
            _ => SegmentSpec::Line { length_m: 0.0 },
        })
        .collect();
    let start = Pose::new(r.start.x_m, r.start.y_m, deg_to_rad(r.start.heading_deg));
    Route::new(start, &specs).map_err(|e| match e {
        RouteError::NoSegments => "at least one segment".to_string(),
        RouteError::TooManySegments { count } => {
            format!("at most {MAX_SEGMENTS} segments, found {count}")
        }
        RouteError::BadSegment { index } => format!("segment {index} with a length or radius > 0"),
    })
}

pub fn build_profile(r: &RouteSpec, length_m: f64) -> Result<SpeedProfile, (&'static str, String)> {
    SpeedProfile::new(length_m, r.cruise_speed_mps, r.accel_mps2, r.decel_distance_m).map_err(|e| match e {
        ProfileError::NotPositive => ("route.cruise_speed_mps", "speeds, accelerations and distances > 0".to_string()),
        ProfileError::BrakingAboveAccel { braking_mps2, accel_mps2 } => (
            "route.decel_distance_m",
            format!(
                "a braking rate v²/(2·decel_distance_m) = {braking_mps2:.4} m/s² no greater than accel_mps2 = {accel_mps2}"
            ),
        ),
        ProfileError::TooShort { needed_m, length_m } => (
            "route.segments",
            format!("a route long enough to reach cruise speed before braking: needs {needed_m:.4} m, is {length_m:.4} m"),
        ),
    })
}

/// Everything a run needs, built from a scenario.
#[derive(Clone, Debug)]
pub struct Prepared {
    pub scenario: Scenario,
    pub mode: EstimatorMode,
    pub route: Route,
    pub profile: SpeedProfile,
    pub magnets: Vec<Point>,
    pub navigator: NavigatorConfig,
    pub motors: MotorModel,
    pub gyro: GyroModel,
    pub hall: HallBarModel,
    pub dt_us: u64,
}

impl Prepared {
    /// Builds a checked scenario (see [`super::load_str`]); errors only on an unchecked one.
    pub fn new(scenario: Scenario) -> Result<Self, String> {
        super::validate::validate(&scenario).map_err(|(k, e)| format!("`{k}`: {e}"))?;
        let route = build_route(&scenario.route)?;
        let profile = build_profile(&scenario.route, route.length_m()).map_err(|(_, e)| e)?;
        let s = &scenario;
        let mode = EstimatorMode::from_name(&s.estimator.mode).ok_or("unknown estimator mode")?;
        let e = &s.estimator;
        let travel_per_tick = core::f64::consts::PI * s.robot.wheel_diameter_m
            / s.sensors.encoders.ticks_per_rev as f64;
        let encoder_period_s = 1.0 / s.sensors.encoders.rate_hz;
        let estimator = EstimatorConfig {
            mode,
            process: ProcessNoise {
                wheel_travel_std_ratio: e.wheel_travel_std_ratio,
                wheel_travel_std_floor_m: travel_per_tick / 12f64.sqrt(),
                gyro_rate_std_radps: deg_to_rad(e.gyro_rate_std_dps),
                gyro_bias_walk_radps_per_sqrt_s: deg_to_rad(e.gyro_bias_walk_dps_per_sqrt_s),
            },
            initial_position_std_m: e.initial_position_std_m,
            initial_heading_std_rad: deg_to_rad(e.initial_heading_std_deg),
            initial_gyro_bias_std_radps: deg_to_rad(e.initial_gyro_bias_std_dps),
            hall_along_std_m: e.hall_along_std_m,
            hall_lateral_std_m: e.hall_lateral_std_m,
            heading_fix_std_floor_rad: deg_to_rad(e.heading_fix_std_floor_deg),
            magnet_gate_chi2: e.magnet_gate_chi2,
            heading_gate_chi2: e.heading_gate_chi2,
            heading_fix_max_turn_rad: deg_to_rad(e.heading_fix_max_turn_deg),
            zero_velocity_bias: e.zero_velocity_bias,
        };
        let h = &s.sensors.hall_bar;
        let navigator = NavigatorConfig {
            drive: DiffDrive {
                wheel_base_m: s.robot.wheel_base_m,
                max_wheel_speed_mps: s.robot.max_speed_mps,
                max_turn_rate_radps: deg_to_rad(s.robot.max_turn_rate_dps),
            },
            wheel_diameter_m: s.robot.wheel_diameter_m,
            encoder_ticks_per_rev: s.sensors.encoders.ticks_per_rev,
            bar: BarGeometry {
                count: h.count as u8,
                pitch_m: h.pitch_m,
                mount_forward_m: h.mount_forward_m,
            },
            estimator,
            gains: TrackerGains {
                k1_per_s: s.controller.k1,
                k2_per_m2: s.controller.k2,
                k3_per_s: s.controller.k3,
            },
            goal_tolerance_m: e.goal_tolerance_m,
            encoder_stale_after_us: (e.encoder_stale_after_s.max(encoder_period_s) * 1e6) as u64,
            gyro_stale_after_us: (e.gyro_stale_after_s * 1e6) as u64,
            degraded_speed_ratio: e.degraded_speed_ratio,
        };
        let enc = &s.sensors.encoders;
        let motors = MotorModel {
            wheel_base_m: s.robot.wheel_base_m,
            wheel_diameter_m: s.robot.wheel_diameter_m,
            diameter_error: enc.diameter_error,
            slip_std: enc.slip_std,
            max_wheel_accel_mps2: s.robot.max_wheel_accel_mps2,
            motor_time_constant_s: s.robot.motor_time_constant_s,
        };
        let imu = &s.sensors.imu;
        let gyro = GyroModel {
            rate_hz: imu.rate_hz,
            noise_std_radps: deg_to_rad(imu.gyro_noise_std_dps),
            bias_radps: deg_to_rad(imu.gyro_bias_dps),
            bias_walk_radps_per_sqrt_s: deg_to_rad(imu.gyro_bias_walk_dps_per_sqrt_s),
        };
        let hall = HallBarModel {
            rate_hz: h.rate_hz,
            count: h.count as u8,
            pitch_m: h.pitch_m,
            mount_forward_m: h.mount_forward_m,
            field_radius_m: h.field_radius_m,
        };
        let magnets = s
            .map
            .magnets
            .iter()
            .map(|m| Point::new(m.x_m, m.y_m))
            .collect();
        let dt_us = (s.dt_s * 1e6).round() as u64;
        Ok(Self {
            mode,
            route,
            profile,
            magnets,
            navigator,
            motors,
            gyro,
            hall,
            dt_us,
            scenario,
        })
    }

    /// Sets the estimator mode (for `compare` and `--estimator`).
    pub fn with_mode(mut self, mode: EstimatorMode) -> Self {
        self.mode = mode;
        self.navigator.estimator.mode = mode;
        self.scenario.estimator.mode = mode.name().to_string();
        self
    }
}
