//! Avoidance: the navigator's use of VFH+ and the range sensors.
//!
//! Inputs: range readings (REP-117) from sensors whose nominal geometry is known, the estimate,
//! the route and the tracker's command. Output: the twist to drive, and events.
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
//!   free; the navigator then re-times the reference from where the robot is.
//! - No free direction, or only one more than `max_detour_rad` from the target's (a dead end:
//!   the way round would leave the route behind): the robot stops and waits, and says so; it
//!   resumes when a direction opens.
//! - Waiting `WAIT_BEFORE_BACKING_US` with no way forward, the robot recovers as Nav2 does:
//!   first it turns on the spot for `SPIN_US` (safe for a round footprint; the sonars look
//!   again and clear what they no longer see), at most `MAX_SPINS` times; then it backs up
//!   `BACK_UP_M` slowly if the grid shows nothing behind it, at most `MAX_BACK_UPS` times per
//!   obstacle; after that it waits where it is, stopped.
//! - A NaN reading is dropped, counted and reported. A sensor with no good reading for
//!   `stale_after_us` (silent, or NaN all that time) is faulty: one or more slow the robot
//!   down, more than `max_faulty_sensors` stop it.

use crate::angle::wrap_angle;
use crate::events::{DropReason, Event, EventSink, Sensor, SlowReason, StopReason};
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
    pub count: usize,
    pub angles_rad: [f64; MAX_RANGE_SENSORS],
    pub mount_radius_m: f64,
    pub min_range_m: f64,
    pub max_range_m: f64,
}

/// Avoidance parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AvoidanceConfig {
    pub enabled: bool,
    pub vfh: VfhConfig,
    pub sensors: RangeSensors,
    pub trigger_distance_m: f64,
    pub lookahead_m: f64,
    pub slow_clearance_m: f64,
    pub min_speed_mps: f64,
    pub cruise_speed_mps: f64,
    pub heading_gain_per_s: f64,
    pub stale_after_us: u64,
    pub max_faulty_sensors: usize,
    /// A free direction further than this from the target's is no way through: the robot
    /// stops and waits rather than wander away from its route (a dead end), rad.
    pub max_detour_rad: f64,
}

impl AvoidanceConfig {
    /// Avoidance switched off (the paper's VFH+ parameters kept, for a later switch on).
    pub fn disabled() -> Self {
        Self {
            enabled: false,
            vfh: VfhConfig {
                grid_cells: 81,
                cell_m: 0.1,
                window_cells: 33,
                sectors: 72,
                wide_opening_sectors: 16,
                weights: crate::vfh::CostWeights { target: 5.0, current: 2.0, previous: 2.0 },
                robot_radius_m: 0.3,
                safety_distance_m: 0.1,
                threshold_low: 2000.0,
                threshold_high: 4000.0,
                blocking_certainty: 3,
                b_per_m2: 1.0,
                max_turn_rate_radps: 2.0,
            },
            sensors: RangeSensors {
                count: 0,
                angles_rad: [0.0; MAX_RANGE_SENSORS],
                mount_radius_m: 0.3,
                min_range_m: 0.3,
                max_range_m: 4.0,
            },
            trigger_distance_m: 1.0,
            lookahead_m: 1.5,
            slow_clearance_m: 0.6,
            min_speed_mps: 0.05,
            cruise_speed_mps: 0.2,
            heading_gain_per_s: 2.0,
            stale_after_us: 500_000,
            max_faulty_sensors: 4,
            max_detour_rad: 110f64.to_radians(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Mode {
    Following,
    Avoiding,
    /// No way forward since the stamp.
    Waiting {
        since: Stamp,
    },
    /// Backing away from where it got stuck, from that position.
    BackingUp {
        from: Point,
    },
    /// Turning on the spot (safe for a round footprint) so the sonars look again, until then.
    Spinning {
        until: Stamp,
        omega_radps: f64,
    },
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

/// What avoidance decided for this tick.
pub(super) enum Decision {
    /// Follow the tracker (speed scaled by `clock_rate` via the reference clock).
    Track { degraded: bool },
    /// Drive this twist instead.
    Steer(Twist),
    /// Stop.
    Stop,
    /// Back on the route: re-time the reference, then track.
    Rejoin,
}

pub(super) struct Avoider {
    pub vfh: Vfh,
    mode: Mode,
    last_good: [Option<Stamp>; MAX_RANGE_SENSORS],
    progress_s_m: f64,
    blocked_s_m: f64,
    last_check: Option<Stamp>,
    target_s_m: f64,
    degraded: bool,
    faulty_stop: bool,
    back_ups: u32,
    spins: u32,
    pub dropped: u32,
}

impl Avoider {
    pub(super) fn new(config: &AvoidanceConfig, at: Point) -> Self {
        Self {
            vfh: Vfh::new(config.vfh, at),
            mode: Mode::Following,
            last_good: [None; MAX_RANGE_SENSORS],
            progress_s_m: 0.0,
            blocked_s_m: 0.0,
            last_check: None,
            target_s_m: 0.0,
            degraded: false,
            faulty_stop: false,
            back_ups: 0,
            spins: 0,
            dropped: 0,
        }
    }

    pub(super) fn is_avoiding(&self) -> bool {
        self.mode != Mode::Following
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
            _ if i >= config.sensors.count => Some(DropReason::NotUsedInMode),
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

    fn faulty_sensors(&self, config: &AvoidanceConfig, now: Stamp, start: Stamp) -> usize {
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
        now: Stamp,
        pose: Pose,
        from: Point,
        events: &mut impl EventSink,
    ) -> Decision {
        if pose.position().distance_to(from) >= BACK_UP_M || !self.rear_clear(config, pose) {
            self.mode = Mode::Avoiding;
            events.emit(now, Event::Resumed);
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

    #[allow(clippy::too_many_arguments)]
    pub(super) fn decide(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        now: Stamp,
        start: Stamp,
        pose: Pose,
        speed_mps: f64,
        events: &mut impl EventSink,
    ) -> Decision {
        let faulty = self.faulty_sensors(config, now, start);
        let reason = SlowReason::RangeSensorsDegraded;
        if (faulty > 0) != self.degraded {
            self.degraded = faulty > 0;
            events.emit(
                now,
                if self.degraded { Event::Slowed { reason } } else { Event::Recovered { reason } },
            );
        }
        if (faulty > config.max_faulty_sensors) != self.faulty_stop {
            self.faulty_stop = faulty > config.max_faulty_sensors;
            events.emit(
                now,
                if self.faulty_stop {
                    Event::Stopped { reason: StopReason::RangeSensorsFaulty }
                } else {
                    Event::Resumed
                },
            );
        }
        if self.faulty_stop {
            return Decision::Stop;
        }
        let projection = route.project(pose.position(), self.progress_s_m - 0.5, self.progress_s_m + 1.0);
        self.progress_s_m = projection.s_m;
        let due = self.last_check.is_none_or(|last| now.saturating_sub(last) >= CHECK_PERIOD_US);
        if self.mode == Mode::Following {
            if !due {
                return Decision::Track { degraded: self.degraded };
            }
            self.last_check = Some(now);
            let ahead =
                self.first_blocked(config, route, projection.s_m, projection.s_m + config.trigger_distance_m);
            let Some(blocked_s) = ahead else { return Decision::Track { degraded: self.degraded } };
            self.blocked_s_m = blocked_s;
            self.target_s_m = self.free_target(config, route);
            self.mode = Mode::Avoiding;
            events.emit(now, Event::AvoidanceEntered);
        }
        if let Mode::BackingUp { from } = self.mode {
            return self.back_up(config, now, pose, from, events);
        }
        if let Mode::Spinning { until, omega_radps } = self.mode {
            if now < until {
                return Decision::Steer(Twist { v_mps: 0.0, omega_radps });
            }
            self.mode = Mode::Avoiding;
        }
        if projection.s_m >= route.length_m() - 0.05 {
            // At the end of the route there is nothing left to go round.
            self.mode = Mode::Following;
            events.emit(now, Event::AvoidanceLeft);
            return Decision::Rejoin;
        }
        if due {
            self.last_check = Some(now);
            let passed = projection.s_m > self.blocked_s_m;
            let ahead =
                self.first_blocked(config, route, projection.s_m, projection.s_m + config.trigger_distance_m);
            // Rejoining heads for the route half a look-ahead on: that way must be free too.
            let rejoin_at = route.pose_at(projection.s_m + 0.5 * config.lookahead_m).position();
            if let Some(s) = ahead {
                self.blocked_s_m = self.blocked_s_m.max(s);
                self.target_s_m = self.free_target(config, route);
            } else if passed && self.segment_clear(config, pose.position(), rejoin_at) {
                self.mode = Mode::Following;
                self.back_ups = 0;
                self.spins = 0;
                events.emit(now, Event::AvoidanceLeft);
                return Decision::Rejoin;
            }
        }
        self.steer(config, route, now, pose, speed_mps, events)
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
        now: Stamp,
        pose: Pose,
        speed_mps: f64,
        events: &mut impl EventSink,
    ) -> Decision {
        let target = route.pose_at(self.target_s_m).position();
        let target_rad = libm::atan2(target.y_m - pose.y_m, target.x_m - pose.x_m);
        let steering = match self.vfh.cycle(pose, speed_mps, target_rad) {
            Steering::Direction { sector }
                if libm::fabs(wrap_angle(self.vfh.sector_heading(sector) - target_rad))
                    > config.max_detour_rad =>
            {
                Steering::NoFreeDirection
            }
            other => other,
        };
        match steering {
            Steering::NoFreeDirection => match self.mode {
                Mode::Waiting { since } if now.saturating_sub(since) >= WAIT_BEFORE_BACKING_US => {
                    if self.spins < MAX_SPINS {
                        // Turn toward the target, or away on alternate tries if facing it already.
                        self.spins += 1;
                        let error = wrap_angle(target_rad - pose.heading_rad);
                        let toward = if libm::fabs(error) > 0.2 { error } else { 1.0 };
                        let sign = if self.spins % 2 == 0 { -1.0 } else { 1.0 };
                        let omega_radps = libm::copysign(SPIN_RADPS, toward) * sign;
                        self.mode = Mode::Spinning { until: now + SPIN_US, omega_radps };
                        events.emit(now, Event::LookingRound);
                    } else if self.back_ups < MAX_BACK_UPS && self.rear_clear(config, pose) {
                        self.back_ups += 1;
                        self.mode = Mode::BackingUp { from: pose.position() };
                        events.emit(now, Event::BackingUp);
                    }
                    Decision::Stop
                }
                Mode::Waiting { .. } => Decision::Stop,
                _ => {
                    self.mode = Mode::Waiting { since: now };
                    events.emit(now, Event::Stopped { reason: StopReason::Blocked });
                    Decision::Stop
                }
            },
            Steering::Direction { sector } => {
                if let Mode::Waiting { .. } = self.mode {
                    self.mode = Mode::Avoiding;
                    events.emit(now, Event::Resumed);
                }
                let error = wrap_angle(self.vfh.sector_heading(sector) - pose.heading_rad);
                let clearance = self.clearance(config, pose.position());
                let v_c = config.cruise_speed_mps;
                let ratio = (clearance / config.slow_clearance_m).clamp(config.min_speed_mps / v_c, 1.0);
                let v_mps = v_c * ratio * libm::cos(error).max(0.0) * if self.degraded { 0.5 } else { 1.0 };
                Decision::Steer(Twist { v_mps, omega_radps: config.heading_gain_per_s * error })
            }
        }
    }
}
