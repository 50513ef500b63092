//! Avoidance's parameters and the range sensors' nominal geometry, with their defaults (part of
//! the one table of defaults, [`crate::navigator::NavigatorConfig::default`]).

use crate::geometry::{Point, Pose};
use crate::vfh::VfhConfig;

/// Most range sensors the navigator knows of.
pub const MAX_RANGE_SENSORS: usize = 32;

/// The range sensors' nominal geometry (REP-103 body frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeSensors {
    /// How many sensors (the first `count` of `angles_rad`).
    pub count: usize,
    /// Each sensor's bearing from the robot's heading, rad (counter-clockwise).
    pub angles_rad: [f64; MAX_RANGE_SENSORS],
    /// Distance of each sensor from the robot's centre, m.
    pub mount_radius_m: f64,
    /// Below this a sensor reads −Inf, m.
    pub min_range_m: f64,
    /// Beyond this a sensor reads +Inf, m.
    pub max_range_m: f64,
    /// The cone's full width, rad (the nearest echo anywhere in it is the reading).
    pub beam_width_rad: f64,
}

impl Default for RangeSensors {
    /// The paper's 12 sensors, 15° apart from −82.5° to 82.5°, at 0.3 m, 0.3-4 m, 25° cones.
    fn default() -> Self {
        let mut angles_rad = [0.0; MAX_RANGE_SENSORS];
        for (i, a) in angles_rad.iter_mut().take(12).enumerate() {
            *a = (-82.5 + 15.0 * i as f64).to_radians();
        }
        Self {
            count: 12,
            angles_rad,
            mount_radius_m: 0.30,
            min_range_m: 0.3,
            max_range_m: 4.0,
            beam_width_rad: 25f64.to_radians(),
        }
    }
}

/// When a range sensor counts as stuck: the same finite reading `readings` times in a row while
/// the sensor moved `axis_m` along its own axis or turned `turn_rad` since the first of them.
/// Either motion changes the range to anything the sensor sees (a wall alongside does not move
/// along the axis, so a side sensor passing it is never called stuck).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StuckRule {
    /// Equal readings in a row.
    pub readings: u32,
    /// Motion along the sensor's axis since the first, m.
    pub axis_m: f64,
    /// Or turn since the first, rad.
    pub turn_rad: f64,
}

impl Default for StuckRule {
    fn default() -> Self {
        Self { readings: 5, axis_m: 0.2, turn_rad: 20f64.to_radians() }
    }
}

/// When a range sensor counts as erratic: of its last 32 readings, at least `of_32` jumped from
/// the one before by more than `jump_m` plus what the sensor itself moved (±Inf read as the
/// range's ends). An obstacle's edge entering or leaving a cone makes a jump now and then;
/// phantom echoes make most readings jump (uniform over 0.3-4 m, two readings differ by more
/// than 0.3 m 84 % of the time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ErraticRule {
    /// A jump between consecutive readings beyond the sensor's own motion, m.
    pub jump_m: f64,
    /// Jumps among the last 32 readings that make the sensor erratic (it is trusted again
    /// below half of these).
    pub of_32: u32,
}

impl Default for ErraticRule {
    fn default() -> Self {
        Self { jump_m: 0.3, of_32: 25 }
    }
}

/// Avoidance parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvoidanceConfig {
    /// Avoidance on or off.
    pub enabled: bool,
    /// VFH+'s parameters.
    pub vfh: VfhConfig,
    /// The range sensors' nominal geometry.
    pub sensors: RangeSensors,
    /// The corridor is checked this far ahead of the robot's progress, m.
    pub trigger_distance_m: f64,
    /// The target lies at least this far beyond the blocked point, m.
    pub lookahead_m: f64,
    /// Below this clearance the avoiding speed falls in proportion, m.
    pub slow_clearance_m: f64,
    /// The least avoiding speed while a direction is free and the protective field is clear, m/s.
    pub min_speed_mps: f64,
    /// The avoiding speed at full clearance (the route's cruise speed), m/s.
    pub cruise_speed_mps: f64,
    /// ω = this × the heading error while avoiding, 1/s.
    pub heading_gain_per_s: f64,
    /// A sensor with no good reading for this long is faulty, µs.
    pub stale_after_us: u64,
    /// More faulty sensors than this stop the robot.
    pub max_faulty_sensors: usize,
    /// When a sensor counts as stuck (its readings are then dropped, and it goes stale).
    pub stuck: StuckRule,
    /// When a sensor counts as erratic (the same).
    pub erratic: ErraticRule,
    /// No free direction within this of the target's is no way through (a dead end), rad.
    pub max_detour_rad: f64,
    /// The progress search looks this far behind the last progress, m.
    pub progress_behind_m: f64,
    /// …and this far ahead of it, m.
    pub progress_ahead_m: f64,
    /// Within this of the route's end there is nothing left to go round: avoidance ends, m.
    pub end_of_route_m: f64,
    /// The protective field: the free distance kept in front of the swept footprint, m.
    pub protective_margin_m: f64,
    /// The deceleration the protective field counts on, m/s².
    pub protective_decel_mps2: f64,
    /// The least gap the footprint may keep to an obstacle (the swept footprint is this much
    /// wider than the robot; plans keep this plus half a cell), m.
    pub min_gap_m: f64,
    /// Nearer an obstacle than the safety distance, the speed is at most this, m/s.
    pub squeeze_speed_mps: f64,
    /// With no way through, the robot retries (looks round, re-plans) this long without progress
    /// along its route, then gives up: the run ends `stopped`, `blocked`, µs.
    pub blocked_retry_us: u64,
}

impl AvoidanceConfig {
    /// The sample points of a −Inf's cone ([`super::health::cone_samples`]) from a sensor at
    /// `sensor`: nearest the rim at the least gap and at the protective margin, the band the
    /// swept footprint must keep clear.
    pub fn cone_samples(&self, sensor: Pose) -> impl Iterator<Item = Point> {
        super::health::cone_samples(&self.sensors, sensor, [self.min_gap_m, self.protective_margin_m])
    }
}

impl Default for AvoidanceConfig {
    /// Avoidance off, with the paper's VFH+ parameters and the thresholds tuned in
    /// `docs/design.md`, ready to be switched on; the protective field and re-planning as in
    /// `docs/avoidance.md`.
    fn default() -> Self {
        Self {
            enabled: false,
            vfh: VfhConfig::default(),
            sensors: RangeSensors::default(),
            trigger_distance_m: 0.6,
            lookahead_m: 1.0,
            slow_clearance_m: 0.3,
            min_speed_mps: 0.05,
            cruise_speed_mps: 0.2,
            heading_gain_per_s: 2.0,
            stale_after_us: 500_000,
            max_faulty_sensors: 4,
            stuck: StuckRule::default(),
            erratic: ErraticRule::default(),
            max_detour_rad: 110f64.to_radians(),
            progress_behind_m: 0.5,
            progress_ahead_m: 1.0,
            end_of_route_m: 0.05,
            protective_margin_m: 0.05,
            protective_decel_mps2: 0.5,
            min_gap_m: 0.03,
            squeeze_speed_mps: 0.1,
            blocked_retry_us: 30_000_000,
        }
    }
}
