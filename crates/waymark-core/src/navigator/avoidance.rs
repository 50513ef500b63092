//! Avoidance: the navigator's use of VFH+ and the range sensors.
//!
//! Inputs: range readings (REP-117) from sensors whose nominal geometry is known, the estimate,
//! the route and the measured speed. Output: the twist to drive, and causes raised with the
//! supervisor.
//!
//! Modes are the supervisor's ([`super::supervisor`]): avoidance raises `PathBlocked`,
//! `PathClear`, `NoWayThrough`, `WayFound`, `Recovery` and `ManoeuvreDone`, and reads the mode
//! and when it was entered; it changes no mode of its own.
//!
//! - Every finite or ±Inf reading updates the grid at the sensor's estimated pose; NaN is
//!   dropped and counted.
//! - Every `CHECK_PERIOD_US` the route's corridor (half-width r = robot radius + safety distance)
//!   from the robot's progress s to s + `trigger_distance_m` is checked against the grid cells of
//!   certainty ≥ `blocking_certainty`. While it is free, the tracker drives as before.
//! - Blocked: avoidance is entered. The target is the first free route point at least
//!   `lookahead_m` beyond the blocked one; VFH+ steers toward it; ω = k_h·(φ − θ) and
//!   v = v_c·clamp(clearance/`slow_clearance_m`, v_min/v_c, 1)·max(0, cos(φ − θ)), clearance the
//!   distance from the footprint to the nearest certain cell.
//! - Avoidance is left when the robot has passed the blocked point and the corridor ahead is
//!   free, or within `end_of_route_m` of the route's end (nothing is left to go round there);
//!   the supervisor then has the reference re-timed from where the robot is.
//! - No free direction, or only one more than `max_detour_rad` from the target's (a dead end:
//!   the way round would leave the route behind): the robot stops and waits, and says so; it
//!   resumes when a direction opens.
//! - Waiting `WAIT_BEFORE_BACKING_US` with no way forward, the robot recovers as Nav2 does:
//!   first it turns on the spot for `SPIN_US` (safe for a round footprint; the sonars look
//!   again and clear what they no longer see), at most `MAX_SPINS` times; then it backs up
//!   `BACK_UP_M` slowly if the grid shows nothing behind it, at most `MAX_BACK_UPS` times per
//!   obstacle; after that it waits where it is, stopped. While slowed, the avoiding speed is
//!   scaled by `degraded_speed_ratio` as the reference is.
//! - The robot's progress along the route is its projection within
//!   [s − `progress_behind_m`, s + `progress_ahead_m`] of the last one.
//! - A NaN reading is dropped, counted and reported, and so is one from a sensor index beyond
//!   the configured count. A sensor with no good reading for `stale_after_us` (silent, or NaN
//!   all that time) is faulty ([`Avoider::faulty_sensors`]): the navigator slows the robot for
//!   one or more, and stops it for more than `max_faulty_sensors`.

use super::supervisor::{Cause, Manoeuvre, Mode, Supervisor};
use crate::angle::wrap_angle;
use crate::events::{DropReason, Event, EventSink, Sensor, StopReason};
use crate::geometry::{Point, Pose};
use crate::kinematics::Twist;
use crate::route::Route;
use crate::vfh::grid::Range;
use crate::vfh::{Steering, Vfh, VfhConfig};
use crate::Stamp;

/// Most range sensors the navigator knows of.
pub const MAX_RANGE_SENSORS: usize = 32;
/// How often the corridor ahead is checked, µs.
const CHECK_PERIOD_US: u64 = 50_000;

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
}

impl Default for RangeSensors {
    /// The paper's 12 sensors, 15° apart from −82.5° to 82.5°, at 0.3 m, 0.3-4 m.
    fn default() -> Self {
        let mut angles_rad = [0.0; MAX_RANGE_SENSORS];
        for (i, a) in angles_rad.iter_mut().take(12).enumerate() {
            *a = (-82.5 + 15.0 * i as f64).to_radians();
        }
        Self { count: 12, angles_rad, mount_radius_m: 0.30, min_range_m: 0.3, max_range_m: 4.0 }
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
    /// The least avoiding speed while a direction is free, m/s.
    pub min_speed_mps: f64,
    /// The avoiding speed at full clearance (the route's cruise speed), m/s.
    pub cruise_speed_mps: f64,
    /// ω = this × the heading error while avoiding, 1/s.
    pub heading_gain_per_s: f64,
    /// A sensor with no good reading for this long is faulty, µs.
    pub stale_after_us: u64,
    /// More faulty sensors than this stop the robot.
    pub max_faulty_sensors: usize,
    /// A free direction further than this from the target's is no way through: the robot
    /// stops and waits rather than wander away from its route (a dead end), rad.
    pub max_detour_rad: f64,
    /// The progress search looks this far behind the last progress, m.
    pub progress_behind_m: f64,
    /// …and this far ahead of it, m.
    pub progress_ahead_m: f64,
    /// Within this of the route's end there is nothing left to go round: avoidance ends, m.
    pub end_of_route_m: f64,
}

impl Default for AvoidanceConfig {
    /// Avoidance off, with the paper's VFH+ parameters and the thresholds tuned in
    /// `docs/design.md`, ready to be switched on.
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
            max_detour_rad: 110f64.to_radians(),
            progress_behind_m: 0.5,
            progress_ahead_m: 1.0,
            end_of_route_m: 0.05,
        }
    }
}

/// Seconds of waiting before backing up, how far, how fast, and how many times per obstacle.
const WAIT_BEFORE_BACKING_US: u64 = 3_000_000;
const BACK_UP_M: f64 = 0.3;
const BACK_UP_MPS: f64 = 0.05;
const MAX_BACK_UPS: u32 = 3;
/// How long a look-round spin lasts and how fast it turns.
const SPIN_US: u64 = 2_500_000;
const SPIN_RADPS: f64 = 0.6;
const MAX_SPINS: u32 = 3;
/// A target within this of the robot's heading counts as ahead: the first spin turns left, rad.
const FACING_TARGET_RAD: f64 = 0.2;

/// What avoidance decided for this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Decision {
    /// Follow the tracker.
    Track,
    /// Drive this twist instead.
    Steer(Twist),
    /// Stand.
    Stop,
}

/// What avoidance sees of the robot at a tick.
#[derive(Clone, Copy, Debug)]
pub(super) struct Situation {
    pub now: Stamp,
    pub pose: Pose,
    /// The measured forward speed, m/s.
    pub speed_mps: f64,
    /// 1, or `degraded_speed_ratio` while slowed.
    pub speed_ratio: f64,
}

pub(super) struct Avoider {
    pub vfh: Vfh,
    last_good: [Option<Stamp>; MAX_RANGE_SENSORS],
    progress_s_m: f64,
    blocked_s_m: f64,
    last_check: Option<Stamp>,
    target_s_m: f64,
    back_ups: u32,
    spins: u32,
    pub dropped: u32,
}

impl Avoider {
    pub(super) fn new(config: &AvoidanceConfig, at: Point) -> Self {
        Self {
            vfh: Vfh::new(config.vfh, at),
            last_good: [None; MAX_RANGE_SENSORS],
            progress_s_m: 0.0,
            blocked_s_m: 0.0,
            last_check: None,
            target_s_m: 0.0,
            back_ups: 0,
            spins: 0,
            dropped: 0,
        }
    }

    /// Places the robot's progress on `route` afresh (a new route, or a new pose).
    pub(super) fn relocate(&mut self, route: &Route, at: Point) {
        self.progress_s_m = route.project(at, 0.0, route.length_m()).s_m;
        self.last_check = None;
    }

    /// Whether avoidance acts in `mode`.
    pub(super) fn acts_in(mode: Mode) -> bool {
        matches!(
            mode,
            Mode::Tracking | Mode::Settling | Mode::Avoiding(_) | Mode::Stopped(StopReason::Blocked)
        )
    }

    /// The world pose of sensor `i` on a robot at `robot`.
    fn sensor_pose(config: &AvoidanceConfig, robot: Pose, i: usize) -> Pose {
        let a = config.sensors.angles_rad[i];
        let r = config.sensors.mount_radius_m;
        let p = robot.transform_point(r * libm::cos(a), r * libm::sin(a));
        Pose::new(p.x_m, p.y_m, robot.heading_rad + a)
    }

    pub(super) fn on_range(
        &mut self,
        config: &AvoidanceConfig,
        robot: Pose,
        stamp: Stamp,
        sensor: u8,
        range_m: f64,
        events: &mut impl EventSink,
    ) {
        let i = sensor as usize;
        let reading = Range::from_reading(range_m);
        let reason = match reading {
            _ if i >= config.sensors.count => Some(DropReason::UnknownSensor),
            None => Some(DropReason::NonFinite),
            Some(_) if self.last_good[i].is_some_and(|last| stamp < last) => Some(DropReason::OutOfOrder),
            Some(_) => None,
        };
        if let Some(reason) = reason {
            self.dropped += 1;
            return events.emit(stamp, Event::ReadingDropped { sensor: Sensor::Range, reason });
        }
        let Some(range) = reading else { return };
        self.last_good[i] = Some(stamp);
        let s = &config.sensors;
        self.vfh.integrate(
            robot.position(),
            Self::sensor_pose(config, robot, i),
            range,
            s.min_range_m,
            s.max_range_m,
        );
    }

    /// Sensors with no good reading for `stale_after_us` at `now` (`start`: since the run began).
    pub(super) fn faulty_sensors(&self, config: &AvoidanceConfig, now: Stamp, start: Stamp) -> usize {
        (0..config.sensors.count)
            .filter(|&i| now.saturating_sub(self.last_good[i].unwrap_or(start)) > config.stale_after_us)
            .count()
    }

    /// Calls `f(cell centre)` for every cell of certainty ≥ `blocking_certainty` within a square
    /// of half-side `reach_m` around `p` (only that part of the grid is read).
    fn certain_cells_near(&self, config: &AvoidanceConfig, p: Point, reach_m: f64, mut f: impl FnMut(Point)) {
        let grid = self.vfh.grid();
        let centre = grid.cell_of(p);
        let half = libm::ceil(reach_m / grid.cell_m()) as i32;
        let certainty = config.vfh.blocking_certainty;
        grid.for_each_in_window(centre, half, |di, dj, c| {
            if c >= certainty {
                f(grid.cell_centre((centre.0 + di, centre.1 + dj)));
            }
        });
    }

    /// The first arc length in [from, to] whose corridor point is blocked.
    fn first_blocked(&self, config: &AvoidanceConfig, route: &Route, from: f64, to: f64) -> Option<f64> {
        let radius = config.vfh.enlargement_radius_m();
        let half_cell = 0.5 * self.vfh.grid().cell_m();
        // Only cells near the corridor can touch it: a square around the middle of its ends.
        let (a, b) = (route.pose_at(from).position(), route.pose_at(to).position());
        let middle = Point::new(0.5 * (a.x_m + b.x_m), 0.5 * (a.y_m + b.y_m));
        let reach = 0.5 * (to - from) + radius + 2.0 * half_cell;
        let mut first: Option<f64> = None;
        self.certain_cells_near(config, middle, reach, |centre| {
            let projection = route.project(centre, from, to);
            // A cell whose nearest corridor point is the corridor's start lies behind it.
            let behind = to > from && projection.s_m <= from;
            if !behind
                && projection.distance_m <= radius + half_cell
                && first.is_none_or(|f| projection.s_m < f)
            {
                first = Some(projection.s_m);
            }
        });
        first
    }

    /// No certain cell within r of the segment from `a` to `b`.
    fn segment_clear(&self, config: &AvoidanceConfig, a: Point, b: Point) -> bool {
        let reach = config.vfh.enlargement_radius_m();
        let (ex, ey) = (b.x_m - a.x_m, b.y_m - a.y_m);
        let len2 = (ex * ex + ey * ey).max(1e-12);
        let middle = Point::new(a.x_m + 0.5 * ex, a.y_m + 0.5 * ey);
        let mut clear = true;
        self.certain_cells_near(config, middle, 0.5 * libm::sqrt(len2) + reach, |c| {
            let t = (((c.x_m - a.x_m) * ex + (c.y_m - a.y_m) * ey) / len2).clamp(0.0, 1.0);
            if libm::hypot(c.x_m - a.x_m - t * ex, c.y_m - a.y_m - t * ey) < reach {
                clear = false;
            }
        });
        clear
    }

    /// No certain cell within r + the back-up distance behind the robot (its rear half-plane).
    fn rear_clear(&self, config: &AvoidanceConfig, pose: Pose) -> bool {
        let reach = config.vfh.enlargement_radius_m() + BACK_UP_M;
        let mut clear = true;
        self.certain_cells_near(config, pose.position(), reach, |c| {
            let (ahead, left) = pose.to_body(c);
            if ahead < 0.0 && libm::hypot(ahead, left) < reach {
                clear = false;
            }
        });
        clear
    }

    /// Backing up straight, slowly, until `BACK_UP_M` from where it got stuck; then it tries
    /// again to find a way round.
    fn back_up(
        &mut self,
        config: &AvoidanceConfig,
        at: &Situation,
        from: Point,
        supervisor: &mut Supervisor,
        events: &mut impl EventSink,
    ) -> Decision {
        if at.pose.position().distance_to(from) >= BACK_UP_M || !self.rear_clear(config, at.pose) {
            supervisor.apply(at.now, Cause::ManoeuvreDone, events);
            return Decision::Stop;
        }
        Decision::Steer(Twist { v_mps: -BACK_UP_MPS, omega_radps: 0.0 })
    }

    /// Distance from the footprint to the nearest certain cell, m, looked for only as far as it
    /// matters (the slow-down distance); `slow_clearance_m` if none is nearer.
    fn clearance(&self, config: &AvoidanceConfig, robot: Point) -> f64 {
        let reach = config.slow_clearance_m + config.vfh.robot_radius_m;
        let mut nearest = reach;
        self.certain_cells_near(config, robot, reach, |c| nearest = nearest.min(c.distance_to(robot)));
        nearest - config.vfh.robot_radius_m
    }

    /// One tick of avoidance in the supervisor's present mode (module docs).
    pub(super) fn decide(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        at: &Situation,
        supervisor: &mut Supervisor,
        events: &mut impl EventSink,
    ) -> Decision {
        let now = at.now;
        let (behind, ahead) = (config.progress_behind_m, config.progress_ahead_m);
        let projection =
            route.project(at.pose.position(), self.progress_s_m - behind, self.progress_s_m + ahead);
        self.progress_s_m = projection.s_m;
        let due = self.last_check.is_none_or(|last| now.saturating_sub(last) >= CHECK_PERIOD_US);
        let corridor_end = projection.s_m + config.trigger_distance_m;
        if matches!(supervisor.mode(), Mode::Tracking | Mode::Settling) {
            if !due {
                return Decision::Track;
            }
            self.last_check = Some(now);
            let Some(blocked_s) = self.first_blocked(config, route, projection.s_m, corridor_end) else {
                return Decision::Track;
            };
            self.blocked_s_m = blocked_s;
            self.target_s_m = self.free_target(config, route);
            self.back_ups = 0;
            self.spins = 0;
            supervisor.apply(now, Cause::PathBlocked, events);
        }
        match supervisor.mode() {
            Mode::Avoiding(Manoeuvre::BackingUp { from }) => {
                return self.back_up(config, at, from, supervisor, events);
            }
            Mode::Avoiding(Manoeuvre::Spinning { until, omega_radps }) if now < until => {
                return Decision::Steer(Twist { v_mps: 0.0, omega_radps });
            }
            Mode::Avoiding(Manoeuvre::Spinning { .. }) => {
                supervisor.apply(now, Cause::ManoeuvreDone, events);
            }
            _ => {}
        }
        if projection.s_m >= route.length_m() - config.end_of_route_m {
            supervisor.apply(now, Cause::PathClear, events);
            return Decision::Track;
        }
        if due {
            self.last_check = Some(now);
            let passed = projection.s_m > self.blocked_s_m;
            // Rejoining heads for the route half a look-ahead on: that way must be free too.
            let rejoin_at = route.pose_at(projection.s_m + 0.5 * config.lookahead_m).position();
            if let Some(s) = self.first_blocked(config, route, projection.s_m, corridor_end) {
                self.blocked_s_m = self.blocked_s_m.max(s);
                self.target_s_m = self.free_target(config, route);
            } else if passed && self.segment_clear(config, at.pose.position(), rejoin_at) {
                supervisor.apply(now, Cause::PathClear, events);
                return Decision::Track;
            }
        }
        self.steer(config, route, at, supervisor, events)
    }

    /// The first free route point at least `lookahead_m` beyond the blocked one.
    fn free_target(&self, config: &AvoidanceConfig, route: &Route) -> f64 {
        let mut target_s = (self.blocked_s_m + config.lookahead_m).min(route.length_m());
        let step = self.vfh.grid().cell_m();
        while target_s < route.length_m() && self.first_blocked(config, route, target_s, target_s).is_some() {
            target_s = (target_s + step).min(route.length_m());
        }
        target_s
    }

    fn steer(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        at: &Situation,
        supervisor: &mut Supervisor,
        events: &mut impl EventSink,
    ) -> Decision {
        let (now, pose) = (at.now, at.pose);
        let target = route.pose_at(self.target_s_m).position();
        let target_rad = libm::atan2(target.y_m - pose.y_m, target.x_m - pose.x_m);
        let steering = match self.vfh.cycle(pose, at.speed_mps, target_rad) {
            Steering::Direction { sector }
                if libm::fabs(wrap_angle(self.vfh.sector_heading(sector) - target_rad))
                    > config.max_detour_rad =>
            {
                Steering::NoFreeDirection
            }
            other => other,
        };
        let waiting = supervisor.mode() == Mode::Stopped(StopReason::Blocked);
        match steering {
            Steering::NoFreeDirection if !waiting => {
                supervisor.apply(now, Cause::NoWayThrough, events);
                Decision::Stop
            }
            Steering::NoFreeDirection => {
                if now.saturating_sub(supervisor.entered_us()) >= WAIT_BEFORE_BACKING_US {
                    if let Some(recovery) = self.recovery(config, pose, now, target_rad) {
                        supervisor.apply(now, Cause::Recovery(recovery), events);
                    }
                }
                Decision::Stop
            }
            Steering::Direction { sector } => {
                if waiting {
                    supervisor.apply(now, Cause::WayFound, events);
                }
                let error = wrap_angle(self.vfh.sector_heading(sector) - pose.heading_rad);
                let clearance = self.clearance(config, pose.position());
                let v_c = config.cruise_speed_mps;
                let floor = (config.min_speed_mps / v_c).min(1.0);
                let ratio = (clearance / config.slow_clearance_m).clamp(floor, 1.0);
                let v_mps = v_c * ratio * libm::cos(error).max(0.0) * at.speed_ratio;
                Decision::Steer(Twist { v_mps, omega_radps: config.heading_gain_per_s * error })
            }
        }
    }

    /// The next recovery, if any is left: a look-round spin (toward the target, or away on
    /// alternate tries when facing it already), then a back-up if the way behind is clear.
    fn recovery(
        &mut self,
        config: &AvoidanceConfig,
        pose: Pose,
        now: Stamp,
        target_rad: f64,
    ) -> Option<Manoeuvre> {
        if self.spins < MAX_SPINS {
            self.spins += 1;
            let error = wrap_angle(target_rad - pose.heading_rad);
            let toward = if libm::fabs(error) > FACING_TARGET_RAD { error } else { 1.0 };
            let sign = if self.spins % 2 == 0 { -1.0 } else { 1.0 };
            let omega_radps = libm::copysign(SPIN_RADPS, toward) * sign;
            return Some(Manoeuvre::Spinning { until: now + SPIN_US, omega_radps });
        }
        if self.back_ups < MAX_BACK_UPS && self.rear_clear(config, pose) {
            self.back_ups += 1;
            return Some(Manoeuvre::BackingUp { from: pose.position() });
        }
        None
    }
}
