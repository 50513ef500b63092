//! Where in its cone an echo came from, told by the neighbours whose cones overlap it.
//!
//! Inputs: each sensor's latest accepted reading (range in m, REP-117, stamped µs) and the
//! sensors' nominal bearings and beam width (rad, robot frame). Output: for a new echo of
//! sensor i at range r, the bearing within its cone (rad, from its acoustic axis,
//! counter-clockwise) where the grid should put the echo.
//!
//! A sonar reports the nearest echo anywhere in its cone; HIMM puts it on the axis, so a post at
//! the cone's edge becomes a phantom up to half a beam (12.5°) aside, which VFH+'s enlargement
//! then widens into closed directions. Neighbouring cones overlap (15° apart, 25° wide: 10° in
//! common), and what a neighbour read at about the same time says which part of the cone holds
//! the echo (the overlapping-cone reasoning of Kuc & Siegel 1987 and of the "regions of
//! constant depth" of Leonard & Durrant-Whyte 1991, reduced to intervals):
//!
//! - The echo may lie anywhere in [−w/2, +w/2] (w the beam width) of sensor i's cone.
//! - A neighbour j at Δ from i whose reading is fresh (within `NEIGHBOUR_MAX_AGE_US`) and longer
//!   than r + `SAME_RANGE_M` saw nothing at about r in its cone: the overlap is removed (for
//!   Δ > 0, the bearings above Δ − w/2; for Δ < 0, those below Δ + w/2).
//! - A neighbour whose reading is within `SAME_RANGE_M` of r likely sees the same obstacle: if
//!   exactly one side does, the interval is narrowed to the overlap with it (a post between two
//!   axes); if both do (a wall across the cones), nothing is narrowed.
//! - A shorter reading alone says nothing (the neighbour's nearest echo is something else).
//!
//! The echo goes at the middle of what is left; an empty interval (readings that disagree)
//! leaves it on the axis, as HIMM does. One pattern is read further: a neighbour shorter on one
//! side and one longer on the other, with no support on the shorter side, is a surface
//! slanting across the cones (a wall, a row of posts, seen at an angle). Its nearest point,
//! where the echo came from, is at the edge of what is left toward the shorter side, and the
//! echo goes there. At the middle it would lie in front of the surface by
//! D·(1 − cos(α + δ)/cos α), for a surface at D whose normal is α from that edge and δ from it
//! to the middle: 0.3 m for a wall 2 m off seen 60° from its normal, which closed passages
//! along BARN's walls (`docs/avoidance.md`).

use super::config::{RangeSensors, MAX_RANGE_SENSORS};
use crate::vfh::grid::Range;
use crate::Stamp;

/// A neighbour's reading older than this says nothing of the present echo, µs (a ring of
/// sensors firing in turn at 10 Hz renews each within 100 ms).
pub const NEIGHBOUR_MAX_AGE_US: u64 = 150_000;
/// Readings of two neighbours closer than this are taken to be of the same obstacle, m: the
/// sensors sit 0.08 m apart on the paper's ring, so one obstacle in the overlap reads within a
/// few centimetres in both.
pub const SAME_RANGE_M: f64 = 0.1;

/// The latest reading of each sensor, for the overlap rule (module docs).
#[derive(Clone, Copy, Debug, Default)]
pub struct ConeOverlap {
    latest: [Option<(Stamp, f64)>; MAX_RANGE_SENSORS],
}

impl ConeOverlap {
    /// Takes sensor `i`'s accepted reading at `stamp`: the bearing at which the grid should
    /// put its echo (0 for no echo or −Inf, which place nothing), and the reading recorded.
    pub fn place(&mut self, sensors: &RangeSensors, i: usize, range: Range, stamp: Stamp) -> f64 {
        let (bearing, range_m) = match range {
            Range::Echo(r) => (self.echo_bearing(sensors, i, r, stamp), r),
            Range::NoEcho => (0.0, f64::INFINITY),
            Range::TooClose => (0.0, f64::NEG_INFINITY),
        };
        self.record(i, stamp, range_m);
        bearing
    }

    /// Records sensor `i`'s accepted reading (+Inf for no echo).
    pub fn record(&mut self, i: usize, stamp: Stamp, range_m: f64) {
        if let Some(slot) = self.latest.get_mut(i) {
            *slot = Some((stamp, range_m));
        }
    }

    /// The bearing within sensor `i`'s cone, from its axis, where an echo at `range_m` read at
    /// `now` most likely came from (module docs), rad.
    pub fn echo_bearing(&self, sensors: &RangeSensors, i: usize, range_m: f64, now: Stamp) -> f64 {
        let half = 0.5 * sensors.beam_width_rad;
        let Some(&axis) = sensors.angles_rad.get(i) else {
            return 0.0;
        };
        let (mut lo, mut hi) = (-half, half);
        let (mut support_left, mut support_right) = (None, None);
        let (mut shorter_left, mut shorter_right, mut longer_left, mut longer_right) =
            (false, false, false, false);
        for j in (0..sensors.count.min(MAX_RANGE_SENSORS)).filter(|&j| j != i) {
            let delta = crate::angle::wrap_angle(sensors.angles_rad[j] - axis);
            let Some((stamp, r_j)) = self.latest[j] else { continue };
            if libm::fabs(delta) >= sensors.beam_width_rad || now.saturating_sub(stamp) > NEIGHBOUR_MAX_AGE_US
            {
                continue;
            }
            if r_j < range_m - SAME_RANGE_M {
                if delta > 0.0 {
                    shorter_left = true;
                } else {
                    shorter_right = true;
                }
            }
            if r_j > range_m + SAME_RANGE_M {
                if delta > 0.0 {
                    longer_left = true;
                    hi = hi.min(delta - half);
                } else {
                    longer_right = true;
                    lo = lo.max(delta + half);
                }
            } else if libm::fabs(r_j - range_m) <= SAME_RANGE_M {
                if delta > 0.0 {
                    support_left = Some(delta - half);
                } else {
                    support_right = Some(delta + half);
                }
            }
        }
        match (support_left, support_right) {
            (Some(from), None) => lo = lo.max(from),
            (None, Some(to)) => hi = hi.min(to),
            _ => {}
        }
        if lo > hi {
            return 0.0;
        }
        // A surface across the cones at a slant: nearer on one side, farther on the other. Its
        // nearest point, the one the echo came from, is at the cone's edge toward the nearer side.
        match (
            shorter_left && longer_right && support_left.is_none(),
            shorter_right && longer_left && support_right.is_none(),
        ) {
            (true, false) => hi,
            (false, true) => lo,
            _ => 0.5 * (lo + hi),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DEG: f64 = core::f64::consts::PI / 180.0;

    fn ring() -> RangeSensors {
        RangeSensors::default()
    }

    /// Sensor 5 (−7.5°) and its neighbours 4 (−22.5°) and 6 (+7.5°) with the given readings.
    fn bearing(left: Option<f64>, right: Option<f64>, r: f64) -> f64 {
        let mut overlap = ConeOverlap::default();
        if let Some(l) = left {
            overlap.record(6, 1_000, l);
        }
        if let Some(rr) = right {
            overlap.record(4, 1_000, rr);
        }
        overlap.echo_bearing(&ring(), 5, r, 50_000) / DEG
    }

    #[test]
    fn both_neighbours_clear_put_the_echo_between_their_cones() {
        // Left's cone starts 2.5° left of the axis, right's ends 2.5° right: [−2.5°, 2.5°].
        assert!(bearing(Some(f64::INFINITY), Some(3.0), 1.0).abs() < 1e-9);
    }

    #[test]
    fn a_neighbour_at_the_same_range_puts_the_echo_in_the_overlap() {
        // Left reads 1.03 m, right nothing: the overlap with the left, [2.5°, 12.5°], its middle 7.5°.
        assert!((bearing(Some(1.03), Some(f64::INFINITY), 1.0) - 7.5).abs() < 1e-9);
        // Mirrored.
        assert!((bearing(Some(f64::INFINITY), Some(0.95), 1.0) + 7.5).abs() < 1e-9);
    }

    #[test]
    fn one_side_clear_and_the_other_unknown_shifts_the_echo_away_from_the_clear_one() {
        // Right clear removes [−12.5°, −2.5°]: [−2.5°, 12.5°], middle 5°.
        assert!((bearing(None, Some(2.0), 1.0) - 5.0).abs() < 1e-9);
        // A shorter reading on the left with nothing said on the right says nothing.
        assert!((bearing(Some(0.5), None, 1.0) - 0.0).abs() < 1e-9);
    }

    #[test]
    fn nearer_on_one_side_and_farther_on_the_other_puts_the_echo_at_the_nearer_edge() {
        // Right clear leaves [−2.5°, 12.5°]; the left nearer: a surface slanting toward the
        // left, whose nearest point in the cone is its left edge, 12.5°.
        assert!((bearing(Some(0.5), Some(2.0), 1.0) - 12.5).abs() < 1e-9);
        // Mirrored: [−12.5°, 2.5°], the right edge.
        assert!((bearing(Some(2.0), Some(0.5), 1.0) + 12.5).abs() < 1e-9);
        // Support on the nearer side (the same obstacle in the overlap) keeps the overlap rule.
        assert!((bearing(Some(1.03), Some(2.0), 1.0) - 7.5).abs() < 1e-9);
        // Why the edge: a wall 2 m off whose normal is 60° left of the cone's left edge. The
        // echo's range is the edge's, 2 / cos 60° = 4 m; at the middle of [−2.5°, 12.5°] (7.5°
        // right of the edge) that range lies 2 − 4·cos 67.5° = 0.47 m in front of the wall, at
        // the edge on it.
        let (d, alpha, delta) = (2.0f64, 60.0 * DEG, 7.5 * DEG);
        let r = d / alpha.cos();
        assert!((d - r * (alpha + delta).cos() - 0.469).abs() < 1e-3);
        assert!((d - r * alpha.cos()).abs() < 1e-12);
    }

    #[test]
    fn a_wall_across_all_cones_and_stale_neighbours_leave_the_axis() {
        assert!(bearing(Some(1.02), Some(0.98), 1.0).abs() < 1e-9);
        let mut overlap = ConeOverlap::default();
        overlap.record(6, 0, 1.0);
        // 200 ms later the neighbour's reading is too old to say anything.
        assert_eq!(overlap.echo_bearing(&ring(), 5, 1.0, 200_000), 0.0);
    }

    #[test]
    fn the_end_sensors_have_one_neighbour() {
        let mut overlap = ConeOverlap::default();
        overlap.record(10, 0, 1.0); // 67.5°, to the right of sensor 11 (82.5°)
        let b = overlap.echo_bearing(&ring(), 11, 1.0, 10_000) / DEG;
        assert!((b + 7.5).abs() < 1e-9, "{b}");
    }
}
