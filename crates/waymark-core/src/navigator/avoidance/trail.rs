//! The robot's own trail: the floor its footprint has just covered, as evidence of free space
//! that no reading can give.
//!
//! Inputs: the robot's estimated position (m, world frame) at every avoidance tick. Output:
//! whether a point lies within the footprint of a position the robot held within the last
//! `TRAIL_M` of travel, by `TRAIL_INSET_M` inside its rim.
//!
//! The sonars sit on the rim and look outward, so the footprint itself and what lies just
//! behind the robot are never in a cone: a sample of the way back that falls where the robot
//! has just been would stay unseen however long it waited (`detour.rs`). In a static world the
//! floor the robot stood on is free; a moving obstacle that steps in is the sonars' to find, as
//! anywhere else. The trail is kept in the estimate's frame, as the grid is, and dropped when
//! the robot is placed afresh.

use crate::geometry::Point;

/// A position is kept once the robot is this far from the last one kept, m.
pub const TRAIL_STEP_M: f64 = 0.05;
/// Positions kept at most (1.6 m of travel at `TRAIL_STEP_M`).
pub const TRAIL_POINTS: usize = 32;
/// A point counts as covered this far inside the footprint's rim (the estimate's drift over the
/// trail's length, and the robot's shape not quite a disc), m.
pub const TRAIL_INSET_M: f64 = 0.05;

/// The last `TRAIL_POINTS` positions, `TRAIL_STEP_M` apart (module docs).
#[derive(Clone, Debug, Default)]
pub struct Trail {
    points: heapless::Deque<Point, TRAIL_POINTS>,
}

impl Trail {
    /// Keeps `at` if the robot has moved `TRAIL_STEP_M` since the last position kept.
    pub fn record(&mut self, at: Point) {
        if self.points.back().is_some_and(|last| last.is_nearer_than(at, TRAIL_STEP_M)) {
            return;
        }
        if self.points.is_full() {
            self.points.pop_front();
        }
        // Room was made above.
        let _ = self.points.push_back(at);
    }

    /// Forgets the trail (the robot placed afresh: its old positions are in another frame).
    pub fn clear(&mut self) {
        self.points.clear();
    }

    /// Whether `p` lay within `radius_m − TRAIL_INSET_M` of a kept position, `radius_m` the
    /// footprint's radius.
    pub fn covered(&self, p: Point, radius_m: f64) -> bool {
        let reach = radius_m - TRAIL_INSET_M;
        reach > 0.0 && self.points.iter().any(|q| q.is_nearer_than(p, reach))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_point_the_footprint_covered_is_covered_and_one_beside_it_is_not() {
        let mut trail = Trail::default();
        // Along +x from 0 to 1 m in 1 cm steps: kept every 5 cm.
        for k in 0..=100 {
            trail.record(Point::new(0.01 * k as f64, 0.0));
        }
        let radius = 0.3;
        // 0.24 m left of x = 0.5: within 0.3 − 0.05 of the position kept there.
        assert!(trail.covered(Point::new(0.5, 0.24), radius));
        // 0.26 m left: beyond 0.25 of every position on the line.
        assert!(!trail.covered(Point::new(0.5, 0.26), radius));
        // 0.2 m beyond the last position at x = 1.0: within reach; 0.3 m beyond: not.
        assert!(trail.covered(Point::new(1.2, 0.0), radius));
        assert!(!trail.covered(Point::new(1.3, 0.0), radius));
    }

    #[test]
    fn only_the_last_stretch_is_kept_and_clearing_forgets_it() {
        let mut trail = Trail::default();
        // 61 positions 6 cm apart (each beyond the 5 cm step: all kept), 0 to 3.6 m; the last
        // 32 are those from 29 · 0.06 = 1.74 m on.
        for k in 0..=60 {
            trail.record(Point::new(0.06 * k as f64, 0.0));
        }
        assert!(!trail.covered(Point::new(1.45, 0.0), 0.3), "0.29 m from the first kept");
        assert!(trail.covered(Point::new(1.5, 0.0), 0.3), "0.24 m from it");
        trail.clear();
        assert!(!trail.covered(Point::new(3.6, 0.0), 0.3));
    }
}
