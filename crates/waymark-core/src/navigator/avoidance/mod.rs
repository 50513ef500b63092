//! Avoidance: the navigator's use of VFH+, the range sensors, a local planner and a protective
//! stop, in parts with one concern each (`docs/avoidance.md`):
//! [`health`] (the sensors' readings and faults), [`seen_free`] (what they saw free),
//! [`corridor`] (corridor and trigger geometry), [`offset`] (the route moved aside by what the
//! grid's cells need) and `detour.rs` (driving it),
//! [`bearing`] (an echo's place in its cone), [`choice`] (VFH+'s direction within the dead-end
//! bound), [`planner`] (A* over the inflated grid) and `following.rs` (following its plan),
//! [`recovery`] (spins, back-ups, the retry clock), [`protective`] (the protective field, apart
//! from VFH+) and `guard.rs` (applying it).
//!
//! Inputs: range readings (REP-117) from sensors whose nominal geometry is known, the estimate,
//! the route and the measured speed. Output: the twist to drive, limited by the protective
//! field, and causes raised with the supervisor. Modes are the supervisor's
//! ([`super::supervisor`]); avoidance changes none of its own.
//!
//! - Every finite or ±Inf reading updates the grid at the sensor's estimated pose, its echo where
//!   the neighbours place it ([`bearing`]); a bad one is dropped and reported ([`health`]).
//! - Every `CHECK_PERIOD_US` the route's corridor (half-width r = robot radius + safety
//!   distance) from the robot's progress s to s + `trigger_distance_m` is checked against the
//!   grid's certain cells. While it is free, the tracker drives.
//! - Blocked: avoidance is entered. The target is the first free route point at least
//!   `lookahead_m` beyond the blocked one. The robot follows the offset path toward it
//!   (`detour.rs`); where that path is not clear, or while the ranging is noisy, VFH+ steers
//!   toward it within the dead-end bound ([`choice`]); either way ω = k_h·(φ − θ) and v = v_c·clamp(clearance/`slow_clearance_m`, v_min/v_c, 1)
//!   ·max(0, cos(φ − θ)), clearance the distance from the footprint to the nearest certain cell.
//! - No admissible direction: a local plan over the inflated grid to a route point beyond the
//!   obstacle ([`planner`]); the robot follows it (a carrot up to `PLAN_CARROT_M` ahead on it,
//!   the farthest a straight way reaches with the plan's hard clearance, so that it does not
//!   cut a bend of the path; the same speed law), re-planned every `PLAN_REFRESH_US`, until its
//!   end, then steers again. No plan:
//!   the robot stops in front of the obstacle and retries ([`recovery`]: a plan every
//!   `PLAN_RETRY_US`, spins, back-ups), then gives up after `blocked_retry_us` without progress.
//! - Held still by the protective stop for `HELD_BEFORE_AVOIDING_US` while tracking or settling
//!   (an obstacle in the way the robot drives but off the route's corridor), avoidance is
//!   entered as for a corridor blocked an enlarged radius ahead of the robot's progress (so
//!   that creeping is no passing of it).
//! - Avoidance is left when the robot has passed the blocked point, the corridor ahead and the
//!   way back are free and no fresh reading is −Inf (something within a sensor's minimum range
//!   that the grid may not hold), and an offset path, if one is followed, is back on the route
//!   with the robot within `REJOINED_M` of it; or near the route's end. The reference is then
//!   re-timed.
//! - Whatever the mode, the twist goes through the protective field ([`protective`], applied
//!   in `guard.rs`) before the drive's limits.
//! - The robot's progress along the route is its projection within
//!   [s − `progress_behind_m`, s + `progress_ahead_m`] of the last one.

pub mod bearing;
pub mod choice;
mod config;
pub mod corridor;
mod detour;
mod following;
mod guard;
pub mod health;
pub mod offset;
pub mod planner;
pub mod protective;
pub mod recovery;
pub mod seen_free;

pub use config::{AvoidanceConfig, ErraticRule, RangeSensors, StuckRule, MAX_RANGE_SENSORS};

use super::supervisor::{Cause, Manoeuvre, Mode, Supervisor};
use crate::angle::wrap_angle;
use crate::events::{Event, EventSink, Sensor, StopReason};
use crate::geometry::{Point, Pose};
use crate::kinematics::Twist;
use crate::route::Route;
use crate::vfh::grid::Range;
use crate::vfh::{Steering, Vfh};
use crate::Stamp;
use bearing::ConeOverlap;
use corridor::CertainCells;
use health::RangeHealth;
use offset::OffsetPath;
use planner::Planner;
use recovery::Recovery;
use seen_free::FreeEvidence;

/// How often the corridor ahead is checked, µs.
const CHECK_PERIOD_US: u64 = 50_000;
/// Held still by the protective stop this long while tracking or settling (an obstacle off the
/// corridor, in the way the robot is driving), the robot starts avoiding, µs.
const HELD_BEFORE_AVOIDING_US: u64 = 1_000_000;
/// A command faster than this that the protective stop brings below it holds the robot, m/s.
pub(super) const HELD_MPS: f64 = 0.01;
/// Waiting this long with no way and no plan, the robot starts a recovery manoeuvre, µs.
const WAIT_BEFORE_RECOVERY_US: u64 = 3_000_000;
/// While blocked, a plan is tried this often, µs.
const PLAN_RETRY_US: u64 = 1_000_000;
/// A straight way to the plan's carrot may pass this much nearer a certain cell than the robot
/// already is, m (the robot may stand closer than the plan's clearance; it must not go closer).
const CLEARANCE_SLACK_M: f64 = 0.001;
/// −Inf readings' sensor poses kept for the squeeze rule, at most (the oldest goes; one a
/// sensor until it has moved or turned, `guard::keep_too_close`).
const TOO_CLOSE_KEPT: usize = 128;
/// The protective field remembers near echoes this long, µs.
pub(super) const ECHO_MEMORY_US: u64 = 5_000_000;

/// What avoidance decided for this tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) enum Decision {
    /// Follow the tracker.
    Track,
    /// Drive this twist instead.
    Steer(Twist),
    Stop, // stand
}

/// What avoidance sees of the robot at a tick.
#[derive(Clone, Copy, Debug)]
pub(super) struct Situation<'m> {
    pub now: Stamp,
    /// The magnets the robot knows of (the offset path keeps those it can).
    pub magnets: &'m [Point],
    pub pose: Pose,
    /// The measured forward speed, m/s.
    pub speed_mps: f64,
    /// The measured turn rate, rad/s.
    pub turn_rate_radps: f64,
    /// 1, or `degraded_speed_ratio` while slowed.
    pub speed_ratio: f64,
}

/// The least speed ratio the retry time is stretched for (a ratio is in (0, 1]).
const MIN_SPEED_RATIO: f64 = 0.05;

pub(super) struct Avoider {
    pub vfh: Vfh,
    health: RangeHealth,
    planner: Planner,
    last_plan: Option<Stamp>,
    /// Whether the last plan reached a goal.
    planned: bool,
    /// Where the robot began to follow the plan directly.
    following_from: Point,
    progress_s_m: f64,
    blocked_s_m: f64,
    last_check: Option<Stamp>,
    target_s_m: f64,
    /// The side (+1 left, −1 right) the obstacle is passed on with less offset, if clearly so.
    side: Option<f64>,
    /// The route moved aside as little as the obstacle needs ([`offset`]), while one clears.
    offset: Option<OffsetPath>,
    /// Until when the readings have been too noisy for the offset path (`NOISY_RANGING_SHARE`).
    noisy_until: Stamp,
    /// Whether this tick's command follows the offset path (its turns toward a side −Inf are
    /// eased rather than straightened, `guard.rs`).
    following_offset: bool,
    /// Where the protective stop held the robot long on the offset path: VFH+ steers until
    /// it is `OFFSET_RESUMED_M` from there (`detour.rs`).
    offset_held_at: Option<Point>,
    recovery: Recovery,
    /// Since when the protective stop has held the robot still against its command.
    held_since: Option<Stamp>,
    /// Escaping a −Inf beside the robot that held it (`guard.rs`).
    escaping: Option<guard::Escape>,
    /// The sensor poses of recent −Inf readings (one a sensor until it has moved
    /// `TOO_CLOSE_MOVED_M` or turned `TOO_CLOSE_TURNED_RAD`), for the squeeze rule after the
    /// −Inf has ended (`guard.rs`).
    too_close_seen: heapless::Deque<guard::TooCloseSeen, TOO_CLOSE_KEPT>,
    /// Until when each sensor's −Inf, once braked for as unexplained, stays so while its
    /// latest reading stays a fresh −Inf (`guard.rs`), µs.
    braked_too_close_until: [Stamp; MAX_RANGE_SENSORS],
    overlap: ConeOverlap,
    /// What the recent readings saw free ([`seen_free`]).
    free: FreeEvidence,
    /// For each sensor whose latest reading is −Inf, its cone's samples
    /// ([`health::cone_samples`]) that no recent reading saw free, bit k for sample k.
    unseen_too_close: [u16; MAX_RANGE_SENSORS],
    /// For each sensor whose latest reading is −Inf, whether recent readings saw free its
    /// cone's band within the safety distance ([`guard::band_depth_m`]): its obstacle then lies
    /// beyond, and the squeeze rule does not need it.
    band_free_too_close: [bool; MAX_RANGE_SENSORS],
}

impl Avoider {
    pub(super) fn new(config: &AvoidanceConfig, at: Point) -> Self {
        Self {
            vfh: Vfh::new(config.vfh, at),
            health: RangeHealth::default(),
            planner: Planner::new(),
            last_plan: None,
            planned: false,
            following_from: at,
            progress_s_m: 0.0,
            blocked_s_m: 0.0,
            last_check: None,
            target_s_m: 0.0,
            side: None,
            offset: None,
            noisy_until: 0,
            following_offset: false,
            offset_held_at: None,
            recovery: Recovery::default(),
            held_since: None,
            escaping: None,
            too_close_seen: heapless::Deque::new(),
            braked_too_close_until: [0; MAX_RANGE_SENSORS],
            overlap: ConeOverlap::default(),
            free: FreeEvidence::default(),
            unseen_too_close: [0; MAX_RANGE_SENSORS],
            band_free_too_close: [false; MAX_RANGE_SENSORS],
        }
    }

    /// Whether the protective stop has held the robot still for at least `us` at `now`.
    fn held_for(&self, now: Stamp, us: u64) -> bool {
        self.held_since.is_some_and(|t| now.saturating_sub(t) >= us)
    }

    /// The last local plan, if it reached a goal.
    pub(super) fn plan(&self) -> Option<&planner::Path> {
        self.planned.then(|| self.planner.path())
    }

    /// Readings dropped so far.
    pub(super) fn dropped(&self) -> u32 {
        self.health.dropped
    }

    /// Places the robot's progress on `route` afresh (a new route, or a new pose).
    pub(super) fn relocate(&mut self, route: &Route, at: Point) {
        self.progress_s_m = route.project(at, 0.0, route.length_m()).s_m;
        self.last_check = None;
    }

    /// Where on the route a re-time may put the robot, s from and to (m): within the window
    /// `decide` searches about the progress it tracked, so that a robot leaving a detour nearer
    /// another stretch of the route (a U's other leg) rejoins the stretch it was passing.
    pub(super) fn progress_window(&self, config: &AvoidanceConfig) -> (f64, f64) {
        (self.progress_s_m - config.progress_behind_m, self.progress_s_m + config.progress_ahead_m)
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
        let a = config.sensors.angles_rad.get(i).copied().unwrap_or(0.0);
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
        let pose = Self::sensor_pose(config, robot, sensor as usize);
        let rules = (&config.stuck, &config.erratic);
        let accepted =
            self.health.accept_reporting(&config.sensors, rules, pose, stamp, sensor, range_m, events);
        match accepted {
            Ok(range) => {
                let s = &config.sensors;
                let half_beam = 0.5 * s.beam_width_rad;
                let bearing = self.overlap.place(s, sensor as usize, range, stamp);
                let limits = (s.min_range_m, s.max_range_m);
                self.vfh.integrate(robot.position(), pose, range, limits, (half_beam, bearing));
                if range == Range::TooClose {
                    let band = health::band_samples(s, pose, guard::band_depth_m(config));
                    let band_free = self.free.all_seen(band, half_beam, stamp);
                    self.keep_too_close(config, pose, stamp, band_free);
                    let samples = config.cone_samples(pose);
                    let unseen = self.free.unseen_by(samples, (1, seen_free::MAX_AGE_US), half_beam, stamp);
                    if let Some(mask) = self.unseen_too_close.get_mut(sensor as usize) {
                        *mask = unseen;
                    }
                    if let Some(free) = self.band_free_too_close.get_mut(sensor as usize) {
                        *free = band_free;
                    }
                }
                self.free.record(pose, range, s.max_range_m, stamp);
            }
            Err(reason) => events.emit(stamp, Event::ReadingDropped { sensor: Sensor::Range, reason }),
        }
    }

    /// Sensors with no good reading for `stale_after_us` at `now` (`start`: since the run
    /// began); each that goes stale or recovers is reported once.
    pub(super) fn faulty_sensors(
        &mut self,
        config: &AvoidanceConfig,
        now: Stamp,
        start: Stamp,
        events: &mut impl EventSink,
    ) -> usize {
        self.health.report_stale(&config.sensors, config.stale_after_us, now, start, events)
    }

    fn certain(&self, config: &AvoidanceConfig) -> CertainCells<'_> {
        CertainCells { grid: self.vfh.grid(), certainty: config.vfh.blocking_certainty }
    }

    /// One tick of avoidance in the supervisor's present mode (module docs).
    pub(super) fn decide(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        at: &Situation<'_>,
        supervisor: &mut Supervisor,
        events: &mut impl EventSink,
    ) -> Decision {
        let now = at.now;
        self.following_offset = false;
        let (behind, ahead) = (config.progress_behind_m, config.progress_ahead_m);
        let projection =
            route.project(at.pose.position(), self.progress_s_m - behind, self.progress_s_m + ahead);
        self.progress_s_m = projection.s_m;
        let due = self.last_check.is_none_or(|last| now.saturating_sub(last) >= CHECK_PERIOD_US);
        let corridor_end = projection.s_m + config.trigger_distance_m;
        let radius = config.vfh.enlargement_radius_m();
        if matches!(supervisor.mode(), Mode::Tracking | Mode::Settling) {
            if !due {
                return Decision::Track;
            }
            self.last_check = Some(now);
            let certain = self.certain(config);
            let held = self.held_for(now, HELD_BEFORE_AVOIDING_US);
            let blocked = certain.first_blocked(route, projection.s_m, corridor_end, radius);
            // Held, the obstacle is somewhere in the sweep ahead: the robot has passed it only
            // once it is an enlarged radius on (a robot that merely creeps does not leave at once
            // and enter again at the next check).
            let held_at = projection.s_m + radius;
            let Some(blocked_s) = blocked.or(held.then_some(held_at)) else {
                return Decision::Track;
            };
            self.blocked_s_m = blocked_s;
            self.target_s_m = self.free_target(config, route);
            let stretch = (projection.s_m, self.target_s_m);
            self.side = self.certain(config).easier_side(route, stretch, radius, choice::SIDE_MARGIN_M);
            // A new obstacle: the manoeuvres are available again; the retry clock runs on
            // unless the robot has made progress since it started (re-entering at once, as a
            // robot held in place does, does not reset it).
            self.offset = None;
            self.recovery.new_obstacle();
            self.recovery.watch(now, projection.s_m);
            self.last_plan = None;
            supervisor.apply(now, Cause::PathBlocked, events);
        }
        // The retry time is counted at full speed: slowed to a ratio r, the robot has 1/r of it.
        let retry_us = (config.blocked_retry_us as f64 / at.speed_ratio.max(MIN_SPEED_RATIO)) as u64;
        if self.recovery.exhausted(now, projection.s_m, retry_us) {
            supervisor.apply(now, Cause::GiveUp(StopReason::Blocked), events);
            return Decision::Stop;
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
            let certain = self.certain(config);
            if let Some(s) = certain.first_blocked(route, projection.s_m, corridor_end, radius) {
                self.blocked_s_m = self.blocked_s_m.max(s);
                self.target_s_m = self.free_target(config, route);
                // No side yet (too little of the obstacle seen): decided while still leaving.
                if self.side.is_none() && libm::fabs(projection.lateral_m) < choice::SIDE_UNTIL_OFF_M {
                    let stretch = (projection.s_m, self.target_s_m);
                    self.side =
                        self.certain(config).easier_side(route, stretch, radius, choice::SIDE_MARGIN_M);
                }
            } else if passed
                && self.offset_rejoined(projection.s_m, projection.lateral_m)
                && certain.segment_clear(at.pose.position(), rejoin_at, radius)
                && !self.health.fresh_echoes(now, config.stale_after_us).any(|e| e.too_close)
            {
                supervisor.apply(now, Cause::PathClear, events);
                return Decision::Track;
            }
            self.update_offset(config, route, at, projection.lateral_m);
        }
        if supervisor.mode() == Mode::Avoiding(Manoeuvre::FollowingPlan) {
            return self.follow_plan(config, route, at, supervisor, events);
        }
        self.steer(config, route, at, supervisor, events)
    }

    /// The first free route point at least `lookahead_m` beyond the blocked one.
    fn free_target(&self, config: &AvoidanceConfig, route: &Route) -> f64 {
        let mut target_s = (self.blocked_s_m + config.lookahead_m).min(route.length_m());
        let step = self.vfh.grid().cell_m();
        let certain = self.certain(config);
        let radius = config.vfh.enlargement_radius_m();
        while target_s < route.length_m()
            && certain.first_blocked(route, target_s, target_s, radius).is_some()
        {
            target_s = (target_s + step).min(route.length_m());
        }
        target_s
    }

    /// Backing up straight, slowly, until `BACK_UP_M` from where it got stuck; then it tries
    /// again to find a way round.
    fn back_up(
        &mut self,
        config: &AvoidanceConfig,
        at: &Situation<'_>,
        from: Point,
        supervisor: &mut Supervisor,
        events: &mut impl EventSink,
    ) -> Decision {
        let reach = config.vfh.enlargement_radius_m() + recovery::BACK_UP_M;
        let far_enough = at.pose.position().distance_to(from) >= recovery::BACK_UP_M;
        if far_enough || !self.certain(config).rear_clear(at.pose, reach) {
            supervisor.apply(at.now, Cause::ManoeuvreDone, events);
            return Decision::Stop;
        }
        Decision::Steer(Twist { v_mps: -recovery::BACK_UP_MPS, omega_radps: 0.0 })
    }

    /// The avoiding speed law toward a direction `heading_rad` (module docs).
    fn drive_toward(&self, config: &AvoidanceConfig, at: &Situation<'_>, heading_rad: f64) -> Twist {
        let pose = at.pose;
        let error = wrap_angle(heading_rad - pose.heading_rad);
        let reach = config.slow_clearance_m + config.vfh.robot_radius_m;
        let nearest = self.certain(config).nearest(pose.position(), reach).unwrap_or(reach);
        let clearance = nearest - config.vfh.robot_radius_m;
        let v_c = config.cruise_speed_mps;
        let floor = (config.min_speed_mps / v_c).min(1.0);
        let ratio = (clearance / config.slow_clearance_m).clamp(floor, 1.0);
        let v_mps = v_c * ratio * libm::cos(error).max(0.0) * at.speed_ratio;
        Twist { v_mps, omega_radps: config.heading_gain_per_s * error }
    }

    fn steer(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        at: &Situation<'_>,
        supervisor: &mut Supervisor,
        events: &mut impl EventSink,
    ) -> Decision {
        let (now, pose) = (at.now, at.pose);
        let waiting = supervisor.mode() == Mode::Stopped(StopReason::Blocked);
        let target = route.pose_at(self.target_s_m).position();
        let target_rad = pose.position().bearing_to(target);
        let lateral_m = route.pose_at(self.progress_s_m).to_body(pose.position()).1;
        self.side = choice::side_until_committed(self.side, lateral_m);
        let offset_heading = self.offset_steering(config, route, pose.position(), now);
        self.following_offset = offset_heading.is_some();
        if let Some(heading) = offset_heading {
            if waiting {
                supervisor.apply(now, Cause::WayFound, events);
            }
            return Decision::Steer(self.drive_toward(config, at, heading));
        }
        let bound = config.max_detour_rad;
        match choice::choose_on_side(&mut self.vfh, pose, at.speed_mps, target_rad, bound, self.side) {
            Steering::Direction { sector } => {
                if waiting {
                    supervisor.apply(now, Cause::WayFound, events);
                }
                Decision::Steer(self.drive_toward(config, at, self.vfh.sector_heading(sector)))
            }
            Steering::NoFreeDirection => {
                let period = if waiting { PLAN_RETRY_US } else { 0 };
                if self.refresh_plan(config, route, pose, now, period) {
                    let length_m = self.planner.path().length_m;
                    supervisor.apply(now, Cause::PlanFound { length_m }, events);
                    self.following_from = pose.position();
                    return self.follow_plan(config, route, at, supervisor, events);
                }
                if !waiting {
                    supervisor.apply(now, Cause::NoWayThrough, events);
                } else if now.saturating_sub(supervisor.entered_us()) >= WAIT_BEFORE_RECOVERY_US {
                    let reach = config.vfh.enlargement_radius_m() + recovery::BACK_UP_M;
                    let rear_clear = self.certain(config).rear_clear(pose, reach);
                    if let Some(manoeuvre) = self.recovery.next(pose, now, target_rad, rear_clear) {
                        supervisor.apply(now, Cause::Recovery(manoeuvre), events);
                    }
                }
                Decision::Stop
            }
        }
    }
}

/// Half a grid cell's diagonal: how far from its centre what a cell holds may reach, m.
fn half_diagonal(config: &AvoidanceConfig) -> f64 {
    config.vfh.cell_m * core::f64::consts::FRAC_1_SQRT_2
}

#[cfg(test)]
mod tests;
