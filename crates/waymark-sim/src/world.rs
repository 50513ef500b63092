//! The obstacles of the world (not in the robot's map): circles and oriented boxes, with a
//! uniform bucket grid so that echoes and collisions look only at the obstacles near a point.
//!
//! Geometry: a circle is a centre and radius; a box is a centre, `width_m` along its heading and
//! `depth_m` across it. The distance from a point to an obstacle is 0 inside it. The robot's
//! footprint is a disc of `radius_m`: clearance = distance(centre, obstacle) − radius_m, and a
//! collision is clearance ≤ 0.

use waymark_core::geometry::{Point, Pose};

/// One obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Obstacle {
    Circle { centre: Point, radius_m: f64 },
    Box { pose: Pose, width_m: f64, depth_m: f64 },
}

impl Obstacle {
    /// Distance from `p` to the obstacle's surface, 0 inside.
    pub fn distance(&self, p: Point) -> f64 {
        match *self {
            Obstacle::Circle { centre, radius_m } => (centre.distance_to(p) - radius_m).max(0.0),
            Obstacle::Box { pose, width_m, depth_m } => {
                let (f, l) = pose.to_body(p);
                let dx = (f.abs() - 0.5 * width_m).max(0.0);
                let dy = (l.abs() - 0.5 * depth_m).max(0.0);
                dx.hypot(dy)
            }
        }
    }

    /// Radius of a circle around the obstacle's centre that holds all of it.
    pub fn bounding_radius_m(&self) -> f64 {
        match *self {
            Obstacle::Circle { radius_m, .. } => radius_m,
            Obstacle::Box { width_m, depth_m, .. } => 0.5 * width_m.hypot(depth_m),
        }
    }

    pub fn centre(&self) -> Point {
        match *self {
            Obstacle::Circle { centre, .. } => centre,
            Obstacle::Box { pose, .. } => pose.position(),
        }
    }

    /// The corners of a box, counter-clockwise; `None` for a circle.
    pub fn corners(&self) -> Option<[Point; 4]> {
        match *self {
            Obstacle::Circle { .. } => None,
            Obstacle::Box { pose, width_m, depth_m } => {
                let (w, d) = (0.5 * width_m, 0.5 * depth_m);
                Some([
                    pose.transform_point(w, -d),
                    pose.transform_point(w, d),
                    pose.transform_point(-w, d),
                    pose.transform_point(-w, -d),
                ])
            }
        }
    }
}

/// Size of a bucket of the spatial index, m, where the obstacles' extent allows it…
const BUCKET_M: f64 = 1.0;
/// …and the most buckets along a side: far-apart obstacles get larger buckets, so the index's
/// memory is bounded (at most 512² buckets) whatever the world's extent.
const MAX_BUCKETS_PER_SIDE: f64 = 512.0;

/// The obstacles with a bucket grid over their bounding circles.
#[derive(Clone, Debug, Default)]
pub struct World {
    obstacles: Vec<Obstacle>,
    origin: (f64, f64),
    columns: usize,
    rows: usize,
    bucket_m: f64,
    buckets: Vec<Vec<u32>>,
}

impl World {
    pub fn new(obstacles: Vec<Obstacle>) -> Self {
        if obstacles.is_empty() {
            return Self::default();
        }
        let (mut x0, mut y0, mut x1, mut y1) =
            (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
        for o in &obstacles {
            let (c, r) = (o.centre(), o.bounding_radius_m());
            x0 = x0.min(c.x_m - r);
            y0 = y0.min(c.y_m - r);
            x1 = x1.max(c.x_m + r);
            y1 = y1.max(c.y_m + r);
        }
        let bucket_m = BUCKET_M.max((x1 - x0).max(y1 - y0) / MAX_BUCKETS_PER_SIDE);
        let side = |extent: f64| ((extent / bucket_m).floor().min(MAX_BUCKETS_PER_SIDE) as usize) + 1;
        let (columns, rows) = (side(x1 - x0), side(y1 - y0));
        let mut buckets = vec![Vec::new(); columns * rows];
        for (index, o) in obstacles.iter().enumerate() {
            let (c, r) = (o.centre(), o.bounding_radius_m());
            let (i0, j0) = (((c.x_m - r - x0) / bucket_m) as usize, ((c.y_m - r - y0) / bucket_m) as usize);
            let (i1, j1) = (((c.x_m + r - x0) / bucket_m) as usize, ((c.y_m + r - y0) / bucket_m) as usize);
            for j in j0..=j1.min(rows - 1) {
                for i in i0..=i1.min(columns - 1) {
                    buckets[j * columns + i].push(index as u32);
                }
            }
        }
        Self { obstacles, origin: (x0, y0), columns, rows, bucket_m, buckets }
    }

    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    pub fn is_empty(&self) -> bool {
        self.obstacles.is_empty()
    }

    /// Calls `f` once for each obstacle whose bounding circle may come within `reach_m` of `p`.
    pub fn near(&self, p: Point, reach_m: f64, f: impl FnMut(&Obstacle)) {
        let low = Point::new(p.x_m - reach_m, p.y_m - reach_m);
        let high = Point::new(p.x_m + reach_m, p.y_m + reach_m);
        self.within(low, high, f);
    }

    /// Calls `f` for each obstacle whose bounding circle may reach into the axis-aligned box
    /// from `low` to `high` (its corners).
    pub fn within(&self, low: Point, high: Point, mut f: impl FnMut(&Obstacle)) {
        if self.obstacles.is_empty() {
            return;
        }
        let bucket_m = self.bucket_m;
        let to_index = |v: f64, o: f64, n: usize| (((v - o) / bucket_m).floor().max(0.0) as usize).min(n - 1);
        let (ox, oy) = self.origin;
        if high.x_m < ox || high.y_m < oy {
            return;
        }
        let (i0, i1) = (to_index(low.x_m, ox, self.columns), to_index(high.x_m, ox, self.columns));
        let (j0, j1) = (to_index(low.y_m, oy, self.rows), to_index(high.y_m, oy, self.rows));
        let mut seen_last = u32::MAX;
        for j in j0..=j1 {
            for i in i0..=i1 {
                for &index in &self.buckets[j * self.columns + i] {
                    // An obstacle spanning several buckets is visited more than once; callers
                    // take minima, for which that is harmless. Skip immediate repeats.
                    if index != seen_last {
                        f(&self.obstacles[index as usize]);
                        seen_last = index;
                    }
                }
            }
        }
    }

    /// Smallest distance from `p` to any obstacle within `reach_m` (∞ if none).
    pub fn distance(&self, p: Point, reach_m: f64) -> f64 {
        let mut best = f64::INFINITY;
        self.near(p, reach_m, |o| best = best.min(o.distance(p)));
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_by_hand() {
        let c = Obstacle::Circle { centre: Point::new(1.0, 0.0), radius_m: 0.25 };
        assert!((c.distance(Point::new(0.0, 0.0)) - 0.75).abs() < 1e-12);
        let b = Obstacle::Box {
            pose: Pose::new(0.0, 0.0, core::f64::consts::FRAC_PI_2),
            width_m: 2.0,
            depth_m: 1.0,
        };
        // Rotated a quarter turn: 2 m along y, 1 m along x.
        assert!((b.distance(Point::new(1.5, 0.0)) - 1.0).abs() < 1e-12);
        assert!((b.distance(Point::new(0.0, 2.0)) - 1.0).abs() < 1e-12);
        assert!((b.distance(Point::new(1.5, 2.0)) - 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(b.distance(Point::new(0.1, 0.1)), 0.0);
    }

    #[test]
    fn index_agrees_with_brute_force() {
        let mut obstacles = Vec::new();
        for k in 0..200 {
            let (x, y) = ((k * 37 % 101) as f64 * 0.2 - 10.0, (k * 53 % 97) as f64 * 0.2 - 9.0);
            obstacles.push(if k % 2 == 0 {
                Obstacle::Circle { centre: Point::new(x, y), radius_m: 0.1 + (k % 5) as f64 * 0.1 }
            } else {
                Obstacle::Box { pose: Pose::new(x, y, k as f64), width_m: 0.5, depth_m: 0.3 }
            });
        }
        let world = World::new(obstacles.clone());
        for k in 0..300 {
            let p = Point::new((k * 17 % 89) as f64 * 0.25 - 11.0, (k * 29 % 83) as f64 * 0.25 - 10.0);
            let brute = obstacles.iter().map(|o| o.distance(p)).fold(f64::INFINITY, f64::min);
            let indexed = world.distance(p, 5.0);
            if brute <= 5.0 - 1.0 {
                assert!((brute - indexed).abs() < 1e-12, "at {p:?}: {brute} vs {indexed}");
            }
        }
    }
}
