//! Scenarios: the TOML files that describe a run (`../shared/CONTRACT.md`, "Scenario files").
//!
//! Units are SI and named in every key; angles are degrees in the file and radians once built.
//! Every key a fixture omits has a default here, documented in `docs/scenarios.md`.

pub mod bounds;
mod build;
pub mod faults;
pub mod keys;
mod load;
mod locate;
pub mod safety;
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
    #[serde(default)]
    pub health: HealthSpec,
    /// Hardware faults in time: ground truth the navigator never reads.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub faults: Vec<faults::FaultSpec>,
}

/// `[health]`: the navigator's health checks (`waymark_core::navigator::health`).
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct HealthSpec {
    pub frozen_speed_mps: f64,
    pub frozen_after_s: f64,
    pub gyro_spike_dps: f64,
    pub gyro_heading_budget_deg: f64,
    pub gyro_window_s: f64,
    pub gyro_recover_s: f64,
    pub gyro_recover_turn_dps: f64,
    pub hall_margin_m: f64,
    pub hall_missed_before_silent: u32,
    pub give_up_after_s: f64,
    pub range_stuck_readings: u32,
    pub range_stuck_axis_m: f64,
    pub range_stuck_turn_deg: f64,
    pub range_jump_m: f64,
    pub range_erratic_of_32: u32,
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
    /// Where the robot truly starts: σ of its position along and across the start heading, and
    /// of its heading, drawn per seed (a robot placed by hand; `waymark_sim::placement`). The
    /// navigator starts from the route's start and does not see them.
    #[serde(default)]
    pub start_position_std_m: f64,
    #[serde(default)]
    pub start_heading_std_deg: f64,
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

/// A route segment: `{ line_m }` or `{ arc_radius_m, turn_deg }` in a file.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(try_from = "SegmentToml", into = "SegmentToml")]
pub enum Segment {
    /// A straight line of this length, m.
    Line { line_m: f64 },
    /// An arc of this radius (m) turning this much (degrees, positive = left).
    Arc { arc_radius_m: f64, turn_deg: f64 },
}

/// A segment as written: its keys, each optional, so that a wrong mix gets a precise message.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SegmentToml {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub line_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub arc_radius_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub turn_deg: Option<f64>,
}

impl TryFrom<SegmentToml> for Segment {
    type Error = String;

    fn try_from(t: SegmentToml) -> Result<Self, String> {
        match (t.line_m, t.arc_radius_m, t.turn_deg) {
            (Some(line_m), None, None) => Ok(Self::Line { line_m }),
            (None, Some(arc_radius_m), Some(turn_deg)) => Ok(Self::Arc { arc_radius_m, turn_deg }),
            (None, Some(_), None) => Err("`turn_deg` with `arc_radius_m`".into()),
            (None, None, Some(_)) => Err("`arc_radius_m` with `turn_deg`".into()),
            _ => Err("either { line_m } or { arc_radius_m, turn_deg }".into()),
        }
    }
}

impl From<Segment> for SegmentToml {
    fn from(s: Segment) -> Self {
        match s {
            Segment::Line { line_m } => Self { line_m: Some(line_m), ..Self::default() },
            Segment::Arc { arc_radius_m, turn_deg } => {
                Self { arc_radius_m: Some(arc_radius_m), turn_deg: Some(turn_deg), ..Self::default() }
            }
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RouteSpec {
    pub start: PoseSpec,
    pub segments: Vec<Segment>,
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
    /// The bar's clock at a phase drawn per seed instead of on the ticks (`waymark_sim::hall_bar`).
    #[serde(default)]
    pub random_clock_phase: bool,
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
    #[serde(with = "mode_name")]
    pub mode: waymark_core::navigator::EstimatorMode,
    pub wheel_travel_std_per_sqrt_m: f64,
    pub gyro_noise_density_dps_per_sqrt_hz: f64,
    pub gyro_bias_walk_dps_per_sqrt_s: f64,
    /// Raise the bias walk online from the heading fixes (`core::navigator::adaptive`).
    pub adaptive_noise: bool,
    pub adaptive_gain: f64,
    pub adaptive_max_innovation_ratio: f64,
    pub adaptive_max_scale: f64,
    pub adaptive_initial_heading_scale: f64,
    /// The recovery (`core::navigator::recovery`).
    pub widen_on_rejection: bool,
    pub relocalise_after_rejections: u16,
    pub relocalise_radius_m: f64,
    pub relocalise_position_std_m: f64,
    pub relocalise_heading_std_deg: f64,
    pub initial_position_std_m: f64,
    pub initial_heading_std_deg: f64,
    pub initial_gyro_bias_std_dps: f64,
    pub initial_wheel_scale_std: f64,
    pub wheel_scale_walk_per_sqrt_m: f64,
    pub hall_along_std_floor_m: f64,
    pub hall_lateral_std_floor_m: f64,
    pub heading_fix_std_floor_deg: f64,
    pub magnet_gate_chi2: f64,
    pub heading_gate_chi2: f64,
    pub heading_fix_max_turn_deg: f64,
    pub magnet_search_radius_m: f64,
    /// A gyro reading beyond ± this is out of range and dropped, °/s.
    pub gyro_range_dps: f64,
    /// An encoder interval implying more than this multiple of the wheel-speed limit is out of
    /// range and dropped.
    pub encoder_speed_limit_ratio: f64,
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
    pub rejoin_tolerance_m: f64,
    pub rejoin_heading_tolerance_deg: f64,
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
    pub wide_opening_aim_deg: f64,
    pub weights: WeightsSpec,
    pub safety_distance_m: f64,
    pub threshold_low: f64,
    pub threshold_high: f64,
    pub blocking_certainty: u32,
    pub blocking_reach_m: f64,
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
    pub protective_margin_m: f64,
    pub protective_decel_mps2: f64,
    pub min_gap_m: f64,
    pub squeeze_speed_mps: f64,
    pub blocked_retry_s: f64,
}

/// An obstacle: `circle = { .. }` or `box = { .. }` in a file.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq)]
#[serde(try_from = "ObstacleToml", into = "ObstacleToml")]
pub enum ObstacleSpec {
    /// A disc.
    Circle(CircleSpec),
    /// A rectangle.
    Box(BoxSpec),
}

/// An obstacle as written, so that a wrong mix gets a precise message.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObstacleToml {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub circle: Option<CircleSpec>,
    #[serde(rename = "box", skip_serializing_if = "Option::is_none")]
    pub box_: Option<BoxSpec>,
}

impl TryFrom<ObstacleToml> for ObstacleSpec {
    type Error = String;

    fn try_from(t: ObstacleToml) -> Result<Self, String> {
        match (t.circle, t.box_) {
            (Some(c), None) => Ok(Self::Circle(c)),
            (None, Some(b)) => Ok(Self::Box(b)),
            _ => Err("exactly one of `circle` or `box`".into()),
        }
    }
}

impl From<ObstacleSpec> for ObstacleToml {
    fn from(o: ObstacleSpec) -> Self {
        match o {
            ObstacleSpec::Circle(c) => Self { circle: Some(c), box_: None },
            ObstacleSpec::Box(b) => Self { circle: None, box_: Some(b) },
        }
    }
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

/// `estimator.mode` as its name in files (`encoder`, `encoder+imu`, `encoder+imu+hall`): a
/// typed mode from the moment it is read.
mod mode_name {
    use serde::{Deserialize, Deserializer, Serializer};
    use waymark_core::navigator::EstimatorMode;

    pub fn serialize<S: Serializer>(mode: &EstimatorMode, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(mode.name())
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<EstimatorMode, D::Error> {
        let name = String::deserialize(d)?;
        EstimatorMode::from_name(&name).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "one of \"encoder\", \"encoder+imu\", \"encoder+imu+hall\", found \"{name}\""
            ))
        })
    }
}
