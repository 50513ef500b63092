//! Ultrasonic range sensors: sensor i sits at `mount_radius_m` from the robot's centre on bearing
//! `angles[i]`, pointing outward, and returns the nearest echo inside its cone (half-angle
//! `beam_width/2`). They fire in turn, sensor i at (n + i/count)/`rate_hz`.
//!
//! Ranges are rounded to f32, as `sensor_msgs/Range` carries them. Readings follow REP-117: a number in [min, max] (true range plus N(0, σ) noise, clamped);
//! +Inf when nothing lies within `max_range_m`; −Inf when the echo is closer than `min_range_m`;
//! NaN for an erroneous reading. Faults, drawn per firing: a reading lost (never delivered), a
//! NaN, or a phantom echo at a uniform range. Every firing draws the same numbers whatever
//! happens, so faults never shift the other draws.
//!
//! Nearest point of an obstacle inside a cone from its apex: for a disc, its nearest point if
//! that lies inside the cone, else the nearer entry of the two edge rays into it; for a box,
//! the nearest point of each edge if inside the cone, and the edge rays' crossings of the edges.

use crate::noise::{Source, Stream};
use crate::schedule::Schedule;
use crate::world::{Obstacle, World};
use waymark_core::geometry::{Point, Pose};

#[derive(Clone, Debug, PartialEq)]
pub struct SonarModel {
    pub angles_rad: Vec<f64>,
    pub mount_radius_m: f64,
    pub min_range_m: f64,
    pub max_range_m: f64,
    pub beam_width_rad: f64,
    pub rate_hz: f64,
    pub noise_std_m: f64,
    pub nan_probability: f64,
    pub dropout_probability: f64,
    pub phantom_probability: f64,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SonarSample {
    pub stamp_us: u64,
    pub sensor: u8,
    pub range_m: f64,
}

/// One firing's cone: the sensor's pose with its heading's sine and cosine, and the half-angle's
/// sine, cosine and tangent, worked out once for every obstacle the reading looks at.
struct Cone {
    sensor: Pose,
    heading: (f64, f64),
    half: (f64, f64),
    tan_half: f64,
}

impl Cone {
    fn new(sensor: Pose, half_rad: f64) -> Self {
        let (sin_half, cos_half) = (half_rad.sin(), half_rad.cos());
        Self {
            sensor,
            heading: libm::sincos(sensor.heading_rad),
            half: (sin_half, cos_half),
            tan_half: sin_half / cos_half,
        }
    }

    fn local(&self, p: Point) -> Point {
        let (x, y) = self.sensor.to_body_with(self.heading, p);
        Point::new(x, y)
    }

    /// Whether a point of the sensor's frame lies inside the cone (|atan2(y, x)| ≤ half).
    fn contains(&self, p: Point) -> bool {
        p.x_m > 0.0 && p.y_m.abs() <= p.x_m * self.tan_half
    }

    /// The world-frame corners (inclusive) of the box round the cone out to `reach_m`: its
    /// apex, the ends of its edges, and the arc's points due east, north, west or south of the
    /// apex where the arc passes them.
    fn bounds(&self, reach_m: f64) -> (Point, Point) {
        let apex = self.sensor.position();
        let (mut low, mut high) = (apex, apex);
        let mut take = |p: Point| {
            low = Point::new(low.x_m.min(p.x_m), low.y_m.min(p.y_m));
            high = Point::new(high.x_m.max(p.x_m), high.y_m.max(p.y_m));
        };
        let (sin_half, cos_half) = self.half;
        let (forward, aside) = (reach_m * cos_half, reach_m * sin_half);
        take(self.sensor.transform_point_with(self.heading, forward, aside));
        take(self.sensor.transform_point_with(self.heading, forward, -aside));
        for (x, y) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (0.0, -1.0)] {
            let direction = self.local(Point::new(apex.x_m + x, apex.y_m + y));
            if self.contains(direction) {
                take(Point::new(apex.x_m + reach_m * x, apex.y_m + reach_m * y));
            }
        }
        (low, high)
    }

    /// Range from the apex to the nearest point of `o` inside the cone (module docs).
    fn range_to(&self, o: &Obstacle) -> Option<f64> {
        let (sin_half, cos_half) = self.half;
        let edges = [(cos_half, sin_half), (cos_half, -sin_half)];
        match *o {
            Obstacle::Circle { centre, radius_m } => {
                let c = self.local(centre);
                let d = c.x_m.hypot(c.y_m);
                if d <= radius_m {
                    return Some(0.0);
                }
                if self.contains(c) {
                    return Some(d - radius_m);
                }
                edges
                    .iter()
                    .filter_map(|&(ux, uy)| {
                        let t0 = c.x_m * ux + c.y_m * uy;
                        let perp2 = d * d - t0 * t0;
                        (t0 > 0.0 && perp2 <= radius_m * radius_m)
                            .then(|| t0 - (radius_m * radius_m - perp2).sqrt())
                    })
                    .reduce(f64::min)
            }
            Obstacle::Box { .. } => {
                let corners = o.corners()?.map(|p| self.local(p));
                if o.distance(self.sensor.position()) == 0.0 {
                    return Some(0.0);
                }
                let mut best: Option<f64> = None;
                let mut keep = |t: f64| best = Some(best.map_or(t, |b: f64| b.min(t)));
                for k in 0..4 {
                    let (a, b) = (corners[k], corners[(k + 1) % 4]);
                    let (ex, ey) = (b.x_m - a.x_m, b.y_m - a.y_m);
                    let len2 = ex * ex + ey * ey;
                    let s = (-(a.x_m * ex + a.y_m * ey) / len2).clamp(0.0, 1.0);
                    let nearest = Point::new(a.x_m + s * ex, a.y_m + s * ey);
                    if self.contains(nearest) {
                        keep(nearest.distance_to(Point::new(0.0, 0.0)));
                    }
                    for &(ux, uy) in &edges {
                        // Solve t·u = a + s·e for t > 0, s in [0, 1].
                        let det = ux * (-ey) + uy * ex;
                        if det.abs() < 1e-15 {
                            continue;
                        }
                        let t = (a.x_m * (-ey) + a.y_m * ex) / det;
                        let s = (ux * a.y_m - uy * a.x_m) / det;
                        if t > 0.0 && (0.0..=1.0).contains(&s) {
                            keep(t);
                        }
                    }
                }
                best
            }
        }
    }
}

/// Range from the apex (origin, axis +x) to the nearest point of `o` inside the cone of
/// half-angle `half` of the sensor at `sensor`.
#[cfg(test)]
fn cone_range(o: &Obstacle, sensor: Pose, half: f64) -> Option<f64> {
    Cone::new(sensor, half).range_to(o)
}

/// The ring of range sensors.
#[derive(Clone, Debug)]
pub struct Sonars {
    model: SonarModel,
    /// Each sensor's position in the body frame (forward, left), m.
    mounts: Vec<(f64, f64)>,
    schedules: Vec<Schedule>,
    noise: Stream,
    faults: Stream,
}

impl Sonars {
    pub fn new(model: SonarModel, seed: u64) -> Self {
        let count = model.angles_rad.len() as u64;
        let schedules = (0..count).map(|i| Schedule::with_phase(model.rate_hz, i, count)).collect();
        let radius = model.mount_radius_m;
        let mounts = model.angles_rad.iter().map(|a| (radius * a.cos(), radius * a.sin())).collect();
        Self {
            model,
            mounts,
            schedules,
            noise: Stream::new(seed, Source::Sonar),
            faults: Stream::new(seed, Source::SonarFaults),
        }
    }

    pub fn model(&self) -> &SonarModel {
        &self.model
    }

    /// The pose of sensor `i` (position and acoustic axis) on a robot at `robot`.
    pub fn sensor_pose(&self, robot: Pose, i: usize) -> Pose {
        let (forward, left) = self.mounts[i];
        let p = robot.transform_point(forward, left);
        Pose::new(p.x_m, p.y_m, robot.heading_rad + self.model.angles_rad[i])
    }

    /// The true distance to the nearest echo of sensor `i`, if any lies within `max_range_m`.
    pub fn true_range(&self, robot: Pose, world: &World, i: usize) -> Option<f64> {
        let cone = Cone::new(self.sensor_pose(robot, i), 0.5 * self.model.beam_width_rad);
        let mut best: Option<f64> = None;
        // Only the buckets under the cone's bounding box.
        let (low, high) = cone.bounds(self.model.max_range_m);
        world.within(low, high, |o| {
            if let Some(r) = cone.range_to(o) {
                best = Some(best.map_or(r, |b: f64| b.min(r)));
            }
        });
        best.filter(|r| *r <= self.model.max_range_m)
    }

    /// The readings due at `now_us`, appended to `out`.
    pub fn sample(&mut self, now_us: u64, robot: Pose, world: &World, out: &mut Vec<SonarSample>) {
        for i in 0..self.schedules.len() {
            if !self.schedules[i].take_due(now_us) {
                continue;
            }
            let m = &self.model;
            let (lost, nan, phantom, phantom_at) =
                (self.faults.uniform(), self.faults.uniform(), self.faults.uniform(), self.faults.uniform());
            let noise = self.noise.gaussian(m.noise_std_m);
            if lost < m.dropout_probability {
                continue;
            }
            let range_m = if nan < m.nan_probability {
                f64::NAN
            } else if phantom < m.phantom_probability {
                m.min_range_m + phantom_at * (m.max_range_m - m.min_range_m)
            } else {
                match self.true_range(robot, world, i) {
                    None => f64::INFINITY,
                    Some(r) if r < m.min_range_m => f64::NEG_INFINITY,
                    Some(r) => (r + noise).clamp(m.min_range_m, m.max_range_m),
                }
            };
            // A real sonar reports a few millimetres at best, and logs carry ranges as f32
            // (`sensor_msgs/Range`): the reading is what an f32 holds, so a log replays exactly.
            let range_m = f64::from(range_m as f32);
            out.push(SonarSample { stamp_us: now_us, sensor: i as u8, range_m });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    const HALF: f64 = 12.5 * PI / 180.0;

    /// Brute force: the nearest of many points sampled inside the cone and the obstacle.
    fn brute(o: &Obstacle, sensor: Pose) -> Option<f64> {
        let mut best: Option<f64> = None;
        for a in 0..=400 {
            let angle = -HALF + 2.0 * HALF * a as f64 / 400.0;
            for k in 0..8000 {
                let r = k as f64 * 0.0005;
                let p = Pose::new(sensor.x_m, sensor.y_m, sensor.heading_rad + angle).transform_point(r, 0.0);
                if o.distance(p) == 0.0 {
                    best = Some(best.map_or(r, |b: f64| b.min(r)));
                    break;
                }
            }
        }
        best
    }

    #[test]
    fn circle_echo_by_hand_and_by_brute_force() {
        let sensor = Pose::new(0.0, 0.0, 0.0);
        let ahead = Obstacle::Circle { centre: Point::new(2.0, 0.0), radius_m: 0.5 };
        assert!((cone_range(&ahead, sensor, HALF).unwrap() - 1.5).abs() < 1e-12);
        // Off axis: centre at 20° (outside the 12.5° cone) but the disc reaches into it.
        let off = Obstacle::Circle {
            centre: Point::new(2.0 * 20f64.to_radians().cos(), 2.0 * 20f64.to_radians().sin()),
            radius_m: 0.4,
        };
        let exact = cone_range(&off, sensor, HALF).unwrap();
        assert!((exact - brute(&off, sensor).unwrap()).abs() < 1e-3, "{exact}");
        let away = Obstacle::Circle { centre: Point::new(0.0, 2.0), radius_m: 0.3 };
        assert_eq!(cone_range(&away, sensor, HALF), None);
    }

    #[test]
    fn box_echo_by_hand_and_by_brute_force() {
        let sensor = Pose::new(0.0, 0.0, 0.0);
        let wall = Obstacle::Box { pose: Pose::new(1.5, 0.0, 0.0), width_m: 0.2, depth_m: 2.0 };
        assert!((cone_range(&wall, sensor, HALF).unwrap() - 1.4).abs() < 1e-12);
        let tilted = Obstacle::Box { pose: Pose::new(1.2, 0.4, 0.7), width_m: 0.5, depth_m: 0.3 };
        let exact = cone_range(&tilted, sensor, HALF).unwrap();
        assert!((exact - brute(&tilted, sensor).unwrap()).abs() < 1e-3, "{exact}");
    }

    #[test]
    fn the_cones_box_holds_its_arc_where_the_arc_bulges_past_its_ends() {
        // Axis 6° left of east, half-angle 12.5°: the arc passes due east of the apex, at
        // x = 1 + 3 m, beyond its ends (x = 1 + 3·cos 6.5° and 1 + 3·cos 18.5°); north of
        // the apex it does not pass, so the top is the left end's y, 2 + 3·sin 18.5°.
        let cone = Cone::new(Pose::new(1.0, 2.0, 6f64.to_radians()), HALF);
        let (low, high) = cone.bounds(3.0);
        assert!((high.x_m - 4.0).abs() < 1e-12, "{high:?}");
        assert!((high.y_m - (2.0 + 3.0 * 18.5f64.to_radians().sin())).abs() < 1e-12, "{high:?}");
        assert!((low.x_m - 1.0).abs() < 1e-12, "the apex is the box's west side: {low:?}");
        assert!((low.y_m - (2.0 - 3.0 * 6.5f64.to_radians().sin())).abs() < 1e-12, "{low:?}");
    }

    #[test]
    fn readings_follow_rep_117() {
        let model = SonarModel {
            angles_rad: vec![0.0],
            mount_radius_m: 0.3,
            min_range_m: 0.3,
            max_range_m: 4.0,
            beam_width_rad: 2.0 * HALF,
            rate_hz: 100.0,
            noise_std_m: 0.0,
            nan_probability: 0.0,
            dropout_probability: 0.0,
            phantom_probability: 0.0,
        };
        let mut sonars = Sonars::new(model, 1);
        let mut out = Vec::new();
        let near = World::new(vec![Obstacle::Circle { centre: Point::new(0.5, 0.0), radius_m: 0.1 }]);
        sonars.sample(0, Pose::default(), &near, &mut out);
        let far = World::new(vec![Obstacle::Circle { centre: Point::new(6.0, 0.0), radius_m: 0.1 }]);
        sonars.sample(10_000, Pose::default(), &far, &mut out);
        let mid = World::new(vec![Obstacle::Circle { centre: Point::new(2.3, 0.0), radius_m: 0.5 }]);
        sonars.sample(20_000, Pose::default(), &mid, &mut out);
        let ranges: Vec<f64> = out.iter().map(|s| s.range_m).collect();
        assert_eq!(ranges[0], f64::NEG_INFINITY, "0.1 m from the sensor: closer than min");
        assert_eq!(ranges[1], f64::INFINITY);
        assert!((ranges[2] - 1.5).abs() < 1e-12);
    }
}
