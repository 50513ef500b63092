//! The range sensors' health and their latest echoes.
//!
//! Inputs: range readings (REP-117: metres, +Inf no echo, −Inf closer than `min_range_m`, NaN
//! erroneous), stamped (µs), with the sensor's index and its estimated world pose. Outputs: the
//! reading to put in the grid, or why it was dropped; the count of faulty sensors; the latest
//! echo of each sensor as a world point, for the protective stop.
//!
//! - Dropped, counted and reported: NaN (`non_finite`), a sensor index beyond the configured
//!   count (`unknown_sensor`), a reading older than that sensor's last good one (`out_of_order`).
//! - A sensor with no good reading for `stale_after_us` (silent, or NaN all that time) is faulty.
//! - A sensor reading one finite value while it moves ([`StuckRule`]) is stuck: its readings
//!   are dropped (`stuck`) until the value changes, so it goes stale and counts as faulty.
//! - A sensor whose readings keep jumping ([`ErraticRule`]: phantom echoes, a loose transducer)
//!   is erratic: its readings are dropped (`erratic`) until it calms, so it goes stale too.
//!   Phantoms then cannot hide an obstacle: a sensor that mostly reads phantoms is not trusted,
//!   and a few phantoms among true echoes leave the near echoes remembered for the protective
//!   stop in place.
//! - The latest echo: a finite range's point on the acoustic axis; −Inf's point at `min_range_m`
//!   on the axis, marked too close (the obstacle is nearer still); +Inf clears it.
//! - Recent near echoes: the last `RECENT_ECHOES` finite echoes within `NEAR_ECHO_M` of their
//!   sensor, as world points. A sonar reads −Inf within `min_range_m`, so an obstacle the robot
//!   passes closely was last seen as such an echo; the protective stop remembers it. A sensor's
//!   echo within `SAME_ECHO_M` of its last remembered one renews that one.

use super::config::{ErraticRule, RangeSensors, StuckRule, MAX_RANGE_SENSORS};
use crate::events::{DropReason, Event, EventSink};
use crate::geometry::{Point, Pose};
use crate::navigator::health::Fault;
use crate::vfh::grid::Range;
use crate::Stamp;

/// A sensor's latest echo.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Echo {
    /// When it was read, µs.
    pub stamp: Stamp,
    /// Where, on the acoustic axis (world frame), m.
    pub at: Point,
    /// −Inf: the obstacle is nearer than `at`.
    pub too_close: bool,
    /// The sensor's pose when it read this (world frame).
    pub sensor: Pose,
    /// Where on the arc across the cone at that range the obstacle may be ([`arc_samples`]).
    pub arc: [Point; ARC_SAMPLES],
}

impl Echo {
    fn new(sensors: &RangeSensors, sensor: Pose, stamp: Stamp, range_m: f64, too_close: bool) -> Self {
        let mut arc = [sensor.position(); ARC_SAMPLES];
        for (slot, p) in arc.iter_mut().zip(arc_samples(sensors, sensor, range_m)) {
            *slot = p;
        }
        Self { stamp, at: sensor.transform_point(range_m, 0.0), too_close, sensor, arc }
    }
}

/// Points an echo's arc is sampled at: both edges of the cone and its axis.
pub const ARC_SAMPLES: usize = 3;

/// How many recent near echoes are remembered.
pub const RECENT_ECHOES: usize = 128;
/// Echoes nearer their sensor than this are remembered, m.
pub const NEAR_ECHO_M: f64 = 0.8;
/// A sensor's echo this near its last remembered one renews it instead of taking a place, m.
pub const SAME_ECHO_M: f64 = 0.05;

/// One sensor's run of equal readings.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct StuckWatch {
    value: f64,
    repeats: u32,
    /// The sensor's pose at the first of the equal readings.
    first: Option<Pose>,
    stuck: bool,
}

impl StuckWatch {
    /// One reading from `pose`: whether the sensor is stuck.
    fn reading(&mut self, rule: &StuckRule, range_m: f64, pose: Pose) -> bool {
        let first = match self.first {
            Some(first) if range_m.is_finite() && range_m == self.value => first,
            _ => {
                *self = Self { value: range_m, repeats: 1, first: Some(pose), stuck: false };
                return false;
            }
        };
        self.repeats = self.repeats.saturating_add(1);
        let (along, _) = first.to_body(pose.position());
        let turned = libm::fabs(crate::angle::angle_diff(pose.heading_rad, first.heading_rad));
        let moved = libm::fabs(along) >= rule.axis_m || turned >= rule.turn_rad;
        self.stuck |= self.repeats >= rule.readings && moved;
        self.stuck
    }
}

/// The readings whose jumps the erratic rule counts, a sensor's last this many.
pub const JUMP_HISTORY: u32 = u32::BITS;

/// One sensor's last 32 readings: which jumped.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct ErraticWatch {
    last: Option<(f64, Pose)>,
    jumps: u32,
    erratic: bool,
}

impl ErraticWatch {
    /// One reading (NaN excluded) from `pose`: whether the sensor is erratic.
    fn reading(&mut self, rule: &ErraticRule, sensors: &RangeSensors, range_m: f64, pose: Pose) -> bool {
        let range = range_m.clamp(sensors.min_range_m, sensors.max_range_m);
        let jumped = self.last.is_some_and(|(last, at)| {
            let moved = at.position().distance_to(pose.position());
            libm::fabs(range - last) > rule.jump_m + moved
        });
        self.jumps = (self.jumps << 1) | u32::from(jumped);
        self.last = Some((range, pose));
        let count = self.jumps.count_ones();
        if count >= rule.of_32 {
            self.erratic = true;
        } else if 2 * count < rule.of_32 {
            self.erratic = false;
        }
        self.erratic
    }
}

/// The range sensors' last good readings and echoes.
#[derive(Clone, Debug)]
pub struct RangeHealth {
    last_good: [Option<Stamp>; MAX_RANGE_SENSORS],
    echoes: [Option<Echo>; MAX_RANGE_SENSORS],
    recent: [Option<Echo>; RECENT_ECHOES],
    next_recent: usize,
    /// Where each sensor's last remembered echo is in `recent`.
    last_recent: [Option<usize>; MAX_RANGE_SENSORS],
    stuck: [StuckWatch; MAX_RANGE_SENSORS],
    erratic: [ErraticWatch; MAX_RANGE_SENSORS],
    /// The sensors last reported stale (bit i for sensor i).
    reported_stale: u32,
    /// Readings dropped so far.
    pub dropped: u32,
}

impl Default for RangeHealth {
    fn default() -> Self {
        Self {
            last_good: [None; MAX_RANGE_SENSORS],
            echoes: [None; MAX_RANGE_SENSORS],
            recent: [None; RECENT_ECHOES],
            next_recent: 0,
            last_recent: [None; MAX_RANGE_SENSORS],
            stuck: [StuckWatch::default(); MAX_RANGE_SENSORS],
            erratic: [ErraticWatch::default(); MAX_RANGE_SENSORS],
            reported_stale: 0,
            dropped: 0,
        }
    }
}

impl RangeHealth {
    /// Checks one reading (module docs); a good one is recorded and returned for the grid.
    pub fn accept(
        &mut self,
        sensors: &RangeSensors,
        (stuck, erratic): (&StuckRule, &ErraticRule),
        sensor_pose: Pose,
        stamp: Stamp,
        sensor: u8,
        range_m: f64,
    ) -> Result<Range, DropReason> {
        let i = sensor as usize;
        if i >= sensors.count.min(MAX_RANGE_SENSORS) {
            self.dropped += 1;
            return Err(DropReason::UnknownSensor);
        }
        let Some(range) = Range::from_reading(range_m) else {
            self.dropped += 1;
            return Err(DropReason::NonFinite);
        };
        if self.last_good[i].is_some_and(|last| stamp < last) {
            self.dropped += 1;
            return Err(DropReason::OutOfOrder);
        }
        let is_stuck = self.stuck[i].reading(stuck, range_m, sensor_pose);
        let is_erratic = self.erratic[i].reading(erratic, sensors, range_m, sensor_pose);
        if is_stuck || is_erratic {
            self.dropped += 1;
            return Err(if is_stuck { DropReason::Stuck } else { DropReason::Erratic });
        }
        self.last_good[i] = Some(stamp);
        self.echoes[i] = match range {
            Range::Echo(r) => Some(Echo::new(sensors, sensor_pose, stamp, r, false)),
            Range::TooClose => Some(Echo::new(sensors, sensor_pose, stamp, sensors.min_range_m, true)),
            Range::NoEcho => None,
        };
        if let (Range::Echo(r), Some(echo)) = (range, self.echoes[i]) {
            // The same place again from the same sensor renews the one remembered.
            let same = self.last_recent[i]
                .and_then(|k| self.recent[k].as_mut())
                .filter(|last| last.at.distance_to(echo.at) < SAME_ECHO_M);
            match same {
                Some(last) => *last = echo,
                None if r <= NEAR_ECHO_M => {
                    self.recent[self.next_recent] = Some(echo);
                    self.last_recent[i] = Some(self.next_recent);
                    self.next_recent = (self.next_recent + 1) % RECENT_ECHOES;
                }
                None => {}
            }
        }
        Ok(range)
    }

    /// [`Self::accept`], reporting each sensor that becomes stuck or erratic, or recovers, once.
    #[allow(clippy::too_many_arguments)]
    pub fn accept_reporting(
        &mut self,
        sensors: &RangeSensors,
        rules: (&StuckRule, &ErraticRule),
        sensor_pose: Pose,
        stamp: Stamp,
        sensor: u8,
        range_m: f64,
        events: &mut impl EventSink,
    ) -> Result<Range, DropReason> {
        let i = sensor as usize;
        let was = (self.is_stuck(i), self.is_erratic(i));
        let accepted = self.accept(sensors, rules, sensor_pose, stamp, sensor, range_m);
        let now = (self.is_stuck(i), self.is_erratic(i));
        for (fault, was, now) in
            [(Fault::RangeSensorStuck, was.0, now.0), (Fault::RangeSensorErratic, was.1, now.1)]
        {
            let sensor = Some(sensor);
            match (was, now) {
                (false, true) => events.emit(stamp, Event::FaultDetected { fault, sensor }),
                (true, false) => events.emit(stamp, Event::FaultCleared { fault, sensor }),
                _ => {}
            }
        }
        accepted
    }

    /// [`Self::faulty`], reporting each sensor that goes stale or recovers, once.
    pub fn report_stale(
        &mut self,
        sensors: &RangeSensors,
        stale_after_us: u64,
        now: Stamp,
        start: Stamp,
        events: &mut impl EventSink,
    ) -> usize {
        let mask = self.stale_mask(sensors, stale_after_us, now, start);
        let changed = mask ^ self.reported_stale;
        let fault = Fault::RangeSensorStale;
        for i in (0..MAX_RANGE_SENSORS as u8).filter(|i| changed & 1 << i != 0) {
            let sensor = Some(i);
            let event = if mask & 1 << i != 0 {
                Event::FaultDetected { fault, sensor }
            } else {
                Event::FaultCleared { fault, sensor }
            };
            events.emit(now, event);
        }
        self.reported_stale = mask;
        mask.count_ones() as usize
    }

    /// Sensors with no good reading for `stale_after_us` at `now` (`start`: since the run began).
    pub fn faulty(&self, sensors: &RangeSensors, stale_after_us: u64, now: Stamp, start: Stamp) -> usize {
        self.stale_mask(sensors, stale_after_us, now, start).count_ones() as usize
    }

    /// [`Self::faulty`] as a set: bit i for sensor i.
    pub fn stale_mask(&self, sensors: &RangeSensors, stale_after_us: u64, now: Stamp, start: Stamp) -> u32 {
        let stale = |last: &Option<Stamp>| now.saturating_sub(last.unwrap_or(start)) > stale_after_us;
        self.last_good[..sensors.count.min(MAX_RANGE_SENSORS)]
            .iter()
            .enumerate()
            .filter(|(_, last)| stale(last))
            .fold(0, |mask, (i, _)| mask | 1 << i)
    }

    /// Sensor `i` is stuck (its last reading repeated while it moved).
    pub fn is_stuck(&self, i: usize) -> bool {
        self.stuck.get(i).is_some_and(|w| w.stuck)
    }

    /// Of the last 32 readings of each of the first `count` sensors, how many jumped, in all
    /// (the erratic rule's count, summed: phantom echoes raise it on every sensor).
    pub fn jumps(&self, count: usize) -> u32 {
        self.erratic.iter().take(count).map(|w| w.jumps.count_ones()).sum()
    }

    /// Sensor `i` is erratic (its readings keep jumping).
    pub fn is_erratic(&self, i: usize) -> bool {
        self.erratic.get(i).is_some_and(|w| w.erratic)
    }

    /// The latest echoes no older than `max_age_us` at `now`.
    pub fn fresh_echoes(&self, now: Stamp, max_age_us: u64) -> impl Iterator<Item = Echo> + '_ {
        self.fresh_echoes_of(now, max_age_us).map(|(_, e)| e)
    }

    /// The same, each with its sensor's index.
    pub fn fresh_echoes_of(&self, now: Stamp, max_age_us: u64) -> impl Iterator<Item = (usize, Echo)> + '_ {
        self.echoes
            .iter()
            .enumerate()
            .filter_map(|(i, e)| e.map(|e| (i, e)))
            .filter(move |(_, e)| now.saturating_sub(e.stamp) <= max_age_us)
    }

    /// The remembered near echoes no older than `max_age_us` at `now`.
    pub fn recent_echoes(&self, now: Stamp, max_age_us: u64) -> impl Iterator<Item = Echo> + '_ {
        self.recent.iter().flatten().copied().filter(move |e| now.saturating_sub(e.stamp) <= max_age_us)
    }
}

/// Whether something at `p`, known to within `slack_m`, may lie in the cone of a sensor at
/// `sensor` nearer than its minimum range (plus half the cone's width there): a −Inf reading
/// of that sensor is then explained by it.
pub fn in_cone(sensors: &RangeSensors, sensor: Pose, p: Point, slack_m: f64) -> bool {
    let (ahead, left) = sensor.to_body(p);
    let half = 0.5 * sensors.beam_width_rad;
    let distance = libm::hypot(ahead, left);
    let widen = libm::atan2(slack_m, distance.max(slack_m));
    ahead > -slack_m
        && distance <= sensors.min_range_m * (1.0 + libm::sin(half)) + slack_m
        && libm::fabs(libm::atan2(left, ahead)) <= half + widen
}

/// Points of the arc across a sensor's cone at `range_m`, where the echo's obstacle may be: both
/// edges and the axis.
pub fn arc_samples(sensors: &RangeSensors, sensor: Pose, range_m: f64) -> impl Iterator<Item = Point> {
    let half = 0.5 * sensors.beam_width_rad;
    [-half, 0.0, half].into_iter().map(move |a| {
        let (s, c) = libm::sincos(a);
        sensor.transform_point(range_m * c, range_m * s)
    })
}

/// Points of a sensor's cone nearer than `depth_m` to it: five bearings (the edges, the axis and
/// half-way between) at five radii (`depth_m`/5 to `depth_m`), 25 points, ray by ray. Seen free,
/// they say that a −Inf's obstacle lies beyond `depth_m` (`guard.rs`, the squeeze rule); an
/// obstacle that reaches into the band and holds none of them must pass between points 0.011 m
/// apart across and 0.02 m along (with a 0.1 m depth).
pub fn band_samples(sensors: &RangeSensors, sensor: Pose, depth_m: f64) -> impl Iterator<Item = Point> {
    let half = 0.5 * sensors.beam_width_rad;
    let heading = libm::sincos(sensor.heading_rad);
    [-1.0, -0.5, 0.0, 0.5, 1.0].into_iter().flat_map(move |f: f64| {
        let (s, c) = libm::sincos(f * half);
        (1..=5).map(move |k| {
            let t = depth_m * f64::from(k) / 5.0;
            sensor.transform_point_with(heading, t * c, t * s)
        })
    })
}

/// Points of a sensor's cone from `from_m` to its minimum range, where a −Inf reading's
/// obstacle may be once its band nearer than `from_m` was seen free: both edges and the axis at
/// `from_m`, half-way to the minimum range, and the minimum range.
pub fn beyond_band_samples(sensors: &RangeSensors, sensor: Pose, from_m: f64) -> impl Iterator<Item = Point> {
    let min = sensors.min_range_m.max(from_m);
    let (s_half, c_half) = libm::sincos(0.5 * sensors.beam_width_rad);
    let heading = libm::sincos(sensor.heading_rad);
    [(-s_half, c_half), (0.0, 1.0), (s_half, c_half)].into_iter().flat_map(move |(s, c)| {
        [from_m, 0.5 * (from_m + min), min]
            .into_iter()
            .map(move |t| sensor.transform_point_with(heading, t * c, t * s))
    })
}

/// Points of a sensor's cone within its minimum range, where a −Inf reading's obstacle may be:
/// both edges and the axis, each at the two radii of `rim_m` (nearest the rim: the avoider
/// gives its least gap and its protective margin, so that the band the footprint must keep
/// clear is sampled at both of its edges), half the minimum range and the minimum range.
/// Twelve points, ray by ray.
pub fn cone_samples(sensors: &RangeSensors, sensor: Pose, rim_m: [f64; 2]) -> impl Iterator<Item = Point> {
    let min = sensors.min_range_m;
    // Two sines and cosines a call (this runs for every −Inf each tick): the edges' are the
    // same but for the sign of the sine, and the heading's serves every point.
    let (s_half, c_half) = libm::sincos(0.5 * sensors.beam_width_rad);
    let heading = libm::sincos(sensor.heading_rad);
    [(-s_half, c_half), (0.0, 1.0), (s_half, c_half)].into_iter().flat_map(move |(s, c)| {
        [rim_m[0], rim_m[1], 0.5 * min, min]
            .into_iter()
            .map(move |t| sensor.transform_point_with(heading, t * c, t * s))
    })
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use std::vec::Vec;

    fn sensors() -> RangeSensors {
        RangeSensors::default()
    }

    #[test]
    fn bad_readings_are_dropped_with_their_reason_and_good_ones_kept_as_echoes() {
        let mut h = RangeHealth::default();
        let pose = Pose::new(1.0, 0.0, 0.0);
        assert_eq!(
            h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, 10, 12, 1.0),
            Err(DropReason::UnknownSensor)
        );
        assert_eq!(
            h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, 10, 200, 1.0),
            Err(DropReason::UnknownSensor)
        );
        assert_eq!(
            h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, 10, 3, f64::NAN),
            Err(DropReason::NonFinite)
        );
        assert_eq!(
            h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, 20, 3, 1.5),
            Ok(Range::Echo(1.5))
        );
        assert_eq!(
            h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, 15, 3, 1.5),
            Err(DropReason::OutOfOrder)
        );
        assert_eq!(h.dropped, 4);
        let echoes: Vec<Echo> = h.fresh_echoes(20, 0).collect();
        assert_eq!(echoes.len(), 1);
        assert_eq!((echoes[0].stamp, echoes[0].at, echoes[0].too_close), (20, Point::new(2.5, 0.0), false));
        // The arc's ends at ±12.5° of 1.5 m from the sensor at (1, 0).
        let edge = Point::new(1.0 + 1.5 * 12.5f64.to_radians().cos(), 1.5 * 12.5f64.to_radians().sin());
        assert!(echoes[0].arc[2].distance_to(edge) < 1e-12 && echoes[0].arc[1] == echoes[0].at);
        // Within 0.8 m it is remembered too; 1.5 m is not near.
        assert_eq!(h.recent_echoes(20, 0).count(), 0);
        h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, 21, 4, 0.5).unwrap();
        assert_eq!(h.recent_echoes(21, 0).count(), 1);
        // −Inf: the point at the minimum range, too close; +Inf clears the echo.
        assert_eq!(
            h.accept(
                &sensors(),
                (&StuckRule::default(), &ErraticRule::default()),
                pose,
                30,
                3,
                f64::NEG_INFINITY
            ),
            Ok(Range::TooClose)
        );
        let e = h.fresh_echoes(30, 0).next().unwrap();
        assert!(e.too_close && (e.at.x_m - 1.3).abs() < 1e-12);
        assert_eq!(
            h.accept(
                &sensors(),
                (&StuckRule::default(), &ErraticRule::default()),
                pose,
                40,
                3,
                f64::INFINITY
            ),
            Ok(Range::NoEcho)
        );
        assert_eq!(h.fresh_echoes(40, 1_000_000).filter(|e| e.stamp != 21).count(), 0);
    }

    #[test]
    fn a_too_close_reading_is_explained_by_an_echo_inside_its_cone_and_range() {
        let s = sensors(); // 25° cones, 0.3 m minimum range
        let sensor = Pose::new(0.0, 0.0, 0.0);
        assert!(in_cone(&s, sensor, Point::new(0.2, 0.0), 0.0));
        // 12.5° is the edge: 10° in, 15° out.
        let at = |deg: f64, r: f64| Point::new(r * deg.to_radians().cos(), r * deg.to_radians().sin());
        assert!(in_cone(&s, sensor, at(10.0, 0.25), 0.0) && !in_cone(&s, sensor, at(15.0, 0.25), 0.0));
        // Up to 0.3·(1 + sin 12.5°) = 0.365 m; behind never.
        assert!(in_cone(&s, sensor, at(0.0, 0.36), 0.0) && !in_cone(&s, sensor, at(0.0, 0.37), 0.0));
        assert!(!in_cone(&s, sensor, Point::new(-0.1, 0.0), 0.0));
        // A cell centre known to 0.07 m: 15° at 0.25 m is in (12.5° + atan(0.07/0.25) = 28.2°),
        // 30° is not; 0.43 m on the axis is in, 0.44 m is not.
        assert!(in_cone(&s, sensor, at(15.0, 0.25), 0.07) && !in_cone(&s, sensor, at(30.0, 0.25), 0.07));
        assert!(in_cone(&s, sensor, at(0.0, 0.43), 0.07) && !in_cone(&s, sensor, at(0.0, 0.44), 0.07));
        // Twelve samples: three rays at 0.03, 0.05, 0.15 and 0.3 m.
        let samples: Vec<Point> = cone_samples(&s, sensor, [0.03, 0.05]).collect();
        assert_eq!(samples.len(), 12);
        assert!(samples.iter().all(|p| in_cone(&s, sensor, *p, 1e-9)));
        assert!((samples[1].distance_to(at(-12.5, 0.05))) < 1e-12);
        assert!((samples[5].distance_to(at(0.0, 0.05))) < 1e-12);
        assert!((samples[11].distance_to(at(12.5, 0.3))) < 1e-12);
    }

    #[test]
    fn a_cones_band_is_five_bearings_at_five_depths_and_beyond_it_three_at_three() {
        let s = sensors();
        let sensor = Pose::new(0.0, 0.0, 0.0);
        let at = |deg: f64, r: f64| Point::new(r * deg.to_radians().cos(), r * deg.to_radians().sin());
        let band: Vec<Point> = band_samples(&s, sensor, 0.15).collect();
        assert_eq!(band.len(), 25);
        // Ray by ray from the −12.5° edge: 0.03, 0.06, …, 0.15 m out.
        assert!(band[0].distance_to(at(-12.5, 0.03)) < 1e-12);
        assert!(band[12].distance_to(at(0.0, 0.09)) < 1e-12);
        assert!(band[19].distance_to(at(6.25, 0.15)) < 1e-12);
        assert!(band[24].distance_to(at(12.5, 0.15)) < 1e-12);
        assert!(band.iter().all(|p| in_cone(&s, sensor, *p, 1e-9)));
        let beyond: Vec<Point> = beyond_band_samples(&s, sensor, 0.15).collect();
        assert_eq!(beyond.len(), 9);
        assert!(beyond[0].distance_to(at(-12.5, 0.15)) < 1e-12);
        assert!(beyond[4].distance_to(at(0.0, 0.225)) < 1e-12);
        assert!(beyond[8].distance_to(at(12.5, 0.3)) < 1e-12);
    }

    #[test]
    fn a_sensor_is_faulty_after_its_stale_time_without_a_good_reading() {
        let mut h = RangeHealth::default();
        let pose = Pose::new(0.0, 0.0, 0.0);
        for i in 0..12 {
            h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, 100_000, i, 2.0)
                .unwrap();
        }
        // Sensor 5 only NaN from then on.
        for t in [200_000, 400_000, 600_000] {
            for i in 0..12 {
                let r = if i == 5 { f64::NAN } else { 2.0 };
                let _ = h.accept(&sensors(), (&StuckRule::default(), &ErraticRule::default()), pose, t, i, r);
            }
        }
        assert_eq!(h.faulty(&sensors(), 500_000, 600_000, 0), 0, "0.5 s exactly is not past");
        assert_eq!(h.faulty(&sensors(), 500_000, 600_001, 0), 1);
        // Echoes age out of the protective stop.
        assert_eq!(h.fresh_echoes(600_000, 0).count(), 11);
        assert_eq!(h.fresh_echoes(700_001, 100_000).count(), 0);
    }
}
