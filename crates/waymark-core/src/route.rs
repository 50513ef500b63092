//! The route: a centre line of straight lines and tangent arcs, parameterised by arc length.
//!
//! Inputs: a start pose and segment specs (`Line { length_m }` or `Arc { radius_m, turn_rad }`,
//! positive turn = left, each tangent to the one before). Outputs: the pose and curvature at any
//! arc length `s` (metres from the start), and the projection of a point on the route (nearest
//! point within a window of `s`, with the signed lateral offset, positive to the left).
//!
//! Equations: segment poses come from [`integrate_arc`] with
//! curvature κ = 0 (line) or κ = ±1/R (arc); an arc's centre lies 1/κ to the left of its start.
//! A point's projection on an arc is the centre-to-point angle, measured from the start in the
//! direction of travel; its offset is sign(κ)(R − ρ), ρ its distance to the centre.
//!
//! Capacity: at most [`MAX_SEGMENTS`] segments, stored inline (no allocation).

use crate::angle::wrap_angle;
use crate::geometry::{Point, Pose};
use crate::kinematics::integrate_arc;
use core::f64::consts::PI;

/// Most segments a route holds.
pub const MAX_SEGMENTS: usize = 64;

/// One segment as written in a scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SegmentSpec {
    /// A straight line.
    Line {
        /// Its length, m.
        length_m: f64,
    },
    /// An arc tangent to the segment before.
    Arc {
        /// Its radius, m.
        radius_m: f64,
        /// Its turn, rad (positive = left).
        turn_rad: f64,
    },
}

/// Why a route cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RouteError {
    /// No segment at all.
    NoSegments,
    /// More than [`MAX_SEGMENTS`].
    TooManySegments {
        /// How many were given.
        count: usize,
    },
    /// Segment `index` has a length or radius that is not > 0, or a zero or non-finite turn.
    BadSegment {
        /// The segment's index.
        index: usize,
    },
}

impl core::fmt::Display for RouteError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::NoSegments => write!(f, "at least one segment"),
            Self::TooManySegments { count } => write!(f, "at most {MAX_SEGMENTS} segments, found {count}"),
            Self::BadSegment { index } => {
                write!(f, "segment {index} with a length or radius > 0 and a turn ≠ 0")
            }
        }
    }
}

impl core::error::Error for RouteError {}

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Segment {
    start: Pose,
    start_s_m: f64,
    length_m: f64,
    curvature_1pm: f64,
    /// (sin, cos) of the start heading, computed once: a line's projection needs nothing else.
    start_sin_cos: (f64, f64),
    /// An arc's centre and the bearing from it to the start (unused on a line).
    centre: Point,
    start_angle_rad: f64,
}

impl Segment {
    fn new(start: Pose, start_s_m: f64, length_m: f64, curvature_1pm: f64) -> Self {
        let mut segment = Self {
            start,
            start_s_m,
            length_m,
            curvature_1pm,
            start_sin_cos: libm::sincos(start.heading_rad),
            ..Self::default()
        };
        if curvature_1pm != 0.0 {
            segment.centre = start.transform_point(0.0, 1.0 / curvature_1pm);
            segment.start_angle_rad = segment.centre.bearing_to(start.position());
        }
        segment
    }

    /// The pose at `local_m` along it: [`integrate_arc`]; on a line, the same numbers from the
    /// stored (sin, cos).
    fn pose_at_local(&self, local_m: f64) -> Pose {
        if self.curvature_1pm == 0.0 {
            let (s, c) = self.start_sin_cos;
            let (x, y) = (self.start.x_m + local_m * c, self.start.y_m + local_m * s);
            return Pose { x_m: x, y_m: y, heading_rad: self.start.heading_rad };
        }
        integrate_arc(self.start, local_m, local_m * self.curvature_1pm)
    }

    /// `p` in the body frame of the start pose: [`Pose::to_body`] with the stored (sin, cos).
    fn start_to_body(&self, p: Point) -> (f64, f64) {
        self.start.to_body_with(self.start_sin_cos, p)
    }

    /// `p` in the body frame of the segment's pose at `local_m`. On a line that pose has the
    /// start's heading, so this is [`Pose::to_body`] of [`Self::pose_at_local`] with the stored
    /// (sin, cos), the same numbers without the two sines.
    fn body_frame_at_local(&self, local_m: f64, p: Point) -> (f64, f64) {
        let pose = self.pose_at_local(local_m);
        if self.curvature_1pm != 0.0 {
            return pose.to_body(p);
        }
        pose.to_body_with(self.start_sin_cos, p)
    }

    /// Local arc length of the point of this segment nearest `p`, clamped to `[lo, hi]`.
    fn nearest_local(&self, p: Point, lo: f64, hi: f64) -> f64 {
        if self.curvature_1pm == 0.0 {
            let (forward, _) = self.start_to_body(p);
            return forward.clamp(lo, hi);
        }
        let radius = 1.0 / libm::fabs(self.curvature_1pm);
        let (centre, start_angle) = (self.centre, self.start_angle_rad);
        let point_angle = centre.bearing_to(p);
        let mut swept = if self.curvature_1pm > 0.0 {
            wrap_angle(point_angle - start_angle)
        } else {
            wrap_angle(start_angle - point_angle)
        };
        if swept < 0.0 {
            swept += 2.0 * PI;
        }
        let local = swept * radius;
        if local >= lo && local <= hi {
            return local;
        }
        let d_lo = self.pose_at_local(lo).position().distance_to(p);
        let d_hi = self.pose_at_local(hi).position().distance_to(p);
        if d_lo <= d_hi {
            lo
        } else {
            hi
        }
    }
}

/// A point's projection on the route.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projection {
    /// Arc length of the nearest route point, metres.
    pub s_m: f64,
    /// Distance from the point to the route, metres (≥ 0).
    pub distance_m: f64,
    /// Lateral offset in the route's tangent frame at `s_m`, positive to the left.
    pub lateral_m: f64,
}

/// Lines and tangent arcs from a start pose.
#[derive(Clone, Debug, PartialEq)]
pub struct Route {
    segments: [Segment; MAX_SEGMENTS],
    count: usize,
    length_m: f64,
}

impl Route {
    /// The route from `start` through `specs` (at most [`MAX_SEGMENTS`]).
    pub fn new(start: Pose, specs: &[SegmentSpec]) -> Result<Self, RouteError> {
        if specs.is_empty() {
            return Err(RouteError::NoSegments);
        }
        if specs.len() > MAX_SEGMENTS {
            return Err(RouteError::TooManySegments { count: specs.len() });
        }
        let mut segments = [Segment::default(); MAX_SEGMENTS];
        let mut pose = start;
        let mut s = 0.0;
        for (index, spec) in specs.iter().enumerate() {
            let (length_m, curvature_1pm) = match *spec {
                SegmentSpec::Line { length_m } => (length_m, 0.0),
                SegmentSpec::Arc { radius_m, turn_rad } => {
                    let bad_radius = radius_m <= 0.0 || !radius_m.is_finite();
                    if bad_radius || !turn_rad.is_finite() || turn_rad == 0.0 {
                        return Err(RouteError::BadSegment { index });
                    }
                    (radius_m * libm::fabs(turn_rad), libm::copysign(1.0 / radius_m, turn_rad))
                }
            };
            if !(length_m > 0.0 && length_m.is_finite()) {
                return Err(RouteError::BadSegment { index });
            }
            let segment = Segment::new(pose, s, length_m, curvature_1pm);
            pose = segment.pose_at_local(length_m);
            s += length_m;
            segments[index] = segment;
        }
        Ok(Self { segments, count: specs.len(), length_m: s })
    }

    /// Its length, m.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// The pose at s = 0.
    pub fn start_pose(&self) -> Pose {
        self.segments[0].start
    }

    /// The pose at its end (the goal).
    pub fn end_pose(&self) -> Pose {
        self.pose_at(self.length_m)
    }

    fn segments(&self) -> &[Segment] {
        &self.segments[..self.count]
    }

    /// Whether `a` and `b` both lie on one straight segment of the route: within `tolerance_m`
    /// of its line, and between its ends (extended by `tolerance_m`). A fact of map and route,
    /// known before the robot moves (the heading fix's "one straight").
    pub fn on_one_straight(&self, a: Point, b: Point, tolerance_m: f64) -> bool {
        self.segments().iter().filter(|seg| seg.curvature_1pm == 0.0).any(|seg| {
            let on = |p: Point| {
                let (forward, left) = seg.start_to_body(p);
                libm::fabs(left) <= tolerance_m
                    && forward >= -tolerance_m
                    && forward <= seg.length_m + tolerance_m
            };
            on(a) && on(b)
        })
    }

    /// Each segment's length (m) and curvature (1/m, positive = left), in order.
    pub fn spans(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.segments().iter().map(|seg| (seg.length_m, seg.curvature_1pm))
    }

    fn segment_at(&self, s_m: f64) -> &Segment {
        let segments = self.segments();
        let index = segments.iter().rposition(|seg| seg.start_s_m <= s_m).unwrap_or(0);
        &segments[index]
    }

    /// The pose at arc length `s_m`, clamped to the route.
    pub fn pose_at(&self, s_m: f64) -> Pose {
        let s = s_m.clamp(0.0, self.length_m);
        let seg = self.segment_at(s);
        seg.pose_at_local((s - seg.start_s_m).min(seg.length_m))
    }

    /// The middle of the chord from arc length `from` to `to`: every route point between lies
    /// within (to − from)/2 of it (each is within its arc length of both ends), so a square of
    /// that half-side about it holds the whole stretch.
    pub fn chord_middle(&self, from: f64, to: f64) -> Point {
        let (a, b) = (self.pose_at(from).position(), self.pose_at(to).position());
        Point::new(0.5 * (a.x_m + b.x_m), 0.5 * (a.y_m + b.y_m))
    }

    /// Curvature (1/m, positive = turning left) at arc length `s_m`.
    pub fn curvature_at(&self, s_m: f64) -> f64 {
        self.segment_at(s_m.clamp(0.0, self.length_m)).curvature_1pm
    }

    /// The projection of `p` on the part of the route with `s` in `[s_from, s_to]`.
    pub fn project(&self, p: Point, s_from: f64, s_to: f64) -> Projection {
        let from = s_from.clamp(0.0, self.length_m);
        let to = s_to.clamp(from, self.length_m);
        let mut best = Projection { s_m: from, distance_m: f64::INFINITY, lateral_m: 0.0 };
        for seg in self.segments() {
            let seg_end = seg.start_s_m + seg.length_m;
            if seg_end < from || seg.start_s_m > to {
                continue;
            }
            let lo = (from - seg.start_s_m).max(0.0);
            // Never below lo, even where rounding puts a tiny segment's end before `from`.
            let hi = (to - seg.start_s_m).min(seg.length_m).max(lo);
            let local = seg.nearest_local(p, lo, hi);
            let (forward, left) = seg.body_frame_at_local(local, p);
            let distance_m = libm::hypot(forward, left);
            if distance_m < best.distance_m {
                best = Projection { s_m: seg.start_s_m + local, distance_m, lateral_m: left };
            }
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::angle::deg_to_rad;

    /// The fixture route of paper-lab.
    pub(crate) fn paper_route() -> Route {
        let specs = [
            SegmentSpec::Line { length_m: 2.0 },
            SegmentSpec::Arc { radius_m: 1.0, turn_rad: deg_to_rad(90.0) },
            SegmentSpec::Line { length_m: 1.0 },
            SegmentSpec::Arc { radius_m: 1.0, turn_rad: deg_to_rad(-90.0) },
            SegmentSpec::Line { length_m: 0.5 },
        ];
        Route::new(Pose::new(0.0, 0.0, 0.0), &specs).unwrap()
    }

    #[test]
    fn paper_route_length_and_end_from_geometry() {
        let route = paper_route();
        assert!((route.length_m() - (2.0 + PI / 2.0 + 1.0 + PI / 2.0 + 0.5)).abs() < 1e-12);
        let end = route.end_pose();
        // Line to (2,0); left quarter circle about (2,1) to (3,1); up to (3,2); right quarter
        // circle about (4,2) to (4,3); 0.5 m along +x to (4.5, 3).
        assert!((end.x_m - 4.5).abs() < 1e-12 && (end.y_m - 3.0).abs() < 1e-12);
        assert!(end.heading_rad.abs() < 1e-12);
        let mid_arc = route.pose_at(2.0 + PI / 4.0);
        let r = core::f64::consts::FRAC_1_SQRT_2;
        assert!((mid_arc.x_m - (2.0 + r)).abs() < 1e-12 && (mid_arc.y_m - (1.0 - r)).abs() < 1e-12);
        assert!((route.curvature_at(2.5) - 1.0).abs() < 1e-12);
        assert!((route.curvature_at(3.0 + PI / 2.0 + 0.5) + 1.0).abs() < 1e-12);
    }

    #[test]
    fn projection_signs_and_distances() {
        let route = paper_route();
        let left_of_line = route.project(Point::new(1.0, 0.03), 0.0, route.length_m());
        assert!((left_of_line.s_m - 1.0).abs() < 1e-12 && (left_of_line.lateral_m - 0.03).abs() < 1e-12);
        // Inside the first (left) arc, 0.9 m from its centre (2, 1): 0.1 m left of the route.
        let a = deg_to_rad(-45.0);
        let inside = Point::new(2.0 + 0.9 * libm::cos(a), 1.0 + 0.9 * libm::sin(a));
        let pr = route.project(inside, 0.0, route.length_m());
        assert!((pr.lateral_m - 0.1).abs() < 1e-12 && (pr.distance_m - 0.1).abs() < 1e-12);
        assert!((pr.s_m - (2.0 + PI / 4.0)).abs() < 1e-12);
        // Outside the second (right) arc, centre (4, 2): 1.2 m out is 0.2 m to the left.
        let b = deg_to_rad(135.0);
        let outside = Point::new(4.0 + 1.2 * libm::cos(b), 2.0 + 1.2 * libm::sin(b));
        let pr = route.project(outside, 0.0, route.length_m());
        assert!((pr.lateral_m - 0.2).abs() < 1e-12);
    }

    #[test]
    fn window_keeps_projection_near_progress() {
        let route = paper_route();
        // (3, 0.5) is nearer the vertical line (s ≈ 3.57..) than the first line? It is 0.5 from
        // both; a window around s = 1 keeps it on the first line.
        let pr = route.project(Point::new(2.5, 0.2), 0.0, 1.5);
        assert!((pr.s_m - 1.5).abs() < 1e-12);
    }

    #[test]
    fn magnets_on_one_straight_by_geometry() {
        // 2 m east, a quarter turn left of r = 1 m, 2 m north.
        let specs = [
            SegmentSpec::Line { length_m: 2.0 },
            SegmentSpec::Arc { radius_m: 1.0, turn_rad: deg_to_rad(90.0) },
            SegmentSpec::Line { length_m: 2.0 },
        ];
        let route = Route::new(Pose::new(0.0, 0.0, 0.0), &specs).expect("route");
        let p = Point::new;
        assert!(route.on_one_straight(p(0.5, 0.0), p(1.5, 0.004), 0.08));
        assert!(route.on_one_straight(p(3.0, 1.5), p(3.0, 2.9), 0.08), "the second straight");
        assert!(!route.on_one_straight(p(1.5, 0.0), p(3.0, 1.5), 0.08), "across the turn");
        assert!(!route.on_one_straight(p(0.5, 0.0), p(1.5, 0.2), 0.08), "off the line");
        assert!(!route.on_one_straight(p(0.5, 0.0), p(2.5, 0.0), 0.08), "beyond the straight's end");
    }

    #[test]
    fn bad_segments_refused() {
        let bad = [SegmentSpec::Arc { radius_m: 0.0, turn_rad: 1.0 }];
        assert_eq!(Route::new(Pose::default(), &bad), Err(RouteError::BadSegment { index: 0 }));
        assert_eq!(Route::new(Pose::default(), &[]), Err(RouteError::NoSegments));
    }
}
