//! The navigator's configuration: the robot's nominal geometry, the estimator's own noise model
//! and the tracker's gains. Every field is in SI units with its unit in the name.

use super::avoidance::AvoidanceConfig;
use crate::ekf::ProcessNoise;
use crate::hall::BarGeometry;
use crate::kinematics::DiffDrive;
use crate::tracker::TrackerGains;

/// Which sensors the estimator fuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum EstimatorMode {
    /// Wheel odometry alone.
    Encoder,
    /// Wheel travel with the gyro's heading (gyrodometry), gyro bias estimated.
    EncoderImu,
    /// The above, corrected at every magnet the Hall bar crosses.
    EncoderImuHall,
}

impl EstimatorMode {
    pub const ALL: [EstimatorMode; 3] = [Self::Encoder, Self::EncoderImu, Self::EncoderImuHall];

    pub fn uses_gyro(self) -> bool {
        !matches!(self, Self::Encoder)
    }

    pub fn uses_hall(self) -> bool {
        matches!(self, Self::EncoderImuHall)
    }

    /// The name used in scenario files and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Encoder => "encoder",
            Self::EncoderImu => "encoder+imu",
            Self::EncoderImuHall => "encoder+imu+hall",
        }
    }

    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The estimator's noise model and gates (defaults in `docs/design.md`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    pub mode: EstimatorMode,
    pub process: ProcessNoise,
    pub initial_position_std_m: f64,
    pub initial_heading_std_rad: f64,
    pub initial_gyro_bias_std_radps: f64,
    /// Std of a crossing's along-track position (sampling and timing), m.
    pub hall_along_std_m: f64,
    /// Std of a crossing's decoded lateral offset, m.
    pub hall_lateral_std_m: f64,
    /// A floor added to the heading fix's std, rad.
    pub heading_fix_std_floor_rad: f64,
    /// Gate on a magnet fix's Mahalanobis distance² (2 degrees of freedom).
    pub magnet_gate_chi2: f64,
    /// Gate on a heading fix's Mahalanobis distance² (1 degree of freedom).
    pub heading_gate_chi2: f64,
    /// Most heading change between two crossings for them to count as one straight, rad.
    pub heading_fix_max_turn_rad: f64,
    /// Calibrate the gyro bias while the encoders show the robot standing still.
    pub zero_velocity_bias: bool,
}

/// Everything the navigator needs to know of its robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavigatorConfig {
    pub drive: DiffDrive,
    pub wheel_diameter_m: f64,
    pub encoder_ticks_per_rev: u32,
    pub bar: BarGeometry,
    pub estimator: EstimatorConfig,
    pub gains: TrackerGains,
    /// The robot stops once its estimate is this close to the goal after the reference ends.
    pub goal_tolerance_m: f64,
    /// Encoder readings older than this stop the robot, µs.
    pub encoder_stale_after_us: u64,
    /// Gyro readings older than this make the estimator fall back to the encoders' heading and
    /// the robot slow down, µs.
    pub gyro_stale_after_us: u64,
    /// While degraded (gyro or range sensors stale) the reference runs at this fraction of its
    /// speed, in (0, 1].
    pub degraded_speed_ratio: f64,
    /// Obstacle avoidance with VFH+ and the range sensors.
    pub avoidance: AvoidanceConfig,
    /// The robot stands this long before the reference starts, so that the zero-velocity
    /// update calibrates the gyro bias (as AGVs do at power-on), µs.
    pub start_standstill_us: u64,
}

impl NavigatorConfig {
    /// Ground travel of one encoder count on the nominal wheel, m.
    pub fn travel_per_tick_m(&self) -> f64 {
        core::f64::consts::PI * self.wheel_diameter_m / self.encoder_ticks_per_rev as f64
    }
}
