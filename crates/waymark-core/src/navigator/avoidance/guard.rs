//! The protective stop as the avoider applies it (module docs of [`super::protective`] for the
//! field itself): the free distance along the arcs the robot will sweep, from the grid's
//! certain cells (squares: checked with the swept radius widened by half their diagonal), the
//! near echoes remembered for `ECHO_MEMORY_US`, the latest raw readings, and
//! each −Inf reading's cone when nothing remembered explains it (and, for a sensor within
//! `STICKY_RAD` of the heading, once braked for, for up to `STICKY_US` while it keeps reading
//! −Inf, however it comes to be explained: an explanation that flickers as the robot turns a
//! little would let it creep in a few centimetres at a time), and an explained one's cone where
//! no recent reading saw it free (`seen_free`: the explaining cell may be a post's far side or
//! its neighbour); no forward turn toward a side
//! sensor's −Inf that would sweep its cone's near region within `TURN_INTO_REACH_M`, and
//! `TURN_INTO_MARGIN_M` sooner than going straight (on the offset path the turn is eased, to
//! straight if need be; VFH+'s is straightened); the squeeze
//! rule (a −Inf counts unless its cone's band within the safety distance, [`band_depth_m`],
//! was seen free: its obstacle then lies beyond); and, when a
//! −Inf beside the robot that nothing explains, or whose cone was not seen free, has held it
//! still for
//! `HELD_BEFORE_TURNING_AWAY_US`, a turn on the spot away from it (safe for a round footprint:
//! the cone then looks elsewhere, the obstacle is ranged from further off or left behind),
//! kept up until going straight is free and then straight on for `ESCAPE_M` at the squeeze
//! speed before the command steers again (VFH+, which does not see a −Inf, would turn the robot
//! straight back into the hold), for `ESCAPE_US` at most.
//!
//! Inputs: the avoidance parameters, the situation (pose, speed, turn rate, time), the twist
//! asked for. Output: the twist limited (m/s, rad/s); `held_since` updated.

use super::protective::{limit_speed, ProtectiveField};
use super::{half_diagonal, health, recovery, AvoidanceConfig, Avoider, Situation, ECHO_MEMORY_US, HELD_MPS};
use crate::angle::wrap_angle;
use crate::geometry::{Point, Pose};
use crate::kinematics::Twist;
use crate::Stamp;

/// Held this long by a −Inf beside it that nothing explains, the robot turns away from it, µs.
pub(super) const HELD_BEFORE_TURNING_AWAY_US: u64 = 500_000;
/// How far the protective field looks at most, m.
const PROTECTIVE_REACH_MAX_M: f64 = 3.0;
/// A sensor within this of the heading looks along the travel: its −Inf is always braked for.
const AHEAD_RAD: f64 = 0.5;
/// A −Inf of a sensor within this of the heading, once braked for, stays so while it lasts.
const STICKY_RAD: f64 = 1.05;
/// …for this long at most, µs.
pub(super) const STICKY_US: u64 = 1_000_000;
/// A turn toward a −Inf beside the robot is straightened when it would reach that cone's near
/// region within this arc length, m…
const TURN_INTO_REACH_M: f64 = 0.2;
/// …and this much sooner than going straight, m.
const TURN_INTO_MARGIN_M: f64 = 0.05;
/// A turn toward a −Inf that reaches its cone sooner is eased to the first of these shares of
/// it that does not (a gentler arc keeps the footprint's side off what an abeam sensor cannot
/// range, where straightening it altogether lets the heading error, and so the turn asked for,
/// grow until it is a spin).
const TURN_EASED: [f64; 5] = [1.0, 0.5, 0.25, 0.125, 0.0625];
/// Turn rates and speeds this close count as one arc, rad/s and m/s.
const SAME_TURN_RADPS: f64 = 0.05;
const SAME_SPEED_MPS: f64 = 0.02;

/// Turned away from a side −Inf, the robot goes straight on this far before the command it is
/// given steers again, m (VFH+, which does not see the −Inf, would turn it back into the hold)…
const ESCAPE_M: f64 = 0.15;
/// …and escapes for this long at most, µs.
const ESCAPE_US: u64 = 3_000_000;

/// A −Inf's cone keeps the squeeze rule on while within its reach for this long after, µs.
const TOO_CLOSE_SQUEEZE_US: u64 = 2_000_000;
/// A −Inf's sensor pose is kept one a sensor, until it has moved this far from the last kept,
/// m, or turned this far, rad.
const TOO_CLOSE_MOVED_M: f64 = 0.02;
const TOO_CLOSE_TURNED_RAD: f64 = 0.02;
/// The band of a −Inf's cone that must be seen free for the squeeze rule to pass it by reaches
/// this much beyond the safety distance: the robot's travel between two readings of a sensor
/// (0.1 s) at 0.5 m/s, m.
const BAND_SLACK_M: f64 = 0.05;

/// The depth of a −Inf's cone band that, seen free, puts its obstacle beyond the safety
/// distance of the footprint (a point t out on a ray α off the sensor's axis is at least
/// t·cos α from the rim), plus `BAND_SLACK_M`, m.
pub(super) fn band_depth_m(config: &AvoidanceConfig) -> f64 {
    let half = 0.5 * config.sensors.beam_width_rad;
    (config.vfh.safety_distance_m + BAND_SLACK_M) / libm::cos(half)
}

/// The most points a kept −Inf's squeeze test looks at (its cone's samples).
const SQUEEZE_SAMPLES: usize = 12;

/// A −Inf reading kept for the squeeze rule after it has ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct TooCloseSeen {
    /// The sensor's pose (m, rad).
    pub sensor: Pose,
    /// When, µs.
    pub stamp: Stamp,
    /// Whether its cone's band within [`band_depth_m`] was seen free.
    pub band_free: bool,
    /// Where its obstacle may be, world frame (m): the cone's samples, or those beyond the band
    /// when the band was seen free; worked out once, as the pose is fixed.
    samples: [Point; SQUEEZE_SAMPLES],
    sample_count: usize,
}

impl TooCloseSeen {
    pub(super) fn new(config: &AvoidanceConfig, sensor: Pose, stamp: Stamp, band_free: bool) -> Self {
        let mut samples = [Point::new(0.0, 0.0); SQUEEZE_SAMPLES];
        let mut sample_count = 0;
        let mut keep = |p: Point| {
            if let Some(slot) = samples.get_mut(sample_count) {
                *slot = p;
                sample_count += 1;
            }
        };
        if band_free {
            health::beyond_band_samples(&config.sensors, sensor, band_depth_m(config)).for_each(&mut keep);
        } else {
            config.cone_samples(sensor).for_each(&mut keep);
        }
        Self { sensor, stamp, band_free, samples, sample_count }
    }

    /// Whether any of its samples lies nearer than `reach_m` to `p`.
    fn near(&self, p: Point, reach_m: f64) -> bool {
        self.samples[..self.sample_count].iter().any(|q| q.is_nearer_than(p, reach_m))
    }
}

/// An escape from a −Inf beside the robot that held it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Escape {
    /// The side of the −Inf (the sign of its bearing).
    side: f64,
    since: crate::Stamp,
    /// Where it began to go straight.
    from: Option<Point>,
}

impl Escape {
    /// An escape from a −Inf on `side` (the sign of its bearing) that began at `since`.
    pub(super) fn new(side: f64, since: crate::Stamp) -> Self {
        Self { side, since, from: None }
    }
}

/// A turn on the spot away from `side`.
fn turn_away(side: f64) -> Twist {
    Twist { v_mps: 0.0, omega_radps: -libm::copysign(recovery::SPIN_RADPS, side) }
}

/// What the protective field made of one command.
struct Limited {
    /// The command, limited.
    twist: Twist,
    /// The side (the sign of its bearing) of a −Inf beside the robot braked for: one that nothing
    /// explains, or whose cone was not seen free.
    unexplained_side: Option<f64>,
    /// Sensors (bit i) whose −Inf was braked for, and those whose fresh reading is −Inf.
    braked: u32,
    too_close: u32,
}

impl Avoider {
    /// The protective field of this robot (module docs of [`protective`]).
    fn field(config: &AvoidanceConfig) -> ProtectiveField {
        ProtectiveField {
            swept_radius_m: config.vfh.robot_radius_m + config.min_gap_m,
            margin_m: config.protective_margin_m,
            decel_mps2: config.protective_decel_mps2,
        }
    }

    /// `twist` limited by the protective field and the squeeze rule at `now` (module docs of
    /// [`protective`]). Two arcs are checked: the command's, at the robot's present speed when
    /// that is the greater (a robot told to stop still travels), and the one the robot is on
    /// now (its wheels take time to change it).
    pub(in crate::navigator) fn protect(
        &mut self,
        config: &AvoidanceConfig,
        at: &Situation,
        twist: Twist,
    ) -> Twist {
        // The −Inf poses kept for the squeeze rule that have aged out (oldest first, but for
        // renewals, which only make one last longer).
        while self
            .too_close_seen
            .front()
            .is_some_and(|seen| at.now.saturating_sub(seen.stamp) > TOO_CLOSE_SQUEEZE_US)
        {
            self.too_close_seen.pop_front();
        }
        if let Some(escaping) = self.escape(config, at, twist) {
            return escaping;
        }
        let twist = self.no_turn_into_unranged(config, at, twist);
        let Limited { twist: limited, unexplained_side, braked, too_close } =
            self.protective_limit(config, at, twist);
        // A −Inf once braked for stays so for up to `STICKY_US` while its sensor keeps reading
        // −Inf: an explanation that comes and goes as the robot turns a little must not let it
        // creep in.
        for (i, until) in self.braked_too_close_until.iter_mut().enumerate() {
            if too_close & (1 << i) == 0 {
                *until = 0;
            } else if braked & (1 << i) != 0 && *until <= at.now {
                *until = at.now.saturating_add(STICKY_US);
            }
        }
        // Held: asked to move and limited to a stand. The hold ends when the robot is no longer
        // asked to move, or a command is let through and the robot moves; not at the first tick
        // one is let through (commands that alternate between one the field stops and one it
        // lets by, faster than the wheels answer, leave the robot standing, and must not keep it
        // from turning away).
        let asked_to_move = libm::fabs(twist.v_mps) > HELD_MPS;
        let held = asked_to_move && libm::fabs(limited.v_mps) <= HELD_MPS;
        let moving = libm::fabs(at.speed_mps) > HELD_MPS;
        self.held_since = if held {
            self.held_since.or(Some(at.now))
        } else if moving || !asked_to_move {
            None
        } else {
            self.held_since
        };
        let held_long = self.held_for(at.now, HELD_BEFORE_TURNING_AWAY_US);
        match unexplained_side.filter(|_| held_long) {
            // Held by a −Inf beside it braked for: turn on the spot away from it, then drive on
            // straight (`escape`).
            Some(side) => {
                self.escaping = Some(Escape::new(side, at.now));
                self.held_since = None;
                turn_away(side)
            }
            None => limited,
        }
    }

    /// While escaping a −Inf beside the robot (`Escape`): turn away on the spot until going
    /// straight at the squeeze speed is free, then go straight `ESCAPE_M`, protected as any
    /// command; `None` once done, after `ESCAPE_US`, or when the command is no longer to drive
    /// forward.
    fn escape(&mut self, config: &AvoidanceConfig, at: &Situation, twist: Twist) -> Option<Twist> {
        let escaping = self.escaping?;
        let here = at.pose.position();
        let done = at.now.saturating_sub(escaping.since) >= ESCAPE_US
            || escaping.from.is_some_and(|from| from.distance_to(here) >= ESCAPE_M)
            || twist.v_mps <= HELD_MPS;
        if done {
            self.escaping = None;
            return None;
        }
        let straight = Twist { v_mps: config.squeeze_speed_mps.min(twist.v_mps), omega_radps: 0.0 };
        let limited = self.protective_limit(config, at, straight).twist;
        if limited.v_mps > HELD_MPS {
            self.escaping = Some(Escape { from: escaping.from.or(Some(here)), ..escaping });
            Some(limited)
        } else {
            Some(turn_away(escaping.side))
        }
    }

    /// Driving forward and turning toward a side sensor that reads −Inf, explained or not: a
    /// turn that would bring the footprint into that cone's near region sooner than going
    /// straight would is eased to the sharpest of `TURN_EASED` of it that does not, straight if
    /// none. What the sensor cannot range may lie there (an explanation is a cell, which may
    /// hold the far side of a post); the command then meets the protective field as any other.
    fn no_turn_into_unranged(&self, config: &AvoidanceConfig, at: &Situation, twist: Twist) -> Twist {
        if twist.v_mps <= HELD_MPS || twist.omega_radps == 0.0 {
            return twist;
        }
        let field = Self::field(config);
        let straight = field.sweep(at.pose, Twist { omega_radps: 0.0, ..twist });
        let reaches_sooner = |omega_radps: f64| {
            let turning = field.sweep(at.pose, Twist { omega_radps, ..twist });
            self.health.fresh_echoes_of(at.now, config.stale_after_us).any(|(_, echo)| {
                let bearing = wrap_angle(echo.sensor.heading_rad - at.pose.heading_rad);
                echo.too_close
                    && libm::fabs(bearing) > AHEAD_RAD
                    && bearing * omega_radps > 0.0
                    && config.cone_samples(echo.sensor).any(|p| {
                        let into = turning.contact(p).unwrap_or(f64::INFINITY);
                        into < TURN_INTO_REACH_M
                            && into + TURN_INTO_MARGIN_M < straight.contact(p).unwrap_or(f64::INFINITY)
                    })
            })
        };
        // Eased only on the offset path (VFH+'s directions jump: eased, its turns toward a −Inf
        // alternated with the path's, tick by tick, in clutter, and the robot stood).
        let shares = if self.following_offset { &TURN_EASED[..] } else { &TURN_EASED[..1] };
        let omega_radps = shares
            .iter()
            .map(|share| share * twist.omega_radps)
            .find(|&omega| !reaches_sooner(omega))
            .unwrap_or(0.0);
        Twist { omega_radps, ..twist }
    }

    /// The limited twist and what the fresh −Inf readings did (`Limited`).
    fn protective_limit(&self, config: &AvoidanceConfig, at: &Situation, twist: Twist) -> Limited {
        let (pose, now) = (at.pose, at.now);
        let field = Self::field(config);
        let sweep = if libm::fabs(at.speed_mps) > libm::fabs(twist.v_mps) {
            Twist { v_mps: at.speed_mps, omega_radps: twist.omega_radps }
        } else {
            twist
        };
        let current = Twist { v_mps: at.speed_mps, omega_radps: at.turn_rate_radps };
        let reach = field.reach_m(libm::fabs(sweep.v_mps)).min(PROTECTIVE_REACH_MAX_M);
        let near = reach + field.swept_radius_m;
        let mut free = reach;
        // The arc the robot is on now, when it differs from the command's.
        let differs = libm::fabs(current.omega_radps - sweep.omega_radps) > SAME_TURN_RADPS
            || libm::fabs(current.v_mps - sweep.v_mps) > SAME_SPEED_MPS;
        let count = if differs { 2 } else { 1 };
        let commanded = field.sweep(pose, sweep);
        let arcs = [commanded, if differs { field.sweep(pose, current) } else { commanded }];
        let arcs = &arcs[..count];
        // A certain cell is a square: what it holds may reach its corners, half a diagonal from
        // the centre the grid gives.
        let half_diagonal_m = half_diagonal(config);
        let cell_arcs = [arcs[0].widened(half_diagonal_m), arcs[count - 1].widened(half_diagonal_m)];
        let cell_arcs = &cell_arcs[..count];
        let here = pose.position();
        let mut hit_with = |p: Point, arcs: &[super::protective::Sweep], near: f64| {
            // Beyond the reach plus the swept radius nothing is hit within the reach.
            if libm::fabs(p.x_m - here.x_m) <= near && libm::fabs(p.y_m - here.y_m) <= near {
                for arc in arcs {
                    if let Some(s) = arc.contact(p) {
                        free = free.min(s);
                    }
                }
            }
        };
        let squeeze_reach = config.vfh.enlargement_radius_m();
        let mut squeezed = false;
        self.certain(config).near(here, near + half_diagonal_m, |c| {
            squeezed |= c.is_within(here, squeeze_reach);
            hit_with(c, cell_arcs, near + half_diagonal_m);
        });
        let mut hit = |p: Point| hit_with(p, arcs, near);
        let near2 = near * near;
        let recent = || {
            self.health.recent_echoes(now, ECHO_MEMORY_US).filter(move |e| {
                let (dx, dy) = (e.at.x_m - here.x_m, e.at.y_m - here.y_m);
                dx * dx + dy * dy <= near2
            })
        };
        // An echo's obstacle lies somewhere on the arc across the cone at its range.
        for e in recent() {
            hit(e.at);
            squeezed |= e.at.is_nearer_than(here, squeeze_reach);
        }
        let mut unexplained_side = None;
        let (mut braked, mut too_close) = (0u32, 0u32);
        for (i, echo) in self.health.fresh_echoes_of(now, config.stale_after_us) {
            if !echo.too_close {
                echo.arc.iter().for_each(|p| hit(*p));
                continue;
            }
            // Something within the minimum range of the rim may be within the safety distance,
            // unless recent readings saw free the cone's band that deep.
            squeezed |= !self.band_free_too_close[i];
            too_close |= 1 << i;
            let bearing = wrap_angle(echo.sensor.heading_rad - pose.heading_rad);
            // −Inf that nothing remembered explains: something may be anywhere in the cone
            // within the minimum range; brake if the sweep reaches any of it. Explained by a
            // cell, which may hold a post's far side or its neighbour: brake for what no recent
            // reading saw free in the cone (`seen_free`). Held so beside the robot, it turns away.
            let unexplained =
                now < self.braked_too_close_until[i] || !self.explained(config, &echo, pose, recent());
            let brake_for = if unexplained { u16::MAX } else { self.unseen_too_close[i] };
            if unexplained && libm::fabs(bearing) < STICKY_RAD {
                braked |= 1 << i;
            }
            if brake_for != 0 && libm::fabs(bearing) > AHEAD_RAD {
                unexplained_side = Some(bearing);
            }
            config
                .cone_samples(echo.sensor)
                .enumerate()
                .filter(|(k, _)| brake_for & (1 << k) != 0)
                .for_each(|(_, p)| hit(p));
        }
        // What a −Inf read in the last `TOO_CLOSE_SQUEEZE_US` was near may still be within the
        // safety distance once the reading has ended (passed, behind the sensors).
        squeezed |= self.too_close_seen.iter().any(|seen| {
            now.saturating_sub(seen.stamp) <= TOO_CLOSE_SQUEEZE_US && seen.near(here, squeeze_reach)
        });
        let mut limit = field.speed_limit(free, at.speed_mps);
        if squeezed {
            limit = limit.min(config.squeeze_speed_mps);
        }
        Limited { twist: limit_speed(twist, limit, at.speed_mps), unexplained_side, braked, too_close }
    }

    /// Whether a −Inf `echo` is explained by something remembered in its cone within the
    /// minimum range (a near echo, or a certain cell within a cell's diagonal of that region:
    /// −Inf puts nothing in the grid, so such a cell was an echo once). A sensor looking along
    /// the travel is never explained away: what it cannot range lies ahead.
    fn explained(
        &self,
        config: &AvoidanceConfig,
        echo: &health::Echo,
        pose: Pose,
        mut recent: impl Iterator<Item = health::Echo>,
    ) -> bool {
        let sensors = &config.sensors;
        if libm::fabs(wrap_angle(echo.sensor.heading_rad - pose.heading_rad)) <= AHEAD_RAD {
            return false;
        }
        if recent.any(|e| health::in_cone(sensors, echo.sensor, e.at, 0.0)) {
            return true;
        }
        let inside = sensors.min_range_m * (1.0 + libm::sin(0.5 * sensors.beam_width_rad));
        // A cell holds the face of an obstacle that echoed; the obstacle may reach a cell's
        // diagonal beyond it (a post or box larger than a cell, whose unechoed part is what a
        // neighbouring cone cannot range).
        let cell_slack = 2.0 * half_diagonal(config);
        let mut explained = false;
        self.certain(config).near(echo.sensor.position(), inside + cell_slack, |c| {
            explained |= health::in_cone(sensors, echo.sensor, c, cell_slack);
        });
        explained
    }
}

impl Avoider {
    /// Keeps a −Inf reading's sensor pose, unless one kept lies within `TOO_CLOSE_MOVED_M` of
    /// it, facing within `TOO_CLOSE_TURNED_RAD` of its way (that one then takes this reading's
    /// stamp and band evidence).
    pub(super) fn keep_too_close(
        &mut self,
        config: &AvoidanceConfig,
        sensor: Pose,
        stamp: Stamp,
        band_free: bool,
    ) {
        let same = |kept: &TooCloseSeen| {
            kept.sensor.position().distance_to(sensor.position()) < TOO_CLOSE_MOVED_M
                && libm::fabs(wrap_angle(kept.sensor.heading_rad - sensor.heading_rad)) < TOO_CLOSE_TURNED_RAD
        };
        if let Some(kept) = self.too_close_seen.iter_mut().find(|k| same(k)) {
            if kept.band_free == band_free {
                kept.stamp = stamp;
            } else {
                *kept = TooCloseSeen::new(config, kept.sensor, stamp, band_free);
            }
            return;
        }
        let seen = TooCloseSeen::new(config, sensor, stamp, band_free);
        if self.too_close_seen.is_full() {
            self.too_close_seen.pop_front();
        }
        let _ = self.too_close_seen.push_back(seen);
    }
}
