//! Scenarios: the TOML files that describe a run (`../shared/CONTRACT.md`, "Scenario files").
//!
//! Units are SI and named in every key; angles are degrees in the file and radians once built.
//! Every key a fixture omits has a default here, documented in `docs/scenarios.md`.

pub mod bounds;
mod build;
pub mod keys;
mod load;
mod locate;
mod validate;

pub use build::Prepared;
pub use load::{load_file, load_str, Override, ScenarioError, PAPER_LAB, PAPER_LAB_TOML};

use serde::{Deserialize, Serialize};

/// A whole scenario file.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    pub name: String,
    pub seed: u64,
    pub dt_s: f64,
    pub max_time_s: f64,
    pub robot: RobotSpec,
    pub route: RouteSpec,
    #[serde(default)]
    pub map: MapSpec,
    pub sensors: SensorsSpec,
    #[serde(default)]
    pub estimator: EstimatorSpec,
    #[serde(default)]
    pub controller: ControllerSpec,
    #[serde(default)]
    pub avoidance: AvoidanceSpec,
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    pub wheel_base_m: f64,
    pub wheel_diameter_m: f64,
    pub max_speed_mps: f64,
    #[serde(default = "defaults::max_turn_rate_dps")]
    pub max_turn_rate_dps: f64,
    #[serde(default = "defaults::max_wheel_accel_mps2")]
    pub max_wheel_accel_mps2: f64,
    #[serde(default = "defaults::motor_time_constant_s")]
    pub motor_time_constant_s: f64,
    #[serde(default = "defaults::radius_m")]
    pub radius_m: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PoseSpec {
    pub x_m: f64,
    pub y_m: f64,
    #[serde(default)]
    pub heading_deg: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PointSpec {
    pub x_m: f64,
    pub y_m: f64,
}

/// `{ line_m }` or `{ arc_radius_m, turn_deg }`: checked in validation, so that a wrong mix gets
/// a precise message.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SegmentToml {
    pub line_m: Option<f64>,
    pub arc_radius_m: Option<f64>,
    pub turn_deg: Option<f64>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RouteSpec {
    pub start: PoseSpec,
    pub segments: Vec<SegmentToml>,
    pub goal: PointSpec,
    pub cruise_speed_mps: f64,
    pub accel_mps2: f64,
    pub decel_distance_m: f64,
    #[serde(default = "defaults::max_lateral_accel_mps2")]
    pub max_lateral_accel_mps2: f64,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MapSpec {
    #[serde(default)]
    pub magnets: Vec<MagnetSpec>,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    pub name: String,
    pub x_m: f64,
    pub y_m: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensorsSpec {
    pub encoders: EncodersSpec,
    pub imu: ImuSpec,
    pub hall_bar: HallBarSpec,
    #[serde(default)]
    pub ultrasonic: UltrasonicSpec,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct EncodersSpec {
    pub ticks_per_rev: u32,
    pub rate_hz: f64,
    #[serde(default)]
    pub diameter_error: [f64; 2],
    #[serde(default)]
    pub slip_std: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImuSpec {
    pub rate_hz: f64,
    #[serde(default)]
    pub gyro_noise_std_dps: f64,
    #[serde(default)]
    pub gyro_bias_dps: f64,
    #[serde(default)]
    pub gyro_bias_walk_dps_per_sqrt_s: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HallBarSpec {
    pub rate_hz: f64,
    #[serde(default = "defaults::hall_count")]
    pub count: u32,
    #[serde(default = "defaults::hall_pitch_m")]
    pub pitch_m: f64,
    #[serde(default)]
    pub mount_forward_m: f64,
    #[serde(default = "defaults::field_radius_m")]
    pub field_radius_m: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct UltrasonicSpec {
    pub count: u32,
    pub angles_deg: Vec<f64>,
    pub mount_radius_m: f64,
    pub min_range_m: f64,
    pub max_range_m: f64,
    pub beam_width_deg: f64,
    pub rate_hz: f64,
    pub noise_std_m: f64,
    /// Probability that a reading is NaN (an erroneous reading).
    pub nan_probability: f64,
    /// Probability that a reading is lost (never delivered).
    pub dropout_probability: f64,
    /// Probability that a reading is a phantom echo at a uniform range in [min, max].
    pub phantom_probability: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct EstimatorSpec {
    pub mode: String,
    pub wheel_travel_std_ratio: f64,
    pub gyro_rate_std_dps: f64,
    pub gyro_bias_walk_dps_per_sqrt_s: f64,
    pub initial_position_std_m: f64,
    pub initial_heading_std_deg: f64,
    pub initial_gyro_bias_std_dps: f64,
    pub hall_along_std_m: f64,
    pub hall_lateral_std_m: f64,
    pub heading_fix_std_floor_deg: f64,
    pub magnet_gate_chi2: f64,
    pub heading_gate_chi2: f64,
    pub heading_fix_max_turn_deg: f64,
    pub magnet_search_radius_m: f64,
    pub zero_velocity_bias: bool,
    pub goal_tolerance_m: f64,
    pub encoder_stale_after_s: f64,
    pub gyro_stale_after_s: f64,
    pub degraded_speed_ratio: f64,
    pub start_standstill_s: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ControllerSpec {
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub min_damping_ratio: f64,
    pub curvature_preview_s: f64,
    pub stop_tolerance_m: f64,
    pub settle_speed_mps: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct WeightsSpec {
    pub target: f64,
    pub current: f64,
    pub previous: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct AvoidanceSpec {
    pub enabled: bool,
    pub grid_cells: u32,
    pub cell_m: f64,
    pub window_cells: u32,
    pub sector_deg: f64,
    pub wide_opening_sectors: u32,
    pub weights: WeightsSpec,
    pub safety_distance_m: f64,
    pub threshold_low: f64,
    pub threshold_high: f64,
    pub blocking_certainty: u32,
    pub lookahead_m: f64,
    pub trigger_distance_m: f64,
    pub slow_clearance_m: f64,
    pub min_speed_mps: f64,
    pub sonar_stale_after_s: f64,
    pub max_faulty_sensors: u32,
    pub heading_gain_per_s: f64,
    pub max_detour_deg: f64,
    pub b_per_m2: f64,
    pub progress_behind_m: f64,
    pub progress_ahead_m: f64,
    pub end_of_route_m: f64,
}

#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    pub circle: Option<CircleSpec>,
    #[serde(rename = "box")]
    pub box_: Option<BoxSpec>,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CircleSpec {
    pub x_m: f64,
    pub y_m: f64,
    pub radius_m: f64,
}

#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    pub x_m: f64,
    pub y_m: f64,
    pub width_m: f64,
    pub depth_m: f64,
    #[serde(default)]
    pub heading_deg: f64,
}

mod defaults;
