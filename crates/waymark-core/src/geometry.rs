//! Points and poses in the REP-103 world frame (x forward, y left, heading counter-clockwise
//! from +x), in metres and radians.

use crate::angle::wrap_angle;

/// Where a squared distance may disagree in its comparison with the exact one's square,
/// relative (both round to ~1e-16).
const SQUARED_ROUNDING: f64 = 1e-12;

/// A point in the world frame, metres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Point {
    /// x, m.
    pub x_m: f64,
    /// y, m.
    pub y_m: f64,
}

impl Point {
    /// The point (x, y), m.
    pub const fn new(x_m: f64, y_m: f64) -> Self {
        Self { x_m, y_m }
    }

    /// Euclidean distance to `other`, metres.
    pub fn distance_to(self, other: Point) -> f64 {
        libm::hypot(other.x_m - self.x_m, other.y_m - self.y_m)
    }

    /// Whether `other` lies nearer than `reach_m` (`distance_to(other) < reach_m`, the same
    /// answer): from the squared distance, with the exact distance only where the two could
    /// disagree (a relative 1e-12 of the square, far beyond either's rounding). For tests run
    /// on many points a tick, where `hypot` is the cost.
    pub fn is_nearer_than(self, other: Point, reach_m: f64) -> bool {
        self.compare_distance(other, reach_m).unwrap_or_else(|| self.distance_to(other) < reach_m)
    }

    /// Whether `other` lies within `reach_m` (`distance_to(other) <= reach_m`, the same answer),
    /// as [`Self::is_nearer_than`].
    pub fn is_within(self, other: Point, reach_m: f64) -> bool {
        self.compare_distance(other, reach_m).unwrap_or_else(|| self.distance_to(other) <= reach_m)
    }

    /// `Some(nearer)` where the squared distance settles whether `other` is nearer than
    /// `reach_m`; `None` within the rounding band about it.
    fn compare_distance(self, other: Point, reach_m: f64) -> Option<bool> {
        let (dx, dy) = (other.x_m - self.x_m, other.y_m - self.y_m);
        let (d2, reach2) = (dx * dx + dy * dy, reach_m * reach_m);
        if d2 < reach2 * (1.0 - SQUARED_ROUNDING) {
            Some(true)
        } else if d2 > reach2 * (1.0 + SQUARED_ROUNDING) {
            Some(false)
        } else {
            None
        }
    }

    /// The direction from this point to `other`, rad (world frame, counter-clockwise from +x).
    pub fn bearing_to(self, other: Point) -> f64 {
        libm::atan2(other.y_m - self.y_m, other.x_m - self.x_m)
    }

    /// Whether both coordinates are finite.
    pub fn is_finite(self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite()
    }
}

/// A pose: position in metres and heading in radians, wrapped to (−π, π].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// x, m.
    pub x_m: f64,
    /// y, m.
    pub y_m: f64,
    /// Heading, rad, counter-clockwise from +x, wrapped to (−π, π].
    pub heading_rad: f64,
}

impl Pose {
    /// The pose (x, y, θ), θ wrapped to (−π, π].
    pub fn new(x_m: f64, y_m: f64, heading_rad: f64) -> Self {
        Self { x_m, y_m, heading_rad: wrap_angle(heading_rad) }
    }

    /// Its position.
    pub fn position(self) -> Point {
        Point::new(self.x_m, self.y_m)
    }

    /// The point `forward_m` ahead of and `left_m` to the left of this pose.
    pub fn transform_point(self, forward_m: f64, left_m: f64) -> Point {
        self.transform_point_with(libm::sincos(self.heading_rad), forward_m, left_m)
    }

    /// [`Self::transform_point`] with the (sin, cos) of the heading given, for a caller that
    /// holds them.
    pub fn transform_point_with(self, (s, c): (f64, f64), forward_m: f64, left_m: f64) -> Point {
        Point::new(self.x_m + forward_m * c - left_m * s, self.y_m + forward_m * s + left_m * c)
    }

    /// `p` expressed in this pose's body frame: (forward, left), metres.
    pub fn to_body(self, p: Point) -> (f64, f64) {
        self.to_body_with(libm::sincos(self.heading_rad), p)
    }

    /// [`Self::to_body`] with the (sin, cos) of the heading given, for a caller that holds them.
    pub fn to_body_with(self, (s, c): (f64, f64), p: Point) -> (f64, f64) {
        let dx = p.x_m - self.x_m;
        let dy = p.y_m - self.y_m;
        (c * dx + s * dy, -s * dx + c * dy)
    }

    /// Whether x, y and θ are all finite.
    pub fn is_finite(self) -> bool {
        self.x_m.is_finite() && self.y_m.is_finite() && self.heading_rad.is_finite()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::FRAC_PI_2;

    #[test]
    fn body_frame_round_trip() {
        let pose = Pose::new(1.0, 2.0, FRAC_PI_2);
        let p = pose.transform_point(0.5, 0.25);
        // Facing +y: forward is +y, left is −x.
        assert!((p.x_m - 0.75).abs() < 1e-12 && (p.y_m - 2.5).abs() < 1e-12);
        let (f, l) = pose.to_body(p);
        assert!((f - 0.5).abs() < 1e-12 && (l - 0.25).abs() < 1e-12);
    }

    #[test]
    fn nearer_and_within_answer_as_the_exact_distance_does() {
        // A 3-4-5 triangle: exactly 5 m apart.
        let (a, b) = (Point::new(1.0, 1.0), Point::new(4.0, 5.0));
        assert!(!a.is_nearer_than(b, 5.0) && a.is_within(b, 5.0), "at the reach: within, not nearer");
        assert!(a.is_nearer_than(b, 5.0 + 1e-9) && !a.is_within(b, 5.0 - 1e-9));
        assert!(a.is_nearer_than(b, 6.0) && !a.is_within(b, 4.0));
        // Against distance_to on points across the rounding band, both ways round.
        for k in -50..=50 {
            let reach = 5.0 * (1.0 + f64::from(k) * 1e-15);
            assert_eq!(a.is_nearer_than(b, reach), a.distance_to(b) < reach, "{reach}");
            assert_eq!(b.is_within(a, reach), b.distance_to(a) <= reach, "{reach}");
        }
    }
}
