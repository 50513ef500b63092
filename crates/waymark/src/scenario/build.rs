//! From a checked [`Scenario`] to the configurations of core and simulator: degrees become
//! radians, the route and its profile are built, and the estimator gets only what it may know
//! (nominal geometry and its own noise model, never the simulator's error keys).

use super::{ObstacleSpec, RouteSpec, Scenario, Segment};
use waymark_core::angle::deg_to_rad;
use waymark_core::geometry::{Point, Pose};
use waymark_core::hall::BarGeometry;
use waymark_core::kinematics::DiffDrive;
use waymark_core::navigator::{
    AdaptiveNoise, ControllerConfig, EstimatorConfig, EstimatorMode, NavigatorConfig, RecoveryConfig,
};
use waymark_core::navigator::{
    AvoidanceConfig, ErraticRule, HealthConfig, RangeSensors, StuckRule, MAX_RANGE_SENSORS,
};
use waymark_core::profile::{ProfileError, ProfileSpec, SpeedProfile};
use waymark_core::route::{Route, RouteError, SegmentSpec};
use waymark_core::tracker::TrackerGains;
use waymark_core::vfh::{CostWeights, VfhConfig};
use waymark_sim::hall_bar::HallBarModel;
use waymark_sim::imu::GyroModel;
use waymark_sim::sonar::SonarModel;
use waymark_sim::world::{Obstacle, World};
use waymark_sim::MotorModel;

pub fn build_route(r: &RouteSpec) -> Result<Route, RouteError> {
    let specs: Vec<SegmentSpec> = r
        .segments
        .iter()
        .map(|s| match *s {
            Segment::Line { line_m } => SegmentSpec::Line { length_m: line_m },
            Segment::Arc { arc_radius_m, turn_deg } => {
                SegmentSpec::Arc { radius_m: arc_radius_m, turn_rad: deg_to_rad(turn_deg) }
            }
        })
        .collect();
    let start = Pose::new(r.start.x_m, r.start.y_m, deg_to_rad(r.start.heading_deg));
    Route::new(start, &specs)
}

pub fn build_profile(s: &Scenario, route: &Route) -> Result<SpeedProfile, ProfileError> {
    let r = &s.route;
    let spec = ProfileSpec {
        cruise_mps: r.cruise_speed_mps,
        accel_mps2: r.accel_mps2,
        decel_distance_m: r.decel_distance_m,
        max_wheel_speed_mps: s.robot.max_speed_mps,
        wheel_base_m: s.robot.wheel_base_m,
        max_turn_rate_radps: deg_to_rad(s.robot.max_turn_rate_dps),
        max_lateral_accel_mps2: r.max_lateral_accel_mps2,
    };
    SpeedProfile::new(route, &spec)
}

/// The scenario key a profile refusal is reported at.
pub fn profile_key(e: &ProfileError) -> &'static str {
    match e {
        ProfileError::NotPositive => "route.cruise_speed_mps",
        ProfileError::BrakingAboveAccel { .. } => "route.decel_distance_m",
        ProfileError::TooShort { .. } => "route.segments",
    }
}

/// The goal must lie this close to the segments' end (CONTRACT.md), m.
const GOAL_WITHIN_M: f64 = 1e-3;

impl BuildError {
    /// The scenario key the error is about.
    pub fn key(&self) -> String {
        match self {
            Self::Invalid { key, .. } => key.clone(),
            Self::Route(_) => "route.segments".into(),
            Self::Profile(e) => profile_key(e).into(),
        }
    }

    /// What was expected there.
    pub fn expected(&self) -> String {
        match self {
            Self::Invalid { expected, .. } => expected.clone(),
            Self::Route(e) => e.to_string(),
            Self::Profile(e) => e.to_string(),
        }
    }
}

/// Why a scenario could not be built (only an unchecked one fails: see [`super::load_str`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BuildError {
    /// A check of `validate` failed.
    #[error("`{key}`: {expected}")]
    Invalid { key: String, expected: String },
    /// The route's segments.
    #[error("`route.segments`: {0}")]
    Route(#[from] RouteError),
    /// The speed profile.
    #[error("`{key}`: {source}", key = profile_key(.0), source = .0)]
    Profile(#[from] ProfileError),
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
    /// Where the robot truly starts, about the route's start (the simulator's side only).
    pub placement: waymark_sim::placement::Placement,
    pub sonar: SonarModel,
    pub world: World,
    /// The excess detour's D_σ(s) for this route, these obstacles and radius + safety distance
    /// (`excess.rs`), computed once for every run of the scenario; `None` without obstacles.
    pub excess: Option<crate::excess::ExcessDetour>,
    /// The hardware faults in time (ground truth: only the simulator sees them).
    pub faults: Vec<waymark_sim::faults::ScheduledFault>,
    pub dt_us: u64,
    /// The scenario's TOML as loaded, `--set` values applied (empty if built from a value).
    pub source: String,
}

/// What the navigator may know: nominal geometry, its own noise model, gains and limits.
fn navigator_config(s: &Scenario, mode: EstimatorMode) -> NavigatorConfig {
    let e = &s.estimator;
    let c = &s.controller;
    let h = &s.sensors.hall_bar;
    NavigatorConfig {
        drive: DiffDrive {
            wheel_base_m: s.robot.wheel_base_m,
            max_wheel_speed_mps: s.robot.max_speed_mps,
            max_turn_rate_radps: deg_to_rad(s.robot.max_turn_rate_dps),
        },
        wheel_diameter_m: s.robot.wheel_diameter_m,
        encoder_ticks_per_rev: s.sensors.encoders.ticks_per_rev,
        bar: BarGeometry { count: h.count as u8, pitch_m: h.pitch_m, mount_forward_m: h.mount_forward_m },
        estimator: EstimatorConfig {
            mode,
            wheel_travel_std_per_sqrt_m: e.wheel_travel_std_per_sqrt_m,
            gyro_noise_density_radps_per_sqrt_hz: deg_to_rad(e.gyro_noise_density_dps_per_sqrt_hz),
            gyro_bias_walk_radps_per_sqrt_s: deg_to_rad(e.gyro_bias_walk_dps_per_sqrt_s),
            adaptive: AdaptiveNoise {
                enabled: e.adaptive_noise,
                gain: e.adaptive_gain,
                max_innovation_ratio: e.adaptive_max_innovation_ratio,
                max_scale: e.adaptive_max_scale,
                initial_heading_scale: e.adaptive_initial_heading_scale,
            },
            recovery: RecoveryConfig {
                widen_on_rejection: e.widen_on_rejection,
                relocalise_after_rejections: e.relocalise_after_rejections,
                relocalise_radius_m: e.relocalise_radius_m,
                relocalise_position_std_m: e.relocalise_position_std_m,
                relocalise_heading_std_rad: deg_to_rad(e.relocalise_heading_std_deg),
            },
            initial_position_std_m: e.initial_position_std_m,
            initial_heading_std_rad: deg_to_rad(e.initial_heading_std_deg),
            initial_gyro_bias_std_radps: deg_to_rad(e.initial_gyro_bias_std_dps),
            initial_wheel_scale_std: e.initial_wheel_scale_std,
            wheel_scale_walk_per_sqrt_m: e.wheel_scale_walk_per_sqrt_m,
            hall_along_std_floor_m: e.hall_along_std_floor_m,
            hall_lateral_std_floor_m: e.hall_lateral_std_floor_m,
            heading_fix_std_floor_rad: deg_to_rad(e.heading_fix_std_floor_deg),
            magnet_gate_chi2: e.magnet_gate_chi2,
            heading_gate_chi2: e.heading_gate_chi2,
            heading_fix_max_turn_rad: deg_to_rad(e.heading_fix_max_turn_deg),
            zero_velocity_bias: e.zero_velocity_bias,
            magnet_search_radius_m: e.magnet_search_radius_m,
            gyro_range_radps: deg_to_rad(e.gyro_range_dps),
            encoder_speed_limit_ratio: e.encoder_speed_limit_ratio,
        },
        controller: ControllerConfig {
            gains: TrackerGains { k1_per_s: c.k1, k2_per_m2: c.k2, k3_per_s: c.k3 },
            min_damping_ratio: c.min_damping_ratio,
            curvature_preview_s: c.curvature_preview_s,
            goal_tolerance_m: e.goal_tolerance_m,
            stop_tolerance_m: c.stop_tolerance_m,
            settle_speed_mps: c.settle_speed_mps,
            rejoin_tolerance_m: c.rejoin_tolerance_m,
            rejoin_heading_tolerance_rad: deg_to_rad(c.rejoin_heading_tolerance_deg),
        },
        // Never below the encoders' own period (`safety.rs` refuses that).
        encoder_stale_after_us: micros(e.encoder_stale_after_s),
        gyro_stale_after_us: micros(e.gyro_stale_after_s),
        degraded_speed_ratio: e.degraded_speed_ratio,
        avoidance: avoidance_config(s),
        start_standstill_us: micros(e.start_standstill_s),
        health: health_config(&s.health),
    }
}

fn health_config(h: &super::HealthSpec) -> HealthConfig {
    HealthConfig {
        frozen_speed_mps: h.frozen_speed_mps,
        frozen_after_us: micros(h.frozen_after_s),
        gyro_spike_radps: deg_to_rad(h.gyro_spike_dps),
        gyro_heading_budget_rad: deg_to_rad(h.gyro_heading_budget_deg),
        gyro_window_us: micros(h.gyro_window_s),
        gyro_recover_us: micros(h.gyro_recover_s),
        gyro_recover_turn_radps: deg_to_rad(h.gyro_recover_turn_dps),
        hall_margin_m: h.hall_margin_m,
        hall_missed_before_silent: h.hall_missed_before_silent,
        give_up_after_us: micros(h.give_up_after_s),
    }
}

fn micros(seconds: f64) -> u64 {
    (seconds * 1e6).round() as u64
}

fn avoidance_config(s: &Scenario) -> AvoidanceConfig {
    let a = &s.avoidance;
    let u = &s.sensors.ultrasonic;
    let mut angles_rad = [0.0; MAX_RANGE_SENSORS];
    for (slot, deg) in angles_rad.iter_mut().zip(&u.angles_deg) {
        *slot = deg_to_rad(*deg);
    }
    AvoidanceConfig {
        enabled: a.enabled,
        vfh: VfhConfig {
            grid_cells: a.grid_cells as usize,
            cell_m: a.cell_m,
            window_cells: a.window_cells as usize,
            sectors: (360.0 / a.sector_deg).round() as usize,
            wide_opening_sectors: a.wide_opening_sectors as usize,
            wide_opening_aim_sectors: (a.wide_opening_aim_deg / a.sector_deg).round() as usize,
            weights: CostWeights {
                target: a.weights.target,
                current: a.weights.current,
                previous: a.weights.previous,
            },
            robot_radius_m: s.robot.radius_m,
            safety_distance_m: a.safety_distance_m,
            threshold_low: a.threshold_low,
            threshold_high: a.threshold_high,
            blocking_certainty: a.blocking_certainty as u8,
            blocking_reach_m: a.blocking_reach_m,
            b_per_m2: a.b_per_m2,
            max_turn_rate_radps: deg_to_rad(s.robot.max_turn_rate_dps),
        },
        sensors: RangeSensors {
            count: u.angles_deg.len().min(MAX_RANGE_SENSORS),
            angles_rad,
            mount_radius_m: u.mount_radius_m,
            min_range_m: u.min_range_m,
            max_range_m: u.max_range_m,
            beam_width_rad: deg_to_rad(u.beam_width_deg),
        },
        trigger_distance_m: a.trigger_distance_m,
        lookahead_m: a.lookahead_m,
        slow_clearance_m: a.slow_clearance_m,
        min_speed_mps: a.min_speed_mps,
        cruise_speed_mps: s.route.cruise_speed_mps,
        heading_gain_per_s: a.heading_gain_per_s,
        stale_after_us: micros(a.sonar_stale_after_s),
        max_faulty_sensors: a.max_faulty_sensors as usize,
        stuck: StuckRule {
            readings: s.health.range_stuck_readings,
            axis_m: s.health.range_stuck_axis_m,
            turn_rad: deg_to_rad(s.health.range_stuck_turn_deg),
        },
        erratic: ErraticRule { jump_m: s.health.range_jump_m, of_32: s.health.range_erratic_of_32 },
        max_detour_rad: deg_to_rad(a.max_detour_deg),
        progress_behind_m: a.progress_behind_m,
        progress_ahead_m: a.progress_ahead_m,
        end_of_route_m: a.end_of_route_m,
        protective_margin_m: a.protective_margin_m,
        protective_decel_mps2: a.protective_decel_mps2,
        min_gap_m: a.min_gap_m,
        squeeze_speed_mps: a.squeeze_speed_mps,
        blocked_retry_us: micros(a.blocked_retry_s),
    }
}

fn obstacles(s: &Scenario) -> Vec<Obstacle> {
    s.obstacles
        .iter()
        .map(|o| match *o {
            ObstacleSpec::Circle(c) => {
                Obstacle::Circle { centre: Point::new(c.x_m, c.y_m), radius_m: c.radius_m }
            }
            ObstacleSpec::Box(b) => Obstacle::Box {
                pose: Pose::new(b.x_m, b.y_m, deg_to_rad(b.heading_deg)),
                width_m: b.width_m,
                depth_m: b.depth_m,
            },
        })
        .collect()
}

impl Prepared {
    /// Checks and builds a scenario, once: the value checks (`validate.rs`, `bounds.rs`), then
    /// the route, its goal and its profile. [`super::load_str`] and [`super::load_file`] call it
    /// and place its errors in the file.
    pub fn new(scenario: Scenario) -> Result<Self, BuildError> {
        super::validate::validate(&scenario)
            .map_err(|(key, expected)| BuildError::Invalid { key, expected })?;
        let route = build_route(&scenario.route)?;
        let (end, goal) = (route.end_pose(), scenario.route.goal);
        let off = (end.x_m - goal.x_m).hypot(end.y_m - goal.y_m);
        if off > GOAL_WITHIN_M {
            return Err(BuildError::Invalid {
                key: "route.goal".into(),
                expected: format!(
                    "the end of the segments within 1 mm: they end at ({:.4}, {:.4}), {:.4} m away",
                    end.x_m, end.y_m, off
                ),
            });
        }
        let profile = build_profile(&scenario, &route)?;
        let s = &scenario;
        let mode = s.estimator.mode;
        let navigator = navigator_config(s, mode);
        let u = &s.sensors.ultrasonic;
        let sonar = SonarModel {
            angles_rad: u.angles_deg.iter().map(|d| deg_to_rad(*d)).collect(),
            mount_radius_m: u.mount_radius_m,
            min_range_m: u.min_range_m,
            max_range_m: u.max_range_m,
            beam_width_rad: deg_to_rad(u.beam_width_deg),
            rate_hz: u.rate_hz,
            noise_std_m: u.noise_std_m,
            nan_probability: u.nan_probability,
            dropout_probability: u.dropout_probability,
            phantom_probability: u.phantom_probability,
        };
        let world = World::new(obstacles(s));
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
        let h = &s.sensors.hall_bar;
        let hall = HallBarModel {
            rate_hz: h.rate_hz,
            count: h.count as u8,
            pitch_m: h.pitch_m,
            mount_forward_m: h.mount_forward_m,
            field_radius_m: h.field_radius_m,
            random_clock_phase: h.random_clock_phase,
        };
        let placement = waymark_sim::placement::Placement {
            position_std_m: s.robot.start_position_std_m,
            heading_std_rad: deg_to_rad(s.robot.start_heading_std_deg),
        };
        let magnets = s.map.magnets.iter().map(|m| Point::new(m.x_m, m.y_m)).collect();
        let dt_us = (s.dt_s * 1e6).round() as u64;
        let names: Vec<String> = s.map.magnets.iter().map(|m| m.name.clone()).collect();
        let faults = super::faults::build(&s.faults, &names);
        let excess = crate::excess::ExcessDetour::new(
            &route,
            &world,
            s.robot.radius_m + s.avoidance.safety_distance_m,
        );
        Ok(Self {
            excess,
            faults,
            mode,
            route,
            profile,
            magnets,
            navigator,
            motors,
            gyro,
            hall,
            placement,
            sonar,
            world,
            dt_us,
            scenario,
            source: String::new(),
        })
    }

    /// Sets the estimator mode (for `compare` and `--estimator`).
    pub fn with_mode(mut self, mode: EstimatorMode) -> Self {
        self.mode = mode;
        self.navigator.estimator.mode = mode;
        self.scenario.estimator.mode = mode;
        self
    }
}
