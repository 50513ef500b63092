//! Driving the offset path ([`super::offset`]): which side's path, its magnets kept and its way
//! back held, the heading that follows it, and when the detour is back on the route.
//!
//! Inputs: the avoider's grid, range health and free-space evidence, the route, the magnets'
//! positions, the robot's progress and lateral offset (m, world frame). Outputs: the avoider's
//! [`OffsetPath`] (or none) and a heading (rad, world frame). The rules, measured, are in
//! `docs/avoidance.md`, "The offset path".

use super::offset::{self, OffsetPath};
use super::{choice, guard, health, seen_free, AvoidanceConfig, Avoider, Situation, CLEARANCE_SLACK_M};
use crate::geometry::{Point, Pose};
use crate::route::Route;
use crate::Stamp;

/// The offset path's clearance radius is the enlargement radius and this, from a cell's centre
/// (what a cell holds lies within half its side of the centre, across the route), m.
const OFFSET_MARGIN_M: f64 = 0.03;
/// The offset path's way off and back: its slope, 1 (45°).
const OFFSET_SLOPE: f64 = 1.0;
/// A magnet the offset path would leave is kept if a way off and back this steep clears
/// (tan 70°).
const OFFSET_STEEP_SLOPE: f64 = 2.75;
/// A magnet within this of the route is one the offset path can keep, m.
const MAGNET_ON_ROUTE_M: f64 = 0.05;
/// Magnets the offset path keeps, at most (the first the map lists, beyond that).
const MAGNETS_KEPT: usize = 16;
/// The offset path runs this far beyond the target, m.
const OFFSET_BEYOND_TARGET_M: f64 = 0.5;
/// The way to the offset path's point this far beyond the robot's progress must be free, m.
const OFFSET_CARROT_M: f64 = 0.25;
/// The offset path's way back needs the route-side half of the footprint seen free: its
/// rim at this many points, 22.5° apart, half as many half the way out, and its centre…
const RETURN_SAMPLES: usize = 9;
/// …by this many readings each (one long reading may be a phantom)…
const RETURN_SEEN_BY: u8 = 2;
/// …no older than this, µs (the readings taken beside the obstacle are the recent ones; over
/// the 20 s the evidence keeps, phantoms, which read long, saw free a corner two robots of the
/// generated suites then touched, with three readings asked for and with four:
/// `docs/avoidance.md`).
const RETURN_EVIDENCE_US: u64 = 5_000_000;
/// The offset path is not taken while one in this many of the range sensors' last 32 readings
/// each jumped (`health.rs`, the erratic rule's count over all sensors: phantom echoes on every
/// sensor), nor for `seen_free::MAX_AGE_US` after: what the readings saw free, and the grid,
/// may then hold free space that is not, and VFH+'s wider way keeps its distance. Measured:
/// 2-47 of 384 in the clean worlds and with crosstalk, 56-154 with phantoms on every sensor.
const NOISY_RANGING_SHARE: u32 = 8;
/// Avoidance on an offset path is left only once the robot is this near its route, m.
const REJOINED_M: f64 = 0.1;
/// The offset path's direction is taken this far beyond the robot's progress, m.
const OFFSET_LEAD_M: f64 = 0.05;
/// The path follower turns back toward the offset path by atan(this · distance), 1/m.
const OFFSET_RETURN_GAIN_PER_M: f64 = 5.0;
/// Held still `HELD_BEFORE_TURNING_AWAY_US` by the protective stop while on the offset path,
/// the robot steers by VFH+ until it is this far from where it was held, m.
const OFFSET_RESUMED_M: f64 = 0.1;

impl Avoider {
    /// The offset path again from the present grid ([`offset`]): on the side whose greatest
    /// offset up to the target is the smaller (by more than `SIDE_MARGIN_M`, else the side it
    /// was on), only on the side the robot is on once it is `SIDE_UNTIL_OFF_M` off its route.
    pub(super) fn update_offset(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        at: &Situation<'_>,
        lateral_m: f64,
    ) {
        let (now, magnets) = (at.now, at.magnets);
        let readings = health::JUMP_HISTORY * config.sensors.count as u32;
        if self.health.jumps(config.sensors.count) * NOISY_RANGING_SHARE >= readings {
            self.noisy_until = now.saturating_add(seen_free::MAX_AGE_US);
        }
        if now < self.noisy_until {
            self.offset = None;
            return;
        }
        let radius = config.vfh.enlargement_radius_m() + offset_margin_m(config);
        let (from, target) = (self.progress_s_m, self.target_s_m);
        let stretch = (from, target + OFFSET_BEYOND_TARGET_M);
        let certain = self.certain(config);
        let kept = magnets_along(route, magnets, stretch);
        let build = |side: f64| {
            let mut path = OffsetPath::build(&certain, route, side, stretch, radius, OFFSET_SLOPE)?;
            path.keep_magnets(&kept, OFFSET_STEEP_SLOPE);
            Some(path)
        };
        let held = self.offset.as_ref().map(|path| path.side);
        let committed =
            (libm::fabs(lateral_m) >= choice::SIDE_UNTIL_OFF_M).then(|| libm::copysign(1.0, lateral_m));
        let path = match committed {
            Some(side) => build(side),
            None => {
                let peak = |path: &Option<OffsetPath>| {
                    path.as_ref().map_or(f64::INFINITY, |p| p.peak_m(from, target))
                };
                let (left, right) = (build(1.0), build(-1.0));
                let (l, r) = (peak(&left), peak(&right));
                let preferred = held.or(self.side).unwrap_or(if lateral_m < 0.0 { -1.0 } else { 1.0 });
                if l + choice::SIDE_MARGIN_M < r || (preferred > 0.0 && l <= r + choice::SIDE_MARGIN_M) {
                    left
                } else {
                    right
                }
            }
        };
        let mut path = path.filter(|p| p.peak_m(from, target).is_finite());
        if let Some(path) = path.as_mut() {
            let side = path.side;
            let robot_m = (side * lateral_m).max(0.0);
            path.hold_unseen_return(robot_m, |s, d| self.return_seen_free(config, route, (s, side * d), now));
        }
        self.offset = path;
    }

    /// Whether recent readings saw free the footprint of a robot standing `lateral_m` left of
    /// the route at arc length s, on the half toward the route: its centre, and points half
    /// the way out and `min_gap_m` out of its rim (a small obstacle may lie within the disc
    /// with the rim's points beyond it).
    pub(super) fn return_seen_free(
        &self,
        config: &AvoidanceConfig,
        route: &Route,
        (s_m, lateral_m): (f64, f64),
        now: Stamp,
    ) -> bool {
        let pose = route.pose_at(s_m);
        let centre = pose.transform_point(0.0, lateral_m);
        let toward_route = pose.heading_rad - libm::copysign(core::f64::consts::FRAC_PI_2, lateral_m);
        let rim = config.vfh.robot_radius_m + config.min_gap_m;
        let ring = |reach: f64, count: usize| {
            (0..count).map(move |k| {
                let turn = core::f64::consts::PI * (k as f64 / (count - 1) as f64 - 0.5);
                let (sin, cos) = libm::sincos(toward_route + turn);
                Point::new(centre.x_m + reach * cos, centre.y_m + reach * sin)
            })
        };
        let samples = core::iter::once(centre)
            .chain(ring(0.5 * rim, RETURN_SAMPLES / 2 + 1))
            .chain(ring(rim, RETURN_SAMPLES));
        self.free.all_seen_by(
            samples,
            (RETURN_SEEN_BY, RETURN_EVIDENCE_US),
            0.5 * config.sensors.beam_width_rad,
            now,
        )
    }

    /// Whether the offset path, if there is one, is back on the route at `s_m` (so that the
    /// robot rejoins on it, steeply, rather than by the tracker's gentler way).
    pub(super) fn offset_rejoined(&self, s_m: f64, lateral_m: f64) -> bool {
        self.offset.as_ref().is_none_or(|path| {
            libm::fabs(lateral_m) <= REJOINED_M
                && path.offset_at(s_m).is_none_or(|d| d <= offset::MAGNET_KEPT_M)
        })
    }

    /// The offset path's heading ([`Self::offset_heading`]), but for VFH+'s (none) once the
    /// protective stop has held the robot `HELD_BEFORE_TURNING_AWAY_US` while there is a path
    /// (a −Inf ahead, which the turn away from a side −Inf does not answer) and until the robot
    /// is `OFFSET_RESUMED_M` from there: held so, the path's heading and VFH+'s (wherever the
    /// path's way is not clear, the grid changing under the robot) alternated tick by tick,
    /// and the robot, turning on the spot each way in turn, stood until it gave up.
    pub(super) fn offset_steering(
        &mut self,
        config: &AvoidanceConfig,
        route: &Route,
        from: Point,
        now: Stamp,
    ) -> Option<f64> {
        if self.offset.is_some() && self.held_for(now, guard::HELD_BEFORE_TURNING_AWAY_US) {
            self.offset_held_at = self.offset_held_at.or(Some(from));
        }
        if self.offset_held_at.is_some_and(|held| held.is_nearer_than(from, OFFSET_RESUMED_M)) {
            return None;
        }
        self.offset_held_at = None;
        self.offset_heading(config, route, from)
    }

    /// The heading that follows the offset path, if there is a path and the straight way to its
    /// carrot is free by the enlargement radius (or by what the robot already has): the
    /// path's direction `OFFSET_LEAD_M` on, turned back toward it by atan(k·e), e the robot's
    /// distance to its left (a path follower in the manner of Stanley's, Thrun et al. 2006).
    pub(super) fn offset_heading(&self, config: &AvoidanceConfig, route: &Route, from: Point) -> Option<f64> {
        let path = self.offset.as_ref()?;
        let s = self.progress_s_m;
        let carrot = path.carrot(route, s, OFFSET_CARROT_M)?;
        let certain = self.certain(config);
        let radius = config.vfh.enlargement_radius_m();
        let reach = certain.nearest(from, radius).map_or(radius, |d| d.min(radius) - CLEARANCE_SLACK_M);
        if !certain.segment_clear(from, carrot, reach) {
            return None;
        }
        let on_path = path.point_at(route, s)?;
        let direction = path.heading_at(route, s + OFFSET_LEAD_M)?;
        let left_of_path = Pose::new(on_path.x_m, on_path.y_m, direction).to_body(from).1;
        Some(direction - libm::atan(OFFSET_RETURN_GAIN_PER_M * left_of_path))
    }
}

/// The arc lengths of the magnets within `MAGNET_ON_ROUTE_M` of the route over [from, to], at
/// most `MAGNETS_KEPT`.
fn magnets_along(
    route: &Route,
    magnets: &[Point],
    (from, to): (f64, f64),
) -> heapless::Vec<f64, MAGNETS_KEPT> {
    let middle = route.chord_middle(from, to);
    let reach = 0.5 * (to - from) + MAGNET_ON_ROUTE_M;
    let mut kept = heapless::Vec::new();
    for &magnet in magnets {
        if !magnet.is_within(middle, reach) {
            continue;
        }
        let projection = route.project(magnet, from, to);
        if projection.distance_m <= MAGNET_ON_ROUTE_M && kept.push(projection.s_m).is_err() {
            break;
        }
    }
    kept
}

/// The offset path's margin beyond the enlargement radius: the protective field's braking
/// distance at the cruise speed, v²/(2·a), less the safety distance that already covers its
/// first part, and `OFFSET_MARGIN_M` at least (m): the faster the robot goes, the wider it
/// passes, as a safety scanner's protective field grows with speed.
fn offset_margin_m(config: &AvoidanceConfig) -> f64 {
    let v = config.cruise_speed_mps;
    let braking_m = v * v / (2.0 * config.protective_decel_mps2.max(f64::MIN_POSITIVE));
    (braking_m - config.vfh.safety_distance_m).max(OFFSET_MARGIN_M)
}
