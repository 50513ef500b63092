//! The HIMM update of one range reading, with the cone's free space (part of
//! [`HistogramGrid`]; the rules, their units and references are in the module docs of
//! [`super`]): the echo's +3 and its ray's −1, the cone's edge rays, and the cone's interior
//! emptied where it is certain.

use super::{HistogramGrid, Range};
use crate::geometry::{Point, Pose};

/// Rays a cone's free space is cleared along, the acoustic axis included (odd).
pub const CONE_RAYS: usize = 3;
/// The cone's other rays clear at most this far, m (phantoms matter near the robot).
const CONE_CLEARS_TO_M: f64 = 2.0;
/// The cone's other rays stop this many cells short of the echo: a cell the ray enters before
/// that can hold no part of what echoed (a cell's diagonal is 1.41 cells).
const CONE_SHORT_CELLS: f64 = 2.0;
/// The cone's other rays leave cells of at least this certainty alone (echoed at least twice):
/// a small obstacle just outside a cone shares cells with its edge rays.
const CONE_KEEPS_CERTAINTY: u8 = 6;

/// A cell wholly within the cone and wholly nearer than the echo by this many cells is empty
/// (it would have echoed).
const INTERIOR_SHORT_CELLS: f64 = 1.0;
/// The interior is emptied out to at most this far, m.
pub const INTERIOR_TO_M: f64 = 2.5;
/// The most cells one interior scan empties (a bound, not a tuning: a 2.5 m cone holds ~120).
const INTERIOR_MAX: usize = 512;

impl HistogramGrid {
    /// Empties every cell that lies wholly within `reach_m` of the sensor and wholly within
    /// ±`half_rad` of its axis: had anything been there, the sonar's nearest echo would have
    /// come from it (Moravec & Elfes 1985's empty region, taken where it is certain).
    fn empty_interior(&mut self, sensor: Pose, reach_m: f64, half_rad: f64) {
        if !(reach_m > 0.0 && half_rad > 0.0 && half_rad < core::f64::consts::FRAC_PI_2) {
            return;
        }
        let (s, c) = libm::sincos(sensor.heading_rad);
        let (sin_half, cos_half) = libm::sincos(half_rad);
        let tan_half = sin_half / cos_half;
        let (cell, reach2) = (self.cell_m, reach_m * reach_m);
        let (rows, columns) = self.sector_cells(sensor, (s, c), reach_m, (sin_half, cos_half));
        let mut emptied: heapless::Vec<(i32, i32), INTERIOR_MAX> = heapless::Vec::new();
        let inside = |p: Point| {
            let (fwd, left) = sensor.to_body_with((s, c), p);
            fwd > 0.0 && libm::fabs(left) <= fwd * tan_half && fwd * fwd + left * left <= reach2
        };
        self.scan_rectangle(&self.occupied, rows, columns, |i, j, _| {
            let (x0, y0) = (i as f64 * cell, j as f64 * cell);
            let corners = [(x0, y0), (x0 + cell, y0), (x0, y0 + cell), (x0 + cell, y0 + cell)];
            if corners.iter().all(|&(x, y)| inside(Point::new(x, y))) {
                let _ = emptied.push((i, j));
            }
        });
        for &cell in &emptied {
            self.set(cell, 0);
        }
    }

    /// The world rows and columns (inclusive) of the box round the sector of `reach_m` and
    /// ±`half` (< 90°, its sine and cosine) from `sensor` (its heading's sine and cosine): its
    /// apex, its arc's two ends, and the arc's points due east, north, west or south of the apex
    /// where the arc passes them.
    pub(in crate::vfh) fn sector_cells(
        &self,
        sensor: Pose,
        heading: (f64, f64),
        reach_m: f64,
        (sin_half, cos_half): (f64, f64),
    ) -> ((i32, i32), (i32, i32)) {
        let apex = sensor.position();
        let (mut low, mut high) = (apex, apex);
        let mut take = |p: Point| {
            low = Point::new(low.x_m.min(p.x_m), low.y_m.min(p.y_m));
            high = Point::new(high.x_m.max(p.x_m), high.y_m.max(p.y_m));
        };
        let (forward, aside) = (reach_m * cos_half, reach_m * sin_half);
        take(sensor.transform_point_with(heading, forward, aside));
        take(sensor.transform_point_with(heading, forward, -aside));
        // The unit vectors east, north, west, south in the sensor's frame: (cos, −sin) of the
        // heading turned by quarters; the arc passes one when it lies within the cone.
        let (s, c) = heading;
        for (x, y) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)] {
            let (along, across) = (x * c + y * s, y * c - x * s);
            if along > 0.0 && libm::fabs(across) <= along * sin_half / cos_half {
                take(Point::new(apex.x_m + reach_m * x, apex.y_m + reach_m * y));
            }
        }
        let (a, b) = (self.cell_of(low), self.cell_of(high));
        ((a.0, b.0), (a.1, b.1))
    }

    /// The HIMM update of one reading from a sensor at `sensor` (position and acoustic axis).
    pub fn update(&mut self, sensor: Pose, range: Range, min_range_m: f64, max_range_m: f64) {
        self.update_cone(sensor, range, (min_range_m, max_range_m), 0.0, 0.0);
    }

    /// The HIMM update with the cone's free space (module docs): also −1 along `CONE_RAYS` − 1
    /// more rays spread evenly over ±`half_beam_rad`, each to `CONE_SHORT_CELLS` short of the echo.
    /// The echo goes `echo_bearing_rad` from the axis (where the cone's neighbours place it,
    /// `navigator::avoidance::bearing`; 0 for HIMM's axis), and that ray is the one cleared to it.
    pub fn update_cone(
        &mut self,
        sensor: Pose,
        range: Range,
        (min_range_m, max_range_m): (f64, f64),
        half_beam_rad: f64,
        echo_bearing_rad: f64,
    ) {
        let echo_ray = Pose::new(sensor.x_m, sensor.y_m, sensor.heading_rad + echo_bearing_rad);
        if half_beam_rad > 0.0 && range == Range::TooClose {
            return; // the cone model: somewhere within the minimum range, place unknown
        }
        let (clear_to, hit) = match range {
            Range::Echo(r) => (r, Some(r)),
            Range::NoEcho => (max_range_m, None),
            Range::TooClose => (0.0, Some(min_range_m)),
        };
        let hit_cell = hit.map(|r| self.cell_of(echo_ray.transform_point(r, 0.0)));
        if half_beam_rad > 0.0 {
            let side_to = match range {
                Range::Echo(r) => r - CONE_SHORT_CELLS * self.cell_m,
                Range::NoEcho => max_range_m,
                Range::TooClose => 0.0,
            }
            .min(CONE_CLEARS_TO_M);
            let interior_to = match range {
                Range::Echo(r) => r - INTERIOR_SHORT_CELLS * self.cell_m,
                _ => max_range_m,
            }
            .min(INTERIOR_TO_M);
            self.empty_interior(sensor, interior_to, half_beam_rad);
            let half = (CONE_RAYS / 2) as i32;
            for k in (-half..=half).filter(|&k| k != 0) {
                let offset = half_beam_rad * k as f64 / half as f64;
                let ray = Pose::new(sensor.x_m, sensor.y_m, sensor.heading_rad + offset);
                self.for_each_occupied_on_ray(ray, side_to, &mut |grid: &mut Self, cell, k| {
                    let value = grid.cells[k];
                    if value < CONE_KEEPS_CERTAINTY && Some(cell) != hit_cell {
                        grid.store(k, value - 1);
                    }
                });
            }
        }
        let mut before = |grid: &mut Self, cell, k: usize| {
            if Some(cell) != hit_cell {
                grid.store(k, grid.cells[k] - 1);
            }
        };
        self.for_each_occupied_on_ray(echo_ray, clear_to, &mut before);
        if let Some(cell) = hit_cell {
            self.add(cell, 3);
        }
    }
}
