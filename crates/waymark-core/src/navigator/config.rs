//! The navigator's configuration, and the one table of defaults: [`NavigatorConfig::default`] and
//! the `Default` of each part hold every default and every limit; the scenario loader, its
//! checks and `docs/scenarios.md` follow from them. Every field is in SI units with its unit in
//! the name. The default robot is the paper's (wheel base 0.47 m, wheels 0.15 m, 4096 counts a
//! turn, 1 m/s, 120 °/s, a 16-sensor bar at 10 mm).

pub use super::adaptive::AdaptiveNoise;
pub use super::avoidance::{AvoidanceConfig, ErraticRule, RangeSensors, StuckRule, MAX_RANGE_SENSORS};
pub use super::controller::ControllerConfig;
pub use super::health::HealthConfig;
pub use super::recovery::RecoveryConfig;
use crate::hall::BarGeometry;
use crate::kinematics::DiffDrive;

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
    /// Every mode, in the order of increasing sensors.
    pub const ALL: [EstimatorMode; 3] = [Self::Encoder, Self::EncoderImu, Self::EncoderImuHall];

    /// Whether the gyro is fused.
    pub fn uses_gyro(self) -> bool {
        !matches!(self, Self::Encoder)
    }

    /// Whether magnet fixes are made.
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

    /// The mode of a name, if it is one.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// The estimator's own noise model, gates and tolerances (never the simulator's truth).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EstimatorConfig {
    /// Which sensors are fused.
    pub mode: EstimatorMode,
    /// σ_w: each wheel's travel error grows as σ_w·√|Δ| over a travel Δ (a random walk in
    /// distance: slip, floor joints), m per √m.
    pub wheel_travel_std_per_sqrt_m: f64,
    /// N: the gyro's rate noise density (angle random walk), rad/s per √Hz.
    pub gyro_noise_density_radps_per_sqrt_hz: f64,
    /// σ_bw: random walk of the gyro bias, rad/s per √s.
    pub gyro_bias_walk_radps_per_sqrt_s: f64,
    /// The bias walk raised online from the heading fixes (`adaptive`).
    pub adaptive: AdaptiveNoise,
    /// What the estimator does when crossings keep landing outside the gate (`recovery`).
    pub recovery: RecoveryConfig,
    /// P₀ of x and y, m.
    pub initial_position_std_m: f64,
    /// P₀ of θ, rad.
    pub initial_heading_std_rad: f64,
    /// P₀ of the gyro bias, rad/s.
    pub initial_gyro_bias_std_radps: f64,
    /// P₀ of each wheel-scale error (common and differential), a ratio: a tyre's tolerance.
    pub initial_wheel_scale_std: f64,
    /// σ_kw: random walk of each wheel-scale error, per √m driven (wear, load).
    pub wheel_scale_walk_per_sqrt_m: f64,
    /// A floor under a crossing's along-track σ, whose physics part is the bar's sampling,
    /// v·T/√24 (`magnets`): field asymmetry and stamp jitter, m.
    pub hall_along_std_floor_m: f64,
    /// A floor under a crossing's lateral σ, whose physics part is the chord fit's σ, or the
    /// pitch's quantisation averaged over the crossing's patterns, pitch/√(12·n), where there
    /// is no fit (`magnets`): mounting, field spread and the map's survey, m.
    pub hall_lateral_std_floor_m: f64,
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
    /// Mapped magnets further than this from the crossing's estimated position are not scored, m.
    pub magnet_search_radius_m: f64,
    /// A gyro reading beyond ± this is out of range and dropped, rad/s (a MEMS gyro's full
    /// scale is at most 2000 °/s; a value beyond it is a fault, not a turn).
    pub gyro_range_radps: f64,
    /// An encoder interval whose travel implies a wheel speed beyond this multiple of the
    /// drive's wheel-speed limit (plus two counts) is out of range and dropped: a glitch or a
    /// reset counter, not motion.
    pub encoder_speed_limit_ratio: f64,
}

impl Default for EstimatorConfig {
    fn default() -> Self {
        Self {
            mode: EstimatorMode::EncoderImuHall,
            wheel_travel_std_per_sqrt_m: 5e-4,
            gyro_noise_density_radps_per_sqrt_hz: 0.01f64.to_radians(),
            gyro_bias_walk_radps_per_sqrt_s: 0.003f64.to_radians(),
            adaptive: AdaptiveNoise::default(),
            recovery: RecoveryConfig::default(),
            initial_position_std_m: 0.005,
            initial_heading_std_rad: 0.5f64.to_radians(),
            initial_gyro_bias_std_radps: 0.05f64.to_radians(),
            initial_wheel_scale_std: 0.01,
            wheel_scale_walk_per_sqrt_m: 1e-4,
            hall_along_std_floor_m: 0.0002,
            hall_lateral_std_floor_m: 0.0002,
            heading_fix_std_floor_rad: 0.2f64.to_radians(),
            // χ² 99.9 % quantiles for 2 and 1 degrees of freedom.
            magnet_gate_chi2: 13.8,
            heading_gate_chi2: 10.8,
            heading_fix_max_turn_rad: 3f64.to_radians(),
            zero_velocity_bias: true,
            magnet_search_radius_m: 1.0,
            gyro_range_radps: 2000f64.to_radians(),
            encoder_speed_limit_ratio: 3.0,
        }
    }
}

/// Everything the navigator needs to know of its robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavigatorConfig {
    /// The drive's geometry and limits.
    pub drive: DiffDrive,
    /// The wheels' nominal diameter, m.
    pub wheel_diameter_m: f64,
    /// Encoder counts per wheel revolution.
    pub encoder_ticks_per_rev: u32,
    /// The Hall bar's nominal geometry.
    pub bar: BarGeometry,
    /// The estimator.
    pub estimator: EstimatorConfig,
    /// The controller.
    pub controller: ControllerConfig,
    /// Encoder readings older than this stop the robot, µs.
    pub encoder_stale_after_us: u64,
    /// Gyro readings older than this make the estimator fall back to the encoders' heading and
    /// the robot slow down, µs.
    pub gyro_stale_after_us: u64,
    /// While slowed (gyro or range sensors stale) the reference, and the speed while avoiding,
    /// run at this fraction, in (0, 1].
    pub degraded_speed_ratio: f64,
    /// Obstacle avoidance with VFH+ and the range sensors.
    pub avoidance: AvoidanceConfig,
    /// The robot stands this long before the reference starts, so that the zero-velocity
    /// update calibrates the gyro bias (as AGVs do at power-on), µs.
    pub start_standstill_us: u64,
    /// The health checks' thresholds (`health`).
    pub health: HealthConfig,
}

impl Default for NavigatorConfig {
    fn default() -> Self {
        Self {
            drive: DiffDrive::default(),
            wheel_diameter_m: 0.15,
            encoder_ticks_per_rev: 4096,
            bar: BarGeometry::default(),
            estimator: EstimatorConfig::default(),
            controller: ControllerConfig::default(),
            encoder_stale_after_us: 50_000,
            gyro_stale_after_us: 50_000,
            degraded_speed_ratio: 0.5,
            avoidance: AvoidanceConfig::default(),
            start_standstill_us: 2_000_000,
            health: HealthConfig::default(),
        }
    }
}

impl NavigatorConfig {
    /// Ground travel of one encoder count on the nominal wheel, m.
    pub fn travel_per_tick_m(&self) -> f64 {
        core::f64::consts::PI * self.wheel_diameter_m / self.encoder_ticks_per_rev as f64
    }
}
