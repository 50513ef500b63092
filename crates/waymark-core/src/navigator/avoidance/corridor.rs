//! Corridor and trigger geometry over the grid's certain cells.
//!
//! Inputs: the certainty grid, the certainty from which a cell counts as an obstacle, the route,
//! points and poses (world frame, m, rad). Outputs: whether and where the route's corridor is
//! blocked, on which side its blocking cells are passed with less lateral offset, whether a
//! segment or the way behind is clear, and the clearance from the footprint.
//!
//! - A cell counts by its centre; the corridor of half-width r (robot radius + safety distance)
//!   is blocked at arc length s when a certain cell's nearest route point in [from, to] is s and
//!   it lies within r + half a cell of it (a cell whose nearest point is the corridor's start
//!   lies behind it and does not count).
//! - The easier side ([`CertainCells::easier_side`]): with l the lateral offset (left +) of the
//!   blocking cells at their nearest route points, passing left needs max l + r, right
//!   r − min l; the smaller by more than a margin, if no other certain cell lies on that side
//!   within the offset plus r along the blocking stretch (± r).
//! - Only the part of the grid that can matter is read: a square around the query.

use crate::geometry::{Point, Pose};
use crate::route::{Projection, Route};
use crate::vfh::grid::HistogramGrid;

/// The grid's cells of at least `certainty`.
#[derive(Clone, Copy)]
pub struct CertainCells<'g> {
    /// The grid.
    pub grid: &'g HistogramGrid,
    /// The least certainty of an obstacle cell.
    pub certainty: u8,
}

impl CertainCells<'_> {
    /// Calls `f(cell centre)` for every certain cell within a square of half-side `reach_m`
    /// around `p`.
    pub fn near(&self, p: Point, reach_m: f64, mut f: impl FnMut(Point)) {
        let grid = self.grid;
        let centre = grid.cell_of(p);
        let half = libm::ceil(reach_m / grid.cell_m()) as i32;
        grid.for_each_in_window_at_least(centre, half, self.certainty, |di, dj, _| {
            f(grid.cell_centre((centre.0 + di, centre.1 + dj)));
        });
    }

    /// The first arc length in [from, to] where the corridor of half-width `radius_m` is blocked.
    pub fn first_blocked(&self, route: &Route, from: f64, to: f64, radius_m: f64) -> Option<f64> {
        let mut first: Option<f64> = None;
        self.for_each_blocking(route, from, to, radius_m, |projection| {
            if first.is_none_or(|f| projection.s_m < f) {
                first = Some(projection.s_m);
            }
        });
        first
    }

    /// The side of the route (+1 left, −1 right) on which the cells blocking the corridor of
    /// half-width `radius_m` in [from, to] are passed with the smaller lateral offset (left:
    /// the greatest lateral l plus the radius; right: the radius less the least l), if the way
    /// round on it is free: no other certain cell lies on that side, along the blocking cells
    /// and a radius either way, nearer the route than the offset plus the radius. `None` when
    /// nothing blocks, the two offsets differ by `margin_m` or less, or the way is not free.
    pub fn easier_side(
        &self,
        route: &Route,
        (from, to): (f64, f64),
        radius_m: f64,
        margin_m: f64,
    ) -> Option<f64> {
        let (mut least, mut greatest) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut first_s, mut last_s) = (f64::INFINITY, f64::NEG_INFINITY);
        self.for_each_blocking(route, from, to, radius_m, |projection| {
            least = least.min(projection.lateral_m);
            greatest = greatest.max(projection.lateral_m);
            first_s = first_s.min(projection.s_m);
            last_s = last_s.max(projection.s_m);
        });
        let (left, right) = (greatest + radius_m, radius_m - least);
        let (side, offset) = if least > greatest {
            return None;
        } else if left + margin_m < right {
            (1.0, left)
        } else if right + margin_m < left {
            (-1.0, right)
        } else {
            return None;
        };
        let blocking_within = radius_m + 0.5 * self.grid.cell_m();
        let (pass_from, pass_to) = (first_s - radius_m, last_s + radius_m);
        let middle = route.chord_middle(pass_from, pass_to);
        let mut free = true;
        self.near(middle, 0.5 * (pass_to - pass_from) + offset + radius_m, |centre| {
            let projection = route.project(centre, pass_from, pass_to);
            let aside = side * projection.lateral_m;
            if projection.distance_m > blocking_within && aside > 0.0 && aside < offset + radius_m {
                free = false;
            }
        });
        free.then_some(side)
    }

    /// Calls `f` with the projection of every certain cell that blocks the corridor of
    /// half-width `radius_m` in [from, to] (module docs).
    fn for_each_blocking(
        &self,
        route: &Route,
        from: f64,
        to: f64,
        radius_m: f64,
        mut f: impl FnMut(Projection),
    ) {
        let half_cell = 0.5 * self.grid.cell_m();
        let middle = route.chord_middle(from, to);
        let reach = 0.5 * (to - from) + radius_m + 2.0 * half_cell;
        self.near(middle, reach, |centre| {
            let projection = route.project(centre, from, to);
            let behind = to > from && projection.s_m <= from;
            if !behind && projection.distance_m <= radius_m + half_cell {
                f(projection);
            }
        });
    }

    /// No certain cell within `reach_m` of the segment from `a` to `b`.
    pub fn segment_clear(&self, a: Point, b: Point, reach_m: f64) -> bool {
        let (ex, ey) = (b.x_m - a.x_m, b.y_m - a.y_m);
        let len2 = (ex * ex + ey * ey).max(1e-12);
        let middle = Point::new(a.x_m + 0.5 * ex, a.y_m + 0.5 * ey);
        let mut clear = true;
        self.near(middle, 0.5 * libm::sqrt(len2) + reach_m, |c| {
            let t = (((c.x_m - a.x_m) * ex + (c.y_m - a.y_m) * ey) / len2).clamp(0.0, 1.0);
            if libm::hypot(c.x_m - a.x_m - t * ex, c.y_m - a.y_m - t * ey) < reach_m {
                clear = false;
            }
        });
        clear
    }

    /// No certain cell within `reach_m` behind the robot (its rear half-plane).
    pub fn rear_clear(&self, pose: Pose, reach_m: f64) -> bool {
        let mut clear = true;
        self.near(pose.position(), reach_m, |c| {
            let (ahead, left) = pose.to_body(c);
            if ahead < 0.0 && libm::hypot(ahead, left) < reach_m {
                clear = false;
            }
        });
        clear
    }

    /// The distance from `p` to the nearest certain cell, looked for within `reach_m`.
    pub fn nearest(&self, p: Point, reach_m: f64) -> Option<f64> {
        let mut nearest: Option<f64> = None;
        self.near(p, reach_m, |c| {
            let d = c.distance_to(p);
            if d <= reach_m && nearest.is_none_or(|n| d < n) {
                nearest = Some(d);
            }
        });
        nearest
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::route::SegmentSpec;

    fn straight() -> Route {
        Route::new(Pose::new(0.0, 0.0, 0.0), &[SegmentSpec::Line { length_m: 6.0 }]).unwrap()
    }

    #[test]
    fn the_corridor_is_blocked_where_the_first_certain_cell_projects() {
        let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.0, 0.0));
        fn cells(g: &HistogramGrid) -> CertainCells<'_> {
            CertainCells { grid: g, certainty: 3 }
        }
        // A cell centred (2.05, 0.35): 0.35 m from the route, inside r + half a cell = 0.45.
        grid.set((20, 3), 3);
        let s = cells(&grid).first_blocked(&straight(), 0.0, 3.0, 0.4).unwrap();
        assert!((s - 2.05).abs() < 1e-9, "{s}");
        // Outside [from, to], or faint, or 0.55 m aside: free.
        assert_eq!(cells(&grid).first_blocked(&straight(), 0.0, 2.0, 0.4), Some(2.0));
        assert_eq!(cells(&grid).first_blocked(&straight(), 2.1, 3.0, 0.4), None);
        grid.set((20, 3), 2);
        assert_eq!(cells(&grid).first_blocked(&straight(), 0.0, 3.0, 0.4), None);
        grid.set((20, 5), 9);
        assert_eq!(cells(&grid).first_blocked(&straight(), 0.0, 3.0, 0.4), None);
        // The segment from (0, 0) to (3, 0) passes 0.55 m from it: clear at 0.5, not at 0.6.
        let (a, b) = (Point::new(0.0, 0.0), Point::new(3.0, 0.0));
        assert!(cells(&grid).segment_clear(a, b, 0.5) && !cells(&grid).segment_clear(a, b, 0.6));
        // Nearest from (2.05, 0): 0.55; nothing within 0.5.
        assert!((cells(&grid).nearest(Point::new(2.05, 0.0), 1.0).unwrap() - 0.55).abs() < 1e-9);
        assert_eq!(cells(&grid).nearest(Point::new(2.05, 0.0), 0.5), None);
        // Behind a robot at (2.5, 0.5) facing +x it is 0.45 m away: the rear is not clear at 0.6.
        let pose = Pose::new(2.5, 0.5, 0.0);
        assert!(!cells(&grid).rear_clear(pose, 0.6) && cells(&grid).rear_clear(pose, 0.4));
        assert!(cells(&grid).rear_clear(Pose::new(1.5, 0.5, 0.0), 0.6), "ahead of it does not count");
    }

    #[test]
    fn the_easier_side_is_the_one_needing_less_offset_when_its_way_is_free() {
        let mut grid = HistogramGrid::new(81, 0.1, Point::new(0.0, 0.0));
        let certain = |g: &HistogramGrid| {
            CertainCells { grid: g, certainty: 3 }.easier_side(&straight(), (0.0, 4.0), 0.4, 0.05)
        };
        // A box face across the straight at x = 2.05: cells centred y = −0.15 … 0.25. Left it
        // needs 0.25 + 0.4 = 0.65 m, right 0.4 + 0.15 = 0.55 m: right, by more than 0.05 m.
        for j in -2..=2 {
            grid.set((20, j), 9);
        }
        assert_eq!(certain(&grid), Some(-1.0));
        // A post 0.75 m right of the route beside it (not blocking: beyond 0.4 + 0.05) is in the
        // way of the right pass (nearer than 0.55 + 0.4 = 0.95 m): no side.
        grid.set((21, -8), 9);
        assert_eq!(certain(&grid), None);
        // 1.05 m right, beyond 0.95 m: the way is free again.
        grid.set((21, -8), 0);
        grid.set((21, -11), 9);
        assert_eq!(certain(&grid), Some(-1.0));
        // Symmetric (y = −0.15 … 0.15): both 0.55 m, no side; nothing blocking: none either.
        grid.set((20, 2), 0);
        assert_eq!(certain(&grid), None);
        for j in -2..=1 {
            grid.set((20, j), 0);
        }
        assert_eq!(certain(&grid), None);
    }
}
